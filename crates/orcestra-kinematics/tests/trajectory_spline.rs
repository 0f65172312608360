// Splines through taught waypoints: interpolation, arc-length sampling, C1 continuity,
// orientation keys, degenerate input.

use nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion, Vector3};
use orcestra_kinematics::spline::{FloorSpline, SplineError, TcpSpline, TcpWaypoint};

fn start_pose() -> Isometry3<f64> {
    Isometry3::from_parts(
        Translation3::new(0.30, -0.10, 0.25),
        UnitQuaternion::from_euler_angles(3.1, 0.1, -0.4),
    )
}

fn taught() -> Vec<TcpWaypoint> {
    [
        [0.32, 0.05, 0.30],
        [0.20, 0.22, 0.28],
        [0.05, 0.28, 0.35],
        [0.10, 0.30, 0.15],
    ]
    .iter()
    .map(|p| TcpWaypoint::position(Point3::new(p[0], p[1], p[2])))
    .collect()
}

#[test]
fn spline_passes_through_every_waypoint() {
    let spline = TcpSpline::new(&start_pose(), &taught()).expect("spline");
    let s = spline.curve().control_arc_length();
    assert_eq!(s.len(), 5);
    let start = start_pose().translation.vector;
    assert!((spline.pose_at(0.0).translation.vector - start).norm() < 1e-12);
    for (k, w) in taught().iter().enumerate() {
        let p = spline.pose_at(s[k + 1]).translation.vector;
        assert!((p - w.position.coords).norm() < 1e-9, "waypoint {k}: {p:?}");
    }
    assert!((spline.length() - s[4]).abs() < 1e-15);
}

#[test]
fn arc_length_samples_are_evenly_spaced() {
    let spline = TcpSpline::new(&start_pose(), &taught()).expect("spline");
    let spacing = 0.005;
    let samples = spline.sample_by_arc_length(spacing).expect("samples");
    let n = samples.len();
    let actual = spline.length() / (n - 1) as f64;
    assert!(actual <= spacing && actual > 0.95 * spacing);
    assert_eq!(samples[0].s, 0.0);
    assert_eq!(samples[n - 1].s, spline.length());
    for w in samples.windows(2) {
        let chord =
            (w[1].base_from_tcp.translation.vector - w[0].base_from_tcp.translation.vector).norm();
        assert!(
            (chord - actual).abs() < 0.02 * actual,
            "chord {chord} vs {actual}"
        );
        assert!((w[1].s - w[0].s - actual).abs() < 1e-12);
    }
    // The arc length itself: a fine polyline converges to it from below.
    let fine = spline.sample_count(20_001).expect("fine");
    let polyline: f64 = fine
        .windows(2)
        .map(|w| {
            (w[1].base_from_tcp.translation.vector - w[0].base_from_tcp.translation.vector).norm()
        })
        .sum();
    assert!(polyline <= spline.length() + 1e-12);
    assert!(
        spline.length() - polyline < 1e-7,
        "{} vs {polyline}",
        spline.length()
    );
    let counted = spline.sample_count(1000).expect("count");
    assert_eq!(counted.len(), 1000);
}

#[test]
fn tangent_direction_is_continuous_at_waypoints() {
    let spline = TcpSpline::new(&start_pose(), &taught()).expect("spline");
    let curve = spline.curve();
    let s = curve.control_arc_length();
    for (k, &sk) in s.iter().enumerate().take(s.len() - 1).skip(1) {
        let before = curve.tangent_at(sk - 1e-7);
        let after = curve.tangent_at(sk + 1e-7);
        let at = curve.tangent_at(sk);
        assert!(before.dot(&after) > 1.0 - 1e-9, "kink at waypoint {k}");
        assert!(at.dot(&after) > 1.0 - 1e-9);
        // Position is continuous too.
        let gap = (curve.position_at(sk + 1e-9) - curve.position_at(sk - 1e-9)).norm();
        assert!(gap < 3e-9);
    }
}

#[test]
fn one_waypoint_gives_the_straight_path_from_the_start_pose() {
    let goal = Point3::new(0.1, 0.3, 0.2);
    let spline = TcpSpline::new(&start_pose(), &[TcpWaypoint::position(goal)]).expect("spline");
    let start = Point3::from(start_pose().translation.vector);
    assert!((spline.length() - (goal - start).norm()).abs() < 1e-12);
    for sample in spline.sample_count(11).expect("samples") {
        let p = Point3::from(sample.base_from_tcp.translation.vector);
        let expected = start + (goal - start) * (sample.s / spline.length());
        assert!((p - expected).norm() < 1e-9);
        // Position-only: the start orientation is held.
        assert!(
            sample
                .base_from_tcp
                .rotation
                .angle_to(&start_pose().rotation)
                < 1e-12
        );
    }
}

#[test]
fn duplicates_are_dropped_and_nan_is_an_error() {
    let mut w = taught();
    w.insert(2, w[1]);
    w.insert(
        0,
        TcpWaypoint::position(Point3::from(start_pose().translation.vector)),
    );
    let spline = TcpSpline::new(&start_pose(), &w).expect("spline");
    assert_eq!(spline.curve().control_points().len(), 5);
    assert_eq!(
        spline.control_waypoints(),
        &[None, Some(1), Some(2), Some(4), Some(5)]
    );
    let reference = TcpSpline::new(&start_pose(), &taught()).expect("spline");
    assert!((spline.length() - reference.length()).abs() < 1e-12);

    let mut bad = taught();
    bad[2].position.y = f64::NAN;
    assert_eq!(
        TcpSpline::new(&start_pose(), &bad).err(),
        Some(SplineError::NonFinite { waypoint: 2 })
    );
    let same = [TcpWaypoint::position(Point3::from(
        start_pose().translation.vector,
    ))];
    assert_eq!(
        TcpSpline::new(&start_pose(), &same).err(),
        Some(SplineError::ZeroLength)
    );
    assert_eq!(
        TcpSpline::new(&start_pose(), &[]).err(),
        Some(SplineError::NoWaypoints)
    );
    let spline = TcpSpline::new(&start_pose(), &taught()).expect("spline");
    assert!(matches!(
        spline.sample_by_arc_length(0.0),
        Err(SplineError::InvalidSpacing(_))
    ));
    assert!(matches!(
        spline.sample_by_arc_length(f64::NAN),
        Err(SplineError::InvalidSpacing(_))
    ));
    assert!(matches!(
        spline.sample_by_arc_length(1e-12),
        Err(SplineError::TooManySamples { .. })
    ));
    assert_eq!(
        spline.sample_count(1).err(),
        Some(SplineError::InvalidCount(1))
    );
}

#[test]
fn orientation_is_interpolated_between_keyed_waypoints_and_held_after() {
    let mut w = taught();
    let keyed = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), 0.8) * start_pose().rotation;
    w[2].orientation = Some(keyed);
    let spline = TcpSpline::new(&start_pose(), &w).expect("spline");
    let s = spline.curve().control_arc_length();
    assert!(spline.orientation_at(0.0).angle_to(&start_pose().rotation) < 1e-12);
    assert!(spline.orientation_at(s[3]).angle_to(&keyed) < 1e-12);
    assert!(spline.orientation_at(s[4]).angle_to(&keyed) < 1e-12);
    assert!((spline.max_rotation_per_metre() - 0.8 / s[3]).abs() < 1e-9);
    // Halfway in arc length between the keys: half the rotation.
    let mid = spline.orientation_at(0.5 * s[3]);
    assert!((mid.angle_to(&start_pose().rotation) - 0.4).abs() < 1e-9);
    // Monotone, continuous rotation: no jumps between fine samples.
    let samples = spline.sample_by_arc_length(0.001).expect("samples");
    for pair in samples.windows(2) {
        assert!(
            pair[0]
                .base_from_tcp
                .rotation
                .angle_to(&pair[1].base_from_tcp.rotation)
                < 0.01
        );
    }
}

#[test]
fn floor_spline_runs_through_route_points_at_z_zero() {
    let points = [[0.0, 0.0], [2.0, 0.0], [2.0, 2.0], [0.0, 2.0]];
    let floor = FloorSpline::new(&points).expect("floor");
    let s = floor.curve().control_arc_length().to_vec();
    for (k, p) in points.iter().enumerate() {
        let q = floor.curve().position_at(s[k]);
        assert!((q.x - p[0]).abs() < 1e-9 && (q.y - p[1]).abs() < 1e-9 && q.z == 0.0);
    }
    let samples = floor.sample_by_arc_length(0.05).expect("samples");
    assert!(
        samples[0].heading.abs() < 1e-9,
        "leaves along the first chord"
    );
    let last = samples.last().expect("last");
    assert!(
        last.heading.cos() < -1.0 + 1e-12,
        "arrives along the last chord (−x)"
    );
    assert!(matches!(
        FloorSpline::new(&[[0.0, f64::INFINITY]]),
        Err(SplineError::NonFinite { waypoint: 0 })
    ));
}
