//! URScript for the UR3: a program for the port-30002 interface (`def` and `end` in column
//! 0, everything else indented, ASCII only) and its pendant variant (the same text and the
//! call line). Joint targets are the validated pre-solve's (the IK branch orcestra checked);
//! Cartesian values are comments, in the controller's base frame.

use nalgebra::Isometry3;

use crate::number::{ascii, fixed, list};
use crate::resample::aligned_setpoints;
use crate::{
    ArmProgram, Export, ExportError, ExportFile, ExportFormat, ExportJob, ExportOptions,
    ExportSummary, Style, check_positions, check_steps, header, peak_joint, poses,
};

/// `servoj` look-ahead time, s (the UR range is 0.03–0.2).
const LOOKAHEAD_S: f64 = 0.1;
/// `servoj` gain (the UR range is 100–2000).
const GAIN: u32 = 300;
/// The longest program written, motion lines: the UR controller loads one file, and the
/// export notes advise staying near 10⁴ lines (past that, the waypoints style or ROS).
const MAX_LINES: usize = 20_000;
/// Periods a `servoj` target is repeated before a gripper note and before `stopj`: the
/// look-ahead filter trails the setpoints by `LOOKAHEAD_S`, so the arm arrives only then.
fn settle_periods(period_s: f64) -> usize {
    ((LOOKAHEAD_S + 0.02) / period_s).ceil() as usize
}
/// The move to `q0` runs at this fraction of ρ·v_max: the robot may start anywhere.
const Q0_SPEED_FRACTION: f64 = 0.25;

/// The URScript program identifier for an episode name: [`crate::identifier`].
pub fn program_id(name: &str) -> String {
    crate::identifier(name)
}

pub(crate) fn export(
    job: &ExportJob,
    arm: &ArmProgram,
    options: &ExportOptions,
    stem: &str,
) -> Result<Export, ExportError> {
    let id = program_id(&job.provenance.episode);
    let rate = job.provenance.playback_rate;
    let (motion_lines, points) = match options.style {
        Style::Dense => dense(arm, options, rate)?,
        Style::Waypoints => waypoints(arm, options, rate)?,
    };
    if motion_lines.len() > MAX_LINES {
        return Err(ExportError::TooLong {
            lines: motion_lines.len(),
            max: MAX_LINES,
            hint: "export --style waypoints, or ros2 for the UR ROS driver",
        });
    }
    let mut body = preamble(job, arm, options, points);
    body.extend(motion_lines);
    body.push(format!("textmsg(\"orcestra: {} done\")", quoted_name(job)));
    let mut text = format!("def {id}():\n");
    for line in &body {
        text.push_str("  ");
        text.push_str(line);
        text.push('\n');
    }
    text.push_str("end\n");
    let pendant = format!("{text}{id}()\n");
    Ok(Export {
        summary: ExportSummary {
            format: ExportFormat::UrScript,
            files: vec![format!("{stem}.script"), format!("{stem}_pendant.script")],
            points,
            duration_s: arm.trajectory.duration(),
            peak_joint: peak_joint(&arm.trajectory, &arm.limits, rate),
        },
        files: vec![
            ExportFile::Text {
                name: format!("{stem}.script"),
                text,
            },
            ExportFile::Text {
                name: format!("{stem}_pendant.script"),
                text: pendant,
            },
        ],
    })
}

/// The episode name for a `textmsg` string.
fn quoted_name(job: &ExportJob) -> String {
    ascii(&job.provenance.episode).replace('"', "'")
}

/// The provenance comments, the TCP, and the slow `movej` to `q0`.
fn preamble(
    job: &ExportJob,
    arm: &ArmProgram,
    options: &ExportOptions,
    points: usize,
) -> Vec<String> {
    let rate = job.provenance.playback_rate;
    let summary_line = format!(
        "{} motion lines, {} s of validated motion",
        points,
        fixed(arm.trajectory.duration(), 3)
    );
    let mut body: Vec<String> = header::provenance_lines(job, options, &summary_line)
        .into_iter()
        .map(|l| format!("# {l}"))
        .collect();
    if options.style == Style::Waypoints {
        body.push("# WAYPOINTS STYLE: movej runs joint-space moves between the taught waypoints; only the waypoints are the validated path, the moves between them were not swept for collisions".into());
    }
    body.push(
        "# joints: URDF order shoulder_pan..wrist_3, rad, the controller's own sign and zero"
            .into(),
    );
    body.push("# poses: p[x,y,z,rx,ry,rz] of tool0 in the controller base (URDF base_link yawed by pi), m, rotation vector".into());
    body.push("# TCP: tool0 = the tool flange; set_tcp below is the identity, the installation's payload is kept".into());
    body.push(match arm.tool {
        Some(tool) => format!(
            "# tool: {} on the flange; {} gripper action(s) marked `gripper:` below, to be wired to its commands",
            tool.key(),
            arm.gripper_actions.len()
        ),
        None => "# tool: none in the episode".into(),
    });
    body.push("set_tcp(p[0.000000, 0.000000, 0.000000, 0.000000, 0.000000, 0.000000])".into());
    body.push(format!(
        "textmsg(\"orcestra: {}, move to q0\")",
        quoted_name(job)
    ));
    let v0 = Q0_SPEED_FRACTION * rate * min_speed(arm);
    if let Some(c) = waypoint_comment(arm, 0) {
        body.push(c);
    }
    body.push(format!(
        "movej([{}], a={}, v={}, r=0)",
        list(arm.q0(), 6),
        fixed(2.0 * v0, 4),
        fixed(v0, 4)
    ));
    body
}

/// The slowest joint's velocity limit, rad/s.
fn min_speed(arm: &ArmProgram) -> f64 {
    arm.limits
        .iter()
        .map(|l| l.velocity)
        .fold(f64::INFINITY, f64::min)
}

/// The comment before sample `sample`'s motion line when it is a taught waypoint.
fn waypoint_comment(arm: &ArmProgram, sample: usize) -> Option<String> {
    let n = arm.waypoint_samples.iter().position(|&k| k == sample)?;
    let q = &arm.trajectory.points[sample].positions;
    Some(format!(
        "# waypoint {}: tool0 p[{}]",
        n + 1,
        list(&controller_pose(arm, q), 6)
    ))
}

/// `tool0` in the controller's base frame, UR convention.
fn controller_pose(arm: &ArmProgram, q: &[f64]) -> [f64; 6] {
    let controller_from_tool0: Isometry3<f64> =
        arm.base_link_from_controller_base.inverse() * arm.tool0.fk(q);
    poses::ur_pose(&controller_from_tool0)
}

/// One `servoj` per controller period through the validated motion, landing on every taught
/// waypoint; `stopj` at the end.
fn dense(
    arm: &ArmProgram,
    options: &ExportOptions,
    rate: f64,
) -> Result<(Vec<String>, usize), ExportError> {
    let period = options.ur_series.period_s();
    let setpoints = aligned_setpoints(&arm.trajectory, &arm.exact_samples(), period);
    let positions: Vec<Vec<f64>> = setpoints.iter().map(|s| s.positions.clone()).collect();
    check_positions(&arm.joint_names, &positions, &arm.limits, period)?;
    check_steps(&arm.joint_names, &positions, &arm.limits, rate, period)?;
    let servo = |q: &[f64]| {
        format!(
            "servoj([{}], 0, 0, {}, {}, {GAIN})",
            list(q, 6),
            fixed(period, 3),
            fixed(LOOKAHEAD_S, 2)
        )
    };
    // Held targets let the look-ahead filter catch up before a gripper action or the stop.
    let settle = |lines: &mut Vec<String>, q: &[f64]| {
        lines.extend(std::iter::repeat_n(servo(q), settle_periods(period)));
    };
    let mut lines = Vec::with_capacity(setpoints.len() + 8);
    for s in setpoints.iter().skip(1) {
        if let Some(c) = s.sample.and_then(|k| waypoint_comment(arm, k)) {
            lines.push(c);
        }
        lines.push(servo(&s.positions));
        let notes = s.sample.map(|k| arm.gripper_notes(k)).unwrap_or_default();
        if !notes.is_empty() {
            settle(&mut lines, &s.positions);
            lines.extend(notes.into_iter().map(|n| format!("# {n}")));
        }
    }
    if let Some(last) = setpoints.last() {
        settle(&mut lines, &last.positions);
    }
    lines.push(format!("stopj({})", fixed(2.0 * rate * min_speed(arm), 4)));
    Ok((lines, setpoints.len()))
}

/// `movej` to each taught waypoint with blend radii that cannot overlap, exact at the first
/// and the last and at every gripper action. Refused for a plan with gripper actions: its
/// planned moves between the grasp steps would be replaced by straight joint moves.
fn waypoints(
    arm: &ArmProgram,
    options: &ExportOptions,
    rate: f64,
) -> Result<(Vec<String>, usize), ExportError> {
    if !arm.gripper_actions.is_empty() {
        return Err(ExportError::InvalidOption(
            "--style waypoints would replace the planned moves between the grasp steps by unswept joint moves: export the dense style".into(),
        ));
    }
    let v = rate * min_speed(arm);
    let a = 2.0 * rate * rate * min_speed(arm);
    let q_of = |k: usize| &arm.trajectory.points[k].positions;
    let mut tcp = vec![arm.tool0.fk(arm.q0()).translation.vector];
    tcp.extend(
        arm.waypoint_samples
            .iter()
            .map(|&k| arm.tool0.fk(q_of(k)).translation.vector),
    );
    let n = arm.waypoint_samples.len();
    let mut lines = Vec::new();
    for (i, &k) in arm.waypoint_samples.iter().enumerate() {
        // tcp[i] is the previous point, tcp[i + 1] this one, tcp[i + 2] the next.
        let r = if i == 0 || i + 1 == n {
            0.0
        } else {
            let before = (tcp[i + 1] - tcp[i]).norm();
            let after = (tcp[i + 2] - tcp[i + 1]).norm();
            options.blend_radius_m.min(0.4 * before).min(0.4 * after)
        };
        if let Some(c) = waypoint_comment(arm, k) {
            lines.push(c);
        }
        lines.push(format!(
            "movej([{}], a={}, v={}, r={})",
            list(q_of(k), 6),
            fixed(a, 4),
            fixed(v, 4),
            fixed(r, 4)
        ));
    }
    Ok((lines, n + 1))
}
