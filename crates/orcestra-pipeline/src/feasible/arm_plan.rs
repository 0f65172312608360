//! Joint-space planning for arms on the shared collision model: the collision predicate
//! the planner samples with (scene, other robots, the arm itself, the floor — the checks
//! of the validation sweep), the joint-space path through a plan's targets, the planned move
//! to an episode's `q0`, and the choice of start branch for a taught Cartesian path.

use std::time::Duration;

use nalgebra::{UnitQuaternion, Vector3};
use orcestra_kinematics::Chain;
use orcestra_kinematics::ik::ArmKinematics;
use orcestra_kinematics::planning::{
    JointPlan, JointPlanError, JointPlanOptions, JointTarget, RrtError, RrtOptions, ToolFreedom,
    plan_joint_path, rrt_connect,
};
use orcestra_kinematics::timing::{JointPath, TimingLimits, time_parameterize};
use orcestra_plan::{JointTrajectory, PlacedRobot, RejectionReason};
use orcestra_robot_model::RobotDescription;

use super::arm::{SWEEP_JOINT_STEP_RAD, floor_contact};
use super::attachments::Attachments;
use super::sweep::{self, SweepSpec};
use crate::scene_model::SceneModel;

/// Distance the joint-space planner keeps between the arm and the scene where it can, m:
/// where the planner chooses the path, it does not graze what it passes (the real cell's
/// calibration and the drives' tracking are not exact). Configurations within
/// [`orcestra_kinematics::planning::ENDPOINT_ZONE_RAD`] of a segment's ends (a target at an
/// object, a start beside one) keep only [`PLANNING_MIN_CLEARANCE_M`] (none at the start).
pub const PLANNING_CLEARANCE_M: f64 = 0.01;

/// Distance the joint-space planner keeps from the scene everywhere but at a segment's
/// start, its targets included, m: a planned path never ends touching an object.
pub const PLANNING_MIN_CLEARANCE_M: f64 = 0.003;

/// Settings of joint-space planning (part of the pipeline's options).
#[derive(Debug, Clone, PartialEq)]
pub struct PlanningOptions {
    /// Wall-clock budget of one plan's search, s (default 1 s): a plan that finds no path
    /// within it is refused with [`RejectionReason::PlannerTimeout`], never planned forever.
    pub budget: Duration,
    /// Half-angle of the cone around straight down that a position target's tool approach
    /// axis may lie in, rad (default 45°); the yaw about it is free.
    pub cone_half_angle_rad: f64,
    /// Whether a taught Cartesian path that no start branch makes feasible is offered as
    /// the joint-space path through the same waypoints (default true; off, the straight
    /// TCP path is all there is, as before joint-space planning).
    pub cartesian_fallback: bool,
}

impl Default for PlanningOptions {
    fn default() -> Self {
        PlanningOptions {
            budget: Duration::from_secs(1),
            cone_half_angle_rad: orcestra_kinematics::planning::DEFAULT_CONE_HALF_ANGLE_RAD,
            cartesian_fallback: true,
        }
    }
}

/// Why planning options cannot be planned with.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PlanningOptionsError {
    /// The time budget is zero or longer than a minute.
    #[error("planning budget {0:?} must lie in (0, 60 s]")]
    Budget(Duration),
    /// The tool cone's half-angle is not finite or outside [0, π/2].
    #[error("tool cone half-angle {0} rad must lie in [0, π/2]")]
    Cone(f64),
}

impl PlanningOptions {
    /// Refuses a zero or absurd budget and a cone outside [0°, 90°].
    pub fn check(&self) -> Result<(), PlanningOptionsError> {
        if self.budget.is_zero() || self.budget > Duration::from_secs(60) {
            return Err(PlanningOptionsError::Budget(self.budget));
        }
        let cone = self.cone_half_angle_rad;
        if !(cone.is_finite() && (0.0..=std::f64::consts::FRAC_PI_2).contains(&cone)) {
            return Err(PlanningOptionsError::Cone(cone));
        }
        Ok(())
    }
}

/// The arm's collision predicate: what the validation sweep checks at one configuration.
pub struct ArmCollision<'a> {
    model: &'a SceneModel,
    robot: &'a PlacedRobot,
    description: &'a RobotDescription,
    base_link: String,
    spec: SweepSpec,
    attachments: Attachments,
}

impl<'a> ArmCollision<'a> {
    /// The predicate for `robot`'s arm; own-link pairs already overlapping at
    /// `q_reference` are left out (modelling slack).
    pub fn new(
        model: &'a SceneModel,
        robot: &'a PlacedRobot,
        chain: &Chain,
        q_reference: &[f64],
    ) -> Result<ArmCollision<'a>, RejectionReason> {
        let description =
            model
                .description(&robot.id)
                .ok_or_else(|| RejectionReason::NotPlaced {
                    robot_id: robot.id.clone(),
                })?;
        if description.dof() != chain.dof() {
            return Err(RejectionReason::IkFailed {
                index: 0,
                detail: format!(
                    "the arm chain has {} joints but the robot {}: cannot sweep it",
                    chain.dof(),
                    description.dof()
                ),
            });
        }
        let moving = sweep::links_below_first_movable(description);
        let spec = SweepSpec {
            self_pairs: sweep::self_collision_pairs(description, q_reference, &moving),
            moving_links: moving,
        };
        Ok(ArmCollision {
            model,
            robot,
            description,
            base_link: chain.base_link().to_owned(),
            spec,
            attachments: Attachments::of(model, robot, q_reference)?,
        })
    }

    /// The tool and held object this predicate checks.
    pub fn attachments(&self) -> &Attachments {
        &self.attachments
    }

    /// The same predicate with another phase's attachments (an object held, or one the
    /// tool may touch).
    pub fn with_attachments(&self, attachments: Attachments) -> ArmCollision<'a> {
        ArmCollision {
            model: self.model,
            robot: self.robot,
            description: self.description,
            base_link: self.base_link.clone(),
            spec: self.spec.clone(),
            attachments,
        }
    }

    /// The first collision of the arm standing at `q` (reported at path sample `sample`):
    /// the scene, other robots, its own links, the floor.
    pub fn at(&self, sample: usize, q: &[f64]) -> Option<RejectionReason> {
        self.within(sample, q, 0.0)
    }

    /// [`ArmCollision::at`] with links closer than `clearance` (m) to the scene and the floor
    /// counted as hits (own-link pairs: overlap only).
    pub fn within(&self, sample: usize, q: &[f64], clearance: f64) -> Option<RejectionReason> {
        let poses = match self.model.world_link_poses(self.robot, &self.base_link, q) {
            Ok(p) => p,
            Err(e) => {
                return Some(RejectionReason::IkFailed {
                    index: 0,
                    detail: e.to_string(),
                });
            }
        };
        if let Some(reason) = sweep::check_configuration_within(
            self.model,
            self.robot,
            self.description,
            &poses,
            &self.spec,
            sample,
            clearance,
        ) {
            return Some(reason);
        }
        if let Some(reason) = self
            .attachments
            .check(self.model, self.robot, &poses, sample, clearance)
        {
            return Some(reason);
        }
        if let Some(link) =
            self.attachments
                .carried_hits_arm(self.description, &self.spec.moving_links, &poses)
        {
            return Some(RejectionReason::CarriedObjectCollision {
                label: self
                    .attachments
                    .carried
                    .as_ref()
                    .map(|c| c.label.clone())
                    .unwrap_or_default(),
                sample,
                with: format!("own link {link}"),
            });
        }
        let floor = orcestra_plan::Floor {
            height: self.model.scene().floor.height + clearance,
            ..self.model.scene().floor.clone()
        };
        floor_contact(self.description, &poses, &self.spec.moving_links, &floor).map(|link| {
            RejectionReason::Collision {
                sample,
                link: self.description.links[link].name.clone(),
                with: "floor".into(),
            }
        })
    }

    /// Whether the arm may stand at `q`.
    pub fn is_free(&self, q: &[f64]) -> bool {
        self.at(0, q).is_none()
    }

    /// What the arm hits or comes within [`PLANNING_MIN_CLEARANCE_M`] of at `q`, as (link,
    /// obstacle); empty strings when nothing.
    fn blocker(&self, q: &[f64]) -> (String, String) {
        match self.within(0, q, PLANNING_MIN_CLEARANCE_M) {
            Some(RejectionReason::Collision { link, with, .. }) => (link, with),
            _ => (String::new(), String::new()),
        }
    }
}

/// The tool freedom of `robot`'s arm: `tool0`'s z within the cone around the world's down.
pub fn tool_freedom(robot: &PlacedRobot, options: &PlanningOptions) -> ToolFreedom {
    let down_in_base = robot.world_from_base.rotation.inverse() * -Vector3::z();
    ToolFreedom {
        cone_half_angle_rad: options.cone_half_angle_rad,
        ..ToolFreedom::upright(down_in_base)
    }
}

/// A joint-space path and its trajectory.
pub struct JointSpaceMotion {
    /// The plan: segments, chosen configurations and orientations.
    pub plan: JointPlan,
    /// Its trajectory, timed at the plan's rate.
    pub trajectory: JointTrajectory,
}

/// Joint step at which the planner checks its segments with clearance, rad: twice the
/// validation sweep's step. The clearance covers the links' motion between two checks in
/// all but the tightest passages; the sweep of the final trajectory (every
/// [`SWEEP_JOINT_STEP_RAD`], no clearance) decides, and where it refuses a coarse plan the
/// plan is searched again at the sweep's own step.
pub const PLANNER_COARSE_STEP_RAD: f64 = 2.0 * SWEEP_JOINT_STEP_RAD;

/// Plans from `q_start` through `targets` in joint space, its segments checked every
/// `check_step_rad`, and times the path at `rate` (densified at the sweep's step).
#[allow(clippy::too_many_arguments)]
pub fn joint_space_motion(
    arm: &ArmKinematics,
    collision: &ArmCollision<'_>,
    q_start: &[f64],
    targets: &[JointTarget],
    freedom: &ToolFreedom,
    options: &PlanningOptions,
    rate: f64,
    check_step_rad: f64,
) -> Result<JointSpaceMotion, RejectionReason> {
    let plan_options = JointPlanOptions {
        rrt: RrtOptions {
            budget: options.budget,
            resolution_rad: check_step_rad,
            ..RrtOptions::default()
        },
        clearance_m: PLANNING_CLEARANCE_M,
        min_clearance_m: PLANNING_MIN_CLEARANCE_M,
        ..JointPlanOptions::default()
    };
    let mut collides = |q: &[f64], margin: f64| collision.within(0, q, margin).is_some();
    let plan = plan_joint_path(arm, q_start, targets, freedom, &plan_options, &mut collides)
        .map_err(|e| plan_reason(collision, q_start, e, options, freedom))?;
    let trajectory = time_vertices(arm.chain(), &plan.vertices(), rate)?;
    Ok(JointSpaceMotion { plan, trajectory })
}

/// The collision-free move from `q_current` to `q0` (an episode's start): straight in joint
/// space where that is free, else a sampled route; timed at `rate`.
pub fn move_to_configuration(
    chain: &Chain,
    collision: &ArmCollision<'_>,
    q_current: &[f64],
    q0: &[f64],
    options: &PlanningOptions,
    rate: f64,
) -> Result<JointTrajectory, RejectionReason> {
    if let Some(reason) = collision.at(0, q_current) {
        return Err(start_reason(reason));
    }
    if let Some(RejectionReason::Collision { link, with, .. }) = collision.at(0, q0) {
        return Err(RejectionReason::Collision {
            sample: 0,
            link,
            with: format!("{with} (at the start configuration q0)"),
        });
    }
    let rrt = RrtOptions {
        budget: options.budget,
        resolution_rad: SWEEP_JOINT_STEP_RAD,
        ..RrtOptions::default()
    };
    let (lower, upper) = bounds(chain);
    let mut is_free = |q: &[f64]| collision.is_free(q);
    let vertices = rrt_connect(
        q_current,
        &[q0.to_vec()],
        &lower,
        &upper,
        &rrt,
        &mut is_free,
    )
    .map_err(|e| {
        let (link, with) = collision.blocker(q0);
        match e {
            RrtError::Timeout { .. } => RejectionReason::PlannerTimeout {
                index: 0,
                budget_ms: options.budget.as_millis() as u64,
                blocked_by: format!("`{link}` on `{with}`"),
            },
            _ => RejectionReason::NoPath {
                index: 0,
                link,
                with,
            },
        }
    })?;
    time_vertices(chain, &vertices, rate)
}

/// Sampling bounds of a chain: its limits, unlimited joints within ±2π.
fn bounds(chain: &Chain) -> (Vec<f64>, Vec<f64>) {
    let tau = std::f64::consts::TAU;
    chain
        .limits()
        .iter()
        .map(|l| {
            (
                if l.lower.is_finite() { l.lower } else { -tau },
                if l.upper.is_finite() { l.upper } else { tau },
            )
        })
        .unzip()
}

/// The polyline through `vertices`, densified at the sweep step and timed at `rate`.
pub fn time_vertices(
    chain: &Chain,
    vertices: &[Vec<f64>],
    rate: f64,
) -> Result<JointTrajectory, RejectionReason> {
    let timing_error = |e: orcestra_kinematics::TimingError| RejectionReason::IkFailed {
        index: 0,
        detail: format!("the joint path cannot be timed: {e}"),
    };
    let limits = TimingLimits::from_joint_limits(chain.limits()).map_err(timing_error)?;
    let samples = orcestra_kinematics::planning::densify(vertices, SWEEP_JOINT_STEP_RAD);
    let path = JointPath::from_rows(&samples).map_err(timing_error)?;
    time_parameterize(chain.joint_names(), &path, &limits, rate).map_err(timing_error)
}

/// A collision at the start configuration as the operator's reason.
fn start_reason(reason: RejectionReason) -> RejectionReason {
    match reason {
        RejectionReason::Collision { link, with, .. } => {
            RejectionReason::StartInCollision { link, with }
        }
        other => other,
    }
}

/// A planning failure as a reason the operator can act on.
fn plan_reason(
    collision: &ArmCollision<'_>,
    q_start: &[f64],
    error: JointPlanError,
    options: &PlanningOptions,
    freedom: &ToolFreedom,
) -> RejectionReason {
    match error {
        JointPlanError::StartBlocked => match collision.at(0, q_start) {
            Some(reason) => start_reason(reason),
            None => RejectionReason::StartInCollision {
                link: String::new(),
                with: "an obstacle".into(),
            },
        },
        JointPlanError::Unreachable { index, distance } => {
            RejectionReason::Unreachable { index, distance }
        }
        JointPlanError::NoSolution { index } => RejectionReason::IkFailed {
            index,
            detail: format!(
                "its position is within reach, but no IK branch reaches it within the joint limits with the tool's approach within {:.0}° of straight down",
                freedom.cone_half_angle_rad.to_degrees()
            ),
        },
        JointPlanError::TargetBlocked { index, joints } => {
            let (link, with) = collision.blocker(&joints);
            RejectionReason::TargetBlocked { index, link, with }
        }
        JointPlanError::NoPath {
            index,
            blocked_at,
            source,
        } => {
            let (link, with) = collision.blocker(&blocked_at);
            match source {
                RrtError::Timeout { .. } => RejectionReason::PlannerTimeout {
                    index,
                    budget_ms: options.budget.as_millis() as u64,
                    blocked_by: format!("`{link}` on `{with}`"),
                },
                _ => RejectionReason::NoPath { index, link, with },
            }
        }
        JointPlanError::Invalid(detail) => RejectionReason::IkFailed { index: 0, detail },
    }
}

/// Base-frame targets of a plan for the joint-space planner.
pub fn joint_targets(
    waypoints: &[orcestra_kinematics::TcpWaypoint],
    recorded: &[Option<Vec<f64>>],
) -> Vec<JointTarget> {
    waypoints
        .iter()
        .enumerate()
        .map(|(i, w)| JointTarget {
            position: w.position,
            orientation: w.orientation,
            joints: recorded.get(i).cloned().flatten(),
        })
        .collect()
}

/// The orientation of a unit quaternion as `[x, y, z, w]`.
pub fn xyzw(q: &UnitQuaternion<f64>) -> [f64; 4] {
    [q.i, q.j, q.k, q.w]
}
