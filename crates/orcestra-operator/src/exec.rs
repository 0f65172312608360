//! Execution on the physics twin in a background thread, animated in the window from the
//! twin's own states (snapshots taken by the pipeline's step observer).

use std::collections::VecDeque;
use std::sync::mpsc::{Receiver, TryRecvError, channel};
use std::thread::JoinHandle;
use std::time::Instant;

use nalgebra::Isometry3;
use orcestra_pipeline::TwinWorld;
use orcestra_pipeline::{Confirmed, Execution, Pipeline, PipelineError};
use orcestra_plan::PlacedRobot;

/// Sim time between two snapshots, s (60 per simulated second).
const SNAPSHOT_EVERY_S: f64 = 1.0 / 60.0;

/// The twin's state at one instant.
#[derive(Debug, Clone)]
pub struct Snapshot {
    /// Twin time, s.
    pub time_s: f64,
    /// Every robot where it stands.
    pub robots: Vec<PlacedRobot>,
    /// Every object's pose, by label.
    pub objects: Vec<(String, Isometry3<f64>)>,
    /// Every robot's tool joints (the jaws; empty without a tool or for one without
    /// joints), by robot id.
    pub tool_joints: Vec<(String, Vec<f64>)>,
}

impl Snapshot {
    /// Reads the twin.
    pub fn of(twin: &TwinWorld) -> Snapshot {
        Snapshot {
            time_s: twin.time_s(),
            robots: twin
                .robot_ids()
                .into_iter()
                .filter_map(|id| twin.placed_robot(id).ok())
                .collect(),
            objects: twin
                .object_labels()
                .into_iter()
                .filter_map(|l| twin.object_pose(l).map(|p| (l.to_owned(), p)))
                .collect(),
            tool_joints: twin
                .robot_ids()
                .into_iter()
                .filter_map(|id| Some((id.to_owned(), twin.tool_joint_positions(id).ok()?)))
                .collect(),
        }
    }
}

/// What the execution thread hands back when it is done.
pub struct Finished {
    /// The pipeline session (moved into the thread while it ran).
    pub pipeline: Pipeline,
    /// The twin.
    pub twin: TwinWorld,
    /// How it ended.
    pub result: Result<Execution, PipelineError>,
}

enum Message {
    Snapshot(Snapshot),
    Finished(Box<Finished>),
}

/// A running execution.
pub struct ExecutionJob {
    rx: Receiver<Message>,
    queue: VecDeque<Snapshot>,
    finished: Option<Box<Finished>>,
    started: Instant,
    first_time_s: Option<f64>,
    handle: Option<JoinHandle<()>>,
    /// Play as fast as snapshots arrive instead of in real time (scripts).
    pub fast: bool,
    disconnected: bool,
}

impl ExecutionJob {
    /// Starts executing `confirmed` on `twin` in a thread.
    pub fn spawn(
        mut pipeline: Pipeline,
        mut twin: TwinWorld,
        confirmed: Confirmed,
    ) -> ExecutionJob {
        let (tx, rx) = channel();
        let handle = std::thread::Builder::new()
            .name("orcestra-execution".into())
            .spawn(move || {
                let mut last = f64::NEG_INFINITY;
                let snapshots = tx.clone();
                let mut observer = |w: &TwinWorld| {
                    if w.time_s() - last >= SNAPSHOT_EVERY_S {
                        last = w.time_s();
                        let _ = snapshots.send(Message::Snapshot(Snapshot::of(w)));
                    }
                };
                let result = pipeline.execute_observed(confirmed, &mut twin, Some(&mut observer));
                let _ = tx.send(Message::Finished(Box::new(Finished {
                    pipeline,
                    twin,
                    result,
                })));
            })
            .ok();
        ExecutionJob {
            rx,
            queue: VecDeque::new(),
            finished: None,
            started: Instant::now(),
            first_time_s: None,
            handle,
            fast: false,
            disconnected: false,
        }
    }

    /// Whether the thread could be started.
    pub fn is_running(&self) -> bool {
        self.handle.is_some()
    }

    /// Whether the execution thread ended without handing back its result (it panicked):
    /// the session and the twin are lost with it.
    pub fn died(&self) -> bool {
        self.disconnected && self.finished.is_none() && self.queue.is_empty()
    }

    /// The snapshot to show now (paced in real time unless `fast`), and the finished result
    /// once every snapshot was shown.
    pub fn poll(&mut self) -> (Option<Snapshot>, Option<Box<Finished>>) {
        loop {
            match self.rx.try_recv() {
                Ok(Message::Snapshot(s)) => self.queue.push_back(s),
                Ok(Message::Finished(f)) => self.finished = Some(f),
                Err(TryRecvError::Empty) => break,
                Err(TryRecvError::Disconnected) => {
                    self.disconnected = true;
                    break;
                }
            }
        }
        let mut show = None;
        let elapsed = self.started.elapsed().as_secs_f64();
        // Fast playback still animates: a few snapshots per frame.
        let mut fast_budget = 4;
        while let Some(front) = self.queue.front() {
            let t0 = *self.first_time_s.get_or_insert(front.time_s);
            let due = if self.fast {
                fast_budget > 0
            } else {
                front.time_s - t0 <= elapsed || self.queue.len() > 600
            };
            if due {
                fast_budget -= 1;
                show = self.queue.pop_front();
            } else {
                break;
            }
        }
        if self.queue.is_empty() && self.finished.is_some() {
            if let Some(h) = self.handle.take() {
                let _ = h.join();
            }
            return (show, self.finished.take());
        }
        (show, None)
    }
}
