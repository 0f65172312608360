//! The size the gateway sends the headset view to the VLM at: a bounded pixel count, both
//! sides multiples of 32.
//!
//! Qwen3-VL's vision encoder works on 32-pixel patches (16-pixel patches merged 2 × 2) and
//! resizes any other size itself. The gateway resizes to a size the model keeps as is, so the
//! mapping between the image the model saw and the operator's image is deterministic: the
//! target size is `round(side · s / 32) · 32` per side (at least 32) with
//! `s = min(1, sqrt(budget / (w · h)))`, then shrunk by 32 on the longer side until the area
//! fits the budget. A client that renders its view at [`target_size`] under the gateway's
//! budget has it sent byte for byte (the resampling itself is the server's).

/// Patch size the sides are a multiple of.
pub const PATCH: u32 = 32;

/// The gateway's default pixel budget for the image sent to the VLM (`max_image_pixels`).
pub const DEFAULT_MAX_IMAGE_PIXELS: u64 = 1280 * 1280;

/// The size an image of `width × height` is sent at under a pixel `budget` (see the module
/// docs): both sides multiples of 32, at least 32, area ≤ max(budget, 32²).
pub fn target_size(width: u32, height: u32, budget: u64) -> (u32, u32) {
    let budget = budget.max(u64::from(PATCH * PATCH));
    let (w, h) = (f64::from(width.max(1)), f64::from(height.max(1)));
    let area = w * h;
    let scale = if area > budget as f64 {
        (budget as f64 / area).sqrt()
    } else {
        1.0
    };
    let round = |side: f64| -> u32 {
        let patches = (side * scale / f64::from(PATCH)).round().max(1.0);
        // Sides are bounded by the server's decoding limit in practice; saturate anyway.
        (patches.min(f64::from(u32::MAX / PATCH)) as u32) * PATCH
    };
    let (mut tw, mut th) = (round(w), round(h));
    while u64::from(tw) * u64::from(th) > budget {
        if tw >= th && tw > PATCH {
            tw -= PATCH;
        } else if th > PATCH {
            th -= PATCH;
        } else {
            break;
        }
    }
    (tw, th)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn target_sizes_are_multiples_of_32_within_budget() {
        let budget = DEFAULT_MAX_IMAGE_PIXELS;
        for &(w, h) in &[
            (1920, 1080),
            (4000, 3000),
            (1280, 960),
            (100, 60),
            (1, 1),
            (16_384, 17),
            (3000, 3000),
        ] {
            let (tw, th) = target_size(w, h, budget);
            assert_eq!(tw % 32, 0, "{w}x{h}");
            assert_eq!(th % 32, 0, "{w}x{h}");
            assert!(
                u64::from(tw) * u64::from(th) <= budget,
                "{w}x{h} → {tw}x{th}"
            );
            assert!(tw >= 32 && th >= 32);
        }
        assert_eq!(target_size(1280, 960, budget), (1280, 960));
        assert_eq!(target_size(1920, 1080, budget), (1696, 960));
    }

    #[test]
    fn a_budget_below_one_patch_still_gives_one_patch() {
        assert_eq!(target_size(4000, 3000, 10), (32, 32));
        assert_eq!(target_size(0, 0, 0), (32, 32));
        assert_eq!(target_size(u32::MAX, 1, u64::MAX), (u32::MAX / 32 * 32, 32));
    }
}
