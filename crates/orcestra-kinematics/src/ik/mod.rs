//! Inverse kinematics: closed-form solvers for the UR3 (UR geometry) and the KR 600 (OPW
//! geometry), a damped-least-squares (Levenberg–Marquardt) solver for any chain, and the
//! cyclic-coordinate-descent baseline of the ORCESTRA paper.
//!
//! Targets are `base_from_tip` in the chain's base link. Every solver returns a joint vector
//! within the joint limits whose forward kinematics meets the target within
//! [`IkOptions::position_tolerance`] and [`IkOptions::rotation_tolerance`], or an [`IkError`].
//! No solver panics on outside input: NaN targets and wrong seeds are errors.

mod ccd;
mod closed_form;
mod dls;
mod opw;
mod ur;

use std::f64::consts::{PI, TAU};
use std::sync::OnceLock;
use std::time::Duration;

use nalgebra::{Isometry3, Point3, UnitQuaternion, Vector3};
use orcestra_plan::RobotModel;
use orcestra_robot_model::{JointLimits, RobotDescription, builtin_description, model_info};

use crate::chain::Chain;
use crate::error::KinematicsError;
use crate::reach::ReachShell;
use closed_form::ClosedForm;

pub(crate) use dls::descend_position;

/// What an IK solve should reach, in the chain's base frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum IkTarget {
    /// A full 6-D pose `base_from_tip`.
    Pose(Isometry3<f64>),
    /// A tip position only (orientation free): for reach checks and humanoid hands.
    Position(Point3<f64>),
}

impl IkTarget {
    /// Whether every number of the target is finite.
    pub fn is_finite(&self) -> bool {
        match self {
            IkTarget::Pose(p) => {
                p.translation.vector.iter().all(|v| v.is_finite())
                    && p.rotation.coords.iter().all(|v| v.is_finite())
            }
            IkTarget::Position(p) => p.coords.iter().all(|v| v.is_finite()),
        }
    }

    /// The target position.
    pub fn position(&self) -> Point3<f64> {
        match self {
            IkTarget::Pose(p) => Point3::from(p.translation.vector),
            IkTarget::Position(p) => *p,
        }
    }
}

/// Which solver to run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum SolverKind {
    /// Closed form when the arm has one (pose targets), otherwise [`SolverKind::Numeric`].
    #[default]
    Default,
    /// Damped least squares (Levenberg–Marquardt) with random restarts within the limits.
    Numeric,
    /// Cyclic coordinate descent, the ORCESTRA paper's baseline.
    Ccd,
}

/// Tolerances and budgets of an IK solve.
#[derive(Debug, Clone, PartialEq)]
pub struct IkOptions {
    /// Largest accepted tip position error, m (default 1e-5).
    pub position_tolerance: f64,
    /// Largest accepted tip rotation error, rad (default 1e-5; ignored for position targets).
    pub rotation_tolerance: f64,
    /// Wall-clock budget of the iterative solvers (default 5 ms); the closed form ignores it.
    pub timeout: Duration,
    /// Random restarts the iterative solvers may make after the seeded attempt (default 1000;
    /// the timeout usually ends the search first).
    pub max_restarts: usize,
    /// Seed of the restart generator, so solves are reproducible.
    pub seed_rng: u64,
}

impl Default for IkOptions {
    fn default() -> Self {
        IkOptions {
            position_tolerance: 1e-5,
            rotation_tolerance: 1e-5,
            timeout: Duration::from_millis(5),
            max_restarts: 1000,
            seed_rng: 0x0005_eed0_1c0f_fee5,
        }
    }
}

/// Why an IK solve gave no joint vector.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum IkError {
    /// The target holds NaN or infinite numbers (or a zero-length rotation quaternion).
    #[error("IK target is not finite")]
    NonFiniteTarget,
    /// The seed has the wrong number of joint values.
    #[error("IK seed has {got} joint values, the chain has {expected}")]
    WrongSeedLength {
        /// Degrees of freedom of the chain.
        expected: usize,
        /// Length of the seed.
        got: usize,
    },
    /// The seed holds a NaN or infinite value.
    #[error("IK seed value {index} is not finite")]
    NonFiniteSeed {
        /// Position in the seed.
        index: usize,
    },
    /// The target lies outside the workspace.
    #[error("IK target is outside the workspace by {distance:.4} m")]
    Unreachable {
        /// Distance from the target to the workspace, m (positive; for closed-form pose
        /// targets the wrist's distance from the positions the arm geometry allows).
        distance: f64,
    },
    /// The pose is reachable by the geometry, but no solution respects the joint limits.
    #[error("IK target is reachable only outside the joint limits")]
    NoSolutionWithinLimits,
    /// The iterative solver used all its restarts without meeting the tolerances.
    #[error("IK did not converge (best errors {position_error:.3e} m, {rotation_error:.3e} rad)")]
    NotConverged {
        /// Best position error reached, m.
        position_error: f64,
        /// Rotation error at that point, rad.
        rotation_error: f64,
    },
    /// The iterative solver ran out of time.
    #[error("IK timed out")]
    Timeout,
}

/// Position error (m) and rotation error (rad) of `actual` against `target`. The angle is
/// computed as `2·atan2(|v|, |w|)` of the relative quaternion, exact down to 1e-16 rad.
pub fn pose_error(target: &Isometry3<f64>, actual: &Isometry3<f64>) -> (f64, f64) {
    let position = (target.translation.vector - actual.translation.vector).norm();
    (
        position,
        rotation_error(&target.rotation, &actual.rotation).norm(),
    )
}

/// Rotation vector (axis · angle, base frame) turning `actual` onto `target`, shortest way.
pub(crate) fn rotation_error(
    target: &UnitQuaternion<f64>,
    actual: &UnitQuaternion<f64>,
) -> Vector3<f64> {
    let d = target * actual.inverse();
    let (w, v) = (d.w, d.imag());
    let s = v.norm();
    if s < 1e-300 {
        return Vector3::zeros();
    }
    let angle = 2.0 * s.atan2(w.abs());
    v * (angle / s) * w.signum()
}

/// Small deterministic generator for restarts and sampling (SplitMix64).
#[derive(Debug, Clone)]
pub(crate) struct SplitMix64(u64);

impl SplitMix64 {
    pub(crate) fn new(seed: u64) -> Self {
        SplitMix64(seed)
    }

    pub(crate) fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in `[0, 1)`.
    pub(crate) fn next_f64(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }
}

/// A joint vector drawn uniformly within the limits (continuous joints in `[-π, π)`,
/// unlimited prismatic joints in `[-1, 1)` m).
pub(crate) fn random_configuration(chain: &Chain, rng: &mut SplitMix64, q: &mut [f64]) {
    for (i, (value, l)) in q.iter_mut().zip(chain.limits()).enumerate() {
        let u = rng.next_f64();
        *value = if l.lower.is_finite() && l.upper.is_finite() {
            l.lower + u * (l.upper - l.lower)
        } else if chain.is_revolute(i) {
            -PI + TAU * u
        } else {
            -1.0 + 2.0 * u
        };
    }
}

/// `angle` shifted by whole turns to the value nearest `seed` that lies within `limits`,
/// or `None` when no shift lies within them.
pub(crate) fn nearest_turn(angle: f64, seed: f64, limits: &JointLimits) -> Option<f64> {
    let base = angle + TAU * ((seed - angle) / TAU).round();
    if limits.contains(base) {
        return Some(base);
    }
    let (first, second) = if base > seed {
        (base - TAU, base + TAU)
    } else {
        (base + TAU, base - TAU)
    };
    [first, second].into_iter().find(|v| limits.contains(*v))
}

/// Every whole-turn shift of `angle` within `limits`; for unlimited joints those in
/// `[-2π, 2π]`.
pub(crate) fn turn_variants(angle: f64, limits: &JointLimits) -> Vec<f64> {
    let lower = if limits.lower.is_finite() {
        limits.lower
    } else {
        -TAU
    };
    let upper = if limits.upper.is_finite() {
        limits.upper
    } else {
        TAU
    };
    let first = angle + TAU * ((lower - angle) / TAU).ceil();
    let mut out = Vec::new();
    let mut v = first;
    while v <= upper {
        if v >= lower {
            out.push(v);
        }
        v += TAU;
    }
    out
}

/// A chain plus its closed-form solver when it has one, and what the reach checks need.
#[derive(Debug, Clone)]
pub struct ArmKinematics {
    chain: Chain,
    closed_form: Option<ClosedForm>,
    /// Typical length of the arm (upper bound of its reach), m: scales position errors.
    length_scale: f64,
    shell: OnceLock<ReachShell>,
}

impl ArmKinematics {
    /// The arm of a built-in manipulator (`ur3`, `kr600_fortec`): its embedded URDF's chain
    /// `base_link -> tool0`, with the closed-form solver.
    pub fn for_model(model: &RobotModel) -> Result<ArmKinematics, KinematicsError> {
        let desc = builtin_description(model)
            .ok_or_else(|| KinematicsError::NotBuiltin(model.to_string()))??;
        Self::from_description(model, &desc)
    }

    /// The arm of `model` described by `desc` (e.g. a URDF loaded from disk): built-in
    /// manipulators get their catalogue base and tool links and their closed form, a custom
    /// model the chain from the root link to its `tip_link`, numeric only.
    pub fn from_description(
        model: &RobotModel,
        desc: &RobotDescription,
    ) -> Result<ArmKinematics, KinematicsError> {
        let (base, tip) = match (model_info(model), model) {
            (Some(info), _) => match info.tool_link {
                Some(tool) => (info.base_link.to_owned(), tool.to_owned()),
                None => return Err(KinematicsError::NotAnArm(model.to_string())),
            },
            (None, RobotModel::Custom { tip_link, .. }) => match tip_link {
                Some(tip) => (desc.links[desc.root_link].name.clone(), tip.clone()),
                None => return Err(KinematicsError::NotAnArm(model.to_string())),
            },
            (None, _) => return Err(KinematicsError::NotAnArm(model.to_string())),
        };
        let chain = Chain::from_description(desc, &base, &tip)?;
        Ok(Self::fitted(model, chain))
    }

    /// The arm of `model` described by `desc` with a tool on its tool link: every pose,
    /// target and solution is the tool centre point's, `flange_from_tcp` past the tool
    /// link (the closed forms absorb it as a fixed tip offset).
    pub fn from_description_with_tool(
        model: &RobotModel,
        desc: &RobotDescription,
        flange_from_tcp: &Isometry3<f64>,
        tcp_name: &str,
    ) -> Result<ArmKinematics, KinematicsError> {
        let arm = Self::from_description(model, desc)?;
        let chain = arm.chain.with_tip_offset(flange_from_tcp, tcp_name);
        Ok(Self::fitted(model, chain))
    }

    /// A chain with the closed form of `model` fitted to it, when it has one.
    fn fitted(model: &RobotModel, chain: Chain) -> ArmKinematics {
        let closed_form = match model {
            RobotModel::Ur3 => ClosedForm::ur3(&chain),
            RobotModel::Kr600Fortec => ClosedForm::kr600(&chain),
            _ => None,
        };
        let mut arm = Self::from_chain(chain);
        arm.closed_form = closed_form;
        arm
    }

    /// Any chain, numeric and CCD solvers only (custom URDFs, the G1's arms).
    pub fn from_chain(chain: Chain) -> ArmKinematics {
        let (_, bound) = chain.reach_bound();
        let length_scale = if bound.is_finite() && bound > 1e-6 {
            bound
        } else {
            1.0
        };
        ArmKinematics {
            chain,
            closed_form: None,
            length_scale,
            shell: OnceLock::new(),
        }
    }

    /// The kinematic chain.
    pub fn chain(&self) -> &Chain {
        &self.chain
    }

    /// Whether [`SolverKind::Default`] uses a closed-form solver for pose targets.
    pub fn has_closed_form(&self) -> bool {
        self.closed_form.is_some()
    }

    /// `base_from_tip` computed through the closed-form model (DH or OPW parameters with
    /// their frame offsets), for checking it against the URDF chain; `None` without one or
    /// for a joint vector of the wrong length.
    pub fn closed_form_fk(&self, q: &[f64]) -> Option<Isometry3<f64>> {
        let q: &[f64; 6] = q.try_into().ok()?;
        Some(self.closed_form.as_ref()?.fk(q))
    }

    /// The sampled reach shell around the shoulder (computed on first use).
    pub(crate) fn shell(&self) -> &ReachShell {
        self.shell
            .get_or_init(|| crate::reach::estimate_shell(&self.chain, self.length_scale))
    }

    /// Solves with [`SolverKind::Default`]: the solution nearest `seed` (joint space), within
    /// the limits.
    pub fn solve(
        &self,
        target: &IkTarget,
        seed: &[f64],
        options: &IkOptions,
    ) -> Result<Vec<f64>, IkError> {
        self.solve_with(SolverKind::Default, target, seed, options)
    }

    /// Solves with the given solver. Position targets always go to the iterative solvers
    /// (`Default` means `Numeric` then, with the 3-row Jacobian, seeded from `seed`, so the
    /// result stays near the seed's orientation).
    pub fn solve_with(
        &self,
        kind: SolverKind,
        target: &IkTarget,
        seed: &[f64],
        options: &IkOptions,
    ) -> Result<Vec<f64>, IkError> {
        if !target.is_finite() {
            return Err(IkError::NonFiniteTarget);
        }
        // Renormalise the rotation (a hand-built quaternion may drift off unit length).
        let target = &match target {
            IkTarget::Pose(p) => {
                let norm = p.rotation.coords.norm();
                if norm < 1e-9 {
                    return Err(IkError::NonFiniteTarget);
                }
                IkTarget::Pose(Isometry3::from_parts(
                    p.translation,
                    UnitQuaternion::new_unchecked(p.rotation.into_inner() / norm),
                ))
            }
            IkTarget::Position(p) => IkTarget::Position(*p),
        };
        if seed.len() != self.chain.dof() {
            return Err(IkError::WrongSeedLength {
                expected: self.chain.dof(),
                got: seed.len(),
            });
        }
        if let Some(index) = seed.iter().position(|v| !v.is_finite()) {
            return Err(IkError::NonFiniteSeed { index });
        }
        // Beyond the sum of the link offsets nothing can reach.
        let (shoulder, bound) = self.chain.reach_bound();
        let distance = (target.position() - shoulder).norm();
        if distance > bound * (1.0 + 1e-9) + 1e-12 {
            return Err(IkError::Unreachable {
                distance: distance - bound,
            });
        }
        let result = match (kind, target, &self.closed_form) {
            (SolverKind::Default, IkTarget::Pose(pose), Some(cf)) => {
                return cf.solve_nearest(&self.chain, pose, seed, options);
            }
            (SolverKind::Default | SolverKind::Numeric, _, _) => {
                dls::solve(&self.chain, target, seed, options, self.length_scale)
            }
            (SolverKind::Ccd, _, _) => {
                ccd::solve(&self.chain, target, seed, options, self.length_scale)
            }
        };
        result.map_err(|e| self.classify_failure(target, e))
    }

    /// Turns an iterative solver's failure into `Unreachable` when the target lies outside
    /// the sampled reach shell.
    fn classify_failure(&self, target: &IkTarget, error: IkError) -> IkError {
        if !matches!(error, IkError::NotConverged { .. } | IkError::Timeout) {
            return error;
        }
        let shell = self.shell();
        let d = (target.position() - shell.shoulder).norm();
        if d > shell.max_radius {
            IkError::Unreachable {
                distance: d - shell.max_radius,
            }
        } else if d < shell.min_radius {
            IkError::Unreachable {
                distance: shell.min_radius - d,
            }
        } else {
            error
        }
    }

    /// One closed-form solution of `base_from_tip` per IK branch (UR and OPW: up to 8),
    /// each shifted by whole turns nearest `seed` within the limits: the candidates a
    /// planner chooses a branch from. Empty without a closed form or when nothing reaches.
    pub fn branch_solutions(&self, base_from_tip: &Isometry3<f64>, seed: &[f64]) -> Vec<Vec<f64>> {
        match &self.closed_form {
            Some(cf) if seed.len() == 6 => cf.branches_near(&self.chain, base_from_tip, seed),
            _ => Vec::new(),
        }
    }

    /// Every closed-form solution of `base_from_tip` within the limits: all 8 branches (UR:
    /// shoulder left/right × elbow up/down × wrist flip; OPW: the same), each with every
    /// whole-turn shift the limits allow (unlimited joints: shifts within ±2π). Each is
    /// polished to FK error ≤ 1e-9 or dropped. Empty without a closed form or when nothing
    /// reaches.
    pub fn all_closed_form_solutions(&self, base_from_tip: &Isometry3<f64>) -> Vec<Vec<f64>> {
        match &self.closed_form {
            Some(cf) => cf.all_solutions(&self.chain, base_from_tip),
            None => Vec::new(),
        }
    }
}
