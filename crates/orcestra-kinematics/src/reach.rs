//! Reach: a fast test whether an arm can put its tip at a point, and sampled workspace
//! points for the translucent reach visualisation.
//!
//! The workspace is summarised as a shell around the shoulder (the first joint's origin):
//! `min_radius ≤ |p − shoulder| ≤ max_radius`, estimated from sampled configurations and
//! refined by position-only descent towards the extremes. Points well inside the shell count
//! as reachable without IK (joint limits can still carve pockets out of the shell: the IK
//! pre-solve has the last word); points near its boundary are decided by position-only IK.

use std::time::Duration;

use nalgebra::Point3;

use crate::chain::Chain;
use crate::ik::{
    ArmKinematics, IkError, IkOptions, IkTarget, SolverKind, SplitMix64, descend_position,
    random_configuration,
};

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

/// Whether the tip of `arm` can reach `base_from_target` (position only): outside the shell
/// by more than 5 % of its radius → unreachable at once; well inside → reachable at once;
/// in between → decided by position-only IK from the mid configuration.
pub fn reach_check(arm: &ArmKinematics, base_from_target: &Point3<f64>) -> ReachCheck {
    if !base_from_target.coords.iter().all(|v| v.is_finite()) {
        return ReachCheck {
            reachable: false,
            distance_outside: f64::INFINITY,
        };
    }
    let shell = arm.shell();
    let d = (base_from_target - shell.shoulder).norm();
    let band = BOUNDARY_BAND * shell.max_radius;
    let outside = |distance: f64| ReachCheck {
        reachable: false,
        distance_outside: distance.max(f64::MIN_POSITIVE),
    };
    if d > shell.max_radius + band {
        return outside(d - shell.max_radius);
    }
    if d < shell.min_radius - band {
        return outside(shell.min_radius - d);
    }
    if d > shell.min_radius + band && d < shell.max_radius - band {
        return ReachCheck {
            reachable: true,
            distance_outside: 0.0,
        };
    }
    let options = IkOptions {
        position_tolerance: 1e-4,
        timeout: Duration::from_millis(20),
        max_restarts: 16,
        ..IkOptions::default()
    };
    let seed = arm.chain().mid_configuration();
    match arm.solve_with(
        SolverKind::Numeric,
        &IkTarget::Position(*base_from_target),
        &seed,
        &options,
    ) {
        Ok(_) => ReachCheck {
            reachable: true,
            distance_outside: 0.0,
        },
        Err(IkError::Unreachable { distance }) => outside(distance),
        Err(IkError::NotConverged { position_error, .. }) => outside(position_error),
        Err(_) => outside((d - shell.max_radius).max(shell.min_radius - d).max(0.0)),
    }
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
