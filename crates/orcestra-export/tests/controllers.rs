//! URScript, KRL and CSV exports of the example episodes: the FK of the exported joint
//! values lands on the taught waypoints, the controllers' rules hold, the output is
//! deterministic, and what a controller would refuse is refused by name.

mod support;

use nalgebra::Vector3;
use orcestra_export::{ExportError, ExportFormat, ExportOptions, Program, Style, export};
use orcestra_kinematics::ArmKinematics;
use orcestra_plan::{Episode, EpisodeWaypoints, RobotModel};
use support::{example_job, numbers, text};

/// The taught waypoints of an arm episode, record-time base frame.
fn taught(episode: &Episode) -> Vec<Vector3<f64>> {
    match &episode.waypoints {
        EpisodeWaypoints::Tcp(w) => w.iter().map(|p| Vector3::from(p.position)).collect(),
        _ => panic!("not an arm episode"),
    }
}

/// FK of `q` (rad) through orcestra's arm model.
fn tool0(model: &RobotModel, q: &[f64]) -> Vector3<f64> {
    ArmKinematics::for_model(model)
        .unwrap()
        .chain()
        .fk(q)
        .translation
        .vector
}

fn assert_lands_on_waypoints(episode: &Episode, found: &[(usize, Vec<f64>)]) {
    let taught = taught(episode);
    assert_eq!(
        found.len(),
        taught.len(),
        "every taught waypoint is marked once"
    );
    for (n, q) in found {
        let d = (tool0(&episode.model, q) - taught[n - 1]).norm();
        assert!(
            d < 1e-4,
            "{}: waypoint {n} is {:.3} mm off",
            episode.name,
            d * 1e3
        );
    }
}

/// `(waypoint number, joints)` of each `# waypoint N` comment's next motion line.
fn urscript_waypoints(script: &str) -> Vec<(usize, Vec<f64>)> {
    let lines: Vec<&str> = script.lines().collect();
    let mut out = Vec::new();
    for (i, l) in lines.iter().enumerate() {
        if let Some(rest) = l.trim().strip_prefix("# waypoint ") {
            let n: usize = rest.split(':').next().unwrap().parse().unwrap();
            let motion = lines[i + 1].trim();
            let inside = &motion[motion.find('[').unwrap() + 1..motion.find(']').unwrap()];
            out.push((n, numbers(inside)));
        }
    }
    out
}

#[test]
fn urscript_dense_lands_on_every_taught_waypoint_and_keeps_the_port_rules() {
    let (episode, job) = example_job("ur3_pick_and_place");
    let options = ExportOptions::new(ExportFormat::UrScript);
    let e = export(&job, &options, "ur3_pick_and_place").unwrap();
    let script = text(&e, "ur3_pick_and_place.script");
    assert_lands_on_waypoints(&episode, &urscript_waypoints(script));
    let lines: Vec<&str> = script.lines().collect();
    assert_eq!(lines[0], "def ur3_pick_and_place():");
    assert_eq!(*lines.last().unwrap(), "end");
    assert!(
        lines[1..lines.len() - 1]
            .iter()
            .all(|l| l.starts_with("  "))
    );
    assert!(script.is_ascii());
    assert!(
        lines
            .iter()
            .any(|l| l.contains("movej(") && l.contains("r=0"))
    );
    let servo: Vec<&&str> = lines
        .iter()
        .filter(|l| l.trim().starts_with("servoj("))
        .collect();
    assert!(
        servo.len() as f64 >= job_duration(&job) / 0.008,
        "{} setpoints",
        servo.len()
    );
    assert!(
        servo
            .iter()
            .all(|l| l.ends_with(", 0, 0, 0.008, 0.10, 300)"))
    );
    assert!(lines[lines.len() - 3].trim().starts_with("stopj("));
    let pendant = text(&e, "ur3_pick_and_place_pendant.script");
    assert_eq!(pendant, format!("{script}ur3_pick_and_place()\n"));
    // Deterministic to the byte.
    let again = export(&job, &options, "ur3_pick_and_place").unwrap();
    assert_eq!(again, e);
}

fn job_duration(job: &orcestra_export::ExportJob) -> f64 {
    match &job.program {
        Program::Arm(a) => a.trajectory.duration(),
        _ => 0.0,
    }
}

#[test]
fn urscript_waypoints_style_blends_never_overlap_and_stop_exactly_at_the_ends() {
    let (episode, job) = example_job("ur3_pick_and_place");
    let mut options = ExportOptions::new(ExportFormat::UrScript);
    options.style = Style::Waypoints;
    options.blend_radius_m = 0.5;
    let e = export(&job, &options, "ur3_pick_and_place").unwrap();
    let script = text(&e, "ur3_pick_and_place.script");
    let found = urscript_waypoints(script);
    assert_lands_on_waypoints(&episode, &found);
    let radii: Vec<f64> = script
        .lines()
        .filter(|l| l.contains("movej("))
        .skip(1)
        .map(|l| {
            l[l.rfind("r=").unwrap() + 2..l.rfind(')').unwrap()]
                .parse()
                .unwrap()
        })
        .collect();
    assert_eq!(radii.first(), Some(&0.0));
    assert_eq!(radii.last(), Some(&0.0));
    let tcp: Vec<Vector3<f64>> = found
        .iter()
        .map(|(_, q)| tool0(&episode.model, q))
        .collect();
    for i in 0..radii.len() - 1 {
        let gap = (tcp[i + 1] - tcp[i]).norm();
        assert!(
            radii[i] + radii[i + 1] < gap,
            "blends {i} and {} overlap",
            i + 1
        );
    }
    assert!(
        radii.iter().any(|r| *r > 0.0),
        "the big radius blends somewhere: {radii:?}"
    );
}

#[test]
fn krl_pair_names_points_in_degrees_and_lands_on_the_waypoints() {
    let (episode, job) = example_job("kr600_crate_inspection");
    let e = export(
        &job,
        &ExportOptions::new(ExportFormat::Krl),
        "kr600_crate_inspection",
    )
    .unwrap();
    let src = text(&e, "kr600_crate_inspection.src");
    let dat = text(&e, "kr600_crate_inspection.dat");
    for t in [src, dat] {
        assert!(t.ends_with("\r\n") && !t.replace("\r\n", "").contains('\n'));
        assert!(!t.contains('\t') && !t.contains("-0.0000") && t.is_ascii());
    }
    assert!(src.contains("\r\nDEF kr600_crate_inspection( )\r\n"));
    assert!(dat.contains("\r\nDEFDAT kr600_crate_inspection\r\n"));
    // The points of the .dat, by name, in radians.
    let point = |name: &str| -> Vec<f64> {
        let line = dat
            .lines()
            .find(|l| l.starts_with(&format!("DECL E6AXIS {name}=")))
            .unwrap();
        let inside = &line[line.find('{').unwrap() + 1..line.find('}').unwrap()];
        inside
            .split(',')
            .take(6)
            .map(|a| {
                a.split_whitespace()
                    .nth(1)
                    .unwrap()
                    .parse::<f64>()
                    .unwrap()
                    .to_radians()
            })
            .collect()
    };
    let q0 = point("XQ0");
    for (a, b) in q0.iter().zip(&episode.q0) {
        assert!((a - b).abs() < 1e-6, "XQ0 is q0");
    }
    let mut found = Vec::new();
    let motions: Vec<&str> = src.lines().filter(|l| l.starts_with("PTP ")).collect();
    assert_eq!(motions[0], "PTP XQ0");
    assert!(
        !motions.last().unwrap().contains("C_PTP"),
        "an exact last point"
    );
    // Taught waypoints are exact stops, every point between them is approximated.
    assert!(
        motions[1..motions.len() - 1]
            .iter()
            .all(|m| m.contains(" C_PTP") != m.contains("taught waypoint"))
    );
    for m in &motions[1..] {
        let name = m.split_whitespace().nth(1).unwrap();
        if let Some(at) = m.find("taught waypoint ") {
            let n: usize = m[at + 16..].split(',').next().unwrap().parse().unwrap();
            found.push((n, point(name)));
        }
    }
    assert_lands_on_waypoints(&episode, &found);
    assert!(src.contains("$VEL_AXIS[1] = 50\r\n") && src.contains("$ACC_AXIS[6] = 25\r\n"));
}

#[test]
fn the_kuka_start_pose_has_no_sign_flip() {
    // {A1 0, A2 -90, A3 90, A4 0, A5 90, A6 0} is the flange at (1525, 0, 2000) mm pointing
    // down (the ROS-I RSI start pose): the URDF axes are the controller's.
    let (_, job) = example_job("kr600_crate_inspection");
    let Program::Arm(arm) = &job.program else {
        panic!()
    };
    let q: Vec<f64> = [0.0f64, -90.0, 90.0, 0.0, 90.0, 0.0]
        .iter()
        .map(|d| d.to_radians())
        .collect();
    let f = orcestra_export::poses::kuka_frame(&arm.flange.fk(&q));
    let expected = [1525.0, 0.0, 2000.0, 0.0, 90.0, 0.0];
    for (a, b) in f.iter().zip(expected) {
        assert!((a - b).abs() < 1e-6, "{f:?}");
    }
}

#[test]
fn csv_rows_carry_every_sample_and_mark_the_waypoints() {
    let (episode, job) = example_job("ur3_pick_and_place");
    let e = export(&job, &ExportOptions::new(ExportFormat::Csv), "ur3").unwrap();
    let csv = text(&e, "ur3.csv");
    let mut rows = csv.lines().filter(|l| !l.starts_with('#'));
    let header: Vec<&str> = rows.next().unwrap().split(',').collect();
    assert_eq!(header.len(), 1 + 18 + 1);
    assert_eq!(header[1], "shoulder_pan_joint_pos");
    let mut found = Vec::new();
    let mut last_t = -1.0;
    for row in rows {
        let cells: Vec<&str> = row.split(',').collect();
        let t: f64 = cells[0].parse().unwrap();
        assert!(t > last_t, "time increases");
        last_t = t;
        if let Ok(n) = cells[19].parse::<usize>() {
            found.push((n, cells[1..7].iter().map(|c| c.parse().unwrap()).collect()));
        }
    }
    // 6 decimals: 1e-6 rad on a 0.5 m arm is far below 0.1 mm.
    assert_lands_on_waypoints(&episode, &found);
}

#[test]
fn a_format_for_another_robot_and_an_illegal_krl_name_are_refused() {
    let (_, ur3) = example_job("ur3_pick_and_place");
    let err = export(&ur3, &ExportOptions::new(ExportFormat::Krl), "x").unwrap_err();
    assert!(matches!(err, ExportError::FormatDoesNotFit { .. }), "{err}");
    assert!(err.to_string().contains("urscript"), "{err}");
    let (_, kr) = example_job("kr600_crate_inspection");
    for bad in [
        "1st",
        "a_name_that_is_far_too_long_for_krl",
        "with-dash",
        "END",
    ] {
        let err = export(&kr, &ExportOptions::new(ExportFormat::Krl), bad).unwrap_err();
        assert!(
            matches!(err, ExportError::IllegalName { .. }),
            "{bad}: {err}"
        );
    }
}

#[test]
fn a_sample_beyond_the_limits_or_too_fast_is_refused_by_joint_and_sample() {
    let (_, job) = example_job("ur3_pick_and_place");
    let mut fast = job.clone();
    let Program::Arm(arm) = &mut fast.program else {
        panic!()
    };
    arm.trajectory.points[40].velocities[2] = 10.0;
    let err = export(&fast, &ExportOptions::new(ExportFormat::UrScript), "x").unwrap_err();
    match err {
        ExportError::SpeedLimit { sample, joint, .. } => {
            assert_eq!((sample, joint.as_str()), (40, "elbow_joint"));
        }
        other => panic!("{other}"),
    }
    let mut far = job.clone();
    let Program::Arm(arm) = &mut far.program else {
        panic!()
    };
    arm.trajectory.points[7].positions[0] = 7.0;
    let err = export(&far, &ExportOptions::new(ExportFormat::Csv), "x").unwrap_err();
    assert!(
        matches!(&err, ExportError::JointLimit { sample: 7, joint, .. } if joint == "shoulder_pan_joint"),
        "{err}"
    );
    let mut moving = job;
    let Program::Arm(arm) = &mut moving.program else {
        panic!()
    };
    arm.trajectory.points.last_mut().unwrap().velocities[0] = 0.1;
    let err = export(&moving, &ExportOptions::new(ExportFormat::Ros2), "x").unwrap_err();
    assert!(matches!(err, ExportError::NotAtRest { .. }), "{err}");
}
