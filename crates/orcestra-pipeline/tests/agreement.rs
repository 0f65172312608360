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
//! Prints one JSON line per embodiment on stderr with the agreement rate and asserts 100 %.
//! `ORCESTRA_AGREEMENT_PLANS` sets the plans per embodiment (default 1000).

mod agreement_support;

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
    assert!(
        tally.disagreements.is_empty(),
        "{robot_id}: {} of {plans} plans disagree:\n{}",
        tally.disagreements.len(),
        tally.disagreements.join("\n")
    );
}
