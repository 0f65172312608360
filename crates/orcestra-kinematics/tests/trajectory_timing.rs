// Time parameterisation: velocity and acceleration limits hold by finite differences of the
// positions over the times, at ρ = 1 and ρ = 0.5; rate scaling; rest at both ends; defaults.

use orcestra_kinematics::timing::{
    DEFAULT_ACCELERATION_PER_VELOCITY, JointPath, TimingError, TimingLimits, limit_usage,
    time_parameterize,
};
use orcestra_plan::JointTrajectory;
use orcestra_robot_model::JointLimits;

fn names(n: usize) -> Vec<String> {
    (0..n).map(|j| format!("joint_{j}")).collect()
}

fn limits() -> TimingLimits {
    TimingLimits {
        velocity: vec![1.0, 1.5, 2.0],
        acceleration: vec![2.0, 1.0, 4.0],
    }
}

/// A smooth 3-joint path with a reversal of joint 1 and varying speed along the samples.
fn smooth_path(n: usize) -> JointPath {
    let rows: Vec<Vec<f64>> = (0..n)
        .map(|i| {
            let s = i as f64 / (n - 1) as f64;
            vec![
                1.5 * s,
                0.8 * (3.0 * s).sin(),
                0.3 * (7.0 * s).cos() + s * s,
            ]
        })
        .collect();
    JointPath::from_rows(&rows).expect("rows")
}

/// A polyline with a sharp corner: joint 0 moves, then joint 1.
fn corner_path() -> JointPath {
    let mut rows = Vec::new();
    for i in 0..=100 {
        rows.push(vec![i as f64 * 0.01, 0.0, 0.0]);
    }
    for i in 1..=100 {
        rows.push(vec![1.0, i as f64 * 0.01, 0.0]);
    }
    JointPath::from_rows(&rows).expect("rows")
}

/// Independent finite-difference check: largest ratios of |v| to ρ·v_max and |a| to
/// ρ²·a_max, the path starting and ending at rest.
fn fd_ratios(traj: &JointTrajectory, limits: &TimingLimits, rate: f64) -> (f64, f64) {
    let p = &traj.points;
    let n = p.len();
    let dof = limits.velocity.len();
    let (mut rv, mut ra) = (0.0f64, 0.0f64);
    let dt: Vec<f64> = p
        .windows(2)
        .map(|w| w[1].time_from_start - w[0].time_from_start)
        .collect();
    assert!(
        dt.iter().all(|h| *h > 0.0 && h.is_finite()),
        "times must increase"
    );
    for j in 0..dof {
        let v: Vec<f64> = (0..n - 1)
            .map(|i| (p[i + 1].positions[j] - p[i].positions[j]) / dt[i])
            .collect();
        for vi in &v {
            rv = rv.max(vi.abs() / (rate * limits.velocity[j]));
        }
        let amax = rate * rate * limits.acceleration[j];
        ra = ra.max((v[0] / (0.5 * dt[0])).abs() / amax);
        ra = ra.max((v[n - 2] / (0.5 * dt[n - 2])).abs() / amax);
        for i in 1..n - 1 {
            let a = (v[i] - v[i - 1]) / (0.5 * (dt[i] + dt[i - 1]));
            ra = ra.max(a.abs() / amax);
        }
    }
    (rv, ra)
}

fn check(path: &JointPath, rate: f64) -> JointTrajectory {
    let traj = time_parameterize(&names(3), path, &limits(), rate).expect("timed");
    assert_eq!(traj.points.len(), path.len());
    let (rv, ra) = fd_ratios(&traj, &limits(), rate);
    assert!(rv <= 1.0 + 1e-9, "velocity ratio {rv} at rate {rate}");
    assert!(ra <= 1.0 + 1e-9, "acceleration ratio {ra} at rate {rate}");
    // Near time-optimal: some limit is actually used.
    assert!(rv.max(ra) > 0.9, "too slow: {rv} {ra}");
    let usage = limit_usage(&traj, &limits(), rate).expect("usage");
    assert!((usage.velocity - rv).abs() < 1e-9 && (usage.acceleration - ra).abs() < 1e-9);
    // Rest at both ends; reported values match the finite differences' bounds.
    let (first, last) = (&traj.points[0], &traj.points[path.len() - 1]);
    assert!(
        first
            .velocities
            .iter()
            .chain(&last.velocities)
            .all(|v| *v == 0.0)
    );
    assert_eq!(first.time_from_start, 0.0);
    for p in &traj.points {
        for j in 0..3 {
            assert!(p.velocities[j].abs() <= rate * limits().velocity[j] * (1.0 + 1e-9));
            assert!(
                p.accelerations[j].abs() <= rate * rate * limits().acceleration[j] * (1.0 + 1e-9)
            );
        }
    }
    for (i, p) in traj.points.iter().enumerate() {
        assert_eq!(p.positions.as_slice(), path.row(i));
    }
    traj
}

#[test]
fn smooth_path_respects_limits_at_full_and_half_rate() {
    let path = smooth_path(400);
    let full = check(&path, 1.0);
    let half = check(&path, 0.5);
    // ρ scales time by 1/ρ exactly.
    let ratio = half.duration() / full.duration();
    assert!(ratio >= 1.9 && (ratio - 2.0).abs() < 1e-9, "ratio {ratio}");
}

#[test]
fn corner_path_respects_limits_and_slows_at_the_corner() {
    let path = corner_path();
    let traj = check(&path, 1.0);
    check(&path, 0.5);
    // At the corner sample the speed must be low: the direction change is instantaneous.
    let corner = &traj.points[100];
    let speed: f64 = corner.velocities.iter().map(|v| v * v).sum::<f64>().sqrt();
    let cruise = traj.points[50].velocities[0].abs();
    assert!(speed < 0.3 * cruise, "corner {speed} vs cruise {cruise}");
}

#[test]
fn long_straight_move_reaches_the_velocity_limit() {
    let rows: Vec<Vec<f64>> = (0..=1000)
        .map(|i| vec![i as f64 * 0.01, 0.0, i as f64 * 0.005])
        .collect();
    let path = JointPath::from_rows(&rows).expect("rows");
    let traj = check(&path, 1.0);
    let (rv, _) = fd_ratios(&traj, &limits(), 1.0);
    assert!(rv > 0.999, "cruises at the limit: {rv}");
    // Trapezoid: 10 rad at 1 rad/s with 2 rad/s² takes 10 + 0.5 s.
    assert!((traj.duration() - 10.5).abs() < 0.05, "{}", traj.duration());
}

#[test]
fn tiny_paths_and_bad_input() {
    let one = JointPath::from_rows(&[vec![0.1, 0.2, 0.3]]).expect("rows");
    let traj = time_parameterize(&names(3), &one, &limits(), 1.0).expect("one");
    assert_eq!(traj.points.len(), 1);
    assert_eq!(traj.duration(), 0.0);
    let two = JointPath::from_rows(&[vec![0.0, 0.0, 0.0], vec![0.2, 0.0, -0.1]]).expect("rows");
    let traj = check(&two, 1.0);
    assert!(traj.duration() > 0.0);
    let three = JointPath::from_rows(&[vec![0.0; 3], vec![0.1, 0.0, 0.0], vec![0.2, 0.05, 0.0]])
        .expect("rows");
    check(&three, 1.0);

    let path = smooth_path(10);
    for rate in [0.0, -0.5, 1.5, f64::NAN] {
        assert!(matches!(
            time_parameterize(&names(3), &path, &limits(), rate),
            Err(TimingError::InvalidRate(_))
        ));
    }
    let repeated = JointPath::from_rows(&[vec![0.0; 3], vec![0.0; 3]]).expect("rows");
    assert_eq!(
        time_parameterize(&names(3), &repeated, &limits(), 1.0).err(),
        Some(TimingError::RepeatedSample { sample: 0 })
    );
    let nan = JointPath::from_rows(&[vec![0.0; 3], vec![f64::NAN, 0.0, 0.0]]).expect("rows");
    assert_eq!(
        time_parameterize(&names(3), &nan, &limits(), 1.0).err(),
        Some(TimingError::NonFinite { sample: 1 })
    );
    assert!(JointPath::from_rows(&[vec![0.0; 3], vec![0.0; 2]]).is_err());
    assert!(matches!(
        time_parameterize(&names(2), &path, &limits(), 1.0),
        Err(TimingError::WrongNameCount { .. })
    ));
    assert_eq!(
        time_parameterize(&names(3), &JointPath::with_capacity(3, 0), &limits(), 1.0).err(),
        Some(TimingError::EmptyPath)
    );
}

#[test]
fn missing_acceleration_limits_get_the_documented_default() {
    let joint = |velocity, acceleration| JointLimits {
        lower: -3.0,
        upper: 3.0,
        velocity,
        effort: 10.0,
        acceleration,
    };
    let limits = TimingLimits::from_joint_limits(&[joint(3.0, None), joint(1.3, Some(1.24))])
        .expect("limits");
    assert_eq!(limits.velocity, vec![3.0, 1.3]);
    assert_eq!(
        limits.acceleration,
        vec![DEFAULT_ACCELERATION_PER_VELOCITY * 3.0, 1.24]
    );
    assert_eq!(DEFAULT_ACCELERATION_PER_VELOCITY, 2.0);
    assert_eq!(
        TimingLimits::from_joint_limits(&[joint(f64::INFINITY, None)]).err(),
        Some(TimingError::MissingVelocityLimit { joint: 0 })
    );
    assert!(matches!(
        TimingLimits::from_joint_limits(&[joint(1.0, Some(-1.0))]),
        Err(TimingError::InvalidAccelerationLimit { joint: 0, .. })
    ));
}
