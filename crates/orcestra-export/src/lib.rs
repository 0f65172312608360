//! Export of validated orcestra episodes to real robot controllers: URScript for the UR3,
//! KRL for the KR 600, ROS 2 messages and bags (joint trajectories, Nav2 goals for the
//! Scout, the G1's `arm_sdk` stream), CSV for anything else.
//!
//! Only a validated, confirmed plan leaves the simulator: an [`ExportJob`] is built from the
//! pipeline's [`orcestra_pipeline::Confirmed`] preview of an episode replay where the robot
//! stands now, never from a bare trajectory. Every output starts with an explicit slow
//! move to `q0` (the exporter cannot know the real robot's joints), carries a provenance
//! header, checks the robot's limits (refusing, with the joint and sample named, what the
//! controller would refuse) and is byte-for-byte deterministic.

mod check;
mod csv;
mod error;
mod header;
mod job;
mod krl;
pub mod number;
mod options;
mod plot;
pub mod poses;
pub mod resample;
pub mod ros;
mod ros_export;
mod urscript;
mod write;

pub use check::{check_motion, check_positions, check_steps};
pub use error::ExportError;
pub use job::{
    ArmProgram, BaseProgram, ExportJob, HumanoidProgram, Program, Provenance, confirm_episode,
};
pub use krl::{KRL_NAME_MAX, check_krl_name};
pub use options::{ExportFormat, ExportOptions, KukaNames, Style, UrSeries};
pub use orcestra_plot::{Plot, PlotError, PlotFormat};
pub use plot::{plot_input, plot_job};
pub use write::{stem_and_dir, write_export};

/// One file (or rosbag2 folder) of an export, by name relative to the output folder.
#[derive(Debug, Clone, PartialEq)]
pub enum ExportFile {
    /// A text file.
    Text {
        /// File name.
        name: String,
        /// Its contents.
        text: String,
    },
    /// A rosbag2 folder with one topic.
    Bag {
        /// Folder name.
        name: String,
        /// Topic.
        topic: String,
        /// Message type (`pkg/msg/Type`).
        type_name: String,
        /// The `.msg` definition (ros2msg, with dependencies).
        definition: String,
        /// Messages: log time (ns) and CDR bytes.
        messages: Vec<(u64, Vec<u8>)>,
    },
}

impl ExportFile {
    /// The file or folder name.
    pub fn name(&self) -> &str {
        match self {
            ExportFile::Text { name, .. } | ExportFile::Bag { name, .. } => name,
        }
    }
}

/// What an export contains, for `orcestra episode show` and the closing report.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct ExportSummary {
    /// The format.
    pub format: ExportFormat,
    /// Files and folders written.
    pub files: Vec<String>,
    /// Motion lines, messages or points the controller receives.
    pub points: usize,
    /// Duration of the validated motion (without the move to `q0`), s.
    pub duration_s: f64,
    /// The fastest joint: its name, peak speed and the limit it is held to (ρ·v_max),
    /// rad/s; `None` for a base.
    pub peak_joint: Option<(String, f64, f64)>,
}

/// An export: its files and what they contain.
#[derive(Debug, Clone, PartialEq)]
pub struct Export {
    /// The files, the main one first.
    pub files: Vec<ExportFile>,
    /// What they contain.
    pub summary: ExportSummary,
}

/// Exports `job` in `options.format` with file names from `stem` (the output file's stem,
/// e.g. `ur3_pick_and_place`). Refuses a format that does not fit the robot
/// ([`formats_for`]) and a motion the controller would refuse ([`check_motion`]).
pub fn export(job: &ExportJob, options: &ExportOptions, stem: &str) -> Result<Export, ExportError> {
    options.check()?;
    let format = options.format;
    if !formats_for(&job.program).contains(&format) {
        return Err(does_not_fit(job, format));
    }
    let rate = job.provenance.playback_rate;
    match &job.program {
        Program::Arm(arm) => check_motion(&arm.trajectory, &arm.limits, rate)?,
        Program::Humanoid(h) => check_motion(&h.trajectory, &h.limits, rate)?,
        Program::Base(_) => {}
    }
    match (&job.program, format) {
        (Program::Arm(arm), ExportFormat::UrScript) => urscript::export(job, arm, options, stem),
        (Program::Arm(arm), ExportFormat::Krl) => krl::export(job, arm, options, stem),
        (Program::Arm(arm), ExportFormat::Ros2) => ros_export::arm(job, arm, options, stem),
        (Program::Arm(arm), ExportFormat::Csv) => Ok(csv::joints(
            job,
            &arm.trajectory,
            &arm.limits,
            Some(&arm.waypoint_samples),
            options,
            stem,
        )),
        (Program::Base(base), ExportFormat::Ros2) => ros_export::base(job, base, options, stem),
        (Program::Base(base), ExportFormat::Csv) => Ok(csv::base(job, base, options, stem)),
        (Program::Humanoid(h), ExportFormat::Unitree) => {
            ros_export::humanoid(job, h, options, stem)
        }
        (Program::Humanoid(h), ExportFormat::Csv) => Ok(csv::joints(
            job,
            &h.trajectory,
            &h.limits,
            None,
            options,
            stem,
        )),
        _ => Err(does_not_fit(job, format)),
    }
}

/// The refusal of a format that does not fit the job's robot, with the ones that do.
fn does_not_fit(job: &ExportJob, format: ExportFormat) -> ExportError {
    ExportError::FormatDoesNotFit {
        format: format.name(),
        model: job.provenance.model.clone(),
        fits: formats_for(&job.program)
            .iter()
            .map(|f| f.name())
            .collect::<Vec<_>>()
            .join(", "),
    }
}

/// The formats that fit a program's robot.
pub fn formats_for(program: &Program) -> Vec<ExportFormat> {
    match program {
        Program::Arm(arm) => match arm.model {
            orcestra_plan::RobotModel::Ur3 => {
                vec![
                    ExportFormat::UrScript,
                    ExportFormat::Ros2,
                    ExportFormat::Csv,
                ]
            }
            orcestra_plan::RobotModel::Kr600Fortec => {
                vec![ExportFormat::Krl, ExportFormat::Ros2, ExportFormat::Csv]
            }
            _ => vec![ExportFormat::Ros2, ExportFormat::Csv],
        },
        Program::Base(_) => vec![ExportFormat::Ros2, ExportFormat::Csv],
        Program::Humanoid(_) => vec![ExportFormat::Unitree, ExportFormat::Csv],
    }
}

/// The fastest joint of `trajectory` with its ρ·v_max limit.
pub(crate) fn peak_joint(
    trajectory: &orcestra_plan::JointTrajectory,
    limits: &[orcestra_robot_model::JointLimits],
    rate: f64,
) -> Option<(String, f64, f64)> {
    let mut best: Option<(usize, f64)> = None;
    for p in &trajectory.points {
        for (j, v) in p.velocities.iter().enumerate() {
            if best.is_none_or(|(_, s)| v.abs() > s) {
                best = Some((j, v.abs()));
            }
        }
    }
    let (j, speed) = best?;
    Some((
        trajectory.joint_names.get(j)?.clone(),
        speed,
        rate * limits.get(j)?.velocity,
    ))
}

/// A name controllers and file systems take, from an episode name: `[^A-Za-z0-9_]` → `_`,
/// a `p` before a leading digit (a URScript program id, a default file stem).
pub fn identifier(name: &str) -> String {
    let mut id: String = name
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '_' {
                c
            } else {
                '_'
            }
        })
        .collect();
    if id.is_empty() || id.starts_with(|c: char| c.is_ascii_digit()) {
        id.insert(0, 'p');
    }
    id
}
