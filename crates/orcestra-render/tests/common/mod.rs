//! Shared helpers of the picture tests: one headless renderer per test binary, the default
//! scene, colour matching with shading, and reference images with a tolerance.

#![allow(dead_code, unused_imports)]

use std::path::Path;
use std::sync::{Mutex, MutexGuard, OnceLock};

use nalgebra::Point3;
use orcestra_plan::Scene;
use orcestra_render::{DrawList, OffscreenRenderer, RgbaImage, ViewCamera};
pub use orcestra_test_support::{channel_diff, default_scene, looks_like, workspace};

/// Install hint shown when no adapter is found.
pub const INSTALL_HINT: &str = "install Mesa's software Vulkan driver: \
    `apt-get install -y mesa-vulkan-drivers libvulkan1` (cargo xtask test does this as root)";

static RENDERER: OnceLock<Mutex<OffscreenRenderer>> = OnceLock::new();

/// The shared offscreen renderer. No adapter is a failure, never a silent pass: under CI
/// (env `CI` set) it says so loudly; elsewhere it fails with the same install hint.
pub fn renderer() -> MutexGuard<'static, OffscreenRenderer> {
    RENDERER
        .get_or_init(|| match OffscreenRenderer::new() {
            Ok(r) => Mutex::new(r),
            Err(e) if std::env::var_os("CI").is_some() => {
                panic!(
                    "CI: the render tests need a GPU adapter and found none: {e}. {INSTALL_HINT}"
                )
            }
            Err(e) => panic!("no GPU adapter for the render tests: {e}. {INSTALL_HINT}"),
        })
        .lock()
        .unwrap_or_else(|poisoned| poisoned.into_inner())
}

/// Renders and returns the image.
pub fn render(draw: &DrawList, camera: &ViewCamera, size: (u32, u32)) -> RgbaImage {
    let (image, _) = renderer()
        .render(draw, camera, size)
        .unwrap_or_else(|e| panic!("render failed: {e}"));
    image
}

/// The scene's own pinhole camera.
pub fn scene_camera(scene: &Scene) -> ViewCamera {
    ViewCamera::from_scene_camera(scene.camera.as_ref().expect("default scene has a camera"))
}

/// Pixel under a world point.
pub fn pixel_at(
    image: &RgbaImage,
    camera: &ViewCamera,
    world: &Point3<f64>,
) -> (u32, u32, [u8; 4]) {
    let size = (image.width, image.height);
    let ([x, y], _) = camera
        .project(world, size)
        .unwrap_or_else(|| panic!("{world:?} is behind the camera"));
    assert!(
        x >= 0.0 && y >= 0.0 && x < f64::from(image.width) && y < f64::from(image.height),
        "{world:?} projects outside the image at ({x:.1}, {y:.1})"
    );
    let (px, py) = (x as u32, y as u32);
    (px, py, image.pixel(px, py).expect("inside"))
}

/// Pixels within `radius` of `(x, y)` (inside the image).
pub fn window(image: &RgbaImage, x: u32, y: u32, radius: u32) -> Vec<[u8; 4]> {
    let mut out = Vec::new();
    for yy in y.saturating_sub(radius)..=(y + radius) {
        for xx in x.saturating_sub(radius)..=(x + radius) {
            if let Some(p) = image.pixel(xx, yy) {
                out.push(p);
            }
        }
    }
    out
}

/// Per-channel tolerance of the reference comparison (lavapipe/llvmpipe rounding, MSAA
/// edge coverage).
pub const REFERENCE_TOLERANCE: u8 = 24;
/// Largest fraction of pixels allowed beyond the tolerance.
pub const REFERENCE_MAX_FRACTION: f64 = 0.01;

/// Compares with `tests/reference/NAME.png`; `ORCESTRA_BLESS=1` rewrites the reference.
/// A failing comparison writes the actual image beside the target folder for inspection.
pub fn check_reference(name: &str, image: &RgbaImage) {
    let reference = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/reference")
        .join(format!("{name}.png"));
    if std::env::var("ORCESTRA_BLESS").is_ok_and(|v| v == "1") {
        assert!(
            std::env::var_os("CI").is_none(),
            "ORCESTRA_BLESS under CI would make the reference comparison pass by construction"
        );
        image
            .save_png(&reference)
            .unwrap_or_else(|e| panic!("blessing {name}: {e}"));
        eprintln!("blessed {}", reference.display());
        return;
    }
    let expected = RgbaImage::load_png(&reference).unwrap_or_else(|e| {
        panic!(
            "reference image missing or unreadable ({e}); run with ORCESTRA_BLESS=1 to create it"
        )
    });
    let actual_path = std::env::temp_dir().join(format!("orcestra-actual-{name}.png"));
    let diff = image.diff(&expected, REFERENCE_TOLERANCE);
    let Some(diff) = diff else {
        let _ = image.save_png(&actual_path);
        panic!(
            "{name}: size {}x{} differs from the reference {}x{} (actual: {})",
            image.width,
            image.height,
            expected.width,
            expected.height,
            actual_path.display()
        );
    };
    if diff.fraction() > REFERENCE_MAX_FRACTION {
        let _ = image.save_png(&actual_path);
        panic!(
            "{name}: {:.2} % of pixels differ by more than {REFERENCE_TOLERANCE} (max diff {}); \
             actual image: {}; if the change is intended, rerun with ORCESTRA_BLESS=1",
            100.0 * diff.fraction(),
            diff.max_channel_diff,
            actual_path.display()
        );
    }
}
