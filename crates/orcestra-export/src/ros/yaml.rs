//! `trajectory_msgs/msg/JointTrajectory` as YAML, for `ros2 topic pub` and `--yaml-file`.

use std::fmt::Write as _;

use orcestra_plan::JointTrajectoryPoint;

use super::RosError;
use super::check::check_points;
use super::num::{comment_lines, format_float, push_comment, yaml_string};

/// The header every exported message carries: stamp 0 (start on receipt), no frame.
pub(crate) const HEADER_STAMP_ZERO: &str = "{sec: 0, nanosec: 0}";

/// A `trajectory_msgs/msg/JointTrajectory` YAML document.
///
/// `comments` become leading `# ` lines (the provenance); `marks[k] = (point index, text)`
/// puts a `# text` line right before that point's `- positions:` line (several marks on one
/// point keep their order). The header is stamp `{sec: 0, nanosec: 0}`, frame_id `''`;
/// `effort` is always `[]`. Numbers: [`format_float`](super::format_float) (9 decimals,
/// trimmed, never `-0.0`, never exponents).
///
/// Refused ([`RosError`]): non-finite values (naming the point and joint), wrong array
/// lengths, bad or non-increasing times, illegal joint names, marks past the end.
pub fn joint_trajectory_yaml(
    comments: &[String],
    joint_names: &[String],
    points: &[JointTrajectoryPoint],
    marks: &[(usize, String)],
) -> Result<String, RosError> {
    let times = check_points(joint_names, points)?;
    if let Some((point, mark)) = marks.iter().find(|(point, _)| *point >= points.len()) {
        return Err(RosError::MarkOutOfRange {
            mark: mark.clone(),
            point: *point,
            points: points.len(),
        });
    }
    let names = joint_names
        .iter()
        .map(|name| yaml_string("joint name", name))
        .collect::<Result<Vec<_>, _>>()?;

    let mut out = String::new();
    comment_lines(&mut out, comments);
    let _ = writeln!(out, "header:\n  stamp: {HEADER_STAMP_ZERO}\n  frame_id: ''");
    let _ = writeln!(out, "joint_names: [{}]", names.join(", "));
    if points.is_empty() {
        out.push_str("points: []\n");
        return Ok(out);
    }
    out.push_str("points:\n");
    for (index, (point, (sec, nanosec))) in points.iter().zip(times).enumerate() {
        for (_, text) in marks.iter().filter(|(at, _)| *at == index) {
            for line in text.split('\n') {
                push_comment(&mut out, line.trim_end_matches('\r'));
            }
        }
        let _ = writeln!(out, "- positions: {}", float_list(&point.positions));
        let _ = writeln!(out, "  velocities: {}", float_list(&point.velocities));
        let _ = writeln!(out, "  accelerations: {}", float_list(&point.accelerations));
        out.push_str("  effort: []\n");
        let _ = writeln!(out, "  time_from_start: {{sec: {sec}, nanosec: {nanosec}}}");
    }
    Ok(out)
}

/// `[a, b, c]` with [`format_float`] numbers (`[]` when empty).
pub(crate) fn float_list(values: &[f64]) -> String {
    let items: Vec<String> = values.iter().copied().map(format_float).collect();
    format!("[{}]", items.join(", "))
}
