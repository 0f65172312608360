//! The Unitree G1 humanoid: 29 joint drives, a fixed pelvis, and the balance check.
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
//! Reaches are planned by the pipeline (IK, balance, sweeps) into a full-body joint
//! trajectory; the twin runs it on the drives like any joint trajectory and plans nothing.

use serde::Serialize;

use crate::error::PhysicsError;
use crate::world::TwinWorld;

/// Default required distance of the centre of mass inside the support polygon, m.
pub use orcestra_kinematics::balance::DEFAULT_BALANCE_MARGIN_M;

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

impl TwinWorld {
    /// Balance check of a robot now, with `required_margin_m`: the kinematics' balance
    /// model ([`orcestra_kinematics::balance()`], the one validation uses) at the *simulated*
    /// link poses — centre of mass of all links against the support polygon of what it
    /// stands on (the feet).
    pub fn balance(
        &self,
        robot_id: &str,
        required_margin_m: f64,
    ) -> Result<BalanceCheck, PhysicsError> {
        let r = self.robot_index(robot_id)?;
        let robot = &self.robots[r];
        let world_from_links: Vec<_> = (0..robot.desc.links.len())
            .map(|id| self.world_from_link(r, id))
            .collect();
        let b = orcestra_kinematics::balance(
            &robot.desc,
            robot.desc.collision_model(),
            &world_from_links,
        )
        .map_err(|e| PhysicsError::InvalidOption(format!("robot `{robot_id}`: {e}")))?;
        Ok(BalanceCheck {
            time_s: self.time_s,
            com_world: [b.com_world.x, b.com_world.y, b.com_world.z],
            support_polygon: b.support_polygon,
            margin_m: b.margin_m,
            required_margin_m,
            balanced: b.margin_m >= required_margin_m,
        })
    }
}
