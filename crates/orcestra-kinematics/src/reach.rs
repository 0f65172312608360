//! Reach: a fast test whether an arm can put its tip at a point, and sampled workspace
//! points for the translucent reach visualisation.
//!
//! The workspace is summarised as a shell around the shoulder (the first joint's origin):
//! `min_radius ≤ |p − shoulder| ≤ max_radius`, estimated from sampled configurations and
//! refined by position-only descent towards the extremes. It is for drawing and a quick
//! accept: points well inside the shell count as reachable without IK (joint limits can
//! still carve pockets out of the shell: the IK pre-solve has the last word); points near or
//! past it are decided by position-only IK, never refused by the sampled radii.

use nalgebra::Point3;

use crate::chain::Chain;
use crate::ik::{ArmKinematics, SplitMix64, descend_position, random_configuration};

/// Outcome of [`reach_check`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ReachCheck {
    /// Whether the tip can reach the point (position only, any orientation).
    pub reachable: bool,
    /// Distance from the point to the workspace, m (0 when reachable; infinite for a
    /// non-finite point).
    pub distance_outside: f64,
}

/// The reach shell of an arm around its shoulder, base frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ReachShell {
    /// Origin of the first joint (its own motion does not move it).
    pub shoulder: Point3<f64>,
    /// Smallest tip distance from the shoulder found, m.
    pub min_radius: f64,
    /// Largest tip distance from the shoulder found, m.
    pub max_radius: f64,
}

/// Sampled workspace of an arm: tip positions of random configurations within the limits,
/// plus the reach shell.
#[derive(Debug, Clone, PartialEq)]
pub struct ReachVolume {
    /// Tip positions, base frame.
    pub points: Vec<Point3<f64>>,
    /// Shoulder point the radii are measured from.
    pub shoulder: Point3<f64>,
    /// Inner radius of the reach shell, m: the arm's refined estimate, widened to cover
    /// every sampled point.
    pub min_radius: f64,
    /// Outer radius of the reach shell, m (likewise).
    pub max_radius: f64,
}

/// Share of the outer radius within which a point counts as near the shell boundary.
const BOUNDARY_BAND: f64 = 0.05;
/// Configurations sampled for the shell estimate.
const SHELL_SAMPLES: usize = 2048;
/// Extreme samples refined by descent, per side.
const SHELL_REFINED: usize = 8;

/// Estimates the reach shell of `chain` (deterministic).
pub(crate) fn estimate_shell(chain: &Chain, length_scale: f64) -> ReachShell {
    let (shoulder, bound) = chain.reach_bound();
    let n = chain.dof();
    if n == 0 {
        let d = (chain.fk(&[]).translation.vector - shoulder.coords).norm();
        return ReachShell {
            shoulder,
            min_radius: d,
            max_radius: d,
        };
    }
    let mut rng = SplitMix64::new(0x5EE1);
    let mut samples: Vec<(f64, Vec<f64>)> = (0..SHELL_SAMPLES)
        .map(|_| {
            let mut q = vec![0.0; n];
            random_configuration(chain, &mut rng, &mut q);
            let d = (chain.fk(&q).translation.vector - shoulder.coords).norm();
            (d, q)
        })
        .collect();
    samples.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut min_radius = samples[0].0;
    let mut max_radius = samples[samples.len() - 1].0;
    let far = if bound.is_finite() { bound } else { max_radius } + length_scale;
    for (_, q) in samples.iter().rev().take(SHELL_REFINED) {
        let mut q = q.clone();
        let p = chain.fk(&q).translation.vector - shoulder.coords;
        let direction = p.try_normalize(1e-12).unwrap_or_else(nalgebra::Vector3::z);
        descend_position(
            chain,
            &(shoulder + direction * far),
            &mut q,
            40,
            length_scale,
        );
        let d = (chain.fk(&q).translation.vector - shoulder.coords).norm();
        max_radius = max_radius.max(d);
    }
    for (_, q) in samples.iter().take(SHELL_REFINED) {
        let mut q = q.clone();
        let d = descend_position(chain, &shoulder, &mut q, 40, length_scale);
        min_radius = min_radius.min(d);
    }
    ReachShell {
        shoulder,
        min_radius,
        max_radius: if bound.is_finite() {
            max_radius.min(bound)
        } else {
            max_radius
        },
    }
}

/// The reach shell of `arm` (estimated once per arm, then cached).
pub fn reach_shell(arm: &ArmKinematics) -> ReachShell {
    *arm.shell()
}

/// Seeds of the position-only descent that decides a point near or past the sampled shell.
const REACH_SEEDS: usize = 48;
/// Descent steps per seed.
const REACH_ITERATIONS: usize = 150;
/// Tip distance within which the descent counts a point as reachable, m: a point this close
/// to the workspace's boundary is left to the IK solve (the pre-solve has the last word), and
/// an unreachable one is always at least this far outside — never "0 mm".
pub const REACH_TOLERANCE_M: f64 = 1e-3;

/// Whether the tip of `arm` can reach `base_from_target` (position only, any orientation).
///
/// The decision is IK's, not the sampled shell's (sampling underestimates the workspace:
/// centimetres on the UR3, decimetres on the KR 600). Beyond the sum of the link offsets →
/// unreachable at once (a true bound); well inside the sampled shell → reachable at once (the
/// IK pre-solve has the last word); otherwise position-only descent from the mid
/// configuration and `REACH_SEEDS` seeded random ones decides, and an unreachable point
/// reports the smallest tip distance the descent found — how far outside the workspace it is.
pub fn reach_check(arm: &ArmKinematics, base_from_target: &Point3<f64>) -> ReachCheck {
    if !base_from_target.coords.iter().all(|v| v.is_finite()) {
        return ReachCheck {
            reachable: false,
            distance_outside: f64::INFINITY,
        };
    }
    let chain = arm.chain();
    let (shoulder, bound) = chain.reach_bound();
    let d = (base_from_target - shoulder).norm();
    let outside = |distance: f64| ReachCheck {
        reachable: false,
        distance_outside: distance.max(REACH_TOLERANCE_M),
    };
    if bound.is_finite() && d > bound {
        return outside(d - bound);
    }
    let shell = arm.shell();
    let band = BOUNDARY_BAND * shell.max_radius;
    if d > shell.min_radius + band && d < shell.max_radius - band {
        return ReachCheck {
            reachable: true,
            distance_outside: 0.0,
        };
    }
    let length_scale = if bound.is_finite() && bound > 1e-6 {
        bound
    } else {
        1.0
    };
    let mut rng = SplitMix64::new(0x2EAC_4C4E);
    let mut q = chain.mid_configuration();
    let mut best = f64::INFINITY;
    for attempt in 0..=REACH_SEEDS {
        if attempt > 0 {
            random_configuration(chain, &mut rng, &mut q);
        }
        let error = descend_position(
            chain,
            base_from_target,
            &mut q,
            REACH_ITERATIONS,
            length_scale,
        );
        if error <= REACH_TOLERANCE_M {
            return ReachCheck {
                reachable: true,
                distance_outside: 0.0,
            };
        }
        best = best.min(error);
    }
    outside(best)
}

/// Samples `samples` configurations uniformly within the limits (seeded) and returns their
/// tip positions with the reach shell, for the translucent reach visualisation.
pub fn sample_reach_volume(arm: &ArmKinematics, samples: usize, seed: u64) -> ReachVolume {
    let chain = arm.chain();
    let mut rng = SplitMix64::new(seed);
    let mut q = vec![0.0; chain.dof()];
    let points: Vec<Point3<f64>> = (0..samples)
        .map(|_| {
            random_configuration(chain, &mut rng, &mut q);
            Point3::from(chain.fk(&q).translation.vector)
        })
        .collect();
    let shell = arm.shell();
    let (min_radius, max_radius) =
        points
            .iter()
            .fold((shell.min_radius, shell.max_radius), |(lo, hi), p| {
                let d = (p - shell.shoulder).norm();
                (lo.min(d), hi.max(d))
            });
    ReachVolume {
        points,
        shoulder: shell.shoulder,
        min_radius,
        max_radius,
    }
}
