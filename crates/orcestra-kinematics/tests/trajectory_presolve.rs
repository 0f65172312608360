// The offline IK pre-solve on the UR3 and KR 600: the joint trajectory reproduces the sampled
// spline, stays continuous and within limits, and typed errors name the waypoint at fault.

use std::f64::consts::FRAC_PI_2;

use nalgebra::{Point3, Vector3};
use orcestra_kinematics::ik::{ArmKinematics, IkOptions};
use orcestra_kinematics::presolve::{
    PresolveError, PresolveOptions, PresolvedPath, TcpWaypoint, joint_trajectory_to_start,
    presolve_arm_path,
};
use orcestra_kinematics::timing::{TimingLimits, limit_usage};
use orcestra_plan::RobotModel;

/// UR3 "home": elbow bent, wrist down, far from singularities.
const UR3_Q0: [f64; 6] = [0.0, -FRAC_PI_2, FRAC_PI_2, -FRAC_PI_2, -FRAC_PI_2, 0.0];

fn ur3() -> ArmKinematics {
    ArmKinematics::for_model(&RobotModel::Ur3).expect("ur3")
}

fn tight() -> PresolveOptions {
    PresolveOptions {
        ik: IkOptions {
            position_tolerance: 1e-8,
            rotation_tolerance: 1e-8,
            ..IkOptions::default()
        },
        ..PresolveOptions::default()
    }
}

/// Position-only waypoints offset from the start TCP position.
fn offsets(arm: &ArmKinematics, q0: &[f64], offsets: &[[f64; 3]]) -> Vec<TcpWaypoint> {
    let start = arm.chain().fk(q0).translation.vector;
    offsets
        .iter()
        .map(|o| TcpWaypoint::position(Point3::from(start + Vector3::new(o[0], o[1], o[2]))))
        .collect()
}

fn check_path(arm: &ArmKinematics, q0: &[f64], path: &PresolvedPath, options: &PresolveOptions) {
    let chain = arm.chain();
    let traj = &path.trajectory;
    assert_eq!(traj.joint_names, chain.joint_names());
    assert_eq!(traj.points.len(), path.base_from_tcp_samples.len());
    assert_eq!(traj.points.len(), path.arc_length.len());
    assert_eq!(traj.points[0].positions, q0);
    for (k, (p, target)) in traj
        .points
        .iter()
        .zip(&path.base_from_tcp_samples)
        .enumerate()
    {
        let tcp = chain.fk(&p.positions);
        let dp = (tcp.translation.vector - target.translation.vector).norm();
        let dr = tcp.rotation.angle_to(&target.rotation);
        assert!(dp < 1e-6 && dr < 1e-6, "sample {k}: {dp} m, {dr} rad");
        assert!(
            chain.within_limits(&p.positions),
            "sample {k} outside the limits"
        );
    }
    for w in traj.points.windows(2) {
        for (a, b) in w[0].positions.iter().zip(&w[1].positions) {
            assert!((b - a).abs() <= options.max_joint_step_rad);
        }
    }
    let limits = TimingLimits::from_joint_limits(chain.limits()).expect("limits");
    let usage = limit_usage(traj, &limits, options.playback_rate).expect("usage");
    assert!(
        usage.velocity <= 1.0 + 1e-9 && usage.acceleration <= 1.0 + 1e-9,
        "{usage:?}"
    );
    assert!((path.duration - traj.duration()).abs() < 1e-12);
    assert!((path.peak_joint_speed - usage.peak_joint_speed).abs() < 1e-12);
    // At most the requested spacing, increasing; each segment between taught waypoints is
    // sampled evenly on its own so the waypoints themselves are samples.
    for w in path.arc_length.windows(2) {
        let step = w[1] - w[0];
        assert!(
            step > 0.0 && step <= options.sample_spacing_m * (1.0 + 1e-9),
            "step {step}"
        );
    }
}

#[test]
fn ur3_presolve_follows_the_spline_within_limits() {
    let arm = ur3();
    let waypoints = offsets(
        &arm,
        &UR3_Q0,
        &[
            [0.08, 0.05, 0.0],
            [0.02, 0.12, 0.06],
            [-0.06, 0.08, -0.04],
            [-0.02, -0.04, 0.02],
        ],
    );
    let options = tight();
    let path = presolve_arm_path(&arm, &UR3_Q0, &waypoints, &options).expect("presolve");
    check_path(&arm, &UR3_Q0, &path, &options);
    assert!(path.trajectory.points.len() > 50);
    // The last sample is the last waypoint.
    let last = path.base_from_tcp_samples.last().expect("samples");
    assert!((last.translation.vector - waypoints[3].position.coords).norm() < 1e-9);
    // Position-only waypoints hold the start orientation.
    let start = arm.chain().fk(&UR3_Q0).rotation;
    assert!(
        path.base_from_tcp_samples
            .iter()
            .all(|p| p.rotation.angle_to(&start) < 1e-9)
    );

    // Half rate: the same samples, twice the time.
    let half_options = PresolveOptions {
        playback_rate: 0.5,
        ..tight()
    };
    let half = presolve_arm_path(&arm, &UR3_Q0, &waypoints, &half_options).expect("half");
    check_path(&arm, &UR3_Q0, &half, &half_options);
    let ratio = half.duration / path.duration;
    assert!(ratio >= 1.9 && (ratio - 2.0).abs() < 1e-9, "{ratio}");
    assert!((half.peak_joint_speed / path.peak_joint_speed - 0.5).abs() < 1e-9);
}

#[test]
fn ur3_full_pose_waypoints_are_followed() {
    let arm = ur3();
    let chain = arm.chain();
    let configs = [
        [0.2, -1.4, 1.4, -1.7, -1.5, 0.3],
        [0.35, -1.6, 1.7, -1.5, -1.7, 0.1],
    ];
    let waypoints: Vec<TcpWaypoint> = configs
        .iter()
        .map(|q| TcpWaypoint::pose(&chain.fk(q)))
        .collect();
    let options = tight();
    let path = presolve_arm_path(&arm, &UR3_Q0, &waypoints, &options).expect("presolve");
    check_path(&arm, &UR3_Q0, &path, &options);
    // The spacing shrinks where the taught orientations turn, bounding the rotation step.
    for w in path.base_from_tcp_samples.windows(2) {
        assert!(w[0].rotation.angle_to(&w[1].rotation) <= options.max_rotation_step_rad + 1e-9);
    }
    let last = path.trajectory.points.last().expect("points");
    let reached = chain.fk(&last.positions);
    let target = chain.fk(&configs[1]);
    assert!((reached.translation.vector - target.translation.vector).norm() < 1e-8);
    assert!(reached.rotation.angle_to(&target.rotation) < 1e-8);
}

#[test]
fn kr600_presolve_uses_the_vendor_acceleration_limits() {
    let arm = ArmKinematics::for_model(&RobotModel::Kr600Fortec).expect("kr600");
    let q0 = [0.0, -1.3, 1.4, 0.0, 0.9, 0.0];
    let waypoints = offsets(&arm, &q0, &[[0.2, 0.15, 0.0], [0.1, 0.3, -0.15]]);
    let options = PresolveOptions {
        sample_spacing_m: 0.01,
        ..tight()
    };
    let path = presolve_arm_path(&arm, &q0, &waypoints, &options).expect("presolve");
    check_path(&arm, &q0, &path, &options);
    let limits = TimingLimits::from_joint_limits(arm.chain().limits()).expect("limits");
    assert!(
        (limits.acceleration[3] - 0.615).abs() < 1e-12,
        "{:?}",
        limits.acceleration
    );
}

#[test]
fn unreachable_waypoint_is_reported_with_its_index() {
    let arm = ur3();
    let mut waypoints = offsets(
        &arm,
        &UR3_Q0,
        &[[0.05, 0.0, 0.0], [0.05, 0.05, 0.0], [0.0, 0.05, 0.0]],
    );
    waypoints[2].position = Point3::new(1.5, 0.0, 0.3);
    match presolve_arm_path(&arm, &UR3_Q0, &waypoints, &tight()) {
        Err(PresolveError::Unreachable { waypoint, distance }) => {
            assert_eq!(waypoint, 2);
            assert!(distance > 0.5, "{distance}");
        }
        other => panic!("expected Unreachable, got {other:?}"),
    }
}

#[test]
fn wrist_singularity_crossing_is_a_discontinuity_not_a_trajectory() {
    let arm = ur3();
    let chain = arm.chain();
    // Same arm pose, wrist 2 on either side of 0: the straight TCP path between them passes
    // the wrist singularity, where wrist 1 and 3 must turn by about π at once.
    let q0 = [0.3, -1.3, 1.5, -1.8, -0.25, 0.4];
    let q1 = [0.3, -1.3, 1.5, -1.8, 0.25, 0.4];
    let waypoints = [TcpWaypoint::pose(&chain.fk(&q1))];
    match presolve_arm_path(&arm, &q0, &waypoints, &tight()) {
        Err(PresolveError::Discontinuity {
            sample,
            joint,
            jump,
            waypoint_index,
        }) => {
            assert!(sample > 0 && jump > 0.2, "{sample} {joint} {jump}");
            assert_eq!(waypoint_index, 0);
        }
        other => panic!("expected Discontinuity, got {other:?}"),
    }
}

#[test]
fn bad_input_gives_typed_errors() {
    let arm = ur3();
    let waypoints = offsets(&arm, &UR3_Q0, &[[0.05, 0.0, 0.0], [0.05, 0.05, 0.0]]);
    for rate in [0.0, 1.2, f64::NAN] {
        let options = PresolveOptions {
            playback_rate: rate,
            ..tight()
        };
        assert!(matches!(
            presolve_arm_path(&arm, &UR3_Q0, &waypoints, &options),
            Err(PresolveError::InvalidRate(_))
        ));
    }
    assert!(matches!(
        presolve_arm_path(&arm, &UR3_Q0, &[], &tight()),
        Err(PresolveError::EmptyPath)
    ));
    let here = offsets(&arm, &UR3_Q0, &[[0.0, 0.0, 0.0]]);
    assert!(matches!(
        presolve_arm_path(&arm, &UR3_Q0, &here, &tight()),
        Err(PresolveError::EmptyPath)
    ));
    let mut nan = waypoints.clone();
    nan[1].position.z = f64::NAN;
    assert!(matches!(
        presolve_arm_path(&arm, &UR3_Q0, &nan, &tight()),
        Err(PresolveError::NonFinite { waypoint: 1 })
    ));
    assert!(matches!(
        presolve_arm_path(&arm, &UR3_Q0[..5], &waypoints, &tight()),
        Err(PresolveError::InvalidStart(_))
    ));
    let options = PresolveOptions {
        sample_spacing_m: -1.0,
        ..tight()
    };
    assert!(matches!(
        presolve_arm_path(&arm, &UR3_Q0, &waypoints, &options),
        Err(PresolveError::InvalidOption {
            name: "sample_spacing_m",
            ..
        })
    ));
    let mut outside = UR3_Q0;
    outside[2] = 3.5;
    assert!(matches!(
        presolve_arm_path(&arm, &outside, &waypoints, &tight()),
        Err(PresolveError::JointLimit {
            sample: 0,
            joint: 2,
            ..
        })
    ));
}

#[test]
fn return_to_start_is_a_rest_to_rest_move_within_limits() {
    let arm = ur3();
    let chain = arm.chain();
    let q_now = [0.5, -1.0, 1.2, -1.0, -1.2, 2.0];
    for rate in [1.0, 0.5] {
        let traj =
            joint_trajectory_to_start(chain.joint_names(), &q_now, &UR3_Q0, chain.limits(), rate)
                .expect("move");
        let (first, last) = (&traj.points[0], traj.points.last().expect("points"));
        assert_eq!(first.positions, q_now);
        assert_eq!(last.positions, UR3_Q0);
        assert!(
            first
                .velocities
                .iter()
                .chain(&last.velocities)
                .all(|v| *v == 0.0)
        );
        let limits = TimingLimits::from_joint_limits(chain.limits()).expect("limits");
        let usage = limit_usage(&traj, &limits, rate).expect("usage");
        assert!(usage.velocity <= 1.0 + 1e-9 && usage.acceleration <= 1.0 + 1e-9);
        assert!(usage.velocity.max(usage.acceleration) > 0.99);
        // Straight line in joint space.
        let mid = traj.positions_at(0.5 * traj.duration()).expect("mid");
        let t = (mid[0] - q_now[0]) / (UR3_Q0[0] - q_now[0]);
        for j in 0..6 {
            assert!((mid[j] - (q_now[j] + t * (UR3_Q0[j] - q_now[j]))).abs() < 1e-9);
        }
    }
    let still =
        joint_trajectory_to_start(chain.joint_names(), &UR3_Q0, &UR3_Q0, chain.limits(), 1.0)
            .expect("still");
    assert_eq!(still.points.len(), 1);
    assert_eq!(still.duration(), 0.0);
    assert!(
        joint_trajectory_to_start(
            chain.joint_names(),
            &UR3_Q0[..4],
            &UR3_Q0,
            chain.limits(),
            1.0
        )
        .is_err()
    );
}

#[test]
fn every_taught_waypoint_is_a_sample_of_the_path() {
    let arm = ur3();
    let waypoints = offsets(
        &arm,
        &UR3_Q0,
        &[[0.08, 0.05, 0.0], [0.02, 0.12, 0.06], [-0.06, 0.08, -0.04]],
    );
    let path = presolve_arm_path(&arm, &UR3_Q0, &waypoints, &tight()).expect("presolve");
    for (i, w) in waypoints.iter().enumerate() {
        let nearest = path
            .base_from_tcp_samples
            .iter()
            .map(|p| (p.translation.vector - w.position.coords).norm())
            .fold(f64::INFINITY, f64::min);
        assert!(
            nearest < 1e-9,
            "waypoint {i} is {nearest} m from the nearest sample"
        );
    }
}
