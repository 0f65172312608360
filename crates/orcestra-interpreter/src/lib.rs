//! The embedded offline command interpreter: a text command plus a scene snapshot → the same
//! typed response `R = (I, {g_j}, P_AI, D)` a VLM returns (the seed's eq. 2), so the whole
//! language path runs on a laptop without a model server. Everything after `R` — grounding,
//! validation, preview, confirmation — is shared with the VLM path.
//!
//! The interpreter is deterministic: the same command and scene give byte-identical JSON
//! (only `diagnostics.timings_ms["interpreter"]` varies, and [`InterpreterOptions`] turns it
//! off). It never panics on input: empty, overlong, non-ASCII or nonsensical commands are
//! answered with [`InterpretError::NotUnderstood`] and a reason that says what to say instead.
//!
//! # Command grammar
//!
//! Case-insensitive ASCII words; punctuation and `then`, `and`, `and then`, `after that`,
//! `next`, `finally` separate clauses of a sequence. Each clause is
//! `[robot] VERB [object or robot/hand] (PREPOSITION phrase)*`; a clause without a verb
//! (`then to the black box`) continues the previous one.
//!
//! | family    | verbs                                         | example |
//! |-----------|-----------------------------------------------|---------|
//! | move to   | move, go, bring, approach, reach, point, hover | "move the gripper to the orange cube, then to the black box" |
//! | relocate  | put, place, carry, transfer, move/bring X to Y | "move the orange cube from table a to table b", "put the red ball on the other table" |
//! | pick up   | pick up, grab, grasp, lift X                   | "pick up the cube and put it on table b" |
//! | drive to  | drive, navigate, roll, park (or move + a base) | "drive the scout to the box" |
//! | reach     | raise, lift, extend (+ hand), move + humanoid  | "raise the G1's left hand to the bottle" |
//! | contact   | push, hit, touch, knock, tap, press, …         | "touch the red ball" (sets `contact_allowed`) |
//!
//! Robots are named by id (`ur3`, `kr600`, `scout`, `g1`), by catalogue name (`kuka`, `the ur`,
//! `agilex`, `unitree`), or by body (`the gripper`, `the arm`, `the big arm`, `the mobile
//! base`, `the humanoid`); otherwise the verb decides the body and the robot of that body
//! nearest the referenced objects is chosen (for arms: the one whose farthest target lies
//! least beyond its reach). Objects are matched by label, alias, colour and size (see
//! *Scoring*); tables by id (`table a`, `side table`) or as `the other table` / `one table`.
//! A pronoun (`it`) refers to the last object mentioned; "pick up X and put it on Y" is one
//! relocation; `it` with nothing mentioned before is the object a robot holds (scene
//! `holding`: "put it down on table b"). Destinations are tables, objects (`on`, `in`,
//! `into`, `onto`) and spatial relations to an object: `left of`, `to the right of`,
//! `in front of`, `behind`, `next to`/`beside`/`by`, and a distance `N cm|mm|m from X`
//! (`10 cm`, `0.1 m`, `100 mm`, `five centimetres`; a clear gap up to
//! [`MAX_RELATION_GAP_M`]). Not understood: other numbers and metric offsets ("5 cm up"),
//! verbs no robot here can do ("fly"), and two robots in one command.
//!
//! # Gripper actions
//!
//! An arm with a tool (scene `tool`) says *what* and *where*, and the pipeline plans the
//! grasp pose, approach, lift and placement: a relocation is exactly
//! `[{object, grasp}, {destination, release}]` without offsets, "pick up X" is
//! `[{X, grasp}]`, and placing what the arm holds is `[{destination, release}]` (intents
//! `relocate`, `pick`, `place`). The destination is a `surface` (the table chosen as for
//! the tool-less path) or a `relation` with the reference object's label (which also gets
//! a grounding when in view). Relations are read from the operator's view when the scene
//! has a camera, else in the robot's base frame, and the diagnostics say which. For
//! relocations, robots with a tool that reach the object and the destination are preferred.
//! An arm without a tool keeps the path below (its diagnostics say the object stays where
//! it is); it cannot place what it holds, nor relations other than `on`/`next to`.
//!
//! # Waypoints
//!
//! See the constants: move-to hovers [`APPROACH_OFFSET`] above each grasp point; relocation
//! is pre-grasp ([`PRE_GRASP_OFFSET`]), grasp point, lift ([`LIFT_OFFSET`]), a metric point
//! above the place point and the place point — over the free spot of the destination table
//! nearest the arm that it comfortably reaches, at the height where the object clears the
//! top by [`PLACE_CLEARANCE`]; drive-to is a floor point on the line to the target,
//! stopping the base's half length plus [`DRIVE_STAND_OFF`] short; a humanoid reach hovers
//! [`REACH_OFFSET`] above. Waypoints name groundings (`g1`, `g2`, …, one per object) for
//! objects that project into the camera view (their 8 box corners → a 0–1000 bbox), and the
//! object's label otherwise (no grounding, said in the diagnostics). Free spots keep
//! [`PLACE_MARGIN_M`] from table edges, objects and robot bases, on a [`PLACE_GRID_M`] grid.
//!
//! # Scoring
//!
//! A phrase and every name of an object (its label and each alias) are reduced to *terms*:
//! colour words (canonical: `gray` → `grey`), size words (`small`/`large` classes) and nouns
//! (singular, synonyms folded: `blocks` → `cube`, `sphere` → `ball`, `mug` → `cup`).
//! Determiners, adverbs and filler words are ignored.
//!
//! The *text score* `q` of an object is the best score over its names:
//!
//! * the phrase's terms equal the name's terms: **0.95** for the label, **0.85** for an
//!   alias ([`LABEL_SCORE`], [`ALIAS_SCORE`]);
//! * otherwise the phrase must share at least one noun with the name, and starting from the
//!   label/alias base score: **−0.15** per name term the phrase lacks
//!   ([`MISSING_TERM_PENALTY`]), **−0.30** per phrase noun the name lacks
//!   ([`EXTRA_NOUN_PENALTY`]); a colour or size word the name lacks but the object fits
//!   costs **−0.05** ([`ATTRIBUTE_PENALTY`]: "blue bottle" → the water bottle, 0.80); a size
//!   word that neither fits nor contradicts costs **−0.20**; a colour or size the object
//!   contradicts multiplies the score by **0.3** ([`CONFLICT_FACTOR`]);
//! * a phrase without nouns (`the object`, `the orange one`) scores **0.90** for every object
//!   ([`WILDCARD_SCORE`]), with the same attribute rules.
//!
//! Colours fit when the object's colour name is the word, or when the reference colour
//! nearest the object's sRGB is. Sizes are relative: among the objects the nouns match,
//! `small` fits the smallest (largest bounding-box side) and contradicts the largest, and
//! vice versa for `large`; with one candidate, absolute thresholds apply (small ≤ 0.2 m,
//! large ≥ 0.3 m).
//!
//! Objects below [`MATCH_THRESHOLD`] (0.4) do not match at all. The chosen object maximises
//! `q + 0.2·p` ([`CONTEXT_WEIGHT`]), where `p ∈ [0, 1]` is a context prior from the target
//! robot: `1/(1+ρ²)` with `ρ` = distance from the shoulder / reach for arms and humanoids;
//! `0.5·[stands on the floor] + 0.5/(1+d)`, `d` the floor distance in m, for a mobile base;
//! 0 for an object already on a relocation's destination table. The confidence is
//!
//! * `κ = q` when no other object scores within 0.1 of `q` ([`RIVAL_WINDOW`]);
//! * `κ = 0.8·q` when rivals exist but the context prior separates the winner by at least
//!   0.05 in `q + 0.2·p` ([`CONTEXT_MARGIN`]; "drive the scout to the box" → the cardboard
//!   box on the floor, κ 0.68);
//! * `κ = 0.5·q` otherwise — an unresolved ambiguity, always ≤ 0.5, so validation at τ = 0.5
//!   rejects it ("move the gripper to the cube" with an orange and a green cube).
//!
//! κ is rounded to 0.001. An ambiguous reference (κ < 0.5) to an object outside the camera
//! view has no grounding to carry its κ to validation, so it is refused as not understood.

mod benchmark;
mod commands;
mod geometry;
mod lexicon;
mod objects;
mod parse;
mod references;
mod robots;
mod specs;
mod verbs;

use std::time::Instant;

use orcestra_plan::{Diagnostics, IntentAction, ResponseSource, Scene, VlmResponse};
use tracing::{debug, info};

pub use benchmark::benchmark_commands;
pub use commands::{
    APPROACH_OFFSET, DRIVE_STAND_OFF, LIFT_OFFSET, MAX_RELATION_GAP_M, PLACE_CLEARANCE,
    PRE_GRASP_OFFSET, REACH_OFFSET, SURFACE_HOVER,
};
pub use geometry::{PLACE_GRID_M, PLACE_MARGIN_M};
pub use lexicon::MAX_COMMAND_CHARS;
pub use objects::{
    ALIAS_SCORE, AMBIGUOUS_FACTOR, ATTRIBUTE_PENALTY, CONFLICT_FACTOR, CONTEXT_MARGIN,
    CONTEXT_WEIGHT, EXTRA_NOUN_PENALTY, LABEL_SCORE, MATCH_THRESHOLD, MISSING_TERM_PENALTY,
    RESOLVED_FACTOR, RIVAL_WINDOW, SIZE_NEUTRAL_PENALTY, WILDCARD_SCORE,
};

/// `diagnostics.model` of every response the interpreter writes.
pub const MODEL_NAME: &str = "orcestra-interpreter";

/// How many characters of the command an error repeats.
const ERROR_ECHO_CHARS: usize = 120;

/// Why a command could not be turned into a response.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum InterpretError {
    /// The command is not understood, or asks for something the scene cannot answer (an
    /// unknown object, a robot that is not placed). The reason says what was wrong and, where
    /// it helps, what the scene offers.
    #[error("not understood: {reason} (command: \"{command}\")")]
    NotUnderstood {
        /// The command (its first 120 characters).
        command: String,
        /// What was wrong.
        reason: String,
    },
    /// The scene holds unusable numbers (NaN or infinite coordinates, non-positive sizes).
    #[error("unusable scene: {reason}")]
    InvalidScene {
        /// Which field.
        reason: String,
    },
}

/// Options of [`interpret_with`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct InterpreterOptions {
    /// Record the interpreter's run time in `diagnostics.timings_ms["interpreter"]`. Off,
    /// the response is a pure function of command and scene (for tests and golden files).
    pub record_timing: bool,
}

impl Default for InterpreterOptions {
    fn default() -> Self {
        InterpreterOptions {
            record_timing: true,
        }
    }
}

/// One object the command refers to, as the interpreter resolved it — also for objects
/// that are out of the camera view and so have no grounding (drive targets, far objects).
#[derive(Debug, Clone, PartialEq)]
pub struct Reference {
    /// The words that named it (`bottle of milk`, `object`).
    pub phrase: String,
    /// The object's label.
    pub label: String,
    /// `κ` of the match (the lowest when it was named more than once).
    pub confidence: f64,
    /// Id of its grounding in the response, when it projects into the camera view.
    pub grounding: Option<String>,
    /// Labels of other objects that answered almost as well (the rivals of the scoring).
    pub alternatives: Vec<String>,
}

/// A response together with the interpreter's object references, for tools that need to
/// know which object each phrase meant (the grounding benchmark).
#[derive(Debug, Clone, PartialEq)]
pub struct Interpretation {
    /// `R`, exactly as [`interpret_with`] returns it.
    pub response: VlmResponse,
    /// Every referenced object in order of first mention (one per object).
    pub references: Vec<Reference>,
}

/// Interprets a command against a scene, recording the run time. See [`interpret_with`].
pub fn interpret(command: &str, scene: &Scene) -> Result<VlmResponse, InterpretError> {
    interpret_with(command, scene, &InterpreterOptions::default())
}

/// Interprets a command against a scene: the offline stand-in for the VLM.
///
/// Returns the response `R` with source [`ResponseSource::EmbeddedInterpreter`], or
/// [`InterpretError::NotUnderstood`] with a reason. A well-formed but infeasible request
/// (a target out of reach, an ambiguous reference) still yields an `R`: validation rejects
/// it with its own reason (low κ, out of reach), which is where the operator sees it.
pub fn interpret_with(
    command: &str,
    scene: &Scene,
    options: &InterpreterOptions,
) -> Result<VlmResponse, InterpretError> {
    interpret_detailed(command, scene, options).map(|i| i.response)
}

/// As [`interpret_with`], also returning which object each phrase was resolved to.
pub fn interpret_detailed(
    command: &str,
    scene: &Scene,
    options: &InterpreterOptions,
) -> Result<Interpretation, InterpretError> {
    let start = Instant::now();
    let not_understood = |reason: String| {
        let mut echo: String = command.chars().take(ERROR_ECHO_CHARS).collect();
        if command.chars().count() > ERROR_ECHO_CHARS {
            echo.push('…');
        }
        debug!(%reason, "command not understood");
        InterpretError::NotUnderstood {
            command: echo,
            reason,
        }
    };
    if let Err(e) = scene.check() {
        return Err(InterpretError::InvalidScene {
            reason: e.to_string(),
        });
    }
    let length = command.chars().count();
    if length > MAX_COMMAND_CHARS {
        return Err(not_understood(format!(
            "the command is {length} characters long; at most {MAX_COMMAND_CHARS} are read"
        )));
    }
    let vocab = parse::Vocab::new(scene);
    let clauses = parse::parse_command(command, &vocab);
    if clauses.is_empty() {
        return Err(not_understood(
            "the command is empty; try e.g. 'move the gripper to the orange cube'".to_owned(),
        ));
    }
    debug!(clauses = clauses.len(), "parsed");
    let cmd = specs::command(&clauses).map_err(&not_understood)?;
    let built = commands::build(scene, &cmd).map_err(&not_understood)?;
    let finite = built.plan.waypoints.iter().all(|w| {
        let metric = match &w.target {
            orcestra_plan::WaypointTarget::Metric(p) => p.iter().all(|v| v.is_finite()),
            _ => true,
        };
        metric && w.offset.is_none_or(|o| o.iter().all(|v| v.is_finite()))
    }) && built.groundings.iter().all(|g| g.confidence.is_finite());
    if !finite {
        return Err(InterpretError::InvalidScene {
            reason: "the scene's geometry gives non-finite waypoints".to_owned(),
        });
    }
    let mut text = vec![format!(
        "embedded interpreter: {} step(s), {}",
        cmd.specs.len(),
        match built.intent.action {
            IntentAction::MoveTo => "move to",
            IntentAction::Relocate => "relocate",
            IntentAction::Pick => "pick",
            IntentAction::Place => "place",
            IntentAction::DriveTo => "drive to",
            IntentAction::Reach => "reach",
            IntentAction::Unknown => "unknown",
        }
    )];
    text.extend(built.notes);
    let mut diagnostics = Diagnostics {
        text: text.join("\n"),
        model: MODEL_NAME.to_owned(),
        source: ResponseSource::EmbeddedInterpreter,
        transcript: None,
        timings_ms: Default::default(),
    };
    if options.record_timing {
        diagnostics.timings_ms.insert(
            "interpreter".to_owned(),
            start.elapsed().as_secs_f64() * 1000.0,
        );
    }
    info!(
        summary = %built.intent.summary,
        groundings = built.groundings.len(),
        waypoints = built.plan.waypoints.len(),
        "command interpreted"
    );
    Ok(Interpretation {
        response: VlmResponse {
            schema_version: VlmResponse::SCHEMA_VERSION,
            intent: built.intent,
            groundings: built.groundings,
            plan: built.plan,
            diagnostics,
        },
        references: built.references,
    })
}
