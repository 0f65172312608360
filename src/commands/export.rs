//! `orcestra export`: a saved episode, validated where its robot stands now, written for a
//! real controller (URScript, KRL, ROS 2, Unitree, CSV). Nothing that fails validation is
//! exported.

use std::path::{Path, PathBuf};

use orcestra_export::ros::RosDistro;
use orcestra_export::{
    ExportError, ExportFormat, ExportJob, ExportOptions, KukaNames, Style, UrSeries,
};
use orcestra_pipeline::{Placement, place_robot};
use orcestra_plan::{Episode, RejectionReason, Scene, ValidationReport};

use super::teach::load_scene;
use crate::{Failure, Outcome, ResultExt, args, bad_input};

/// Arguments of `orcestra export`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// The episode file.
    pub episode: PathBuf,
    /// `urscript`, `krl`, `ros2`, `unitree` or `csv`.
    #[arg(long)]
    pub format: String,
    /// The file to write (KRL: the `.src`, the `.dat` beside it; unitree: the rosbag2
    /// folder). Without it, text formats go to stdout.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Scene with the robot (default: the built-in default scene).
    #[arg(long)]
    pub scene: Option<PathBuf>,
    /// Move the robot to `x,y,yaw` first (m, rad): the episode is validated there.
    #[arg(long, allow_hyphen_values = true)]
    pub at: Option<String>,
    /// `dense` (the orcestra path; default) or `waypoints` (q0 and the taught waypoints).
    #[arg(long, default_value = "dense")]
    pub style: String,
    /// UR controller: `cb3` (8 ms servo period; default) or `e-series` (2 ms).
    #[arg(long, default_value = "cb3")]
    pub ur_series: String,
    /// Largest URScript blend radius at taught waypoints in the waypoints style, m.
    #[arg(long, default_value_t = 0.0)]
    pub blend_radius: f64,
    /// KRL `$APO.CPTP`, % (1–100).
    #[arg(long, default_value_t = 50)]
    pub krl_approximation: u32,
    /// Nav2 goal form: `jazzy` (default), `humble` (needs --start-pose) or `rolling`.
    #[arg(long, default_value = "jazzy")]
    pub ros_distro: String,
    /// KUKA joint names for ROS 2: `kroshu` (joint_1..6; default) or `experimental`
    /// (joint_a1..a6).
    #[arg(long, default_value = "kroshu")]
    pub kuka_names: String,
    /// The real robot's current joints (comma-separated, rad): times the ROS approach to q0.
    #[arg(long, allow_hyphen_values = true)]
    pub from_joints: Option<String>,
    /// The Scout's pose in `map` at the start, `x,y,yaw` (m, rad): the Nav2 goal is written
    /// in `map` (required for Humble, whose navigator keeps `base_link` goals as they are).
    #[arg(long, allow_hyphen_values = true)]
    pub start_pose: Option<String>,
}

/// Runs `orcestra export`.
pub fn run(args: &Args) -> Result<Outcome, Failure> {
    let options = options(args)?;
    let (episode, bytes) = load_episode(&args.episode)?;
    let scene = load_scene(args.scene.as_ref())?;
    let placement = placement(args.at.as_deref())?;
    let job = match confirmed_job(scene, &episode, &bytes, placement)? {
        Ok(job) => job,
        Err(report) => {
            print_rejection(&args.episode, &episode, &report);
            return Ok(Outcome::Rejected);
        }
    };
    let (stem, dir) = match &args.out {
        Some(out) => orcestra_export::stem_and_dir(out)
            .ok_or_else(|| bad_input(format!("--out {} names no file", out.display())))?,
        None => (default_stem(&episode.name), PathBuf::from(".")),
    };
    let export = orcestra_export::export(&job, &options, &stem).map_err(export_failure)?;
    match &args.out {
        Some(_) => {
            let written = orcestra_export::write_export(&dir, &export).map_err(export_failure)?;
            for path in written {
                eprintln!("wrote {}", path.display());
            }
        }
        None => {
            if export
                .files
                .iter()
                .any(|f| matches!(f, orcestra_export::ExportFile::Bag { .. }))
            {
                return Err(bad_input(format!(
                    "format `{}` writes a rosbag2 folder: name it with --out",
                    options.format.name()
                )));
            }
            // The main file only: two programs (or two YAML documents) in one stream would
            // be one the controller misreads.
            if let Some(orcestra_export::ExportFile::Text { text, .. }) = export.files.first() {
                print!("{text}");
            }
            let rest: Vec<&str> = export.files.iter().skip(1).map(|f| f.name()).collect();
            if !rest.is_empty() {
                eprintln!(
                    "not written (name the output with --out to get them): {}",
                    rest.join(", ")
                );
            }
        }
    }
    Ok(Outcome::Ok)
}

/// The episode and its file's bytes (the provenance hashes them).
pub fn load_episode(path: &Path) -> Result<(Episode, Vec<u8>), Failure> {
    let bytes = std::fs::read(path)
        .map_err(|e| bad_input(format!("cannot read {}: {e}", path.display())))?;
    let text = std::str::from_utf8(&bytes)
        .map_err(|_| bad_input(format!("{} is not UTF-8 text", path.display())))?;
    let episode: Episode =
        orcestra_plan::io::from_json_str(text, &path.display().to_string()).input()?;
    orcestra_pipeline::check_episode(&episode).input()?;
    Ok((episode, bytes))
}

/// `--at x,y,yaw`.
pub fn placement(at: Option<&str>) -> Result<Option<Placement>, Failure> {
    at.map(|text| {
        let [x, y, yaw] = args::fixed::<3>(text, "at").map_err(|e| bad_input(format!("{e:#}")))?;
        Ok(Placement { x, y, yaw })
    })
    .transpose()
}

/// The export job of `episode`'s replay validated and confirmed where its robot stands
/// (moved to `placement` first); the report when validation rejects it.
pub fn confirmed_job(
    mut scene: Scene,
    episode: &Episode,
    bytes: &[u8],
    placement: Option<Placement>,
) -> Result<Result<ExportJob, Box<ValidationReport>>, Failure> {
    if let Some(p) = placement {
        place_robot(&mut scene, &episode.robot_id, p).input()?;
    }
    // The command is the operator's confirmation: what is exported is the validated preview.
    orcestra_export::confirm_episode(scene, episode, bytes, None).map_err(export_failure)
}

fn print_rejection(file: &Path, episode: &Episode, report: &ValidationReport) {
    eprintln!(
        "{}: not exported: the replay is rejected where `{}` stands:",
        file.display(),
        episode.robot_id
    );
    for reason in report.reasons() {
        if !matches!(reason, RejectionReason::Skipped { .. }) {
            eprintln!("  - {reason}");
        }
    }
}

/// Exit 2 for what the operator asked wrongly (format, name, option, path), 1 for a motion
/// the controller would refuse.
pub fn export_failure(e: ExportError) -> Failure {
    let code = match e {
        ExportError::FormatDoesNotFit { .. }
        | ExportError::InvalidOption(_)
        | ExportError::IllegalName { .. }
        | ExportError::Write { .. }
        | ExportError::Pipeline(_) => 2,
        _ => 1,
    };
    Failure {
        code,
        error: e.into(),
    }
}

/// A file stem from an episode name (letters, digits and `_`).
pub fn default_stem(name: &str) -> String {
    orcestra_export::identifier(name)
}

fn options(args: &Args) -> Result<ExportOptions, Failure> {
    let format = ExportFormat::from_name(&args.format).ok_or_else(|| {
        bad_input(format!(
            "unknown format `{}` (urscript, krl, ros2, unitree, csv)",
            args.format
        ))
    })?;
    let mut o = ExportOptions::new(format);
    o.style = match args.style.as_str() {
        "dense" => Style::Dense,
        "waypoints" => Style::Waypoints,
        s => {
            return Err(bad_input(format!(
                "unknown --style `{s}` (dense, waypoints)"
            )));
        }
    };
    o.ur_series = match args.ur_series.as_str() {
        "cb3" => UrSeries::Cb3,
        "e-series" => UrSeries::ESeries,
        s => {
            return Err(bad_input(format!(
                "unknown --ur-series `{s}` (cb3, e-series)"
            )));
        }
    };
    o.ros_distro = match args.ros_distro.as_str() {
        "humble" => RosDistro::Humble,
        "jazzy" => RosDistro::Jazzy,
        "rolling" => RosDistro::Rolling,
        s => {
            return Err(bad_input(format!(
                "unknown --ros-distro `{s}` (humble, jazzy, rolling)"
            )));
        }
    };
    o.kuka_names = match args.kuka_names.as_str() {
        "kroshu" => KukaNames::Kroshu,
        "experimental" => KukaNames::Experimental,
        s => {
            return Err(bad_input(format!(
                "unknown --kuka-names `{s}` (kroshu, experimental)"
            )));
        }
    };
    o.blend_radius_m = args.blend_radius;
    o.krl_approximation_percent = args.krl_approximation;
    o.from_joints = args
        .from_joints
        .as_deref()
        .map(|t| args::numbers(t).map_err(|e| bad_input(format!("--from-joints: {e:#}"))))
        .transpose()?;
    o.start_pose = args
        .start_pose
        .as_deref()
        .map(|t| args::fixed::<3>(t, "start-pose").map_err(|e| bad_input(format!("{e:#}"))))
        .transpose()?;
    o.check().map_err(export_failure)?;
    Ok(o)
}
