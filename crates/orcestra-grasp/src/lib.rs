//! Grasp and placement geometry: where a catalogue tool takes hold of a labelled object
//! (grasp pose, approach and lift), and where the held object can be put down again — at a
//! point, anywhere free on a support surface, or by a spatial relation to another object
//! ("left of the cup" from the operator's view).
//!
//! Everything here is plan-view and box geometry over the scene snapshot; reachability and
//! collisions of the arm are the kinematics' and validation's business. World frame z up,
//! metres, radians. Grasps are top-down (the TCP's z points along world −z); the held
//! object keeps its pose relative to the TCP (`tcp_from_object`) until it is released.
//!
//! ```
//! use orcestra_grasp::{GraspOptions, PlaceTarget, grasp_candidates, placement_point, robot_tool};
//!
//! let scene = orcestra_plan::pick_place_scene();
//! let ur3 = scene.robot("ur3").unwrap();
//! let tool = robot_tool(ur3).unwrap();
//! let options = GraspOptions::default();
//! let grasps = grasp_candidates(&scene, ur3, &tool, "orange cube", 0, &options).unwrap();
//! // Top-down across the 5 cm cube, the jaws opening to 7 cm on the approach.
//! assert!((grasps[0].approach_opening_m - 0.07).abs() < 1e-9);
//! let on_table_b = PlaceTarget::Surface("table_b");
//! let [_, _, z] = placement_point(&scene, ur3, &grasps[0], &on_table_b, 1, &options).unwrap();
//! assert!((z - 0.75).abs() < 1e-9, "on the table top");
//! ```

#![warn(missing_docs)]

pub mod clearance;
pub mod footprint;
pub mod grasp;
pub mod placement;
pub mod relation;
mod support;

pub use footprint::Footprint;
pub use grasp::{Grasp, GraspStyle, find_object, grasp_candidates, robot_tool};
pub use placement::{PlaceTarget, Placement, placement_candidates, placement_point};
pub use relation::{RelationFrame, relation_frame};

/// Distances of grasp and placement planning, m.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GraspOptions {
    /// Pre-grasp this far back along the tool's approach axis (tool z), m.
    pub approach_m: f64,
    /// Straight up after grasping, and above the placement before lowering, m.
    pub lift_m: f64,
    /// Opening beyond the object's width on each side during the approach, m.
    pub jaw_clearance_m: f64,
    /// The fingertips (the pads' lower end) stay at least this far above the support, m.
    pub support_clearance_m: f64,
    /// The object's bottom this far above its support when released, m.
    pub release_drop_m: f64,
    /// Clear gap kept to other objects' footprints when placing, m.
    pub placement_gap_m: f64,
    /// The footprint is kept this far inside a support's top face edges, m.
    pub edge_margin_m: f64,
    /// The vacuum seal face is pressed this far into the top face, m.
    pub vacuum_press_m: f64,
}

impl Default for GraspOptions {
    fn default() -> Self {
        GraspOptions {
            approach_m: 0.10,
            lift_m: 0.10,
            jaw_clearance_m: 0.010,
            support_clearance_m: 0.005,
            release_drop_m: 0.003,
            placement_gap_m: 0.010,
            edge_margin_m: 0.010,
            vacuum_press_m: 0.002,
        }
    }
}

/// Smallest vertical overlap of the pads with the object for a parallel grasp, m.
pub const MIN_PAD_OVERLAP_M: f64 = 0.01;
