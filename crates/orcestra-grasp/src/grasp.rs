//! Grasp candidates: where and how a catalogue tool takes hold of a labelled object —
//! parallel jaws across a horizontal axis of the object, or a vacuum plate on its flat top
//! face, always top-down (the TCP's z along world −z).

use std::f64::consts::{FRAC_PI_2, FRAC_PI_4, PI};
use std::sync::Arc;

use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector2, Vector3};
use orcestra_plan::{LabelledObject, ObjectShape, PlacedRobot, RejectionReason, Scene, yaw_of};
use orcestra_robot_model::{
    LoadedTool, ModelRegistry, ParallelJaw, ToolKind, VacuumPlate, carry_capacity_kg,
};
use tracing::debug;

use crate::clearance::{first_hit, tool_solids};
use crate::footprint::{is_upright, object_vertical_range};
use crate::{GraspOptions, MIN_PAD_OVERLAP_M};

/// How a grasp holds its object.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum GraspStyle {
    /// From the top, jaws across a square-ish box, a cylinder's or a sphere's diameter.
    TopDown,
    /// A tool lying flat (hammer, screwdriver): jaws across the handle at its grasp point.
    AlongHandle,
    /// From the top, jaws across the narrow horizontal side of an oblong box.
    AcrossNarrowSide,
    /// A vacuum plate sealed on the top face.
    VacuumTop,
}

/// One way to take hold of an object.
#[derive(Debug, Clone, PartialEq)]
pub struct Grasp {
    /// Label of the object grasped.
    pub object: String,
    /// How it is held.
    pub style: GraspStyle,
    /// The TCP at the grasp.
    pub world_from_tcp: Isometry3<f64>,
    /// Start of the approach: `approach_m` back along the TCP's z.
    pub world_from_pre_grasp: Isometry3<f64>,
    /// `lift_m` straight up (world z) from the grasp.
    pub world_from_lift: Isometry3<f64>,
    /// Jaw opening on the approach, m (width + 2·clearance, at most the stroke); 0 for a
    /// vacuum plate.
    pub approach_opening_m: f64,
    /// Width between the pads when closed on the object, m; 0 for a vacuum plate.
    pub object_width_m: f64,
    /// The held object's frame in the TCP frame.
    pub tcp_from_object: Isometry3<f64>,
}

impl Grasp {
    /// Whether a parallel gripper holds the object (not a vacuum plate).
    pub fn is_parallel(&self) -> bool {
        self.style != GraspStyle::VacuumTop
    }

    /// The object's frame at the grasp: `world_from_tcp · tcp_from_object`.
    pub fn world_from_object(&self) -> Isometry3<f64> {
        self.world_from_tcp * self.tcp_from_object
    }
}

/// The catalogue tool on `robot`'s flange, loaded through the shared registry:
/// `NoGripper` when none is mounted or it does not fit the arm (a humanoid, a mobile
/// base, too heavy for the payload).
pub fn robot_tool(robot: &PlacedRobot) -> Result<Arc<LoadedTool>, RejectionReason> {
    let no_gripper = |detail: String| RejectionReason::NoGripper {
        robot_id: robot.id.clone(),
        detail,
    };
    match ModelRegistry::shared().tool_of(robot) {
        Ok(Some(tool)) => Ok(tool),
        Ok(None) => Err(no_gripper("no tool mounted".to_owned())),
        Err(e) => Err(no_gripper(e.to_string())),
    }
}

/// The object named `name`: its label first, else the first object answering to it as an
/// alias.
pub fn find_object<'a>(scene: &'a Scene, name: &str) -> Option<&'a LabelledObject> {
    let name = name.trim();
    scene
        .objects
        .iter()
        .find(|o| o.label.eq_ignore_ascii_case(name))
        .or_else(|| scene.objects.iter().find(|o| o.answers_to(name)))
}

/// Rotation of a top-down TCP whose x axis points along world yaw `psi`: z along world −z,
/// y (the jaws' axis) along `(sin ψ, −cos ψ, 0)`.
pub fn top_down_rotation(psi: f64) -> UnitQuaternion<f64> {
    UnitQuaternion::from_axis_angle(&Vector3::z_axis(), psi)
        * UnitQuaternion::from_axis_angle(&Vector3::x_axis(), PI)
}

/// Grasp candidates of the object `label` for `robot` carrying `tool`, best first.
///
/// Checks, in order: the object exists (`UnknownObject` with the waypoint `index`), it has
/// a mass (else it is fixed: `NoGrasp`), the arm can carry it (`ObjectTooHeavy`), and the
/// tool can hold its shape (`ObjectTooWide`, `NoGrasp`). Candidates whose TCP x axis points
/// away from the robot's base come first (the natural top-down wrist).
pub fn grasp_candidates(
    scene: &Scene,
    robot: &PlacedRobot,
    tool: &LoadedTool,
    label: &str,
    index: usize,
    options: &GraspOptions,
) -> Result<Vec<Grasp>, RejectionReason> {
    let object = find_object(scene, label).ok_or_else(|| RejectionReason::UnknownObject {
        index,
        label: label.to_owned(),
    })?;
    let no_grasp = |detail: String| RejectionReason::NoGrasp {
        label: object.label.clone(),
        detail,
    };
    let Some(mass_kg) = object.mass else {
        return Err(no_grasp("fixed in the scene (no mass)".to_owned()));
    };
    if let Some(capacity_kg) = carry_capacity_kg(&robot.model, tool)
        && mass_kg > capacity_kg
    {
        return Err(RejectionReason::ObjectTooHeavy {
            label: object.label.clone(),
            mass_kg,
            capacity_kg,
        });
    }
    let upright =
        matches!(object.shape, ObjectShape::Sphere { .. }) || is_upright(&object.world_from_object);
    if !upright {
        let z = object.world_from_object.rotation * Vector3::z();
        return Err(no_grasp(format!(
            "it lies tilted by {:.0}°; only upright objects are grasped from the top",
            z.z.abs().clamp(-1.0, 1.0).acos().to_degrees()
        )));
    }
    let base = robot.world_from_base.translation.vector;
    let ctx = Context {
        object,
        base_xy: Vector2::new(base.x, base.y),
        options,
    };
    let grasps = match &tool.kind {
        ToolKind::ParallelJaw(jaw) => ctx.parallel(jaw)?,
        ToolKind::Vacuum(plate) => ctx.vacuum(plate)?,
    };
    let grasps = with_room_for_the_tool(scene, tool, object, grasps, options)?;
    debug!(object = %object.label, count = grasps.len(), "grasp candidates");
    Ok(grasps)
}

/// The grasps whose tool (jaws open, swept up along the approach) hits no other object;
/// `NoGrasp` naming the object in the way when none is left.
fn with_room_for_the_tool(
    scene: &Scene,
    tool: &LoadedTool,
    object: &LabelledObject,
    grasps: Vec<Grasp>,
    options: &GraspOptions,
) -> Result<Vec<Grasp>, RejectionReason> {
    let mut in_the_way = None;
    let free: Vec<Grasp> = grasps
        .into_iter()
        .filter(|g| {
            let solids = tool_solids(
                tool,
                &g.world_from_tcp,
                g.approach_opening_m,
                options.approach_m,
            );
            match first_hit(scene, &solids, &[object.label.as_str()]) {
                Some(other) => {
                    in_the_way.get_or_insert_with(|| other.label.clone());
                    false
                }
                None => true,
            }
        })
        .collect();
    match in_the_way {
        Some(other) if free.is_empty() => Err(RejectionReason::NoGrasp {
            label: object.label.clone(),
            detail: format!(
                "the {} would hit `{other}` on every approach",
                tool.model.display_name()
            ),
        }),
        _ => Ok(free),
    }
}

/// A horizontal axis the jaws may close across.
struct JawAxis {
    /// World yaw of the closing direction, rad.
    angle: f64,
    /// The object's extent along it, m.
    width_m: f64,
    style: GraspStyle,
}

struct Context<'a> {
    object: &'a LabelledObject,
    base_xy: Vector2<f64>,
    options: &'a GraspOptions,
}

impl Context<'_> {
    fn no_grasp(&self, detail: String) -> RejectionReason {
        RejectionReason::NoGrasp {
            label: self.object.label.clone(),
            detail,
        }
    }

    /// The jaw axes of the object's shape, in preference order, and the grasp's xy
    /// in the object frame: across a tool's handle, across an oblong box's narrow side
    /// (its wide side when the narrow one is thinner than `min_width_m`), across both sides
    /// of a square-ish box, four diameters of a cylinder or a sphere.
    fn jaw_axes(&self, min_width_m: f64) -> (Vec<JawAxis>, Vector2<f64>) {
        let object = self.object;
        let yaw = yaw_of(&object.world_from_object);
        let axis = |angle: f64, width_m: f64, style| JawAxis {
            angle,
            width_m,
            style,
        };
        match &object.shape {
            ObjectShape::Box { half_extents } | ObjectShape::Mesh { half_extents, .. } => {
                let [hx, hy, hz] = *half_extents;
                let (x_axis, y_axis) = (yaw, yaw + FRAC_PI_2);
                let (long, short) = (hx.max(hy), hx.min(hy));
                // The narrow side first: the jaws close along it.
                let (narrow, wide) = if hx <= hy {
                    (
                        axis(x_axis, 2.0 * hx, GraspStyle::TopDown),
                        axis(y_axis, 2.0 * hy, GraspStyle::TopDown),
                    )
                } else {
                    (
                        axis(y_axis, 2.0 * hy, GraspStyle::TopDown),
                        axis(x_axis, 2.0 * hx, GraspStyle::TopDown),
                    )
                };
                if long >= hz && long >= 3.0 * hz && long >= 2.5 * short {
                    let at = object
                        .grasp_point
                        .map_or(Vector2::zeros(), |g| Vector2::new(g[0], g[1]));
                    let handle = JawAxis {
                        style: GraspStyle::AlongHandle,
                        ..narrow
                    };
                    (vec![handle], at)
                } else if long > 1.2 * short + 1e-9 && narrow.width_m < min_width_m {
                    // A plate on its edge, too thin to close on: across its face instead.
                    (vec![wide], Vector2::zeros())
                } else if long > 1.2 * short + 1e-9 {
                    let across = JawAxis {
                        style: GraspStyle::AcrossNarrowSide,
                        ..narrow
                    };
                    (vec![across], Vector2::zeros())
                } else {
                    (vec![narrow, wide], Vector2::zeros())
                }
            }
            ObjectShape::Cylinder { radius, .. } | ObjectShape::Sphere { radius } => {
                // Four axes 45° apart, the first with the TCP's x pointing away from the base.
                let t = object.world_from_object.translation.vector;
                let away = Vector2::new(t.x, t.y) - self.base_xy;
                let first = away.y.atan2(away.x) - FRAC_PI_2;
                let axes = (0..4)
                    .map(|k| {
                        axis(
                            first + k as f64 * FRAC_PI_4,
                            2.0 * radius,
                            GraspStyle::TopDown,
                        )
                    })
                    .collect();
                (axes, Vector2::zeros())
            }
        }
    }

    /// How well a TCP yaw suits the wrist: the cosine between its x axis and the direction
    /// from the robot's base to the grasp.
    fn wrist_score(&self, psi: f64, at: &Vector2<f64>) -> f64 {
        let away = at - self.base_xy;
        let norm = away.norm();
        if norm < 1e-9 {
            return 0.0;
        }
        Vector2::new(psi.cos(), psi.sin()).dot(&(away / norm))
    }

    /// The grasp with the TCP at `world_from_tcp`.
    fn grasp(
        &self,
        style: GraspStyle,
        world_from_tcp: Isometry3<f64>,
        opening: f64,
        width: f64,
    ) -> Grasp {
        let o = self.options;
        Grasp {
            object: self.object.label.clone(),
            style,
            world_from_pre_grasp: world_from_tcp * Translation3::new(0.0, 0.0, -o.approach_m),
            world_from_lift: Translation3::new(0.0, 0.0, o.lift_m) * world_from_tcp,
            approach_opening_m: opening,
            object_width_m: width,
            tcp_from_object: world_from_tcp.inverse() * self.object.world_from_object,
            world_from_tcp,
        }
    }

    /// Height of the TCP for a parallel grasp: the object's centre, raised so the pads'
    /// lower end clears the support and the palm (the pads' upper end) clears the top.
    fn parallel_tcp_height(&self, jaw: &ParallelJaw) -> Result<f64, RejectionReason> {
        let o = self.options;
        let [bottom, top] = object_vertical_range(self.object);
        let centre = self.object.world_from_object.translation.z;
        let tcp_z = centre
            .max(bottom + o.support_clearance_m + jaw.pad_below_tcp_m)
            .max(top + o.support_clearance_m - jaw.pad_above_tcp_m);
        let overlap =
            top.min(tcp_z + jaw.pad_above_tcp_m) - bottom.max(tcp_z - jaw.pad_below_tcp_m);
        if overlap < MIN_PAD_OVERLAP_M {
            return Err(self.no_grasp(format!(
                "too flat for the jaws: its {:.0} mm height leaves the pads {:.0} mm of it above the \
                 {:.0} mm support clearance, they need {:.0} mm",
                (top - bottom) * 1000.0,
                overlap.max(0.0) * 1000.0,
                o.support_clearance_m * 1000.0,
                MIN_PAD_OVERLAP_M * 1000.0
            )));
        }
        Ok(tcp_z)
    }

    fn parallel(&self, jaw: &ParallelJaw) -> Result<Vec<Grasp>, RejectionReason> {
        let o = self.options;
        let (axes, at_object) = self.jaw_axes(jaw.min_width_m);
        let at =
            self.object.world_from_object * nalgebra::Point3::new(at_object.x, at_object.y, 0.0);
        let at_xy = Vector2::new(at.x, at.y);
        let tcp_z = self.parallel_tcp_height(jaw)?;
        // Axes too thin for the jaws drop out; all of them thin: nothing to hold.
        let thinnest = axes.iter().map(|a| a.width_m).fold(f64::INFINITY, f64::min);
        let axes: Vec<&JawAxis> = axes
            .iter()
            .filter(|a| a.width_m >= jaw.min_width_m)
            .collect();
        if axes.is_empty() {
            return Err(self.no_grasp(format!(
                "too thin for the jaws: {:.1} mm, they hold from {:.1} mm",
                thinnest * 1000.0,
                jaw.min_width_m * 1000.0
            )));
        }
        let narrowest = axes.iter().map(|a| a.width_m).fold(f64::INFINITY, f64::min);
        let mut groups: Vec<(usize, f64, Grasp)> = Vec::new();
        for axis in axes {
            let wanted = axis.width_m + 2.0 * o.jaw_clearance_m;
            let opening = if wanted <= jaw.stroke_m + 1e-12 {
                wanted
            } else if axis.width_m <= jaw.stroke_m {
                jaw.stroke_m
            } else {
                continue;
            };
            // Narrow first; axes of (nearly) equal width ranked by the wrist only.
            let group = usize::from(axis.width_m > narrowest + 1e-3);
            for psi in [axis.angle + FRAC_PI_2, axis.angle - FRAC_PI_2] {
                let pose = Isometry3::from_parts(
                    Translation3::new(at.x, at.y, tcp_z),
                    top_down_rotation(psi),
                );
                let grasp = self.grasp(axis.style, pose, opening, axis.width_m);
                groups.push((group, self.wrist_score(psi, &at_xy), grasp));
            }
        }
        if groups.is_empty() {
            return Err(RejectionReason::ObjectTooWide {
                label: self.object.label.clone(),
                width_m: narrowest,
                stroke_m: jaw.stroke_m,
            });
        }
        groups.sort_by(|a, b| a.0.cmp(&b.0).then(b.1.total_cmp(&a.1)));
        Ok(groups.into_iter().map(|(_, _, g)| g).collect())
    }

    fn vacuum(&self, plate: &VacuumPlate) -> Result<Vec<Grasp>, RejectionReason> {
        let object = self.object;
        let face = match &object.shape {
            ObjectShape::Box { half_extents } | ObjectShape::Mesh { half_extents, .. } => {
                2.0 * half_extents[0].min(half_extents[1])
            }
            ObjectShape::Cylinder { radius, .. } => 2.0 * radius,
            ObjectShape::Sphere { .. } => {
                return Err(
                    self.no_grasp("a ball has no flat top face for the vacuum seal".to_owned())
                );
            }
        };
        if face < plate.min_seal_side_m {
            return Err(self.no_grasp(format!(
                "its top face is {:.0} mm, the seal needs {:.0} mm",
                face * 1000.0,
                plate.min_seal_side_m * 1000.0
            )));
        }
        let [_, top] = object_vertical_range(object);
        let t = object.world_from_object.translation.vector;
        let at_xy = Vector2::new(t.x, t.y);
        let yaw = yaw_of(&object.world_from_object);
        let mut scored: Vec<(f64, Grasp)> = (0..4)
            .map(|k| {
                let psi = yaw + k as f64 * FRAC_PI_2;
                let pose = Isometry3::from_parts(
                    Translation3::new(t.x, t.y, top - self.options.vacuum_press_m),
                    top_down_rotation(psi),
                );
                (
                    self.wrist_score(psi, &at_xy),
                    self.grasp(GraspStyle::VacuumTop, pose, 0.0, 0.0),
                )
            })
            .collect();
        scored.sort_by(|a, b| b.0.total_cmp(&a.0));
        Ok(scored.into_iter().map(|(_, g)| g).collect())
    }
}
