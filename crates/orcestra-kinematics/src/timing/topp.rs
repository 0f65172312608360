//! The TOPP-RA style pass behind [`super::time_parameterize`]: per-segment constraints on
//! `(x = ṡ², u)` from the joint acceleration limits, a backward pass for the controllable
//! set, a forward pass from rest, and refinement until the sampled accelerations hold.

use super::*;

/// A band `|u + h·x| ≤ c` on the path acceleration (one joint's limit at one sample).
#[derive(Debug, Clone, Copy)]
struct Band {
    h: f64,
    c: f64,
}

/// The constraints of one segment on (x, u): acceleration bands, `x + 2u ∈ [0, x_next_max]`
/// and a bound on x alone (from rows without u).
#[derive(Debug, Default)]
struct SegmentBounds {
    bands: Vec<Band>,
    x_next_max: f64,
    x_max: f64,
}

impl SegmentBounds {
    /// Adds `|alpha·x + beta·u| ≤ gamma` (`gamma > 0`, so x = u = 0 stays feasible).
    fn push(&mut self, alpha: f64, beta: f64, gamma: f64) {
        if beta.abs() < 1e-300 {
            if alpha != 0.0 {
                self.x_max = self.x_max.min(gamma / alpha.abs());
            }
            return;
        }
        self.bands.push(Band {
            h: alpha / beta,
            c: gamma / beta.abs(),
        });
    }

    /// Largest lower and smallest upper bound on u at x, and the slope d(upper − lower)/dx
    /// of the active pieces.
    fn interval(&self, x: f64) -> (f64, f64, f64) {
        let (mut lo, mut lo_h) = (-0.5 * x, 0.5);
        let (mut hi, mut hi_h) = (0.5 * (self.x_next_max - x), 0.5);
        for b in &self.bands {
            let centre = -b.h * x;
            if centre - b.c > lo {
                (lo, lo_h) = (centre - b.c, b.h);
            }
            if centre + b.c < hi {
                (hi, hi_h) = (centre + b.c, b.h);
            }
        }
        (lo, hi, lo_h - hi_h)
    }

    /// Smallest upper bound on u at x.
    fn upper(&self, x: f64) -> f64 {
        self.bands
            .iter()
            .map(|b| b.c - b.h * x)
            .fold(0.5 * (self.x_next_max - x), f64::min)
    }

    /// Largest x in [0, cap] for which some u satisfies the constraints.
    ///
    /// φ(x) = min upper − max lower is concave with φ(0) ≥ 0, so Newton steps from the right
    /// on its active pieces converge monotonically to its largest root in a few steps.
    fn max_feasible_x(&self, cap: f64) -> f64 {
        let mut x = cap.min(self.x_max);
        for _ in 0..64 {
            let (lo, hi, slope) = self.interval(x);
            if lo <= hi + 1e-12 * lo.abs().max(hi.abs()).max(1.0) {
                return x;
            }
            if slope >= 0.0 {
                return 0.0;
            }
            let next = (x - (hi - lo) / slope).max(0.0);
            if next >= x {
                return x; // at the root, to rounding
            }
            x = next;
        }
        0.0
    }
}

/// Per-sample path derivatives: `q'` (central difference) and `q''` (second difference).
struct Derivatives {
    first: Vec<f64>,
    second: Vec<f64>,
    /// Largest `ṡ²` the velocity limits allow at each sample.
    x_velocity: Vec<f64>,
}

fn derivatives(path: &JointPath, limits: &TimingLimits) -> Derivatives {
    let (n, dof) = (path.len(), path.dof);
    let mut first = vec![0.0; n * dof];
    let mut second = vec![0.0; n * dof];
    let mut x_velocity = vec![f64::INFINITY; n];
    for i in 0..n {
        for j in 0..dof {
            let back = (i > 0).then(|| path.row(i)[j] - path.row(i - 1)[j]);
            let fwd = (i + 1 < n).then(|| path.row(i + 1)[j] - path.row(i)[j]);
            let (d1, d2, m) = match (back, fwd) {
                (Some(b), Some(f)) => (0.5 * (b + f), f - b, b.abs().max(f.abs())),
                (Some(b), None) => (b, 0.0, b.abs()),
                (None, Some(f)) => (f, 0.0, f.abs()),
                (None, None) => (0.0, 0.0, 0.0),
            };
            first[i * dof + j] = d1;
            second[i * dof + j] = d2;
            if m > 0.0 {
                let bound = limits.velocity[j] / m;
                x_velocity[i] = x_velocity[i].min(bound * bound);
            }
        }
    }
    Derivatives {
        first,
        second,
        x_velocity,
    }
}

/// Constraints on (x_i, u_i) for segment i: acceleration limits at samples i and i + 1
/// (`x_{i+1} = x_i + 2u_i`) and `0 ≤ x_{i+1} ≤ x_next_max`.
fn segment_constraints(
    d: &Derivatives,
    limits: &TimingLimits,
    i: usize,
    x_next_max: f64,
    out: &mut SegmentBounds,
) {
    out.bands.clear();
    out.x_next_max = x_next_max;
    out.x_max = f64::INFINITY;
    let dof = limits.dof();
    for j in 0..dof {
        let a = limits.acceleration[j];
        let (q1, q2) = (d.first[i * dof + j], d.second[i * dof + j]);
        let (p1, p2) = (d.first[(i + 1) * dof + j], d.second[(i + 1) * dof + j]);
        // |q2·x + q1·u| ≤ a at sample i; |p2·(x + 2u) + p1·u| ≤ a at sample i + 1.
        out.push(q2, q1, a);
        out.push(p2, 2.0 * p2 + p1, a);
    }
}

/// Refinement passes of [`topp_time_steps`] at most.
const REFINEMENT_PASSES: usize = 8;
/// Acceleration overshoot (ratio) below which the profile is left to the uniform scaling.
const REFINEMENT_THRESHOLD: f64 = 1.001;

/// Time steps of the fastest admissible traversal at ρ = 1 (n ≥ 3 samples).
///
/// Where the finite-difference acceleration of a profile overshoots (a sharp corner of the
/// joint path, where `ṡ²` differs between neighbours), the `ṡ²` caps at that sample and its
/// neighbours are lowered by the overshoot and the passes rerun, so one corner does not slow
/// the whole path through the final uniform scaling.
pub(super) fn topp_time_steps(path: &JointPath, limits: &TimingLimits) -> Vec<f64> {
    let n = path.len();
    let d = derivatives(path, limits);
    let mut caps = d.x_velocity.clone();
    caps[0] = 0.0;
    caps[n - 1] = 0.0;
    let mut cs = SegmentBounds::default();
    let mut x_ctrl = vec![0.0; n];
    let mut x = vec![0.0; n];
    let mut ratios = vec![0.0; n];
    let mut dt = Vec::with_capacity(n - 1);
    for pass in 0..=REFINEMENT_PASSES {
        // Backward pass: controllable x at each sample.
        x_ctrl[n - 1] = 0.0;
        for i in (0..n - 1).rev() {
            segment_constraints(&d, limits, i, x_ctrl[i + 1], &mut cs);
            x_ctrl[i] = cs.max_feasible_x(caps[i]);
        }
        // Forward pass from rest with the largest admissible path acceleration.
        x[0] = 0.0;
        for i in 0..n - 1 {
            segment_constraints(&d, limits, i, x_ctrl[i + 1], &mut cs);
            // Rounding may leave the interval empty by a hair; the final check absorbs it.
            let hi = cs.upper(x[i]);
            x[i + 1] = (x[i] + 2.0 * hi).clamp(0.0, x_ctrl[i + 1]);
        }
        dt.clear();
        dt.extend((0..n - 1).map(|i| {
            let speed_sum = x[i].sqrt() + x[i + 1].sqrt();
            if speed_sum > 0.0 {
                2.0 / speed_sum
            } else {
                // Both ends at rest (degenerate): time the step alone, rest to rest.
                single_step_time_between(path.row(i), path.row(i + 1), limits)
            }
        }));
        if pass == REFINEMENT_PASSES {
            break;
        }
        acceleration_ratios(path, &dt, limits, &mut ratios);
        if ratios.iter().all(|r| *r <= REFINEMENT_THRESHOLD) {
            break;
        }
        for (i, &r) in ratios.iter().enumerate().take(n - 1).skip(1) {
            if r > REFINEMENT_THRESHOLD {
                for k in i - 1..=i + 1 {
                    caps[k] = caps[k].min(x[k] / r);
                }
            }
        }
    }
    dt
}

/// Finite-difference acceleration ratio `max_j |a_j| / a_max_j` at each interior sample
/// (0 at the ends, which the profile meets exactly).
fn acceleration_ratios(path: &JointPath, dt: &[f64], limits: &TimingLimits, out: &mut [f64]) {
    let n = path.len();
    out.fill(0.0);
    for i in 1..n - 1 {
        let (prev, here, next) = (path.row(i - 1), path.row(i), path.row(i + 1));
        let mean = 0.5 * (dt[i] + dt[i - 1]);
        out[i] = (0..path.dof)
            .map(|j| {
                let a = ((next[j] - here[j]) / dt[i] - (here[j] - prev[j]) / dt[i - 1]) / mean;
                a.abs() / limits.acceleration[j]
            })
            .fold(0.0, f64::max);
    }
}
