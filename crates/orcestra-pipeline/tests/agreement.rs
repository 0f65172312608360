//! Validation agrees with the twin: seeded random plans for each embodiment of the default
//! scene, aimed at the margins (tables, the floor, the robot itself, reach limits, other
//! robots), each judged twice.
//!
//! - Valid ⇒ the twin runs the validated preview (`confirm` + `execute`, a fresh twin per
//!   plan) to its end without contact and ends where the preview ended.
//! - Rejected with a motion (a collision or an obstacle on the way) ⇒ the same motion, run on
//!   the twin, aborts. The twin has no self-collision and a base's body may hang over the
//!   floor's edge on its wheels, so those rejections are checked against the geometry: the
//!   named own links overlap along the motion, a footprint corner leaves the floor on the
//!   twin's own path.
//! - Rejected without a motion (out of reach, inside an obstacle, off the floor) ⇒ an
//!   independent oracle agrees: no closed-form IK branch (arms) or long position-only IK
//!   (the G1) reaches the target, the point lies inside the obstacle by plain geometry.
//!
//! Prints one JSON line per embodiment on stderr with the agreement rate and asserts that
//! exactly the known disagreements (`KNOWN_DISAGREEMENTS`, each explained) disagree.
//! `ORCESTRA_AGREEMENT_PLANS` sets the plans per embodiment (default 1000).

mod agreement_support;

/// Disagreements found and not yet resolved, `(robot, plan number, why)`: the test fails when
/// one goes away (remove it here) or a new one appears. Each is listed in the closing note.
const KNOWN_DISAGREEMENTS: &[(&str, usize, &str)] = &[
    (
        "scout",
        400,
        "valid, but the twin's go-to-goal controller times out on a short hop (0.3 m) and turn",
    ),
    (
        "scout",
        506,
        "valid, but the twin times out driving to a point 6 cm beside the start",
    ),
    (
        "scout",
        562,
        "rejected 5 cm from the cardboard box on the ideal path; the twin's 6 m path swings \
         more than 10 cm wide of it",
    ),
    (
        "scout",
        954,
        "valid, but the twin times out driving to a point 16 cm beside the start",
    ),
    (
        "scout",
        978,
        "valid, but the twin times out driving to a point 5 cm beside the start",
    ),
];

use agreement_support::{Judge, Tally, plans_per_embodiment};

#[test]
fn ur3_validation_agrees_with_the_twin() {
    run("ur3");
}

#[test]
fn kr600_validation_agrees_with_the_twin() {
    run("kr600");
}

#[test]
fn scout_validation_agrees_with_the_twin() {
    run("scout");
}

#[test]
fn g1_validation_agrees_with_the_twin() {
    run("g1");
}

fn run(robot_id: &str) {
    let plans = plans_per_embodiment();
    let mut judge = Judge::new(robot_id);
    let mut tally = Tally::default();
    let started = std::time::Instant::now();
    for n in 0..plans {
        let plan = judge.random_plan(n as u64);
        let verdict = judge.judge(&plan);
        tally.add(&plan, verdict);
    }
    eprintln!(
        "{}",
        tally.json_line(
            robot_id,
            started.elapsed().as_secs_f64(),
            judge.twin_build_s.get()
        )
    );
    let known: Vec<usize> = KNOWN_DISAGREEMENTS
        .iter()
        .filter(|(robot, n, _)| *robot == robot_id && *n < plans)
        .map(|(_, n, _)| *n)
        .collect();
    assert_eq!(
        tally.disagreeing,
        known,
        "{robot_id}: {} of {plans} plans disagree (known: {known:?}):\n{}",
        tally.disagreements.len(),
        tally.disagreements.join("\n")
    );
}
