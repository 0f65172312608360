//! (c) VR ↔ MR at run time on the real runtime: MR submits the FB passthrough layer before the
//! projection layer and clears the eyes to transparent with no virtual floor (the room shows
//! through); back in VR the layer is no longer submitted and the background is opaque.

mod common;

use orcestra_xr::mode::MrMethod;
use orcestra_xr::{FrameEvent, Mode, XrApp, XrOptions, surfaces::VirtualFloor};

fn frames(app: &mut XrApp, n: usize) {
    for _ in 0..n {
        assert_ne!(
            app.frame().expect("a frame"),
            FrameEvent::Exited,
            "the session ended"
        );
    }
}

/// Alpha of the top-left pixel (sky) of both eyes of the next frame.
fn sky_alpha(app: &mut XrApp) -> [u8; 2] {
    let before = app.stats().captures;
    app.capture_next_frame();
    while app.stats().captures == before {
        frames(app, 1);
    }
    let c = app.last_capture().expect("a capture");
    [0, 1].map(|e| c.eyes[e].pixel(1, 1).expect("a pixel")[3])
}

#[test]
fn vr_and_mr_switch_at_run_time_with_the_passthrough_layer() {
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
        episodes_dir: None,
    })
    .expect("an XR app on Monado");
    frames(&mut app, 20);
    assert_eq!(app.mode().effective, Mode::Vr);
    assert_eq!(app.stats().passthrough_frames, 0);
    assert_eq!(sky_alpha(&mut app), [255, 255], "VR clears opaque");

    app.set_mode(Mode::Mr);
    assert_eq!(app.mode().effective, Mode::Mr, "{:?}", app.mode().note);
    assert_eq!(app.mode().mr, Some(MrMethod::FbPassthrough));
    frames(&mut app, 20);
    let mr_frames = app.stats().passthrough_frames;
    assert!(
        mr_frames >= 19,
        "the passthrough layer was not submitted: {mr_frames}"
    );
    assert_eq!(sky_alpha(&mut app), [0, 0], "MR clears transparent");

    app.set_mode(Mode::Vr);
    frames(&mut app, 20);
    let after = app.stats().passthrough_frames;
    assert!(
        after <= mr_frames + 2,
        "VR still submits the passthrough layer"
    );
    assert_eq!(sky_alpha(&mut app), [255, 255]);
    eprintln!(
        "VR → MR ({} frames with the passthrough layer) → VR; {} frames in all",
        after,
        app.stats().frames_submitted
    );
}
