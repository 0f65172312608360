//! CSV: time, joint positions, velocities and accelerations per sample (or the base's
//! predicted poses), for any tool that reads a table. Provenance as `#` lines first.

use orcestra_plan::JointTrajectory;
use orcestra_robot_model::JointLimits;

use crate::number::fixed;
use crate::{
    BaseProgram, Export, ExportFile, ExportFormat, ExportJob, ExportOptions, ExportSummary, header,
    peak_joint,
};

pub(crate) fn joints(
    job: &ExportJob,
    trajectory: &JointTrajectory,
    limits: &[JointLimits],
    waypoint_samples: Option<&[usize]>,
    options: &ExportOptions,
    stem: &str,
) -> Export {
    let summary = format!(
        "{} samples, {} s; the first row is q0 at rest (move there first)",
        trajectory.points.len(),
        fixed(trajectory.duration(), 3)
    );
    let mut text = comment_block(job, options, &summary);
    let names = &trajectory.joint_names;
    let mut columns = vec!["time_s".to_owned()];
    for suffix in ["pos", "vel", "acc"] {
        columns.extend(names.iter().map(|n| format!("{n}_{suffix}")));
    }
    columns.push("waypoint".into());
    text.push_str(&columns.join(","));
    text.push('\n');
    for (k, p) in trajectory.points.iter().enumerate() {
        let mut row = vec![fixed(p.time_from_start, 6)];
        for values in [&p.positions, &p.velocities, &p.accelerations] {
            row.extend(values.iter().map(|v| fixed(*v, 6)));
        }
        row.push(
            waypoint_samples
                .and_then(|w| w.iter().position(|&s| s == k))
                .map_or_else(String::new, |n| (n + 1).to_string()),
        );
        text.push_str(&row.join(","));
        text.push('\n');
    }
    let rate = job.provenance.playback_rate;
    Export {
        summary: ExportSummary {
            format: ExportFormat::Csv,
            files: vec![format!("{stem}.csv")],
            points: trajectory.points.len(),
            duration_s: trajectory.duration(),
            peak_joint: peak_joint(trajectory, limits, rate),
        },
        files: vec![ExportFile::Text {
            name: format!("{stem}.csv"),
            text,
        }],
    }
}

pub(crate) fn base(
    job: &ExportJob,
    base: &BaseProgram,
    options: &ExportOptions,
    stem: &str,
) -> Export {
    let summary = format!(
        "{} predicted base poses over {} s in the start base frame (x forward, y left), route points marked",
        base.base_from_predicted.len(),
        fixed(base.duration_s, 3)
    );
    let mut text = comment_block(job, options, &summary);
    text.push_str("time_s,x_m,y_m,yaw_rad,waypoint\n");
    let n = base.base_from_predicted.len().max(1);
    let dt = if n > 1 {
        base.duration_s / (n - 1) as f64
    } else {
        0.0
    };
    let mut next_route = 0;
    for (k, p) in base.base_from_predicted.iter().enumerate() {
        // A route point is marked on the first predicted pose within 5 cm of it.
        let mark = match base.base_from_route.get(next_route) {
            Some(r) if ((p[0] - r[0]).powi(2) + (p[1] - r[1]).powi(2)).sqrt() < 0.05 => {
                next_route += 1;
                next_route.to_string()
            }
            _ => String::new(),
        };
        text.push_str(&format!(
            "{},{},{},{},{mark}\n",
            fixed(k as f64 * dt, 6),
            fixed(p[0], 6),
            fixed(p[1], 6),
            fixed(p[2], 6)
        ));
    }
    Export {
        summary: ExportSummary {
            format: ExportFormat::Csv,
            files: vec![format!("{stem}.csv")],
            points: base.base_from_predicted.len(),
            duration_s: base.duration_s,
            peak_joint: None,
        },
        files: vec![ExportFile::Text {
            name: format!("{stem}.csv"),
            text,
        }],
    }
}

fn comment_block(job: &ExportJob, options: &ExportOptions, summary: &str) -> String {
    header::provenance_lines(job, options, summary)
        .iter()
        .map(|l| format!("# {l}\n"))
        .collect()
}
