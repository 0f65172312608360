//! `jog`: one joint-jog step and one TCP-jog step through the operator API
//! (`Operator::apply`) on the default scene — the check against the scene and the robot
//! itself, the session's snapshot and the twin updated in place (no rebuild of either).
//! The UR3's shoulder pan alternates between two values 0.01 rad apart; its tool steps
//! ±5 mm in z. Every step must be accepted (a refusal would time a shorter path).
//!
//! `--json` prints one object (see [`Report`]); without it, a readable summary. Target:
//! ≤ 1 ms median for each.

use std::time::Instant;

use anyhow::{Result, bail};
use orcestra_operator::{Operator, OperatorStep, StepOutcome};
use serde::Serialize;

/// Options of the `jog` benchmark.
#[derive(clap::Args)]
pub struct Args {
    /// Print JSON instead of a summary.
    #[arg(long)]
    pub json: bool,
    /// Timed steps of each kind.
    #[arg(long, default_value_t = 400)]
    pub steps: usize,
}

/// The benchmark's result.
#[derive(Debug, Serialize)]
struct Report {
    /// Median time of one joint-jog step, ms (target ≤ 1).
    joint_jog_median_ms: f64,
    /// 99th percentile of the same, ms.
    joint_jog_p99_ms: f64,
    /// Median time of one TCP-jog step, ms (target ≤ 1).
    tcp_jog_median_ms: f64,
    /// 99th percentile of the same, ms.
    tcp_jog_p99_ms: f64,
    /// Timed steps of each kind.
    steps: usize,
}

/// Median and 99th percentile of `samples` (ms), sorted in place.
fn median_p99(samples: &mut [f64]) -> (f64, f64) {
    samples.sort_by(f64::total_cmp);
    let at = |q: f64| samples[((samples.len() - 1) as f64 * q).round() as usize];
    (at(0.5), at(0.99))
}

/// Times `steps` applications of `step(i)`, after a few untimed ones; each must succeed
/// with an outcome of kind `kind`.
fn time_steps(
    operator: &mut Operator,
    steps: usize,
    kind: &str,
    step: impl Fn(usize) -> OperatorStep,
) -> Result<Vec<f64>> {
    let mut samples = Vec::with_capacity(steps);
    for i in 0..steps + 10 {
        let s = step(i);
        let start = Instant::now();
        let outcome = operator.apply(s.clone());
        let ms = start.elapsed().as_secs_f64() * 1e3;
        match outcome {
            Ok(o) if o.kind() == kind => {}
            Ok(o) => bail!("{s:?}: {o:?}"),
            Err(e) => bail!("{s:?} refused: {}", e.chain()),
        }
        if i >= 10 {
            samples.push(ms);
        }
    }
    Ok(samples)
}

/// Runs the benchmark.
pub fn run(args: &Args) -> Result<()> {
    if args.steps == 0 {
        bail!("--steps must be at least 1");
    }
    let mut operator = Operator::new(orcestra_plan::default_scene(), None)
        .map_err(|e| anyhow::anyhow!("{}", e.chain()))?;
    let selected = operator.apply(OperatorStep::Select("ur3".into()));
    if !matches!(selected, Ok(StepOutcome::Selected(_))) {
        bail!("the default scene has no UR3 to jog: {selected:?}");
    }
    let mut joint = time_steps(&mut operator, args.steps, "joint_jogged", |i| {
        OperatorStep::SetJoint {
            robot: "ur3".into(),
            index: 0,
            value: 0.01 * (i % 2) as f64,
        }
    })?;
    let mut tcp = time_steps(&mut operator, args.steps, "tcp_jogged", |i| {
        let dz = if i % 2 == 0 { 0.005 } else { -0.005 };
        OperatorStep::JogTcp {
            delta: [0.0, 0.0, dz],
            rotation: [0.0; 3],
        }
    })?;
    let (joint_jog_median_ms, joint_jog_p99_ms) = median_p99(&mut joint);
    let (tcp_jog_median_ms, tcp_jog_p99_ms) = median_p99(&mut tcp);
    let report = Report {
        joint_jog_median_ms,
        joint_jog_p99_ms,
        tcp_jog_median_ms,
        tcp_jog_p99_ms,
        steps: args.steps,
    };
    if args.json {
        println!("{}", serde_json::to_string_pretty(&report)?);
    } else {
        println!(
            "joint jog: median {:.3} ms, p99 {:.3} ms\nTCP jog:   median {:.3} ms, p99 {:.3} ms\n({} steps each, default scene, UR3)",
            report.joint_jog_median_ms,
            report.joint_jog_p99_ms,
            report.tcp_jog_median_ms,
            report.tcp_jog_p99_ms,
            report.steps
        );
    }
    Ok(())
}
