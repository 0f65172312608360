//! Robots in the twin world: each placed robot's description loaded, its articulated body
//! built at its placed pose, lifted onto the surface it stands on (or refused when it stands
//! on none), and the links that touch the scene at build time listed.

use super::*;

impl TwinWorld {
    fn load_description(&self, placed: &PlacedRobot) -> Result<RobotDescription, PhysicsError> {
        let model_err = |source| PhysicsError::Model {
            robot: placed.id.clone(),
            source,
        };
        match &placed.model {
            RobotModel::Custom { urdf, .. } => {
                let mut path = PathBuf::from(urdf);
                if path.is_relative()
                    && let Some(dir) = &self.options.urdf_dir
                {
                    path = dir.join(path);
                }
                orcestra_robot_model::load_urdf_file(&path, &PackagePath::new()).map_err(model_err)
            }
            builtin => match orcestra_robot_model::builtin_description(builtin) {
                Some(r) => r.map_err(model_err),
                None => Err(invalid(format!("robot `{}`: unknown model", placed.id))),
            },
        }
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
        let desc = self.load_description(placed)?;
        let embodiment = placed.model.embodiment();
        let info = orcestra_robot_model::model_info(&placed.model);
        let base_name = info.map_or(desc.links[desc.root_link].name.as_str(), |i| i.base_link);
        let model_err = |source| PhysicsError::Model {
            robot: placed.id.clone(),
            source,
        };
        let base_link = desc.link_id(base_name).map_err(model_err)?;
        let home = orcestra_robot_model::catalogue::home_configuration(&placed.model);
        let q = if embodiment != Embodiment::MobileBase
            && placed.joint_positions.is_empty()
            && home.len() == desc.dof()
        {
            // No joints in the snapshot: the model's home configuration, as the pipeline
            // assumes when it plans (so the first trajectory point is where the twin is).
            home.to_vec()
        } else if placed.joint_positions.is_empty() || embodiment == Embodiment::MobileBase {
            desc.movable_joint_limits()
                .iter()
                .map(|l| {
                    0.0f64
                        .clamp(l.lower.min(0.0), l.upper.max(0.0))
                        .clamp(l.lower, l.upper)
                })
                .collect::<Vec<_>>()
        } else {
            desc.check_joint_limits(&placed.joint_positions)
                .map_err(|e| invalid(format!("robot `{}`: joint positions: {e}", placed.id)))?;
            placed.joint_positions.clone()
        };
        let root_from_link = desc.link_poses(&q).map_err(model_err)?;
        let mut world_from_root = placed.world_from_base * root_from_link[base_link].inverse();
        // Support check (and the footprint lift of a mobile base).
        let lift = self.support_lift(scene, placed, &desc, &world_from_root, &root_from_link)?;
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
            },
        );
        for w in &body.warnings {
            tracing::warn!(robot = %placed.id, "{w}");
            self.warnings.push(format!("robot `{}`: {w}", placed.id));
        }
        for w in &desc.warnings {
            self.warnings.push(format!("robot `{}`: {w}", placed.id));
        }
        if articulation != Articulation::FreeRootImpulse && self.options.gravity_compensation {
            for part in &body.parts {
                if let Some(rb) = self.phys.bodies.get_mut(part.body) {
                    rb.set_gravity_scale(0.0, true);
                }
            }
        }
        let support_parts = support_parts(&desc, &body, &root_from_link, &world_from_root);
        let tool_chain = match (embodiment, info.and_then(|i| i.tool_link), &placed.model) {
            (Embodiment::Manipulator, Some(tool), _) => Some(tool.to_owned()),
            (Embodiment::Manipulator, None, RobotModel::Custom { tip_link, .. }) => {
                tip_link.clone()
            }
            _ => None,
        }
        .map(|tool| Chain::from_description(&desc, base_name, &tool))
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
        });
        let r = self.robots.len() - 1;
        self.write_targets(r);
        self.set_sleep_allowed(r, self.options.allow_sleep);
        Ok(())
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
                            let link = ColliderTag::decode(own.user_data)
                                .and_then(|t| match t {
                                    ColliderTag::RobotLink { link, .. } => {
                                        robot.desc.links.get(link as usize)
                                    }
                                    _ => None,
                                })
                                .map_or("?", |l| l.name.as_str());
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

    /// How far to raise the robot so that it stands on its support; error when it stands on
    /// none.
    fn support_lift(
        &self,
        scene: &Scene,
        placed: &PlacedRobot,
        desc: &RobotDescription,
        world_from_root: &Isometry3<f64>,
        root_from_link: &[Isometry3<f64>],
    ) -> Result<f64, PhysicsError> {
        let Some(lowest) = robot_body::lowest_collision_z(desc, world_from_root, root_from_link)
        else {
            return Ok(0.0);
        };
        let base = placed.world_from_base.translation.vector;
        let tol = self.options.surface_tolerance_m;
        let mut supports = Vec::new();
        if scene.floor.contains_xy(base.x, base.y) {
            supports.push(scene.floor.height);
        }
        let mut listed = String::new();
        for s in &scene.surfaces {
            if s.contains_xy(base.x, base.y) {
                supports.push(s.height);
                listed.push_str(&format!(", surface `{}` at z = {:.3} m", s.id, s.height));
            }
        }
        let mobile = placed.model.embodiment() == Embodiment::MobileBase;
        // A free body settles onto its support from a hair above it.
        let settle = if mobile { 5e-4 } else { 0.0 };
        if let Some(h) = supports.iter().find(|&&h| (lowest - h).abs() <= tol) {
            return Ok(if mobile { h - lowest + settle } else { 0.0 });
        }
        if mobile && let Some(h) = supports.iter().find(|&&h| (base.z - h).abs() <= tol) {
            return Ok(h - lowest + settle);
        }
        Err(PhysicsError::BaseOffSurface {
            robot: placed.id.clone(),
            x: base.x,
            y: base.y,
            lowest_z: lowest,
            floor_z: scene.floor.height,
            surfaces: listed,
            tolerance: tol,
        })
    }
}

/// Parts whose lowest point touches the support at build time (tyres, soles): only these
/// may touch the floor and tables without it counting as a collision. A fixed root never
/// generates contacts with static geometry, so it needs no entry.
fn support_parts(
    desc: &RobotDescription,
    body: &RobotBody,
    root_from_link: &[Isometry3<f64>],
    world_from_root: &Isometry3<f64>,
) -> Vec<usize> {
    let Some(lowest) = robot_body::lowest_collision_z(desc, world_from_root, root_from_link) else {
        return Vec::new();
    };
    let mut out = Vec::new();
    for p in 0..body.parts.len() {
        let part_low = desc
            .links
            .iter()
            .enumerate()
            .filter(|(id, _)| body.link_part[*id] == p)
            .filter_map(|(id, link)| {
                robot_body::link_lowest_z(link, &(world_from_root * root_from_link[id]))
            })
            .reduce(f64::min);
        if part_low.is_some_and(|z| z - lowest < 0.01) {
            out.push(p);
        }
    }
    out
}
