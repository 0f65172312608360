//! Vendor robot descriptions with real mesh files (COLLADA visuals, STL collisions) from
//! `../shared/robots`, drawn through the mesh loader. `ORCESTRA_VENDOR_ROBOTS` points at the
//! folder (`cargo xtask test` sets it); without it the tests use `../shared/robots` beside
//! the checkout and fail when neither exists — they never pass silently.

mod common;

use std::path::PathBuf;

use common::*;
use nalgebra::{Isometry3, Point3};
use orcestra_plan::{Embodiment, RobotModel, Scene};
use orcestra_render::{DrawListBuilder, MeshRef, RobotStyle, SceneDrawer, ViewCamera};
use orcestra_robot_model::PackagePath;

fn vendor_dir() -> PathBuf {
    orcestra_test_support::vendor_robots_dir()
}

/// Draws one vendor robot alone on the floor; returns the list and the drawer's warnings.
fn vendor_robot(
    relative: &str,
    embodiment: Embodiment,
    base_height: f64,
) -> (orcestra_render::DrawList, Scene) {
    let dir = vendor_dir();
    let model = RobotModel::Custom {
        urdf: dir.join(relative).display().to_string(),
        embodiment,
        tip_link: None,
    };
    let scene = Scene::empty("vendor", [2.0, 2.0]);
    let mut drawer = SceneDrawer::with_packages(None, PackagePath::new().with_front(&dir));
    let mut b = DrawListBuilder::new();
    drawer.add_statics(&mut b, &scene);
    drawer
        .add_robot(
            &mut b,
            "vendor",
            &model,
            &Isometry3::translation(0.0, 0.0, base_height),
            &[],
            RobotStyle::Solid,
        )
        .unwrap_or_else(|e| panic!("{relative}: {e}"));
    (b.build(), scene)
}

fn check_visible(
    relative: &str,
    list: &orcestra_render::DrawList,
    scene: &Scene,
    look_at: Point3<f64>,
    dist: f64,
) {
    let meshes = list
        .items
        .iter()
        .filter(|i| matches!(i.mesh, MeshRef::Mesh(_)))
        .count();
    assert!(meshes > 3, "{relative}: only {meshes} mesh items");
    let camera = ViewCamera::look_at(
        look_at + nalgebra::Vector3::new(dist, -dist, 0.6 * dist),
        look_at,
    );
    let image = render(list, &camera, (200, 150));
    let mut floor_only = DrawListBuilder::new();
    SceneDrawer::new(None).add_statics(&mut floor_only, scene);
    let empty = render(&floor_only.build(), &camera, (200, 150));
    let _ = image.save_png(&std::env::temp_dir().join(format!("orcestra-vendor-{relative}.png")));
    let changed = image.diff(&empty, 20).unwrap();
    assert!(
        changed.fraction() > 0.02,
        "{relative}: the robot covers only {:.2} % of the picture",
        100.0 * changed.fraction()
    );
    let (x, y, _) = pixel_at(&image, &camera, &look_at);
    let moved = window(&image, x, y, 2)
        .iter()
        .zip(window(&empty, x, y, 2))
        .filter(|(a, b)| channel_diff(**a, *b) > 20)
        .count();
    assert!(
        moved > 0,
        "{relative}: nothing drawn at the robot's middle ({x}, {y})"
    );
}

#[test]
fn vendor_ur3_collada_meshes_are_drawn() {
    let (list, scene) = vendor_robot("ur_description/urdf/ur3.urdf", Embodiment::Manipulator, 0.0);
    check_visible("ur3", &list, &scene, Point3::new(0.0, 0.0, 0.08), 1.0);
}

#[test]
fn vendor_g1_stl_meshes_are_drawn() {
    let (list, scene) = vendor_robot(
        "g1_description/g1_29dof_rev_1_0.urdf",
        Embodiment::Humanoid,
        0.793,
    );
    check_visible("g1", &list, &scene, Point3::new(0.0, 0.0, 0.75), 1.6);
}

#[test]
fn vendor_kr600_missing_mesh_falls_back() {
    let (list, scene) = vendor_robot(
        "kuka_fortec_support/urdf/kr600_r2830.urdf",
        Embodiment::Manipulator,
        0.0,
    );
    let dir = vendor_dir();
    let model = RobotModel::Custom {
        urdf: dir
            .join("kuka_fortec_support/urdf/kr600_r2830.urdf")
            .display()
            .to_string(),
        embodiment: Embodiment::Manipulator,
        tip_link: None,
    };
    let visual = orcestra_render::robots::ModelCache::with_packages(
        None,
        PackagePath::new().with_front(&dir),
    )
    .get(&model)
    .unwrap();
    let d = &visual.description;
    assert!(
        d.warnings.iter().any(|w| w.to_string().contains("link_3")),
        "the missing link_3 visual is reported: {:?}",
        d.warnings
    );
    let link3 = d.link_id("link_3").unwrap();
    assert!(
        !d.links[link3].visuals.is_empty(),
        "and drawn with its collision geometry"
    );
    check_visible("kr600", &list, &scene, Point3::new(0.0, 0.0, 1.0), 4.0);
}

#[test]
fn vendor_robots_share_loaded_meshes() {
    let dir = vendor_dir();
    let model = RobotModel::Custom {
        urdf: dir
            .join("ur_description/urdf/ur3.urdf")
            .display()
            .to_string(),
        embodiment: Embodiment::Manipulator,
        tip_link: None,
    };
    let mut drawer = SceneDrawer::with_packages(None, PackagePath::new().with_front(&dir));
    let mut ids = Vec::new();
    for _ in 0..2 {
        let mut b = DrawListBuilder::new();
        drawer
            .add_robot(
                &mut b,
                "ur3",
                &model,
                &Isometry3::identity(),
                &[],
                RobotStyle::Solid,
            )
            .unwrap();
        ids.push(
            b.build()
                .items
                .iter()
                .filter_map(|i| i.mesh.mesh_id())
                .collect::<Vec<_>>(),
        );
    }
    assert_eq!(ids[0], ids[1], "the second frame reuses the loaded meshes");
}
