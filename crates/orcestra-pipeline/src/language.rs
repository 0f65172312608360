//! The language path's hand-over: a response `R` becomes a metric plan in the world frame.
//!
//! Each proposed waypoint is grounded: a grounding id through the camera ray onto the scene
//! (eq. 3, [`orcestra_grounding::ground_grounding`]), a label through the scene's stored
//! object poses, metric coordinates as given; then the waypoint's offset is added. A waypoint
//! that cannot be grounded keeps its place with NaN coordinates and a typed problem, so
//! validation reports it under `grounded` with its index (and `finite` skips it).

use orcestra_grounding::{
    ColliderTag, GroundedTarget, Hit, PointPolicy, SceneColliders, ground_grounding, ground_label,
};
use orcestra_plan::{
    Hand, MetricPlan, PlanKind, PlanMotion, PlanSource, RejectionReason, Scene, VlmResponse,
    WaypointTarget, WorldTcpTarget,
};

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
            WaypointTarget::Surface(_) | WaypointTarget::Relation(_) => {
                entry.problem = Some(RejectionReason::NotGrounded {
                    grounding_id: String::new(),
                    detail: "GRASP-WIP".into(),
                });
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
                .map(|(&position, g)| WorldTcpTarget {
                    gripper: None,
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
