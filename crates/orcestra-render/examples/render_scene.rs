//! Renders a scene file to a PNG: `cargo run -p orcestra-render --example render_scene --
//! assets/scenes/default.json out.png [WxH] [scene-camera]`.

use std::collections::HashMap;
use std::path::PathBuf;

use orcestra_render::{OffscreenRequest, Overlays, SceneDrawer, ViewCamera, render_png};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let scene_path = PathBuf::from(
        args.get(1)
            .map_or("assets/scenes/default.json", String::as_str),
    );
    let out = PathBuf::from(args.get(2).map_or("scene.png", String::as_str));
    let size = args
        .get(3)
        .and_then(|s| s.split_once('x'))
        .and_then(|(w, h)| Some((w.parse().ok()?, h.parse().ok()?)))
        .unwrap_or((960, 720));
    let text = std::fs::read_to_string(&scene_path)?;
    let scene: orcestra_plan::Scene = serde_json::from_str(&text)?;
    let mut drawer = SceneDrawer::new(scene_path.parent().map(PathBuf::from));
    let draw = drawer.draw_list(&scene, &HashMap::new(), &Overlays::default())?;
    let camera = match (args.get(4).map(String::as_str), &scene.camera) {
        (Some("scene-camera"), Some(c)) => ViewCamera::from_scene_camera(c),
        _ => ViewCamera::overview(&scene),
    };
    let stats = render_png(&OffscreenRequest {
        draw,
        camera,
        size,
        out: out.clone(),
    })?;
    println!("{} → {}: {stats:?}", scene_path.display(), out.display());
    Ok(())
}
