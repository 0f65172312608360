//! Reach checks, the sampled reach volume, and the G1 arm joint bookkeeping.

use nalgebra::{Point3, Vector3};
use orcestra_kinematics::{ArmKinematics, humanoid, reach_check, reach_shell, sample_reach_volume};
use orcestra_plan::{Hand, RobotModel};
use orcestra_robot_model::builtin_description;

fn arms() -> Vec<ArmKinematics> {
    vec![
        ArmKinematics::for_model(&RobotModel::Ur3).expect("ur3"),
        ArmKinematics::for_model(&RobotModel::Kr600Fortec).expect("kr600"),
        humanoid::g1_arm(Hand::Left).expect("g1"),
    ]
}

#[test]
fn shell_radii_are_plausible() {
    let ur3 = reach_shell(&ArmKinematics::for_model(&RobotModel::Ur3).expect("ur3"));
    // UR3: 500 mm reach to the wrist, tool0 a little further.
    assert!(ur3.max_radius > 0.5 && ur3.max_radius < 0.65, "{ur3:?}");
    assert!((ur3.shoulder.z - 0.1519).abs() < 1e-9);
    let kr = reach_shell(&ArmKinematics::for_model(&RobotModel::Kr600Fortec).expect("kr600"));
    // KR 600 R2830, measured from the A1 joint origin 0.4 m above the base: the upper arm
    // (1.3 m) and forearm (1.025 m) behind a 0.5 m / 0.645 m shoulder offset, plus the 0.29 m
    // flange.
    assert!((kr.shoulder.z - 0.4).abs() < 1e-9);
    assert!(kr.max_radius > 3.2 && kr.max_radius < 3.6, "{kr:?}");
    for arm in arms() {
        let s = reach_shell(&arm);
        assert!(s.min_radius >= 0.0 && s.min_radius < s.max_radius);
    }
}

#[test]
fn reach_check_inside_and_outside() {
    for arm in arms() {
        let chain = arm.chain();
        let shell = reach_shell(&arm);
        // A configuration's own tip is reachable.
        let q: Vec<f64> = chain.limits().iter().map(|l| l.mid() + 0.1).collect();
        let p = Point3::from(chain.fk(&q).translation.vector);
        let check = reach_check(&arm, &p);
        assert!(check.reachable, "{}: {check:?}", chain.tip_link());
        assert_eq!(check.distance_outside, 0.0);
        // Far away: unreachable, with the distance beyond the chain's true reach bound (the
        // sum of its link offsets from the shoulder), which lies at or beyond the shell.
        let far = shell.shoulder + Vector3::new(0.0, 1.0, 0.0) * (2.0 * shell.max_radius);
        let check = reach_check(&arm, &far);
        assert!(!check.reachable);
        let (shoulder, bound) = chain.reach_bound();
        assert!(
            bound >= shell.max_radius - 1e-9,
            "{bound} < {}",
            shell.max_radius
        );
        let beyond = (far - shoulder).norm() - bound;
        assert!(
            (check.distance_outside - beyond).abs() < 1e-9,
            "{check:?} vs {beyond}"
        );
        assert!(check.distance_outside <= shell.max_radius + 1e-9);
        // Just beyond the shell: decided by IK, still unreachable with a positive distance.
        let near = shell.shoulder + Vector3::new(1.0, 0.0, 0.0) * (shell.max_radius * 1.02);
        let check = reach_check(&arm, &near);
        assert!(!check.reachable, "{}: {check:?}", chain.tip_link());
        assert!(check.distance_outside > 0.0);
    }
}

#[test]
fn reach_volume_points_lie_in_the_shell() {
    for arm in arms() {
        let volume = sample_reach_volume(&arm, 2000, 9);
        assert_eq!(volume.points.len(), 2000);
        for p in &volume.points {
            let d = (p - volume.shoulder).norm();
            assert!(d >= volume.min_radius - 1e-9 && d <= volume.max_radius + 1e-9);
        }
        // Reproducible.
        assert_eq!(
            sample_reach_volume(&arm, 10, 9).points,
            volume.points[..10].to_vec()
        );
    }
}

#[test]
fn g1_arm_indices_match_the_builtin_description() {
    let desc = builtin_description(&RobotModel::G1)
        .expect("g1")
        .expect("loads");
    assert_eq!(desc.dof(), 29);
    for hand in [Hand::Left, Hand::Right] {
        let by_name = humanoid::g1_arm_joint_indices(&desc, hand).expect("indices");
        assert_eq!(by_name, humanoid::g1_arm_indices(hand));
        let names = desc.movable_joint_names();
        for (i, name) in by_name.iter().zip(humanoid::g1_arm_joint_names(hand)) {
            assert_eq!(names[*i], name);
        }
    }
    let mut full = vec![0.0; 29];
    let arm = [0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7];
    assert!(humanoid::write_arm_to_full(Hand::Right, &arm, &mut full));
    assert_eq!(humanoid::arm_from_full(Hand::Right, &full), Some(arm));
    assert_eq!(humanoid::arm_from_full(Hand::Left, &full), Some([0.0; 7]));
    assert!(!humanoid::write_arm_to_full(
        Hand::Left,
        &arm,
        &mut [0.0; 20]
    ));
}

#[test]
fn g1_arm_frame_agrees_with_the_full_body() {
    // The arm chain's FK equals torso -> hand from the 29-DoF tree.
    let desc = builtin_description(&RobotModel::G1)
        .expect("g1")
        .expect("loads");
    for hand in [Hand::Left, Hand::Right] {
        let arm = humanoid::g1_arm(hand).expect("arm");
        let mut full = desc.mid_configuration();
        let q = [0.3, 0.2, -0.1, 0.5, 0.1, -0.2, 0.3];
        assert!(humanoid::write_arm_to_full(hand, &q, &mut full));
        let torso = desc.link_pose(&full, "torso_link").expect("torso");
        let hand_pose = desc
            .link_pose(&full, humanoid::g1_hand_link(hand))
            .expect("hand");
        let expected = torso.inverse() * hand_pose;
        let got = arm.chain().fk(&q);
        assert!((expected.translation.vector - got.translation.vector).norm() < 1e-12);
    }
}
