//! The system prompt: the scene's robots and objects to choose from, the fields of `R` and
//! the coordinate convention.

use std::fmt::Write;

use orcestra_plan::{Embodiment, PlanKind, Scene};

/// The plan kind a robot of this embodiment takes.
pub fn plan_kind_for(embodiment: Embodiment) -> PlanKind {
    match embodiment {
        Embodiment::Manipulator => PlanKind::ArmTcpPath,
        Embodiment::MobileBase => PlanKind::BaseRoute,
        Embodiment::Humanoid => PlanKind::HumanoidReach,
    }
}

/// A serde enum value as written in JSON (`arm_tcp_path`).
fn json_name<T: serde::Serialize>(value: &T) -> String {
    serde_json::to_value(value)
        .ok()
        .and_then(|v| v.as_str().map(str::to_owned))
        .unwrap_or_default()
}

/// JSON string literal of a name (quotes and escapes), for listing names unambiguously.
fn quoted(name: &str) -> String {
    serde_json::to_string(name).unwrap_or_else(|_| format!("\"{name}\""))
}

/// The system prompt for a scene.
pub fn system_prompt(scene: &Scene) -> String {
    let mut p = String::with_capacity(4096);
    p.push_str(
        "You are the planner of orcestra, a mixed-reality tool that programs robot digital twins. \
         You see the operator's view (one image) and read one command. Answer with ONE JSON object \
         that matches the JSON schema you were given (an orcestra VLM response, schema_version 1): \
         no prose, no markdown fences.\n\n",
    );
    p.push_str("Robots in the scene (plan.target_robot must be one of these ids, with the plan kind listed):\n");
    if scene.robots.is_empty() {
        p.push_str("- (none)\n");
    }
    for r in &scene.robots {
        let e = r.model.embodiment();
        let _ = writeln!(
            p,
            "- {}: {}, {}; plan.kind {}",
            quoted(&r.id),
            r.model.display_name(),
            e,
            quoted(&json_name(&plan_kind_for(e)))
        );
    }
    p.push_str(
        "\nObjects in the scene (name them by label; aliases are what the operator may say):\n",
    );
    if scene.objects.is_empty() {
        p.push_str("- (none)\n");
    }
    for o in &scene.objects {
        let _ = write!(p, "- {} (colour {}", quoted(&o.label), o.colour.name);
        if !o.aliases.is_empty() {
            let aliases: Vec<String> = o.aliases.iter().map(|a| quoted(a)).collect();
            let _ = write!(p, "; also called {}", aliases.join(", "));
        }
        p.push_str(")\n");
    }
    p.push_str(
        "\nFields:\n\
         - schema_version: 1\n\
         - intent: {\"action\": \"move_to\" | \"relocate\" | \"drive_to\" | \"reach\" | \"unknown\", \"summary\": one line restating the command}\n\
         - groundings: one per object the command refers to that you can see: {\"id\": \"g1\", \"label\": the scene label, \
           \"confidence\": your confidence in [0, 1], \"image_ref\": {\"bbox\": [x1, y1, x2, y2]} (your bbox_2d) or {\"point\": [x, y]} (your point_2d), \
           \"coordinates\": \"normalized1000\"}\n\
         - plan: {\"kind\": the robot's plan kind, \"target_robot\": a robot id, \"hand\": \"left\" or \"right\" (humanoid_reach only), \
           \"waypoints\": ordered targets, each {\"target\": {\"grounding\": \"g1\"} or {\"object\": label} or {\"metric\": [x, y, z] metres, world frame, z up}, \
           \"offset\": optional [dx, dy, dz] metres added to the target}, \"contact_allowed\": false unless the command asks to touch, push or hit}\n\
         - diagnostics: {\"text\": one sentence on how you resolved the command}\n\n\
         Image coordinates: x and y normalized to 0..1000 of the image width and height (Qwen3-VL bbox_2d / point_2d convention), \
         origin at the top left, x1 <= x2 and y1 <= y2; set \"coordinates\": \"normalized1000\". \
         Refer to visible objects through their grounding and to objects you cannot see by label. \
         If the command cannot be done with these robots and objects, answer intent.action \"unknown\" with no waypoints \
         and say why in diagnostics.text.\n",
    );
    p
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_prompt_lists_robots_with_plan_kinds_and_objects_with_aliases() {
        let text = include_str!("../../../assets/scenes/default.json");
        let scene: Scene = orcestra_plan::io::from_json_str(text, "default.json").unwrap();
        let p = system_prompt(&scene);
        assert!(
            p.contains("- \"ur3\": Universal Robots UR3, manipulator; plan.kind \"arm_tcp_path\"")
        );
        assert!(p.contains("- \"scout\": AgileX Scout V2, mobile_base; plan.kind \"base_route\""));
        assert!(p.contains("\"orange cube\" (colour orange; also called \"cube\""));
        assert!(p.contains("normalized1000"));
        assert_eq!(
            json_name(&orcestra_plan::ImageCoordinates::Normalized1000),
            "normalized1000"
        );
    }
}
