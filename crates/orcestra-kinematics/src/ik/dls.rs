//! Damped least squares for any chain: Levenberg–Marquardt with Sugihara's damping
//! (λ = E + w̄, E the squared error), joint limits by clamping, random restarts within the
//! limits on stalls, a wall-clock budget. Position errors are divided by the arm's length
//! so that metres and radians weigh alike.

use std::time::Instant;

use nalgebra::{Isometry3, Point3};

use super::{IkError, IkOptions, IkTarget, SplitMix64, random_configuration, rotation_error};
use crate::chain::Chain;

/// Damping floor w̄ of the scaled problem.
const DAMPING_FLOOR: f64 = 1e-6;
/// Iterations of one attempt before it counts as stalled.
const MAX_ITERATIONS: usize = 100;
/// An attempt stalls after this many iterations in a row that cut the error by less than
/// [`SLOW_RATIO`].
const SLOW_LIMIT: usize = 8;
const SLOW_RATIO: f64 = 0.9;

/// Error vector `[Δp; Δθ]` (base frame) from `tip` to `target`, with the position and
/// rotation error norms.
pub(crate) fn pose_step(target: &Isometry3<f64>, tip: &Isometry3<f64>) -> ([f64; 6], f64, f64) {
    let dp = target.translation.vector - tip.translation.vector;
    let dr = rotation_error(&target.rotation, &tip.rotation);
    ([dp.x, dp.y, dp.z, dr.x, dr.y, dr.z], dp.norm(), dr.norm())
}

/// Solves `a · x = b` in place for the leading `m × m` block of a symmetric positive
/// definite `a` (Cholesky); `false` when `a` is not positive definite.
pub(crate) fn solve_spd(a: &mut [[f64; 6]; 6], b: &mut [f64; 6], m: usize) -> bool {
    for j in 0..m {
        let d = a[j][j] - a[j][..j].iter().map(|v| v * v).sum::<f64>();
        if d <= 0.0 || !d.is_finite() {
            return false;
        }
        let d = d.sqrt();
        a[j][j] = d;
        for i in j + 1..m {
            let s: f64 = a[i][..j].iter().zip(&a[j][..j]).map(|(x, y)| x * y).sum();
            a[i][j] = (a[i][j] - s) / d;
        }
    }
    for i in 0..m {
        let mut s = b[i];
        for k in 0..i {
            s -= a[i][k] * b[k];
        }
        b[i] = s / a[i][i];
    }
    for i in (0..m).rev() {
        let mut s = b[i];
        for k in i + 1..m {
            s -= a[k][i] * b[k];
        }
        b[i] = s / a[i][i];
    }
    true
}

/// Clamps revolute and prismatic joints into their limits (continuous joints are free).
pub(crate) fn clamp_to_limits(chain: &Chain, q: &mut [f64]) {
    for (v, l) in q.iter_mut().zip(chain.limits()) {
        *v = v.clamp(l.lower, l.upper);
    }
}

/// Buffers reused across iterations.
struct Workspace {
    frames: Vec<Isometry3<f64>>,
    columns: Vec<[f64; 6]>,
}

impl Workspace {
    fn new(dof: usize) -> Self {
        Workspace {
            frames: Vec::with_capacity(dof + 1),
            columns: vec![[0.0; 6]; dof],
        }
    }
}

/// Target as a pose, or a position with only 3 rows used.
fn target_pose(target: &IkTarget) -> (Isometry3<f64>, usize) {
    match target {
        IkTarget::Pose(p) => (*p, 6),
        IkTarget::Position(p) => (Isometry3::translation(p.x, p.y, p.z), 3),
    }
}

/// One damped step from `q` given the frames and error already in `ws`; `rows` is 6 (pose)
/// or 3 (position). Returns the scaled squared error `E` before the step.
fn step(
    chain: &Chain,
    ws: &mut Workspace,
    error: &[f64; 6],
    rows: usize,
    inv_scale: f64,
    q: &mut [f64],
) -> f64 {
    chain.jacobian_columns(&ws.frames, &mut ws.columns);
    let mut e = *error;
    for v in e.iter_mut().take(3) {
        *v *= inv_scale;
    }
    for column in ws.columns.iter_mut() {
        for v in column.iter_mut().take(3) {
            *v *= inv_scale;
        }
    }
    let energy = 0.5 * e[..rows].iter().map(|v| v * v).sum::<f64>();
    let lambda = energy + DAMPING_FLOOR;
    let mut a = [[0.0; 6]; 6];
    for r in 0..rows {
        for c in 0..=r {
            let s: f64 = ws.columns.iter().map(|col| col[r] * col[c]).sum();
            a[r][c] = s;
            a[c][r] = s;
        }
        a[r][r] += lambda;
    }
    if solve_spd(&mut a, &mut e, rows) {
        for (v, col) in q.iter_mut().zip(&ws.columns) {
            *v += (0..rows).map(|r| col[r] * e[r]).sum::<f64>();
        }
        clamp_to_limits(chain, q);
    }
    energy
}

/// How one attempt ended.
enum Attempt {
    Converged,
    Stalled,
    Timeout,
}

/// Levenberg–Marquardt from `seed`, then from random configurations, until the tolerances
/// are met, the restarts are used up, or the time is over.
pub(crate) fn solve(
    chain: &Chain,
    target: &IkTarget,
    seed: &[f64],
    options: &IkOptions,
    length_scale: f64,
) -> Result<Vec<f64>, IkError> {
    let start = Instant::now();
    let (pose, rows) = target_pose(target);
    let mut ws = Workspace::new(chain.dof());
    let mut q = seed.to_vec();
    clamp_to_limits(chain, &mut q);
    let mut rng = SplitMix64::new(options.seed_rng);
    let mut best = (f64::INFINITY, f64::INFINITY);
    let rotation_tolerance = if rows == 6 {
        options.rotation_tolerance
    } else {
        f64::INFINITY
    };
    for attempt in 0..=options.max_restarts {
        if attempt > 0 {
            random_configuration(chain, &mut rng, &mut q);
        }
        let mut previous = f64::INFINITY;
        let mut slow = 0;
        let mut outcome = Attempt::Stalled;
        for _ in 0..MAX_ITERATIONS {
            chain.link_frames_into(&q, &mut ws.frames);
            let (error, pe, re) = pose_step(&pose, &ws.frames[chain.dof()]);
            let re = if rows == 6 { re } else { 0.0 };
            if pe <= options.position_tolerance && re <= rotation_tolerance {
                outcome = Attempt::Converged;
                break;
            }
            if pe + re < best.0 + best.1 {
                best = (pe, re);
            }
            if start.elapsed() > options.timeout {
                outcome = Attempt::Timeout;
                break;
            }
            let energy = step(chain, &mut ws, &error, rows, 1.0 / length_scale, &mut q);
            if energy > previous * SLOW_RATIO {
                slow += 1;
                if slow >= SLOW_LIMIT {
                    break;
                }
            } else {
                slow = 0;
            }
            previous = energy;
        }
        match outcome {
            Attempt::Converged => return Ok(q),
            Attempt::Timeout => return Err(IkError::Timeout),
            Attempt::Stalled => {}
        }
    }
    Err(IkError::NotConverged {
        position_error: best.0,
        rotation_error: best.1,
    })
}

/// Position-only descent towards `target` from `q` for `iterations` steps, no restarts;
/// returns the final position error. For reach-shell estimation.
pub(crate) fn descend_position(
    chain: &Chain,
    target: &Point3<f64>,
    q: &mut [f64],
    iterations: usize,
    length_scale: f64,
) -> f64 {
    let pose = Isometry3::translation(target.x, target.y, target.z);
    let mut ws = Workspace::new(chain.dof());
    clamp_to_limits(chain, q);
    for _ in 0..iterations {
        chain.link_frames_into(q, &mut ws.frames);
        let (error, _, _) = pose_step(&pose, &ws.frames[chain.dof()]);
        step(chain, &mut ws, &error, 3, 1.0 / length_scale, q);
    }
    (chain.fk(q).translation.vector - target.coords).norm()
}
