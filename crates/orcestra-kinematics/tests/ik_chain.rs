//! Chain extraction, forward kinematics against the description's tree FK, and geometric
//! Jacobians against finite differences.

use nalgebra::Isometry3;
use orcestra_kinematics::chain::Chain;
use orcestra_kinematics::{ArmKinematics, KinematicsError, humanoid};
use orcestra_plan::{Hand, RobotModel};
use orcestra_robot_model::builtin_description;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn random_q(chain: &Chain, rng: &mut ChaCha8Rng) -> Vec<f64> {
    chain
        .limits()
        .iter()
        .map(|l| {
            if l.lower.is_finite() && l.upper.is_finite() {
                rng.random_range(l.lower..=l.upper)
            } else {
                rng.random_range(-std::f64::consts::PI..=std::f64::consts::PI)
            }
        })
        .collect()
}

fn arms() -> Vec<(&'static str, ArmKinematics)> {
    vec![
        (
            "ur3",
            ArmKinematics::for_model(&RobotModel::Ur3).expect("ur3"),
        ),
        (
            "kr600",
            ArmKinematics::for_model(&RobotModel::Kr600Fortec).expect("kr600"),
        ),
        ("g1 left", humanoid::g1_arm(Hand::Left).expect("g1 left")),
        ("g1 right", humanoid::g1_arm(Hand::Right).expect("g1 right")),
    ]
}

/// Rotation vector from `b` to `a` (small angles), for finite differences.
fn rotation_difference(a: &Isometry3<f64>, b: &Isometry3<f64>) -> nalgebra::Vector3<f64> {
    (a.rotation * b.rotation.inverse()).scaled_axis()
}

#[test]
fn chains_have_the_expected_joints() {
    let ur3 = ArmKinematics::for_model(&RobotModel::Ur3).expect("ur3");
    assert_eq!(ur3.chain().dof(), 6);
    assert_eq!(ur3.chain().joint_names()[0], "shoulder_pan_joint");
    assert_eq!(ur3.chain().joint_names()[5], "wrist_3_joint");
    assert_eq!(ur3.chain().base_link(), "base_link");
    assert_eq!(ur3.chain().tip_link(), "tool0");
    let kr = ArmKinematics::for_model(&RobotModel::Kr600Fortec).expect("kr600");
    assert_eq!(
        kr.chain().joint_names(),
        [
            "joint_1", "joint_2", "joint_3", "joint_4", "joint_5", "joint_6"
        ]
    );
    for hand in [Hand::Left, Hand::Right] {
        let arm = humanoid::g1_arm(hand).expect("g1 arm");
        assert_eq!(arm.chain().dof(), 7);
        assert_eq!(
            arm.chain().joint_names(),
            humanoid::g1_arm_joint_names(hand)
        );
        assert_eq!(arm.chain().base_link(), humanoid::G1_ARM_BASE_LINK);
        assert_eq!(arm.chain().tip_link(), humanoid::g1_hand_link(hand));
        assert!(!arm.has_closed_form());
    }
}

#[test]
fn chain_fk_matches_tree_fk() {
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let cases = [
        (RobotModel::Ur3, "base_link", "tool0"),
        (RobotModel::Ur3, "world", "flange"),
        (RobotModel::Kr600Fortec, "base_link", "tool0"),
        (RobotModel::G1, "torso_link", "left_rubber_hand"),
        (RobotModel::G1, "pelvis", "right_rubber_hand"),
        (RobotModel::G1, "pelvis", "left_ankle_roll_link"),
    ];
    for (model, base, tip) in cases {
        let desc = builtin_description(&model)
            .expect("builtin")
            .expect("loads");
        let chain = Chain::from_description(&desc, base, tip).expect("chain");
        let names = desc.movable_joint_names();
        let index: Vec<usize> = chain
            .joint_names()
            .iter()
            .map(|n| {
                names
                    .iter()
                    .position(|m| m == n)
                    .expect("joint in description")
            })
            .collect();
        for _ in 0..200 {
            let mut full = desc.mid_configuration();
            for v in full.iter_mut() {
                *v += rng.random_range(-0.5..0.5);
            }
            let q: Vec<f64> = index.iter().map(|&i| full[i]).collect();
            let poses = desc.link_poses(&full).expect("tree fk");
            let expected = poses[desc.link_id(base).expect("base")].inverse()
                * poses[desc.link_id(tip).expect("tip")];
            let got = chain.fk(&q);
            let dp = (expected.translation.vector - got.translation.vector).norm();
            let dr = expected.rotation.angle_to(&got.rotation);
            assert!(
                dp < 1e-12 && dr < 1e-7,
                "{model} {base}->{tip}: {dp:e} m {dr:e} rad"
            );
            let dq = (expected.rotation.coords - got.rotation.coords)
                .norm()
                .min((expected.rotation.coords + got.rotation.coords).norm());
            assert!(
                dq < 1e-12,
                "{model} {base}->{tip}: quaternion differs by {dq:e}"
            );
            // The last link frame is the tip.
            let frames = chain.link_frames(&q);
            assert_eq!(frames.len(), chain.dof() + 1);
            assert!(
                (frames[chain.dof()].translation.vector - got.translation.vector).norm() < 1e-15
            );
        }
    }
}

#[test]
fn jacobian_matches_finite_differences() {
    let mut rng = ChaCha8Rng::seed_from_u64(12);
    let h = 1e-6;
    for (name, arm) in arms() {
        let chain = arm.chain();
        for _ in 0..50 {
            let q = random_q(chain, &mut rng);
            let jac = chain.jacobian(&q);
            assert_eq!(jac.ncols(), chain.dof());
            for j in 0..chain.dof() {
                let mut plus = q.clone();
                let mut minus = q.clone();
                plus[j] += h;
                minus[j] -= h;
                let (fp, fm) = (chain.fk(&plus), chain.fk(&minus));
                let linear = (fp.translation.vector - fm.translation.vector) / (2.0 * h);
                let angular = rotation_difference(&fp, &fm) / (2.0 * h);
                for r in 0..3 {
                    assert!(
                        (jac[(r, j)] - linear[r]).abs() < 1e-6,
                        "{name} linear ({r},{j})"
                    );
                    assert!(
                        (jac[(r + 3, j)] - angular[r]).abs() < 1e-6,
                        "{name} angular ({r},{j})"
                    );
                }
            }
        }
    }
}

#[test]
fn check_rejects_bad_joint_vectors() {
    let arm = ArmKinematics::for_model(&RobotModel::Ur3).expect("ur3");
    let chain = arm.chain();
    assert!(matches!(
        chain.check(&[0.0; 5]),
        Err(KinematicsError::JointCount {
            expected: 6,
            got: 5
        })
    ));
    assert!(matches!(
        chain.check(&[0.0, 0.0, f64::NAN, 0.0, 0.0, 0.0]),
        Err(KinematicsError::NonFiniteJoint { index: 2, .. })
    ));
    assert!(chain.check(&chain.mid_configuration()).is_ok());
    assert!(chain.within_limits(&chain.mid_configuration()));
    assert!(!chain.within_limits(&[0.0, 0.0, 4.0, 0.0, 0.0, 0.0]));
    assert!(!chain.within_limits(&[0.0; 5]));
}

#[test]
fn unknown_links_are_errors() {
    let desc = builtin_description(&RobotModel::Ur3)
        .expect("builtin")
        .expect("loads");
    assert!(Chain::from_description(&desc, "base_link", "no_such_link").is_err());
    assert!(Chain::from_description(&desc, "tool0", "base_link").is_err());
    let fixed = Chain::from_description(&desc, "flange", "tool0").expect("fixed chain");
    assert_eq!(fixed.dof(), 0);
}

#[test]
fn mid_configuration_is_within_limits() {
    for (name, arm) in arms() {
        let mid = arm.chain().mid_configuration();
        assert!(arm.chain().within_limits(&mid), "{name}");
    }
}
