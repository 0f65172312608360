//! `physics`: the default scene on the physics twin at 500 Hz, real-time factor on one core.
//!
//! The scene (UR3, KR 600, Scout V2, G1, tables, 14 objects) is built once per run; then the
//! UR3 and the KR 600 loop joint tours (rest-to-rest moves at ρ = 0.5, timed by the
//! kinematics crate), the Scout V2 loops a 1 m square route on wheel contact, and the G1
//! holds its posture on its drives (allowed to sleep when still, like every holding robot;
//! `--active-humanoid` makes it loop an arm-swinging joint tour instead). Only the stepping is timed.
//! rapier runs without its `parallel` feature: one thread. Each of `--runs` runs reports its
//! factor; the JSON's `real_time_factor` is their median.
//!
//! `--json` prints one object (see [`Report`]); without it, a readable summary.

use std::time::Instant;

use anyhow::{Context, Result, ensure};
use orcestra_kinematics::mobile::{SkidSteer, base_route};
use orcestra_kinematics::presolve::joint_trajectory_to_start;
use orcestra_physics::{ExecutionOptions, TwinWorld};
use orcestra_plan::{BaseRoute, JointTrajectory, RobotModel, Scene};
use orcestra_robot_model::builtin_description;
use serde::Serialize;

/// Options of the `physics` benchmark.
#[derive(clap::Args)]
pub struct Args {
    /// Print JSON instead of a summary.
    #[arg(long)]
    pub json: bool,
    /// Simulated seconds per run.
    #[arg(long, default_value_t = 20.0)]
    pub seconds: f64,
    /// Timed runs (the median is reported).
    #[arg(long, default_value_t = 3)]
    pub runs: usize,
    /// Scene file (default: assets/scenes/default.json).
    #[arg(long)]
    pub scene: Option<std::path::PathBuf>,
    /// Keep the G1 busy swinging its arms instead of holding.
    #[arg(long)]
    pub active_humanoid: bool,
}

/// One run.
#[derive(Debug, Serialize)]
struct Run {
    real_time_factor: f64,
    /// Simulated seconds per second of this thread's CPU time (Linux; robust to a busy
    /// machine, where the wall clock also counts other processes' time slices).
    real_time_factor_cpu: Option<f64>,
    wall_s: f64,
    cpu_s: Option<f64>,
    steps: u64,
}

/// CPU time of the calling thread, s (Linux `/proc/thread-self/schedstat`).
fn thread_cpu_s() -> Option<f64> {
    let text = std::fs::read_to_string("/proc/thread-self/schedstat").ok()?;
    let ns: f64 = text.split_whitespace().next()?.parse().ok()?;
    Some(ns * 1e-9)
}

/// The benchmark's result.
#[derive(Debug, Serialize)]
struct Report {
    /// Median over the runs of simulated seconds per wall second.
    real_time_factor: f64,
    /// Median over the runs of simulated seconds per CPU second of the stepping thread.
    real_time_factor_cpu: Option<f64>,
    /// 1-minute load average when the benchmark ran (Linux), for judging the wall clock.
    load_average: Option<f64>,
    runs: Vec<Run>,
    /// Rigid bodies in the world.
    bodies: usize,
    /// Robot joints (multibody and impulse).
    joints: usize,
    colliders: usize,
    /// Physics steps per run.
    steps: u64,
    /// Wall seconds of the median run.
    wall_s: f64,
    /// Simulated seconds per run.
    simulated_s: f64,
    dt_s: f64,
    threads: usize,
    humanoid: &'static str,
    /// Motions completed in the last run per robot, and aborted ones with their reasons.
    completed: Vec<(String, usize)>,
    aborted: Vec<String>,
    /// Motions still running when the last run ended.
    unfinished: Vec<String>,
    /// Worst TCP RMS tracking error of any completed arm motion, m.
    worst_arm_tcp_rms_m: f64,
    /// Worst final goal distance of a completed route, m.
    worst_route_goal_distance_m: f64,
}

fn default_scene_path() -> std::path::PathBuf {
    concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../assets/scenes/default.json"
    )
    .into()
}

/// A loop of rest-to-rest joint moves through `via` (back to the first), at ρ = 0.5.
fn tour(model: &RobotModel, via: &[Vec<f64>]) -> Result<JointTrajectory> {
    let desc = builtin_description(model).context("built-in model")??;
    let names: Vec<String> = desc
        .movable_joint_names()
        .iter()
        .map(|s| s.to_string())
        .collect();
    let limits = desc.movable_joint_limits();
    let mut out: Option<JointTrajectory> = None;
    for k in 0..via.len() {
        let (a, b) = (&via[k], &via[(k + 1) % via.len()]);
        let leg = joint_trajectory_to_start(&names, a, b, &limits, 0.5)?;
        match &mut out {
            None => out = Some(leg),
            Some(t) => {
                let offset = t.duration();
                t.points.extend(leg.points.into_iter().skip(1).map(|mut p| {
                    p.time_from_start += offset;
                    p
                }));
            }
        }
    }
    out.context("empty tour")
}

struct Workload {
    ur3: JointTrajectory,
    kr600: JointTrajectory,
    route: BaseRoute,
    g1: JointTrajectory,
}

fn workload(scene: &Scene) -> Result<Workload> {
    let ur3_q = scene
        .robot("ur3")
        .context("scene has no `ur3`")?
        .joint_positions
        .clone();
    let kr_q = scene
        .robot("kr600")
        .context("scene has no `kr600`")?
        .joint_positions
        .clone();
    ensure!(
        ur3_q.len() == 6 && kr_q.len() == 6,
        "arms need their joint positions in the scene"
    );
    let add = |q: &[f64], d: [f64; 6]| q.iter().zip(d).map(|(a, b)| a + b).collect::<Vec<_>>();
    let ur3 = tour(
        &RobotModel::Ur3,
        &[
            ur3_q.clone(),
            add(&ur3_q, [0.8, 0.3, -0.3, 0.2, 0.3, 0.5]),
            add(&ur3_q, [-0.7, 0.2, -0.4, -0.3, -0.2, -0.6]),
        ],
    )?;
    let kr600 = tour(
        &RobotModel::Kr600Fortec,
        &[
            kr_q.clone(),
            add(&kr_q, [0.5, 0.3, -0.3, 0.6, 0.5, 0.8]),
            add(&kr_q, [-0.4, 0.1, -0.2, -0.5, -0.4, -0.7]),
        ],
    )?;
    let scout = scene.robot("scout").context("scene has no `scout`")?;
    let (x, y) = (
        scout.world_from_base.translation.x,
        scout.world_from_base.translation.y,
    );
    let route = base_route(
        &[[x - 1.0, y], [x - 1.0, y - 1.0], [x, y - 1.0], [x, y]],
        &SkidSteer::scout_v2(),
    )?;
    // The G1's arms swing forward and back, one after the other (a full-body joint tour,
    // what the pipeline pre-solves for reaches; the twin plans nothing).
    let g1_q = scene
        .robot("g1")
        .context("scene has no `g1`")?
        .joint_positions
        .clone();
    let g1_desc = builtin_description(&RobotModel::G1).context("the G1 is built in")??;
    let g1_q = if g1_q.is_empty() {
        vec![0.0; g1_desc.movable_joint_names().len()]
    } else {
        g1_q
    };
    let with = |pairs: &[(&str, f64)]| -> Result<Vec<f64>> {
        let names = g1_desc.movable_joint_names();
        let mut q = g1_q.clone();
        for (joint, value) in pairs {
            let i = names
                .iter()
                .position(|n| n == joint)
                .with_context(|| format!("the G1 has no joint {joint}"))?;
            q[i] += value;
        }
        Ok(q)
    };
    let g1 = tour(
        &RobotModel::G1,
        &[
            g1_q.clone(),
            with(&[
                ("right_shoulder_pitch_joint", -0.7),
                ("right_elbow_joint", 0.6),
            ])?,
            g1_q.clone(),
            with(&[
                ("left_shoulder_pitch_joint", -0.7),
                ("left_elbow_joint", 0.6),
            ])?,
        ],
    )?;
    Ok(Workload {
        ur3,
        kr600,
        route,
        g1,
    })
}

struct Tally {
    completed: std::collections::BTreeMap<String, usize>,
    aborted: Vec<String>,
    unfinished: Vec<String>,
    worst_tcp: f64,
    worst_goal: f64,
}

fn collect(world: &mut TwinWorld, id: &str, tally: &mut Tally) -> Result<()> {
    if let Some(report) = world.take_report(id)? {
        if report.outcome.is_completed() {
            *tally.completed.entry(id.to_owned()).or_default() += 1;
            tally.worst_tcp = tally.worst_tcp.max(report.tracking.tcp_rms_m);
            if let Some(d) = report.final_goal_distance_m {
                tally.worst_goal = tally.worst_goal.max(d);
            }
        } else {
            tally.aborted.push(format!("{id}: {:?}", report.outcome));
        }
    }
    Ok(())
}

fn run_once(scene: &Scene, work: &Workload, args: &Args) -> Result<(Run, Tally, TwinWorld)> {
    let mut world = TwinWorld::from_scene(scene)?;
    let options = ExecutionOptions::default();
    let mut tally = Tally {
        completed: Default::default(),
        aborted: Vec::new(),
        unfinished: Vec::new(),
        worst_tcp: 0.0,
        worst_goal: 0.0,
    };
    let steps = (args.seconds / world.options().dt).round() as u64;
    let cpu0 = thread_cpu_s();
    let start = Instant::now();
    for _ in 0..steps {
        for (id, traj) in [("ur3", &work.ur3), ("kr600", &work.kr600)] {
            if world.task_done(id)? {
                collect(&mut world, id, &mut tally)?;
                world.start_joint_trajectory(id, traj, &options)?;
            }
        }
        if world.task_done("scout")? {
            collect(&mut world, "scout", &mut tally)?;
            world.start_route("scout", &work.route, &options)?;
        }
        if args.active_humanoid && world.task_done("g1")? {
            collect(&mut world, "g1", &mut tally)?;
            world.start_joint_trajectory("g1", &work.g1, &options)?;
        }
        if world.steps() >= steps {
            break;
        }
        world.step();
    }
    let wall_s = start.elapsed().as_secs_f64();
    let cpu_s = thread_cpu_s()
        .zip(cpu0)
        .map(|(b, a)| b - a)
        .filter(|c| *c > 0.0);
    let simulated = world.steps() as f64 * world.options().dt;
    // Motions still running at the end: not failures, but say where they stood.
    for id in ["ur3", "kr600", "scout", "g1"] {
        if let Some(report) = world.take_report(id)?
            && !report.outcome.is_completed()
        {
            tally.unfinished.push(format!(
                "{id}: running after {:.1} s{}",
                report.simulated_s,
                report
                    .final_goal_distance_m
                    .map_or(String::new(), |d| format!(", {d:.2} m from the goal"))
            ));
        }
    }
    Ok((
        Run {
            real_time_factor: simulated / wall_s,
            real_time_factor_cpu: cpu_s.map(|c| simulated / c),
            wall_s,
            cpu_s,
            steps: world.steps(),
        },
        tally,
        world,
    ))
}

/// Runs the benchmark and prints its report.
pub fn run(args: &Args) -> Result<()> {
    ensure!(
        args.seconds.is_finite() && args.seconds > 0.0,
        "--seconds must be positive"
    );
    ensure!(args.runs >= 1, "--runs must be at least 1");
    let path = args.scene.clone().unwrap_or_else(default_scene_path);
    let scene: Scene = orcestra_plan::io::load(&path)
        .with_context(|| format!("loading scene {}", path.display()))?;
    let work = workload(&scene)?;
    let mut runs = Vec::new();
    let mut last = None;
    for _ in 0..args.runs {
        let (run, tally, world) = run_once(&scene, &work, args)?;
        runs.push(run);
        last = Some((tally, world));
    }
    let (tally, world) = last.context("no run")?;
    let mut order: Vec<usize> = (0..runs.len()).collect();
    order.sort_by(|&a, &b| {
        runs[a]
            .real_time_factor
            .total_cmp(&runs[b].real_time_factor)
    });
    let median = &runs[order[order.len() / 2]];
    let mut cpu: Vec<f64> = runs.iter().filter_map(|r| r.real_time_factor_cpu).collect();
    cpu.sort_by(f64::total_cmp);
    let load_average = std::fs::read_to_string("/proc/loadavg")
        .ok()
        .and_then(|t| t.split_whitespace().next().and_then(|v| v.parse().ok()));
    let report = Report {
        real_time_factor: median.real_time_factor,
        real_time_factor_cpu: cpu.get(cpu.len() / 2).copied(),
        load_average,
        wall_s: median.wall_s,
        steps: median.steps,
        simulated_s: median.steps as f64 * world.options().dt,
        dt_s: world.options().dt,
        bodies: world.body_count(),
        joints: world.joint_count(),
        colliders: world.collider_count(),
        threads: 1,
        humanoid: if args.active_humanoid {
            "reaching"
        } else {
            "holding"
        },
        completed: tally.completed.into_iter().collect(),
        aborted: tally.aborted,
        unfinished: tally.unfinished,
        worst_arm_tcp_rms_m: tally.worst_tcp,
        worst_route_goal_distance_m: tally.worst_goal,
        runs,
    };
    if args.json {
        println!("{}", serde_json::to_string_pretty(&report)?);
    } else {
        println!(
            "physics twin, default scene at {:.0} Hz: {:.1}× real time (median of {}), {} bodies, {} joints, {} steps in {:.2} s",
            1.0 / report.dt_s,
            report.real_time_factor,
            report.runs.len(),
            report.bodies,
            report.joints,
            report.steps,
            report.wall_s
        );
        println!(
            "completed {:?}; aborted {:?}; worst arm TCP RMS {:.3} mm",
            report.completed,
            report.aborted,
            report.worst_arm_tcp_rms_m * 1e3
        );
    }
    Ok(())
}
