//! PNG frames through the image crate: RGB (the frames are opaque), fast
//! deflate with adaptive filtering, written atomically (a temporary
//! sibling renamed into place, [`crate::output::write_atomic`]).

use super::RenderError;
use image::codecs::png::{CompressionType, FilterType, PngEncoder};
use image::{ExtendedColorType, ImageEncoder};
use std::path::Path;

/// The file name of frame `index`: `frame_00000.png`, ...
pub fn frame_name(index: u64) -> String {
    format!("frame_{index:05}.png")
}

/// Encodes opaque RGBA8 pixels as an RGB PNG.
pub fn encode_png(rgba: &[u8], width: u32, height: u32) -> Result<Vec<u8>, RenderError> {
    let pixels = (width as usize) * (height as usize);
    if rgba.len() != 4 * pixels {
        return Err(RenderError::Encode {
            what: "PNG".into(),
            message: format!(
                "{} bytes for a {width} x {height} RGBA image (needs {})",
                rgba.len(),
                4 * pixels
            ),
        });
    }
    let mut rgb = Vec::with_capacity(3 * pixels);
    for px in rgba.chunks_exact(4) {
        rgb.extend_from_slice(&px[..3]);
    }
    let mut out = Vec::with_capacity(pixels);
    PngEncoder::new_with_quality(&mut out, CompressionType::Fast, FilterType::Adaptive)
        .write_image(&rgb, width, height, ExtendedColorType::Rgb8)
        .map_err(|e| RenderError::Encode {
            what: "PNG".into(),
            message: e.to_string(),
        })?;
    Ok(out)
}

/// Writes opaque RGBA8 pixels to `path` as a PNG, atomically.
pub fn write_png(path: &Path, rgba: &[u8], width: u32, height: u32) -> Result<(), RenderError> {
    let bytes = encode_png(rgba, width, height)?;
    crate::output::write_atomic(path, &bytes).map_err(RenderError::from)
}

/// Reads a PNG back as RGBA8 (for tests and goldens).
pub fn read_png(path: &Path) -> Result<image::RgbaImage, RenderError> {
    let bytes = std::fs::read(path).map_err(|source| RenderError::Io {
        path: path.display().to_string(),
        source,
    })?;
    image::load_from_memory_with_format(&bytes, image::ImageFormat::Png)
        .map(|img| img.to_rgba8())
        .map_err(|e| RenderError::Encode {
            what: format!("PNG {}", path.display()),
            message: e.to_string(),
        })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn png_round_trips() {
        let (w, h) = (5u32, 3u32);
        let rgba: Vec<u8> = (0..w * h)
            .flat_map(|i| [i as u8 * 10, 255 - i as u8, 7, 255])
            .collect();
        let bytes = encode_png(&rgba, w, h).unwrap();
        let back = image::load_from_memory(&bytes).unwrap().to_rgba8();
        assert_eq!(back.dimensions(), (w, h));
        assert_eq!(back.as_raw(), &rgba);
        assert!(encode_png(&rgba[4..], w, h).is_err());
        assert_eq!(frame_name(7), "frame_00007.png");
    }
}
