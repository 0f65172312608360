//! Gripper events of a running joint trajectory (`JointTrajectory::gripper_events`): grasps,
//! releases, and the checks of a held object.
//!
//! - `Grasp{object}`, parallel gripper: at the event's `time_from_start` the jaws close
//!   (force-capped motors, see [`crate::tool`]) until they touch. The grasp is
//!   **established** when both pads press on that object with at least
//!   [`GRASP_FORCE_FRACTION`] of the grip force (normal contact impulse / dt); the twin then
//!   welds the object to the tool's root body with a fixed **impulse joint** at their
//!   current relative pose, kept *only while* both pads press with that force (it is
//!   dropped — an [`AbortReason::ObjectDropped`] — once they stop pressing for
//!   [`WEAK_GRASP_STEPS`] steps).
//!
//!   Why a weld and not friction alone — measured (`tests/grasp.rs`,
//!   `a_friction_grasp_is_measured_against_the_weld`): the UR3 carries the 50 g orange cube
//!   from table_a to table_b with full-speed joint moves (500 Hz, one substep, 4 PGS
//!   iterations, pads μ = 1.0 pressing 60 N each: 120 N of static friction against 0.5 N
//!   of weight). With pure friction the cube slid 15.2 mm relative to the TCP and the pads
//!   then lost it (an [`AbortReason::ObjectDropped`] 0.38 m short of the placement) — and
//!   not only in the fast carry: at half and a quarter of the speed it slid 14.9 and
//!   14.8 mm and was lost during the lift. The one-substep, 4-iteration PGS solve does not
//!   hold a two-sided friction grip between multibody pads. Welded, the largest slip is
//!   0.27–0.28 mm at all three speeds (the weld's own compliance) and the cube lands 0.6,
//!   1.4 and 1.7 mm from the plan. So the weld is the default
//!   ([`WorldOptions::grasp_weld`]); it still only exists while the pads really press, so
//!   a grasp the jaws could not make is never made up by the weld.
//! - Vacuum plate: established when a collider of the plate touches the object (contact
//!   within 1 mm) with the tilt between the plate's approach axis and the object's face
//!   normal at most `max_tilt_rad` → the same weld (vacuum on), kept until the release.
//! - Not established by `time_from_start + dwell_s` → [`AbortReason::GraspFailed`].
//! - `Release`: the weld goes at once, the jaws open fully (vacuum off); the object settles
//!   where it is.
//!
//! While a trajectory with grasp events runs, the tool's links may touch the objects its
//! grasp events name; the arm's own links touching them still abort. A held object is
//! checked like a moving link: a penetrating contact (or any contact force: a welded object
//! pushing a light one need not penetrate it) with anything but its robot's tool and the
//! floor and support surfaces aborts with [`AbortReason::CarriedObjectCollision`].
//!
//! A robot placed with `holding: Some(label)` starts with its jaws at the object's width
//! across them, closing, and the grasp established (the weld made) at build.
//!
//! [`WorldOptions::grasp_weld`]: crate::WorldOptions::grasp_weld

use nalgebra::{Isometry3, Vector3};
use orcestra_plan::{GripperAction, GripperEvent};
use orcestra_robot_model::ToolKind;
use rapier3d_f64::prelude::{ColliderHandle, GenericJointBuilder, JointAxesMask};

use crate::convert::{iso_to_pose, pose_to_iso};
use crate::exec::TrackState;
use crate::report::{AbortReason, GraspRecord};
use crate::tags::ColliderTag;
use crate::tool::{Held, JawCommand};
use crate::world::TwinWorld;

/// Fraction of the grip force each pad must press with for an established grasp.
pub const GRASP_FORCE_FRACTION: f64 = 0.25;
/// Steps (2 ms each) the pads may press too weakly before the object counts as dropped.
pub const WEAK_GRASP_STEPS: u32 = 10;
/// Distance within which a welded grasp's pad still counts as on the object, m.
const PAD_TOUCH_M: f64 = 0.002;

/// Slip relative to the TCP beyond which an unwelded (friction) grasp counts as lost, m.
pub const FRICTION_DROP_SLIP_M: f64 = 0.02;
/// Contact distance within which the vacuum plate seals, m.
const SEAL_CONTACT_M: f64 = 1e-3;

/// Where one gripper event of a running trajectory stands.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum EventPhase {
    /// Its time has not come.
    Pending,
    /// A grasp waiting to be established.
    Grasping,
    /// Done.
    Done,
}

/// The gripper events of a running trajectory.
#[derive(Debug, Clone, Default)]
pub(crate) struct GripperTask {
    /// The events, in time order.
    pub events: Vec<GripperEvent>,
    /// Their phases.
    pub phases: Vec<EventPhase>,
    /// Object index each event names (grasps), `None` for a release.
    pub objects: Vec<Option<usize>>,
    /// Objects the tool may touch during this trajectory.
    pub allowed: Vec<usize>,
}

/// Why a trajectory's gripper events cannot run on a robot.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub(crate) enum GripperEventError {
    /// Events for a robot without a tool.
    #[error("the trajectory has gripper events but the robot carries no tool")]
    NoTool,
    /// A NaN or infinite time or dwell.
    #[error("gripper event at {time_s} s (dwell {dwell_s} s) is not finite")]
    NotFinite { time_s: f64, dwell_s: f64 },
    /// A time before the start or after the end of the trajectory.
    #[error(
        "gripper event at {time_s} s (dwell {dwell_s} s) lies outside the trajectory's {duration_s} s"
    )]
    OutOfRange {
        time_s: f64,
        dwell_s: f64,
        duration_s: f64,
    },
    /// A grasp of an object the scene does not have.
    #[error("gripper event names no object `{0}`")]
    UnknownObject(String),
}

/// Why a tool does not hold an object (yet).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub(crate) enum GraspProblem {
    #[error("the robot carries no tool")]
    NoTool,
    #[error("the tool already holds `{0}`")]
    HoldsOther(String),
    #[error("it is fixed in the scene (it has no mass)")]
    Fixed,
    #[error("its weight of {weight_n:.1} N exceeds the {hold_n:.1} N the pads hold")]
    TooHeavyForPads { weight_n: f64, hold_n: f64 },
    #[error("nothing between the jaws")]
    NothingBetweenJaws,
    #[error("only one pad touches")]
    OnePad,
    #[error("the pads press with {0:.1} N and {1:.1} N, less than {2:.1} N")]
    WeakPads(f64, f64, f64),
    #[error("its weight of {weight_n:.1} N exceeds the plate's {capacity_n:.1} N")]
    TooHeavyForPlate { weight_n: f64, capacity_n: f64 },
    #[error("the plate does not touch the object")]
    NoSeal,
    #[error("the plate is tilted {tilt_deg:.1}° to the object's face (at most {max_deg:.1}°)")]
    Tilted { tilt_deg: f64, max_deg: f64 },
}

impl TwinWorld {
    /// Checks and maps a trajectory's gripper events onto robot `r` (object names, a tool,
    /// times within the trajectory's `duration_s`).
    pub(crate) fn prepare_gripper_task(
        &self,
        r: usize,
        events: &[GripperEvent],
        duration_s: f64,
    ) -> Result<GripperTask, GripperEventError> {
        let mut task = GripperTask::default();
        // A held object may be touched by the tool, events or not (its pads press on it).
        if let Some(h) = self.robots[r].tool.as_ref().and_then(|t| t.held.as_ref()) {
            task.allowed.push(h.object);
        }
        if events.is_empty() {
            return Ok(task);
        }
        if self.robots[r].tool.is_none() {
            return Err(GripperEventError::NoTool);
        }
        let mut sorted = events.to_vec();
        if let Some(e) = sorted
            .iter()
            .find(|e| !(e.time_from_start.is_finite() && e.dwell_s.is_finite()))
        {
            return Err(GripperEventError::NotFinite {
                time_s: e.time_from_start,
                dwell_s: e.dwell_s,
            });
        }
        if let Some(e) = sorted.iter().find(|e| {
            e.time_from_start < 0.0 || e.dwell_s < 0.0 || e.time_from_start > duration_s + 1e-9
        }) {
            return Err(GripperEventError::OutOfRange {
                time_s: e.time_from_start,
                dwell_s: e.dwell_s,
                duration_s,
            });
        }
        sorted.sort_by(|a, b| a.time_from_start.total_cmp(&b.time_from_start));
        for e in &sorted {
            let object = match &e.action {
                GripperAction::Grasp { object } => {
                    let Some(i) = self.objects.iter().position(|o| &o.label == object) else {
                        return Err(GripperEventError::UnknownObject(object.clone()));
                    };
                    if !task.allowed.contains(&i) {
                        task.allowed.push(i);
                    }
                    Some(i)
                }
                GripperAction::Release => None,
            };
            task.objects.push(object);
            task.phases.push(EventPhase::Pending);
        }
        task.events = sorted;
        Ok(task)
    }

    /// The gripper's part of a step of a running trajectory: starts due events, checks
    /// pending grasps and the held object. An abort reason when something failed.
    pub(crate) fn watch_gripper(&mut self, r: usize, t: &mut TrackState) -> Option<AbortReason> {
        self.robots[r].tool.as_ref()?;
        let elapsed = self.time_s - t.t0;
        for k in 0..t.gripper.events.len() {
            let event = t.gripper.events[k].clone();
            if t.gripper.phases[k] == EventPhase::Pending && elapsed >= event.time_from_start - 1e-9
            {
                match t.gripper.objects[k] {
                    Some(_) => {
                        self.set_jaws(r, JawCommand::Close);
                        t.gripper.phases[k] = EventPhase::Grasping;
                    }
                    None => {
                        if let Some(record) = self.release(r) {
                            t.monitor.grasps.push(record);
                        }
                        t.gripper.phases[k] = EventPhase::Done;
                    }
                }
            }
            if t.gripper.phases[k] == EventPhase::Grasping
                && let Some(object) = t.gripper.objects[k]
            {
                match self.grasp_state(r, object) {
                    Ok(()) => {
                        self.establish(r, object);
                        t.gripper.phases[k] = EventPhase::Done;
                    }
                    Err(detail) if elapsed > event.time_from_start + event.dwell_s + 1e-9 => {
                        return Some(AbortReason::GraspFailed {
                            object: self.objects[object].label.clone(),
                            detail: detail.to_string(),
                        });
                    }
                    Err(_) => {}
                }
            }
        }
        self.watch_held(r, &mut t.monitor.grasps)
    }

    /// A grasp of `t` not established when the trajectory ends, as a failure.
    pub(crate) fn unfinished_grasp(&self, r: usize, t: &TrackState) -> Option<AbortReason> {
        let k = (0..t.gripper.events.len())
            .find(|&k| t.gripper.phases[k] != EventPhase::Done && t.gripper.objects[k].is_some())?;
        let object = t.gripper.objects[k]?;
        let detail = self.grasp_state(r, object).err().map_or_else(
            || "the trajectory ended before the grasp was established".to_owned(),
            |d| format!("{d} when the trajectory ended"),
        );
        Some(AbortReason::GraspFailed {
            object: self.objects[object].label.clone(),
            detail,
        })
    }

    fn set_jaws(&mut self, r: usize, command: JawCommand) {
        if let Some(tool) = &mut self.robots[r].tool {
            tool.jaws = command;
        }
        self.write_jaw_targets(r);
    }

    /// Whether one of `colliders` touches collider `other` (a contact within
    /// [`PAD_TOUCH_M`]).
    fn pad_touches(&self, colliders: &[ColliderHandle], other: ColliderHandle) -> bool {
        colliders.iter().any(|&c| {
            self.phys
                .narrow_phase
                .contact_pair(c, other)
                .and_then(|p| p.find_deepest_contact())
                .is_some_and(|(_, contact)| contact.dist <= PAD_TOUCH_M)
        })
    }

    /// Normal force of the contacts between `colliders` and collider `other`, N.
    fn contact_force(&self, colliders: &[ColliderHandle], other: ColliderHandle) -> f64 {
        let dt = self.options.dt;
        colliders
            .iter()
            .filter_map(|&c| self.phys.narrow_phase.contact_pair(c, other))
            .map(|pair| pair.total_impulse_magnitude() / dt)
            .sum()
    }

    /// Whether robot `r`'s tool holds object `object` now (`Err`: why not, in words).
    fn grasp_state(&self, r: usize, object: usize) -> Result<(), GraspProblem> {
        let Some(tool) = &self.robots[r].tool else {
            return Err(GraspProblem::NoTool);
        };
        if let Some(h) = &tool.held {
            return if h.object == object {
                Ok(())
            } else {
                Err(GraspProblem::HoldsOther(
                    self.objects[h.object].label.clone(),
                ))
            };
        }
        if self.objects[object].body.is_none() {
            return Err(GraspProblem::Fixed);
        }
        let target = self.objects[object].collider;
        let weight_n = self.object_mass(object) * self.gravity_n_per_kg();
        match &tool.loaded.kind {
            ToolKind::ParallelJaw(jaw) => {
                let need = GRASP_FORCE_FRACTION * jaw.grip_force_n;
                // Two pads of friction μ pressing with the grip force hold at most this.
                let hold_n = 2.0 * jaw.pad_friction * jaw.grip_force_n;
                if weight_n > hold_n {
                    return Err(GraspProblem::TooHeavyForPads { weight_n, hold_n });
                }
                let f = [
                    self.contact_force(&tool.pads[0], target),
                    self.contact_force(&tool.pads[1], target),
                ];
                match (f[0] > 0.0, f[1] > 0.0) {
                    (false, false) => Err(GraspProblem::NothingBetweenJaws),
                    (true, false) | (false, true) => Err(GraspProblem::OnePad),
                    _ if f[0] < need || f[1] < need => {
                        Err(GraspProblem::WeakPads(f[0], f[1], need))
                    }
                    _ => Ok(()),
                }
            }
            ToolKind::Vacuum(plate) => {
                let capacity_n = plate.capacity_kg * self.gravity_n_per_kg();
                if weight_n > capacity_n {
                    return Err(GraspProblem::TooHeavyForPlate {
                        weight_n,
                        capacity_n,
                    });
                }
                let sealed = tool.root_colliders.iter().any(|&c| {
                    self.phys
                        .narrow_phase
                        .contact_pair(c, target)
                        .and_then(|p| p.find_deepest_contact())
                        .is_some_and(|(_, contact)| contact.dist <= SEAL_CONTACT_M)
                });
                if !sealed {
                    return Err(GraspProblem::NoSeal);
                }
                let tilt = self.seal_tilt(r, object).unwrap_or(f64::INFINITY);
                if tilt > plate.max_tilt_rad {
                    return Err(GraspProblem::Tilted {
                        tilt_deg: tilt.to_degrees(),
                        max_deg: plate.max_tilt_rad.to_degrees(),
                    });
                }
                Ok(())
            }
        }
    }

    /// Angle between the tool's approach axis and the normal of the object's face it
    /// meets (the object axis most opposed to the approach), rad.
    fn seal_tilt(&self, r: usize, object: usize) -> Option<f64> {
        let world_from_tcp = self.world_from_tool_tcp(r)?;
        let world_from_object = self.object_world_pose(object)?;
        let approach = world_from_tcp.rotation * Vector3::z();
        let best = [Vector3::x(), Vector3::y(), Vector3::z()]
            .iter()
            .flat_map(|a| [*a, -*a])
            .map(|a| world_from_object.rotation * a)
            .map(|n| (-approach).dot(&n))
            .fold(-1.0, f64::max);
        Some(best.clamp(-1.0, 1.0).acos())
    }

    /// Mass of a dynamic object, kg (0 for a fixed one).
    fn object_mass(&self, object: usize) -> f64 {
        self.objects[object]
            .body
            .and_then(|b| self.phys.bodies.get(b))
            .map_or(0.0, |b| b.mass())
    }

    /// Magnitude of the world's gravity, m/s².
    fn gravity_n_per_kg(&self) -> f64 {
        nalgebra::Vector3::from(self.options.gravity).norm()
    }

    pub(crate) fn object_world_pose(&self, object: usize) -> Option<Isometry3<f64>> {
        let o = self.objects.get(object)?;
        let body = self.phys.bodies.get(o.body?)?;
        Some(pose_to_iso(body.position()))
    }

    /// Makes robot `r`'s tool hold `object` from now on (the weld where the options ask for
    /// it, or always for a vacuum plate).
    pub(crate) fn establish(&mut self, r: usize, object: usize) {
        let (Some(world_from_tcp), Some(world_from_object)) =
            (self.world_from_tool_tcp(r), self.object_world_pose(object))
        else {
            return;
        };
        let Some(tool) = &self.robots[r].tool else {
            return;
        };
        let vacuum = matches!(tool.loaded.kind, ToolKind::Vacuum(_));
        let weld = if vacuum || self.options.grasp_weld {
            let root = tool.body.parts[0].body;
            let object_body = self.objects[object].body;
            let world_from_root = self
                .phys
                .bodies
                .get(root)
                .map(|b| pose_to_iso(b.position()));
            match (object_body, world_from_root) {
                (Some(ob), Some(world_from_root)) => {
                    let joint = GenericJointBuilder::new(JointAxesMask::LOCKED_FIXED_AXES)
                        .local_frame1(iso_to_pose(
                            &(world_from_root.inverse() * world_from_object),
                        ))
                        .local_frame2(iso_to_pose(&Isometry3::identity()))
                        .contacts_enabled(true)
                        .build();
                    Some(self.phys.impulse_joints.insert(root, ob, joint, true))
                }
                _ => None,
            }
        } else {
            None
        };
        tracing::debug!(robot = %self.robots[r].id, object = %self.objects[object].label, "grasp established");
        if weld.is_some() && !vacuum {
            let hold = self
                .robot_tool_joints(r)
                .iter()
                .map(|q| (q - crate::tool::HOLD_INTERFERENCE_M).max(0.0))
                .collect();
            self.set_jaws(r, JawCommand::Hold(hold));
        }
        let time_s = self.time_s;
        if let Some(tool) = &mut self.robots[r].tool {
            tool.held = Some(Held {
                object,
                weld,
                tcp_from_object: world_from_tcp.inverse() * world_from_object,
                max_slip_m: 0.0,
                grasped_at_s: time_s,
                weak_steps: 0,
            });
        }
    }

    /// Lets go of robot `r`'s held object (weld dropped, jaws opening); its record.
    fn release(&mut self, r: usize) -> Option<GraspRecord> {
        self.set_jaws(r, JawCommand::Open);
        let held = self.robots[r].tool.as_mut()?.held.take()?;
        if let Some(w) = held.weld {
            self.phys.impulse_joints.remove(w, true);
        }
        Some(GraspRecord {
            object: self.objects[held.object].label.clone(),
            grasped_at_s: held.grasped_at_s,
            released_at_s: Some(self.time_s),
            max_slip_m: held.max_slip_m,
        })
    }

    /// Checks of the held object after a step: slip, pads still pressing, carried collisions.
    fn watch_held(&mut self, r: usize, records: &mut Vec<GraspRecord>) -> Option<AbortReason> {
        let world_from_tcp = self.world_from_tool_tcp(r)?;
        let tool = self.robots[r].tool.as_ref()?;
        let held = tool.held.as_ref()?;
        let object = held.object;
        let world_from_object = self.object_world_pose(object)?;
        let tcp_from_object = world_from_tcp.inverse() * world_from_object;
        let slip =
            (tcp_from_object.translation.vector - held.tcp_from_object.translation.vector).norm();
        let pressing = match &tool.loaded.kind {
            ToolKind::ParallelJaw(jaw) => {
                let need = GRASP_FORCE_FRACTION * jaw.grip_force_n;
                let target = self.objects[object].collider;
                if held.weld.is_some() {
                    // Welded, the jaws hold where they met the object (they would creep
                    // through it under a constant force): both pads must stay on it.
                    tool.pads.iter().all(|p| self.pad_touches(p, target))
                } else {
                    tool.pads
                        .iter()
                        .all(|p| self.contact_force(p, target) >= need)
                }
            }
            ToolKind::Vacuum(_) => true,
        };
        let welded = held.weld.is_some();
        let label = self.objects[object].label.clone();
        let collision = self.held_object_contact(r, object);
        let held = self.robots[r].tool.as_mut()?.held.as_mut()?;
        held.max_slip_m = held.max_slip_m.max(slip);
        held.weak_steps = if pressing { 0 } else { held.weak_steps + 1 };
        let lost = held.weak_steps > WEAK_GRASP_STEPS || (!welded && slip > FRICTION_DROP_SLIP_M);
        if lost {
            tracing::warn!(
                robot = %self.robots[r].id,
                object = %label,
                slip_m = slip,
                "the grasp is lost"
            );
            records.extend(self.release(r));
            return Some(AbortReason::ObjectDropped { object: label });
        }
        collision.map(|with| AbortReason::CarriedObjectCollision {
            object: label,
            with,
        })
    }

    /// The first penetrating contact of held object `object` with anything but robot `r`'s
    /// tool links, the floor and the support surfaces, named (a contact force counts as a
    /// contact too).
    fn held_object_contact(&self, r: usize, object: usize) -> Option<String> {
        let c = self.objects[object].collider;
        let part_offset = self.robots[r].tool.as_ref()?.part_offset;
        for pair in self.phys.narrow_phase.contact_pairs_with(c) {
            let other = if pair.collider1 == c {
                pair.collider2
            } else {
                pair.collider1
            };
            let tag = self
                .phys
                .colliders
                .get(other)
                .and_then(|c| ColliderTag::decode(c.user_data));
            let allowed = match tag {
                Some(ColliderTag::Floor) | Some(ColliderTag::Surface(_)) => true,
                Some(ColliderTag::RobotLink { robot, part, .. }) => {
                    robot as usize == r && part as usize >= part_offset
                }
                _ => false,
            };
            if allowed {
                continue;
            }
            // A carried object pushing a light one may never penetrate it: a contact
            // force counts as well.
            let touching = pair
                .find_deepest_contact()
                .is_some_and(|(_, contact)| contact.dist < 0.0)
                || pair.total_impulse_magnitude() > 0.0;
            if touching {
                return Some(self.describe_collider(tag));
            }
        }
        None
    }

    /// The record of a grasp still held at a report (`None` when nothing is held).
    pub(crate) fn open_grasp_record(&self, r: usize) -> Option<GraspRecord> {
        let held = self.robots[r].tool.as_ref()?.held.as_ref()?;
        Some(GraspRecord {
            object: self.objects[held.object].label.clone(),
            grasped_at_s: held.grasped_at_s,
            released_at_s: None,
            max_slip_m: held.max_slip_m,
        })
    }
}
