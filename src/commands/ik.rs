//! `orcestra ik`: joint values that put an arm's tip at a pose.

use std::path::PathBuf;

use nalgebra::{Isometry3, Point3, Quaternion, Translation3, UnitQuaternion};
use orcestra_kinematics::chain::Chain;
use orcestra_kinematics::humanoid::g1_arm;
use orcestra_kinematics::ik::{ArmKinematics, IkOptions, IkTarget, SolverKind};
use orcestra_plan::{Hand, RobotModel};
use orcestra_robot_model::load_urdf_file;

use super::{PackageArgs, print_json};
use crate::{Failure, Outcome, ResultExt, args, bad_input};

/// Arguments of `orcestra ik`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Built-in arm: ur3, kr600_fortec (tool0 in base_link), g1_left_arm, g1_right_arm.
    #[arg(long, conflicts_with = "urdf", required_unless_present = "urdf")]
    pub robot: Option<String>,
    /// Any URDF (with --tip, and --base when the chain does not start at the root).
    #[arg(long, requires = "tip")]
    pub urdf: Option<PathBuf>,
    #[command(flatten)]
    pub packages: PackageArgs,
    /// Tip link of the chain (with --urdf).
    #[arg(long)]
    pub tip: Option<String>,
    /// Base link of the chain (with --urdf; default: the URDF root).
    #[arg(long)]
    pub base: Option<String>,
    /// Target `x,y,z,qx,qy,qz,qw` of the tip in the base link frame (m; unit quaternion);
    /// `x,y,z` alone with --position-only.
    #[arg(long, allow_hyphen_values = true)]
    pub pose: String,
    /// Solve for the tip position only (taught TCP targets are positions).
    #[arg(long)]
    pub position_only: bool,
    /// Seed configuration (default: mid-limits); the nearest solution to it is returned.
    #[arg(long, allow_hyphen_values = true)]
    pub seed: Option<String>,
    /// Solver: default (closed form where the arm has one), numeric, ccd.
    #[arg(long, default_value = "default")]
    pub solver: String,
}

#[derive(serde::Serialize)]
struct IkOutput<'a> {
    joints: Vec<f64>,
    joint_names: &'a [String],
    position_error_m: f64,
    rotation_error_rad: f64,
}

#[derive(serde::Serialize)]
struct IkFailure {
    error: &'static str,
    message: String,
}

fn arm_for(args: &Args) -> Result<ArmKinematics, Failure> {
    if let Some(robot) = &args.robot {
        return match robot.as_str() {
            "g1_left_arm" => g1_arm(Hand::Left).input(),
            "g1_right_arm" => g1_arm(Hand::Right).input(),
            key => {
                let model = RobotModel::from_key(key).ok_or_else(|| {
                    bad_input(format!(
                        "unknown robot `{key}`; use ur3, kr600_fortec, g1_left_arm, g1_right_arm, or --urdf FILE --tip LINK"
                    ))
                })?;
                ArmKinematics::for_model(&model).input()
            }
        };
    }
    let urdf = args
        .urdf
        .as_ref()
        .ok_or_else(|| bad_input("--robot or --urdf is required"))?;
    let desc = load_urdf_file(urdf, &args.packages.search_path()).input()?;
    let base = match &args.base {
        Some(b) => b.clone(),
        None => desc.links[desc.root_link].name.clone(),
    };
    let tip = args
        .tip
        .as_deref()
        .ok_or_else(|| bad_input("--tip is required with --urdf"))?;
    let chain = Chain::from_description(&desc, &base, tip).input()?;
    Ok(ArmKinematics::from_chain(chain))
}

/// Runs `orcestra ik`.
pub fn run(args: &Args) -> Result<Outcome, Failure> {
    let arm = arm_for(args)?;
    let chain = arm.chain();
    let values = args::numbers(&args.pose).map_err(|e| bad_input(format!("--pose: {e:#}")))?;
    let target = match (values.as_slice(), args.position_only) {
        ([x, y, z], true) | ([x, y, z, _, _, _, _], true) => {
            IkTarget::Position(Point3::new(*x, *y, *z))
        }
        ([x, y, z, qx, qy, qz, qw], false) => {
            let q = Quaternion::new(*qw, *qx, *qy, *qz);
            if (q.norm() - 1.0).abs() > 1e-3 {
                return Err(bad_input(format!(
                    "--pose quaternion has norm {:.6}, expected 1",
                    q.norm()
                )));
            }
            IkTarget::Pose(Isometry3::from_parts(
                Translation3::new(*x, *y, *z),
                UnitQuaternion::new_normalize(q),
            ))
        }
        (_, true) => {
            return Err(bad_input(
                "--pose needs x,y,z (or 7 values) with --position-only",
            ));
        }
        (v, false) => {
            return Err(bad_input(format!(
                "--pose needs 7 values x,y,z,qx,qy,qz,qw (got {}); add --position-only for x,y,z",
                v.len()
            )));
        }
    };
    let seed = match &args.seed {
        Some(text) => {
            let seed = args::numbers(text).map_err(|e| bad_input(format!("--seed: {e:#}")))?;
            chain.check(&seed).input()?;
            seed
        }
        None => chain.mid_configuration(),
    };
    let kind = match args.solver.as_str() {
        "default" => SolverKind::Default,
        "numeric" => SolverKind::Numeric,
        "ccd" => SolverKind::Ccd,
        other => {
            return Err(bad_input(format!(
                "unknown solver `{other}` (default, numeric, ccd)"
            )));
        }
    };
    match arm.solve_with(kind, &target, &seed, &IkOptions::default()) {
        Ok(joints) => {
            let reached = chain.fk(&joints);
            let (position_error_m, rotation_error_rad) = match &target {
                IkTarget::Pose(goal) => orcestra_kinematics::ik::pose_error(goal, &reached),
                IkTarget::Position(p) => ((reached.translation.vector - p.coords).norm(), 0.0),
            };
            print_json(&IkOutput {
                joints,
                joint_names: chain.joint_names(),
                position_error_m,
                rotation_error_rad,
            });
            Ok(Outcome::Ok)
        }
        Err(e) => {
            print_json(&IkFailure {
                error: ik_error_kind(&e),
                message: e.to_string(),
            });
            Ok(Outcome::Rejected)
        }
    }
}

fn ik_error_kind(e: &orcestra_kinematics::ik::IkError) -> &'static str {
    use orcestra_kinematics::ik::IkError as E;
    match e {
        E::Unreachable { .. } => "unreachable",
        E::NoSolutionWithinLimits => "joint_limits",
        E::NotConverged { .. } => "not_converged",
        E::Timeout => "timeout",
        E::NonFiniteTarget => "non_finite_target",
        E::WrongSeedLength { .. } => "wrong_seed_length",
        #[allow(unreachable_patterns)]
        _ => "ik_failed",
    }
}
