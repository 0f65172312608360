//! The margins outside testing found validation misjudging, one test per class: the floor
//! as an obstacle, the humanoid's own body, reach decided by IK (not the sampled shell),
//! image references wholly outside the image, intent against plan, a base's whole
//! footprint on the floor and repeated route points, and scene sanity at every loader.

use nalgebra::{Point3, Vector3};
use orcestra_kinematics::{ArmKinematics, reach_check, reach_shell};
use orcestra_pipeline::{Pipeline, PipelineOptions, Validation};
use orcestra_plan::*;

fn default_scene() -> Scene {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../assets/scenes/default.json"
    );
    io::load_scene(std::path::Path::new(path)).expect("default scene")
}

fn pipeline() -> Pipeline {
    Pipeline::new(default_scene(), PipelineOptions::default()).unwrap()
}

fn plan(robot_id: &str, motion: PlanMotion) -> MetricPlan {
    MetricPlan {
        schema_version: MetricPlan::SCHEMA_VERSION,
        robot_id: robot_id.into(),
        source: PlanSource::Manual,
        motion,
        contact_allowed: false,
        playback_rate: 1.0,
    }
}

fn arm(robot_id: &str, targets: &[[f64; 3]]) -> MetricPlan {
    plan(
        robot_id,
        PlanMotion::ArmTcpPath {
            world_tcp_targets: targets
                .iter()
                .map(|&position| WorldTcpTarget {
                    position,
                    orientation: None,
                    note: String::new(),
                })
                .collect(),
        },
    )
}

/// Validates; the reasons when rejected, `None` when valid.
fn reasons(pipeline: &mut Pipeline, plan: MetricPlan) -> Option<Vec<RejectionReason>> {
    let proposal = pipeline.propose(plan);
    match pipeline.validate(proposal) {
        Validation::Valid(_) => None,
        Validation::Invalid(r) => Some(r.report().reasons().cloned().collect()),
    }
}

fn rejected(pipeline: &mut Pipeline, plan: MetricPlan) -> Vec<RejectionReason> {
    let motion = format!("{:?}", plan.motion);
    reasons(pipeline, plan).unwrap_or_else(|| panic!("accepted: {motion}"))
}

#[test]
fn a_tool_target_below_the_floor_and_a_path_into_it_are_rejected() {
    let mut pipeline = pipeline();
    // In front of the KR 600 (which stands on the floor), 5 cm below the floor.
    let r = rejected(&mut pipeline, arm("kr600", &[[4.2, 0.4, -0.05]]));
    assert!(
        r.iter().any(|r| matches!(r,
            RejectionReason::InsideObstacle { index: 0, obstacle } if obstacle == "floor")),
        "{r:?}"
    );
    // Just above the floor: the tool's links would touch it on the way down.
    let r = rejected(&mut pipeline, arm("kr600", &[[4.2, 0.4, 0.01]]));
    assert!(
        r.iter().any(|r| matches!(r,
            RejectionReason::Collision { with, .. } if with == "floor")),
        "{r:?}"
    );
}

#[test]
fn a_g1_hand_target_inside_its_own_torso_is_rejected() {
    let mut pipeline = pipeline();
    let model = pipeline.scene_model();
    let g1 = pipeline.scene().robot("g1").unwrap().clone();
    let d = model.description("g1").unwrap();
    let root = d.links[d.root_link].name.clone();
    let poses = model
        .world_link_poses(&g1, &root, &model.current_joints(&g1))
        .unwrap();
    let torso = poses[d.link_id("torso_link").unwrap()].translation.vector;
    let target = [torso.x, torso.y, torso.z + 0.05];
    let r = rejected(
        &mut pipeline,
        plan(
            "g1",
            PlanMotion::HumanoidReach {
                hand: Hand::Right,
                world_hand_targets: vec![target],
            },
        ),
    );
    assert!(
        r.iter().any(|r| matches!(r,
            RejectionReason::InsideObstacle { obstacle, .. } if obstacle.starts_with("own link"))),
        "{r:?}"
    );
}

/// A target the arm reaches (FK of a near-stretched configuration) beyond its sampled
/// shell is reachable; one beyond every configuration says how far, in whole millimetres.
#[test]
fn reach_is_decided_by_ik_not_by_the_sampled_shell() {
    for (model, q) in [
        (RobotModel::Ur3, [0.3, -1.5, 0.05, 0.0, 0.0, 0.0]),
        (RobotModel::Kr600Fortec, [0.2, -0.4, 0.05, 0.0, 0.0, 0.0]),
    ] {
        let arm = ArmKinematics::for_model(&model).unwrap();
        let shell = reach_shell(&arm);
        let tip = Point3::from(arm.chain().fk(&q).translation.vector);
        let d = (tip - shell.shoulder).norm();
        let check = reach_check(&arm, &tip);
        assert!(check.reachable, "{model:?}: FK point at {d:.3} m refused");
        // Beyond the true workspace along the same ray.
        let far = shell.shoulder + (tip - shell.shoulder) * 1.1;
        let check = reach_check(&arm, &far);
        assert!(!check.reachable);
        // At most the 10 % step past the FK point (the workspace may end beyond it).
        assert!(
            check.distance_outside > 0.001 && check.distance_outside <= 0.1 * d + 1e-3,
            "{model:?}: {} m outside, at most {} m expected",
            check.distance_outside,
            0.1 * d
        );
        let text = RejectionReason::Unreachable {
            index: 0,
            distance: check.distance_outside,
        }
        .to_string();
        assert!(
            text.contains("mm outside") && !text.contains(" 0 mm"),
            "{text}"
        );
    }
    // Just inside the UR3's workspace, on the table: validation does not refuse by reach.
    let mut pipeline = pipeline();
    let ur3 = ArmKinematics::for_model(&RobotModel::Ur3).unwrap();
    let shell = reach_shell(&ur3);
    let base = pipeline.scene().robot("ur3").unwrap().world_from_base;
    let dir = Vector3::new(0.0, -1.0, 0.0);
    let base_target = shell.shoulder + dir * (shell.max_radius + 0.01);
    let world = base * base_target;
    if let Some(r) = reasons(&mut pipeline, arm("ur3", &[[world.x, world.y, world.z]])) {
        assert!(
            !r.iter()
                .any(|r| matches!(r, RejectionReason::Unreachable { .. })),
            "past the sampled shell by 1 cm but reachable: {r:?}"
        );
    }
}

fn grounding(image_ref: ImageRef, coordinates: ImageCoordinates) -> Grounding {
    Grounding {
        id: "g1".into(),
        label: "orange cube".into(),
        confidence: 0.9,
        image_ref,
        coordinates,
    }
}

fn response(
    intent: IntentAction,
    groundings: Vec<Grounding>,
    targets: Vec<WaypointTarget>,
) -> VlmResponse {
    VlmResponse {
        schema_version: VlmResponse::SCHEMA_VERSION,
        intent: Intent {
            action: intent,
            summary: "test".into(),
        },
        groundings,
        plan: PlanProposal {
            kind: PlanKind::ArmTcpPath,
            target_robot: "ur3".into(),
            hand: None,
            waypoints: targets
                .into_iter()
                .map(|target| ProposedWaypoint {
                    target,
                    offset: Some([0.0, 0.0, 0.05]),
                })
                .collect(),
            contact_allowed: false,
        },
        diagnostics: Diagnostics::default(),
    }
}

fn response_reasons(pipeline: &mut Pipeline, r: &VlmResponse) -> Vec<RejectionReason> {
    let proposal = pipeline.propose_response("test", r);
    match pipeline.validate(proposal) {
        Validation::Valid(v) => panic!("accepted: {:?}", v.plan()),
        Validation::Invalid(r) => r.report().reasons().cloned().collect(),
    }
}

#[test]
fn an_image_reference_wholly_outside_the_image_is_an_invalid_grounding() {
    let mut pipeline = pipeline();
    for (image_ref, coordinates) in [
        // Within the 5 % slack, but no part of the box is inside the image.
        (
            ImageRef::Bbox([1005.0, 10.0, 1040.0, 50.0]),
            ImageCoordinates::Normalized1000,
        ),
        // Pixels of the scene camera's 1280 × 960 image, past its right edge.
        (
            ImageRef::Bbox([1300.0, 10.0, 1330.0, 50.0]),
            ImageCoordinates::Pixels,
        ),
        (ImageRef::Point([2000.0, 10.0]), ImageCoordinates::Pixels),
    ] {
        let r = response(
            IntentAction::MoveTo,
            vec![grounding(image_ref.clone(), coordinates)],
            vec![WaypointTarget::Grounding("g1".into())],
        );
        let reasons = response_reasons(&mut pipeline, &r);
        assert!(
            reasons.iter().any(|r| matches!(r,
                RejectionReason::InvalidGrounding { grounding_id, .. } if grounding_id == "g1")),
            "{image_ref:?}: {reasons:?}"
        );
    }
}

#[test]
fn intent_and_plan_must_agree() {
    let mut pipeline = pipeline();
    let cube = || WaypointTarget::Object("orange cube".into());
    let r = response(IntentAction::Unknown, vec![], vec![cube()]);
    let reasons = response_reasons(&mut pipeline, &r);
    assert!(
        reasons.iter().any(|r| matches!(
            r,
            RejectionReason::IntentMismatch {
                intent: IntentAction::Unknown,
                ..
            }
        )),
        "{reasons:?}"
    );
    // A relocation with only its pick target (twice), no place target.
    let r = response(IntentAction::Relocate, vec![], vec![cube(), cube()]);
    let reasons = response_reasons(&mut pipeline, &r);
    assert!(
        reasons.iter().any(|r| matches!(
            r,
            RejectionReason::IntentMismatch {
                intent: IntentAction::Relocate,
                ..
            }
        )),
        "{reasons:?}"
    );
}

#[test]
fn a_base_footprint_stays_on_the_floor_and_repeated_points_are_dropped() {
    let mut pipeline = pipeline();
    let half = pipeline.scene().floor.half_extents;
    // The centre stays 15 cm inside the floor's edge; the chassis does not.
    let edge = [-(half[0] - 0.15), -2.0];
    let r = rejected(
        &mut pipeline,
        plan(
            "scout",
            PlanMotion::BaseRoute {
                world_route_points: vec![edge],
            },
        ),
    );
    assert!(
        r.iter().any(|r| matches!(r,
            RejectionReason::RouteBlocked { obstacle, .. } if obstacle.starts_with("the floor's edge"))),
        "{r:?}"
    );
    // A point repeating the one before it adds nothing.
    let p = [-2.5, -1.2];
    let once = reasons(
        &mut pipeline,
        plan(
            "scout",
            PlanMotion::BaseRoute {
                world_route_points: vec![p],
            },
        ),
    );
    let twice = reasons(
        &mut pipeline,
        plan(
            "scout",
            PlanMotion::BaseRoute {
                world_route_points: vec![p, p],
            },
        ),
    );
    assert_eq!(once, None, "the single point route is valid");
    assert_eq!(
        twice, None,
        "the repeated point is dropped, not a blocked route"
    );
}

#[test]
fn scene_sanity_is_one_check_at_every_loader() {
    let mut scene = default_scene();
    scene.objects[2].world_from_object.translation.vector.y = f64::NAN;
    let e = scene.check().unwrap_err();
    assert_eq!(e.field, "objects[2].world_from_object");
    assert_eq!(e.problem, SceneProblem::NotFinite);
    assert!(matches!(
        Pipeline::new(scene.clone(), PipelineOptions::default()),
        Err(orcestra_pipeline::PipelineError::Scene(_))
    ));
    assert!(matches!(
        orcestra_interpreter::interpret("move the gripper to the orange cube", &scene),
        Err(orcestra_interpreter::InterpretError::InvalidScene { .. })
    ));

    let mut scene = default_scene();
    scene.surfaces[1].half_extents[0] = 0.0;
    let e = scene.check().unwrap_err();
    assert_eq!(e.field, "surfaces[1].half_extents");
    let mut scene = default_scene();
    if let Some(c) = scene.camera.as_mut() {
        c.intrinsics.fx = -1.0;
    }
    assert_eq!(scene.check().unwrap_err().field, "camera.intrinsics");

    // The file loader: a scene file with two objects of one label.
    let mut scene = default_scene();
    let copy = scene.objects[0].clone();
    scene.objects.push(copy);
    let dir = std::env::temp_dir().join(format!("orcestra-margins-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("scene.json");
    std::fs::write(&path, serde_json::to_string(&scene).unwrap()).unwrap();
    match io::load_scene(&path) {
        Err(DocumentError::InvalidScene { source, .. }) => {
            assert_eq!(source.field, "objects[14].label");
        }
        other => panic!("{other:?}"),
    }
    std::fs::remove_dir_all(&dir).ok();
}
