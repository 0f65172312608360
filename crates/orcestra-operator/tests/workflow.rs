//! The operator workflow as data: every `tests/workflows/*.json` case is an operator script
//! (the `operator_script` format) with its expected outcome — per step, `"ok"`, the outcome's
//! kind or the refusal's kind (and the rejection reason a refused jog carries), plus facts
//! checked after a step or at the end (robot placed, tool where it should be, episode
//! recorded, overlays drawn, ...). One harness performs every step through
//! `Operator::apply`, without a window.
//!
//! Case format (`schema_version` 1, unknown fields refused):
//! `{"schema_version": 1, "scene": "reference" | "default" | "pick_place", "gateway": URL?,
//!   "script": <operator_script>, "expect": [<step expectation>, ...], "facts": [<fact>, ...]}`
//! where a step expectation is `"ok"` or `{"outcome"?: kind, "refused"?: kind, "reason"?:
//! reason, "facts"?: [...]}` and a fact is one of [`Fact`]'s variants (snake_case).

use std::path::{Path, PathBuf};

use orcestra_operator::{Operator, OperatorError, OperatorStep, StepOutcome};
use orcestra_plan::{OperatorScript, Scene};
use serde::Deserialize;

#[path = "workflow/facts.rs"]
mod facts;
use facts::{Fact, Harness};

/// One workflow case.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct Case {
    schema_version: u32,
    /// `reference` (the render crate's frozen copy of the default scene), `default` (the
    /// embedded default scene) or `pick_place` (the default scene with tools on the arms, a
    /// crate on a stand).
    scene: String,
    /// Language commands go to this gateway (pending until an `accept_response` step).
    #[serde(default)]
    gateway: Option<String>,
    script: serde_json::Value,
    expect: Vec<StepExpect>,
    #[serde(default)]
    facts: Vec<Fact>,
}

/// What one step must do.
#[derive(Debug, Deserialize)]
#[serde(untagged)]
enum StepExpect {
    /// `"ok"`: any outcome.
    Ok(String),
    /// Details.
    Detailed(Detail),
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct Detail {
    /// The outcome's kind (`StepOutcome::kind`).
    #[serde(default)]
    outcome: Option<String>,
    /// The refusal's kind (`OperatorError::kind`).
    #[serde(default)]
    refused: Option<String>,
    /// The rejection reason a refused jog carries (its serde tag, e.g. `collision`).
    #[serde(default)]
    reason: Option<String>,
    /// Facts that hold right after the step.
    #[serde(default)]
    facts: Vec<Fact>,
}

fn scene(name: &str) -> Scene {
    match name {
        "reference" => {
            let path = Path::new(env!("CARGO_MANIFEST_DIR"))
                .join("../orcestra-render/tests/reference/reference_scene.json");
            orcestra_plan::io::load(&path).unwrap_or_else(|e| panic!("{e}"))
        }
        "default" => orcestra_plan::default_scene(),
        "pick_place" => orcestra_plan::pick_place_scene(),
        other => panic!("unknown scene `{other}`"),
    }
}

/// Where a case's relative file names (episodes, screenshots) go: a private folder.
pub(crate) fn work_dir(name: &str) -> PathBuf {
    std::env::temp_dir().join(format!("orcestra-workflow-{}-{name}", std::process::id()))
}

/// Makes relative paths of file steps point into the case's private folder.
fn localise(step: OperatorStep, dir: &Path) -> OperatorStep {
    let put = |p: String| dir.join(p).to_string_lossy().into_owned();
    match step {
        OperatorStep::SaveEpisode(p) => OperatorStep::SaveEpisode(put(p)),
        OperatorStep::LoadEpisode(p) => OperatorStep::LoadEpisode(put(p)),
        OperatorStep::Screenshot(p) => OperatorStep::Screenshot(put(p)),
        other => other,
    }
}

fn reason_tag(e: &OperatorError) -> Option<String> {
    let reason = e.reason()?;
    let value = serde_json::to_value(reason).ok()?;
    value.get("reason")?.as_str().map(str::to_owned)
}

fn run_case(path: &Path) {
    let name = path.file_stem().unwrap().to_string_lossy().into_owned();
    let text = std::fs::read_to_string(path).unwrap();
    let case: Case = serde_json::from_str(&text).unwrap_or_else(|e| panic!("{name}: {e}"));
    assert_eq!(case.schema_version, 1, "{name}");
    let script: OperatorScript =
        orcestra_plan::io::from_json_str(&case.script.to_string(), &format!("{name}.script"))
            .unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(
        script.steps.len(),
        case.expect.len(),
        "{name}: one expectation per step"
    );
    let dir = work_dir(&name);
    std::fs::create_dir_all(&dir).unwrap();
    let mut operator = Operator::new(scene(&case.scene), None).unwrap_or_else(|e| panic!("{e}"));
    operator.set_gateway(case.gateway.clone());
    operator.set_fast_playback(true);
    let tools_at_start = operator
        .scene()
        .robots
        .iter()
        .filter_map(|r| Some((r.id.clone(), operator.tool_pose(&r.id)?)))
        .collect();
    let mut h = Harness {
        operator,
        tools_at_start,
        waypoints_after: Vec::new(),
        sent_camera: None,
        name: name.clone(),
    };
    for (i, (step, expect)) in script.steps.into_iter().zip(&case.expect).enumerate() {
        let at = format!("step {} {step:?}", i + 1);
        if let OperatorStep::AcceptResponse { camera, .. } = &step {
            h.sent_camera = camera.as_deref().cloned();
        }
        let result = h.operator.apply(localise(step, &dir));
        let detail = match expect {
            StepExpect::Ok(s) if s == "ok" => &Detail::default(),
            StepExpect::Ok(s) => panic!("{name}: {at}: expectation `{s}` (write \"ok\")"),
            StepExpect::Detailed(d) => d,
        };
        match (&result, &detail.refused) {
            (Ok(outcome), None) => {
                if let Some(kind) = &detail.outcome {
                    assert_eq!(outcome.kind(), kind, "{name}: {at}: {outcome:?}");
                }
            }
            (Err(e), Some(kind)) => {
                assert_eq!(e.kind(), kind, "{name}: {at}: {}", e.chain());
                if let Some(reason) = &detail.reason {
                    assert_eq!(
                        reason_tag(e).as_deref(),
                        Some(reason.as_str()),
                        "{name}: {at}: {e:?}"
                    );
                }
            }
            (Ok(outcome), Some(kind)) => {
                panic!("{name}: {at}: expected a `{kind}` refusal, got {outcome:?}")
            }
            (Err(e), None) => panic!("{name}: {at}: refused: {} ({})", e.chain(), e.kind()),
        }
        if matches!(result, Ok(StepOutcome::Executed(_))) {
            assert!(!h.operator.executing(), "{name}: {at}");
        }
        let view = h.operator.view();
        h.waypoints_after
            .push(view.waypoints.iter().map(|w| w.world).collect());
        for fact in &detail.facts {
            h.check(fact, &view, &at);
        }
    }
    let view = h.operator.view();
    for fact in &case.facts {
        h.check(fact, &view, "at the end");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn every_workflow_case_runs_as_expected() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/workflows");
    let mut cases: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "json"))
        .collect();
    cases.sort();
    assert!(cases.len() >= 8, "workflow cases: {cases:?}");
    for case in &cases {
        run_case(case);
        eprintln!("workflow case {} ok", case.display());
    }
}
