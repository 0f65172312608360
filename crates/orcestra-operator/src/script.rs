//! Performing an operator script ([`orcestra_plan::OperatorScript`]) step by step, as if the
//! operator did it — how the desktop window runs scripts under Xvfb, and how the headset
//! can. [`ScriptRunner::advance`] never blocks: it performs at most one step per call and
//! waits (across calls) for what a front end or the twin must finish first.

use std::path::Path;
use std::time::{Duration, Instant};

use orcestra_plan::{OperatorScript, OperatorStep};

use crate::apply::{EXECUTION_TIMEOUT, StepOutcome};
use crate::error::OperatorError;
use crate::state::Operator;

/// How long a script waits for the gateway to answer a pending command, wall clock.
pub const GATEWAY_ANSWER_TIMEOUT: Duration = Duration::from_secs(300);

/// Reads a script file (the operator_script schema), strictly: a typo in a step is an error
/// with its line and column.
pub fn load_script(path: &Path) -> Result<Vec<OperatorStep>, OperatorError> {
    orcestra_plan::io::load::<OperatorScript>(path)
        .map(|script| script.steps)
        .map_err(|source| OperatorError::File {
            path: path.to_path_buf(),
            source: Box::new(source),
        })
}

/// What one call of [`ScriptRunner::advance`] did.
#[derive(Debug)]
pub enum ScriptEvent {
    /// Nothing yet: the gateway has not answered the pending command, or the twin is still
    /// executing for a `wait_execution` step.
    Waiting,
    /// Step `index` (0-based) was performed.
    Performed {
        /// Its index.
        index: usize,
        /// The step.
        step: OperatorStep,
        /// What it did, or why it was refused.
        result: Box<Result<StepOutcome, OperatorError>>,
    },
    /// Every step was performed.
    Done,
}

/// Performs a script, one step per call.
#[derive(Debug)]
pub struct ScriptRunner {
    steps: Vec<OperatorStep>,
    next: usize,
    waiting_since: Option<Instant>,
}

impl ScriptRunner {
    /// A runner over `steps`.
    pub fn new(steps: Vec<OperatorStep>) -> Self {
        ScriptRunner {
            steps,
            next: 0,
            waiting_since: None,
        }
    }

    /// Steps performed so far.
    pub fn performed(&self) -> usize {
        self.next
    }

    /// Performs the next step once what it depends on is ready: a pending gateway command
    /// is answered first (unless the next step is that answer), a `wait_execution` waits
    /// until the twin is done. A wait past its timeout performs the step as a refusal.
    pub fn advance(&mut self, operator: &mut Operator) -> ScriptEvent {
        let Some(step) = self.steps.get(self.next).cloned() else {
            return ScriptEvent::Done;
        };
        let answers = matches!(
            step,
            OperatorStep::AcceptResponse { .. } | OperatorStep::GatewayFailed(_)
        );
        let timeout = if operator.pending.is_some() && !answers {
            Some(GATEWAY_ANSWER_TIMEOUT)
        } else if step == OperatorStep::WaitExecution && operator.executing() {
            // Keep the animation going while waiting.
            if let Some(end) = operator.poll() {
                return self.performed_now(step, Ok(StepOutcome::Executed(end)));
            }
            Some(EXECUTION_TIMEOUT)
        } else {
            None
        };
        if let Some(timeout) = timeout {
            let since = *self.waiting_since.get_or_insert_with(Instant::now);
            if since.elapsed() <= timeout {
                return ScriptEvent::Waiting;
            }
            let error = if operator.pending.is_some() {
                OperatorError::GatewayTimeout(timeout)
            } else {
                OperatorError::ExecutionTimeout(timeout)
            };
            return self.performed_now(step, Err(error));
        }
        let result = operator.apply(step.clone());
        self.performed_now(step, result)
    }

    fn performed_now(
        &mut self,
        step: OperatorStep,
        result: Result<StepOutcome, OperatorError>,
    ) -> ScriptEvent {
        let index = self.next;
        self.next += 1;
        self.waiting_since = None;
        match &result {
            Ok(outcome) => tracing::info!(
                step = index + 1,
                ?step,
                outcome = outcome.kind(),
                "script step done"
            ),
            Err(e) => tracing::warn!(
                step = index + 1,
                ?step,
                "script step refused: {}",
                e.chain()
            ),
        }
        ScriptEvent::Performed {
            index,
            step,
            result: Box::new(result),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Advances until the runner is done (or `limit` calls), collecting what each step did.
    fn run(runner: &mut ScriptRunner, op: &mut Operator, limit: usize) -> Vec<&'static str> {
        let mut kinds = Vec::new();
        for _ in 0..limit {
            match runner.advance(op) {
                ScriptEvent::Waiting => std::thread::sleep(Duration::from_millis(1)),
                ScriptEvent::Performed { result, step, .. } => match *result {
                    Ok(o) => kinds.push(o.kind()),
                    Err(e) => panic!("{step:?}: {}", e.chain()),
                },
                ScriptEvent::Done => return kinds,
            }
        }
        panic!("the script did not finish: {kinds:?}");
    }

    #[test]
    fn a_script_waits_for_the_twin_and_for_the_gateway_without_blocking() {
        let mut op = Operator::new(orcestra_plan::default_scene(), None).unwrap();
        op.set_fast_playback(true);
        let mut runner = ScriptRunner::new(vec![
            OperatorStep::Select("scout".into()),
            OperatorStep::AddWaypoint([-1.7, -2.0, 0.0]),
            OperatorStep::Preview,
            OperatorStep::Confirm,
            OperatorStep::WaitExecution,
        ]);
        let kinds = run(&mut runner, &mut op, 1_000_000);
        assert_eq!(
            kinds,
            [
                "selected",
                "waypoint_added",
                "validated",
                "execution_started",
                "executed"
            ]
        );
        // A pending command holds the script until the front end answers it.
        op.set_gateway(Some("http://127.0.0.1:9".into()));
        let mut runner = ScriptRunner::new(vec![
            OperatorStep::Command("move the gripper to the orange cube".into()),
            OperatorStep::Select("ur3".into()),
        ]);
        assert!(matches!(
            runner.advance(&mut op),
            ScriptEvent::Performed { .. }
        ));
        assert!(matches!(runner.advance(&mut op), ScriptEvent::Waiting));
        let camera = op
            .scene()
            .camera
            .clone()
            .expect("the default scene has a camera");
        let request = op.take_gateway_request(camera).expect("a request to send");
        assert!(request.command.contains("orange cube"));
        assert!(request.scene.camera.is_some());
        assert!(
            op.take_gateway_request(request.camera.clone()).is_none(),
            "sent once"
        );
        assert!(matches!(runner.advance(&mut op), ScriptEvent::Waiting));
        let failed = op.apply(OperatorStep::GatewayFailed("connection refused".into()));
        assert!(matches!(failed, Ok(StepOutcome::CommandFailed { .. })));
        assert_eq!(run(&mut runner, &mut op, 10), ["selected"]);
        assert_eq!(runner.performed(), 2);
    }
}
