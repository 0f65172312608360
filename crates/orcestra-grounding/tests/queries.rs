//! Collision queries on the grounding colliders: overlaps and containment depth.

mod common;

use nalgebra::{Isometry3, Point3, Vector3};
use orcestra_grounding::{ColliderTag, SceneColliders, geometries_overlap};
use orcestra_robot_model::Geometry;

fn cube(half: f64) -> Geometry {
    Geometry::Box {
        half_extents: Vector3::repeat(half),
    }
}

fn colliders() -> SceneColliders {
    SceneColliders::from_scene(&common::default_scene()).expect("builds")
}

fn object(label: &str) -> ColliderTag {
    ColliderTag::Object {
        label: label.into(),
    }
}

#[test]
fn deepest_containing_reports_the_solid_and_its_depth() {
    let c = colliders();
    let none = |_: &ColliderTag| false;
    let (tag, depth) = c
        .deepest_containing(&Point3::new(0.32, 0.18, 0.775), none)
        .expect("inside the orange cube");
    assert_eq!(tag, object("orange cube"));
    assert!((depth - 0.025).abs() < 1e-9, "{depth}");
    let (tag, depth) = c
        .deepest_containing(&Point3::new(0.05, -0.12, 0.85), none)
        .expect("inside the milk");
    assert_eq!(tag, object("bottle of milk"));
    assert!((depth - 0.035).abs() < 1e-9, "{depth}");
    // Under table_a's top: the table is a solid block from the floor.
    let (tag, depth) = c
        .deepest_containing(&Point3::new(0.1, -0.2, 0.5), none)
        .expect("inside table_a");
    assert_eq!(
        tag,
        ColliderTag::Surface {
            id: "table_a".into()
        }
    );
    assert!((depth - 0.15).abs() < 1e-9, "{depth}");
    assert_eq!(
        c.deepest_containing(&Point3::new(1.5, -2.5, 0.5), none),
        None
    );
    assert_eq!(
        c.deepest_containing(&Point3::new(f64::NAN, 0.0, 0.5), none),
        None
    );
    // Skipping the cube: the point is also inside nothing else.
    assert_eq!(
        c.deepest_containing(&Point3::new(0.32, 0.18, 0.775), |t| *t
            == object("orange cube")),
        None
    );
}

#[test]
fn first_overlap_finds_obstacles_and_honours_skips() {
    let c = colliders();
    // A 4 cm cube resting into the top of table_a, beside the objects.
    let pose = Isometry3::translation(-0.2, 0.2, 0.76);
    assert_eq!(
        c.first_overlap(&cube(0.02), &pose, |_| false),
        Some(ColliderTag::Surface {
            id: "table_a".into()
        })
    );
    assert_eq!(
        c.first_overlap(&cube(0.02), &pose, |t| matches!(
            t,
            ColliderTag::Surface { .. }
        )),
        None
    );
    // Around the orange cube: the cube unless the tool may touch it.
    let at_cube = Isometry3::translation(0.32, 0.19, 0.81);
    assert_eq!(
        c.first_overlap(&cube(0.02), &at_cube, |_| false),
        Some(object("orange cube"))
    );
    assert_eq!(
        c.first_overlap(&cube(0.02), &at_cube, |t| *t == object("orange cube")),
        None
    );
    // The UR3's base: its own links are skipped by the caller.
    let ur3_base = Isometry3::translation(0.0, 0.25, 0.79);
    let ball = Geometry::Sphere { radius: 0.03 };
    assert!(matches!(
        c.first_overlap(&ball, &ur3_base, |_| false),
        Some(ColliderTag::Robot { ref id, .. }) if id == "ur3"
    ));
    assert_eq!(
        c.first_overlap(
            &ball,
            &ur3_base,
            |t| matches!(t, ColliderTag::Robot { id, .. } if id == "ur3")
        ),
        None
    );
    // Free air, and meshes (not loaded) overlap nothing.
    assert_eq!(
        c.first_overlap(&cube(0.05), &Isometry3::translation(1.5, -2.5, 1.0), |_| {
            false
        }),
        None
    );
    let mesh = Geometry::Mesh {
        path: "x.stl".into(),
        scale: Vector3::repeat(1.0),
    };
    assert_eq!(c.first_overlap(&mesh, &pose, |_| false), None);
}

#[test]
fn geometries_overlap_for_link_pairs() {
    let cylinder = Geometry::Cylinder {
        radius: 0.05,
        length: 0.4,
    };
    let id = Isometry3::identity();
    // A z cylinder and a small cube just beside it, then touching its top.
    assert!(!geometries_overlap(
        &cylinder,
        &id,
        &cube(0.01),
        &Isometry3::translation(0.07, 0.0, 0.0)
    ));
    assert!(geometries_overlap(
        &cylinder,
        &id,
        &cube(0.01),
        &Isometry3::translation(0.0, 0.0, 0.205)
    ));
    assert!(!geometries_overlap(
        &cylinder,
        &id,
        &cube(0.01),
        &Isometry3::translation(0.0, 0.0, 0.22)
    ));
    // The cylinder's axis is z: 0.15 m along x is outside, along z inside.
    let capsule = Geometry::Capsule {
        radius: 0.02,
        length: 0.1,
    };
    assert!(!geometries_overlap(
        &cylinder,
        &id,
        &capsule,
        &Isometry3::translation(0.15, 0.0, 0.0)
    ));
    assert!(geometries_overlap(
        &cylinder,
        &id,
        &capsule,
        &Isometry3::translation(0.0, 0.0, 0.15)
    ));
    let degenerate = Geometry::Sphere { radius: 0.0 };
    assert!(!geometries_overlap(&degenerate, &id, &cylinder, &id));
}
