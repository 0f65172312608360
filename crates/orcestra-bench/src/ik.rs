//! `ik`: IK solvers side by side on the UR3 and the KR 600, TRAC-IK protocol.
//!
//! For each robot: `--samples` random configurations drawn uniformly within the joint limits
//! (continuous joints within [-π, π]; seeded), their FK poses as targets, every solve from
//! the mid-limits seed with a 5 ms budget. A solve succeeds when it returns within the
//! budget a joint vector within the limits whose FK (orcestra's chain, for every solver)
//! is within 1e-5 m and 1e-5 rad of the target. Solvers: orcestra's `default` (closed form),
//! `numeric` (damped least squares), `ccd`, and `k_jacobian`: the `k` crate's
//! `JacobianIkSolver` on a chain that `k` loads from the same URDF, tolerances 1e-5, 100
//! iterations per attempt, restarted from random configurations within the limits while the
//! budget lasts (as TRAC-IK runs KDL).
//!
//! `--json` prints an array of rows `{"robot","solver","samples","success_rate","mean_us",
//! "median_us","p99_us"}`, `success_rate` a fraction in 0..1, times over all solves
//! (successes and failures) in microseconds. Without `--json`, a table.

use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use anyhow::{Context, Result, bail, ensure};
use k::InverseKinematicsSolver;
use nalgebra::Isometry3;
use orcestra_kinematics::{ArmKinematics, IkOptions, IkTarget, SolverKind, pose_error};
use orcestra_plan::RobotModel;
use orcestra_robot_model::{PackagePath, load_urdf_file};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::Serialize;

/// Options of the `ik` benchmark.
#[derive(clap::Args)]
pub struct Args {
    /// Print JSON rows instead of a table.
    #[arg(long)]
    pub json: bool,
    /// Random configurations per robot.
    #[arg(long, default_value_t = 10_000)]
    pub samples: usize,
    /// Seed of the configuration generator.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Folder holding `ur3.urdf` and `kr600_fortec.urdf` (default: the workspace's
    /// `assets/robots`).
    #[arg(long)]
    pub urdf_dir: Option<PathBuf>,
    /// Solvers to run, comma-separated (default: default,numeric,ccd,k_jacobian).
    #[arg(long, value_delimiter = ',')]
    pub solvers: Option<Vec<String>>,
}

/// One result row.
#[derive(Debug, Serialize)]
struct Row {
    robot: String,
    solver: String,
    samples: usize,
    /// Fraction of successful solves, 0..1.
    success_rate: f64,
    mean_us: f64,
    median_us: f64,
    p99_us: f64,
}

const TOLERANCE: f64 = 1e-5;
const BUDGET: Duration = Duration::from_millis(5);
const SOLVERS: [&str; 4] = ["default", "numeric", "ccd", "k_jacobian"];

/// Runs the benchmark and prints the rows.
pub fn run(args: &Args) -> Result<()> {
    let dir = args
        .urdf_dir
        .clone()
        .unwrap_or_else(|| Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets/robots"));
    let solvers: Vec<String> = match &args.solvers {
        Some(list) => list.clone(),
        None => SOLVERS.iter().map(|s| s.to_string()).collect(),
    };
    for s in &solvers {
        ensure!(
            SOLVERS.contains(&s.as_str()),
            "unknown solver `{s}`; known: {SOLVERS:?}"
        );
    }
    let mut rows = Vec::new();
    for model in [RobotModel::Ur3, RobotModel::Kr600Fortec] {
        rows.extend(bench_robot(&model, &dir, args, &solvers)?);
    }
    if args.json {
        println!("{}", serde_json::to_string_pretty(&rows)?);
    } else {
        println!(
            "{:<14} {:<11} {:>8} {:>9} {:>10} {:>10} {:>10}",
            "robot", "solver", "samples", "success", "mean µs", "median µs", "p99 µs"
        );
        for r in &rows {
            println!(
                "{:<14} {:<11} {:>8} {:>8.2}% {:>10.2} {:>10.2} {:>10.2}",
                r.robot,
                r.solver,
                r.samples,
                100.0 * r.success_rate,
                r.mean_us,
                r.median_us,
                r.p99_us
            );
        }
    }
    Ok(())
}

fn bench_robot(
    model: &RobotModel,
    dir: &Path,
    args: &Args,
    solvers: &[String],
) -> Result<Vec<Row>> {
    let key = model.key();
    let path = dir.join(format!("{key}.urdf"));
    if !path.is_file() {
        bail!(
            "URDF {} is missing: the ik bench needs the project's robot files (assets/robots/{key}.urdf)",
            path.display()
        );
    }
    let desc = load_urdf_file(&path, &PackagePath::new())
        .with_context(|| format!("loading {}", path.display()))?;
    let arm = ArmKinematics::from_description(model, &desc)?;
    ensure!(
        arm.has_closed_form(),
        "{key}: the closed form does not fit {}",
        path.display()
    );
    let chain = arm.chain();

    let mut rng = ChaCha8Rng::seed_from_u64(args.seed);
    let configs: Vec<Vec<f64>> = (0..args.samples)
        .map(|_| {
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
        })
        .collect();
    let targets: Vec<Isometry3<f64>> = configs.iter().map(|q| chain.fk(q)).collect();
    let seed = chain.mid_configuration();
    let options = IkOptions {
        position_tolerance: TOLERANCE,
        rotation_tolerance: TOLERANCE,
        timeout: BUDGET,
        ..IkOptions::default()
    };
    let succeeded = |q: &[f64], target: &Isometry3<f64>, elapsed: Duration| {
        if elapsed > BUDGET || !chain.within_limits(q) {
            return false;
        }
        let (p, r) = pose_error(target, &chain.fk(q));
        p <= TOLERANCE && r <= TOLERANCE
    };

    let mut rows = Vec::new();
    for solver in solvers {
        let mut times = Vec::with_capacity(targets.len());
        let mut successes = 0usize;
        if solver == "k_jacobian" {
            let k_arm = KArm::load(&path, chain)?;
            for target in &targets {
                let (q, elapsed) = k_arm.solve(target, &seed, args.seed);
                times.push(elapsed);
                if q.as_deref().is_some_and(|q| succeeded(q, target, elapsed)) {
                    successes += 1;
                }
            }
        } else {
            let kind = match solver.as_str() {
                "default" => SolverKind::Default,
                "numeric" => SolverKind::Numeric,
                _ => SolverKind::Ccd,
            };
            for target in &targets {
                let start = Instant::now();
                let result = arm.solve_with(kind, &IkTarget::Pose(*target), &seed, &options);
                let elapsed = start.elapsed();
                times.push(elapsed);
                if result.is_ok_and(|q| succeeded(&q, target, elapsed)) {
                    successes += 1;
                }
            }
        }
        rows.push(summarise(key, solver, &times, successes));
    }
    Ok(rows)
}

fn summarise(robot: &str, solver: &str, times: &[Duration], successes: usize) -> Row {
    let mut us: Vec<f64> = times.iter().map(|t| t.as_secs_f64() * 1e6).collect();
    us.sort_by(f64::total_cmp);
    let n = us.len();
    let pick = |f: f64| {
        if n == 0 {
            0.0
        } else {
            us[((f * n as f64).ceil() as usize).clamp(1, n) - 1]
        }
    };
    Row {
        robot: robot.to_owned(),
        solver: solver.to_owned(),
        samples: n,
        success_rate: if n == 0 {
            0.0
        } else {
            successes as f64 / n as f64
        },
        mean_us: if n == 0 {
            0.0
        } else {
            us.iter().sum::<f64>() / n as f64
        },
        median_us: pick(0.5),
        p99_us: pick(0.99),
    }
}

/// The `k` crate's serial chain to `tool0` and its Jacobian solver.
struct KArm {
    arm: k::SerialChain<f64>,
    solver: k::JacobianIkSolver<f64>,
    limits: Vec<(f64, f64)>,
}

impl KArm {
    fn load(path: &Path, chain: &orcestra_kinematics::Chain) -> Result<KArm> {
        let full = k::Chain::<f64>::from_urdf_file(path)
            .map_err(|e| anyhow::anyhow!("k cannot load {}: {e}", path.display()))?;
        let end = full
            .find_link(chain.tip_link())
            .with_context(|| format!("k: no link `{}`", chain.tip_link()))?;
        let arm = k::SerialChain::from_end(end);
        ensure!(
            arm.dof() == chain.dof(),
            "k chain has {} joints, ours {}",
            arm.dof(),
            chain.dof()
        );
        // Same joints, same kinematics: compare FK at a few configurations.
        let mut rng = ChaCha8Rng::seed_from_u64(99);
        for _ in 0..8 {
            let q: Vec<f64> = chain
                .limits()
                .iter()
                .map(|l| rng.random_range(l.lower.max(-3.0)..=l.upper.min(3.0)))
                .collect();
            arm.set_joint_positions_clamped(&q);
            let theirs = to_ours(&arm.end_transform());
            let (p, r) = pose_error(&chain.fk(&q), &theirs);
            ensure!(
                p < 1e-9 && r < 1e-9,
                "k's FK differs from ours by {p:e} m, {r:e} rad"
            );
        }
        let limits = chain
            .limits()
            .iter()
            .map(|l| {
                if l.lower.is_finite() && l.upper.is_finite() {
                    (l.lower, l.upper)
                } else {
                    (-std::f64::consts::PI, std::f64::consts::PI)
                }
            })
            .collect();
        Ok(KArm {
            arm,
            solver: k::JacobianIkSolver::new(TOLERANCE, TOLERANCE, 0.5, 100),
            limits,
        })
    }

    /// Solves from `seed`, restarting from random configurations while the budget lasts.
    fn solve(
        &self,
        target: &Isometry3<f64>,
        seed: &[f64],
        rng_seed: u64,
    ) -> (Option<Vec<f64>>, Duration) {
        let target = to_k(target);
        let mut rng = ChaCha8Rng::seed_from_u64(rng_seed);
        let start = Instant::now();
        let mut q = seed.to_vec();
        loop {
            self.arm.set_joint_positions_clamped(&q);
            if self.solver.solve(&self.arm, &target).is_ok() {
                return (Some(self.arm.joint_positions()), start.elapsed());
            }
            let elapsed = start.elapsed();
            if elapsed > BUDGET {
                return (None, elapsed);
            }
            for (v, &(lo, hi)) in q.iter_mut().zip(&self.limits) {
                *v = rng.random_range(lo..=hi);
            }
        }
    }
}

/// nalgebra 0.35 pose → the k crate's nalgebra 0.30.
fn to_k(p: &Isometry3<f64>) -> k::Isometry3<f64> {
    let t = p.translation.vector;
    let q = p.rotation.quaternion();
    k::Isometry3::from_parts(
        k::Translation3::new(t.x, t.y, t.z),
        k::UnitQuaternion::new_unchecked(k::nalgebra::Quaternion::new(q.w, q.i, q.j, q.k)),
    )
}

/// The k crate's nalgebra 0.30 pose → nalgebra 0.35.
fn to_ours(p: &k::Isometry3<f64>) -> Isometry3<f64> {
    let t = p.translation.vector;
    let q = p.rotation.quaternion();
    Isometry3::from_parts(
        nalgebra::Translation3::new(t.x, t.y, t.z),
        nalgebra::UnitQuaternion::new_unchecked(nalgebra::Quaternion::new(q.w, q.i, q.j, q.k)),
    )
}
