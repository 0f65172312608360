//! The embedded interpreter's rows of the grounding benchmark.

use std::time::Instant;

use anyhow::{Context, Result};
use orcestra_grounding::{
    ColliderTag, Hit, PointPolicy, SceneColliders, ground_grounding, ground_label,
};
use orcestra_interpreter::{InterpreterOptions, benchmark_commands, interpret_detailed};
use orcestra_plan::Scene;
use serde::Serialize;

use super::scenes::{CATEGORIES, category_name};
use super::{median, sorted};

/// The interpreter's rows, per Table-1 category.
#[derive(Debug, Serialize)]
pub(super) struct InterpreterRow {
    pub(super) category: &'static str,
    /// Commands of `orcestra_interpreter::benchmark_commands` in this category.
    pub(super) commands: usize,
    /// Answered with a response `R` (not "not understood").
    pub(super) understood: usize,
    /// Its first referenced object is the expected one, at κ ≥ 0.5.
    pub(super) right_object: usize,
    /// That object's grounding (or, out of the camera view, its label) grounds onto it.
    pub(super) grounded_on_object: usize,
    /// Expected objects outside the default camera's view (grounded by label only).
    pub(super) out_of_view: usize,
}

/// The interpreter part of the report.
#[derive(Debug, Serialize)]
pub(super) struct InterpreterReport {
    pub(super) rows: Vec<InterpreterRow>,
    /// Command → `R` → colliders of the default scene → every grounding grounded: median
    /// over commands of each command's median over repeats, ms. Validation and preview are
    /// the pipeline's and not included here.
    pub(super) command_to_grounded_median_ms: f64,
    /// The slowest command's median, ms.
    pub(super) command_to_grounded_max_ms: f64,
}

/// INTERPRETER ROWS: `orcestra_interpreter::benchmark_commands()` (20 commands per
/// category, valid on the default scene) run through the interpreter, their first
/// referenced object grounded through the default camera, and the time from command to
/// grounded targets. `None` (with a note) when the default scene has no camera.
pub(super) fn interpreter_rows(scene: &Scene) -> Result<Option<InterpreterReport>> {
    let Some(camera) = scene.camera.clone() else {
        return Ok(None);
    };
    let options = InterpreterOptions {
        record_timing: false,
    };
    let colliders = SceneColliders::from_scene(scene)?;
    let mut rows: Vec<InterpreterRow> = CATEGORIES
        .iter()
        .map(|c| InterpreterRow {
            category: category_name(*c),
            commands: 0,
            understood: 0,
            right_object: 0,
            grounded_on_object: 0,
            out_of_view: 0,
        })
        .collect();
    let mut per_command_ms = Vec::new();
    for (category, command, expected) in benchmark_commands() {
        let ci = CATEGORIES
            .iter()
            .position(|c| *c == category)
            .context("known category")?;
        let row = &mut rows[ci];
        row.commands += 1;
        let Ok(interpretation) = interpret_detailed(command, scene, &options) else {
            continue;
        };
        row.understood += 1;
        let Some(first) = interpretation.references.first() else {
            continue;
        };
        if first.label != expected || first.confidence < 0.5 {
            continue;
        }
        row.right_object += 1;
        let grounding = first
            .grounding
            .as_ref()
            .and_then(|id| interpretation.response.grounding(id));
        let on_object = match grounding {
            Some(g) => ground_grounding(scene, &colliders, &camera, g, PointPolicy::Grasp)
                .is_ok_and(|t| match &t.hit {
                    Hit::Collider(ColliderTag::Object { label }) | Hit::KnownObject { label } => {
                        label == expected
                    }
                    _ => false,
                }),
            None => {
                row.out_of_view += 1;
                ground_label(scene, &first.label).is_some()
            }
        };
        row.grounded_on_object += usize::from(on_object);
        // Timing: the whole path from text to grounded targets, colliders built afresh.
        let mut times = Vec::with_capacity(20);
        for _ in 0..20 {
            let start = Instant::now();
            let response = interpret_detailed(command, scene, &options)?.response;
            let colliders = SceneColliders::from_scene(scene)?;
            for g in &response.groundings {
                std::hint::black_box(
                    ground_grounding(scene, &colliders, &camera, g, PointPolicy::Grasp).ok(),
                );
            }
            times.push(start.elapsed().as_secs_f64() * 1e3);
        }
        per_command_ms.push(median(&sorted(times)));
    }
    let per_command_ms = sorted(per_command_ms);
    Ok(Some(InterpreterReport {
        rows,
        command_to_grounded_median_ms: median(&per_command_ms),
        command_to_grounded_max_ms: per_command_ms.last().copied().unwrap_or(f64::NAN),
    }))
}
