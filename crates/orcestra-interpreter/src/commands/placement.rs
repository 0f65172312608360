//! Where a relocation puts an object down: how it is carried (from where, at which TCP
//! height) and the destination table's free spot that ranks best.

use nalgebra::Point3;

use super::{Builder, PLACE_CLEARANCE, SpotRank};
use crate::commands::gripper::Carry;
use crate::geometry::{self, Support};
use crate::parse::SurfaceRef;
use crate::references::surfaces_list;
use crate::robots::planar_distance;
use crate::specs::Spec;

impl Builder<'_> {
    /// Where an object stands now and how it is carried.
    pub(super) fn carry_facts(&self, spec: &Spec, o: usize) -> Carry {
        let obj = &self.scene.objects[o];
        let carried = self.carried_to.iter().rev().find(|c| c.0 == o).copied();
        let support = match (&spec.source, geometry::support(self.scene, obj)) {
            (Some((SurfaceRef::Placed(s), _)), _) => Some(*s),
            (_, Support::Surface(s)) => Some(s),
            _ => None,
        };
        // Where it stands now: where this plan put it, else its table in the scene.
        let source = carried.map_or(support, |c| c.2);
        // TCP height above the object's bottom while carrying, from the scene pose; an
        // object modelled into its table counts from the table top.
        let bottom = match geometry::support(self.scene, obj) {
            Support::Surface(s) => geometry::aabb(obj).0.z.max(self.scene.surfaces[s].height),
            _ => geometry::aabb(obj).0.z,
        };
        Carry {
            object: o,
            label: obj.label.clone(),
            source,
            height: obj.world_grasp_point().z - bottom,
            radius: geometry::planar_radius(obj),
        }
    }

    /// The destination table of a relocation (named, or the other table whose free spot
    /// ranks best) and the place point over it; notes the spot.
    pub(super) fn best_table(
        &mut self,
        sref: &SurfaceRef,
        text: &str,
        c: &Carry,
    ) -> Result<([f64; 2], f64, usize), String> {
        let label = &c.label;
        let candidates: Vec<usize> = match sref {
            SurfaceRef::Placed(i) => vec![*i],
            SurfaceRef::Other | SurfaceRef::Unspecified | SurfaceRef::Any => {
                (0..self.scene.surfaces.len())
                    .filter(|&i| Some(i) != c.source)
                    .collect()
            }
            SurfaceRef::Floor => {
                return Err(format!(
                    "placing on the floor is not supported; name a table: {}",
                    surfaces_list(self.scene)
                ));
            }
            SurfaceRef::Unknown => {
                return Err(format!(
                    "no table named '{text}'; surfaces: {}",
                    surfaces_list(self.scene)
                ));
            }
        };
        if candidates.is_empty() {
            return Err(format!(
                "there is no other table to put the {label} on; surfaces: {}",
                surfaces_list(self.scene)
            ));
        }
        let mut best: Option<(SpotRank, geometry::Spot, f64)> = None;
        for d in candidates {
            let z = self.scene.surfaces[d].height + c.height + PLACE_CLEARANCE;
            let spot = self.spot(d, c.radius, z, Some(c.object));
            let p = Point3::new(spot.xy[0], spot.xy[1], z);
            let key = (
                u8::from(!spot.reachable),
                u8::from(!spot.free),
                planar_distance(&self.body.base, &p),
                d,
            );
            let better = best.as_ref().is_none_or(|(k, _, _)| {
                (key.0, key.1)
                    .cmp(&(k.0, k.1))
                    .then(key.2.total_cmp(&k.2))
                    .then(key.3.cmp(&k.3))
                    .is_lt()
            });
            if better {
                best = Some((key, spot, z));
            }
        }
        let Some(((_, _, _, d), spot, z)) = best else {
            return Err("no table to place on".to_owned());
        };
        self.spot_note(&spot, d, z);
        if Some(d) == c.source {
            self.notes.push(format!(
                "{label} already stands on {}",
                self.scene.surfaces[d].id
            ));
        }
        Ok((spot.xy, z, d))
    }
}
