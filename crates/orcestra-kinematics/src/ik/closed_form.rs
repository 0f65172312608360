//! Glue between the URDF chain and the geometric closed forms ([`super::ur`],
//! [`super::opw`]): joint sign corrections and zero offsets, the constant frames between the
//! URDF base/tool links and the model's, branch choice nearest the seed with whole-turn
//! shifts, and Newton polishing against the URDF chain.

use std::f64::consts::{FRAC_PI_2, PI, TAU};

use nalgebra::Isometry3;

use super::dls::{pose_step, solve_spd};
use super::opw::OpwParams;
use super::ur::{self, UrParams};
use super::{
    IkError, IkOptions, SplitMix64, nearest_turn, pose_error, random_configuration, turn_variants,
};
use crate::chain::Chain;

/// Up to 8 solutions in model angles; `valid[b]` says whether branch `b` exists.
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct Branches {
    pub theta: [[f64; 6]; 8],
    pub valid: [bool; 8],
}

impl Branches {
    /// Each valid branch with every joint shifted by whole turns to the value nearest `seed`
    /// within `limits`; branches with a joint that no shift brings within them are left out.
    pub(crate) fn near<'a>(
        &'a self,
        seed: &'a [f64; 6],
        limits: &'a [orcestra_robot_model::JointLimits],
    ) -> impl Iterator<Item = [f64; 6]> + 'a {
        self.theta
            .iter()
            .zip(self.valid)
            .filter(|(_, v)| *v)
            .filter_map(move |(theta, _)| {
                let mut q = [0.0; 6];
                for i in 0..6 {
                    q[i] = nearest_turn(theta[i], seed[i], &limits[i])?;
                }
                Some(q)
            })
    }
}

/// Clamps to `[-1, 1]` (for `acos`/`asin` of values rounded just past the boundary).
pub(crate) fn clamp_unit(x: f64) -> f64 {
    x.clamp(-1.0, 1.0)
}

/// Wraps an angle into `(-π, π]`.
pub(crate) fn wrap(a: f64) -> f64 {
    let w = a - TAU * ((a + PI) / TAU).floor();
    if w <= -PI { w + TAU } else { w }
}

/// Which geometry a closed form solves.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Geometry {
    Ur(UrParams),
    Opw(OpwParams),
}

/// A closed-form solver fitted to a URDF chain: `base_from_tip = base_from_model ·
/// model_fk(θ) · model_tip_from_tip` with `θ_i = sign_i · q_i + offset_i`.
#[derive(Debug, Clone)]
pub(crate) struct ClosedForm {
    geometry: Geometry,
    base_from_model: Isometry3<f64>,
    model_tip_from_tip: Isometry3<f64>,
    signs: [f64; 6],
    offsets: [f64; 6],
}

/// FK errors above this are polished with Newton steps (m, rad) in `all_solutions`; `solve`
/// polishes above `min(1e-9, tolerance / 10)` (the UR3 URDF's rounded π/2 joint rotations
/// leave the DH model up to ~1e-9 off, so most UR3 solves need no polish at 1e-5).
const POLISH_ABOVE: f64 = 1e-10;
/// Newton polishing stops below these.
const POLISHED: f64 = 1e-12;
/// Solutions of `all_solutions` must meet the pose this well after polishing.
const ALL_SOLUTIONS_TOLERANCE: f64 = 1e-9;

impl ClosedForm {
    /// The UR3: standard UR DH; the DH base is the UR controller's `base`, which the
    /// catalogue places in `base_link` (yawed by π: the URDF's `base_link ->
    /// base_link_inertia` joint); joint signs +1, offsets 0.
    pub(crate) fn ur3(chain: &Chain) -> Option<ClosedForm> {
        let base_from_dh = orcestra_robot_model::model_info(&orcestra_plan::RobotModel::Ur3)?
            .base_link_from_controller_base();
        Self::fit(
            chain,
            Geometry::Ur(ur::UR3),
            base_from_dh,
            [1.0; 6],
            [0.0; 6],
            "ur3",
        )
    }

    /// The KR 600 R2830: OPW with a1 0.500, b 0, c1 1.045, c2 1.300, c3 1.025, c4 0.290 and
    /// the elbow offset 0.055 m (the data sheet's "a2 = -0.055" is the opposite sign
    /// convention: in the paper's FK with ψ3 = atan2(a2, c3) this URDF needs a2 = +0.055,
    /// the wrist centre 0.055 m below the A3 line in the KUKA home pose). The OPW base is
    /// `base_link` and the OPW flange is `tool0` (both identity, found numerically). URDF
    /// joints 1, 4 and 6 turn the other way (sign -1) and URDF joint 2 is zero with the upper
    /// arm horizontal (θ2 = q2 + π/2). Found by searching all signs and quarter-turn offsets
    /// against the URDF chain: the only match, to 2e-15.
    pub(crate) fn kr600(chain: &Chain) -> Option<ClosedForm> {
        let params = OpwParams {
            a1: 0.500,
            a2: 0.055,
            b: 0.0,
            c1: 1.045,
            c2: 1.300,
            c3: 1.025,
            c4: 0.290,
        };
        Self::fit(
            chain,
            Geometry::Opw(params),
            Isometry3::identity(),
            [-1.0, 1.0, 1.0, -1.0, 1.0, -1.0],
            [0.0, FRAC_PI_2, 0.0, 0.0, 0.0, 0.0],
            "kr600_fortec",
        )
    }

    /// Derives the tool offset from the zero configuration and checks the model against the
    /// chain at random configurations; `None` (numeric fallback, with a warning) when the
    /// URDF does not have this geometry.
    fn fit(
        chain: &Chain,
        geometry: Geometry,
        base_from_model: Isometry3<f64>,
        signs: [f64; 6],
        offsets: [f64; 6],
        name: &str,
    ) -> Option<ClosedForm> {
        if chain.dof() != 6 {
            tracing::warn!(
                name,
                dof = chain.dof(),
                "closed form needs 6 joints; numeric IK only"
            );
            return None;
        }
        let mut cf = ClosedForm {
            geometry,
            base_from_model,
            model_tip_from_tip: Isometry3::identity(),
            signs,
            offsets,
        };
        let zero = [0.0; 6];
        cf.model_tip_from_tip = cf.fk(&zero).inverse() * chain.fk(&zero);
        let mismatch = cf.mismatch(chain);
        if mismatch > 1e-6 {
            tracing::warn!(
                name,
                mismatch,
                "closed-form model does not match the URDF chain; numeric IK only"
            );
            return None;
        }
        Some(cf)
    }

    /// Largest position or rotation difference between model FK and chain FK over a few
    /// deterministic random configurations.
    pub(crate) fn mismatch(&self, chain: &Chain) -> f64 {
        let mut rng = SplitMix64::new(7);
        let mut q = [0.0; 6];
        let mut worst: f64 = 0.0;
        for _ in 0..32 {
            random_configuration(chain, &mut rng, &mut q);
            let (p, r) = pose_error(&chain.fk(&q), &self.fk(&q));
            worst = worst.max(p).max(r);
        }
        worst
    }

    fn theta(&self, q: &[f64; 6]) -> [f64; 6] {
        std::array::from_fn(|i| self.signs[i] * q[i] + self.offsets[i])
    }

    /// `base_from_tip` through the model.
    pub(crate) fn fk(&self, q: &[f64; 6]) -> Isometry3<f64> {
        let theta = self.theta(q);
        let model = match &self.geometry {
            Geometry::Ur(p) => p.fk(&theta),
            Geometry::Opw(p) => p.fk(&theta),
        };
        self.base_from_model * model * self.model_tip_from_tip
    }

    /// Branches in URDF joint angles (wrapped to `(-π, π]`); `hint` (joint angles) resolves
    /// the wrist singularity.
    fn branches(&self, base_from_tip: &Isometry3<f64>, hint: &[f64; 6]) -> Result<Branches, f64> {
        let model_target =
            self.base_from_model.inverse() * base_from_tip * self.model_tip_from_tip.inverse();
        let hint_theta = self.theta(hint);
        let mut b = match &self.geometry {
            Geometry::Ur(p) => p.solve(&model_target, &hint_theta)?,
            Geometry::Opw(p) => p.solve(&model_target, &hint_theta)?,
        };
        for theta in b.theta.iter_mut() {
            for (i, t) in theta.iter_mut().enumerate() {
                *t = wrap(self.signs[i] * (*t - self.offsets[i]));
            }
        }
        Ok(b)
    }

    /// The solution nearest `seed` within the limits, polished against the chain.
    pub(crate) fn solve_nearest(
        &self,
        chain: &Chain,
        target: &Isometry3<f64>,
        seed: &[f64],
        options: &IkOptions,
    ) -> Result<Vec<f64>, IkError> {
        let hint: [f64; 6] = std::array::from_fn(|i| seed[i]);
        let branches = self
            .branches(target, &hint)
            .map_err(|distance| IkError::Unreachable { distance })?;
        let limits = chain.limits();
        let mut candidates = [(f64::INFINITY, [0.0; 6]); 8];
        let mut count = 0;
        for q in branches.near(&hint, limits) {
            let d: f64 = q.iter().zip(seed).map(|(a, b)| (a - b) * (a - b)).sum();
            candidates[count] = (d, q);
            count += 1;
        }
        if count == 0 {
            return Err(IkError::NoSolutionWithinLimits);
        }
        let candidates = &mut candidates[..count];
        candidates.sort_unstable_by(|a, b| a.0.total_cmp(&b.0));
        let threshold = 1e-9_f64
            .min(0.1 * options.position_tolerance)
            .min(0.1 * options.rotation_tolerance);
        let mut best = (f64::INFINITY, f64::INFINITY);
        for (_, q) in candidates.iter_mut() {
            let (pe, re) = polish(chain, target, q, threshold);
            if pe <= options.position_tolerance
                && re <= options.rotation_tolerance
                && chain.within_limits(q)
            {
                return Ok(q.to_vec());
            }
            if pe + re < best.0 + best.1 {
                best = (pe, re);
            }
        }
        Err(IkError::NotConverged {
            position_error: best.0,
            rotation_error: best.1,
        })
    }

    /// Every branch with every whole-turn shift within the limits, polished.
    /// One solution per geometric branch (up to 8), each joint shifted by whole turns to
    /// the value nearest `seed` within the limits, polished against the chain; branches that
    /// coincide or fall outside the limits are dropped.
    pub(crate) fn branches_near(
        &self,
        chain: &Chain,
        target: &Isometry3<f64>,
        seed: &[f64],
    ) -> Vec<Vec<f64>> {
        let hint: [f64; 6] = std::array::from_fn(|i| seed.get(i).copied().unwrap_or(0.0));
        let Ok(branches) = self.branches(target, &hint) else {
            return Vec::new();
        };
        let limits = chain.limits();
        let mut out: Vec<Vec<f64>> = Vec::with_capacity(8);
        for mut q in branches.near(&hint, limits) {
            let (pe, re) = polish(chain, target, &mut q, POLISH_ABOVE);
            if pe > ALL_SOLUTIONS_TOLERANCE || re > ALL_SOLUTIONS_TOLERANCE {
                continue;
            }
            if !q.iter().zip(limits).all(|(v, l)| l.contains(*v)) {
                continue;
            }
            if out
                .iter()
                .any(|k| k.iter().zip(&q).all(|(a, b)| (a - b).abs() < 1e-9))
            {
                continue;
            }
            out.push(q.to_vec());
        }
        out
    }

    pub(crate) fn all_solutions(&self, chain: &Chain, target: &Isometry3<f64>) -> Vec<Vec<f64>> {
        let Ok(branches) = self.branches(target, &[0.0; 6]) else {
            return Vec::new();
        };
        let limits = chain.limits();
        let mut out: Vec<Vec<f64>> = Vec::new();
        // Branches that coincide (at singularities) are expanded once.
        let mut kept: Vec<[f64; 6]> = Vec::with_capacity(8);
        for (theta, _) in branches
            .theta
            .iter()
            .zip(branches.valid)
            .filter(|(_, v)| *v)
        {
            let mut q = *theta;
            let (pe, re) = polish(chain, target, &mut q, POLISH_ABOVE);
            if pe > ALL_SOLUTIONS_TOLERANCE || re > ALL_SOLUTIONS_TOLERANCE {
                continue;
            }
            let same = |k: &[f64; 6]| k.iter().zip(&q).all(|(a, b)| wrap(a - b).abs() < 1e-9);
            if kept.iter().any(same) {
                continue;
            }
            kept.push(q);
            let variants: Vec<Vec<f64>> = (0..6).map(|i| turn_variants(q[i], &limits[i])).collect();
            if variants.iter().any(|v| v.is_empty()) {
                continue;
            }
            // Cartesian product of the per-joint shifts.
            let mut index = [0usize; 6];
            loop {
                out.push((0..6).map(|i| variants[i][index[i]]).collect());
                let mut i = 0;
                while i < 6 {
                    index[i] += 1;
                    if index[i] < variants[i].len() {
                        break;
                    }
                    index[i] = 0;
                    i += 1;
                }
                if i == 6 {
                    break;
                }
            }
        }
        out
    }
}

/// Newton steps (lightly damped) against the chain until the FK error is below
/// [`POLISHED`], at most three, only when it is above `threshold`. Returns the final
/// position and rotation errors; keeps the better of before/after.
fn polish(chain: &Chain, target: &Isometry3<f64>, q: &mut [f64; 6], threshold: f64) -> (f64, f64) {
    let mut errors = pose_error(target, &chain.fk(q));
    if errors.0 <= threshold && errors.1 <= threshold {
        return errors;
    }
    let mut frames = Vec::with_capacity(7);
    let mut columns = [[0.0; 6]; 6];
    for _ in 0..3 {
        chain.link_frames_into(q, &mut frames);
        chain.jacobian_columns(&frames, &mut columns);
        let (e, _, _) = pose_step(target, &frames[6]);
        let mut a = [[0.0; 6]; 6];
        for r in 0..6 {
            for c in 0..6 {
                a[r][c] = (0..6).map(|k| columns[k][r] * columns[k][c]).sum();
            }
            a[r][r] += 1e-14;
        }
        let mut y = e;
        if !solve_spd(&mut a, &mut y, 6) {
            break;
        }
        let mut trial = *q;
        for (k, t) in trial.iter_mut().enumerate() {
            *t += (0..6).map(|r| columns[k][r] * y[r]).sum::<f64>();
        }
        let trial_errors = pose_error(target, &chain.fk(&trial));
        if trial_errors.0 + trial_errors.1 >= errors.0 + errors.1 {
            break;
        }
        *q = trial;
        errors = trial_errors;
        if errors.0 <= POLISHED && errors.1 <= POLISHED {
            break;
        }
    }
    errors
}
