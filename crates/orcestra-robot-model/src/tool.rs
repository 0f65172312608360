//! End-of-arm tools: the catalogue grippers' embedded URDFs (`assets/tools/`) and the facts
//! grasp planning, validation, the twin and the renderer share — where the tool centre point
//! sits on the flange, the stroke and force of a parallel gripper's jaws, the seal and
//! holding capacity of a vacuum plate, the tool's mass. Every crate reads them here.
//!
//! A tool is its own small kinematic tree whose root is mounted on the arm's tool link
//! (`tool0`), so an arm's joint vector `q` stays the arm's: the jaws are the tool's joints,
//! with the tool's own vector (`LoadedTool::joints_at_opening`).

use std::sync::Arc;

use nalgebra::Isometry3;
use orcestra_plan::{Embodiment, RobotModel, ToolModel};

use crate::catalogue::model_info;
use crate::collision::CollisionModel;
use crate::{JointId, LinkId, ModelError, PackagePath, RobotDescription, parse_urdf_str};

/// What kind of gripping a tool does.
#[derive(Debug, Clone, PartialEq)]
pub enum ToolKind {
    /// Two jaws closing symmetrically along the tool's y axis.
    ParallelJaw(ParallelJaw),
    /// A vacuum plate sealing on a flat top face (the tool's z points into the object).
    Vacuum(VacuumPlate),
}

/// The facts of a parallel-jaw gripper.
#[derive(Debug, Clone, PartialEq)]
pub struct ParallelJaw {
    /// The two jaw joints (in the tool's description), each valued as its pad's distance
    /// from the centre plane, m.
    pub jaw_joints: [JointId; 2],
    /// The two jaw links.
    pub jaw_links: [LinkId; 2],
    /// Largest opening between the pads, m.
    pub stroke_m: f64,
    /// Force each jaw presses with at most, N (the joints' URDF effort).
    pub grip_force_n: f64,
    /// Jaw speed, m/s (the joints' URDF velocity).
    pub jaw_speed_m_s: f64,
    /// How far the pads reach below the TCP along the approach axis, m.
    pub pad_below_tcp_m: f64,
    /// How far the pads reach above the TCP (towards the palm), m.
    pub pad_above_tcp_m: f64,
    /// Pad width across the jaw motion (tool x), m.
    pub pad_width_m: f64,
    /// Coulomb friction coefficient of the pads on objects (rubber on plastic or wood).
    pub pad_friction: f64,
    /// Smallest object width the jaws hold, m.
    pub min_width_m: f64,
}

/// The facts of a vacuum plate.
#[derive(Debug, Clone, PartialEq)]
pub struct VacuumPlate {
    /// Half side lengths of the seal face, m (tool x, y).
    pub plate_half_extents: [f64; 2],
    /// Smallest flat top face side the seal needs, m.
    pub min_seal_side_m: f64,
    /// Mass it holds at its rated vacuum with its safety factor, kg.
    pub capacity_kg: f64,
    /// Largest tilt between the plate and the object's top face at which it seals, rad.
    pub max_tilt_rad: f64,
}

/// A catalogue tool, loaded once (see [`crate::ModelRegistry::tool`]).
#[derive(Debug)]
pub struct LoadedTool {
    /// Which tool.
    pub model: ToolModel,
    /// Its kinematic tree; the root link is mounted on the arm's tool link.
    pub description: Arc<RobotDescription>,
    /// Its links' collision solids.
    pub collision: Arc<CollisionModel>,
    /// `flange_from_tcp`: the tool centre point in the arm's tool link (`tool0`), at the
    /// tool's joints' defaults (jaws open).
    pub flange_from_tcp: Isometry3<f64>,
    /// Total mass, kg.
    pub mass_kg: f64,
    /// What kind of gripping.
    pub kind: ToolKind,
}

/// The embedded URDF of a catalogue tool.
pub fn tool_urdf(tool: ToolModel) -> &'static str {
    match tool {
        ToolModel::ParallelGripper85 => {
            include_str!("../../../assets/tools/parallel_gripper_85.urdf")
        }
        ToolModel::VacuumPlate600 => include_str!("../../../assets/tools/vacuum_plate_600.urdf"),
    }
}

fn tcp_link_name(tool: ToolModel) -> &'static str {
    match tool {
        ToolModel::ParallelGripper85 => "gripper_tcp",
        ToolModel::VacuumPlate600 => "vacuum_tcp",
    }
}

impl LoadedTool {
    /// Parses the embedded URDF and reads its facts.
    pub fn load(tool: ToolModel) -> Result<LoadedTool, ModelError> {
        let description = parse_urdf_str(tool_urdf(tool), None, &PackagePath::new())?;
        let open = description
            .movable_joint_limits()
            .iter()
            .map(|l| l.upper)
            .collect::<Vec<_>>();
        let flange_from_tcp = description.link_pose(&open, tcp_link_name(tool))?;
        let kind = match tool {
            ToolModel::ParallelGripper85 => {
                let joints = [
                    description.joint_id("left_finger_joint")?,
                    description.joint_id("right_finger_joint")?,
                ];
                let links = [
                    description.link_id("left_finger")?,
                    description.link_id("right_finger")?,
                ];
                let limits = &description.joints[joints[0]].limits;
                let (upper, effort, velocity) = (limits.upper, limits.effort, limits.velocity);
                // Pads: 60 mm long (0.085..0.145 from the flange), the TCP at 0.125.
                ToolKind::ParallelJaw(ParallelJaw {
                    jaw_joints: joints,
                    jaw_links: links,
                    stroke_m: 2.0 * upper,
                    grip_force_n: effort,
                    jaw_speed_m_s: velocity,
                    pad_below_tcp_m: 0.020,
                    pad_above_tcp_m: 0.040,
                    pad_width_m: 0.022,
                    pad_friction: 1.0,
                    min_width_m: 0.005,
                })
            }
            ToolModel::VacuumPlate600 => ToolKind::Vacuum(VacuumPlate {
                plate_half_extents: [0.2, 0.2],
                min_seal_side_m: 0.12,
                capacity_kg: 150.0,
                max_tilt_rad: 5f64.to_radians(),
            }),
        };
        let collision = description.collision_model().clone();
        Ok(LoadedTool {
            model: tool,
            mass_kg: description.total_mass(),
            description: Arc::new(description),
            collision,
            flange_from_tcp,
            kind,
        })
    }

    /// The tool's joint vector with its jaws `width_m` apart (clamped to the stroke); the
    /// empty vector for a tool without joints.
    pub fn joints_at_opening(&self, width_m: f64) -> Vec<f64> {
        let mut q = vec![0.0; self.description.dof()];
        if let ToolKind::ParallelJaw(jaw) = &self.kind {
            let half = (0.5 * width_m).clamp(0.0, 0.5 * jaw.stroke_m);
            let names = self.description.movable_joint_names();
            for joint in jaw.jaw_joints {
                let name = &self.description.joints[joint].name;
                if let Some(i) = names.iter().position(|n| n == name) {
                    q[i] = half;
                }
            }
        }
        q
    }

    /// The tool's joints fully open.
    pub fn open_joints(&self) -> Vec<f64> {
        self.joints_at_opening(f64::INFINITY)
    }

    /// `world_from_link` of every tool link for the arm's tool link at `world_from_flange`
    /// and tool joints `q_tool`.
    pub fn world_link_poses(
        &self,
        world_from_flange: &Isometry3<f64>,
        q_tool: &[f64],
    ) -> Result<Vec<Isometry3<f64>>, ModelError> {
        Ok(self
            .description
            .link_poses(q_tool)?
            .iter()
            .map(|p| world_from_flange * p)
            .collect())
    }

    /// The opening between the pads for tool joints `q_tool`, m (0 for a vacuum plate).
    pub fn opening_of(&self, q_tool: &[f64]) -> f64 {
        match &self.kind {
            ToolKind::ParallelJaw(_) => q_tool.iter().sum(),
            ToolKind::Vacuum(_) => 0.0,
        }
    }
}

/// Whether `model` can carry `tool`: arms only (a humanoid grasps with its hands, a mobile
/// base carries no tool), and the tool's mass within the arm's payload.
pub fn check_tool_fits(model: &RobotModel, tool: &LoadedTool) -> Result<(), ModelError> {
    let unsupported = |detail: String| ModelError::ToolUnsupported {
        tool: tool.model.key().to_owned(),
        model: model.to_string(),
        detail,
    };
    if model.embodiment() != Embodiment::Manipulator {
        return Err(unsupported(format!(
            "a {} carries no flange tool",
            model.embodiment()
        )));
    }
    if let Some(info) = model_info(model)
        && tool.mass_kg >= info.payload_kg
    {
        return Err(unsupported(format!(
            "the tool's {:.1} kg leave nothing of the {:.1} kg payload",
            tool.mass_kg, info.payload_kg
        )));
    }
    Ok(())
}

/// What an arm with `tool` can lift, kg: its payload minus the tool's mass, and for a
/// vacuum plate at most the plate's holding capacity. `None` for custom arms (no data sheet).
pub fn carry_capacity_kg(model: &RobotModel, tool: &LoadedTool) -> Option<f64> {
    let payload = model_info(model)?.payload_kg - tool.mass_kg;
    Some(match &tool.kind {
        ToolKind::Vacuum(v) => payload.min(v.capacity_kg),
        ToolKind::ParallelJaw(_) => payload,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn catalogue_tools_load_with_their_facts() {
        let gripper = LoadedTool::load(ToolModel::ParallelGripper85).unwrap();
        assert!((gripper.flange_from_tcp.translation.z - 0.125).abs() < 1e-12);
        assert!((gripper.mass_kg - 0.9).abs() < 1e-9);
        let ToolKind::ParallelJaw(jaw) = &gripper.kind else {
            panic!("a parallel gripper")
        };
        assert!((jaw.stroke_m - 0.085).abs() < 1e-12);
        assert!((jaw.grip_force_n - 60.0).abs() < 1e-12);
        assert_eq!(gripper.joints_at_opening(0.05), vec![0.025, 0.025]);
        assert!((gripper.opening_of(&gripper.open_joints()) - 0.085).abs() < 1e-12);
        // The left pad's inner face lies at y = +half opening in the tool frame.
        let poses = gripper
            .world_link_poses(&Isometry3::identity(), &gripper.joints_at_opening(0.04))
            .unwrap();
        assert!((poses[jaw.jaw_links[0]].translation.y - 0.02).abs() < 1e-12);
        assert!((poses[jaw.jaw_links[1]].translation.y + 0.02).abs() < 1e-12);

        let plate = LoadedTool::load(ToolModel::VacuumPlate600).unwrap();
        assert!((plate.flange_from_tcp.translation.z - 0.09).abs() < 1e-12);
        assert!(plate.joints_at_opening(0.1).is_empty());
        assert!(matches!(plate.kind, ToolKind::Vacuum(_)));
    }

    #[test]
    fn tools_fit_arms_only_and_reduce_the_payload() {
        let gripper = LoadedTool::load(ToolModel::ParallelGripper85).unwrap();
        let plate = LoadedTool::load(ToolModel::VacuumPlate600).unwrap();
        check_tool_fits(&RobotModel::Ur3, &gripper).unwrap();
        check_tool_fits(&RobotModel::Kr600Fortec, &plate).unwrap();
        // 25 kg on a 3 kg arm: refused by name.
        let e = check_tool_fits(&RobotModel::Ur3, &plate).unwrap_err();
        assert!(e.to_string().contains("payload"), "{e}");
        assert!(check_tool_fits(&RobotModel::ScoutV2, &gripper).is_err());
        assert!(check_tool_fits(&RobotModel::G1, &gripper).is_err());
        assert!((carry_capacity_kg(&RobotModel::Ur3, &gripper).unwrap() - 2.1).abs() < 1e-9);
        assert!(
            (carry_capacity_kg(&RobotModel::Kr600Fortec, &plate).unwrap() - 150.0).abs() < 1e-9
        );
    }
}
