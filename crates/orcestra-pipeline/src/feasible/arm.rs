//! `feasible_e` for manipulators: reach, obstacles at the targets, the IK pre-solve of the
//! whole spline from the arm's current joints, and the arm swept along the trajectory.

use nalgebra::Point3;
use orcestra_kinematics::ik::ArmKinematics;
use orcestra_kinematics::presolve::{
    PresolveError, PresolveOptions, TcpWaypoint, joint_trajectory_to_start, presolve_arm_path,
};
use orcestra_kinematics::reach::reach_check;
use orcestra_plan::{Floor, JointTrajectory, PlacedRobot, RejectionReason, WorldTcpTarget};
use orcestra_robot_model::{Geometry, LinkId, RobotDescription};

use super::sweep::{self, SweepSpec};
use crate::preview::Preview;
use crate::scene_model::SceneModel;

/// Depth beyond which a target point counts as inside an obstacle, m (a target on an
/// object's top face is fine; one 2 cm inside a table is not).
pub const INSIDE_OBSTACLE_DEPTH_M: f64 = 0.01;

/// Spacing of the swept collision checks along the TCP path, m.
pub const SWEEP_SPACING_M: f64 = 0.01;
/// Largest joint motion between two sweep checks, rad.
pub const SWEEP_JOINT_STEP_RAD: f64 = 0.01;

/// Clearance a moving link keeps above the floor, m: the twin aborts on any contact, and
/// its drives track to some 0.1 mm, so touching the floor in the plan is a contact there.
pub const FLOOR_CLEARANCE_M: f64 = 0.001;

/// The arm of a placed robot: built-in closed form or the URDF's chain.
pub fn arm_of(model: &SceneModel, robot: &PlacedRobot) -> Result<ArmKinematics, RejectionReason> {
    let description = model.description(&robot.id);
    let result = match description {
        Some(d) => ArmKinematics::from_description(&robot.model, d),
        None => ArmKinematics::for_model(&robot.model),
    };
    result.map_err(|e| RejectionReason::IkFailed {
        index: 0,
        detail: format!("no arm kinematics: {e}"),
    })
}

/// The motion an arm plan asks for, before it is swept: the move to the start configuration
/// (an episode's `q0`) and the pre-solved path from there.
pub struct ArmMotion {
    /// The arm's kinematics.
    pub arm: ArmKinematics,
    /// Rest-to-rest move to `q0`, when the plan starts there.
    pub to_start: Option<JointTrajectory>,
    /// Where the path starts.
    pub q_start: Vec<f64>,
    /// The pre-solved TCP path.
    pub path: orcestra_kinematics::presolve::PresolvedPath,
}

impl ArmMotion {
    /// The whole joint trajectory (move to start, then the path) and its peak joint speed.
    pub fn into_trajectory(self) -> (JointTrajectory, f64) {
        match self.to_start {
            None => (self.path.trajectory, self.path.peak_joint_speed),
            Some(to_start) => {
                let peak = self.path.peak_joint_speed.max(peak_speed(&to_start));
                (sweep::concatenate(to_start, self.path.trajectory), peak)
            }
        }
    }
}

/// Checks an arm plan; the preview on success.
pub fn check(
    model: &SceneModel,
    robot: &PlacedRobot,
    world_targets: &[WorldTcpTarget],
    start_joints: Option<&[f64]>,
    playback_rate: f64,
) -> Result<Preview, Vec<RejectionReason>> {
    let motion = motion(model, robot, world_targets, start_joints, playback_rate)?;
    sweep_motion(model, robot, &motion)?;
    let chain = motion.arm.chain().clone();
    let (joint_trajectory, peak_joint_speed) = motion.into_trajectory();
    let world_tcp_path = joint_trajectory
        .points
        .iter()
        .map(|p| {
            let t = (robot.world_from_base * chain.fk(&p.positions))
                .translation
                .vector;
            [t.x, t.y, t.z]
        })
        .collect();
    Ok(Preview::Arm {
        robot_id: robot.id.clone(),
        duration_s: joint_trajectory.duration(),
        peak_joint_speed_rad_s: peak_joint_speed,
        joint_trajectory,
        world_tcp_path,
        world_targets: world_targets.iter().map(|t| t.position).collect(),
    })
}

/// The targets checked one by one (floor, reach, obstacles) and the motion through them
/// pre-solved — everything of [`check`] but the sweep.
pub fn motion(
    model: &SceneModel,
    robot: &PlacedRobot,
    world_targets: &[WorldTcpTarget],
    start_joints: Option<&[f64]>,
    playback_rate: f64,
) -> Result<ArmMotion, Vec<RejectionReason>> {
    let arm = arm_of(model, robot).map_err(|r| vec![r])?;
    let base_from_world = robot.world_from_base.inverse();
    let mut reasons = Vec::new();
    let mut waypoints = Vec::with_capacity(world_targets.len());
    for (index, target) in world_targets.iter().enumerate() {
        let world = Point3::from(target.position);
        let base = base_from_world * world;
        let floor = &model.scene().floor;
        if world.z < floor.height && floor.contains_xy(world.x, world.y) {
            reasons.push(RejectionReason::InsideObstacle {
                index,
                obstacle: "floor".into(),
            });
        }
        let reach = reach_check(&arm, &base);
        if !reach.reachable {
            reasons.push(RejectionReason::Unreachable {
                index,
                distance: reach.distance_outside,
            });
        }
        if let Some((tag, depth)) = model.colliders().deepest_containing(&world, |tag| {
            matches!(tag, orcestra_grounding::ColliderTag::Robot { id, .. } if id == &robot.id)
        }) && depth > INSIDE_OBSTACLE_DEPTH_M
        {
            reasons.push(RejectionReason::InsideObstacle {
                index,
                obstacle: sweep::tag_text(&tag),
            });
        }
        waypoints.push(TcpWaypoint {
            position: base,
            orientation: target.orientation.map(|[x, y, z, w]| {
                let world_q =
                    nalgebra::UnitQuaternion::new_normalize(nalgebra::Quaternion::new(w, x, y, z));
                base_from_world.rotation * world_q
            }),
        });
    }
    if !reasons.is_empty() {
        return Err(reasons);
    }

    let q_current = model.current_joints(robot);
    let options = PresolveOptions {
        playback_rate,
        ..PresolveOptions::default()
    };
    let chain = arm.chain();
    // An episode replay moves to its q0 first (rest to rest), then follows the path from q0.
    let to_start = match start_joints {
        Some(q0) => Some(move_to_start(chain, &q_current, q0, playback_rate)?),
        None => None,
    };
    let q_start = start_joints.map_or_else(|| q_current.clone(), <[f64]>::to_vec);
    let path = presolve_arm_path(&arm, &q_start, &waypoints, &options).map_err(|e| {
        vec![arm_presolve_reason(
            &arm,
            &e,
            &base_from_world,
            world_targets,
        )]
    })?;
    Ok(ArmMotion {
        arm,
        to_start,
        q_start,
        path,
    })
}

/// Sweeps the arm along its motion against the scene, the floor and itself.
fn sweep_motion(
    model: &SceneModel,
    robot: &PlacedRobot,
    motion: &ArmMotion,
) -> Result<(), Vec<RejectionReason>> {
    let chain = motion.arm.chain();
    let (q_start, to_start, path) = (&motion.q_start, &motion.to_start, &motion.path);
    // Sweep the arm along the trajectory against the scene and itself.
    let description = model.description(&robot.id).ok_or_else(|| {
        vec![RejectionReason::NotPlaced {
            robot_id: robot.id.clone(),
        }]
    })?;
    if description.dof() != chain.dof() {
        return Err(vec![RejectionReason::IkFailed {
            index: 0,
            detail: format!(
                "the arm chain has {} joints but the robot {}: cannot sweep it",
                chain.dof(),
                description.dof()
            ),
        }]);
    }
    let moving = sweep::links_below_first_movable(description);
    let spec = SweepSpec {
        self_pairs: sweep::self_collision_pairs(description, q_start, &moving),
        moving_links: moving,
    };
    let sweep_at = |sample: usize, q: &[f64]| -> Result<(), Vec<RejectionReason>> {
        let poses = model
            .world_link_poses(robot, chain.base_link(), q)
            .map_err(|e| {
                vec![RejectionReason::IkFailed {
                    index: 0,
                    detail: e.to_string(),
                }]
            })?;
        if let Some(reason) =
            sweep::check_configuration(model, robot, description, &poses, &spec, sample)
        {
            return Err(vec![reason]);
        }
        match floor_contact(
            description,
            &poses,
            &spec.moving_links,
            &model.scene().floor,
        ) {
            Some(link) => Err(vec![RejectionReason::Collision {
                sample,
                link: description.links[link].name.clone(),
                with: "floor".into(),
            }]),
            None => Ok(()),
        }
    };
    if let Some(to_start) = &to_start {
        sweep::for_each_due_sample(&to_start.points, None, SWEEP_JOINT_STEP_RAD, sweep_at)?;
    }
    // Checked every centimetre of TCP path, and wherever the joints moved on by a step (a
    // reorientation in place swings the elbow with little TCP travel).
    sweep::for_each_due_sample(
        &path.trajectory.points,
        Some((&path.arc_length, SWEEP_SPACING_M)),
        SWEEP_JOINT_STEP_RAD,
        sweep_at,
    )?;

    Ok(())
}

/// A pre-solve failure as a reason. An unreachable waypoint says how far outside the
/// workspace its position is (position-only IK, in mm on screen); a waypoint whose position
/// is reachable but not with the orientation the path holds is an IK failure saying so — never
/// "outside by 0 mm".
fn arm_presolve_reason(
    arm: &ArmKinematics,
    e: &PresolveError,
    base_from_world: &nalgebra::Isometry3<f64>,
    world_targets: &[WorldTcpTarget],
) -> RejectionReason {
    let chain = arm.chain();
    if let PresolveError::Unreachable { waypoint, .. }
    | PresolveError::WaypointUnsolvable { waypoint, .. } = e
        && let Some(target) = world_targets.get(*waypoint)
    {
        let base = base_from_world * Point3::from(target.position);
        let reach = reach_check(arm, &base);
        if !reach.reachable {
            return RejectionReason::Unreachable {
                index: *waypoint,
                distance: reach.distance_outside,
            };
        }
        return RejectionReason::IkFailed {
            index: *waypoint,
            detail: format!(
                "its position is within reach, but not with the tool orientation the path holds ({e})"
            ),
        };
    }
    presolve_reason(e, chain.joint_names(), chain.limits())
}

/// The first of `links` whose collision shapes come within [`FLOOR_CLEARANCE_M`] of the
/// floor (or below it) over the floor's area, at world link poses `world_from_links`. The
/// floor is the twin's slab: a link past its edge falls free, and meets nothing.
pub fn floor_contact(
    description: &RobotDescription,
    world_from_links: &[nalgebra::Isometry3<f64>],
    links: &[LinkId],
    floor: &Floor,
) -> Option<LinkId> {
    links.iter().copied().find(|&link| {
        description.links[link].collisions.iter().any(|shape| {
            let world_from_shape = world_from_links[link] * shape.link_from_shape;
            let centre = world_from_shape.translation.vector;
            lowest_point_z(&shape.geometry, &world_from_shape)
                .is_some_and(|z| z < floor.height + FLOOR_CLEARANCE_M)
                && floor.contains_xy(centre.x, centre.y)
        })
    })
}

/// Exact lowest world z of a primitive shape (its support point along −z); `None` for
/// meshes, which the collision model's hulls answer.
pub fn lowest_point_z(
    geometry: &Geometry,
    world_from_shape: &nalgebra::Isometry3<f64>,
) -> Option<f64> {
    let axes = world_from_shape.rotation.to_rotation_matrix();
    let m = axes.matrix();
    // z components of the shape's own x, y, z axes in the world.
    let (ax, ay, az) = (m[(2, 0)], m[(2, 1)], m[(2, 2)]);
    let centre_z = world_from_shape.translation.z;
    let drop = match geometry {
        Geometry::Box { half_extents } => {
            ax.abs() * half_extents.x + ay.abs() * half_extents.y + az.abs() * half_extents.z
        }
        Geometry::Sphere { radius } => *radius,
        // Axis along the shape's z: the rim's lowest point and the axis's end.
        Geometry::Cylinder { radius, length } => {
            az.abs() * length / 2.0 + radius * (1.0 - az * az).max(0.0).sqrt()
        }
        Geometry::Capsule { radius, length } => az.abs() * length / 2.0 + radius,
        Geometry::Mesh { .. } => return None,
    };
    Some(centre_z - drop)
}

/// The rest-to-rest move from the arm's current joints to `q0`, refused when `q0` does not
/// fit the arm or lies outside its limits.
fn move_to_start(
    chain: &orcestra_kinematics::Chain,
    q_current: &[f64],
    q0: &[f64],
    playback_rate: f64,
) -> Result<JointTrajectory, Vec<RejectionReason>> {
    let names = chain.joint_names();
    if q0.len() != chain.dof() {
        return Err(vec![RejectionReason::IkFailed {
            index: 0,
            detail: format!(
                "the start configuration has {} joints, the arm {}",
                q0.len(),
                chain.dof()
            ),
        }]);
    }
    for ((name, limits), &value) in names.iter().zip(chain.limits()).zip(q0) {
        if !value.is_finite() || !limits.contains(value) {
            return Err(vec![RejectionReason::JointLimit {
                joint: name.clone(),
                value,
                lower: limits.lower,
                upper: limits.upper,
            }]);
        }
    }
    joint_trajectory_to_start(names, q_current, q0, chain.limits(), playback_rate).map_err(|e| {
        vec![RejectionReason::IkFailed {
            index: 0,
            detail: format!("the move to the start configuration: {e}"),
        }]
    })
}

/// Largest joint speed of a trajectory, rad/s.
fn peak_speed(t: &JointTrajectory) -> f64 {
    t.points
        .iter()
        .flat_map(|p| p.velocities.iter().map(|v| v.abs()))
        .fold(0.0, f64::max)
}

/// Maps a pre-solve failure to the validation report's reasons.
pub fn presolve_reason(
    e: &PresolveError,
    joint_names: &[String],
    limits: &[orcestra_robot_model::JointLimits],
) -> RejectionReason {
    let name = |j: usize| {
        joint_names
            .get(j)
            .cloned()
            .unwrap_or_else(|| format!("joint {j}"))
    };
    match e {
        PresolveError::Unreachable { waypoint, distance } => RejectionReason::Unreachable {
            index: *waypoint,
            distance: *distance,
        },
        PresolveError::WaypointUnsolvable { waypoint, source } => RejectionReason::IkFailed {
            index: *waypoint,
            detail: source.to_string(),
        },
        PresolveError::IkFailed {
            waypoint_index,
            sample,
            source,
        } => RejectionReason::IkFailed {
            index: *waypoint_index,
            detail: format!("at path sample {sample}: {source}"),
        },
        PresolveError::Discontinuity {
            sample,
            joint,
            jump,
            ..
        } => RejectionReason::Discontinuity {
            sample: *sample,
            joint: name(*joint),
            jump: *jump,
        },
        PresolveError::JointLimit { joint, value, .. } => {
            let l = limits.get(*joint);
            RejectionReason::JointLimit {
                joint: name(*joint),
                value: *value,
                lower: l.map_or(0.0, |l| l.lower),
                upper: l.map_or(0.0, |l| l.upper),
            }
        }
        PresolveError::NonFinite { waypoint } => RejectionReason::NonFinite { index: *waypoint },
        PresolveError::EmptyPath => RejectionReason::EmptyPlan,
        other => RejectionReason::IkFailed {
            index: 0,
            detail: other.to_string(),
        },
    }
}
