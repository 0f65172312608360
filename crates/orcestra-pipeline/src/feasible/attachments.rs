//! What an arm carries on its flange, for the sweep and the planner: its tool (jaws open),
//! and between grasp and release the object it holds. The tool's solids come from the
//! robot model's tool catalogue (the same the twin builds and the renderer draws); the held
//! object is the scene object's own solid, riding at its grasp pose in the flange frame.
//!
//! Contact rules (the twin's): the tool may touch only the object being grasped, from the
//! approach to the retreat after release (`ignore_object`); the held object may touch
//! nothing but the supports it leaves from and is set down on (it may not sink more than
//! [`CARRIED_SUPPORT_TOLERANCE_M`] into a table's top); everything else is a collision.

use std::sync::Arc;

use nalgebra::{Isometry3, Vector3};
use orcestra_grounding::ColliderTag;
use orcestra_plan::{LabelledObject, ObjectShape, PlacedRobot, RejectionReason};
use orcestra_robot_model::{CollisionGeometry, LinkId, LoadedTool, ModelRegistry};

use super::arm::FLOOR_CLEARANCE_M;
use super::sweep::tag_text;
use crate::scene_model::SceneModel;

/// How far a carried object may dip into the top of a support it leaves from or is set down
/// on, m (the release height and the twin's settling are a few millimetres).
pub const CARRIED_SUPPORT_TOLERANCE_M: f64 = 0.005;

/// One solid of the tool, in the flange frame.
#[derive(Debug, Clone)]
struct ToolSolid {
    link: String,
    geometry: CollisionGeometry,
    flange_from_shape: Isometry3<f64>,
}

/// The object an arm holds.
#[derive(Debug, Clone)]
pub struct Carried {
    /// Its label.
    pub label: String,
    /// Its solid.
    pub geometry: CollisionGeometry,
    /// Its frame in the arm's flange (tool link) frame.
    pub flange_from_object: Isometry3<f64>,
    /// Objects it stands on when taken or is put down on: it may come close to them (not
    /// into them) without the carry margin.
    pub supports: Vec<String>,
    /// Margin it keeps from everything else, m ([`CARRY_MARGIN_M`] on the moves between
    /// places, [`STRAIGHT_CARRY_MARGIN_M`] on the straight lift and lowering).
    pub margin_m: f64,
}

/// Margin a carried object keeps from everything but its supports on the joint-space moves
/// between places, m: between two sweep samples (0.01 rad of joint motion) the far end of
/// a long object on a long arm moves several millimetres — measured: a screwdriver carried
/// past the blue cup with the sweep clear touched the cup on the twin; with 15 mm the
/// planner goes round.
pub const CARRY_MARGIN_M: f64 = 0.015;

/// Margin on the straight lift and lowering (short, vertical, swept every centimetre), m.
pub const STRAIGHT_CARRY_MARGIN_M: f64 = 0.003;

/// The scene object `label` rests on (its bottom within 1 cm of that object's top, its
/// centre over it), if any.
pub fn resting_on(scene: &orcestra_plan::Scene, label: &str) -> Option<String> {
    let object = scene.objects.iter().find(|o| o.label == label)?;
    let centre = object.world_from_object.translation.vector;
    let bottom = centre.z - object.shape.half_height();
    scene
        .objects
        .iter()
        .filter(|o| o.label != label)
        .find(|o| {
            let c = o.world_from_object.translation.vector;
            let h = o.shape.half_extents();
            let top = c.z + o.shape.half_height();
            (bottom - top).abs() < 0.01
                && (centre.x - c.x).abs() <= h[0].max(h[1])
                && (centre.y - c.y).abs() <= h[0].max(h[1])
        })
        .map(|o| o.label.clone())
}

/// The tool and what it holds, checked with the arm's links.
#[derive(Debug, Clone, Default)]
pub struct Attachments {
    tool: Option<Arc<LoadedTool>>,
    flange_link: Option<LinkId>,
    solids: Vec<ToolSolid>,
    /// The object held in this phase, if any.
    pub carried: Option<Carried>,
    /// The object the tool may touch in this phase (being grasped or just released).
    pub ignore_object: Option<String>,
}

/// The solid of a scene object (meshes by their bounding box).
pub fn object_geometry(object: &LabelledObject) -> CollisionGeometry {
    match &object.shape {
        ObjectShape::Box { half_extents } | ObjectShape::Mesh { half_extents, .. } => {
            CollisionGeometry::Box {
                half_extents: Vector3::from(*half_extents),
            }
        }
        ObjectShape::Sphere { radius } => CollisionGeometry::Sphere { radius: *radius },
        ObjectShape::Cylinder {
            radius,
            half_height,
        } => CollisionGeometry::Cylinder {
            radius: *radius,
            length: 2.0 * half_height,
        },
    }
}

impl Attachments {
    /// The tool of `robot` (open), and the object it holds when the scene says it holds one
    /// (at its current pose relative to the flange at joints `q`).
    pub fn of(
        model: &SceneModel,
        robot: &PlacedRobot,
        q: &[f64],
    ) -> Result<Attachments, RejectionReason> {
        let tool =
            ModelRegistry::shared()
                .tool_of(robot)
                .map_err(|e| RejectionReason::NoGripper {
                    robot_id: robot.id.clone(),
                    detail: e.to_string(),
                })?;
        let Some(tool) = tool else {
            return Ok(Attachments::default());
        };
        let flange_link = model.tool_link(&robot.id);
        let poses = tool
            .world_link_poses(&Isometry3::identity(), &tool.open_joints())
            .map_err(|e| RejectionReason::NoGripper {
                robot_id: robot.id.clone(),
                detail: e.to_string(),
            })?;
        let mut solids = Vec::new();
        for (id, link) in tool.description.links.iter().enumerate() {
            for shape in tool.collision.link_shapes(id) {
                solids.push(ToolSolid {
                    link: link.name.clone(),
                    geometry: shape.geometry.clone(),
                    flange_from_shape: poses[id] * shape.link_from_shape,
                });
            }
        }
        let mut attachments = Attachments {
            tool: Some(tool),
            flange_link,
            solids,
            carried: None,
            ignore_object: None,
        };
        if let Some(label) = &robot.holding
            && let Some(object) = model.scene().objects.iter().find(|o| &o.label == label)
            && let Some(world_from_flange) = attachments.world_from_flange(model, robot, q)
        {
            attachments.carried = Some(Carried {
                label: label.clone(),
                geometry: object_geometry(object),
                flange_from_object: world_from_flange.inverse() * object.world_from_object,
                supports: resting_on(model.scene(), label).into_iter().collect(),
                margin_m: CARRY_MARGIN_M,
            });
            attachments.ignore_object = Some(label.clone());
        }
        Ok(attachments)
    }

    /// Whether the held object overlaps one of the arm's own links (those not on the
    /// flange's body), at world link poses `world_from_links`: the twin counts that too.
    pub fn carried_hits_arm(
        &self,
        description: &orcestra_robot_model::RobotDescription,
        links: &[LinkId],
        world_from_links: &[Isometry3<f64>],
    ) -> Option<String> {
        let carried = self.carried.as_ref()?;
        let flange = self.flange_link?;
        let world_from_object = world_from_links.get(flange)? * carried.flange_from_object;
        let flange_body = super::sweep::body_of(description, flange);
        let collision = description.collision_model();
        links
            .iter()
            .filter(|&&l| super::sweep::body_of(description, l) != flange_body)
            .find(|&&l| {
                collision.link_shapes(l).iter().any(|shape| {
                    orcestra_grounding::geometries_overlap(
                        &carried.geometry,
                        &world_from_object,
                        &shape.geometry,
                        &(world_from_links[l] * shape.link_from_shape),
                    )
                })
            })
            .map(|&l| description.links[l].name.clone())
    }

    /// The tool, when the arm carries one.
    pub fn tool(&self) -> Option<&Arc<LoadedTool>> {
        self.tool.as_ref()
    }

    /// This phase's attachments with `carried` and `ignore_object` replaced.
    pub fn phase(&self, carried: Option<Carried>, ignore_object: Option<String>) -> Attachments {
        Attachments {
            carried,
            ignore_object,
            ..self.clone()
        }
    }

    fn world_from_flange(
        &self,
        model: &SceneModel,
        robot: &PlacedRobot,
        q: &[f64],
    ) -> Option<Isometry3<f64>> {
        let base = model.base_link_name(&robot.id)?;
        let poses = model.world_link_poses(robot, &base, q).ok()?;
        poses.get(self.flange_link?).copied()
    }

    /// The first collision of the tool or the held object at world link poses
    /// `world_from_links` of the arm (reported at `sample`), with `clearance` as the
    /// planner keeps it.
    pub fn check(
        &self,
        model: &SceneModel,
        robot: &PlacedRobot,
        world_from_links: &[Isometry3<f64>],
        sample: usize,
        clearance: f64,
    ) -> Option<RejectionReason> {
        let world_from_flange = world_from_links.get(self.flange_link?)?;
        self.check_at_flange(model, robot, world_from_flange, sample, clearance)
    }

    /// [`Attachments::check`] with the flange at `world_from_flange`.
    pub fn check_at_flange(
        &self,
        model: &SceneModel,
        robot: &PlacedRobot,
        world_from_flange: &Isometry3<f64>,
        sample: usize,
        clearance: f64,
    ) -> Option<RejectionReason> {
        let own =
            |tag: &ColliderTag| matches!(tag, ColliderTag::Robot { id, .. } if id == &robot.id);
        let is_object = |tag: &ColliderTag, label: &Option<String>| matches!((tag, label), (ColliderTag::Object { label: l }, Some(x)) if l == x);
        let carried_label = self.carried.as_ref().map(|c| c.label.clone());
        let floor = &model.scene().floor;
        for solid in &self.solids {
            let pose = world_from_flange * solid.flange_from_shape;
            let hit = model
                .colliders()
                .first_within(&solid.geometry, &pose, clearance, |tag| {
                    own(tag)
                        || is_object(tag, &self.ignore_object)
                        || is_object(tag, &carried_label)
                });
            let with = match hit {
                Some(tag) => Some(tag_text(&tag)),
                None => {
                    let centre = pose.translation.vector;
                    (solid.geometry.lowest_z(&pose) < floor.height + FLOOR_CLEARANCE_M + clearance
                        && floor.contains_xy(centre.x, centre.y))
                    .then(|| "floor".to_owned())
                }
            };
            if let Some(with) = with {
                return Some(RejectionReason::Collision {
                    sample,
                    link: solid.link.clone(),
                    with,
                });
            }
        }
        let carried = self.carried.as_ref()?;
        let pose = world_from_flange * carried.flange_from_object;
        let is_support = |tag: &ColliderTag| matches!(tag, ColliderTag::Object { label } if carried.supports.contains(label));
        let margin = clearance.max(carried.margin_m);
        let hit = model
            .colliders()
            .first_within(&carried.geometry, &pose, margin, |tag| {
                own(tag)
                    || matches!(tag, ColliderTag::Surface { .. })
                    || is_object(tag, &carried_label)
                    || is_support(tag)
            })
            .or_else(|| {
                model
                    .colliders()
                    .first_overlap(&carried.geometry, &pose, |tag| !is_support(tag))
            });
        let with = hit.map(|tag| tag_text(&tag)).or_else(|| {
            let lowest = carried.geometry.lowest_z(&pose);
            let centre = pose.translation.vector;
            let (top, support) = model.scene().support_at(centre.x, centre.y);
            let on_floor = support.is_none() && !floor.contains_xy(centre.x, centre.y);
            (!on_floor && lowest < top - CARRIED_SUPPORT_TOLERANCE_M)
                .then(|| support.unwrap_or("floor").to_owned())
        });
        with.map(|with| RejectionReason::CarriedObjectCollision {
            label: carried.label.clone(),
            sample,
            with,
        })
    }
}
