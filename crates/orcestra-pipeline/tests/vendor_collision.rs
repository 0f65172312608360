//! Mesh collision geometry in validation: the vendor UR3 of `../shared/robots` (its
//! collision elements are all STL meshes) stands on a table. A path that drives its wrist
//! through the table's edge is rejected by validation with a collision reason — the twin never
//! discovers it — and the same kind of path above the table validates and runs on the twin
//! without contact.
//!
//! `ORCESTRA_VENDOR_ROBOTS` points at the vendor folder (`cargo xtask test` sets it); the
//! tests fail, never skip, when it is missing.

use std::path::PathBuf;

use orcestra_pipeline::{Execution, Pipeline, PipelineOptions, Validation};
use orcestra_plan::*;
use orcestra_robot_model::{CollisionGeometry, Geometry, ModelRegistry};

fn vendor_ur3_urdf() -> PathBuf {
    let dir = orcestra_test_support::vendor_robots_dir();
    let urdf = dir.join("ur_description/urdf/ur3.urdf");
    assert!(urdf.is_file(), "{} is missing", urdf.display());
    urdf
}

const TABLE_TOP_M: f64 = 0.75;

fn vendor_model() -> RobotModel {
    RobotModel::Custom {
        urdf: vendor_ur3_urdf().display().to_string(),
        embodiment: Embodiment::Manipulator,
        tip_link: Some("tool0".into()),
    }
}

/// The table's far edge (x), m.
const TABLE_EDGE_X_M: f64 = 0.55;

/// The vendor UR3 in its UR home pose on a 0.9 × 0.7 m table, 25 cm from its far edge.
fn scene() -> Scene {
    use std::f64::consts::FRAC_PI_2;
    Scene {
        schema_version: Scene::SCHEMA_VERSION,
        name: "vendor ur3 on a table".into(),
        robots: vec![PlacedRobot {
            holding: None,
            tool: None,
            id: "ur3".into(),
            model: vendor_model(),
            world_from_base: planar_pose(TABLE_EDGE_X_M - 0.25, 0.0, TABLE_TOP_M, 0.0),
            joint_positions: vec![0.0, -FRAC_PI_2, FRAC_PI_2, -FRAC_PI_2, -FRAC_PI_2, 0.0],
        }],
        objects: Vec::new(),
        surfaces: vec![SupportSurface {
            id: "table".into(),
            centre: [0.1, 0.0],
            height: TABLE_TOP_M,
            half_extents: [0.45, 0.35],
            yaw: 0.0,
            thickness: 0.04,
        }],
        floor: Floor {
            height: 0.0,
            half_extents: [5.0, 5.0],
        },
        camera: None,
    }
}

/// A TCP path (position targets, the tool as the seed holds it: pointing down).
fn tcp_plan(targets: &[[f64; 3]]) -> MetricPlan {
    MetricPlan {
        schema_version: MetricPlan::SCHEMA_VERSION,
        robot_id: "ur3".into(),
        source: PlanSource::Manual,
        motion: PlanMotion::ArmTcpPath {
            world_tcp_targets: targets
                .iter()
                .map(|&position| WorldTcpTarget {
                    gripper: None,
                    position,
                    orientation: None,
                    note: String::new(),
                    joints: None,
                })
                .collect(),
        },
        contact_allowed: false,
        playback_rate: 0.5,
        arm_path: orcestra_plan::ArmPath::Cartesian,
    }
}

#[test]
fn the_vendor_ur3_collides_only_through_its_meshes() {
    let model = ModelRegistry::shared()
        .get(&vendor_model(), None)
        .expect("the vendor UR3 loads");
    let mut meshes = 0;
    for (id, link) in model.description.links.iter().enumerate() {
        for element in &link.collisions {
            assert!(
                matches!(element.geometry, Geometry::Mesh { .. }),
                "link {}: only mesh collisions expected",
                link.name
            );
            meshes += 1;
        }
        assert_eq!(
            model.collision.link_shapes(id).len(),
            link.collisions.len(),
            "link {}: every mesh has its hull",
            link.name
        );
        for shape in model.collision.link_shapes(id) {
            assert!(matches!(shape.geometry, CollisionGeometry::ConvexHull(_)));
        }
    }
    assert_eq!(meshes, 7, "the UR3's seven collision meshes");
    assert!(model.collision.warnings().is_empty());
}

#[test]
fn grounding_rays_hit_the_vendor_ur3s_mesh_hulls() {
    use nalgebra::{Point3, Vector3};
    use orcestra_grounding::{ColliderTag, SceneColliders, WorldRay};
    let scene = scene();
    let colliders = SceneColliders::from_scene(&scene).unwrap();
    let base = scene.robots[0].world_from_base.translation.vector;
    // Straight down onto the base: the shoulder's hull, not the table top under it.
    let ray = WorldRay::new(Point3::new(base.x, base.y, base.z + 1.0), -Vector3::z()).unwrap();
    let hit = colliders.cast_ray(&ray).expect("the ray hits something");
    assert!(
        matches!(&hit.tag, ColliderTag::Robot { id, .. } if id == "ur3"),
        "{:?}",
        hit.tag
    );
    assert!(
        hit.point_world.z > TABLE_TOP_M + 0.05,
        "{}",
        hit.point_world
    );
}

#[test]
fn a_wrist_through_the_table_top_is_rejected_by_validation() {
    // The straight TCP path alone: with the fallback on, the planner would go around.
    let straight_only = PipelineOptions {
        planning: orcestra_pipeline::feasible::arm_plan::PlanningOptions {
            cartesian_fallback: false,
            ..Default::default()
        },
        ..PipelineOptions::default()
    };
    let mut pipeline = Pipeline::new(scene(), straight_only).unwrap();
    // From 3 cm above the table top to 13 cm below it beyond the far edge: both targets lie
    // in free space, the straight path between them cuts through the table's edge (at the
    // edge the tool is 1 cm below the top). The tool link has no collision geometry: only
    // the UR3's wrist meshes can see it.
    let from = [TABLE_EDGE_X_M - 0.05, 0.0, TABLE_TOP_M + 0.03];
    let to = [TABLE_EDGE_X_M + 0.15, 0.0, TABLE_TOP_M - 0.13];
    // With the fallback, the taught path is offered only as the labelled joint-space path.
    let mut planning = Pipeline::new(scene(), PipelineOptions::default()).unwrap();
    let proposal = planning.propose(tcp_plan(&[from, to]));
    if let Validation::Valid(v) = planning.validate(proposal) {
        assert!(
            v.preview().path_note().is_some(),
            "a path through the table is never previewed as the straight path"
        );
    }
    let proposal = pipeline.propose(tcp_plan(&[from, to]));
    let Validation::Invalid(rejected) = pipeline.validate(proposal) else {
        panic!("a wrist through the table top must be rejected")
    };
    let reasons: Vec<&RejectionReason> = rejected.report().reasons().collect();
    let hit = reasons.iter().find_map(|r| match *r {
        RejectionReason::Collision { link, with, .. } => Some((link.clone(), with.clone())),
        _ => None,
    });
    let (link, with) = hit.unwrap_or_else(|| panic!("a collision reason, got {reasons:#?}"));
    assert_eq!(with, "table", "{link} hits {with}");
    assert!(
        [
            "wrist_1_link",
            "wrist_2_link",
            "wrist_3_link",
            "forearm_link"
        ]
        .contains(&link.as_str()),
        "{link}"
    );
}

#[test]
fn the_same_path_above_the_table_validates_and_runs_without_contact() {
    let mut pipeline = Pipeline::new(scene(), PipelineOptions::default()).unwrap();
    // The same kind of path 13 cm above the table top, out over the far edge.
    let from = [TABLE_EDGE_X_M - 0.05, 0.0, TABLE_TOP_M + 0.13];
    let to = [TABLE_EDGE_X_M + 0.15, 0.0, TABLE_TOP_M + 0.13];
    let proposal = pipeline.propose(tcp_plan(&[from, to]));
    let validated = match pipeline.validate(proposal) {
        Validation::Valid(v) => v,
        Validation::Invalid(r) => panic!("above the table must validate: {:#?}", r.report()),
    };
    let confirmed = pipeline.confirm(validated);
    let mut twin = orcestra_physics::TwinWorld::from_scene(pipeline.scene()).unwrap();
    let execution = pipeline.execute(confirmed, &mut twin).unwrap();
    let Execution::Done(report) = execution else {
        panic!("the twin aborted: {:?}", execution.report().outcome)
    };
    assert!(report.outcome.is_completed(), "{:?}", report.outcome);
}
