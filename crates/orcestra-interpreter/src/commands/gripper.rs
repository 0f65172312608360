//! Gripper actions: a robot with a tool (scene `tool`) picks, places and relocates with
//! `grasp`/`release` waypoints and says *where* in `R` (a table, or a spatial relation to a
//! reference object); the pipeline plans the grasp pose, approach, lift and placement.
//!
//! * relocate: `[{object, grasp}, {destination, release}]`, no offsets;
//! * pick up: `[{object, grasp}]`;
//! * place (the robot `holding` an object): `[{destination, release}]`.
//!
//! Destinations: [`WaypointTarget::Surface`] for a table (the table the tool-less path would
//! choose), [`WaypointTarget::Relation`] with the reference object's label for `on`/`in`/
//! `into` an object, `left of`, `right of`, `in front of`, `behind`, `next to`/`beside`/`by`
//! and `N cm from` (next to, with the clear gap). The reference also gets a grounding when
//! it is in view.

use orcestra_plan::{
    GripperAction, ProposedWaypoint, RelationTarget, Scene, SpatialRelation, ToolModel,
    WaypointTarget,
};

use super::Builder;
use crate::objects::{self, Scope};
use crate::parse::{Phrase, SurfaceRef};
use crate::references::object_scope;
use crate::specs::{Spec, Target};

/// The largest clear gap a relation may ask for, m ("10 cm from the box").
pub const MAX_RELATION_GAP_M: f64 = 1.0;

/// Where an object stands now and how it is carried.
pub(super) struct Carry {
    /// Index into `scene.objects`.
    pub object: usize,
    /// Its label.
    pub label: String,
    /// The table it stands on now, if any.
    pub source: Option<usize>,
    /// TCP height above the object's bottom while carried, m.
    pub height: f64,
    /// Planar radius, m.
    pub radius: f64,
}

/// A relocation step: its summary phrase and whether it only released a held object.
pub(super) struct Relocated {
    /// `carry orange cube from table_a to table_b`.
    pub step: String,
    /// Whether it was a place of the held object (no grasp).
    pub placed_only: bool,
}

/// How a relation reads in messages (`left of`, `10 cm from`).
pub(super) fn relation_words(r: SpatialRelation, gap: Option<f64>) -> String {
    let words = match r {
        SpatialRelation::On => "on",
        SpatialRelation::LeftOf => "left of",
        SpatialRelation::RightOf => "right of",
        SpatialRelation::InFrontOf => "in front of",
        SpatialRelation::Behind => "behind",
        SpatialRelation::NextTo => "next to",
    };
    match (r, gap) {
        (SpatialRelation::NextTo, Some(g)) => format!("{} cm from", fmt_cm(g)),
        (SpatialRelation::On, _) | (_, None) => words.to_owned(),
        (_, Some(g)) => format!("{} cm {words}", fmt_cm(g)),
    }
}

fn fmt_cm(gap_m: f64) -> String {
    let cm = (gap_m * 1000.0).round() / 10.0;
    format!("{cm}")
}

/// Robots that hold an object: `(robot index, object index)` for each `holding` that names
/// a scene object.
pub(super) fn holders(scene: &Scene) -> Vec<(usize, usize)> {
    scene
        .robots
        .iter()
        .enumerate()
        .filter_map(|(r, robot)| {
            let label = robot.holding.as_ref()?;
            let o = scene.objects.iter().position(|o| &o.label == label)?;
            Some((r, o))
        })
        .collect()
}

/// The robot to choose for a command that places what a robot holds, or why not.
pub(super) fn holder_for(scene: &Scene, spec: &Spec, named: bool) -> Result<Option<usize>, String> {
    let holding = holders(scene);
    if spec.held {
        return match holding.as_slice() {
            [] => Err(
                "nothing is held: no robot holds an object (scene `holding`); say which object to put where, e.g. 'put the orange cube on table b'"
                    .to_owned(),
            ),
            [(r, _)] => Ok(Some(*r)),
            _ if named => Ok(None),
            many => Err(format!(
                "several robots hold an object ({}); say which robot",
                many.iter()
                    .map(|(r, o)| format!("{} holds {}", scene.robots[*r].id, scene.objects[*o].label))
                    .collect::<Vec<_>>()
                    .join(", ")
            )),
        };
    }
    let Some(phrase) = &spec.object else {
        return Ok(None);
    };
    if named {
        return Ok(None);
    }
    let candidates = objects::candidates(scene, phrase, &Scope::all(scene)).unwrap_or_default();
    let matching: Vec<usize> = holding
        .iter()
        .filter(|(_, o)| candidates.contains(o))
        .map(|(r, _)| *r)
        .collect();
    Ok(match matching.as_slice() {
        [r] => Some(*r),
        _ => None,
    })
}

impl Builder<'_> {
    /// The object this robot holds (scene `holding`), or why there is none.
    pub(super) fn held_object(&self) -> Result<usize, String> {
        let robot = &self.scene.robots[self.body.index];
        let Some(label) = &robot.holding else {
            return Err(format!(
                "nothing is held: {} holds no object (scene `holding`); say which object to put where",
                robot.id
            ));
        };
        self.scene
            .objects
            .iter()
            .position(|o| &o.label == label)
            .ok_or_else(|| {
                format!(
                    "{} holds '{label}', which is not an object of the scene",
                    robot.id
                )
            })
    }

    /// The object a relocation carries: the held one when the phrase can mean it (`place
    /// the cube on table b` while holding the orange cube), else the phrase's best match.
    /// Returns the object and whether it is held.
    pub(super) fn carried_object(
        &mut self,
        spec: &Spec,
        phrase: &Phrase,
    ) -> Result<(usize, bool), String> {
        if let Ok(h) = self.held_object() {
            let scope = Scope::all(self.scene);
            let candidates = objects::candidates(self.scene, phrase, &scope).unwrap_or_default();
            if candidates.contains(&h) {
                return Ok((h, true));
            }
        }
        let not_on = match spec.dest {
            Some(Target::Surface(SurfaceRef::Placed(d), _)) => Some(d),
            _ => None,
        };
        let scope = object_scope(self.scene, spec, phrase)?;
        Ok((self.reference_with(phrase, &scope, not_on)?, false))
    }

    /// Picks an object up with the gripper: one grasp waypoint.
    pub(super) fn pick_with_tool(&mut self, tool: ToolModel, o: usize) {
        self.notes.push(format!(
            "gripper: {} ({}): grasp {}; the pipeline plans the grasp, approach and lift",
            tool.key(),
            self.body.id,
            self.scene.objects[o].label
        ));
        self.grasp(o);
    }

    /// One grasp waypoint at the object.
    fn grasp(&mut self, o: usize) {
        let target = self.reg.target_of(self.scene, o);
        self.waypoints.push(ProposedWaypoint {
            target,
            offset: None,
            gripper: Some(GripperAction::Grasp {
                object: self.scene.objects[o].label.clone(),
            }),
        });
    }

    /// The frame relations are taken in, noted once: the camera's view when the scene has
    /// one (as the pipeline reads them), else the robot's base frame.
    fn note_relation_frame(&mut self) {
        if self.frame_noted {
            return;
        }
        self.frame_noted = true;
        self.notes.push(if self.scene.camera.is_some() {
            "relations from the operator's view (scene camera)".to_owned()
        } else {
            format!("relations in {}'s base frame (no camera)", self.body.id)
        });
    }

    /// A relation destination: the reference object resolved (and grounded when in view).
    fn relation_destination(
        &mut self,
        relation: SpatialRelation,
        phrase: &Phrase,
        gap: Option<f64>,
        carried: usize,
    ) -> Result<(WaypointTarget, String), String> {
        let distance_m = if relation == SpatialRelation::On {
            None
        } else {
            gap
        };
        if let Some(g) = distance_m
            && !(g > 0.0 && g <= MAX_RELATION_GAP_M)
        {
            return Err(format!(
                "a gap of {g} m is not understood; say between 1 mm and {MAX_RELATION_GAP_M} m"
            ));
        }
        let mut scope = Scope::all(self.scene);
        scope.allowed[carried] = false;
        let d = self.reference(phrase, &scope)?;
        let reference = self.scene.objects[d].label.clone();
        self.note_relation_frame();
        let words = relation_words(relation, distance_m);
        Ok((
            WaypointTarget::Relation(RelationTarget {
                relation,
                reference: reference.clone(),
                distance_m,
            }),
            format!("{words} {reference}"),
        ))
    }

    /// Relocation or place with a gripper.
    pub(super) fn relocate_with_tool(
        &mut self,
        tool: ToolModel,
        spec: &Spec,
        c: &Carry,
        held: bool,
    ) -> Result<Relocated, String> {
        let label = c.label.clone();
        let (target, to) = match spec.dest.as_ref() {
            None => return Err(format!("where should the {label} go?")),
            Some(Target::Surface(sref, text)) => {
                let (_, _, d) = self.best_table(sref, text, c)?;
                let id = self.scene.surfaces[d].id.clone();
                (WaypointTarget::Surface(id.clone()), format!("to {id}"))
            }
            Some(Target::Object(p)) => {
                self.relation_destination(SpatialRelation::On, p, None, c.object)?
            }
            Some(Target::Relation(r, p, gap)) => {
                self.relation_destination(*r, p, *gap, c.object)?
            }
        };
        if !held {
            self.grasp(c.object);
        }
        self.waypoints.push(ProposedWaypoint {
            target,
            offset: None,
            gripper: Some(GripperAction::Release),
        });
        self.notes.push(if held {
            format!(
                "gripper: {} ({}) holds {label}: release it {to}; the pipeline plans the placement",
                tool.key(),
                self.body.id
            )
        } else {
            format!(
                "gripper: {} ({}): grasp {label}, release it {to}; the pipeline plans the grasp, approach, lift and placement",
                tool.key(),
                self.body.id
            )
        });
        let step = if held {
            format!("put {label} down {to}")
        } else {
            let from = c.source.map_or_else(String::new, |s| {
                format!(" from {}", self.scene.surfaces[s].id)
            });
            format!("carry {label}{from} {to}")
        };
        Ok(Relocated {
            step,
            placed_only: held,
        })
    }
}
