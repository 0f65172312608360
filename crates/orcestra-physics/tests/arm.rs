//! Arms on joint drives: reaching joint targets, tracking pre-solved Cartesian paths within
//! 1 mm at the TCP (at two base poses: the same joint motion), determinism, and bad input
//! (limits, NaN, unknown robot, base off every surface). Episodes and their replay are the
//! pipeline's (its `replay` tests): the twin only runs trajectories.
//! Run in release: `cargo test --release -p orcestra-physics`.

mod common;

use common::*;
use nalgebra::{Isometry3, Point3};
use orcestra_kinematics::ArmKinematics;
use orcestra_kinematics::presolve::{
    PresolveOptions, PresolvedPath, TcpWaypoint, presolve_arm_path,
};
use orcestra_physics::*;
use orcestra_plan::{JointTrajectory, JointTrajectoryPoint, RobotModel, Scene};

const H: f64 = std::f64::consts::FRAC_PI_2;
const UR3_Q0: [f64; 6] = [0.0, -H, H, -H, -H, 0.0];
const KR600_Q0: [f64; 6] = [0.0, -H, H, 0.0, 0.0, 0.0];

/// A UR3 on a table top at 0.75 m (or a KR 600 on the floor) at `world_from_base`.
fn arm_scene(model: &RobotModel, world_from_base: Isometry3<f64>, q: &[f64]) -> Scene {
    let mut scene = single_robot_scene(model.clone(), world_from_base, q.to_vec());
    if *model == RobotModel::Ur3 {
        let t = world_from_base.translation;
        scene.surfaces.push(table("bench", t.x, t.y, t.z));
    }
    scene
}

/// Pre-solves a TCP path through base-frame targets offset from the TCP at `q0` (what the
/// pipeline hands the twin for a taught path).
fn presolved_path(model: &RobotModel, q0: &[f64], offsets: &[[f64; 3]]) -> PresolvedPath {
    let arm = ArmKinematics::for_model(model).unwrap();
    let tcp0 = arm.chain().fk(q0);
    let waypoints: Vec<TcpWaypoint> = offsets
        .iter()
        .map(|o| {
            TcpWaypoint::position(Point3::from(
                tcp0.translation.vector + nalgebra::Vector3::from(*o),
            ))
        })
        .collect();
    let options = PresolveOptions {
        playback_rate: 0.5,
        ..PresolveOptions::default()
    };
    presolve_arm_path(&arm, q0, &waypoints, &options).unwrap()
}

fn ur3_path() -> PresolvedPath {
    presolved_path(
        &RobotModel::Ur3,
        &UR3_Q0,
        &[
            [0.08, 0.0, 0.0],
            [0.08, 0.1, -0.06],
            [-0.05, 0.12, -0.02],
            [0.0, 0.0, 0.0],
        ],
    )
}

/// A KR 600 start away from the wrist singularity (A5 = 0).
const KR600_Q_TEACH: [f64; 6] = [0.0, -1.3, 1.2, 0.3, 0.8, 0.2];

fn kr600_path() -> PresolvedPath {
    presolved_path(
        &RobotModel::Kr600Fortec,
        &KR600_Q_TEACH,
        &[
            [0.3, 0.0, 0.0],
            [0.3, 0.4, -0.3],
            [-0.2, 0.4, -0.1],
            [0.0, 0.0, 0.0],
        ],
    )
}

fn reach_joint_target(model: RobotModel, q0: &[f64], q1: &[f64]) {
    let base = pose(
        0.0,
        0.0,
        if model == RobotModel::Ur3 { 0.75 } else { 0.0 },
        0.3,
    );
    let mut world = TwinWorld::from_scene(&arm_scene(&model, base, q0)).unwrap();
    let traj = joint_move(&model, q0, q1, 0.5);
    let report = world.execute_joint_trajectory("robot", &traj).unwrap();
    assert!(report.outcome.is_completed(), "{:?}", report.outcome);
    assert!(report.clamped_targets.is_empty());
    let q = world.joint_positions("robot").unwrap();
    for (a, b) in q.iter().zip(q1) {
        assert!((a - b).abs() < 1e-3, "joint at {a}, target {b}");
    }
    let arm = ArmKinematics::for_model(&model).unwrap();
    let tcp_target = base * arm.chain().fk(q1);
    let tcp = world.tool_pose("robot").unwrap().unwrap();
    let miss = (tcp.translation.vector - tcp_target.translation.vector).norm();
    assert!(miss < 1e-3, "TCP {miss} m from the target");
    assert!(report.tracking.tcp_rms_m <= 1e-3, "{:?}", report.tracking);
    println!(
        "{model}: {}",
        serde_json::to_string(&report.tracking).unwrap()
    );
}

#[test]
fn ur3_reaches_a_joint_target() {
    reach_joint_target(RobotModel::Ur3, &UR3_Q0, &[1.2, -1.0, 1.0, -2.0, -1.2, 0.8]);
}

#[test]
fn kr600_reaches_a_joint_target() {
    reach_joint_target(
        RobotModel::Kr600Fortec,
        &KR600_Q0,
        &[1.0, -1.2, 1.0, 1.0, 0.8, 1.0],
    );
}

/// Runs a pre-solved path on an arm standing at `world_from_base` (starting at the path's
/// first point) and measures the simulated world TCP against the planned one at each
/// trajectory point's time: `(report, world TCP RMS, planned world TCP samples)`.
fn track_at(
    model: &RobotModel,
    path: &PresolvedPath,
    world_from_base: Isometry3<f64>,
) -> (ExecutionReport, f64, Vec<[f64; 3]>) {
    let q_start = &path.trajectory.points[0].positions;
    let mut world = TwinWorld::from_scene(&arm_scene(model, world_from_base, q_start)).unwrap();
    let dt = world.options().dt;
    let mut simulated = Vec::new();
    let mut record = |w: &TwinWorld| simulated.push(w.tool_pose("robot").unwrap().unwrap());
    let report = world
        .execute_joint_trajectory_with(
            "robot",
            &path.trajectory,
            &ExecutionOptions::default(),
            Some(&mut record),
        )
        .unwrap();
    let planned: Vec<Isometry3<f64>> = path
        .base_from_tcp_samples
        .iter()
        .map(|p| world_from_base * p)
        .collect();
    let (mut sq, mut n) = (0.0, 0usize);
    for (point, planned) in path.trajectory.points.iter().zip(&planned) {
        let step = (point.time_from_start / dt).round() as usize;
        if let Some(sim) = step.checked_sub(1).and_then(|s| simulated.get(s)) {
            sq += (sim.translation.vector - planned.translation.vector).norm_squared();
            n += 1;
        }
    }
    let rms = (sq / n.max(1) as f64).sqrt();
    let planned = planned
        .iter()
        .map(|p| p.translation.vector.into())
        .collect();
    (report, rms, planned)
}

fn assert_tracked(report: &ExecutionReport, world_tcp_rms_m: f64) {
    assert!(report.outcome.is_completed(), "{:?}", report.outcome);
    assert!(report.tracking.samples > 100);
    assert!(
        report.tracking.tcp_rms_m <= 1e-3,
        "TCP RMS {} m",
        report.tracking.tcp_rms_m
    );
    assert!(world_tcp_rms_m <= 1e-3, "world TCP RMS {world_tcp_rms_m} m");
}

#[test]
fn ur3_presolved_path_is_tracked_within_a_millimetre() {
    let (report, rms, _) = track_at(&RobotModel::Ur3, &ur3_path(), pose(0.0, 0.25, 0.75, 0.0));
    assert_tracked(&report, rms);
    println!(
        "UR3 path: {}",
        serde_json::to_string(&report.tracking).unwrap()
    );
}

#[test]
fn kr600_presolved_path_is_tracked_within_a_millimetre() {
    let path = kr600_path();
    let (report, rms, _) = track_at(&RobotModel::Kr600Fortec, &path, pose(3.0, 0.0, 0.0, 0.0));
    assert_tracked(&report, rms);
    println!(
        "KR 600 path: {}",
        serde_json::to_string(&report.tracking).unwrap()
    );
}

/// The same joint trajectory run at two base poses: the world TCP samples differ by exactly
/// the base transform, and the twin tracks both within 1 mm.
#[test]
fn the_same_trajectory_tracks_at_two_base_poses() {
    let first = pose(0.0, 0.25, 0.75, 0.0);
    let second = pose(1.5, -0.8, 0.9, 1.1);
    let path = ur3_path();
    let (a, rms_a, planned_a) = track_at(&RobotModel::Ur3, &path, first);
    let (b, rms_b, planned_b) = track_at(&RobotModel::Ur3, &path, second);
    assert_tracked(&a, rms_a);
    assert_tracked(&b, rms_b);
    let b_from_a = second * first.inverse();
    for (pa, pb) in planned_a.iter().zip(&planned_b) {
        let mapped = b_from_a * Point3::from(*pa);
        assert!((mapped - Point3::from(*pb)).norm() < 1e-9);
    }
    assert_eq!(a.tracking.samples, b.tracking.samples);
}

fn ur3_world() -> TwinWorld {
    TwinWorld::from_scene(&arm_scene(
        &RobotModel::Ur3,
        pose(0.0, 0.0, 0.75, 0.0),
        &UR3_Q0,
    ))
    .unwrap()
}

fn ur3_names() -> Vec<String> {
    [
        "shoulder_pan_joint",
        "shoulder_lift_joint",
        "elbow_joint",
        "wrist_1_joint",
        "wrist_2_joint",
        "wrist_3_joint",
    ]
    .map(String::from)
    .to_vec()
}

fn points(rows: &[(f64, [f64; 6])]) -> JointTrajectory {
    JointTrajectory {
        gripper_events: Vec::new(),
        joint_names: ur3_names(),
        points: rows
            .iter()
            .map(|(t, q)| JointTrajectoryPoint {
                time_from_start: *t,
                positions: q.to_vec(),
                velocities: vec![],
                accelerations: vec![],
            })
            .collect(),
    }
}

/// Targets beyond the elbow's ±π limit are clamped to it and listed, never silently.
#[test]
fn joint_targets_past_limits_are_clamped_and_reported() {
    let mut world = ur3_world();
    let mut past = UR3_Q0;
    past[2] = 3.4; // elbow limit is π
    let traj = points(&[(0.0, UR3_Q0), (3.0, past)]);
    let report = world.execute_joint_trajectory("robot", &traj).unwrap();
    assert!(report.outcome.is_completed(), "{:?}", report.outcome);
    assert_eq!(report.clamped_targets.len(), 1);
    let c = &report.clamped_targets[0];
    assert_eq!(c.joint, "elbow_joint");
    assert!((c.clamped_to - std::f64::consts::PI).abs() < 1e-12);
    assert!((c.max_excess - (3.4 - std::f64::consts::PI)).abs() < 1e-9);
    let q = world.joint_positions("robot").unwrap();
    assert!(q[2] <= std::f64::consts::PI + 1e-3);
    // The refusing policy aborts before moving.
    let options = ExecutionOptions {
        limit_policy: LimitPolicy::Abort,
        ..Default::default()
    };
    let report = world
        .execute_joint_trajectory_with("robot", &traj, &options, None)
        .unwrap();
    assert!(matches!(
        report.outcome,
        Outcome::Aborted {
            reason: AbortReason::JointLimit { .. }
        }
    ));
    assert_eq!(report.steps, 0);
}

#[test]
fn nan_in_a_trajectory_aborts_without_moving() {
    let mut world = ur3_world();
    let mut bad = UR3_Q0;
    bad[3] = f64::NAN;
    let before = world.joint_positions("robot").unwrap();
    let report = world
        .execute_joint_trajectory("robot", &points(&[(0.0, UR3_Q0), (1.0, bad)]))
        .unwrap();
    assert!(matches!(
        report.outcome,
        Outcome::Aborted {
            reason: AbortReason::NonFinite { .. }
        }
    ));
    assert_eq!(report.steps, 0);
    world.step_for(0.5);
    let after = world.joint_positions("robot").unwrap();
    for (a, b) in before.iter().zip(&after) {
        assert!((a - b).abs() < 1e-4);
    }
    // A trajectory naming a joint the robot lacks is an error, not an abort.
    let mut wrong = points(&[(0.0, UR3_Q0)]);
    wrong.joint_names[0] = "no_such_joint".into();
    assert!(matches!(
        world.execute_joint_trajectory("robot", &wrong),
        Err(PhysicsError::InvalidTrajectory { .. })
    ));
}

#[test]
fn a_trajectory_for_a_robot_not_in_the_scene_is_an_error() {
    let mut world = ur3_world();
    let err = world
        .execute_joint_trajectory("ur3_2", &ur3_path().trajectory)
        .unwrap_err();
    assert!(matches!(err, PhysicsError::UnknownRobot { .. }), "{err}");
}

#[test]
fn a_base_off_every_surface_is_an_error() {
    // A UR3 floating 0.4 m above the floor, no table under it.
    let scene = single_robot_scene(RobotModel::Ur3, pose(0.0, 0.0, 0.4, 0.0), UR3_Q0.to_vec());
    let err = TwinWorld::from_scene(&scene)
        .err()
        .expect("must be refused");
    assert!(matches!(err, PhysicsError::BaseOffSurface { .. }), "{err}");
    // Beyond the floor's extent.
    let scene = single_robot_scene(RobotModel::Kr600Fortec, pose(15.0, 0.0, 0.0, 0.0), vec![]);
    assert!(matches!(
        TwinWorld::from_scene(&scene),
        Err(PhysicsError::BaseOffSurface { .. })
    ));
}

/// Same inputs, same result: two executions in fresh worlds give identical reports.
#[test]
fn execution_is_deterministic() {
    let path = ur3_path();
    let (a, rms_a, _) = track_at(&RobotModel::Ur3, &path, pose(0.0, 0.25, 0.75, 0.0));
    let (b, rms_b, _) = track_at(&RobotModel::Ur3, &path, pose(0.0, 0.25, 0.75, 0.0));
    assert_eq!(
        serde_json::to_string(&a).unwrap(),
        serde_json::to_string(&b).unwrap()
    );
    assert_eq!(rms_a.to_bits(), rms_b.to_bits());
}

/// Lowering the arm into its own table stops at the first contact, naming link and table.
#[test]
fn a_collision_aborts_and_names_the_link() {
    let mut world = ur3_world();
    let down = [0.0, 0.3, 0.0, 0.0, 0.0, 0.0]; // the stretched arm tilted down into the top
    let traj = joint_move(&RobotModel::Ur3, &UR3_Q0, &down, 0.5);
    let report = world.execute_joint_trajectory("robot", &traj).unwrap();
    println!("{:?} after {} s", report.outcome, report.simulated_s);
    match &report.outcome {
        Outcome::Aborted {
            reason: AbortReason::Collision { link, with },
        } => {
            assert_eq!(with, "surface:bench");
            assert!(!link.is_empty());
        }
        other => panic!("expected a collision, got {other:?}"),
    }
    assert!(report.simulated_s < traj.duration());
    // It holds where it stopped.
    let stopped = world.joint_positions("robot").unwrap();
    world.step_for(0.5);
    let later = world.joint_positions("robot").unwrap();
    assert!(
        stopped
            .iter()
            .zip(&later)
            .all(|(a, b)| (a - b).abs() < 2e-3)
    );
}

/// A robot that already touches something when the world is built is reported.
#[test]
fn contacts_at_build_are_reported() {
    let mut scene = arm_scene(&RobotModel::Ur3, pose(0.0, 0.0, 0.75, 0.0), &UR3_Q0);
    assert!(TwinWorld::from_scene(&scene).unwrap().warnings().is_empty());
    let mut tcp = ArmKinematics::for_model(&RobotModel::Ur3)
        .unwrap()
        .chain()
        .fk(&UR3_Q0);
    tcp.translation.z += 0.75;
    scene.objects.push(orcestra_plan::LabelledObject {
        label: "crate".into(),
        aliases: vec![],
        colour: orcestra_plan::Colour {
            name: "brown".into(),
            rgb: [0.5, 0.3, 0.2],
        },
        shape: orcestra_plan::ObjectShape::Box {
            half_extents: [0.05, 0.05, 0.05],
        },
        world_from_object: Isometry3::translation(
            tcp.translation.x,
            tcp.translation.y,
            tcp.translation.z,
        ),
        grasp_point: None,
        category: None,
        mass: None,
    });
    let world = TwinWorld::from_scene(&scene).unwrap();
    println!("{:?}", world.warnings());
    assert!(world.warnings().iter().any(|w| w.contains("object:crate")));
}
