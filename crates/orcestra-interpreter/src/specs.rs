//! Semantics of clauses: each clause becomes a step specification — a command family with
//! its targets, the object to carry, its source and destination — still in words. Elliptic
//! clauses ("then to the black box") inherit the previous clause's verb; pronouns (`it`)
//! refer to the last object mentioned; "pick up X and put it on Y" merges into one
//! relocation.

use orcestra_plan::{Embodiment, Hand, RobotModel, SpatialRelation};

use crate::parse::{Clause, Mention, Phrase, RobotRef, SurfaceRef};
use crate::verbs::{KNOWN_VERBS_HINT, Prep, VerbClass};

/// Command families.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Family {
    /// Move the robot to targets; its body decides the plan kind.
    Motion,
    /// Drive a mobile base to targets.
    Drive,
    /// Raise a humanoid's hand to targets.
    Reach,
    /// Carry an object to a destination.
    Relocate,
    /// Pick an object up (approach, grasp, lift).
    Pick,
}

/// Something to go to or put something on.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum Target {
    /// An object phrase.
    Object(Phrase),
    /// A surface, with the words that named it.
    Surface(SurfaceRef, String),
    /// A placement relative to an object phrase (`left of the cup`, `10 cm from the box`),
    /// with the clear gap when one was said, m.
    Relation(SpatialRelation, Phrase, Option<f64>),
}

/// One step of the command, in words.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Spec {
    /// Its family.
    pub family: Family,
    /// Whether it asks for contact (`push`, `touch`).
    pub contact: bool,
    /// The verb it came from (inherited for elliptic clauses).
    pub verb: String,
    /// Targets (motion, drive, reach).
    pub targets: Vec<Target>,
    /// Object to carry or pick.
    pub object: Option<Phrase>,
    /// Destination of a relocation.
    pub dest: Option<Target>,
    /// Where the object is (`from table a`).
    pub source: Option<(SurfaceRef, String)>,
    /// Whether the object is inherited (a pronoun or an elliptic clause).
    object_is_pronoun: bool,
    /// Whether the object is the one a robot holds: `it` with nothing mentioned before
    /// (`put it down on table b`); `object` is then `None`.
    pub held: bool,
}

/// The whole command, in words.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Command {
    /// Steps in order.
    pub specs: Vec<Spec>,
    /// Robot phrases anywhere in the command.
    pub robots: Vec<(RobotRef, String)>,
    /// The hand, when one is named (`Some(None)`: "hand" without a side).
    pub hand: Option<Option<Hand>>,
}

impl Command {
    /// The embodiment the verbs ask for (`None`: any, decided by the robot).
    pub(crate) fn need(&self) -> Result<Option<Embodiment>, String> {
        let mut need: Option<Embodiment> = None;
        if self.hand.is_some() {
            need = Some(Embodiment::Humanoid);
        }
        for s in &self.specs {
            let e = match s.family {
                Family::Motion => continue,
                Family::Drive => Embodiment::MobileBase,
                Family::Reach => Embodiment::Humanoid,
                Family::Relocate | Family::Pick => Embodiment::Manipulator,
            };
            match need {
                Some(n) if n != e => {
                    return Err(format!(
                        "the command asks for {} and {}; send one command per robot",
                        crate::robots::with_article(crate::robots::embodiment_name(n)),
                        crate::robots::with_article(crate::robots::embodiment_name(e))
                    ));
                }
                _ => need = Some(e),
            }
        }
        Ok(need)
    }
}

fn is_humanoid_ref(r: &RobotRef) -> bool {
    matches!(
        r,
        RobotRef::Kind(Embodiment::Humanoid, _) | RobotRef::Model(RobotModel::G1)
    )
}

/// Reads the clauses of a command into step specifications.
pub(crate) fn command(clauses: &[Clause]) -> Result<Command, String> {
    let mut specs: Vec<Spec> = Vec::new();
    let mut robots: Vec<(RobotRef, String)> = Vec::new();
    let mut hand: Option<Option<Hand>> = None;
    let mut last_object: Option<Phrase> = None;
    let mut untargeted: Vec<(usize, String)> = Vec::new();
    for clause in clauses {
        if !clause.numbers.is_empty() {
            return Err(format!(
                "numbers ('{}') are not understood by the offline interpreter; name an object or a table instead",
                clause.numbers.join("', '")
            ));
        }
        let mut pronoun = false;
        let mut resolve_pronoun = |m: &Mention| -> Result<Option<Target>, String> {
            match m {
                Mention::Object(p) => Ok(Some(Target::Object(p.clone()))),
                Mention::Surface { surface, text } => {
                    Ok(Some(Target::Surface(surface.clone(), text.clone())))
                }
                Mention::Pronoun(w) => match &last_object {
                    Some(p) => {
                        pronoun = true;
                        Ok(Some(Target::Object(p.clone())))
                    }
                    None => Err(format!(
                        "'{w}' does not refer to an object mentioned before"
                    )),
                },
                _ => Ok(None),
            }
        };
        // Robots and hands in subject, head and `with` phrases.
        let actor_mentions = clause.subject.iter().chain(clause.head.iter()).chain(
            clause
                .args
                .iter()
                .filter(|(p, _)| matches!(p, Prep::With | Prep::By))
                .flat_map(|(_, m)| m.iter()),
        );
        for m in actor_mentions {
            match m {
                Mention::Robot { robot, text } => {
                    robots.push((robot.clone(), text.clone()));
                }
                Mention::Hand(h) => match (hand, h) {
                    (Some(Some(a)), Some(b)) if a != *b => {
                        return Err(
                            "the command names both hands; one plan moves one hand".to_owned()
                        );
                    }
                    (Some(Some(_)), None) => {}
                    _ => hand = Some(*h),
                },
                _ => {}
            }
        }
        let mut head_things = Vec::new();
        let mut held_pronoun: Option<String> = None;
        for m in &clause.head {
            if let Mention::Pronoun(w) = m
                && last_object.is_none()
            {
                held_pronoun = Some(w.clone());
                continue;
            }
            if let Some(t) = resolve_pronoun(m)? {
                head_things.push(t);
            }
        }
        let mut to = Vec::new();
        let mut on = Vec::new();
        let mut from = None;
        let mut related = Vec::new();
        for (prep, ms) in &clause.args {
            for m in ms {
                if let Mention::Robot { text, .. } = m
                    && !matches!(prep, Prep::With | Prep::By)
                {
                    return Err(format!(
                        "moving to or from a robot ('{text}') is not supported; name an object or a table"
                    ));
                }
                match prep {
                    Prep::To => to.extend(resolve_pronoun(m)?),
                    Prep::On => on.extend(resolve_pronoun(m)?),
                    Prep::Rel(r) => {
                        // For motion a relation is a plain target; for a relocation it is
                        // the destination.
                        let t = resolve_pronoun(m)?;
                        if let Some(Target::Object(p)) = &t {
                            related.push(Target::Relation(*r, p.clone(), clause.gap_m));
                        }
                        to.extend(t);
                    }
                    Prep::By => {
                        if let Mention::Object(p) = m {
                            let r = SpatialRelation::NextTo;
                            related.push(Target::Relation(r, p.clone(), clause.gap_m));
                            to.push(Target::Object(p.clone()));
                        }
                    }
                    Prep::From => match m {
                        Mention::Surface { surface, text } => {
                            from = Some((surface.clone(), text.clone()))
                        }
                        Mention::Object(p) => {
                            return Err(format!(
                                "'from {}': say which table the object comes from (e.g. 'from table a')",
                                p.text
                            ));
                        }
                        _ => {}
                    },
                    Prep::With => {
                        if let Mention::Object(p) = m {
                            return Err(format!(
                                "'with {}': robots cannot use objects as tools here; say 'with the gripper' or 'with the left hand'",
                                p.text
                            ));
                        }
                    }
                }
            }
        }
        let head_object = head_things.iter().find_map(|t| match t {
            Target::Object(p) => Some(p.clone()),
            _ => None,
        });
        let head_surface = head_things.iter().find_map(|t| match t {
            Target::Surface(_, text) => Some(text.clone()),
            _ => None,
        });
        let mut destination = related
            .first()
            .cloned()
            .or_else(|| on.first().cloned())
            .or_else(|| to.first().cloned());
        let motion_targets = |to: &Vec<Target>, on: &Vec<Target>, head: &Vec<Target>| {
            let t: Vec<Target> = to.iter().chain(on.iter()).cloned().collect();
            if t.is_empty() { head.clone() } else { t }
        };
        let (family, contact, verb) = match &clause.verb {
            None => {
                let Some(prev) = specs.last() else {
                    return Err(format!(
                        "no verb found in '{}'; start with one of: {KNOWN_VERBS_HINT}",
                        clause.text
                    ));
                };
                (prev.family, prev.contact, prev.verb.clone())
            }
            Some((v, VerbClass::Impossible)) => {
                return Err(format!(
                    "no robot in the scene can do '{v}'; orcestra moves arm tools to objects, carries objects between tables, drives mobile bases and raises humanoid hands"
                ));
            }
            Some((v, class)) => {
                let family = match class {
                    VerbClass::Drive => Family::Drive,
                    VerbClass::Raise => {
                        if hand.is_some() || robots.iter().any(|(r, _)| is_humanoid_ref(r)) {
                            Family::Reach
                        } else if head_object.is_some() {
                            Family::Pick
                        } else {
                            Family::Reach
                        }
                    }
                    VerbClass::Place => Family::Relocate,
                    VerbClass::Pick if destination.is_some() => Family::Relocate,
                    VerbClass::Pick => Family::Pick,
                    VerbClass::Contact => Family::Motion,
                    VerbClass::Move { head_is_target } => {
                        let head_has_actor = clause
                            .head
                            .iter()
                            .any(|m| matches!(m, Mention::Robot { .. } | Mention::Hand(_)));
                        let head_thing = head_object.is_some()
                            || head_surface.is_some()
                            || held_pronoun.is_some();
                        if head_thing && !head_has_actor && !head_is_target {
                            Family::Relocate
                        } else {
                            Family::Motion
                        }
                    }
                    VerbClass::Impossible => Family::Motion,
                };
                (family, *class == VerbClass::Contact, v.clone())
            }
        };
        let elliptic = clause.verb.is_none();
        let mut spec = Spec {
            family,
            contact,
            verb,
            targets: Vec::new(),
            object: None,
            dest: None,
            source: from,
            object_is_pronoun: pronoun,
            held: false,
        };
        if let Some(w) = &held_pronoun
            && (family != Family::Relocate || head_object.is_some())
        {
            return Err(format!(
                "'{w}' does not refer to an object mentioned before"
            ));
        }
        match family {
            Family::Motion | Family::Drive | Family::Reach => {
                spec.targets = if contact && !head_things.is_empty() && !elliptic {
                    head_things.clone()
                } else {
                    motion_targets(&to, &on, &head_things)
                };
                if spec.targets.is_empty() {
                    // "move the ur3 and the kuka to the hammer": the next clause may say
                    // where to; checked after the loop.
                    untargeted.push((specs.len(), clause.text.clone()));
                }
                last_object = spec
                    .targets
                    .iter()
                    .rev()
                    .find_map(|t| match t {
                        Target::Object(p) => Some(p.clone()),
                        _ => None,
                    })
                    .or(last_object);
            }
            Family::Relocate | Family::Pick => {
                if elliptic && held_pronoun.is_none() {
                    let prev = specs.last();
                    if destination.is_none() {
                        destination = prev.and_then(|p| p.dest.clone());
                    }
                    if head_object.is_none() {
                        spec.object = prev.and_then(|p| p.object.clone());
                        spec.object_is_pronoun = true;
                    }
                }
                spec.object = head_object.clone().or(spec.object);
                if held_pronoun.is_some() && spec.object.is_none() {
                    // "put it down on table b": the object a robot holds.
                    spec.held = true;
                    spec.dest = destination;
                    specs.push(spec);
                    continue;
                }
                let Some(object) = spec.object.clone() else {
                    if let Some(text) = head_surface {
                        return Err(format!(
                            "'{text}' cannot be moved; tables stay where they are"
                        ));
                    }
                    return Err(format!(
                        "'{}': which object? e.g. 'put the red ball on table b'",
                        clause.text
                    ));
                };
                if family == Family::Relocate {
                    spec.dest = destination;
                }
                last_object = Some(object);
            }
        }
        // "pick up X and put it on Y": one relocation.
        if spec.family == Family::Relocate
            && spec.object_is_pronoun
            && let Some(prev) = specs.last()
            && prev.family == Family::Pick
            && prev.object == spec.object
        {
            if spec.source.is_none() {
                spec.source = prev.source.clone();
            }
            specs.pop();
        }
        specs.push(spec);
    }
    // A motion clause without a target only names its robot when another clause follows.
    for (k, text) in untargeted.iter().rev() {
        if *k + 1 >= specs.len() {
            return Err(format!(
                "'{text}': no target found; say where to, e.g. 'move the gripper to the orange cube'"
            ));
        }
        specs.remove(*k);
    }
    // "put the cube and the ball on table b": the first borrows the next one's destination.
    for k in (0..specs.len()).rev() {
        if specs[k].family == Family::Relocate && specs[k].dest.is_none() {
            let next = specs
                .get(k + 1)
                .filter(|n| n.family == Family::Relocate)
                .and_then(|n| n.dest.clone());
            match next {
                Some(d) => specs[k].dest = Some(d),
                None => {
                    let what = specs[k].object.as_ref().map_or("it", |p| p.text.as_str());
                    return Err(format!(
                        "where should the {what} go? name a table or say 'the other table'"
                    ));
                }
            }
        }
    }
    if specs.is_empty() {
        return Err(format!(
            "no verb found; start with one of: {KNOWN_VERBS_HINT}"
        ));
    }
    Ok(Command {
        specs,
        robots,
        hand,
    })
}
