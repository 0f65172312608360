//! Eq. (3): pixel → first collider hit, else the floor plane Π, else a miss; labelled
//! objects from their stored poses; and the rule that combines both for a VLM grounding.
//!
//! # Label vs ray precedence ([`ground_grounding`])
//!
//! The image reference is always cast (malformed references are errors, never skipped). Then:
//!
//! 1. The ray hits an object the grounding's label names (label or alias, case-insensitive)
//!    → the **ray hit point** on it ([`TargetRule::RayOnNamedObject`]): the VLM and the scene
//!    agree, and the hit point is where the VLM pointed on that object. Under
//!    [`PointPolicy::Grasp`] a box whose grasp point misses the named object is cast again
//!    through its centre, and a centre hit on the named object counts
//!    ([`GroundedTarget::policy_used`] says which): the upper-quarter point suits upright and
//!    compact objects but falls beside thin, lying ones (a hammer seen at an angle), where
//!    the centre of the box is the point that stays on the object.
//! 2. Otherwise, when the label names exactly one scene object → that object's **stored
//!    world grasp point** ([`TargetRule::KnownObjectRayElsewhere`], or
//!    [`TargetRule::KnownObjectRayMissed`] when the ray hit nothing). Object recognition by
//!    name is more reliable than a VLM's box (a box that slips off a small object onto the
//!    table behind it is the common failure), and the stored pose is the twin's truth. What
//!    the ray did hit is kept in [`GroundedTarget::ray`], so validation and the preview can
//!    show the disagreement.
//! 3. Otherwise (the label names no object, or several) → the ray's result: a collider or
//!    the floor ([`TargetRule::RayOnly`]); a miss is [`GroundingError::Missed`].

use nalgebra::{Point3, Vector3};
use orcestra_plan::{Camera, Grounding, ImageRef, LabelledObject, Scene};
use serde::{Deserialize, Serialize};

use crate::GroundingError;
use crate::camera::pixel_ray;
use crate::colliders::{ColliderTag, SceneColliders};
use crate::image::{PointPolicy, image_ref_pixel};

/// What a grounded point lies on.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Hit {
    /// A scene collider (object, surface, robot link), hit by the ray.
    Collider(ColliderTag),
    /// The floor plane Π (no collider on the ray before it).
    Floor,
    /// A labelled object grounded from its stored pose (its world grasp point), not by a ray.
    KnownObject {
        /// The object's label.
        label: String,
    },
}

/// A metric 3-D point grounded from the image or from a label.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GroundedPoint {
    /// The point, world frame, m.
    pub world: Point3<f64>,
    /// What it lies on.
    pub hit: Hit,
    /// Distance along the camera ray, m (`None` for [`Hit::KnownObject`]).
    pub ray_t: Option<f64>,
    /// The pixel the ray went through (`None` for [`Hit::KnownObject`]).
    pub pixel: Option<[f64; 2]>,
    /// Surface normal at the point, world frame (`+z` on the floor; `None` for
    /// [`Hit::KnownObject`]).
    pub normal_world: Option<Vector3<f64>>,
}

/// Which rule of [`ground_grounding`] chose the target (see the module docs).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum TargetRule {
    /// The ray hit the object the label names: the target is the ray hit point on it.
    RayOnNamedObject,
    /// The ray hit something else; the label names one scene object: its grasp point.
    KnownObjectRayElsewhere,
    /// The ray hit nothing; the label names one scene object: its grasp point.
    KnownObjectRayMissed,
    /// The label names no single scene object: the ray's hit (collider or floor).
    RayOnly,
}

/// A grounding `g_j` turned into a metric target, with the evidence behind it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GroundedTarget {
    /// The grounding's id (`g1`).
    pub grounding_id: String,
    /// The grounding's label as the VLM gave it.
    pub label: String,
    /// The chosen target, world frame, m.
    pub world: Point3<f64>,
    /// What the chosen target lies on: the ray's hit (rules `RayOnNamedObject`, `RayOnly`) or
    /// [`Hit::KnownObject`] (rules `KnownObject*`).
    pub hit: Hit,
    /// Which rule chose it.
    pub rule: TargetRule,
    /// The pixel the image reference reduced to (the one whose ray is [`Self::ray`]).
    pub pixel: [f64; 2],
    /// The point policy that gave `pixel`: the one asked for, or [`PointPolicy::Centre`]
    /// when the grasp point of a box missed the named object and its centre hit it.
    pub policy_used: PointPolicy,
    /// What the camera ray hit (`None`: it missed colliders and the floor area).
    pub ray: Option<GroundedPoint>,
    /// The labelled object the label names, grounded from its stored pose, when exactly one
    /// object answers to the label.
    pub known_object: Option<GroundedPoint>,
}

impl GroundedTarget {
    /// What the chosen target lies on (the same as the `hit` field).
    pub fn hit(&self) -> &Hit {
        &self.hit
    }
}

/// Eq. (3) for one pixel: the first collider on the camera ray; else the floor plane
/// `z = floor.height` when the ray meets it inside the floor's extent; else
/// [`GroundingError::Missed`].
///
/// The floor is opaque inside its extent: a collider beyond the floor point (below the
/// floor) is not reported.
pub fn ground_pixel(
    colliders: &SceneColliders,
    camera: &Camera,
    pixel: [f64; 2],
) -> Result<GroundedPoint, GroundingError> {
    let ray = pixel_ray(camera, pixel)?;
    let floor = colliders.floor();
    let dz = ray.direction_world.z;
    let floor_hit = if dz.abs() > 1e-12 && floor.height.is_finite() {
        let t = (floor.height - ray.origin_world.z) / dz;
        (t.is_finite() && t >= 0.0).then(|| (t, ray.at(t)))
    } else {
        None
    };
    let floor_in_extent = floor_hit.filter(|(_, p)| floor.contains_xy(p.x, p.y));
    let max_t = floor_in_extent.map_or(f64::MAX, |(t, _)| t);
    if let Some(hit) = colliders.cast_ray_within(&ray, max_t) {
        tracing::trace!(?pixel, tag = ?hit.tag, t = hit.t, "ray hit a collider");
        return Ok(GroundedPoint {
            world: hit.point_world,
            hit: Hit::Collider(hit.tag),
            ray_t: Some(hit.t),
            pixel: Some(pixel),
            normal_world: Some(hit.normal_world),
        });
    }
    match floor_in_extent {
        Some((t, point)) => {
            tracing::trace!(?pixel, t, "ray fell back to the floor plane");
            Ok(GroundedPoint {
                // Exactly on the plane (the ray's arithmetic leaves ~1e-16 m of z).
                world: Point3::new(point.x, point.y, floor.height),
                hit: Hit::Floor,
                ray_t: Some(t),
                pixel: Some(pixel),
                normal_world: Some(Vector3::z()),
            })
        }
        None => Err(GroundingError::Missed {
            pixel,
            floor_plane_point: floor_hit.map(|(_, p)| p),
        }),
    }
}

/// The scene objects `name` refers to: those whose label equals it (case-insensitive,
/// trimmed); when none, those with a matching alias. Labels win over aliases, so `box`
/// names an object labelled `box` even when `black box` has the alias `box`.
pub fn matching_objects<'a>(scene: &'a Scene, name: &str) -> Vec<&'a LabelledObject> {
    let name = name.trim();
    let by_label: Vec<_> = scene
        .objects
        .iter()
        .filter(|o| o.label.trim().eq_ignore_ascii_case(name))
        .collect();
    if !by_label.is_empty() {
        return by_label;
    }
    scene
        .objects
        .iter()
        .filter(|o| o.answers_to(name))
        .collect()
}

/// A labelled object grounded from its stored pose: its world grasp point (the stored one,
/// or the top centre of its shape), [`Hit::KnownObject`]. `None` when no object, or more
/// than one, answers to `label` (an ambiguous alias is not guessed).
pub fn ground_label(scene: &Scene, label: &str) -> Option<GroundedPoint> {
    match matching_objects(scene, label).as_slice() {
        [object] => Some(GroundedPoint {
            world: object.world_grasp_point(),
            hit: Hit::KnownObject {
                label: object.label.clone(),
            },
            ray_t: None,
            pixel: None,
            normal_world: None,
        }),
        [] => None,
        several => {
            tracing::debug!(
                label,
                matches = several.len(),
                "ambiguous label not grounded"
            );
            None
        }
    }
}

/// Grounds a VLM grounding `g_j`: its image reference through `camera` onto `colliders`,
/// combined with its label by the precedence rule in the module docs.
///
/// Errors: a malformed image reference or camera (whatever the label says), or
/// [`GroundingError::Missed`] when the ray misses and the label names no single object.
pub fn ground_grounding(
    scene: &Scene,
    colliders: &SceneColliders,
    camera: &Camera,
    grounding: &Grounding,
    policy: PointPolicy,
) -> Result<GroundedTarget, GroundingError> {
    let candidates = matching_objects(scene, &grounding.label);
    let on_named = |ray: &Option<GroundedPoint>| {
        ray.as_ref().is_some_and(|p| match &p.hit {
            Hit::Collider(ColliderTag::Object { label }) => {
                candidates.iter().any(|o| &o.label == label)
            }
            _ => false,
        })
    };
    let cast = |policy| -> Result<_, GroundingError> {
        let pixel = image_ref_pixel(
            &grounding.image_ref,
            grounding.coordinates,
            camera.image_size,
            policy,
        )?;
        match ground_pixel(colliders, camera, pixel) {
            Ok(p) => Ok((pixel, Some(p), None)),
            Err(e @ GroundingError::Missed { .. }) => Ok((pixel, None, Some(e))),
            Err(e) => Err(e),
        }
    };
    let (mut pixel, mut ray, mut missed) = cast(policy)?;
    let mut policy_used = policy;
    let is_box = matches!(grounding.image_ref, ImageRef::Bbox(_));
    if policy == PointPolicy::Grasp && is_box && !candidates.is_empty() && !on_named(&ray) {
        let centre = cast(PointPolicy::Centre)?;
        if on_named(&centre.1) {
            tracing::debug!(grounding = %grounding.id, "grasp point off the named object: box centre used");
            (pixel, ray, missed) = centre;
            policy_used = PointPolicy::Centre;
        }
    }
    let known_object = ground_label(scene, &grounding.label);
    let ray_on_named = on_named(&ray);
    let (chosen, rule) = match (&ray, &known_object) {
        (Some(p), _) if ray_on_named => (p, TargetRule::RayOnNamedObject),
        (Some(_), Some(k)) => (k, TargetRule::KnownObjectRayElsewhere),
        (None, Some(k)) => (k, TargetRule::KnownObjectRayMissed),
        (Some(p), None) => (p, TargetRule::RayOnly),
        (None, None) => {
            return Err(missed.unwrap_or(GroundingError::Missed {
                pixel,
                floor_plane_point: None,
            }));
        }
    };
    if rule == TargetRule::KnownObjectRayElsewhere {
        tracing::info!(grounding = %grounding.id, label = %grounding.label,
            ray_hit = ?ray.as_ref().map(|p| &p.hit),
            "image reference hit something else than the named object: using its stored pose");
    }
    let (world, hit) = (chosen.world, chosen.hit.clone());
    Ok(GroundedTarget {
        grounding_id: grounding.id.clone(),
        label: grounding.label.clone(),
        world,
        hit,
        rule,
        pixel,
        policy_used,
        ray,
        known_object,
    })
}
