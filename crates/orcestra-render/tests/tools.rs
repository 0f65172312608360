//! Flange tools on lavapipe: the pick-and-place scene's gripper shows where the UR3's flange
//! projects (and the tool-less default scene shows none there), closing its jaws changes the
//! jaw region and nothing else, the draw list holds the tools' visuals, ghosts carry their
//! tools, and a tool that does not fit is a warning, never a failure.

mod common;

use std::collections::HashMap;

use common::*;
use nalgebra::{Isometry3, Point3, Vector3};
use orcestra_plan::{RobotModel, Scene, ToolModel, pick_place_scene};
use orcestra_render::overlays::palette;
use orcestra_render::{
    DrawList, Overlays, PlacementGhost, RgbaImage, RobotGhost, RobotState, SceneDrawer, ViewCamera,
    srgb,
};
use orcestra_robot_model::ModelRegistry;

/// The gripper body's URDF colour (`gripper_dark`), sRGB.
const GRIPPER_DARK: [f32; 3] = [0.15, 0.15, 0.17];
/// Picture size of the close-up views.
const SIZE: (u32, u32) = (320, 240);

fn draw(scene: &Scene, states: &HashMap<String, RobotState>, overlays: &Overlays) -> DrawList {
    SceneDrawer::new(None)
        .draw_list(scene, states, overlays)
        .unwrap_or_else(|e| panic!("draw list: {e}"))
}

/// `world_from_flange` of the UR3 (its `tool0`) by the robot model's tree FK.
fn ur3_world_from_flange(scene: &Scene) -> Isometry3<f64> {
    let ur3 = scene.robot("ur3").expect("the UR3 is in the scene");
    let loaded = ModelRegistry::shared()
        .get(&ur3.model, None)
        .expect("UR3 loads");
    let poses = loaded
        .world_link_poses(&ur3.world_from_base, &loaded.joints_of(ur3))
        .expect("poses");
    poses[loaded.tool_link.expect("the UR3 has a tool link")]
}

/// A camera 0.3 m from the gripper body's centre, looking down at it from the side, so the
/// table (not the arm) lies behind the tool.
fn close_up(world_from_flange: &Isometry3<f64>) -> (ViewCamera, Point3<f64>) {
    let body = world_from_flange * Point3::new(0.0, 0.0, 0.05);
    let eye = body + Vector3::new(0.22, -0.12, 0.18);
    (ViewCamera::look_at(eye, body), body)
}

fn gripper_like(pixels: &[[u8; 4]]) -> usize {
    pixels
        .iter()
        .filter(|p| looks_like(**p, GRIPPER_DARK, 0.08))
        .count()
}

#[test]
fn gripper_body_shows_where_the_ur3_flange_projects() {
    let scene = pick_place_scene();
    let world_from_flange = ur3_world_from_flange(&scene);
    let (camera, body) = close_up(&world_from_flange);
    let with = render(
        &draw(&scene, &HashMap::new(), &Overlays::default()),
        &camera,
        SIZE,
    );
    let (x, y, centre) = pixel_at(&with, &camera, &body);
    let here = gripper_like(&window(&with, x, y, 2));
    assert!(
        here >= 20,
        "pick-place scene: at the flange ({x}, {y}) the pixel is {centre:?}; \
         {here}/25 pixels look like the gripper body {GRIPPER_DARK:?}"
    );

    let plain = default_scene();
    assert!(
        plain.robots.iter().all(|r| r.tool.is_none()),
        "the default scene carries no tools"
    );
    assert_eq!(
        ur3_world_from_flange(&plain),
        world_from_flange,
        "the same UR3 pose in both scenes"
    );
    let without = render(
        &draw(&plain, &HashMap::new(), &Overlays::default()),
        &camera,
        SIZE,
    );
    let there = gripper_like(&window(&without, x, y, 2));
    eprintln!(
        "flange at ({x}, {y}): {here}/25 gripper-dark pixels with the tool ({centre:?}), \
         {there}/25 without ({:?})",
        without.pixel(x, y)
    );
    if let Some(dir) = std::env::var_os("ORCESTRA_TOOL_PICTURES") {
        let dir = std::path::PathBuf::from(dir);
        with.save_png(&dir.join("tool_close_up.png")).unwrap();
        without.save_png(&dir.join("no_tool_close_up.png")).unwrap();
    }
    assert!(
        there <= 2,
        "default scene (no tool): {there}/25 pixels at the flange look like the gripper, \
         centre {:?}",
        without.pixel(x, y)
    );
}

/// Pixel bounding box (with a margin) of the jaws' reach: both fingers, open to closed.
fn jaw_region(camera: &ViewCamera, world_from_flange: &Isometry3<f64>) -> [u32; 4] {
    let (mut lo, mut hi) = ([f64::MAX; 2], [f64::MIN; 2]);
    for x in [-0.011, 0.011] {
        for y in [-0.055, 0.055] {
            for z in [0.085, 0.145] {
                let p = world_from_flange * Point3::new(x, y, z);
                let ([u, v], _) = camera.project(&p, SIZE).expect("in front of the camera");
                lo = [lo[0].min(u), lo[1].min(v)];
                hi = [hi[0].max(u), hi[1].max(v)];
            }
        }
    }
    let margin = 3.0;
    [
        (lo[0] - margin).max(0.0) as u32,
        (lo[1] - margin).max(0.0) as u32,
        (hi[0] + margin).min(f64::from(SIZE.0 - 1)) as u32,
        (hi[1] + margin).min(f64::from(SIZE.1 - 1)) as u32,
    ]
}

/// Pixels differing by more than `threshold` inside and outside `region`.
fn differing(a: &RgbaImage, b: &RgbaImage, region: [u32; 4], threshold: u8) -> (usize, usize) {
    let (mut inside, mut outside) = (0, 0);
    for y in 0..a.height {
        for x in 0..a.width {
            let (p, q) = (a.pixel(x, y).unwrap(), b.pixel(x, y).unwrap());
            if channel_diff(p, q) > threshold {
                let within = x >= region[0] && x <= region[2] && y >= region[1] && y <= region[3];
                if within {
                    inside += 1;
                } else {
                    outside += 1;
                }
            }
        }
    }
    (inside, outside)
}

#[test]
fn closed_jaws_change_the_jaw_region_and_nothing_else() {
    let scene = pick_place_scene();
    let ur3 = scene.robot("ur3").unwrap();
    let world_from_flange = ur3_world_from_flange(&scene);
    let (camera, _) = close_up(&world_from_flange);
    let gripper = ModelRegistry::shared()
        .tool(ToolModel::ParallelGripper85)
        .unwrap();
    let state = |tool_joints: Vec<f64>| {
        HashMap::from([(
            "ur3".to_owned(),
            RobotState {
                world_from_base: ur3.world_from_base,
                joint_positions: ur3.joint_positions.clone(),
                tool_joints,
            },
        )])
    };
    let overlays = Overlays::default();
    let open = render(&draw(&scene, &HashMap::new(), &overlays), &camera, SIZE);
    let open_explicit = draw(&scene, &state(gripper.open_joints()), &overlays);
    assert!(
        open_explicit.warnings.is_empty(),
        "{:?}",
        open_explicit.warnings
    );
    let open_again = render(&open_explicit, &camera, SIZE);
    let closed_list = draw(&scene, &state(gripper.joints_at_opening(0.0)), &overlays);
    assert!(
        closed_list.warnings.is_empty(),
        "{:?}",
        closed_list.warnings
    );
    let closed = render(&closed_list, &camera, SIZE);

    let region = jaw_region(&camera, &world_from_flange);
    assert_eq!(
        differing(&open, &open_again, region, 0),
        (0, 0),
        "no tool joints = the tool open"
    );
    let (inside, outside) = differing(&open, &closed, region, 4);
    eprintln!("jaws closed: {inside} pixels differ inside {region:?}, {outside} outside");
    if let Some(dir) = std::env::var_os("ORCESTRA_TOOL_PICTURES") {
        closed
            .save_png(&std::path::PathBuf::from(dir).join("jaws_closed.png"))
            .unwrap();
    }
    assert!(
        inside >= 40,
        "closing the jaws changes only {inside} pixels in the jaw region {region:?}"
    );
    assert_eq!(
        outside, 0,
        "closing the jaws changes {outside} pixels outside the jaw region {region:?}"
    );
}

/// Number of URDF visuals of a tool (each a primitive: one draw item).
fn visual_count(tool: ToolModel) -> usize {
    let loaded = ModelRegistry::shared().tool(tool).unwrap();
    loaded
        .description
        .links
        .iter()
        .map(|l| l.visuals.len())
        .sum()
}

#[test]
fn draw_list_holds_each_tools_visuals() {
    let scene = pick_place_scene();
    let mut bare = scene.clone();
    for r in &mut bare.robots {
        r.tool = None;
    }
    let with = draw(&scene, &HashMap::new(), &Overlays::default());
    assert!(with.warnings.is_empty(), "{:?}", with.warnings);
    let without = draw(&bare, &HashMap::new(), &Overlays::default());
    let tools: usize = scene
        .robots
        .iter()
        .filter_map(|r| r.tool)
        .map(visual_count)
        .sum();
    assert_eq!(visual_count(ToolModel::ParallelGripper85), 4);
    assert_eq!(visual_count(ToolModel::VacuumPlate600), 2);
    assert_eq!(
        tools, 6,
        "the gripper on the UR3 and the plate on the KR 600"
    );
    assert_eq!(with.items.len(), without.items.len() + tools);

    let default = draw(&default_scene(), &HashMap::new(), &Overlays::default());
    assert!(
        with.items.len() > default.items.len() + tools,
        "the pick-place scene: the default scene's items, its stands and crate, and the tools"
    );
}

#[test]
fn ghosts_carry_their_tools_in_the_ghost_style() {
    let scene = pick_place_scene();
    let ur3 = scene.robot("ur3").unwrap();
    let ghost = RobotGhost {
        model: RobotModel::Ur3,
        world_from_base: ur3.world_from_base,
        joint_positions: vec![0.4, -1.2, 1.2, -1.57, -1.57, 0.0],
        color: srgb(palette::GHOST, 0.3),
        tool: None,
        tool_joints: Vec::new(),
    };
    let bare = Overlays {
        ghosts: vec![ghost.clone()],
        placement: Some(PlacementGhost {
            model: RobotModel::Ur3,
            world_from_base: Isometry3::translation(0.3, 0.6, 0.75),
            valid: true,
            note: None,
        }),
        ..Overlays::default()
    };
    let tooled = Overlays {
        ghosts: vec![ghost.with_tool(Some(ToolModel::ParallelGripper85))],
        placement_tool: Some(ToolModel::ParallelGripper85),
        ..bare.clone()
    };
    let without = draw(&scene, &HashMap::new(), &bare);
    let with = draw(&scene, &HashMap::new(), &tooled);
    assert!(with.warnings.is_empty(), "{:?}", with.warnings);
    let gripper = visual_count(ToolModel::ParallelGripper85);
    assert_eq!(
        with.translucent_count(),
        without.translucent_count() + 2 * gripper,
        "the trajectory ghost's and the placement ghost's grippers, translucent"
    );
}

#[test]
fn a_tool_that_does_not_fit_is_a_warning_and_the_robot_is_drawn_without_it() {
    let mut scene = pick_place_scene();
    let mut bare = scene.clone();
    for r in &mut bare.robots {
        r.tool = None;
    }
    let ur3 = scene.robots.iter_mut().find(|r| r.id == "ur3").unwrap();
    // 25 kg of vacuum plate on a 3 kg payload arm.
    ur3.tool = Some(ToolModel::VacuumPlate600);
    let kr600 = scene.robots.iter_mut().find(|r| r.id == "kr600").unwrap();
    kr600.tool = None;
    let list = draw(&scene, &HashMap::new(), &Overlays::default());
    let plain = draw(&bare, &HashMap::new(), &Overlays::default());
    assert_eq!(list.items.len(), plain.items.len(), "no tool drawn");
    assert!(
        list.warnings
            .iter()
            .any(|w| w.contains("ur3") && w.contains("vacuum_plate_600")),
        "a warning names the robot and the tool: {:?}",
        list.warnings
    );
}

#[test]
fn tool_joints_that_do_not_fit_draw_the_tool_open_with_a_warning() {
    let scene = pick_place_scene();
    let ur3 = scene.robot("ur3").unwrap();
    let states = HashMap::from([(
        "ur3".to_owned(),
        RobotState {
            world_from_base: ur3.world_from_base,
            joint_positions: ur3.joint_positions.clone(),
            tool_joints: vec![0.01, 0.01, 0.01],
        },
    )]);
    let list = draw(&scene, &states, &Overlays::default());
    let open = draw(&scene, &HashMap::new(), &Overlays::default());
    assert_eq!(list.items.len(), open.items.len());
    assert_eq!(list.warnings.len(), 1, "{:?}", list.warnings);
    assert!(
        list.warnings[0].contains("drawn open"),
        "{:?}",
        list.warnings
    );
}
