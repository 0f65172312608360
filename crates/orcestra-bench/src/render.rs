//! `render`: CPU time to prepare one frame of the default scene — build the draw list
//! (floor, tables, objects, the four robots posed by FK from their URDF visuals) and pack and
//! upload the instance data (`Renderer::prepare`), excluding GPU execution — and, for
//! information only, the full offscreen frame time on the adapter found here (Mesa's
//! lavapipe on machines without a GPU: submit, draw, resolve, read back).
//!
//! `--json` prints one object (see [`Report`]); without it, a readable summary.

use std::collections::HashMap;
use std::path::PathBuf;
use std::time::Instant;

use anyhow::{Context, Result, ensure};
use orcestra_plan::Scene;
use orcestra_render::{OffscreenRenderer, Overlays, SceneDrawer, ViewCamera};
use serde::Serialize;

/// Options of the `render` benchmark.
#[derive(clap::Args)]
pub struct Args {
    /// Print JSON instead of a summary.
    #[arg(long)]
    pub json: bool,
    /// Timed frame preparations.
    #[arg(long, default_value_t = 500)]
    pub frames: usize,
    /// Timed full offscreen frames on the adapter (information only).
    #[arg(long, default_value_t = 20)]
    pub gpu_frames: usize,
    /// Image width, pixels.
    #[arg(long, default_value_t = 1280)]
    pub width: u32,
    /// Image height, pixels.
    #[arg(long, default_value_t = 720)]
    pub height: u32,
    /// Scene file (default: `assets/scenes/default.json`).
    #[arg(long)]
    pub scene: Option<PathBuf>,
}

/// The benchmark's result.
#[derive(Debug, Serialize)]
struct Report {
    /// Median CPU time of draw-list build + instance packing and upload, ms (target ≤ 2).
    prepare_frame_median_ms: f64,
    /// 99th percentile of the same, ms.
    prepare_frame_p99_ms: f64,
    /// Median of the draw-list build alone, ms.
    draw_list_median_ms: f64,
    /// Median of `Renderer::prepare` alone, ms.
    upload_median_ms: f64,
    /// Median full offscreen frame on the adapter (prepare, draw, MSAA resolve, readback), ms.
    lavapipe_frame_median_ms: f64,
    /// The adapter that drew (llvmpipe = lavapipe, the CPU).
    adapter: String,
    frames: usize,
    gpu_frames: usize,
    width: u32,
    height: u32,
    instances: usize,
    triangles: u64,
    draw_calls: usize,
}

pub(crate) fn percentile(sorted: &[f64], q: f64) -> f64 {
    if sorted.is_empty() {
        return f64::NAN;
    }
    let i = ((sorted.len() - 1) as f64 * q).round() as usize;
    sorted[i.min(sorted.len() - 1)]
}

fn sorted(mut v: Vec<f64>) -> Vec<f64> {
    v.sort_by(f64::total_cmp);
    v
}

/// Runs the benchmark.
pub fn run(args: &Args) -> Result<()> {
    ensure!(
        args.frames > 0 && args.gpu_frames > 0,
        "--frames and --gpu-frames must be > 0"
    );
    let path = args.scene.clone().unwrap_or_else(|| {
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../assets/scenes/default.json")
    });
    let scene: Scene = orcestra_plan::io::load(&path)
        .with_context(|| format!("loading scene {}", path.display()))?;
    let camera = scene.camera.as_ref().map_or_else(
        || ViewCamera::overview(&scene),
        ViewCamera::from_scene_camera,
    );
    let size = (args.width, args.height);
    let view = camera.frame(size)?;
    let mut offscreen = OffscreenRenderer::new().context("opening a GPU adapter")?;
    let adapter = offscreen.gpu().adapter_description();
    let mut drawer = SceneDrawer::new(path.parent().map(PathBuf::from));
    let states = HashMap::new();
    let overlays = Overlays::default();

    // Warm-up: load the models, upload primitives, grow the buffers.
    let list = drawer.draw_list(&scene, &states, &overlays)?;
    let first = offscreen.renderer_mut().prepare(size, &view, &list);

    let (mut total, mut build, mut upload) = (Vec::new(), Vec::new(), Vec::new());
    for _ in 0..args.frames {
        let t0 = Instant::now();
        let list = drawer.draw_list(&scene, &states, &overlays)?;
        let t1 = Instant::now();
        offscreen.renderer_mut().prepare(size, &view, &list);
        let t2 = Instant::now();
        total.push((t2 - t0).as_secs_f64() * 1e3);
        build.push((t1 - t0).as_secs_f64() * 1e3);
        upload.push((t2 - t1).as_secs_f64() * 1e3);
        // Let the queue hand back its staging memory (not timed).
        let gpu = offscreen.gpu();
        gpu.queue.submit(std::iter::empty());
        let _ = gpu.device.poll(wgpu::PollType::Poll);
    }
    let mut frame_ms = Vec::new();
    let list = drawer.draw_list(&scene, &states, &overlays)?;
    offscreen.render_view(&list, &view, size)?;
    for _ in 0..args.gpu_frames {
        let t = Instant::now();
        offscreen.render_view(&list, &view, size)?;
        frame_ms.push(t.elapsed().as_secs_f64() * 1e3);
    }
    let (total, build, upload, frame_ms) = (
        sorted(total),
        sorted(build),
        sorted(upload),
        sorted(frame_ms),
    );
    let report = Report {
        prepare_frame_median_ms: percentile(&total, 0.5),
        prepare_frame_p99_ms: percentile(&total, 0.99),
        draw_list_median_ms: percentile(&build, 0.5),
        upload_median_ms: percentile(&upload, 0.5),
        lavapipe_frame_median_ms: percentile(&frame_ms, 0.5),
        adapter,
        frames: args.frames,
        gpu_frames: args.gpu_frames,
        width: args.width,
        height: args.height,
        instances: first.instances,
        triangles: first.triangles,
        draw_calls: first.draw_calls,
    };
    if args.json {
        println!("{}", serde_json::to_string_pretty(&report)?);
    } else {
        println!(
            "prepare one frame of {}: median {:.3} ms, p99 {:.3} ms (draw list {:.3} ms, upload {:.3} ms; target ≤ 2 ms)",
            path.display(),
            report.prepare_frame_median_ms,
            report.prepare_frame_p99_ms,
            report.draw_list_median_ms,
            report.upload_median_ms
        );
        println!(
            "{} instances, {} triangles, {} draw calls; full frame {}x{} on {}: median {:.1} ms (information only)",
            report.instances,
            report.triangles,
            report.draw_calls,
            args.width,
            args.height,
            report.adapter,
            report.lavapipe_frame_median_ms
        );
    }
    Ok(())
}
