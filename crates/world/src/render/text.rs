//! Bitmap text from the public-domain 8x8 font (font8x8), scaled by whole pixels.

use font8x8::UnicodeFonts;
use image::{Rgba as Pixel, RgbaImage};

/// Side of one glyph cell at scale 1, in pixels.
pub(crate) const GLYPH: u32 = 8;

/// The 8x8 bitmap of `ch` (row-major, bit 0 is the leftmost pixel); `?` when the font
/// has no glyph for it.
fn glyph(ch: char) -> [u8; 8] {
    let fonts: [&dyn UnicodeFonts; 3] = [
        &font8x8::BASIC_FONTS,
        &font8x8::LATIN_FONTS,
        &font8x8::GREEK_FONTS,
    ];
    fonts
        .iter()
        .find_map(|f| f.get(ch))
        .or_else(|| font8x8::BASIC_FONTS.get('?'))
        .unwrap_or([0; 8])
}

/// Width in pixels of `chars` characters at `scale`.
pub(crate) fn text_width(chars: usize, scale: u32) -> u32 {
    (chars as u32).saturating_mul(GLYPH * scale)
}

/// Draws `text` with its top-left corner at (x, y), clipped to the image.
pub(crate) fn draw_text(
    image: &mut RgbaImage,
    x: i64,
    y: i64,
    text: &str,
    scale: u32,
    color: Pixel<u8>,
) {
    let scale = i64::from(scale.max(1));
    let cell = i64::from(GLYPH) * scale;
    let (w, h) = (i64::from(image.width()), i64::from(image.height()));
    for (n, ch) in text.chars().enumerate() {
        let left = x + n as i64 * cell;
        if left >= w {
            break;
        }
        for (row, bits) in glyph(ch).iter().enumerate() {
            for col in 0..8 {
                if bits & (1 << col) == 0 {
                    continue;
                }
                let (px, py) = (left + col * scale, y + row as i64 * scale);
                for dy in 0..scale {
                    for dx in 0..scale {
                        let (u, v) = (px + dx, py + dy);
                        if (0..w).contains(&u) && (0..h).contains(&v) {
                            image.put_pixel(u as u32, v as u32, color);
                        }
                    }
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn glyphs_exist_for_ascii_and_fall_back() {
        assert_ne!(glyph('A'), [0; 8]);
        assert_ne!(glyph('é'), [0; 8]);
        assert_eq!(glyph('\u{4e2d}'), glyph('?'));
    }

    #[test]
    fn text_is_drawn_scaled_and_clipped() {
        let mut image = RgbaImage::new(40, 20);
        let ink = Pixel([255, 0, 0, 255]);
        draw_text(&mut image, 0, 0, "H", 2, ink);
        let inked = image.pixels().filter(|p| **p == ink).count();
        let bits: u32 = glyph('H').iter().map(|b| b.count_ones()).sum();
        assert_eq!(inked as u32, bits * 4);
        // Far outside: nothing drawn, no panic.
        draw_text(&mut image, -1000, 5000, "clipped", 2, ink);
        draw_text(&mut image, 35, 15, "edge", 2, ink);
    }
}
