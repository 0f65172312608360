//! Horizontal footprints and vertical ranges of objects and supports: the plan-view
//! geometry placements are checked with (rotated rectangles and circles in world xy).

use nalgebra::{Isometry3, Vector2, Vector3};
use orcestra_plan::{Floor, LabelledObject, ObjectShape, SupportSurface, yaw_of};

/// Cosine of the largest tilt at which an object's z axis still counts as vertical (5°).
pub const UPRIGHT_COS: f64 = 0.996_194_698_091_745_5;

/// A region of the horizontal plane, world xy, m.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Footprint {
    /// A rectangle rotated by `yaw` about world z.
    Rect {
        /// Centre, world xy.
        centre: Vector2<f64>,
        /// Half side lengths along its own x and y.
        half_extents: Vector2<f64>,
        /// Rotation about world z, rad.
        yaw: f64,
    },
    /// A disc.
    Circle {
        /// Centre, world xy.
        centre: Vector2<f64>,
        /// Radius.
        radius: f64,
    },
}

impl Footprint {
    /// Its centre, world xy.
    pub fn centre(&self) -> Vector2<f64> {
        match self {
            Footprint::Rect { centre, .. } | Footprint::Circle { centre, .. } => *centre,
        }
    }

    /// The rectangle's own x and y axes in world xy.
    fn rect_axes(yaw: f64) -> (Vector2<f64>, Vector2<f64>) {
        let (s, c) = yaw.sin_cos();
        (Vector2::new(c, s), Vector2::new(-s, c))
    }

    /// The rectangle's corners (counter-clockwise), or `None` for a circle.
    pub fn corners(&self) -> Option<[Vector2<f64>; 4]> {
        let Footprint::Rect {
            centre,
            half_extents,
            yaw,
        } = self
        else {
            return None;
        };
        let (ax, ay) = Self::rect_axes(*yaw);
        let (ex, ey) = (ax * half_extents.x, ay * half_extents.y);
        Some([
            centre - ex - ey,
            centre + ex - ey,
            centre + ex + ey,
            centre - ex + ey,
        ])
    }

    /// How far the footprint reaches from its centre along the unit direction `dir`, m
    /// (its support function).
    pub fn half_extent_along(&self, dir: &Vector2<f64>) -> f64 {
        match self {
            Footprint::Rect {
                half_extents, yaw, ..
            } => {
                let (ax, ay) = Self::rect_axes(*yaw);
                dir.dot(&ax).abs() * half_extents.x + dir.dot(&ay).abs() * half_extents.y
            }
            Footprint::Circle { radius, .. } => *radius,
        }
    }

    /// Signed clearance of the point `p` from the footprint's boundary: positive inside
    /// (how far it lies inside), negative outside (how far outside). Exact for circles and
    /// for points inside a rectangle; outside a rectangle the negated distance.
    pub fn inner_clearance(&self, p: &Vector2<f64>) -> f64 {
        match self {
            Footprint::Circle { centre, radius } => radius - (p - centre).norm(),
            Footprint::Rect {
                centre,
                half_extents,
                yaw,
            } => {
                let (ax, ay) = Self::rect_axes(*yaw);
                let d = p - centre;
                let (lx, ly) = (d.dot(&ax).abs(), d.dot(&ay).abs());
                let (ox, oy) = (lx - half_extents.x, ly - half_extents.y);
                if ox <= 0.0 && oy <= 0.0 {
                    -ox.max(oy)
                } else {
                    -(ox.max(0.0).hypot(oy.max(0.0)))
                }
            }
        }
    }

    /// Whether the point lies on the footprint (boundary included).
    pub fn contains(&self, p: &Vector2<f64>) -> bool {
        self.inner_clearance(p) >= -1e-12
    }

    /// Whether `inner` lies inside this footprint at least `margin` from its edges.
    pub fn holds(&self, inner: &Footprint, margin: f64) -> bool {
        match inner {
            Footprint::Rect { .. } => inner
                .corners()
                .into_iter()
                .flatten()
                .all(|c| self.inner_clearance(&c) >= margin - 1e-12),
            Footprint::Circle { centre, radius } => match self {
                Footprint::Circle { .. } => self.inner_clearance(centre) >= radius + margin - 1e-12,
                Footprint::Rect { .. } => self.inner_clearance(centre) >= radius + margin - 1e-12,
            },
        }
    }

    /// Clear distance between two footprints in the plane, m (0 when they overlap).
    pub fn distance_to(&self, other: &Footprint) -> f64 {
        match (self, other) {
            (
                Footprint::Circle {
                    centre: a,
                    radius: ra,
                },
                Footprint::Circle {
                    centre: b,
                    radius: rb,
                },
            ) => ((a - b).norm() - ra - rb).max(0.0),
            (Footprint::Circle { centre, radius }, rect @ Footprint::Rect { .. })
            | (rect @ Footprint::Rect { .. }, Footprint::Circle { centre, radius }) => {
                (-rect.inner_clearance(centre) - radius).max(0.0)
            }
            (Footprint::Rect { .. }, Footprint::Rect { .. }) => rect_distance(self, other),
        }
    }
}

/// Clear distance between two rectangles (0 when they overlap).
fn rect_distance(a: &Footprint, b: &Footprint) -> f64 {
    let (Some(ca), Some(cb)) = (a.corners(), b.corners()) else {
        return 0.0;
    };
    if ca.iter().any(|p| b.contains(p)) || cb.iter().any(|p| a.contains(p)) {
        return 0.0;
    }
    if edges(&ca).any(|ea| edges(&cb).any(|eb| segments_cross(ea, eb))) {
        return 0.0;
    }
    let mut best = f64::INFINITY;
    for p in &ca {
        for e in edges(&cb) {
            best = best.min(point_segment_distance(p, e));
        }
    }
    for p in &cb {
        for e in edges(&ca) {
            best = best.min(point_segment_distance(p, e));
        }
    }
    best
}

type Segment = (Vector2<f64>, Vector2<f64>);

fn edges(c: &[Vector2<f64>; 4]) -> impl Iterator<Item = Segment> + '_ {
    (0..4).map(move |i| (c[i], c[(i + 1) % 4]))
}

fn cross(a: &Vector2<f64>, b: &Vector2<f64>) -> f64 {
    a.x * b.y - a.y * b.x
}

fn segments_cross((p, q): Segment, (r, s): Segment) -> bool {
    let d1 = cross(&(q - p), &(r - p));
    let d2 = cross(&(q - p), &(s - p));
    let d3 = cross(&(s - r), &(p - r));
    let d4 = cross(&(s - r), &(q - r));
    d1 * d2 < 0.0 && d3 * d4 < 0.0
}

fn point_segment_distance(p: &Vector2<f64>, (a, b): Segment) -> f64 {
    let ab = b - a;
    let len2 = ab.norm_squared();
    let t = if len2 > 0.0 {
        ((p - a).dot(&ab) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (p - (a + ab * t)).norm()
}

/// Whether a pose's z axis is vertical (up or down) within 5°.
pub fn is_upright(pose: &Isometry3<f64>) -> bool {
    (pose.rotation * Vector3::z()).z.abs() >= UPRIGHT_COS
}

/// Half extents of the world-axis-aligned box around a shape's box at `pose`.
fn world_aabb_half_extents(pose: &Isometry3<f64>, half: [f64; 3]) -> Vector3<f64> {
    let r = pose.rotation.to_rotation_matrix();
    let m = r.matrix();
    Vector3::from_fn(|i, _| (0..3).map(|j| m[(i, j)].abs() * half[j]).sum())
}

/// The footprint of `shape` standing at `world_from_object`: a rotated rectangle for an
/// upright box or mesh, a disc for an upright cylinder or a sphere, else the rectangle of
/// the world-aligned box around it.
pub fn shape_footprint(shape: &ObjectShape, world_from_object: &Isometry3<f64>) -> Footprint {
    let t = world_from_object.translation.vector;
    let centre = Vector2::new(t.x, t.y);
    let upright = is_upright(world_from_object);
    match shape {
        ObjectShape::Sphere { radius } => Footprint::Circle {
            centre,
            radius: *radius,
        },
        ObjectShape::Cylinder { radius, .. } if upright => Footprint::Circle {
            centre,
            radius: *radius,
        },
        ObjectShape::Box { half_extents } | ObjectShape::Mesh { half_extents, .. } if upright => {
            Footprint::Rect {
                centre,
                half_extents: Vector2::new(half_extents[0], half_extents[1]),
                yaw: yaw_of(world_from_object),
            }
        }
        _ => {
            let h = world_aabb_half_extents(world_from_object, shape.half_extents());
            Footprint::Rect {
                centre,
                half_extents: Vector2::new(h.x, h.y),
                yaw: 0.0,
            }
        }
    }
}

/// Half of the vertical size of `shape` at `world_from_object`, m.
pub fn vertical_half_height(shape: &ObjectShape, world_from_object: &Isometry3<f64>) -> f64 {
    match shape {
        ObjectShape::Sphere { radius } => *radius,
        _ => world_aabb_half_extents(world_from_object, shape.half_extents()).z,
    }
}

/// The vertical range `[bottom, top]` of `shape` at `world_from_object`, world z, m.
pub fn vertical_range(shape: &ObjectShape, world_from_object: &Isometry3<f64>) -> [f64; 2] {
    let z = world_from_object.translation.z;
    let h = vertical_half_height(shape, world_from_object);
    [z - h, z + h]
}

/// An object's footprint where it stands.
pub fn object_footprint(object: &LabelledObject) -> Footprint {
    shape_footprint(&object.shape, &object.world_from_object)
}

/// An object's vertical range `[bottom, top]` where it stands.
pub fn object_vertical_range(object: &LabelledObject) -> [f64; 2] {
    vertical_range(&object.shape, &object.world_from_object)
}

/// A support surface's top face.
pub fn surface_footprint(surface: &SupportSurface) -> Footprint {
    Footprint::Rect {
        centre: Vector2::new(surface.centre[0], surface.centre[1]),
        half_extents: Vector2::new(surface.half_extents[0], surface.half_extents[1]),
        yaw: surface.yaw,
    }
}

/// The floor's usable area.
pub fn floor_footprint(floor: &Floor) -> Footprint {
    Footprint::Rect {
        centre: Vector2::zeros(),
        half_extents: Vector2::new(floor.half_extents[0], floor.half_extents[1]),
        yaw: 0.0,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rect(x: f64, y: f64, hx: f64, hy: f64, yaw: f64) -> Footprint {
        Footprint::Rect {
            centre: Vector2::new(x, y),
            half_extents: Vector2::new(hx, hy),
            yaw,
        }
    }

    #[test]
    fn distances_between_rectangles_and_circles() {
        let a = rect(0.0, 0.0, 0.1, 0.1, 0.0);
        let b = rect(0.3, 0.0, 0.1, 0.1, 0.0);
        assert!((a.distance_to(&b) - 0.1).abs() < 1e-12);
        // Turned by 45°, b's corner reaches 0.1·√2 towards a.
        let b45 = rect(0.3, 0.0, 0.1, 0.1, std::f64::consts::FRAC_PI_4);
        assert!((a.distance_to(&b45) - (0.2 - 0.1 * 2f64.sqrt())).abs() < 1e-12);
        // A cross of two thin rectangles overlaps though no corner lies inside the other.
        let h = rect(0.0, 0.0, 0.5, 0.01, 0.0);
        let v = rect(0.0, 0.0, 0.01, 0.5, 0.0);
        assert_eq!(h.distance_to(&v), 0.0);
        let c = Footprint::Circle {
            centre: Vector2::new(0.0, 0.35),
            radius: 0.05,
        };
        assert!((a.distance_to(&c) - 0.2).abs() < 1e-12);
    }

    #[test]
    fn holding_with_a_margin() {
        let table = rect(0.0, 0.0, 0.5, 0.3, 0.0);
        assert!(table.holds(&rect(0.4, 0.0, 0.09, 0.05, 0.0), 0.01));
        assert!(!table.holds(&rect(0.4, 0.0, 0.095, 0.05, 0.0), 0.01));
        // Turned a quarter, the same box reaches 0.05 along x.
        assert!(table.holds(
            &rect(0.4, 0.0, 0.095, 0.05, std::f64::consts::FRAC_PI_2),
            0.01
        ));
        assert!(
            (rect(0.0, 0.0, 0.1, 0.2, 0.3).half_extent_along(&Vector2::x())
                - (0.3f64.cos() * 0.1 + 0.3f64.sin() * 0.2))
                .abs()
                < 1e-12
        );
    }
}
