//! Placements: where a held object can be put down — upright, its bottom just above a
//! support's top, inside the support's top face and clear of the other objects — at a
//! point, anywhere free on a surface, or by a spatial relation to another object.

use std::f64::consts::{FRAC_PI_2, PI};
use std::sync::Arc;

use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector2, Vector3};
use orcestra_plan::{
    DEFAULT_RELATION_GAP_M, LabelledObject, PlacedRobot, RejectionReason, RelationTarget, Scene,
    SpatialRelation,
};
use orcestra_robot_model::{LoadedTool, ModelRegistry, nominal_body};
use tracing::debug;

use crate::GraspOptions;
use crate::clearance::{first_hit, tool_solids};
use crate::footprint::{
    object_footprint, object_vertical_range, shape_footprint, vertical_half_height,
};
use crate::grasp::{Grasp, find_object};
use crate::relation::relation_frame;
use crate::support::{Support, support_under, surface_or_floor_under};

/// Where to put the held object down.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum PlaceTarget<'a> {
    /// The object's bottom centre at this world point, m.
    Point([f64; 3]),
    /// Anywhere free on the support surface with this id.
    Surface(&'a str),
    /// By a spatial relation to a reference object.
    Relation(&'a RelationTarget),
}

/// One way to put the held object down.
#[derive(Debug, Clone, PartialEq)]
pub struct Placement {
    /// What it stands on: `surface:<id>`, `object:<label>` or `floor`.
    pub support: String,
    /// The object's frame where it will stand (upright).
    pub world_from_object: Isometry3<f64>,
    /// The TCP at the release: `world_from_object · tcp_from_object⁻¹`.
    pub world_from_tcp: Isometry3<f64>,
    /// `lift_m` straight above `world_from_tcp` (the start of the lowering).
    pub world_from_pre_place: Isometry3<f64>,
    /// After the release: `approach_m` back along the TCP's z.
    pub world_from_retreat: Isometry3<f64>,
}

/// How far above a support's top a point target may lie and still mean "on it", m.
pub const MAX_ABOVE_SUPPORT_M: f64 = 0.05;
/// How far below a support's top a point target may lie and still mean "on it", m.
pub const MAX_BELOW_SUPPORT_M: f64 = 0.01;
/// Grid spacing of free-spot search on a surface, m.
pub const SURFACE_GRID_M: f64 = 0.03;
/// Most placements a surface target returns.
pub const MAX_SURFACE_PLACEMENTS: usize = 12;
/// Where on a surface placements are preferred: this fraction of the robot's nominal reach
/// from its base.
pub const PREFERRED_REACH_FRACTION: f64 = 0.55;
/// Most grid points a surface search evaluates (coarser grids on huge surfaces).
const MAX_GRID_POINTS: usize = 4096;

/// The yaw turns of the held object tried at a spot, in preference order.
const YAW_TURNS: [f64; 4] = [0.0, PI, FRAC_PI_2, -FRAC_PI_2];

/// Placement candidates of the object `grasp` holds at `target`, best first.
///
/// The object keeps its pose in the TCP frame and is put down upright, turned about world z
/// by 0, π or ±π/2 from its pose at the grasp; its bottom `release_drop_m` above the
/// support. `index` is the waypoint index named in `UnknownObject`.
pub fn placement_candidates(
    scene: &Scene,
    robot: &PlacedRobot,
    grasp: &Grasp,
    target: &PlaceTarget,
    index: usize,
    options: &GraspOptions,
) -> Result<Vec<Placement>, RejectionReason> {
    let object =
        find_object(scene, &grasp.object).ok_or_else(|| RejectionReason::UnknownObject {
            index,
            label: grasp.object.clone(),
        })?;
    let ctx = Placer {
        scene,
        robot,
        grasp,
        object,
        options,
        world_from_object_at_grasp: grasp.world_from_tcp * grasp.tcp_from_object,
        tool: ModelRegistry::shared().tool_of(robot).ok().flatten(),
    };
    let placements = match target {
        PlaceTarget::Point(p) => ctx.at_point(p, &YAW_TURNS),
        PlaceTarget::Surface(id) => ctx.on_surface(id),
        PlaceTarget::Relation(r) => ctx.by_relation(r, index),
    }?;
    debug!(object = %object.label, count = placements.len(), "placement candidates");
    Ok(placements)
}

/// The point on a support where [`placement_candidates`] puts the object's bottom centre
/// for `target`: the best-ranked candidate's bottom centre (x, y, the support's top z) —
/// what the language path writes into the metric plan as the release waypoint's position.
pub fn placement_point(
    scene: &Scene,
    robot: &PlacedRobot,
    grasp: &Grasp,
    target: &PlaceTarget,
    index: usize,
    options: &GraspOptions,
) -> Result<[f64; 3], RejectionReason> {
    let placements = placement_candidates(scene, robot, grasp, target, index, options)?;
    let best = placements
        .first()
        .ok_or_else(|| RejectionReason::PlacementBlocked {
            label: grasp.object.clone(),
            blocked_by: "every candidate spot".to_owned(),
        })?;
    let object =
        find_object(scene, &grasp.object).ok_or_else(|| RejectionReason::UnknownObject {
            index,
            label: grasp.object.clone(),
        })?;
    let t = best.world_from_object.translation.vector;
    let h = vertical_half_height(&object.shape, &best.world_from_object);
    Ok([t.x, t.y, t.z - h - options.release_drop_m])
}

struct Placer<'a> {
    scene: &'a Scene,
    robot: &'a PlacedRobot,
    grasp: &'a Grasp,
    object: &'a LabelledObject,
    options: &'a GraspOptions,
    world_from_object_at_grasp: Isometry3<f64>,
    /// The robot's tool, when it has one: checked for room at the release.
    tool: Option<Arc<LoadedTool>>,
}

impl Placer<'_> {
    fn label(&self) -> String {
        self.object.label.clone()
    }

    fn half_height(&self) -> f64 {
        vertical_half_height(&self.object.shape, &self.world_from_object_at_grasp)
    }

    fn unsupported(&self, position: [f64; 3], detail: String) -> RejectionReason {
        RejectionReason::PlacementUnsupported {
            label: self.label(),
            position,
            detail,
        }
    }

    /// The object's pose with its bottom centre at `bottom`, turned by `turn` about world z.
    fn pose_at(&self, bottom: &Vector3<f64>, turn: f64) -> Isometry3<f64> {
        let rotation = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), turn)
            * self.world_from_object_at_grasp.rotation;
        let z = bottom.z + self.options.release_drop_m + self.half_height();
        Isometry3::from_parts(Translation3::new(bottom.x, bottom.y, z), rotation)
    }

    /// The placement of the object at `world_from_object` on `support`, checked against the
    /// support's edges and the other objects.
    fn check(
        &self,
        support: &Support,
        world_from_object: Isometry3<f64>,
    ) -> Result<Placement, RejectionReason> {
        let o = self.options;
        let t = world_from_object.translation.vector;
        let footprint = shape_footprint(&self.object.shape, &world_from_object);
        if !support.face.holds(&footprint, o.edge_margin_m) {
            return Err(self.unsupported(
                [t.x, t.y, t.z],
                format!("overhangs the edge of {}", support.name()),
            ));
        }
        let h = self.half_height();
        let (bottom, top) = (t.z - h, t.z + h);
        let support_label = support.object().map(|s| s.label.as_str());
        let nearest = self
            .scene
            .objects
            .iter()
            .filter(|other| {
                other.label != self.object.label && Some(other.label.as_str()) != support_label
            })
            .filter(|other| {
                let [b, tt] = object_vertical_range(other);
                b < top && tt > bottom
            })
            .map(|other| (object_footprint(other).distance_to(&footprint), other))
            .filter(|(d, _)| *d < o.placement_gap_m)
            .min_by(|a, b| a.0.total_cmp(&b.0));
        if let Some((_, other)) = nearest {
            return Err(RejectionReason::PlacementBlocked {
                label: self.label(),
                blocked_by: other.label.clone(),
            });
        }
        let world_from_tcp = world_from_object * self.grasp.tcp_from_object.inverse();
        if let Some(tool) = &self.tool {
            // The jaws open to the approach width at the release and retreat straight up.
            let solids = tool_solids(
                tool,
                &world_from_tcp,
                self.grasp.approach_opening_m,
                o.approach_m,
            );
            let mut skip = vec![self.object.label.as_str()];
            skip.extend(support_label);
            if let Some(other) = first_hit(self.scene, &solids, &skip) {
                return Err(RejectionReason::PlacementBlocked {
                    label: self.label(),
                    blocked_by: other.label.clone(),
                });
            }
        }
        Ok(Placement {
            support: support.key(),
            world_from_object,
            world_from_tcp,
            world_from_pre_place: Translation3::new(0.0, 0.0, o.lift_m) * world_from_tcp,
            world_from_retreat: world_from_tcp * Translation3::new(0.0, 0.0, -o.approach_m),
        })
    }

    /// The support under the bottom-centre point `p`, checked against `p`'s height.
    fn support_for_point(&self, p: &[f64; 3]) -> Result<Support<'_>, RejectionReason> {
        let xy = Vector2::new(p[0], p[1]);
        let centre = [
            p[0],
            p[1],
            p[2] + self.options.release_drop_m + self.half_height(),
        ];
        let support = support_under(self.scene, &xy, &self.object.label).ok_or_else(|| {
            self.unsupported(
                centre,
                "off the floor: nothing supports it there".to_owned(),
            )
        })?;
        let above = p[2] - support.top_z;
        if above > MAX_ABOVE_SUPPORT_M {
            return Err(self.unsupported(
                centre,
                format!(
                    "in the air: {:.0} cm above {}",
                    above * 100.0,
                    support.name()
                ),
            ));
        }
        if above < -MAX_BELOW_SUPPORT_M {
            return Err(match support.object() {
                Some(inside) => RejectionReason::PlacementBlocked {
                    label: self.label(),
                    blocked_by: inside.label.clone(),
                },
                None => self.unsupported(
                    centre,
                    format!(
                        "below the top of {} by {:.0} cm",
                        support.name(),
                        -above * 100.0
                    ),
                ),
            });
        }
        if support.is_ball() {
            return Err(
                self.unsupported(centre, format!("a ball is no support ({})", support.name()))
            );
        }
        Ok(support)
    }

    /// Placements with the bottom centre over `p` (at its support's top), for each turn.
    fn at_point(&self, p: &[f64; 3], turns: &[f64]) -> Result<Vec<Placement>, RejectionReason> {
        if p.iter().any(|v| !v.is_finite()) {
            return Err(self.unsupported(*p, "the target point is not finite".to_owned()));
        }
        let support = self.support_for_point(p)?;
        let bottom = Vector3::new(p[0], p[1], support.top_z);
        let mut first_error = None;
        let mut placements = Vec::new();
        for &turn in turns {
            match self.check(&support, self.pose_at(&bottom, turn)) {
                Ok(placement) => placements.push(placement),
                Err(e) => {
                    first_error.get_or_insert(e);
                }
            }
        }
        match first_error {
            Some(e) if placements.is_empty() => Err(e),
            _ => Ok(placements),
        }
    }

    /// Free spots on the surface `id`, ranked by closeness to the preferred reach.
    fn on_surface(&self, id: &str) -> Result<Vec<Placement>, RejectionReason> {
        let current = self.world_from_object_at_grasp.translation.vector;
        let Some(surface) = self.scene.surfaces.iter().find(|s| s.id == id) else {
            return Err(self.unsupported(
                [current.x, current.y, current.z],
                format!("no surface `{id}`"),
            ));
        };
        let base = self.robot.world_from_base.translation.vector;
        let base_xy = Vector2::new(base.x, base.y);
        let preferred = PREFERRED_REACH_FRACTION * nominal_body(&self.robot.model).reach_m;
        let mut spots: Vec<(f64, usize, Vector2<f64>)> = grid_over(surface)
            .into_iter()
            .enumerate()
            .map(|(i, xy)| (((xy - base_xy).norm() - preferred).abs(), i, xy))
            .collect();
        spots.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        let key = format!("surface:{id}");
        let mut placements = Vec::new();
        let mut reasons = Vec::new();
        for (_, _, xy) in spots {
            let found = self.at_point(&[xy.x, xy.y, surface.height], &YAW_TURNS);
            match found {
                Ok(mut list) if list.first().is_some_and(|p| p.support == key) => {
                    placements.push(list.swap_remove(0))
                }
                Ok(list) => reasons.push(self.unsupported(
                    [xy.x, xy.y, surface.height],
                    format!(
                            "over {} rather than {id}",
                            list.first()
                                .map_or("another support", |p| p.support.as_str())
                        ),
                )),
                Err(e) => reasons.push(e),
            }
            if placements.len() >= MAX_SURFACE_PLACEMENTS {
                break;
            }
        }
        if placements.is_empty() {
            return Err(self.most_common(reasons, id));
        }
        Ok(placements)
    }

    /// The most common reason of a surface with no free spot.
    fn most_common(&self, reasons: Vec<RejectionReason>, id: &str) -> RejectionReason {
        let key = |r: &RejectionReason| match r {
            RejectionReason::PlacementBlocked { blocked_by, .. } => format!("blocked:{blocked_by}"),
            RejectionReason::PlacementUnsupported { detail, .. } => format!("unsupported:{detail}"),
            other => other.to_string(),
        };
        let mut counts: Vec<(String, usize, usize)> = Vec::new();
        for (i, r) in reasons.iter().enumerate() {
            let k = key(r);
            match counts.iter_mut().find(|c| c.0 == k) {
                Some(c) => c.1 += 1,
                None => counts.push((k, 1, i)),
            }
        }
        let best = counts
            .iter()
            .max_by(|a, b| a.1.cmp(&b.1).then(b.2.cmp(&a.2)));
        match best.map(|b| &reasons[b.2]) {
            Some(RejectionReason::PlacementBlocked { blocked_by, .. }) => {
                RejectionReason::PlacementBlocked {
                    label: self.label(),
                    blocked_by: format!("every free spot of {id} (mostly `{blocked_by}`)"),
                }
            }
            Some(other) => other.clone(),
            None => RejectionReason::PlacementBlocked {
                label: self.label(),
                blocked_by: format!("every free spot of {id} (it has no spot to try)"),
            },
        }
    }

    /// Placements by a spatial relation to a reference object.
    fn by_relation(
        &self,
        relation: &RelationTarget,
        index: usize,
    ) -> Result<Vec<Placement>, RejectionReason> {
        let Some(reference) = find_object(self.scene, &relation.reference) else {
            // "On table_b": a surface id as the reference of `on` is that surface.
            let id = relation.reference.trim();
            if relation.relation == SpatialRelation::On
                && self.scene.surfaces.iter().any(|s| s.id == id)
            {
                return self.on_surface(id);
            }
            return Err(RejectionReason::UnknownObject {
                index,
                label: relation.reference.clone(),
            });
        };
        let t = reference.world_from_object.translation.vector;
        if reference.label == self.object.label {
            return Err(self.unsupported([t.x, t.y, t.z], "relative to itself".to_owned()));
        }
        let reference_xy = Vector2::new(t.x, t.y);
        if relation.relation == SpatialRelation::On {
            let top = object_vertical_range(reference)[1];
            return self.at_point(&[t.x, t.y, top], &YAW_TURNS);
        }
        let gap = relation.distance_m.unwrap_or(DEFAULT_RELATION_GAP_M);
        if !gap.is_finite() || gap < 0.0 {
            return Err(self.unsupported(
                [t.x, t.y, t.z],
                format!("a gap of {gap} m to `{}`", reference.label),
            ));
        }
        let frame = relation_frame(self.scene, self.robot);
        let base = self.robot.world_from_base.translation.vector;
        let Some(dir) = frame.direction_xy(
            relation.relation,
            &reference_xy,
            &Vector2::new(base.x, base.y),
        ) else {
            return self.at_point(&[t.x, t.y, object_vertical_range(reference)[1]], &YAW_TURNS);
        };
        let reference_reach = object_footprint(reference).half_extent_along(&dir);
        let mut placements = Vec::new();
        let mut first_error = None;
        for turn in YAW_TURNS {
            let pose = self.pose_at(&Vector3::zeros(), turn);
            let reach = shape_footprint(&self.object.shape, &pose).half_extent_along(&dir);
            let xy = reference_xy + dir * (reference_reach + gap + reach);
            let Some(ground) = surface_or_floor_under(self.scene, &xy) else {
                first_error.get_or_insert_with(|| {
                    self.unsupported(
                        [xy.x, xy.y, t.z],
                        "off the floor: nothing supports it there".to_owned(),
                    )
                });
                continue;
            };
            match self.at_point(&[xy.x, xy.y, ground.top_z], &[turn]) {
                Ok(mut list) => placements.append(&mut list),
                Err(e) => {
                    first_error.get_or_insert(e);
                }
            }
        }
        match first_error {
            Some(e) if placements.is_empty() => Err(e),
            _ => Ok(placements),
        }
    }
}

/// Grid points over a surface's top face, world xy, row by row (at most
/// [`MAX_GRID_POINTS`]; the spacing grows on huge surfaces).
fn grid_over(surface: &orcestra_plan::SupportSurface) -> Vec<Vector2<f64>> {
    let [hx, hy] = surface.half_extents;
    if !(hx.is_finite() && hy.is_finite() && hx >= 0.0 && hy >= 0.0 && hx.max(hy) <= 1.0e4) {
        return Vec::new();
    }
    let mut step = SURFACE_GRID_M;
    let count = |step: f64| {
        let (nx, ny) = ((hx / step).floor() as usize, (hy / step).floor() as usize);
        (nx, ny, (2 * nx + 1) * (2 * ny + 1))
    };
    while count(step).2 > MAX_GRID_POINTS {
        step *= 1.5;
    }
    let (nx, ny, _) = count(step);
    let (s, c) = surface.yaw.sin_cos();
    let centre = Vector2::new(surface.centre[0], surface.centre[1]);
    let mut points = Vec::with_capacity((2 * nx + 1) * (2 * ny + 1));
    for j in -(ny as i64)..=(ny as i64) {
        for i in -(nx as i64)..=(nx as i64) {
            let (lx, ly) = (i as f64 * step, j as f64 * step);
            points.push(centre + Vector2::new(c * lx - s * ly, s * lx + c * ly));
        }
    }
    points
}
