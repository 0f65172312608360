//! Targets with freedom: the tool orientations a position target allows and the IK
//! solutions over every branch at each of them.
//!
//! A position target fixes the tool centre point; the tool's approach axis may lie anywhere
//! in a cone around straight down, and the tool may turn freely about it (a gripper's
//! yaw). The candidates are sampled in tiers — the approach straight down first, then
//! tilted — so the usual case costs one tier.

use std::f64::consts::TAU;

use nalgebra::{Isometry3, Point3, Translation3, Unit, UnitQuaternion, Vector3};

use crate::ik::{ArmKinematics, IkOptions, IkTarget, SolverKind};

/// Default half-angle of the approach cone around straight down, rad (45°).
pub const DEFAULT_CONE_HALF_ANGLE_RAD: f64 = std::f64::consts::FRAC_PI_4;

/// How free the tool's orientation is at a position target.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ToolFreedom {
    /// The tool's approach axis in the tool frame (`tool0`'s z for the catalogue arms).
    pub approach_in_tool: Vector3<f64>,
    /// Straight down in the arm's base frame (−z of the world, seen from the base).
    pub down_in_base: Vector3<f64>,
    /// Largest angle between the approach axis and straight down, rad (0: straight down
    /// only; yaw about the axis stays free).
    pub cone_half_angle_rad: f64,
}

impl ToolFreedom {
    /// The default gripper on a base standing upright: `tool0`'s z within 45° of down.
    pub fn upright(down_in_base: Vector3<f64>) -> ToolFreedom {
        ToolFreedom {
            approach_in_tool: Vector3::z(),
            down_in_base,
            cone_half_angle_rad: DEFAULT_CONE_HALF_ANGLE_RAD,
        }
    }

    /// Whether `orientation` (base from tool) points the approach axis inside the cone.
    pub fn admits(&self, orientation: &UnitQuaternion<f64>) -> bool {
        let axis = orientation * self.approach_in_tool;
        axis.angle(&self.down_in_base) <= self.cone_half_angle_rad + 1e-9
    }

    /// Candidate orientations in tiers: first `preferred` (when the cone admits it) and the
    /// approach straight down at `yaw_steps` yaws; then the approach tilted to a third, two
    /// thirds and all of the cone at 8 azimuths, `yaw_steps / 2` yaws each.
    pub fn orientation_tiers(
        &self,
        preferred: Option<&UnitQuaternion<f64>>,
        yaw_steps: usize,
    ) -> Vec<Vec<UnitQuaternion<f64>>> {
        let down = Unit::new_normalize(self.down_in_base);
        let approach = Unit::new_normalize(self.approach_in_tool);
        let yaw_steps = yaw_steps.max(1);
        let mut straight = Vec::with_capacity(yaw_steps + 1);
        if let Some(p) = preferred.filter(|p| self.admits(p)) {
            straight.push(*p);
        }
        straight.extend(yawed(&approach, &down, yaw_steps));
        let mut tiers = vec![straight];
        let cone = self.cone_half_angle_rad.max(0.0);
        if cone > 1e-6 {
            let (e1, e2) = perpendiculars(&down);
            let mut tilted = Vec::new();
            for level in 1..=3 {
                let tilt = cone * level as f64 / 3.0;
                for k in 0..8 {
                    let azimuth = TAU * k as f64 / 8.0;
                    let about = Unit::new_normalize(e1 * azimuth.cos() + e2 * azimuth.sin());
                    let direction = Unit::new_normalize(
                        UnitQuaternion::from_axis_angle(&about, tilt) * down.into_inner(),
                    );
                    tilted.extend(yawed(&approach, &direction, (yaw_steps / 2).max(1)));
                }
            }
            tiers.push(tilted);
        }
        tiers
    }
}

/// Rotations taking `approach` onto `direction`, turned about `direction` in `steps` yaws.
fn yawed(
    approach: &Unit<Vector3<f64>>,
    direction: &Unit<Vector3<f64>>,
    steps: usize,
) -> Vec<UnitQuaternion<f64>> {
    let align = UnitQuaternion::rotation_between_axis(approach, direction).unwrap_or_else(|| {
        // Antiparallel: half a turn about any perpendicular.
        let (p, _) = perpendiculars(approach);
        UnitQuaternion::from_axis_angle(&Unit::new_normalize(p), std::f64::consts::PI)
    });
    (0..steps)
        .map(|k| UnitQuaternion::from_axis_angle(direction, TAU * k as f64 / steps as f64) * align)
        .collect()
}

/// Two unit vectors perpendicular to `axis` and to each other.
fn perpendiculars(axis: &Unit<Vector3<f64>>) -> (Vector3<f64>, Vector3<f64>) {
    let helper = if axis.x.abs() < 0.9 {
        Vector3::x()
    } else {
        Vector3::y()
    };
    let e1 = axis.cross(&helper).normalize();
    let e2 = axis.cross(&e1);
    (e1, e2)
}

/// IK solutions reaching `position` with `orientation`: every closed-form branch nearest
/// `seed` (UR3, KR 600), or the damped-least-squares solution from `seed` plus those from
/// `restarts` seeded restarts (other chains), within the limits, duplicates dropped.
pub fn ik_candidates(
    arm: &ArmKinematics,
    position: &Point3<f64>,
    orientation: &UnitQuaternion<f64>,
    seed: &[f64],
    restarts: usize,
    options: &IkOptions,
) -> Vec<Vec<f64>> {
    let pose = Isometry3::from_parts(Translation3::from(position.coords), *orientation);
    if arm.has_closed_form() {
        return arm.branch_solutions(&pose, seed);
    }
    let chain = arm.chain();
    let mut out: Vec<Vec<f64>> = Vec::new();
    let mut push = |q: Vec<f64>| {
        if !out
            .iter()
            .any(|k| k.iter().zip(&q).all(|(a, b)| (a - b).abs() < 1e-4))
        {
            out.push(q);
        }
    };
    let target = IkTarget::Pose(pose);
    if let Ok(q) = arm.solve_with(SolverKind::Numeric, &target, seed, options) {
        push(q);
    }
    let mut rng = crate::ik::SplitMix64::new(options.seed_rng ^ 0x07a4_6e75);
    let mut random_seed = vec![0.0; chain.dof()];
    for _ in 0..restarts {
        crate::ik::random_configuration(chain, &mut rng, &mut random_seed);
        if let Ok(q) = arm.solve_with(SolverKind::Numeric, &target, &random_seed, options) {
            push(q);
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_candidate_lies_in_the_cone_and_the_first_tier_points_straight_down() {
        let freedom = ToolFreedom::upright(-Vector3::z());
        let tiers = freedom.orientation_tiers(None, 24);
        assert_eq!(tiers.len(), 2);
        assert_eq!(tiers[0].len(), 24);
        assert_eq!(tiers[1].len(), 3 * 8 * 12);
        for q in &tiers[0] {
            assert!((q * Vector3::z() - (-Vector3::z())).norm() < 1e-9);
        }
        for q in tiers.iter().flatten() {
            assert!(freedom.admits(q));
        }
        // The tilted tier reaches the cone's rim.
        let widest = tiers[1]
            .iter()
            .map(|q| (q * Vector3::z()).angle(&-Vector3::z()))
            .fold(0.0, f64::max);
        assert!((widest - DEFAULT_CONE_HALF_ANGLE_RAD).abs() < 1e-9);
    }

    #[test]
    fn a_preferred_orientation_outside_the_cone_is_left_out() {
        let freedom = ToolFreedom::upright(-Vector3::z());
        let sideways =
            UnitQuaternion::from_axis_angle(&Vector3::y_axis(), std::f64::consts::FRAC_PI_2);
        assert!(!freedom.admits(&sideways));
        assert_eq!(freedom.orientation_tiers(Some(&sideways), 24)[0].len(), 24);
        let down = UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI);
        let tiers = freedom.orientation_tiers(Some(&down), 24);
        assert_eq!(tiers[0][0], down);
    }

    #[test]
    fn the_ur3_has_several_branches_at_a_table_target_and_each_reaches_it() {
        let arm = ArmKinematics::for_model(&orcestra_plan::RobotModel::Ur3).unwrap();
        let down = UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI);
        let position = Point3::new(0.25, 0.1, 0.05);
        let seed = [0.0, -1.57, 1.57, -1.57, -1.57, 0.0];
        let candidates = ik_candidates(&arm, &position, &down, &seed, 0, &IkOptions::default());
        assert!(candidates.len() >= 4, "{} branches", candidates.len());
        for q in &candidates {
            let tcp = arm.chain().fk(q);
            assert!((tcp.translation.vector - position.coords).norm() < 1e-6);
            assert!(tcp.rotation.angle_to(&down) < 1e-6);
            assert!(arm.chain().within_limits(q));
        }
    }
}

#[cfg(test)]
mod approach_axis {
    use super::*;

    /// `tool0`'s z is the approach axis of both catalogue arms (REP-199): at the zero
    /// configuration it points away from the wrist, along the last link.
    #[test]
    fn tool0_z_points_out_of_the_flange_on_both_arms() {
        for model in [
            orcestra_plan::RobotModel::Ur3,
            orcestra_plan::RobotModel::Kr600Fortec,
        ] {
            let arm = ArmKinematics::for_model(&model).unwrap();
            let chain = arm.chain();
            let q = vec![0.3; chain.dof()];
            let frames = chain.link_frames(&q);
            let tool = chain.fk(&q);
            // The wrist centre: the last frame that is not at the tool's position.
            let wrist = frames
                .iter()
                .rev()
                .find(|f| (f.translation.vector - tool.translation.vector).norm() > 1e-3)
                .unwrap();
            let out = (tool.translation.vector - wrist.translation.vector).normalize();
            let z = tool.rotation * Vector3::z();
            assert!(
                z.dot(&out) > 0.7,
                "{model}: tool z {z:?}, wrist→tool {out:?}"
            );
        }
    }
}
