//! `planning`: how often a language-style arm plan between two targets validates, and how
//! long command → validated preview takes, for the UR3 on its table and the KR 600 in its
//! cell (default scene). Each trial is an ordered pair of targets, each individually
//! reachable and collision-free (some IK branch and tool orientation within 45° of straight
//! down stands there with the planner's minimum clearance of 3 mm from everything, and the
//! point lies in free space), sampled with a seed. The plan — the robot from where it stands to the first target, then the
//! second — is proposed and validated through the pipeline as a language plan is (joint
//! space, target to target); side by side, the same targets as a straight Cartesian TCP
//! path with no fallback (what orcestra planned before joint-space planning).
//!
//! `--json` prints one object per robot (see [`Report`]). Targets: `found_rate` ≥ 0.99,
//! median ≤ 20 ms, p99 ≤ 150 ms.

use std::collections::BTreeMap;
use std::time::Instant;

use anyhow::{Context, Result, bail};
use nalgebra::{Point3, UnitQuaternion};
use orcestra_kinematics::ArmKinematics;
use orcestra_kinematics::planning::ik_candidates;
use orcestra_pipeline::feasible::arm_plan::{
    ArmCollision, PLANNING_MIN_CLEARANCE_M, PlanningOptions, tool_freedom,
};
use orcestra_pipeline::{Pipeline, PipelineOptions, Validation};
use orcestra_plan::{ArmPath, MetricPlan, PlanSource, Scene};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::Serialize;

/// Options of the `planning` benchmark.
#[derive(clap::Args)]
pub struct Args {
    /// Print JSON instead of a summary.
    #[arg(long)]
    pub json: bool,
    /// Target pairs per robot.
    #[arg(long, default_value_t = 500)]
    pub pairs: usize,
    /// Seed of the target sampler.
    #[arg(long, default_value_t = 11)]
    pub seed: u64,
}

/// One robot's result.
#[derive(Debug, Serialize)]
struct Report {
    /// Robot id in the default scene.
    robot: String,
    /// Ordered target pairs tried.
    pairs: usize,
    /// Share of pairs with a valid plan (joint-space planning).
    found_rate: f64,
    /// Share of the same pairs the straight Cartesian TCP path alone makes valid.
    cartesian_only_found_rate: f64,
    /// Median time of command → validated preview, ms.
    median_ms: f64,
    /// 99th percentile of the same, ms.
    p99_ms: f64,
    /// Longest, ms.
    max_ms: f64,
    /// Refusals of the joint-space planner by reason kind.
    refusals: BTreeMap<String, usize>,
}

/// Where targets are drawn, world frame: an axis-aligned box.
struct Region {
    robot: &'static str,
    min: [f64; 3],
    max: [f64; 3],
}

const REGIONS: [Region; 2] = [
    // Over the UR3's two tables (table_a and table_b, tops at 0.75 m).
    Region {
        robot: "ur3",
        min: [-0.35, -0.35, 0.77],
        max: [0.55, 0.82, 1.15],
    },
    // The KR 600's cell: around its base at (3, 0, 0), the crate and the drum.
    Region {
        robot: "kr600",
        min: [1.2, -2.2, 0.2],
        max: [5.4, 2.6, 2.6],
    },
];

/// Runs the benchmark.
pub fn run(args: &Args) -> Result<()> {
    if args.pairs == 0 {
        bail!("--pairs must be at least 1");
    }
    let scene = orcestra_plan::default_scene();
    let mut reports = Vec::new();
    for region in &REGIONS {
        reports.push(bench_robot(&scene, region, args)?);
    }
    for r in &reports {
        if args.json {
            println!("{}", serde_json::to_string(r)?);
        } else {
            println!(
                "{:6} {} pairs: found {:.3} (Cartesian only {:.3}), median {:.2} ms, p99 {:.2} ms, max {:.1} ms; refusals {:?}",
                r.robot,
                r.pairs,
                r.found_rate,
                r.cartesian_only_found_rate,
                r.median_ms,
                r.p99_ms,
                r.max_ms,
                r.refusals
            );
        }
    }
    Ok(())
}

fn bench_robot(scene: &Scene, region: &Region, args: &Args) -> Result<Report> {
    let mut pipeline = Pipeline::new(scene.clone(), PipelineOptions::default())?;
    let cartesian_options = PipelineOptions {
        planning: PlanningOptions {
            cartesian_fallback: false,
            ..PlanningOptions::default()
        },
        ..PipelineOptions::default()
    };
    let mut cartesian = Pipeline::new(scene.clone(), cartesian_options)?;
    let robot = pipeline
        .scene()
        .robot(region.robot)
        .with_context(|| format!("robot {} in the default scene", region.robot))?
        .clone();
    let arm = ArmKinematics::for_model(&robot.model)?;
    let mut rng = ChaCha8Rng::seed_from_u64(args.seed ^ region.robot.len() as u64);
    let targets: Vec<[f64; 3]> = (0..2 * args.pairs)
        .map(|_| sample_target(&pipeline, &arm, region, &mut rng))
        .collect::<Result<_>>()?;
    let mut times = Vec::with_capacity(args.pairs);
    let (mut found, mut cartesian_found) = (0, 0);
    let mut refusals = BTreeMap::new();
    for pair in targets.chunks(2) {
        let started = Instant::now();
        let proposal = pipeline.propose(plan(region.robot, pair, ArmPath::JointSpace));
        let validation = pipeline.validate(proposal);
        times.push(started.elapsed().as_secs_f64() * 1e3);
        match validation {
            Validation::Valid(_) => found += 1,
            Validation::Invalid(r) => {
                for reason in r.report().reasons() {
                    let kind = serde_json::to_value(reason)?
                        .get("reason")
                        .and_then(|v| v.as_str())
                        .unwrap_or("unknown")
                        .to_owned();
                    *refusals.entry(kind).or_insert(0) += 1;
                }
            }
        }
        let proposal = cartesian.propose(plan(region.robot, pair, ArmPath::Cartesian));
        if matches!(cartesian.validate(proposal), Validation::Valid(_)) {
            cartesian_found += 1;
        }
    }
    times.sort_by(f64::total_cmp);
    let at = |q: f64| times[((times.len() - 1) as f64 * q).round() as usize];
    let pairs = args.pairs;
    Ok(Report {
        robot: region.robot.to_owned(),
        pairs,
        found_rate: found as f64 / pairs as f64,
        cartesian_only_found_rate: cartesian_found as f64 / pairs as f64,
        median_ms: at(0.5),
        p99_ms: at(0.99),
        max_ms: at(1.0),
        refusals,
    })
}

/// A plan of the robot through two world targets, as the language path builds it.
fn plan(robot_id: &str, pair: &[[f64; 3]], arm_path: ArmPath) -> MetricPlan {
    MetricPlan {
        source: PlanSource::Language {
            command: "move the gripper to A, then to B".into(),
            interpreter: "bench".into(),
        },
        ..MetricPlan::arm_through(robot_id, pair, arm_path)
    }
}

/// A target in the region that is individually reachable and collision-free: the point is
/// in free space, and some IK branch with the tool inside the approach cone stands there
/// without touching anything.
fn sample_target(
    pipeline: &Pipeline,
    arm: &ArmKinematics,
    region: &Region,
    rng: &mut ChaCha8Rng,
) -> Result<[f64; 3]> {
    let model = pipeline.scene_model();
    let robot = model
        .scene()
        .robot(region.robot)
        .context("the robot")?
        .clone();
    let freedom = tool_freedom(&robot, &PlanningOptions::default());
    let collision = ArmCollision::new(model, &robot, arm.chain(), &model.current_joints(&robot))
        .map_err(|r| anyhow::anyhow!("{r}"))?;
    let seed = model.current_joints(&robot);
    let base_from_world = robot.world_from_base.inverse();
    for _ in 0..100_000 {
        let p: [f64; 3] = std::array::from_fn(|i| rng.random_range(region.min[i]..region.max[i]));
        let world = Point3::from(p);
        if model
            .colliders()
            .deepest_containing(&world, |_| false)
            .is_some()
        {
            continue;
        }
        let base = base_from_world * world;
        let orientations: Vec<UnitQuaternion<f64>> = freedom
            .orientation_tiers(None, 12)
            .into_iter()
            .flatten()
            .collect();
        // A handful of orientations suffice to show that the target is usable.
        for o in orientations.iter().step_by(7) {
            let free = ik_candidates(arm, &base, o, &seed, 0, &Default::default())
                .into_iter()
                .any(|q| collision.within(0, &q, PLANNING_MIN_CLEARANCE_M).is_none());
            if free {
                return Ok(p);
            }
        }
    }
    bail!("no usable target found in the region of {}", region.robot)
}
