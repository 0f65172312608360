//! Hostile URDFs get typed errors, never panics.

use orcestra_robot_model::{ModelError, PackagePath, parse_urdf_str};

fn parse(xml: &str) -> Result<orcestra_robot_model::RobotDescription, ModelError> {
    parse_urdf_str(xml, None, &PackagePath::new())
}

const TWO_LINKS: &str = r#"<robot name="r">
  <link name="a"/><link name="b"/>
  <joint name="j" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
</robot>"#;

#[test]
fn a_minimal_chain_loads() {
    let d = parse(TWO_LINKS).unwrap();
    assert_eq!(d.dof(), 1);
    assert!(matches!(
        d.link_poses(&[0.1, 0.2]),
        Err(ModelError::JointCount {
            expected: 1,
            got: 2
        })
    ));
    assert!(matches!(
        d.link_poses(&[f64::NAN]),
        Err(ModelError::NonFiniteJoint { index: 0, .. })
    ));
    assert!(matches!(
        d.check_joint_limits(&[2.0]),
        Err(ModelError::OutOfLimits { .. })
    ));
    assert!(matches!(
        d.link_pose(&[0.0], "nope"),
        Err(ModelError::UnknownLink { .. })
    ));
    assert!(matches!(
        d.chain_joints("b", "a"),
        Err(ModelError::NotAnAncestor { .. })
    ));
}

#[test]
fn missing_parent_link_is_an_error() {
    let xml = TWO_LINKS.replace(r#"<parent link="a"/>"#, r#"<parent link="ghost"/>"#);
    assert!(
        matches!(parse(&xml), Err(ModelError::MissingLink { ref link, .. }) if link == "ghost")
    );
}

#[test]
fn cycles_are_an_error() {
    let xml = r#"<robot name="r">
      <link name="root"/><link name="a"/><link name="b"/>
      <joint name="r_a" type="fixed"><parent link="root"/><child link="a"/></joint>
      <joint name="a_b" type="fixed"><parent link="a"/><child link="b"/></joint>
      <joint name="b_a" type="fixed"><parent link="b"/><child link="root"/></joint>
    </robot>"#;
    assert!(
        matches!(parse(xml), Err(ModelError::Cycle(_))),
        "{:?}",
        parse(xml).err()
    );
}

#[test]
fn two_roots_are_an_error() {
    let xml = r#"<robot name="r"><link name="a"/><link name="b"/></robot>"#;
    assert!(matches!(parse(xml), Err(ModelError::RootCount(_))));
}

#[test]
fn malformed_xml_and_bad_numbers_are_errors() {
    assert!(matches!(
        parse("<robot name="),
        Err(ModelError::Urdf { .. })
    ));
    let xml = TWO_LINKS.replace(r#"axis xyz="0 0 1""#, r#"axis xyz="0 0 0""#);
    assert!(matches!(parse(&xml), Err(ModelError::ZeroAxis(_))));
    let xml = TWO_LINKS.replace(r#"lower="-1" upper="1""#, r#"lower="1" upper="-1""#);
    assert!(matches!(
        parse(&xml),
        Err(ModelError::InvertedLimits { .. })
    ));
    let xml = TWO_LINKS.replace(r#"type="revolute""#, r#"type="floating""#);
    assert!(matches!(
        parse(&xml),
        Err(ModelError::UnsupportedJoint { .. })
    ));
    let xml = TWO_LINKS.replace(r#"<link name="b"/>"#, r#"<link name="a"/>"#);
    assert!(parse(&xml).is_err());
}

#[test]
fn a_missing_mesh_warns_and_falls_back() {
    let xml = r#"<robot name="r">
      <link name="a">
        <visual><geometry><mesh filename="package://nowhere/meshes/a.stl"/></geometry></visual>
        <collision><geometry><box size="0.1 0.2 0.3"/></geometry></collision>
      </link>
    </robot>"#;
    let d = parse(xml).unwrap();
    assert_eq!(d.warnings.len(), 1, "{:?}", d.warnings);
    assert_eq!(
        d.links[0].visuals.len(),
        1,
        "visual fell back to the collision box"
    );
    assert!(d.warnings[0].to_string().contains("nowhere"));
}

#[test]
fn package_uris_resolve_through_the_search_path() {
    let root = std::env::temp_dir().join(format!("orcestra-pkg-{}", std::process::id()));
    let mesh = root.join("my_robot/meshes/a.stl");
    std::fs::create_dir_all(mesh.parent().unwrap()).unwrap();
    std::fs::write(&mesh, b"solid a\nendsolid a\n").unwrap();
    let packages = PackagePath::new().with_front(&root);
    assert_eq!(
        packages.resolve("package://my_robot/meshes/a.stl", None),
        Some(mesh.clone())
    );
    // The folder of the package itself on the path also works.
    let packages = PackagePath::new().with_front(root.join("my_robot"));
    assert_eq!(
        packages.resolve("package://my_robot/meshes/a.stl", None),
        Some(root.join("my_robot").join("meshes/a.stl"))
    );
    // Relative to the URDF.
    assert_eq!(
        PackagePath::new().resolve("meshes/a.stl", Some(&root.join("my_robot"))),
        Some(root.join("my_robot/meshes/a.stl"))
    );
    assert_eq!(packages.resolve("package://other/meshes/a.stl", None), None);
    std::fs::remove_dir_all(&root).unwrap();
}
