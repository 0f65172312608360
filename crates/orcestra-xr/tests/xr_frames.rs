//! (a) On the real runtime (Monado, null compositor, lavapipe): the session reaches FOCUSED,
//! at least 120 frames are submitted, and the last frame's swapchain image, read back for
//! each eye, shows the default scene with the expected parallax between the eyes.

mod common;

use orcestra_xr::{FrameEvent, XrApp, surfaces::VirtualFloor};

#[test]
fn the_default_scene_is_drawn_for_both_eyes_on_a_real_runtime() {
    if common::setup_runtime(false).is_none() {
        return;
    }
    let mut app =
        XrApp::new(common::options(Box::new(VirtualFloor), None)).expect("an XR app on Monado");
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
    // The UR3's shoulder, where it projects in each eye: a robot's colour there (not the
    // sky, not the table), grey in both eyes, and the eyes' projections apart
    // by the parallax of the eyes' distance.
    let scene = orcestra_plan::default_scene();
    let ur3 = scene.robot("ur3").expect("the default scene has a UR3");
    let shoulder = ur3.world_from_base * nalgebra::Point3::new(0.0, 0.0, 0.12);
    let background = left.pixel(2, 2).expect("a corner pixel");
    let mut xs = Vec::new();
    for (eye, (img, view)) in capture.eyes.iter().zip(&capture.views).enumerate() {
        let clip = view.clip_from_world() * shoulder.cast::<f32>().to_homogeneous();
        assert!(clip.w > 0.0, "eye {eye}: the UR3 is behind the eye");
        let (x, y) = (
            (clip.x / clip.w + 1.0) / 2.0 * img.width as f32,
            (1.0 - clip.y / clip.w) / 2.0 * img.height as f32,
        );
        let px = img.pixel(x as u32, y as u32).unwrap_or_else(|| {
            panic!("eye {eye}: the UR3 projects outside the image at ({x}, {y})")
        });
        let far = |a: [u8; 4], b: [u8; 4]| {
            (0..3)
                .map(|i| (a[i] as i32 - b[i] as i32).abs())
                .max()
                .unwrap_or(0)
                > 24
        };
        assert!(
            far(px, background),
            "eye {eye}: sky colour {px:?} where the UR3 projects ({x:.1}, {y:.1})"
        );
        eprintln!("eye {eye}: UR3 shoulder at ({x:.1}, {y:.1}) colour {px:?}");
        xs.push((x, px));
    }
    let disparity = xs[0].0 - xs[1].0;
    assert!(
        disparity > 0.5,
        "the left eye must see the UR3 further right than the right eye: {disparity} px"
    );
    // Both eyes see the UR3's grey-silver (lit differently: the eyes stand apart), not the
    // brown table or the blue sky.
    for (eye, (_, px)) in xs.iter().enumerate() {
        let spread = px[..3].iter().max().unwrap() - px[..3].iter().min().unwrap();
        assert!(spread < 24, "eye {eye}: {px:?} is not the UR3's grey");
    }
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
