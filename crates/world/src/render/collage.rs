//! Several panels stacked top to bottom into one image (the paper's two annotation sets).

use image::{Rgba as Pixel, RgbaImage, imageops};

/// Gap between panels in pixels.
pub const COLLAGE_GAP: u32 = 12;

/// The panels stacked vertically, centred horizontally, [`COLLAGE_GAP`] white pixels apart.
///
/// No panels give an empty (0 x 0) image.
pub fn collage(panels: &[RgbaImage]) -> RgbaImage {
    collage_with(panels, COLLAGE_GAP, Pixel([255, 255, 255, 255]))
}

/// The panels stacked vertically with `gap` pixels of `background` between them.
pub fn collage_with(panels: &[RgbaImage], gap: u32, background: Pixel<u8>) -> RgbaImage {
    let width = panels.iter().map(RgbaImage::width).max().unwrap_or(0);
    let height = panels
        .iter()
        .map(RgbaImage::height)
        .fold(0u32, u32::saturating_add)
        .saturating_add(gap.saturating_mul((panels.len() as u32).saturating_sub(1)));
    let mut out = RgbaImage::from_pixel(width, height, background);
    let mut y = 0i64;
    for panel in panels {
        let x = i64::from((width - panel.width()) / 2);
        imageops::replace(&mut out, panel, x, y);
        y += i64::from(panel.height()) + i64::from(gap);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn panels_stack_with_a_gap() {
        let red = RgbaImage::from_pixel(20, 10, Pixel([255, 0, 0, 255]));
        let blue = RgbaImage::from_pixel(10, 5, Pixel([0, 0, 255, 255]));
        let out = collage(&[red, blue]);
        assert_eq!(out.dimensions(), (20, 10 + COLLAGE_GAP + 5));
        assert_eq!(*out.get_pixel(0, 0), Pixel([255, 0, 0, 255]));
        assert_eq!(*out.get_pixel(10, 10 + COLLAGE_GAP / 2), Pixel([255; 4]));
        assert_eq!(
            *out.get_pixel(10, 10 + COLLAGE_GAP + 2),
            Pixel([0, 0, 255, 255])
        );
        // The narrower panel is centred.
        assert_eq!(*out.get_pixel(2, 10 + COLLAGE_GAP + 2), Pixel([255; 4]));
        assert_eq!(collage(&[]).dimensions(), (0, 0));
    }
}
