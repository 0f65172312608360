//! The mobile base: skid-steer kinematics of the AgileX Scout V2, floor routes, and the
//! go-to-goal controller whose kinematic (unicycle) preview the operator sees before the
//! physics twin drives the same route with the same control law.
//!
//! Frames: world z up; the base pose on the floor is `(x, y, yaw)` = `world_from_base`
//! restricted to the plane, yaw about +z, x forward (REP-103). Twist `(v, ω)`: forward speed
//! m/s and yaw rate rad/s (positive turns left). Wheel speeds rad/s, positive drives forward.

use std::f64::consts::PI;

use orcestra_plan::BaseRoute;
use thiserror::Error;

/// Default distance at which a route point counts as reached, m.
pub const DEFAULT_GOAL_TOLERANCE_M: f64 = 0.05;
/// Most samples one route preview holds (the time cap ends it earlier for sane time steps).
pub const MAX_PREVIEW_SAMPLES: usize = 1_000_000;
/// Consecutive route points closer than this are duplicates, m.
pub const ROUTE_DUPLICATE_TOLERANCE_M: f64 = 1e-6;

/// Skid-steer geometry and limits. The model is the ideal differential drive on the track
/// width (no slip); real skid-steer turning slips, which an effective track width larger than
/// the geometric one can stand for.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SkidSteer {
    /// Distance between left and right wheel centres, m.
    pub track_width: f64,
    /// Wheel radius, m.
    pub wheel_radius: f64,
    /// Distance between front and rear axles, m (not used by the ideal model).
    pub wheelbase: f64,
    /// Forward speed limit, m/s.
    pub max_linear_speed: f64,
    /// Yaw rate limit, rad/s.
    pub max_angular_speed: f64,
}

impl SkidSteer {
    /// AgileX Scout V2 (from its URDF and datasheet).
    pub const fn scout_v2() -> Self {
        Self {
            track_width: 0.58306,
            wheel_radius: 0.16459,
            wheelbase: 0.498,
            max_linear_speed: 1.5,
            max_angular_speed: 0.785,
        }
    }

    /// Wheel speeds `(left, right)` in rad/s for a twist `(v, ω)`.
    pub fn wheel_speeds_from_twist(&self, v: f64, omega: f64) -> (f64, f64) {
        let half = 0.5 * self.track_width * omega;
        (
            (v - half) / self.wheel_radius,
            (v + half) / self.wheel_radius,
        )
    }

    /// Twist `(v, ω)` from wheel speeds `(left, right)` in rad/s.
    pub fn twist_from_wheel_speeds(&self, left: f64, right: f64) -> (f64, f64) {
        let (vl, vr) = (left * self.wheel_radius, right * self.wheel_radius);
        (0.5 * (vl + vr), (vr - vl) / self.track_width)
    }

    /// Scales a twist into the speed limits by one common factor, so the turn curvature
    /// `ω / v` (the path the base drives) is kept. Non-finite input gives a stop.
    pub fn clamp_twist(&self, v: f64, omega: f64) -> (f64, f64) {
        if !(v.is_finite() && omega.is_finite()) {
            return (0.0, 0.0);
        }
        let mut scale: f64 = 1.0;
        if v.abs() > self.max_linear_speed {
            scale = scale.min(self.max_linear_speed / v.abs());
        }
        if omega.abs() > self.max_angular_speed {
            scale = scale.min(self.max_angular_speed / omega.abs());
        }
        (v * scale, omega * scale)
    }
}

/// Why a route (or its preview) is invalid.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum RouteError {
    /// No route points.
    #[error("the route has no points")]
    Empty,
    /// A route point is NaN or infinite.
    #[error("route point {index} is not finite")]
    NonFinite {
        /// Index of the point.
        index: usize,
    },
    /// A route point repeats the one before it.
    #[error("route point {index} repeats the point before it")]
    Duplicate {
        /// Index of the repeated point.
        index: usize,
    },
    /// A speed limit is not finite and positive.
    #[error("speed limits must be finite and positive (linear {linear}, angular {angular})")]
    InvalidLimits {
        /// Linear limit given.
        linear: f64,
        /// Angular limit given.
        angular: f64,
    },
    /// The goal tolerance is not finite and positive.
    #[error("goal tolerance {0} m must be finite and positive")]
    InvalidTolerance(f64),
    /// The preview time step is not finite and positive.
    #[error("time step {0} s must be finite and positive")]
    InvalidTimeStep(f64),
    /// The start pose is not finite.
    #[error("the start pose is not finite")]
    NonFiniteStart,
}

/// Checks a route: at least one point, all finite, no consecutive duplicates, positive finite
/// limits and tolerance. Use on routes read from episodes.
pub fn validate_route(route: &BaseRoute) -> Result<(), RouteError> {
    if route.world_points.is_empty() {
        return Err(RouteError::Empty);
    }
    for (index, p) in route.world_points.iter().enumerate() {
        if !(p[0].is_finite() && p[1].is_finite()) {
            return Err(RouteError::NonFinite { index });
        }
        if index > 0 && distance(route.world_points[index - 1], *p) < ROUTE_DUPLICATE_TOLERANCE_M {
            return Err(RouteError::Duplicate { index });
        }
    }
    let (linear, angular) = (route.max_linear_speed, route.max_angular_speed);
    if !(linear.is_finite() && linear > 0.0 && angular.is_finite() && angular > 0.0) {
        return Err(RouteError::InvalidLimits { linear, angular });
    }
    if !(route.goal_tolerance.is_finite() && route.goal_tolerance > 0.0) {
        return Err(RouteError::InvalidTolerance(route.goal_tolerance));
    }
    Ok(())
}

/// A validated route through `world_points` with the base's speed limits and the default
/// goal tolerance.
pub fn base_route(world_points: &[[f64; 2]], base: &SkidSteer) -> Result<BaseRoute, RouteError> {
    let route = BaseRoute {
        world_points: world_points.to_vec(),
        max_linear_speed: base.max_linear_speed,
        max_angular_speed: base.max_angular_speed,
        goal_tolerance: DEFAULT_GOAL_TOLERANCE_M,
    };
    validate_route(&route)?;
    Ok(route)
}

/// Length of the polyline through the route points, m (0 for one point).
pub fn route_length(route: &BaseRoute) -> f64 {
    route
        .world_points
        .windows(2)
        .map(|w| distance(w[0], w[1]))
        .sum()
}

fn distance(a: [f64; 2], b: [f64; 2]) -> f64 {
    (b[0] - a[0]).hypot(b[1] - a[1])
}

/// Wraps an angle into (−π, π] (the one angle wrap of base headings and yaws).
pub fn wrap_angle(a: f64) -> f64 {
    let w = (a + PI).rem_euclid(2.0 * PI) - PI;
    if w <= -PI { w + 2.0 * PI } else { w }
}

/// Gains of the go-to-goal law.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GoToGoalGains {
    /// Yaw rate per rad of heading error, 1/s.
    pub heading: f64,
    /// Forward speed per m of remaining route, 1/s (slows the final approach).
    pub distance: f64,
}

impl Default for GoToGoalGains {
    fn default() -> Self {
        Self {
            heading: 2.0,
            distance: 1.0,
        }
    }
}

/// The go-to-goal controller: drives through the route points in order.
///
/// Law, for the current target point at distance `d` and heading error `e` (wrapped):
/// `ω = k_h·e`, `v = min(v_max, k_d·r)·max(0, cos e)` with `r` the remaining route length
/// (`d` plus the polyline beyond the target), then both scaled by one factor into the limits
/// ([`SkidSteer::clamp_twist`], curvature kept). A target within the goal tolerance is passed
/// on to the next; after the last, [`GoToGoal::command`] returns `None`. It turns in place
/// when the target is behind it and never reverses.
#[derive(Debug, Clone)]
pub struct GoToGoal {
    points: Vec<[f64; 2]>,
    /// Polyline length from point i to the last point.
    remaining_after: Vec<f64>,
    next: usize,
    limits: SkidSteer,
    tolerance: f64,
    /// Control gains.
    pub gains: GoToGoalGains,
}

impl GoToGoal {
    /// A controller for `route` (validated), with default gains.
    pub fn new(route: &BaseRoute) -> Result<Self, RouteError> {
        validate_route(route)?;
        let points = route.world_points.clone();
        let mut remaining_after = vec![0.0; points.len()];
        for i in (0..points.len().saturating_sub(1)).rev() {
            remaining_after[i] = remaining_after[i + 1] + distance(points[i], points[i + 1]);
        }
        Ok(Self {
            points,
            remaining_after,
            next: 0,
            limits: SkidSteer {
                max_linear_speed: route.max_linear_speed,
                max_angular_speed: route.max_angular_speed,
                ..SkidSteer::scout_v2()
            },
            tolerance: route.goal_tolerance,
            gains: GoToGoalGains::default(),
        })
    }

    /// Index of the route point being driven to (`None` when done).
    pub fn target_index(&self) -> Option<usize> {
        (self.next < self.points.len()).then_some(self.next)
    }

    /// Whether the last point has been reached.
    pub fn is_done(&self) -> bool {
        self.next >= self.points.len()
    }

    /// Twist `(v, ω)` for the base at `pose = (x, y, yaw)` in the world frame; `None` once
    /// the last route point is within the goal tolerance (and from then on). A non-finite
    /// pose gives a stop command.
    pub fn command(&mut self, pose: (f64, f64, f64)) -> Option<(f64, f64)> {
        let (x, y, yaw) = pose;
        while let Some(&target) = self.points.get(self.next) {
            if distance([x, y], target) < self.tolerance {
                self.next += 1;
            } else {
                break;
            }
        }
        let target = *self.points.get(self.next)?;
        if !(x.is_finite() && y.is_finite() && yaw.is_finite()) {
            return Some((0.0, 0.0));
        }
        let d = distance([x, y], target);
        let e = wrap_angle((target[1] - y).atan2(target[0] - x) - yaw);
        let remaining = d + self.remaining_after[self.next];
        let v =
            (self.gains.distance * remaining).min(self.limits.max_linear_speed) * e.cos().max(0.0);
        let omega = self.gains.heading * e;
        Some(self.limits.clamp_twist(v, omega))
    }
}

/// One sample of a route preview.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BasePreviewSample {
    /// Time from the start, s.
    pub t: f64,
    /// World x, m.
    pub x: f64,
    /// World y, m.
    pub y: f64,
    /// Yaw, rad (wrapped).
    pub yaw: f64,
    /// Forward speed commanded from this sample on, m/s (0 at the end).
    pub v: f64,
    /// Yaw rate commanded from this sample on, rad/s (0 at the end).
    pub omega: f64,
}

/// The kinematic preview of a route.
#[derive(Debug, Clone, PartialEq)]
pub struct RoutePreview {
    /// Samples every `dt`, from the start pose to the end.
    pub samples: Vec<BasePreviewSample>,
    /// Whether the last point was reached within the time cap.
    pub reached: bool,
}

/// Simulates the [`GoToGoal`] controller on an ideal unicycle from
/// `start_world_from_base = (x, y, yaw)`, holding each command for `dt` (exact arc
/// integration). Stops when the last point is reached or after a time cap of
/// `60 s + 10·(distance to the first point + route length)/v_max + points·2π/ω_max`
/// (and at most [`MAX_PREVIEW_SAMPLES`] samples), then `reached` is false.
pub fn preview_route(
    start_world_from_base: (f64, f64, f64),
    route: &BaseRoute,
    dt: f64,
) -> Result<RoutePreview, RouteError> {
    if !(dt.is_finite() && dt > 0.0) {
        return Err(RouteError::InvalidTimeStep(dt));
    }
    let (mut x, mut y, mut yaw) = start_world_from_base;
    if !(x.is_finite() && y.is_finite() && yaw.is_finite()) {
        return Err(RouteError::NonFiniteStart);
    }
    let mut controller = GoToGoal::new(route)?;
    let first = route.world_points[0];
    let span = distance([x, y], first) + route_length(route);
    let cap = 60.0
        + 10.0 * span / route.max_linear_speed
        + route.world_points.len() as f64 * 2.0 * PI / route.max_angular_speed;
    let steps = (cap / dt).ceil().min((MAX_PREVIEW_SAMPLES - 1) as f64) as usize;
    let mut samples = Vec::new();
    yaw = wrap_angle(yaw);
    for step in 0..=steps {
        let t = step as f64 * dt;
        let Some((v, omega)) = controller.command((x, y, yaw)) else {
            samples.push(BasePreviewSample {
                t,
                x,
                y,
                yaw,
                v: 0.0,
                omega: 0.0,
            });
            return Ok(RoutePreview {
                samples,
                reached: true,
            });
        };
        samples.push(BasePreviewSample {
            t,
            x,
            y,
            yaw,
            v,
            omega,
        });
        if omega.abs() > 1e-9 {
            let yaw_next = yaw + omega * dt;
            x += v / omega * (yaw_next.sin() - yaw.sin());
            y -= v / omega * (yaw_next.cos() - yaw.cos());
            yaw = wrap_angle(yaw_next);
        } else {
            let mid = yaw + 0.5 * omega * dt;
            x += v * dt * mid.cos();
            y += v * dt * mid.sin();
            yaw = wrap_angle(yaw + omega * dt);
        }
    }
    Ok(RoutePreview {
        samples,
        reached: false,
    })
}
