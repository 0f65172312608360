//! Command → validated preview on the default scene, through the shared pipeline (the
//! embedded interpreter: no VLM time), timed per command.

use std::time::Instant;

use anyhow::{Context, Result};
use orcestra_pipeline::{Pipeline, PipelineOptions, Validation};
use orcestra_plan::Scene;
use serde::Serialize;

/// Commands timed: the seed's families on the default scene.
const COMMANDS: &[&str] = &[
    "move the gripper to the orange cube, then to the black box",
    "move the gripper to the bottle of milk, then to the hammer",
    "drive the scout to the box",
    "raise the G1's left hand to the bottle",
    "move the orange cube from table a to table b",
];

/// Timing of one command.
#[derive(Debug, Serialize)]
pub struct CommandTiming {
    command: &'static str,
    valid: bool,
    median_ms: f64,
    p99_ms: f64,
}

/// The whole measurement.
#[derive(Debug, Serialize)]
pub struct PreviewTimings {
    /// Building the session (colliders, robot descriptions), once per scene snapshot, ms.
    session_setup_median_ms: f64,
    /// Per command: interpret → ground → validate (eq. 4, IK pre-solve, sweeps) → preview.
    commands: Vec<CommandTiming>,
    /// Worst per-command median, ms (target ≤ 10).
    worst_median_ms: f64,
}

fn percentile(sorted: &[f64], q: f64) -> f64 {
    sorted[((sorted.len() - 1) as f64 * q).round() as usize]
}

/// Times every command `repetitions` times.
pub fn preview_timings(scene: &Scene, repetitions: usize) -> Result<PreviewTimings> {
    let mut setup = Vec::new();
    for _ in 0..repetitions.max(1) {
        let t = Instant::now();
        let _ =
            Pipeline::new(scene.clone(), PipelineOptions::default()).context("pipeline session")?;
        setup.push(t.elapsed().as_secs_f64() * 1e3);
    }
    setup.sort_by(f64::total_cmp);
    let mut pipeline =
        Pipeline::new(scene.clone(), PipelineOptions::default()).context("pipeline session")?;
    let mut commands = Vec::new();
    for &command in COMMANDS {
        let mut times = Vec::new();
        let mut valid = false;
        for _ in 0..repetitions.max(1) {
            let t = Instant::now();
            let (_, proposal) = pipeline
                .propose_command(command)
                .with_context(|| command.to_owned())?;
            let validation = pipeline.validate(proposal);
            times.push(t.elapsed().as_secs_f64() * 1e3);
            valid = matches!(validation, Validation::Valid(_));
        }
        times.sort_by(f64::total_cmp);
        commands.push(CommandTiming {
            command,
            valid,
            median_ms: percentile(&times, 0.5),
            p99_ms: percentile(&times, 0.99),
        });
    }
    let worst_median_ms = commands.iter().map(|c| c.median_ms).fold(0.0, f64::max);
    Ok(PreviewTimings {
        session_setup_median_ms: percentile(&setup, 0.5),
        commands,
        worst_median_ms,
    })
}
