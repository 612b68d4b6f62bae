//! Text and swatches composited onto a finished frame on the CPU (on the
//! encoding thread, off the render thread): the time and speed overlay, the
//! hoop colour legend and the labels of `--grid` tiles. Glyphs are
//! rasterised with ab_glyph from the DejaVu Sans font shipped in
//! `assets/fonts/` (no system fonts are read).

use ab_glyph::{point, Font, FontRef, PxScale, ScaleFont};
use std::sync::OnceLock;

static FONT_BYTES: &[u8] = include_bytes!("../../assets/fonts/DejaVuSans.ttf");

fn font() -> Option<&'static FontRef<'static>> {
    static FONT: OnceLock<Option<FontRef<'static>>> = OnceLock::new();
    FONT.get_or_init(|| FontRef::try_from_slice(FONT_BYTES).ok())
        .as_ref()
}

/// One thing drawn over the frame.
#[derive(Debug, Clone, PartialEq)]
pub enum OverlayItem {
    /// Lines of text with their top-left corner at (`x`, `y`) pixels, on a
    /// translucent dark panel.
    Text {
        /// Left edge, pixels.
        x: i32,
        /// Top edge, pixels.
        y: i32,
        /// Font size (em height), pixels.
        size: f32,
        /// The lines.
        lines: Vec<String>,
    },
    /// A legend: a coloured square and a word per entry, in a row.
    Legend {
        /// Left edge, pixels.
        x: i32,
        /// Top edge, pixels.
        y: i32,
        /// Font size, pixels.
        size: f32,
        /// `(sRGB colour, text)` per entry.
        entries: Vec<([u8; 3], String)>,
    },
}

/// What is drawn over one frame.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Overlay {
    /// Items, drawn in order.
    pub items: Vec<OverlayItem>,
}

impl Overlay {
    /// True when nothing is drawn.
    pub fn is_empty(&self) -> bool {
        self.items.is_empty()
    }
}

/// Width of `text` at `size` pixels.
pub fn text_width(text: &str, size: f32) -> f32 {
    let Some(font) = font() else {
        return 0.0;
    };
    let scaled = font.as_scaled(PxScale::from(size));
    let mut caret = 0.0;
    let mut previous = None;
    for c in text.chars() {
        let id = scaled.glyph_id(c);
        if let Some(p) = previous {
            caret += scaled.kern(p, id);
        }
        caret += scaled.h_advance(id);
        previous = Some(id);
    }
    caret
}

/// An RGBA8 image being drawn on.
struct Canvas<'a> {
    pixels: &'a mut [u8],
    width: u32,
    height: u32,
}

impl Canvas<'_> {
    fn blend(&mut self, x: i32, y: i32, rgb: [u8; 3], alpha: f32) {
        if x < 0 || y < 0 || x >= self.width as i32 || y >= self.height as i32 {
            return;
        }
        let a = alpha.clamp(0.0, 1.0);
        let i = 4 * (y as usize * self.width as usize + x as usize);
        for k in 0..3 {
            let old = self.pixels[i + k] as f32;
            self.pixels[i + k] = (old + (rgb[k] as f32 - old) * a).round() as u8;
        }
        self.pixels[i + 3] = 255;
    }

    fn fill(&mut self, x: i32, y: i32, w: i32, h: i32, rgb: [u8; 3], alpha: f32) {
        for yy in y.max(0)..(y + h).min(self.height as i32) {
            for xx in x.max(0)..(x + w).min(self.width as i32) {
                self.blend(xx, yy, rgb, alpha);
            }
        }
    }

    /// Draws `text` with its baseline at `baseline` from `x`.
    fn text(&mut self, x: f32, baseline: f32, size: f32, text: &str, rgb: [u8; 3]) {
        let Some(font) = font() else {
            return;
        };
        let scale = PxScale::from(size);
        let scaled = font.as_scaled(scale);
        let mut caret = x;
        let mut previous = None;
        for c in text.chars() {
            let id = scaled.glyph_id(c);
            if let Some(p) = previous {
                caret += scaled.kern(p, id);
            }
            let glyph = id.with_scale_and_position(scale, point(caret, baseline));
            caret += scaled.h_advance(id);
            previous = Some(id);
            if let Some(outline) = font.outline_glyph(glyph) {
                let bounds = outline.px_bounds();
                let (bx, by) = (bounds.min.x as i32, bounds.min.y as i32);
                outline.draw(|gx, gy, coverage| {
                    self.blend(bx + gx as i32, by + gy as i32, rgb, coverage);
                });
            }
        }
    }
}

/// Draws `overlay` onto `pixels` (RGBA8, `width` x `height`).
pub fn draw(pixels: &mut [u8], width: u32, height: u32, overlay: &Overlay) {
    if pixels.len() < (width as usize) * (height as usize) * 4 {
        return;
    }
    let mut canvas = Canvas {
        pixels,
        width,
        height,
    };
    let white = [250, 250, 250];
    for item in &overlay.items {
        match item {
            OverlayItem::Text { x, y, size, lines } => {
                if lines.is_empty() {
                    continue;
                }
                let line_height = 1.3 * size;
                let pad = 0.4 * size;
                let widest = lines
                    .iter()
                    .map(|l| text_width(l, *size))
                    .fold(0.0, f32::max);
                canvas.fill(
                    *x,
                    *y,
                    (widest + 2.0 * pad).ceil() as i32,
                    (lines.len() as f32 * line_height + 2.0 * pad - 0.3 * size).ceil() as i32,
                    [20, 24, 30],
                    0.62,
                );
                for (i, line) in lines.iter().enumerate() {
                    let baseline = *y as f32 + pad + size * 0.95 + i as f32 * line_height;
                    canvas.text(*x as f32 + pad, baseline, *size, line, white);
                }
            }
            OverlayItem::Legend {
                x,
                y,
                size,
                entries,
            } => {
                let pad = 0.4 * size;
                let swatch = 0.8 * size;
                let gap = 0.9 * size;
                let total: f32 = entries
                    .iter()
                    .map(|(_, t)| swatch + 0.35 * size + text_width(t, *size) + gap)
                    .sum::<f32>()
                    - gap;
                canvas.fill(
                    *x,
                    *y,
                    (total + 2.0 * pad).ceil() as i32,
                    (size * 1.0 + 2.0 * pad).ceil() as i32,
                    [20, 24, 30],
                    0.62,
                );
                let mut caret = *x as f32 + pad;
                let top = *y as f32 + pad;
                for (rgb, text) in entries {
                    canvas.fill(
                        caret as i32,
                        (top + 0.12 * size) as i32,
                        swatch as i32,
                        swatch as i32,
                        *rgb,
                        1.0,
                    );
                    caret += swatch + 0.35 * size;
                    canvas.text(caret, top + 0.82 * size, *size, text, white);
                    caret += text_width(text, *size) + gap;
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn text_is_drawn_where_asked_and_nowhere_else() {
        let (w, h) = (200u32, 60u32);
        let mut pixels = vec![255u8; (w * h * 4) as usize];
        let overlay = Overlay {
            items: vec![OverlayItem::Text {
                x: 10,
                y: 10,
                size: 16.0,
                lines: vec!["t = 1.25 s".into()],
            }],
        };
        draw(&mut pixels, w, h, &overlay);
        let at = |x: u32, y: u32| pixels[(4 * (y * w + x)) as usize];
        // the panel darkens its area, the far corner is untouched
        assert!(at(12, 12) < 128);
        assert_eq!(at(w - 1, h - 1), 255);
        // some glyph pixels are bright on the dark panel
        let bright = (10..40)
            .flat_map(|y| (12..100).map(move |x| (x, y)))
            .filter(|&(x, y)| at(x, y) > 200)
            .count();
        assert!(bright > 20, "{bright} glyph pixels");
        assert!(text_width("t = 1.25 s", 16.0) > 40.0);
    }
}
