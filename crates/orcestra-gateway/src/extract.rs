//! From the VLM's reply text to a checked response `R`: the outermost JSON object out of
//! fences and prose, strict parsing, range checks, and coordinates mapped back to the
//! operator's image.

use std::collections::BTreeSet;

use orcestra_plan::io::from_json_str;
use orcestra_plan::{
    DocumentError, Grounding, ImageCoordinates, ImageRef, IntentAction, Scene, VlmResponse,
    WaypointTarget,
};

/// How many `{` candidates [`extract_json_object`] tries.
const MAX_CANDIDATES: usize = 64;

/// Why a reply text is not a usable response.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ReplyError {
    /// No JSON object in the text.
    #[error("no JSON object in the reply (starts: {excerpt:?})")]
    NoJson {
        /// The reply's first characters.
        excerpt: String,
    },
    /// JSON, but not a response `R`.
    #[error("the reply's JSON is not an orcestra response: {message}")]
    Schema {
        /// The parse error (origin, line, column, field).
        message: String,
        /// The offending field path, when known.
        field: Option<String>,
        /// 1-based line within the extracted JSON.
        line: Option<usize>,
        /// 1-based column within the extracted JSON.
        column: Option<usize>,
    },
    /// A valid `R` whose values make no sense.
    #[error("implausible `{field}`: {message}")]
    Implausible {
        /// The offending field (`groundings[0].confidence`).
        field: String,
        /// What is wrong with it.
        message: String,
    },
}

impl ReplyError {
    fn implausible(field: impl Into<String>, message: impl Into<String>) -> Self {
        ReplyError::Implausible {
            field: field.into(),
            message: message.into(),
        }
    }
}

/// The outermost JSON object in `text`: the first `{` whose balanced (string-aware) span
/// parses as JSON. Markdown fences and prose around it are ignored. `None` when there is
/// none (also for a truncated object).
pub fn extract_json_object(text: &str) -> Option<&str> {
    let bytes = text.as_bytes();
    let mut tried = 0;
    let mut start = 0;
    while let Some(offset) = text[start..].find('{') {
        let open = start + offset;
        tried += 1;
        if tried > MAX_CANDIDATES {
            return None;
        }
        if let Some(close) = balanced_end(bytes, open) {
            let candidate = &text[open..=close];
            if serde_json::from_str::<serde::de::IgnoredAny>(candidate).is_ok() {
                return Some(candidate);
            }
        }
        start = open + 1;
    }
    None
}

/// Index of the `}` closing the `{` at `open`, skipping braces inside strings.
fn balanced_end(bytes: &[u8], open: usize) -> Option<usize> {
    let mut depth = 0usize;
    let mut in_string = false;
    let mut escaped = false;
    for (i, &b) in bytes.iter().enumerate().skip(open) {
        if in_string {
            match b {
                _ if escaped => escaped = false,
                b'\\' => escaped = true,
                b'"' => in_string = false,
                _ => {}
            }
            continue;
        }
        match b {
            b'"' => in_string = true,
            b'{' => depth += 1,
            b'}' => {
                depth = depth.checked_sub(1)?;
                if depth == 0 {
                    return Some(i);
                }
            }
            _ => {}
        }
    }
    None
}

/// Extracts and strictly parses the response in a reply text.
pub fn parse_reply(text: &str) -> Result<VlmResponse, ReplyError> {
    let json = extract_json_object(text).ok_or_else(|| ReplyError::NoJson {
        excerpt: text.chars().take(80).collect(),
    })?;
    from_json_str::<VlmResponse>(json, "vlm reply").map_err(|e| match &e {
        DocumentError::Parse {
            line,
            column,
            field,
            ..
        } => ReplyError::Schema {
            message: e.to_string(),
            field: (!field.is_empty()).then(|| field.clone()),
            line: Some(*line),
            column: Some(*column),
        },
        DocumentError::UnsupportedVersion { .. } => ReplyError::Schema {
            message: e.to_string(),
            field: Some("schema_version".to_owned()),
            line: None,
            column: None,
        },
        _ => ReplyError::Schema {
            message: e.to_string(),
            field: None,
            line: None,
            column: None,
        },
    })
}

/// Range checks on a parsed response against the scene and the size of the image sent
/// (`sent`, pixels). The first problem is returned, naming its field.
///
/// Checked: κ finite in [0, 1]; grounding ids non-empty and unique; normalized coordinates
/// within the image up to `orcestra_plan::image`'s 5 % slack, not wholly outside it; boxes ordered
/// (`x1 ≤ x2`, `y1 ≤ y2`). Unless the intent is `unknown`: the target robot is in the scene,
/// the plan kind suits its embodiment, there is at least one waypoint, each grounding
/// waypoint names a grounding of the response, each object waypoint a scene object (label
/// or alias), metric targets and offsets are finite.
pub fn check_plausible(r: &VlmResponse, scene: &Scene, sent: (u32, u32)) -> Result<(), ReplyError> {
    let mut ids = BTreeSet::new();
    for (i, g) in r.groundings.iter().enumerate() {
        let at = |f: &str| format!("groundings[{i}].{f}");
        if g.id.trim().is_empty() {
            return Err(ReplyError::implausible(at("id"), "empty grounding id"));
        }
        if !ids.insert(g.id.as_str()) {
            return Err(ReplyError::implausible(
                at("id"),
                format!("grounding id `{}` appears twice", g.id),
            ));
        }
        if !(g.confidence.is_finite() && (0.0..=1.0).contains(&g.confidence)) {
            return Err(ReplyError::implausible(
                at("confidence"),
                format!("κ = {} is not in [0, 1]", g.confidence),
            ));
        }
        check_image_ref(g, sent).map_err(|m| ReplyError::implausible(at("image_ref"), m))?;
    }
    if r.intent.action == IntentAction::Unknown {
        return Ok(());
    }
    let plan = &r.plan;
    let Some(robot) = scene.robot(&plan.target_robot) else {
        let ids: Vec<&str> = scene.robots.iter().map(|r| r.id.as_str()).collect();
        return Err(ReplyError::implausible(
            "plan.target_robot",
            format!(
                "no robot `{}` in the scene (robots: {})",
                plan.target_robot,
                ids.join(", ")
            ),
        ));
    };
    let embodiment = robot.model.embodiment();
    if plan.kind.embodiment() != embodiment {
        return Err(ReplyError::implausible(
            "plan.kind",
            format!(
                "robot `{}` is a {embodiment}; {:?} plans are for a {}",
                robot.id,
                plan.kind,
                plan.kind.embodiment()
            ),
        ));
    }
    if plan.waypoints.is_empty() {
        return Err(ReplyError::implausible("plan.waypoints", "no waypoints"));
    }
    for (i, w) in plan.waypoints.iter().enumerate() {
        let at = |f: &str| format!("plan.waypoints[{i}].{f}");
        match &w.target {
            WaypointTarget::Grounding(id) if r.grounding(id).is_none() => {
                return Err(ReplyError::implausible(
                    at("target.grounding"),
                    format!("no grounding `{id}` in the response"),
                ));
            }
            WaypointTarget::Object(label) if !scene.objects.iter().any(|o| o.answers_to(label)) => {
                return Err(ReplyError::implausible(
                    at("target.object"),
                    format!("no object `{label}` in the scene"),
                ));
            }
            WaypointTarget::Metric(p) if p.iter().any(|v| !v.is_finite()) => {
                return Err(ReplyError::implausible(at("target.metric"), "not finite"));
            }
            WaypointTarget::Surface(id) if !scene.surfaces.iter().any(|s| &s.id == id) => {
                return Err(ReplyError::implausible(
                    at("target.surface"),
                    format!("no surface `{id}` in the scene"),
                ));
            }
            WaypointTarget::Relation(rel)
                if r.grounding(&rel.reference).is_none()
                    && !scene.objects.iter().any(|o| o.answers_to(&rel.reference))
                    && !scene.surfaces.iter().any(|s| s.id == rel.reference) =>
            {
                return Err(ReplyError::implausible(
                    at("target.relation.reference"),
                    format!(
                        "no object or grounding `{}` to place relative to",
                        rel.reference
                    ),
                ));
            }
            WaypointTarget::Relation(rel)
                if rel.distance_m.is_some_and(|d| {
                    !(d.is_finite()
                        && (0.0..=orcestra_interpreter::MAX_RELATION_GAP_M).contains(&d))
                }) =>
            {
                return Err(ReplyError::implausible(
                    at("target.relation.distance_m"),
                    format!(
                        "must lie in [0, {} m]",
                        orcestra_interpreter::MAX_RELATION_GAP_M
                    ),
                ));
            }
            _ => {}
        }
        if let Some(o) = w.offset
            && o.iter().any(|v| !v.is_finite())
        {
            return Err(ReplyError::implausible(at("offset"), "not finite"));
        }
    }
    Ok(())
}

fn check_image_ref(g: &Grounding, sent: (u32, u32)) -> Result<(), String> {
    let size = orcestra_plan::ImageSize {
        width: sent.0,
        height: sent.1,
    };
    orcestra_plan::image::check_image_ref(&g.image_ref, g.coordinates, Some(size))
        .map_err(|e| e.to_string())
}

/// Maps image coordinates back to the operator's image: normalized values are clamped to
/// 0..1000 (they are resolution-independent); pixel values of the image sent are clamped to
/// it and scaled to the original size (`x · w_original / w_sent`, same for y), staying
/// `pixels`. Call after [`check_plausible`].
pub fn map_to_original(r: &mut VlmResponse, sent: (u32, u32), original: (u32, u32)) {
    let sx = f64::from(original.0) / f64::from(sent.0.max(1));
    let sy = f64::from(original.1) / f64::from(sent.1.max(1));
    for g in &mut r.groundings {
        let pixels = g.coordinates == ImageCoordinates::Pixels;
        let (w, h) = (f64::from(sent.0), f64::from(sent.1));
        let fx = |v: f64| {
            if pixels {
                v.clamp(0.0, w) * sx
            } else {
                v.clamp(0.0, orcestra_plan::image::NORMALIZED_MAX)
            }
        };
        let fy = |v: f64| {
            if pixels {
                v.clamp(0.0, h) * sy
            } else {
                v.clamp(0.0, orcestra_plan::image::NORMALIZED_MAX)
            }
        };
        g.image_ref = match g.image_ref {
            ImageRef::Bbox([x1, y1, x2, y2]) => ImageRef::Bbox([fx(x1), fy(y1), fx(x2), fy(y2)]),
            ImageRef::Point([x, y]) => ImageRef::Point([fx(x), fy(y)]),
        };
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_outermost_object_is_found_in_fences_and_prose() {
        assert_eq!(extract_json_object("{\"a\":1}"), Some("{\"a\":1}"));
        assert_eq!(
            extract_json_object("```json\n{\"a\":{\"b\":\"}\"}}\n```"),
            Some("{\"a\":{\"b\":\"}\"}}")
        );
        assert_eq!(
            extract_json_object("Sure! {not json} Here: {\"a\": [1, {\"c\": 2}]} Done."),
            Some("{\"a\": [1, {\"c\": 2}]}")
        );
        assert_eq!(extract_json_object("{\"a\": \"trunc"), None);
        assert_eq!(extract_json_object("no braces"), None);
        assert_eq!(extract_json_object("}}}{"), None);
    }

    #[test]
    fn pixel_coordinates_scale_to_the_original_and_normalized_clamp() {
        let mut r: VlmResponse = serde_json::from_value(serde_json::json!({
            "schema_version": 1,
            "intent": {"action": "move_to", "summary": "s"},
            "groundings": [
                {"id": "g1", "label": "cube", "confidence": 0.9,
                 "image_ref": {"bbox": [10.0, 20.0, 640.0, 480.0]}, "coordinates": "pixels"},
                {"id": "g2", "label": "box", "confidence": 0.9,
                 "image_ref": {"point": [1004.0, -3.0]}, "coordinates": "normalized1000"}
            ],
            "plan": {"kind": "arm_tcp_path", "target_robot": "ur3", "waypoints": []}
        }))
        .unwrap();
        map_to_original(&mut r, (640, 480), (1920, 1440));
        assert_eq!(
            r.groundings[0].image_ref,
            ImageRef::Bbox([30.0, 60.0, 1920.0, 1440.0])
        );
        assert_eq!(r.groundings[1].image_ref, ImageRef::Point([1000.0, 0.0]));
    }

    /// A VLM's surface or relation target that names nothing in the scene is refused with
    /// the field, before the pipeline sees it.
    #[test]
    fn surface_and_relation_targets_must_name_what_the_scene_has() {
        let scene = orcestra_plan::pick_place_scene();
        let with_target = |target: serde_json::Value| -> VlmResponse {
            serde_json::from_value(serde_json::json!({
                "schema_version": 1,
                "intent": {"action": "relocate", "summary": "s"},
                "plan": {"kind": "arm_tcp_path", "target_robot": "ur3", "waypoints": [
                    {"target": {"object": "orange cube"}, "gripper": {"action": "grasp", "object": "orange cube"}},
                    {"target": target, "gripper": {"action": "release"}}
                ]}
            }))
            .unwrap()
        };
        let ok = with_target(serde_json::json!({"surface": "table_b"}));
        assert!(check_plausible(&ok, &scene, (640, 480)).is_ok());
        let ok = with_target(
            serde_json::json!({"relation": {"relation": "left_of", "reference": "blue cup"}}),
        );
        assert!(check_plausible(&ok, &scene, (640, 480)).is_ok());
        for (target, field) in [
            (serde_json::json!({"surface": "table_z"}), "target.surface"),
            (
                serde_json::json!({"relation": {"relation": "on", "reference": "unicorn"}}),
                "target.relation.reference",
            ),
            (
                serde_json::json!({"relation": {"relation": "next_to", "reference": "blue cup", "distance_m": 7.0}}),
                "target.relation.distance_m",
            ),
        ] {
            let err = check_plausible(&with_target(target), &scene, (640, 480)).unwrap_err();
            assert!(err.to_string().contains(field), "{err}");
        }
    }
}
