//! Robots as drawn: their URDF visuals posed by the robot model's tree FK, and the flange
//! tool a placed arm carries, at the arm's tool link, with its jaws where the caller says.

use nalgebra::{Isometry3, Vector3};
use orcestra_plan::{RobotModel, ToolModel};
use orcestra_robot_model::{Geometry, LoadedTool, RobotDescription, Shape};

use crate::RenderError;
use crate::builder::DrawListBuilder;
use crate::draw::{LinearRgba, srgb};
use crate::robots::RobotVisualModel;
use crate::scene_draw::{DEFAULT_VISUAL_SRGB, RobotStyle, SceneDrawer};

/// One robot to draw: where, in which configuration, with which tool, and how.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RobotDrawing<'a> {
    /// Robot id, for warnings and errors.
    pub id: &'a str,
    /// Which model.
    pub model: &'a RobotModel,
    /// Base pose, world.
    pub world_from_base: Isometry3<f64>,
    /// Joint vector in model order (empty: the model's default pose).
    pub joints: &'a [f64],
    /// The catalogue tool on its flange, if any.
    pub tool: Option<ToolModel>,
    /// The tool's joint vector in `LoadedTool` order (empty: the tool open).
    pub tool_joints: &'a [f64],
    /// Solid or ghost (the tool takes the same style).
    pub style: RobotStyle,
}

/// A linear colour in a robot style: as is, or mixed half-way with the ghost tint.
fn tinted(style: RobotStyle, c: LinearRgba) -> LinearRgba {
    match style {
        RobotStyle::Solid => c,
        RobotStyle::Ghost(t) => [
            0.5 * (c[0] + t[0]),
            0.5 * (c[1] + t[1]),
            0.5 * (c[2] + t[2]),
            t[3],
        ],
    }
}

/// An error with its sources, one line.
fn error_chain(e: &dyn std::error::Error) -> String {
    let mut text = e.to_string();
    let mut source = e.source();
    while let Some(s) = source {
        text.push_str(": ");
        text.push_str(&s.to_string());
        source = s.source();
    }
    text
}

/// The tool joints to draw: `tool_joints` clamped to the joint limits, the tool open when
/// empty; why not when the vector does not fit the tool.
pub fn tool_configuration(tool: &LoadedTool, tool_joints: &[f64]) -> Result<Vec<f64>, String> {
    if tool_joints.is_empty() {
        return Ok(tool.open_joints());
    }
    let limits = tool.description.movable_joint_limits();
    if tool_joints.len() != limits.len() {
        return Err(format!(
            "{} tool joint values for a tool with {}",
            tool_joints.len(),
            limits.len()
        ));
    }
    if !tool_joints.iter().all(|v| v.is_finite()) {
        return Err("non-finite tool joint values".to_owned());
    }
    Ok(tool_joints
        .iter()
        .zip(&limits)
        .map(|(&v, l)| v.clamp(l.lower.min(l.upper), l.upper.max(l.lower)))
        .collect())
}

impl SceneDrawer {
    /// A robot from its URDF visuals at a base pose and joint vector, without a tool.
    pub fn add_robot(
        &mut self,
        b: &mut DrawListBuilder,
        id: &str,
        model: &RobotModel,
        world_from_base: &Isometry3<f64>,
        joints: &[f64],
        style: RobotStyle,
    ) -> Result<(), RenderError> {
        self.draw_robot(
            b,
            &RobotDrawing {
                id,
                model,
                world_from_base: *world_from_base,
                joints,
                tool: None,
                tool_joints: &[],
                style,
            },
        )
    }

    /// A robot from its URDF visuals, and its tool (if any) at its tool link by the same
    /// tree FK. A tool that cannot be loaded or does not fit the robot is a warning, the
    /// robot drawn without it; an unknown model or a joint vector FK refuses is an error.
    pub fn draw_robot(
        &mut self,
        b: &mut DrawListBuilder,
        robot: &RobotDrawing<'_>,
    ) -> Result<(), RenderError> {
        let id = robot.id;
        let visual = self.models.get(robot.model).map_err(|e| match e {
            RenderError::Model { source, .. } => RenderError::Model {
                robot: id.to_owned(),
                source,
            },
            other => other,
        })?;
        // A joint vector that does not fit the model (a hand-edited scene) draws the robot in
        // its default configuration with a warning rather than failing the whole picture.
        let joints = robot.joints;
        let joints = if joints.is_empty()
            || (joints.len() == visual.default_joints.len() && joints.iter().all(|v| v.is_finite()))
        {
            joints
        } else {
            b.warn(format!(
                "robot `{id}`: {} joint values for a model with {}; drawn in its default configuration",
                joints.len(),
                visual.default_joints.len()
            ));
            &[]
        };
        let poses = visual
            .world_link_poses(&robot.world_from_base, joints)
            .map_err(|source| RenderError::Joints {
                robot: id.to_owned(),
                source,
            })?;
        self.add_posed_robot(b, &visual, &poses, robot.style);
        let Some(tool) = robot.tool else {
            return Ok(());
        };
        let Some(world_from_flange) = visual.tool_link.and_then(|l| poses.get(l)) else {
            b.warn(format!(
                "robot `{id}`: its model has no tool link; drawn without its tool `{}`",
                tool.key()
            ));
            return Ok(());
        };
        match self.models.tool(id, robot.model, tool) {
            Ok(loaded) => self.add_tool(
                b,
                id,
                &loaded,
                world_from_flange,
                robot.tool_joints,
                robot.style,
            ),
            Err(e) => {
                b.warn(format!("{}; drawn without it", error_chain(&e)));
            }
        }
        Ok(())
    }

    /// A tool's URDF visuals with the arm's tool link at `world_from_flange` and the tool's
    /// joints at `tool_joints` (empty: open; a vector that does not fit: open, with a
    /// warning).
    pub fn add_tool(
        &mut self,
        b: &mut DrawListBuilder,
        robot_id: &str,
        tool: &LoadedTool,
        world_from_flange: &Isometry3<f64>,
        tool_joints: &[f64],
        style: RobotStyle,
    ) {
        let q_tool = tool_configuration(tool, tool_joints).unwrap_or_else(|why| {
            b.warn(format!(
                "robot `{robot_id}`: tool `{}`: {why}; drawn open",
                tool.model.key()
            ));
            tool.open_joints()
        });
        match tool.world_link_poses(world_from_flange, &q_tool) {
            Ok(poses) => self.add_link_visuals(b, &tool.description, &poses, style),
            Err(e) => {
                b.warn(format!(
                    "robot `{robot_id}`: tool `{}` cannot be posed: {}",
                    tool.model.key(),
                    error_chain(&e)
                ));
            }
        }
    }

    /// A robot from its visuals at given world link poses (one per link).
    pub fn add_posed_robot(
        &mut self,
        b: &mut DrawListBuilder,
        visual: &RobotVisualModel,
        world_link_poses: &[Isometry3<f64>],
        style: RobotStyle,
    ) {
        self.add_link_visuals(b, &visual.description, world_link_poses, style);
    }

    /// Every link's visuals of a description at given world link poses (one per link); an
    /// unusable visual mesh falls back to the link's collision primitives with a warning.
    fn add_link_visuals(
        &mut self,
        b: &mut DrawListBuilder,
        description: &RobotDescription,
        world_link_poses: &[Isometry3<f64>],
        style: RobotStyle,
    ) {
        let tint = |c: LinearRgba| tinted(style, c);
        for (link, pose) in description.links.iter().zip(world_link_poses) {
            for shape in &link.visuals {
                let ok = self.add_shape(b, pose, shape, &tint);
                if !ok {
                    // The file exists but cannot be drawn: the link's collision primitives.
                    let fallback: Vec<&Shape> = link
                        .collisions
                        .iter()
                        .filter(|c| !matches!(c.geometry, Geometry::Mesh { .. }))
                        .collect();
                    b.warn(format!(
                        "link `{}`: visual mesh unusable, drawn with {} collision primitive(s)",
                        link.name,
                        fallback.len()
                    ));
                    for c in fallback {
                        let c = Shape {
                            color: shape.color,
                            ..c.clone()
                        };
                        self.add_shape(b, pose, &c, &tint);
                    }
                }
            }
        }
    }

    /// One visual shape; false when it is a mesh that cannot be loaded.
    fn add_shape(
        &mut self,
        b: &mut DrawListBuilder,
        world_from_link: &Isometry3<f64>,
        shape: &Shape,
        tint: &dyn Fn(LinearRgba) -> LinearRgba,
    ) -> bool {
        let pose = world_from_link * shape.link_from_shape;
        let urdf_color = shape.color.map(|c| srgb([c[0], c[1], c[2]], c[3]));
        let color = tint(urdf_color.unwrap_or_else(|| srgb(DEFAULT_VISUAL_SRGB, 1.0)));
        match &shape.geometry {
            Geometry::Box { half_extents } => {
                b.cuboid(
                    &pose,
                    [half_extents.x, half_extents.y, half_extents.z],
                    color,
                );
            }
            Geometry::Cylinder { radius, length } => {
                b.cylinder(&pose, *radius, 0.5 * length, color);
            }
            Geometry::Capsule { radius, length } => {
                b.capsule(&pose, *radius, *length, color);
            }
            Geometry::Sphere { radius } => {
                b.primitive(
                    crate::mesh::Primitive::Sphere,
                    &pose,
                    Vector3::repeat(*radius),
                    color,
                    1.0,
                );
            }
            Geometry::Mesh { path, scale } => match self.meshes.get(path) {
                Ok(mesh) => {
                    for part in &mesh.parts {
                        let c = match (urdf_color, part.color) {
                            (None, Some(file)) => tint(srgb([file[0], file[1], file[2]], 1.0)),
                            _ => color,
                        };
                        b.mesh(part.mesh.clone(), &pose, *scale, c);
                    }
                }
                Err(e) => {
                    b.warn(e.to_string());
                    return false;
                }
            },
        }
        true
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use orcestra_robot_model::ModelRegistry;

    #[test]
    fn tool_configuration_opens_clamps_and_refuses_what_does_not_fit() {
        let gripper = ModelRegistry::shared()
            .tool(ToolModel::ParallelGripper85)
            .unwrap();
        assert_eq!(tool_configuration(&gripper, &[]).unwrap(), vec![0.0425; 2]);
        assert_eq!(
            tool_configuration(&gripper, &[0.01, 0.5]).unwrap(),
            vec![0.01, 0.0425],
            "clamped to the stroke"
        );
        assert_eq!(
            tool_configuration(&gripper, &[-0.1, 0.0]).unwrap(),
            vec![0.0, 0.0]
        );
        assert!(tool_configuration(&gripper, &[0.01]).is_err());
        assert!(tool_configuration(&gripper, &[f64::NAN, 0.0]).is_err());
        let plate = ModelRegistry::shared()
            .tool(ToolModel::VacuumPlate600)
            .unwrap();
        assert!(tool_configuration(&plate, &[]).unwrap().is_empty());
    }

    #[test]
    fn ghost_tint_mixes_half_way_and_takes_the_tint_alpha() {
        let c = tinted(
            RobotStyle::Ghost([1.0, 0.0, 0.0, 0.3]),
            [0.0, 0.0, 1.0, 1.0],
        );
        assert_eq!(c, [0.5, 0.0, 0.5, 0.3]);
        let solid = tinted(RobotStyle::Solid, [0.2, 0.3, 0.4, 1.0]);
        assert_eq!(solid, [0.2, 0.3, 0.4, 1.0]);
    }
}
