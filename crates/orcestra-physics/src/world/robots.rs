//! Robots in the twin world: each placed robot's model taken from the shared
//! `ModelRegistry` (description and collision model, mesh hulls included), its articulated
//! body built at its placed pose, lifted onto the surface it stands on by the registry's
//! `support_lift` rule (or refused when it stands on none), and the links that touch the
//! scene at build time listed.

use super::*;

/// A free body (the mobile base) is put this far above its support and settles onto it, m.
const MOBILE_SETTLE_M: f64 = 5e-4;

impl TwinWorld {
    /// The robot's model from the shared registry (a relative custom URDF path resolves
    /// against [`WorldOptions::urdf_dir`]).
    fn load_model(&self, placed: &PlacedRobot) -> Result<Arc<LoadedModel>, PhysicsError> {
        ModelRegistry::shared()
            .get(&placed.model, self.options.urdf_dir.as_deref())
            .map_err(|source| PhysicsError::Model {
                robot: placed.id.clone(),
                source,
            })
    }

    pub(super) fn add_robot(
        &mut self,
        scene: &Scene,
        placed: &PlacedRobot,
    ) -> Result<(), PhysicsError> {
        if !finite_iso(&placed.world_from_base) {
            return Err(invalid(format!(
                "robot `{}`: base pose is not finite",
                placed.id
            )));
        }
        let loaded = self.load_model(placed)?;
        let desc = loaded.description.clone();
        let embodiment = placed.model.embodiment();
        let base_link = loaded.base_link;
        let base_name = loaded.base_link_name().to_owned();
        let model_err = |source| PhysicsError::Model {
            robot: placed.id.clone(),
            source,
        };
        let q = if embodiment == Embodiment::MobileBase {
            // The wheels start at zero whatever the snapshot says: they are not a pose.
            loaded.default_joints.clone()
        } else if placed.joint_positions.is_empty() {
            // No joints in the snapshot: the model's default (home) configuration, as the
            // pipeline assumes when it plans (so the first trajectory point is where the twin
            // is).
            loaded.default_joints.clone()
        } else {
            desc.check_joint_limits(&placed.joint_positions)
                .map_err(|e| invalid(format!("robot `{}`: joint positions: {e}", placed.id)))?;
            placed.joint_positions.clone()
        };
        let root_from_link = desc.link_poses(&q).map_err(model_err)?;
        let mut world_from_root = placed.world_from_base * root_from_link[base_link].inverse();
        // Support check (and the footprint lift of a mobile base): the registry's one rule.
        let standing = PlacedRobot {
            joint_positions: q.clone(),
            ..placed.clone()
        };
        let mut lift = loaded
            .support_lift(scene, &standing, self.options.surface_tolerance_m)
            .map_err(|off| PhysicsError::BaseOffSurface {
                robot: placed.id.clone(),
                x: off.x,
                y: off.y,
                lowest_z: off.lowest_z,
                floor_z: scene.floor.height,
                surfaces: off
                    .supports
                    .iter()
                    .filter(|s| s.starts_with("surface"))
                    .map(|s| format!(", {s}"))
                    .collect(),
                tolerance: off.tolerance_m,
            })?;
        if embodiment == Embodiment::MobileBase {
            // A free body settles onto its support from a hair above it.
            lift += MOBILE_SETTLE_M;
        }
        world_from_root = Translation3::new(0.0, 0.0, lift) * world_from_root;
        let articulation = match embodiment {
            Embodiment::MobileBase => Articulation::FreeRootImpulse,
            Embodiment::Humanoid if self.options.humanoid_impulse_joints => {
                Articulation::FixedRootImpulse
            }
            _ => Articulation::FixedRootMultibody,
        };
        let gains = if embodiment == Embodiment::MobileBase {
            mobile::wheel_gains(&desc)
        } else {
            arm::drive_gains(&desc, base_link, self.options.dt)
        };
        let index = self.robots.len() as u16;
        let body = robot_body::build(
            &mut self.phys,
            &desc,
            &BuildSpec {
                robot_index: index,
                world_from_root,
                q: &q,
                articulation,
                gains: &gains,
                friction: self.options.robot_friction,
                // Arms and the humanoid pass close to objects: their contacts must be exact.
                // The skid-steer's wheels roll on the floor, where recycled contacts are
                // what its go-to-goal tuning was made with.
                exact_contacts: embodiment != Embodiment::MobileBase,
                mount: None,
                link_tag_offset: 0,
                part_tag_offset: 0,
            },
        );
        for w in &body.warnings {
            tracing::warn!(robot = %placed.id, "{w}");
            self.warnings.push(format!("robot `{}`: {w}", placed.id));
        }
        for w in desc.warnings.iter().chain(loaded.collision.warnings()) {
            self.warnings.push(format!("robot `{}`: {w}", placed.id));
        }
        if articulation != Articulation::FreeRootImpulse && self.options.gravity_compensation {
            for part in &body.parts {
                if let Some(rb) = self.phys.bodies.get_mut(part.body) {
                    rb.set_gravity_scale(0.0, true);
                }
            }
        }
        let support_parts = support_parts(&loaded, &body, &root_from_link, &world_from_root);
        let tool_chain = match embodiment {
            Embodiment::Manipulator => loaded.tool_link_name(),
            _ => None,
        }
        .map(|tool| Chain::from_description(&desc, &base_name, tool))
        .transpose()
        .map_err(|source| PhysicsError::Kinematics {
            robot: placed.id.clone(),
            source,
        })?;
        let wheels = (embodiment == Embodiment::MobileBase).then(|| Wheels::new(&desc, &body));
        let joint_names = desc
            .movable_joint_names()
            .iter()
            .map(|s| s.to_string())
            .collect();
        let limits = desc.movable_joint_limits();
        let n = desc.dof();
        self.robots.push(RobotTwin {
            id: placed.id.clone(),
            model: placed.model.clone(),
            embodiment,
            desc,
            body,
            base_link,
            tool_chain,
            joint_names,
            limits,
            target_q: q,
            target_qd: vec![0.0; n],
            wheels,
            support_parts,
            task: Task::Hold,
            tool: None,
        });
        let r = self.robots.len() - 1;
        self.write_targets(r);
        self.add_tool(r, placed)?;
        self.set_sleep_allowed(r, self.options.allow_sleep);
        Ok(())
    }

    /// Builds the tool of `placed` (if it has one) on robot `r`'s tool link, and the grasp
    /// of the object it starts holding.
    fn add_tool(&mut self, r: usize, placed: &PlacedRobot) -> Result<(), PhysicsError> {
        let model_err = |source| PhysicsError::Model {
            robot: placed.id.clone(),
            source,
        };
        let Some(loaded) = ModelRegistry::shared().tool_of(placed).map_err(model_err)? else {
            if let Some(label) = &placed.holding {
                return Err(invalid(format!(
                    "robot `{}` holds `{label}` but carries no tool",
                    placed.id
                )));
            }
            return Ok(());
        };
        let robot = &self.robots[r];
        let flange = robot
            .tool_chain
            .as_ref()
            .and_then(|c| robot.desc.link_id(c.tip_link()).ok())
            .ok_or_else(|| {
                invalid(format!(
                    "robot `{}` carries a tool but has no tool link",
                    placed.id
                ))
            })?;
        let held = match &placed.holding {
            Some(label) => Some(
                self.objects
                    .iter()
                    .position(|o| &o.label == label && o.body.is_some())
                    .ok_or_else(|| {
                        invalid(format!(
                            "robot `{}` holds `{label}`, which is no dynamic object of the scene",
                            placed.id
                        ))
                    })?,
            ),
            None => None,
        };
        let world_from_tcp = self.world_from_link(r, flange) * loaded.flange_from_tcp;
        let q_tool = match held {
            Some(o) => {
                let width = self.width_across_jaws(o, &world_from_tcp);
                loaded.joints_at_opening(width)
            }
            None => loaded.open_joints(),
        };
        let tool = crate::tool::build_tool(self, r, loaded, flange, &q_tool);
        self.robots[r].tool = Some(tool);
        if let Some(o) = held {
            self.establish(r, o);
            let command = crate::tool::JawCommand::Close;
            if let Some(t) = &mut self.robots[r].tool {
                t.jaws = command;
            }
        }
        self.write_jaw_targets(r);
        Ok(())
    }

    /// Width of object `o` across the jaws (the TCP's y axis), m: its extent along that
    /// axis (its collider's bounding box in the TCP frame).
    fn width_across_jaws(&self, o: usize, world_from_tcp: &Isometry3<f64>) -> f64 {
        let Some(c) = self.phys.colliders.get(self.objects[o].collider) else {
            return 0.0;
        };
        let tcp_from_collider =
            world_from_tcp.inverse() * crate::convert::pose_to_iso(c.position());
        let aabb = c
            .shape()
            .compute_aabb(&crate::convert::iso_to_pose(&tcp_from_collider));
        aabb.maxs.y - aabb.mins.y
    }

    /// Robot links intersecting anything but their own robot (and, for wheels and feet, the
    /// floor and tables) in the build configuration, as warnings.
    pub(super) fn initial_contacts(&self) -> Vec<String> {
        use rapier3d_f64::parry::query::intersection_test;
        let mut out = Vec::new();
        for (r, robot) in self.robots.iter().enumerate() {
            for (p, part) in robot.body.parts.iter().enumerate() {
                if part.fixed {
                    continue;
                }
                for &c in &part.colliders {
                    let Some(own) = self.phys.colliders.get(c) else {
                        continue;
                    };
                    for (other_handle, other) in self.phys.colliders.iter() {
                        let tag = ColliderTag::decode(other.user_data);
                        let skip = match tag {
                            Some(ColliderTag::RobotLink { robot: o, .. }) => o as usize == r,
                            Some(ColliderTag::Floor) | Some(ColliderTag::Surface(_)) => {
                                robot.support_parts.contains(&p)
                            }
                            // A tool closed on the object it starts holding.
                            Some(ColliderTag::Object(o)) => {
                                p >= robot.tool.as_ref().map_or(usize::MAX, |t| t.part_offset)
                                    && robot
                                        .tool
                                        .as_ref()
                                        .and_then(|t| t.held.as_ref())
                                        .is_some_and(|h| h.object == o as usize)
                            }
                            _ => false,
                        };
                        if skip || other_handle == c {
                            continue;
                        }
                        let hit = intersection_test(
                            own.position(),
                            own.shape(),
                            other.position(),
                            other.shape(),
                        )
                        .is_ok_and(|i| i.intersecting);
                        if hit {
                            let link = match ColliderTag::decode(own.user_data) {
                                Some(ColliderTag::RobotLink { link, .. }) => {
                                    self.tagged_link_name(r, link as usize)
                                }
                                _ => "?".to_owned(),
                            };
                            out.push(format!(
                                "robot `{}`: link `{link}` touches {} in the scene's configuration",
                                robot.id,
                                self.describe_collider(tag)
                            ));
                        }
                    }
                }
            }
        }
        out.dedup();
        out
    }
}

/// Parts whose lowest point touches the support at build time (tyres, soles): only these
/// may touch the floor and tables without it counting as a collision. A fixed root never
/// generates contacts with static geometry, so it needs no entry.
fn support_parts(
    loaded: &LoadedModel,
    body: &RobotBody,
    root_from_link: &[Isometry3<f64>],
    world_from_root: &Isometry3<f64>,
) -> Vec<usize> {
    let world_from_links: Vec<Isometry3<f64>> =
        root_from_link.iter().map(|p| world_from_root * p).collect();
    let collision = &loaded.collision;
    let Some(lowest) = collision.lowest_z(&world_from_links) else {
        return Vec::new();
    };
    let mut out = Vec::new();
    for p in 0..body.parts.len() {
        let part_low = (0..world_from_links.len())
            .filter(|id| body.link_part[*id] == p)
            .filter_map(|id| collision.link_lowest_z(id, &world_from_links[id]))
            .reduce(f64::min);
        if part_low.is_some_and(|z| z - lowest < 0.01) {
            out.push(p);
        }
    }
    out
}
