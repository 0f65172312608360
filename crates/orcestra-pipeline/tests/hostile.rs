//! Hostile proposals: each is rejected with its own typed reason, and none reaches execution
//! (a `Rejected` cannot be confirmed — the type system says so — and the session log shows
//! no execution).

use orcestra_pipeline::{Pipeline, PipelineOptions, Stage, Validation};
use orcestra_plan::*;

fn default_scene() -> Scene {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../assets/scenes/default.json"
    );
    io::load(std::path::Path::new(path)).expect("default scene")
}

fn arm_plan(robot_id: &str, targets: &[[f64; 3]]) -> MetricPlan {
    MetricPlan {
        schema_version: MetricPlan::SCHEMA_VERSION,
        robot_id: robot_id.into(),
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

fn response(
    robot: &str,
    kind: PlanKind,
    groundings: Vec<Grounding>,
    targets: Vec<WaypointTarget>,
) -> VlmResponse {
    VlmResponse {
        schema_version: VlmResponse::SCHEMA_VERSION,
        intent: Intent {
            action: IntentAction::MoveTo,
            summary: "test".into(),
        },
        groundings,
        plan: PlanProposal {
            kind,
            target_robot: robot.into(),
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

/// The orange cube's grounding as the VLM would give it: its projected box.
fn orange_cube_grounding(scene: &Scene, confidence: f64) -> Grounding {
    let interpreted =
        orcestra_interpreter::interpret("move the gripper to the orange cube", scene).unwrap();
    Grounding {
        confidence,
        ..interpreted.groundings[0].clone()
    }
}

/// Validates and returns the rejection reasons (panics when the plan is accepted).
fn rejected(
    pipeline: &mut Pipeline,
    proposal: orcestra_pipeline::Proposal,
) -> Vec<RejectionReason> {
    match pipeline.validate(proposal) {
        Validation::Valid(v) => panic!("hostile plan accepted: {:?}", v.plan()),
        Validation::Invalid(r) => {
            assert!(!r.report().valid);
            assert_eq!(
                r.report().conditions.len(),
                6,
                "every condition is reported"
            );
            let reasons = r.report().reasons().cloned().collect();
            pipeline.cancel(r);
            reasons
        }
    }
}

fn has(reasons: &[RejectionReason], pred: impl Fn(&RejectionReason) -> bool) -> bool {
    reasons.iter().any(pred)
}

fn assert_nothing_executed(pipeline: &Pipeline) {
    assert!(
        pipeline
            .log()
            .entries()
            .iter()
            .all(|e| !matches!(e.stage, Stage::Confirmed | Stage::Executing | Stage::Done)),
        "a hostile plan went past validation: {:#?}",
        pipeline.log().entries()
    );
}

#[test]
fn unknown_and_unplaced_robots_are_not_placed() {
    let scene = default_scene();
    let mut pipeline = Pipeline::new(scene.clone(), PipelineOptions::default()).unwrap();
    let p = pipeline.propose(arm_plan("ur5", &[[0.3, 0.2, 0.9]]));
    let reasons = rejected(&mut pipeline, p);
    assert!(
        has(
            &reasons,
            |r| matches!(r, RejectionReason::NotPlaced { robot_id } if robot_id == "ur5")
        ),
        "{reasons:?}"
    );
    assert!(
        has(&reasons, |r| matches!(r, RejectionReason::Skipped { .. })),
        "feasibility is skipped, and says so"
    );

    let mut without_g1 = scene;
    without_g1.robots.retain(|r| r.id != "g1");
    let mut pipeline = Pipeline::new(without_g1, PipelineOptions::default()).unwrap();
    let r = response(
        "g1",
        PlanKind::HumanoidReach,
        vec![],
        vec![WaypointTarget::Object("water bottle".into())],
    );
    let p = pipeline.propose_response("raise the g1's left hand to the bottle", &r);
    let reasons = rejected(&mut pipeline, p);
    assert!(
        has(
            &reasons,
            |r| matches!(r, RejectionReason::NotPlaced { robot_id } if robot_id == "g1")
        ),
        "{reasons:?}"
    );
    assert_nothing_executed(&pipeline);
}

#[test]
fn a_base_route_for_an_arm_is_a_kind_mismatch() {
    let mut pipeline = Pipeline::new(default_scene(), PipelineOptions::default()).unwrap();
    let mut plan = arm_plan("ur3", &[]);
    plan.motion = PlanMotion::BaseRoute {
        world_route_points: vec![[0.3, 0.3]],
    };
    let p = pipeline.propose(plan);
    let reasons = rejected(&mut pipeline, p);
    assert!(
        has(&reasons, |r| matches!(
            r,
            RejectionReason::KindMismatch {
                plan_kind: PlanKind::BaseRoute,
                embodiment: Embodiment::Manipulator
            }
        )),
        "{reasons:?}"
    );
    assert_nothing_executed(&pipeline);
}

#[test]
fn low_confidence_no_groundings_and_missing_groundings() {
    let scene = default_scene();
    let mut pipeline = Pipeline::new(scene.clone(), PipelineOptions::default()).unwrap();
    let low = orange_cube_grounding(&scene, 0.2);
    let r = response(
        "ur3",
        PlanKind::ArmTcpPath,
        vec![low.clone()],
        vec![WaypointTarget::Grounding(low.id.clone())],
    );
    let p = pipeline.propose_response("move to the cube", &r);
    let reasons = rejected(&mut pipeline, p);
    assert!(
        has(
            &reasons,
            |r| matches!(r, RejectionReason::LowConfidence { kappa, tau, .. } if *kappa == 0.2 && *tau == 0.5)
        ),
        "{reasons:?}"
    );

    let r = response(
        "ur3",
        PlanKind::ArmTcpPath,
        vec![],
        vec![WaypointTarget::Metric([0.3, 0.2, 0.9])],
    );
    let p = pipeline.propose_response("move somewhere", &r);
    let reasons = rejected(&mut pipeline, p);
    assert!(
        has(&reasons, |r| matches!(r, RejectionReason::NoGroundings)),
        "{reasons:?}"
    );

    let good = orange_cube_grounding(&scene, 0.9);
    let r = response(
        "ur3",
        PlanKind::ArmTcpPath,
        vec![good],
        vec![WaypointTarget::Grounding("g7".into())],
    );
    let p = pipeline.propose_response("move to g7", &r);
    let reasons = rejected(&mut pipeline, p);
    assert!(
        has(
            &reasons,
            |r| matches!(r, RejectionReason::MissingGrounding { index: 0, grounding_id } if grounding_id == "g7")
        ),
        "{reasons:?}"
    );

    let mut bad = orange_cube_grounding(&scene, 0.9);
    bad.confidence = f64::NAN;
    let r = response(
        "ur3",
        PlanKind::ArmTcpPath,
        vec![bad.clone()],
        vec![WaypointTarget::Grounding(bad.id.clone())],
    );
    let p = pipeline.propose_response("move", &r);
    let reasons = rejected(&mut pipeline, p);
    assert!(
        has(&reasons, |r| matches!(
            r,
            RejectionReason::InvalidGrounding { .. }
        )),
        "{reasons:?}"
    );
    assert_nothing_executed(&pipeline);
}

#[test]
fn non_finite_waypoints_and_contact_requests_are_rejected() {
    let mut pipeline = Pipeline::new(default_scene(), PipelineOptions::default()).unwrap();
    let p = pipeline.propose(arm_plan(
        "ur3",
        &[
            [0.3, 0.2, 0.9],
            [f64::NAN, 0.0, 0.9],
            [0.2, f64::INFINITY, 0.9],
        ],
    ));
    let reasons = rejected(&mut pipeline, p);
    assert!(
        has(&reasons, |r| matches!(
            r,
            RejectionReason::NonFinite { index: 1 }
        )),
        "{reasons:?}"
    );
    assert!(
        has(&reasons, |r| matches!(
            r,
            RejectionReason::NonFinite { index: 2 }
        )),
        "{reasons:?}"
    );

    let mut plan = arm_plan("ur3", &[[0.3, 0.2, 0.9]]);
    plan.contact_allowed = true;
    let p = pipeline.propose(plan);
    let reasons = rejected(&mut pipeline, p);
    assert!(
        has(&reasons, |r| matches!(r, RejectionReason::ContactRequested)),
        "{reasons:?}"
    );
    assert_nothing_executed(&pipeline);
}

#[test]
fn unreachable_targets_and_targets_inside_a_table() {
    let mut pipeline = Pipeline::new(default_scene(), PipelineOptions::default()).unwrap();
    let p = pipeline.propose(arm_plan("ur3", &[[0.3, 0.2, 0.9], [2.0, 2.0, 1.0]]));
    let reasons = rejected(&mut pipeline, p);
    assert!(
        has(
            &reasons,
            |r| matches!(r, RejectionReason::Unreachable { index: 1, distance } if *distance > 0.5)
        ),
        "{reasons:?}"
    );

    // 10 cm below the top of table_a, well within the UR3's reach.
    let p = pipeline.propose(arm_plan("ur3", &[[0.2, 0.1, 0.65]]));
    let reasons = rejected(&mut pipeline, p);
    assert!(
        has(
            &reasons,
            |r| matches!(r, RejectionReason::InsideObstacle { index: 0, obstacle } if obstacle == "table_a")
        ),
        "{reasons:?}"
    );
    assert_nothing_executed(&pipeline);
}

#[test]
fn a_route_through_an_obstacle_is_blocked() {
    let scene = default_scene();
    let cone = scene
        .objects
        .iter()
        .find(|o| o.label == "traffic cone")
        .unwrap();
    let c = cone.world_from_object.translation.vector;
    let scout = scene
        .robot("scout")
        .unwrap()
        .world_from_base
        .translation
        .vector;
    // From the scout straight through the cone to the far side of it.
    let beyond = [2.0 * c.x - scout.x, 2.0 * c.y - scout.y];
    let mut pipeline = Pipeline::new(scene, PipelineOptions::default()).unwrap();
    let mut plan = arm_plan("scout", &[]);
    plan.motion = PlanMotion::BaseRoute {
        world_route_points: vec![beyond],
    };
    let p = pipeline.propose(plan.clone());
    let reasons = rejected(&mut pipeline, p);
    assert!(
        has(
            &reasons,
            |r| matches!(r, RejectionReason::RouteBlocked { obstacle, .. } if obstacle == "traffic cone")
        ),
        "{reasons:?}"
    );

    // Off the floor area.
    plan.motion = PlanMotion::BaseRoute {
        world_route_points: vec![[9.0, 0.0]],
    };
    let p = pipeline.propose(plan);
    let reasons = rejected(&mut pipeline, p);
    assert!(
        has(&reasons, |r| matches!(
            r,
            RejectionReason::OffFloor { index: 0 }
        )),
        "{reasons:?}"
    );
    assert_nothing_executed(&pipeline);
}

#[test]
fn duplicate_robot_ids_are_refused_with_the_scene() {
    let mut scene = default_scene();
    let mut twin = scene.robot("ur3").unwrap().clone();
    twin.world_from_base.translation.vector.y -= 0.5;
    scene.robots.push(twin);
    match Pipeline::new(scene, PipelineOptions::default()) {
        Err(orcestra_pipeline::PipelineError::Scene(e)) => {
            assert_eq!(e.field, "robots[4].id", "{e}");
            assert_eq!(
                e.problem,
                SceneProblem::Duplicate {
                    value: "ur3".into()
                }
            );
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn every_condition_is_evaluated_not_only_the_first_failure() {
    let mut pipeline = Pipeline::new(default_scene(), PipelineOptions::default()).unwrap();
    let mut plan = arm_plan("ur3", &[[f64::NAN, 0.0, 0.0]]);
    plan.contact_allowed = true;
    let p = pipeline.propose(plan);
    let reasons = rejected(&mut pipeline, p);
    assert!(has(&reasons, |r| matches!(
        r,
        RejectionReason::NonFinite { .. }
    )));
    assert!(has(&reasons, |r| matches!(
        r,
        RejectionReason::ContactRequested
    )));
}

#[test]
fn bad_rates_runaway_waypoint_lists_and_non_unit_orientations_are_not_finite_plans() {
    let mut pipeline = Pipeline::new(default_scene(), PipelineOptions::default()).unwrap();
    let target = [0.25, 0.35, 1.0];
    for rate in [5.0, 0.0, -0.5, f64::NAN] {
        let mut plan = arm_plan("ur3", &[target]);
        plan.playback_rate = rate;
        let p = pipeline.propose(plan);
        let reasons = rejected(&mut pipeline, p);
        assert!(
            has(&reasons, |r| matches!(
                r,
                RejectionReason::InvalidRate { .. }
            )),
            "rate {rate}: {reasons:?}"
        );
    }
    // A Scout route at 5× its limits is refused too (its rate scales the controller).
    let route = MetricPlan {
        motion: PlanMotion::BaseRoute {
            world_route_points: vec![[-2.0, -1.2]],
        },
        robot_id: "scout".into(),
        playback_rate: 5.0,
        ..arm_plan("scout", &[])
    };
    let p = pipeline.propose(route);
    let reasons = rejected(&mut pipeline, p);
    assert!(has(&reasons, |r| matches!(
        r,
        RejectionReason::InvalidRate { .. }
    )));
    let many = arm_plan("ur3", &vec![target; MetricPlan::MAX_WAYPOINTS + 1]);
    let p = pipeline.propose(many);
    let reasons = rejected(&mut pipeline, p);
    assert!(
        has(&reasons, |r| matches!(
            r,
            RejectionReason::TooManyWaypoints { count, .. } if *count == MetricPlan::MAX_WAYPOINTS + 1
        )),
        "{reasons:?}"
    );
    let mut twisted = arm_plan("ur3", &[target]);
    if let PlanMotion::ArmTcpPath { world_tcp_targets } = &mut twisted.motion {
        world_tcp_targets[0].orientation = Some([0.0, 0.0, 0.0, 2.0]);
    }
    let p = pipeline.propose(twisted);
    let reasons = rejected(&mut pipeline, p);
    assert!(
        has(&reasons, |r| matches!(
            r,
            RejectionReason::NonUnitOrientation { index: 0, .. }
        )),
        "{reasons:?}"
    );
    assert!(
        reasons
            .iter()
            .any(|r| r.to_string().contains("not a unit quaternion"))
    );
    assert_nothing_executed(&pipeline);
    let bad_options = PipelineOptions {
        playback_rate: 3.0,
        ..PipelineOptions::default()
    };
    assert!(Pipeline::new(default_scene(), bad_options).is_err());
}

#[test]
fn a_humanoid_far_past_its_joint_limits_is_refused_not_sampled() {
    let mut scene = default_scene();
    let g1 = scene.robot_mut("g1").unwrap();
    let dof = orcestra_robot_model::catalogue::home_configuration(&g1.model).len();
    let mut q = orcestra_robot_model::catalogue::home_configuration(&g1.model).to_vec();
    assert_eq!(q.len(), dof);
    let last = q.len() - 1;
    q[last] = 1e12;
    g1.joint_positions = q;
    let mut pipeline = Pipeline::new(scene, PipelineOptions::default()).unwrap();
    let plan = MetricPlan {
        motion: PlanMotion::HumanoidReach {
            hand: Hand::Left,
            world_hand_targets: vec![[-1.25, 1.8, 0.85]],
        },
        ..arm_plan("g1", &[])
    };
    let p = pipeline.propose(plan);
    let reasons = rejected(&mut pipeline, p);
    assert!(
        has(&reasons, |r| matches!(
            r,
            RejectionReason::JointLimit { .. }
        )),
        "{reasons:?}"
    );
}

#[test]
fn a_scene_with_two_objects_of_one_label_is_refused() {
    let mut scene = default_scene();
    let copy = scene.objects[0].clone();
    scene.objects.push(copy);
    let label = copy_label(&scene);
    match Pipeline::new(scene, PipelineOptions::default()) {
        Err(orcestra_pipeline::PipelineError::Scene(e)) => {
            assert_eq!(e.field, "objects[14].label", "{e}");
            assert_eq!(e.problem, SceneProblem::Duplicate { value: label });
        }
        other => panic!("{other:?}"),
    }
}

fn copy_label(scene: &Scene) -> String {
    scene.objects.last().unwrap().label.clone()
}

#[test]
fn malformed_image_references_and_repeated_ids_are_invalid_groundings_with_or_without_a_camera() {
    for with_camera in [true, false] {
        let mut scene = default_scene();
        let good = orange_cube_grounding(&scene, 0.9);
        if !with_camera {
            scene.camera = None;
        }
        let mut pipeline = Pipeline::new(scene, PipelineOptions::default()).unwrap();
        for (image_ref, why) in [
            (ImageRef::Bbox([900.0, 0.0, 100.0, 50.0]), "no area"),
            (
                ImageRef::Bbox([10.0, 10.0, 5000.0, 60.0]),
                "outside the image",
            ),
            (ImageRef::Point([f64::NAN, 3.0]), "NaN"),
        ] {
            let bad = Grounding {
                image_ref,
                ..good.clone()
            };
            let r = response(
                "ur3",
                PlanKind::ArmTcpPath,
                vec![bad.clone()],
                vec![WaypointTarget::Grounding(bad.id.clone())],
            );
            let p = pipeline.propose_response("move to the cube", &r);
            let reasons = rejected(&mut pipeline, p);
            assert!(
                has(&reasons, |r| matches!(
                    r,
                    RejectionReason::InvalidGrounding { detail, .. } if detail.contains(why)
                )),
                "camera {with_camera}, {why}: {reasons:?}"
            );
        }
        let twice = response(
            "ur3",
            PlanKind::ArmTcpPath,
            vec![good.clone(), good.clone()],
            vec![WaypointTarget::Grounding(good.id.clone())],
        );
        let p = pipeline.propose_response("move to the cube", &twice);
        let reasons = rejected(&mut pipeline, p);
        assert!(
            has(&reasons, |r| matches!(
                r,
                RejectionReason::InvalidGrounding { detail, .. } if detail.contains("more than one")
            )),
            "{reasons:?}"
        );
        assert_nothing_executed(&pipeline);
    }
}
