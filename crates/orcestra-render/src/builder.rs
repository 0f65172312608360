//! [`DrawListBuilder`]: shapes in the world frame → draw items.

use std::sync::Arc;

use nalgebra::{Isometry3, Matrix4, Point3, Rotation3, Translation3, UnitQuaternion, Vector3};

use crate::draw::{DrawItem, DrawList, Label, LabelKind, LinearRgba, MeshRef, OverlayBox};
use crate::mesh::{CpuMesh, Primitive};

/// Shading of markers and paths: mostly their own colour, a little light for shape.
pub const MARKER_SHADING: f32 = 0.35;

/// Collects draw items; every pose is world-frame (z up), every colour linear RGBA.
#[derive(Debug, Default)]
pub struct DrawListBuilder {
    list: DrawList,
}

fn scaled(pose: &Isometry3<f64>, scale: Vector3<f64>) -> Matrix4<f32> {
    (pose.to_homogeneous() * Matrix4::new_nonuniform_scaling(&scale)).cast::<f32>()
}

/// Rotation taking +z onto `dir` (any unit vector).
fn z_to(dir: &Vector3<f64>) -> UnitQuaternion<f64> {
    UnitQuaternion::rotation_between(&Vector3::z(), dir).unwrap_or_else(|| {
        // dir is −z: half a turn about x.
        UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI)
    })
}

impl DrawListBuilder {
    /// An empty builder (default background).
    pub fn new() -> Self {
        Self::default()
    }

    /// Sets the clear colour.
    pub fn background(&mut self, color: LinearRgba) -> &mut Self {
        self.list.background = color;
        self
    }

    /// Adds a raw item.
    pub fn push(&mut self, item: DrawItem) -> &mut Self {
        self.list.items.push(item);
        self
    }

    /// Adds a primitive with a pose and per-axis scale.
    pub fn primitive(
        &mut self,
        primitive: Primitive,
        pose: &Isometry3<f64>,
        scale: Vector3<f64>,
        color: LinearRgba,
        shading: f32,
    ) -> &mut Self {
        if pose
            .translation
            .vector
            .iter()
            .chain(scale.iter())
            .all(|v| v.is_finite())
        {
            self.push(DrawItem {
                mesh: MeshRef::Primitive(primitive),
                world_from_mesh: scaled(pose, scale),
                color,
                shading,
            });
        }
        self
    }

    /// A box centred on `pose` with half side lengths `half_extents`.
    pub fn cuboid(
        &mut self,
        pose: &Isometry3<f64>,
        half_extents: [f64; 3],
        color: LinearRgba,
    ) -> &mut Self {
        self.primitive(
            Primitive::Cube,
            pose,
            Vector3::from(half_extents),
            color,
            1.0,
        )
    }

    /// A cylinder along the pose's z axis, centred.
    pub fn cylinder(
        &mut self,
        pose: &Isometry3<f64>,
        radius: f64,
        half_length: f64,
        color: LinearRgba,
    ) -> &mut Self {
        self.primitive(
            Primitive::Cylinder,
            pose,
            Vector3::new(radius, radius, half_length),
            color,
            1.0,
        )
    }

    /// A capsule along the pose's z axis: cylinder of `length` plus two half-sphere ends.
    pub fn capsule(
        &mut self,
        pose: &Isometry3<f64>,
        radius: f64,
        length: f64,
        color: LinearRgba,
    ) -> &mut Self {
        self.cylinder(pose, radius, 0.5 * length, color);
        for s in [-0.5, 0.5] {
            let end = pose * Translation3::new(0.0, 0.0, s * length);
            self.primitive(Primitive::Sphere, &end, Vector3::repeat(radius), color, 1.0);
        }
        self
    }

    /// A sphere.
    pub fn sphere(
        &mut self,
        centre: &Point3<f64>,
        radius: f64,
        color: LinearRgba,
        shading: f32,
    ) -> &mut Self {
        self.primitive(
            Primitive::Sphere,
            &Isometry3::translation(centre.x, centre.y, centre.z),
            Vector3::repeat(radius),
            color,
            shading,
        )
    }

    /// A cone with its base circle centred on `base` and its tip at `apex`.
    pub fn cone(
        &mut self,
        base: &Point3<f64>,
        apex: &Point3<f64>,
        radius: f64,
        color: LinearRgba,
        shading: f32,
    ) -> &mut Self {
        let axis = apex - base;
        let len = axis.norm();
        if len < 1e-9 {
            return self;
        }
        let pose = Isometry3::from_parts(Translation3::from(base.coords), z_to(&(axis / len)));
        self.primitive(
            Primitive::Cone,
            &pose,
            Vector3::new(radius, radius, len),
            color,
            shading,
        )
    }

    /// A tube from `a` to `b` (a thin cylinder: real geometry that keeps its width).
    pub fn segment(
        &mut self,
        a: &Point3<f64>,
        b: &Point3<f64>,
        radius: f64,
        color: LinearRgba,
        shading: f32,
    ) -> &mut Self {
        let d = b - a;
        let len = d.norm();
        if len < 1e-9 {
            return self;
        }
        let mid = a + 0.5 * d;
        let pose = Isometry3::from_parts(Translation3::from(mid.coords), z_to(&(d / len)));
        self.primitive(
            Primitive::Cylinder,
            &pose,
            Vector3::new(radius, radius, 0.5 * len),
            color,
            shading,
        )
    }

    /// A polyline as tubes with round joints. Consecutive points closer than a tenth of the
    /// radius are merged, so dense trails stay cheap.
    pub fn polyline(
        &mut self,
        points: &[Point3<f64>],
        radius: f64,
        color: LinearRgba,
        shading: f32,
    ) -> &mut Self {
        let mut last: Option<Point3<f64>> = None;
        for p in points.iter().filter(|p| p.iter().all(|v| v.is_finite())) {
            match last {
                None => {
                    self.primitive(
                        Primitive::CoarseSphere,
                        &Isometry3::translation(p.x, p.y, p.z),
                        Vector3::repeat(radius),
                        color,
                        shading,
                    );
                    last = Some(*p);
                }
                Some(l) if (p - l).norm() >= 0.1 * radius.max(1e-4) => {
                    self.segment(&l, p, radius, color, shading);
                    self.primitive(
                        Primitive::CoarseSphere,
                        &Isometry3::translation(p.x, p.y, p.z),
                        Vector3::repeat(radius),
                        color,
                        shading,
                    );
                    last = Some(*p);
                }
                Some(_) => {}
            }
        }
        self
    }

    /// A mesh with a pose and per-axis scale.
    pub fn mesh(
        &mut self,
        mesh: Arc<CpuMesh>,
        pose: &Isometry3<f64>,
        scale: Vector3<f64>,
        color: LinearRgba,
    ) -> &mut Self {
        self.push(DrawItem {
            mesh: MeshRef::Mesh(mesh),
            world_from_mesh: scaled(pose, scale),
            color,
            shading: 1.0,
        })
    }

    /// A 3-D cross (two diagonal bars in each of the x–z and y–z planes): the "refused"
    /// marker, readable from any side.
    pub fn cross(
        &mut self,
        centre: &Point3<f64>,
        size: f64,
        thickness: f64,
        color: LinearRgba,
    ) -> &mut Self {
        let quarter = std::f64::consts::FRAC_PI_4;
        for (axis, angle) in [
            (Vector3::y_axis(), quarter),
            (Vector3::y_axis(), -quarter),
            (Vector3::x_axis(), quarter),
            (Vector3::x_axis(), -quarter),
        ] {
            let pose = Isometry3::from_parts(
                Translation3::from(centre.coords),
                UnitQuaternion::from_axis_angle(&axis, angle),
            );
            self.primitive(
                Primitive::Cube,
                &pose,
                Vector3::new(thickness, thickness, 0.5 * size),
                color,
                MARKER_SHADING,
            );
        }
        self
    }

    /// A flat disc lying on the horizontal plane through `centre`.
    pub fn disc(
        &mut self,
        centre: &Point3<f64>,
        radius: f64,
        thickness: f64,
        color: LinearRgba,
    ) -> &mut Self {
        let pose = Isometry3::translation(centre.x, centre.y, centre.z + 0.5 * thickness);
        self.primitive(
            Primitive::Cylinder,
            &pose,
            Vector3::new(radius, radius, 0.5 * thickness),
            color,
            MARKER_SHADING,
        )
    }

    /// An image-space rectangle outline.
    pub fn overlay_box(&mut self, b: OverlayBox) -> &mut Self {
        self.list.overlay_boxes.push(b);
        self
    }

    /// A text label at a world point.
    pub fn label(
        &mut self,
        world: Point3<f64>,
        text: impl Into<String>,
        kind: LabelKind,
        color: LinearRgba,
    ) -> &mut Self {
        self.list.labels.push(Label {
            world: [world.x, world.y, world.z],
            text: text.into(),
            kind,
            color,
        });
        self
    }

    /// Records something that was worked around.
    pub fn warn(&mut self, warning: impl Into<String>) -> &mut Self {
        let w = warning.into();
        if !self.list.warnings.contains(&w) {
            tracing::warn!(warning = %w, "draw list");
            self.list.warnings.push(w);
        }
        self
    }

    /// Number of items so far.
    pub fn len(&self) -> usize {
        self.list.items.len()
    }

    /// Whether no item was added yet.
    pub fn is_empty(&self) -> bool {
        self.list.items.is_empty()
    }

    /// The finished list.
    pub fn build(self) -> DrawList {
        self.list
    }
}

/// A yaw rotation about world z.
pub fn yaw(angle: f64) -> UnitQuaternion<f64> {
    UnitQuaternion::from_rotation_matrix(&Rotation3::from_axis_angle(&Vector3::z_axis(), angle))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn segment_spans_its_end_points() {
        let mut b = DrawListBuilder::new();
        let (a, c) = (Point3::new(0.0, 0.0, 0.0), Point3::new(1.0, 2.0, 2.0));
        b.segment(&a, &c, 0.01, [1.0; 4], 1.0);
        let list = b.build();
        let m = list.items[0].world_from_mesh.cast::<f64>();
        let top = m.transform_point(&Point3::new(0.0, 0.0, 1.0));
        let bottom = m.transform_point(&Point3::new(0.0, 0.0, -1.0));
        assert!((top - c).norm() < 1e-5 && (bottom - a).norm() < 1e-5);
    }

    #[test]
    fn downward_segments_and_dense_polylines() {
        let mut b = DrawListBuilder::new();
        b.segment(
            &Point3::new(0.0, 0.0, 1.0),
            &Point3::origin(),
            0.01,
            [1.0; 4],
            1.0,
        );
        let pts: Vec<_> = (0..100)
            .map(|i| Point3::new(i as f64 * 1e-5, 0.0, 0.0))
            .collect();
        b.polyline(&pts, 0.01, [1.0; 4], 1.0);
        let list = b.build();
        assert!(
            list.items.len() <= 3,
            "dense points merge: {}",
            list.items.len()
        );
        assert!(list.items[0].world_from_mesh.iter().all(|v| v.is_finite()));
    }
}
