//! RGBA8 images: what offscreen rendering returns, PNG in and out, tolerant comparison.

use std::path::Path;

use crate::RenderError;

/// An 8-bit sRGB RGBA image, rows top to bottom.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct RgbaImage {
    /// Width, pixels.
    pub width: u32,
    /// Height, pixels.
    pub height: u32,
    /// `width * height * 4` bytes.
    pub data: Vec<u8>,
}

/// How two images differ.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ImageDiff {
    /// Pixels with a channel differing by more than the tolerance.
    pub differing: usize,
    /// All pixels.
    pub total: usize,
    /// Largest channel difference seen.
    pub max_channel_diff: u8,
}

impl ImageDiff {
    /// Fraction of differing pixels.
    pub fn fraction(&self) -> f64 {
        self.differing as f64 / self.total.max(1) as f64
    }
}

impl RgbaImage {
    /// The pixel at `(x, y)`, `None` outside.
    pub fn pixel(&self, x: u32, y: u32) -> Option<[u8; 4]> {
        if x >= self.width || y >= self.height {
            return None;
        }
        let i = ((y * self.width + x) * 4) as usize;
        self.data.get(i..i + 4).map(|p| [p[0], p[1], p[2], p[3]])
    }

    /// Number of distinct colours (quantised to 4 bits a channel): a blank image has 1.
    pub fn distinct_colours(&self) -> usize {
        let mut seen = std::collections::HashSet::new();
        for p in self.data.chunks_exact(4) {
            seen.insert((p[0] >> 4, p[1] >> 4, p[2] >> 4));
        }
        seen.len()
    }

    /// Compares with another image of the same size; `None` when the sizes differ.
    pub fn diff(&self, other: &RgbaImage, tolerance: u8) -> Option<ImageDiff> {
        if (self.width, self.height) != (other.width, other.height) {
            return None;
        }
        let mut d = ImageDiff {
            differing: 0,
            total: (self.width * self.height) as usize,
            max_channel_diff: 0,
        };
        for (a, b) in self.data.chunks_exact(4).zip(other.data.chunks_exact(4)) {
            let m = (0..3).map(|k| a[k].abs_diff(b[k])).max().unwrap_or(0);
            d.max_channel_diff = d.max_channel_diff.max(m);
            if m > tolerance {
                d.differing += 1;
            }
        }
        Some(d)
    }

    /// Encodes a PNG (RGBA, 8 bit, sRGB) in memory.
    pub fn encode_png(&self) -> Result<Vec<u8>, String> {
        let mut bytes = Vec::new();
        let mut enc = png::Encoder::new(&mut bytes, self.width, self.height);
        enc.set_color(png::ColorType::Rgba);
        enc.set_depth(png::BitDepth::Eight);
        enc.set_source_srgb(png::SrgbRenderingIntent::Perceptual);
        let mut w = enc.write_header().map_err(|e| e.to_string())?;
        w.write_image_data(&self.data).map_err(|e| e.to_string())?;
        w.finish().map_err(|e| e.to_string())?;
        Ok(bytes)
    }

    /// Writes a PNG (RGBA, 8 bit) atomically (temporary file, fsync, rename): a reader never
    /// sees half a picture, and an old file survives a failed write.
    pub fn save_png(&self, path: &Path) -> Result<(), RenderError> {
        let err = |message: String| RenderError::Image {
            path: path.to_path_buf(),
            message,
        };
        if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
            std::fs::create_dir_all(dir).map_err(|e| err(e.to_string()))?;
        }
        let bytes = self.encode_png().map_err(err)?;
        orcestra_plan::io::write_atomic(path, &bytes).map_err(|e| err(e.to_string()))
    }

    /// Reads an 8-bit RGB or RGBA PNG.
    pub fn load_png(path: &Path) -> Result<RgbaImage, RenderError> {
        let err = |message: String| RenderError::Image {
            path: path.to_path_buf(),
            message,
        };
        let file = std::fs::File::open(path).map_err(|e| err(e.to_string()))?;
        let mut dec = png::Decoder::new(std::io::BufReader::new(file));
        dec.set_transformations(png::Transformations::EXPAND | png::Transformations::STRIP_16);
        let mut reader = dec.read_info().map_err(|e| err(e.to_string()))?;
        let size = reader
            .output_buffer_size()
            .ok_or_else(|| err("image too large".into()))?;
        let mut buf = vec![0; size];
        let info = reader
            .next_frame(&mut buf)
            .map_err(|e| err(e.to_string()))?;
        buf.truncate(info.buffer_size());
        let data = match info.color_type {
            png::ColorType::Rgba => buf,
            png::ColorType::Rgb => buf
                .chunks_exact(3)
                .flat_map(|p| [p[0], p[1], p[2], 255])
                .collect(),
            png::ColorType::GrayscaleAlpha => buf
                .chunks_exact(2)
                .flat_map(|p| [p[0], p[0], p[0], p[1]])
                .collect(),
            png::ColorType::Grayscale => buf.iter().flat_map(|&g| [g, g, g, 255]).collect(),
            other => return Err(err(format!("unsupported PNG colour type {other:?}"))),
        };
        Ok(RgbaImage {
            width: info.width,
            height: info.height,
            data,
        })
    }
}
