//! What an export starts from: the validated, confirmed preview of an episode replay where
//! the robot stands now, the robot facts of the catalogue, and the episode's provenance.

use nalgebra::Isometry3;
use orcestra_kinematics::Chain;
use orcestra_kinematics::mobile::wrap_angle;
use orcestra_pipeline::{Confirmed, Preview};
use orcestra_plan::{Episode, JointTrajectory, RobotModel, yaw_of};
use orcestra_robot_model::{JointLimits, RobotDescription, catalogue};
use sha2::{Digest, Sha256};

use crate::ExportError;

/// Where an exported program comes from, for its header.
#[derive(Debug, Clone, PartialEq)]
pub struct Provenance {
    /// Episode name.
    pub episode: String,
    /// The episode file's format version.
    pub schema_version: u32,
    /// Robot id it was recorded on.
    pub robot_id: String,
    /// Catalogue key of the model (`ur3`, ...).
    pub model: String,
    /// When it was recorded (the episode's `created`).
    pub created: String,
    /// `T0` as world `x, y, z` (m) and yaw (rad).
    pub world_from_base_at_record: [f64; 4],
    /// ρ.
    pub playback_rate: f64,
    /// orcestra's version.
    pub orcestra_version: &'static str,
    /// SHA-256 of the episode file's bytes, hex.
    pub episode_sha256: String,
}

impl Provenance {
    /// The provenance of `episode`, loaded from `episode_bytes`.
    pub fn new(episode: &Episode, episode_bytes: &[u8]) -> Provenance {
        let t = episode.world_from_base_at_record.translation.vector;
        let digest = Sha256::digest(episode_bytes);
        Provenance {
            episode: episode.name.clone(),
            schema_version: episode.schema_version,
            robot_id: episode.robot_id.clone(),
            model: episode.model.key().to_owned(),
            created: episode.created.clone(),
            world_from_base_at_record: [t.x, t.y, t.z, yaw_of(&episode.world_from_base_at_record)],
            playback_rate: episode.playback_rate,
            orcestra_version: env!("CARGO_PKG_VERSION"),
            episode_sha256: digest.iter().map(|b| format!("{b:02x}")).collect(),
        }
    }
}

/// A manipulator's validated motion from `q0`.
#[derive(Debug, Clone)]
pub struct ArmProgram {
    /// The model.
    pub model: RobotModel,
    /// Joint names in trajectory order (the URDF's, which both vendor controllers share).
    pub joint_names: Vec<String>,
    /// The catalogue limits of each joint.
    pub limits: Vec<JointLimits>,
    /// The validated motion from `q0` (t = 0, at rest) to rest: the preview after its move to
    /// `q0`, times shifted to start at 0.
    pub trajectory: JointTrajectory,
    /// The sample index of each taught waypoint, in order.
    pub waypoint_samples: Vec<usize>,
    /// Each gripper action with the sample where the arm stops for it (it holds still
    /// through the dwell that follows).
    pub gripper_actions: Vec<(usize, orcestra_plan::GripperEvent)>,
    /// The tool on the flange, when the episode carries one.
    pub tool: Option<orcestra_plan::ToolModel>,
    /// `base_link → tool0`.
    pub tool0: Chain,
    /// `base_link → flange` (KUKA's `$FLANGE`).
    pub flange: Chain,
    /// The vendor controller's base frame in `base_link` (the UR's is yawed by π).
    pub base_link_from_controller_base: Isometry3<f64>,
}

impl ArmProgram {
    /// The gripper actions at sample `k`, as comment text.
    pub fn gripper_notes(&self, k: usize) -> Vec<String> {
        self.gripper_actions
            .iter()
            .filter(|(s, _)| *s == k)
            .map(|(_, e)| gripper_note(e))
            .collect()
    }

    /// Samples the controller must stop exactly at: the taught waypoints and the gripper
    /// actions.
    pub fn exact_samples(&self) -> Vec<usize> {
        let mut k: Vec<usize> = self
            .waypoint_samples
            .iter()
            .copied()
            .chain(self.gripper_actions.iter().map(|(s, _)| *s))
            .collect();
        k.sort_unstable();
        k.dedup();
        k
    }

    /// `q0`: the joints the motion starts from.
    pub fn q0(&self) -> &[f64] {
        self.trajectory
            .points
            .first()
            .map_or(&[][..], |p| p.positions.as_slice())
    }
}

/// A gripper action as comment text.
pub fn gripper_note(e: &orcestra_plan::GripperEvent) -> String {
    let what = match &e.action {
        orcestra_plan::GripperAction::Grasp { object } => {
            format!(
                "grasp '{}' (close / vacuum on)",
                crate::number::ascii(object)
            )
        }
        orcestra_plan::GripperAction::Release => "release (open / vacuum off)".into(),
    };
    format!(
        "gripper: {what} here, then hold {} s: put your gripper's command here",
        crate::number::fixed(e.dwell_s, 2)
    )
}

/// A mobile base's validated route, robot-relative (the base frame where it stands at the
/// start).
#[derive(Debug, Clone, PartialEq)]
pub struct BaseProgram {
    /// Route points in the start base frame, m.
    pub base_from_route: Vec<[f64; 2]>,
    /// The go-to-goal controller's predicted poses `[x, y, yaw]` in the start base frame.
    pub base_from_predicted: Vec<[f64; 3]>,
    /// Cruise speed cap (ρ-scaled), m/s.
    pub max_linear_speed: f64,
    /// Turn rate cap (ρ-scaled), rad/s.
    pub max_angular_speed: f64,
    /// Predicted duration, s.
    pub duration_s: f64,
}

/// A humanoid's validated reach over all of its joints (arm joints move, the rest hold).
#[derive(Debug, Clone)]
pub struct HumanoidProgram {
    /// Joint names, model order (the G1's motor order).
    pub joint_names: Vec<String>,
    /// The catalogue limits of each joint.
    pub limits: Vec<JointLimits>,
    /// The validated motion, times from 0.
    pub trajectory: JointTrajectory,
}

/// The motion an export writes.
#[derive(Debug, Clone)]
pub enum Program {
    /// A manipulator.
    Arm(Box<ArmProgram>),
    /// A mobile base.
    Base(BaseProgram),
    /// A humanoid.
    Humanoid(HumanoidProgram),
}

/// One export's input: what runs and where it comes from.
#[derive(Debug, Clone)]
pub struct ExportJob {
    /// The header facts.
    pub provenance: Provenance,
    /// The validated motion.
    pub program: Program,
}

impl ExportJob {
    /// The export of `episode` (read from `episode_bytes`) from its replay's confirmed
    /// preview, validated where the robot stands at `world_from_base_now`.
    pub fn from_confirmed(
        confirmed: &Confirmed,
        episode: &Episode,
        episode_bytes: &[u8],
        world_from_base_now: &Isometry3<f64>,
    ) -> Result<ExportJob, ExportError> {
        let description = builtin(&episode.model)?;
        let program = match confirmed.preview() {
            Preview::Arm {
                joint_trajectory,
                path_start,
                target_joints,
                ..
            } => Program::Arm(Box::new(arm_program(
                &episode.model,
                &description,
                joint_trajectory,
                *path_start,
                target_joints,
                episode.tool,
            )?)),
            Preview::Base {
                route,
                predicted_path,
                duration_s,
                ..
            } => Program::Base(base_program(
                route,
                predicted_path,
                *duration_s,
                world_from_base_now,
            )),
            Preview::Humanoid {
                joint_trajectory, ..
            } => Program::Humanoid(HumanoidProgram {
                joint_names: joint_trajectory.joint_names.clone(),
                limits: limits_of(&description, &joint_trajectory.joint_names)?,
                trajectory: joint_trajectory.clone(),
            }),
        };
        Ok(ExportJob {
            provenance: Provenance::new(episode, episode_bytes),
            program,
        })
    }
}

/// Validates `episode`'s replay on robot `robot_id` (default: the episode's) where it stands
/// in `scene`, on a pipeline session of its own, and confirms it for export: calling this is
/// the operator's confirmation (nothing moves). The export job of the confirmed preview, or
/// the validation report when the replay is rejected there.
pub fn confirm_episode(
    scene: orcestra_plan::Scene,
    episode: &Episode,
    episode_bytes: &[u8],
    robot_id: Option<&str>,
) -> Result<Result<ExportJob, Box<orcestra_plan::ValidationReport>>, ExportError> {
    let robot_id = robot_id.unwrap_or(&episode.robot_id);
    let mut pipeline =
        orcestra_pipeline::Pipeline::new(scene, orcestra_pipeline::PipelineOptions::default())?;
    // Where validation stands the robot (a base on its wheels).
    let world_from_base = pipeline
        .scene()
        .robot(robot_id)
        .map(|r| r.world_from_base)
        .ok_or_else(|| orcestra_pipeline::PipelineError::NotInScene(robot_id.to_owned()))?;
    let proposal = pipeline.propose_episode(episode, Some(robot_id))?;
    let validated = match pipeline.validate(proposal) {
        orcestra_pipeline::Validation::Valid(v) => v,
        orcestra_pipeline::Validation::Invalid(r) => return Ok(Err(Box::new(r.report().clone()))),
    };
    let confirmed = pipeline.confirm(validated);
    ExportJob::from_confirmed(&confirmed, episode, episode_bytes, &world_from_base).map(Ok)
}

/// The shared registry's description of a built-in model (loaded once per process); custom
/// URDFs have no controller facts.
fn builtin(model: &RobotModel) -> Result<std::sync::Arc<RobotDescription>, ExportError> {
    if catalogue::model_info(model).is_none() {
        return Err(ExportError::FormatDoesNotFit {
            format: "any",
            model: model.to_string(),
            fits: "none (only the built-in catalogue models have controller facts)".into(),
        });
    }
    orcestra_robot_model::ModelRegistry::shared()
        .get(model, None)
        .map(|loaded| loaded.description.clone())
        .map_err(|e| ExportError::Kinematics(e.into()))
}

/// The catalogue limits of the named joints.
fn limits_of(desc: &RobotDescription, names: &[String]) -> Result<Vec<JointLimits>, ExportError> {
    names
        .iter()
        .map(|n| {
            desc.joint_id(n)
                .map(|j| desc.joints[j].limits)
                .map_err(|e| ExportError::Kinematics(e.into()))
        })
        .collect()
}

fn arm_program(
    model: &RobotModel,
    desc: &RobotDescription,
    joint_trajectory: &JointTrajectory,
    path_start: usize,
    target_joints: &[Vec<f64>],
    tool: Option<orcestra_plan::ToolModel>,
) -> Result<ArmProgram, ExportError> {
    let info = catalogue::model_info(model).ok_or_else(|| ExportError::FormatDoesNotFit {
        format: "any",
        model: model.to_string(),
        fits: "none".into(),
    })?;
    let tool0 = Chain::from_description(desc, info.base_link, "tool0")?;
    let flange = Chain::from_description(desc, info.base_link, "flange")?;
    let points = joint_trajectory.points.get(path_start..).unwrap_or(&[]);
    let t0 = points.first().map_or(0.0, |p| p.time_from_start);
    let trajectory = JointTrajectory {
        joint_names: joint_trajectory.joint_names.clone(),
        points: points
            .iter()
            .map(|p| orcestra_plan::JointTrajectoryPoint {
                time_from_start: p.time_from_start - t0,
                ..p.clone()
            })
            .collect(),
        gripper_events: joint_trajectory
            .gripper_events
            .iter()
            .map(|e| orcestra_plan::GripperEvent {
                time_from_start: e.time_from_start - t0,
                ..e.clone()
            })
            .collect(),
    };
    if trajectory.joint_names != tool0.joint_names() {
        return Err(ExportError::PlanMismatch(format!(
            "the trajectory's joints {:?} are not the arm's {:?}",
            trajectory.joint_names,
            tool0.joint_names()
        )));
    }
    let waypoint_samples = waypoint_samples(&trajectory, target_joints)?;
    let gripper_actions = trajectory
        .gripper_events
        .iter()
        .map(|e| {
            let k = trajectory
                .points
                .iter()
                .position(|p| (p.time_from_start - e.time_from_start).abs() < 1e-9)
                .ok_or_else(|| {
                    ExportError::PlanMismatch(format!(
                        "the gripper action at {:.3} s is not at a sample",
                        e.time_from_start
                    ))
                })?;
            Ok((k, e.clone()))
        })
        .collect::<Result<Vec<_>, ExportError>>()?;
    Ok(ArmProgram {
        gripper_actions,
        tool,
        model: model.clone(),
        joint_names: trajectory.joint_names.clone(),
        limits: tool0.limits().to_vec(),
        trajectory,
        waypoint_samples,
        tool0,
        flange,
        base_link_from_controller_base: info.base_link_from_controller_base(),
    })
}

/// The sample of each target's joints, searched forward (every target is a sample of the
/// validated motion).
fn waypoint_samples(
    trajectory: &JointTrajectory,
    target_joints: &[Vec<f64>],
) -> Result<Vec<usize>, ExportError> {
    let mut from = 0;
    let mut samples = Vec::with_capacity(target_joints.len());
    for (i, q) in target_joints.iter().enumerate() {
        let k = (from..trajectory.points.len())
            .find(|&k| {
                let p = &trajectory.points[k].positions;
                p.len() == q.len() && p.iter().zip(q).all(|(a, b)| (a - b).abs() <= 1e-9)
            })
            .ok_or(ExportError::WaypointNotOnPath { waypoint: i + 1 })?;
        samples.push(k);
        from = k;
    }
    Ok(samples)
}

fn base_program(
    route: &orcestra_plan::BaseRoute,
    predicted_path: &[[f64; 3]],
    duration_s: f64,
    world_from_base_now: &Isometry3<f64>,
) -> BaseProgram {
    let base_from_world = world_from_base_now.inverse();
    let yaw0 = yaw_of(world_from_base_now);
    let to_base = |x: f64, y: f64| {
        let p = base_from_world * nalgebra::Point3::new(x, y, world_from_base_now.translation.z);
        [p.x, p.y]
    };
    BaseProgram {
        base_from_route: route
            .world_points
            .iter()
            .map(|p| to_base(p[0], p[1]))
            .collect(),
        base_from_predicted: predicted_path
            .iter()
            .map(|p| {
                let [x, y] = to_base(p[0], p[1]);
                [x, y, wrap_angle(p[2] - yaw0)]
            })
            .collect(),
        max_linear_speed: route.max_linear_speed,
        max_angular_speed: route.max_angular_speed,
        duration_s,
    }
}
