//! The Quest entry point: NativeActivity through android-activity (`android_main`), the
//! OpenXR loader initialised with the Java VM and the activity, and the frame loop run
//! while the activity lives. The operator (placed robots, taught waypoints) lives as long as
//! the process: a lost or restarted session shows it again.

use std::sync::OnceLock;
use std::time::Duration;

use android_activity::{AndroidApp, MainEvent, PollEvent};
use openxr as xr;

use crate::app::{FrameEvent, XrApp, XrOptions};
use crate::mode::Mode;
use crate::surfaces::VirtualFloor;

static APP: OnceLock<AndroidApp> = OnceLock::new();

/// The loader's and instance's Android data (Java VM, activity).
pub fn platform_info() -> xr::AndroidPlatformInfo {
    let (vm, activity) = APP
        .get()
        .map_or((std::ptr::null_mut(), std::ptr::null_mut()), |a| {
            (a.vm_as_ptr(), a.activity_as_ptr())
        });
    // SAFETY: the pointers are the running activity's JavaVM and Activity (android-activity
    // keeps them valid for the process's life); null only before android_main ran.
    unsafe { xr::AndroidPlatformInfo::new(vm, activity) }
}

/// `ro.build.version.sdk`.
pub fn sdk_version() -> u32 {
    AndroidApp::sdk_version().max(0) as u32
}

/// NativeActivity's entry (android-activity calls it on its own thread).
#[unsafe(no_mangle)]
fn android_main(app: AndroidApp) {
    let _ = APP.set(app.clone());
    let mut xr_app: Option<XrApp> = None;
    let mut destroyed = false;
    let mut resumed = false;
    while !destroyed {
        let timeout = if xr_app.is_some() {
            Some(Duration::ZERO)
        } else {
            Some(Duration::from_millis(100))
        };
        app.poll_events(timeout, |event| {
            if let PollEvent::Main(main) = event {
                match main {
                    MainEvent::Resume { .. } => resumed = true,
                    MainEvent::Pause => resumed = false,
                    MainEvent::Destroy => destroyed = true,
                    _ => {}
                }
            }
        });
        if destroyed {
            break;
        }
        if xr_app.is_none() && resumed {
            let options = XrOptions {
                scene: orcestra_plan::default_scene(),
                scene_dir: None,
                mode: Mode::Mr,
                gateway: None,
                api_layers: Vec::new(),
                surfaces: Box::new(VirtualFloor),
                fast_playback: false,
                episodes_dir: app.internal_data_path(),
            };
            match XrApp::new(options) {
                Ok(a) => xr_app = Some(a),
                Err(e) => {
                    tracing::error!("the headset front end could not start: {e}");
                    std::thread::sleep(Duration::from_secs(1));
                }
            }
        }
        if let Some(a) = xr_app.as_mut() {
            match a.frame() {
                Ok(FrameEvent::Exited) => xr_app = None,
                Ok(_) => {}
                Err(e) => {
                    tracing::error!("frame: {e}");
                    xr_app = None;
                }
            }
        }
    }
}
