//! Who runs a confirmed plan: an [`Executor`] takes exactly the motion that was validated and
//! previewed — a joint trajectory or a base route, sample for sample — and reports how it
//! went. It never plans: it is handed the artefact and runs it or stops.
//!
//! The physics twin ([`TwinExecutor`], or a bare [`TwinWorld`] with default watch options) is
//! the first implementation; controller export and a real robot driver are later ones.

use orcestra_physics::{ExecutionOptions, ExecutionReport, TwinWorld};
use orcestra_plan::{BaseRoute, JointTrajectory};

use crate::PipelineError;
use crate::preview::Preview;

/// The motion a confirmed plan runs, borrowed from its preview.
#[derive(Debug, Clone, Copy)]
pub enum Motion<'a> {
    /// A pre-solved joint trajectory (arms, humanoid reaches), tracked by the joint drives.
    JointTrajectory(&'a JointTrajectory),
    /// A route for a mobile base's go-to-goal controller.
    BaseRoute(&'a BaseRoute),
}

impl<'a> Motion<'a> {
    /// The motion of a preview: what the operator saw is what runs.
    pub fn of(preview: &'a Preview) -> Motion<'a> {
        match preview {
            Preview::Arm {
                joint_trajectory, ..
            }
            | Preview::Humanoid {
                joint_trajectory, ..
            } => Motion::JointTrajectory(joint_trajectory),
            Preview::Base { route, .. } => Motion::BaseRoute(route),
        }
    }
}

/// A closure called after every control step with what the executor shows (to animate).
pub type Observer<'a, T> = &'a mut dyn FnMut(&T);

/// Runs validated motions on a robot (the twin, a controller, a real robot).
pub trait Executor {
    /// What an observer sees after every control step (the twin itself, for the physics
    /// twin), to animate the execution.
    type Observed: ?Sized;

    /// Runs `motion` on robot `robot_id` to its end or until the executor stops it.
    fn run(
        &mut self,
        robot_id: &str,
        motion: Motion<'_>,
        observer: Option<Observer<'_, Self::Observed>>,
    ) -> Result<ExecutionReport, PipelineError>;
}

/// The physics twin with the options its watchdog uses (limits, contact abort, sampling).
pub struct TwinExecutor<'a> {
    /// The twin that runs the motion.
    pub twin: &'a mut TwinWorld,
    /// How the twin watches the motion.
    pub options: ExecutionOptions,
}

impl Executor for TwinExecutor<'_> {
    type Observed = TwinWorld;

    fn run(
        &mut self,
        robot_id: &str,
        motion: Motion<'_>,
        observer: Option<Observer<'_, TwinWorld>>,
    ) -> Result<ExecutionReport, PipelineError> {
        let report = match motion {
            Motion::JointTrajectory(trajectory) => self.twin.execute_joint_trajectory_with(
                robot_id,
                trajectory,
                &self.options,
                observer,
            )?,
            Motion::BaseRoute(route) => {
                self.twin
                    .drive_route_with(robot_id, route, &self.options, observer)?
            }
        };
        Ok(report)
    }
}

/// The physics twin with the default watch options.
impl Executor for TwinWorld {
    type Observed = TwinWorld;

    fn run(
        &mut self,
        robot_id: &str,
        motion: Motion<'_>,
        observer: Option<Observer<'_, TwinWorld>>,
    ) -> Result<ExecutionReport, PipelineError> {
        TwinExecutor {
            twin: self,
            options: ExecutionOptions::default(),
        }
        .run(robot_id, motion, observer)
    }
}
