//! Validation, the seed's eq. (4):
//! `VALID(P) = placed(r) ∧ kind(k,e) ∧ grounded_τ({g_j}) ∧ finite({w_j}) ∧ feasible_e(P) ∧ ¬α`.
//!
//! Every condition is evaluated and reported with typed reasons, not only the first failure.
//! `feasible_e` needs a placed robot of the right kind and finite, grounded waypoints; when
//! those fail it is reported as skipped, with the reason why. Manual plans run through the
//! same function: their `grounded_τ` holds trivially.

use orcestra_plan::{Condition, Embodiment, MetricPlan, RejectionReason, Scene, ValidationReport};

use crate::feasible::{self, Feasibility};
use crate::lifecycle::LanguageEvidence;
use crate::scene_model::SceneModel;

/// Evaluates every condition of eq. (4). Returns the report and, when valid, the preview.
pub fn validate_plan(
    model: &SceneModel,
    plan: &MetricPlan,
    language: Option<&LanguageEvidence>,
    start_joints: Option<&[f64]>,
    tau: f64,
    planning: &crate::feasible::arm_plan::PlanningOptions,
) -> (ValidationReport, Option<crate::Preview>) {
    let scene = model.scene();
    let placed = placed(scene, &plan.robot_id);
    let kind = match placed
        .is_empty()
        .then(|| scene.robot(&plan.robot_id))
        .flatten()
    {
        Some(robot) => kind(plan, robot.model.embodiment()),
        None => vec![skipped("the robot is not placed")],
    };
    let mut kind = kind;
    kind.extend(language.and_then(|l| intent_mismatch(&l.response)));
    let image_size = scene.camera.as_ref().map(|c| c.image_size);
    let (grounded, ungrounded) = grounded(plan, language, tau, image_size);
    let finite = finite(plan, &ungrounded);
    let no_contact = if plan.contact_allowed {
        vec![RejectionReason::ContactRequested]
    } else {
        Vec::new()
    };

    let mut preview = None;
    let feasible = if !placed.is_empty() {
        vec![skipped("the robot is not placed")]
    } else if !kind.is_empty() {
        vec![skipped("the plan kind does not suit the robot")]
    } else if !finite.is_empty() || !ungrounded.is_empty() {
        vec![skipped("some waypoints are not finite or not grounded")]
    } else {
        match feasible::check(model, plan, start_joints, planning) {
            Feasibility::Feasible(p) => {
                preview = Some(*p);
                Vec::new()
            }
            Feasibility::Infeasible(reasons) => reasons,
        }
    };
    let report = ValidationReport::from_reasons(
        tau,
        [
            (Condition::Placed, placed),
            (Condition::Kind, kind),
            (Condition::Grounded, grounded),
            (Condition::Finite, finite),
            (Condition::Feasible, feasible),
            (Condition::NoContact, no_contact),
        ],
    );
    let preview = if report.valid { preview } else { None };
    (report, preview)
}

fn skipped(because: &str) -> RejectionReason {
    RejectionReason::Skipped {
        because: because.to_owned(),
    }
}

/// `placed(r)`: the robot is in the scene, exactly once, and robot ids are unique.
fn placed(scene: &Scene, robot_id: &str) -> Vec<RejectionReason> {
    let mut reasons: Vec<RejectionReason> = scene
        .duplicate_robot_ids()
        .into_iter()
        .map(|robot_id| RejectionReason::DuplicateRobotId { robot_id })
        .collect();
    if scene.robot(robot_id).is_none() {
        reasons.push(RejectionReason::NotPlaced {
            robot_id: robot_id.to_owned(),
        });
    }
    reasons
}

/// `kind(k, e)`: the plan kind suits the robot's embodiment.
fn kind(plan: &MetricPlan, embodiment: Embodiment) -> Vec<RejectionReason> {
    let plan_kind = plan.kind();
    if plan_kind.embodiment() == embodiment {
        Vec::new()
    } else {
        vec![RejectionReason::KindMismatch {
            plan_kind,
            embodiment,
        }]
    }
}

/// `grounded_τ`: every grounding well-formed with κ ≥ τ, every waypoint grounded. Returns the
/// reasons and the indices of waypoints that could not be grounded.
fn grounded(
    plan: &MetricPlan,
    language: Option<&LanguageEvidence>,
    tau: f64,
    image_size: Option<orcestra_plan::ImageSize>,
) -> (Vec<RejectionReason>, Vec<usize>) {
    let Some(language) = language else {
        return (Vec::new(), Vec::new()); // manual plans: trivially grounded
    };
    let mut reasons = Vec::new();
    let response = &language.response;
    let names_objects = response
        .plan
        .waypoints
        .iter()
        .any(|w| matches!(w.target, orcestra_plan::WaypointTarget::Object(_)));
    if response.groundings.is_empty() && !names_objects {
        reasons.push(RejectionReason::NoGroundings);
    }
    let mut ids = std::collections::BTreeSet::new();
    for g in &response.groundings {
        if !ids.insert(g.id.as_str()) {
            reasons.push(RejectionReason::InvalidGrounding {
                grounding_id: g.id.clone(),
                detail: "the id is used by more than one grounding".into(),
            });
        }
        // Checked whether or not a camera lifts it: a malformed reference is the model's
        // mistake, never silently replaced by the label's stored pose.
        if let Err(e) =
            orcestra_plan::image::check_image_ref(&g.image_ref, g.coordinates, image_size)
        {
            let detail = e.to_string();
            reasons.push(RejectionReason::InvalidGrounding {
                grounding_id: g.id.clone(),
                detail,
            });
        }
        if !(g.confidence.is_finite() && (0.0..=1.0).contains(&g.confidence)) {
            reasons.push(RejectionReason::InvalidGrounding {
                grounding_id: g.id.clone(),
                detail: format!("confidence {} is outside [0, 1]", g.confidence),
            });
        } else if g.confidence < tau {
            reasons.push(RejectionReason::LowConfidence {
                label: g.label.clone(),
                kappa: g.confidence,
                tau,
            });
        }
    }
    let mut ungrounded = Vec::new();
    for w in &language.waypoint_grounding {
        if let Some(problem) = &w.problem {
            reasons.push(problem.clone());
            ungrounded.push(w.index);
        }
    }
    // A plan with more waypoints than the evidence covers was edited: the new waypoints are
    // metric and need no grounding.
    let _ = plan;
    (reasons, ungrounded)
}

/// Intent and plan must agree: an `unknown` intent is never executable; a relocation
/// needs at least a pick and a place target (two waypoints on different targets).
fn intent_mismatch(response: &orcestra_plan::VlmResponse) -> Option<RejectionReason> {
    use orcestra_plan::IntentAction;
    let intent = response.intent.action;
    let waypoints = &response.plan.waypoints;
    let detail = match intent {
        IntentAction::Unknown => Some("the command was not understood".to_owned()),
        IntentAction::Relocate => {
            let distinct = waypoints
                .iter()
                .enumerate()
                .any(|(i, a)| waypoints[..i].iter().any(|b| b.target != a.target));
            (!distinct).then(|| {
                format!(
                    "a relocation needs a pick and a place target, the plan has {} waypoint(s) on {} target(s)",
                    waypoints.len(),
                    if waypoints.is_empty() { 0 } else { 1 }
                )
            })
        }
        _ => None,
    };
    detail.map(|detail| RejectionReason::IntentMismatch { intent, detail })
}

/// `finite({w_j})`: every coordinate of every (grounded) waypoint is finite.
/// `finite`: every waypoint coordinate is a finite number, every orientation a unit
/// quaternion, the rate ρ in (0, 1] and the waypoint count bounded — the plan's numbers can
/// be computed with.
fn finite(plan: &MetricPlan, ungrounded: &[usize]) -> Vec<RejectionReason> {
    let count = plan.waypoint_count();
    if count > MetricPlan::MAX_WAYPOINTS {
        return vec![RejectionReason::TooManyWaypoints {
            count,
            max: MetricPlan::MAX_WAYPOINTS,
        }];
    }
    let mut reasons: Vec<RejectionReason> = plan
        .waypoint_coordinates()
        .iter()
        .enumerate()
        .filter(|(index, _)| !ungrounded.contains(index))
        .filter(|(_, c)| !c.iter().all(|v| v.is_finite()))
        .map(|(index, _)| RejectionReason::NonFinite { index })
        .collect();
    if let orcestra_plan::PlanMotion::ArmTcpPath { world_tcp_targets } = &plan.motion {
        for (index, t) in world_tcp_targets.iter().enumerate() {
            let Some(q) = t.orientation else { continue };
            let norm = q.iter().map(|v| v * v).sum::<f64>().sqrt();
            if norm.is_finite() && (norm - 1.0).abs() > 1e-3 {
                reasons.push(RejectionReason::NonUnitOrientation { index, norm });
            }
        }
    }
    let rate = plan.playback_rate;
    if !(rate > 0.0 && rate <= 1.0) {
        reasons.push(RejectionReason::InvalidRate { rate });
    }
    reasons
}
