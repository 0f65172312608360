//! Stepping the world and executing motions on it.
//!
//! Each robot has one task: hold its drive targets, track a joint trajectory, or drive a
//! route. [`TwinWorld::step`] writes every robot's drive targets for the end of the step,
//! advances rapier by one `dt`, then checks every running task (tracking error, collisions,
//! joint limits, non-finite or implausible states, time). Several robots can run tasks at
//! once (`start_*`, then `step` / `step_for`, then `take_report`); the `execute_*` and
//! `drive_route*` calls run one task to its end while everything else keeps stepping.

use orcestra_kinematics::mobile::{GoToGoal, validate_route};
use orcestra_plan::{BaseRoute, Embodiment, JointTrajectory};

use crate::arm::{LimitPolicy, PrepareError, PreparedTrajectory, Tracker, origin_distance};
use crate::error::PhysicsError;
use crate::grasp::GripperTask;
use crate::mobile::{self, RouteTask};
use crate::report::{
    AbortReason, ClampedTarget, ExecutionReport, ExecutionSample, GraspRecord, PlanarPose,
};
use crate::robot_body::{self, DofHandle};
use crate::world::TwinWorld;

/// Distance from a joint limit within which rapier's hard joint stop is active, rad (m).
const LIMIT_ZONE: f64 = 0.05;

/// How an execution is watched.
#[derive(Debug, Clone, PartialEq)]
pub struct ExecutionOptions {
    /// Targets beyond the joint limits: clamp and report, or refuse.
    pub limit_policy: LimitPolicy,
    /// Time the drives keep holding the last point before the execution ends, s (measured).
    pub settle_s: f64,
    /// Stop at the first contact of a link with anything but its support.
    pub abort_on_collision: bool,
    /// How far a joint may go past its limit before the execution aborts, rad (m).
    pub limit_tolerance: f64,
    /// Joint error (simulated vs commanded) above which the state counts as unstable, rad.
    pub unstable_joint_error: f64,
    /// Tilt of a mobile base above which it counts as tipped over, rad.
    pub max_tilt_rad: f64,
    /// Record an [`ExecutionSample`] every this many steps (for animation).
    pub sample_every: Option<u64>,
    /// Simulated time allowed (default: the trajectory's duration plus settling, or the
    /// route's cap from [`mobile::route_timeout`]), s.
    pub timeout_s: Option<f64>,
}

impl Default for ExecutionOptions {
    fn default() -> Self {
        ExecutionOptions {
            limit_policy: LimitPolicy::Clamp,
            settle_s: 0.1,
            abort_on_collision: true,
            limit_tolerance: 0.02,
            unstable_joint_error: 0.5,
            max_tilt_rad: 0.6,
            sample_every: None,
            timeout_s: None,
        }
    }
}

/// Per-execution bookkeeping.
#[derive(Debug, Clone)]
pub(crate) struct Monitor {
    pub(crate) options: ExecutionOptions,
    pub(crate) start_time: f64,
    pub(crate) start_steps: u64,
    pub(crate) tracker: Tracker,
    pub(crate) abort: Option<AbortReason>,
    pub(crate) done: bool,
    pub(crate) samples: Vec<ExecutionSample>,
    pub(crate) clamped: Vec<ClampedTarget>,
    /// Grasps released during the execution.
    pub(crate) grasps: Vec<GraspRecord>,
    /// World position of every dynamic object at the start (scene order).
    pub(crate) object_starts: Vec<Option<[f64; 3]>>,
}

/// A joint trajectory being tracked.
#[derive(Debug, Clone)]
pub(crate) struct TrackState {
    pub(crate) traj: PreparedTrajectory,
    pub(crate) t0: f64,
    pub(crate) pos: Vec<f64>,
    pub(crate) vel: Vec<f64>,
    pub(crate) requested: Vec<f64>,
    /// Requested joint vector (model order): hold targets with the trajectory's joints
    /// replaced by their requested values.
    pub(crate) requested_full: Vec<f64>,
    pub(crate) monitor: Monitor,
    /// The trajectory's gripper events.
    pub(crate) gripper: GripperTask,
}

/// A route being driven.
#[derive(Debug, Clone)]
pub(crate) struct RouteState {
    pub(crate) route: RouteTask,
    pub(crate) monitor: Monitor,
}

/// What a robot is doing.
#[derive(Debug, Clone, Default)]
pub(crate) enum Task {
    /// Hold the drive targets.
    #[default]
    Hold,
    /// Track a joint trajectory.
    Track(Box<TrackState>),
    /// Drive a route.
    Route(Box<RouteState>),
}

/// Current drive error of a robot: simulated vs its drive targets.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct DriveError {
    /// Largest joint error, rad (m).
    pub joint_max_rad: f64,
    /// TCP error (FK of targets vs FK of simulated joints), m; 0 without a tool chain.
    pub tcp_m: f64,
}

impl TwinWorld {
    /// Advances the world by one time step: drive targets for every robot, one rapier
    /// step, then the checks of every running task.
    pub fn step(&mut self) {
        let t_next = self.time_s + self.options.dt;
        for r in 0..self.robots.len() {
            self.command(r, t_next);
        }
        self.phys.step();
        self.time_s = t_next;
        self.steps += 1;
        for r in 0..self.robots.len() {
            self.watch(r);
        }
    }

    /// Steps for `seconds` of simulated time (rounded to whole steps).
    pub fn step_for(&mut self, seconds: f64) {
        let n = (seconds.max(0.0) / self.options.dt).round() as u64;
        for _ in 0..n {
            self.step();
        }
    }

    /// Steps for `seconds`, calling `observer` after every step (a renderer's hook).
    pub fn step_for_observed(&mut self, seconds: f64, observer: &mut dyn FnMut(&TwinWorld)) {
        let n = (seconds.max(0.0) / self.options.dt).round() as u64;
        for _ in 0..n {
            self.step();
            observer(self);
        }
    }

    /// Starts tracking `traj` on a robot (replacing its current task); the joints the
    /// trajectory does not name hold their targets. A trajectory that cannot run (NaN, a
    /// refused limit) starts as an already aborted task, whose report says why.
    pub fn start_joint_trajectory(
        &mut self,
        robot_id: &str,
        traj: &JointTrajectory,
        options: &ExecutionOptions,
    ) -> Result<(), PhysicsError> {
        let r = self.robot_index(robot_id)?;
        let robot = &self.robots[r];
        if robot.embodiment == Embodiment::MobileBase {
            return Err(PhysicsError::WrongEmbodiment {
                robot: robot.id.clone(),
                expected: Embodiment::Manipulator,
                actual: robot.embodiment,
            });
        }
        let gripper = self
            .prepare_gripper_task(r, &traj.gripper_events, traj.duration())
            .map_err(|e| PhysicsError::InvalidTrajectory {
                robot: robot.id.clone(),
                what: e.to_string(),
            })?;
        let names: Vec<&str> = robot.joint_names.iter().map(String::as_str).collect();
        let mut monitor = self.new_monitor(options, traj.joint_names.clone());
        let prepared =
            match PreparedTrajectory::new(traj, &names, &robot.limits, options.limit_policy) {
                Ok(p) => p,
                Err(PrepareError::Invalid(what)) => {
                    return Err(PhysicsError::InvalidTrajectory {
                        robot: robot.id.clone(),
                        what,
                    });
                }
                Err(PrepareError::Abort(reason)) => {
                    tracing::warn!(robot = %robot.id, ?reason, "trajectory refused");
                    monitor.abort = Some(reason);
                    monitor.done = true;
                    self.hold_current(r);
                    self.robots[r].task = Task::Track(Box::new(TrackState {
                        traj: PreparedTrajectory {
                            dof_indices: Vec::new(),
                            names: Vec::new(),
                            times: vec![0.0],
                            requested: vec![Vec::new()],
                            positions: vec![Vec::new()],
                            velocities: vec![Vec::new()],
                            clamped: Vec::new(),
                        },
                        t0: self.time_s,
                        pos: Vec::new(),
                        vel: Vec::new(),
                        requested: Vec::new(),
                        requested_full: self.robots[r].target_q.clone(),
                        monitor,
                        gripper: GripperTask::default(),
                    }));
                    return Ok(());
                }
            };
        monitor.clamped = prepared.clamped.clone();
        let n = prepared.dof_indices.len();
        let requested_full = robot.target_q.clone();
        tracing::debug!(robot = %robot.id, duration = prepared.duration(), "tracking a joint trajectory");
        self.set_sleep_allowed(r, false);
        self.robots[r].task = Task::Track(Box::new(TrackState {
            traj: prepared,
            t0: self.time_s,
            pos: vec![0.0; n],
            vel: vec![0.0; n],
            requested: vec![0.0; n],
            requested_full,
            monitor,
            gripper,
        }));
        Ok(())
    }

    /// Starts driving `route` (world frame) with the go-to-goal law (replacing the robot's
    /// current task).
    pub fn start_route(
        &mut self,
        robot_id: &str,
        route: &BaseRoute,
        options: &ExecutionOptions,
    ) -> Result<(), PhysicsError> {
        let r = self.robot_index(robot_id)?;
        let robot = &self.robots[r];
        if robot.embodiment != Embodiment::MobileBase || robot.wheels.is_none() {
            return Err(PhysicsError::WrongEmbodiment {
                robot: robot.id.clone(),
                expected: Embodiment::MobileBase,
                actual: robot.embodiment,
            });
        }
        validate_route(route).map_err(|source| PhysicsError::InvalidRoute {
            robot: robot.id.clone(),
            source,
        })?;
        let inner = BaseRoute {
            goal_tolerance: route.goal_tolerance * mobile::TOLERANCE_MARGIN,
            ..route.clone()
        };
        let controller = GoToGoal::new(&inner).map_err(|source| PhysicsError::InvalidRoute {
            robot: robot.id.clone(),
            source,
        })?;
        let start = self.planar_base(r);
        let timeout_s = options.timeout_s.unwrap_or_else(|| {
            mobile::route_timeout(
                start,
                &route.world_points,
                route.max_linear_speed,
                route.max_angular_speed,
            )
        });
        let last_point = *route.world_points.last().unwrap_or(&[start.x, start.y]);
        let monitor = self.new_monitor(options, Vec::new());
        tracing::debug!(robot = %robot.id, points = route.world_points.len(), "driving a route");
        self.set_sleep_allowed(r, false);
        self.robots[r].task = Task::Route(Box::new(RouteState {
            route: RouteTask {
                controller,
                points: route.world_points.clone(),
                max_angular_speed: route.max_angular_speed,
                last_point,
                braking_since: None,
                timeout_s,
            },
            monitor,
        }));
        Ok(())
    }

    /// Whether the robot's current task has ended (completed or aborted); `true` when it
    /// only holds.
    pub fn task_done(&self, robot_id: &str) -> Result<bool, PhysicsError> {
        let r = self.robot_index(robot_id)?;
        Ok(match &self.robots[r].task {
            Task::Hold => true,
            Task::Track(t) => t.monitor.done,
            Task::Route(t) => t.monitor.done,
        })
    }

    /// The report of the robot's current task (finished or not; an unfinished one is
    /// stopped), after which the robot holds where it is. `None` when it was only holding.
    pub fn take_report(&mut self, robot_id: &str) -> Result<Option<ExecutionReport>, PhysicsError> {
        let r = self.robot_index(robot_id)?;
        let task = std::mem::take(&mut self.robots[r].task);
        let (monitor, goal) = match task {
            Task::Hold => return Ok(None),
            Task::Track(t) => (t.monitor, None),
            Task::Route(t) => (t.monitor, Some(t.route.last_point)),
        };
        if !monitor.done {
            self.hold_current(r);
        }
        self.set_sleep_allowed(r, true);
        Ok(Some(self.build_report(r, monitor, goal)))
    }

    /// Tracks `traj` on a robot to its end (default options).
    pub fn execute_joint_trajectory(
        &mut self,
        robot_id: &str,
        traj: &JointTrajectory,
    ) -> Result<ExecutionReport, PhysicsError> {
        self.execute_joint_trajectory_with(robot_id, traj, &ExecutionOptions::default(), None)
    }

    /// Tracks `traj` on a robot to its end, calling `observer` after every step.
    pub fn execute_joint_trajectory_with(
        &mut self,
        robot_id: &str,
        traj: &JointTrajectory,
        options: &ExecutionOptions,
        observer: Option<&mut dyn FnMut(&TwinWorld)>,
    ) -> Result<ExecutionReport, PhysicsError> {
        self.start_joint_trajectory(robot_id, traj, options)?;
        self.run_task(robot_id, observer)
    }

    /// Drives `route` on a mobile base to its end (default options).
    pub fn drive_route(
        &mut self,
        robot_id: &str,
        route: &BaseRoute,
    ) -> Result<ExecutionReport, PhysicsError> {
        self.drive_route_with(robot_id, route, &ExecutionOptions::default(), None)
    }

    /// Drives `route` to its end, calling `observer` after every step.
    pub fn drive_route_with(
        &mut self,
        robot_id: &str,
        route: &BaseRoute,
        options: &ExecutionOptions,
        observer: Option<&mut dyn FnMut(&TwinWorld)>,
    ) -> Result<ExecutionReport, PhysicsError> {
        self.start_route(robot_id, route, options)?;
        self.run_task(robot_id, observer)
    }

    fn run_task(
        &mut self,
        robot_id: &str,
        mut observer: Option<&mut dyn FnMut(&TwinWorld)>,
    ) -> Result<ExecutionReport, PhysicsError> {
        while !self.task_done(robot_id)? {
            self.step();
            if let Some(obs) = observer.as_deref_mut() {
                obs(self);
            }
        }
        self.take_report(robot_id)?
            .ok_or_else(|| PhysicsError::InvalidOption("the task vanished while running".into()))
    }

    /// Makes a robot hold its current simulated joint positions (arms) or brake (bases).
    pub fn hold(&mut self, robot_id: &str) -> Result<(), PhysicsError> {
        let r = self.robot_index(robot_id)?;
        self.robots[r].task = Task::Hold;
        self.hold_current(r);
        self.set_sleep_allowed(r, true);
        Ok(())
    }

    /// The robot's drive targets now (model order).
    pub fn drive_targets(&self, robot_id: &str) -> Result<Vec<f64>, PhysicsError> {
        Ok(self.robots[self.robot_index(robot_id)?].target_q.clone())
    }

    /// Simulated joints vs drive targets now.
    pub fn drive_error(&self, robot_id: &str) -> Result<DriveError, PhysicsError> {
        let r = self.robot_index(robot_id)?;
        let robot = &self.robots[r];
        if robot.embodiment == Embodiment::MobileBase {
            return Ok(DriveError {
                joint_max_rad: 0.0,
                tcp_m: 0.0,
            });
        }
        let q = self.robot_joint_positions(r);
        let joint_max_rad = q
            .iter()
            .zip(&robot.target_q)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        Ok(DriveError {
            joint_max_rad,
            tcp_m: self.tcp_error(r, &robot.target_q, &q),
        })
    }

    fn new_monitor(&self, options: &ExecutionOptions, names: Vec<String>) -> Monitor {
        Monitor {
            options: options.clone(),
            start_time: self.time_s,
            start_steps: self.steps,
            tracker: Tracker::new(names),
            abort: None,
            done: false,
            samples: Vec::new(),
            clamped: Vec::new(),
            grasps: Vec::new(),
            object_starts: (0..self.objects.len())
                .map(|o| {
                    self.object_world_pose(o)
                        .map(|p| p.translation.vector.into())
                })
                .collect(),
        }
    }

    /// Sets the robot's targets to where it is (velocity zero) and writes them.
    pub(crate) fn hold_current(&mut self, r: usize) {
        let q = self.robot_joint_positions(r);
        if q.iter().all(|v| v.is_finite()) {
            self.robots[r].target_q = q;
        }
        self.robots[r].target_qd.fill(0.0);
        self.write_targets(r);
    }

    pub(crate) fn planar_base(&self, r: usize) -> PlanarPose {
        mobile::planar(&self.world_from_link(r, self.robots[r].base_link))
    }

    /// Drive targets for the end of the step at `t_next`.
    fn command(&mut self, r: usize, t_next: f64) {
        let mut task = std::mem::take(&mut self.robots[r].task);
        match &mut task {
            Task::Hold => {}
            Task::Track(t) if !t.monitor.done => {
                // rapier integrates q(t+dt) = q(t) + dt·q̇(t+dt): the position target is the
                // trajectory at the start of the step and the velocity target the step's
                // mean velocity, so a drive that tracks perfectly lands on q*(t+dt).
                let dt = self.options.dt;
                t.traj
                    .sample(t_next - dt - t.t0, &mut t.pos, &mut t.vel, &mut t.requested);
                let robot = &mut self.robots[r];
                for (c, &dof) in t.traj.dof_indices.iter().enumerate() {
                    robot.target_q[dof] = t.pos[c];
                }
                t.traj
                    .sample(t_next - t.t0, &mut t.pos, &mut t.vel, &mut t.requested);
                for (c, &dof) in t.traj.dof_indices.iter().enumerate() {
                    robot.target_qd[dof] = (t.pos[c] - robot.target_q[dof]) / dt;
                    t.requested_full[dof] = t.requested[c];
                }
                self.write_targets(r);
            }
            Task::Route(t) if !t.monitor.done => {
                let pose = self.planar_base(r);
                let (v, w) = match t.route.command(pose) {
                    Some(c) => c,
                    None => {
                        t.route.braking_since.get_or_insert(t_next);
                        (0.0, 0.0)
                    }
                };
                if let Some(wheels) = &self.robots[r].wheels {
                    let (left, right) = wheels.model.wheel_speeds_from_twist(v, w);
                    self.robots[r].target_qd = wheels.joint_speeds(left, right);
                }
                self.write_targets(r);
            }
            _ => {}
        }
        self.robots[r].task = task;
    }

    /// Writes the robot's targets into its joint motors.
    pub(crate) fn write_targets(&mut self, r: usize) {
        let robot = &self.robots[r];
        for (k, dof) in robot.body.dofs.iter().enumerate() {
            let (q, qd) = (robot.target_q[k], robot.target_qd[k]);
            let g = dof.gains;
            match dof.handle {
                DofHandle::Multibody(h) => {
                    if let Some((mb, id)) = self.phys.multibody_joints.get_mut(h)
                        && let Some(link) = mb.link_mut(id)
                    {
                        link.joint
                            .data
                            .set_motor(dof.axis, q, qd, g.stiffness, g.damping);
                        if dof.limited {
                            // The hard stop costs a constraint row (an O(n²) solve in a
                            // multibody) every step: switch it on only near the limit.
                            let now = robot_body::joint_coordinate(&link.joint.coords(), dof.axis);
                            let near = now < dof.limits.lower + LIMIT_ZONE
                                || now > dof.limits.upper - LIMIT_ZONE;
                            let bit = rapier3d_f64::prelude::JointAxesMask::from(dof.axis);
                            link.joint.data.limit_axes.set(bit, near);
                        }
                    }
                }
                DofHandle::Impulse(h) => {
                    if let Some(j) = self.phys.impulse_joints.get_mut(h, true) {
                        if g.stiffness > 0.0 {
                            j.data.set_motor(dof.axis, q, qd, g.stiffness, g.damping);
                        } else {
                            j.data.set_motor_velocity(dof.axis, qd, g.damping);
                        }
                    }
                }
            }
        }
    }

    /// TCP distance between FK at `q_a` and FK at `q_b` (model order), m.
    pub(crate) fn tcp_error(&self, r: usize, q_a: &[f64], q_b: &[f64]) -> f64 {
        let robot = &self.robots[r];
        let Some(chain) = &robot.tool_chain else {
            return 0.0;
        };
        let pick = |q: &[f64]| -> Vec<f64> {
            chain
                .joint_names()
                .iter()
                .map(|n| {
                    robot
                        .joint_names
                        .iter()
                        .position(|m| m == n)
                        .map_or(0.0, |i| q[i])
                })
                .collect()
        };
        origin_distance(&chain.fk(&pick(q_a)), &chain.fk(&pick(q_b)))
    }
}
