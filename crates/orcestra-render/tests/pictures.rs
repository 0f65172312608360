//! Picture tests on a real GPU adapter (Mesa's lavapipe where there is no GPU): the default
//! scene is not blank, every robot shows where its base projects, markers have their colour
//! where they project, translucency blends, the 2-D overlay lands in image space, and a few
//! reference images match within a tolerance.

mod common;

use std::collections::HashMap;

use common::*;
use nalgebra::{Isometry3, Point3};
use orcestra_plan::{RobotModel, Scene};
use orcestra_render::overlays::palette;
use orcestra_render::robots::ModelCache;
use orcestra_render::{
    DrawList, GroundingMarker, OverlayBox, Overlays, PathKind, PlacementGhost, Polyline,
    ReachVolume, RenderError, RobotGhost, SceneDrawer, ViewCamera, WaypointMarker, srgb,
};
use orcestra_robot_model::model_info;

fn draw(scene: &Scene, overlays: &Overlays) -> DrawList {
    SceneDrawer::new(None)
        .draw_list(scene, &HashMap::new(), overlays)
        .unwrap_or_else(|e| panic!("draw list: {e}"))
}

/// Waypoints above table A in front of the UR3.
fn ur3_waypoints() -> Vec<Point3<f64>> {
    vec![
        Point3::new(0.25, 0.1, 0.95),
        Point3::new(0.1, 0.0, 1.0),
        Point3::new(-0.05, 0.1, 0.95),
    ]
}

#[test]
fn default_scene_is_not_blank() {
    let scene = default_scene();
    let camera = ViewCamera::overview(&scene);
    let image = render(&draw(&scene, &Overlays::default()), &camera, (320, 240));
    assert!(
        image.distinct_colours() > 30,
        "only {} colours",
        image.distinct_colours()
    );
    let bg = image.pixel(0, 0).unwrap();
    let background = image
        .data
        .chunks_exact(4)
        .filter(|p| channel_diff([p[0], p[1], p[2], 255], bg) <= 2)
        .count();
    assert!(
        background < image.data.len() / 4 * 6 / 10,
        "the picture is mostly background"
    );
}

/// A world point inside the visual nearest each robot's base link, and the sRGB colours of
/// all the robot's visuals.
fn robot_anchor(cache: &mut ModelCache, scene: &Scene, id: &str) -> (Point3<f64>, Vec<[f32; 3]>) {
    let robot = scene.robot(id).expect("robot in scene");
    let visual = cache.get(&robot.model).expect("model loads");
    let poses = visual
        .world_link_poses(&robot.world_from_base, &robot.joint_positions)
        .expect("poses");
    let d = &visual.description;
    let base = model_info(&robot.model)
        .map(|i| i.base_link)
        .unwrap_or("base_link");
    let base_id = d.link_id(base).expect("base link");
    let (link, shape) = (base_id..d.links.len())
        .find_map(|i| d.links[i].visuals.first().map(|s| (i, s)))
        .expect("a visual at or below the base");
    let anchor = poses[link] * shape.link_from_shape * Point3::origin();
    let colours = d
        .links
        .iter()
        .flat_map(|l| l.visuals.iter())
        .map(|s| s.color.map_or([0.7, 0.7, 0.7], |c| [c[0], c[1], c[2]]))
        .collect();
    (anchor, colours)
}

#[test]
fn every_robot_shows_where_its_base_projects() {
    let scene = default_scene();
    let camera = ViewCamera::overview(&scene);
    let size = (800, 600);
    let with = render(&draw(&scene, &Overlays::default()), &camera, size);
    let mut empty = scene.clone();
    empty.robots.clear();
    let without = render(&draw(&empty, &Overlays::default()), &camera, size);
    let mut cache = ModelCache::new(None);
    for robot in &scene.robots {
        let (anchor, colours) = robot_anchor(&mut cache, &scene, &robot.id);
        let (x, y, centre) = pixel_at(&with, &camera, &anchor);
        let here = window(&with, x, y, 1);
        let there = window(&without, x, y, 1);
        let good = here
            .iter()
            .zip(&there)
            .filter(|(p, q)| {
                channel_diff(**p, **q) > 25 && colours.iter().any(|c| looks_like(**p, *c, 0.12))
            })
            .count();
        assert!(
            good >= 5,
            "robot `{}` ({:?}): at its base ({x}, {y}) the pixel is {centre:?}, \
             without robots {:?}; expected one of its colours {colours:?} ({good}/9 pixels match)",
            robot.id,
            robot.model,
            without.pixel(x, y)
        );
    }
}

#[test]
fn waypoint_markers_have_their_colour_where_they_project() {
    let scene = default_scene();
    let camera = scene_camera(&scene);
    let points = ur3_waypoints();
    let mut overlays = Overlays::default();
    for (i, p) in points.iter().enumerate() {
        overlays.waypoints.push(WaypointMarker::numbered(*p, i));
    }
    let refused = Point3::new(0.4, -0.2, 1.2);
    overlays
        .waypoints
        .push(WaypointMarker::rejected(refused, "out of reach"));
    let list = draw(&scene, &overlays);
    assert!(
        list.labels.iter().any(|l| l.text == "out of reach"),
        "the refusal reason is a label"
    );
    let image = render(&list, &camera, (640, 480));
    for p in &points {
        let (x, y, px) = pixel_at(&image, &camera, p);
        assert!(
            looks_like(px, palette::WAYPOINT, 0.1),
            "waypoint {p:?} at ({x}, {y}) is {px:?}, not the waypoint colour"
        );
    }
    let (x, y, px) = pixel_at(&image, &camera, &refused);
    assert!(
        looks_like(px, palette::REJECTED, 0.1),
        "refused waypoint at ({x}, {y}) is {px:?}, not red"
    );
}

#[test]
fn translucent_reach_shell_tints_what_is_behind_it() {
    let scene = default_scene();
    let camera = scene_camera(&scene);
    let ur3 = scene.robot("ur3").unwrap();
    let centre = Point3::from(ur3.world_from_base.translation.vector)
        + nalgebra::Vector3::new(0.0, 0.0, 0.15);
    let plain = render(&draw(&scene, &Overlays::default()), &camera, (320, 240));
    let overlays = Overlays {
        reach_volumes: vec![ReachVolume::Shell {
            centre,
            radius: 0.5,
        }],
        ..Overlays::default()
    };
    let shelled = render(&draw(&scene, &overlays), &camera, (320, 240));
    // A point inside the shell: what is behind still shows through, tinted blue.
    let probe = centre + nalgebra::Vector3::new(0.0, 0.0, 0.3);
    let (x, y, a) = pixel_at(&plain, &camera, &probe);
    let b = shelled.pixel(x, y).unwrap();
    assert!(
        channel_diff(a, b) > 4,
        "the shell changes the pixel ({a:?} → {b:?})"
    );
    assert!(
        channel_diff(a, b) < 120,
        "but does not hide it ({a:?} → {b:?})"
    );
    let blueness = |p: [u8; 4]| i32::from(p[2]) - (i32::from(p[0]) + i32::from(p[1])) / 2;
    assert!(
        blueness(b) > blueness(a),
        "tinted towards blue: {a:?} → {b:?}"
    );
}

#[test]
fn overlay_boxes_are_drawn_in_image_space() {
    let scene = default_scene();
    let camera = scene_camera(&scene);
    let green = [0.0, 1.0, 0.0];
    let overlays = Overlays {
        image_boxes: vec![OverlayBox {
            min: [0.25, 0.25],
            max: [0.75, 0.75],
            color: srgb(green, 1.0),
            thickness_px: 3.0,
        }],
        ..Overlays::default()
    };
    let (w, h) = (320u32, 240u32);
    let plain = render(&draw(&scene, &Overlays::default()), &camera, (w, h));
    let boxed = render(&draw(&scene, &overlays), &camera, (w, h));
    let edge = boxed.pixel(w / 4 + 1, h / 2).unwrap();
    assert!(looks_like(edge, green, 0.05), "left edge is {edge:?}");
    let edge = boxed.pixel(w / 2, h * 3 / 4 - 2).unwrap();
    assert!(looks_like(edge, green, 0.05), "bottom edge is {edge:?}");
    assert_eq!(
        boxed.pixel(w / 2, h / 2),
        plain.pixel(w / 2, h / 2),
        "inside the outline the scene is untouched"
    );
}

fn preview_overlays(scene: &Scene) -> Overlays {
    let ur3 = scene.robot("ur3").unwrap();
    let points = ur3_waypoints();
    let mut overlays = Overlays::default();
    for (i, p) in points.iter().enumerate() {
        overlays.waypoints.push(WaypointMarker::numbered(*p, i));
    }
    overlays.waypoints.push(WaypointMarker::rejected(
        Point3::new(0.45, -0.25, 1.25),
        "unreachable",
    ));
    overlays.polylines.push(Polyline {
        points: points.clone(),
        kind: PathKind::Spline,
    });
    let trail: Vec<Point3<f64>> = (0..=20)
        .map(|i| {
            let t = f64::from(i) / 20.0;
            Point3::new(
                0.25 - 0.3 * t,
                0.1 - 0.1 * (t * std::f64::consts::PI).sin(),
                0.9,
            )
        })
        .collect();
    overlays.polylines.push(Polyline {
        points: trail,
        kind: PathKind::TcpTrail,
    });
    overlays.polylines.push(Polyline::route(
        &[[-2.0, -2.0], [-1.0, -1.5], [-0.5, -0.5]],
        0.0,
    ));
    for q2 in [-1.2, -0.6] {
        overlays.ghosts.push(RobotGhost {
            model: RobotModel::Ur3,
            world_from_base: ur3.world_from_base,
            joint_positions: vec![0.4, q2, 1.2, -1.57, -1.57, 0.0],
            color: srgb(palette::GHOST, 0.3),
            tool: None,
            tool_joints: Vec::new(),
        });
    }
    overlays.grounding_markers.push(GroundingMarker {
        world: Point3::new(0.28, 0.0, 0.8),
        label: Some("orange cube".into()),
    });
    overlays.placement = Some(PlacementGhost {
        model: RobotModel::Ur3,
        world_from_base: Isometry3::translation(0.3, 0.6, 0.75),
        valid: true,
        note: Some("table_b".into()),
    });
    overlays.image_boxes.push(OverlayBox {
        min: [0.52, 0.5],
        max: [0.6, 0.6],
        color: srgb([0.1, 0.95, 0.9], 1.0),
        thickness_px: 2.0,
    });
    overlays
}

/// The reference pictures use a frozen copy of the default scene
/// (`tests/reference/reference_scene.json`), so editing the default scene does not
/// invalidate them.
fn reference_scene() -> Scene {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/reference/reference_scene.json");
    orcestra_plan::io::load(&path).unwrap_or_else(|e| panic!("reference scene: {e}"))
}

#[test]
fn reference_default_scene() {
    let scene = reference_scene();
    let image = render(
        &draw(&scene, &Overlays::default()),
        &scene_camera(&scene),
        (256, 192),
    );
    check_reference("default_scene", &image);
}

#[test]
fn reference_overview() {
    let scene = reference_scene();
    let image = render(
        &draw(&scene, &Overlays::default()),
        &ViewCamera::overview(&scene),
        (256, 192),
    );
    check_reference("overview", &image);
}

#[test]
fn reference_preview_overlays() {
    let scene = reference_scene();
    let overlays = preview_overlays(&scene);
    let list = draw(&scene, &overlays);
    assert!(
        list.translucent_count() > 0,
        "ghosts and placement are translucent"
    );
    let image = render(&list, &scene_camera(&scene), (256, 192));
    check_reference("preview_overlays", &image);
}

#[test]
fn render_png_writes_the_rendered_picture() {
    let scene = default_scene();
    let out = std::env::temp_dir().join(format!("orcestra-render-{}.png", std::process::id()));
    let request = orcestra_render::OffscreenRequest {
        draw: draw(&scene, &Overlays::default()),
        camera: scene_camera(&scene),
        size: (160, 120),
        out: out.clone(),
    };
    let stats = {
        // Serialise with the shared renderer: render_png opens its own device.
        let _guard = renderer();
        orcestra_render::render_png(&request).unwrap_or_else(|e| panic!("{e}"))
    };
    assert_eq!((stats.width, stats.height), (160, 120));
    assert!(
        stats.frame.instances > 50 && stats.frame.triangles > 1000,
        "{stats:?}"
    );
    let back = orcestra_render::RgbaImage::load_png(&out).unwrap();
    let direct = render(&request.draw, &request.camera, request.size);
    assert_eq!(back.diff(&direct, 0).map(|d| d.differing), Some(0));
    let _ = std::fs::remove_file(&out);
}

#[test]
fn bad_requests_are_errors_not_panics() {
    let scene = default_scene();
    let list = draw(&scene, &Overlays::default());
    let mut r = renderer();
    let camera = scene_camera(&scene);
    assert!(matches!(
        r.render(&list, &camera, (0, 10)),
        Err(RenderError::InvalidSize { .. })
    ));
    assert!(matches!(
        r.render(&list, &camera, (1 << 20, 10)),
        Err(RenderError::InvalidSize { .. })
    ));
    let broken = ViewCamera::look_at(Point3::origin(), Point3::origin());
    assert!(matches!(
        r.render(&list, &broken, (10, 10)),
        Err(RenderError::InvalidCamera(_))
    ));
    // A joint vector of the wrong length (a hand-edited scene) draws that robot in its
    // default configuration with a warning instead of failing the picture.
    let mut bad = scene.clone();
    bad.robots[0].joint_positions = vec![0.0; 2];
    let list = SceneDrawer::new(None)
        .draw_list(&bad, &HashMap::new(), &Overlays::default())
        .unwrap_or_else(|e| panic!("{e}"));
    assert!(
        list.warnings
            .iter()
            .any(|w| w.contains(&bad.robots[0].id) && w.contains("default configuration")),
        "{:?}",
        list.warnings
    );
    assert!(!list.items.is_empty());
    // A huge floor widens the grid instead of asking for millions of lines.
    let mut huge = scene.clone();
    huge.floor.half_extents = [1e7, 1e7];
    let list = SceneDrawer::new(None)
        .draw_list(&huge, &HashMap::new(), &Overlays::default())
        .unwrap_or_else(|e| panic!("{e}"));
    assert!(list.items.len() < 2_000, "{} items", list.items.len());
}

#[test]
fn reference_comparison_notices_a_different_picture() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/reference");
    let a = orcestra_render::RgbaImage::load_png(&dir.join("default_scene.png")).unwrap();
    let b = orcestra_render::RgbaImage::load_png(&dir.join("preview_overlays.png")).unwrap();
    let d = a.diff(&b, REFERENCE_TOLERANCE).unwrap();
    assert!(d.fraction() > REFERENCE_MAX_FRACTION, "{d:?}");
    assert_eq!(a.diff(&a, 0).unwrap().differing, 0);
}
