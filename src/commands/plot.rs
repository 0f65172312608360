//! `orcestra plot`: the picture of what an export of a saved episode will run, validated
//! where its robot stands — joint positions, velocities and accelerations against their
//! limits, the TCP path in top and side views (the route for a base).

use std::path::{Path, PathBuf};

use orcestra_export::{ExportJob, PlotFormat};
use orcestra_pipeline::Placement;
use orcestra_plan::Scene;

use super::export::{confirmed_job, load_episode, placement};
use super::teach::load_scene;
use crate::{Failure, Outcome, ResultExt, bad_input};

/// Arguments of `orcestra plot`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// The episode file.
    pub episode: PathBuf,
    /// The picture to write: `.png` or `.svg`.
    #[arg(long)]
    pub out: PathBuf,
    /// Scene with the robot (default: the built-in default scene).
    #[arg(long)]
    pub scene: Option<PathBuf>,
    /// Move the robot to `x,y,yaw` first (m, rad): the episode is validated there.
    #[arg(long, allow_hyphen_values = true)]
    pub at: Option<String>,
}

/// Runs `orcestra plot`.
pub fn run(args: &Args) -> Result<Outcome, Failure> {
    let format = plot_format(&args.out)?;
    let (episode, bytes) = load_episode(&args.episode)?;
    let scene = load_scene(args.scene.as_ref())?;
    match confirmed_job(scene, &episode, &bytes, placement(args.at.as_deref())?)? {
        Ok(job) => {
            write_plot(&job, format, &args.out)?;
            eprintln!("wrote {}", args.out.display());
            Ok(Outcome::Ok)
        }
        Err(report) => {
            eprintln!(
                "{}: not plotted: the replay is rejected where `{}` stands:",
                args.episode.display(),
                episode.robot_id
            );
            for reason in report.reasons() {
                eprintln!("  - {reason}");
            }
            Ok(Outcome::Rejected)
        }
    }
}

/// The plot format of a file name.
pub fn plot_format(out: &Path) -> Result<PlotFormat, Failure> {
    PlotFormat::from_path(out).ok_or_else(|| {
        bad_input(format!(
            "--out {}: a plot is a .png or .svg file",
            out.display()
        ))
    })
}

/// Plots `job` into `out`, atomically.
pub fn write_plot(job: &ExportJob, format: PlotFormat, out: &Path) -> Result<(), Failure> {
    let plot = orcestra_export::plot_job(job, format).task()?;
    orcestra_plan::io::write_atomic(out, &plot.bytes).input()
}

/// Plots the episode file `episode` validated in `scene` (moved to `placement`) next to it;
/// the demo's call.
pub fn plot_episode_file(
    scene: &Scene,
    episode_file: &Path,
    placement: Option<Placement>,
    out: &Path,
) -> Result<bool, Failure> {
    let (episode, bytes) = load_episode(episode_file)?;
    let job = match confirmed_job(scene.clone(), &episode, &bytes, placement)? {
        Ok(job) => job,
        Err(_) => return Ok(false),
    };
    write_plot(&job, plot_format(out)?, out)?;
    Ok(true)
}
