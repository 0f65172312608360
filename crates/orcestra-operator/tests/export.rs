//! The operator's Export step: the loaded episode validated where its robot stands and
//! written for its controller; the plan on screen untouched; refusals typed.

use orcestra_operator::{Operator, OperatorStep, StepOutcome};

fn example(name: &str) -> String {
    format!("{}/../../episodes/{name}.json", env!("CARGO_MANIFEST_DIR"))
}

#[test]
fn a_loaded_episode_exports_for_its_controller_and_a_wrong_format_is_refused() {
    let dir = std::env::temp_dir().join(format!("orcestra-operator-export-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let mut op = Operator::new(orcestra_plan::default_scene(), None).unwrap();
    let refused = op
        .apply(OperatorStep::ExportEpisode {
            format: "urscript".into(),
            path: dir.join("x.script").to_string_lossy().into_owned(),
        })
        .unwrap_err();
    assert_eq!(refused.kind(), "no_episode");
    op.apply(OperatorStep::LoadEpisode(example("ur3_pick_and_place")))
        .unwrap();
    let path = dir.join("pick.script");
    let outcome = op
        .apply(OperatorStep::ExportEpisode {
            format: "urscript".into(),
            path: path.to_string_lossy().into_owned(),
        })
        .unwrap();
    let StepOutcome::EpisodeExported { files } = outcome else {
        panic!("{outcome:?}")
    };
    assert_eq!(files.len(), 2, "{files:?}");
    let script = std::fs::read_to_string(&path).unwrap();
    assert!(script.starts_with("def ur3_pick_and_place():\n") && script.ends_with("\nend\n"));
    assert!(script.contains("servoj("));
    // The export validated on its own pipeline: nothing is on screen to confirm.
    assert_eq!(
        op.view().plan.name(),
        orcestra_operator::PlanStatus::None.name()
    );
    for (format, kind) in [("krl", "export"), ("gcode", "unknown_export_format")] {
        let e = op
            .apply(OperatorStep::ExportEpisode {
                format: format.into(),
                path: dir.join("y.src").to_string_lossy().into_owned(),
            })
            .unwrap_err();
        assert_eq!(e.kind(), kind, "{format}: {}", e.chain());
    }
    assert!(!dir.join("y.src").exists());
    let _ = std::fs::remove_dir_all(&dir);
}
