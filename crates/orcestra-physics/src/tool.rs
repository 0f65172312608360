//! End-of-arm tools on the twin: a catalogue tool (`PlacedRobot::tool`) built onto its arm,
//! and its jaw drives.
//!
//! - The tool's root link (its colliders and inertia) is a body of its own welded by a
//!   *fixed multibody joint* to the body of the arm's tool link (`tool0`), at the identity
//!   (the tool's root frame is `tool0`): it stays one multibody with the arm, so the weld
//!   never drifts.
//! - Each jaw of a parallel gripper is a body on a multibody **prismatic** joint (the tool
//!   URDF's axis and limits), driven by a force-based velocity motor: speed
//!   [`ParallelJaw::jaw_speed_m_s`] towards open or closed, the force capped at
//!   [`ParallelJaw::grip_force_n`] (so a jaw closed on an object presses with exactly that
//!   force). The jaws start open ([`LoadedTool::open_joints`]).
//! - The pads get [`ParallelJaw::pad_friction`] with the `Max` combine rule (so the pad's
//!   coefficient counts against objects' lower one).
//! - The tool is gravity-compensated like the arm's links.
//!
//! The tool's parts are appended to the robot's parts, so the tool touches the scene like
//! any link (a collision), except for the grasp rules of [`crate::grasp`]. Its links are
//! tagged after the arm's (link index = arm links + tool link).

use std::sync::Arc;

use nalgebra::Isometry3;
use orcestra_robot_model::{LinkId, LoadedTool, ParallelJaw, ToolKind};
use rapier3d_f64::prelude::{CoefficientCombineRule, ColliderHandle, ImpulseJointHandle};

use crate::convert::pose_to_iso;
use crate::robot_body::{self, Articulation, BuildSpec, DofHandle, DriveGains, Mount, RobotBody};
use crate::world::TwinWorld;

/// Damping factor of the jaw velocity motors, N·s/m: 0.15 m/s of speed error already asks
/// for 300 N, so a jaw on an object always presses with the force cap.
const JAW_MOTOR_DAMPING: f64 = 2000.0;

/// What the jaws are told to do.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum JawCommand {
    /// Open at jaw speed (and press against the open stop).
    Open,
    /// Close at jaw speed until they press with the grip force.
    Close,
    /// Hold each jaw (tool joint order) at its coordinate, m: once an object is welded the
    /// jaws hold [`HOLD_INTERFERENCE_M`] inside where they met it on a soft spring, instead
    /// of closing on (measured: with one substep, a jaw pressing a welded object with a
    /// constant force creeps through it, ~0.05 mm per step).
    Hold(Vec<f64>),
}

/// How far past the contact a holding jaw is driven, m.
pub(crate) const HOLD_INTERFERENCE_M: f64 = 0.0005;

/// An object held by a tool.
#[derive(Debug, Clone)]
pub(crate) struct Held {
    /// Index of the object in the world.
    pub object: usize,
    /// The weld between the tool's root body and the object.
    pub weld: Option<ImpulseJointHandle>,
    /// `tcp_from_object` when the grasp was established.
    pub tcp_from_object: Isometry3<f64>,
    /// Largest displacement of the object's frame relative to the TCP since, m.
    pub max_slip_m: f64,
    /// World time the grasp was established, s.
    pub grasped_at_s: f64,
    /// Consecutive steps the pads pressed with less than the grasp force.
    pub weak_steps: u32,
}

/// A robot's tool in the twin.
#[derive(Debug, Clone)]
pub(crate) struct ToolTwin {
    /// The catalogue facts.
    pub loaded: Arc<LoadedTool>,
    /// The tool's bodies and jaw joints (link ids of the tool's description).
    pub body: RobotBody,
    /// Index of the tool's first part in the robot's parts.
    pub part_offset: usize,
    /// Colliders of the left and right pad (parallel gripper).
    pub pads: [Vec<ColliderHandle>; 2],
    /// Colliders of the root link (the vacuum plate's seal face among them).
    pub root_colliders: Vec<ColliderHandle>,
    /// Current jaw command.
    pub jaws: JawCommand,
    /// The object held, if any.
    pub held: Option<Held>,
}

impl ToolTwin {
    /// The parallel-jaw facts, when the tool is a parallel gripper.
    pub fn jaw(&self) -> Option<&ParallelJaw> {
        match &self.loaded.kind {
            ToolKind::ParallelJaw(j) => Some(j),
            ToolKind::Vacuum(_) => None,
        }
    }
}

/// Builds `loaded` onto robot `r`'s tool link (`flange_link`) at tool joints `q_tool`.
pub(crate) fn build_tool(
    world: &mut TwinWorld,
    r: usize,
    loaded: Arc<LoadedTool>,
    flange_link: LinkId,
    q_tool: &[f64],
) -> ToolTwin {
    let robot = &world.robots[r];
    let arm_part = robot.body.link_part[flange_link];
    let mount = Mount {
        body: robot.body.parts[arm_part].body,
        body_from_root: robot.body.part_from_link[flange_link],
    };
    let world_from_root = world.world_from_link(r, flange_link);
    let part_offset = robot.body.parts.len();
    let link_offset = robot.desc.links.len();
    let desc = loaded.description.clone();
    let grip = match &loaded.kind {
        ToolKind::ParallelJaw(j) => j.grip_force_n,
        ToolKind::Vacuum(_) => 0.0,
    };
    let gains = vec![
        DriveGains {
            stiffness: 0.0,
            damping: JAW_MOTOR_DAMPING,
            max_effort: grip,
        };
        desc.dof()
    ];
    let body = robot_body::build(
        &mut world.phys,
        &desc,
        &BuildSpec {
            robot_index: r as u16,
            world_from_root,
            q: q_tool,
            articulation: Articulation::FixedRootMultibody,
            gains: &gains,
            friction: world.options.robot_friction,
            exact_contacts: true,
            mount: Some(mount),
            link_tag_offset: link_offset as u16,
            part_tag_offset: part_offset as u16,
        },
    );
    for part in &body.parts {
        if let Some(rb) = world.phys.bodies.get_mut(part.body)
            && world.options.gravity_compensation
        {
            rb.set_gravity_scale(0.0, true);
        }
    }
    let colliders_of = |link: LinkId| -> Vec<ColliderHandle> {
        let part = &body.parts[body.link_part[link]];
        part.colliders
            .iter()
            .copied()
            .filter(|c| {
                world.phys.colliders.get(*c).is_some_and(|c| {
                    matches!(
                        crate::tags::ColliderTag::decode(c.user_data),
                        Some(crate::tags::ColliderTag::RobotLink { link: l, .. })
                            if l as usize == link + link_offset
                    )
                })
            })
            .collect()
    };
    let (pads, friction) = match &loaded.kind {
        ToolKind::ParallelJaw(j) => (
            [colliders_of(j.jaw_links[0]), colliders_of(j.jaw_links[1])],
            j.pad_friction,
        ),
        ToolKind::Vacuum(_) => ([Vec::new(), Vec::new()], 0.0),
    };
    for c in pads.iter().flatten() {
        if let Some(c) = world.phys.colliders.get_mut(*c) {
            c.set_friction(friction);
            c.set_friction_combine_rule(CoefficientCombineRule::Max);
        }
    }
    let root_colliders = body
        .parts
        .first()
        .map_or(Vec::new(), |p| p.colliders.clone());
    for w in &body.warnings {
        let id = world.robots[r].id.clone();
        tracing::warn!(robot = %id, "tool: {w}");
        world.warnings.push(format!("robot `{id}`: tool: {w}"));
    }
    world.robots[r]
        .body
        .parts
        .extend(body.parts.iter().cloned());
    ToolTwin {
        loaded,
        body,
        part_offset,
        pads,
        root_colliders,
        jaws: JawCommand::Open,
        held: None,
    }
}

impl TwinWorld {
    /// Writes the jaw motors of robot `r`'s tool from its jaw command.
    pub(crate) fn write_jaw_targets(&mut self, r: usize) {
        let Some(tool) = &self.robots[r].tool else {
            return;
        };
        let Some(jaw) = tool.jaw() else {
            return;
        };
        let speed = match tool.jaws {
            JawCommand::Open => jaw.jaw_speed_m_s,
            JawCommand::Close | JawCommand::Hold(_) => -jaw.jaw_speed_m_s,
        };
        // A soft spring: the grip force at 4 mm, so the hold presses lightly.
        let stiffness = jaw.grip_force_n / 0.004;
        for (i, dof) in tool.body.dofs.iter().enumerate() {
            if let DofHandle::Multibody(h) = dof.handle
                && let Some((mb, id)) = self.phys.multibody_joints.get_mut(h)
                && let Some(link) = mb.link_mut(id)
            {
                match &tool.jaws {
                    JawCommand::Hold(targets) => {
                        let target = targets.get(i).copied().unwrap_or(0.0);
                        link.joint.data.set_motor(
                            dof.axis,
                            target,
                            0.0,
                            stiffness,
                            dof.gains.damping,
                        );
                    }
                    _ => {
                        link.joint
                            .data
                            .set_motor(dof.axis, 0.0, speed, 0.0, dof.gains.damping);
                    }
                }
            }
        }
    }

    /// Simulated tool joint positions of robot `r` (the tool's joint order; empty without a
    /// tool or for a tool without joints).
    pub(crate) fn robot_tool_joints(&self, r: usize) -> Vec<f64> {
        let Some(tool) = &self.robots[r].tool else {
            return Vec::new();
        };
        tool.body
            .dofs
            .iter()
            .map(|dof| self.dof_coordinate(dof))
            .collect()
    }

    /// Simulated `world_from_tcp` of robot `r`'s tool (its TCP on the simulated tool root).
    pub(crate) fn world_from_tool_tcp(&self, r: usize) -> Option<Isometry3<f64>> {
        let tool = self.robots[r].tool.as_ref()?;
        let root = tool.body.parts.first()?;
        let world_from_root = pose_to_iso(self.phys.bodies.get(root.body)?.position());
        Some(world_from_root * tool.loaded.flange_from_tcp)
    }

    /// The URDF name of link `link` of robot `r` as tagged on its colliders (a tool link's
    /// index follows the arm's links).
    pub(crate) fn tagged_link_name(&self, r: usize, link: usize) -> String {
        let robot = &self.robots[r];
        if let Some(l) = robot.desc.links.get(link) {
            return l.name.clone();
        }
        robot
            .tool
            .as_ref()
            .and_then(|t| {
                t.loaded
                    .description
                    .links
                    .get(link - robot.desc.links.len())
            })
            .map_or_else(|| "?".to_owned(), |l| l.name.clone())
    }
}
