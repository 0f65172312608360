//! orcestra's renderer on wgpu: scenes, robots from their URDF visuals with their flange
//! tools (jaws posed), and plan previews
//! (waypoints, splines, TCP trails, routes, ghosts, reach volumes, grounding hits, the
//! placement ghost, refused waypoints), lit, depth-tested, MSAA-antialiased, translucency
//! sorted back to front.
//!
//! Three layers, kept apart so that the same drawing serves a desktop window, offscreen
//! previews and (later) an OpenXR swapchain whose Vulkan device the runtime creates:
//! - **what to draw**: [`SceneDrawer`] / [`DrawListBuilder`] turn a scene, robot poses and
//!   [`Overlays`] into a [`DrawList`] — plain data, world frame (z up), no GPU;
//! - **how to draw it**: [`Renderer`] takes the caller's device and queue and records a
//!   frame into any [`RenderTarget`] for a given view and projection — or, built with
//!   [`Renderer::new_multiview`], both eyes of a headset in one multiview pass into a
//!   2-layer [`StereoTarget`];
//! - **where**: [`gpu`] opens a headless device, [`offscreen`] renders to PNG.
//!
//! The z-up world ↔ y-up renderer conversion lives in [`frames`] only.
//! No window code lives here (the crate builds for `aarch64-linux-android`).

pub mod builder;
pub mod camera;
pub mod draw;
mod error;
pub mod frames;
pub mod gpu;
pub mod image;
pub mod mesh;
pub mod mesh_load;
pub mod offscreen;
pub mod overlays;
pub mod panels;
mod pipelines;
pub mod renderer;
pub mod robot_draw;
pub mod robots;
pub mod scene_draw;
pub mod targets;

pub use builder::DrawListBuilder;
pub use camera::{FrameView, ViewCamera};
pub use draw::{DrawItem, DrawList, Label, LabelKind, LinearRgba, MeshRef, OverlayBox, srgb};
pub use error::RenderError;
pub use gpu::Gpu;
pub use image::{ImageDiff, RgbaImage};
pub use offscreen::{
    OffscreenRenderer, OffscreenRequest, RenderStats, read_texture_layers, render_png,
};
pub use overlays::{
    GroundingMarker, Overlays, PathKind, PlacementGhost, Polyline, ReachVolume, RobotGhost,
    WaypointMarker, WaypointState,
};
pub use panels::{PanelId, PanelQuad};
pub use renderer::{FrameStats, Lighting, Renderer, stereo_features};
pub use robot_draw::RobotDrawing;
pub use scene_draw::{DrawOptions, RobotState, RobotStyle, SceneDrawer};
pub use targets::{
    DEPTH_FORMAT, FrameTargets, RenderTarget, STEREO_LAYERS, StereoTarget, StereoTargets,
};
