//! Shared helpers of the interpreter's integration tests.
#![allow(dead_code, unused_imports)]

use orcestra_interpreter::{
    InterpretError, Interpretation, InterpreterOptions, interpret_detailed,
};
use orcestra_plan::{Grounding, ImageRef, Scene, VlmResponse, WaypointTarget};
pub use orcestra_test_support::default_scene;

/// Timing off: responses are pure functions of command and scene.
pub const NO_TIMING: InterpreterOptions = InterpreterOptions {
    record_timing: false,
};

/// Interprets on a scene with timing off.
pub fn run_on(scene: &Scene, command: &str) -> Result<Interpretation, InterpretError> {
    interpret_detailed(command, scene, &NO_TIMING)
}

/// Interprets on the default scene; panics with the reason when not understood.
pub fn ok(command: &str) -> Interpretation {
    ok_on(&default_scene(), command)
}

/// Interprets on a scene; panics with the reason when not understood.
pub fn ok_on(scene: &Scene, command: &str) -> Interpretation {
    match run_on(scene, command) {
        Ok(i) => i,
        Err(e) => panic!("'{command}' not understood: {e}"),
    }
}

/// The reason a command is not understood on a scene; panics when it is understood.
pub fn reason_on(scene: &Scene, command: &str) -> String {
    match run_on(scene, command) {
        Ok(i) => panic!(
            "'{command}' unexpectedly understood: {}",
            i.response.intent.summary
        ),
        Err(InterpretError::NotUnderstood { reason, .. }) => reason,
        Err(e) => panic!("'{command}': unexpected error {e}"),
    }
}

/// The reason on the default scene.
pub fn reason(command: &str) -> String {
    reason_on(&default_scene(), command)
}

/// The grounding a waypoint names.
pub fn grounding_of<'a>(r: &'a VlmResponse, target: &WaypointTarget) -> Option<&'a Grounding> {
    match target {
        WaypointTarget::Grounding(id) => r.grounding(id),
        _ => None,
    }
}

/// Labels the waypoints point at (grounding label or object label; `metric` otherwise).
pub fn waypoint_labels(r: &VlmResponse) -> Vec<String> {
    r.plan
        .waypoints
        .iter()
        .map(|w| match &w.target {
            WaypointTarget::Grounding(id) => r
                .grounding(id)
                .map_or_else(|| format!("missing {id}"), |g| g.label.clone()),
            WaypointTarget::Object(l) => l.clone(),
            WaypointTarget::Metric(_) => "metric".to_owned(),
            WaypointTarget::Surface(id) => format!("surface:{id}"),
            WaypointTarget::Relation(r) => format!("{}:{}", r.relation.name(), r.reference),
        })
        .collect()
}

/// Metric coordinates of a waypoint, when it has them.
pub fn metric(r: &VlmResponse, k: usize) -> [f64; 3] {
    match r.plan.waypoints.get(k).map(|w| &w.target) {
        Some(WaypointTarget::Metric(p)) => *p,
        other => panic!("waypoint {k} is not metric: {other:?}"),
    }
}

/// Projects a world point with the scene camera to Qwen3-VL 0–1000 coordinates.
pub fn project(scene: &Scene, p: nalgebra::Point3<f64>) -> Option<[f64; 2]> {
    let cam = scene.camera.as_ref()?;
    let q = cam.world_from_camera.inverse() * p;
    if q.z <= 1e-3 {
        return None;
    }
    let k = &cam.intrinsics;
    Some([
        (k.fx * q.x / q.z + k.cx) * 1000.0 / f64::from(cam.image_size.width),
        (k.fy * q.y / q.z + k.cy) * 1000.0 / f64::from(cam.image_size.height),
    ])
}

/// The bbox of a grounding; panics for a point.
pub fn bbox(g: &Grounding) -> [f64; 4] {
    match g.image_ref {
        ImageRef::Bbox(b) => b,
        ImageRef::Point(p) => panic!("{} is a point {p:?}", g.label),
    }
}

/// Serialises exactly as documents are written.
pub fn json(r: &VlmResponse) -> String {
    orcestra_plan::io::to_json_string(r).expect("serialisable")
}
