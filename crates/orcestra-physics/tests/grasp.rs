//! Grasping on the twin: the UR3's parallel gripper moves the orange cube from table_a to
//! table_b, the KR 600's vacuum plate moves the blue crate from stand_a to stand_b, grasps
//! that fail, a carried object that collides, an arm link that still collides, and
//! determinism. Trajectories are built here by hand: top-down TCP poses, IK nearest the
//! previous configuration, rest-to-rest joint moves, dwells with gripper events.
//! Run in release: `cargo test -p orcestra-physics --release --test grasp`.

mod common;

use std::f64::consts::{FRAC_PI_2, PI};

use common::joint_move;
use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use orcestra_kinematics::{ArmKinematics, IkOptions, IkTarget};
use orcestra_physics::*;
use orcestra_plan::{
    GripperAction, GripperEvent, JointTrajectory, JointTrajectoryPoint, ObjectShape, RobotModel,
    Scene, ToolModel, pick_place_scene,
};
use orcestra_robot_model::ModelRegistry;

const DWELL_S: f64 = 0.6;

/// One step of a hand-built pick-and-place program.
enum Step {
    /// Move the TCP to this world pose (rest to rest, joint space).
    To(Isometry3<f64>),
    /// Hold still for the dwell, with this gripper action at its start.
    Dwell(GripperAction),
}

/// `world_from_tcp` pointing straight down (TCP z = world −z) at (x, y, z), turned `yaw`
/// about world z (yaw 0: the jaws close along world y).
fn top_down(x: f64, y: f64, z: f64, yaw: f64) -> Isometry3<f64> {
    Isometry3::from_parts(
        Translation3::new(x, y, z),
        UnitQuaternion::from_axis_angle(&Vector3::z_axis(), yaw)
            * UnitQuaternion::from_axis_angle(&Vector3::x_axis(), PI),
    )
}

/// The robot's arm kinematics solving for its tool's TCP.
fn tcp_kinematics(model: &RobotModel, tool: ToolModel) -> ArmKinematics {
    let registry = ModelRegistry::shared();
    let loaded = registry.get(model, None).unwrap();
    let tool = registry.tool(tool).unwrap();
    ArmKinematics::from_description_with_tool(
        model,
        &loaded.description,
        &tool.flange_from_tcp,
        "tcp",
    )
    .unwrap()
}

/// The trajectory of `steps` from `q_start`, moves timed at `rate`.
fn program(scene: &Scene, robot_id: &str, steps: &[Step], rate: f64) -> JointTrajectory {
    let placed = scene.robots.iter().find(|r| r.id == robot_id).unwrap();
    let arm = tcp_kinematics(&placed.model, placed.tool.unwrap());
    let mut q = placed.joint_positions.clone();
    let mut traj: Option<JointTrajectory> = None;
    let mut events = Vec::new();
    for step in steps {
        let t_end = traj.as_ref().map_or(0.0, |t| t.duration());
        let leg = match step {
            Step::To(world_from_tcp) => {
                let base_from_tcp = placed.world_from_base.inverse() * world_from_tcp;
                let next = arm
                    .solve(&IkTarget::Pose(base_from_tcp), &q, &IkOptions::default())
                    .unwrap_or_else(|e| panic!("IK for {world_from_tcp:?}: {e}"));
                let leg = joint_move(&placed.model, &q, &next, rate);
                q = next;
                leg
            }
            Step::Dwell(action) => {
                events.push(GripperEvent {
                    time_from_start: t_end,
                    dwell_s: DWELL_S,
                    action: action.clone(),
                });
                let mut leg = joint_move(&placed.model, &q, &q, rate);
                leg.points.truncate(1);
                leg.points.push(JointTrajectoryPoint {
                    time_from_start: DWELL_S,
                    positions: q.clone(),
                    velocities: vec![0.0; q.len()],
                    accelerations: vec![],
                });
                leg
            }
        };
        match &mut traj {
            None => traj = Some(leg),
            Some(t) => t.points.extend(leg.points.into_iter().skip(1).map(|mut p| {
                p.time_from_start += t_end;
                p
            })),
        }
    }
    let mut traj = traj.unwrap();
    traj.gripper_events = events;
    traj
}

fn grasp(object: &str) -> Step {
    Step::Dwell(GripperAction::Grasp {
        object: object.into(),
    })
}

const CUBE: &str = "orange cube";
const CUBE_FROM: [f64; 3] = [0.32, 0.18, 0.775];
/// A free spot on table_b (the green cube is 7.5 cm away, the screwdriver 15 cm).
const CUBE_TO: [f64; 3] = [0.05, 0.62, 0.775];

/// The UR3 picking the orange cube on table_a and placing it on table_b, at `rate`.
fn ur3_pick_place(scene: &Scene, rate: f64) -> JointTrajectory {
    let [x0, y0, z0] = CUBE_FROM;
    let [x1, y1, z1] = CUBE_TO;
    program(
        scene,
        "ur3",
        &[
            Step::To(top_down(x0, y0, z0 + 0.10, 0.0)),
            Step::To(top_down(x0, y0, z0, 0.0)),
            grasp(CUBE),
            Step::To(top_down(x0, y0, z0 + 0.10, 0.0)),
            Step::To(top_down(0.2, 0.42, z0 + 0.2, 0.0)),
            Step::To(top_down(x1, y1, z1 + 0.10, 0.0)),
            Step::To(top_down(x1, y1, z1 + 0.003, 0.0)),
            Step::Dwell(GripperAction::Release),
            Step::To(top_down(x1, y1, z1 + 0.10, 0.0)),
        ],
        rate,
    )
}

/// Runs `traj` on `robot`, recording the `label`'s highest z, with `options`.
fn run(
    world: &mut TwinWorld,
    robot: &str,
    traj: &JointTrajectory,
    label: &str,
) -> (ExecutionReport, f64) {
    let mut max_z = f64::NEG_INFINITY;
    let report = world
        .execute_joint_trajectory_with(
            robot,
            traj,
            &ExecutionOptions::default(),
            Some(&mut |w: &TwinWorld| {
                max_z = max_z.max(w.object_pose(label).unwrap().translation.z);
            }),
        )
        .unwrap();
    (report, max_z)
}

/// Completed, one released grasp with little slip, the object on `to` upright, listed as
/// moved, and lifted on the way.
fn assert_moved(
    world: &TwinWorld,
    report: &ExecutionReport,
    label: &str,
    from: [f64; 3],
    to: [f64; 3],
    max_z: f64,
) {
    assert_eq!(report.outcome, Outcome::Completed, "{report:#?}");
    assert_eq!(report.grasps.len(), 1, "{:?}", report.grasps);
    let g = &report.grasps[0];
    assert_eq!(g.object, label);
    assert!(g.released_at_s.is_some_and(|t| t > g.grasped_at_s));
    assert!(g.max_slip_m <= 0.005, "slip {} m", g.max_slip_m);
    let pose = world.object_pose(label).unwrap();
    let error = (pose.translation.vector - Vector3::from(to)).norm();
    let tilt = (pose.rotation * Vector3::z()).z.clamp(-1.0, 1.0).acos();
    println!(
        "{label}: slip {:.2} mm, placed {:.2} mm from the plan, tilt {:.3}°, highest z {:.3} m",
        g.max_slip_m * 1e3,
        error * 1e3,
        tilt.to_degrees(),
        max_z
    );
    assert!(error < 0.02, "placed {error} m from the plan");
    assert!(tilt < 0.05, "tilted {tilt} rad");
    assert!(max_z > from[2] + 0.05, "lifted only to {max_z}");
    let moved = report
        .objects_moved
        .iter()
        .find(|m| m.label == label)
        .unwrap_or_else(|| panic!("{label} not in {:?}", report.objects_moved));
    assert!((Vector3::from(moved.start_position) - Vector3::from(from)).norm() < 0.005);
    assert_eq!(
        moved.final_position,
        <[f64; 3]>::from(pose.translation.vector)
    );
    assert_eq!(world.held_object(&report.robot_id).unwrap(), None);
}

#[test]
fn ur3_moves_the_orange_cube_to_table_b() {
    let scene = pick_place_scene();
    let mut world = TwinWorld::from_scene(&scene).unwrap();
    // Both tools are built touching nothing.
    assert!(world.warnings().is_empty(), "{:?}", world.warnings());
    // The jaws start open.
    let jaws = world.tool_joint_positions("ur3").unwrap();
    assert_eq!(jaws.len(), 2);
    assert!(jaws.iter().all(|j| (j - 0.0425).abs() < 1e-6), "{jaws:?}");
    let traj = ur3_pick_place(&scene, 1.0);
    let (report, max_z) = run(&mut world, "ur3", &traj, CUBE);
    assert_moved(&world, &report, CUBE, CUBE_FROM, CUBE_TO, max_z);
    // Nothing else moved (more than a millimetre).
    assert_eq!(report.objects_moved.len(), 1, "{:?}", report.objects_moved);
    // Open again after the release.
    let jaws = world.tool_joint_positions("ur3").unwrap();
    assert!(jaws.iter().all(|j| *j > 0.04), "{jaws:?}");
    // The snapshot carries the tool and the simulated object pose.
    let snap = world.scene_snapshot();
    let ur3 = snap.robots.iter().find(|r| r.id == "ur3").unwrap();
    assert_eq!(ur3.tool, Some(ToolModel::ParallelGripper85));
    let cube = snap.objects.iter().find(|o| o.label == CUBE).unwrap();
    assert_eq!(cube.world_from_object, world.object_pose(CUBE).unwrap());
}

/// The same fast carry held by pad friction alone (no weld): the measurement behind
/// `WorldOptions::grasp_weld`.
#[test]
fn a_friction_grasp_is_measured_against_the_weld() {
    let scene = pick_place_scene();
    let traj = ur3_pick_place(&scene, 1.0);
    let mut slips = Vec::new();
    for weld in [false, true] {
        let options = WorldOptions {
            grasp_weld: weld,
            ..WorldOptions::default()
        };
        let mut world = TwinWorld::from_scene_with(&scene, &options).unwrap();
        let (report, max_z) = run(&mut world, "ur3", &traj, CUBE);
        let slip = report.grasps.first().map_or(f64::NAN, |g| g.max_slip_m);
        let placed =
            (world.object_pose(CUBE).unwrap().translation.vector - Vector3::from(CUBE_TO)).norm();
        println!(
            "weld {weld}: {:?}, slip {:.3} mm, placed {:.2} mm off, highest z {max_z:.3}",
            report.outcome,
            slip * 1e3,
            placed * 1e3
        );
        slips.push(slip);
    }
    assert!(slips[1] <= 0.005, "welded slip {} m", slips[1]);
    assert!(
        slips[0].is_finite(),
        "the friction grasp was never established"
    );
}

#[test]
fn kr600_moves_the_blue_crate_with_its_vacuum_plate() {
    let scene = pick_place_scene();
    let mut world = TwinWorld::from_scene(&scene).unwrap();
    assert!(world.tool_joint_positions("kr600").unwrap().is_empty());
    let from = [4.1, -1.3, 0.65];
    let to = [1.9, -1.3, 0.65];
    let top = 0.8;
    let traj = program(
        &scene,
        "kr600",
        &[
            Step::To(top_down(from[0], from[1], top + 0.10, 0.0)),
            Step::To(top_down(from[0], from[1], top - 0.0005, 0.0)),
            grasp("blue crate"),
            Step::To(top_down(from[0], from[1], top + 0.10, 0.0)),
            Step::To(top_down(to[0], to[1], top + 0.10, 0.0)),
            Step::To(top_down(to[0], to[1], top + 0.003, 0.0)),
            Step::Dwell(GripperAction::Release),
            Step::To(top_down(to[0], to[1], top + 0.10, 0.0)),
        ],
        1.0,
    );
    let (report, max_z) = run(&mut world, "kr600", &traj, "blue crate");
    assert_moved(&world, &report, "blue crate", from, to, max_z);
}

#[test]
fn a_grasp_with_nothing_between_the_jaws_fails() {
    let scene = pick_place_scene();
    let mut world = TwinWorld::from_scene(&scene).unwrap();
    let traj = program(
        &scene,
        "ur3",
        &[Step::To(top_down(0.2, 0.35, 0.95, 0.0)), grasp(CUBE)],
        1.0,
    );
    let options = ExecutionOptions {
        sample_every: Some(25),
        ..ExecutionOptions::default()
    };
    let report = world
        .execute_joint_trajectory_with("ur3", &traj, &options, None)
        .unwrap();
    // The samples show the jaws open during the move and closing in the dwell.
    let first = &report.samples[0].tool_joint_positions;
    let last = &report.samples.last().unwrap().tool_joint_positions;
    assert!(first.len() == 2 && first[0] > 0.04, "{first:?}");
    assert!(last[0] < 0.005, "{last:?}");
    match &report.outcome {
        Outcome::Aborted {
            reason: AbortReason::GraspFailed { object, detail },
        } => {
            assert_eq!(object, CUBE);
            assert_eq!(detail, "nothing between the jaws");
        }
        other => panic!("expected a failed grasp, got {other:?}"),
    }
    // It gave up at the end of the dwell, not before.
    let event = &traj.gripper_events[0];
    assert!(report.simulated_s >= event.time_from_start + event.dwell_s);
    assert!(report.simulated_s < event.time_from_start + event.dwell_s + 0.01);
    assert!(report.grasps.is_empty());
    assert_eq!(world.held_object("ur3").unwrap(), None);
    // A dwell that outlasts the trajectory fails when the trajectory ends.
    let mut short = traj.clone();
    short.points.pop();
    let q = world.joint_positions("ur3").unwrap();
    for p in &mut short.points {
        p.positions = q.clone();
        p.velocities.clear();
    }
    short.gripper_events[0].time_from_start = short.duration();
    let report = world.execute_joint_trajectory("ur3", &short).unwrap();
    assert!(
        matches!(&report.outcome, Outcome::Aborted { reason: AbortReason::GraspFailed { detail, .. } }
            if detail.contains("when the trajectory ended")),
        "{:?}",
        report.outcome
    );
    // The jaws closed fully on nothing.
    let jaws = world.tool_joint_positions("ur3").unwrap();
    assert!(jaws.iter().all(|j| *j < 1e-3), "{jaws:?}");
}

#[test]
fn a_held_cube_driven_into_the_black_box_aborts() {
    let scene = pick_place_scene();
    let mut world = TwinWorld::from_scene(&scene).unwrap();
    let [x0, y0, z0] = CUBE_FROM;
    // Jaws along world x, so the cube's face leads towards the box (at y ≤ 0.03).
    let yaw = FRAC_PI_2;
    let traj = program(
        &scene,
        "ur3",
        &[
            Step::To(top_down(x0, y0, z0 + 0.10, yaw)),
            Step::To(top_down(x0, y0, z0, yaw)),
            grasp(CUBE),
            Step::To(top_down(x0, y0, z0 + 0.025, yaw)),
            Step::To(top_down(0.27, 0.0, z0 + 0.025, yaw)),
        ],
        0.5,
    );
    let report = world.execute_joint_trajectory("ur3", &traj).unwrap();
    match &report.outcome {
        Outcome::Aborted {
            reason: AbortReason::CarriedObjectCollision { object, with },
        } => {
            assert_eq!(object, CUBE);
            assert_eq!(with, "object:black box");
        }
        other => panic!("expected a carried-object collision, got {other:?}"),
    }
    // Still held, and the record says so.
    assert_eq!(world.held_object("ur3").unwrap().as_deref(), Some(CUBE));
    assert_eq!(report.grasps.len(), 1);
    assert_eq!(report.grasps[0].released_at_s, None);
    let snap = world.scene_snapshot();
    let ur3 = snap.robots.iter().find(|r| r.id == "ur3").unwrap();
    assert_eq!(ur3.holding.as_deref(), Some(CUBE));
}

#[test]
fn an_arm_link_touching_a_grasp_object_still_aborts() {
    let mut scene = pick_place_scene();
    let ur3 = scene.robots.iter().find(|r| r.id == "ur3").unwrap().clone();
    let q0 = ur3.joint_positions.clone();
    let mut q1 = q0.clone();
    q1[0] += 0.6;
    // A post where the middle of the forearm will be after the turn.
    let mut probe_scene = scene.clone();
    probe_scene
        .robots
        .iter_mut()
        .find(|r| r.id == "ur3")
        .unwrap()
        .joint_positions = q1.clone();
    let probe = TwinWorld::from_scene(&probe_scene).unwrap();
    let links = probe.link_world_poses("ur3").unwrap();
    let at = |name: &str| {
        links
            .iter()
            .find(|l| l.0 == name)
            .unwrap()
            .1
            .translation
            .vector
    };
    let mid = 0.5 * (at("forearm_link") + at("wrist_1_link"));
    // A copy of the cube, resized and fixed (no mass), so the test does not depend on every
    // field of `LabelledObject`.
    let mut post = scene
        .objects
        .iter()
        .find(|o| o.label == CUBE)
        .unwrap()
        .clone();
    post.label = "post".into();
    post.aliases.clear();
    post.shape = ObjectShape::Box {
        half_extents: [0.03, 0.03, 0.03],
    };
    post.world_from_object = Isometry3::translation(mid.x, mid.y, mid.z);
    post.mass = None;
    scene.objects.push(post);
    let mut world = TwinWorld::from_scene(&scene).unwrap();
    let mut traj = joint_move(&RobotModel::Ur3, &q0, &q1, 0.5);
    traj.gripper_events.push(GripperEvent {
        time_from_start: traj.duration(),
        dwell_s: DWELL_S,
        action: GripperAction::Grasp {
            object: "post".into(),
        },
    });
    let report = world.execute_joint_trajectory("ur3", &traj).unwrap();
    let tool = ModelRegistry::shared()
        .tool(ToolModel::ParallelGripper85)
        .unwrap();
    match &report.outcome {
        Outcome::Aborted {
            reason: AbortReason::Collision { link, with },
        } => {
            assert_eq!(with, "object:post");
            assert!(
                tool.description.links.iter().all(|l| &l.name != link),
                "{link} is a tool link"
            );
        }
        other => panic!("expected an arm collision, got {other:?}"),
    }
}

#[test]
fn the_ur3_pick_and_place_is_deterministic() {
    let scene = pick_place_scene();
    let traj = ur3_pick_place(&scene, 1.0);
    let reports: Vec<String> = (0..2)
        .map(|_| {
            let mut world = TwinWorld::from_scene(&scene).unwrap();
            let report = world.execute_joint_trajectory("ur3", &traj).unwrap();
            assert_eq!(report.outcome, Outcome::Completed);
            serde_json::to_string(&report).unwrap()
        })
        .collect();
    assert_eq!(reports[0], reports[1]);
}

#[test]
fn gripper_events_need_a_tool_and_a_known_object() {
    let scene = pick_place_scene();
    let mut world = TwinWorld::from_scene(&scene).unwrap();
    let q0 = scene.robots[0].joint_positions.clone();
    let mut traj = joint_move(&RobotModel::Ur3, &q0, &q0, 1.0);
    traj.gripper_events.push(GripperEvent {
        time_from_start: 0.0,
        dwell_s: DWELL_S,
        action: GripperAction::Grasp {
            object: "unicorn".into(),
        },
    });
    let e = world.start_joint_trajectory("ur3", &traj, &ExecutionOptions::default());
    assert!(
        matches!(&e, Err(PhysicsError::InvalidTrajectory { what, .. }) if what.contains("unicorn")),
        "{e:?}"
    );
    // An event after the trajectory's end would never run: refused.
    traj.gripper_events[0] = GripperEvent {
        time_from_start: traj.duration() + 1.0,
        dwell_s: DWELL_S,
        action: GripperAction::Release,
    };
    let e = world.start_joint_trajectory("ur3", &traj, &ExecutionOptions::default());
    assert!(
        matches!(&e, Err(PhysicsError::InvalidTrajectory { what, .. }) if what.contains("outside")),
        "{e:?}"
    );
    // A UR3 asked to carry the 25 kg vacuum plate is refused by name.
    let mut heavy = scene.clone();
    heavy.robots[0].tool = Some(ToolModel::VacuumPlate600);
    let e = TwinWorld::from_scene(&heavy).err().expect("refused");
    assert!(matches!(e, PhysicsError::Model { .. }), "{e:?}");
}

#[test]
fn a_robot_that_starts_holding_the_cube_places_it() {
    let mut scene = pick_place_scene();
    let ur3 = scene.robots.iter().find(|r| r.id == "ur3").unwrap().clone();
    let arm = tcp_kinematics(&ur3.model, ToolModel::ParallelGripper85);
    let world_from_tcp = ur3.world_from_base * arm.chain().fk(&ur3.joint_positions);
    let cube = scene.objects.iter_mut().find(|o| o.label == CUBE).unwrap();
    cube.world_from_object = world_from_tcp;
    scene.robots[0].holding = Some(CUBE.into());
    let mut world = TwinWorld::from_scene(&scene).unwrap();
    assert_eq!(world.held_object("ur3").unwrap().as_deref(), Some(CUBE));
    // The jaws start closed on the 5 cm cube.
    let jaws = world.tool_joint_positions("ur3").unwrap();
    assert!(jaws.iter().all(|j| (j - 0.025).abs() < 1e-3), "{jaws:?}");
    let [x1, y1, z1] = CUBE_TO;
    // First a plain move without gripper events: the pads keep pressing on the held cube,
    // which is no collision.
    let above = top_down(x1, y1, z1 + 0.10, 0.0);
    let carry = program(&scene, "ur3", &[Step::To(above)], 1.0);
    let report = world.execute_joint_trajectory("ur3", &carry).unwrap();
    assert_eq!(report.outcome, Outcome::Completed, "{report:#?}");
    assert_eq!(world.held_object("ur3").unwrap().as_deref(), Some(CUBE));
    assert_eq!(report.grasps.len(), 1);
    assert_eq!(report.grasps[0].released_at_s, None);
    let cube_z = world.object_pose(CUBE).unwrap().translation.z;
    assert!(
        (cube_z - (z1 + 0.10)).abs() < 0.005,
        "the cube at z = {cube_z}"
    );
    scene.robots[0].joint_positions = world.joint_positions("ur3").unwrap();
    let traj = program(
        &scene,
        "ur3",
        &[
            Step::To(top_down(x1, y1, z1 + 0.003, 0.0)),
            Step::Dwell(GripperAction::Release),
            Step::To(top_down(x1, y1, z1 + 0.10, 0.0)),
        ],
        1.0,
    );
    let report = world.execute_joint_trajectory("ur3", &traj).unwrap();
    assert_eq!(report.outcome, Outcome::Completed, "{report:#?}");
    assert_eq!(report.grasps.len(), 1);
    assert!(report.grasps[0].released_at_s.is_some());
    assert!(report.grasps[0].max_slip_m <= 0.005);
    let placed = world.object_pose(CUBE).unwrap();
    let error = (placed.translation.vector - Vector3::from(CUBE_TO)).norm();
    assert!(error < 0.02, "placed {error} m from the plan");
    assert_eq!(world.held_object("ur3").unwrap(), None);
}

#[test]
fn a_cube_too_heavy_for_the_pads_friction_is_not_grasped() {
    let mut scene = pick_place_scene();
    // 20 kg: 196 N against the 2 × 1.0 × 60 N the pads hold.
    scene
        .objects
        .iter_mut()
        .find(|o| o.label == CUBE)
        .unwrap()
        .mass = Some(20.0);
    let mut world = TwinWorld::from_scene(&scene).unwrap();
    let [x0, y0, z0] = CUBE_FROM;
    let traj = program(
        &scene,
        "ur3",
        &[
            Step::To(top_down(x0, y0, z0 + 0.10, 0.0)),
            Step::To(top_down(x0, y0, z0, 0.0)),
            grasp(CUBE),
        ],
        1.0,
    );
    let report = world.execute_joint_trajectory("ur3", &traj).unwrap();
    match &report.outcome {
        Outcome::Aborted {
            reason: AbortReason::GraspFailed { object, detail },
        } => {
            assert_eq!(object, CUBE);
            assert!(detail.contains("weight"), "{detail}");
        }
        other => panic!("expected a failed grasp, got {other:?}"),
    }
    assert_eq!(world.held_object("ur3").unwrap(), None);
}
