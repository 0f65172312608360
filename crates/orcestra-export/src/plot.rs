//! The plot of what an export will run: the exported motion's joint positions, velocities
//! and accelerations against their limits, the TCP path in top and side views with the
//! taught waypoints numbered, and for a base its route and predicted tracked path.

use orcestra_plan::JointTrajectory;
use orcestra_plot::{BasePath, JointSeries, Plot, PlotError, PlotFormat, PlotInput, TcpPath};
use orcestra_robot_model::JointLimits;

use crate::{ExportJob, Program};

/// The plot input of `job`: exactly the motion its exports carry.
pub fn plot_input(job: &ExportJob) -> PlotInput {
    let p = &job.provenance;
    let rate = p.playback_rate;
    let title = format!("{} ({}, robot {})", p.episode, p.model, p.robot_id);
    match &job.program {
        Program::Arm(arm) => {
            let tcp_of = |q: &[f64]| -> [f64; 3] { arm.tool0.fk(q).translation.vector.into() };
            let points = arm
                .trajectory
                .points
                .iter()
                .map(|s| tcp_of(&s.positions))
                .collect();
            let waypoints = arm
                .waypoint_samples
                .iter()
                .map(|&k| tcp_of(&arm.trajectory.points[k].positions))
                .collect();
            PlotInput {
                title,
                subtitle: subtitle(&arm.trajectory, rate, "from q0; tool0 in base_link"),
                times_s: times(&arm.trajectory),
                joints: series(&arm.trajectory, &arm.limits, rate, |_| true),
                tcp: Some(TcpPath {
                    frame: "base_link".into(),
                    points,
                    waypoints,
                }),
                base: None,
            }
        }
        Program::Humanoid(h) => {
            // Only the joints that move: the rest hold the start pose.
            let moving = |j: usize| {
                let first = h.trajectory.points.first().map_or(0.0, |p| p.positions[j]);
                h.trajectory
                    .points
                    .iter()
                    .any(|p| (p.positions[j] - first).abs() > 1e-6)
            };
            PlotInput {
                title,
                subtitle: subtitle(&h.trajectory, rate, "moving joints only"),
                times_s: times(&h.trajectory),
                joints: series(&h.trajectory, &h.limits, rate, moving),
                tcp: None,
                base: None,
            }
        }
        Program::Base(base) => {
            let n = base.base_from_predicted.len().max(1);
            let dt = if n > 1 {
                base.duration_s / (n - 1) as f64
            } else {
                0.0
            };
            PlotInput {
                title,
                subtitle: format!(
                    "{} route points, about {:.1} s at {:.2} m/s cap (rho {:.2}); start base frame",
                    base.base_from_route.len(),
                    base.duration_s,
                    base.max_linear_speed,
                    rate
                ),
                times_s: (0..n).map(|k| k as f64 * dt).collect(),
                joints: Vec::new(),
                tcp: None,
                base: Some(BasePath {
                    frame: "base_link at the start".into(),
                    route: base.base_from_route.clone(),
                    tracked: base
                        .base_from_predicted
                        .iter()
                        .map(|p| [p[0], p[1]])
                        .collect(),
                }),
            }
        }
    }
}

/// `job` plotted as PNG or SVG.
pub fn plot_job(job: &ExportJob, format: PlotFormat) -> Result<Plot, PlotError> {
    orcestra_plot::plot(&plot_input(job), format)
}

fn times(t: &JointTrajectory) -> Vec<f64> {
    t.points.iter().map(|p| p.time_from_start).collect()
}

fn subtitle(t: &JointTrajectory, rate: f64, note: &str) -> String {
    let peak = t
        .points
        .iter()
        .flat_map(|p| p.velocities.iter().map(|v| v.abs()))
        .fold(0.0, f64::max);
    format!(
        "{} samples, {:.2} s at rho {:.2}, peak joint speed {:.3} rad/s; {note}",
        t.points.len(),
        t.duration(),
        rate,
        peak
    )
}

fn series(
    t: &JointTrajectory,
    limits: &[JointLimits],
    rate: f64,
    keep: impl Fn(usize) -> bool,
) -> Vec<JointSeries> {
    t.joint_names
        .iter()
        .zip(limits)
        .enumerate()
        .filter(|(j, _)| keep(*j))
        .map(|(j, (name, l))| JointSeries {
            name: name.clone(),
            positions: t.points.iter().map(|p| p.positions[j]).collect(),
            velocities: t
                .points
                .iter()
                .map(|p| p.velocities.get(j).copied().unwrap_or(0.0))
                .collect(),
            accelerations: t
                .points
                .iter()
                .map(|p| p.accelerations.get(j).copied().unwrap_or(0.0))
                .collect(),
            lower: l.lower,
            upper: l.upper,
            velocity_limit: l.velocity,
            scaled_velocity_limit: Some(rate * l.velocity),
            acceleration_limit: l.acceleration,
            ..JointSeries::default()
        })
        .collect()
}
