//! An articulated rapier body built from a URDF [`RobotDescription`].
//!
//! Links joined by fixed joints are merged into one rigid body (a *part*) whose frame is the
//! frame of its first link; its mass properties are the URDF inertials of all its links
//! combined (parallel-axis theorem), and its colliders are their solids of the description's
//! collision model (primitives and mesh hulls, the geometry validation checks; density
//! zero, so the URDF alone sets the mass). Every movable joint becomes one rapier joint
//! between the parent and the child part:
//!
//! - **Multibody joints** (reduced coordinates) for the fixed-base arms and the G1: the
//!   joint coordinates are exact (no drift between links however stiff the drives), the
//!   joint value is read directly as a generalised coordinate, and the joint motors are
//!   implicit PD constraints on those coordinates, which keeps tracking errors of long,
//!   heavy chains (KR 600: 3 t over 3 m) far below a millimetre (measured 10–80 µm RMS).
//!   Every subtree hanging off the fixed root is a multibody of its own, rooted at a fixed
//!   anchor body at the root's pose: with the root fixed the subtrees are dynamically
//!   independent, and a rapier multibody costs O(DoF³) per step (the G1: 6 + 6 + 17 DoF
//!   instead of 29, three times faster).
//! - **Impulse joints** for the Scout V2's wheels: the chassis is a free dynamic body carried
//!   only by wheel contact; impulse joints keep each wheel an ordinary rigid body in the
//!   contact solver (the tyre-floor friction is solved together with the axle constraint), a
//!   wheel motor is a plain velocity constraint, and the five bodies need no floating
//!   multibody root. At 500 Hz the axle drift is far below a millimetre.
//!
//! Joint frames: rapier's joint axis is the local x of the joint frames; a URDF joint
//! `parent_from_joint · Rot(axis, q)` is rebuilt as `local_frame1 = part_from_parent ·
//! parent_from_joint · R` and `local_frame2 = R` with `R` taking x onto the URDF axis, so the
//! rapier joint coordinate *is* the URDF joint value (same sign, same zero).
//!
//! Collisions: every collider of a robot is in that robot's own collision group
//! ([`robot_collision_groups`]), so the robot never collides with itself but with everything
//! else. (A physics-hook filter for adjacent links only was tried first: hooked pairs are
//! never recycled by rapier's narrow phase and the G1 alone produced 188 self pairs.)

use nalgebra::{Isometry3, Matrix3, Translation3, UnitQuaternion, Vector3};
use orcestra_robot_model::{CollisionGeometry, JointKind, JointLimits, LinkId, RobotDescription};
use rapier3d_f64::prelude::{
    ActiveHooks, CoefficientCombineRule, ColliderBuilder, ColliderHandle, GenericJoint,
    GenericJointBuilder, Group, ImpulseJointHandle, InteractionGroups, InteractionTestMode,
    JointAxesMask, JointAxis, MassProperties, MotorModel, MultibodyJointHandle, PhysicsWorld,
    RigidBodyBuilder, RigidBodyHandle,
};

use crate::convert::{iso_to_pose, mat_to_rapier, vec_to_rapier};
use crate::tags::ColliderTag;

/// Smallest mass given to a dynamic part whose links carry no URDF inertial, kg.
pub const MIN_PART_MASS_KG: f64 = 0.01;
/// Principal inertia given to such a part, kg·m².
pub const MIN_PART_INERTIA: f64 = 1e-5;

/// The collision groups of robot `robot_index`: its own group bit (bits 2–32, reused beyond
/// 31 robots), colliding with every group but its own. Scene colliders are in all groups.
pub fn robot_collision_groups(robot_index: u16) -> InteractionGroups {
    let bit = Group::from_bits_truncate(1u32 << (1 + (robot_index as u32 % 31)));
    InteractionGroups::new(bit, Group::ALL.difference(bit), InteractionTestMode::And)
}

/// How the robot's root is attached and which joint kind carries its degrees of freedom.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Articulation {
    /// Root part fixed to the world; movable joints are multibody joints.
    FixedRootMultibody,
    /// Root part dynamic (carried by contact); movable joints are impulse joints.
    FreeRootImpulse,
    /// Root part fixed to the world; movable joints are impulse joints.
    FixedRootImpulse,
}

/// PD drive gains of one joint, acceleration based: the drive commands
/// `q̈ = stiffness·(q* − q) + damping·(q̇* − q̇)` (rapier's `MotorModel::AccelerationBased`,
/// solved implicitly), with the motor torque capped at `max_effort`.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct DriveGains {
    /// Position gain, 1/s².
    pub stiffness: f64,
    /// Velocity gain, 1/s.
    pub damping: f64,
    /// Torque (force) cap, N·m (N).
    pub max_effort: f64,
}

/// Which rapier joint carries a degree of freedom.
#[derive(Debug, Clone, Copy)]
pub enum DofHandle {
    /// A multibody joint (the child body's handle names it).
    Multibody(MultibodyJointHandle),
    /// An impulse joint.
    Impulse(ImpulseJointHandle),
}

/// One movable joint of the body.
#[derive(Debug, Clone)]
pub struct Dof {
    /// URDF joint index.
    pub joint: usize,
    /// URDF joint name.
    pub name: String,
    /// The rapier joint.
    pub handle: DofHandle,
    /// Rapier axis of the joint coordinate (`AngX` revolute, `LinX` prismatic).
    pub axis: JointAxis,
    /// URDF limits.
    pub limits: JointLimits,
    /// Whether the position is limited (finite limits, not continuous).
    pub limited: bool,
    /// Drive gains.
    pub gains: DriveGains,
}

/// A rigid body of the robot: one or more URDF links welded by fixed joints.
#[derive(Debug, Clone)]
pub struct Part {
    /// The rapier body.
    pub body: RigidBodyHandle,
    /// The URDF link whose frame is the body frame.
    pub root_link: LinkId,
    /// Total mass, kg (as given to rapier).
    pub mass: f64,
    /// Colliders on the body.
    pub colliders: Vec<ColliderHandle>,
    /// Whether the part is fixed to the world.
    pub fixed: bool,
}

/// The robot in the rapier world.
#[derive(Debug, Clone)]
pub struct RobotBody {
    /// Rigid bodies, parents first (part 0 holds the URDF root).
    pub parts: Vec<Part>,
    /// Part of each URDF link.
    pub link_part: Vec<usize>,
    /// `part_from_link` of each URDF link.
    pub part_from_link: Vec<Isometry3<f64>>,
    /// Movable joints in the description's joint-vector order.
    pub dofs: Vec<Dof>,
    /// Collision solids rapier could not build (a degenerate hull), as text; shapes the
    /// collision model left out are its own warnings.
    pub warnings: Vec<String>,
}

/// What the builder needs besides the description.
pub struct BuildSpec<'a> {
    /// Index of the robot in the world (collider tags).
    pub robot_index: u16,
    /// Pose of the URDF root link in the world.
    pub world_from_root: Isometry3<f64>,
    /// Joint vector to build at (movable-joint order).
    pub q: &'a [f64],
    /// Root attachment and joint kind.
    pub articulation: Articulation,
    /// Drive gains per movable joint.
    pub gains: &'a [DriveGains],
    /// Friction of the robot's colliders.
    pub friction: f64,
    /// Whether the robot's contacts are computed anew every step. Rapier 0.36 keeps a
    /// contact pair's points from its last full update while the pair's relative pose
    /// drifted less than 5 cm: a link sweeping past an object then acts on stale contacts
    /// and pushes objects it never reaches (validation, which knows the exact geometry, saw
    /// 1–2 cm of clearance where the UR3 pushed the milk). With this set, the colliders carry
    /// a (no-op) contact hook, and rapier never recycles a pair with hooks. Arms and the
    /// humanoid set it; the skid-steer does not — its wheel contacts and go-to-goal tuning
    /// were made with recycling, and with exact wheel contacts short hops time out.
    pub exact_contacts: bool,
    /// Mount of a tool: part 0 is then a dynamic body welded by a fixed multibody joint to
    /// this body (the arm's tool-link part) at `body_from_root`, instead of fixed to the world.
    pub mount: Option<Mount>,
    /// Added to the URDF link index in the collider tags (a tool's links follow the arm's).
    pub link_tag_offset: u16,
    /// Added to the part index in the collider tags (a tool's parts follow the arm's).
    pub part_tag_offset: u16,
}

/// Where a tool's root part is welded on.
#[derive(Debug, Clone, Copy)]
pub struct Mount {
    /// The body carrying the tool (a multibody link of the arm).
    pub body: RigidBodyHandle,
    /// `body_from_root`: the tool's root link in that body's frame.
    pub body_from_root: Isometry3<f64>,
}

/// Builds the robot's bodies, colliders and joints into `world`.
pub fn build(world: &mut PhysicsWorld, desc: &RobotDescription, spec: &BuildSpec) -> RobotBody {
    let root_from_link = desc
        .link_poses(spec.q)
        .unwrap_or_else(|_| vec![Isometry3::identity(); desc.links.len()]);
    // Group links into parts.
    let mut link_part = vec![0usize; desc.links.len()];
    let mut part_from_link = vec![Isometry3::identity(); desc.links.len()];
    let mut part_roots: Vec<LinkId> = Vec::new();
    for (id, link) in desc.links.iter().enumerate() {
        match link.parent_joint {
            Some(j) if desc.joints[j].kind == JointKind::Fixed => {
                let joint = &desc.joints[j];
                link_part[id] = link_part[joint.parent_link];
                part_from_link[id] = part_from_link[joint.parent_link] * joint.parent_from_joint;
            }
            _ => {
                link_part[id] = part_roots.len();
                part_roots.push(id);
            }
        }
    }
    let mut warnings = Vec::new();
    let groups = robot_collision_groups(spec.robot_index);
    let mut parts = Vec::with_capacity(part_roots.len());
    for (p, &root_link) in part_roots.iter().enumerate() {
        let fixed =
            p == 0 && spec.articulation != Articulation::FreeRootImpulse && spec.mount.is_none();
        let world_from_part = spec.world_from_root * root_from_link[root_link];
        let (mass, mprops) = part_mass_properties(desc, &link_part, &part_from_link, p);
        let builder = if fixed {
            RigidBodyBuilder::fixed()
        } else {
            RigidBodyBuilder::dynamic()
        };
        let body = world.bodies.insert(
            builder
                .pose(iso_to_pose(&world_from_part))
                .additional_mass_properties(mprops)
                .can_sleep(false),
        );
        let mut colliders = Vec::new();
        let collision = desc.collision_model();
        for (link_id, link) in desc.links.iter().enumerate() {
            if link_part[link_id] != p {
                continue;
            }
            for shape in collision.link_shapes(link_id) {
                let part_from_shape = part_from_link[link_id] * shape.link_from_shape;
                let Some(builder) = collider_for(&shape.geometry, &part_from_shape) else {
                    warnings.push(format!(
                        "link `{}`: a collision solid could not be built, left out",
                        link.name
                    ));
                    continue;
                };
                let tag = ColliderTag::RobotLink {
                    robot: spec.robot_index,
                    part: p as u16 + spec.part_tag_offset,
                    link: link_id as u16 + spec.link_tag_offset,
                };
                let builder = if spec.exact_contacts {
                    // Pairs with hooks are never recycled; the hooks themselves are no-ops.
                    builder.active_hooks(ActiveHooks::MODIFY_SOLVER_CONTACTS)
                } else {
                    builder
                };
                let collider = builder
                    .density(0.0)
                    .friction(spec.friction)
                    .friction_combine_rule(CoefficientCombineRule::Min)
                    .collision_groups(groups)
                    .user_data(tag.encode())
                    .build();
                colliders.push(world.colliders.insert_with_parent(
                    collider,
                    body,
                    &mut world.bodies,
                ));
            }
        }
        parts.push(Part {
            body,
            root_link,
            mass,
            colliders,
            fixed,
        });
    }
    if let (Some(mount), Some(root)) = (spec.mount, parts.first()) {
        let weld = GenericJointBuilder::new(JointAxesMask::LOCKED_FIXED_AXES)
            .local_frame1(iso_to_pose(&mount.body_from_root))
            .local_frame2(iso_to_pose(&Isometry3::identity()))
            .contacts_enabled(false)
            .build();
        if world
            .multibody_joints
            .insert(mount.body, root.body, weld, true)
            .is_none()
        {
            warnings.push("the tool could not be mounted on its link".into());
        }
    }
    // Joints.
    let mut dofs = Vec::with_capacity(desc.dof());
    for (k, &j) in desc.movable_joints.iter().enumerate() {
        let joint = &desc.joints[j];
        let parent = link_part[joint.parent_link];
        let child = link_part[joint.child_link];
        let x_to_axis = x_onto(&joint.axis.into_inner());
        let frame1 = part_from_link[joint.parent_link]
            * joint.parent_from_joint
            * Isometry3::from_parts(Translation3::identity(), x_to_axis);
        let frame2 = Isometry3::from_parts(Translation3::identity(), x_to_axis);
        let (locked, axis) = match joint.kind {
            JointKind::Prismatic => (JointAxesMask::LOCKED_PRISMATIC_AXES, JointAxis::LinX),
            _ => (JointAxesMask::LOCKED_REVOLUTE_AXES, JointAxis::AngX),
        };
        let limited = joint.kind != JointKind::Continuous
            && joint.limits.lower.is_finite()
            && joint.limits.upper.is_finite();
        let gains = spec.gains.get(k).copied().unwrap_or(DriveGains {
            stiffness: 0.0,
            damping: 0.0,
            max_effort: 0.0,
        });
        let q = spec.q.get(k).copied().unwrap_or(0.0);
        let mut data: GenericJoint = GenericJointBuilder::new(locked)
            .local_frame1(iso_to_pose(&frame1))
            .local_frame2(iso_to_pose(&frame2))
            .contacts_enabled(false)
            .build();
        if limited {
            data.set_limits(axis, [joint.limits.lower, joint.limits.upper]);
        }
        // Position drives (arms, G1) are acceleration based; pure velocity drives (wheels)
        // force based, see `crate::mobile`.
        let model = if gains.stiffness > 0.0 {
            MotorModel::AccelerationBased
        } else {
            MotorModel::ForceBased
        };
        data.set_motor_model(axis, model);
        data.set_motor(axis, q, 0.0, gains.stiffness, gains.damping);
        data.set_motor_max_force(axis, gains.max_effort);
        let (mut b1, b2) = (parts[parent].body, parts[child].body);
        if parts[parent].fixed && spec.articulation == Articulation::FixedRootMultibody {
            // Each subtree hanging off the fixed root becomes its own multibody, rooted at a
            // fixed anchor body at the root's pose: with the root fixed the subtrees are
            // dynamically independent, and rapier's multibody cost grows with the cube of
            // its DoF count (the G1: legs 6 + 6 and torso 17 instead of 29).
            let anchor = world.bodies.insert(
                RigidBodyBuilder::fixed().pose(*world.bodies[parts[parent].body].position()),
            );
            b1 = anchor;
        }
        let handle = match spec.articulation {
            Articulation::FixedRootMultibody => world
                .multibody_joints
                .insert(b1, b2, data, true)
                .map(DofHandle::Multibody),
            Articulation::FreeRootImpulse | Articulation::FixedRootImpulse => Some(
                DofHandle::Impulse(world.impulse_joints.insert(b1, b2, data, true)),
            ),
        };
        let Some(handle) = handle else {
            // Cannot happen for a validated tree (parents first, one parent per link).
            warnings.push(format!("joint `{}` could not be inserted", joint.name));
            continue;
        };
        dofs.push(Dof {
            joint: j,
            name: joint.name.clone(),
            handle,
            axis,
            limits: joint.limits,
            limited,
            gains,
        });
    }
    // Start the multibody at q (its coordinates start at zero).
    if spec.articulation == Articulation::FixedRootMultibody {
        set_multibody_coordinates(world, &dofs, spec.q);
    }
    RobotBody {
        parts,
        link_part,
        part_from_link,
        dofs,
        warnings,
    }
}

/// Writes joint coordinates `q` into the multibodies and moves their bodies there.
pub fn set_multibody_coordinates(world: &mut PhysicsWorld, dofs: &[Dof], q: &[f64]) {
    let mut touched: Vec<MultibodyJointHandle> = Vec::new();
    for (dof, &value) in dofs.iter().zip(q) {
        let DofHandle::Multibody(h) = dof.handle else {
            continue;
        };
        if let Some((mb, link_id)) = world.multibody_joints.get_mut(h) {
            if let Some(link) = mb.link_mut(link_id) {
                let current = joint_coordinate(&link.joint.coords(), dof.axis);
                link.joint.apply_displacement(&[value - current]);
            }
            touched.push(h);
        }
    }
    // Forward kinematics of every multibody touched (repeats are harmless: build time only).
    for h in touched {
        if let Some((mb, _)) = world.multibody_joints.get_mut(h) {
            // No passive joint damping: rapier's default (0.1 N·m·s/rad per DoF) drags light
            // wrist links noticeably; the drives' own damping keeps the joints stable.
            mb.damping_mut().fill(0.0);
            mb.forward_kinematics(&world.bodies, true);
            mb.update_rigid_bodies(&mut world.bodies, true);
            mb.generalized_velocity_mut().fill(0.0);
        }
    }
}

/// The generalised coordinate of a one-DoF joint from rapier's spatial coordinate vector.
pub fn joint_coordinate(coords: &[f64; 6], axis: JointAxis) -> f64 {
    coords[axis as usize]
}

/// Rotation taking the x axis onto `axis` (unit).
fn x_onto(axis: &Vector3<f64>) -> UnitQuaternion<f64> {
    UnitQuaternion::rotation_between(&Vector3::x(), axis).unwrap_or_else(|| {
        // Antiparallel: half a turn about z.
        UnitQuaternion::from_axis_angle(&Vector3::z_axis(), std::f64::consts::PI)
    })
}

/// Mass properties of part `p` in its body frame: total mass, combined centre of mass and
/// inertia (parallel-axis theorem). A dynamic part without inertials gets a small mass.
fn part_mass_properties(
    desc: &RobotDescription,
    link_part: &[usize],
    part_from_link: &[Isometry3<f64>],
    p: usize,
) -> (f64, MassProperties) {
    let mut items = Vec::new();
    for (id, link) in desc.links.iter().enumerate() {
        if link_part[id] != p {
            continue;
        }
        if let Some(inertial) = &link.inertial
            && inertial.mass > 0.0
        {
            let part_from_com = part_from_link[id] * inertial.link_from_com;
            let r = part_from_com.rotation.to_rotation_matrix();
            let inertia = r.matrix() * inertial.inertia * r.matrix().transpose();
            items.push((inertial.mass, part_from_com.translation.vector, inertia));
        }
    }
    let mass: f64 = items.iter().map(|i| i.0).sum();
    if mass <= 0.0 {
        let props = MassProperties::new(
            vec_to_rapier(&Vector3::zeros()),
            MIN_PART_MASS_KG,
            vec_to_rapier(&Vector3::repeat(MIN_PART_INERTIA)),
        );
        return (MIN_PART_MASS_KG, props);
    }
    let com = items.iter().map(|i| i.1 * i.0).sum::<Vector3<f64>>() / mass;
    let mut inertia = Matrix3::zeros();
    for (m, c, i) in &items {
        let d = c - com;
        inertia += i + (Matrix3::identity() * d.norm_squared() - d * d.transpose()) * *m;
    }
    // Keep the tensor symmetric and positive for rapier's eigen decomposition.
    inertia = (inertia + inertia.transpose()) * 0.5;
    for k in 0..3 {
        inertia[(k, k)] = inertia[(k, k)].max(MIN_PART_INERTIA * 1e-3);
    }
    let props =
        MassProperties::with_inertia_matrix(vec_to_rapier(&com), mass, mat_to_rapier(&inertia));
    (mass, props)
}

/// A collider builder for one solid of the collision model placed at `part_from_shape`.
/// URDF cylinders run along z, parry's along y: a quarter turn about x maps one onto the
/// other. A mesh's convex hull is built from the hull's vertices (the shape validation and
/// grounding query).
fn collider_for(
    geometry: &CollisionGeometry,
    part_from_shape: &Isometry3<f64>,
) -> Option<ColliderBuilder> {
    let y_to_z = Isometry3::rotation(Vector3::x() * std::f64::consts::FRAC_PI_2);
    let (builder, pose) = match geometry {
        CollisionGeometry::Box { half_extents } => (
            ColliderBuilder::cuboid(half_extents.x, half_extents.y, half_extents.z),
            *part_from_shape,
        ),
        CollisionGeometry::Cylinder { radius, length } => (
            ColliderBuilder::cylinder(0.5 * length, *radius),
            part_from_shape * y_to_z,
        ),
        CollisionGeometry::Capsule { radius, length } => (
            ColliderBuilder::capsule_z(0.5 * length, *radius),
            *part_from_shape,
        ),
        CollisionGeometry::Sphere { radius } => (ColliderBuilder::ball(*radius), *part_from_shape),
        CollisionGeometry::ConvexHull(hull) => {
            let points: Vec<_> = hull
                .vertices()
                .iter()
                .map(|p| vec_to_rapier(&p.coords))
                .collect();
            (ColliderBuilder::convex_hull(&points)?, *part_from_shape)
        }
    };
    Some(builder.position(iso_to_pose(&pose)))
}
