//! The twin world: a rapier world built from a [`Scene`].
//!
//! - Floor: a fixed slab with the scene floor's half extents, top face at the floor height.
//! - Support surfaces: fixed boxes from the floor up to their top face (tables are solid).
//! - Labelled objects: dynamic bodies when they have a mass, fixed colliders otherwise; a
//!   mesh object is its bounding box.
//! - Robots: articulated bodies from their URDFs ([`crate::robot_body`]): fixed-base arms
//!   and the G1 (fixed pelvis, see [`crate::humanoid`]) as multibodies rooted at their
//!   placed `world_from_base`; the Scout V2 as a free chassis on four wheels.
//!
//! Every robot must stand on something: its lowest collision point at the build
//! configuration must lie within [`WorldOptions::surface_tolerance_m`] of the floor or of a
//! support surface under its base, else [`PhysicsError::BaseOffSurface`]. A mobile base may
//! also be placed by its footprint (the scene's convention for the Scout: `world_from_base`
//! on the floor); it is then lifted so that its wheels rest on that surface.
//!
//! Contacts: the links of one robot never collide with each other (each robot has its own
//! collision group; its primitive link shapes touch their neighbours', and whether a plan
//! folds a robot into itself is the validation's question); robots collide with the scene
//! and with each other. Friction combines by the minimum of the two colliders', so the floor's
//! friction is the one that counts for tyres.

use std::path::PathBuf;
use std::sync::Arc;

use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use orcestra_kinematics::Chain;
use orcestra_plan::{Embodiment, LabelledObject, ObjectShape, PlacedRobot, RobotModel, Scene};
use orcestra_robot_model::{LinkId, LoadedModel, ModelRegistry, RobotDescription};
use rapier3d_f64::prelude::{
    CoefficientCombineRule, ColliderBuilder, ColliderHandle, PhysicsWorld, RigidBodyBuilder,
    RigidBodyHandle,
};

use crate::convert::{iso_to_pose, vec_to_rapier};
use crate::error::PhysicsError;
use crate::exec::Task;
use crate::mobile::Wheels;
use crate::robot_body::{self, Articulation, BuildSpec, RobotBody};
use crate::tags::ColliderTag;
use crate::{arm, mobile};

mod robots;

/// Linear speed below which a holding robot's body may sleep, m/s.
const SLEEP_LINEAR_THRESHOLD: f64 = 0.01;
/// Angular speed below which a holding robot's body may sleep, rad/s.
const SLEEP_ANGULAR_THRESHOLD: f64 = 0.02;

/// Settings of a twin world.
#[derive(Debug, Clone, PartialEq)]
pub struct WorldOptions {
    /// Physics time step, s (500 Hz).
    pub dt: f64,
    /// Gravity, world frame, m/s².
    pub gravity: [f64; 3],
    /// Friction coefficient of the floor.
    pub floor_friction: f64,
    /// Friction coefficient of support surfaces and objects.
    pub object_friction: f64,
    /// Friction coefficient of robot links (tyres included).
    pub robot_friction: f64,
    /// Largest gap or overlap between a robot's lowest point and its support, m.
    pub surface_tolerance_m: f64,
    /// Constraint solver substeps per step (rapier's `num_solver_iterations`). One: the drive
    /// targets are set per step, and a substep that ends between them would lag (see
    /// [`crate::arm`]).
    pub solver_iterations: usize,
    /// Projected Gauss–Seidel iterations per substep (contacts, friction, joints).
    pub pgs_iterations: usize,
    /// Gravity compensation of the multibody robots' links (see [`crate::arm`]).
    pub gravity_compensation: bool,
    /// Folder that relative custom URDF paths resolve against.
    pub urdf_dir: Option<PathBuf>,
    /// Humanoid joints as impulse joints instead of multibody joints (3× cheaper, but joint
    /// errors of centimetres at the hand: see ARCHITECTURE.md, physics).
    pub humanoid_impulse_joints: bool,
    /// Let a robot that only holds its targets fall asleep once it is still (rapier
    /// sleeping: exact, since nothing acts on it; it wakes on contact and on every command).
    /// Robots running a task never sleep.
    pub allow_sleep: bool,
    /// Weld a grasped object to the parallel gripper (a fixed impulse joint, kept only while
    /// both pads press with the grasp force) instead of holding it by pad friction alone.
    /// Default `true`: measured, pure friction let the UR3's cube slip 15 mm in a fast carry
    /// and then lose it; welded it slips 0.27 mm (the measurement is in `crate::grasp`'s
    /// module documentation and `tests/grasp.rs`).
    pub grasp_weld: bool,
}

impl Default for WorldOptions {
    fn default() -> Self {
        WorldOptions {
            dt: 0.002,
            gravity: [0.0, 0.0, -9.81],
            floor_friction: 0.9,
            object_friction: 0.6,
            robot_friction: 1.0,
            surface_tolerance_m: orcestra_robot_model::SURFACE_TOLERANCE_M,
            solver_iterations: 1,
            pgs_iterations: 4,
            gravity_compensation: true,
            urdf_dir: None,
            humanoid_impulse_joints: false,
            allow_sleep: true,
            grasp_weld: true,
        }
    }
}

/// A robot in the world.
#[derive(Debug)]
pub(crate) struct RobotTwin {
    pub id: String,
    pub model: RobotModel,
    pub embodiment: Embodiment,
    pub desc: Arc<RobotDescription>,
    pub body: RobotBody,
    pub base_link: LinkId,
    /// `base_link → tool` chain of an arm.
    pub tool_chain: Option<Chain>,
    /// Movable joint names and limits, joint-vector order.
    pub joint_names: Vec<String>,
    pub limits: Vec<orcestra_robot_model::JointLimits>,
    /// Current drive targets (joint-vector order).
    pub target_q: Vec<f64>,
    pub target_qd: Vec<f64>,
    pub wheels: Option<Wheels>,
    /// Parts allowed to touch the floor and support surfaces (wheels, feet).
    pub support_parts: Vec<usize>,
    pub task: Task,
    /// The tool on the arm's tool link, if the scene gives it one.
    pub tool: Option<crate::tool::ToolTwin>,
}

/// A labelled object in the world.
#[derive(Debug, Clone)]
pub(crate) struct ObjectTwin {
    pub label: String,
    pub body: Option<RigidBodyHandle>,
    pub collider: ColliderHandle,
}

/// The physics twin of a scene: rapier bodies for the floor, tables, objects and robots,
/// stepped at a fixed rate. Deterministic: the same scene and commands give bit-identical
/// states (rapier's `enhanced-determinism`, one thread, ordered containers).
pub struct TwinWorld {
    pub(crate) phys: PhysicsWorld,
    pub(crate) robots: Vec<RobotTwin>,
    pub(crate) objects: Vec<ObjectTwin>,
    pub(crate) surfaces: Vec<String>,
    pub(crate) time_s: f64,
    pub(crate) steps: u64,
    pub(crate) options: WorldOptions,
    pub(crate) warnings: Vec<String>,
    /// The scene the world was built from (for snapshots).
    pub(crate) scene: Scene,
}

fn finite_iso(p: &Isometry3<f64>) -> bool {
    p.translation.vector.iter().all(|v| v.is_finite())
        && p.rotation.coords.iter().all(|v| v.is_finite())
}

fn invalid(what: String) -> PhysicsError {
    PhysicsError::InvalidScene { what }
}

fn positive(v: f64) -> bool {
    v.is_finite() && v > 0.0
}

impl TwinWorld {
    /// The twin of `scene` with default options.
    pub fn from_scene(scene: &Scene) -> Result<TwinWorld, PhysicsError> {
        Self::from_scene_with(scene, &WorldOptions::default())
    }

    /// The twin of `scene` with `options`.
    pub fn from_scene_with(
        scene: &Scene,
        options: &WorldOptions,
    ) -> Result<TwinWorld, PhysicsError> {
        if !(positive(options.dt) && options.dt <= 0.05) {
            return Err(PhysicsError::InvalidOption(format!(
                "time step {} s must lie in (0, 0.05]",
                options.dt
            )));
        }
        for (what, v) in [
            ("floor friction", options.floor_friction),
            ("object friction", options.object_friction),
            ("robot friction", options.robot_friction),
            ("surface tolerance", options.surface_tolerance_m),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(PhysicsError::InvalidOption(format!(
                    "{what} {v} must be ≥ 0"
                )));
            }
        }
        if !options.gravity.iter().all(|g| g.is_finite()) {
            return Err(PhysicsError::InvalidOption("gravity is not finite".into()));
        }
        if let Some(id) = scene.duplicate_robot_ids().into_iter().next() {
            return Err(PhysicsError::DuplicateRobot(id));
        }
        let mut phys = PhysicsWorld::new();
        phys.gravity = vec_to_rapier(&Vector3::from(options.gravity));
        phys.integration_parameters.dt = options.dt;
        phys.integration_parameters.num_solver_iterations = options.solver_iterations.max(1);
        phys.integration_parameters.num_internal_pgs_iterations = options.pgs_iterations.max(1);
        let mut world = TwinWorld {
            phys,
            robots: Vec::new(),
            objects: Vec::new(),
            surfaces: Vec::new(),
            time_s: 0.0,
            steps: 0,
            options: options.clone(),
            warnings: Vec::new(),
            scene: scene.clone(),
        };
        world.add_floor_and_surfaces(scene)?;
        for (i, object) in scene.objects.iter().enumerate() {
            world.add_object(i, object)?;
        }
        for placed in &scene.robots {
            world.add_robot(scene, placed)?;
        }
        // Robots that already touch something at build time: any motion of theirs would
        // abort at once with a collision, so say so now. (A plain shape test: running
        // rapier's collision pipeline here would consume the new bodies' change flags.)
        for w in world.initial_contacts() {
            tracing::warn!("{w}");
            world.warnings.push(w);
        }
        tracing::info!(
            robots = world.robots.len(),
            objects = world.objects.len(),
            bodies = world.phys.bodies.len(),
            "twin world built"
        );
        Ok(world)
    }

    fn add_floor_and_surfaces(&mut self, scene: &Scene) -> Result<(), PhysicsError> {
        let floor = &scene.floor;
        if !(floor.height.is_finite() && floor.half_extents.iter().all(|&h| positive(h))) {
            return Err(invalid(
                "floor height must be finite and half extents positive".into(),
            ));
        }
        let slab = 0.5;
        self.phys.colliders.insert(
            ColliderBuilder::cuboid(floor.half_extents[0], floor.half_extents[1], slab)
                .translation(vec_to_rapier(&Vector3::new(0.0, 0.0, floor.height - slab)))
                .friction(self.options.floor_friction)
                .friction_combine_rule(CoefficientCombineRule::Min)
                .user_data(ColliderTag::Floor.encode()),
        );
        for (i, s) in scene.surfaces.iter().enumerate() {
            let ok = s.centre.iter().all(|v| v.is_finite())
                && s.height.is_finite()
                && s.yaw.is_finite()
                && s.half_extents.iter().all(|&h| positive(h))
                && positive(s.thickness);
            if !ok {
                return Err(invalid(format!(
                    "surface `{}`: centre, height and yaw must be finite, sizes positive",
                    s.id
                )));
            }
            // Solid from the floor up to the top face (a slab when it is below the floor).
            let bottom = if s.height > floor.height {
                floor.height
            } else {
                s.height - s.thickness
            };
            let half_z = 0.5 * (s.height - bottom);
            let pose = Isometry3::from_parts(
                Translation3::new(s.centre[0], s.centre[1], bottom + half_z),
                UnitQuaternion::from_axis_angle(&Vector3::z_axis(), s.yaw),
            );
            self.phys.colliders.insert(
                ColliderBuilder::cuboid(s.half_extents[0], s.half_extents[1], half_z)
                    .position(iso_to_pose(&pose))
                    .friction(self.options.object_friction)
                    .friction_combine_rule(CoefficientCombineRule::Min)
                    .user_data(ColliderTag::Surface(i as u32).encode()),
            );
            self.surfaces.push(s.id.clone());
        }
        Ok(())
    }

    fn add_object(&mut self, index: usize, object: &LabelledObject) -> Result<(), PhysicsError> {
        let bad = |why: &str| invalid(format!("object `{}`: {why}", object.label));
        if !finite_iso(&object.world_from_object) {
            return Err(bad("pose is not finite"));
        }
        let y_to_z = Isometry3::rotation(Vector3::x() * std::f64::consts::FRAC_PI_2);
        let (builder, local) = match &object.shape {
            ObjectShape::Box { half_extents } | ObjectShape::Mesh { half_extents, .. } => {
                if !half_extents.iter().all(|&h| positive(h)) {
                    return Err(bad("half extents must be positive"));
                }
                (
                    ColliderBuilder::cuboid(half_extents[0], half_extents[1], half_extents[2]),
                    Isometry3::identity(),
                )
            }
            ObjectShape::Sphere { radius } => {
                if !positive(*radius) {
                    return Err(bad("radius must be positive"));
                }
                (ColliderBuilder::ball(*radius), Isometry3::identity())
            }
            ObjectShape::Cylinder {
                radius,
                half_height,
            } => {
                if !(positive(*radius) && positive(*half_height)) {
                    return Err(bad("radius and half height must be positive"));
                }
                (ColliderBuilder::cylinder(*half_height, *radius), y_to_z)
            }
        };
        let builder = builder
            .friction(self.options.object_friction)
            .friction_combine_rule(CoefficientCombineRule::Min)
            .user_data(ColliderTag::Object(index as u32).encode());
        let twin = match object.mass {
            Some(mass) => {
                if !positive(mass) {
                    return Err(bad("mass must be positive"));
                }
                let mut rb = RigidBodyBuilder::dynamic()
                    .pose(iso_to_pose(&object.world_from_object))
                    .build();
                let a = rb.activation_mut();
                let (lin, ang) = if self.options.allow_sleep {
                    (SLEEP_LINEAR_THRESHOLD, SLEEP_ANGULAR_THRESHOLD)
                } else {
                    (-1.0, -1.0)
                };
                a.normalized_linear_threshold = lin;
                a.angular_threshold = ang;
                let body = self.phys.bodies.insert(rb);
                let collider = self.phys.colliders.insert_with_parent(
                    builder.position(iso_to_pose(&local)).mass(mass),
                    body,
                    &mut self.phys.bodies,
                );
                ObjectTwin {
                    label: object.label.clone(),
                    body: Some(body),
                    collider,
                }
            }
            None => {
                let collider = self
                    .phys
                    .colliders
                    .insert(builder.position(iso_to_pose(&(object.world_from_object * local))));
                ObjectTwin {
                    label: object.label.clone(),
                    body: None,
                    collider,
                }
            }
        };
        self.objects.push(twin);
        Ok(())
    }

    /// Lets the robot's bodies sleep when still (tight thresholds: 1 cm/s, 0.02 rad/s for
    /// 0.5 s), or keeps them awake (and wakes them now).
    pub(crate) fn set_sleep_allowed(&mut self, r: usize, allowed: bool) {
        let allowed = allowed && self.options.allow_sleep;
        for part in &self.robots[r].body.parts {
            if part.fixed {
                continue;
            }
            if let Some(rb) = self.phys.bodies.get_mut(part.body) {
                let a = rb.activation_mut();
                if allowed {
                    a.normalized_linear_threshold = SLEEP_LINEAR_THRESHOLD;
                    a.angular_threshold = SLEEP_ANGULAR_THRESHOLD;
                } else {
                    a.normalized_linear_threshold = -1.0;
                    a.angular_threshold = -1.0;
                }
            }
            if !allowed {
                self.phys.wake_up(part.body, true);
            }
        }
    }

    /// Index of the robot with this id.
    pub(crate) fn robot_index(&self, id: &str) -> Result<usize, PhysicsError> {
        self.robots
            .iter()
            .position(|r| r.id == id)
            .ok_or_else(|| PhysicsError::UnknownRobot {
                id: id.to_owned(),
                known: self
                    .robots
                    .iter()
                    .map(|r| r.id.as_str())
                    .collect::<Vec<_>>()
                    .join(", "),
            })
    }
}
