//! `orcestra fk`: pose of a URDF link in the URDF root frame.

use std::path::PathBuf;

use orcestra_plan::PoseJson;
use orcestra_robot_model::load_urdf_file;

use super::{PackageArgs, print_json};
use crate::{Failure, Outcome, ResultExt, args, bad_input};

/// Arguments of `orcestra fk`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// The URDF file.
    #[arg(long)]
    pub urdf: PathBuf,
    #[command(flatten)]
    pub packages: PackageArgs,
    /// Joint values in the URDF's movable-joint order (see --list-joints), rad / m.
    #[arg(
        long,
        allow_hyphen_values = true,
        required_unless_present = "list_joints"
    )]
    pub joints: Option<String>,
    /// Link to report (default: the last link in the file that has no children, e.g. `tool0`).
    #[arg(long)]
    pub link: Option<String>,
    /// Print the movable joints in joint-vector order, with their limits, and exit.
    #[arg(long)]
    pub list_joints: bool,
}

#[derive(serde::Serialize)]
struct FkOutput<'a> {
    link: &'a str,
    position: [f64; 3],
    orientation: [f64; 4],
}

#[derive(serde::Serialize)]
struct JointInfo<'a> {
    index: usize,
    name: &'a str,
    kind: String,
    lower: Option<f64>,
    upper: Option<f64>,
    velocity: Option<f64>,
}

/// Runs `orcestra fk`.
pub fn run(args: &Args) -> Result<Outcome, Failure> {
    let desc = load_urdf_file(&args.urdf, &args.packages.search_path()).input()?;
    for w in &desc.warnings {
        eprintln!("orcestra: warning: {w}");
    }
    if args.list_joints {
        let joints: Vec<JointInfo> = desc
            .movable_joints
            .iter()
            .enumerate()
            .map(|(index, &j)| {
                let joint = &desc.joints[j];
                let finite = |v: f64| v.is_finite().then_some(v);
                JointInfo {
                    index,
                    name: &joint.name,
                    kind: format!("{:?}", joint.kind).to_lowercase(),
                    lower: finite(joint.limits.lower),
                    upper: finite(joint.limits.upper),
                    velocity: finite(joint.limits.velocity),
                }
            })
            .collect();
        print_json(&joints);
        return Ok(Outcome::Ok);
    }
    let q = args::numbers(args.joints.as_deref().unwrap_or_default())
        .map_err(|e| bad_input(format!("--joints: {e:#}")))?;
    desc.check_joint_limits(&q).input()?;
    let link = match &args.link {
        Some(name) => name.clone(),
        None => desc
            .links
            .iter()
            .rev()
            .find(|l| l.child_joints.is_empty())
            .map(|l| l.name.clone())
            .ok_or_else(|| bad_input("the URDF has no links"))?,
    };
    let pose = desc.link_pose(&q, &link).input()?;
    let json = PoseJson::from_isometry(&pose);
    print_json(&FkOutput {
        link: &link,
        position: json.position,
        orientation: json.orientation,
    });
    Ok(Outcome::Ok)
}
