//! Episodes ↔ plans for front ends: a confirmed plan is recorded as a robot-relative episode
//! `E = (r, e, T0, q0, {p_i}, ρ)` (eq. 1 of the seed), and an episode becomes a plan again
//! relative to wherever its robot stands now — so a replay goes through the same
//! validate → preview → confirm path as any other plan (nothing moves unconfirmed).

use nalgebra::{Isometry3, Point3, Quaternion, UnitQuaternion};
use orcestra_plan::{
    Embodiment, Episode, EpisodeWaypoints, MetricPlan, PlacedRobot, PlanMotion, PlanSource,
    TcpWaypoint, WorldTcpTarget,
};

use crate::PipelineError;

/// Rotates an `[x, y, z, w]` quaternion by `rotation` (left-multiplied), renormalised.
fn rotate_xyzw(rotation: &UnitQuaternion<f64>, q: [f64; 4]) -> [f64; 4] {
    let q = rotation * UnitQuaternion::from_quaternion(Quaternion::new(q[3], q[0], q[1], q[2]));
    [q.i, q.j, q.k, q.w]
}

/// The plan that replays `episode` on `robot` where it stands now: every base-frame waypoint
/// goes through the robot's current `world_from_base` into the world frame (TCP orientations
/// too); the playback rate is the episode's. Fails when the robot is another model.
pub fn plan_from_episode(
    episode: &Episode,
    robot: &PlacedRobot,
) -> Result<MetricPlan, PipelineError> {
    if robot.model != episode.model {
        return Err(PipelineError::InvalidOption(format!(
            "episode `{}` was recorded on a {}, robot `{}` is a {}",
            episode.name, episode.model, robot.id, robot.model
        )));
    }
    if robot.tool != episode.tool {
        let name = |t: Option<orcestra_plan::ToolModel>| t.map_or("no tool", |t| t.key());
        return Err(PipelineError::InvalidOption(format!(
            "episode `{}` was recorded with {} on the flange, robot `{}` has {}: its waypoints are another tool centre point",
            episode.name,
            name(episode.tool),
            robot.id,
            name(robot.tool)
        )));
    }
    let world_from_base = robot.world_from_base;
    let motion = match &episode.waypoints {
        EpisodeWaypoints::Tcp(waypoints) => PlanMotion::ArmTcpPath {
            world_tcp_targets: waypoints
                .iter()
                .enumerate()
                .map(|(i, w)| {
                    let p = world_from_base * Point3::from(w.position);
                    WorldTcpTarget {
                        gripper: w.gripper.clone(),
                        position: [p.x, p.y, p.z],
                        orientation: w
                            .orientation
                            .map(|q| rotate_xyzw(&world_from_base.rotation, q)),
                        note: format!("episode {} p{}", episode.name, i + 1),
                        joints: w.joints.clone(),
                    }
                })
                .collect(),
        },
        EpisodeWaypoints::Floor(points) => PlanMotion::BaseRoute {
            world_route_points: points
                .iter()
                .map(|p| {
                    let w = world_from_base * Point3::new(p[0], p[1], 0.0);
                    [w.x, w.y]
                })
                .collect(),
        },
        EpisodeWaypoints::Hand { hand, targets } => PlanMotion::HumanoidReach {
            hand: *hand,
            world_hand_targets: targets
                .iter()
                .map(|p| {
                    let w = world_from_base * Point3::from(*p);
                    [w.x, w.y, w.z]
                })
                .collect(),
        },
    };
    Ok(MetricPlan {
        schema_version: MetricPlan::SCHEMA_VERSION,
        robot_id: robot.id.clone(),
        source: PlanSource::Manual,
        motion,
        contact_allowed: false,
        playback_rate: episode.playback_rate,
        arm_path: episode.arm_path,
    })
}

/// Writes what validation chose into an arm episode: the path kind the preview drives, and
/// at each waypoint the tool orientation (base frame) and joint configuration. Other
/// embodiments, and previews that do not fit the waypoints, leave it unchanged.
pub fn record_choices(episode: &mut Episode, preview: &crate::Preview, robot: &PlacedRobot) {
    let crate::Preview::Arm {
        path,
        target_joints,
        world_target_orientations,
        world_targets,
        world_target_actions,
        ..
    } = preview
    else {
        return;
    };
    let EpisodeWaypoints::Tcp(waypoints) = &mut episode.waypoints else {
        return;
    };
    if !world_target_actions.is_empty() {
        // A grasp plan records what validation expanded it to: approach, grasp, lift,
        // lowering, release and retreat, each with its pose and configuration.
        record_expanded(
            waypoints,
            robot,
            world_targets,
            world_target_orientations,
            target_joints,
            world_target_actions,
        );
        episode.arm_path = *path;
        return;
    }
    if target_joints.len() != waypoints.len() || world_target_orientations.len() != waypoints.len()
    {
        return;
    }
    let base_from_world = robot.world_from_base.inverse();
    for ((w, q), o) in waypoints
        .iter_mut()
        .zip(target_joints)
        .zip(world_target_orientations)
    {
        w.joints = Some(q.clone());
        w.orientation = Some(rotate_xyzw(&base_from_world.rotation, *o));
    }
    episode.arm_path = *path;
}

/// Replaces an episode's waypoints by a grasp plan's expanded targets (base frame).
fn record_expanded(
    waypoints: &mut Vec<TcpWaypoint>,
    robot: &PlacedRobot,
    world_targets: &[[f64; 3]],
    orientations: &[[f64; 4]],
    joints: &[Vec<f64>],
    actions: &[Option<orcestra_plan::GripperAction>],
) {
    let n = world_targets.len();
    if orientations.len() != n || joints.len() != n || actions.len() != n {
        return;
    }
    let base_from_world = robot.world_from_base.inverse();
    *waypoints = (0..n)
        .map(|i| {
            let p = base_from_world * Point3::from(world_targets[i]);
            TcpWaypoint {
                position: [p.x, p.y, p.z],
                orientation: Some(rotate_xyzw(&base_from_world.rotation, orientations[i])),
                joints: Some(joints[i].clone()),
                gripper: actions[i].clone(),
            }
        })
        .collect();
}

/// The episode a plan records on `robot` (standing where it stood when the plan was
/// confirmed, with joints `q0`; no joints for a mobile base): waypoints in that base frame.
pub fn episode_from_plan(
    name: &str,
    plan: &MetricPlan,
    robot: &PlacedRobot,
    q0: Vec<f64>,
) -> Episode {
    let base_from_world: Isometry3<f64> = robot.world_from_base.inverse();
    let waypoints = match &plan.motion {
        PlanMotion::ArmTcpPath { world_tcp_targets } => EpisodeWaypoints::Tcp(
            world_tcp_targets
                .iter()
                .map(|t| {
                    let p = base_from_world * Point3::from(t.position);
                    TcpWaypoint {
                        gripper: t.gripper.clone(),
                        position: [p.x, p.y, p.z],
                        orientation: t
                            .orientation
                            .map(|q| rotate_xyzw(&base_from_world.rotation, q)),
                        joints: t.joints.clone(),
                    }
                })
                .collect(),
        ),
        PlanMotion::BaseRoute { world_route_points } => EpisodeWaypoints::Floor(
            world_route_points
                .iter()
                .map(|p| {
                    let b = base_from_world
                        * Point3::new(p[0], p[1], robot.world_from_base.translation.z);
                    [b.x, b.y]
                })
                .collect(),
        ),
        PlanMotion::HumanoidReach {
            hand,
            world_hand_targets,
        } => EpisodeWaypoints::Hand {
            hand: *hand,
            targets: world_hand_targets
                .iter()
                .map(|p| {
                    let b = base_from_world * Point3::from(*p);
                    [b.x, b.y, b.z]
                })
                .collect(),
        },
    };
    let q0 = if robot.model.embodiment() == Embodiment::MobileBase {
        Vec::new()
    } else {
        q0
    };
    Episode {
        tool: robot.tool,
        schema_version: Episode::SCHEMA_VERSION,
        name: name.to_owned(),
        robot_id: robot.id.clone(),
        model: robot.model.clone(),
        embodiment: robot.model.embodiment(),
        world_from_base_at_record: robot.world_from_base,
        q0,
        waypoints,
        playback_rate: plan.playback_rate,
        created: orcestra_plan::io::now_rfc3339(),
        arm_path: plan.arm_path,
    }
}

/// Why a saved episode is inconsistent in itself (before it is placed anywhere).
#[derive(Debug, thiserror::Error)]
pub enum EpisodeError {
    /// The embodiment field disagrees with the model or with the waypoint kind.
    #[error("episode embodiment {stated} does not match {actual} ({what})")]
    EmbodimentMismatch {
        /// What the episode says.
        stated: Embodiment,
        /// What it must be.
        actual: Embodiment,
        /// Which check failed.
        what: &'static str,
    },
    /// `q0` has the wrong length, is not finite or is outside the joint limits.
    #[error("episode start configuration q0 is invalid")]
    InvalidStart(#[source] orcestra_robot_model::ModelError),
    /// A mobile base episode carries joints.
    #[error("a mobile base has no joint start configuration, got {0} values")]
    JointsOnMobileBase(usize),
    /// A waypoint is not finite.
    #[error("waypoint {index} is not finite")]
    NonFiniteWaypoint {
        /// Waypoint index.
        index: usize,
    },
    /// No waypoints.
    #[error("the episode has no waypoints")]
    NoWaypoints,
    /// Playback rate outside (0, 1].
    #[error("playback rate {0} must lie in (0, 1]")]
    InvalidRate(f64),
    /// The record-time base pose is not finite.
    #[error("the record-time base pose is not finite")]
    NonFiniteBase,
    /// The built-in model's description could not be loaded.
    #[error("the robot model cannot be loaded")]
    Model(#[from] orcestra_robot_model::ModelError),
}

/// Checks an episode on its own: embodiment consistent with model and waypoint kind, rate
/// in range, waypoints finite, and for built-in models `q0` of the right length within the
/// joint limits. Whether it replays where a robot stands is validation's question
/// ([`crate::Pipeline::propose_episode`]).
pub fn check_episode(episode: &Episode) -> Result<(), EpisodeError> {
    let rate = episode.playback_rate;
    if !(rate.is_finite() && rate > 0.0 && rate <= 1.0) {
        return Err(EpisodeError::InvalidRate(rate));
    }
    let base = &episode.world_from_base_at_record;
    if !(base.translation.vector.iter().all(|v| v.is_finite())
        && base.rotation.coords.iter().all(|v| v.is_finite()))
    {
        return Err(EpisodeError::NonFiniteBase);
    }
    let model_embodiment = episode.model.embodiment();
    if episode.embodiment != model_embodiment {
        return Err(EpisodeError::EmbodimentMismatch {
            stated: episode.embodiment,
            actual: model_embodiment,
            what: "model",
        });
    }
    if episode.waypoint_embodiment() != episode.embodiment {
        return Err(EpisodeError::EmbodimentMismatch {
            stated: episode.embodiment,
            actual: episode.waypoint_embodiment(),
            what: "waypoint kind",
        });
    }
    if episode.waypoint_count() == 0 {
        return Err(EpisodeError::NoWaypoints);
    }
    let finite = |v: &[f64]| v.iter().all(|x| x.is_finite());
    let bad = match &episode.waypoints {
        EpisodeWaypoints::Tcp(w) => w
            .iter()
            .position(|w| !finite(&w.position) || !w.orientation.is_none_or(|q| finite(&q))),
        EpisodeWaypoints::Floor(w) => w.iter().position(|p| !finite(p)),
        EpisodeWaypoints::Hand { targets, .. } => targets.iter().position(|p| !finite(p)),
    };
    if let Some(index) = bad {
        return Err(EpisodeError::NonFiniteWaypoint { index });
    }
    if episode.embodiment == Embodiment::MobileBase {
        return match episode.q0.len() {
            0 => Ok(()),
            n => Err(EpisodeError::JointsOnMobileBase(n)),
        };
    }
    let Some(description) = orcestra_robot_model::builtin_description(&episode.model) else {
        return Ok(()); // a custom URDF is checked when the scene loads it for a replay
    };
    description?
        .check_joint_limits(&episode.q0)
        .map_err(EpisodeError::InvalidStart)
}

#[cfg(test)]
mod tests {
    use super::*;
    use orcestra_plan::{RobotModel, planar_pose};

    fn ur3_at(x: f64, y: f64, yaw: f64) -> PlacedRobot {
        PlacedRobot {
            holding: None,
            tool: None,
            id: "ur3".into(),
            model: RobotModel::Ur3,
            world_from_base: planar_pose(x, y, 0.75, yaw),
            joint_positions: Vec::new(),
        }
    }

    #[test]
    fn episode_round_trips_through_a_moved_robot() {
        let recorded_on = ur3_at(0.0, 0.25, 0.0);
        let q = UnitQuaternion::from_euler_angles(3.1, 0.1, 0.4);
        let plan = MetricPlan {
            schema_version: MetricPlan::SCHEMA_VERSION,
            robot_id: "ur3".into(),
            source: PlanSource::Manual,
            motion: PlanMotion::ArmTcpPath {
                world_tcp_targets: vec![WorldTcpTarget {
                    gripper: None,
                    position: [0.3, 0.1, 0.9],
                    orientation: Some([q.i, q.j, q.k, q.w]),
                    note: String::new(),
                    joints: None,
                }],
            },
            contact_allowed: false,
            playback_rate: 0.4,
            arm_path: orcestra_plan::ArmPath::Cartesian,
        };
        let episode = episode_from_plan("e", &plan, &recorded_on, vec![0.0; 6]);
        let EpisodeWaypoints::Tcp(w) = &episode.waypoints else {
            panic!("a TCP episode")
        };
        assert!((w[0].position[0] - 0.3).abs() < 1e-12 && (w[0].position[1] + 0.15).abs() < 1e-12);
        // Replayed where it was recorded: the same world targets.
        let again = plan_from_episode(&episode, &recorded_on).unwrap();
        let PlanMotion::ArmTcpPath { world_tcp_targets } = &again.motion else {
            panic!("an arm plan")
        };
        let o = world_tcp_targets[0].orientation.unwrap();
        let back = UnitQuaternion::from_quaternion(Quaternion::new(o[3], o[0], o[1], o[2]));
        assert!(back.angle_to(&q) < 1e-9);
        assert!((world_tcp_targets[0].position[2] - 0.9).abs() < 1e-12);
        assert_eq!(again.playback_rate, 0.4);
        // Moved and turned a quarter: the targets move and turn with the base.
        let moved = ur3_at(1.0, 0.0, std::f64::consts::FRAC_PI_2);
        let PlanMotion::ArmTcpPath { world_tcp_targets } =
            plan_from_episode(&episode, &moved).unwrap().motion
        else {
            panic!("an arm plan")
        };
        let p = world_tcp_targets[0].position;
        assert!(
            (p[0] - 1.15).abs() < 1e-12 && (p[1] - 0.3).abs() < 1e-12,
            "{p:?}"
        );
        let o = world_tcp_targets[0].orientation.unwrap();
        let turned = UnitQuaternion::from_quaternion(Quaternion::new(o[3], o[0], o[1], o[2]));
        let expected = UnitQuaternion::from_euler_angles(0.0, 0.0, std::f64::consts::FRAC_PI_2) * q;
        assert!(turned.angle_to(&expected) < 1e-9);
    }

    #[test]
    fn an_episode_of_another_model_is_refused() {
        let plan = MetricPlan {
            schema_version: MetricPlan::SCHEMA_VERSION,
            robot_id: "ur3".into(),
            source: PlanSource::Manual,
            motion: PlanMotion::ArmTcpPath {
                world_tcp_targets: Vec::new(),
            },
            contact_allowed: false,
            playback_rate: 0.5,
            arm_path: orcestra_plan::ArmPath::Cartesian,
        };
        let episode = episode_from_plan("e", &plan, &ur3_at(0.0, 0.0, 0.0), vec![0.0; 6]);
        let mut kuka = ur3_at(0.0, 0.0, 0.0);
        kuka.model = RobotModel::Kr600Fortec;
        let err = plan_from_episode(&episode, &kuka).unwrap_err();
        assert!(err.to_string().contains("recorded on a"), "{err}");
    }
}
