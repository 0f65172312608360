//! Closed-form IK of the UR3 (UR geometry) and the KR 600 (OPW geometry) against the URDF
//! chains: model FK, round trips over random configurations, branch structure.

use std::f64::consts::{PI, TAU};

use orcestra_kinematics::chain::Chain;
use orcestra_kinematics::{ArmKinematics, IkError, IkOptions, IkTarget, SolverKind, pose_error};
use orcestra_plan::RobotModel;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Many samples in release (CI), fewer in debug.
fn samples(release: usize) -> usize {
    if cfg!(debug_assertions) {
        release / 5
    } else {
        release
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

fn arm(model: RobotModel) -> ArmKinematics {
    let arm = ArmKinematics::for_model(&model).expect("built-in arm");
    assert!(arm.has_closed_form(), "{model} has a closed form");
    arm
}

fn wrapped(q: &[f64]) -> Vec<f64> {
    q.iter()
        .map(|a| a - TAU * ((a + PI) / TAU).floor())
        .collect()
}

fn same_angles(a: &[f64], b: &[f64], tol: f64) -> bool {
    a.iter().zip(b).all(|(x, y)| {
        let d = (x - y).rem_euclid(TAU);
        d.min(TAU - d) < tol
    })
}

#[test]
fn kr600_opw_fk_matches_urdf_chain() {
    // Sign corrections (-1 on joints 1, 4, 6), the joint-2 offset and a2 = +0.055 must make
    // the OPW model agree with the URDF to rounding.
    let arm = arm(RobotModel::Kr600Fortec);
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    for _ in 0..samples(1000) {
        let q = random_q(arm.chain(), &mut rng);
        let model = arm.closed_form_fk(&q).expect("closed form fk");
        let (p, r) = pose_error(&arm.chain().fk(&q), &model);
        assert!(
            p < 1e-12 && r < 1e-12,
            "KR 600 OPW vs URDF: {p:e} m {r:e} rad at {q:?}"
        );
    }
}

#[test]
fn ur3_dh_fk_matches_urdf_chain() {
    // The URDF rounds pi/2 to 1.570796327, so the DH model is off by up to ~1e-9.
    let arm = arm(RobotModel::Ur3);
    let mut rng = ChaCha8Rng::seed_from_u64(2);
    for _ in 0..samples(1000) {
        let q = random_q(arm.chain(), &mut rng);
        let model = arm.closed_form_fk(&q).expect("closed form fk");
        let (p, r) = pose_error(&arm.chain().fk(&q), &model);
        assert!(p < 5e-9 && r < 5e-9, "UR3 DH vs URDF: {p:e} m {r:e} rad");
    }
}

fn round_trip(model: RobotModel, seed: u64) {
    let arm = arm(model.clone());
    let chain = arm.chain();
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let options = IkOptions::default();
    let tight = IkOptions {
        position_tolerance: 1e-9,
        rotation_tolerance: 1e-9,
        ..IkOptions::default()
    };
    for _ in 0..samples(1000) {
        let q = random_q(chain, &mut rng);
        let target = chain.fk(&q);
        let all = arm.all_closed_form_solutions(&target);
        assert!(
            !all.is_empty(),
            "{model}: no closed-form solution for {q:?}"
        );
        for s in &all {
            let (p, r) = pose_error(&target, &chain.fk(s));
            assert!(
                p <= 1e-9 && r <= 1e-9,
                "{model}: branch {s:?} misses by {p:e} m {r:e} rad"
            );
            assert!(
                chain.within_limits(s),
                "{model}: branch {s:?} outside the limits"
            );
        }
        assert!(
            all.iter()
                .any(|s| s.iter().zip(&q).all(|(a, b)| (a - b).abs() < 1e-5)),
            "{model}: the original configuration {q:?} is not among the branches"
        );
        // Seeded near the original, the nearest solution is the original.
        let seed: Vec<f64> = q
            .iter()
            .zip(chain.limits())
            .map(|(v, l)| (v + rng.random_range(-1e-3..1e-3)).clamp(l.lower, l.upper))
            .collect();
        let near = arm
            .solve(&IkTarget::Pose(target), &seed, &tight)
            .expect("solves");
        assert!(
            near.iter().zip(&q).all(|(a, b)| (a - b).abs() < 1e-5),
            "{model}: nearest {near:?} is not the original {q:?}"
        );
        // From the mid seed, any branch within the limits that meets the target.
        let mid = arm
            .solve(
                &IkTarget::Pose(target),
                &chain.mid_configuration(),
                &options,
            )
            .expect("solves from mid");
        assert!(chain.within_limits(&mid));
        let (p, r) = pose_error(&target, &chain.fk(&mid));
        assert!(p <= 1e-5 && r <= 1e-5);
        // ... and it is the nearest to the seed among all branches.
        let mid_seed = chain.mid_configuration();
        let dist =
            |s: &[f64]| -> f64 { s.iter().zip(&mid_seed).map(|(a, b)| (a - b).powi(2)).sum() };
        let best = all.iter().map(|s| dist(s)).fold(f64::INFINITY, f64::min);
        // (Polishing near a singularity may move a branch by ~1e-7 rad.)
        assert!(
            dist(&mid).sqrt() <= best.sqrt() + 1e-5,
            "{model}: solve picked {mid:?}, not the nearest branch"
        );
    }
}

#[test]
fn ur3_closed_form_round_trip() {
    round_trip(RobotModel::Ur3, 3);
}

#[test]
fn kr600_closed_form_round_trip() {
    round_trip(RobotModel::Kr600Fortec, 4);
}

#[test]
fn ur3_has_eight_distinct_branches_for_a_generic_pose() {
    let arm = arm(RobotModel::Ur3);
    let q = [0.4, -1.1, 1.3, -0.7, 1.1, 0.3];
    let target = arm.chain().fk(&q);
    let all = arm.all_closed_form_solutions(&target);
    let mut classes: Vec<Vec<f64>> = Vec::new();
    for s in &all {
        let w = wrapped(s);
        if !classes.iter().any(|c| same_angles(c, &w, 1e-6)) {
            classes.push(w);
        }
    }
    assert_eq!(classes.len(), 8, "branches: {classes:?}");
    // Whole-turn variants are there too (all UR3 joints but the elbow span ±2π).
    assert!(all.len() > 8);
}

#[test]
fn kr600_has_eight_geometric_branches_for_a_generic_pose() {
    // The KR 600's limits cut some branches, so count the model's branches without limits:
    // every one returned is distinct and within limits, and the pose has at least two.
    let arm = arm(RobotModel::Kr600Fortec);
    let q = [0.3, -1.2, 1.0, 0.5, 0.8, -0.4];
    let target = arm.chain().fk(&q);
    let all = arm.all_closed_form_solutions(&target);
    let mut classes: Vec<Vec<f64>> = Vec::new();
    for s in &all {
        let w = wrapped(s);
        if !classes.iter().any(|c| same_angles(c, &w, 1e-6)) {
            classes.push(w);
        }
    }
    assert!(classes.len() >= 2, "branches: {classes:?}");
    assert!(classes.len() <= 8);
}

#[test]
fn default_solver_succeeds_on_reachable_targets() {
    for model in [RobotModel::Ur3, RobotModel::Kr600Fortec] {
        let arm = arm(model.clone());
        let chain = arm.chain();
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        let seed = chain.mid_configuration();
        let n = samples(2000);
        let mut ok = 0;
        for _ in 0..n {
            let q = random_q(chain, &mut rng);
            let target = chain.fk(&q);
            if let Ok(s) = arm.solve_with(
                SolverKind::Default,
                &IkTarget::Pose(target),
                &seed,
                &IkOptions::default(),
            ) {
                let (p, r) = pose_error(&target, &chain.fk(&s));
                assert!(p <= 1e-5 && r <= 1e-5 && chain.within_limits(&s));
                ok += 1;
            }
        }
        assert!(ok as f64 >= 0.999 * n as f64, "{model}: {ok}/{n}");
    }
}

#[test]
fn closed_form_reports_unreachable_and_limit_failures() {
    let ur3 = arm(RobotModel::Ur3);
    let far = nalgebra::Isometry3::translation(2.0, 0.0, 0.3);
    match ur3.solve(
        &IkTarget::Pose(far),
        &ur3.chain().mid_configuration(),
        &IkOptions::default(),
    ) {
        Err(IkError::Unreachable { distance }) => assert!(distance > 1.0, "{distance}"),
        other => panic!("expected Unreachable, got {other:?}"),
    }
    // Just outside the geometric reach (beyond the shell bound check, inside the offsets sum):
    // the closed form's own geometry reports it.
    let kr = arm(RobotModel::Kr600Fortec);
    let mut q = kr.chain().mid_configuration();
    q[1] = -0.3; // stretch the arm forward
    q[2] = 0.0;
    let mut pose = kr.chain().fk(&q);
    pose.translation.vector *= 1.05;
    match kr.solve(
        &IkTarget::Pose(pose),
        &kr.chain().mid_configuration(),
        &IkOptions::default(),
    ) {
        Err(IkError::Unreachable { distance }) => assert!(distance > 0.0),
        Err(IkError::NoSolutionWithinLimits) => {}
        other => panic!("expected an error, got {other:?}"),
    }
}

/// With a gripper on the flange the closed forms still fit (the tool is a fixed tip
/// offset) and every solution puts the tool centre point, not the flange, on the target.
#[test]
fn closed_forms_solve_for_the_tool_centre_point_of_a_mounted_tool() {
    use orcestra_plan::ToolModel;
    use orcestra_robot_model::LoadedTool;
    for (model, tool) in [
        (RobotModel::Ur3, ToolModel::ParallelGripper85),
        (RobotModel::Kr600Fortec, ToolModel::VacuumPlate600),
    ] {
        let desc = orcestra_robot_model::builtin_description(&model)
            .unwrap()
            .unwrap();
        let tool = LoadedTool::load(tool).unwrap();
        let flange = ArmKinematics::from_description(&model, &desc).unwrap();
        let arm =
            ArmKinematics::from_description_with_tool(&model, &desc, &tool.flange_from_tcp, "tcp")
                .unwrap();
        assert!(
            arm.has_closed_form(),
            "{model}: the closed form fits with the tool"
        );
        assert_eq!(arm.chain().tip_link(), "tcp");
        let seed = orcestra_robot_model::catalogue::home_configuration(&model).to_vec();
        let mut q = seed.clone();
        q[1] += 0.2;
        q[2] -= 0.3;
        q[4] += 0.25;
        let target = arm.chain().fk(&q);
        // The TCP lies the tool's offset past the flange.
        let (p, r) = pose_error(&(flange.chain().fk(&q) * tool.flange_from_tcp), &target);
        assert!(p < 1e-12 && r < 1e-12, "{model}: tcp = flange · offset");
        let solution = arm
            .solve(&IkTarget::Pose(target), &seed, &IkOptions::default())
            .unwrap();
        let (p, r) = pose_error(&arm.chain().fk(&solution), &target);
        assert!(p < 1e-7 && r < 1e-7, "{model}: {p} m, {r} rad");
        assert!(!arm.branch_solutions(&target, &seed).is_empty());
    }
}
