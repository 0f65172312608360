//! `orcestra render`: a scene, optionally with an episode's replay or a plan's preview over
//! it, drawn offscreen by the wgpu renderer and written as a PNG.

use std::path::{Path, PathBuf};

use orcestra_operator::{render_overlays_png, validation_overlays};
use orcestra_pipeline::{Pipeline, PipelineOptions, Placement, Validation};
use orcestra_plan::{Episode, MetricPlan, RejectionReason, Scene};
use orcestra_render::{Overlays, RenderError, ViewCamera};

use super::teach::load_scene;
use crate::{Failure, Outcome, ResultExt, args, bad_input};

/// Arguments of `orcestra render`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Scene snapshot (default: assets/scenes/default.json).
    #[arg(long)]
    pub scene: Option<PathBuf>,
    /// Draw this episode's replay, relative to where its robot stands in the scene now: the
    /// validated preview (ghost poses, TCP trail, route), or its waypoints with the reasons
    /// when the replay is rejected there.
    #[arg(long, conflicts_with = "plan")]
    pub episode: Option<PathBuf>,
    /// Replay the episode on this robot id instead of the episode's.
    #[arg(long, requires = "episode")]
    pub robot: Option<String>,
    /// Move the episode's robot to `x,y,yaw` first (m, rad; it stands on the surface there),
    /// as `orcestra replay --at` does: the picture shows the replay relative to that pose.
    #[arg(long, requires = "episode", allow_hyphen_values = true)]
    pub at: Option<String>,
    /// Draw this metric plan (the metric_plan schema) validated against the scene: its
    /// preview, or its waypoints with the reasons when rejected.
    #[arg(long)]
    pub plan: Option<PathBuf>,
    /// Camera `eye_x,eye_y,eye_z,at_x,at_y,at_z` (world, m; default: the scene's camera, else
    /// an overview of the scene).
    #[arg(long, allow_hyphen_values = true)]
    pub camera: Option<String>,
    /// The PNG to write (atomically).
    #[arg(long)]
    pub out: PathBuf,
    /// Image size `WxH`, pixels (default: the scene camera's image size when the picture is
    /// taken from that camera, else 1280x800).
    #[arg(long)]
    pub size: Option<String>,
    /// Print what was drawn as JSON.
    #[arg(long)]
    pub json: bool,
}

/// Parses `WxH`.
pub fn parse_size(text: &str) -> Result<(u32, u32), Failure> {
    let bad = || {
        bad_input(format!(
            "--size `{text}`: expected WIDTHxHEIGHT, e.g. 1280x800"
        ))
    };
    let (w, h) = text.trim().split_once(['x', 'X']).ok_or_else(bad)?;
    let w: u32 = w.trim().parse().map_err(|_| bad())?;
    let h: u32 = h.trim().parse().map_err(|_| bad())?;
    if w == 0 || h == 0 {
        return Err(bad());
    }
    Ok((w, h))
}

/// Parses `--camera eye_x,eye_y,eye_z,at_x,at_y,at_z`.
pub fn parse_camera(text: &str) -> Result<ViewCamera, Failure> {
    let [ex, ey, ez, ax, ay, az] =
        args::fixed::<6>(text, "camera").map_err(|e| bad_input(format!("{e:#}")))?;
    let camera = ViewCamera::look_at([ex, ey, ez].into(), [ax, ay, az].into());
    camera
        .validate()
        .map_err(|e| bad_input(format!("--camera: {e}")))?;
    Ok(camera)
}

/// Preview pictures of plans written next to other outputs (the demo's episodes): the
/// first failure (no GPU adapter, say) is kept and the rest are skipped, so a machine
/// without Vulkan still runs everything else.
#[derive(Debug, Default)]
pub struct PreviewPictures {
    /// Pictures written.
    pub written: Vec<PathBuf>,
    /// Why pictures were skipped.
    pub skipped: Option<String>,
}

impl PreviewPictures {
    /// Writes the picture of `validation` (its preview, or the rejected waypoints) over
    /// `scene`, framed on the plan's robot, to `out`.
    pub fn write(&mut self, scene: &Scene, validation: &Validation, out: &Path) {
        if self.skipped.is_some() {
            return;
        }
        let overlays = validation_overlays(validation, scene);
        let robot_id = match validation {
            Validation::Valid(v) => &v.plan().robot_id,
            Validation::Invalid(r) => &r.plan().robot_id,
        };
        let camera = orcestra_operator::plan_camera(scene, robot_id, &overlays);
        match render_overlays_png(scene, None, &overlays, Some(camera), (960, 640), out) {
            Ok(_) => self.written.push(out.to_path_buf()),
            Err(e) => {
                tracing::warn!("preview pictures skipped: {e}");
                self.skipped = Some(e.to_string());
            }
        }
    }
}

/// What is drawn over the scene, and what the plan's validation said.
struct Drawn {
    /// The scene as the pipeline models it (bases and humanoids standing on their support).
    scene: Scene,
    overlays: Overlays,
    what: String,
    valid: Option<bool>,
    reasons: Vec<String>,
}

fn drawn_from(validation: &Validation, scene: &Scene, what: String) -> Drawn {
    let reasons = validation
        .report()
        .reasons()
        .filter(|r| !matches!(r, RejectionReason::Skipped { .. }))
        .map(ToString::to_string)
        .collect();
    Drawn {
        scene: scene.clone(),
        overlays: validation_overlays(validation, scene),
        what,
        valid: Some(validation.report().valid),
        reasons,
    }
}

/// Runs `orcestra render`.
pub fn run(args: &Args) -> Result<Outcome, Failure> {
    let camera = args.camera.as_deref().map(parse_camera).transpose()?;
    let scene = load_scene(args.scene.as_ref())?;
    let size = match (&args.size, &camera, &scene.camera) {
        (Some(text), _, _) => parse_size(text)?,
        // The scene's own camera: its picture at its own size.
        (None, None, Some(c)) => (c.image_size.width, c.image_size.height),
        (None, _, _) => (1280, 800),
    };
    let drawn = if let Some(path) = &args.episode {
        let episode: Episode = orcestra_plan::io::load(path).input()?;
        let mut scene = scene.clone();
        if let Some(text) = &args.at {
            let [x, y, yaw] =
                args::fixed::<3>(text, "at").map_err(|e| bad_input(format!("{e:#}")))?;
            let robot_id = args.robot.as_deref().unwrap_or(&episode.robot_id);
            orcestra_pipeline::place_robot(&mut scene, robot_id, Placement { x, y, yaw })
                .input()?;
        }
        let mut pipeline = Pipeline::new(scene, PipelineOptions::default()).input()?;
        let proposal = pipeline
            .propose_episode(&episode, args.robot.as_deref())
            .input()?;
        let validation = pipeline.validate(proposal);
        drawn_from(
            &validation,
            pipeline.scene(),
            format!("episode `{}`", episode.name),
        )
    } else if let Some(path) = &args.plan {
        let plan: MetricPlan = orcestra_plan::io::load(path).input()?;
        let mut pipeline = Pipeline::new(scene.clone(), PipelineOptions::default()).input()?;
        let what = format!("plan for `{}`", plan.robot_id);
        let proposal = pipeline.propose(plan);
        let validation = pipeline.validate(proposal);
        drawn_from(&validation, pipeline.scene(), what)
    } else {
        // Drawn as the pipeline models it: bases and humanoids on their wheels and feet.
        let pipeline = Pipeline::new(scene.clone(), PipelineOptions::default()).input()?;
        Drawn {
            scene: pipeline.scene().clone(),
            overlays: Overlays::default(),
            what: "scene".into(),
            valid: None,
            reasons: Vec::new(),
        }
    };
    let stats = render_overlays_png(
        &drawn.scene,
        args.scene
            .as_deref()
            .and_then(Path::parent)
            .map(Path::to_path_buf),
        &drawn.overlays,
        camera,
        size,
        &args.out,
    )
    .map_err(|e| match e {
        RenderError::InvalidCamera(_) | RenderError::InvalidSize { .. } => Failure {
            code: 2,
            error: e.into(),
        },
        e => Failure {
            code: 1,
            error: e.into(),
        },
    })?;
    if args.json {
        super::print_json(&serde_json::json!({
            "out": args.out,
            "width": stats.width,
            "height": stats.height,
            "adapter": stats.adapter,
            "drawn": drawn.what,
            "valid": drawn.valid,
            "reasons": drawn.reasons,
            "instances": stats.frame.instances,
            "translucent": stats.frame.translucent,
            "draw_calls": stats.frame.draw_calls,
            "triangles": stats.frame.triangles,
            "prepare_ms": stats.frame.prepare_ms,
            "gpu_ms": stats.gpu_ms,
            "warnings": stats.warnings,
        }));
    } else {
        println!(
            "wrote {} ({}x{}, {}, {} instances on {})",
            args.out.display(),
            stats.width,
            stats.height,
            drawn.what,
            stats.frame.instances,
            stats.adapter
        );
        match drawn.valid {
            Some(true) => println!("valid: the preview is drawn"),
            Some(false) => {
                println!("REJECTED: the waypoints are drawn with the reasons");
                for r in &drawn.reasons {
                    println!("  - {r}");
                }
            }
            None => {}
        }
        for w in &stats.warnings {
            eprintln!("orcestra: warning: {w}");
        }
    }
    Ok(Outcome::Ok)
}
