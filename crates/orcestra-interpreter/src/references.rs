//! What phrases refer to: the scope an object phrase picks from, the candidate points used
//! to choose the robot, and the registry of resolved references that becomes the groundings
//! `{g_j}` of the response.

use nalgebra::Point3;
use orcestra_plan::{Grounding, ImageCoordinates, Scene, WaypointTarget};

use crate::geometry::{self, Support};
use crate::objects::{self, MatchKind, Scope};
use crate::parse::{Phrase, SurfaceRef};
use crate::specs::{Command, Spec, Target};
use tracing::debug;

/// A reference below this κ without a grounding is refused (validation could not see it).
const UNGROUNDED_KAPPA_LIMIT: f64 = 0.5;

struct Ref {
    object: usize,
    target: WaypointTarget,
    grounding: Option<usize>,
    phrase: String,
    kappa: f64,
    rivals: Vec<usize>,
}

/// The resolved references of a command, in order of first mention.
#[derive(Default)]
pub(crate) struct Registry {
    refs: Vec<Ref>,
    /// The groundings, `g1`, `g2`, … in order of first mention.
    pub groundings: Vec<Grounding>,
}

pub(crate) fn surfaces_list(scene: &Scene) -> String {
    if scene.surfaces.is_empty() {
        return "none".to_owned();
    }
    let ids: Vec<&str> = scene.surfaces.iter().map(|s| s.id.as_str()).collect();
    ids.join(", ")
}

fn phrase_points(
    scene: &Scene,
    phrase: &Phrase,
    scope: &Scope,
) -> Result<Vec<Point3<f64>>, String> {
    Ok(objects::candidates(scene, phrase, scope)?
        .into_iter()
        .map(|i| scene.objects[i].world_grasp_point())
        .collect())
}

pub(crate) fn object_scope(scene: &Scene, spec: &Spec, phrase: &Phrase) -> Result<Scope, String> {
    let mut scope = Scope::all(scene);
    let on = |want: &dyn Fn(Support) -> bool| -> Vec<bool> {
        scene
            .objects
            .iter()
            .map(|o| want(geometry::support(scene, o)))
            .collect()
    };
    match &spec.source {
        Some((SurfaceRef::Placed(s), _)) => {
            scope.allowed = on(&|sup| sup == Support::Surface(*s));
            scope.description = Some(format!("on {}", scene.surfaces[*s].id));
        }
        Some((SurfaceRef::Floor, _)) => {
            scope.allowed = on(&|sup| sup == Support::Floor);
            scope.description = Some("on the floor".to_owned());
        }
        Some((SurfaceRef::Unknown, text)) => {
            return Err(format!(
                "no table named '{text}'; surfaces: {}",
                surfaces_list(scene)
            ));
        }
        _ if objects::is_generic(phrase) => {
            scope.allowed = on(&|sup| matches!(sup, Support::Surface(_)));
            scope.description = Some("on a table".to_owned());
        }
        _ => {}
    }
    Ok(scope)
}

/// Candidate points of everything the command refers to, for choosing the robot.
pub(crate) fn target_points(scene: &Scene, cmd: &Command) -> Result<Vec<Vec<Point3<f64>>>, String> {
    let mut out = Vec::new();
    let surface_point = |i: &usize| {
        let s = &scene.surfaces[*i];
        vec![Point3::new(s.centre[0], s.centre[1], s.height)]
    };
    for spec in &cmd.specs {
        for t in spec.targets.iter().chain(spec.dest.iter()) {
            match t {
                Target::Object(p) => out.push(phrase_points(scene, p, &Scope::all(scene))?),
                Target::Relation(_, p, _) => out.push(phrase_points(scene, p, &Scope::all(scene))?),
                Target::Surface(SurfaceRef::Placed(i), _) => out.push(surface_point(i)),
                Target::Surface(..) => {}
            }
        }
        if let Some(p) = &spec.object {
            out.push(phrase_points(scene, p, &object_scope(scene, spec, p)?)?);
        }
    }
    Ok(out)
}

impl Registry {
    /// Resolves an object phrase with the robot's context prior and registers the
    /// reference: a grounding when the object projects into the camera view (first mention
    /// only; a later mention can only lower κ), a diagnostic line in `notes` either way.
    pub(crate) fn resolve(
        &mut self,
        scene: &Scene,
        robot: &str,
        phrase: &Phrase,
        scope: &Scope,
        priors: &[f64],
        notes: &mut Vec<String>,
    ) -> Result<usize, String> {
        let r = objects::resolve(scene, phrase, scope, priors)?;
        debug!(
            phrase = %phrase.text,
            object = %scene.objects[r.object].label,
            kappa = r.kappa,
            rivals = r.rivals.len(),
            "reference resolved"
        );
        let obj = &scene.objects[r.object];
        let kappa = (r.kappa * 1000.0).round() / 1000.0;
        let how = match &r.kind {
            MatchKind::Label => "label".to_owned(),
            MatchKind::Alias(a) => format!("alias '{a}'"),
            MatchKind::Partial(n) => format!("partial match of '{n}'"),
            MatchKind::Wildcard => "any object".to_owned(),
        };
        let rivals: Vec<&str> = r
            .rivals
            .iter()
            .map(|&i| scene.objects[i].label.as_str())
            .collect();
        let shown = if rivals.len() > 4 {
            format!("{} and {} more", rivals[..4].join(", "), rivals.len() - 4)
        } else {
            rivals.join(", ")
        };
        let rival_text = match (rivals.is_empty(), r.context_resolved) {
            (true, _) => String::new(),
            (false, true) => format!(
                "; also answers: {shown}; chosen by context (nearest/reachable for {}), κ lowered",
                robot
            ),
            (false, false) => {
                format!("; equally likely: {shown}; ambiguous (κ ≤ 0.5), name it more precisely")
            }
        };
        notes.push(format!(
            "'{}' → {} ({how}, score {:.2}, κ {kappa:.2}{rival_text})",
            phrase.text, obj.label, r.score
        ));
        if let Some(existing) = self.refs.iter_mut().find(|x| x.object == r.object) {
            existing.kappa = existing.kappa.min(kappa);
            if let Some(g) = existing.grounding {
                let g = &mut self.groundings[g];
                g.confidence = g.confidence.min(kappa);
            }
            return Ok(r.object);
        }
        let image = scene
            .camera
            .as_ref()
            .and_then(|c| geometry::image_ref(c, obj));
        let (target, grounding) = match image {
            Some(image_ref) => {
                let id = format!("g{}", self.groundings.len() + 1);
                self.groundings.push(Grounding {
                    id: id.clone(),
                    label: obj.label.clone(),
                    confidence: kappa,
                    image_ref,
                    coordinates: ImageCoordinates::Normalized1000,
                });
                (
                    WaypointTarget::Grounding(id),
                    Some(self.groundings.len() - 1),
                )
            }
            None => {
                if kappa < UNGROUNDED_KAPPA_LIMIT {
                    return Err(format!(
                        "'{}' is ambiguous ({} or {}) and not in the camera view; name it more precisely",
                        phrase.text, obj.label, shown
                    ));
                }
                notes.push(format!(
                    "{} is not in the camera view{}: no grounding, its waypoints name the object by label",
                    obj.label,
                    if scene.camera.is_none() { " (no camera)" } else { "" }
                ));
                (WaypointTarget::Object(obj.label.clone()), None)
            }
        };
        self.refs.push(Ref {
            object: r.object,
            target,
            grounding,
            phrase: phrase.text.clone(),
            kappa,
            rivals: r.rivals.clone(),
        });
        Ok(r.object)
    }

    /// What a waypoint at this object names: its grounding, else its label.
    pub(crate) fn target_of(&self, scene: &Scene, object: usize) -> WaypointTarget {
        self.refs
            .iter()
            .find(|r| r.object == object)
            .map(|r| r.target.clone())
            .unwrap_or_else(|| WaypointTarget::Object(scene.objects[object].label.clone()))
    }

    /// The first referenced object.
    pub(crate) fn first_object(&self) -> Option<usize> {
        self.refs.first().map(|r| r.object)
    }

    /// The public references.
    pub(crate) fn references(&self, scene: &Scene) -> Vec<crate::Reference> {
        self.refs
            .iter()
            .map(|r| crate::Reference {
                phrase: r.phrase.clone(),
                label: scene.objects[r.object].label.clone(),
                confidence: r.kappa,
                grounding: r.grounding.map(|g| self.groundings[g].id.clone()),
                alternatives: r
                    .rivals
                    .iter()
                    .map(|&i| scene.objects[i].label.clone())
                    .collect(),
            })
            .collect()
    }
}
