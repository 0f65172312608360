//! (a) On the real runtime (Monado, null compositor, lavapipe): the session reaches FOCUSED,
//! at least 120 frames are submitted, and the last frame's swapchain image, read back for
//! each eye, shows the default scene with the expected parallax between the eyes.

mod common;

use orcestra_xr::{FrameEvent, Mode, XrApp, XrOptions, surfaces::VirtualFloor};

#[test]
fn the_default_scene_is_drawn_for_both_eyes_on_a_real_runtime() {
    if common::setup_runtime(false).is_none() {
        return;
    }
    let mut app = XrApp::new(XrOptions {
        scene: orcestra_plan::default_scene(),
        scene_dir: None,
        mode: Mode::Vr,
        gateway: None,
        api_layers: Vec::new(),
        surfaces: Box::new(VirtualFloor),
        fast_playback: true,
    })
    .expect("an XR app on Monado");
    let mut rendered = 0;
    for _ in 0..5000 {
        if rendered == 125 {
            app.capture_next_frame();
        }
        match app.frame().expect("a frame") {
            FrameEvent::Submitted { rendered: true } => rendered += 1,
            FrameEvent::Exited => panic!("the session ended early"),
            _ => {}
        }
        if rendered > 126 {
            break;
        }
    }
    assert!(app.was_focused(), "the session never reached FOCUSED");
    let stats = app.stats();
    assert!(stats.frames_submitted >= 120, "{stats:?}");
    let capture = app.last_capture().expect("the eyes were read back").clone();
    let [left, right] = &capture.eyes;
    eprintln!(
        "{} frames, eyes {}x{}, {}",
        stats.frames_submitted,
        left.width,
        left.height,
        app.runtime_description()
    );
    let diff = left.diff(right, 8).expect("same size");
    assert!(diff.differing > 0, "the eyes are identical: no parallax");
    left.save_png(&std::env::temp_dir().join("orcestra-xr-left.png"))
        .unwrap();
    right
        .save_png(&std::env::temp_dir().join("orcestra-xr-right.png"))
        .unwrap();
    app.request_exit();
    for _ in 0..1000 {
        if app.frame().expect("a frame") == FrameEvent::Exited {
            return;
        }
    }
    panic!("the session did not exit after xrRequestExitSession");
}
