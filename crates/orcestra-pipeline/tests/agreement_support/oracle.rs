//! Independent oracles for rejections without a motion: plain geometry for "inside an
//! obstacle" and "off the floor", every closed-form IK branch (arms) or a long position-only
//! IK search (the G1) for "out of reach".

use nalgebra::{Isometry3, Point3, Translation3};
use orcestra_kinematics::humanoid::{G1_ARM_BASE_LINK, g1_arm_from_description};
use orcestra_kinematics::ik::{ArmKinematics, IkOptions, IkTarget, SolverKind};
use orcestra_plan::{JointTrajectory, MetricPlan, ObjectShape, PlanMotion, RejectionReason};
use orcestra_robot_model::Geometry;

use super::{Judge, Verdict};

/// The plan's waypoint `index` as a world point (route points at the obstacle probe height).
fn waypoint(plan: &MetricPlan, index: usize) -> Option<Point3<f64>> {
    match &plan.motion {
        PlanMotion::ArmTcpPath { world_tcp_targets } => world_tcp_targets
            .get(index)
            .map(|t| Point3::from(t.position)),
        PlanMotion::HumanoidReach {
            world_hand_targets, ..
        } => world_hand_targets.get(index).map(|&p| Point3::from(p)),
        PlanMotion::BaseRoute { world_route_points } => world_route_points.get(index).map(|p| {
            Point3::new(
                p[0],
                p[1],
                orcestra_pipeline::feasible::base::OBSTACLE_PROBE_HEIGHT_M,
            )
        }),
    }
}

/// Depth of `p` inside a primitive at `world_from_shape` (negative outside), m.
fn depth_in(geometry: &Geometry, world_from_shape: &Isometry3<f64>, p: &Point3<f64>) -> f64 {
    let l = world_from_shape.inverse_transform_point(p);
    match geometry {
        Geometry::Box { half_extents: h } => {
            (h.x - l.x.abs()).min(h.y - l.y.abs()).min(h.z - l.z.abs())
        }
        Geometry::Sphere { radius } => radius - l.coords.norm(),
        Geometry::Cylinder { radius, length } => {
            (radius - l.x.hypot(l.y)).min(length / 2.0 - l.z.abs())
        }
        Geometry::Capsule { radius, length } => {
            let z = l.z.clamp(-length / 2.0, length / 2.0);
            radius - (l.coords - nalgebra::Vector3::new(0.0, 0.0, z)).norm()
        }
        _ => f64::NEG_INFINITY,
    }
}

/// The target lies inside the named obstacle, by plain geometry.
pub fn inside_obstacle(judge: &Judge, plan: &MetricPlan, index: usize, obstacle: &str) -> Verdict {
    let Some(p) = waypoint(plan, index) else {
        return Verdict::Disagree(format!("inside `{obstacle}`: no waypoint {index}"));
    };
    let scene = &judge.scene;
    let depth = if obstacle == "floor" {
        scene.floor.height - p.z
    } else if let Some(s) = scene.surfaces.iter().find(|s| s.id == obstacle) {
        let (sn, c) = s.yaw.sin_cos();
        let (dx, dy) = (p.x - s.centre[0], p.y - s.centre[1]);
        let (lx, ly) = (c * dx + sn * dy, -sn * dx + c * dy);
        (s.half_extents[0] - lx.abs())
            .min(s.half_extents[1] - ly.abs())
            .min(s.height - p.z)
            .min(p.z - scene.floor.height)
    } else if let Some(o) = scene.objects.iter().find(|o| o.label == obstacle) {
        let l = o.world_from_object.inverse_transform_point(&p);
        match &o.shape {
            ObjectShape::Box { half_extents: h }
            | ObjectShape::Mesh {
                half_extents: h, ..
            } => (h[0] - l.x.abs())
                .min(h[1] - l.y.abs())
                .min(h[2] - l.z.abs()),
            ObjectShape::Sphere { radius } => radius - l.coords.norm(),
            ObjectShape::Cylinder {
                radius,
                half_height,
            } => (radius - l.x.hypot(l.y)).min(half_height - l.z.abs()),
        }
    } else {
        robot_link_depth(judge, obstacle, &p)
    };
    if depth >= 0.0 {
        Verdict::Agree("inside an obstacle (geometry)")
    } else {
        Verdict::Disagree(format!(
            "inside `{obstacle}`, but {:.1} mm outside it",
            -depth * 1000.0
        ))
    }
}

/// Depth of `p` in a robot link named `robot ID/LINK` or `own link LINK`.
fn robot_link_depth(judge: &Judge, obstacle: &str, p: &Point3<f64>) -> f64 {
    let (robot_id, link) = match obstacle.strip_prefix("own link ") {
        Some(link) => (judge.robot_id.as_str(), link),
        None => match obstacle
            .strip_prefix("robot ")
            .and_then(|r| r.split_once('/'))
        {
            Some((id, link)) => (id, link),
            None => return f64::NEG_INFINITY,
        },
    };
    let model = judge.pipeline.scene_model();
    let Some(robot) = judge.scene.robot(robot_id) else {
        return f64::NEG_INFINITY;
    };
    let d = model.description(robot_id).unwrap();
    let root = d.links[d.root_link].name.clone();
    let poses = model
        .world_link_poses(robot, &root, &model.current_joints(robot))
        .unwrap();
    let Ok(l) = d.link_id(link) else {
        return f64::NEG_INFINITY;
    };
    d.links[l]
        .collisions
        .iter()
        .map(|s| depth_in(&s.geometry, &(poses[l] * s.link_from_shape), p))
        .fold(f64::NEG_INFINITY, f64::max)
}

/// The route point lies outside the floor's area.
pub fn off_floor(judge: &Judge, plan: &MetricPlan, index: usize) -> Verdict {
    let Some(p) = waypoint(plan, index) else {
        return Verdict::Disagree(format!("off the floor: no point {index}"));
    };
    let h = judge.scene.floor.half_extents;
    if p.x.abs() > h[0] || p.y.abs() > h[1] {
        Verdict::Agree("off the floor (geometry)")
    } else {
        Verdict::Disagree("off the floor, but the point is on it".into())
    }
}

/// No IK reaches the target: every closed-form branch at the pose the path holds (arms),
/// or a long position-only search (the G1). A base that cannot reach its goal is run.
pub fn unreachable(
    judge: &mut Judge,
    plan: &MetricPlan,
    index: usize,
    reason: &RejectionReason,
) -> Verdict {
    let Some(target) = waypoint(plan, index) else {
        return Verdict::Disagree(format!("{reason}: no waypoint {index}"));
    };
    let robot = judge.scene.robot(&judge.robot_id).unwrap().clone();
    let model = judge.pipeline.scene_model();
    let description = model.description(&robot.id).unwrap();
    let q = model.current_joints(&robot);
    match &plan.motion {
        PlanMotion::BaseRoute { .. } => judge.motion_aborts(plan, "route not reached"),
        PlanMotion::ArmTcpPath { world_tcp_targets } => {
            let arm = ArmKinematics::from_description(&robot.model, description).unwrap();
            let base_from_tool = arm.chain().fk(&q);
            let base_from_world = robot.world_from_base.inverse();
            let at = |w: &Point3<f64>| {
                let b = base_from_world * w;
                Isometry3::from_parts(Translation3::from(b.coords), base_from_tool.rotation)
            };
            if arm.all_closed_form_solutions(&at(&target)).is_empty() {
                return Verdict::Agree("unreachable (no IK branch)");
            }
            // The waypoint is reachable: some pose of the TCP path to it is not.
            let blocked = path_poses(&base_from_tool, &base_from_world, world_tcp_targets)
                .iter()
                .any(|pose| arm.all_closed_form_solutions(pose).is_empty());
            if blocked {
                Verdict::Agree("unreachable path (no IK branch on the way)")
            } else {
                Verdict::Disagree(format!(
                    "{reason}, but every IK branch family reaches the path"
                ))
            }
        }
        PlanMotion::HumanoidReach { hand, .. } => {
            let arm = g1_arm_from_description(description, *hand).unwrap();
            let root = description.links[description.root_link].name.clone();
            let poses = model.world_link_poses(&robot, &root, &q).unwrap();
            let torso = description.link_id(G1_ARM_BASE_LINK).unwrap();
            let local = poses[torso].inverse() * target;
            let options = IkOptions {
                max_restarts: 3000,
                timeout: std::time::Duration::from_secs(3),
                seed_rng: 0x0AC1E,
                ..IkOptions::default()
            };
            let seed = arm.chain().mid_configuration();
            match arm.solve_with(
                SolverKind::Numeric,
                &IkTarget::Position(local),
                &seed,
                &options,
            ) {
                Err(_) => Verdict::Agree("unreachable (long IK search)"),
                Ok(_) => Verdict::Disagree(format!("{reason}, but a long IK search reaches it")),
            }
        }
    }
}

/// Whether the links named `a` and `b` overlap at some configuration of `trajectory`.
pub fn links_overlap_along(judge: &Judge, trajectory: &JointTrajectory, a: &str, b: &str) -> bool {
    let robot = judge.scene.robot(&judge.robot_id).unwrap();
    let model = judge.pipeline.scene_model();
    let d = model.description(&robot.id).unwrap();
    let (Ok(la), Ok(lb)) = (d.link_id(a), d.link_id(b)) else {
        return false;
    };
    let root = d.links[d.root_link].name.clone();
    trajectory.points.iter().any(|point| {
        let poses = model
            .world_link_poses(robot, &root, &point.positions)
            .unwrap();
        d.links[la].collisions.iter().any(|sa| {
            d.links[lb].collisions.iter().any(|sb| {
                orcestra_grounding::geometries_overlap(
                    &sa.geometry,
                    &(poses[la] * sa.link_from_shape),
                    &sb.geometry,
                    &(poses[lb] * sb.link_from_shape),
                )
            })
        })
    })
}

/// Whether a corner of the base's collision shapes' boxes lies off the floor with the base
/// at `(x, y, yaw)`.
pub fn footprint_off_floor(judge: &Judge, [x, y, yaw]: [f64; 3], margin: f64) -> bool {
    let robot = judge.scene.robot(&judge.robot_id).unwrap();
    let moved = orcestra_plan::PlacedRobot {
        world_from_base: orcestra_plan::planar_pose(x, y, robot.world_from_base.translation.z, yaw),
        ..robot.clone()
    };
    let model = judge.pipeline.scene_model();
    let d = model.description(&robot.id).unwrap();
    let root = d.links[d.root_link].name.clone();
    let poses = model
        .world_link_poses(&moved, &root, &vec![0.0; d.dof()])
        .unwrap();
    let h = judge.scene.floor.half_extents;
    d.links.iter().zip(&poses).any(|(link, pose)| {
        link.collisions.iter().any(|s| {
            let e = match &s.geometry {
                Geometry::Box { half_extents } => *half_extents,
                Geometry::Cylinder { radius, length } => {
                    nalgebra::Vector3::new(*radius, *radius, length / 2.0)
                }
                Geometry::Sphere { radius } => nalgebra::Vector3::repeat(*radius),
                _ => nalgebra::Vector3::zeros(),
            };
            (0..8).any(|k| {
                let sign = |bit: usize| if k & bit == 0 { -1.0 } else { 1.0 };
                let c = pose
                    * s.link_from_shape
                    * Point3::new(sign(1) * e.x, sign(2) * e.y, sign(4) * e.z);
                c.x.abs() > h[0] - margin || c.y.abs() > h[1] - margin
            })
        })
    })
}

/// The straight TCP path from the arm's tool to each target, orientation held, has no
/// continuous closed-form solution: somewhere every branch within the limits lies more
/// than a pre-solve step away from the previous configuration.
pub fn no_continuous_path(judge: &Judge, plan: &MetricPlan) -> Verdict {
    let PlanMotion::ArmTcpPath { world_tcp_targets } = &plan.motion else {
        return Verdict::Disagree("a discontinuity for a plan that is not an arm's".into());
    };
    let robot = judge.scene.robot(&judge.robot_id).unwrap();
    let model = judge.pipeline.scene_model();
    let description = model.description(&robot.id).unwrap();
    let arm = ArmKinematics::from_description(&robot.model, description).unwrap();
    let mut q = model.current_joints(robot);
    let base_from_tool = arm.chain().fk(&q);
    let base_from_world = robot.world_from_base.inverse();
    let max_step = orcestra_kinematics::PresolveOptions::default().max_joint_step_rad;
    for pose in path_poses(&base_from_tool, &base_from_world, world_tcp_targets) {
        let best = arm
            .all_closed_form_solutions(&pose)
            .into_iter()
            .map(|s| {
                let step = s
                    .iter()
                    .zip(&q)
                    .map(|(a, b)| (a - b).abs())
                    .fold(0.0, f64::max);
                (step, s)
            })
            .min_by(|a, b| a.0.total_cmp(&b.0));
        match best {
            Some((step, s)) if step <= max_step => q = s,
            _ => return Verdict::Agree("no continuous path (closed-form chain)"),
        }
    }
    Verdict::Disagree("a continuous closed-form path exists".into())
}

/// Poses every 2 mm along the TCP path through the targets (the kinematics' spline, as the
/// pre-solve samples it), orientation held from the start.
fn path_poses(
    base_from_tool: &Isometry3<f64>,
    base_from_world: &Isometry3<f64>,
    world_tcp_targets: &[orcestra_plan::WorldTcpTarget],
) -> Vec<Isometry3<f64>> {
    let waypoints: Vec<orcestra_kinematics::TcpWaypoint> = world_tcp_targets
        .iter()
        .map(|t| orcestra_kinematics::TcpWaypoint {
            position: base_from_world * Point3::from(t.position),
            orientation: None,
        })
        .collect();
    orcestra_kinematics::TcpSpline::new(base_from_tool, &waypoints)
        .and_then(|spline| spline.sample_through_waypoints(0.002))
        .map(|samples| samples.into_iter().map(|s| s.base_from_tcp).collect())
        .unwrap_or_default()
}

/// Whether the base's collision shapes, grown by `grow`, overlap the named obstacle with
/// the base at `(x, y, yaw)`.
pub fn footprint_near(judge: &Judge, [x, y, yaw]: [f64; 3], obstacle: &str, grow: f64) -> bool {
    let robot = judge.scene.robot(&judge.robot_id).unwrap();
    let moved = orcestra_plan::PlacedRobot {
        world_from_base: orcestra_plan::planar_pose(x, y, robot.world_from_base.translation.z, yaw),
        ..robot.clone()
    };
    let model = judge.pipeline.scene_model();
    let d = model.description(&robot.id).unwrap();
    let root = d.links[d.root_link].name.clone();
    let poses = model
        .world_link_poses(&moved, &root, &vec![0.0; d.dof()])
        .unwrap();
    shapes_near(
        judge,
        d,
        &poses,
        &(0..d.links.len()).collect::<Vec<_>>(),
        obstacle,
        grow,
    )
}

/// Whether the robot's links at joints `q`, grown by `grow`, overlap the named obstacle
/// (`floor`, a surface, an object or another robot's link).
pub fn links_near(judge: &Judge, q: &[f64], obstacle: &str, grow: f64) -> bool {
    let robot = judge.scene.robot(&judge.robot_id).unwrap();
    let model = judge.pipeline.scene_model();
    let d = model.description(&robot.id).unwrap();
    let root = d.links[d.root_link].name.clone();
    let Ok(poses) = model.world_link_poses(robot, &root, q) else {
        return false;
    };
    let links: Vec<usize> = (0..d.links.len()).collect();
    if obstacle == "floor" {
        let floor = judge.scene.floor.height;
        return links.iter().any(|&l| {
            d.links[l].collisions.iter().any(|s| {
                orcestra_pipeline::feasible::arm::lowest_point_z(
                    &s.geometry,
                    &(poses[l] * s.link_from_shape),
                )
                .is_some_and(|z| z < floor + grow)
            })
        });
    }
    shapes_near(judge, d, &poses, &links, obstacle, grow)
}

fn shapes_near(
    judge: &Judge,
    d: &orcestra_robot_model::RobotDescription,
    poses: &[Isometry3<f64>],
    links: &[usize],
    obstacle: &str,
    grow: f64,
) -> bool {
    let model = judge.pipeline.scene_model();
    let own = judge.robot_id.clone();
    links.iter().any(|&l| {
        let pose = &poses[l];
        d.links[l].collisions.iter().any(|s| {
            let grown = match &s.geometry {
                Geometry::Box { half_extents } => Geometry::Box {
                    half_extents: half_extents.add_scalar(grow),
                },
                Geometry::Cylinder { radius, length } => Geometry::Cylinder {
                    radius: radius + grow,
                    length: length + 2.0 * grow,
                },
                Geometry::Sphere { radius } => Geometry::Sphere {
                    radius: radius + grow,
                },
                Geometry::Capsule { radius, length } => Geometry::Capsule {
                    radius: radius + grow,
                    length: *length,
                },
                other => other.clone(),
            };
            model
                .colliders()
                .first_overlap(&grown, &(pose * s.link_from_shape), |tag| {
                    text(tag) != obstacle
                        || matches!(tag, orcestra_grounding::ColliderTag::Robot { id, .. } if id == &own)
                })
                .is_some()
        })
    })
}

/// A collider's name as validation's reasons spell it.
fn text(tag: &orcestra_grounding::ColliderTag) -> String {
    match tag {
        orcestra_grounding::ColliderTag::Object { label } => label.clone(),
        orcestra_grounding::ColliderTag::Surface { id } => id.clone(),
        orcestra_grounding::ColliderTag::Robot { id, link } => format!("robot {id}/{link}"),
    }
}
