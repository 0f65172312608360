//! The headset front end of orcestra: OpenXR on Linux desktop runtimes (Monado, SteamVR) and
//! on the Quest (Android, NativeActivity). The only crate that knows OpenXR and ash.
//!
//! The runtime creates the Vulkan instance and device from what wgpu-hal asks for
//! (`XR_KHR_vulkan_enable2`, [`gpu`]); the renderer draws both eyes into the swapchain's two
//! array layers ([`stereo`]); controllers and world-space panels become the operator's steps
//! ([`interaction`], [`panels`]) on the same [`orcestra_operator::Operator`] the desktop drives;
//! [`mode`] switches VR ↔ MR passthrough; [`surfaces`] feeds real tables into the scene.
//! [`run()`] is `orcestra xr`.

#[cfg(target_os = "android")]
mod android;
pub mod app;
pub mod capture;
pub mod error;
pub mod fb_scene;
pub mod frames;
pub mod gpu;
pub mod hands;
pub mod input;
pub mod interaction;
mod language;
pub mod lifecycle;
pub mod mode;
pub mod overlay;
pub mod panels;
pub mod run;
pub mod runtime;
pub mod session;
pub mod stereo;
pub mod surfaces;
pub mod swapchain;

pub use app::{FrameEvent, XrApp, XrOptions, XrStats};
pub use error::{InputError, XrError};
pub use mode::Mode;
pub use run::{RunOptions, RunOutcome, run};
