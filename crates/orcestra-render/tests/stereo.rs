//! Stereo (multiview) and world-space panel tests on a real adapter (lavapipe without a GPU):
//! each layer of a stereo frame equals a mono render of that eye, the eyes differ, head-locked
//! overlay boxes stay out of stereo, a textured panel lands where it projects (and nowhere
//! else) in mono and both eyes with the texture the right way up, and a device without
//! multiview gets a typed error. No adapter or no multiview is a failure, never a skip.

mod common;

use std::collections::HashMap;

use common::*;
use nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion, Vector3};
use orcestra_render::offscreen::OFFSCREEN_FORMAT;
use orcestra_render::{
    DrawList, FrameView, OffscreenRenderer, OverlayBox, Overlays, PanelId, PanelQuad, RenderError,
    Renderer, RgbaImage, SceneDrawer, StereoTargets, ViewCamera, srgb,
};

const SIZE: (u32, u32) = (240, 180);
/// Interpupillary distance, m.
const IPD: f64 = 0.064;

/// Fails loudly where the device cannot do multiview (lavapipe can).
fn require_stereo(r: &mut OffscreenRenderer) {
    let adapter = r.gpu().adapter_description();
    if let Err(e) = r.stereo_renderer_mut() {
        panic!(
            "the stereo tests need MULTIVIEW and MULTISAMPLE_ARRAY on the adapter {adapter}: {e}"
        );
    }
}

/// The two eyes of `camera`, `IPD` apart across its view direction, looking parallel.
fn eyes(camera: &ViewCamera) -> [ViewCamera; 2] {
    let forward = (camera.target_world - camera.eye_world).normalize();
    let right = forward.cross(&camera.up).normalize();
    [-0.5, 0.5].map(|s| ViewCamera {
        eye_world: camera.eye_world + right * (s * IPD),
        target_world: camera.target_world + right * (s * IPD),
        ..*camera
    })
}

fn frames(cams: &[ViewCamera; 2]) -> [FrameView; 2] {
    cams.each_ref()
        .map(|c| c.frame(SIZE).unwrap_or_else(|e| panic!("eye view: {e}")))
}

fn scene_draw() -> (DrawList, ViewCamera) {
    let scene = default_scene();
    let draw = SceneDrawer::new(None)
        .draw_list(&scene, &HashMap::new(), &Overlays::default())
        .unwrap_or_else(|e| panic!("draw list: {e}"));
    (draw, ViewCamera::overview(&scene))
}

fn mono(r: &mut OffscreenRenderer, draw: &DrawList, view: &FrameView) -> RgbaImage {
    r.render_view(draw, view, SIZE)
        .unwrap_or_else(|e| panic!("mono render: {e}"))
        .0
}

fn stereo(r: &mut OffscreenRenderer, draw: &DrawList, views: &[FrameView; 2]) -> [RgbaImage; 2] {
    r.render_stereo_views(draw, [&views[0], &views[1]], SIZE)
        .unwrap_or_else(|e| panic!("stereo render: {e}"))
        .0
}

/// Pixels differing by more than `tolerance` in a channel.
fn differing(a: &RgbaImage, b: &RgbaImage, tolerance: u8) -> usize {
    a.diff(b, tolerance).expect("same size").differing
}

#[test]
fn each_stereo_layer_equals_the_mono_render_of_its_eye() {
    let mut r = renderer();
    require_stereo(&mut r);
    let (draw, camera) = scene_draw();
    let views = frames(&eyes(&camera));
    let [left, right] = stereo(&mut r, &draw, &views);
    for (eye, (layer, view)) in ["left", "right"]
        .iter()
        .zip([&left, &right].into_iter().zip(&views))
    {
        let reference = mono(&mut r, &draw, view);
        let d = reference.diff(layer, 1).expect("same size");
        assert_eq!(
            d.differing, 0,
            "{eye} layer: {} pixels differ from the mono render by more than 1/255 (max {})",
            d.differing, d.max_channel_diff
        );
    }
    let disparity = differing(&left, &right, 8);
    assert!(
        disparity > 200,
        "the eyes 6.4 cm apart look the same ({disparity} pixels differ)"
    );
}

#[test]
fn overlay_boxes_are_left_out_of_stereo() {
    let mut r = renderer();
    require_stereo(&mut r);
    let (plain, camera) = scene_draw();
    let mut boxed = plain.clone();
    boxed.overlay_boxes.push(OverlayBox {
        min: [0.2, 0.2],
        max: [0.8, 0.8],
        color: srgb([1.0, 0.0, 0.0], 1.0),
        thickness_px: 4.0,
    });
    let views = frames(&eyes(&camera));
    assert!(
        differing(
            &mono(&mut r, &boxed, &views[0]),
            &mono(&mut r, &plain, &views[0]),
            8
        ) > 100,
        "the box shows in mono"
    );
    let with = stereo(&mut r, &boxed, &views);
    let without = stereo(&mut r, &plain, &views);
    for i in 0..2 {
        assert_eq!(differing(&with[i], &without[i], 0), 0, "layer {i}");
    }
}

/// A 0.8 × 0.5 m panel upright 2 m in front (+x) of (0, 0, 1), facing it, +y up.
fn panel(id: PanelId) -> PanelQuad {
    let rotation =
        UnitQuaternion::from_basis_unchecked(&[-Vector3::y(), Vector3::z(), -Vector3::x()]);
    PanelQuad {
        id,
        world_from_panel: Isometry3::from_parts(Translation3::new(2.0, 0.0, 1.0), rotation),
        width_m: 0.8,
        height_m: 0.5,
    }
}

/// sRGB colours of the texture's quadrants: top-left, top-right, bottom-left, bottom-right.
const QUADRANTS: [[u8; 3]; 4] = [[220, 30, 30], [30, 200, 40], [40, 60, 230], [230, 200, 30]];

/// A 64 × 64 Rgba8UnormSrgb texture, one opaque colour per quadrant.
fn quadrant_texture(r: &OffscreenRenderer) -> wgpu::TextureView {
    let gpu = r.gpu();
    let n = 64u32;
    let texture = gpu.device.create_texture(&wgpu::TextureDescriptor {
        label: Some("test panel"),
        size: wgpu::Extent3d {
            width: n,
            height: n,
            depth_or_array_layers: 1,
        },
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format: wgpu::TextureFormat::Rgba8UnormSrgb,
        usage: wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
        view_formats: &[],
    });
    let mut data = Vec::with_capacity((n * n * 4) as usize);
    for y in 0..n {
        for x in 0..n {
            let q = usize::from(x >= n / 2) + 2 * usize::from(y >= n / 2);
            data.extend_from_slice(&QUADRANTS[q]);
            data.push(255);
        }
    }
    gpu.queue.write_texture(
        texture.as_image_copy(),
        &data,
        wgpu::TexelCopyBufferLayout {
            offset: 0,
            bytes_per_row: Some(n * 4),
            rows_per_image: Some(n),
        },
        texture.size(),
    );
    texture.create_view(&Default::default())
}

fn near(p: [u8; 4], c: [u8; 3], tolerance: u8) -> bool {
    (0..3).all(|i| p[i].abs_diff(c[i]) <= tolerance)
}

/// The panel shows at its projection with the texture upright (quadrant colours at their
/// uv), and every pixel outside its projected outline is the background.
fn check_panel(image: &RgbaImage, camera: &ViewCamera, quad: &PanelQuad, what: &str) {
    let bg = image.pixel(0, 0).expect("pixel");
    for (uv, colour) in [[0.25, 0.25], [0.75, 0.25], [0.25, 0.75], [0.75, 0.75]]
        .into_iter()
        .zip(QUADRANTS)
    {
        let (x, y, p) = pixel_at(image, camera, &quad.world_at_uv(uv));
        assert!(
            near(p, colour, 3),
            "{what}: at uv {uv:?} (pixel {x},{y}) {p:?}, expected {colour:?}"
        );
    }
    let corners: Vec<[f64; 2]> = quad
        .corners_world()
        .iter()
        .map(|(c, _)| camera.project(c, SIZE).expect("corner in front").0)
        .collect();
    let min = |i: usize| corners.iter().map(|c| c[i]).fold(f64::MAX, f64::min) - 2.0;
    let max = |i: usize| corners.iter().map(|c| c[i]).fold(f64::MIN, f64::max) + 2.0;
    let (x0, x1, y0, y1) = (min(0), max(0), min(1), max(1));
    let mut inside = 0;
    for y in 0..SIZE.1 {
        for x in 0..SIZE.0 {
            let p = image.pixel(x, y).expect("pixel");
            let (fx, fy) = (f64::from(x) + 0.5, f64::from(y) + 0.5);
            if fx < x0 || fx > x1 || fy < y0 || fy > y1 {
                assert!(
                    channel_diff(p, bg) <= 1,
                    "{what}: pixel {x},{y} outside the panel is {p:?}, background {bg:?}"
                );
            } else {
                inside += 1;
            }
        }
    }
    assert!(
        inside > 1000,
        "{what}: the panel covers only {inside} pixels"
    );
}

#[test]
fn textured_panel_lands_where_it_projects_in_mono_and_stereo() {
    let mut r = renderer();
    require_stereo(&mut r);
    let id = PanelId(7);
    let quad = panel(id);
    let mut draw = DrawList::default();
    draw.panels.push(quad);
    let camera = ViewCamera::look_at(Point3::new(0.0, 0.0, 1.0), Point3::new(2.0, 0.0, 1.0));
    let view = camera.frame(SIZE).expect("view");
    let blank = mono(&mut r, &DrawList::default(), &view);

    // No texture yet: skipped.
    assert_eq!(differing(&mono(&mut r, &draw, &view), &blank, 0), 0);

    let texture = quadrant_texture(&r);
    r.renderer_mut()
        .set_panel_texture(id, &texture)
        .expect("mono texture");
    let image = mono(&mut r, &draw, &view);
    check_panel(&image, &camera, &quad, "mono");

    let stereo_renderer = r.stereo_renderer_mut().expect("stereo renderer");
    stereo_renderer
        .set_panel_texture(id, &texture)
        .expect("stereo texture");
    let cams = eyes(&camera);
    let layers = stereo(&mut r, &draw, &frames(&cams));
    check_panel(&layers[0], &cams[0], &quad, "left eye");
    check_panel(&layers[1], &cams[1], &quad, "right eye");

    // Removed: skipped again.
    assert!(r.renderer_mut().remove_panel_texture(id));
    assert!(!r.renderer_mut().remove_panel_texture(id));
    assert_eq!(differing(&mono(&mut r, &draw, &view), &blank, 0), 0);
}

#[test]
fn panel_is_hidden_behind_an_opaque_mesh() {
    let mut r = renderer();
    let id = PanelId(3);
    let quad = panel(id);
    let texture = quadrant_texture(&r);
    r.renderer_mut()
        .set_panel_texture(id, &texture)
        .expect("texture");
    let camera = ViewCamera::look_at(Point3::new(0.0, 0.0, 1.0), Point3::new(2.0, 0.0, 1.0));
    let view = camera.frame(SIZE).expect("view");
    // An opaque 0.1 m cube between the eye and the panel's centre.
    let mut draw = DrawList::default();
    let cube = srgb([0.1, 0.1, 0.1], 1.0);
    draw.items.push(orcestra_render::DrawItem {
        mesh: orcestra_render::MeshRef::Primitive(orcestra_render::mesh::Primitive::Cube),
        world_from_mesh: nalgebra::Matrix4::new_translation(&Vector3::new(1.0, 0.0, 1.0))
            .prepend_scaling(0.05)
            .cast::<f32>(),
        color: cube,
        shading: 0.0,
    });
    draw.panels.push(quad);
    let image = mono(&mut r, &draw, &view);
    let (_, _, centre) = pixel_at(&image, &camera, &quad.world_at_uv([0.5, 0.5]));
    assert!(
        QUADRANTS.iter().all(|q| !near(centre, *q, 30)),
        "the panel shows through the cube: {centre:?}"
    );
    let (_, _, corner) = pixel_at(&image, &camera, &quad.world_at_uv([0.1, 0.1]));
    assert!(near(corner, QUADRANTS[0], 3), "{corner:?}");
    r.renderer_mut().remove_panel_texture(id);
}

#[test]
fn bad_panel_texture_is_a_typed_error() {
    let mut r = renderer();
    let gpu = r.gpu();
    let texture = gpu.device.create_texture(&wgpu::TextureDescriptor {
        label: Some("not sampleable"),
        size: wgpu::Extent3d {
            width: 4,
            height: 4,
            depth_or_array_layers: 1,
        },
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format: wgpu::TextureFormat::Rgba8UnormSrgb,
        usage: wgpu::TextureUsages::RENDER_ATTACHMENT,
        view_formats: &[],
    });
    let view = texture.create_view(&Default::default());
    let e = r.renderer_mut().set_panel_texture(PanelId(1), &view);
    assert!(matches!(e, Err(RenderError::PanelTexture(_))), "{e:?}");
}

#[test]
fn multiview_without_the_feature_is_a_typed_error_and_kinds_do_not_mix() {
    let r = renderer();
    let gpu = r.gpu();
    let (device, queue) = pollster::block_on(gpu.adapter.request_device(&wgpu::DeviceDescriptor {
        label: Some("no multiview"),
        required_features: wgpu::Features::empty(),
        ..Default::default()
    }))
    .expect("plain device");
    let e = Renderer::new_multiview(&device, &queue, OFFSCREEN_FORMAT, 4);
    match e {
        Err(RenderError::MultiviewUnsupported { missing, .. }) => {
            assert!(missing.contains(wgpu::Features::MULTIVIEW), "{missing:?}");
        }
        other => panic!("expected MultiviewUnsupported, got {other:?}"),
    }
    // The mono shaders need no MULTIVIEW: a frame with a panel on the plain device.
    let mut plain = Renderer::new(&device, &queue, OFFSCREEN_FORMAT, 4);
    let plain_targets = orcestra_render::FrameTargets::new(&device, OFFSCREEN_FORMAT, 4, SIZE);
    let plain_colour = device.create_texture(&wgpu::TextureDescriptor {
        label: Some("plain colour"),
        size: wgpu::Extent3d {
            width: SIZE.0,
            height: SIZE.1,
            depth_or_array_layers: 1,
        },
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format: OFFSCREEN_FORMAT,
        usage: wgpu::TextureUsages::RENDER_ATTACHMENT,
        view_formats: &[],
    });
    let plain_view = plain_colour.create_view(&Default::default());
    let panel_texture = device.create_texture(&wgpu::TextureDescriptor {
        label: Some("plain panel"),
        size: wgpu::Extent3d {
            width: 4,
            height: 4,
            depth_or_array_layers: 1,
        },
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format: wgpu::TextureFormat::Rgba8UnormSrgb,
        usage: wgpu::TextureUsages::TEXTURE_BINDING,
        view_formats: &[],
    });
    plain
        .set_panel_texture(PanelId(1), &panel_texture.create_view(&Default::default()))
        .expect("panel texture");
    let mut draw = DrawList::default();
    draw.panels.push(panel(PanelId(1)));
    let camera = ViewCamera::look_at(Point3::new(0.0, 0.0, 1.0), Point3::new(2.0, 0.0, 1.0));
    let mut encoder =
        device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: None });
    let stats = plain
        .render(
            &mut encoder,
            &plain_targets.target(&plain_view),
            &camera.frame(SIZE).expect("view"),
            &draw,
        )
        .expect("mono frame on a device without multiview");
    assert_eq!(stats.panels, 1);
    queue.submit(Some(encoder.finish()));
    device
        .poll(wgpu::PollType::wait_indefinitely())
        .expect("poll");

    // A mono renderer refuses a stereo target, a stereo one a mono target.
    let mono_renderer = Renderer::new(&gpu.device, &gpu.queue, OFFSCREEN_FORMAT, 1);
    let stereo_renderer = Renderer::new_multiview(&gpu.device, &gpu.queue, OFFSCREEN_FORMAT, 1)
        .unwrap_or_else(|e| panic!("multiview on {}: {e}", gpu.adapter_description()));
    assert_eq!(stereo_renderer.view_count(), 2);
    let targets = StereoTargets::new(&gpu.device, OFFSCREEN_FORMAT, 1, SIZE);
    let colour = gpu.device.create_texture(&wgpu::TextureDescriptor {
        label: Some("stereo colour"),
        size: wgpu::Extent3d {
            width: SIZE.0,
            height: SIZE.1,
            depth_or_array_layers: 2,
        },
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format: OFFSCREEN_FORMAT,
        usage: wgpu::TextureUsages::RENDER_ATTACHMENT,
        view_formats: &[],
    });
    let colour_view = StereoTargets::array_view(&colour);
    let mut encoder = gpu
        .device
        .create_command_encoder(&wgpu::CommandEncoderDescriptor { label: None });
    let e = mono_renderer.encode_stereo(&mut encoder, &targets.target(&colour_view));
    assert!(matches!(e, Err(RenderError::TargetMismatch(_))), "{e:?}");
    let mono_targets = orcestra_render::FrameTargets::new(&gpu.device, OFFSCREEN_FORMAT, 1, SIZE);
    let e = stereo_renderer.encode(&mut encoder, &mono_targets.target(&colour_view));
    assert!(matches!(e, Err(RenderError::TargetMismatch(_))), "{e:?}");
    // A stereo target whose colour has the wrong format.
    let wrong = Renderer::new_multiview(
        &gpu.device,
        &gpu.queue,
        wgpu::TextureFormat::Bgra8UnormSrgb,
        1,
    )
    .expect("multiview");
    let e = wrong.encode_stereo(&mut encoder, &targets.target(&colour_view));
    assert!(matches!(e, Err(RenderError::TargetMismatch(_))), "{e:?}");
    drop(encoder);
}
