//! The Scout V2 on real wheel contact.
//!
//! The chassis is a free dynamic body; four wheel bodies with cylinder colliders (axis along
//! the axle) hang on revolute impulse joints and rest on the floor. A velocity motor on each
//! wheel joint is the only actuator: the left pair and the right pair get the wheel speeds of
//! the skid-steer model ([`SkidSteer::wheel_speeds_from_twist`]) for the twist that the
//! go-to-goal law ([`GoToGoal`], the same law as the kinematic preview) asks for from the
//! *simulated* chassis pose, with the route's limits (1.5 m/s, 0.785 rad/s). Nothing sets
//! the chassis pose or velocity: the base moves only through tyre friction, so on a slippery
//! floor the same commands leave it short of the goal.
//!
//! Wheel drives: force-based velocity motors, `τ = c·(ω* − ω)` with
//! `c =` [`WHEEL_DRIVE_DAMPING`] N·m·s/rad (stiff: the commanded wheel speed is held unless
//! the torque cap is reached), capped at [`WHEEL_MAX_TORQUE_NM`] per wheel (an assumption:
//! the vendor publishes 4 × 200 W motors, not torque; 60 N·m is a geared peak that turns the
//! base on the spot on a μ = 0.9 floor). Acceleration-based motors would scale the gain by
//! the wheel's small inertia and stall against tyre friction. When the route is done the wheels are
//! braked (speed 0) and the base settles for [`ROUTE_SETTLE_S`].

use std::f64::consts::PI;

use nalgebra::{Isometry3, Vector3};
use orcestra_kinematics::mobile::{GoToGoal, SkidSteer};
use orcestra_robot_model::RobotDescription;

use crate::report::PlanarPose;
use crate::robot_body::{DriveGains, RobotBody};

/// Velocity gain of the wheel motors, N·m per rad/s.
pub const WHEEL_DRIVE_DAMPING: f64 = 1.0e4;
/// Torque cap per wheel, N·m.
pub const WHEEL_MAX_TORQUE_NM: f64 = 60.0;
/// Effective track width of skid-steer turning over the geometric one: turning a four-wheel
/// skid-steer base drags its tyres sideways, so the body turns slower than the ideal
/// differential drive; wheel speeds are computed for `track × factor` so that the twist the
/// go-to-goal law asks for is the twist the base gets (measured on the twin: 0.785 rad/s
/// commanded on the geometric track turned the Scout at about 0.42 rad/s on a μ = 0.9 floor).
pub const SKID_TRACK_FACTOR: f64 = 1.9;

/// Braked settling time after the last route point, s.
pub const ROUTE_SETTLE_S: f64 = 0.3;

/// Wraps an angle into (−π, π] (kinematics owns it).
pub use orcestra_kinematics::mobile::wrap_angle;

/// The floor pose `(x, y, yaw)` of a 3-D pose (yaw of its x axis projected on the floor).
pub fn planar(world_from_base: &Isometry3<f64>) -> PlanarPose {
    let x_axis = world_from_base.rotation * Vector3::x();
    PlanarPose {
        x: world_from_base.translation.x,
        y: world_from_base.translation.y,
        yaw: x_axis.y.atan2(x_axis.x),
    }
}

/// Wheel drive gains: velocity motors (no position gain).
pub fn wheel_gains(desc: &RobotDescription) -> Vec<DriveGains> {
    vec![
        DriveGains {
            stiffness: 0.0,
            damping: WHEEL_DRIVE_DAMPING,
            max_effort: WHEEL_MAX_TORQUE_NM,
        };
        desc.dof()
    ]
}

/// Which wheel joints drive which side, and in which sense.
#[derive(Debug, Clone)]
pub struct Wheels {
    /// Per movable joint: +1 / −1 so that a positive side speed drives forward, and
    /// whether the wheel is on the left (base y > 0).
    pub sides: Vec<(f64, bool)>,
    /// The skid-steer model (geometry for the built-in Scout; derived from the URDF wheel
    /// origins otherwise).
    pub model: SkidSteer,
}

impl Wheels {
    /// Reads the wheel layout from the URDF: a wheel at base `y > 0` is on the left; its
    /// forward sense is that of `axis × z` along base x.
    pub fn new(desc: &RobotDescription, body: &RobotBody) -> Wheels {
        let zero = vec![0.0; desc.dof()];
        let poses = desc.link_poses(&zero).unwrap_or_default();
        let base = poses.first().copied().unwrap_or_else(Isometry3::identity);
        let mut sides = Vec::new();
        let mut ys = (Vec::new(), Vec::new());
        for dof in &body.dofs {
            let joint = &desc.joints[dof.joint];
            let base_from_joint = base.inverse()
                * poses.get(joint.parent_link).copied().unwrap_or_default()
                * joint.parent_from_joint;
            let axis = base_from_joint.rotation * joint.axis.into_inner();
            let forward = axis.cross(&Vector3::z()).x;
            let y = base_from_joint.translation.y;
            let left = y > 0.0;
            if left {
                ys.0.push(y);
            } else {
                ys.1.push(y);
            }
            sides.push((if forward >= 0.0 { 1.0 } else { -1.0 }, left));
        }
        let mut model = SkidSteer::scout_v2();
        if desc.name != "scout_v2" && !ys.0.is_empty() && !ys.1.is_empty() {
            let mean = |v: &Vec<f64>| v.iter().sum::<f64>() / v.len() as f64;
            model.track_width = mean(&ys.0) - mean(&ys.1);
        }
        model.track_width *= SKID_TRACK_FACTOR;
        Wheels { sides, model }
    }

    /// Joint speeds (joint-vector order) for side speeds `(left, right)`, rad/s.
    pub fn joint_speeds(&self, left: f64, right: f64) -> Vec<f64> {
        self.sides
            .iter()
            .map(|&(sign, is_left)| sign * if is_left { left } else { right })
            .collect()
    }
}

/// The controller drives to within this fraction of the route's goal tolerance, so that the
/// base, braking and settling after the last point, still ends inside the tolerance.
pub const TOLERANCE_MARGIN: f64 = 0.5;

/// Slow-down gain towards each route point, 1/s: the forward speed is capped at this times
/// the distance to the point being driven to (see [`RouteTask::command`]).
pub const POINT_APPROACH_GAIN: f64 = 3.0;

/// A route being driven.
#[derive(Debug, Clone)]
pub struct RouteTask {
    /// The go-to-goal law.
    pub controller: GoToGoal,
    /// The route points, world.
    pub points: Vec<[f64; 2]>,
    /// The route's yaw-rate limit, rad/s.
    pub max_angular_speed: f64,
    /// The route's last point, world.
    pub last_point: [f64; 2],
    /// World time at which braking started (route done).
    pub braking_since: Option<f64>,
    /// Simulated time allowed, s.
    pub timeout_s: f64,
}

impl RouteTask {
    /// The twist for the base at `pose`: the go-to-goal law's, with the forward speed capped
    /// so that the base always turns towards the route point faster than driving past it
    /// swings the bearing round: `v ≤ ½·ω_max·d / |sin e|` (`d` the distance to the point,
    /// `e` the heading error), and at [`POINT_APPROACH_GAIN`] × `d` near the point. The law
    /// assumes an ideal unicycle; a skid-steer base slips sideways in a turn, and without the
    /// cap it can circle a route point it reaches with a large heading error. The yaw rate
    /// is the law's. `None` when done.
    pub fn command(&mut self, pose: PlanarPose) -> Option<(f64, f64)> {
        let (v, w) = self.controller.command((pose.x, pose.y, pose.yaw))?;
        let Some(target) = self
            .controller
            .target_index()
            .and_then(|i| self.points.get(i))
        else {
            return Some((v, w));
        };
        let (dx, dy) = (target[0] - pose.x, target[1] - pose.y);
        let d = dx.hypot(dy);
        let e = wrap_angle(dy.atan2(dx) - pose.yaw);
        let swing_cap = 0.5 * self.max_angular_speed * d / e.sin().abs().max(1e-6);
        Some((v.min(swing_cap).min(POINT_APPROACH_GAIN * d), w))
    }
}

/// Time cap for a route: 60 s + 10 × (distance to the first point + route length) / v_max
/// + points · 2π / ω_max (the kinematic preview's cap).
pub fn route_timeout(start: PlanarPose, points: &[[f64; 2]], v_max: f64, w_max: f64) -> f64 {
    let mut span = 0.0;
    let mut prev = [start.x, start.y];
    for p in points {
        span += (p[0] - prev[0]).hypot(p[1] - prev[1]);
        prev = *p;
    }
    60.0 + 10.0 * span / v_max + points.len() as f64 * 2.0 * PI / w_max
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wrap_and_planar() {
        assert!((wrap_angle(3.0 * PI) - PI).abs() < 1e-12);
        assert!((wrap_angle(-PI) - PI).abs() < 1e-12);
        let iso = Isometry3::new(Vector3::new(1.0, 2.0, 0.3), Vector3::z() * 0.7);
        let p = planar(&iso);
        assert!((p.yaw - 0.7).abs() < 1e-12 && p.x == 1.0 && p.y == 2.0);
    }

    #[test]
    fn scout_wheels_drive_forward_with_positive_side_speeds() {
        let desc = orcestra_robot_model::builtin_description(&orcestra_plan::RobotModel::ScoutV2)
            .unwrap()
            .unwrap();
        let mut world = rapier3d_f64::prelude::PhysicsWorld::new();
        let gains = wheel_gains(&desc);
        let body = crate::robot_body::build(
            &mut world,
            &desc,
            &crate::robot_body::BuildSpec {
                robot_index: 0,
                world_from_root: Isometry3::identity(),
                q: &vec![0.0; desc.dof()],
                articulation: crate::robot_body::Articulation::FreeRootImpulse,
                gains: &gains,
                friction: 1.0,
                exact_contacts: false,
                mount: None,
                link_tag_offset: 0,
                part_tag_offset: 0,
            },
        );
        let wheels = Wheels::new(&desc, &body);
        // URDF order: front_right, front_left, rear_left, rear_right.
        let lefts: Vec<bool> = wheels.sides.iter().map(|s| s.1).collect();
        assert_eq!(lefts, vec![false, true, true, false]);
        // Left wheels' axes are (0, -1, 0): forward is a negative joint speed.
        let signs: Vec<f64> = wheels.sides.iter().map(|s| s.0).collect();
        assert_eq!(signs, vec![1.0, -1.0, -1.0, 1.0]);
    }
}
