//! The painter renders a panel into its texture on a headless device (lavapipe without a
//! GPU): the read-back picture has text on it.

use orcestra_operator::Operator;
use orcestra_panels::{PANEL_FORMAT, PanelInput, PanelKind, PanelPainter, PanelStatus};
use orcestra_render::Gpu;

#[test]
fn every_panel_is_painted_into_its_texture_with_text() {
    let gpu = Gpu::headless().unwrap_or_else(|e| {
        panic!("no GPU adapter (apt-get install mesa-vulkan-drivers libvulkan1): {e}")
    });
    let view = Operator::new(orcestra_plan::default_scene(), None)
        .expect("the default scene loads")
        .view();
    let mut panels = orcestra_panels::HeadsetPanels::new();
    let mut painter = PanelPainter::new(&gpu.device);
    let status = PanelStatus {
        line: "showing VR".into(),
        ..PanelStatus::default()
    };
    for kind in PanelKind::ALL {
        let out = panels.run(kind, &view, PanelInput::default(), &status);
        assert!(!out.primitives.is_empty(), "{kind:?} draws something");
        let mut encoder = gpu
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor { label: None });
        painter.paint(&gpu.device, &gpu.queue, &mut encoder, out);
        gpu.queue.submit(Some(encoder.finish()));
        let image = painter
            .read_back(&gpu.device, &gpu.queue, kind)
            .expect("the texture reads back");
        assert_eq!([image.width, image.height], kind.size_px());
        assert_eq!(painter.texture(kind).format(), PANEL_FORMAT);
        let colours = image.distinct_colours();
        assert!(colours > 8, "{kind:?}: text is drawn ({colours} colours)");
        let first = image.pixel(0, 0);
        let differing = (0..image.height)
            .flat_map(|y| (0..image.width).map(move |x| (x, y)))
            .filter(|&(x, y)| image.pixel(x, y) != first)
            .count();
        assert!(
            differing > 200,
            "{kind:?}: {differing} pixels differ from the background"
        );
        if let Some(dir) = std::env::var_os("ORCESTRA_PANELS_PNG") {
            let path = std::path::Path::new(&dir).join(format!("{kind:?}.png"));
            image.save_png(&path).expect("the PNG is written");
        }
    }
}
