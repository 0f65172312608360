//! The physical column of the grounding benchmark: relocation commands on
//! `orcestra_plan::pick_place_scene()`, each run through the real path — the embedded
//! interpreter (`Pipeline::propose_command`) → `validate` → `confirm` → `execute` on a fresh
//! physics twin of the pipeline's scene — and graded by what the twin did to the object.
//!
//! Per command: `grounded` (the grasp waypoint's grounding named the commanded object and
//! validation's `grounded_τ` passed), `grasped` (the twin's report has a grasp record of it),
//! `carried` (that grasp was released and slipped ≤ [`MAX_SLIP_M`]), `placed` (its final
//! position lies within [`PLACEMENT_TOLERANCE_M`] of the preview's planned rest position).
//! Commands the UR3 cannot do (objects wider than its 85 mm stroke or too heavy) are
//! expected to be refused by name: they count as `refused`, with their reasons, and as not
//! grasped — a refusal is the system working, not a failure of it.

use anyhow::{Context, Result};
use orcestra_physics::TwinWorld;
use orcestra_pipeline::{Execution, Pipeline, PipelineOptions, Preview, Validation};
use orcestra_plan::{Condition, ObjectCategory, RejectionReason, Scene, pick_place_scene};
use serde::Serialize;

use super::scenes::{CATEGORIES, category_name};
use super::{median, sorted};

/// Largest slip of a carried object in the gripper (or on the plate), m.
pub(super) const MAX_SLIP_M: f64 = 0.005;
/// Largest distance of the object's rest position from the planned one, m.
pub(super) const PLACEMENT_TOLERANCE_M: f64 = 0.02;

/// One relocation command of the physical benchmark.
#[derive(Debug, Clone, Copy)]
pub(super) struct PhysicalCommand {
    /// The operator's words.
    pub(super) command: &'static str,
    /// The object the command moves (its scene label).
    pub(super) object: &'static str,
    /// The robot expected to move it.
    pub(super) robot: &'static str,
    /// Its Table-1 category.
    pub(super) category: ObjectCategory,
    /// The robot cannot take the object: validation must refuse it by name.
    pub(super) refusal_expected: bool,
}

const fn cmd(
    command: &'static str,
    object: &'static str,
    robot: &'static str,
    category: ObjectCategory,
) -> PhysicalCommand {
    PhysicalCommand {
        command,
        object,
        robot,
        category,
        refusal_expected: false,
    }
}

/// A command the robot cannot do (the object too wide or too heavy for its tool).
const fn refused(
    command: &'static str,
    object: &'static str,
    robot: &'static str,
    category: ObjectCategory,
) -> PhysicalCommand {
    PhysicalCommand {
        refusal_expected: true,
        ..cmd(command, object, robot, category)
    }
}

use ObjectCategory::{Everyday, Large, SimpleGeometric, Unconventional};

/// The commands: every category several times, to the other table, onto an object and
/// beside one; the large boxes the UR3 cannot take are there to be refused by name.
pub(super) const PHYSICAL_COMMANDS: &[PhysicalCommand] = &[
    cmd(
        "move the orange cube to table b",
        "orange cube",
        "ur3",
        SimpleGeometric,
    ),
    cmd(
        "put the orange cube on the black box",
        "orange cube",
        "ur3",
        SimpleGeometric,
    ),
    cmd(
        "move the green cube to table a",
        "green cube",
        "ur3",
        SimpleGeometric,
    ),
    cmd(
        "put the green cube on the black box",
        "green cube",
        "ur3",
        SimpleGeometric,
    ),
    cmd(
        "move the red ball to table b",
        "red ball",
        "ur3",
        SimpleGeometric,
    ),
    cmd(
        "put the red ball left of the bottle of milk",
        "red ball",
        "ur3",
        SimpleGeometric,
    ),
    cmd(
        "move the bottle of milk to the other table",
        "bottle of milk",
        "ur3",
        Everyday,
    ),
    cmd(
        "put the bottle of milk next to the red ball",
        "bottle of milk",
        "ur3",
        Everyday,
    ),
    cmd("move the blue cup to table b", "blue cup", "ur3", Everyday),
    cmd(
        "put the blue cup next to the orange cube",
        "blue cup",
        "ur3",
        Everyday,
    ),
    cmd(
        "move the hammer to table b",
        "hammer",
        "ur3",
        Unconventional,
    ),
    cmd(
        "move the screwdriver to table a",
        "screwdriver",
        "ur3",
        Unconventional,
    ),
    cmd(
        "put the screwdriver left of the green cube",
        "screwdriver",
        "ur3",
        Unconventional,
    ),
    cmd(
        "put the screwdriver next to the yellow box",
        "screwdriver",
        "ur3",
        Unconventional,
    ),
    cmd(
        "move the blue crate to stand b",
        "blue crate",
        "kr600",
        Large,
    ),
    cmd(
        "move the plastic crate to stand b",
        "blue crate",
        "kr600",
        Large,
    ),
    refused("move the black box to table b", "black box", "ur3", Large),
    refused("move the yellow box to table a", "yellow box", "ur3", Large),
    refused(
        "put the yellow box on the black box",
        "yellow box",
        "ur3",
        Large,
    ),
];

/// One command's outcome.
#[derive(Debug, Clone, Serialize)]
pub(super) struct PhysicalRow {
    pub(super) command: &'static str,
    pub(super) category: &'static str,
    pub(super) object: &'static str,
    /// The robot the plan moves (the interpreter's choice), or the expected one when the
    /// command was not understood.
    pub(super) robot: String,
    pub(super) grounded: bool,
    pub(super) grasped: bool,
    pub(super) carried: bool,
    pub(super) placed: bool,
    /// Distance of the object's rest position from the planned one, mm.
    pub(super) placement_error_mm: Option<f64>,
    /// The grasp's largest slip, mm.
    pub(super) slip_mm: Option<f64>,
    /// Why validation refused the plan (or the interpreter did not understand it, or the
    /// twin aborted it); `None` when it ran to completion.
    pub(super) rejection: Option<String>,
    /// Validation refused the plan (by reason).
    pub(super) refused: bool,
    /// The command asks for what the robot cannot do: a refusal by name is the right answer.
    pub(super) refusal_expected: bool,
    /// Validation's typed reasons (`skipped` ones left out), for the tests.
    #[serde(skip)]
    pub(super) reasons: Vec<RejectionReason>,
}

/// One category's counts.
#[derive(Debug, Clone, Serialize)]
pub(super) struct PhysicalCategory {
    pub(super) category: &'static str,
    pub(super) trials: usize,
    pub(super) grounded: usize,
    pub(super) grasped: usize,
    pub(super) carried: usize,
    pub(super) placed: usize,
    /// Refused by validation, with their reasons (counted as not grasped).
    pub(super) refused: usize,
    /// Refused where a refusal was expected (objects the robot's tool cannot take).
    pub(super) refused_as_expected: usize,
    /// The reasons of the refusals, one entry per refused command (`object: reasons`).
    pub(super) refusal_reasons: Vec<String>,
    pub(super) median_placement_error_mm: f64,
    pub(super) max_placement_error_mm: f64,
    pub(super) max_slip_mm: f64,
}

/// The physical part of the grounding report.
#[derive(Debug, Clone, Serialize)]
pub(super) struct PhysicalReport {
    pub(super) categories: Vec<PhysicalCategory>,
    pub(super) rows: Vec<PhysicalRow>,
    /// Wall time of the whole physical part (every command, physics included), s.
    pub(super) wall_s: f64,
}

fn distance(a: [f64; 3], b: [f64; 3]) -> f64 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
}

/// Whether `reason` refuses the grasp or the placement (the object was found).
fn is_grasp_refusal(reason: &RejectionReason) -> bool {
    matches!(
        reason,
        RejectionReason::NoGripper { .. }
            | RejectionReason::ObjectTooWide { .. }
            | RejectionReason::ObjectTooHeavy { .. }
            | RejectionReason::NoGrasp { .. }
            | RejectionReason::GripperSequence { .. }
            | RejectionReason::PlacementUnsupported { .. }
            | RejectionReason::PlacementBlocked { .. }
    )
}

/// The reasons of a refusal, joined.
fn reasons_text<'a>(reasons: impl Iterator<Item = &'a RejectionReason>) -> String {
    reasons
        .map(|r| r.to_string())
        .collect::<Vec<_>>()
        .join("; ")
}

/// Runs one command on a fresh pipeline of `scene` and a fresh twin of it.
pub(super) fn run_command(scene: &Scene, c: &PhysicalCommand) -> Result<PhysicalRow> {
    let mut row = PhysicalRow {
        command: c.command,
        category: category_name(c.category),
        object: c.object,
        robot: c.robot.to_owned(),
        grounded: false,
        grasped: false,
        carried: false,
        placed: false,
        placement_error_mm: None,
        slip_mm: None,
        rejection: None,
        refused: false,
        refusal_expected: c.refusal_expected,
        reasons: Vec::new(),
    };
    let mut pipeline =
        Pipeline::new(scene.clone(), PipelineOptions::default()).context("pipeline session")?;
    let proposal = match pipeline.propose_command(c.command) {
        Ok((_, proposal)) => proposal,
        Err(e) => {
            row.rejection = Some(format!("not understood: {e}"));
            return Ok(row);
        }
    };
    row.robot = proposal.plan().robot_id.clone();
    // The grasp waypoint's grounding names the object (the first waypoint with a label).
    let names_object = proposal.language().is_some_and(|l| {
        l.waypoint_grounding
            .iter()
            .find(|w| w.label.is_some())
            .is_some_and(|w| w.label.as_deref() == Some(c.object) && w.problem.is_none())
    });
    let validation = pipeline.validate(proposal);
    // A grasp refused at its release waypoint (too wide, too heavy) is reported under
    // `grounded_τ` too; that is the gripper's refusal, not a failure to find the object.
    let grounded_passed = validation
        .report()
        .condition(Condition::Grounded)
        .is_some_and(|r| r.passed || r.reasons.iter().all(is_grasp_refusal));
    row.grounded = names_object && grounded_passed;
    let validated = match validation {
        Validation::Valid(v) => v,
        Validation::Invalid(rejected) => {
            row.refused = true;
            row.reasons = rejected
                .report()
                .reasons()
                .filter(|r| !matches!(r, RejectionReason::Skipped { .. }))
                .cloned()
                .collect();
            row.rejection = Some(reasons_text(row.reasons.iter()));
            return Ok(row);
        }
    };
    let planned = match validated.preview() {
        Preview::Arm { grasps, .. } => grasps
            .iter()
            .find(|g| g.object == c.object)
            .and_then(|g| g.planned_position),
        _ => None,
    };
    let confirmed = pipeline.confirm(validated);
    let mut twin = TwinWorld::from_scene(pipeline.scene()).context("twin of the scene")?;
    let execution = pipeline
        .execute(confirmed, &mut twin)
        .with_context(|| format!("executing \"{}\"", c.command))?;
    let report = match &execution {
        Execution::Done(report) => report,
        Execution::Aborted(report) => {
            row.rejection = Some(format!("aborted on the twin: {:?}", report.outcome));
            report
        }
    };
    if let Some(grasp) = report.grasps.iter().find(|g| g.object == c.object) {
        row.grasped = true;
        row.slip_mm = Some(grasp.max_slip_m * 1e3);
        row.carried = grasp.released_at_s.is_some() && grasp.max_slip_m <= MAX_SLIP_M;
    }
    let final_position = report
        .objects_moved
        .iter()
        .find(|m| m.label == c.object)
        .map(|m| m.final_position);
    if let (Some(planned), Some(final_position)) = (planned, final_position) {
        let error_m = distance(planned, final_position);
        row.placement_error_mm = Some(error_m * 1e3);
        row.placed = row.carried && error_m <= PLACEMENT_TOLERANCE_M;
    }
    Ok(row)
}

/// Tallies rows into one entry per category, in Table-1 order.
pub(super) fn categories_of(rows: &[PhysicalRow]) -> Vec<PhysicalCategory> {
    CATEGORIES
        .iter()
        .map(|c| {
            let name = category_name(*c);
            let mine: Vec<&PhysicalRow> = rows.iter().filter(|r| r.category == name).collect();
            let count = |f: fn(&PhysicalRow) -> bool| mine.iter().filter(|r| f(r)).count();
            let errors = sorted(mine.iter().filter_map(|r| r.placement_error_mm).collect());
            let max_slip_mm = mine
                .iter()
                .filter_map(|r| r.slip_mm)
                .fold(f64::NAN, f64::max);
            PhysicalCategory {
                category: name,
                trials: mine.len(),
                grounded: count(|r| r.grounded),
                grasped: count(|r| r.grasped),
                carried: count(|r| r.carried),
                placed: count(|r| r.placed),
                refused: count(|r| r.refused),
                refused_as_expected: count(|r| r.refused && r.refusal_expected),
                refusal_reasons: mine
                    .iter()
                    .filter(|r| r.refused)
                    .filter_map(|r| r.rejection.as_ref().map(|x| format!("{}: {x}", r.object)))
                    .collect(),
                median_placement_error_mm: median(&errors),
                max_placement_error_mm: errors.last().copied().unwrap_or(f64::NAN),
                max_slip_mm,
            }
        })
        .collect()
}

/// Runs `commands` on the pick-and-place scene and tallies them.
pub(super) fn physical_report(commands: &[PhysicalCommand]) -> Result<PhysicalReport> {
    let start = std::time::Instant::now();
    let scene = pick_place_scene();
    let rows = commands
        .iter()
        .map(|c| run_command(&scene, c))
        .collect::<Result<Vec<_>>>()?;
    Ok(PhysicalReport {
        categories: categories_of(&rows),
        rows,
        wall_s: start.elapsed().as_secs_f64(),
    })
}

/// Prints the physical columns beside the Table-1 layout (category, example), then the rows.
pub(super) fn print_table(report: &PhysicalReport) {
    println!(
        "Physical: relocation commands on the pick-and-place scene, interpreter → validate → \
         execute on the twin; placed = within {:.0} mm of the planned rest, carried = released \
         with slip ≤ {:.0} mm ({:.1} s)",
        PLACEMENT_TOLERANCE_M * 1e3,
        MAX_SLIP_M * 1e3,
        report.wall_s
    );
    println!(
        "{:<17} {:<31} {:>6} {:>8} {:>7} {:>7} {:>6} {:>12} {:>8} {:>8} {:>8}",
        "Object category",
        "Example",
        "trials",
        "grounded",
        "grasped",
        "carried",
        "placed",
        "refused(exp)",
        "med mm",
        "max mm",
        "slip mm"
    );
    for (c, r) in CATEGORIES.iter().zip(&report.categories) {
        println!(
            "{:<17} {:<31} {:>6} {:>8} {:>7} {:>7} {:>6} {:>12} {:>8.1} {:>8.1} {:>8.2}",
            r.category,
            super::scenes::category_examples(*c),
            r.trials,
            r.grounded,
            r.grasped,
            r.carried,
            r.placed,
            format!("{} ({})", r.refused, r.refused_as_expected),
            r.median_placement_error_mm,
            r.max_placement_error_mm,
            r.max_slip_mm
        );
    }
    println!(
        "  {:<46} {:<6} {:>8} {:>7} {:>7} {:>6} {:>7} {:>7}  refusal",
        "command", "robot", "grounded", "grasped", "carried", "placed", "err mm", "slip mm"
    );
    for r in &report.rows {
        let mark = |b: bool| if b { "y" } else { "-" };
        println!(
            "  {:<46} {:<6} {:>8} {:>7} {:>7} {:>6} {:>7} {:>7}  {}",
            r.command,
            r.robot,
            mark(r.grounded),
            mark(r.grasped),
            mark(r.carried),
            mark(r.placed),
            r.placement_error_mm
                .map_or_else(|| "–".to_owned(), |e| format!("{e:.1}")),
            r.slip_mm
                .map_or_else(|| "–".to_owned(), |e| format!("{e:.2}")),
            r.rejection.as_deref().unwrap_or("")
        );
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn command(text: &str) -> PhysicalCommand {
        *PHYSICAL_COMMANDS
            .iter()
            .find(|c| c.command == text)
            .expect("a benchmark command")
    }

    /// The orange cube goes to table b through the real path and rests where planned; the
    /// black box is refused by name (too wide for the 85 mm stroke) and counted as refused,
    /// not grasped.
    #[test]
    fn a_cube_is_placed_and_the_black_box_is_refused_by_name() {
        let report = physical_report(&[
            command("move the orange cube to table b"),
            command("move the black box to table b"),
        ])
        .unwrap();
        let cube = &report.rows[0];
        assert_eq!(cube.robot, "ur3");
        assert!(
            cube.grounded && cube.grasped && cube.carried && cube.placed,
            "{cube:?}"
        );
        assert!(cube.rejection.is_none(), "{cube:?}");
        let error_mm = cube.placement_error_mm.unwrap();
        assert!((0.0..20.0).contains(&error_mm), "{error_mm} mm");
        assert!(cube.slip_mm.unwrap() <= 5.0, "{cube:?}");
        let black_box = &report.rows[1];
        assert!(
            black_box.refused && black_box.refusal_expected,
            "{black_box:?}"
        );
        assert!(black_box.grounded, "the box was found: {black_box:?}");
        assert!(!black_box.grasped && !black_box.carried && !black_box.placed);
        assert!(
            black_box.reasons.iter().any(|r| matches!(
                r,
                RejectionReason::ObjectTooWide { label, .. } if label == "black box"
            )),
            "{:?}",
            black_box.reasons
        );
        let by_name = |n: &str| report.categories.iter().find(|c| c.category == n).unwrap();
        let simple = by_name("simple_geometric");
        assert_eq!(
            (
                simple.trials,
                simple.grounded,
                simple.grasped,
                simple.carried,
                simple.placed
            ),
            (1, 1, 1, 1, 1)
        );
        assert_eq!(simple.refused, 0);
        let large = by_name("large");
        assert_eq!((large.trials, large.grounded, large.grasped), (1, 1, 0));
        assert_eq!((large.refused, large.refused_as_expected), (1, 1));
        assert_eq!(large.refusal_reasons.len(), 1);
        assert_eq!(by_name("everyday").trials, 0);
    }

    /// Every category has several commands, and every expected refusal is the UR3's.
    #[test]
    fn every_category_has_several_commands() {
        for category in CATEGORIES {
            let n = PHYSICAL_COMMANDS
                .iter()
                .filter(|c| c.category == category)
                .count();
            assert!(n >= 3, "{category:?}: {n} commands");
        }
        assert!(
            PHYSICAL_COMMANDS
                .iter()
                .filter(|c| c.refusal_expected)
                .all(|c| c.robot == "ur3" && c.category == Large)
        );
    }
}
