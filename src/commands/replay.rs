//! `orcestra replay`: replay a saved episode on the physics twin, headless.

use std::path::PathBuf;

use orcestra_pipeline::{Placement, replay_in_scene};
use orcestra_plan::Episode;

use super::print_json;
use super::teach::load_scene;
use crate::{Failure, Outcome, ResultExt, args, bad_input};

/// Arguments of `orcestra replay`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// The episode file.
    pub episode: PathBuf,
    /// Scene with the robot (default: assets/scenes/default.json).
    #[arg(long)]
    pub scene: Option<PathBuf>,
    /// Move the robot to `x,y,yaw` first (m, rad; it stands on the surface there): the
    /// episode replays relative to the new base pose.
    #[arg(long, allow_hyphen_values = true)]
    pub at: Option<String>,
    /// Replay on this robot id instead of the episode's.
    #[arg(long)]
    pub robot: Option<String>,
    /// Print the full report as JSON.
    #[arg(long)]
    pub json: bool,
}

/// Runs `orcestra replay`.
pub fn run(args: &Args) -> Result<Outcome, Failure> {
    let episode: Episode = orcestra_plan::io::load(&args.episode).input()?;
    let scene = load_scene(args.scene.as_ref())?;
    let placement = match &args.at {
        Some(text) => {
            let [x, y, yaw] =
                args::fixed::<3>(text, "at").map_err(|e| bad_input(format!("{e:#}")))?;
            Some(Placement { x, y, yaw })
        }
        None => None,
    };
    let report = replay_in_scene(scene, &episode, args.robot.as_deref(), placement).task()?;
    if args.json {
        print_json(&report);
    } else {
        let t = &report.tracking;
        println!(
            "replayed {} on {}: {} after {:.2} s simulated ({} steps)",
            report.episode,
            report.robot_id,
            if report.outcome.is_completed() {
                "completed".to_owned()
            } else {
                format!("{:?}", report.outcome)
            },
            report.simulated_s,
            report.steps
        );
        println!(
            "tracking: TCP RMS {:.3} mm, max {:.3} mm; worst joint {:.5} rad",
            t.tcp_rms_m * 1e3,
            t.tcp_max_m * 1e3,
            t.joint_max_rad.iter().copied().fold(0.0, f64::max)
        );
        if let Some(d) = report.final_goal_distance_m {
            println!("final distance to the last route point: {:.3} m", d);
        }
        for b in &report.balance {
            println!(
                "balance: margin {:.3} m ({})",
                b.margin_m,
                if b.balanced { "balanced" } else { "UNBALANCED" }
            );
        }
        for c in &report.clamped_targets {
            println!("clamped: {c:?}");
        }
    }
    Ok(if report.outcome.is_completed() {
        Outcome::Ok
    } else {
        Outcome::Rejected
    })
}
