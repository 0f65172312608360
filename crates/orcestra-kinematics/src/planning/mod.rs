//! Joint-space planning between targets: IK at every target over all branches and the
//! orientations the tool allows, a branch sequence chosen for continuity and short joint
//! travel, a straight joint-space segment where it is free, else RRT-Connect
//! ([`rrt`]) with shortcutting.
//!
//! Geometry stays with the caller: `is_free(q)` says whether the arm may stand in `q` (the
//! pipeline asks the shared collision model). The plan's segments are checked at
//! [`RrtOptions::resolution_rad`], the step validation sweeps at.
//!
//! Cost of a candidate: the time a synchronised joint move from the previous configuration
//! needs at full speed, `max_j |Δq_j| / v_max_j`, plus a small share of the summed travel
//! as a tie-break: the shortest move, which keeps the arm on its branch where that works.

pub mod rrt;
pub mod targets;

use std::time::{Duration, Instant};

use nalgebra::{Point3, UnitQuaternion};

pub use rrt::{RrtError, RrtOptions, densify, max_abs_difference, rrt_connect, segment_free};
pub use targets::{DEFAULT_CONE_HALF_ANGLE_RAD, ToolFreedom, ik_candidates};

use crate::ik::{ArmKinematics, IkOptions};
use crate::reach::reach_check;

/// One target of a joint-space plan, in the arm's base frame.
#[derive(Debug, Clone, PartialEq)]
pub struct JointTarget {
    /// Tool centre point position.
    pub position: Point3<f64>,
    /// An exact orientation (a 6-D target), or `None`: free within the [`ToolFreedom`].
    pub orientation: Option<UnitQuaternion<f64>>,
    /// A configuration chosen before (an episode's record): tried first when it reaches the
    /// target, so a replay drives the same branch.
    pub joints: Option<Vec<f64>>,
}

/// Settings of a joint-space plan.
#[derive(Debug, Clone, PartialEq)]
pub struct JointPlanOptions {
    /// The sampling planner's settings; its budget is the whole plan's.
    pub rrt: RrtOptions,
    /// Free candidates whose straight segment is tried before sampling (default 4).
    pub straight_tries: usize,
    /// Free candidates the sampling planner may end at (default 6).
    pub sampled_goals: usize,
    /// Yaw samples about the approach axis (default 24: every 15°).
    pub yaw_steps: usize,
    /// IK tolerances of the numeric solver (chains without a closed form).
    pub ik: IkOptions,
    /// Seeded restarts per orientation of the numeric solver (default 2).
    pub numeric_restarts: usize,
    /// Clearance kept from obstacles along the path where a route with it exists, m
    /// (default 0.01).
    pub clearance_m: f64,
    /// Clearance kept everywhere but right at the start, targets included, m (default
    /// 0.003).
    pub min_clearance_m: f64,
}

impl Default for JointPlanOptions {
    fn default() -> Self {
        JointPlanOptions {
            rrt: RrtOptions::default(),
            straight_tries: 4,
            sampled_goals: 6,
            yaw_steps: 24,
            ik: IkOptions::default(),
            numeric_restarts: 2,
            clearance_m: 0.01,
            min_clearance_m: 0.003,
        }
    }
}

/// How one segment of a plan was found.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SegmentKind {
    /// A straight line in joint space.
    Straight,
    /// Found by RRT-Connect and shortcut.
    Sampled,
}

/// The path to one target: joint-space vertices joined by free straight segments.
#[derive(Debug, Clone, PartialEq)]
pub struct PlannedSegment {
    /// Vertices, the previous configuration first and the target's last.
    pub vertices: Vec<Vec<f64>>,
    /// How it was found.
    pub kind: SegmentKind,
}

/// A joint-space plan through targets.
#[derive(Debug, Clone, PartialEq)]
pub struct JointPlan {
    /// One segment per target.
    pub segments: Vec<PlannedSegment>,
    /// The configuration chosen at each target.
    pub target_joints: Vec<Vec<f64>>,
    /// The tool orientation chosen at each target (base frame).
    pub target_orientations: Vec<UnitQuaternion<f64>>,
}

impl JointPlan {
    /// Every vertex in order, the start first, no vertex repeated.
    pub fn vertices(&self) -> Vec<Vec<f64>> {
        let mut out: Vec<Vec<f64>> = Vec::new();
        for segment in &self.segments {
            for v in &segment.vertices {
                if out.last() != Some(v) {
                    out.push(v.clone());
                }
            }
        }
        out
    }

    /// The path sampled at most `resolution` apart in every joint (what validation sweeps
    /// and the trajectory is timed over).
    pub fn densified(&self, resolution: f64) -> Vec<Vec<f64>> {
        densify(&self.vertices(), resolution)
    }
}

/// Why no joint-space plan was found. Target indices refer to the caller's slice.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum JointPlanError {
    /// The start configuration is not free.
    #[error("the start configuration is in collision")]
    StartBlocked,
    /// No IK branch reaches the target's position.
    #[error("target {index} is {:.0} mm outside the workspace", distance * 1000.0)]
    Unreachable {
        /// Target index.
        index: usize,
        /// Distance outside the workspace, m.
        distance: f64,
    },
    /// The position is within reach, but no allowed orientation has a solution within the
    /// joint limits.
    #[error("target {index} is within reach, but not with an allowed tool orientation")]
    NoSolution {
        /// Target index.
        index: usize,
    },
    /// Every IK solution at the target collides; `joints` is the shortest one.
    #[error("every IK solution at target {index} collides")]
    TargetBlocked {
        /// Target index.
        index: usize,
        /// The shortest candidate, for naming what it hits.
        joints: Vec<f64>,
    },
    /// The sampling planner found no collision-free route; `blocked_at` is the first
    /// configuration that blocks the straight segment to the best candidate.
    #[error("no collision-free path to target {index}: {source}")]
    NoPath {
        /// Target index.
        index: usize,
        /// Where the straight segment is blocked.
        blocked_at: Vec<f64>,
        /// The planner's reason (timeout or samples exhausted).
        source: RrtError,
    },
    /// A joint vector of the wrong length, a NaN, or a target that is not finite.
    #[error("invalid planning input: {0}")]
    Invalid(String),
}

/// Joint-space distance (max norm, rad) from a segment's ends within which a configuration
/// need only be collision-free, not clear (see [`plan_joint_path`]): a target beside an
/// object is reached, and a start beside one is left, without the clearance.
pub const ENDPOINT_ZONE_RAD: f64 = 0.1;

/// A candidate configuration at a target: its cost, joints and tool orientation.
type Candidate = (f64, Vec<f64>, UnitQuaternion<f64>);

/// Plans from `q_start` through `targets` in joint space (see the module docs).
///
/// `collides(q, margin)`: whether the arm at `q` comes within `margin` (m) of an obstacle
/// (0: touches or overlaps one). Target configurations keep
/// [`JointPlanOptions::clearance_m`] where one does, else
/// [`JointPlanOptions::min_clearance_m`]; segments keep the clearance except within
/// [`ENDPOINT_ZONE_RAD`] of their ends (the minimum clearance near the target, none near
/// the start, which may stand beside an object). Where no route keeps the clearance, the
/// search is repeated with the minimum.
pub fn plan_joint_path(
    arm: &ArmKinematics,
    q_start: &[f64],
    targets: &[JointTarget],
    freedom: &ToolFreedom,
    options: &JointPlanOptions,
    collides: &mut dyn FnMut(&[f64], f64) -> bool,
) -> Result<JointPlan, JointPlanError> {
    let chain = arm.chain();
    chain
        .check(q_start)
        .map_err(|e| JointPlanError::Invalid(e.to_string()))?;
    if collides(q_start, 0.0) {
        return Err(JointPlanError::StartBlocked);
    }
    let query = TargetQuery {
        arm,
        freedom,
        options,
        weights: chain
            .limits()
            .iter()
            .map(|l| {
                if l.velocity.is_finite() && l.velocity > 0.0 {
                    1.0 / l.velocity
                } else {
                    1.0
                }
            })
            .collect(),
        started: Instant::now(),
    };
    let mut plan = JointPlan {
        segments: Vec::with_capacity(targets.len()),
        target_joints: Vec::with_capacity(targets.len()),
        target_orientations: Vec::with_capacity(targets.len()),
    };
    let mut q_prev = q_start.to_vec();
    for (index, target) in targets.iter().enumerate() {
        if !target.position.coords.iter().all(|v| v.is_finite()) {
            return Err(JointPlanError::Invalid(format!(
                "target {index} is not finite"
            )));
        }
        let (segment, q, o) = query.plan_target(index, target, &q_prev, collides)?;
        plan.segments.push(segment);
        plan.target_joints.push(q.clone());
        plan.target_orientations.push(o);
        q_prev = q;
    }
    Ok(plan)
}

/// What every target of one plan shares: the arm, the tool's freedom, the settings, the
/// joints' travel-time weights and the budget's start.
struct TargetQuery<'a> {
    arm: &'a ArmKinematics,
    freedom: &'a ToolFreedom,
    options: &'a JointPlanOptions,
    weights: Vec<f64>,
    started: Instant,
}

/// A segment to a target, the configuration reached there and the tool orientation.
type Found = (PlannedSegment, Vec<f64>, UnitQuaternion<f64>);

impl TargetQuery<'_> {
    /// What is left of the plan's budget.
    fn budget_left(&self) -> Duration {
        self.options
            .rrt
            .budget
            .saturating_sub(self.started.elapsed())
    }

    /// The route from `q_prev` to target `index`: first straight segments to the
    /// straight-down tier (and the recorded configuration) — the usual case, at the cost of
    /// one tier's IK — then the tilted tiers' straight segments and sampling to the best of
    /// all, with the clearance and, failing that, the minimum clearance.
    fn plan_target(
        &self,
        index: usize,
        target: &JointTarget,
        q_prev: &[f64],
        collides: &mut dyn FnMut(&[f64], f64) -> bool,
    ) -> Result<Found, JointPlanError> {
        let (arm, options) = (self.arm, self.options);
        let tiers = orientation_tiers(arm, target, q_prev, self.freedom, options);
        let candidates = |tier: &[UnitQuaternion<f64>]| {
            tier_candidates(arm, &target.position, tier, q_prev, options, &self.weights)
        };
        let search = |candidates: &[Candidate],
                      clearance: f64,
                      sampling: bool,
                      collides: &mut dyn FnMut(&[f64], f64) -> bool| {
            search_target(
                index,
                q_prev,
                candidates,
                arm.chain().limits(),
                options,
                self.budget_left(),
                clearance,
                sampling,
                collides,
            )
        };
        let mut first: Vec<Candidate> = recorded_candidate(arm, target).into_iter().collect();
        first.extend(candidates(&tiers[0]));
        if !first.is_empty()
            && let Ok(found) = search(&first, options.clearance_m, false, collides)
        {
            return Ok(found);
        }
        let mut all: Vec<Candidate> = tiers[1..].iter().flat_map(|t| candidates(t)).collect();
        all.extend(first);
        if all.is_empty() {
            let reach = reach_check(arm, &target.position);
            return Err(if reach.reachable {
                JointPlanError::NoSolution { index }
            } else {
                JointPlanError::Unreachable {
                    index,
                    distance: reach.distance_outside,
                }
            });
        }
        match search(&all, options.clearance_m, true, collides) {
            Err(JointPlanError::NoPath { .. })
                if self.budget_left() > Duration::ZERO
                    && options.min_clearance_m < options.clearance_m =>
            {
                search(&all, options.min_clearance_m, true, collides)
            }
            other => other,
        }
    }
}

/// Cost of moving from `a` to `b`: the synchronised move's time at full speed plus a
/// twentieth of the summed joint times (see the module docs).
fn travel_cost(a: &[f64], b: &[f64], weights: &[f64]) -> f64 {
    let mut worst = 0.0_f64;
    let mut sum = 0.0;
    for ((x, y), w) in a.iter().zip(b).zip(weights) {
        let t = (x - y).abs() * w;
        worst = worst.max(t);
        sum += t;
    }
    worst + 0.05 * sum
}

/// The orientations a target allows, in tiers: its exact orientation, or the tool
/// freedom's tiers around the previous tool orientation.
fn orientation_tiers(
    arm: &ArmKinematics,
    target: &JointTarget,
    q_prev: &[f64],
    freedom: &ToolFreedom,
    options: &JointPlanOptions,
) -> Vec<Vec<UnitQuaternion<f64>>> {
    match target.orientation {
        Some(o) => vec![vec![o]],
        None => {
            let yaw_steps = if arm.has_closed_form() {
                options.yaw_steps
            } else {
                (options.yaw_steps / 3).max(4)
            };
            let preferred = arm.chain().fk(q_prev).rotation;
            freedom.orientation_tiers(Some(&preferred), yaw_steps)
        }
    }
}

/// The configuration recorded for the target, when it is within the limits and reaches the
/// target (position within 0.1 mm, orientation within 1 mrad when exact).
fn recorded_candidate(arm: &ArmKinematics, target: &JointTarget) -> Option<Candidate> {
    let chain = arm.chain();
    let q = target.joints.as_ref()?;
    if q.len() != chain.dof() || !chain.within_limits(q) {
        return None;
    }
    let tcp = chain.fk(q);
    let reaches = (tcp.translation.vector - target.position.coords).norm() < 1e-4
        && target
            .orientation
            .is_none_or(|o| tcp.rotation.angle_to(&o) < 1e-3);
    reaches.then(|| (f64::NEG_INFINITY, q.clone(), tcp.rotation))
}

/// Every IK solution at the target over one tier of orientations, cheapest first.
fn tier_candidates(
    arm: &ArmKinematics,
    position: &Point3<f64>,
    tier: &[UnitQuaternion<f64>],
    q_prev: &[f64],
    options: &JointPlanOptions,
    weights: &[f64],
) -> Vec<Candidate> {
    let mut out: Vec<Candidate> = Vec::new();
    for o in tier {
        for q in ik_candidates(
            arm,
            position,
            o,
            q_prev,
            options.numeric_restarts,
            &options.ik,
        ) {
            out.push((travel_cost(q_prev, &q, weights), q, *o));
        }
    }
    out.sort_by(|a, b| a.0.total_cmp(&b.0));
    out
}

/// The route from `q_prev` to one of the candidates: a straight segment to one of the
/// cheapest usable candidates, else RRT-Connect to several. Candidates keep `clearance`
/// (falling back to the minimum when none does); segments keep it away from their ends.
#[allow(clippy::too_many_arguments)]
fn search_target(
    index: usize,
    q_prev: &[f64],
    candidates: &[Candidate],
    limits: &[orcestra_robot_model::JointLimits],
    options: &JointPlanOptions,
    budget: Duration,
    clearance: f64,
    sampling: bool,
    collides: &mut dyn FnMut(&[f64], f64) -> bool,
) -> Result<Found, JointPlanError> {
    let min = options.min_clearance_m.min(clearance);
    let mut usable: Vec<&Candidate> = Vec::new();
    for target_clearance in [clearance, min] {
        let mut tries = 0;
        for candidate in candidates {
            let q = &candidate.1;
            if usable.iter().any(|u| &u.1 == q) || collides(q, target_clearance) {
                continue;
            }
            if tries < options.straight_tries {
                tries += 1;
                let goal = [q.clone()];
                let mut guarded = guard(q_prev, &goal, clearance, min, collides);
                if segment_free(q_prev, q, options.rrt.resolution_rad, &mut guarded) {
                    let segment = PlannedSegment {
                        vertices: vec![q_prev.to_vec(), q.clone()],
                        kind: SegmentKind::Straight,
                    };
                    return Ok((segment, q.clone(), candidate.2));
                }
            }
            usable.push(candidate);
            if usable.len() >= options.sampled_goals {
                break;
            }
        }
        if !usable.is_empty() || target_clearance <= min {
            break;
        }
    }
    if usable.is_empty() {
        return Err(JointPlanError::TargetBlocked {
            index,
            joints: candidates[0].1.clone(),
        });
    }
    sample_route(
        index, q_prev, &usable, limits, options, budget, clearance, sampling, collides,
    )
}

/// RRT-Connect from `q_prev` to the `usable` candidates (see [`search_target`]); without
/// `sampling`, the refusal at once.
#[allow(clippy::too_many_arguments)]
fn sample_route(
    index: usize,
    q_prev: &[f64],
    usable: &[&Candidate],
    limits: &[orcestra_robot_model::JointLimits],
    options: &JointPlanOptions,
    budget: Duration,
    clearance: f64,
    sampling: bool,
    collides: &mut dyn FnMut(&[f64], f64) -> bool,
) -> Result<Found, JointPlanError> {
    let min = options.min_clearance_m.min(clearance);
    let goals: Vec<Vec<f64>> = usable.iter().map(|c| c.1.clone()).collect();
    let timeout = |samples| RrtError::Timeout {
        budget_ms: options.rrt.budget.as_millis() as u64,
        samples,
    };
    let no_path = |collides: &mut dyn FnMut(&[f64], f64) -> bool, source| {
        let mut blocked = |q: &[f64]| !collides(q, min);
        JointPlanError::NoPath {
            index,
            blocked_at: first_blocked(q_prev, &goals[0], &options.rrt, &mut blocked),
            source,
        }
    };
    if !sampling {
        return Err(no_path(collides, RrtError::Exhausted { samples: 0 }));
    }
    if budget == Duration::ZERO {
        return Err(no_path(collides, timeout(0)));
    }
    let (lower, upper) = sampling_bounds(limits, q_prev, &goals);
    let rrt_options = RrtOptions {
        budget,
        seed: options.rrt.seed ^ (index as u64).wrapping_mul(0x9e37_79b9),
        ..options.rrt.clone()
    };
    let result = {
        let mut guarded = guard(q_prev, &goals, clearance, min, collides);
        rrt_connect(q_prev, &goals, &lower, &upper, &rrt_options, &mut guarded)
    };
    match result {
        Ok(vertices) => {
            let end = vertices.last().cloned().unwrap_or_default();
            let o = usable
                .iter()
                .find(|c| c.1 == end)
                .map_or(usable[0].2, |c| c.2);
            let segment = PlannedSegment {
                vertices,
                kind: SegmentKind::Sampled,
            };
            Ok((segment, end, o))
        }
        Err(source) => {
            let source = match source {
                RrtError::Timeout { samples, .. } => timeout(samples),
                other => other,
            };
            Err(no_path(collides, source))
        }
    }
}

/// The free-configuration predicate of a segment search: within [`ENDPOINT_ZONE_RAD`] of
/// the start no collision, of a goal the minimum clearance `min`, elsewhere `clearance`.
fn guard<'a>(
    start: &'a [f64],
    goals: &'a [Vec<f64>],
    clearance: f64,
    min: f64,
    collides: &'a mut dyn FnMut(&[f64], f64) -> bool,
) -> impl FnMut(&[f64]) -> bool + 'a {
    move |q: &[f64]| {
        let margin = if max_abs_difference(q, start) < ENDPOINT_ZONE_RAD {
            0.0
        } else if goals
            .iter()
            .any(|g| max_abs_difference(q, g) < ENDPOINT_ZONE_RAD)
        {
            min
        } else {
            clearance
        };
        !collides(q, margin)
    }
}

/// Sampling box: a half turn beyond the start and goals in every joint, within the limits
/// (unlimited joints: within two turns of the start).
fn sampling_bounds(
    limits: &[orcestra_robot_model::JointLimits],
    start: &[f64],
    goals: &[Vec<f64>],
) -> (Vec<f64>, Vec<f64>) {
    let margin = std::f64::consts::PI;
    limits
        .iter()
        .enumerate()
        .map(|(j, l)| {
            let lo = goals.iter().map(|g| g[j]).fold(start[j], f64::min) - margin;
            let hi = goals.iter().map(|g| g[j]).fold(start[j], f64::max) + margin;
            let lower = if l.lower.is_finite() {
                lo.max(l.lower)
            } else {
                lo
            };
            let upper = if l.upper.is_finite() {
                hi.min(l.upper)
            } else {
                hi
            };
            (lower, upper.max(lower))
        })
        .unzip()
}

/// The first configuration on `a → b` that is not free (`b` when none is found).
fn first_blocked(
    a: &[f64],
    b: &[f64],
    options: &RrtOptions,
    is_free: &mut dyn FnMut(&[f64]) -> bool,
) -> Vec<f64> {
    let span = max_abs_difference(a, b);
    let steps = (span / options.resolution_rad).ceil().max(1.0) as usize;
    for k in 1..=steps {
        let t = k as f64 / steps as f64;
        let q: Vec<f64> = a.iter().zip(b).map(|(x, y)| x + t * (y - x)).collect();
        if !is_free(&q) {
            return q;
        }
    }
    b.to_vec()
}
