//! `grounding`: the seed's Table 1 categories on synthetic scenes, and ray-query timings.
//!
//! **Scenes.** `--scenes` seeded scenes; each has one or two tables (random size, height,
//! yaw and placement) carrying one object of every example — cube, ball (simple geometric),
//! water bottle, cup (everyday), hammer, screwdriver (unconventional, lying flat), box
//! (large / voluminous) — at random non-overlapping spots and yaws, with sizes 0.8–1.25× the
//! example's nominal one, and a 1280×960 pinhole camera (fx = fy = 900) 1.0–2.2 m from a
//! table at 25°–65° elevation and any azimuth, aimed near the table centre. Scenes where an
//! object's 3-D box leaves the image are redrawn.
//!
//! **True image box.** What a perfect VLM would draw: the box of the pixels where the object
//! is the first thing seen (rays on a ≤ 2 px grid over the projection of its 3-D bounding
//! box), in Qwen3-VL 0–1000 coordinates; optionally jittered by `--bbox-noise` units per edge.
//! Fully hidden objects are counted as `occluded` and not graded.
//!
//! **Grading**, for both point policies, against the object's true grasp point (grasp policy)
//! or centre (centre policy; a surface point never reaches a solid's centre, so these errors
//! include the object's own depth):
//!
//! - image only (`successes`, `*_error_mm`, `ray_hits`): the ray through the policy's pixel.
//!   Success: it hit the right object, or landed within `--threshold-mm` (default 20 mm) of the
//!   reference point — a ray that slips onto the table right beside a small object still gives
//!   a usable target.
//! - with the label (`label_rule_*`): `ground_grounding` with the object's label — the
//!   grasp → centre retry and the known-object fallback included. Success: its target lies on
//!   the object (ray hit or stored grasp point), or within the threshold.
//!
//! **Timings** (release): one ray query (`SceneColliders::cast_ray`) in a 500-collider scene
//! (500 random boxes, balls and cylinders over 10 m × 10 m), median and p99 over `--rays`
//! rays from a camera over the scene, each timed alone (all rays, and the rays that hit);
//! the whole `ground_pixel` (pixel → ray → BVH → floor); building the colliders of that scene
//! and of the default scene (four robots at their joint states, 14 objects, 3 tables).
//!
//! **Interpreter.** `orcestra_interpreter::benchmark_commands()` (20 commands per category,
//! valid on the default scene): understood, first referenced object right (κ ≥ 0.5), and
//! grounded onto that object through the default camera (grasp policy; by label when out of
//! view); and the time from command text to grounded targets (interpreter, collider build,
//! grounding — validation and preview are the pipeline's, not timed here).
//!
//! **Physical** (`physical`): relocation commands per category on
//! `orcestra_plan::pick_place_scene()` (UR3 with its parallel gripper on the tables, KR 600
//! with its vacuum plate for the blue crate; the boxes too wide for the UR3 must be refused by
//! name), each through `propose_command` → `validate` → `confirm` → `execute` on a fresh
//! twin: grounded, grasped, carried (released, slip ≤ 5 mm), placed (≤ 20 mm from the
//! planned rest), placement error and slip. `--physical-only` runs just this part.
//!
//! `--json` prints `{"categories":[{"category","example","policy","trials","occluded",
//! "successes","mean_error_mm","median_error_mm","max_error_mm","label_rule_successes",
//! "label_rule_mean_error_mm","label_rule_median_error_mm","ray_hits"}],
//! "ray_query_500_median_us", "ray_query_500_p99_us", ..., "interpreter":{"rows":[..],
//! "command_to_grounded_median_ms", "command_to_grounded_max_ms"},
//! "physical":{"categories":[{"category","trials","grounded","grasped","carried","placed","refused","median_placement_error_mm",
//! "max_placement_error_mm","max_slip_mm",..}],"rows":[{"command","category","object","robot",
//! "grounded","grasped","carried","placed","placement_error_mm","slip_mm","rejection",..}]}}`
//! (`--physical-only`: `{"physical":..}` alone); without it, a table shaped like
//! the seed's Table 1.

mod interpreter;
mod physical;
mod preview;
mod scenes;

use std::time::Instant;

use anyhow::{Context, Result, ensure};
use nalgebra::Point3;
use orcestra_grounding::{
    ColliderTag, Hit, PointPolicy, SceneColliders, ground_grounding, ground_pixel, image_ref_pixel,
    pixel_ray,
};
use orcestra_plan::{Camera, Grounding, ImageCoordinates, ImageRef, LabelledObject, Scene};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::Serialize;

use interpreter::{InterpreterReport, interpreter_rows};
use physical::{PHYSICAL_COMMANDS, PhysicalReport, physical_report};
use scenes::{
    CATEGORIES, category_examples, category_name, look_at, projected_box_px, scene_500,
    synthetic_scene, visible_box,
};

/// Options of the `grounding` benchmark.
#[derive(clap::Args)]
pub struct Args {
    /// Print JSON.
    #[arg(long)]
    pub json: bool,
    /// Number of synthetic scenes (each holds one object of every example).
    #[arg(long, default_value_t = 40)]
    pub scenes: usize,
    /// RNG seed.
    #[arg(long, default_value_t = 4)]
    pub seed: u64,
    /// Success threshold on the 3-D error when the ray misses the object, mm.
    #[arg(long, default_value_t = 20.0)]
    pub threshold_mm: f64,
    /// Uniform jitter of each bbox edge, Qwen 0–1000 units (0: the true box).
    #[arg(long, default_value_t = 0.0)]
    pub bbox_noise: f64,
    /// Rays timed in the 500-collider scene.
    #[arg(long, default_value_t = 20_000)]
    pub rays: usize,
    /// Run only the physical part (relocations executed on the twin); JSON `{"physical":..}`.
    #[arg(long)]
    pub physical_only: bool,
}

/// One row of the Table 1-shaped result.
#[derive(Debug, Serialize)]
struct CategoryRow {
    category: &'static str,
    example: &'static str,
    policy: &'static str,
    /// Objects grounded (at least partly visible).
    trials: usize,
    /// Objects left out: fully hidden behind others in that view.
    occluded: usize,
    /// Image only: the ray through the policy's pixel hit the object, or landed within the
    /// threshold of the reference point.
    successes: usize,
    mean_error_mm: f64,
    median_error_mm: f64,
    max_error_mm: f64,
    /// With the label: `ground_grounding`'s target is on the object (or within the threshold).
    label_rule_successes: usize,
    label_rule_mean_error_mm: f64,
    label_rule_median_error_mm: f64,
    /// What the ray hit, by kind: why a trial failed (occlusion shows as `other_object`).
    ray_hits: RayHitCounts,
}

/// Where the rays of one row ended.
#[derive(Debug, Default, Clone, Serialize)]
struct RayHitCounts {
    right_object: usize,
    other_object: usize,
    surface: usize,
    floor: usize,
    robot: usize,
    missed: usize,
}

#[derive(Debug, Serialize)]
struct Report {
    categories: Vec<CategoryRow>,
    scenes: usize,
    seed: u64,
    threshold_mm: f64,
    bbox_noise: f64,
    ray_query_500_median_us: f64,
    ray_query_500_p99_us: f64,
    ray_query_500_hit_fraction: f64,
    ray_query_500_hits_median_us: f64,
    ray_query_500_hits_p99_us: f64,
    ground_pixel_500_median_us: f64,
    colliders_500: usize,
    build_colliders_500_median_ms: f64,
    build_colliders_default_median_ms: f64,
    colliders_default: usize,
    /// Command → validated preview through the pipeline, default scene.
    command_to_preview: preview::PreviewTimings,
    /// The embedded interpreter on its benchmark commands ([`interpreter_rows`]).
    #[serde(skip_serializing_if = "Option::is_none")]
    interpreter: Option<InterpreterReport>,
    /// Relocation commands executed on the physics twin (`physical::physical_report`).
    physical: PhysicalReport,
}

/// The report of `--physical-only`.
#[derive(Debug, Serialize)]
struct PhysicalOnly {
    physical: PhysicalReport,
}

#[derive(Default)]
struct Tally {
    trials: usize,
    occluded: usize,
    successes: usize,
    label_rule_successes: usize,
    errors_mm: Vec<f64>,
    label_rule_errors_mm: Vec<f64>,
    ray_hits: RayHitCounts,
}

fn median(sorted: &[f64]) -> f64 {
    if sorted.is_empty() {
        return f64::NAN;
    }
    let n = sorted.len();
    if n % 2 == 1 {
        sorted[n / 2]
    } else {
        0.5 * (sorted[n / 2 - 1] + sorted[n / 2])
    }
}

fn percentile(sorted: &[f64], p: f64) -> f64 {
    if sorted.is_empty() {
        return f64::NAN;
    }
    let i = ((sorted.len() - 1) as f64 * p).round() as usize;
    sorted[i.min(sorted.len() - 1)]
}

fn sorted(mut v: Vec<f64>) -> Vec<f64> {
    v.sort_by(f64::total_cmp);
    v
}

fn mean(v: &[f64]) -> f64 {
    if v.is_empty() {
        f64::NAN
    } else {
        v.iter().sum::<f64>() / v.len() as f64
    }
}

/// One trial: `bbox` of `object` grounded under `policy`, scored into `tally`.
#[allow(clippy::too_many_arguments)]
fn score(
    scene: &Scene,
    colliders: &SceneColliders,
    camera: &Camera,
    object: &LabelledObject,
    bbox: [f64; 4],
    policy: PointPolicy,
    threshold_mm: f64,
    tally: &mut Tally,
) -> Result<()> {
    let reference = match policy {
        PointPolicy::Grasp => object.world_grasp_point(),
        PointPolicy::Centre => Point3::from(object.world_from_object.translation.vector),
    };
    tally.trials += 1;
    // The image alone: the policy's pixel, cast (no label, no fallback).
    let image_ref = ImageRef::Bbox(bbox);
    let pixel = image_ref_pixel(
        &image_ref,
        ImageCoordinates::Normalized1000,
        camera.image_size,
        policy,
    )?;
    match ground_pixel(colliders, camera, pixel) {
        Ok(ray) => {
            let error_mm = (ray.world - reference).norm() * 1000.0;
            let right_object = ray.hit
                == Hit::Collider(ColliderTag::Object {
                    label: object.label.clone(),
                });
            let counts = &mut tally.ray_hits;
            match &ray.hit {
                _ if right_object => counts.right_object += 1,
                Hit::Collider(ColliderTag::Object { .. }) => counts.other_object += 1,
                Hit::Collider(ColliderTag::Surface { .. }) => counts.surface += 1,
                Hit::Collider(ColliderTag::Robot { .. }) => counts.robot += 1,
                Hit::Floor | Hit::KnownObject { .. } => counts.floor += 1,
            }
            tally.errors_mm.push(error_mm);
            tally.successes += usize::from(right_object || error_mm <= threshold_mm);
        }
        Err(_) => tally.ray_hits.missed += 1,
    }
    // The full rule: the label, the grasp → centre retry and the known-object fallback.
    let grounding = Grounding {
        id: "g1".into(),
        label: object.label.clone(),
        confidence: 1.0,
        image_ref,
        coordinates: ImageCoordinates::Normalized1000,
    };
    if let Ok(target) = ground_grounding(scene, colliders, camera, &grounding, policy) {
        let on_named = match &target.hit {
            Hit::Collider(ColliderTag::Object { label }) | Hit::KnownObject { label } => {
                label == &object.label
            }
            _ => false,
        };
        let error_mm = (target.world - reference).norm() * 1000.0;
        tally.label_rule_errors_mm.push(error_mm);
        tally.label_rule_successes += usize::from(on_named || error_mm <= threshold_mm);
    }
    Ok(())
}

fn category_rows(args: &Args) -> Result<Vec<CategoryRow>> {
    let mut rng = ChaCha8Rng::seed_from_u64(args.seed);
    let policies = [
        (PointPolicy::Grasp, "grasp"),
        (PointPolicy::Centre, "centre"),
    ];
    let mut tallies: Vec<[Tally; 2]> = CATEGORIES.iter().map(|_| Default::default()).collect();
    let mut made = 0;
    let mut attempts = 0;
    while made < args.scenes {
        attempts += 1;
        ensure!(
            attempts < 100 * args.scenes + 100,
            "cannot make scenes with objects in view"
        );
        let scene = synthetic_scene(&mut rng, made);
        let camera = scene.camera.clone().context("bench scene has a camera")?;
        let projected: Option<Vec<[f64; 4]>> = scene
            .objects
            .iter()
            .map(|o| projected_box_px(&camera, o))
            .collect();
        // Only scenes where every object lies inside the image.
        let Some(projected) = projected else { continue };
        made += 1;
        let colliders = SceneColliders::from_scene(&scene)?;
        for (object, projected_px) in scene.objects.iter().zip(projected) {
            let category = object.category.context("bench object has a category")?;
            let ci = CATEGORIES
                .iter()
                .position(|c| *c == category)
                .context("known category")?;
            let Some(bbox) = visible_box(&colliders, &camera, object, projected_px) else {
                for tally in &mut tallies[ci] {
                    tally.occluded += 1;
                }
                continue;
            };
            let bbox = if args.bbox_noise > 0.0 {
                let mut b = bbox.map(|v| v + rng.random_range(-args.bbox_noise..=args.bbox_noise));
                if b[2] < b[0] {
                    b.swap(0, 2);
                }
                if b[3] < b[1] {
                    b.swap(1, 3);
                }
                b.map(|v| v.clamp(0.0, orcestra_plan::image::NORMALIZED_MAX))
            } else {
                bbox
            };
            for (pi, (policy, _)) in policies.iter().enumerate() {
                let tally = &mut tallies[ci][pi];
                score(
                    &scene,
                    &colliders,
                    &camera,
                    object,
                    bbox,
                    *policy,
                    args.threshold_mm,
                    tally,
                )?;
            }
        }
    }
    let mut rows = Vec::new();
    for (pi, (_, policy_name)) in policies.iter().enumerate() {
        for (ci, category) in CATEGORIES.iter().enumerate() {
            let t = std::mem::take(&mut tallies[ci][pi]);
            let errors = sorted(t.errors_mm);
            let label_errors = sorted(t.label_rule_errors_mm);
            rows.push(CategoryRow {
                category: category_name(*category),
                example: category_examples(*category),
                policy: policy_name,
                trials: t.trials,
                occluded: t.occluded,
                successes: t.successes,
                mean_error_mm: mean(&errors),
                median_error_mm: median(&errors),
                max_error_mm: errors.last().copied().unwrap_or(f64::NAN),
                label_rule_successes: t.label_rule_successes,
                label_rule_mean_error_mm: mean(&label_errors),
                label_rule_median_error_mm: median(&label_errors),
                ray_hits: t.ray_hits,
            });
        }
    }
    Ok(rows)
}

fn median_ms_of_builds(scene: &Scene, runs: usize) -> Result<(f64, usize)> {
    let mut times = Vec::with_capacity(runs);
    let mut count = 0;
    for _ in 0..runs {
        let start = Instant::now();
        let c = SceneColliders::from_scene(scene)?;
        times.push(start.elapsed().as_secs_f64() * 1e3);
        count = std::hint::black_box(c).len();
    }
    Ok((median(&sorted(times)), count))
}

struct RayTimings {
    median_us: f64,
    p99_us: f64,
    hit_fraction: f64,
    hits_median_us: f64,
    hits_p99_us: f64,
    ground_pixel_median_us: f64,
    colliders: usize,
    build_median_ms: f64,
}

fn ray_timings(args: &Args) -> Result<RayTimings> {
    let mut rng = ChaCha8Rng::seed_from_u64(args.seed ^ 0x500);
    let scene = scene_500(&mut rng);
    let (build_median_ms, _) = median_ms_of_builds(&scene, 50)?;
    let colliders = SceneColliders::from_scene(&scene)?;
    ensure!(
        colliders.len() == 500,
        "500-collider scene has {}",
        colliders.len()
    );
    // A camera high over one corner, looking across the field of objects.
    let camera = look_at(Point3::new(-7.0, -7.0, 4.0), Point3::new(0.0, 0.0, 0.5));
    let pixels: Vec<[f64; 2]> = (0..args.rays.max(1))
        .map(|_| [rng.random_range(0.0..1280.0), rng.random_range(0.0..960.0)])
        .collect();
    let rays = pixels
        .iter()
        .map(|p| pixel_ray(&camera, *p))
        .collect::<Result<Vec<_>, _>>()?;
    // Warm up caches, then time each query alone.
    for ray in rays.iter().take(1000) {
        std::hint::black_box(colliders.cast_ray(ray));
    }
    let mut times = Vec::with_capacity(rays.len());
    let mut hit_times = Vec::new();
    for ray in &rays {
        let start = Instant::now();
        let hit = colliders.cast_ray(std::hint::black_box(ray));
        let us = start.elapsed().as_secs_f64() * 1e6;
        times.push(us);
        if std::hint::black_box(hit).is_some() {
            hit_times.push(us);
        }
    }
    let hits = hit_times.len();
    let times = sorted(times);
    let hit_times = sorted(hit_times);
    let mut ground_times = Vec::with_capacity(pixels.len());
    for p in &pixels {
        let start = Instant::now();
        let g = ground_pixel(&colliders, &camera, std::hint::black_box(*p));
        ground_times.push(start.elapsed().as_secs_f64() * 1e6);
        std::hint::black_box(g.ok());
    }
    Ok(RayTimings {
        median_us: median(&times),
        p99_us: percentile(&times, 0.99),
        hit_fraction: hits as f64 / rays.len() as f64,
        hits_median_us: median(&hit_times),
        hits_p99_us: percentile(&hit_times, 0.99),
        ground_pixel_median_us: median(&sorted(ground_times)),
        colliders: colliders.len(),
        build_median_ms,
    })
}

fn default_scene() -> Result<Scene> {
    serde_json::from_str(include_str!("../../../assets/scenes/default.json"))
        .context("parsing assets/scenes/default.json")
}

/// Runs the benchmark and prints JSON or a table.
pub fn run(args: &Args) -> Result<()> {
    ensure!(args.scenes > 0, "--scenes must be positive");
    ensure!(
        args.threshold_mm.is_finite() && args.threshold_mm >= 0.0,
        "--threshold-mm must be finite and non-negative"
    );
    ensure!(
        args.bbox_noise.is_finite() && args.bbox_noise >= 0.0,
        "--bbox-noise must be finite and non-negative"
    );
    if args.physical_only {
        let physical = physical_report(PHYSICAL_COMMANDS)?;
        if args.json {
            println!(
                "{}",
                serde_json::to_string_pretty(&PhysicalOnly { physical })?
            );
        } else {
            physical::print_table(&physical);
        }
        return Ok(());
    }
    let categories = category_rows(args)?;
    let rays = ray_timings(args)?;
    let default = default_scene()?;
    let (build_default_ms, default_count) = median_ms_of_builds(&default, 50)?;
    let report = Report {
        categories,
        scenes: args.scenes,
        seed: args.seed,
        threshold_mm: args.threshold_mm,
        bbox_noise: args.bbox_noise,
        ray_query_500_median_us: rays.median_us,
        ray_query_500_p99_us: rays.p99_us,
        ray_query_500_hit_fraction: rays.hit_fraction,
        ray_query_500_hits_median_us: rays.hits_median_us,
        ray_query_500_hits_p99_us: rays.hits_p99_us,
        ground_pixel_500_median_us: rays.ground_pixel_median_us,
        colliders_500: rays.colliders,
        build_colliders_500_median_ms: rays.build_median_ms,
        build_colliders_default_median_ms: build_default_ms,
        colliders_default: default_count,
        command_to_preview: preview::preview_timings(&default, 20)?,
        interpreter: interpreter_rows(&default)?,
        physical: physical_report(PHYSICAL_COMMANDS)?,
    };
    if args.json {
        println!("{}", serde_json::to_string_pretty(&report)?);
        return Ok(());
    }
    println!(
        "Grounding from true (visible) image boxes: {} scenes, seed {}; success = on the object \
         or ≤ {} mm; image = the ray alone, label = ground_grounding's rule",
        report.scenes, report.seed, report.threshold_mm
    );
    println!(
        "{:<17} {:<31} {:<7} {:>8} {:>8} {:>8} {:>8} {:>8} {:>8} {:>7}",
        "Object category",
        "Example",
        "Policy",
        "image",
        "mean mm",
        "med mm",
        "max mm",
        "label",
        "med mm",
        "hidden"
    );
    for r in &report.categories {
        println!(
            "{:<17} {:<31} {:<7} {:>8} {:>8.1} {:>8.1} {:>8.1} {:>8} {:>8.1} {:>7}",
            r.category,
            r.example,
            r.policy,
            format!("{}/{}", r.successes, r.trials),
            r.mean_error_mm,
            r.median_error_mm,
            r.max_error_mm,
            format!("{}/{}", r.label_rule_successes, r.trials),
            r.label_rule_median_error_mm,
            r.occluded
        );
    }
    println!(
        "ray query, {} colliders: median {:.2} µs, p99 {:.2} µs (target ≤ 5 µs), {:.0} % hit; \
         ground_pixel median {:.2} µs",
        report.colliders_500,
        report.ray_query_500_median_us,
        report.ray_query_500_p99_us,
        100.0 * report.ray_query_500_hit_fraction,
        report.ground_pixel_500_median_us
    );
    println!(
        "build colliders: 500-object scene {:.3} ms, default scene ({} colliders) {:.3} ms",
        report.build_colliders_500_median_ms,
        report.colliders_default,
        report.build_colliders_default_median_ms
    );
    match &report.interpreter {
        Some(i) => {
            println!(
                "Embedded interpreter on its benchmark commands (default scene, default camera)"
            );
            println!(
                "{:<17} {:>9} {:>11} {:>13} {:>10} {:>12}",
                "Object category",
                "commands",
                "understood",
                "right object",
                "grounded",
                "out of view"
            );
            for r in &i.rows {
                println!(
                    "{:<17} {:>9} {:>11} {:>13} {:>10} {:>12}",
                    r.category,
                    r.commands,
                    r.understood,
                    r.right_object,
                    r.grounded_on_object,
                    r.out_of_view
                );
            }
            println!(
                "command → R → grounded targets: median {:.3} ms, slowest command {:.3} ms \
                 (validation and preview not included)",
                i.command_to_grounded_median_ms, i.command_to_grounded_max_ms
            );
        }
        None => println!("interpreter rows: not run (the default scene has no camera)"),
    }
    physical::print_table(&report.physical);
    Ok(())
}
