//! The pipeline session: one scene snapshot, the plans proposed against it, their
//! transitions, and execution on the physics twin.

use orcestra_grounding::PointPolicy;
use orcestra_physics::{ExecutionReport, TwinWorld};
use orcestra_plan::{Episode, MetricPlan, PlanMotion, Scene, VlmResponse, WorldTcpTarget};

use crate::PipelineError;
use crate::executor::{Executor, Motion, Observer};
use crate::feasible::arm_plan::PlanningOptions;
use crate::language::metric_plan_from_response;
use crate::lifecycle::{Confirmed, Proposal, Rejected, Validated, Validation, WaypointEdit};
use crate::log::{PlanId, SessionLog, Stage};
use crate::scene_model::SceneModel;
use crate::validate::validate_plan;

/// Settings of a pipeline session.
#[derive(Debug, Clone, PartialEq)]
pub struct PipelineOptions {
    /// τ of `grounded_τ`: the smallest grounding confidence accepted (default 0.5).
    pub tau: f64,
    /// How a bounding box becomes one image point (default: grasp policy).
    pub point_policy: PointPolicy,
    /// Playback rate ρ of language plans (default 0.5).
    pub playback_rate: f64,
    /// Joint-space planning: time budget and the tool's orientation freedom.
    pub planning: PlanningOptions,
}

impl Default for PipelineOptions {
    fn default() -> Self {
        Self {
            tau: 0.5,
            point_policy: PointPolicy::Grasp,
            playback_rate: 0.5,
            planning: PlanningOptions::default(),
        }
    }
}

/// How a confirmed plan ended on the twin.
#[derive(Debug, Clone)]
pub enum Execution {
    /// Ran to completion.
    Done(ExecutionReport),
    /// The twin stopped it; the report says why.
    Aborted(ExecutionReport),
}

impl Execution {
    /// The twin's report either way.
    pub fn report(&self) -> &ExecutionReport {
        match self {
            Execution::Done(r) | Execution::Aborted(r) => r,
        }
    }
}

/// Something that can be cancelled: every stage before execution.
pub trait Cancellable: sealed::Sealed {
    /// The plan's id.
    fn plan_id(&self) -> PlanId;
    /// The plan's robot.
    fn robot_id(&self) -> &str;
}

/// A stage whose waypoints can be edited (back to a proposal).
pub trait Editable: sealed::Sealed {
    /// Gives up the stage, keeping its proposal.
    fn into_proposal(self) -> Proposal;
}

mod sealed {
    pub trait Sealed {}
    impl Sealed for crate::Proposal {}
    impl Sealed for crate::Validated {}
    impl Sealed for crate::Rejected {}
    impl Sealed for crate::Confirmed {}
}

impl Cancellable for Proposal {
    fn plan_id(&self) -> PlanId {
        self.id
    }
    fn robot_id(&self) -> &str {
        &self.plan.robot_id
    }
}
impl Cancellable for Validated {
    fn plan_id(&self) -> PlanId {
        self.proposal.id
    }
    fn robot_id(&self) -> &str {
        &self.proposal.plan.robot_id
    }
}
impl Cancellable for Rejected {
    fn plan_id(&self) -> PlanId {
        self.proposal.id
    }
    fn robot_id(&self) -> &str {
        &self.proposal.plan.robot_id
    }
}
impl Cancellable for Confirmed {
    fn plan_id(&self) -> PlanId {
        self.validated.proposal.id
    }
    fn robot_id(&self) -> &str {
        &self.validated.proposal.plan.robot_id
    }
}
impl Editable for Validated {
    fn into_proposal(self) -> Proposal {
        self.proposal
    }
}
impl Editable for Rejected {
    fn into_proposal(self) -> Proposal {
        self.proposal
    }
}

/// An edit that does not fit the plan: the unchanged proposal comes back with the reason.
#[derive(Debug)]
pub struct EditRefused {
    /// The plan as it was (still to be validated).
    pub proposal: Proposal,
    /// Why the edit was refused.
    pub error: PipelineError,
}

/// A pipeline session over one scene snapshot.
#[derive(Debug)]
pub struct Pipeline {
    model: SceneModel,
    options: PipelineOptions,
    log: SessionLog,
    next_number: u64,
}

impl Pipeline {
    /// A session over `scene`: builds its colliders and loads its robots.
    pub fn new(scene: Scene, options: PipelineOptions) -> Result<Pipeline, PipelineError> {
        if !(options.tau.is_finite() && (0.0..=1.0).contains(&options.tau)) {
            return Err(PipelineError::InvalidOption(format!(
                "tau {} must lie in [0, 1]",
                options.tau
            )));
        }
        let rate = options.playback_rate;
        if !(rate > 0.0 && rate <= 1.0) {
            return Err(PipelineError::InvalidOption(format!(
                "playback rate {rate} must lie in (0, 1]"
            )));
        }
        options
            .planning
            .check()
            .map_err(|e| PipelineError::InvalidOption(e.to_string()))?;
        Ok(Pipeline {
            model: SceneModel::new(scene)?,
            options,
            log: SessionLog::default(),
            next_number: 0,
        })
    }

    /// The scene snapshot plans are checked against (mobile bases and humanoids standing on
    /// their support).
    pub fn scene(&self) -> &Scene {
        self.model.scene()
    }

    /// The scene with colliders and robot descriptions.
    pub fn scene_model(&self) -> &SceneModel {
        &self.model
    }

    /// The scene model, for in-place updates of the snapshot (jogs).
    pub(crate) fn model_mut(&mut self) -> &mut SceneModel {
        &mut self.model
    }

    /// The session's options.
    pub fn options(&self) -> &PipelineOptions {
        &self.options
    }

    /// The session log.
    pub fn log(&self) -> &SessionLog {
        &self.log
    }

    fn next_id(&mut self) -> PlanId {
        let id = PlanId {
            number: self.next_number,
            revision: 0,
        };
        self.next_number += 1;
        id
    }

    /// Proposes a manual (taught) plan.
    pub fn propose(&mut self, plan: MetricPlan) -> Proposal {
        let id = self.next_id();
        self.log.record(
            id,
            &plan.robot_id,
            Stage::Proposed,
            format!(
                "{:?} plan, {} waypoints",
                plan.source,
                plan.waypoint_count()
            ),
        );
        Proposal {
            id,
            plan,
            language: None,
            start_joints: None,
        }
    }

    /// Whether the scene's robot `robot_id` would collide in configuration `q` (a joint jog,
    /// checked before the twin is moved): the first collision as a reason, `None` when free.
    pub fn configuration_collision(
        &self,
        robot_id: &str,
        q: &[f64],
    ) -> Result<Option<orcestra_plan::RejectionReason>, PipelineError> {
        let robot = self
            .model
            .scene()
            .robot(robot_id)
            .ok_or_else(|| PipelineError::NotInScene(robot_id.to_owned()))?;
        crate::feasible::configuration_collision(&self.model, robot, q)
    }

    /// Proposes the replay of a saved episode on the scene's robot with the episode's id (or
    /// `robot_id`), relative to where that robot stands now ([`crate::plan_from_episode`]).
    pub fn propose_episode(
        &mut self,
        episode: &Episode,
        robot_id: Option<&str>,
    ) -> Result<Proposal, PipelineError> {
        let robot_id = robot_id.unwrap_or(&episode.robot_id);
        let robot = self
            .model
            .scene()
            .robot(robot_id)
            .ok_or_else(|| PipelineError::NotInScene(robot_id.to_owned()))?;
        let plan = crate::plan_from_episode(episode, robot)?;
        // An arm replays as recorded: first to q0, then the path from there (the same IK
        // branch as at record time), as `replay_in_scene` does on the twin.
        let start_joints = (robot.model.embodiment() == orcestra_plan::Embodiment::Manipulator
            && !episode.q0.is_empty())
        .then(|| episode.q0.clone());
        tracing::info!(episode = %episode.name, robot = %robot_id, "episode proposed for replay");
        let mut proposal = self.propose(plan);
        proposal.start_joints = start_joints;
        Ok(proposal)
    }

    /// The episode that a validated plan records when it is confirmed now: waypoints
    /// relative to its robot's current base pose, `q0` the robot's current joints, and what
    /// validation chose — the path kind driven, each arm target's tool orientation and IK
    /// branch — so a replay drives the same motion (`None`: robot not here).
    pub fn episode_of(&self, name: &str, validated: &Validated) -> Option<Episode> {
        let plan = validated.plan();
        let robot = self.model.scene().robot(&plan.robot_id)?;
        let q0 = self.model.current_joints(robot);
        let mut episode = crate::episode_from_plan(name, plan, robot, q0);
        crate::episodes::record_choices(&mut episode, validated.preview(), robot);
        Some(episode)
    }

    /// Proposes a language plan: grounds the response `R` into a metric plan.
    pub fn propose_response(&mut self, command: &str, response: &VlmResponse) -> Proposal {
        let (plan, evidence) = metric_plan_from_response(
            self.model.scene(),
            self.model.colliders(),
            command,
            response,
            self.options.point_policy,
            self.options.playback_rate,
        );
        let id = self.next_id();
        let grounded = evidence
            .waypoint_grounding
            .iter()
            .filter(|w| w.problem.is_none())
            .count();
        self.log.record(
            id,
            &plan.robot_id,
            Stage::Proposed,
            format!(
                "language plan \"{command}\" from {:?}: {} of {} waypoints grounded",
                response.diagnostics.source,
                grounded,
                evidence.waypoint_grounding.len()
            ),
        );
        Proposal {
            id,
            plan,
            language: Some(evidence),
            start_joints: None,
        }
    }

    /// Runs the embedded interpreter on `command` and proposes its response.
    pub fn propose_command(
        &mut self,
        command: &str,
    ) -> Result<(VlmResponse, Proposal), orcestra_interpreter::InterpretError> {
        let response = orcestra_interpreter::interpret(command, self.model.scene())?;
        let proposal = self.propose_response(command, &response);
        Ok((response, proposal))
    }

    /// Validates a proposal (eq. 4): every condition, and the preview when all hold.
    pub fn validate(&mut self, proposal: Proposal) -> Validation {
        let (report, preview) = validate_plan(
            &self.model,
            &proposal.plan,
            proposal.language.as_ref(),
            proposal.start_joints.as_deref(),
            self.options.tau,
            &self.options.planning,
        );
        match preview {
            Some(preview) if report.valid => {
                self.log.record(
                    proposal.id,
                    &proposal.plan.robot_id,
                    Stage::Validated,
                    match preview.path_note() {
                        Some(note) => {
                            format!("valid; preview {:.2} s; {note}", preview.duration_s())
                        }
                        None => format!("valid; preview {:.2} s", preview.duration_s()),
                    },
                );
                Validation::Valid(Validated {
                    proposal,
                    report,
                    preview: Box::new(preview),
                })
            }
            _ => {
                let reasons: Vec<String> = report
                    .reasons()
                    .filter(|r| !matches!(r, orcestra_plan::RejectionReason::Skipped { .. }))
                    .map(|r| r.to_string())
                    .collect();
                self.log.record(
                    proposal.id,
                    &proposal.plan.robot_id,
                    Stage::Rejected,
                    reasons.join("; "),
                );
                Validation::Invalid(Rejected { proposal, report })
            }
        }
    }

    /// Edits a validated or rejected plan's waypoints. The result is a proposal: it must be
    /// validated again before it can be confirmed.
    pub fn edit(
        &mut self,
        stage: impl Editable,
        edit: WaypointEdit,
    ) -> Result<Proposal, Box<EditRefused>> {
        let mut proposal = stage.into_proposal();
        if let Err(error) = apply_edit(&mut proposal.plan, &edit) {
            return Err(Box::new(EditRefused { proposal, error }));
        }
        proposal.id.revision += 1;
        if let Some(language) = &mut proposal.language {
            // Edited waypoints are operator-set metric targets: their grounding no longer
            // applies, and indices after an insert or removal shift.
            match edit {
                WaypointEdit::Move { index, .. } => {
                    if let Some(w) = language
                        .waypoint_grounding
                        .iter_mut()
                        .find(|w| w.index == index)
                    {
                        w.problem = None;
                        w.hit = "edited".into();
                    }
                }
                WaypointEdit::Insert { index, .. } => {
                    for w in &mut language.waypoint_grounding {
                        if w.index >= index {
                            w.index += 1;
                        }
                    }
                }
                WaypointEdit::Remove { index } => {
                    language.waypoint_grounding.retain(|w| w.index != index);
                    for w in &mut language.waypoint_grounding {
                        if w.index > index {
                            w.index -= 1;
                        }
                    }
                }
            }
        }
        self.log.record(
            proposal.id,
            &proposal.plan.robot_id,
            Stage::Edited,
            format!("{edit:?}"),
        );
        Ok(proposal)
    }

    /// The operator confirms a validated plan's preview.
    pub fn confirm(&mut self, validated: Validated) -> Confirmed {
        self.log.record(
            validated.id(),
            &validated.proposal.plan.robot_id,
            Stage::Confirmed,
            "operator confirmed",
        );
        Confirmed { validated }
    }

    /// Cancels a plan at any stage before execution.
    pub fn cancel(&mut self, stage: impl Cancellable) {
        self.log.record(
            stage.plan_id(),
            stage.robot_id(),
            Stage::Cancelled,
            "cancelled by the operator",
        );
    }

    /// A physics twin of the session's scene, for executing confirmed plans.
    pub fn build_twin(&self) -> Result<TwinWorld, PipelineError> {
        Ok(TwinWorld::from_scene(self.model.scene())?)
    }

    /// Executes a confirmed plan on `executor` (the physics twin, a controller): exactly the
    /// previewed trajectory or route, never re-derived.
    pub fn execute<E: Executor + ?Sized>(
        &mut self,
        confirmed: Confirmed,
        executor: &mut E,
    ) -> Result<Execution, PipelineError> {
        self.execute_observed(confirmed, executor, None)
    }

    /// Executes a confirmed plan, calling `observer` after every control step (to animate).
    pub fn execute_observed<E: Executor + ?Sized>(
        &mut self,
        confirmed: Confirmed,
        executor: &mut E,
        observer: Option<Observer<'_, E::Observed>>,
    ) -> Result<Execution, PipelineError> {
        let id = confirmed.id();
        let robot_id = confirmed.validated.proposal.plan.robot_id.clone();
        self.log.record(
            id,
            &robot_id,
            Stage::Executing,
            format!("{:.2} s planned", confirmed.preview().duration_s()),
        );
        let motion = Motion::of(&confirmed.validated.preview);
        let report = match executor.run(&robot_id, motion, observer) {
            Ok(report) => report,
            Err(e) => {
                self.log
                    .record(id, &robot_id, Stage::Aborted, e.to_string());
                return Err(e);
            }
        };
        if report.outcome.is_completed() {
            self.log.record(id, &robot_id, Stage::Done, "completed");
            Ok(Execution::Done(report))
        } else {
            self.log.record(
                id,
                &robot_id,
                Stage::Aborted,
                format!("{:?}", report.outcome),
            );
            Ok(Execution::Aborted(report))
        }
    }
}

/// Applies a waypoint edit to a plan's motion.
fn apply_edit(plan: &mut MetricPlan, edit: &WaypointEdit) -> Result<(), PipelineError> {
    let len = plan.waypoint_count();
    let bad = |index: usize| {
        PipelineError::InvalidEdit(format!(
            "waypoint {index} does not exist (the plan has {len})"
        ))
    };
    match (&mut plan.motion, edit) {
        (
            PlanMotion::ArmTcpPath {
                world_tcp_targets: w,
            },
            WaypointEdit::Move { index, position },
        ) => {
            let t = w.get_mut(*index).ok_or_else(|| bad(*index))?;
            t.position = *position;
            t.note = "edited".into();
            t.joints = None;
        }
        (
            PlanMotion::ArmTcpPath {
                world_tcp_targets: w,
            },
            WaypointEdit::Insert { index, position },
        ) => {
            if *index > w.len() {
                return Err(bad(*index));
            }
            w.insert(
                *index,
                WorldTcpTarget {
                    note: "edited".into(),
                    ..WorldTcpTarget::at(*position)
                },
            );
        }
        (
            PlanMotion::BaseRoute {
                world_route_points: w,
            },
            WaypointEdit::Move { index, position },
        ) => {
            *w.get_mut(*index).ok_or_else(|| bad(*index))? = [position[0], position[1]];
        }
        (
            PlanMotion::BaseRoute {
                world_route_points: w,
            },
            WaypointEdit::Insert { index, position },
        ) => {
            if *index > w.len() {
                return Err(bad(*index));
            }
            w.insert(*index, [position[0], position[1]]);
        }
        (
            PlanMotion::HumanoidReach {
                world_hand_targets: w,
                ..
            },
            WaypointEdit::Move { index, position },
        ) => {
            *w.get_mut(*index).ok_or_else(|| bad(*index))? = *position;
        }
        (
            PlanMotion::HumanoidReach {
                world_hand_targets: w,
                ..
            },
            WaypointEdit::Insert { index, position },
        ) => {
            if *index > w.len() {
                return Err(bad(*index));
            }
            w.insert(*index, *position);
        }
        (motion, WaypointEdit::Remove { index }) => {
            if *index >= len {
                return Err(bad(*index));
            }
            match motion {
                PlanMotion::ArmTcpPath {
                    world_tcp_targets: w,
                } => {
                    w.remove(*index);
                }
                PlanMotion::BaseRoute {
                    world_route_points: w,
                } => {
                    w.remove(*index);
                }
                PlanMotion::HumanoidReach {
                    world_hand_targets: w,
                    ..
                } => {
                    w.remove(*index);
                }
            }
        }
    }
    Ok(())
}
