//! The Unitree G1 humanoid: 29 joint drives, a fixed pelvis, hand reaches by IK, and a
//! balance check for every reach.
//!
//! **Fixed pelvis (first version).** The pelvis is the multibody's fixed root, attached to
//! the world at its placed pose (the default scene puts it 0.793 m up, the soles 1 mm above
//! the floor). All 29 joints carry PD drives ([`crate::arm`] gains) that hold the standing
//! posture (the placed joint vector, or zero: legs straight); the legs rest on the floor
//! through real foot contacts, but the floor does not have to carry the robot. What a
//! balancing controller would have to achieve is *checked* instead: for every reach the
//! centre of mass of all links, projected on the floor, must lie inside the support polygon
//! of the feet with a margin ([`BalanceCheck`]). Free-standing balance (feet carrying the
//! body, pelvis stabilised by a whole-body controller) is the next version.
//!
//! Reaches: the hand target (world) is carried into the *simulated* torso frame, solved by
//! the arm's IK ([`orcestra_kinematics::humanoid::g1_arm_from_description`], position
//! target, seeded at the current arm joints), timed as a rest-to-rest move at the playback
//! rate and tracked by the arm's drives; the other 22 joints hold.

use nalgebra::{Point2, Point3, Vector2};
use orcestra_kinematics::humanoid::{g1_arm_from_description, g1_hand_link};
use orcestra_kinematics::ik::{IkOptions, IkTarget};
use orcestra_kinematics::presolve::joint_trajectory_to_start;
use orcestra_plan::{Embodiment, Hand};
use orcestra_robot_model::Geometry;
use serde::Serialize;

use crate::convert::vec_from_rapier;
use crate::error::PhysicsError;
use crate::exec::ExecutionOptions;
use crate::report::{AbortReason, ExecutionReport, Outcome};
use crate::world::TwinWorld;

/// Default required distance of the centre of mass inside the support polygon, m.
pub const DEFAULT_BALANCE_MARGIN_M: f64 = 0.01;

/// Whether the robot's centre of mass, projected on the floor, lies inside its feet.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BalanceCheck {
    /// World time of the check, s.
    pub time_s: f64,
    /// Centre of mass of all links, world, m.
    pub com_world: [f64; 3],
    /// Support polygon (convex hull of the feet's footprints), world `[x, y]`,
    /// counter-clockwise.
    pub support_polygon: Vec<[f64; 2]>,
    /// Signed distance of the projected centre of mass inside the polygon, m (negative:
    /// outside).
    pub margin_m: f64,
    /// Margin required, m.
    pub required_margin_m: f64,
    /// `margin_m ≥ required_margin_m`.
    pub balanced: bool,
}

/// The result of one hand reach.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ReachReport {
    /// Which hand.
    pub hand: Hand,
    /// The target, world, m.
    pub world_target: [f64; 3],
    /// The arm move on the drives (its outcome is aborted with
    /// [`AbortReason::Unreachable`] when IK found no solution).
    pub execution: ExecutionReport,
    /// Distance between the simulated hand and the target at the end, m.
    pub hand_error_m: f64,
    /// The balance check at the end of the reach.
    pub balance: BalanceCheck,
}

/// 2-D convex hull (Andrew's monotone chain), counter-clockwise, without repeated points.
pub fn convex_hull(points: &[[f64; 2]]) -> Vec<[f64; 2]> {
    let mut pts: Vec<[f64; 2]> = points
        .iter()
        .copied()
        .filter(|p| p.iter().all(|v| v.is_finite()))
        .collect();
    pts.sort_by(|a, b| a[0].total_cmp(&b[0]).then(a[1].total_cmp(&b[1])));
    pts.dedup();
    if pts.len() < 3 {
        return pts;
    }
    let cross = |o: [f64; 2], a: [f64; 2], b: [f64; 2]| {
        (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])
    };
    let mut hull: Vec<[f64; 2]> = Vec::with_capacity(2 * pts.len());
    for pass in 0..2 {
        let start = hull.len();
        let iter: Box<dyn Iterator<Item = &[f64; 2]>> = if pass == 0 {
            Box::new(pts.iter())
        } else {
            Box::new(pts.iter().rev())
        };
        for &p in iter {
            while hull.len() >= start + 2
                && cross(hull[hull.len() - 2], hull[hull.len() - 1], p) <= 0.0
            {
                hull.pop();
            }
            hull.push(p);
        }
        hull.pop();
    }
    hull
}

/// Signed distance of `p` inside the counter-clockwise convex polygon `poly`, m (negative
/// outside; −∞ for fewer than three vertices).
pub fn signed_distance_inside(poly: &[[f64; 2]], p: [f64; 2]) -> f64 {
    if poly.len() < 3 {
        return f64::NEG_INFINITY;
    }
    let p = Point2::from(p);
    let mut inside = f64::INFINITY;
    let mut outside: f64 = 0.0;
    let mut is_outside = false;
    for k in 0..poly.len() {
        let a = Point2::from(poly[k]);
        let b = Point2::from(poly[(k + 1) % poly.len()]);
        let e = b - a;
        let len = e.norm();
        if len == 0.0 {
            continue;
        }
        let n = Vector2::new(e.y, -e.x) / len; // outward for CCW
        let d = (p - a).dot(&n);
        if d > 0.0 {
            is_outside = true;
            let s = ((p - a).dot(&e) / (len * len)).clamp(0.0, 1.0);
            let dist = (p - (a + e * s)).norm();
            outside = if outside == 0.0 {
                dist
            } else {
                outside.min(dist)
            };
        }
        inside = inside.min(-d);
    }
    if is_outside { -outside } else { inside }
}

impl TwinWorld {
    /// Balance check of a robot now: centre of mass of all its links against the support
    /// polygon of the parts that stand on the floor (the feet), with `required_margin_m`.
    pub fn balance(
        &self,
        robot_id: &str,
        required_margin_m: f64,
    ) -> Result<BalanceCheck, PhysicsError> {
        let r = self.robot_index(robot_id)?;
        let robot = &self.robots[r];
        let (mut m, mut mc) = (0.0, nalgebra::Vector3::zeros());
        for part in &robot.body.parts {
            if let Some(b) = self.phys.bodies.get(part.body) {
                m += part.mass;
                mc += vec_from_rapier(b.center_of_mass()) * part.mass;
            }
        }
        let com = if m > 0.0 { mc / m } else { mc };
        let mut footprint = Vec::new();
        for (id, link) in robot.desc.links.iter().enumerate() {
            if !robot.support_parts.contains(&robot.body.link_part[id]) {
                continue;
            }
            let world_from_link = self.world_from_link(r, id);
            for shape in &link.collisions {
                let pose = world_from_link * shape.link_from_shape;
                let local: Vec<Point3<f64>> = match &shape.geometry {
                    Geometry::Box { half_extents: h } => {
                        let mut v = Vec::new();
                        for sx in [-1.0, 1.0] {
                            for sy in [-1.0, 1.0] {
                                for sz in [-1.0, 1.0] {
                                    v.push(Point3::new(sx * h.x, sy * h.y, sz * h.z));
                                }
                            }
                        }
                        v
                    }
                    Geometry::Cylinder { radius, length }
                    | Geometry::Capsule { radius, length } => (0..16)
                        .flat_map(|k| {
                            let a = k as f64 * std::f64::consts::TAU / 16.0;
                            [-0.5, 0.5].map(|s| {
                                Point3::new(radius * a.cos(), radius * a.sin(), s * length)
                            })
                        })
                        .collect(),
                    Geometry::Sphere { .. } | Geometry::Mesh { .. } => vec![Point3::origin()],
                };
                footprint.extend(local.iter().map(|p| {
                    let w = pose * p;
                    [w.x, w.y]
                }));
            }
        }
        let support_polygon = convex_hull(&footprint);
        let margin_m = signed_distance_inside(&support_polygon, [com.x, com.y]);
        Ok(BalanceCheck {
            time_s: self.time_s,
            com_world: [com.x, com.y, com.z],
            support_polygon,
            margin_m,
            required_margin_m,
            balanced: margin_m >= required_margin_m,
        })
    }

    /// Reaches `world_target` with a G1 hand: IK in the simulated torso frame, a
    /// rest-to-rest arm move at `rate` in (0, 1], tracked by the drives, then the balance
    /// check.
    pub fn reach(
        &mut self,
        robot_id: &str,
        hand: Hand,
        world_target: Point3<f64>,
        rate: f64,
        options: &ExecutionOptions,
    ) -> Result<ReachReport, PhysicsError> {
        let r = self.robot_index(robot_id)?;
        let robot = &self.robots[r];
        if robot.embodiment != Embodiment::Humanoid {
            return Err(PhysicsError::WrongEmbodiment {
                robot: robot.id.clone(),
                expected: Embodiment::Humanoid,
                actual: robot.embodiment,
            });
        }
        if !(rate.is_finite() && rate > 0.0 && rate <= 1.0) {
            return Err(PhysicsError::InvalidOption(format!(
                "rate {rate} must lie in (0, 1]"
            )));
        }
        let kin_err = |source| PhysicsError::Kinematics {
            robot: robot_id.to_owned(),
            source,
        };
        let arm = g1_arm_from_description(&robot.desc, hand).map_err(kin_err)?;
        let chain = arm.chain();
        let torso =
            robot
                .desc
                .link_id(chain.base_link())
                .map_err(|source| PhysicsError::Model {
                    robot: robot_id.to_owned(),
                    source,
                })?;
        let hand_link =
            robot
                .desc
                .link_id(g1_hand_link(hand))
                .map_err(|source| PhysicsError::Model {
                    robot: robot_id.to_owned(),
                    source,
                })?;
        let arm_dofs: Vec<usize> = chain
            .joint_names()
            .iter()
            .filter_map(|n| robot.joint_names.iter().position(|m| m == n))
            .collect();
        let q_now = self.robot_joint_positions(r);
        let q_arm: Vec<f64> = arm_dofs.iter().map(|&i| q_now[i]).collect();
        let target = [world_target.x, world_target.y, world_target.z];
        let finish = |world: &mut TwinWorld,
                      execution: ExecutionReport|
         -> Result<ReachReport, PhysicsError> {
            let hand_pos = world.world_from_link(r, hand_link).translation.vector;
            let balance = world.balance(robot_id, DEFAULT_BALANCE_MARGIN_M)?;
            Ok(ReachReport {
                hand,
                world_target: target,
                hand_error_m: (hand_pos - world_target.coords).norm(),
                execution,
                balance,
            })
        };
        if !target.iter().all(|v| v.is_finite()) || q_arm.len() != 7 {
            let execution = self.idle_report(
                r,
                AbortReason::NonFinite {
                    what: "hand target".into(),
                },
            );
            return finish(self, execution);
        }
        let torso_from_world = self.world_from_link(r, torso).inverse();
        let local = torso_from_world * world_target;
        let ik = IkOptions {
            timeout: std::time::Duration::from_secs(1),
            position_tolerance: 1e-4,
            ..IkOptions::default()
        };
        let q_goal = match arm.solve(&IkTarget::Position(local), &q_arm, &ik) {
            Ok(q) => q,
            Err(e) => {
                let execution = self.idle_report(
                    r,
                    AbortReason::Unreachable {
                        what: format!("{hand:?} hand target: {e}"),
                    },
                );
                return finish(self, execution);
            }
        };
        let traj =
            joint_trajectory_to_start(chain.joint_names(), &q_arm, &q_goal, chain.limits(), rate)
                .map_err(|e| PhysicsError::InvalidTrajectory {
                robot: robot_id.to_owned(),
                what: e.to_string(),
            })?;
        let execution = self.execute_joint_trajectory_with(robot_id, &traj, options, None)?;
        finish(self, execution)
    }

    /// A report for a motion that could not start.
    pub(crate) fn idle_report(&self, r: usize, reason: AbortReason) -> ExecutionReport {
        ExecutionReport {
            robot_id: self.robots[r].id.clone(),
            outcome: Outcome::Aborted { reason },
            tracking: Default::default(),
            clamped_targets: Vec::new(),
            simulated_s: 0.0,
            steps: 0,
            final_joint_positions: self.robot_joint_positions(r),
            final_base_pose: self.planar_base(r),
            final_goal_distance_m: None,
            samples: Vec::new(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hull_and_distance() {
        let hull = convex_hull(&[[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0], [0.5, 0.5]]);
        assert_eq!(hull.len(), 4);
        assert!((signed_distance_inside(&hull, [0.5, 0.5]) - 0.5).abs() < 1e-12);
        assert!((signed_distance_inside(&hull, [0.5, 0.1]) - 0.1).abs() < 1e-12);
        assert!((signed_distance_inside(&hull, [2.0, 0.5]) + 1.0).abs() < 1e-12);
    }
}
