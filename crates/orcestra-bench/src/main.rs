//! orcestra benchmarks. Each subcommand prints JSON on stdout (with `--json`) or a table.
//!
//! `cargo run --release -p orcestra-bench -- ik --json`
//! `cargo run --release -p orcestra-bench -- presolve --json`
//! `cargo run --release -p orcestra-bench -- physics --json`
//! `cargo run --release -p orcestra-bench -- grounding --json`
//! `cargo run --release -p orcestra-bench -- render --json`
//! `cargo run --release -p orcestra-bench -- jog --json`
//! `cargo run --release -p orcestra-bench -- planning --json`
//! `cargo run --release -p orcestra-bench -- xr --json`

use anyhow::Result;
use clap::{Parser, Subcommand};

mod export;
mod gateway;
mod grounding;
mod ik;
mod jog;
mod physics;
mod planning;
mod presolve;
mod render;
mod xr;

#[derive(Parser)]
#[command(name = "orcestra-bench", about = "orcestra benchmarks (JSON output)")]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// IK solvers side by side (TRAC-IK protocol), UR3 and KR 600, against the k crate.
    Ik(ik::Args),
    /// Offline IK pre-solve of UR3 splines: time per path and branch flips.
    Presolve(presolve::Args),
    /// The default scene on the physics twin at 500 Hz: real-time factor on one core.
    Physics(physics::Args),
    /// Grounding on synthetic scenes of the seed's Table 1 categories; ray-query timings.
    Grounding(grounding::Args),
    /// The VLM gateway on loopback: lost requests and added latency over calling the VLM directly.
    Gateway(gateway::Args),
    /// CPU time to prepare one frame of the default scene; lavapipe frame time (information).
    Render(render::Args),
    /// One joint-jog and one TCP-jog step through the operator API on the default scene.
    Jog(jog::Args),
    /// Controller exports of the example episodes: validate-and-confirm and per-format
    /// export times, sizes.
    Export(export::Args),
    /// Joint-space planning: valid plans between random target pairs, UR3 and KR 600.
    Planning(planning::Args),
    /// The headset's frame budget: CPU time to prepare and record one stereo frame.
    Xr(xr::Args),
}

fn main() -> Result<()> {
    match Cli::parse().command {
        Command::Ik(args) => ik::run(&args),
        Command::Presolve(args) => presolve::run(&args),
        Command::Physics(args) => physics::run(&args),
        Command::Grounding(args) => grounding::run(&args),
        Command::Gateway(args) => gateway::run(&args),
        Command::Render(args) => render::run(&args),
        Command::Jog(args) => jog::run(&args),
        Command::Planning(args) => planning::run(&args),
        Command::Export(args) => export::run(&args),
        Command::Xr(args) => xr::run(&args),
    }
}
