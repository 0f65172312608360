//! Cyclic coordinate descent, kept as the ORCESTRA paper's baseline. Each sweep visits the
//! joints from the tip to the base and turns each one, alone, to the angle that best serves
//! the objective (closed form per joint, then clamped to the limits). The objective is the
//! position error first; once the position is close (or for position targets, throughout)
//! the orientation error joins it, weighted against position by the arm's length (the
//! combined per-joint objective of Wang & Chen 1991). Stalled attempts restart from random
//! configurations until the time runs out.

use std::time::Instant;

use nalgebra::{Isometry3, Rotation3, Unit, UnitQuaternion, Vector3};

use super::dls::clamp_to_limits;
use super::{IkError, IkOptions, IkTarget, SplitMix64, random_configuration, rotation_error};
use crate::chain::Chain;

/// Sweeps of one attempt before it restarts (CCD converges linearly, ~1 % per sweep near
/// the end, so an attempt needs a few thousand sweeps to reach 1e-5).
const MAX_SWEEPS: usize = 5000;
/// The orientation objective joins once the position error is below this share of the arm
/// length.
const ORIENT_SHARE: f64 = 0.05;
/// An attempt restarts after [`STALL_SWEEPS`] sweeps in a row that each cut the combined
/// error by less than 0.1 %.
const STALL_SWEEPS: usize = 20;

/// How one attempt ended.
enum Attempt {
    Converged,
    Stalled,
    Timeout,
}

/// CCD from `seed`, then from random configurations.
pub(crate) fn solve(
    chain: &Chain,
    target: &IkTarget,
    seed: &[f64],
    options: &IkOptions,
    length_scale: f64,
) -> Result<Vec<f64>, IkError> {
    let start = Instant::now();
    let (pose, orient) = match target {
        IkTarget::Pose(p) => (*p, true),
        IkTarget::Position(p) => (Isometry3::translation(p.x, p.y, p.z), false),
    };
    let n = chain.dof();
    let mut frames = Vec::with_capacity(n + 1);
    let mut q = seed.to_vec();
    clamp_to_limits(chain, &mut q);
    let mut rng = SplitMix64::new(options.seed_rng);
    let mut best = (f64::INFINITY, f64::INFINITY);
    let rotation_weight = length_scale * length_scale;
    for attempt in 0..=options.max_restarts {
        if attempt > 0 {
            random_configuration(chain, &mut rng, &mut q);
        }
        let mut outcome = Attempt::Stalled;
        let mut previous = f64::INFINITY;
        let mut slow = 0;
        for _ in 0..MAX_SWEEPS {
            chain.link_frames_into(&q, &mut frames);
            let tip = frames[n];
            let pe = (pose.translation.vector - tip.translation.vector).norm();
            let re = if orient {
                rotation_error(&pose.rotation, &tip.rotation).norm()
            } else {
                0.0
            };
            if pe <= options.position_tolerance && re <= options.rotation_tolerance {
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
            let with_orientation = orient && pe < ORIENT_SHARE * length_scale;
            let weight = if with_orientation {
                rotation_weight
            } else {
                0.0
            };
            sweep(chain, &frames, &pose, weight, &mut q);
            // Stall detection on the combined error.
            let total = pe / length_scale + re;
            if total > previous * 0.999 {
                slow += 1;
                if slow >= STALL_SWEEPS {
                    break;
                }
            } else {
                slow = 0;
            }
            previous = total;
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

/// One tip-to-base sweep. `frames` are the link frames at `q` on entry; joints nearer the
/// base than the one being turned keep their frames, the tip is carried along.
fn sweep(
    chain: &Chain,
    frames: &[Isometry3<f64>],
    target: &Isometry3<f64>,
    rotation_weight: f64,
    q: &mut [f64],
) {
    let n = chain.dof();
    let mut tip = frames[n];
    let target_p = target.translation.vector;
    let target_axes = target.rotation.to_rotation_matrix();
    for i in (0..n).rev() {
        let axis = chain.base_axis(frames, i);
        let origin = frames[i].translation.vector;
        let limits = &chain.limits()[i];
        if !chain.is_revolute(i) {
            let delta = axis.dot(&(target_p - tip.translation.vector));
            let new = (q[i] + delta).clamp(limits.lower, limits.upper);
            tip.translation.vector += axis * (new - q[i]);
            q[i] = new;
            continue;
        }
        // Maximise Σ k · v·R(θ)u over the position pair and, weighted, the three axis pairs:
        // v·R(θ)u = cos θ (v·u − (a·v)(a·u)) + sin θ v·(a×u) + const.
        let mut cos_term = 0.0;
        let mut sin_term = 0.0;
        let mut add = |u: Vector3<f64>, v: Vector3<f64>, k: f64| {
            cos_term += k * (v.dot(&u) - axis.dot(&v) * axis.dot(&u));
            sin_term += k * v.dot(&axis.cross(&u));
        };
        add(tip.translation.vector - origin, target_p - origin, 1.0);
        if rotation_weight > 0.0 {
            let tip_axes = tip.rotation.to_rotation_matrix();
            for j in 0..3 {
                add(
                    tip_axes.matrix().column(j).into_owned(),
                    target_axes.matrix().column(j).into_owned(),
                    rotation_weight,
                );
            }
        }
        if cos_term == 0.0 && sin_term == 0.0 {
            continue;
        }
        let delta = sin_term.atan2(cos_term);
        let new = (q[i] + delta).clamp(limits.lower, limits.upper);
        let turn = new - q[i];
        q[i] = new;
        let rotation = UnitQuaternion::from_axis_angle(&Unit::new_unchecked(axis), turn);
        let r: Rotation3<f64> = rotation.to_rotation_matrix();
        tip.translation.vector = origin + r * (tip.translation.vector - origin);
        tip.rotation = rotation * tip.rotation;
    }
}
