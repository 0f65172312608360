//! What an object put down at a world point stands on: a support surface's top face, the
//! top of another object, or the floor.

use nalgebra::Vector2;
use orcestra_plan::{LabelledObject, ObjectShape, Scene, SupportSurface};

use crate::footprint::{
    Footprint, floor_footprint, object_footprint, object_vertical_range, surface_footprint,
};

/// What a support is.
#[derive(Debug, Clone, Copy)]
pub(crate) enum SupportKind<'a> {
    /// A table top or stand.
    Surface(&'a SupportSurface),
    /// The top of another object.
    Object(&'a LabelledObject),
    /// The floor.
    Floor,
}

/// A support under a point: what it is, the height of its top and its top face.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Support<'a> {
    pub kind: SupportKind<'a>,
    pub top_z: f64,
    pub face: Footprint,
}

impl Support<'_> {
    /// The key placements name it by: `surface:<id>`, `object:<label>`, `floor`.
    pub fn key(&self) -> String {
        match self.kind {
            SupportKind::Surface(s) => format!("surface:{}", s.id),
            SupportKind::Object(o) => format!("object:{}", o.label),
            SupportKind::Floor => "floor".to_owned(),
        }
    }

    /// Its name in messages.
    pub fn name(&self) -> String {
        match self.kind {
            SupportKind::Surface(s) => s.id.clone(),
            SupportKind::Object(o) => format!("`{}`", o.label),
            SupportKind::Floor => "the floor".to_owned(),
        }
    }

    /// The supporting object, if it is one.
    pub fn object(&self) -> Option<&LabelledObject> {
        match self.kind {
            SupportKind::Object(o) => Some(o),
            _ => None,
        }
    }

    /// Whether it is a ball (no support).
    pub fn is_ball(&self) -> bool {
        self.object()
            .is_some_and(|o| matches!(o.shape, ObjectShape::Sphere { .. }))
    }
}

/// The highest support surface over `xy`, else the floor where it covers `xy`.
pub(crate) fn surface_or_floor_under<'a>(
    scene: &'a Scene,
    xy: &Vector2<f64>,
) -> Option<Support<'a>> {
    let surface = scene
        .surfaces
        .iter()
        .filter(|s| s.contains_xy(xy.x, xy.y))
        .max_by(|a, b| a.height.total_cmp(&b.height))
        .map(|s| Support {
            kind: SupportKind::Surface(s),
            top_z: s.height,
            face: surface_footprint(s),
        });
    surface.or_else(|| {
        scene.floor.contains_xy(xy.x, xy.y).then(|| Support {
            kind: SupportKind::Floor,
            top_z: scene.floor.height,
            face: floor_footprint(&scene.floor),
        })
    })
}

/// The highest support under `xy`: surfaces, the tops of objects other than `carried`
/// whose footprint covers it, else the floor.
pub(crate) fn support_under<'a>(
    scene: &'a Scene,
    xy: &Vector2<f64>,
    carried: &str,
) -> Option<Support<'a>> {
    let object = scene
        .objects
        .iter()
        .filter(|o| o.label != carried)
        .filter_map(|o| {
            let face = object_footprint(o);
            face.contains(xy).then(|| Support {
                kind: SupportKind::Object(o),
                top_z: object_vertical_range(o)[1],
                face,
            })
        })
        .max_by(|a, b| a.top_z.total_cmp(&b.top_z));
    let ground = surface_or_floor_under(scene, xy);
    match (object, ground) {
        (Some(o), Some(g)) => Some(if o.top_z >= g.top_z { o } else { g }),
        (o, g) => o.or(g),
    }
}
