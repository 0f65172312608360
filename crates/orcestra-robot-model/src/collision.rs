//! The collision model of a robot: every link's collision shapes — URDF primitives, and the
//! convex hull of every collision mesh (STL, OBJ, COLLADA, read by [`crate::mesh`]) — with
//! their link-frame poses, built once per model. Validation's sweeps and grounding turn them
//! into parry shapes, the physics twin into rapier colliders: one geometry for all three.

use std::path::{Path, PathBuf};
use std::sync::Arc;

use nalgebra::{Isometry3, Point3, Vector3};
use parry3d_f64::math::Vector;
use parry3d_f64::shape::ConvexPolyhedron;

use crate::mesh::load_mesh;
use crate::tree::{Geometry, LeftOutReason, LinkId, ModelWarning, RobotDescription};

/// The convex hull of a collision mesh, in the shape frame (the URDF `<mesh scale>`
/// applied), metres.
#[derive(Debug, Clone)]
pub struct ConvexHull {
    source: PathBuf,
    vertices: Vec<Point3<f64>>,
    polyhedron: ConvexPolyhedron,
}

impl ConvexHull {
    /// The hull of `points`; `None` when they span no volume (fewer than four points off
    /// one plane) or are not finite.
    pub fn from_points(source: &Path, points: &[Point3<f64>]) -> Option<ConvexHull> {
        if points
            .iter()
            .any(|p| !p.coords.iter().all(|v| v.is_finite()))
        {
            return None;
        }
        let parry_points: Vec<Vector> = points.iter().map(|p| Vector::new(p.x, p.y, p.z)).collect();
        let polyhedron = ConvexPolyhedron::from_convex_hull(&parry_points)?;
        let vertices = polyhedron
            .points()
            .iter()
            .map(|v| Point3::new(v.x, v.y, v.z))
            .collect::<Vec<_>>();
        (vertices.len() >= 4).then(|| ConvexHull {
            source: source.to_path_buf(),
            vertices,
            polyhedron,
        })
    }

    /// The mesh file the hull was taken of.
    pub fn source(&self) -> &Path {
        &self.source
    }

    /// The hull's vertices, shape frame, m.
    pub fn vertices(&self) -> &[Point3<f64>] {
        &self.vertices
    }

    /// The hull as a parry shape (grounding and validation query it; the twin's rapier
    /// collider is built from the same vertices).
    pub fn polyhedron(&self) -> &ConvexPolyhedron {
        &self.polyhedron
    }
}

/// One collision solid, SI units, centred on its shape frame; cylinders and capsules run
/// along the frame's z axis (as in URDF).
#[derive(Debug, Clone)]
pub enum CollisionGeometry {
    /// Box with half side lengths along x, y, z.
    Box {
        /// Half extents, m.
        half_extents: Vector3<f64>,
    },
    /// Cylinder along z.
    Cylinder {
        /// Radius, m.
        radius: f64,
        /// Full length, m.
        length: f64,
    },
    /// Capsule along z.
    Capsule {
        /// Radius, m.
        radius: f64,
        /// Length of the cylindrical part, m.
        length: f64,
    },
    /// Sphere.
    Sphere {
        /// Radius, m.
        radius: f64,
    },
    /// The convex hull of a mesh (shared between every user of the model).
    ConvexHull(Arc<ConvexHull>),
}

impl CollisionGeometry {
    /// A URDF primitive as a collision solid: `None` for meshes (see
    /// [`CollisionModel::build`]) and for sizes that are zero, negative or not finite.
    pub fn from_primitive(geometry: &Geometry) -> Option<CollisionGeometry> {
        let (solid, sizes) = match geometry {
            Geometry::Box { half_extents } => (
                CollisionGeometry::Box {
                    half_extents: *half_extents,
                },
                vec![half_extents.x, half_extents.y, half_extents.z],
            ),
            Geometry::Cylinder { radius, length } => (
                CollisionGeometry::Cylinder {
                    radius: *radius,
                    length: *length,
                },
                vec![*radius, *length],
            ),
            // A zero-length capsule is a sphere: only the radius must be positive.
            Geometry::Capsule { radius, length } => (
                CollisionGeometry::Capsule {
                    radius: *radius,
                    length: *length,
                },
                vec![*radius, length + radius],
            ),
            Geometry::Sphere { radius } => {
                (CollisionGeometry::Sphere { radius: *radius }, vec![*radius])
            }
            Geometry::Mesh { .. } => return None,
        };
        sizes
            .iter()
            .all(|s| s.is_finite() && *s > 0.0)
            .then_some(solid)
    }

    /// World z of the solid's lowest point at `world_from_shape`.
    pub fn lowest_z(&self, world_from_shape: &Isometry3<f64>) -> f64 {
        let c = world_from_shape.translation.vector.z;
        let r = world_from_shape.rotation.to_rotation_matrix();
        // Row 2 of R: how each shape axis projects on world z.
        let (zx, zy, zz) = (r[(2, 0)].abs(), r[(2, 1)].abs(), r[(2, 2)].abs());
        let half_depth = match self {
            CollisionGeometry::Box { half_extents: h } => zx * h.x + zy * h.y + zz * h.z,
            CollisionGeometry::Cylinder { radius, length } => {
                zz * 0.5 * length + radius * (1.0 - zz * zz).max(0.0).sqrt()
            }
            CollisionGeometry::Capsule { radius, length } => zz * 0.5 * length + radius,
            CollisionGeometry::Sphere { radius } => *radius,
            CollisionGeometry::ConvexHull(hull) => {
                return hull
                    .vertices()
                    .iter()
                    .map(|p| (world_from_shape * p).z)
                    .fold(f64::INFINITY, f64::min);
            }
        };
        c - half_depth
    }

    /// Points on the solid's outline (box corners, 16 points round each end of a cylinder
    /// or capsule with the capsule's poles, a sphere's lowest point, a hull's vertices) at
    /// `world_from_shape`: what a support polygon is taken of.
    pub fn outline_points(&self, world_from_shape: &Isometry3<f64>) -> Vec<Point3<f64>> {
        let local: Vec<Point3<f64>> = match self {
            CollisionGeometry::Box { half_extents: h } => {
                let mut v = Vec::with_capacity(8);
                for sx in [-1.0, 1.0] {
                    for sy in [-1.0, 1.0] {
                        for sz in [-1.0, 1.0] {
                            v.push(Point3::new(sx * h.x, sy * h.y, sz * h.z));
                        }
                    }
                }
                v
            }
            CollisionGeometry::Cylinder { radius, length }
            | CollisionGeometry::Capsule { radius, length } => {
                let mut v: Vec<Point3<f64>> = (0..16)
                    .flat_map(|k| {
                        let a = k as f64 * std::f64::consts::TAU / 16.0;
                        [-0.5, 0.5]
                            .map(|s| Point3::new(radius * a.cos(), radius * a.sin(), s * length))
                    })
                    .collect();
                if matches!(self, CollisionGeometry::Capsule { .. }) {
                    let pole = 0.5 * length + radius;
                    v.extend([Point3::new(0.0, 0.0, -pole), Point3::new(0.0, 0.0, pole)]);
                }
                v
            }
            CollisionGeometry::Sphere { radius } => {
                let down = world_from_shape.rotation.inverse() * -Vector3::z();
                vec![Point3::from(down * *radius)]
            }
            CollisionGeometry::ConvexHull(hull) => hull.vertices().to_vec(),
        };
        local.iter().map(|p| world_from_shape * p).collect()
    }
}

/// One collision solid of a link.
#[derive(Debug, Clone)]
pub struct CollisionShape {
    /// Shape frame in the link frame.
    pub link_from_shape: Isometry3<f64>,
    /// The solid.
    pub geometry: CollisionGeometry,
}

/// Every link's collision solids (index = [`LinkId`]), built once per model.
#[derive(Debug, Clone, Default)]
pub struct CollisionModel {
    links: Vec<Vec<CollisionShape>>,
    warnings: Vec<ModelWarning>,
}

impl CollisionModel {
    /// The collision model of a description: primitives as they are, each mesh as the convex
    /// hull of its vertices (scaled). A mesh that cannot be read or spans no volume, and a
    /// degenerate primitive, is left out with a [`ModelWarning::CollisionLeftOut`].
    pub fn build(description: &RobotDescription) -> CollisionModel {
        let mut warnings = Vec::new();
        let links = description
            .links
            .iter()
            .map(|link| {
                link.collisions
                    .iter()
                    .filter_map(|shape| match solid(&shape.geometry) {
                        Ok(geometry) => Some(CollisionShape {
                            link_from_shape: shape.link_from_shape,
                            geometry,
                        }),
                        Err(reason) => {
                            tracing::warn!(link = %link.name, %reason, "collision shape left out");
                            warnings.push(ModelWarning::CollisionLeftOut {
                                link: link.name.clone(),
                                reason,
                            });
                            None
                        }
                    })
                    .collect()
            })
            .collect();
        CollisionModel { links, warnings }
    }

    /// The collision solids of one link (empty for an unknown id).
    pub fn link_shapes(&self, link: LinkId) -> &[CollisionShape] {
        self.links.get(link).map_or(&[], Vec::as_slice)
    }

    /// Whether the link has any collision solid.
    pub fn has_shapes(&self, link: LinkId) -> bool {
        !self.link_shapes(link).is_empty()
    }

    /// What was left out, and why.
    pub fn warnings(&self) -> &[ModelWarning] {
        &self.warnings
    }

    /// World z of the lowest point of one link's solids at `world_from_link`.
    pub fn link_lowest_z(&self, link: LinkId, world_from_link: &Isometry3<f64>) -> Option<f64> {
        self.link_shapes(link)
            .iter()
            .map(|s| s.geometry.lowest_z(&(world_from_link * s.link_from_shape)))
            .reduce(f64::min)
    }

    /// World z of the robot's lowest collision point, given every link's world pose
    /// (`None` when it has no collision solid).
    pub fn lowest_z(&self, world_from_links: &[Isometry3<f64>]) -> Option<f64> {
        world_from_links
            .iter()
            .enumerate()
            .filter_map(|(id, pose)| self.link_lowest_z(id, pose))
            .reduce(f64::min)
    }

    /// Outline points of every solid lying within `band_m` of the robot's lowest collision
    /// point: where the robot stands (the feet's soles, the tyres' contact lines).
    pub fn support_points(
        &self,
        world_from_links: &[Isometry3<f64>],
        band_m: f64,
    ) -> Vec<Point3<f64>> {
        let points: Vec<Point3<f64>> = world_from_links
            .iter()
            .enumerate()
            .flat_map(|(id, pose)| {
                self.link_shapes(id)
                    .iter()
                    .flat_map(move |s| s.geometry.outline_points(&(pose * s.link_from_shape)))
            })
            .collect();
        let lowest = points.iter().map(|p| p.z).fold(f64::INFINITY, f64::min);
        points
            .into_iter()
            .filter(|p| p.z <= lowest + band_m)
            .collect()
    }
}

fn solid(geometry: &Geometry) -> Result<CollisionGeometry, LeftOutReason> {
    if let Geometry::Mesh { path, scale } = geometry {
        let mesh = load_mesh(path).map_err(|e| LeftOutReason::MeshUnreadable {
            path: path.clone(),
            detail: e.to_string(),
        })?;
        let points: Vec<Point3<f64>> = mesh
            .vertices()
            .map(|v| {
                Point3::new(
                    v[0] as f64 * scale.x,
                    v[1] as f64 * scale.y,
                    v[2] as f64 * scale.z,
                )
            })
            .collect();
        return ConvexHull::from_points(path, &points)
            .map(|h| CollisionGeometry::ConvexHull(Arc::new(h)))
            .ok_or_else(|| LeftOutReason::NoVolume { path: path.clone() });
    }
    CollisionGeometry::from_primitive(geometry).ok_or(LeftOutReason::DegeneratePrimitive)
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::UnitQuaternion;

    #[test]
    fn lowest_points_of_turned_solids() {
        let turned = Isometry3::from_parts(
            nalgebra::Translation3::new(0.0, 0.0, 1.0),
            UnitQuaternion::from_euler_angles(std::f64::consts::FRAC_PI_2, 0.0, 0.0),
        );
        let cylinder = CollisionGeometry::Cylinder {
            radius: 0.1,
            length: 1.0,
        };
        // Lying on its side: the radius, not half the length, is below the centre.
        assert!((cylinder.lowest_z(&turned) - 0.9).abs() < 1e-12);
        let cube: Vec<Point3<f64>> = [-1.0, 1.0]
            .iter()
            .flat_map(|&x| [-1.0, 1.0].map(move |y| (x, y)))
            .flat_map(|(x, y)| [-1.0, 1.0].map(move |z| Point3::new(x, y, z) * 0.5))
            .collect();
        let hull = ConvexHull::from_points(Path::new("cube"), &cube).expect("a cube spans volume");
        assert_eq!(hull.vertices().len(), 8);
        let solid = CollisionGeometry::ConvexHull(Arc::new(hull));
        assert!((solid.lowest_z(&Isometry3::translation(0.0, 0.0, 2.0)) - 1.5).abs() < 1e-12);
        let flat = [
            Point3::origin(),
            Point3::new(1.0, 0.0, 0.0),
            Point3::new(0.0, 1.0, 0.0),
        ];
        assert!(ConvexHull::from_points(Path::new("flat"), &flat).is_none());
    }
}
