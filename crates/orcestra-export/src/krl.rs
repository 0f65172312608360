//! KUKA KRL for the KR 600 on a KR C4: a `.src` + `.dat` pair of one name. Axis targets in
//! degrees (E6AXIS, declared and initialised in the `.dat`), the INI fold, a BCO run to `q0`,
//! `PTP … C_PTP` with `$APO.CPTP` between exact stops at the taught waypoints, the gripper
//! actions and the end, `$VEL_AXIS`/`$ACC_AXIS` from ρ, CRLF. orcestra's URDF axes are the
//! controller's A1..A6 with no sign flip (verified in the export notes), so
//! `A_i = q_i · 180/π`.

use crate::number::fixed;
use crate::{
    ArmProgram, Export, ExportError, ExportFile, ExportFormat, ExportJob, ExportOptions,
    ExportSummary, Style, header, peak_joint, poses,
};

/// Longest KRL name.
pub const KRL_NAME_MAX: usize = 24;
/// Dense style keeps a sample once some joint moved this far since the last kept one, rad.
const KEEP_JOINT_STEP_RAD: f64 = 2.0 * std::f64::consts::PI / 180.0;
/// ... or once the joint-linear chord between kept points leaves the path by this much, m.
const KEEP_CHORD_DEVIATION_M: f64 = 0.002;

/// KRL keywords a program name may not be.
const KEYWORDS: &[&str] = &[
    "AND",
    "ANIN",
    "ANOUT",
    "B_AND",
    "B_NOT",
    "B_OR",
    "B_EXOR",
    "BRAKE",
    "C_DIS",
    "C_ORI",
    "C_PTP",
    "C_VEL",
    "CASE",
    "CAST_FROM",
    "CAST_TO",
    "CIRC",
    "CIRC_REL",
    "CONFIRM",
    "CONTINUE",
    "DECL",
    "DEF",
    "DEFAULT",
    "DEFDAT",
    "DEFFCT",
    "DELAY",
    "DO",
    "ELSE",
    "END",
    "ENDDAT",
    "ENDFCT",
    "ENDFOR",
    "ENDIF",
    "ENDLOOP",
    "ENDSWITCH",
    "ENDWHILE",
    "EXIT",
    "EXT",
    "EXTFCT",
    "FALSE",
    "FOR",
    "GLOBAL",
    "GOTO",
    "HALT",
    "IF",
    "IMPORT",
    "INTERRUPT",
    "IS",
    "LIN",
    "LIN_REL",
    "LOOP",
    "MAXIMUM",
    "MINIMUM",
    "NOT",
    "OR",
    "PRIO",
    "PTP",
    "PTP_REL",
    "PUBLIC",
    "PULSE",
    "REPEAT",
    "RESUME",
    "RETURN",
    "SEC",
    "SIGNAL",
    "STRUC",
    "SWITCH",
    "THEN",
    "TO",
    "TRIGGER",
    "TRUE",
    "UNTIL",
    "WAIT",
    "WHEN",
    "WHILE",
    "EXOR",
    "ENUM",
    "INT",
    "REAL",
    "BOOL",
    "CHAR",
    "FRAME",
    "POS",
    "E6POS",
    "AXIS",
    "E6AXIS",
    "LOAD",
    "SPLINE",
    "ENDSPLINE",
    "SPL",
    "SPTP",
    "SLIN",
    "SCIRC",
    "CONST",
];

/// Refuses a name a KR C4 cannot take as a program (and file) name.
pub fn check_krl_name(name: &str) -> Result<(), ExportError> {
    let refuse = |why| {
        Err(ExportError::IllegalName {
            name: name.to_owned(),
            target: "KRL",
            why,
        })
    };
    if name.is_empty() {
        return refuse("it is empty");
    }
    if name.len() > KRL_NAME_MAX {
        return refuse("it is longer than 24 characters");
    }
    if !name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_') {
        return refuse("only letters, digits and `_` are allowed");
    }
    if name.starts_with(|c: char| c.is_ascii_digit()) {
        return refuse("it starts with a digit");
    }
    if KEYWORDS.iter().any(|k| k.eq_ignore_ascii_case(name)) {
        return refuse("it is a KRL keyword");
    }
    Ok(())
}

pub(crate) fn export(
    job: &ExportJob,
    arm: &ArmProgram,
    options: &ExportOptions,
    stem: &str,
) -> Result<Export, ExportError> {
    check_krl_name(stem)?;
    let rate = job.provenance.playback_rate;
    let kept = match options.style {
        Style::Dense => decimate(arm),
        Style::Waypoints => {
            let mut k = arm.exact_samples();
            k.retain(|&s| s != 0);
            k.dedup();
            k
        }
    };
    let vel = percent(100.0 * rate);
    let acc = percent(100.0 * rate * rate);
    let summary = format!(
        "{} PTP points after the BCO run to q0; $VEL_AXIS {vel} %, $ACC_AXIS {acc} %",
        kept.len()
    );
    let provenance = header::provenance_lines(job, options, &summary);
    let src = source(arm, stem, &provenance, &kept, vel, acc, options);
    let dat = data(arm, stem, &provenance, &kept);
    Ok(Export {
        summary: ExportSummary {
            format: ExportFormat::Krl,
            files: vec![format!("{stem}.src"), format!("{stem}.dat")],
            points: kept.len() + 1,
            duration_s: arm.trajectory.duration(),
            peak_joint: peak_joint(&arm.trajectory, &arm.limits, rate),
        },
        files: vec![
            ExportFile::Text {
                name: format!("{stem}.src"),
                text: crlf(&src),
            },
            ExportFile::Text {
                name: format!("{stem}.dat"),
                text: crlf(&dat),
            },
        ],
    })
}

fn percent(value: f64) -> u32 {
    value.round().clamp(1.0, 100.0) as u32
}

fn crlf(lines: &[String]) -> String {
    let mut text = String::new();
    for l in lines {
        text.push_str(l);
        text.push_str("\r\n");
    }
    text
}

fn source(
    arm: &ArmProgram,
    name: &str,
    provenance: &[String],
    kept: &[usize],
    vel: u32,
    acc: u32,
    options: &ExportOptions,
) -> Vec<String> {
    let mut l = file_header();
    l.push(format!("DEF {name}( )"));
    l.push(";FOLD orcestra provenance".into());
    l.extend(provenance.iter().map(|p| format!(";  {p}")));
    l.push(";  axes A1..A6 = URDF joint_1..joint_6 in degrees (same sign, same zero)".into());
    l.push(
        ";  $TOOL = $NULLFRAME (flange), $BASE = $NULLFRAME (= $ROBROOT = URDF base_link)".into(),
    );
    l.push(";ENDFOLD".into());
    l.extend(
        [
            ";FOLD INI",
            ";FOLD BASISTECH INI",
            "GLOBAL INTERRUPT DECL 3 WHEN $STOPMESS==TRUE DO IR_STOPM ( )",
            "INTERRUPT ON 3",
            "BAS (#INITMOV,0 )",
            ";ENDFOLD (BASISTECH INI)",
            ";FOLD USER INI",
            ";Make your modifications here",
            ";ENDFOLD (USER INI)",
            ";ENDFOLD (INI)",
            "$TOOL = $NULLFRAME",
            "$BASE = $NULLFRAME",
        ]
        .map(String::from),
    );
    for i in 1..=6 {
        l.push(format!("$VEL_AXIS[{i}] = {vel}"));
    }
    for i in 1..=6 {
        l.push(format!("$ACC_AXIS[{i}] = {acc}"));
    }
    l.push(format!("$APO.CPTP = {}", options.krl_approximation_percent));
    l.push("$ADVANCE = 3".into());
    l.push(
        "; BCO run: exact PTP to the episode start q0 (the first motion must be a full PTP)".into(),
    );
    l.push(match waypoint_note(arm, 0) {
        Some(note) => format!("PTP XQ0 ; {note}"),
        None => "PTP XQ0".into(),
    });
    for (n, &k) in kept.iter().enumerate() {
        let grips = arm.gripper_notes(k);
        // orcestra's path passes exactly through every taught waypoint: stop there exactly
        // rather than approximate it.
        let last = n + 1 == kept.len() || !grips.is_empty() || arm.waypoint_samples.contains(&k);
        let motion = if last {
            format!("PTP XP{}", n + 1)
        } else {
            format!("PTP XP{} C_PTP", n + 1)
        };
        l.push(match waypoint_note(arm, k) {
            Some(note) => format!("{motion} ; {note}"),
            None => motion,
        });
        for note in grips {
            l.push(format!("; {note}"));
        }
        if let Some((_, e)) = arm.gripper_actions.iter().find(|(s, _)| *s == k) {
            l.push(format!("WAIT SEC {}", fixed(e.dwell_s, 2)));
        }
    }
    l.push("END".into());
    l
}

/// `taught waypoint K, flange {...}` when sample `k` is a taught waypoint.
fn waypoint_note(arm: &ArmProgram, k: usize) -> Option<String> {
    let n = arm.waypoint_samples.iter().position(|&s| s == k)?;
    let f = poses::kuka_frame(&arm.flange.fk(&arm.trajectory.points[k].positions));
    Some(format!(
        "taught waypoint {}, flange {{X {},Y {},Z {},A {},B {},C {}}}",
        n + 1,
        fixed(f[0], 3),
        fixed(f[1], 3),
        fixed(f[2], 3),
        fixed(f[3], 4),
        fixed(f[4], 4),
        fixed(f[5], 4)
    ))
}

/// The header lines a KR C4 editor expects on both files of a module.
fn file_header() -> Vec<String> {
    [
        "&ACCESS RVP",
        "&REL 1",
        "&PARAM TEMPLATE = C:\\KRC\\Roboter\\Template\\vorgabe",
        "&PARAM EDITMASK = *",
    ]
    .map(String::from)
    .to_vec()
}

fn data(arm: &ArmProgram, name: &str, provenance: &[String], kept: &[usize]) -> Vec<String> {
    let mut l = file_header();
    l.push(format!("DEFDAT {name}"));
    l.extend(provenance.iter().map(|p| format!(";  {p}")));
    l.push("; axis targets A1..A6 in degrees (URDF joint_1..joint_6, same sign and zero)".into());
    l.push(e6axis("XQ0", arm.q0()));
    for (n, &k) in kept.iter().enumerate() {
        l.push(e6axis(
            &format!("XP{}", n + 1),
            &arm.trajectory.points[k].positions,
        ));
    }
    l.push("ENDDAT".into());
    l
}

fn e6axis(name: &str, q: &[f64]) -> String {
    let axes: Vec<String> = q
        .iter()
        .enumerate()
        .map(|(i, v)| format!("A{} {}", i + 1, fixed(v.to_degrees(), 4)))
        .collect();
    format!(
        "DECL E6AXIS {name}={{{},E1 0.0,E2 0.0,E3 0.0,E4 0.0,E5 0.0,E6 0.0}}",
        axes.join(",")
    )
}

/// The samples a dense PTP program keeps: one once a joint moved [`KEEP_JOINT_STEP_RAD`]
/// since the last kept one or the joint-linear chord leaves the path by
/// [`KEEP_CHORD_DEVIATION_M`]; every taught waypoint and the last sample always.
fn decimate(arm: &ArmProgram) -> Vec<usize> {
    let points = &arm.trajectory.points;
    let Some(last) = points.len().checked_sub(1) else {
        return Vec::new();
    };
    let tcp: Vec<_> = points
        .iter()
        .map(|p| arm.tool0.fk(&p.positions).translation.vector)
        .collect();
    let exact = arm.exact_samples();
    let mut kept = Vec::new();
    let mut from = 0;
    let mut k = 1;
    while k <= last {
        let must = k == last || exact.contains(&k);
        let moved = points[k]
            .positions
            .iter()
            .zip(&points[from].positions)
            .any(|(a, b)| (a - b).abs() >= KEEP_JOINT_STEP_RAD);
        let strays =
            (from + 1..k).any(|i| chord_deviation(arm, from, k, i, &tcp) > KEEP_CHORD_DEVIATION_M);
        if strays && k - 1 > from {
            // The chord to k leaves the path: keep the sample before.
            kept.push(k - 1);
            from = k - 1;
            continue;
        }
        if must || moved {
            kept.push(k);
            from = k;
        }
        k += 1;
    }
    kept
}

/// How far sample `i`'s TCP lies from the joint-linear chord between samples `a` and `b` at
/// the same fraction of the way, m.
fn chord_deviation(
    arm: &ArmProgram,
    a: usize,
    b: usize,
    i: usize,
    tcp: &[nalgebra::Vector3<f64>],
) -> f64 {
    let points = &arm.trajectory.points;
    let (qa, qb) = (&points[a].positions, &points[b].positions);
    // The chord's point nearest sample i in joint space (a PTP moves the axes in
    // proportion, whatever its timing).
    let (mut along, mut length) = (0.0, 0.0);
    for ((x, y), q) in qa.iter().zip(qb).zip(&points[i].positions) {
        along += (q - x) * (y - x);
        length += (y - x) * (y - x);
    }
    let s = if length > 0.0 {
        (along / length).clamp(0.0, 1.0)
    } else {
        0.0
    };
    let q: Vec<f64> = qa.iter().zip(qb).map(|(x, y)| x + s * (y - x)).collect();
    (arm.tool0.fk(&q).translation.vector - tcp[i]).norm()
}
