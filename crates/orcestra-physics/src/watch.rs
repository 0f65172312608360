//! The checks after every step of a running task: tracking figures, joint limits,
//! collisions, non-finite or implausible states, time; and the execution report.

use crate::exec::{Monitor, RouteState, Task, TrackState};
use crate::mobile::ROUTE_SETTLE_S;
use crate::report::{
    AbortReason, ExecutionReport, ExecutionSample, OBJECT_MOVED_M, ObjectMoved, Outcome,
};
use crate::tags::ColliderTag;
use crate::world::TwinWorld;

impl TwinWorld {
    /// Checks after a step.
    pub(crate) fn watch(&mut self, r: usize) {
        let mut task = std::mem::take(&mut self.robots[r].task);
        match &mut task {
            Task::Track(t) if !t.monitor.done => self.watch_track(r, t),
            Task::Route(t) if !t.monitor.done => self.watch_route(r, t),
            _ => {}
        }
        self.robots[r].task = task;
    }

    fn watch_track(&mut self, r: usize, t: &mut TrackState) {
        let q = self.robot_joint_positions(r);
        let robot = &self.robots[r];
        let mut abort = None;
        if let Some(k) = q.iter().position(|v| !v.is_finite()) {
            abort = Some(AbortReason::NonFinite {
                what: format!("simulated joint `{}`", robot.joint_names[k]),
            });
        } else if let Some(what) = self.quarantined(r) {
            abort = Some(AbortReason::NonFinite { what });
        }
        let errors: Vec<f64> = t
            .traj
            .dof_indices
            .iter()
            .enumerate()
            .map(|(c, &dof)| q[dof] - t.requested[c])
            .collect();
        if abort.is_none() {
            let opts = &t.monitor.options;
            for (k, dof) in robot.body.dofs.iter().enumerate() {
                let tol = opts.limit_tolerance;
                if dof.limited && (q[k] < dof.limits.lower - tol || q[k] > dof.limits.upper + tol) {
                    abort = Some(AbortReason::JointLimit {
                        joint: dof.name.clone(),
                        value: q[k],
                        lower: dof.limits.lower,
                        upper: dof.limits.upper,
                    });
                    break;
                }
            }
            if abort.is_none()
                && let Some((c, e)) = errors
                    .iter()
                    .enumerate()
                    .find(|(_, e)| e.abs() > opts.unstable_joint_error)
            {
                abort = Some(AbortReason::Unstable {
                    what: format!(
                        "joint `{}` is {:.3} rad off its target",
                        t.traj.names[c],
                        e.abs()
                    ),
                });
            }
        }
        if abort.is_none() {
            let tcp = self.tcp_error(r, &t.requested_full, &q);
            t.monitor.tracker.add(&errors, tcp);
            if t.monitor.options.abort_on_collision {
                abort = self.first_collision(r, &t.gripper.allowed);
            }
        }
        if abort.is_none() {
            abort = self.watch_gripper(r, t);
        }
        self.sample(r, &mut t.monitor);
        let elapsed = self.time_s - t.t0;
        let end = t.traj.duration() + t.monitor.options.settle_s.max(0.0);
        let timeout = t.monitor.options.timeout_s.unwrap_or(f64::INFINITY);
        if abort.is_none() && elapsed > timeout + 1e-9 && elapsed < end {
            abort = Some(AbortReason::Timeout { after_s: timeout });
        }
        if abort.is_none() && elapsed >= end - 1e-9 {
            // A grasp whose dwell outlasts the trajectory must not pass unnoticed.
            abort = self.unfinished_grasp(r, t);
        }
        if let Some(reason) = abort {
            tracing::warn!(robot = %self.robots[r].id, ?reason, "execution aborted");
            t.monitor.abort = Some(reason);
            t.monitor.done = true;
            self.hold_current(r);
        } else if elapsed >= end - 1e-9 {
            t.monitor.done = true;
        }
    }

    fn watch_route(&mut self, r: usize, t: &mut RouteState) {
        let world_from_base = self.world_from_link(r, self.robots[r].base_link);
        let mut abort = None;
        let finite = world_from_base
            .translation
            .vector
            .iter()
            .all(|v| v.is_finite())
            && world_from_base
                .rotation
                .coords
                .iter()
                .all(|v| v.is_finite());
        if !finite {
            abort = Some(AbortReason::NonFinite {
                what: "chassis pose".into(),
            });
        } else if let Some(what) = self.quarantined(r) {
            abort = Some(AbortReason::NonFinite { what });
        } else {
            let up = world_from_base.rotation * nalgebra::Vector3::z();
            let tilt = up.z.clamp(-1.0, 1.0).acos();
            if tilt > t.monitor.options.max_tilt_rad {
                abort = Some(AbortReason::Unstable {
                    what: format!("the base tilts {tilt:.2} rad"),
                });
            } else if t.monitor.options.abort_on_collision {
                abort = self.first_collision(r, &[]);
            }
        }
        self.sample(r, &mut t.monitor);
        let elapsed = self.time_s - t.monitor.start_time;
        if abort.is_none() && t.route.braking_since.is_none() && elapsed > t.route.timeout_s {
            abort = Some(AbortReason::Timeout {
                after_s: t.route.timeout_s,
            });
        }
        if let Some(reason) = abort {
            tracing::warn!(robot = %self.robots[r].id, ?reason, "route aborted");
            t.monitor.abort = Some(reason);
            t.monitor.done = true;
            self.hold_current(r);
        } else if t
            .route
            .braking_since
            .is_some_and(|since| self.time_s - since >= ROUTE_SETTLE_S - 1e-9)
        {
            t.monitor.done = true;
            self.hold_current(r);
        }
    }

    fn sample(&self, r: usize, monitor: &mut Monitor) {
        if let Some(every) = monitor.options.sample_every
            && every > 0
            && (self.steps - monitor.start_steps).is_multiple_of(every)
        {
            monitor.samples.push(ExecutionSample {
                time_s: self.time_s,
                joint_positions: self.robot_joint_positions(r),
                base: self.planar_base(r),
                tool_joint_positions: self.robot_tool_joints(r),
            });
        }
    }

    /// A body of the robot that rapier quarantined (non-finite state), named.
    fn quarantined(&self, r: usize) -> Option<String> {
        let q = self.phys.quarantine();
        let robot = &self.robots[r];
        let tool_parts = robot.tool.as_ref().map_or(usize::MAX, |t| t.part_offset);
        robot.body.parts.iter().enumerate().find_map(|(k, p)| {
            q.bodies().contains(&p.body).then(|| {
                let link = if k >= tool_parts {
                    p.root_link + robot.desc.links.len()
                } else {
                    p.root_link
                };
                format!(
                    "link `{}` (quarantined by the solver)",
                    self.tagged_link_name(r, link)
                )
            })
        })
    }

    /// The first contact of the robot's links with something they may not touch.
    fn first_collision(&self, r: usize, allowed: &[usize]) -> Option<AbortReason> {
        self.robot_contacts(r, allowed, true)
            .into_iter()
            .next()
            .map(|(link, with)| AbortReason::Collision { link, with })
    }

    /// Contacts (penetrating) of the robot's links with anything but the robot itself and,
    /// for its support parts (wheels, feet), the floor and tables, and for its tool's links the
    /// `allowed` objects (those its gripper events name): `(link, what)`. Only the first when
    /// `first_only`.
    pub(crate) fn robot_contacts(
        &self,
        r: usize,
        allowed: &[usize],
        first_only: bool,
    ) -> Vec<(String, String)> {
        let robot = &self.robots[r];
        let tool_parts = robot.tool.as_ref().map_or(usize::MAX, |t| t.part_offset);
        let mut out = Vec::new();
        for (p, part) in robot.body.parts.iter().enumerate() {
            if part.fixed {
                continue;
            }
            for &c in &part.colliders {
                let own = self
                    .phys
                    .colliders
                    .get(c)
                    .and_then(|c| ColliderTag::decode(c.user_data));
                for pair in self.phys.narrow_phase.contact_pairs_with(c) {
                    let other = if pair.collider1 == c {
                        pair.collider2
                    } else {
                        pair.collider1
                    };
                    let other_tag = self
                        .phys
                        .colliders
                        .get(other)
                        .and_then(|c| ColliderTag::decode(c.user_data));
                    if matches!((own, other_tag), (
                        Some(ColliderTag::RobotLink { robot: a, .. }),
                        Some(ColliderTag::RobotLink { robot: b, .. }),
                    ) if a == b)
                    {
                        continue;
                    }
                    let touching = pair
                        .find_deepest_contact()
                        .is_some_and(|(_, contact)| contact.dist < 0.0);
                    if !touching {
                        continue;
                    }
                    let support = matches!(
                        other_tag,
                        Some(ColliderTag::Floor) | Some(ColliderTag::Surface(_))
                    );
                    if support && robot.support_parts.contains(&p) {
                        continue;
                    }
                    if p >= tool_parts
                        && matches!(other_tag, Some(ColliderTag::Object(o)) if allowed.contains(&(o as usize)))
                    {
                        continue;
                    }
                    let link = match own {
                        Some(ColliderTag::RobotLink { link, .. }) => {
                            self.tagged_link_name(r, link as usize)
                        }
                        _ => "?".to_owned(),
                    };
                    out.push((link, self.describe_collider(other_tag)));
                    if first_only {
                        return out;
                    }
                }
            }
        }
        out
    }

    pub(crate) fn build_report(
        &self,
        r: usize,
        monitor: Monitor,
        goal: Option<[f64; 2]>,
    ) -> ExecutionReport {
        let base = self.planar_base(r);
        let outcome = match monitor.abort {
            Some(reason) => Outcome::Aborted { reason },
            None if monitor.done => Outcome::Completed,
            None => Outcome::Aborted {
                reason: AbortReason::Timeout {
                    after_s: self.time_s - monitor.start_time,
                },
            },
        };
        ExecutionReport {
            robot_id: self.robots[r].id.clone(),
            outcome,
            tracking: monitor.tracker.figures(),
            clamped_targets: monitor.clamped,
            simulated_s: self.time_s - monitor.start_time,
            steps: self.steps - monitor.start_steps,
            final_joint_positions: self.robot_joint_positions(r),
            final_base_pose: base,
            final_goal_distance_m: goal.map(|g| (g[0] - base.x).hypot(g[1] - base.y)),
            samples: monitor.samples,
            grasps: {
                let mut g = monitor.grasps;
                g.extend(self.open_grasp_record(r));
                g
            },
            objects_moved: self.objects_moved(&monitor.object_starts),
        }
    }
}

impl TwinWorld {
    /// Dynamic objects that moved more than [`OBJECT_MOVED_M`] since `starts`.
    fn objects_moved(&self, starts: &[Option<[f64; 3]>]) -> Vec<ObjectMoved> {
        starts
            .iter()
            .enumerate()
            .filter_map(|(o, start)| {
                let start = (*start)?;
                let now: [f64; 3] = self.object_world_pose(o)?.translation.vector.into();
                let d = (0..3)
                    .map(|k| (now[k] - start[k]).powi(2))
                    .sum::<f64>()
                    .sqrt();
                (d > OBJECT_MOVED_M).then(|| ObjectMoved {
                    label: self.objects[o].label.clone(),
                    start_position: start,
                    final_position: now,
                })
            })
            .collect()
    }
}
