//! The frame spatial relations are taken in ("left of the cup"): the operator's camera when
//! the scene has one, else the robot's base frame.

use nalgebra::{Isometry3, Vector2, Vector3};
use orcestra_plan::{PlacedRobot, Scene, SpatialRelation};

/// The frame spatial relations are taken in: the scene camera (operator's view) when
/// known, else the robot's base frame; `note` says which, for diagnostics.
#[derive(Debug, Clone, PartialEq)]
pub struct RelationFrame {
    /// The viewer's frame: the camera's optical frame (x right, y down, z forward) or the
    /// robot's base frame (x forward, y left, z up).
    pub world_from_viewer: Isometry3<f64>,
    /// Whether the viewer is the scene camera.
    pub from_camera: bool,
    /// Which frame it is, for diagnostics.
    pub note: String,
}

/// A horizontal unit vector, or `None` when `v` is (nearly) vertical.
fn horizontal(v: Vector3<f64>) -> Option<Vector2<f64>> {
    let h = Vector2::new(v.x, v.y);
    let n = h.norm();
    (n > 1e-6).then(|| h / n)
}

impl RelationFrame {
    /// The viewer's right in the horizontal plane, a world-xy unit vector.
    pub fn right_xy(&self) -> Vector2<f64> {
        let r = self.world_from_viewer.rotation;
        if self.from_camera {
            // Optical frame: x right; a camera rolled on its side falls back on its z.
            horizontal(r * Vector3::x()).unwrap_or_else(|| {
                let f = self.forward_xy();
                Vector2::new(f.y, -f.x)
            })
        } else {
            horizontal(r * -Vector3::y()).unwrap_or_else(Vector2::x)
        }
    }

    /// The viewer's forward (away from the viewer) in the horizontal plane, a world-xy
    /// unit vector, at right angles to [`RelationFrame::right_xy`] (up × right).
    pub fn forward_xy(&self) -> Vector2<f64> {
        let r = self.world_from_viewer.rotation;
        if self.from_camera {
            // up × right; a camera rolled on its side falls back on where it looks (its z,
            // or the image's up, −y, when it looks straight down).
            match horizontal(r * Vector3::x()) {
                Some(right) => Vector2::new(-right.y, right.x),
                None => horizontal(r * Vector3::z())
                    .or_else(|| horizontal(r * -Vector3::y()))
                    .unwrap_or_else(Vector2::y),
            }
        } else {
            let right = self.right_xy();
            Vector2::new(-right.y, right.x)
        }
    }

    /// The horizontal direction from a reference at `reference_xy` in which `relation`
    /// places an object: left/right and front (towards the viewer)/behind in this frame;
    /// `NextTo` towards the robot's base at `base_xy` (the viewer's front when the reference
    /// stands on it); `None` for `On`.
    pub fn direction_xy(
        &self,
        relation: SpatialRelation,
        reference_xy: &Vector2<f64>,
        base_xy: &Vector2<f64>,
    ) -> Option<Vector2<f64>> {
        Some(match relation {
            SpatialRelation::On => return None,
            SpatialRelation::LeftOf => -self.right_xy(),
            SpatialRelation::RightOf => self.right_xy(),
            SpatialRelation::InFrontOf => -self.forward_xy(),
            SpatialRelation::Behind => self.forward_xy(),
            SpatialRelation::NextTo => {
                let towards = base_xy - reference_xy;
                let n = towards.norm();
                if n > 1e-6 {
                    towards / n
                } else {
                    -self.forward_xy()
                }
            }
        })
    }
}

/// The frame spatial relations are taken in for `robot`: the scene camera when known,
/// else the robot's base frame.
pub fn relation_frame(scene: &Scene, robot: &PlacedRobot) -> RelationFrame {
    match &scene.camera {
        Some(camera) => RelationFrame {
            world_from_viewer: camera.world_from_camera,
            from_camera: true,
            note: "relations from the operator's camera (its x is right)".to_owned(),
        },
        None => RelationFrame {
            world_from_viewer: robot.world_from_base,
            from_camera: false,
            note: format!(
                "no camera in the scene: relations from `{}`'s base frame (its −y is right, +x forward)",
                robot.id
            ),
        },
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use orcestra_plan::pick_place_scene;

    #[test]
    fn the_robot_frame_has_its_minus_y_on_the_right() {
        let mut scene = pick_place_scene();
        scene.camera = None;
        let robot = scene.robot("ur3").unwrap().clone();
        let frame = relation_frame(&scene, &robot);
        assert!(!frame.from_camera);
        assert!((frame.right_xy() - Vector2::new(0.0, -1.0)).norm() < 1e-12);
        assert!((frame.forward_xy() - Vector2::new(1.0, 0.0)).norm() < 1e-12);
        let left = frame
            .direction_xy(
                SpatialRelation::LeftOf,
                &Vector2::zeros(),
                &Vector2::zeros(),
            )
            .unwrap();
        assert!((left - Vector2::new(0.0, 1.0)).norm() < 1e-12);
    }

    #[test]
    fn the_camera_frame_is_right_handed_in_the_plane() {
        let scene = pick_place_scene();
        let robot = scene.robot("ur3").unwrap().clone();
        let frame = relation_frame(&scene, &robot);
        assert!(frame.from_camera);
        let (r, f) = (frame.right_xy(), frame.forward_xy());
        assert!(r.dot(&f).abs() < 1e-9);
        // Forward is where the camera looks (its z, levelled).
        let z = scene.camera.unwrap().world_from_camera.rotation * Vector3::z();
        assert!(f.dot(&Vector2::new(z.x, z.y)) > 0.0);
        // up × right = forward.
        assert!((r.x * f.y - r.y * f.x - 1.0).abs() < 1e-9);
    }
}
