//! Mouse rays against the scene: support surfaces, the floor, and points at a depth.

use nalgebra::{Point3, Unit, Vector3};
use orcestra_plan::Scene;

use crate::error::PlacementProblem;

/// Where a ray lands on something a robot can stand on.
#[derive(Debug, Clone, PartialEq)]
pub struct SupportHit {
    /// The point, world, m.
    pub point: Point3<f64>,
    /// The support surface id, `None` for the floor.
    pub surface: Option<String>,
    /// Distance along the ray, m.
    pub distance: f64,
}

/// The nearest support-surface top face or, failing that, the floor hit by the ray.
pub fn support_hit(
    scene: &Scene,
    origin: &Point3<f64>,
    dir: &Unit<Vector3<f64>>,
) -> Option<SupportHit> {
    let plane = |height: f64| {
        if dir.z.abs() < 1e-9 {
            return None;
        }
        let t = (height - origin.z) / dir.z;
        (t > 0.0).then(|| (t, origin + dir.into_inner() * t))
    };
    let mut best: Option<SupportHit> = None;
    for s in &scene.surfaces {
        if let Some((t, p)) = plane(s.height)
            && s.contains_xy(p.x, p.y)
            && best.as_ref().is_none_or(|b| t < b.distance)
        {
            best = Some(SupportHit {
                point: p,
                surface: Some(s.id.clone()),
                distance: t,
            });
        }
    }
    if best.is_some() {
        return best;
    }
    let (t, p) = plane(scene.floor.height)?;
    scene.floor.contains_xy(p.x, p.y).then_some(SupportHit {
        point: p,
        surface: None,
        distance: t,
    })
}

/// Why the robot with base at `(x, y)` could not stand there (`None`: it can).
pub fn placement_problem(
    scene: &Scene,
    x: f64,
    y: f64,
    ignore: Option<&str>,
) -> Option<PlacementProblem> {
    if !(x.is_finite() && y.is_finite()) {
        return Some(PlacementProblem::NotFinite);
    }
    if !scene.floor.contains_xy(x, y) {
        return Some(PlacementProblem::OutsideFloor);
    }
    for r in &scene.robots {
        if Some(r.id.as_str()) == ignore {
            continue;
        }
        let p = r.world_from_base.translation.vector;
        if (p.x - x).hypot(p.y - y) < 0.35 {
            return Some(PlacementProblem::NearRobot(r.id.clone()));
        }
    }
    for o in &scene.objects {
        let p = o.world_from_object.translation.vector;
        let [hx, hy, _] = o.shape.half_extents();
        if (p.x - x).hypot(p.y - y) < 0.08 + hx.hypot(hy) {
            return Some(PlacementProblem::OnObject(o.label.clone()));
        }
    }
    None
}

/// The point `depth` metres along a ray.
pub fn point_at_depth(origin: &Point3<f64>, dir: &Unit<Vector3<f64>>, depth: f64) -> Point3<f64> {
    origin + dir.into_inner() * depth
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rays_land_on_tables_before_the_floor() {
        let mut scene = Scene::empty("t", [3.0, 3.0]);
        scene.surfaces.push(orcestra_plan::SupportSurface {
            id: "table".into(),
            centre: [0.0, 0.0],
            height: 0.75,
            half_extents: [0.5, 0.5],
            yaw: 0.0,
            thickness: 0.04,
        });
        let down = Unit::new_normalize(Vector3::new(0.0, 0.0, -1.0));
        let hit = support_hit(&scene, &Point3::new(0.1, 0.1, 2.0), &down).unwrap();
        assert_eq!(hit.surface.as_deref(), Some("table"));
        assert!((hit.point.z - 0.75).abs() < 1e-12);
        let hit = support_hit(&scene, &Point3::new(1.0, 1.0, 2.0), &down).unwrap();
        assert_eq!(hit.surface, None);
        let up = Unit::new_normalize(Vector3::new(0.0, 0.0, 1.0));
        assert!(support_hit(&scene, &Point3::new(1.0, 1.0, 2.0), &up).is_none());
        assert_eq!(
            placement_problem(&scene, 9.0, 0.0, None),
            Some(PlacementProblem::OutsideFloor)
        );
    }
}
