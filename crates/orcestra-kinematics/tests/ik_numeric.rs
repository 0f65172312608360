//! The iterative solvers (damped least squares, CCD) and the error paths of every solver.

use std::f64::consts::PI;
use std::time::Duration;

use nalgebra::{Isometry3, Point3, Quaternion, Translation3, UnitQuaternion};
use orcestra_kinematics::chain::Chain;
use orcestra_kinematics::{
    ArmKinematics, IkError, IkOptions, IkTarget, SolverKind, humanoid, pose_error,
};
use orcestra_plan::{Hand, RobotModel};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

const KINDS: [SolverKind; 3] = [SolverKind::Default, SolverKind::Numeric, SolverKind::Ccd];

fn samples(release: usize) -> usize {
    if cfg!(debug_assertions) {
        release / 5
    } else {
        release
    }
}

/// Debug builds are ~20× slower: give the iterative solvers more time there.
fn options() -> IkOptions {
    IkOptions {
        timeout: Duration::from_millis(if cfg!(debug_assertions) { 200 } else { 20 }),
        ..IkOptions::default()
    }
}

fn random_q(chain: &Chain, rng: &mut ChaCha8Rng) -> Vec<f64> {
    chain
        .limits()
        .iter()
        .map(|l| {
            if l.lower.is_finite() && l.upper.is_finite() {
                rng.random_range(l.lower..=l.upper)
            } else {
                rng.random_range(-PI..=PI)
            }
        })
        .collect()
}

fn ur3() -> ArmKinematics {
    ArmKinematics::for_model(&RobotModel::Ur3).expect("ur3")
}

fn kr600() -> ArmKinematics {
    ArmKinematics::for_model(&RobotModel::Kr600Fortec).expect("kr600")
}

/// Solves `n` random reachable targets; returns the success count, asserting every success
/// meets the tolerances within the limits.
fn success_count(
    arm: &ArmKinematics,
    kind: SolverKind,
    position_only: bool,
    n: usize,
    seed: u64,
) -> usize {
    let chain = arm.chain();
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mid = chain.mid_configuration();
    let options = options();
    let mut ok = 0;
    for _ in 0..n {
        let q = random_q(chain, &mut rng);
        let pose = chain.fk(&q);
        let target = if position_only {
            IkTarget::Position(Point3::from(pose.translation.vector))
        } else {
            IkTarget::Pose(pose)
        };
        if let Ok(s) = arm.solve_with(kind, &target, &mid, &options) {
            assert!(
                chain.within_limits(&s),
                "{kind:?}: {s:?} outside the limits"
            );
            let (p, r) = pose_error(&pose, &chain.fk(&s));
            assert!(
                p <= options.position_tolerance,
                "{kind:?}: position error {p:e}"
            );
            if !position_only {
                assert!(
                    r <= options.rotation_tolerance,
                    "{kind:?}: rotation error {r:e}"
                );
            }
            ok += 1;
        }
    }
    ok
}

#[test]
fn numeric_converges_on_random_ur3_and_kr600_targets() {
    for arm in [ur3(), kr600()] {
        let n = samples(500);
        let ok = success_count(&arm, SolverKind::Numeric, false, n, 21);
        assert!(
            ok as f64 >= 0.99 * n as f64,
            "{}: {ok}/{n}",
            arm.chain().tip_link()
        );
    }
}

#[test]
fn numeric_converges_on_g1_arms() {
    for hand in [Hand::Left, Hand::Right] {
        let arm = humanoid::g1_arm(hand).expect("g1 arm");
        let n = samples(500);
        // SolverKind::Default is numeric for the G1.
        let ok = success_count(&arm, SolverKind::Default, false, n, 22);
        assert!(ok as f64 >= 0.99 * n as f64, "{hand:?}: {ok}/{n}");
        let ok = success_count(&arm, SolverKind::Numeric, true, n, 23);
        assert!(
            ok as f64 >= 0.99 * n as f64,
            "{hand:?} position only: {ok}/{n}"
        );
    }
}

#[test]
fn position_only_mode_for_every_solver() {
    for arm in [ur3(), kr600(), humanoid::g1_arm(Hand::Left).expect("g1")] {
        for kind in KINDS {
            let n = samples(100);
            let ok = success_count(&arm, kind, true, n, 24);
            assert!(
                ok as f64 >= 0.95 * n as f64,
                "{} {kind:?}: {ok}/{n}",
                arm.chain().tip_link()
            );
        }
    }
}

#[test]
fn position_only_keeps_close_to_the_seed() {
    // A small move of the target position needs only a small joint move.
    let arm = ur3();
    let seed = [0.3, -1.2, 1.0, -0.5, 0.8, 0.4];
    let mut p = arm.chain().fk(&seed).translation.vector;
    p.x += 0.01;
    let q = arm
        .solve(&IkTarget::Position(Point3::from(p)), &seed, &options())
        .expect("solves");
    let moved: f64 = q
        .iter()
        .zip(&seed)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    assert!(moved < 0.2, "moved {moved} rad");
}

#[test]
fn ccd_solves_pose_targets_from_nearby_seeds() {
    // CCD is the paper's baseline: slow, often out of time from far seeds, but from a nearby
    // seed it converges, and what it returns is right.
    let arm = ur3();
    let chain = arm.chain();
    let mut rng = ChaCha8Rng::seed_from_u64(25);
    let options = IkOptions {
        timeout: Duration::from_millis(if cfg!(debug_assertions) { 500 } else { 50 }),
        ..IkOptions::default()
    };
    let n = 10;
    let mut ok = 0;
    for _ in 0..n {
        let q = random_q(chain, &mut rng);
        let pose = chain.fk(&q);
        let seed: Vec<f64> = q.iter().map(|v| v + rng.random_range(-0.1..0.1)).collect();
        if let Ok(s) = arm.solve_with(SolverKind::Ccd, &IkTarget::Pose(pose), &seed, &options) {
            let (p, r) = pose_error(&pose, &chain.fk(&s));
            assert!(p <= 1e-5 && r <= 1e-5 && chain.within_limits(&s));
            ok += 1;
        }
    }
    assert!(ok >= 3, "CCD solved {ok} of {n}");
}

#[test]
fn unreachable_targets_report_a_positive_distance() {
    let far_pose = Isometry3::translation(3.0, 1.0, 0.5);
    let far_point = Point3::new(3.0, 1.0, 0.5);
    let arm = ur3();
    let mid = arm.chain().mid_configuration();
    for kind in KINDS {
        for target in [IkTarget::Pose(far_pose), IkTarget::Position(far_point)] {
            match arm.solve_with(kind, &target, &mid, &options()) {
                Err(IkError::Unreachable { distance }) => {
                    assert!(distance > 2.0, "{kind:?}: distance {distance}")
                }
                other => panic!("{kind:?}: expected Unreachable, got {other:?}"),
            }
        }
    }
    // Just beyond the sampled shell but inside the sum of link offsets: the iterative
    // solvers fail, then classify the failure as unreachable.
    let kr = kr600();
    let mid = kr.chain().mid_configuration();
    let shell = orcestra_kinematics::reach_shell(&kr);
    let point = shell.shoulder + nalgebra::Vector3::new(1.0, 0.0, 0.0) * (shell.max_radius + 0.1);
    let quick = IkOptions {
        timeout: Duration::from_millis(50),
        max_restarts: 5,
        ..IkOptions::default()
    };
    for kind in [SolverKind::Numeric, SolverKind::Ccd] {
        match kr.solve_with(kind, &IkTarget::Position(point), &mid, &quick) {
            Err(IkError::Unreachable { distance }) => {
                assert!(distance > 0.05, "{kind:?}: {distance}")
            }
            other => panic!("{kind:?}: expected Unreachable, got {other:?}"),
        }
    }
}

#[test]
fn non_finite_targets_are_errors_not_panics() {
    let nan_rotation = UnitQuaternion::new_unchecked(Quaternion::new(f64::NAN, 0.0, 0.0, 0.0));
    let targets = [
        IkTarget::Pose(Isometry3::translation(f64::NAN, 0.0, 0.3)),
        IkTarget::Pose(Isometry3::translation(0.2, f64::INFINITY, 0.3)),
        IkTarget::Pose(Isometry3::from_parts(
            Translation3::new(0.2, 0.1, 0.3),
            nan_rotation,
        )),
        IkTarget::Position(Point3::new(0.2, f64::NAN, 0.3)),
    ];
    for arm in [ur3(), kr600(), humanoid::g1_arm(Hand::Right).expect("g1")] {
        let mid = arm.chain().mid_configuration();
        for kind in KINDS {
            for target in &targets {
                assert_eq!(
                    arm.solve_with(kind, target, &mid, &options()),
                    Err(IkError::NonFiniteTarget)
                );
            }
        }
        let reach = orcestra_kinematics::reach_check(&arm, &Point3::new(f64::NAN, 0.0, 0.0));
        assert!(!reach.reachable);
    }
}

#[test]
fn bad_seeds_are_errors() {
    let arm = ur3();
    let target = IkTarget::Pose(arm.chain().fk(&arm.chain().mid_configuration()));
    for kind in KINDS {
        assert_eq!(
            arm.solve_with(kind, &target, &[0.0; 5], &options()),
            Err(IkError::WrongSeedLength {
                expected: 6,
                got: 5
            })
        );
        assert_eq!(
            arm.solve_with(
                kind,
                &target,
                &[0.0, 0.0, f64::NAN, 0.0, 0.0, 0.0],
                &options()
            ),
            Err(IkError::NonFiniteSeed { index: 2 })
        );
    }
}

#[test]
fn seeds_outside_the_limits_still_give_solutions_within_them() {
    let arm = kr600();
    let chain = arm.chain();
    let q = [0.2, -1.0, 0.8, 0.3, 0.6, -0.2];
    let target = IkTarget::Pose(chain.fk(&q));
    let wild = [5.0, -5.0, 5.0, -9.0, 4.0, 9.0];
    for kind in [SolverKind::Default, SolverKind::Numeric] {
        let s = arm
            .solve_with(kind, &target, &wild, &options())
            .expect("solves");
        assert!(chain.within_limits(&s), "{kind:?}");
    }
}
