//! `xr`: the headset's frame budget. CPU time to prepare and record one stereo frame of the
//! default scene with everything an operator sees at once — the robots, a previewed plan
//! (trail, ghosts, waypoints), a reach volume, the controller ray and teach marker, the four
//! world-space panels — for both eyes in one multiview pass: the draw list
//! (`orcestra_xr::overlay::draw_list` + the panel quads), `Renderer::prepare_stereo` and
//! `encode_stereo` into a command buffer. Quest 3 at 90 Hz leaves 11.1 ms per frame; the
//! target is ≤ 2 ms median. For information: the lavapipe time to execute that frame, and
//! the time to lay out and paint the panels when they change.
//!
//! `cargo run --release -p orcestra-bench -- xr --json`

use std::time::Instant;

use anyhow::{Context, Result, ensure};
use nalgebra::{Isometry3, Point3};
use orcestra_operator::{Operator, OperatorStep};
use orcestra_render::{FrameView, Gpu, Renderer, SceneDrawer, StereoTargets};
use serde::Serialize;

use crate::render::percentile;

/// Options of the `xr` benchmark.
#[derive(clap::Args)]
pub struct Args {
    /// Print JSON instead of a summary.
    #[arg(long)]
    pub json: bool,
    /// Timed frames (CPU).
    #[arg(long, default_value_t = 300)]
    pub frames: usize,
    /// Timed frames executed on the adapter (information).
    #[arg(long, default_value_t = 10)]
    pub gpu_frames: usize,
    /// Per-eye width, pixels (Quest 3 recommends 2064 × 2208; lavapipe is slow at that).
    #[arg(long, default_value_t = 1024)]
    pub eye_width: u32,
    /// Per-eye height, pixels.
    #[arg(long, default_value_t = 1024)]
    pub eye_height: u32,
}

#[derive(Debug, Serialize)]
struct Report {
    /// Median CPU time to prepare and record one stereo frame, ms (target ≤ 2).
    stereo_frame_cpu_median_ms: f64,
    /// 99th percentile of the same, ms.
    stereo_frame_cpu_p99_ms: f64,
    /// Median of the draw list alone (scene, overlays, ray, panel quads), ms.
    draw_list_median_ms: f64,
    /// Median of prepare_stereo + encode_stereo, ms.
    record_median_ms: f64,
    /// Median time lavapipe takes to execute one stereo frame, ms (information).
    lavapipe_stereo_frame_median_ms: f64,
    /// Median time to lay out and paint all four panels (only when they change), ms.
    panel_paint_median_ms: f64,
    adapter: String,
    frames: usize,
    gpu_frames: usize,
    eye_width: u32,
    eye_height: u32,
    instances: usize,
    panels: usize,
    draw_calls: usize,
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    percentile(&v, 0.5)
}

/// The operator with a second UR3 placed on the table (the desktop test's), a previewed
/// plan and its reach shown.
fn busy_operator() -> Result<Operator> {
    let mut op = Operator::new(orcestra_plan::default_scene(), None)?;
    for step in [
        OperatorStep::Place {
            model: "ur3".into(),
            x: 0.45,
            y: -0.25,
            yaw: 0.0,
        },
        OperatorStep::AddWaypoint([0.72, -0.20, 1.0]),
        OperatorStep::AddWaypoint([0.70, -0.05, 0.95]),
        OperatorStep::AddWaypoint([0.62, -0.25, 0.92]),
        OperatorStep::Preview,
        OperatorStep::ShowReach("ur3_2".into()),
    ] {
        op.apply(step.clone())
            .map_err(|e| anyhow::anyhow!("{step:?}: {}", e.chain()))?;
    }
    Ok(op)
}

/// Both eyes of a head standing where the headset starts, 63 mm apart, ±45° symmetric FOV.
fn eye_views(anchor: &Isometry3<f64>) -> [FrameView; 2] {
    [-0.0315, 0.0315].map(|x| {
        let stage_from_eye = Isometry3::translation(x, 1.6, 0.0);
        FrameView {
            view_from_world: orcestra_xr::frames::view_from_world(&stage_from_eye, anchor),
            projection: orcestra_render::camera::perspective_from_fov(
                -0.785, 0.785, 0.785, -0.785, 0.05, 100.0,
            )
            .cast::<f32>(),
        }
    })
}

/// Runs the benchmark.
pub fn run(args: &Args) -> Result<()> {
    ensure!(
        args.frames > 0 && args.eye_width > 0 && args.eye_height > 0,
        "nothing to time"
    );
    let gpu = Gpu::headless().context("a GPU adapter (lavapipe on CPU machines)")?;
    gpu.check_stereo(1).context("multiview on this adapter")?;
    let adapter = gpu.adapter_description();
    let format = wgpu::TextureFormat::Rgba8UnormSrgb;
    let size = (args.eye_width, args.eye_height);
    let mut renderer = Renderer::new_multiview(&gpu.device, &gpu.queue, format, 1)?;
    let targets = StereoTargets::new(&gpu.device, format, 1, size);
    let color = gpu.device.create_texture(&wgpu::TextureDescriptor {
        label: Some("bench eyes"),
        size: wgpu::Extent3d {
            width: size.0,
            height: size.1,
            depth_or_array_layers: 2,
        },
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format,
        usage: wgpu::TextureUsages::RENDER_ATTACHMENT,
        view_formats: &[],
    });
    let color_view = StereoTargets::array_view(&color);
    let op = busy_operator()?;
    let view = op.view();
    let anchor = orcestra_xr::app::default_anchor(&view.scene);
    let views = eye_views(&anchor);
    let mut panels = orcestra_xr::panels::XrPanels::new(&gpu.device, &mut renderer, &anchor, None);
    let status = orcestra_panels::PanelStatus {
        mode: orcestra_panels::Mode::Vr,
        line: "mode: vr".into(),
        voice: None,
    };
    // The panels settle over a few passes; then time a full repaint (forced by the hit).
    let mut paint = Vec::new();
    for i in 0..8 {
        let hit = orcestra_xr::panels::PanelHit {
            kind: orcestra_panels::PanelKind::Command,
            uv: [0.1 + 0.05 * i as f64, 0.5],
            distance: 0.5,
        };
        let t = Instant::now();
        panels.run(&gpu.device, &gpu.queue, &view, Some(hit), false, &status);
        gpu.device.poll(wgpu::PollType::wait_indefinitely())?;
        paint.push(t.elapsed().as_secs_f64() * 1e3);
    }
    let mut interaction = orcestra_xr::interaction::Interaction::default();
    interaction.tool = orcestra_xr::interaction::XrTool::Teach;
    // The right controller at the hip, pointing at the UR3's table.
    let aim = anchor
        * Isometry3::face_towards(
            &Point3::new(0.2, 1.1, -0.3),
            &Point3::new(0.2, 0.2, -1.5),
            &nalgebra::Vector3::y(),
        );
    let aim = aim * Isometry3::rotation(nalgebra::Vector3::y() * std::f64::consts::PI);
    let mut drawer = SceneDrawer::new(None);
    let (mut total, mut lists, mut records, mut gpu_ms) =
        (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    let mut stats = None;
    let warmup = 5;
    for i in 0..warmup + args.frames + args.gpu_frames {
        let t0 = Instant::now();
        let mut draw =
            orcestra_xr::overlay::draw_list(&mut drawer, &view, &interaction, Some(aim), false);
        panels.draw(&mut draw);
        let t1 = Instant::now();
        let mut encoder = gpu
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("bench"),
            });
        let target = targets.target(&color_view);
        let s = renderer.render_stereo(&mut encoder, &target, [&views[0], &views[1]], &draw)?;
        let commands = encoder.finish();
        let t2 = Instant::now();
        gpu.queue.submit([commands]);
        if i >= warmup + args.frames {
            gpu.device.poll(wgpu::PollType::wait_indefinitely())?;
            gpu_ms.push(t2.elapsed().as_secs_f64() * 1e3);
        } else if i >= warmup {
            total.push((t2 - t0).as_secs_f64() * 1e3);
            lists.push((t1 - t0).as_secs_f64() * 1e3);
            records.push((t2 - t1).as_secs_f64() * 1e3);
            // Keep the queue from piling up: wait every few frames, untimed.
            if i % 8 == 0 {
                gpu.device.poll(wgpu::PollType::wait_indefinitely())?;
            }
        }
        stats = Some(s);
    }
    let s = stats.context("no frame")?;
    let mut sorted_total = total.clone();
    sorted_total.sort_by(f64::total_cmp);
    let report = Report {
        stereo_frame_cpu_median_ms: percentile(&sorted_total, 0.5),
        stereo_frame_cpu_p99_ms: percentile(&sorted_total, 0.99),
        draw_list_median_ms: median(lists),
        record_median_ms: median(records),
        lavapipe_stereo_frame_median_ms: median(gpu_ms),
        panel_paint_median_ms: median(paint[3..].to_vec()),
        adapter,
        frames: args.frames,
        gpu_frames: args.gpu_frames,
        eye_width: size.0,
        eye_height: size.1,
        instances: s.instances,
        panels: s.panels,
        draw_calls: s.draw_calls,
    };
    if args.json {
        println!("{}", serde_json::to_string(&report)?);
    } else {
        println!(
            "stereo frame CPU: median {:.3} ms, p99 {:.3} ms (draw list {:.3}, record {:.3}); \
             lavapipe {:.1} ms per stereo frame at {}x{} per eye; panels repaint {:.1} ms; \
             {} instances, {} panels, {} draw calls ({})",
            report.stereo_frame_cpu_median_ms,
            report.stereo_frame_cpu_p99_ms,
            report.draw_list_median_ms,
            report.record_median_ms,
            report.lavapipe_stereo_frame_median_ms,
            size.0,
            size.1,
            report.panel_paint_median_ms,
            report.instances,
            report.panels,
            report.draw_calls,
            report.adapter
        );
    }
    Ok(())
}
