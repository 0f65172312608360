//! Command families → plan: resolves the words of each step against the scene for the
//! chosen robot and writes the waypoints, groundings and diagnostics of `R`.
//!
//! Waypoints, per family (offsets are world-frame, added to the grounded point):
//!
//! * **move to** (arm): one waypoint per target, the target's grounding (its grasp point)
//!   with [`APPROACH_OFFSET`] (hover 5 cm above). With contact (`touch`, `push`): approach,
//!   then the grasp point itself.
//! * **pick up** (arm): [`PRE_GRASP_OFFSET`] above the grasp point, the grasp point,
//!   [`LIFT_OFFSET`] above it.
//! * **relocate** (arm): pick up as above, then a metric point [`LIFT_OFFSET`] above the
//!   place point, then the place point. The place point stands over a free spot of the
//!   destination table (see [`crate::geometry`]: the free spot nearest the arm's base that
//!   it comfortably reaches) at the height where the object's bottom clears the table top by
//!   [`PLACE_CLEARANCE`] while the TCP holds it at its grasp point. Onto an object: over the
//!   object's centre, on its top.
//! * **drive to** (mobile base): a metric floor point on the line from the base (or the
//!   previous goal) to the target, stopping the robot's half length plus
//!   [`DRIVE_STAND_OFF`] before the target's footprint; the target still gets a grounding,
//!   for display.
//! * **reach** (humanoid): the target's grounding with [`REACH_OFFSET`].
//! * a table as a target: a metric point [`SURFACE_HOVER`] above its free spot nearest the
//!   robot.
//!
//! Waypoints name a grounding (`g1`, `g2`, … in order of first mention, one per object) when
//! the object projects into the camera view; otherwise they name the object by label and it
//! gets no grounding (validation grounds labelled objects from the scene).

mod gripper;
mod placement;

use nalgebra::Point3;
use orcestra_plan::{
    Embodiment, Grounding, Hand, Intent, IntentAction, PlanKind, PlanProposal, ProposedWaypoint,
    Scene, SpatialRelation, ToolModel, WaypointTarget,
};

pub use gripper::MAX_RELATION_GAP_M;
use gripper::{Relocated, relation_words};

use crate::geometry::{self, Footprint, Obstacle, Support};
use crate::objects::Scope;
use crate::parse::{Phrase, RobotRef, SurfaceRef};
use crate::references::{Registry, object_scope, surfaces_list, target_points};
use crate::robots::{self, Body, planar_distance};
use crate::specs::{Command, Family, Spec, Target};
use tracing::debug;

/// Hover offset above a grasp point for "move to", m.
pub const APPROACH_OFFSET: [f64; 3] = [0.0, 0.0, 0.05];
/// Offset above the grasp point before grasping, m.
pub const PRE_GRASP_OFFSET: [f64; 3] = [0.0, 0.0, 0.10];
/// Offset above the grasp point after grasping (and above the place point before placing), m.
pub const LIFT_OFFSET: [f64; 3] = [0.0, 0.0, 0.15];
/// Gap between a placed object's bottom and the table top at release, m.
pub const PLACE_CLEARANCE: f64 = 0.01;
/// Offset of the palm above the grasp point for a humanoid hand, m (the G1 hand has no
/// gripper; its geometry reaches 13 cm past the palm point, so the palm hovers 15 cm above).
pub const REACH_OFFSET: [f64; 3] = [0.0, 0.0, 0.15];
/// Gap a driving base keeps to its target, beyond its own half length, m.
pub const DRIVE_STAND_OFF: f64 = 0.15;
/// Height above a table top for a table target, m.
pub const SURFACE_HOVER: f64 = 0.10;
/// What the builder hands back to `lib.rs`.
pub(crate) struct Built {
    pub intent: Intent,
    pub groundings: Vec<Grounding>,
    pub plan: PlanProposal,
    pub notes: Vec<String>,
    pub references: Vec<crate::Reference>,
}

struct Builder<'a> {
    scene: &'a Scene,
    body: Body,
    priors: Vec<f64>,
    reg: Registry,
    waypoints: Vec<ProposedWaypoint>,
    notes: Vec<String>,
    /// Step phrases for the summary, and whether each is a motion step.
    steps: Vec<(String, bool)>,
    moved: Vec<usize>,
    /// Objects this plan already carried: where their grasp point is now, and on which table.
    carried_to: Vec<(usize, [f64; 3], Option<usize>)>,
    placed: Vec<Obstacle>,
    cursor: [f64; 2],
    /// The robot's tool (scene `tool`): with one, relocations grasp and release.
    tool: Option<ToolModel>,
    /// Whether the frame of spatial relations has been noted.
    frame_noted: bool,
}

/// Ranking of a candidate placement: not reachable, not free, distance to the base, table
/// index (smaller is better).
type SpotRank = (u8, u8, f64, usize);

fn r4(x: f64) -> f64 {
    (x * 1e4).round() / 1e4
}

fn metric(p: [f64; 3]) -> ProposedWaypoint {
    ProposedWaypoint {
        gripper: None,
        target: WaypointTarget::Metric([r4(p[0]), r4(p[1]), r4(p[2])]),
        offset: None,
    }
}

impl Builder<'_> {
    /// Resolves an object phrase for the robot and registers its reference.
    fn reference(&mut self, phrase: &Phrase, scope: &Scope) -> Result<usize, String> {
        self.reference_with(phrase, scope, None)
    }

    /// As [`Builder::reference`], with the prior of the objects on one surface set to 0
    /// (`put the cube on table b` means a cube that is not already there).
    fn reference_with(
        &mut self,
        phrase: &Phrase,
        scope: &Scope,
        not_on: Option<usize>,
    ) -> Result<usize, String> {
        let mut priors = self.priors.clone();
        if let Some(d) = not_on {
            for (i, o) in self.scene.objects.iter().enumerate() {
                if geometry::support(self.scene, o) == Support::Surface(d) {
                    priors[i] = 0.0;
                }
            }
        }
        let robot = self.body.id.clone();
        self.reg
            .resolve(self.scene, &robot, phrase, scope, &priors, &mut self.notes)
    }

    /// A waypoint at an object's grasp point plus `offset`: its grounding while it stands
    /// where the scene says, a metric point once this plan has carried it elsewhere.
    fn at(&mut self, object: usize, offset: Option<[f64; 3]>) {
        if let Some((_, p, _)) = self.carried_to.iter().rev().find(|c| c.0 == object) {
            let d = offset.unwrap_or([0.0; 3]);
            let p = [p[0] + d[0], p[1] + d[1], p[2] + d[2]];
            self.waypoints.push(metric(p));
            return;
        }
        let target = self.reg.target_of(self.scene, object);
        self.waypoints.push(ProposedWaypoint {
            gripper: None,
            target,
            offset,
        });
    }

    /// The surface a phrase means, for a robot going there.
    fn surface(&self, surface: &SurfaceRef, text: &str) -> Result<usize, String> {
        match surface {
            SurfaceRef::Placed(i) => Ok(*i),
            SurfaceRef::Any => (0..self.scene.surfaces.len())
                .min_by(|&a, &b| {
                    let d = |i: usize| {
                        let c = self.scene.surfaces[i].centre;
                        planar_distance(&self.body.base, &Point3::new(c[0], c[1], 0.0))
                    };
                    d(a).total_cmp(&d(b)).then(a.cmp(&b))
                })
                .ok_or_else(|| "the scene has no tables".to_owned()),
            SurfaceRef::Floor => Err(format!(
                "'{text}' is not a target; name an object or a table ({})",
                surfaces_list(self.scene)
            )),
            SurfaceRef::Unknown => Err(format!(
                "no table named '{text}'; surfaces: {}",
                surfaces_list(self.scene)
            )),
            SurfaceRef::Other | SurfaceRef::Unspecified => Err(format!(
                "'{text}': which table? name one: {}",
                surfaces_list(self.scene)
            )),
        }
    }

    fn spot(&self, surface: usize, radius: f64, z: f64, carried: Option<usize>) -> geometry::Spot {
        let s = &self.scene.surfaces[surface];
        let mut exclude = self.moved.clone();
        exclude.extend(carried);
        let mut obstacles = geometry::obstacles(self.scene, s, &exclude);
        obstacles.extend(self.placed.iter().copied());
        geometry::place_spot(s, &self.body, radius, z, &obstacles)
    }

    fn spot_note(&mut self, spot: &geometry::Spot, surface: usize, z: f64) {
        let s = &self.scene.surfaces[surface];
        let quality = match (spot.free, spot.reachable) {
            (true, true) => "free, within comfortable reach",
            (true, false) => "free, but outside comfortable reach",
            (false, _) => "no free spot: the table centre",
        };
        self.notes.push(format!(
            "place point on {}: [{:.3}, {:.3}, {:.3}] ({quality})",
            s.id, spot.xy[0], spot.xy[1], z
        ));
    }

    fn visit(&mut self, t: &Target, contact: bool) -> Result<String, String> {
        let e = self.body.embodiment;
        match t {
            Target::Object(p) | Target::Relation(_, p, _) => {
                let o = self.reference(p, &Scope::all(self.scene))?;
                let label = self.scene.objects[o].label.clone();
                match e {
                    Embodiment::Manipulator | Embodiment::Humanoid => {
                        let hover = if e == Embodiment::Manipulator {
                            APPROACH_OFFSET
                        } else {
                            REACH_OFFSET
                        };
                        self.at(o, Some(hover));
                        if contact {
                            self.at(o, None);
                        }
                    }
                    Embodiment::MobileBase => {
                        let stand =
                            self.body.half_length + if contact { 0.0 } else { DRIVE_STAND_OFF };
                        let fp = Footprint::of_object(&self.scene.objects[o]);
                        let goal = self.drive_goal(&fp, stand, &label);
                        // The goal is given relative to the object (its grasp point plus an
                        // offset down to the floor and back towards the base), so it stays a
                        // grounded reference that validation can check.
                        let grasp = self.scene.objects[o].world_grasp_point();
                        let floor = self.scene.floor.height;
                        self.at(
                            o,
                            Some([
                                r4(goal[0] - grasp.x),
                                r4(goal[1] - grasp.y),
                                r4(floor - grasp.z),
                            ]),
                        );
                    }
                }
                Ok(label)
            }
            Target::Surface(sref, text) => {
                let i = self.surface(sref, text)?;
                let s = &self.scene.surfaces[i];
                let id = s.id.clone();
                if e == Embodiment::MobileBase {
                    let fp = Footprint::of_surface(s);
                    self.drive_to(&fp, self.body.half_length + DRIVE_STAND_OFF, &id);
                } else {
                    let z = s.height + SURFACE_HOVER;
                    let spot = self.spot(i, 0.05, z, None);
                    self.spot_note(&spot, i, z);
                    self.waypoints.push(metric([spot.xy[0], spot.xy[1], z]));
                    if contact {
                        self.waypoints
                            .push(metric([spot.xy[0], spot.xy[1], s.height]));
                    }
                }
                Ok(id)
            }
        }
    }

    fn drive_to(&mut self, fp: &Footprint, stand: f64, what: &str) {
        let goal = self.drive_goal(fp, stand, what);
        self.waypoints
            .push(metric([goal[0], goal[1], self.scene.floor.height]));
    }

    /// The floor point `stand` short of a footprint on the line from the base; moves the
    /// cursor there and notes it.
    fn drive_goal(&mut self, fp: &Footprint, stand: f64, what: &str) -> [f64; 2] {
        let goal = geometry::stop_point(self.cursor, fp, stand);
        self.notes.push(format!(
            "drive goal [{:.3}, {:.3}] on the floor, {stand:.3} m short of {what}",
            goal[0], goal[1]
        ));
        self.cursor = goal;
        goal
    }

    fn pick(&mut self, o: usize) {
        self.at(o, Some(PRE_GRASP_OFFSET));
        self.at(o, None);
        self.at(o, Some(LIFT_OFFSET));
    }

    /// Carries an object to a destination: with a gripper, grasp and release waypoints
    /// (the pipeline plans approach, lift and placement); without one, the tool's path over
    /// the object and over the place point. `phrase` is `None` for the object the robot
    /// holds (`put it down on table b`).
    fn relocate(&mut self, spec: &Spec, phrase: Option<&Phrase>) -> Result<Relocated, String> {
        let (o, held) = match phrase {
            Some(p) => self.carried_object(spec, p)?,
            None => (self.held_object()?, true),
        };
        let c = self.carry_facts(spec, o);
        if held && self.tool.is_none() {
            return Err(format!(
                "{} has no gripper (scene `tool`): it cannot hold or put down the {}",
                self.body.id, c.label
            ));
        }
        if let Some(tool) = self.tool {
            return self.relocate_with_tool(tool, spec, &c, held);
        }
        let label = c.label.clone();
        let from = c.source.map_or_else(String::new, |s| {
            format!(" from {}", self.scene.surfaces[s].id)
        });
        let (xy, z, to, on) = match spec.dest.as_ref() {
            None => return Err(format!("where should the {label} go?")),
            Some(Target::Relation(r, _, gap))
                if !matches!(r, SpatialRelation::On | SpatialRelation::NextTo) || gap.is_some() =>
            {
                return Err(format!(
                    "placing {} another object needs a gripper: {} has no gripper (scene `tool`); say 'on' or 'next to' an object, or name a table",
                    relation_words(*r, *gap),
                    self.body.id
                ));
            }
            Some(Target::Object(p) | Target::Relation(_, p, _)) => {
                let mut scope = Scope::all(self.scene);
                scope.allowed[o] = false;
                let d = self.reference(p, &scope)?;
                let dest = &self.scene.objects[d];
                let c3 = geometry::centre(dest);
                let z = geometry::aabb(dest).1.z + c.height + PLACE_CLEARANCE;
                ([c3.x, c3.y], z, format!("onto {}", dest.label), None)
            }
            Some(Target::Surface(sref, text)) => {
                let (xy, z, d) = self.best_table(sref, text, &c)?;
                (xy, z, format!("to {}", self.scene.surfaces[d].id), Some(d))
            }
        };
        self.pick(o);
        self.waypoints
            .push(metric([xy[0], xy[1], z + LIFT_OFFSET[2]]));
        self.waypoints.push(metric([xy[0], xy[1], z]));
        self.moved.push(o);
        self.carried_to.push((o, [xy[0], xy[1], z], on));
        self.placed.push((xy, c.radius));
        Ok(Relocated {
            step: format!("carry {label}{from} {to}"),
            placed_only: false,
        })
    }
}

/// The robot phrases of a command, plus the robot that holds the object a place step puts
/// down (`put it down on table b`: the robot whose `holding` it is).
fn robot_refs(scene: &Scene, cmd: &Command) -> Result<Vec<(RobotRef, String)>, String> {
    let mut refs = cmd.robots.clone();
    let named = refs
        .iter()
        .any(|(r, _)| matches!(r, RobotRef::Placed(_) | RobotRef::Model(_)));
    for spec in cmd.specs.iter().filter(|s| s.family == Family::Relocate) {
        if let Some(r) = gripper::holder_for(scene, spec, named)?
            && !refs.iter().any(|(x, _)| *x == RobotRef::Placed(r))
        {
            let robot = &scene.robots[r];
            let text = format!(
                "{}, which holds the {}",
                robot.id,
                robot.holding.as_deref().unwrap_or("object")
            );
            refs.push((RobotRef::Placed(r), text));
        }
    }
    Ok(refs)
}

/// Builds `I`, `{g_j}` and `P_AI` for a command.
pub(crate) fn build(scene: &Scene, cmd: &Command) -> Result<Built, String> {
    let need = cmd.need()?;
    let points = target_points(scene, cmd)?;
    let refs = robot_refs(scene, cmd)?;
    let grips = cmd
        .specs
        .iter()
        .any(|s| matches!(s.family, Family::Relocate | Family::Pick));
    let (body, why) = robots::choose(scene, &refs, need, &points, grips)?;
    let embodiment = body.embodiment;
    let robot = &scene.robots[body.index];
    let mut b = Builder {
        scene,
        priors: scene.objects.iter().map(|o| body.prior(scene, o)).collect(),
        cursor: [body.base.x, body.base.y],
        body,
        reg: Registry::default(),
        waypoints: Vec::new(),
        notes: Vec::new(),
        steps: Vec::new(),
        moved: Vec::new(),
        carried_to: Vec::new(),
        placed: Vec::new(),
        tool: robot.tool.filter(|_| embodiment == Embodiment::Manipulator),
        frame_noted: false,
    };
    debug!(robot = %robot.id, %why, "target robot");
    b.notes.push(format!(
        "robot: {} ({}, {}), {why}",
        robot.id,
        robot.model,
        robots::embodiment_name(embodiment)
    ));
    let (mut relocated, mut picked, mut placed) = (false, false, false);
    for spec in &cmd.specs {
        match spec.family {
            Family::Motion | Family::Drive | Family::Reach => {
                let mut names = Vec::new();
                for t in &spec.targets {
                    names.push(b.visit(t, spec.contact)?);
                }
                b.steps.push((names.join(", then "), true));
            }
            Family::Pick => {
                let Some(p) = &spec.object else { continue };
                let o = b.reference(p, &object_scope(scene, spec, p)?)?;
                if let Some(tool) = b.tool {
                    b.pick_with_tool(tool, o);
                    picked = true;
                } else {
                    b.pick(o);
                }
                b.steps
                    .push((format!("pick up {}", scene.objects[o].label), false));
            }
            Family::Relocate => {
                let r = b.relocate(spec, spec.object.as_ref())?;
                b.steps.push((r.step, false));
                if r.placed_only {
                    placed = true;
                } else {
                    relocated = true;
                }
            }
        }
    }
    let grasping = cmd
        .specs
        .iter()
        .any(|s| matches!(s.family, Family::Relocate | Family::Pick));
    if grasping && b.tool.is_none() && embodiment == Embodiment::Manipulator {
        b.notes.push(format!(
            "{} has no gripper (scene `tool`): the tool goes over the object and over the destination; the object stays where it is",
            robot.id
        ));
    }
    let hand = (embodiment == Embodiment::Humanoid).then(|| {
        cmd.hand.flatten().unwrap_or_else(|| {
            let first = b
                .reg
                .first_object()
                .map(|o| scene.objects[o].world_grasp_point());
            let local = first.map(|p| robot.world_from_base.inverse() * p);
            let hand = match local {
                Some(l) if l.y > 0.02 => Hand::Left,
                _ => Hand::Right,
            };
            b.notes.push(format!(
                "hand: {} (the side the target is on; right when straight ahead)",
                if hand == Hand::Left { "left" } else { "right" }
            ));
            hand
        })
    });
    let contact = cmd.specs.iter().any(|s| s.contact);
    if contact {
        let verbs: Vec<&str> = cmd
            .specs
            .iter()
            .filter(|s| s.contact)
            .map(|s| s.verb.as_str())
            .collect();
        b.notes.push(format!(
            "contact requested ('{}'): contact_allowed is true, which validation rejects",
            verbs.join("', '")
        ));
    }
    let (kind, action, doing) = match embodiment {
        Embodiment::Manipulator => (
            PlanKind::ArmTcpPath,
            match (relocated || (picked && placed), picked, placed) {
                (true, _, _) => IntentAction::Relocate,
                (false, true, _) => IntentAction::Pick,
                (false, _, true) => IntentAction::Place,
                _ => IntentAction::MoveTo,
            },
            "move the tool to ".to_owned(),
        ),
        Embodiment::MobileBase => (
            PlanKind::BaseRoute,
            IntentAction::DriveTo,
            "drive to ".to_owned(),
        ),
        Embodiment::Humanoid => (
            PlanKind::HumanoidReach,
            IntentAction::Reach,
            format!(
                "raise the {} hand to ",
                if hand == Some(Hand::Left) {
                    "left"
                } else {
                    "right"
                }
            ),
        ),
    };
    // Consecutive motion steps read as one: "move the tool to a, then b".
    let mut steps: Vec<String> = Vec::new();
    let mut in_motion = false;
    for (s, motion) in &b.steps {
        match (motion, in_motion) {
            (true, true) => steps.push(s.clone()),
            (true, false) => steps.push(format!("{doing}{s}")),
            (false, _) => steps.push(s.clone()),
        }
        in_motion = *motion;
    }
    let summary = format!("{}: {}", robot.id, steps.join(", then "));
    let references = b.reg.references(scene);
    Ok(Built {
        references,
        intent: Intent { action, summary },
        groundings: b.reg.groundings,
        plan: PlanProposal {
            kind,
            target_robot: robot.id.clone(),
            hand,
            waypoints: b.waypoints,
            contact_allowed: contact,
        },
        notes: b.notes,
    })
}
