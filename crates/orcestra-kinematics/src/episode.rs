//! Robot-relative episodes (the seed's eq. 1): teaching them from world-frame waypoints, and
//! planning their replay relative to wherever the twin stands *now*.
//!
//! Waypoints are stored in the record-time base frame. For a fixed-base arm that makes the
//! joint trajectory independent of where the arm stands: replay re-runs the same pre-solve
//! from `q0`, and only the world-frame TCP samples move with the base. For the mobile base
//! the route points are carried into the world through the current base pose.

use nalgebra::{Isometry3, Point3, Quaternion, UnitQuaternion};
use orcestra_plan::{
    BaseRoute, Embodiment, Episode, EpisodeWaypoints, Hand, JointTrajectory, PlacedRobot,
    RobotModel, WorldTcpTarget,
};
use thiserror::Error;

use crate::error::KinematicsError;
use crate::ik::ArmKinematics;
use crate::mobile::{RouteError, SkidSteer, base_route};
use crate::presolve::{
    PresolveError, PresolveOptions, PresolvedPath, TcpWaypoint, joint_trajectory_to_start,
    presolve_arm_path,
};
use crate::timing::TimingError;

/// Why an episode could not be taught, checked or replayed.
#[derive(Debug, Error)]
pub enum EpisodeError {
    /// The episode was recorded on another robot model.
    #[error("episode is for model {episode}, the robot is a {robot}")]
    ModelMismatch {
        /// Model in the episode.
        episode: String,
        /// Model of the robot asked to replay it.
        robot: String,
    },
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
    /// `q0` has the wrong length or is not finite or outside the joint limits.
    #[error("episode start configuration q0 is invalid: {0}")]
    InvalidStart(String),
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
    /// The record-time or current base pose is not finite.
    #[error("base pose is not finite")]
    NonFiniteBase,
    /// The robot's kinematics could not be set up.
    #[error(transparent)]
    Kinematics(#[from] KinematicsError),
    /// The arm path could not be pre-solved.
    #[error("arm path pre-solve failed")]
    Presolve(#[from] PresolveError),
    /// The return-to-q0 move could not be timed.
    #[error("the return to q0 could not be timed")]
    Timing(#[from] TimingError),
    /// The route is not valid.
    #[error("the route is invalid")]
    Route(#[from] RouteError),
}

/// Who and where an episode is taught: the `r`, `T0` and `ρ` of eq. (1) plus its name.
#[derive(Debug, Clone)]
pub struct EpisodeSpec {
    /// Episode name.
    pub name: String,
    /// Robot id `r`.
    pub robot_id: String,
    /// Robot model.
    pub model: RobotModel,
    /// Base pose at record time `T0`.
    pub world_from_base: Isometry3<f64>,
    /// Playback rate `ρ` in (0, 1].
    pub playback_rate: f64,
}

/// What a replay will run, derived from an episode and the robot's current pose and joints.
#[derive(Debug, Clone)]
pub enum ReplayPlan {
    /// A fixed-base arm: move to `q0`, then follow the pre-solved trajectory.
    Arm {
        /// Rest-to-rest move from the current joints to `q0`.
        to_q0: JointTrajectory,
        /// The pre-solved path from `q0` through the waypoints.
        path: PresolvedPath,
        /// World TCP pose of every trajectory point, through the *current* base pose.
        world_tcp_samples: Vec<Isometry3<f64>>,
    },
    /// A mobile base: drive the route, carried into the world by the current base pose.
    Base {
        /// The world-frame route.
        route: BaseRoute,
    },
    /// A humanoid hand reach: hand targets carried into the world by the current pelvis pose.
    Humanoid {
        /// Which hand.
        hand: Hand,
        /// `q0`, all joints of the humanoid in model order.
        q0: Vec<f64>,
        /// Hand targets in the world frame.
        world_hand_targets: Vec<Point3<f64>>,
    },
}

fn finite_pose(pose: &Isometry3<f64>) -> bool {
    pose.translation.vector.iter().all(|v| v.is_finite())
        && pose.rotation.coords.iter().all(|v| v.is_finite())
}

fn check_rate(rate: f64) -> Result<(), EpisodeError> {
    if rate.is_finite() && rate > 0.0 && rate <= 1.0 {
        Ok(())
    } else {
        Err(EpisodeError::InvalidRate(rate))
    }
}

/// Teaches an arm episode: world TCP targets → record-time base frame → spline → IK
/// pre-solve from `q0`. Returns the episode and the pre-solved path that a preview shows.
pub fn teach_arm_episode(
    spec: &EpisodeSpec,
    arm: &ArmKinematics,
    q0: &[f64],
    world_targets: &[WorldTcpTarget],
) -> Result<(Episode, PresolvedPath), EpisodeError> {
    check_rate(spec.playback_rate)?;
    if !finite_pose(&spec.world_from_base) {
        return Err(EpisodeError::NonFiniteBase);
    }
    if world_targets.is_empty() {
        return Err(EpisodeError::NoWaypoints);
    }
    let base_from_world = spec.world_from_base.inverse();
    let mut waypoints = Vec::with_capacity(world_targets.len());
    for (index, target) in world_targets.iter().enumerate() {
        let finite = target.position.iter().all(|v| v.is_finite())
            && target
                .orientation
                .is_none_or(|q| q.iter().all(|v| v.is_finite()));
        if !finite {
            return Err(EpisodeError::NonFiniteWaypoint { index });
        }
        let position = base_from_world * Point3::from(target.position);
        let orientation = target.orientation.map(|[x, y, z, w]| {
            let world_q = UnitQuaternion::new_normalize(Quaternion::new(w, x, y, z));
            let base_q = base_from_world.rotation * world_q;
            let c = base_q.coords;
            [c.x, c.y, c.z, c.w]
        });
        waypoints.push(orcestra_plan::TcpWaypoint {
            position: [position.x, position.y, position.z],
            orientation,
        });
    }
    let episode = Episode {
        schema_version: Episode::SCHEMA_VERSION,
        name: spec.name.clone(),
        robot_id: spec.robot_id.clone(),
        model: spec.model.clone(),
        embodiment: Embodiment::Manipulator,
        world_from_base_at_record: spec.world_from_base,
        q0: q0.to_vec(),
        waypoints: EpisodeWaypoints::Tcp(waypoints),
        playback_rate: spec.playback_rate,
        created: orcestra_plan::io::now_rfc3339(),
    };
    let path = presolve_episode_arm(&episode, arm)?;
    Ok((episode, path))
}

/// Teaches a mobile-base episode from world floor points: they are stored in the record-time
/// base frame. Returns the episode and the world route as taught.
pub fn teach_base_episode(
    spec: &EpisodeSpec,
    world_points: &[[f64; 2]],
) -> Result<(Episode, BaseRoute), EpisodeError> {
    check_rate(spec.playback_rate)?;
    if !finite_pose(&spec.world_from_base) {
        return Err(EpisodeError::NonFiniteBase);
    }
    if world_points.is_empty() {
        return Err(EpisodeError::NoWaypoints);
    }
    if let Some(index) = world_points
        .iter()
        .position(|p| !p.iter().all(|v| v.is_finite()))
    {
        return Err(EpisodeError::NonFiniteWaypoint { index });
    }
    let base_from_world = spec.world_from_base.inverse();
    let floor_z = spec.world_from_base.translation.z;
    let waypoints = world_points
        .iter()
        .map(|&[x, y]| {
            let p = base_from_world * Point3::new(x, y, floor_z);
            [p.x, p.y]
        })
        .collect();
    let episode = Episode {
        schema_version: Episode::SCHEMA_VERSION,
        name: spec.name.clone(),
        robot_id: spec.robot_id.clone(),
        model: spec.model.clone(),
        embodiment: Embodiment::MobileBase,
        world_from_base_at_record: spec.world_from_base,
        q0: Vec::new(),
        waypoints: EpisodeWaypoints::Floor(waypoints),
        playback_rate: spec.playback_rate,
        created: orcestra_plan::io::now_rfc3339(),
    };
    let route = world_route(&episode, &spec.world_from_base)?;
    Ok((episode, route))
}

/// Checks an episode on its own: embodiment consistent with model and waypoint kind, rate
/// in range, waypoints finite, and for built-in models `q0` of the right length within the
/// joint limits.
pub fn check_episode(episode: &Episode) -> Result<(), EpisodeError> {
    check_rate(episode.playback_rate)?;
    if !finite_pose(&episode.world_from_base_at_record) {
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
    let coordinates: Vec<Vec<f64>> = match &episode.waypoints {
        EpisodeWaypoints::Tcp(w) => w
            .iter()
            .map(|w| {
                let mut v = w.position.to_vec();
                v.extend(w.orientation.unwrap_or([0.0; 4]));
                v
            })
            .collect(),
        EpisodeWaypoints::Floor(w) => w.iter().map(|p| p.to_vec()).collect(),
        EpisodeWaypoints::Hand { targets, .. } => targets.iter().map(|p| p.to_vec()).collect(),
    };
    if let Some(index) = coordinates
        .iter()
        .position(|c| !c.iter().all(|v| v.is_finite()))
    {
        return Err(EpisodeError::NonFiniteWaypoint { index });
    }
    check_q0(episode)
}

fn check_q0(episode: &Episode) -> Result<(), EpisodeError> {
    if episode.embodiment == Embodiment::MobileBase {
        return if episode.q0.is_empty() {
            Ok(())
        } else {
            Err(EpisodeError::InvalidStart(format!(
                "a mobile base has no joint start configuration, got {} values",
                episode.q0.len()
            )))
        };
    }
    let Some(description) = orcestra_robot_model::builtin_description(&episode.model) else {
        return Ok(()); // custom URDFs are checked when loaded for replay
    };
    let description = description.map_err(KinematicsError::from)?;
    description
        .check_joint_limits(&episode.q0)
        .map_err(|e| EpisodeError::InvalidStart(e.to_string()))
}

/// Re-runs the pre-solve of an arm episode from its `q0` (base-frame waypoints, so the same
/// joint trajectory wherever the arm stands).
pub fn presolve_episode_arm(
    episode: &Episode,
    arm: &ArmKinematics,
) -> Result<PresolvedPath, EpisodeError> {
    let EpisodeWaypoints::Tcp(waypoints) = &episode.waypoints else {
        return Err(EpisodeError::EmbodimentMismatch {
            stated: episode.embodiment,
            actual: episode.waypoint_embodiment(),
            what: "arm pre-solve needs TCP waypoints",
        });
    };
    let waypoints: Vec<TcpWaypoint> = waypoints
        .iter()
        .map(|w| TcpWaypoint {
            position: Point3::from(w.position),
            orientation: w
                .orientation
                .map(|[x, y, z, qw]| UnitQuaternion::new_normalize(Quaternion::new(qw, x, y, z))),
        })
        .collect();
    let options = PresolveOptions {
        playback_rate: episode.playback_rate,
        ..PresolveOptions::default()
    };
    Ok(presolve_arm_path(arm, &episode.q0, &waypoints, &options)?)
}

/// The world route of a mobile-base episode when the base stands at `world_from_base_now`.
pub fn world_route(
    episode: &Episode,
    world_from_base_now: &Isometry3<f64>,
) -> Result<BaseRoute, EpisodeError> {
    let EpisodeWaypoints::Floor(points) = &episode.waypoints else {
        return Err(EpisodeError::EmbodimentMismatch {
            stated: episode.embodiment,
            actual: episode.waypoint_embodiment(),
            what: "a route needs floor waypoints",
        });
    };
    let world: Vec<[f64; 2]> = points
        .iter()
        .map(|&[x, y]| {
            let p = world_from_base_now * Point3::new(x, y, 0.0);
            [p.x, p.y]
        })
        .collect();
    let mut route = base_route(&world, &SkidSteer::scout_v2())?;
    // ρ scales the cruise limits like it scales joint speeds for the arms.
    route.max_linear_speed *= episode.playback_rate;
    route.max_angular_speed *= episode.playback_rate;
    Ok(route)
}

/// Plans the replay of `episode` on `robot` as it stands now (`robot.world_from_base`) with
/// joints at `q_now`: model check, episode check, then the return-to-q0 move and the
/// re-derived motion relative to the current base pose.
pub fn plan_replay(
    episode: &Episode,
    robot: &PlacedRobot,
    q_now: &[f64],
) -> Result<ReplayPlan, EpisodeError> {
    if robot.model != episode.model {
        return Err(EpisodeError::ModelMismatch {
            episode: episode.model.to_string(),
            robot: robot.model.to_string(),
        });
    }
    if !finite_pose(&robot.world_from_base) {
        return Err(EpisodeError::NonFiniteBase);
    }
    check_episode(episode)?;
    match &episode.waypoints {
        EpisodeWaypoints::Tcp(_) => {
            let arm = ArmKinematics::for_model(&episode.model)?;
            let chain = arm.chain();
            let path = presolve_episode_arm(episode, &arm)?;
            let q_start = if q_now.is_empty() {
                &episode.q0[..]
            } else {
                q_now
            };
            chain
                .check(q_start)
                .map_err(|e| EpisodeError::InvalidStart(format!("current joints: {e}")))?;
            let to_q0 = joint_trajectory_to_start(
                chain.joint_names(),
                q_start,
                &episode.q0,
                chain.limits(),
                episode.playback_rate,
            )?;
            let world_tcp_samples = path
                .trajectory
                .points
                .iter()
                .map(|p| robot.world_from_base * chain.fk(&p.positions))
                .collect();
            Ok(ReplayPlan::Arm {
                to_q0,
                path,
                world_tcp_samples,
            })
        }
        EpisodeWaypoints::Floor(_) => Ok(ReplayPlan::Base {
            route: world_route(episode, &robot.world_from_base)?,
        }),
        EpisodeWaypoints::Hand { hand, targets } => Ok(ReplayPlan::Humanoid {
            hand: *hand,
            q0: episode.q0.clone(),
            world_hand_targets: targets
                .iter()
                .map(|&t| robot.world_from_base * Point3::from(t))
                .collect(),
        }),
    }
}
