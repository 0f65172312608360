//! (c) VR ↔ MR at run time on the real runtime: MR submits the FB passthrough layer before the
//! projection layer and clears the eyes to transparent with no virtual floor (the room shows
//! through); back in VR the layer is no longer submitted and the background is opaque. A
//! table from the surface source (scripted here; Quest's scene model on the headset) joins
//! the scene, and the placement ghost lands on it as on a scene table.

mod common;

use orcestra_operator::OperatorStep;
use orcestra_xr::mode::MrMethod;
use orcestra_xr::surfaces::{DetectedSurfaces, ScriptedSurfaces, plane_to_surface};
use orcestra_xr::{FrameEvent, Mode, XrApp};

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
    let mut app = XrApp::new(common::options(
        Box::new(ScriptedSurfaces::new(DetectedSurfaces {
            tables: vec![plane_to_surface(
                "desk",
                &nalgebra::Isometry3::translation(-1.0, -1.2, 0.72),
                1.2,
                0.6,
            )],
            floor_height: Some(0.0),
        })),
        None,
    ))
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

    // The detected desk is a support: the ghost stands on it.
    let desk = app
        .view()
        .scene
        .surfaces
        .iter()
        .find(|s| s.id == "detected_desk")
        .cloned();
    let desk = desk.expect("the detected table joined the scene");
    app.step(OperatorStep::StartPlacement {
        model: "ur3".into(),
    })
    .expect("placement");
    app.step(OperatorStep::AimPlacement {
        x: -1.0,
        y: -1.2,
        yaw: 0.0,
    })
    .expect("aim");
    let ghost = app.view().placement.clone().expect("a ghost");
    assert_eq!(ghost.surface.as_deref(), Some("detected_desk"), "{ghost:?}");
    assert!((ghost.position[2] - desk.height).abs() < 1e-9, "{ghost:?}");
    app.step(OperatorStep::ConfirmPlacement)
        .expect("placed on the detected desk");
    frames(&mut app, 5);
    let mr_frames = app.stats().passthrough_frames;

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
