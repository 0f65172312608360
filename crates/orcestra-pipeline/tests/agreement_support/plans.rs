//! Seeded random plans aimed at the margins of each embodiment in the default scene.

use nalgebra::{Point3, Vector3};
use orcestra_plan::{Hand, MetricPlan, PlanMotion, PlanSource, WorldTcpTarget};

use super::Judge;

/// SplitMix64.
pub struct Rng(pub u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    /// Uniform in [lo, hi).
    pub fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * (self.next() >> 11) as f64 / (1u64 << 53) as f64
    }
    /// Uniform in [−h, h).
    fn sym(&mut self, h: f64) -> f64 {
        self.uniform(-h, h)
    }
    fn index(&mut self, n: usize) -> usize {
        (self.next() % n as u64) as usize
    }
    /// A uniformly distributed unit vector.
    fn direction(&mut self) -> Vector3<f64> {
        loop {
            let v = Vector3::new(self.sym(1.0), self.sym(1.0), self.sym(1.0));
            let n = v.norm();
            if n > 0.1 && n <= 1.0 {
                return v / n;
            }
        }
    }
    fn jitter(&mut self, h: f64) -> Vector3<f64> {
        Vector3::new(self.sym(h), self.sym(h), self.sym(h))
    }
}

fn plan(robot_id: &str, motion: PlanMotion) -> MetricPlan {
    MetricPlan {
        schema_version: MetricPlan::SCHEMA_VERSION,
        robot_id: robot_id.into(),
        source: PlanSource::Manual,
        motion,
        contact_allowed: false,
        playback_rate: 1.0,
        arm_path: orcestra_plan::ArmPath::Cartesian,
    }
}

/// The plan number `n` of the judge's embodiment.
pub fn random_plan(judge: &mut Judge, n: u64) -> MetricPlan {
    let _ = n;
    match judge.robot_id.as_str() {
        "scout" => route_plan(judge),
        "g1" => reach_plan(judge),
        _ => arm_plan(judge),
    }
}

/// World position of a robot link at the robot's current joints.
fn link_position(judge: &Judge, link: &str) -> Point3<f64> {
    let robot = judge.scene.robot(&judge.robot_id).unwrap();
    let model = judge.pipeline.scene_model();
    let d = model.description(&robot.id).unwrap();
    let root = d.links[d.root_link].name.clone();
    let poses = model
        .world_link_poses(robot, &root, &model.current_joints(robot))
        .unwrap();
    Point3::from(poses[d.link_id(link).unwrap()].translation.vector)
}

/// Arm targets: around the current tool, on and just above the tables, at the objects, at
/// the reach limit, at the arm's own base, low (towards the floor), and anywhere nearby.
fn arm_plan(judge: &mut Judge) -> MetricPlan {
    let (scale, tool, shoulder_link) = match judge.robot_id.as_str() {
        "ur3" => (0.6, "tool0", "shoulder_link"),
        _ => (3.0, "tool0", "link_2"),
    };
    let tool = link_position(judge, tool);
    let shoulder = link_position(judge, shoulder_link);
    let base = judge.scene.robot(&judge.robot_id).unwrap().world_from_base;
    let b = Point3::from(base.translation.vector);
    let count = if judge.rng.uniform(0.0, 1.0) < 0.2 {
        2
    } else {
        1
    };
    let mut targets = Vec::new();
    for _ in 0..count {
        let rng = &mut judge.rng;
        let p = match rng.index(8) {
            0 | 1 => tool + rng.jitter(0.25 * scale),
            2 => {
                let s = &judge.scene.surfaces[rng.index(judge.scene.surfaces.len())];
                Point3::new(
                    s.centre[0] + rng.sym(s.half_extents[0] + 0.1),
                    s.centre[1] + rng.sym(s.half_extents[1] + 0.1),
                    s.height + rng.uniform(-0.03, 0.12),
                )
            }
            3 => {
                let o = &judge.scene.objects[rng.index(judge.scene.objects.len())];
                o.world_grasp_point() + rng.jitter(0.06)
            }
            4 => shoulder + rng.direction() * rng.uniform(0.75, 1.1) * scale,
            5 => b + Vector3::new(rng.sym(0.2), rng.sym(0.2), rng.uniform(0.0, 0.4)) * scale,
            6 => Point3::new(
                b.x + rng.sym(scale),
                b.y + rng.sym(scale),
                rng.uniform(-0.1, b.z + 0.2 * scale),
            ),
            _ => b + Vector3::new(rng.sym(1.1), rng.sym(1.1), rng.uniform(-0.4, 1.0)) * scale,
        };
        targets.push(WorldTcpTarget {
            gripper: None,
            position: [p.x, p.y, p.z],
            orientation: None,
            note: String::new(),
            joints: None,
        });
    }
    plan(
        &judge.robot_id.clone(),
        PlanMotion::ArmTcpPath {
            world_tcp_targets: targets,
        },
    )
}

/// Route points: near the start, around the cardboard box and the traffic cone, at the
/// floor's edge, at the tables' corner, and repeated points.
fn route_plan(judge: &mut Judge) -> MetricPlan {
    let start = judge
        .scene
        .robot("scout")
        .unwrap()
        .world_from_base
        .translation
        .vector;
    let edge = judge.scene.floor.half_extents;
    let rng = &mut judge.rng;
    let point = |rng: &mut Rng| match rng.index(8) {
        0 | 1 => [start.x + rng.sym(1.3), start.y + rng.sym(1.3)],
        2 => [-0.6 + rng.sym(0.8), -2.6 + rng.sym(0.7)],
        3 => [-1.2 + rng.sym(0.6), 0.3 + rng.sym(0.6)],
        4 => {
            if rng.index(2) == 0 {
                [-edge[0] + rng.uniform(-0.2, 0.9), start.y + rng.sym(1.0)]
            } else {
                [start.x + rng.sym(1.0), -edge[1] + rng.uniform(-0.2, 0.9)]
            }
        }
        5 => [start.x + rng.sym(0.4), start.y + rng.sym(0.4)],
        _ => [
            -0.35 + rng.uniform(-0.9, 0.3),
            -0.35 + rng.uniform(-0.9, 0.3),
        ],
    };
    let mut points = vec![point(rng)];
    match rng.index(10) {
        0 => points.push(points[0]),
        1 | 2 => points.push(point(rng)),
        _ => {}
    }
    plan(
        "scout",
        PlanMotion::BaseRoute {
            world_route_points: points,
        },
    )
}

/// Hand targets: in front of the torso, inside the torso, at the side table and its
/// bottle, at the reach limit, low, and anywhere nearby.
fn reach_plan(judge: &mut Judge) -> MetricPlan {
    let torso = link_position(judge, "torso_link");
    let hand = if judge.rng.index(2) == 0 {
        Hand::Left
    } else {
        Hand::Right
    };
    let shoulder = link_position(
        judge,
        match hand {
            Hand::Left => "left_shoulder_pitch_link",
            Hand::Right => "right_shoulder_pitch_link",
        },
    );
    let robot = judge.scene.robot("g1").unwrap().world_from_base;
    let count = if judge.rng.uniform(0.0, 1.0) < 0.15 {
        2
    } else {
        1
    };
    let mut targets = Vec::new();
    for _ in 0..count {
        let rng = &mut judge.rng;
        let local = match rng.index(6) {
            0 | 1 => {
                let ahead = robot.rotation.inverse() * (shoulder - torso);
                let d = rng.direction();
                ahead + Vector3::new(d.x.abs(), d.y, d.z) * rng.uniform(0.12, 0.4)
            }
            2 => rng.jitter(0.12),
            3 => {
                let world = Point3::new(-1.238, 1.832, 0.71) + rng.jitter(0.12);
                robot.rotation.inverse() * (world - torso)
            }
            4 => {
                robot.rotation.inverse()
                    * ((shoulder - torso) + rng.direction() * rng.uniform(0.35, 0.7))
            }
            _ => Vector3::new(rng.uniform(-0.2, 0.5), rng.sym(0.5), rng.uniform(-0.8, 0.6)),
        };
        let p = torso + robot.rotation * local;
        targets.push([p.x, p.y, p.z]);
    }
    plan(
        "g1",
        PlanMotion::HumanoidReach {
            hand,
            world_hand_targets: targets,
        },
    )
}
