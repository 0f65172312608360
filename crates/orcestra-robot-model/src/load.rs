//! URDF → [`RobotDescription`]: structure checks, unit conversion, mesh resolution.

use std::collections::HashMap;
use std::path::Path;

use nalgebra::{Isometry3, Matrix3, Translation3, Unit, UnitQuaternion, Vector3};

use crate::tree::{
    Geometry, Inertial, Joint, JointKind, JointLimits, Link, ModelWarning, RobotDescription, Shape,
};
use crate::{ModelError, PackagePath};

/// Loads a URDF file; relative and `package://` mesh paths resolve through `packages` and the
/// file's own folder. Missing meshes become warnings with a primitive fallback.
pub fn load_urdf_file(path: &Path, packages: &PackagePath) -> Result<RobotDescription, ModelError> {
    let xml = std::fs::read_to_string(path).map_err(|source| ModelError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    let dir = path.parent().map(|d| {
        if d.as_os_str().is_empty() {
            Path::new(".")
        } else {
            d
        }
    });
    parse(&xml, &path.display().to_string(), dir, packages)
}

/// Parses URDF text; `base_dir` is where relative mesh paths resolve from.
pub fn parse_urdf_str(
    xml: &str,
    base_dir: Option<&Path>,
    packages: &PackagePath,
) -> Result<RobotDescription, ModelError> {
    parse(xml, "<string>", base_dir, packages)
}

fn parse(
    xml: &str,
    origin: &str,
    base_dir: Option<&Path>,
    packages: &PackagePath,
) -> Result<RobotDescription, ModelError> {
    let robot = urdf_rs::read_from_string(xml).map_err(|e| ModelError::Urdf {
        origin: origin.to_owned(),
        message: e.to_string(),
    })?;
    build(robot, base_dir, packages)
}

fn pose(p: &urdf_rs::Pose, what: &str) -> Result<Isometry3<f64>, ModelError> {
    let (xyz, rpy) = (p.xyz.0, p.rpy.0);
    if xyz.iter().chain(rpy.iter()).any(|v| !v.is_finite()) {
        return Err(ModelError::NonFinite(format!("origin of {what}")));
    }
    Ok(Isometry3::from_parts(
        Translation3::new(xyz[0], xyz[1], xyz[2]),
        UnitQuaternion::from_euler_angles(rpy[0], rpy[1], rpy[2]),
    ))
}

fn finite(values: &[f64], what: impl FnOnce() -> String) -> Result<(), ModelError> {
    if values.iter().all(|v| v.is_finite()) {
        Ok(())
    } else {
        Err(ModelError::NonFinite(what()))
    }
}

fn build(
    robot: urdf_rs::Robot,
    base_dir: Option<&Path>,
    packages: &PackagePath,
) -> Result<RobotDescription, ModelError> {
    // Link names → file index, rejecting duplicates.
    let mut link_index = HashMap::new();
    for (i, link) in robot.links.iter().enumerate() {
        if link_index.insert(link.name.clone(), i).is_some() {
            return Err(ModelError::DuplicateLink(link.name.clone()));
        }
    }
    let mut joint_names = HashMap::new();
    let mut parent_of: Vec<Option<usize>> = vec![None; robot.links.len()];
    for (j, joint) in robot.joints.iter().enumerate() {
        if joint_names.insert(joint.name.clone(), j).is_some() {
            return Err(ModelError::DuplicateJoint(joint.name.clone()));
        }
        let lookup = |name: &str| {
            link_index
                .get(name)
                .copied()
                .ok_or_else(|| ModelError::MissingLink {
                    joint: joint.name.clone(),
                    link: name.to_owned(),
                })
        };
        lookup(&joint.parent.link)?;
        let child = lookup(&joint.child.link)?;
        if let Some(first) = parent_of[child] {
            return Err(ModelError::TwoParents {
                link: joint.child.link.clone(),
                first: robot.joints[first].name.clone(),
                second: joint.name.clone(),
            });
        }
        parent_of[child] = Some(j);
    }
    let roots: Vec<usize> = (0..robot.links.len())
        .filter(|&i| parent_of[i].is_none())
        .collect();
    if roots.len() != 1 {
        // With every link having at most one parent, zero roots means a cycle.
        if roots.is_empty() && !robot.links.is_empty() {
            return Err(ModelError::Cycle(robot.links[0].name.clone()));
        }
        return Err(ModelError::RootCount(
            roots.iter().map(|&i| robot.links[i].name.clone()).collect(),
        ));
    }

    // Breadth-first from the root: parents before children. Links not reached sit on a cycle.
    let mut children: Vec<Vec<usize>> = vec![Vec::new(); robot.links.len()];
    for (j, joint) in robot.joints.iter().enumerate() {
        children[link_index[&joint.parent.link]].push(j);
    }
    let mut order = vec![roots[0]];
    let mut cursor = 0;
    while cursor < order.len() {
        let link = order[cursor];
        cursor += 1;
        for &j in &children[link] {
            order.push(link_index[&robot.joints[j].child.link]);
        }
    }
    if order.len() != robot.links.len() {
        let stranded = (0..robot.links.len())
            .find(|i| !order.contains(i))
            .expect("a link outside the tree");
        return Err(ModelError::Cycle(robot.links[stranded].name.clone()));
    }
    let mut new_index = vec![0; robot.links.len()];
    for (new, &old) in order.iter().enumerate() {
        new_index[old] = new;
    }

    let mut warnings = Vec::new();
    let mut joints = Vec::with_capacity(robot.joints.len());
    let mut movable_joints = Vec::new();
    for (j, joint) in robot.joints.iter().enumerate() {
        let kind = match joint.joint_type {
            urdf_rs::JointType::Fixed => JointKind::Fixed,
            urdf_rs::JointType::Revolute => JointKind::Revolute,
            urdf_rs::JointType::Continuous => JointKind::Continuous,
            urdf_rs::JointType::Prismatic => JointKind::Prismatic,
            ref other => {
                return Err(ModelError::UnsupportedJoint {
                    joint: joint.name.clone(),
                    kind: format!("{other:?}").to_lowercase(),
                });
            }
        };
        let axis_raw = Vector3::from(joint.axis.xyz.0);
        finite(axis_raw.as_slice(), || {
            format!("axis of joint `{}`", joint.name)
        })?;
        let axis = if kind == JointKind::Fixed {
            Unit::try_new(axis_raw, 1e-12).unwrap_or(Vector3::x_axis())
        } else {
            Unit::try_new(axis_raw, 1e-12)
                .ok_or_else(|| ModelError::ZeroAxis(joint.name.clone()))?
        };
        let l = &joint.limit;
        let limits = match kind {
            JointKind::Continuous | JointKind::Fixed => JointLimits {
                lower: f64::NEG_INFINITY,
                upper: f64::INFINITY,
                velocity: positive_or_inf(l.velocity),
                effort: positive_or_inf(l.effort),
                acceleration: l.acceleration.is_finite().then_some(l.acceleration),
            },
            JointKind::Revolute | JointKind::Prismatic => {
                if l.lower.is_nan() || l.upper.is_nan() {
                    return Err(ModelError::NonFinite(format!(
                        "limits of joint `{}`",
                        joint.name
                    )));
                }
                if l.lower > l.upper {
                    return Err(ModelError::InvertedLimits {
                        joint: joint.name.clone(),
                        lower: l.lower,
                        upper: l.upper,
                    });
                }
                JointLimits {
                    lower: l.lower,
                    upper: l.upper,
                    velocity: positive_or_inf(l.velocity),
                    effort: positive_or_inf(l.effort),
                    acceleration: (l.acceleration.is_finite() && l.acceleration > 0.0)
                        .then_some(l.acceleration),
                }
            }
        };
        if joint.mimic.is_some() {
            warnings.push(ModelWarning::MimicIgnored {
                joint: joint.name.clone(),
            });
        }
        let dof_index = kind.is_movable().then(|| {
            movable_joints.push(j);
            movable_joints.len() - 1
        });
        joints.push(Joint {
            name: joint.name.clone(),
            kind,
            parent_link: new_index[link_index[&joint.parent.link]],
            child_link: new_index[link_index[&joint.child.link]],
            parent_from_joint: pose(&joint.origin, &format!("joint `{}`", joint.name))?,
            axis,
            limits,
            dof_index,
        });
    }

    let mut links: Vec<Link> = Vec::with_capacity(order.len());
    for &old in &order {
        let link = &robot.links[old];
        let inertial = inertial(link)?;
        let collisions = shapes(
            link,
            link.collision
                .iter()
                .map(|c| (&c.origin, &c.geometry, None)),
            base_dir,
            packages,
            &mut warnings,
            None,
        )?;
        let visuals = shapes(
            link,
            link.visual.iter().map(|v| {
                let color = v
                    .material
                    .as_ref()
                    .and_then(|m| m.color.as_ref())
                    .map(|c| c.rgba.0.map(|x| x as f32))
                    .or_else(|| {
                        // Material defined once at robot level and referenced by name.
                        let name = v.material.as_ref()?.name.as_str();
                        robot
                            .materials
                            .iter()
                            .find(|m| m.name == name)?
                            .color
                            .as_ref()
                            .map(|c| c.rgba.0.map(|x| x as f32))
                    });
                (&v.origin, &v.geometry, color)
            }),
            base_dir,
            packages,
            &mut warnings,
            Some(&collisions),
        )?;
        links.push(Link {
            name: link.name.clone(),
            inertial,
            visuals,
            collisions,
            parent_joint: parent_of[old],
            child_joints: children[old].clone(),
        });
    }
    Ok(RobotDescription {
        name: robot.name,
        links,
        joints,
        root_link: 0,
        movable_joints,
        warnings,
        collision: Default::default(),
    })
}

fn positive_or_inf(v: f64) -> f64 {
    if v.is_finite() && v > 0.0 {
        v
    } else {
        f64::INFINITY
    }
}

fn inertial(link: &urdf_rs::Link) -> Result<Option<Inertial>, ModelError> {
    let i = &link.inertial;
    let t = &i.inertia;
    let values = [i.mass.value, t.ixx, t.ixy, t.ixz, t.iyy, t.iyz, t.izz];
    finite(&values, || format!("inertial of link `{}`", link.name))?;
    if i.mass.value <= 0.0 {
        return Ok(None);
    }
    Ok(Some(Inertial {
        link_from_com: pose(&i.origin, &format!("inertial of link `{}`", link.name))?,
        mass: i.mass.value,
        inertia: Matrix3::new(
            t.ixx, t.ixy, t.ixz, t.ixy, t.iyy, t.iyz, t.ixz, t.iyz, t.izz,
        ),
    }))
}

type Element<'a> = (&'a urdf_rs::Pose, &'a urdf_rs::Geometry, Option<[f32; 4]>);

fn shapes<'a>(
    link: &urdf_rs::Link,
    elements: impl Iterator<Item = Element<'a>>,
    base_dir: Option<&Path>,
    packages: &PackagePath,
    warnings: &mut Vec<ModelWarning>,
    fallback: Option<&[Shape]>,
) -> Result<Vec<Shape>, ModelError> {
    let mut out = Vec::new();
    for (origin, geometry, color) in elements {
        let what = || format!("geometry of link `{}`", link.name);
        let link_from_shape = pose(origin, &what())?;
        let geometry = match geometry {
            urdf_rs::Geometry::Box { size } => {
                finite(&size.0, what)?;
                Geometry::Box {
                    half_extents: Vector3::from(size.0) * 0.5,
                }
            }
            urdf_rs::Geometry::Cylinder { radius, length } => {
                finite(&[*radius, *length], what)?;
                Geometry::Cylinder {
                    radius: *radius,
                    length: *length,
                }
            }
            urdf_rs::Geometry::Capsule { radius, length } => {
                finite(&[*radius, *length], what)?;
                Geometry::Capsule {
                    radius: *radius,
                    length: *length,
                }
            }
            urdf_rs::Geometry::Sphere { radius } => {
                finite(&[*radius], what)?;
                Geometry::Sphere { radius: *radius }
            }
            urdf_rs::Geometry::Mesh { filename, scale } => {
                let scale = scale
                    .as_ref()
                    .map_or(Vector3::repeat(1.0), |s| Vector3::from(s.0));
                finite(scale.as_slice(), what)?;
                match packages.resolve(filename, base_dir) {
                    Some(path) => Geometry::Mesh { path, scale },
                    None => {
                        // A visual falls back to the link's collision shapes; a collision
                        // mesh that is missing is dropped (the link keeps its mass).
                        let used = match fallback {
                            Some(collisions) if !collisions.is_empty() => {
                                out.extend(collisions.iter().map(|c| Shape { color, ..c.clone() }));
                                "the link's collision geometry"
                            }
                            Some(_) => {
                                out.push(Shape {
                                    link_from_shape,
                                    geometry: Geometry::Sphere { radius: 0.02 },
                                    color,
                                });
                                "a 2 cm marker sphere"
                            }
                            None => "nothing (collision element dropped)",
                        };
                        tracing::warn!(link = %link.name, uri = %filename, fallback = used, "mesh not found");
                        warnings.push(ModelWarning::MissingMesh {
                            link: link.name.clone(),
                            uri: filename.clone(),
                            fallback: used.to_owned(),
                        });
                        continue;
                    }
                }
            }
        };
        out.push(Shape {
            link_from_shape,
            geometry,
            color,
        });
    }
    Ok(out)
}
