//! `feasible_e` for the humanoid: every hand target reached by the arm's IK (position only,
//! from the torso), the reach executed as joint-space moves between those solutions, the
//! arm swept against the scene, and balance — the whole-body centre of mass projected on the
//! floor inside the feet's support polygon with a margin — at every target.

use nalgebra::Point3;
use orcestra_kinematics::humanoid::{G1_ARM_BASE_LINK, g1_arm_from_description, g1_arm_indices};
use orcestra_kinematics::ik::{IkOptions, IkTarget};
use orcestra_kinematics::presolve::joint_trajectory_to_start;
use orcestra_kinematics::reach::reach_check;
use orcestra_plan::{Hand, JointTrajectory, PlacedRobot, RejectionReason};
use orcestra_robot_model::RobotDescription;

use super::sweep::{self, SweepSpec};
use crate::preview::Preview;
use crate::scene_model::SceneModel;

/// The ready pose the hand passes through before reaching, in the torso frame: forward of
/// the shoulder, to its side, and up, m.
pub const READY_FORWARD_M: f64 = 0.25;
/// Sideways offset of the ready pose (towards the reaching hand's side), m: in front of the
/// shoulder, so that the elbow hangs clear of the torso (nearer the middle, the arm's IK
/// tucks the elbow into the chest).
pub const READY_SIDE_M: f64 = 0.15;
/// Height of the ready pose above the torso frame, m.
pub const READY_UP_M: f64 = 0.25;

/// Random restarts of the humanoid's position solves: the 7-DoF arm is solved numerically
/// offline, with a budget counted in restarts (reproducible whatever the machine's load);
/// the wall-clock timeout is only a safety net far above what the restarts take.
pub const REACH_RESTARTS: usize = 100;

/// IK settings of the humanoid's reach.
fn humanoid_ik_options() -> IkOptions {
    IkOptions {
        timeout: std::time::Duration::from_millis(500),
        max_restarts: REACH_RESTARTS,
        ..IkOptions::default()
    }
}

/// Random restarts of the held-orientation attempt: it is a refinement (the position-only
/// solve follows when it fails), so it gets a small, fixed budget — counted, not timed, so
/// the outcome does not depend on how busy the machine is.
pub const HELD_ORIENTATION_RESTARTS: usize = 4;

/// How far past a joint limit the current configuration may be (the twin's tracking), rad.
pub const START_LIMIT_SLACK: f64 = 0.05;

/// How far above each hand target the reach passes first, m.
pub const PRE_REACH_RISE_M: f64 = 0.1;

/// Smallest distance of the projected centre of mass inside the support polygon, m.
pub const REQUIRED_BALANCE_MARGIN_M: f64 = 0.02;

/// The motion a humanoid reach asks for, before it is swept.
pub struct HumanoidMotion {
    /// The joint trajectory over all joints (only the arm's change).
    pub trajectory: JointTrajectory,
    /// The links that move with the hand.
    pub arm_links: Vec<usize>,
    /// Smallest balance margin at the targets, m.
    pub min_balance_margin_m: f64,
}

/// Checks a humanoid reach; the preview on success.
pub fn check(
    model: &SceneModel,
    robot: &PlacedRobot,
    hand: Hand,
    world_targets: &[[f64; 3]],
    playback_rate: f64,
) -> Result<Preview, Vec<RejectionReason>> {
    let HumanoidMotion {
        trajectory,
        arm_links,
        min_balance_margin_m,
    } = motion(model, robot, hand, world_targets, playback_rate)?;
    let fail = |detail: String| vec![RejectionReason::IkFailed { index: 0, detail }];
    let description = model.description(&robot.id).ok_or_else(|| {
        vec![RejectionReason::NotPlaced {
            robot_id: robot.id.clone(),
        }]
    })?;
    let arm = g1_arm_from_description(description, hand).map_err(|e| fail(e.to_string()))?;
    let chain = arm.chain();
    let q_full = model.current_joints(robot);
    let root = description.links[description.root_link].name.clone();
    // Sweep the arm's links against the scene, the floor and the rest of the body.
    let spec = SweepSpec {
        self_pairs: arm_self_pairs(description, &q_full, &arm_links),
        moving_links: arm_links,
    };
    let hand_link = description
        .link_id(chain.tip_link())
        .map_err(|e| fail(e.to_string()))?;
    let mut world_hand_path = Vec::with_capacity(trajectory.points.len());
    let mut last_checked: Option<&[f64]> = None;
    for (sample, point) in trajectory.points.iter().enumerate() {
        let poses = model
            .world_link_poses(robot, &root, &point.positions)
            .map_err(|e| fail(e.to_string()))?;
        let h = poses[hand_link].translation.vector;
        world_hand_path.push([h.x, h.y, h.z]);
        // Checked wherever the joints moved on by a step since the last check, and at the end.
        let due = sample + 1 == trajectory.points.len()
            || last_checked.is_none_or(|q| {
                sweep::largest_joint_step(q, &point.positions) >= super::arm::SWEEP_JOINT_STEP_RAD
            });
        if due {
            last_checked = Some(&point.positions);
            if let Some(reason) =
                sweep::check_configuration(model, robot, description, &poses, &spec, sample)
            {
                return Err(vec![reason]);
            }
            let floor = &model.scene().floor;
            if let Some(link) =
                super::arm::floor_contact(description, &poses, &spec.moving_links, floor)
            {
                return Err(vec![RejectionReason::Collision {
                    sample,
                    link: description.links[link].name.clone(),
                    with: "floor".into(),
                }]);
            }
        }
    }
    Ok(Preview::Humanoid {
        robot_id: robot.id.clone(),
        hand,
        duration_s: trajectory.duration(),
        joint_trajectory: trajectory,
        world_hand_path,
        world_targets: world_targets.to_vec(),
        min_balance_margin_m,
    })
}

/// The hand targets checked (own body, reach, IK, balance) and the joint-space reach through
/// them — everything of [`check`] but the sweep.
pub fn motion(
    model: &SceneModel,
    robot: &PlacedRobot,
    hand: Hand,
    world_targets: &[[f64; 3]],
    playback_rate: f64,
) -> Result<HumanoidMotion, Vec<RejectionReason>> {
    let description = model.description(&robot.id).ok_or_else(|| {
        vec![RejectionReason::NotPlaced {
            robot_id: robot.id.clone(),
        }]
    })?;
    let fail = |detail: String| vec![RejectionReason::IkFailed { index: 0, detail }];
    let arm = g1_arm_from_description(description, hand).map_err(|e| fail(e.to_string()))?;
    let chain = arm.chain();
    let indices = g1_arm_indices(hand);
    let q_full = model.current_joints(robot);
    description
        .check_joint_vector(&q_full)
        .map_err(|e| fail(e.to_string()))?;
    // The robot must stand within its limits to start from there (a little past is the
    // twin's tracking; far past is a broken snapshot).
    for (&j, &value) in description.movable_joints.iter().zip(&q_full) {
        let limits = &description.joints[j].limits;
        if value < limits.lower - START_LIMIT_SLACK || value > limits.upper + START_LIMIT_SLACK {
            return Err(vec![RejectionReason::JointLimit {
                joint: description.joints[j].name.clone(),
                value,
                lower: limits.lower,
                upper: limits.upper,
            }]);
        }
    }
    let root = description.links[description.root_link].name.clone();
    let world_poses = model
        .world_link_poses(robot, &root, &q_full)
        .map_err(|e| fail(e.to_string()))?;
    let torso = description
        .link_id(G1_ARM_BASE_LINK)
        .map_err(|e| fail(e.to_string()))?;
    let torso_from_world = world_poses[torso].inverse();

    // IK for every target, each seeded from the previous solution. The hand first goes to a
    // ready pose in front of the shoulder (the way a person lifts a hand before reaching), so
    // the joint-space moves do not sweep the hand up through the table it reaches over.
    let mut reasons = Vec::new();
    let mut configurations = vec![q_full.clone()];
    let mut seed: Vec<f64> = indices.iter().map(|&i| q_full[i]).collect();
    let side = if hand == Hand::Left { 1.0 } else { -1.0 };
    let ready = Point3::new(READY_FORWARD_M, side * READY_SIDE_M, READY_UP_M);
    let mut torso_from_palm_rotation = None;
    if let Ok(q_arm) = arm.solve(&IkTarget::Position(ready), &seed, &humanoid_ik_options()) {
        let mut q = q_full.clone();
        for (&i, &v) in indices.iter().zip(&q_arm) {
            q[i] = v;
        }
        torso_from_palm_rotation = Some(chain.fk(&q_arm).rotation);
        seed = q_arm;
        configurations.push(q);
    }
    // The hand keeps the ready pose's orientation through the reach where the arm allows
    // (position only otherwise), so it arrives palm-first instead of dangling into the target.
    let solve = |point: Point3<f64>, seed: &[f64]| {
        torso_from_palm_rotation
            .and_then(|rotation| {
                let pose = nalgebra::Isometry3::from_parts(point.coords.into(), rotation);
                let options = IkOptions {
                    max_restarts: HELD_ORIENTATION_RESTARTS,
                    ..humanoid_ik_options()
                };
                arm.solve(&IkTarget::Pose(pose), seed, &options).ok()
            })
            .map_or_else(
                || arm.solve(&IkTarget::Position(point), seed, &humanoid_ik_options()),
                Ok,
            )
    };
    // The links that move with the hand (the arm below its first joint).
    let arm_links: Vec<usize> = sweep::links_below_first_movable(description)
        .into_iter()
        .filter(|&l| is_below_any(description, l, &chain.joint_names()[..1]))
        .collect();
    let mut target_configurations = Vec::new();
    for (index, target) in world_targets.iter().enumerate() {
        let torso_target = torso_from_world * Point3::from(*target);
        // Come down onto each target from above, like the arms' approach offsets.
        let above =
            torso_from_world * Point3::new(target[0], target[1], target[2] + PRE_REACH_RISE_M);
        if let Ok(q_arm) = solve(above, &seed) {
            let mut q = q_full.clone();
            for (&i, &v) in indices.iter().zip(&q_arm) {
                q[i] = v;
            }
            seed = q_arm;
            configurations.push(q);
        }
        if let Some(obstacle) = inside_own_body(model, robot, description, &arm_links, target) {
            reasons.push(RejectionReason::InsideObstacle { index, obstacle });
            continue;
        }
        let reach = reach_check(&arm, &torso_target);
        if !reach.reachable {
            reasons.push(RejectionReason::Unreachable {
                index,
                distance: reach.distance_outside,
            });
            continue;
        }
        match solve(torso_target, &seed) {
            Ok(q_arm) => {
                let mut q = q_full.clone();
                for (&i, &v) in indices.iter().zip(&q_arm) {
                    q[i] = v;
                }
                seed = q_arm;
                target_configurations.push((index, configurations.len()));
                configurations.push(q);
            }
            Err(e) => reasons.push(RejectionReason::IkFailed {
                index,
                detail: e.to_string(),
            }),
        }
    }
    if !reasons.is_empty() {
        return Err(reasons);
    }

    // Balance at every target configuration.
    let mut min_margin = f64::INFINITY;
    for &(index, c) in &target_configurations {
        let margin = balance_margin(model, robot, description, &configurations[c]).map_err(fail)?;
        min_margin = min_margin.min(margin);
        if margin < REQUIRED_BALANCE_MARGIN_M {
            reasons.push(RejectionReason::Unbalanced {
                index,
                margin: REQUIRED_BALANCE_MARGIN_M - margin,
            });
        }
    }
    if !reasons.is_empty() {
        return Err(reasons);
    }

    // Joint-space moves between the solutions over all joints (only the arm's change).
    let names: Vec<String> = description
        .movable_joint_names()
        .iter()
        .map(|s| s.to_string())
        .collect();
    let limits = description.movable_joint_limits();
    let mut trajectory = JointTrajectory {
        gripper_events: Vec::new(),
        joint_names: names.clone(),
        points: Vec::new(),
    };
    for pair in configurations.windows(2) {
        let segment = joint_trajectory_to_start(&names, &pair[0], &pair[1], &limits, playback_rate)
            .map_err(|e| fail(e.to_string()))?;
        trajectory = sweep::concatenate(trajectory, segment);
    }

    Ok(HumanoidMotion {
        trajectory,
        arm_links,
        min_balance_margin_m: min_margin,
    })
}

/// Pairs of an arm link and a link of the rest of the body that may be checked against
/// each other (the twin has no self-collision: a hand inside its own torso is validation's
/// to refuse). Pairs overlapping at the start and adjacent bodies are left out as in
/// [`sweep::self_collision_pairs`].
fn arm_self_pairs(
    description: &RobotDescription,
    q_start: &[f64],
    arm_links: &[usize],
) -> Vec<(usize, usize)> {
    let all: Vec<usize> = (0..description.links.len())
        .filter(|&l| !description.links[l].collisions.is_empty())
        .collect();
    sweep::self_collision_pairs(description, q_start, &all)
        .into_iter()
        .filter(|(a, b)| arm_links.contains(a) != arm_links.contains(b))
        .filter(|&(a, b)| {
            joints_between(description, a, b).is_none_or(|n| n > SELF_PAIR_MIN_JOINTS)
                && joints_between(description, b, a).is_none_or(|n| n > SELF_PAIR_MIN_JOINTS)
        })
        .collect()
}

/// Own-link pairs this close along the chain (movable joints between them) are not checked:
/// the shoulder's primitive shapes sit against the torso by design (as a real shoulder
/// does), and only the hand, forearm and elbow can reach into the body.
pub const SELF_PAIR_MIN_JOINTS: usize = 3;

/// Movable joints from `link` up to its ancestor `ancestor`; `None` when it is not one.
fn joints_between(
    description: &RobotDescription,
    mut link: usize,
    ancestor: usize,
) -> Option<usize> {
    let mut count = 0;
    while link != ancestor {
        let j = description.links[link].parent_joint?;
        if description.joints[j].kind.is_movable() {
            count += 1;
        }
        link = description.joints[j].parent_link;
    }
    Some(count)
}

/// The own link (other than the reaching arm's) a world target lies inside, as the
/// obstacle's name: a hand target inside the torso is refused before any IK.
fn inside_own_body(
    model: &SceneModel,
    robot: &PlacedRobot,
    description: &RobotDescription,
    arm_links: &[usize],
    world_target: &[f64; 3],
) -> Option<String> {
    let arm_names: Vec<&str> = arm_links
        .iter()
        .map(|&l| description.links[l].name.as_str())
        .collect();
    let point = Point3::from(*world_target);
    // Only the robot's own links that do not move with the hand are looked at: the scene's
    // obstacles are the sweep's (a target on a table top is fine).
    let (tag, _) = model.colliders().deepest_containing(&point, |tag| {
        !matches!(tag, orcestra_grounding::ColliderTag::Robot { id, link }
            if id == &robot.id && !arm_names.contains(&link.as_str()))
    })?;
    match tag {
        orcestra_grounding::ColliderTag::Robot { link, .. } => Some(format!("own link {link}")),
        _ => None,
    }
}

/// Whether `link` hangs below the joint named `joint_names[0]` (the arm's first joint).
fn is_below_any(description: &RobotDescription, mut link: usize, joint_names: &[String]) -> bool {
    while let Some(j) = description.links[link].parent_joint {
        if joint_names.iter().any(|n| n == &description.joints[j].name) {
            return true;
        }
        link = description.joints[j].parent_link;
    }
    false
}

/// Signed distance of the projected whole-body centre of mass inside the support polygon
/// of the feet (positive inside), m: the kinematics' balance model
/// ([`orcestra_kinematics::balance()`]), the one the twin checks too.
pub fn balance_margin(
    model: &SceneModel,
    robot: &PlacedRobot,
    description: &RobotDescription,
    q: &[f64],
) -> Result<f64, String> {
    let root = description.links[description.root_link].name.clone();
    let poses = model
        .world_link_poses(robot, &root, q)
        .map_err(|e| e.to_string())?;
    orcestra_kinematics::balance(description, description.collision_model(), &poses)
        .map(|b| b.margin_m)
        .map_err(|e| e.to_string())
}
