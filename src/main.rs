//! `orcestra`: the command-line front end. A thin binary over the library crates: every
//! command parses its input, calls a library function and prints the result.
//!
//! Exit codes: 0 ok, 1 task rejected or failed, 2 unusable input (stderr says what is wrong).

use std::process::ExitCode;

use clap::{Parser, Subcommand};

mod args;
mod commands;
mod outcome;

pub use outcome::{Failure, Outcome, ResultExt, bad_input};

#[derive(Parser)]
#[command(
    name = "orcestra",
    version,
    about = "Program robot digital twins: teach, validate, preview and replay robot-relative episodes",
    long_about = None
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Forward kinematics of a URDF link (pose in the URDF root frame).
    Fk(commands::fk::Args),
    /// Inverse kinematics of an arm: joint values that put the tip at a pose.
    Ik(commands::ik::Args),
    /// Teach an arm or mobile-base episode from waypoints: spline, IK pre-solve, save.
    Teach(commands::teach::Args),
    /// Check or show a saved episode.
    Episode(commands::episode::Args),
    /// Export a saved episode, validated where its robot stands, for a real controller:
    /// URScript, KUKA KRL, ROS 2, Unitree arm_sdk, CSV.
    Export(commands::export::Args),
    /// Plot what an export of a saved episode will run: joints against their limits, the
    /// TCP path (the route for a base), as PNG or SVG.
    Plot(commands::plot::Args),
    /// Replay a saved episode on the physics twin (headless), optionally repositioned.
    Replay(commands::replay::Args),
    /// Validate a VLM response against a scene: every condition of eq. (4) with reasons.
    Validate(commands::plan::ValidateArgs),
    /// Language path: command → response R → grounded plan → validation → preview; executes
    /// on the twin only with --confirm.
    Plan(commands::plan::PlanArgs),
    /// Render a scene (with an episode's replay or a plan's preview over it) to a PNG,
    /// offscreen on the wgpu renderer.
    Render(commands::render::Args),
    /// The desktop windowed debug mode: place twins, jog, teach, preview, confirm, execute,
    /// the language path, episodes.
    Desktop(commands::desktop::Args),
    /// The headset front end (OpenXR): immersive VR or MR passthrough on a Linux runtime
    /// (Monado, SteamVR); `--script` performs operator steps through the XR frame loop.
    Xr(commands::xr::Args),
    /// Run the VLM gateway (axum, loopback by default; embedded interpreter without a VLM).
    Gateway(commands::gateway::Args),
    /// Print the JSON Schemas of orcestra's file formats.
    Schema(commands::schema::Args),
    /// The main job: teach, save, reload, reposition and replay episodes in the default scene.
    Demo(commands::demo::Args),
}

/// Mesa's Vulkan driver and winit look for a per-user runtime folder and complain on stderr
/// without one (containers, CI): give them a private one.
fn ensure_runtime_dir() {
    if std::env::var_os("XDG_RUNTIME_DIR").is_some() {
        return;
    }
    let dir = std::env::temp_dir().join("orcestra-xdg-runtime");
    if std::fs::create_dir_all(&dir).is_err() {
        return;
    }
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        let _ = std::fs::set_permissions(&dir, std::fs::Permissions::from_mode(0o700));
    }
    // SAFETY: called first thing in `main`, before any other thread exists, so nothing can
    // read the environment concurrently.
    unsafe { std::env::set_var("XDG_RUNTIME_DIR", &dir) };
}

fn main() -> ExitCode {
    // `orcestra schema | head`: a closed pipe ends the process quietly, as for any Unix
    // filter, instead of a panic in `println!`.
    #[cfg(unix)]
    // SAFETY: restoring the default disposition of one signal before any thread starts.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
    ensure_runtime_dir();
    tracing_subscriber::fmt()
        .with_env_filter(
            tracing_subscriber::EnvFilter::try_from_env("ORCESTRA_LOG")
                .unwrap_or_else(|_| tracing_subscriber::EnvFilter::new("warn")),
        )
        .with_writer(std::io::stderr)
        .with_ansi(std::io::IsTerminal::is_terminal(&std::io::stderr()))
        .init();
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => {
            let _ = e.print();
            return if e.use_stderr() {
                ExitCode::from(2)
            } else {
                ExitCode::SUCCESS
            };
        }
    };
    let result = match cli.command {
        Command::Fk(args) => commands::fk::run(&args),
        Command::Ik(args) => commands::ik::run(&args),
        Command::Teach(args) => commands::teach::run(&args),
        Command::Episode(args) => commands::episode::run(&args),
        Command::Export(args) => commands::export::run(&args),
        Command::Plot(args) => commands::plot::run(&args),
        Command::Replay(args) => commands::replay::run(&args),
        Command::Validate(args) => commands::plan::run_validate(&args),
        Command::Plan(args) => commands::plan::run_plan(&args),
        Command::Render(args) => commands::render::run(&args),
        Command::Desktop(args) => commands::desktop::run(&args),
        Command::Xr(args) => commands::xr::run(&args),
        Command::Gateway(args) => commands::gateway::run(&args),
        Command::Schema(args) => commands::schema::run(&args),
        Command::Demo(args) => commands::demo::run(&args),
    };
    match result {
        Ok(Outcome::Ok) => ExitCode::SUCCESS,
        Ok(Outcome::Rejected) => ExitCode::from(1),
        Err(failure) => {
            eprintln!("orcestra: {:#}", failure.error);
            ExitCode::from(failure.code)
        }
    }
}
