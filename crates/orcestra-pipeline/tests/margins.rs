//! The margins outside testing found validation misjudging, one test per class: the floor
//! as an obstacle, the humanoid's own body, reach decided by IK (not the sampled shell),
//! image references wholly outside the image, intent against plan, a base's whole
//! footprint on the floor and repeated route points, and scene sanity at every loader.

use nalgebra::Point3;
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
        arm_path: orcestra_plan::ArmPath::Cartesian,
    }
}

fn arm_plan(robot_id: &str, targets: &[[f64; 3]]) -> MetricPlan {
    plan(
        robot_id,
        PlanMotion::ArmTcpPath {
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
    // Beside the KR 600 (which stands on the floor), clear of everything, 5 cm below the floor.
    let r = rejected(&mut pipeline, arm_plan("kr600", &[[3.0, -1.3, -0.05]]));
    assert!(
        r.iter().any(|r| matches!(r,
            RejectionReason::InsideObstacle { index: 0, obstacle } if obstacle == "floor")),
        "{r:?}"
    );
    // The sweep's floor check: the KR 600 bent forward until its tool is below the floor
    // has a link on (in) the floor; at home it has none.
    let model = pipeline.scene_model();
    let kr = pipeline.scene().robot("kr600").unwrap().clone();
    let d = model.description("kr600").unwrap();
    let root = d.links[d.root_link].name.clone();
    let links: Vec<usize> = (0..d.links.len())
        .filter(|&l| {
            d.links[l]
                .parent_joint
                .is_some_and(|j| d.joints[j].kind.is_movable())
        })
        .collect();
    let floor = &pipeline.scene().floor;
    let home = model.current_joints(&kr);
    let at = |q: &[f64]| model.world_link_poses(&kr, &root, q).unwrap();
    assert_eq!(
        orcestra_pipeline::feasible::arm::floor_contact(d, &at(&home), &links, floor),
        None
    );
    let tool = d.link_id("tool0").unwrap();
    let bent = (0..40)
        .map(|k| {
            let mut q = home.clone();
            q[1] += 0.05 * k as f64;
            q
        })
        .find(|q| at(q)[tool].translation.z < -0.05)
        .expect("a forward bend puts the tool below the floor");
    assert!(
        orcestra_pipeline::feasible::arm::floor_contact(d, &at(&bent), &links, floor).is_some()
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

/// The farthest tip point of many seeded configurations lies beyond the sampled shell (which
/// underestimates the workspace) and is reachable; a point beyond every configuration says
/// how far, in whole millimetres; validation does not refuse the far point by reach.
#[test]
fn reach_is_decided_by_ik_not_by_the_sampled_shell() {
    let mut pipeline = pipeline();
    for (model, robot_id) in [(RobotModel::Ur3, "ur3"), (RobotModel::Kr600Fortec, "kr600")] {
        let arm = ArmKinematics::for_model(&model).unwrap();
        let shell = reach_shell(&arm);
        let limits = arm.chain().limits().to_vec();
        let mut state = 0x1234_5678_u64;
        let mut next = move || {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (state >> 11) as f64 / (1u64 << 53) as f64
        };
        let (mut tip, mut d) = (Point3::origin(), 0.0);
        for _ in 0..20_000 {
            let q: Vec<f64> = limits
                .iter()
                .map(|l| l.lower.max(-6.3) + next() * (l.upper.min(6.3) - l.lower.max(-6.3)))
                .collect();
            let p = Point3::from(arm.chain().fk(&q).translation.vector);
            let dp = (p - shell.shoulder).norm();
            if dp > d {
                (tip, d) = (p, dp);
            }
        }
        let check = reach_check(&arm, &tip);
        assert!(
            check.reachable,
            "{model:?}: FK point {d:.4} m from the shoulder refused (shell {:.4} m)",
            shell.max_radius
        );
        let far = shell.shoulder + (tip - shell.shoulder) * 1.5;
        let check = reach_check(&arm, &far);
        assert!(!check.reachable);
        assert!(
            check.distance_outside > 0.001 && check.distance_outside <= 0.5 * d + 1e-3,
            "{model:?}: {} m outside, at most {} m expected",
            check.distance_outside,
            0.5 * d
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
        if d > shell.max_radius {
            let base = pipeline.scene().robot(robot_id).unwrap().world_from_base;
            let world = base * tip;
            if let Some(r) = reasons(
                &mut pipeline,
                arm_plan(robot_id, &[[world.x, world.y, world.z]]),
            ) {
                assert!(
                    !r.iter()
                        .any(|r| matches!(r, RejectionReason::Unreachable { .. })),
                    "{model:?}: past the sampled shell but reachable, refused: {r:?}"
                );
            }
        }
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
                    gripper: None,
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
