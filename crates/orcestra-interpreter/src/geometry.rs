//! Scene geometry the interpreter needs: object boxes, what an object stands on, projecting
//! objects into the camera image (Qwen3-VL 0–1000 coordinates), free placement spots on a
//! table, and where a mobile base stops in front of something.

use nalgebra::{Point3, Vector3};
use orcestra_plan::{Camera, ImageRef, LabelledObject, ObjectShape, Scene, SupportSurface, yaw_of};

use crate::robots::{Body, planar_distance};

/// Clearance kept between a placed object and anything else on the table, and from the
/// table's edge, m.
pub const PLACE_MARGIN_M: f64 = 0.03;
/// Spacing of the candidate grid when searching a free placement spot, m.
pub const PLACE_GRID_M: f64 = 0.02;
/// An object whose bottom is within this of a surface's top stands on it, m.
const SUPPORT_TOLERANCE_M: f64 = 0.03;

/// Object centre in the world.
pub(crate) fn centre(obj: &LabelledObject) -> Point3<f64> {
    Point3::from(obj.world_from_object.translation.vector)
}

/// The 8 corners of the object's bounding box, world frame.
pub(crate) fn corners(obj: &LabelledObject) -> [Point3<f64>; 8] {
    let h = obj.shape.half_extents();
    let mut out = [Point3::origin(); 8];
    for (k, c) in out.iter_mut().enumerate() {
        let s = |bit: usize| if k & bit == 0 { -1.0 } else { 1.0 };
        *c = obj.world_from_object * Point3::new(s(1) * h[0], s(2) * h[1], s(4) * h[2]);
    }
    out
}

/// World axis-aligned bounding box `(min, max)`.
pub(crate) fn aabb(obj: &LabelledObject) -> (Point3<f64>, Point3<f64>) {
    let c = corners(obj);
    let mut lo = c[0];
    let mut hi = c[0];
    for p in &c[1..] {
        lo = lo.inf(p);
        hi = hi.sup(p);
    }
    (lo, hi)
}

/// Horizontal radius of the object's world box (half of its xy diagonal), m.
pub(crate) fn planar_radius(obj: &LabelledObject) -> f64 {
    let (lo, hi) = aabb(obj);
    0.5 * ((hi.x - lo.x).powi(2) + (hi.y - lo.y).powi(2)).sqrt()
}

/// What an object stands on.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Support {
    /// The support surface with this index.
    Surface(usize),
    /// The floor.
    Floor,
    /// Nothing known (floating, or stacked on another object).
    Unknown,
}

/// What an object stands on: the surface under its centre whose top lies between the
/// object's bottom (within a tolerance) and its top — an object modelled slightly into the
/// table still stands on it — else the floor when its bottom is at floor height.
pub(crate) fn support(scene: &Scene, obj: &LabelledObject) -> Support {
    let c = centre(obj);
    let (lo, hi) = aabb(obj);
    let bottom = lo.z;
    let on = scene.surfaces.iter().position(|s| {
        s.contains_xy(c.x, c.y) && bottom <= s.height + SUPPORT_TOLERANCE_M && hi.z > s.height
    });
    match on {
        Some(i) => Support::Surface(i),
        None if (bottom - scene.floor.height).abs() <= SUPPORT_TOLERANCE_M => Support::Floor,
        None => Support::Unknown,
    }
}

/// Projects a world point into the image, Qwen3-VL normalized 0–1000 (unclamped); `None`
/// behind the camera or for unusable numbers ([`orcestra_plan::image`]).
pub(crate) fn project(camera: &Camera, p: &Point3<f64>) -> Option<[f64; 2]> {
    orcestra_plan::image::project_to_normalized(camera, p)
}

fn round_down(x: f64) -> f64 {
    (x * 10.0).floor() / 10.0
}

fn round_up(x: f64) -> f64 {
    (x * 10.0).ceil() / 10.0
}

/// The image reference of an object: the 2-D box of its 8 projected bounding-box corners,
/// clamped to [0, 1000] and rounded outward to 0.1, when all corners lie in front of the
/// camera and the box overlaps the image; else the projected centre as a point when the
/// centre is in front and inside the image; else `None` (not in view).
pub(crate) fn image_ref(camera: &Camera, obj: &LabelledObject) -> Option<ImageRef> {
    let projected: Option<Vec<[f64; 2]>> =
        corners(obj).iter().map(|c| project(camera, c)).collect();
    const MAX: f64 = orcestra_plan::image::NORMALIZED_MAX;
    let inside = |v: f64| (0.0..=MAX).contains(&v);
    match projected {
        Some(pts) => {
            let (mut x1, mut y1, mut x2, mut y2) = (f64::MAX, f64::MAX, f64::MIN, f64::MIN);
            for [u, v] in pts {
                x1 = x1.min(u);
                y1 = y1.min(v);
                x2 = x2.max(u);
                y2 = y2.max(v);
            }
            if x2 <= 0.0 || y2 <= 0.0 || x1 >= MAX || y1 >= MAX {
                return None;
            }
            let c = |v: f64| v.clamp(0.0, MAX);
            Some(ImageRef::Bbox([
                round_down(c(x1)),
                round_down(c(y1)),
                round_up(c(x2)),
                round_up(c(y2)),
            ]))
        }
        None => {
            let [u, v] = project(camera, &centre(obj))?;
            (inside(u) && inside(v))
                .then(|| ImageRef::Point([(u * 10.0).round() / 10.0, (v * 10.0).round() / 10.0]))
        }
    }
}

/// A placement spot on a surface.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Spot {
    /// World `[x, y]`.
    pub xy: [f64; 2],
    /// Whether it keeps clear of every object and robot base.
    pub free: bool,
    /// Whether the arm comfortably reaches it.
    pub reachable: bool,
}

/// Something a placement keeps clear of: world `[x, y]` and radius, m.
pub(crate) type Obstacle = ([f64; 2], f64);

/// Obstacles near a surface's top: objects standing there or reaching up to it (except
/// `exclude`), and every robot base.
pub(crate) fn obstacles(
    scene: &Scene,
    surface: &SupportSurface,
    exclude: &[usize],
) -> Vec<Obstacle> {
    let mut out = Vec::new();
    for (i, o) in scene.objects.iter().enumerate() {
        if exclude.contains(&i) {
            continue;
        }
        let (lo, hi) = aabb(o);
        if hi.z > surface.height - 0.05 && lo.z < surface.height + 0.5 {
            let c = centre(o);
            out.push(([c.x, c.y], planar_radius(o)));
        }
    }
    for (i, r) in scene.robots.iter().enumerate() {
        if let Some(b) = crate::robots::body(scene, i) {
            let t = r.world_from_base.translation.vector;
            out.push(([t.x, t.y], b.footprint));
        }
    }
    out
}

/// Preferred distance of a placement spot from the arm's base, as a fraction of its reach.
pub const PREFERRED_PLACE_RADIUS: f64 = 0.6;

/// The placement spot on `surface` for an object of planar `radius`, placed with its TCP at
/// height `z`: on a grid (spacing [`PLACE_GRID_M`], coarser on tables over 4 m) inset from
/// the edges by the radius plus
/// [`PLACE_MARGIN_M`], the free spot the arm comfortably reaches that is nearest
/// [`PREFERRED_PLACE_RADIUS`] of its reach from its base; else the free spot nearest its reach centre; else the surface centre.
pub(crate) fn place_spot(
    surface: &SupportSurface,
    body: &Body,
    radius: f64,
    z: f64,
    obstacles: &[Obstacle],
) -> Spot {
    let inset = radius + PLACE_MARGIN_M;
    let (hx, hy) = (
        (surface.half_extents[0] - inset).max(0.0),
        (surface.half_extents[1] - inset).max(0.0),
    );
    let (s, c) = surface.yaw.sin_cos();
    // At most 201 × 201 candidates: a huge table gets a coarser grid.
    let grid = PLACE_GRID_M.max(hx.max(hy) / 100.0);
    let steps = |h: f64| ((h / grid).floor() as i64).clamp(0, 100);
    let (nx, ny) = (steps(hx), steps(hy));
    let mut best_reach: Option<(f64, [f64; 2])> = None;
    let mut best_free: Option<(f64, [f64; 2])> = None;
    for i in -nx..=nx {
        for j in -ny..=ny {
            let (lx, ly) = (i as f64 * grid, j as f64 * grid);
            let xy = [
                surface.centre[0] + c * lx - s * ly,
                surface.centre[1] + s * lx + c * ly,
            ];
            let free = obstacles.iter().all(|(o, r)| {
                ((xy[0] - o[0]).powi(2) + (xy[1] - o[1]).powi(2)).sqrt()
                    > radius + r + PLACE_MARGIN_M
            });
            if !free {
                continue;
            }
            let p = Point3::new(xy[0], xy[1], z);
            if body.comfortably_reaches(&p) {
                // Prefer the middle of the comfortable band: an arm folded tight against its
                // base risks hitting itself, one stretched out risks the reach limit.
                let d =
                    (planar_distance(&body.base, &p) - PREFERRED_PLACE_RADIUS * body.reach).abs();
                if best_reach.is_none_or(|(bd, _)| d < bd - 1e-12) {
                    best_reach = Some((d, xy));
                }
            }
            let d = (p - body.reach_centre).norm();
            if best_free.is_none_or(|(bd, _)| d < bd - 1e-12) {
                best_free = Some((d, xy));
            }
        }
    }
    match (best_reach, best_free) {
        (Some((_, xy)), _) => Spot {
            xy,
            free: true,
            reachable: true,
        },
        (None, Some((_, xy))) => Spot {
            xy,
            free: true,
            reachable: false,
        },
        (None, None) => Spot {
            xy: surface.centre,
            free: false,
            reachable: false,
        },
    }
}

/// A floor footprint to stop in front of.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Footprint {
    /// Rectangle with half extents, rotated by yaw about its centre.
    Rect {
        centre: [f64; 2],
        half: [f64; 2],
        yaw: f64,
    },
    /// Circle.
    Circle { centre: [f64; 2], radius: f64 },
}

impl Footprint {
    /// The footprint of an object (round shapes are circles).
    pub(crate) fn of_object(obj: &LabelledObject) -> Self {
        let c = centre(obj);
        match &obj.shape {
            ObjectShape::Sphere { radius } | ObjectShape::Cylinder { radius, .. } => {
                Footprint::Circle {
                    centre: [c.x, c.y],
                    radius: *radius,
                }
            }
            shape => {
                let h = shape.half_extents();
                Footprint::Rect {
                    centre: [c.x, c.y],
                    half: [h[0], h[1]],
                    yaw: yaw_of(&obj.world_from_object),
                }
            }
        }
    }

    /// The footprint of a table.
    pub(crate) fn of_surface(s: &SupportSurface) -> Self {
        Footprint::Rect {
            centre: s.centre,
            half: s.half_extents,
            yaw: s.yaw,
        }
    }

    fn centre(&self) -> [f64; 2] {
        match self {
            Footprint::Rect { centre, .. } | Footprint::Circle { centre, .. } => *centre,
        }
    }

    /// Distance from the centre to the boundary along the unit direction `d`.
    fn reach_along(&self, d: [f64; 2]) -> f64 {
        match self {
            Footprint::Circle { radius, .. } => *radius,
            Footprint::Rect { half, yaw, .. } => {
                let (s, c) = yaw.sin_cos();
                let local = [c * d[0] + s * d[1], -s * d[0] + c * d[1]];
                (0..2)
                    .filter(|&k| local[k].abs() > 1e-9)
                    .map(|k| half[k] / local[k].abs())
                    .fold(f64::INFINITY, f64::min)
            }
        }
    }
}

/// Where a base driving from `from` towards `target` stops: on the line between them,
/// `stand_off` before the target's boundary.
pub(crate) fn stop_point(from: [f64; 2], target: &Footprint, stand_off: f64) -> [f64; 2] {
    let c = target.centre();
    let v = Vector3::new(c[0] - from[0], c[1] - from[1], 0.0);
    let len = v.norm();
    let d = if len > 1e-9 {
        [v.x / len, v.y / len]
    } else {
        [1.0, 0.0]
    };
    let back = target.reach_along(d) + stand_off;
    if len <= back {
        return from;
    }
    [c[0] - d[0] * back, c[1] - d[1] * back]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stop_point_stops_short_of_a_box() {
        let f = Footprint::Rect {
            centre: [2.0, 0.0],
            half: [0.25, 0.2],
            yaw: 0.0,
        };
        let p = stop_point([0.0, 0.0], &f, 0.5);
        assert!((p[0] - 1.25).abs() < 1e-12 && p[1].abs() < 1e-12, "{p:?}");
        let c = Footprint::Circle {
            centre: [0.0, 1.0],
            radius: 0.3,
        };
        assert_eq!(stop_point([0.0, 0.5], &c, 0.5), [0.0, 0.5]);
    }
}
