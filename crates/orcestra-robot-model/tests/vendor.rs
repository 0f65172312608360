//! The loader against the vendor robot descriptions in `../shared/robots` (reference data
//! the project did not write), and our own URDFs against them: same kinematics to 1e-9 m.
//!
//! `ORCESTRA_VENDOR_ROBOTS` points at that folder (`cargo xtask test` sets it). Without it
//! the tests fall back to `../shared/robots` beside the checkout, and fail when neither
//! exists: they never pass silently.

use std::path::PathBuf;

use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use orcestra_plan::RobotModel;
use orcestra_robot_model::{
    Geometry, JointKind, ModelWarning, PackagePath, RobotDescription, builtin_description,
    load_urdf_file,
};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn vendor_dir() -> PathBuf {
    orcestra_test_support::vendor_robots_dir()
}

fn load_vendor(relative: &str) -> RobotDescription {
    let dir = vendor_dir();
    let packages = PackagePath::new().with_front(&dir);
    load_urdf_file(&dir.join(relative), &packages)
        .unwrap_or_else(|e| panic!("vendor {relative} must load: {e}"))
}

fn ours(model: RobotModel) -> RobotDescription {
    builtin_description(&model)
        .expect("built-in")
        .unwrap_or_else(|e| panic!("our {model} must load: {e}"))
}

fn random_configuration(desc: &RobotDescription, rng: &mut ChaCha8Rng) -> Vec<f64> {
    desc.movable_joint_limits()
        .iter()
        .map(|l| {
            let (lo, hi) = if l.lower.is_finite() {
                (l.lower, l.upper)
            } else {
                (-std::f64::consts::PI, std::f64::consts::PI)
            };
            rng.random_range(lo..=hi)
        })
        .collect()
}

fn assert_same_pose(a: &Isometry3<f64>, b: &Isometry3<f64>, what: &str) {
    let dp = (a.translation.vector - b.translation.vector).norm();
    let dr = a.rotation.angle_to(&b.rotation);
    assert!(
        dp < 1e-9 && dr < 1e-9,
        "{what}: position error {dp:e} m, rotation error {dr:e} rad"
    );
}

#[test]
fn all_four_vendor_urdfs_load() {
    let cases = [
        ("ur_description/urdf/ur3.urdf", 6),
        ("kuka_fortec_support/urdf/kr600_r2830.urdf", 6),
        ("scout_description/urdf/scout_v2.urdf", 4),
        ("g1_description/g1_29dof_rev_1_0.urdf", 29),
    ];
    for (file, dof) in cases {
        let desc = load_vendor(file);
        assert_eq!(desc.dof(), dof, "{file} degrees of freedom");
        let q = desc.mid_configuration();
        let poses = desc.link_poses(&q).unwrap();
        assert!(
            poses
                .iter()
                .all(|p| p.translation.vector.iter().all(|v| v.is_finite()))
        );
    }
}

#[test]
fn vendor_meshes_resolve_through_the_package_path() {
    let ur3 = load_vendor("ur_description/urdf/ur3.urdf");
    let meshes: Vec<_> = ur3
        .links
        .iter()
        .flat_map(|l| l.visuals.iter().chain(&l.collisions))
        .filter_map(|s| match &s.geometry {
            Geometry::Mesh { path, .. } => Some(path.clone()),
            _ => None,
        })
        .collect();
    assert!(
        meshes.len() >= 12,
        "UR3 visual+collision meshes resolved: {}",
        meshes.len()
    );
    assert!(meshes.iter().all(|p| p.is_file()));
    // G1 uses paths relative to its URDF.
    let g1 = load_vendor("g1_description/g1_29dof_rev_1_0.urdf");
    assert!(g1.warnings.is_empty(), "{:?}", g1.warnings);
    assert!(
        (g1.total_mass() - 33.3).abs() < 1.0,
        "G1 mass {}",
        g1.total_mass()
    );
}

#[test]
fn missing_vendor_meshes_warn_and_fall_back() {
    let kr = load_vendor("kuka_fortec_support/urdf/kr600_r2830.urdf");
    let missing: Vec<_> = kr
        .warnings
        .iter()
        .filter_map(|w| match w {
            ModelWarning::MissingMesh { uri, link, .. } => Some((link.clone(), uri.clone())),
            _ => None,
        })
        .collect();
    assert!(
        missing
            .iter()
            .any(|(_, uri)| uri.ends_with("visual/link_3.dae")),
        "the absent link_3.dae must be reported: {missing:?}"
    );
    let (link, _) = &missing[0];
    let link = &kr.links[kr.link_id(link).unwrap()];
    assert!(
        !link.visuals.is_empty(),
        "fell back to some visual geometry"
    );

    let scout = load_vendor("scout_description/urdf/scout_v2.urdf");
    assert!(scout.warnings.iter().any(
        |w| matches!(w, ModelWarning::MissingMesh { uri, .. } if uri.ends_with("base_link.dae"))
    ));
    assert!(
        scout
            .joints
            .iter()
            .filter(|j| j.kind == JointKind::Continuous)
            .count()
            == 4
    );
}

/// FK of our UR3 and KR 600 equals the vendor FK on 1,000 random configurations, for tool0,
/// flange and every link both files share.
#[test]
fn our_arm_urdfs_match_vendor_kinematics() {
    for (model, file) in [
        (RobotModel::Ur3, "ur_description/urdf/ur3.urdf"),
        (
            RobotModel::Kr600Fortec,
            "kuka_fortec_support/urdf/kr600_r2830.urdf",
        ),
    ] {
        let vendor = load_vendor(file);
        let ours = ours(model.clone());
        assert_eq!(
            ours.movable_joint_names(),
            vendor.movable_joint_names(),
            "{model} joint order"
        );
        let same = |a: f64, b: f64| a == b || (a - b).abs() < 1e-9;
        for (a, b) in ours
            .movable_joint_limits()
            .iter()
            .zip(vendor.movable_joint_limits())
        {
            assert!(
                same(a.lower, b.lower) && same(a.upper, b.upper),
                "{model} limits {a:?} {b:?}"
            );
            assert!(same(a.velocity, b.velocity), "{model} velocity limits");
        }
        let shared: Vec<(usize, usize, &str)> = ours
            .links
            .iter()
            .enumerate()
            .filter_map(|(i, l)| {
                vendor
                    .link_id(&l.name)
                    .ok()
                    .map(|j| (i, j, l.name.as_str()))
            })
            .collect();
        for needed in ["base_link", "flange", "tool0"] {
            assert!(
                shared.iter().any(|(_, _, n)| *n == needed),
                "{model} lacks {needed}"
            );
        }
        let base_ours = ours.link_id("base_link").unwrap();
        let base_vendor = vendor.link_id("base_link").unwrap();
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        for _ in 0..1000 {
            let q = random_configuration(&vendor, &mut rng);
            let po = ours.link_poses(&q).unwrap();
            let pv = vendor.link_poses(&q).unwrap();
            for &(i, j, name) in &shared {
                let a = po[base_ours].inverse() * po[i];
                let b = pv[base_vendor].inverse() * pv[j];
                assert_same_pose(&a, &b, &format!("{model} {name} at {q:?}"));
            }
        }
    }
}

/// UR3 FK equals the standard DH model (tool0 in the controller's `base` frame, which is
/// `base_link` yawed by π).
#[test]
fn ur3_matches_its_dh_model() {
    let d = [0.1519, 0.0, 0.0, 0.11235, 0.08535, 0.0819];
    let a = [0.0, -0.24365, -0.21325, 0.0, 0.0, 0.0];
    let alpha = [
        std::f64::consts::FRAC_PI_2,
        0.0,
        0.0,
        std::f64::consts::FRAC_PI_2,
        -std::f64::consts::FRAC_PI_2,
        0.0,
    ];
    let dh = |q: &[f64]| {
        (0..6).fold(Isometry3::identity(), |t, i| {
            t * Isometry3::from_parts(
                Translation3::new(0.0, 0.0, d[i]),
                UnitQuaternion::from_axis_angle(&Vector3::z_axis(), q[i]),
            ) * Isometry3::from_parts(
                Translation3::new(a[i], 0.0, 0.0),
                UnitQuaternion::from_axis_angle(&Vector3::x_axis(), alpha[i]),
            )
        })
    };
    let ur3 = ours(RobotModel::Ur3);
    let base_link_from_base = Isometry3::from_parts(
        Translation3::identity(),
        UnitQuaternion::from_axis_angle(&Vector3::z_axis(), std::f64::consts::PI),
    );
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    for _ in 0..1000 {
        let q = random_configuration(&ur3, &mut rng);
        let poses = ur3.link_poses(&q).unwrap();
        let base_link = poses[ur3.link_id("base_link").unwrap()];
        let tool0 = poses[ur3.link_id("tool0").unwrap()];
        let urdf = base_link_from_base.inverse() * base_link.inverse() * tool0;
        assert_same_pose(&urdf, &dh(&q), &format!("UR3 DH at {q:?}"));
    }
}

#[test]
fn our_mobile_base_and_humanoid_match_the_vendor_facts() {
    let scout = ours(RobotModel::ScoutV2);
    let wheels: Vec<_> = scout
        .joints
        .iter()
        .filter(|j| j.kind == JointKind::Continuous)
        .collect();
    assert_eq!(wheels.len(), 4);
    let xs: Vec<f64> = wheels
        .iter()
        .map(|j| j.parent_from_joint.translation.x.abs())
        .collect();
    let ys: Vec<f64> = wheels
        .iter()
        .map(|j| j.parent_from_joint.translation.y.abs())
        .collect();
    assert!(
        xs.iter().all(|x| (2.0 * x - 0.498).abs() < 1e-6),
        "wheelbase {xs:?}"
    );
    assert!(
        ys.iter().all(|y| (2.0 * y - 0.58306).abs() < 1e-6),
        "track {ys:?}"
    );

    let vendor_g1 = load_vendor("g1_description/g1_29dof_rev_1_0.urdf");
    let g1 = ours(RobotModel::G1);
    assert_eq!(g1.dof(), 29);
    assert_eq!(g1.movable_joint_names(), vendor_g1.movable_joint_names());
    assert_eq!(g1.links[g1.root_link].name, "pelvis");
    assert!(
        (g1.total_mass() - vendor_g1.total_mass()).abs() < 0.5,
        "mass {} vs {}",
        g1.total_mass(),
        vendor_g1.total_mass()
    );
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    for _ in 0..200 {
        let q = random_configuration(&vendor_g1, &mut rng);
        let po = g1.link_poses(&q).unwrap();
        let pv = vendor_g1.link_poses(&q).unwrap();
        for (i, link) in g1.links.iter().enumerate() {
            if let Ok(j) = vendor_g1.link_id(&link.name) {
                assert_same_pose(&po[i], &pv[j], &format!("G1 {}", link.name));
            }
        }
    }
}

/// A COLLADA collision mesh is hulled like an STL one (the vendor UR3's wrist 3 visual,
/// used as a collision element by a URDF of our own), through the registry.
#[test]
fn a_collada_collision_mesh_becomes_a_convex_hull() {
    use orcestra_plan::Embodiment;
    use orcestra_robot_model::{CollisionGeometry, ModelRegistry};
    let dae = vendor_dir().join("ur_description/meshes/ur3/visual/wrist3.dae");
    assert!(dae.is_file(), "{} is missing", dae.display());
    let dir = std::env::temp_dir().join(format!("orcestra-dae-collision-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let urdf = dir.join("wrist.urdf");
    std::fs::write(
        &urdf,
        format!(
            r#"<robot name="wrist"><link name="base"><collision><geometry>
            <mesh filename="file://{}"/></geometry></collision></link></robot>"#,
            dae.display()
        ),
    )
    .unwrap();
    let model = RobotModel::Custom {
        urdf: urdf.display().to_string(),
        embodiment: Embodiment::Manipulator,
        tip_link: None,
    };
    let loaded = ModelRegistry::new(PackagePath::new())
        .get(&model, None)
        .expect("the URDF loads");
    assert!(
        loaded.collision.warnings().is_empty(),
        "{:?}",
        loaded.collision.warnings()
    );
    let shapes = loaded.collision.link_shapes(0);
    assert_eq!(shapes.len(), 1);
    let CollisionGeometry::ConvexHull(hull) = &shapes[0].geometry else {
        panic!("a hull, got {:?}", shapes[0].geometry)
    };
    assert!(hull.vertices().len() >= 8);
    // The wrist 3 is a few centimetres across: its hull is neither a point nor metres wide.
    let (mut lo, mut hi) = (
        Vector3::repeat(f64::INFINITY),
        Vector3::repeat(f64::NEG_INFINITY),
    );
    for v in hull.vertices() {
        lo = lo.inf(&v.coords);
        hi = hi.sup(&v.coords);
    }
    let size = hi - lo;
    assert!(size.max() < 0.2 && size.min() > 0.01, "hull extents {size}");
    let _ = std::fs::remove_dir_all(&dir);
}
