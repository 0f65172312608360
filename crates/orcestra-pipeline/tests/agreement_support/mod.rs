//! The agreement test's plan generator, judge and tally (see `agreement.rs`).

mod oracle;
mod plans;

use orcestra_pipeline::feasible::{arm, base, humanoid};
use orcestra_pipeline::{Execution, Pipeline, PipelineOptions, Preview, TwinWorld, Validation};
use orcestra_plan::{MetricPlan, PlanMotion, RejectionReason, Scene};

/// Plans per embodiment: `ORCESTRA_AGREEMENT_PLANS`, default 1000.
pub fn plans_per_embodiment() -> usize {
    std::env::var("ORCESTRA_AGREEMENT_PLANS")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(1000)
}

/// How a plan's verdict was confirmed, or why it disagrees.
pub enum Verdict {
    /// Validation and the twin (or the oracle) agree, by this class.
    Agree(&'static str),
    /// They disagree: what happened.
    Disagree(String),
}

/// Distance between the twin's tool at the end and the preview's, m, that still counts as
/// "ends where the preview ended" (the arms' drives track to ~0.1 mm).
pub const END_TIP_TOLERANCE_M: f64 = 0.005;
/// The same for the G1's hand: its light wrist drives settle to centimetres within the
/// twin's 0.1 s of settling (the twin's accuracy, not validation's).
pub const END_HAND_TOLERANCE_M: f64 = 0.025;

/// One embodiment's pipeline session and random source.
pub struct Judge {
    pub robot_id: String,
    pub pipeline: Pipeline,
    pub scene: Scene,
    rng: plans::Rng,
    /// Seconds spent building twins.
    pub twin_build_s: std::cell::Cell<f64>,
}

impl Judge {
    /// A session over the default scene for `robot_id`.
    pub fn new(robot_id: &str) -> Judge {
        let path = concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../assets/scenes/default.json"
        );
        let default_scene = orcestra_plan::io::load_scene(std::path::Path::new(path)).unwrap();
        let pipeline = Pipeline::new(default_scene, PipelineOptions::default()).unwrap();
        let scene = pipeline.scene().clone();
        let seed = robot_id.bytes().fold(0x0A9E_E3E7_u64, |h, b| {
            h.wrapping_mul(0x100_0000_01B3) ^ u64::from(b)
        });
        Judge {
            robot_id: robot_id.to_owned(),
            pipeline,
            scene,
            rng: plans::Rng(seed),
            twin_build_s: std::cell::Cell::new(0.0),
        }
    }

    /// A random plan at the margins (see `plans.rs`).
    pub fn random_plan(&mut self, n: u64) -> MetricPlan {
        plans::random_plan(self, n)
    }

    fn twin(&self) -> TwinWorld {
        let started = std::time::Instant::now();
        let twin = self
            .pipeline
            .build_twin()
            .expect("the default scene's twin");
        let spent = self.twin_build_s.get() + started.elapsed().as_secs_f64();
        self.twin_build_s.set(spent);
        twin
    }

    /// Validates `plan` and checks the verdict against the twin or an oracle.
    pub fn judge(&mut self, plan: &MetricPlan) -> Verdict {
        let proposal = self.pipeline.propose(plan.clone());
        match self.pipeline.validate(proposal) {
            Validation::Valid(v) => {
                let preview = v.preview().clone();
                let confirmed = self.pipeline.confirm(v);
                let mut twin = self.twin();
                match self.pipeline.execute(confirmed, &mut twin) {
                    Ok(Execution::Done(report)) => {
                        self.ends_where_previewed(&preview, &report, &twin)
                    }
                    Ok(Execution::Aborted(report)) => Verdict::Disagree(format!(
                        "valid, but the twin aborted: {:?}",
                        report.outcome
                    )),
                    Err(e) => Verdict::Disagree(format!("valid, but the twin refused: {e}")),
                }
            }
            Validation::Invalid(r) => {
                let reasons: Vec<RejectionReason> = r.report().reasons().cloned().collect();
                self.pipeline.cancel(r);
                self.check_rejection(plan, &reasons)
            }
        }
    }

    fn check_rejection(&mut self, plan: &MetricPlan, reasons: &[RejectionReason]) -> Verdict {
        let Some(first) = reasons.first() else {
            return Verdict::Disagree("rejected without a reason".into());
        };
        if std::env::var_os("ORCESTRA_AGREEMENT_VERBOSE").is_some() {
            eprintln!("{}: rejected: {first}", self.robot_id);
        }
        let verdict = self.check_rejection_by(plan, first);
        match verdict {
            Verdict::Disagree(what) => Verdict::Disagree(format!("{what} [validation: {first}]")),
            agree => agree,
        }
    }

    fn check_rejection_by(&mut self, plan: &MetricPlan, first: &RejectionReason) -> Verdict {
        if let RejectionReason::Unreachable { distance, .. } = first
            && (distance.is_nan() || *distance < 0.0005)
        {
            return Verdict::Disagree(format!("unreachable by {distance} m: says 0 mm"));
        }
        match first {
            RejectionReason::Collision { with, .. } if with.starts_with("own link") => {
                self.self_collision(plan, first)
            }
            RejectionReason::Collision { with, .. } => {
                let with = with.clone();
                self.motion_aborts_or_near(plan, &with)
            }
            RejectionReason::RouteBlocked { obstacle, .. }
                if obstacle.starts_with("the floor's edge") =>
            {
                self.footprint_leaves_floor(plan)
            }
            RejectionReason::RouteBlocked { obstacle, .. } => self.route_blocked(plan, obstacle),
            RejectionReason::InsideObstacle { index, obstacle } => {
                oracle::inside_obstacle(self, plan, *index, obstacle)
            }
            RejectionReason::OffFloor { index } => oracle::off_floor(self, plan, *index),
            RejectionReason::Unreachable { index, .. }
            | RejectionReason::IkFailed { index, .. } => {
                oracle::unreachable(self, plan, *index, first)
            }
            RejectionReason::Discontinuity { .. } | RejectionReason::JointLimit { .. } => {
                oracle::no_continuous_path(self, plan)
            }
            other => Verdict::Disagree(format!("no check for the rejection {other}")),
        }
    }

    /// The motion validation would have run (before its sweep), run on a fresh twin: it
    /// must not complete.
    fn motion_aborts(&mut self, plan: &MetricPlan, class: &'static str) -> Verdict {
        let robot = self.scene.robot(&self.robot_id).unwrap().clone();
        let model = self.pipeline.scene_model();
        let mut twin = self.twin();
        let report = match &plan.motion {
            PlanMotion::ArmTcpPath { world_tcp_targets } => {
                match arm::motion(model, &robot, world_tcp_targets, None, plan.playback_rate) {
                    Ok(m) => twin.execute_joint_trajectory(&robot.id, &m.into_trajectory().0),
                    Err(r) => return Verdict::Disagree(format!("{class}, but no motion: {r:?}")),
                }
            }
            PlanMotion::HumanoidReach {
                hand,
                world_hand_targets,
            } => {
                match humanoid::motion(model, &robot, *hand, world_hand_targets, plan.playback_rate)
                {
                    Ok(m) => twin.execute_joint_trajectory(&robot.id, &m.trajectory),
                    Err(r) => return Verdict::Disagree(format!("{class}, but no motion: {r:?}")),
                }
            }
            PlanMotion::BaseRoute { world_route_points } => {
                match base::planned_route(&robot, world_route_points, plan.playback_rate) {
                    Ok((route, _)) => {
                        let options = orcestra_pipeline::ExecutionOptions {
                            timeout_s: route_time_allowed(&robot, &route),
                            ..Default::default()
                        };
                        twin.drive_route_with(&robot.id, &route, &options, None)
                    }
                    Err(r) => return Verdict::Disagree(format!("{class}, but no route: {r:?}")),
                }
            }
        };
        match report {
            // The twin's contact check sees penetration; a link that pushes a loose object
            // aside without penetrating it moves the object instead.
            Ok(r) if r.outcome.is_completed() && self.objects_moved(&twin) => {
                Verdict::Agree("collision (the twin pushed an object)")
            }
            Ok(r) if r.outcome.is_completed() => Verdict::Disagree(format!(
                "rejected ({class}), but the twin completed the motion"
            )),
            Ok(_) => Verdict::Agree(class),
            Err(e) => Verdict::Disagree(format!("{class}: the twin refused the motion: {e}")),
        }
    }

    /// A route blocked by an obstacle: the twin aborts on it — or, where the twin's own
    /// controller swings its path a little wide of the preview's ideal one, the footprint on
    /// the twin's path comes within [`ROUTE_TRACKING_M`] of that obstacle.
    fn route_blocked(&mut self, plan: &MetricPlan, obstacle: &str) -> Verdict {
        let PlanMotion::BaseRoute { world_route_points } = &plan.motion else {
            return Verdict::Disagree("a route rejection for an arm".into());
        };
        let robot = self.scene.robot(&self.robot_id).unwrap().clone();
        let Ok((route, _)) = base::planned_route(&robot, world_route_points, plan.playback_rate)
        else {
            return Verdict::Disagree("route blocked, but no route".into());
        };
        let mut twin = self.twin();
        let options = orcestra_pipeline::ExecutionOptions {
            sample_every: Some(10),
            timeout_s: route_time_allowed(&robot, &route),
            ..Default::default()
        };
        match twin.drive_route_with(&robot.id, &route, &options, None) {
            Ok(r) if !r.outcome.is_completed() => Verdict::Agree("route blocked"),
            Ok(_) if self.objects_moved(&twin) => {
                Verdict::Agree("route blocked (the twin pushed an object)")
            }
            Ok(r) => {
                let near = r.samples.iter().any(|s| {
                    oracle::footprint_near(
                        self,
                        [s.base.x, s.base.y, s.base.yaw],
                        obstacle,
                        2.0 * ROUTE_TRACKING_M,
                    )
                });
                if near {
                    Verdict::Agree("route blocked (the twin's path within twice the clearance)")
                } else {
                    Verdict::Disagree(format!(
                        "route blocked by {obstacle}, but the twin's path stays clear of it"
                    ))
                }
            }
            Err(e) => Verdict::Disagree(format!("route blocked: the twin refused: {e}")),
        }
    }

    /// An arm or hand collision: the motion aborts on the twin — or, where validation's
    /// "touching counts" meets the twin's "penetrating counts", the twin's own executed
    /// configurations bring a link within [`ARM_CONTACT_MARGIN_M`] of the obstacle.
    fn motion_aborts_or_near(&mut self, plan: &MetricPlan, obstacle: &str) -> Verdict {
        let robot = self.scene.robot(&self.robot_id).unwrap().clone();
        let model = self.pipeline.scene_model();
        let trajectory = match &plan.motion {
            PlanMotion::ArmTcpPath { world_tcp_targets } => {
                arm::motion(model, &robot, world_tcp_targets, None, plan.playback_rate)
                    .map(|m| m.into_trajectory().0)
            }
            PlanMotion::HumanoidReach {
                hand,
                world_hand_targets,
            } => humanoid::motion(model, &robot, *hand, world_hand_targets, plan.playback_rate)
                .map(|m| m.trajectory),
            PlanMotion::BaseRoute { .. } => return self.motion_aborts(plan, "collision"),
        };
        let Ok(trajectory) = trajectory else {
            return Verdict::Disagree("collision, but no motion".into());
        };
        let mut twin = self.twin();
        let options = orcestra_pipeline::ExecutionOptions {
            sample_every: Some(5),
            ..Default::default()
        };
        match twin.execute_joint_trajectory_with(&robot.id, &trajectory, &options, None) {
            Ok(r) if !r.outcome.is_completed() => Verdict::Agree("collision"),
            Ok(r) => {
                let near = r.samples.iter().any(|s| {
                    oracle::links_near(self, &s.joint_positions, obstacle, ARM_CONTACT_MARGIN_M)
                });
                if near {
                    Verdict::Agree("collision (the twin's links within the contact margin)")
                } else {
                    Verdict::Disagree(format!(
                        "collision with {obstacle}, but the twin's links stay clear of it (moved objects: {:?})",
                        self.moved_objects(&twin)
                    ))
                }
            }
            Err(e) => Verdict::Disagree(format!("collision: the twin refused the motion: {e}")),
        }
    }

    /// Labels of the objects the twin moved by more than a millimetre, with how far, mm.
    fn moved_objects(&self, twin: &TwinWorld) -> Vec<(String, f64)> {
        self.scene
            .objects
            .iter()
            .filter_map(|o| {
                let p = twin.object_pose(&o.label)?;
                let d = (p.translation.vector - o.world_from_object.translation.vector).norm();
                (d > 1e-3).then(|| (o.label.clone(), d * 1000.0))
            })
            .collect()
    }

    /// Whether the twin moved a labelled object by more than a millimetre.
    fn objects_moved(&self, twin: &TwinWorld) -> bool {
        self.scene.objects.iter().any(|o| {
            twin.object_pose(&o.label).is_some_and(|p| {
                (p.translation.vector - o.world_from_object.translation.vector).norm() > 1e-3
            })
        })
    }

    /// The twin has no self-collision: the named own links must overlap somewhere along the
    /// motion, by plain geometry.
    fn self_collision(&mut self, plan: &MetricPlan, reason: &RejectionReason) -> Verdict {
        let RejectionReason::Collision { link, with, .. } = reason else {
            unreachable!()
        };
        let other = with.trim_start_matches("own link ").to_owned();
        let robot = self.scene.robot(&self.robot_id).unwrap().clone();
        let model = self.pipeline.scene_model();
        let trajectory = match &plan.motion {
            PlanMotion::ArmTcpPath { world_tcp_targets } => {
                arm::motion(model, &robot, world_tcp_targets, None, plan.playback_rate)
                    .map(|m| m.into_trajectory().0)
            }
            PlanMotion::HumanoidReach {
                hand,
                world_hand_targets,
            } => humanoid::motion(model, &robot, *hand, world_hand_targets, plan.playback_rate)
                .map(|m| m.trajectory),
            PlanMotion::BaseRoute { .. } => {
                return Verdict::Disagree("a base rejected for self-collision".into());
            }
        };
        let Ok(trajectory) = trajectory else {
            return Verdict::Disagree("self-collision, but no motion".into());
        };
        if oracle::links_overlap_along(self, &trajectory, link, &other) {
            Verdict::Agree("self-collision (geometry)")
        } else {
            Verdict::Disagree(format!(
                "self-collision {link}/{other}, but they never overlap along the motion"
            ))
        }
    }

    /// A footprint past the floor's edge: the twin's own path (sampled) carries a
    /// collision-shape corner of the base off the floor, or the twin aborts.
    fn footprint_leaves_floor(&mut self, plan: &MetricPlan) -> Verdict {
        let PlanMotion::BaseRoute { world_route_points } = &plan.motion else {
            return Verdict::Disagree("floor edge for an arm".into());
        };
        let robot = self.scene.robot(&self.robot_id).unwrap().clone();
        let Ok((route, _)) = base::planned_route(&robot, world_route_points, plan.playback_rate)
        else {
            return Verdict::Disagree("floor edge, but no route".into());
        };
        let mut twin = self.twin();
        let options = orcestra_pipeline::ExecutionOptions {
            sample_every: Some(10),
            timeout_s: route_time_allowed(&robot, &route),
            ..Default::default()
        };
        match twin.drive_route_with(&robot.id, &route, &options, None) {
            Ok(r) if !r.outcome.is_completed() => Verdict::Agree("floor edge (twin aborted)"),
            Ok(r) => {
                let off = r.samples.iter().any(|s| {
                    oracle::footprint_off_floor(
                        self,
                        [s.base.x, s.base.y, s.base.yaw],
                        ROUTE_TRACKING_M,
                    )
                });
                if off {
                    Verdict::Agree("floor edge (footprint within the clearance on the twin's path)")
                } else {
                    Verdict::Disagree(
                        "floor edge, but the twin's path keeps the footprint on the floor".into(),
                    )
                }
            }
            Err(e) => Verdict::Disagree(format!("floor edge: the twin refused: {e}")),
        }
    }
    /// Valid plans: the twin's tool (or hand, or base) ends where the preview's did.
    fn ends_where_previewed(
        &self,
        preview: &Preview,
        report: &orcestra_pipeline::ExecutionReport,
        twin: &TwinWorld,
    ) -> Verdict {
        let (planned, tip) = match preview {
            Preview::Arm { world_tcp_path, .. } => (world_tcp_path.last(), "tool0".to_owned()),
            Preview::Humanoid {
                world_hand_path,
                hand,
                ..
            } => {
                let d = self
                    .pipeline
                    .scene_model()
                    .description(&self.robot_id)
                    .unwrap();
                let arm = orcestra_kinematics::humanoid::g1_arm_from_description(d, *hand).unwrap();
                (world_hand_path.last(), arm.chain().tip_link().to_owned())
            }
            Preview::Base {
                route,
                predicted_path,
                ..
            } => {
                let end = predicted_path.last().copied().unwrap_or([0.0; 3]);
                let b = report.final_base_pose;
                let off = (b.x - end[0]).hypot(b.y - end[1]);
                return if off <= 2.0 * route.goal_tolerance + 0.02 {
                    Verdict::Agree("valid: drove as previewed")
                } else {
                    Verdict::Disagree(format!(
                        "valid, but the twin ended {off:.3} m off the preview"
                    ))
                };
            }
        };
        let Some(planned) = planned else {
            return Verdict::Disagree("an empty preview".into());
        };
        let robot = self.scene.robot(&self.robot_id).unwrap();
        let model = self.pipeline.scene_model();
        let d = model.description(&robot.id).unwrap();
        let root = d.links[d.root_link].name.clone();
        let poses = model
            .world_link_poses(robot, &root, &report.final_joint_positions)
            .unwrap();
        let end = poses[d.link_id(&tip).unwrap()].translation.vector;
        let off = (end - nalgebra::Vector3::from(*planned)).norm();
        let tolerance = match preview {
            Preview::Humanoid { .. } => END_HAND_TOLERANCE_M,
            _ => END_TIP_TOLERANCE_M,
        };
        if off <= tolerance {
            Verdict::Agree("valid: ran as previewed")
        } else {
            let worst = report
                .tracking
                .joint_max_rad
                .iter()
                .zip(&report.tracking.joint_names)
                .max_by(|a, b| a.0.total_cmp(b.0));
            let moved = self.moved_objects(twin);
            // Whether the previewed trajectory itself overlaps (or comes within 1 mm of) a
            // moved object at any of its points, not only at the sweep's samples.
            let joint_trajectory = match preview {
                Preview::Arm {
                    joint_trajectory, ..
                }
                | Preview::Humanoid {
                    joint_trajectory, ..
                } => Some(joint_trajectory),
                Preview::Base { .. } => None,
            };
            let touching: Vec<(&str, f64)> = moved
                .iter()
                .filter_map(|(label, _)| {
                    let points = &joint_trajectory?.points;
                    [0.0, 0.001, 0.003].into_iter().find_map(|margin| {
                        points
                            .iter()
                            .any(|p| oracle::links_near(self, &p.positions, label, margin))
                            .then_some((label.as_str(), margin))
                    })
                })
                .collect();
            Verdict::Disagree(format!(
                "valid, but the twin's {tip} ended {:.1} mm off the preview (worst tracking \
                 {worst:?}, {} clamped targets, objects moved: {:?}, preview within (m) of \
                 them: {touching:?})",
                off * 1000.0,
                report.clamped_targets.len(),
                moved
            ))
        }
    }
}

/// How near the twin's executed links must come to an obstacle validation's sweep found them
/// touching, m (validation counts touching, the twin counts penetrating; its drives track to
/// ~0.1 mm).
pub const ARM_CONTACT_MARGIN_M: f64 = 0.002;

/// How far the twin's skid-steer path may swing wide of the preview's ideal unicycle path,
/// m: validation's clearance for bases.
pub const ROUTE_TRACKING_M: f64 = orcestra_pipeline::feasible::base::ROUTE_CLEARANCE_M;

/// Simulated time a rejected route gets on the twin: twice the ideal controller's time plus
/// 2 s (a base held up by an obstacle it does not penetrate — a loose object it pushes, a
/// wall of speculative contacts — has not completed by then); the twin's own cap when the
/// ideal controller does not arrive either.
fn route_time_allowed(
    robot: &orcestra_plan::PlacedRobot,
    route: &orcestra_plan::BaseRoute,
) -> Option<f64> {
    let t = robot.world_from_base.translation.vector;
    let start = (t.x, t.y, orcestra_plan::yaw_of(&robot.world_from_base));
    let preview = orcestra_kinematics::preview_route(start, route, 0.05).ok()?;
    let duration = preview.samples.last()?.t;
    preview.reached.then_some(2.0 * duration + 2.0)
}

/// Counts per class and the disagreements.
#[derive(Default)]
pub struct Tally {
    pub plans: usize,
    pub valid: usize,
    pub classes: std::collections::BTreeMap<&'static str, usize>,
    pub disagreements: Vec<String>,
    /// Numbers of the disagreeing plans.
    pub disagreeing: Vec<usize>,
}

impl Tally {
    pub fn add(&mut self, plan: &MetricPlan, verdict: Verdict) {
        let n = self.plans;
        self.plans += 1;
        match verdict {
            Verdict::Agree(class) => {
                if class.starts_with("valid") {
                    self.valid += 1;
                }
                *self.classes.entry(class).or_default() += 1;
            }
            Verdict::Disagree(what) => {
                self.disagreeing.push(n);
                self.disagreements.push(format!(
                    "plan {n}: {what}: {}",
                    serde_json::to_string(&plan.motion).unwrap()
                ))
            }
        }
    }

    pub fn json_line(&self, robot_id: &str, seconds: f64, twin_build_s: f64) -> String {
        let agreed = self.plans - self.disagreements.len();
        serde_json::json!({
            "agreement": robot_id,
            "plans": self.plans,
            "valid": self.valid,
            "agreed": agreed,
            "rate": agreed as f64 / self.plans.max(1) as f64,
            "classes": self.classes,
            "seconds": seconds,
            "twin_build_s": twin_build_s,
        })
        .to_string()
    }
}
