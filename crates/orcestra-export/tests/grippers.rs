//! Gripper actions survive the export: each is an exact stop with its note where the arm
//! stops for it, never blended through, never dropped.

mod support;

use orcestra_export::{ExportFormat, ExportOptions, Program, Style, export};
use support::{relocation_job, text};

#[test]
fn a_ur3_relocation_marks_its_grasp_and_release_in_the_servo_stream_and_the_waypoints() {
    let job = relocation_job("move the orange cube to table b");
    let Program::Arm(arm) = &job.program else {
        panic!()
    };
    assert_eq!(arm.gripper_actions.len(), 2, "grasp then release");
    let e = export(
        &job,
        &ExportOptions::new(ExportFormat::UrScript),
        "relocation",
    )
    .unwrap();
    let script = text(&e, "relocation.script");
    let lines: Vec<&str> = script.lines().collect();
    let notes: Vec<usize> = (0..lines.len())
        .filter(|&i| lines[i].contains("# gripper:"))
        .collect();
    assert_eq!(notes.len(), 2, "{}", notes.len());
    assert!(
        lines[notes[0]].contains("grasp 'orange cube'"),
        "{}",
        lines[notes[0]]
    );
    assert!(lines[notes[1]].contains("release"));
    // The setpoint before each note is the sample the arm stops at.
    for (&i, (k, _)) in notes.iter().zip(&arm.gripper_actions) {
        let l = lines[i - 1];
        let q: Vec<f64> = l[l.find('[').unwrap() + 1..l.find(']').unwrap()]
            .split(',')
            .map(|v| v.trim().parse().unwrap())
            .collect();
        for (a, b) in q.iter().zip(&arm.trajectory.points[*k].positions) {
            assert!((a - b).abs() < 1e-6, "{l}");
        }
        // Held for longer than servoj's 0.1 s look-ahead before the gripper acts.
        assert!(
            lines[i - 16..i].iter().all(|m| *m == l),
            "the target is held before the note"
        );
    }
    // The waypoints style would drop the planned moves between the grasp steps: refused.
    let mut waypoints = ExportOptions::new(ExportFormat::UrScript);
    waypoints.style = Style::Waypoints;
    let err = export(&job, &waypoints, "relocation").unwrap_err();
    assert!(err.to_string().contains("dense"), "{err}");
    let ros = export(&job, &ExportOptions::new(ExportFormat::Ros2), "relocation").unwrap();
    assert_eq!(
        text(&ros, "relocation.yaml").matches("# gripper:").count(),
        2
    );
}

#[test]
fn a_kr600_vacuum_relocation_stops_exactly_and_waits_for_the_vacuum() {
    let job = relocation_job("move the blue crate to stand b");
    let e = export(&job, &ExportOptions::new(ExportFormat::Krl), "relocation").unwrap();
    let src = text(&e, "relocation.src");
    let lines: Vec<&str> = src.lines().collect();
    let notes: Vec<usize> = (0..lines.len())
        .filter(|&i| lines[i].starts_with("; gripper:"))
        .collect();
    assert_eq!(notes.len(), 2);
    for &i in &notes {
        assert!(
            lines[i - 1].starts_with("PTP XP") && !lines[i - 1].contains("C_PTP"),
            "{}",
            lines[i - 1]
        );
        assert!(lines[i + 1].starts_with("WAIT SEC "), "{}", lines[i + 1]);
    }
    assert!(src.contains("vacuum"), "the vacuum action is named");
}
