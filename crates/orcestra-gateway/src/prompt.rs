//! The system prompt: the scene's robots (with their tools and what they hold), objects and
//! tables to choose from, the fields of `R` (gripper actions, surface and spatial-relation
//! targets), the frame relations are read in, the coordinate convention, and one worked
//! relocation exactly as the embedded interpreter writes it.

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

/// The command of the worked example in the prompt ([`EXAMPLE_RESPONSE`]).
pub const EXAMPLE_COMMAND: &str = "put the red ball left of the blue cup";

/// The worked relocation of the prompt: the response the embedded interpreter gives for
/// [`EXAMPLE_COMMAND`] on the pick-and-place scene (`orcestra_plan::pick_place_scene`),
/// with a one-sentence diagnostics text (a test checks it against the interpreter).
pub const EXAMPLE_RESPONSE: &str = r#"{"schema_version": 1, "intent": {"action": "relocate", "summary": "ur3: carry red ball from table_a left of blue cup"}, "groundings": [{"id": "g1", "label": "red ball", "confidence": 0.95, "image_ref": {"bbox": [601.0, 497.5, 639.3, 548.6]}, "coordinates": "normalized1000"}, {"id": "g2", "label": "blue cup", "confidence": 0.95, "image_ref": {"bbox": [425.6, 400.8, 465.3, 460.7]}, "coordinates": "normalized1000"}], "plan": {"kind": "arm_tcp_path", "target_robot": "ur3", "waypoints": [{"target": {"grounding": "g1"}, "gripper": {"action": "grasp", "object": "red ball"}}, {"target": {"relation": {"relation": "left_of", "reference": "blue cup"}}, "gripper": {"action": "release"}}], "contact_allowed": false}, "diagnostics": {"text": "ur3 has a parallel gripper: grasp the red ball (g1), release it left of the blue cup (g2) as seen in the image."}}"#;

/// One robot's line: id, model, embodiment, plan kind, tool and what it holds.
fn robot_line(p: &mut String, r: &orcestra_plan::PlacedRobot) {
    let e = r.model.embodiment();
    let _ = write!(
        p,
        "- {}: {}, {}; plan.kind {}",
        quoted(&r.id),
        r.model.display_name(),
        e,
        quoted(&json_name(&plan_kind_for(e)))
    );
    match (&r.tool, e) {
        (Some(tool), _) => {
            let _ = write!(p, "; tool {} ({})", quoted(tool.key()), tool.display_name());
        }
        (None, Embodiment::Manipulator) => p.push_str("; no tool (cannot grasp)"),
        (None, _) => {}
    }
    if let Some(held) = &r.holding {
        let _ = write!(p, "; holding {}", quoted(held));
    }
    p.push('\n');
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
        robot_line(&mut p, r);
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
    p.push_str("\nTables and other support surfaces (targets {\"surface\": id}):\n");
    if scene.surfaces.is_empty() {
        p.push_str("- (none)\n");
    }
    for s in &scene.surfaces {
        let _ = writeln!(p, "- {} (top at {:.2} m)", quoted(&s.id), s.height);
    }
    p.push_str(FIELDS);
    p.push_str(&relation_frame(scene));
    p.push_str(
        "\nExample (from another view: use this scene's ids and labels and your own boxes): \
         with a gripper on \"ur3\" and the command \"",
    );
    p.push_str(EXAMPLE_COMMAND);
    p.push_str("\", the answer is:\n");
    p.push_str(EXAMPLE_RESPONSE);
    p.push('\n');
    p
}

/// Which frame spatial relations are read in: the camera's (the image) when the request
/// has one, else the target robot's base frame — as the pipeline places them.
fn relation_frame(scene: &Scene) -> String {
    if scene.camera.is_some() {
        "\nSpatial relations are taken from the camera's view, i.e. as seen in the image: \
         left_of/right_of are left/right in the image, in_front_of is nearer the camera than the reference, \
         behind is farther from it, next_to is beside the reference on the robot's side.\n"
            .to_owned()
    } else {
        "\nThere is no camera: spatial relations are taken in the target robot's base frame \
         (x forward, y left): left_of is +y of the reference, in_front_of is towards the robot.\n"
            .to_owned()
    }
}

/// The fields of `R`, with the gripper and placement vocabulary.
const FIELDS: &str = "\nFields:\n\
- schema_version: 1\n\
- intent: {\"action\": \"move_to\" | \"relocate\" | \"pick\" | \"place\" | \"drive_to\" | \"reach\" | \"unknown\", \"summary\": one line restating the command}\n\
- groundings: one per object the command refers to that you can see: {\"id\": \"g1\", \"label\": the scene label, \
\"confidence\": your confidence in [0, 1], \"image_ref\": {\"bbox\": [x1, y1, x2, y2]} (your bbox_2d) or {\"point\": [x, y]} (your point_2d), \
\"coordinates\": \"normalized1000\"}\n\
- plan: {\"kind\": the robot's plan kind, \"target_robot\": a robot id, \"hand\": \"left\" or \"right\" (humanoid_reach only), \
\"waypoints\": ordered targets, each {\"target\": {\"grounding\": \"g1\"} or {\"object\": label} or {\"metric\": [x, y, z] metres, world frame, z up} \
or {\"surface\": surface id} or {\"relation\": {\"relation\": \"on\" | \"left_of\" | \"right_of\" | \"in_front_of\" | \"behind\" | \"next_to\", \
\"reference\": the reference object's label or grounding id, \"distance_m\": optional clear gap in metres (default 0.05)}}, \
\"offset\": optional [dx, dy, dz] metres added to the target, \
\"gripper\": optional {\"action\": \"grasp\", \"object\": label} or {\"action\": \"release\"}}, \
\"contact_allowed\": false unless the command asks to touch, push or hit}\n\
- diagnostics: {\"text\": one sentence on how you resolved the command}\n\n\
Gripper actions: a robot's tool and the object it is holding are listed above (the scene snapshot's tool and holding). \
With a tool, a relocation (\"move/put/place/carry X to/on/in/next to Y\") is intent \"relocate\" with exactly two waypoints and no offsets: \
the object with gripper grasp, then the destination with gripper release; the pipeline plans the grasp pose, approach, lift and placement. \
\"pick up X\" is intent \"pick\" with one grasp waypoint at X. Putting down what a robot holds (\"put it down on table_b\") is intent \"place\" \
with one release waypoint at the destination; if no robot holds anything, answer \"unknown\". \
Destinations: a table is {\"surface\": id}; on/in/into/onto an object is relation \"on\"; \"N cm from X\" is \"next_to\" with distance_m; \
beside/by X is \"next_to\". Give the reference object a grounding too when you can see it. \
A robot without a tool cannot grasp: for a relocation it only moves its tool over the object and over the destination (metric and grounding targets, no gripper).\n\n\
Image coordinates: x and y normalized to 0..1000 of the image width and height (Qwen3-VL bbox_2d / point_2d convention), \
origin at the top left, x1 <= x2 and y1 <= y2; set \"coordinates\": \"normalized1000\". \
Refer to visible objects through their grounding and to objects you cannot see by label. \
If the command cannot be done with these robots and objects, answer intent.action \"unknown\" with no waypoints \
and say why in diagnostics.text.\n";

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

    #[test]
    fn the_worked_example_is_the_interpreters_answer() {
        let example: orcestra_plan::VlmResponse =
            orcestra_plan::io::from_json_str(EXAMPLE_RESPONSE, "<prompt example>").unwrap();
        let options = orcestra_interpreter::InterpreterOptions {
            record_timing: false,
        };
        let scene = orcestra_plan::pick_place_scene();
        let real = orcestra_interpreter::interpret_with(EXAMPLE_COMMAND, &scene, &options).unwrap();
        assert_eq!(example.schema_version, real.schema_version);
        assert_eq!(example.intent, real.intent);
        assert_eq!(example.groundings, real.groundings);
        assert_eq!(example.plan, real.plan);
        // The prompt carries the example verbatim, and the real answer serialises to the
        // same waypoints.
        let p = system_prompt(&scene);
        assert!(p.contains(EXAMPLE_RESPONSE));
        let real_json = serde_json::to_value(&real.plan).unwrap();
        assert_eq!(
            real_json["waypoints"][1]["target"]["relation"]["relation"],
            "left_of"
        );
        assert_eq!(real_json["waypoints"][0]["gripper"]["action"], "grasp");
    }

    #[test]
    fn the_prompt_names_tools_holdings_surfaces_and_the_gripper_vocabulary() {
        let mut scene = orcestra_plan::pick_place_scene();
        scene.robots[0].holding = Some("orange cube".into());
        let p = system_prompt(&scene);
        assert!(p.contains(
            "- \"ur3\": Universal Robots UR3, manipulator; plan.kind \"arm_tcp_path\"; tool \"parallel_gripper_85\""
        ));
        assert!(p.contains("; holding \"orange cube\"\n"));
        assert!(p.contains("tool \"vacuum_plate_600\""));
        assert!(p.contains("- \"stand_b\" (top at 0.50 m)"), "{p}");
        for word in [
            "\"pick\"",
            "\"place\"",
            "{\"action\": \"grasp\", \"object\": label}",
            "{\"action\": \"release\"}",
            "{\"surface\": surface id}",
            "\"left_of\"",
            "\"in_front_of\"",
            "\"distance_m\"",
        ] {
            assert!(p.contains(word), "{word} not in the prompt");
        }
        assert!(p.contains("taken from the camera's view"));
        let default = orcestra_plan::default_scene();
        let q = system_prompt(&default);
        assert!(q.contains("no tool (cannot grasp)"));
        assert!(!q.contains("holding \""));
        scene.camera = None;
        let blind = system_prompt(&scene);
        assert!(blind.contains("in the target robot's base frame"));
        assert!(!blind.contains("taken from the camera's view"));
    }

    #[test]
    fn the_response_schema_has_the_gripper_and_placement_fields() {
        let schema = crate::vlm_client::response_schema().to_string();
        for word in [
            "\"gripper\"",
            "\"surface\"",
            "\"relation\"",
            "\"distance_m\"",
            "\"left_of\"",
            "\"grasp\"",
            "\"release\"",
            "\"pick\"",
            "\"place\"",
        ] {
            assert!(schema.contains(word), "{word} not in the response schema");
        }
    }
}
