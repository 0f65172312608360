//! Robots: rough body facts per model (reach, footprint) and choosing the target robot from
//! what the command names and what it refers to.
//!
//! The body facts only rank robots, objects and placement spots; validation decides
//! feasibility with the real kinematics. They are the robot catalogue's nominal facts
//! (`orcestra_robot_model::catalogue::nominal_body`: vendor data sheets for the built-ins,
//! a default per embodiment for custom URDFs).

use nalgebra::{Point3, Vector3};
use orcestra_plan::{Embodiment, LabelledObject, PlacedRobot, Scene};

use crate::geometry;
use crate::lexicon::SizePref;
use crate::parse::RobotRef;

/// What the interpreter assumes about a placed robot's body.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Body {
    /// Index into `scene.robots`.
    pub index: usize,
    /// The robot's id.
    pub id: String,
    /// Its kind of body.
    pub embodiment: Embodiment,
    /// Base position in the world.
    pub base: Point3<f64>,
    /// Centre of the reach sphere (shoulder), world.
    pub reach_centre: Point3<f64>,
    /// Reach radius, m (0 for a mobile base).
    pub reach: f64,
    /// Radius of the base footprint, m: placement keeps clear of it.
    pub footprint: f64,
    /// Half of the body length along its heading, m: a drive goal stops this far short.
    pub half_length: f64,
}

/// Body facts of a placed robot.
pub(crate) fn body(scene: &Scene, index: usize) -> Option<Body> {
    let r: &PlacedRobot = scene.robots.get(index)?;
    let embodiment = r.model.embodiment();
    let nominal = orcestra_robot_model::nominal_body(&r.model);
    let base = Point3::from(r.world_from_base.translation.vector);
    Some(Body {
        index,
        id: r.id.clone(),
        embodiment,
        base,
        reach_centre: r.world_from_base * Point3::new(0.0, 0.0, nominal.reach_centre_height_m),
        reach: nominal.reach_m,
        footprint: nominal.footprint_radius_m,
        half_length: nominal.half_length_m,
    })
}

impl Body {
    /// `ρ`: distance to a point relative to the reach (manipulators, humanoids), or the floor
    /// distance in metres (mobile bases).
    pub(crate) fn reach_ratio(&self, p: &Point3<f64>) -> f64 {
        match self.embodiment {
            Embodiment::MobileBase => planar_distance(&self.base, p),
            _ => (p - self.reach_centre).norm() / self.reach.max(1e-6),
        }
    }

    /// How far a point lies beyond the reach sphere, m (0 inside; the floor distance for a
    /// mobile base).
    pub(crate) fn beyond_reach(&self, p: &Point3<f64>) -> f64 {
        match self.embodiment {
            Embodiment::MobileBase => planar_distance(&self.base, p),
            _ => ((p - self.reach_centre).norm() - self.reach).max(0.0),
        }
    }

    /// Context prior `p ∈ [0, 1]` of an object for this robot: `1/(1+ρ²)` for arms and
    /// humanoids (near and reachable ranks high); for a mobile base `0.5·[on the floor] +
    /// 0.5/(1+d)` with `d` the floor distance, m.
    pub(crate) fn prior(&self, scene: &Scene, obj: &LabelledObject) -> f64 {
        let p = match self.embodiment {
            Embodiment::MobileBase => {
                let on_floor = matches!(geometry::support(scene, obj), geometry::Support::Floor);
                let d = planar_distance(&self.base, &geometry::centre(obj));
                0.5 * f64::from(u8::from(on_floor)) + 0.5 / (1.0 + d)
            }
            _ => {
                let rho = self.reach_ratio(&obj.world_grasp_point());
                1.0 / (1.0 + rho * rho)
            }
        };
        if p.is_finite() {
            p.clamp(0.0, 1.0)
        } else {
            0.0
        }
    }

    /// Whether a point is inside the comfortable part of the reach sphere.
    pub(crate) fn comfortably_reaches(&self, p: &Point3<f64>) -> bool {
        let radial = planar_distance(&self.base, p);
        (p - self.reach_centre).norm() <= 0.85 * self.reach && radial >= 0.4 * self.reach
    }
}

/// Horizontal distance, m.
pub(crate) fn planar_distance(a: &Point3<f64>, b: &Point3<f64>) -> f64 {
    Vector3::new(b.x - a.x, b.y - a.y, 0.0).norm()
}

/// How an embodiment is called in messages.
pub(crate) fn embodiment_name(e: Embodiment) -> &'static str {
    match e {
        Embodiment::Manipulator => "arm",
        Embodiment::MobileBase => "mobile base",
        Embodiment::Humanoid => "humanoid",
    }
}

/// `an arm`, `a mobile base`.
pub(crate) fn with_article(noun: &str) -> String {
    let vowel = noun.starts_with(['a', 'e', 'i', 'o', 'u']);
    format!("{} {noun}", if vowel { "an" } else { "a" })
}

/// `ur3 (ur3), kr600 (kr600_fortec), ...`
pub(crate) fn placed_list(scene: &Scene) -> String {
    if scene.robots.is_empty() {
        return "none".to_owned();
    }
    scene
        .robots
        .iter()
        .map(|r| format!("{} ({})", r.id, r.model))
        .collect::<Vec<_>>()
        .join(", ")
}

/// How far the worst-placed referenced thing lies beyond a body's reach, m (each thing at
/// its best candidate point).
fn worst_beyond_reach(b: &Body, targets: &[Vec<Point3<f64>>]) -> f64 {
    targets
        .iter()
        .map(|pts| {
            pts.iter()
                .map(|p| b.beyond_reach(p))
                .fold(f64::INFINITY, f64::min)
        })
        .fold(0.0, f64::max)
}

/// Chooses the target robot.
///
/// `refs` are the robot phrases of the command, `need` the embodiment its verbs ask for, and
/// `targets` the candidate points of each referenced thing. Named robots (id or catalogue
/// name) must be placed; kind words (`gripper`, `mobile base`, `big arm`) narrow the choice;
/// among the remaining robots the one whose worst target is nearest (relative to its reach)
/// wins, ties to the first in the scene. With `prefer_tool` (the command grasps or
/// releases), robots that carry a tool (scene `tool`) and reach every referenced thing come
/// first when no robot is named.
/// Returns the robot and a sentence saying why.
pub(crate) fn choose(
    scene: &Scene,
    refs: &[(RobotRef, String)],
    need: Option<Embodiment>,
    targets: &[Vec<Point3<f64>>],
    prefer_tool: bool,
) -> Result<(Body, String), String> {
    let bodies: Vec<Body> = (0..scene.robots.len())
        .filter_map(|i| body(scene, i))
        .collect();
    if bodies.is_empty() {
        return Err("the scene has no placed robots".to_owned());
    }
    let mut set: Vec<usize> = (0..bodies.len()).collect();
    let mut named: Option<String> = None;
    let mut size = SizePref::None;
    let mut kind: Option<(Embodiment, String)> = None;
    for (r, text) in refs {
        let allowed: Vec<usize> = match r {
            RobotRef::Unsupported => {
                return Err(format!(
                    "no robot named '{text}'; placed robots: {}",
                    placed_list(scene)
                ));
            }
            RobotRef::Placed(i) => vec![*i],
            RobotRef::Model(m) => {
                let v: Vec<usize> = (0..bodies.len())
                    .filter(|&i| scene.robots[i].model == *m)
                    .collect();
                if v.is_empty() {
                    return Err(format!(
                        "no robot named '{text}' ({}) is placed; placed robots: {}",
                        m.display_name(),
                        placed_list(scene)
                    ));
                }
                v
            }
            RobotRef::Kind(e, s) => {
                if let Some((k, t)) = &kind
                    && k != e
                {
                    return Err(format!(
                        "the command names {} ('{t}') and {} ('{text}'); one command moves one robot",
                        with_article(embodiment_name(*k)),
                        with_article(embodiment_name(*e))
                    ));
                }
                kind = Some((*e, text.clone()));
                if *s != SizePref::None {
                    size = *s;
                }
                (0..bodies.len())
                    .filter(|&i| bodies[i].embodiment == *e)
                    .collect()
            }
            RobotRef::Any => continue,
        };
        let narrowed: Vec<usize> = set
            .iter()
            .copied()
            .filter(|i| allowed.contains(i))
            .collect();
        if narrowed.is_empty() {
            let msg = match (&named, &kind, r) {
                (_, _, RobotRef::Kind(e, _)) if allowed.is_empty() => format!(
                    "no {} is placed ('{text}'); placed robots: {}",
                    embodiment_name(*e),
                    placed_list(scene)
                ),
                (Some(n), _, RobotRef::Kind(e, _)) => format!(
                    "'{text}' does not fit {n}, which is not {}",
                    with_article(embodiment_name(*e))
                ),
                (Some(n), _, _) => format!(
                    "the command names two robots ('{n}' and '{text}'); one command moves one robot"
                ),
                (None, Some((e, t)), _) => format!(
                    "'{text}' is not {} ('{t}'); one command moves one robot",
                    with_article(embodiment_name(*e))
                ),
                (None, None, _) => format!(
                    "'{text}' does not fit the other robot words of the command; placed robots: {}",
                    placed_list(scene)
                ),
            };
            return Err(msg);
        }
        if matches!(r, RobotRef::Placed(_) | RobotRef::Model(_)) {
            named = Some(text.clone());
        }
        set = narrowed;
    }
    let explicit = named.is_some() || kind.is_some();
    let mut why = match (&named, &kind) {
        (Some(n), _) => format!("named '{n}'"),
        (None, Some((_, t))) => format!("'{t}'"),
        (None, None) => "inferred from the verb".to_owned(),
    };
    if let Some(e) = need {
        let fitting: Vec<usize> = set
            .iter()
            .copied()
            .filter(|&i| bodies[i].embodiment == e)
            .collect();
        if fitting.is_empty() {
            let placed: Vec<&str> = bodies
                .iter()
                .filter(|b| b.embodiment == e)
                .map(|b| b.id.as_str())
                .collect();
            return Err(if explicit && set.len() == 1 {
                format!(
                    "this needs {}, but {} is {}; {}s placed: {}",
                    with_article(embodiment_name(e)),
                    bodies[set[0]].id,
                    with_article(embodiment_name(bodies[set[0]].embodiment)),
                    embodiment_name(e),
                    if placed.is_empty() {
                        "none".to_owned()
                    } else {
                        placed.join(", ")
                    }
                )
            } else {
                format!(
                    "this needs {}, and none is placed; placed robots: {}",
                    with_article(embodiment_name(e)),
                    placed_list(scene)
                )
            });
        }
        set = fitting;
        // Tooled robots that reach every referenced thing (object and destination).
        let tooled: Vec<usize> = set
            .iter()
            .copied()
            .filter(|&i| scene.robots[bodies[i].index].tool.is_some())
            .filter(|&i| worst_beyond_reach(&bodies[i], targets) <= 0.0)
            .collect();
        if prefer_tool && !explicit && !tooled.is_empty() && tooled.len() < set.len() {
            set = tooled;
            why.push_str(", with a gripper");
        }
    } else if !explicit {
        // Plain "move to ...": an arm when there is one.
        let arms: Vec<usize> = set
            .iter()
            .copied()
            .filter(|&i| bodies[i].embodiment == Embodiment::Manipulator)
            .collect();
        if !arms.is_empty() {
            set = arms;
        }
    }
    let pick = match size {
        SizePref::Largest | SizePref::Smallest if set.len() > 1 => {
            let mut best = set[0];
            for &i in &set[1..] {
                let better = match size {
                    SizePref::Largest => bodies[i].reach > bodies[best].reach,
                    _ => bodies[i].reach < bodies[best].reach,
                };
                if better {
                    best = i;
                }
            }
            why.push_str(if size == SizePref::Largest {
                ": the longest reach"
            } else {
                ": the shortest reach"
            });
            best
        }
        _ if set.len() > 1 => {
            // Worst target first by how far it lies beyond the reach (m), then by ρ.
            let cost = |i: usize| {
                let b = &bodies[i];
                targets
                    .iter()
                    .map(|pts| {
                        pts.iter()
                            .map(|p| (b.beyond_reach(p), b.reach_ratio(p)))
                            .fold((f64::INFINITY, f64::INFINITY), |a, c| {
                                if c.0.total_cmp(&a.0).then(c.1.total_cmp(&a.1)).is_lt() {
                                    c
                                } else {
                                    a
                                }
                            })
                    })
                    .fold((0.0, 0.0), |a: (f64, f64), c| (a.0.max(c.0), a.1.max(c.1)))
            };
            let mut best = set[0];
            for &i in &set[1..] {
                let (c, bc) = (cost(i), cost(best));
                if c.0.total_cmp(&bc.0).then(c.1.total_cmp(&bc.1)).is_lt() {
                    best = i;
                }
            }
            why.push_str(": the nearest to the referenced objects");
            best
        }
        _ => set[0],
    };
    Ok((bodies[pick].clone(), why))
}
