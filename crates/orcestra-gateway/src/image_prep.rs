//! Preparing the headset view for the VLM: a bounded pixel count, both sides multiples of 32.
//!
//! Qwen3-VL's vision encoder works on 32-pixel patches (16-pixel patches merged 2 × 2) and
//! resizes any other size itself. Resizing here, to a size it keeps as is, makes the mapping
//! between the image the model saw and the operator's image deterministic:
//!
//! * the target size is `round(side · s / 32) · 32` per side (at least 32) with
//!   `s = min(1, sqrt(budget / (w · h)))`, then shrunk by 32 on the longer side until the
//!   area fits the budget ([`target_size`], pure arithmetic that clients share: it lives in
//!   `orcestra-gateway-api`);
//! * the whole image is scaled (no crop, no padding), so a normalized 0–1000 coordinate means
//!   the same point in both images, and a pixel coordinate maps back by `w_original / w_sent`
//!   per axis;
//! * an image that already has the target size is sent byte for byte (no re-encode);
//!   anything else is decoded (image crate), resampled with an antialiased bilinear
//!   convolution (fast_image_resize) and sent as JPEG (jpeg-encoder, quality
//!   [`JPEG_QUALITY`]).

use std::io::Cursor;

use bytes::Bytes;
use fast_image_resize as fir;
use image::{ImageReader, Limits};

/// JPEG quality of a resized image.
pub const JPEG_QUALITY: u8 = 90;
/// Largest width or height the gateway decodes.
pub const MAX_DECODE_SIDE: u32 = 16_384;
/// Largest decoding allocation, bytes.
pub const MAX_DECODE_ALLOC: u64 = 512 * 1024 * 1024;
pub use orcestra_gateway_api::image_size::{PATCH, target_size};

/// Image formats the gateway takes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ImageFormat {
    /// JPEG (`image/jpeg`).
    Jpeg,
    /// PNG (`image/png`).
    Png,
}

impl ImageFormat {
    /// The MIME type.
    pub fn mime(self) -> &'static str {
        match self {
            ImageFormat::Jpeg => "image/jpeg",
            ImageFormat::Png => "image/png",
        }
    }

    /// The usual file extension.
    pub fn extension(self) -> &'static str {
        match self {
            ImageFormat::Jpeg => "jpg",
            ImageFormat::Png => "png",
        }
    }

    /// The format of a MIME type (`image/jpeg`, `image/jpg`, `image/png`), parameters ignored.
    pub fn from_mime(mime: &str) -> Option<Self> {
        let essence = mime
            .split(';')
            .next()
            .unwrap_or("")
            .trim()
            .to_ascii_lowercase();
        match essence.as_str() {
            "image/jpeg" | "image/jpg" | "image/pjpeg" => Some(ImageFormat::Jpeg),
            "image/png" => Some(ImageFormat::Png),
            _ => None,
        }
    }

    /// The format the bytes start with (magic numbers).
    pub fn sniff(bytes: &[u8]) -> Option<Self> {
        if bytes.starts_with(&[0xFF, 0xD8, 0xFF]) {
            Some(ImageFormat::Jpeg)
        } else if bytes.starts_with(b"\x89PNG\r\n\x1a\n") {
            Some(ImageFormat::Png)
        } else {
            None
        }
    }

    fn to_image(self) -> image::ImageFormat {
        match self {
            ImageFormat::Jpeg => image::ImageFormat::Jpeg,
            ImageFormat::Png => image::ImageFormat::Png,
        }
    }
}

/// Why an image could not be prepared.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum ImageError {
    /// The bytes are not a decodable JPEG/PNG, or exceed the decoding limits.
    #[error("the image does not decode: {0}")]
    Undecodable(String),
    /// The image has a zero side.
    #[error("the image is empty ({width}×{height})")]
    Empty {
        /// Width.
        width: u32,
        /// Height.
        height: u32,
    },
}

/// The image as it goes to the VLM.
#[derive(Debug, Clone, PartialEq)]
pub struct PreparedImage {
    /// Encoded bytes as sent.
    pub bytes: Bytes,
    /// Their format.
    pub format: ImageFormat,
    /// Size of the operator's image, pixels.
    pub original_size: (u32, u32),
    /// Size of the image sent, pixels (both multiples of 32).
    pub sent_size: (u32, u32),
    /// Whether it was resampled (else sent byte for byte).
    pub resized: bool,
}

/// What an image needs: its size and the size it is sent at (from the header alone).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ImagePlan {
    /// Size of the operator's image, pixels.
    pub original_size: (u32, u32),
    /// Size it is sent at ([`target_size`]).
    pub target_size: (u32, u32),
}

impl ImagePlan {
    /// Whether the image must be resampled (else it is sent byte for byte).
    pub fn needs_resize(&self) -> bool {
        self.original_size != self.target_size
    }
}

/// Width and height from the image header, without decoding pixels.
pub fn dimensions(bytes: &[u8], format: ImageFormat) -> Result<(u32, u32), ImageError> {
    let mut reader = ImageReader::with_format(Cursor::new(bytes), format.to_image());
    reader.limits(limits());
    reader
        .into_dimensions()
        .map_err(|e| ImageError::Undecodable(e.to_string()))
}

fn limits() -> Limits {
    let mut limits = Limits::default();
    limits.max_image_width = Some(MAX_DECODE_SIDE);
    limits.max_image_height = Some(MAX_DECODE_SIDE);
    limits.max_alloc = Some(MAX_DECODE_ALLOC);
    limits
}

/// Reads the header and decides the size sent: cheap, fine on the async runtime.
pub fn plan(bytes: &[u8], format: ImageFormat, budget: u64) -> Result<ImagePlan, ImageError> {
    let (width, height) = dimensions(bytes, format)?;
    if width == 0 || height == 0 {
        return Err(ImageError::Empty { width, height });
    }
    Ok(ImagePlan {
        original_size: (width, height),
        target_size: target_size(width, height, budget),
    })
}

/// The image sent byte for byte (when [`ImagePlan::needs_resize`] is false).
pub fn unchanged(bytes: Bytes, format: ImageFormat, plan: ImagePlan) -> PreparedImage {
    PreparedImage {
        bytes,
        format,
        original_size: plan.original_size,
        sent_size: plan.original_size,
        resized: false,
    }
}

/// Decodes, resamples to the plan's target size (bilinear convolution, antialiased) and
/// encodes as JPEG. CPU work (tens of ms for a megapixel view): call it off the runtime.
pub fn resize(
    bytes: &[u8],
    format: ImageFormat,
    plan: ImagePlan,
) -> Result<PreparedImage, ImageError> {
    let mut reader = ImageReader::with_format(Cursor::new(bytes), format.to_image());
    reader.limits(limits());
    let rgb = reader
        .decode()
        .map_err(|e| ImageError::Undecodable(e.to_string()))?
        .into_rgb8();
    let (w, h) = rgb.dimensions();
    let (tw, th) = plan.target_size;
    let source = fir::images::ImageRef::new(w, h, rgb.as_raw(), fir::PixelType::U8x3)
        .map_err(|e| ImageError::Undecodable(format!("resampling: {e}")))?;
    let mut target = fir::images::Image::new(tw, th, fir::PixelType::U8x3);
    let options = fir::ResizeOptions::new()
        .resize_alg(fir::ResizeAlg::Convolution(fir::FilterType::Bilinear));
    fir::Resizer::new()
        .resize(&source, &mut target, &options)
        .map_err(|e| ImageError::Undecodable(format!("resampling: {e}")))?;
    let (ew, eh) = (
        u16::try_from(tw).map_err(|_| ImageError::Undecodable("target too wide".into()))?,
        u16::try_from(th).map_err(|_| ImageError::Undecodable("target too tall".into()))?,
    );
    let mut out = Vec::with_capacity(target.buffer().len() / 6);
    jpeg_encoder::Encoder::new(&mut out, JPEG_QUALITY)
        .encode(target.buffer(), ew, eh, jpeg_encoder::ColorType::Rgb)
        .map_err(|e| ImageError::Undecodable(format!("re-encoding failed: {e}")))?;
    Ok(PreparedImage {
        bytes: Bytes::from(out),
        format: ImageFormat::Jpeg,
        original_size: (w, h),
        sent_size: (tw, th),
        resized: true,
    })
}

/// Prepares an image for the VLM under a pixel `budget` (see the module docs): [`plan`],
/// then [`unchanged`] or [`resize`].
pub fn prepare(
    bytes: Bytes,
    format: ImageFormat,
    budget: u64,
) -> Result<PreparedImage, ImageError> {
    let plan = plan(&bytes, format, budget)?;
    if plan.needs_resize() {
        resize(&bytes, format, plan)
    } else {
        Ok(unchanged(bytes, format, plan))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn png(width: u32, height: u32) -> Vec<u8> {
        let img = image::RgbImage::from_fn(width, height, |x, y| {
            image::Rgb([(x % 256) as u8, (y % 256) as u8, 128])
        });
        let mut out = Vec::new();
        img.write_to(&mut Cursor::new(&mut out), image::ImageFormat::Png)
            .unwrap();
        out
    }

    const DEFAULT_BUDGET: u64 = crate::config::DEFAULT_MAX_IMAGE_PIXELS;

    #[test]
    fn images_of_the_right_size_pass_through_and_others_are_resized() {
        let same = png(64, 96);
        let p = prepare(Bytes::from(same.clone()), ImageFormat::Png, DEFAULT_BUDGET).unwrap();
        assert!(!p.resized);
        assert_eq!(p.bytes, same);

        let odd = png(100, 70);
        let p = prepare(Bytes::from(odd), ImageFormat::Png, DEFAULT_BUDGET).unwrap();
        assert!(p.resized);
        assert_eq!(p.sent_size, (96, 64));
        assert_eq!(p.original_size, (100, 70));
        assert_eq!(ImageFormat::sniff(&p.bytes), Some(ImageFormat::Jpeg));
        assert_eq!(dimensions(&p.bytes, ImageFormat::Jpeg).unwrap(), (96, 64));
    }

    #[test]
    fn garbage_is_undecodable_not_a_panic() {
        let png_garbage = Bytes::from_static(b"\x89PNG\r\n\x1a\nnope");
        assert!(prepare(png_garbage, ImageFormat::Png, 1000).is_err());
        let jpeg_garbage = Bytes::from_static(&[0xFF, 0xD8, 0xFF, 0, 1, 2]);
        assert!(prepare(jpeg_garbage, ImageFormat::Jpeg, 1000).is_err());
        // A valid header over garbage pixels: the plan succeeds, the resize fails cleanly.
        let mut truncated = png(200, 100);
        truncated.truncate(60);
        let plan = plan(&truncated, ImageFormat::Png, 1024).unwrap();
        assert!(plan.needs_resize());
        assert!(resize(&truncated, ImageFormat::Png, plan).is_err());
        assert_eq!(ImageFormat::sniff(b"GIF89a"), None);
        assert_eq!(
            ImageFormat::from_mime("image/JPEG; q=1"),
            Some(ImageFormat::Jpeg)
        );
    }
}
