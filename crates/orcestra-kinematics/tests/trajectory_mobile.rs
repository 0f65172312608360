// The mobile base: skid-steer kinematics, route validation, go-to-goal preview.

use orcestra_kinematics::mobile::{
    DEFAULT_GOAL_TOLERANCE_M, GoToGoal, RouteError, SkidSteer, base_route, preview_route,
    route_length, validate_route,
};
use orcestra_plan::BaseRoute;

#[test]
fn skid_steer_round_trip() {
    let base = SkidSteer::scout_v2();
    assert_eq!(base.track_width, 0.58306);
    assert_eq!(base.wheel_radius, 0.16459);
    for (v, w) in [(1.0, 0.0), (0.0, 0.5), (-0.4, 0.3), (1.5, -0.785)] {
        let (l, r) = base.wheel_speeds_from_twist(v, w);
        let (v2, w2) = base.twist_from_wheel_speeds(l, r);
        assert!((v - v2).abs() < 1e-12 && (w - w2).abs() < 1e-12);
    }
    // Straight: both wheels at v / r; pure turn left: right forward, left backward.
    let (l, r) = base.wheel_speeds_from_twist(1.0, 0.0);
    assert!((l - 1.0 / 0.16459).abs() < 1e-12 && (l - r).abs() < 1e-12);
    let (l, r) = base.wheel_speeds_from_twist(0.0, 1.0);
    assert!(l < 0.0 && r > 0.0 && (l + r).abs() < 1e-12);
    assert!((r * 0.16459 - 0.5 * 0.58306).abs() < 1e-12);
}

#[test]
fn clamping_keeps_the_turn_curvature() {
    let base = SkidSteer::scout_v2();
    let (v, w) = base.clamp_twist(3.0, 1.0);
    assert!(v <= 1.5 + 1e-12 && w.abs() <= 0.785 + 1e-12);
    assert!((w / v - 1.0 / 3.0).abs() < 1e-12);
    let (v, w) = base.clamp_twist(0.5, -2.0);
    assert!((w + 0.785).abs() < 1e-12 && (w / v + 4.0).abs() < 1e-12);
    assert_eq!(base.clamp_twist(0.3, 0.2), (0.3, 0.2));
    assert_eq!(base.clamp_twist(f64::NAN, 0.2), (0.0, 0.0));
}

#[test]
fn routes_are_validated() {
    let base = SkidSteer::scout_v2();
    let route = base_route(&[[1.0, 0.0], [1.0, 1.0]], &base).expect("route");
    assert_eq!(route.goal_tolerance, DEFAULT_GOAL_TOLERANCE_M);
    assert_eq!(route.max_linear_speed, 1.5);
    assert!((route_length(&route) - 1.0).abs() < 1e-12);
    assert_eq!(base_route(&[], &base).err(), Some(RouteError::Empty));
    assert_eq!(
        base_route(&[[0.0, 0.0], [f64::NAN, 1.0]], &base).err(),
        Some(RouteError::NonFinite { index: 1 })
    );
    assert_eq!(
        base_route(&[[0.0, 0.0], [1.0, 1.0], [1.0, 1.0]], &base).err(),
        Some(RouteError::Duplicate { index: 2 })
    );
    // A closed loop back to the first point is fine.
    assert!(base_route(&[[0.0, 0.0], [1.0, 0.0], [0.0, 0.0]], &base).is_ok());
    let bad = BaseRoute {
        max_linear_speed: 0.0,
        ..route.clone()
    };
    assert!(matches!(
        validate_route(&bad),
        Err(RouteError::InvalidLimits { .. })
    ));
    let bad = BaseRoute {
        goal_tolerance: f64::NAN,
        ..route.clone()
    };
    assert!(matches!(
        validate_route(&bad),
        Err(RouteError::InvalidTolerance(_))
    ));
    assert!(matches!(
        preview_route((0.0, 0.0, 0.0), &route, 0.0),
        Err(RouteError::InvalidTimeStep(_))
    ));
    assert_eq!(
        preview_route((f64::NAN, 0.0, 0.0), &route, 0.02).err(),
        Some(RouteError::NonFiniteStart)
    );
}

#[test]
fn go_to_goal_preview_drives_a_square_within_limits() {
    let base = SkidSteer::scout_v2();
    let square = [[2.0, 0.0], [2.0, 2.0], [0.0, 2.0], [0.0, 0.0]];
    let route = base_route(&square, &base).expect("route");
    let preview = preview_route((0.0, 0.0, 0.0), &route, 0.02).expect("preview");
    assert!(preview.reached);
    let last = preview.samples.last().expect("samples");
    assert!(
        (last.x - 0.0).hypot(last.y - 0.0) < 0.05,
        "ends at {last:?}"
    );
    // Visits every corner within the tolerance, in order.
    let mut next = 0;
    for s in &preview.samples {
        if next < square.len()
            && (s.x - square[next][0]).hypot(s.y - square[next][1]) < 0.05 + 0.02 * 1.5
        {
            next += 1;
        }
    }
    assert_eq!(next, square.len());
    for w in preview.samples.windows(2) {
        let s = &w[0];
        assert!(s.v >= 0.0 && s.v <= 1.5 + 1e-12 && s.omega.abs() <= 0.785 + 1e-12);
        let step = (w[1].x - s.x).hypot(w[1].y - s.y);
        assert!(step <= 1.5 * 0.02 + 1e-9);
        assert!((w[1].t - s.t - 0.02).abs() < 1e-12);
    }
    // 8 m at up to 1.5 m/s with four turns: a sensible duration.
    assert!(last.t > 8.0 / 1.5 && last.t < 40.0, "{}", last.t);
    // Deterministic.
    assert_eq!(
        preview_route((0.0, 0.0, 0.0), &route, 0.02).expect("again"),
        preview
    );
}

#[test]
fn go_to_goal_returns_none_once_the_last_point_is_reached() {
    let route = base_route(&[[1.0, 0.0]], &SkidSteer::scout_v2()).expect("route");
    let mut controller = GoToGoal::new(&route).expect("controller");
    assert_eq!(controller.target_index(), Some(0));
    let (v, w) = controller.command((0.0, 0.0, 0.0)).expect("drives");
    assert!(v > 0.0 && w.abs() < 1e-12);
    // Target behind: turn in place, no reversing.
    let (v, w) = controller.command((2.0, 0.0, 0.0)).expect("turns");
    assert!(v == 0.0 && w.abs() > 0.0);
    assert_eq!(controller.command((0.97, 0.01, 1.0)), None);
    assert!(controller.is_done());
    assert_eq!(controller.command((5.0, 5.0, 0.0)), None);
}
