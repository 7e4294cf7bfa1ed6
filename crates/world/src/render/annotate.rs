//! Label boxes from the visible samples, and their name tags placed so they do not overlap.

use image::{Rgba as Pixel, RgbaImage};

use super::raster::to_byte;
use super::text::{GLYPH, draw_text, text_width};
use super::{Label, LabelStyle, PixelRect, PlacedLabel};
use crate::geometry::Rgba;

/// How many tag heights a tag may be pushed up or down to find a free spot.
const MAX_NUDGES: i64 = 8;
/// Cost of a tag covering earlier tags, per tag area covered.
const TAG_WEIGHT: f64 = 10.0;
/// Cost per tag height a tag moves away from its box's top-left corner.
const DISTANCE_WEIGHT: f64 = 0.1;

/// The extent and count of the samples where one label is visible.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Coverage {
    min_x: usize,
    min_y: usize,
    max_x: usize,
    max_y: usize,
    /// Visible samples (at the supersampled resolution).
    pub samples: u64,
}

impl Coverage {
    /// No sample yet.
    pub fn new() -> Coverage {
        Coverage {
            min_x: usize::MAX,
            min_y: usize::MAX,
            max_x: 0,
            max_y: 0,
            samples: 0,
        }
    }

    /// Counts the sample at column `x`, row `y`.
    pub fn add(&mut self, x: usize, y: usize) {
        self.min_x = self.min_x.min(x);
        self.min_y = self.min_y.min(y);
        self.max_x = self.max_x.max(x);
        self.max_y = self.max_y.max(y);
        self.samples += 1;
    }

    /// The covered pixels of the output image, given `factor` samples per pixel side.
    fn rect(&self, factor: usize) -> Option<PixelRect> {
        if self.samples == 0 {
            return None;
        }
        let f = factor.max(1);
        let (x0, y0) = (self.min_x / f, self.min_y / f);
        let (x1, y1) = (self.max_x / f, self.max_y / f);
        Some(PixelRect {
            x: x0 as u32,
            y: y0 as u32,
            width: (x1 - x0 + 1) as u32,
            height: (y1 - y0 + 1) as u32,
        })
    }
}

/// Boxes every label whose coverage reaches `style.min_visible_samples` and names it.
///
/// `coverage[i]` belongs to `labels[i]`; `factor` is the supersampling factor.
pub(crate) fn annotate(
    image: &mut RgbaImage,
    labels: &[Label],
    coverage: &[Coverage],
    factor: usize,
    style: &LabelStyle,
) -> Vec<PlacedLabel> {
    let (w, h) = (image.width(), image.height());
    let min_samples = style.min_visible_samples.max(1);
    let visible: Vec<(&Label, &Coverage, PixelRect)> = labels
        .iter()
        .zip(coverage)
        .filter(|(_, cov)| cov.samples >= min_samples)
        .filter_map(|(label, cov)| cov.rect(factor).map(|bbox| (label, cov, bbox)))
        .collect();
    let boxes: Vec<PixelRect> = visible.iter().map(|v| v.2).collect();
    let mut placed: Vec<PlacedLabel> = Vec::new();
    for (label, cov, bbox) in visible {
        let (text, tag_w, tag_h) = fit_text(&label.text, w, style);
        let taken: Vec<PixelRect> = placed.iter().map(|p| p.tag).collect();
        let tag = place_tag(&bbox, tag_w, tag_h, (w, h), &taken, &boxes);
        placed.push(PlacedLabel {
            id: label.id,
            text,
            color: label.color,
            bbox,
            tag,
            visible_samples: cov.samples,
        });
    }
    // Boxes and leaders first, then all tags, so no line runs across a name.
    for p in &placed {
        draw_frame(image, &p.bbox, style.line_width, to_pixel(p.color));
        if let Some((from, to)) = leader(&p.tag, &p.bbox) {
            draw_line(image, from, to, style.line_width, to_pixel(p.color));
        }
    }
    for p in &placed {
        fill(image, &p.tag, to_pixel(p.color));
        let ink = if luminance(p.color) > 0.55 {
            Pixel([0, 0, 0, 255])
        } else {
            Pixel([255, 255, 255, 255])
        };
        let pad = i64::from(style.padding);
        draw_text(
            image,
            i64::from(p.tag.x) + pad,
            i64::from(p.tag.y) + pad,
            &p.text,
            style.text_scale,
            ink,
        );
    }
    placed
}

/// The text that fits across the image and its tag's size.
fn fit_text(text: &str, image_width: u32, style: &LabelStyle) -> (String, u32, u32) {
    let scale = style.text_scale.max(1);
    let pad = style.padding;
    let tag_h = GLYPH * scale + 2 * pad;
    let cell = GLYPH * scale;
    let max_chars = (image_width.saturating_sub(2 * pad) / cell) as usize;
    let mut shown: String = text.chars().take(max_chars).collect();
    if text.chars().count() > max_chars && max_chars > 0 {
        shown.pop();
        shown.push('~'); // marks the cut
    }
    let tag_w = (text_width(shown.chars().count(), scale) + 2 * pad).min(image_width);
    (shown, tag_w, tag_h)
}

/// Where a `tag_w` x `tag_h` tag for `bbox` goes, always inside the image.
///
/// The anchor is just above the box's top-left corner. Candidates are the anchor, the
/// spots below, inside and right-aligned, and the same pushed up or down a tag height at
/// a time; the cheapest wins, where covering an earlier tag costs most, covering a box
/// (its own or another label's, as a fraction of that box) costs less, and every tag
/// height away from the anchor costs a little. Ties go to the earlier candidate.
fn place_tag(
    bbox: &PixelRect,
    tag_w: u32,
    tag_h: u32,
    image: (u32, u32),
    taken: &[PixelRect],
    boxes: &[PixelRect],
) -> PixelRect {
    let (tw, th) = (i64::from(tag_w), i64::from(tag_h));
    let clamp = |v: i64, size: i64, limit: u32| v.min(i64::from(limit) - size).max(0);
    let at = |x: i64, y: i64| PixelRect {
        x: clamp(x, tw, image.0) as u32,
        y: clamp(y, th, image.1) as u32,
        width: tag_w,
        height: tag_h.min(image.1),
    };
    let (left, top) = (i64::from(bbox.x), i64::from(bbox.y));
    let (right, bottom) = (i64::from(bbox.right()), i64::from(bbox.bottom()));
    let mut rows = vec![top - th, bottom, top, bottom - th];
    for k in 1..=MAX_NUDGES {
        rows.push(top - th - k * th);
        rows.push(bottom + k * th);
    }
    let anchor = at(left, top - th);
    let tag_area = (u64::from(tag_w) * u64::from(tag_h)).max(1) as f64;
    let cost = |c: &PixelRect| {
        let on_tags: u64 = taken.iter().map(|t| c.overlap_area(t)).sum();
        let on_boxes: f64 = boxes
            .iter()
            .map(|b| {
                c.overlap_area(b) as f64 / (u64::from(b.width) * u64::from(b.height)).max(1) as f64
            })
            .sum();
        let dx = (f64::from(c.x) - f64::from(anchor.x)).abs();
        let dy = (f64::from(c.y) - f64::from(anchor.y)).abs();
        TAG_WEIGHT * on_tags as f64 / tag_area
            + on_boxes
            + DISTANCE_WEIGHT * (dx + dy) / th.max(1) as f64
    };
    let mut best = anchor;
    let mut best_cost = f64::INFINITY;
    for y in rows {
        for x in [left, right - tw] {
            let c = at(x, y);
            let k = cost(&c);
            if k < best_cost {
                best = c;
                best_cost = k;
            }
        }
    }
    best
}

/// The segment joining a tag that was pushed off its box to the nearest point of the
/// box; `None` when they touch.
fn leader(tag: &PixelRect, bbox: &PixelRect) -> Option<((i64, i64), (i64, i64))> {
    // Per axis: the middle of the shared span if the intervals overlap, else the facing edges.
    let axis = |a0: u32, a1: u32, b0: u32, b1: u32| -> (i64, i64, i64) {
        let (a0, a1, b0, b1) = (
            i64::from(a0),
            i64::from(a1) - 1,
            i64::from(b0),
            i64::from(b1) - 1,
        );
        if a1 < b0 {
            (a1, b0, b0 - a1)
        } else if b1 < a0 {
            (a0, b1, a0 - b1)
        } else {
            let mid = (a0.max(b0) + a1.min(b1)) / 2;
            (mid, mid, 0)
        }
    };
    let (tx, bx, gap_x) = axis(tag.x, tag.right(), bbox.x, bbox.right());
    let (ty, by, gap_y) = axis(tag.y, tag.bottom(), bbox.y, bbox.bottom());
    (gap_x.max(gap_y) > 2).then_some(((tx, ty), (bx, by)))
}

/// A straight line `width` pixels thick, clipped to the image.
fn draw_line(
    image: &mut RgbaImage,
    from: (i64, i64),
    to: (i64, i64),
    width: u32,
    color: Pixel<u8>,
) {
    let (dx, dy) = (to.0 - from.0, to.1 - from.1);
    let steps = dx.abs().max(dy.abs()).max(1);
    let (w, h) = (i64::from(image.width()), i64::from(image.height()));
    let half = i64::from(width.max(1)) / 2;
    for i in 0..=steps {
        let x = from.0 + (dx * i + steps / 2).div_euclid(steps);
        let y = from.1 + (dy * i + steps / 2).div_euclid(steps);
        for oy in -half..i64::from(width.max(1)) - half {
            for ox in -half..i64::from(width.max(1)) - half {
                let (u, v) = (x + ox, y + oy);
                if (0..w).contains(&u) && (0..h).contains(&v) {
                    image.put_pixel(u as u32, v as u32, color);
                }
            }
        }
    }
}

fn to_pixel(color: Rgba) -> Pixel<u8> {
    let [r, g, b, _] = color.0.map(to_byte);
    Pixel([r, g, b, 255])
}

fn luminance(color: Rgba) -> f32 {
    let [r, g, b, _] = color.0;
    0.299 * r + 0.587 * g + 0.114 * b
}

fn fill(image: &mut RgbaImage, rect: &PixelRect, color: Pixel<u8>) {
    let x1 = rect.right().min(image.width());
    let y1 = rect.bottom().min(image.height());
    for y in rect.y..y1 {
        for x in rect.x..x1 {
            image.put_pixel(x, y, color);
        }
    }
}

/// A rectangle outline `line` pixels thick, drawn inside `rect`.
fn draw_frame(image: &mut RgbaImage, rect: &PixelRect, line: u32, color: Pixel<u8>) {
    let t = line.max(1);
    let (x, y, w, h) = (rect.x, rect.y, rect.width, rect.height);
    let side = |image: &mut RgbaImage, x, y, width, height| {
        fill(
            image,
            &PixelRect {
                x,
                y,
                width,
                height,
            },
            color,
        )
    };
    side(image, x, y, w, t.min(h));
    side(image, x, (y + h).saturating_sub(t).max(y), w, t.min(h));
    side(image, x, y, t.min(w), h);
    side(image, (x + w).saturating_sub(t).max(x), y, t.min(w), h);
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rect(x: u32, y: u32, width: u32, height: u32) -> PixelRect {
        PixelRect {
            x,
            y,
            width,
            height,
        }
    }

    #[test]
    fn tag_goes_above_the_box_then_avoids_earlier_tags() {
        let bbox = rect(100, 100, 50, 50);
        let boxes = [bbox];
        let first = place_tag(&bbox, 60, 20, (400, 300), &[], &boxes);
        assert_eq!(first, rect(100, 80, 60, 20));
        let second = place_tag(&bbox, 60, 20, (400, 300), &[first], &boxes);
        assert_eq!(second.overlap_area(&first), 0);
        assert_eq!(
            second.overlap_area(&bbox),
            0,
            "the free spot below, not on the box"
        );
        let third = place_tag(&bbox, 60, 20, (400, 300), &[first, second], &boxes);
        assert_eq!(third.overlap_area(&first) + third.overlap_area(&second), 0);
    }

    #[test]
    fn tags_stay_inside_the_image() {
        for bbox in [
            rect(0, 0, 5, 5),
            rect(395, 295, 5, 5),
            rect(390, 0, 10, 300),
        ] {
            let tag = place_tag(&bbox, 60, 20, (400, 300), &[], &[bbox]);
            assert!(tag.right() <= 400 && tag.bottom() <= 300, "{tag:?}");
        }
        // A tag taller than the image is clipped to it.
        let tag = place_tag(&rect(0, 0, 5, 5), 60, 20, (400, 10), &[], &[]);
        assert!(tag.bottom() <= 10);
    }

    #[test]
    fn long_names_are_cut_to_the_image_width() {
        let style = LabelStyle::default();
        let (text, w, _) = fit_text("a-very-long-name-for-a-small-image", 100, &style);
        assert!(w <= 100);
        assert!(text.ends_with('~'));
        let (text, _, _) = fit_text("pot", 100, &style);
        assert_eq!(text, "pot");
    }

    #[test]
    fn coverage_maps_samples_to_pixels() {
        let mut c = Coverage::new();
        assert!(c.rect(2).is_none());
        c.add(3, 5);
        c.add(10, 7);
        assert_eq!(c.rect(2), Some(rect(1, 2, 5, 2)));
    }

    #[test]
    fn detached_tags_get_a_leader_to_their_box() {
        let bbox = rect(100, 100, 20, 20);
        assert_eq!(
            leader(&rect(100, 80, 60, 20), &bbox),
            None,
            "touching: no leader"
        );
        let (from, to) = leader(&rect(100, 40, 60, 20), &bbox).expect("detached");
        assert_eq!(from.1, 59);
        assert_eq!(to.1, 100);
        assert!((100..120).contains(&from.0) && from.0 == to.0);
        let mut image = RgbaImage::new(200, 200);
        draw_line(&mut image, (-50, -50), (250, 250), 2, Pixel([1, 2, 3, 255])); // clipped
        assert_eq!(*image.get_pixel(10, 10), Pixel([1, 2, 3, 255]));
    }

    #[test]
    fn frames_are_drawn_inside_the_box() {
        let mut image = RgbaImage::new(10, 10);
        let ink = Pixel([9, 9, 9, 255]);
        draw_frame(&mut image, &rect(2, 2, 6, 6), 2, ink);
        assert_eq!(*image.get_pixel(2, 2), ink);
        assert_eq!(*image.get_pixel(7, 7), ink);
        assert_eq!(*image.get_pixel(4, 4), Pixel([0, 0, 0, 0]));
        assert_eq!(*image.get_pixel(8, 8), Pixel([0, 0, 0, 0]));
        draw_frame(&mut image, &rect(9, 9, 1, 1), 2, ink); // smaller than the line: no panic
    }
}
