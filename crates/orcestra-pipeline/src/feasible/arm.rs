//! `feasible_e` for manipulators: reach, obstacles at the targets, the IK pre-solve of the
//! whole spline from the arm's current joints, and the arm swept along the trajectory.

use nalgebra::{Point3, UnitQuaternion};
use orcestra_kinematics::ik::ArmKinematics;
use orcestra_kinematics::presolve::{
    PresolveOptions, PresolvedPath, TcpWaypoint, presolve_arm_path,
};
use orcestra_kinematics::reach::reach_check;
use orcestra_plan::{ArmPath, JointTrajectory, PlacedRobot, RejectionReason, WorldTcpTarget};

use super::arm_plan::{
    ArmCollision, JointSpaceMotion, PLANNER_COARSE_STEP_RAD, PlanningOptions, joint_space_motion,
    joint_targets, move_to_configuration, tool_freedom, xyzw,
};
use super::arm_reasons::arm_presolve_reason;
use super::arm_start::{check_start_configuration, move_to_start, peak_speed};
use super::sweep;
pub use super::sweep::{floor_contact, lowest_point_z};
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
/// With a tool on the flange, every pose is the tool centre point's.
pub fn arm_of(model: &SceneModel, robot: &PlacedRobot) -> Result<ArmKinematics, RejectionReason> {
    let tool = orcestra_robot_model::ModelRegistry::shared()
        .tool_of(robot)
        .map_err(|e| RejectionReason::NoGripper {
            robot_id: robot.id.clone(),
            detail: e.to_string(),
        })?;
    let description = model.description(&robot.id);
    let result = match (description, tool) {
        (Some(d), Some(tool)) => {
            ArmKinematics::from_description_with_tool(&robot.model, d, &tool.flange_from_tcp, "tcp")
        }
        (Some(d), None) => ArmKinematics::from_description(&robot.model, d),
        (None, _) => ArmKinematics::for_model(&robot.model),
    };
    result.map_err(|e| RejectionReason::IkFailed {
        index: 0,
        detail: format!("no arm kinematics: {e}"),
    })
}

/// The motion an arm plan asks for, before it is swept: the move to the start configuration
/// (an episode's `q0`) and the path from there.
pub struct ArmMotion {
    /// The arm's kinematics.
    pub arm: ArmKinematics,
    /// Move to `q0`, when the plan starts there.
    pub to_start: Option<JointTrajectory>,
    /// Where the path starts.
    pub q_start: Vec<f64>,
    /// The path's joint trajectory (from `q_start`).
    pub trajectory: JointTrajectory,
    /// Arc length of the TCP at each trajectory point of a Cartesian path (its sweep is
    /// also spaced along the TCP path); `None` for joint-space paths.
    pub arc_length: Option<Vec<f64>>,
    /// How the path is driven.
    pub path: ArmPath,
    /// Why the path is not the one asked for, when it is not (a joint-space fallback, a
    /// joint-space approach to a taught path's first waypoint).
    pub path_note: Option<String>,
    /// The configuration at each target.
    pub target_joints: Vec<Vec<f64>>,
    /// The tool orientation at each target, base frame.
    pub base_target_orientations: Vec<UnitQuaternion<f64>>,
}

impl ArmMotion {
    /// The whole joint trajectory (move to start, then the path) and its peak joint speed.
    pub fn into_trajectory(self) -> (JointTrajectory, f64) {
        let path_peak = peak_speed(&self.trajectory);
        match self.to_start {
            None => (self.trajectory, path_peak),
            Some(to_start) => {
                let peak = path_peak.max(peak_speed(&to_start));
                (sweep::concatenate(to_start, self.trajectory), peak)
            }
        }
    }

    /// A Cartesian motion from a pre-solved TCP path.
    fn cartesian(
        arm: ArmKinematics,
        to_start: Option<JointTrajectory>,
        q_start: Vec<f64>,
        path: PresolvedPath,
        waypoints: &[TcpWaypoint],
    ) -> ArmMotion {
        let (target_joints, base_target_orientations) = waypoint_configurations(&path, waypoints);
        ArmMotion {
            arm,
            to_start,
            q_start,
            trajectory: path.trajectory,
            arc_length: Some(path.arc_length),
            path: ArmPath::Cartesian,
            path_note: None,
            target_joints,
            base_target_orientations,
        }
    }
}

/// The configuration and TCP orientation at each waypoint of a pre-solved path: the first
/// sample at or after the previous one that lies on the waypoint.
fn waypoint_configurations(
    path: &PresolvedPath,
    waypoints: &[TcpWaypoint],
) -> (Vec<Vec<f64>>, Vec<UnitQuaternion<f64>>) {
    let mut from = 0;
    let mut joints = Vec::with_capacity(waypoints.len());
    let mut orientations = Vec::with_capacity(waypoints.len());
    for w in waypoints {
        let k = (from..path.base_from_tcp_samples.len())
            .find(|&k| {
                (path.base_from_tcp_samples[k].translation.vector - w.position.coords).norm() < 1e-6
            })
            .unwrap_or(path.base_from_tcp_samples.len().saturating_sub(1));
        from = k;
        if let (Some(point), Some(pose)) = (
            path.trajectory.points.get(k),
            path.base_from_tcp_samples.get(k),
        ) {
            joints.push(point.positions.clone());
            orientations.push(pose.rotation);
        }
    }
    (joints, orientations)
}

/// One arm plan under check: the scene, the robot, its targets, where it starts and how.
struct ArmQuery<'a> {
    model: &'a SceneModel,
    robot: &'a PlacedRobot,
    world_targets: &'a [WorldTcpTarget],
    start_joints: Option<&'a [f64]>,
    playback_rate: f64,
    planning: &'a PlanningOptions,
}

/// Checks an arm plan; the preview on success.
pub fn check(
    model: &SceneModel,
    robot: &PlacedRobot,
    world_targets: &[WorldTcpTarget],
    start_joints: Option<&[f64]>,
    playback_rate: f64,
    arm_path: ArmPath,
    planning: &PlanningOptions,
) -> Result<Preview, Vec<RejectionReason>> {
    if super::grasping::has_gripper_actions(world_targets) {
        return super::grasping::check(
            model,
            robot,
            world_targets,
            start_joints,
            playback_rate,
            planning,
        );
    }
    let query = ArmQuery {
        model,
        robot,
        world_targets,
        start_joints,
        playback_rate,
        planning,
    };
    let motion = match arm_path {
        ArmPath::JointSpace => joint_space_swept(&query)?,
        ArmPath::Cartesian => cartesian_or_fallback(&query)?,
    };
    let chain = motion.arm.chain().clone();
    let (path, path_note) = (motion.path, motion.path_note.clone());
    let target_joints = motion.target_joints.clone();
    let world_target_orientations = motion
        .base_target_orientations
        .iter()
        .map(|q| xyzw(&(robot.world_from_base.rotation * q)))
        .collect();
    let path_start = motion
        .to_start
        .as_ref()
        .map_or(0, |t| t.points.len().saturating_sub(1));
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
        path_start,
        world_tcp_path,
        world_targets: world_targets.iter().map(|t| t.position).collect(),
        path,
        path_note,
        target_joints,
        world_target_orientations,
        world_target_actions: Vec::new(),
        grasps: Vec::new(),
    })
}

/// A taught Cartesian path: the TCP spline from the arm's branch; else, the same spline
/// from the first waypoint reached in joint space on another branch; else the joint-space
/// path through the same waypoints, labelled. Every candidate is swept; the reasons of the
/// spline and of the joint-space path when none holds.
fn cartesian_or_fallback(query: &ArmQuery<'_>) -> Result<ArmMotion, Vec<RejectionReason>> {
    let ArmQuery {
        model,
        robot,
        world_targets,
        start_joints,
        playback_rate,
        planning,
    } = *query;
    let cartesian_reasons = match motion(model, robot, world_targets, start_joints, playback_rate)
        .and_then(|m| sweep_motion(model, robot, &m).map(|()| m))
    {
        Ok(m) => return Ok(m),
        Err(reasons) => reasons,
    };
    // Targets the plan cannot have (outside reach, inside an obstacle): no fallback helps.
    if !planning.cartesian_fallback
        || cartesian_reasons.iter().any(|r| {
            matches!(
                r,
                RejectionReason::InsideObstacle { .. } | RejectionReason::NonFinite { .. }
            )
        })
    {
        return Err(cartesian_reasons);
    }
    if let Ok(m) = other_start_branch(query) {
        return Ok(m);
    }
    let first = cartesian_reasons
        .first()
        .map_or_else(String::new, ToString::to_string);
    match joint_space_swept(query) {
        Ok(mut m) => {
            m.path_note = Some(format!(
                "the taught TCP path is not feasible ({first}); this is the joint-space path through the same waypoints"
            ));
            Ok(m)
        }
        Err(joint_reasons) => {
            let mut reasons = cartesian_reasons;
            reasons.extend(joint_reasons.into_iter().filter(|r| r.to_string() != first));
            Err(reasons)
        }
    }
}

/// The taught spline from its first waypoint, reached in joint space on the IK branch (of
/// the first waypoint's taught or held orientation) with the shortest joint travel that
/// makes the whole path feasible.
fn other_start_branch(query: &ArmQuery<'_>) -> Result<ArmMotion, Vec<RejectionReason>> {
    let ArmQuery {
        model,
        robot,
        world_targets,
        playback_rate,
        planning,
        ..
    } = *query;
    let (arm, waypoints) = targets(model, robot, world_targets)?;
    if waypoints.len() < 2 {
        return Err(Vec::new()); // the joint-space path is the whole plan then
    }
    let (to_start, q_start) = start(query, &arm)?;
    let chain = arm.chain();
    let first = &waypoints[0];
    let orientation = first
        .orientation
        .unwrap_or_else(|| chain.fk(&q_start).rotation);
    let pose = nalgebra::Isometry3::from_parts(first.position.coords.into(), orientation);
    let mut branches = arm.branch_solutions(&pose, &q_start);
    if let Some(recorded) = world_targets[0].joints.as_ref() {
        branches.insert(0, recorded.clone());
    }
    branches.sort_by(|a, b| {
        sweep::largest_joint_step(&q_start, a).total_cmp(&sweep::largest_joint_step(&q_start, b))
    });
    let collision = ArmCollision::new(model, robot, chain, &q_start).map_err(|r| vec![r])?;
    let options = PresolveOptions {
        playback_rate,
        ..PresolveOptions::default()
    };
    let budget = PlanningOptions {
        budget: planning.budget / 4,
        ..planning.clone()
    };
    for q_branch in branches.iter().take(8) {
        if !chain.within_limits(q_branch) || !collision.is_free(q_branch) {
            continue;
        }
        let Ok(approach) = move_to_configuration(
            chain,
            &collision,
            &q_start,
            q_branch,
            &budget,
            playback_rate,
        ) else {
            continue;
        };
        let Ok(path) = presolve_arm_path(&arm, q_branch, &waypoints[1..], &options) else {
            continue;
        };
        let to_path = match &to_start {
            Some(t) => sweep::concatenate(t.clone(), approach),
            None => approach,
        };
        let mut m = ArmMotion::cartesian(
            arm.clone(),
            Some(to_path),
            q_branch.clone(),
            path,
            &waypoints[1..],
        );
        m.target_joints.insert(0, q_branch.clone());
        m.base_target_orientations.insert(0, orientation);
        m.path_note = Some(
            "waypoint 1 is approached in joint space on another IK branch; the taught TCP path runs from there".into(),
        );
        if sweep_motion(model, robot, &m).is_ok() {
            return Ok(m);
        }
    }
    Err(Vec::new())
}

/// The joint-space path through the plan's targets, swept: planned with the coarse check
/// step first, and again at the sweep's step when the sweep refuses the coarse plan.
fn joint_space_swept(query: &ArmQuery<'_>) -> Result<ArmMotion, Vec<RejectionReason>> {
    let ArmQuery { model, robot, .. } = *query;
    let plan = |step| joint_space(query, step);
    let coarse = plan(PLANNER_COARSE_STEP_RAD)?;
    match sweep_motion(model, robot, &coarse) {
        Ok(()) => Ok(coarse),
        Err(_) => {
            let fine = plan(SWEEP_JOINT_STEP_RAD)?;
            sweep_motion(model, robot, &fine)?;
            Ok(fine)
        }
    }
}

/// The plan's targets as a joint-space path (language plans, and the fallback of taught
/// paths), its segments checked every `check_step_rad`.
fn joint_space(
    query: &ArmQuery<'_>,
    check_step_rad: f64,
) -> Result<ArmMotion, Vec<RejectionReason>> {
    let ArmQuery {
        model,
        robot,
        world_targets,
        playback_rate,
        planning,
        ..
    } = *query;
    let (arm, waypoints) = targets(model, robot, world_targets)?;
    let (to_start, q_start) = start(query, &arm)?;
    let collision = ArmCollision::new(model, robot, arm.chain(), &q_start).map_err(|r| vec![r])?;
    let recorded: Vec<Option<Vec<f64>>> = world_targets.iter().map(|t| t.joints.clone()).collect();
    let targets = joint_targets(&waypoints, &recorded);
    let freedom = tool_freedom(robot, planning);
    let JointSpaceMotion { plan, trajectory } = joint_space_motion(
        &arm,
        &collision,
        &q_start,
        &targets,
        &freedom,
        planning,
        playback_rate,
        check_step_rad,
    )
    .map_err(|r| vec![r])?;
    Ok(ArmMotion {
        arm,
        to_start,
        q_start,
        trajectory,
        arc_length: None,
        path: ArmPath::JointSpace,
        path_note: None,
        target_joints: plan.target_joints,
        base_target_orientations: plan.target_orientations,
    })
}

/// The move to an episode's `q0` (planned around obstacles) and where the path starts.
fn start(
    query: &ArmQuery<'_>,
    arm: &ArmKinematics,
) -> Result<(Option<JointTrajectory>, Vec<f64>), Vec<RejectionReason>> {
    let ArmQuery {
        model,
        robot,
        start_joints,
        playback_rate,
        planning,
        ..
    } = *query;
    let q_current = model.current_joints(robot);
    let Some(q0) = start_joints else {
        return Ok((None, q_current));
    };
    let chain = arm.chain();
    check_start_configuration(chain, q0)?;
    let to_start = if sweep::largest_joint_step(&q_current, q0) == 0.0 {
        move_to_start(chain, &q_current, q0, playback_rate)?
    } else {
        let collision = ArmCollision::new(model, robot, chain, &q_current).map_err(|r| vec![r])?;
        move_to_configuration(chain, &collision, &q_current, q0, planning, playback_rate)
            .map_err(|r| vec![r])?
    };
    Ok((Some(to_start), q0.to_vec()))
}

/// The targets checked one by one (floor, reach, obstacles), in the base frame.
fn targets(
    model: &SceneModel,
    robot: &PlacedRobot,
    world_targets: &[WorldTcpTarget],
) -> Result<(ArmKinematics, Vec<TcpWaypoint>), Vec<RejectionReason>> {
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
    Ok((arm, waypoints))
}

/// The targets checked one by one (floor, reach, obstacles) and the taught TCP path through
/// them pre-solved from the arm's branch — everything of a Cartesian [`check`] but the sweep
/// and the fallbacks.
pub fn motion(
    model: &SceneModel,
    robot: &PlacedRobot,
    world_targets: &[WorldTcpTarget],
    start_joints: Option<&[f64]>,
    playback_rate: f64,
) -> Result<ArmMotion, Vec<RejectionReason>> {
    let (arm, waypoints) = targets(model, robot, world_targets)?;
    let q_current = model.current_joints(robot);
    let options = PresolveOptions {
        playback_rate,
        ..PresolveOptions::default()
    };
    let chain = arm.chain();
    // An episode replay moves to its q0 first (rest to rest), then follows the path from q0.
    let to_start = match start_joints {
        Some(q0) => {
            check_start_configuration(chain, q0)?;
            Some(move_to_start(chain, &q_current, q0, playback_rate)?)
        }
        None => None,
    };
    let q_start = start_joints.map_or_else(|| q_current.clone(), <[f64]>::to_vec);
    let base_from_world = robot.world_from_base.inverse();
    let path = presolve_arm_path(&arm, &q_start, &waypoints, &options).map_err(|e| {
        vec![arm_presolve_reason(
            &arm,
            &e,
            &base_from_world,
            world_targets,
        )]
    })?;
    Ok(ArmMotion::cartesian(
        arm, to_start, q_start, path, &waypoints,
    ))
}

/// Sweeps the arm along its motion against the scene, the floor and itself.
fn sweep_motion(
    model: &SceneModel,
    robot: &PlacedRobot,
    motion: &ArmMotion,
) -> Result<(), Vec<RejectionReason>> {
    let collision = ArmCollision::new(model, robot, motion.arm.chain(), &motion.q_start)
        .map_err(|r| vec![r])?;
    let sweep_at = |sample: usize, q: &[f64]| -> Result<(), Vec<RejectionReason>> {
        match collision.at(sample, q) {
            Some(reason) => Err(vec![reason]),
            None => Ok(()),
        }
    };
    if let Some(to_start) = &motion.to_start {
        sweep::for_each_due_sample(&to_start.points, None, SWEEP_JOINT_STEP_RAD, sweep_at)?;
    }
    // Checked every centimetre of TCP path, and wherever the joints moved on by a step (a
    // reorientation in place swings the elbow with little TCP travel).
    sweep::for_each_due_sample(
        &motion.trajectory.points,
        motion
            .arc_length
            .as_deref()
            .map(|arc| (arc, SWEEP_SPACING_M)),
        SWEEP_JOINT_STEP_RAD,
        sweep_at,
    )?;
    Ok(())
}
