//! `presolve`: the offline IK pre-solve of UR3 paths: time per path and branch flips.
//!
//! (a) One UR3 path from the home pose through 4 reachable position-only waypoints, sampled
//! to exactly `--samples` points, pre-solved `--repetitions` times after a warm-up: median,
//! p99 and mean wall time of `presolve_arm_path` (spline, IK per sample, checks, timing), and
//! the median of each stage run alone.
//!
//! (b) `--paths` random paths (seeded): start and 4 full-pose waypoints are FK poses of
//! configurations within ±0.3 rad of the home pose, so every waypoint is reachable. Each is
//! pre-solved with the default options (5 mm spacing, 0.2 rad step threshold). A returned
//! trajectory is scanned for branch flips: a sample-to-sample joint jump above the threshold,
//! or a sign change of sin(q3) (elbow up/down) or sin(q5) (wrist flip). Paths the pre-solve
//! rejects are counted by reason.
//!
//! `--json` prints one object (see [`Report`]); without it, a readable summary.

use std::f64::consts::FRAC_PI_2;
use std::time::Instant;

use anyhow::{Context, Result, ensure};
use nalgebra::{Point3, Vector3};
use orcestra_kinematics::ik::{ArmKinematics, IkTarget};
use orcestra_kinematics::presolve::{
    PresolveError, PresolveOptions, TcpWaypoint, presolve_arm_path,
};
use orcestra_kinematics::spline::TcpSpline;
use orcestra_kinematics::timing::{JointPath, TimingLimits, time_parameterize};
use orcestra_plan::{JointTrajectory, RobotModel};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::Serialize;

/// Options of the `presolve` benchmark.
#[derive(clap::Args)]
pub struct Args {
    /// Print JSON instead of a summary.
    #[arg(long)]
    pub json: bool,
    /// Samples of the timed path (a).
    #[arg(long, default_value_t = 1000)]
    pub samples: usize,
    /// Timed repetitions of path (a).
    #[arg(long, default_value_t = 200)]
    pub repetitions: usize,
    /// Random paths (b).
    #[arg(long, default_value_t = 100)]
    pub paths: usize,
    /// Seed of the random paths.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
}

/// The benchmark's result.
#[derive(Debug, Serialize)]
struct Report {
    ur3_1000_samples_median_ms: f64,
    ur3_1000_samples_p99_ms: f64,
    ur3_1000_samples_mean_ms: f64,
    samples: usize,
    repetitions: usize,
    /// Stage medians of path (a), each run alone.
    spline_sampling_median_ms: f64,
    ik_median_ms: f64,
    time_parameterisation_median_ms: f64,
    path_length_m: f64,
    duration_s: f64,
    peak_joint_speed_rad_s: f64,
    paths: usize,
    feasible_paths: usize,
    branch_flips: usize,
    rejected_discontinuity: usize,
    rejected_unreachable: usize,
    rejected_other: usize,
    random_path_mean_samples: f64,
    random_path_median_ms: f64,
    /// `path index: error` of every rejected random path.
    rejections: Vec<String>,
}

/// UR3 home: elbow bent, wrist down, away from singularities.
const UR3_HOME: [f64; 6] = [0.0, -FRAC_PI_2, FRAC_PI_2, -FRAC_PI_2, -FRAC_PI_2, 0.0];
/// Waypoint offsets of path (a) from the home TCP position, m.
const OFFSETS: [[f64; 3]; 4] = [
    [0.08, 0.05, 0.0],
    [0.02, 0.12, 0.06],
    [-0.06, 0.08, -0.04],
    [-0.02, -0.04, 0.02],
];

/// Runs the benchmark and prints the report.
pub fn run(args: &Args) -> Result<()> {
    ensure!(args.samples >= 2, "--samples must be at least 2");
    ensure!(args.repetitions >= 1, "--repetitions must be at least 1");
    let arm = ArmKinematics::for_model(&RobotModel::Ur3).context("loading the UR3")?;
    let chain = arm.chain();

    // (a) The timed path.
    let base_from_tcp_home = chain.fk(&UR3_HOME);
    let waypoints: Vec<TcpWaypoint> = OFFSETS
        .iter()
        .map(|o| {
            let p = base_from_tcp_home.translation.vector + Vector3::new(o[0], o[1], o[2]);
            TcpWaypoint::position(Point3::from(p))
        })
        .collect();
    let spline = TcpSpline::new(&base_from_tcp_home, &waypoints)?;
    let options = PresolveOptions {
        sample_spacing_m: spline.length() / (args.samples - 1) as f64 * (1.0 + 1e-9),
        ..PresolveOptions::default()
    };
    let path = presolve_arm_path(&arm, &UR3_HOME, &waypoints, &options)?;
    // Every taught waypoint is a sample (segments are sampled on their own), so the count
    // can exceed the requested one by up to one per waypoint.
    let produced = path.trajectory.points.len();
    ensure!(
        produced >= args.samples && produced <= args.samples + waypoints.len(),
        "expected about {} samples, got {produced}",
        args.samples,
    );
    for _ in 0..20 {
        presolve_arm_path(&arm, &UR3_HOME, &waypoints, &options)?;
    }
    let mut total = Vec::with_capacity(args.repetitions);
    for _ in 0..args.repetitions {
        let t = Instant::now();
        let p = presolve_arm_path(&arm, &UR3_HOME, &waypoints, &options)?;
        total.push(ms(t));
        std::hint::black_box(p);
    }

    // Stages alone.
    let reps = args.repetitions;
    let mut spline_ms = Vec::with_capacity(reps);
    let mut ik_ms = Vec::with_capacity(reps);
    let mut timing_ms = Vec::with_capacity(reps);
    let timing_limits = TimingLimits::from_joint_limits(chain.limits())?;
    for _ in 0..reps {
        let t = Instant::now();
        let s = TcpSpline::new(&base_from_tcp_home, &waypoints)?;
        let samples = s.sample_through_waypoints(options.sample_spacing_m)?;
        spline_ms.push(ms(t));

        let t = Instant::now();
        let mut joints = JointPath::with_capacity(chain.dof(), samples.len());
        joints.positions.extend_from_slice(&UR3_HOME);
        for (k, sample) in samples.iter().enumerate().skip(1) {
            let seed = joints.row(k - 1).to_vec();
            let q = arm.solve(&IkTarget::Pose(sample.base_from_tcp), &seed, &options.ik)?;
            joints.positions.extend_from_slice(&q);
        }
        ik_ms.push(ms(t));

        let t = Instant::now();
        let traj = time_parameterize(chain.joint_names(), &joints, &timing_limits, 1.0)?;
        timing_ms.push(ms(t));
        std::hint::black_box(traj);
    }

    // (b) Random paths.
    let mut rng = ChaCha8Rng::seed_from_u64(args.seed);
    let defaults = PresolveOptions::default();
    let near_home = |rng: &mut ChaCha8Rng| -> Vec<f64> {
        UR3_HOME
            .iter()
            .map(|q| q + rng.random_range(-0.3..0.3))
            .collect()
    };
    let (mut feasible, mut flips) = (0, 0);
    let (mut discontinuity, mut unreachable, mut other) = (0, 0, 0);
    let mut samples_total = 0usize;
    let mut rejections = Vec::new();
    let mut random_ms = Vec::with_capacity(args.paths);
    for index in 0..args.paths {
        let q0 = near_home(&mut rng);
        let waypoints: Vec<TcpWaypoint> = (0..4)
            .map(|_| TcpWaypoint::pose(&chain.fk(&near_home(&mut rng))))
            .collect();
        let t = Instant::now();
        let result = presolve_arm_path(&arm, &q0, &waypoints, &defaults);
        random_ms.push(ms(t));
        match result {
            Ok(p) => {
                feasible += 1;
                samples_total += p.trajectory.points.len();
                flips += branch_flips(&p.trajectory, defaults.max_joint_step_rad);
            }
            Err(e) => {
                match e {
                    PresolveError::Discontinuity { .. } => discontinuity += 1,
                    PresolveError::Unreachable { .. } => unreachable += 1,
                    _ => other += 1,
                }
                rejections.push(format!("{index}: {e}"));
            }
        }
    }

    let report = Report {
        ur3_1000_samples_median_ms: percentile(&mut total, 0.5),
        ur3_1000_samples_p99_ms: percentile(&mut total, 0.99),
        ur3_1000_samples_mean_ms: total.iter().sum::<f64>() / total.len() as f64,
        samples: produced,
        repetitions: args.repetitions,
        spline_sampling_median_ms: percentile(&mut spline_ms, 0.5),
        ik_median_ms: percentile(&mut ik_ms, 0.5),
        time_parameterisation_median_ms: percentile(&mut timing_ms, 0.5),
        path_length_m: spline.length(),
        duration_s: path.duration,
        peak_joint_speed_rad_s: path.peak_joint_speed,
        paths: args.paths,
        feasible_paths: feasible,
        branch_flips: flips,
        rejected_discontinuity: discontinuity,
        rejected_unreachable: unreachable,
        rejected_other: other,
        random_path_mean_samples: if feasible > 0 {
            samples_total as f64 / feasible as f64
        } else {
            0.0
        },
        random_path_median_ms: percentile(&mut random_ms, 0.5),
        rejections,
    };
    if args.json {
        println!("{}", serde_json::to_string_pretty(&report)?);
    } else {
        print_summary(&report);
    }
    Ok(())
}

/// Branch flips in a trajectory: joint jumps above `max_step`, and sign changes of sin(q3)
/// (elbow) or sin(q5) (wrist).
fn branch_flips(trajectory: &JointTrajectory, max_step: f64) -> usize {
    trajectory
        .points
        .windows(2)
        .filter(|w| {
            let (a, b) = (&w[0].positions, &w[1].positions);
            let jump = a.iter().zip(b).any(|(x, y)| (y - x).abs() > max_step);
            let sign_change = |j: usize| a[j].sin() * b[j].sin() < 0.0;
            jump || sign_change(2) || sign_change(4)
        })
        .count()
}

fn ms(start: Instant) -> f64 {
    start.elapsed().as_secs_f64() * 1e3
}

/// The `q`-quantile (nearest rank) of `values`; 0 when empty.
fn percentile(values: &mut [f64], q: f64) -> f64 {
    if values.is_empty() {
        return 0.0;
    }
    values.sort_by(f64::total_cmp);
    let rank = ((q * values.len() as f64).ceil() as usize).clamp(1, values.len());
    values[rank - 1]
}

fn print_summary(r: &Report) {
    println!(
        "UR3 pre-solve, {} samples, {} repetitions:",
        r.samples, r.repetitions
    );
    println!(
        "  total     median {:.3} ms   p99 {:.3} ms   mean {:.3} ms   (target <= 2 ms)",
        r.ur3_1000_samples_median_ms, r.ur3_1000_samples_p99_ms, r.ur3_1000_samples_mean_ms
    );
    println!(
        "  stages    spline {:.3} ms   IK {:.3} ms   timing {:.3} ms",
        r.spline_sampling_median_ms, r.ik_median_ms, r.time_parameterisation_median_ms
    );
    println!(
        "  path      {:.3} m, {:.3} s at rate 1, peak joint speed {:.3} rad/s",
        r.path_length_m, r.duration_s, r.peak_joint_speed_rad_s
    );
    println!("Random UR3 paths near home: {}", r.paths);
    println!(
        "  feasible {}   branch flips {} (target 0)   rejected: discontinuity {}, unreachable {}, other {}",
        r.feasible_paths,
        r.branch_flips,
        r.rejected_discontinuity,
        r.rejected_unreachable,
        r.rejected_other
    );
    println!(
        "  mean samples {:.0}   median pre-solve {:.3} ms",
        r.random_path_mean_samples, r.random_path_median_ms
    );
    for rejection in &r.rejections {
        println!("  rejected path {rejection}");
    }
}
