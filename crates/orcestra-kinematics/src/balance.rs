//! The balance model: the centre of mass of all links, projected on the floor, against the
//! convex support polygon of what the robot stands on, as a signed margin. Validation asks
//! it at the poses a plan reaches (link poses from FK), the physics twin at its simulated
//! link poses: one model, two sources of poses.

use nalgebra::{Isometry3, Point2, Point3, Vector2, Vector3};
use orcestra_robot_model::{CollisionModel, RobotDescription};

/// Default required distance of the centre of mass inside the support polygon, m.
pub const DEFAULT_BALANCE_MARGIN_M: f64 = 0.01;

/// Collision points within this height of the robot's lowest point are its support
/// (the soles of both feet standing on one floor), m.
pub const SUPPORT_BAND_M: f64 = 0.01;

/// The balance of a robot at one set of link poses.
#[derive(Debug, Clone, PartialEq)]
pub struct Balance {
    /// Centre of mass of all links, world, m.
    pub com_world: Point3<f64>,
    /// Support polygon, world `[x, y]`, counter-clockwise.
    pub support_polygon: Vec<[f64; 2]>,
    /// Signed distance of the projected centre of mass inside the polygon, m (negative:
    /// outside; −∞ for a polygon of fewer than three corners).
    pub margin_m: f64,
}

/// Why balance could not be evaluated.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum BalanceError {
    /// No link carries a mass.
    #[error("the robot has no mass")]
    NoMass,
    /// Link poses for a different robot.
    #[error("expected {expected} link poses, got {got}")]
    LinkCount {
        /// Links of the description.
        expected: usize,
        /// Poses given.
        got: usize,
    },
}

/// Centre of mass of all links at their world poses.
pub fn centre_of_mass(
    description: &RobotDescription,
    world_from_links: &[Isometry3<f64>],
) -> Result<Point3<f64>, BalanceError> {
    check_count(description, world_from_links)?;
    let (mut mass, mut moment) = (0.0, Vector3::zeros());
    for (link, pose) in description.links.iter().zip(world_from_links) {
        if let Some(inertial) = &link.inertial
            && inertial.mass > 0.0
        {
            mass += inertial.mass;
            moment += inertial.mass * (pose * inertial.link_from_com).translation.vector;
        }
    }
    if mass <= 0.0 {
        return Err(BalanceError::NoMass);
    }
    Ok(Point3::from(moment / mass))
}

/// The balance at `world_from_links`: centre of mass against the convex hull of the
/// collision outline points within [`SUPPORT_BAND_M`] of the lowest point.
pub fn balance(
    description: &RobotDescription,
    collision: &CollisionModel,
    world_from_links: &[Isometry3<f64>],
) -> Result<Balance, BalanceError> {
    let com_world = centre_of_mass(description, world_from_links)?;
    let footprint: Vec<[f64; 2]> = collision
        .support_points(world_from_links, SUPPORT_BAND_M)
        .iter()
        .map(|p| [p.x, p.y])
        .collect();
    let support_polygon = convex_hull(&footprint);
    let margin_m = signed_distance_inside(&support_polygon, [com_world.x, com_world.y]);
    Ok(Balance {
        com_world,
        support_polygon,
        margin_m,
    })
}

fn check_count(
    description: &RobotDescription,
    world_from_links: &[Isometry3<f64>],
) -> Result<(), BalanceError> {
    if world_from_links.len() == description.links.len() {
        Ok(())
    } else {
        Err(BalanceError::LinkCount {
            expected: description.links.len(),
            got: world_from_links.len(),
        })
    }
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
        let ordered: Vec<[f64; 2]> = if pass == 0 {
            pts.clone()
        } else {
            pts.iter().rev().copied().collect()
        };
        for p in ordered {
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
    let mut outside = f64::INFINITY;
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
            outside = outside.min((p - (a + e * s)).norm());
        }
        inside = inside.min(-d);
    }
    if is_outside { -outside } else { inside }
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
        assert_eq!(
            signed_distance_inside(&hull[..2], [0.5, 0.5]),
            f64::NEG_INFINITY
        );
    }

    #[test]
    fn the_g1_standing_at_home_is_balanced_and_leaning_far_is_not() {
        use orcestra_plan::RobotModel;
        use orcestra_robot_model::ModelRegistry;
        let g1 = ModelRegistry::shared().get(&RobotModel::G1, None).unwrap();
        let upright = Isometry3::translation(0.0, 0.0, 0.793);
        let poses = g1.world_link_poses(&upright, &g1.default_joints).unwrap();
        let b = balance(&g1.description, &g1.collision, &poses).unwrap();
        assert!(b.margin_m > DEFAULT_BALANCE_MARGIN_M, "{b:?}");
        // The same body with its centre of mass carried 0.5 m forward of the soles: moving
        // every link but the feet is what a lean does to the projection.
        let com = centre_of_mass(&g1.description, &poses).unwrap();
        let shifted = [com.x + 0.5, com.y];
        assert!(signed_distance_inside(&b.support_polygon, shifted) < 0.0);
    }
}
