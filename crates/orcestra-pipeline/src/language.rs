//! The language path's hand-over: a response `R` becomes a metric plan in the world frame.
//!
//! Each proposed waypoint is grounded: a grounding id through the camera ray onto the scene
//! (eq. 3, [`orcestra_grounding::ground_grounding`]), a label through the scene's stored
//! object poses, metric coordinates as given; then the waypoint's offset is added. A waypoint
//! that cannot be grounded keeps its place with NaN coordinates and a typed problem, so
//! validation reports it under `grounded` with its index (and `finite` skips it).

use orcestra_grasp::{GraspOptions, PlaceTarget};
use orcestra_grounding::{
    ColliderTag, GroundedTarget, Hit, PointPolicy, SceneColliders, ground_grounding, ground_label,
};
use orcestra_plan::{
    GripperAction, Hand, MetricPlan, PlanKind, PlanMotion, PlanSource, RejectionReason, Scene,
    VlmResponse, WaypointTarget, WorldTcpTarget,
};

use orcestra_robot_model::ModelRegistry;

use crate::lifecycle::{LanguageEvidence, WaypointGrounding};

fn hit_text(hit: &Hit) -> String {
    match hit {
        Hit::Collider(tag) => match tag {
            ColliderTag::Object { label } => format!("object:{label}"),
            ColliderTag::Surface { id } => format!("surface:{id}"),
            ColliderTag::Robot { id, link } => format!("robot:{id}/{link}"),
        },
        Hit::Floor => "floor".to_owned(),
        Hit::KnownObject { label } => format!("known object:{label}"),
    }
}

/// The metric target of a grounded reference. When the ray lands on a labelled object, the
/// image picked *which* object and the object's stored model says *where*: the target is its
/// grasp point (top centre unless the scene gives one), not the ray's hit point on whatever
/// face the camera saw — an approach "to the bottle" then goes above the bottle, not to a
/// point on its side. Rays that land on a surface, the floor or a robot keep the hit point.
fn object_target(scene: &Scene, target: &GroundedTarget) -> nalgebra::Point3<f64> {
    if let Hit::Collider(ColliderTag::Object { label }) | Hit::KnownObject { label } = target.hit()
        && let Some(object) = scene.objects.iter().find(|o| &o.label == label)
    {
        return object.world_grasp_point();
    }
    target.world
}

/// A grasp names its object by the scene's label: the action's label or alias, else the
/// labelled object the waypoint grounded on.
fn canonical_action(
    scene: &Scene,
    action: &GripperAction,
    entry: &WaypointGrounding,
) -> GripperAction {
    let GripperAction::Grasp { object } = action else {
        return action.clone();
    };
    let label = scene
        .objects
        .iter()
        .find(|o| o.answers_to(object))
        .map(|o| o.label.clone())
        .or_else(|| {
            let hit = entry.hit.as_str();
            let label = hit
                .strip_prefix("object:")
                .or(hit.strip_prefix("known object:"))?;
            Some(label.to_owned())
        })
        .unwrap_or_else(|| object.clone());
    GripperAction::Grasp { object: label }
}

/// The object a release at waypoint `index` puts down: the last grasp before it, else what
/// the robot holds.
fn held_before(scene: &Scene, response: &VlmResponse, index: usize) -> Option<String> {
    let grasped = response.plan.waypoints[..index]
        .iter()
        .rev()
        .find_map(|w| match &w.gripper {
            Some(GripperAction::Grasp { object }) => Some(object.clone()),
            Some(GripperAction::Release) => Some(String::new()),
            None => None,
        });
    match grasped {
        Some(label) if !label.is_empty() => scene
            .objects
            .iter()
            .find(|o| o.answers_to(&label))
            .map(|o| o.label.clone())
            .or(Some(label)),
        Some(_) => None,
        None => scene.robot(&response.plan.target_robot)?.holding.clone(),
    }
}

/// Where a surface or relation target puts the held object down: the best placement's
/// point on its support (validation then plans the placement at that point).
fn placement_point(
    scene: &Scene,
    response: &VlmResponse,
    index: usize,
    target: &PlaceTarget<'_>,
) -> Result<[f64; 3], RejectionReason> {
    let robot_id = &response.plan.target_robot;
    let robot = scene
        .robot(robot_id)
        .ok_or_else(|| RejectionReason::NotPlaced {
            robot_id: robot_id.clone(),
        })?;
    let no_gripper = |detail: String| RejectionReason::NoGripper {
        robot_id: robot_id.clone(),
        detail,
    };
    let tool = ModelRegistry::shared()
        .tool_of(robot)
        .map_err(|e| no_gripper(e.to_string()))?
        .ok_or_else(|| {
            no_gripper("no tool is mounted (the scene's `tool` for this robot)".into())
        })?;
    let label =
        held_before(scene, response, index).ok_or_else(|| RejectionReason::GripperSequence {
            index,
            detail: "a place target, but nothing is grasped before it".into(),
        })?;
    let options = GraspOptions::default();
    let grasps = orcestra_grasp::grasp_candidates(scene, robot, &tool, &label, index, &options)?;
    let grasp = grasps.first().ok_or_else(|| RejectionReason::NoGrasp {
        label: label.clone(),
        detail: "no grasp candidate".into(),
    })?;
    orcestra_grasp::placement_point(scene, robot, grasp, target, index, &options)
}

/// Grounds every waypoint of `response.plan` and builds the metric plan.
pub fn metric_plan_from_response(
    scene: &Scene,
    colliders: &SceneColliders,
    command: &str,
    response: &VlmResponse,
    policy: PointPolicy,
    playback_rate: f64,
) -> (MetricPlan, LanguageEvidence) {
    let proposal = &response.plan;
    let mut grounded = Vec::with_capacity(proposal.waypoints.len());
    for (index, waypoint) in proposal.waypoints.iter().enumerate() {
        let mut entry = WaypointGrounding {
            index,
            grounding_id: None,
            label: None,
            hit: String::new(),
            world_point: None,
            problem: None,
        };
        match &waypoint.target {
            WaypointTarget::Grounding(id) => {
                entry.grounding_id = Some(id.clone());
                match response.grounding(id) {
                    None => {
                        entry.problem = Some(RejectionReason::MissingGrounding {
                            index,
                            grounding_id: id.clone(),
                        });
                    }
                    Some(g) => {
                        entry.label = Some(g.label.clone());
                        match scene.camera.as_ref() {
                            None => match ground_label(scene, &g.label) {
                                Some(p) => {
                                    entry.hit = hit_text(&p.hit);
                                    entry.world_point = Some(p.world.coords.into());
                                }
                                None => {
                                    entry.problem = Some(RejectionReason::NotGrounded {
                                        grounding_id: id.clone(),
                                        detail: "the scene has no camera and the label names no single object".into(),
                                    });
                                }
                            },
                            Some(camera) => {
                                match ground_grounding(scene, colliders, camera, g, policy) {
                                    Ok(target) => {
                                        entry.hit = hit_text(target.hit());
                                        entry.world_point =
                                            Some(object_target(scene, &target).coords.into());
                                    }
                                    Err(e) => {
                                        entry.problem = Some(RejectionReason::NotGrounded {
                                            grounding_id: id.clone(),
                                            detail: e.to_string(),
                                        });
                                    }
                                }
                            }
                        }
                    }
                }
            }
            WaypointTarget::Object(label) => {
                entry.label = Some(label.clone());
                match ground_label(scene, label) {
                    Some(p) => {
                        entry.hit = hit_text(&p.hit);
                        entry.world_point = Some(p.world.coords.into());
                    }
                    None => {
                        entry.problem = Some(RejectionReason::UnknownObject {
                            index,
                            label: label.clone(),
                        });
                    }
                }
            }
            WaypointTarget::Metric(p) => {
                entry.hit = "metric".to_owned();
                entry.world_point = Some(*p);
            }
            WaypointTarget::Surface(id) => {
                entry.hit = format!("surface:{id}");
                let target = PlaceTarget::Surface(id);
                match placement_point(scene, response, index, &target) {
                    Ok(p) => entry.world_point = Some(p),
                    Err(reason) => entry.problem = Some(reason),
                }
            }
            WaypointTarget::Relation(relation) => {
                let mut relation = relation.clone();
                // A grounding id as the reference names its object.
                if let Some(g) = response.grounding(&relation.reference) {
                    relation.reference = g.label.clone();
                }
                entry.label = Some(relation.reference.clone());
                entry.hit = format!("{} {}", relation.relation.name(), relation.reference);
                let target = PlaceTarget::Relation(&relation);
                match placement_point(scene, response, index, &target) {
                    Ok(p) => entry.world_point = Some(p),
                    Err(reason) => entry.problem = Some(reason),
                }
            }
        }
        grounded.push(entry);
    }

    let targets: Vec<[f64; 3]> = proposal
        .waypoints
        .iter()
        .zip(&grounded)
        .map(|(w, g)| match g.world_point {
            Some(p) => {
                let o = w.offset.unwrap_or([0.0; 3]);
                [p[0] + o[0], p[1] + o[1], p[2] + o[2]]
            }
            None => [f64::NAN; 3],
        })
        .collect();
    let motion = match proposal.kind {
        PlanKind::ArmTcpPath => PlanMotion::ArmTcpPath {
            world_tcp_targets: targets
                .iter()
                .zip(&grounded)
                .zip(&proposal.waypoints)
                .map(|((&position, g), w)| WorldTcpTarget {
                    gripper: w.gripper.as_ref().map(|a| canonical_action(scene, a, g)),
                    position,
                    orientation: None,
                    note: match (&g.label, &g.grounding_id) {
                        (Some(l), Some(id)) => format!("grounding {id}: {l}"),
                        (Some(l), None) => format!("object: {l}"),
                        _ => "metric".to_owned(),
                    },
                    joints: None,
                })
                .collect(),
        },
        PlanKind::BaseRoute => PlanMotion::BaseRoute {
            world_route_points: targets.iter().map(|p| [p[0], p[1]]).collect(),
        },
        PlanKind::HumanoidReach => PlanMotion::HumanoidReach {
            hand: proposal.hand.unwrap_or(Hand::Right),
            world_hand_targets: targets,
        },
    };
    let plan = MetricPlan {
        schema_version: MetricPlan::SCHEMA_VERSION,
        robot_id: proposal.target_robot.clone(),
        source: PlanSource::Language {
            command: command.to_owned(),
            interpreter: if response.diagnostics.model.is_empty() {
                format!("{:?}", response.diagnostics.source).to_lowercase()
            } else {
                response.diagnostics.model.clone()
            },
        },
        motion,
        contact_allowed: proposal.contact_allowed,
        playback_rate,
        // The operator named targets, not a tool path: target to target in joint space.
        arm_path: orcestra_plan::ArmPath::JointSpace,
    };
    let evidence = LanguageEvidence {
        command: command.to_owned(),
        response: response.clone(),
        waypoint_grounding: grounded,
    };
    (plan, evidence)
}
