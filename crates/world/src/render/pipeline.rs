//! The passes that turn items into a shaded image plus per-label visibility:
//! opaque items (z-buffered, item buffer), floor, outlines, label coverage from the item
//! buffer, then translucent items back to front (blended, counted for their label).

use std::collections::HashMap;

use image::RgbaImage;

use super::annotate::{self, Coverage};
use super::mesh::Mesh;
use super::raster::{Frame, Lighting, for_each_fragment, shade_at};
use super::{Camera, DrawItem, Label, LabelStyle, MAX_SAMPLES, RenderOptions, Rendering};
use crate::geometry::{Rgba, Vec3};

/// A rendered image before annotation, with where each label id is visible.
pub(crate) struct Shaded {
    image: RgbaImage,
    /// Samples per pixel side.
    factor: usize,
    coverage: Vec<Coverage>,
    slot_of_id: HashMap<u32, usize>,
}

impl Shaded {
    /// A copy of the image with `labels` boxed and named.
    pub fn annotated(&self, labels: &[Label], style: &LabelStyle) -> Rendering {
        let mut image = self.image.clone();
        let per_label: Vec<Coverage> = labels
            .iter()
            .map(|l| {
                self.slot_of_id
                    .get(&l.id)
                    .map_or(Coverage::new(), |&s| self.coverage[s])
            })
            .collect();
        let placed = annotate::annotate(&mut image, labels, &per_label, self.factor, style);
        Rendering {
            image,
            labels: placed,
        }
    }
}

/// Rasterises `items` and records where each id in `label_ids` is visible.
pub(crate) fn shade(
    camera: &Camera,
    items: &[DrawItem],
    label_ids: impl IntoIterator<Item = u32>,
    options: &RenderOptions,
) -> Shaded {
    let factor = supersampling(camera, options.supersample);
    let sampled = camera.scaled(factor);
    let (w, h) = (sampled.width() as usize, sampled.height() as usize);
    let mut frame = Frame::new(w, h, options.background_top, options.background_bottom);

    let towards_light = options
        .towards_light
        .try_normalize(1e-12)
        .unwrap_or_else(Vec3::z);
    let lighting = Lighting {
        towards_key: sampled.camera_from_world().rotation * towards_light,
        ambient: options.ambient,
        key: options.key_light,
        head: options.head_light,
    };

    // One coverage per distinct label id; item_slot[i] says which one item i feeds.
    let mut slot_of_id: HashMap<u32, usize> = HashMap::new();
    for id in label_ids {
        let next = slot_of_id.len();
        slot_of_id.entry(id).or_insert(next);
    }
    let mut coverage = vec![Coverage::new(); slot_of_id.len()];
    let item_slot: Vec<Option<usize>> = items
        .iter()
        .map(|item| item.label.and_then(|id| slot_of_id.get(&id).copied()))
        .collect();

    let camera_from = |item: &DrawItem| sampled.camera_from_world() * item.world_from_shape;
    let mut translucent = Vec::new();
    for (index, item) in items.iter().enumerate() {
        let alpha = opacity(item.color);
        if alpha < 1.0 {
            translucent.push((index, alpha));
            continue;
        }
        let color = [0, 1, 2].map(|k| item.color.0[k]);
        let tag = index as u32 + 1;
        let mesh = Mesh::of(&item.shape);
        for_each_fragment(
            &sampled,
            &mesh,
            &camera_from(item),
            &lighting,
            |i, inv_z, shade_over_z| {
                if inv_z > frame.inv_depth[i] {
                    let shade = shade_at(inv_z, shade_over_z);
                    frame.inv_depth[i] = inv_z;
                    frame.color[i] = color.map(|c| c * shade);
                    frame.item[i] = tag;
                }
            },
        );
    }
    if let Some(floor) = &options.floor {
        let lit = options.ambient + options.key_light * towards_light.z.max(0.0);
        frame.draw_floor(&sampled, floor, lit.clamp(0.0, 1.0) as f32);
    }
    frame.outline(options.outline);
    for (i, tag) in frame.item.iter().enumerate() {
        if let Some(Some(slot)) = tag.checked_sub(1).and_then(|t| item_slot.get(t as usize)) {
            coverage[*slot].add(i % w, i / w);
        }
    }

    // Back to front, so nearer glass blends over farther glass.
    let depth = |index: usize| camera_from(&items[index]).translation.vector.z;
    translucent.sort_by(|a, b| depth(b.0).total_cmp(&depth(a.0)));
    for (index, alpha) in translucent {
        let item = &items[index];
        let color = [0, 1, 2].map(|k| item.color.0[k]);
        let slot = item_slot[index];
        let mesh = Mesh::of(&item.shape);
        for_each_fragment(
            &sampled,
            &mesh,
            &camera_from(item),
            &lighting,
            |i, inv_z, shade_over_z| {
                if inv_z > frame.inv_depth[i] {
                    let shade = shade_at(inv_z, shade_over_z);
                    let c = &mut frame.color[i];
                    for k in 0..3 {
                        c[k] = c[k] * (1.0 - alpha) + color[k] * shade * alpha;
                    }
                    if let Some(slot) = slot {
                        coverage[slot].add(i % w, i / w);
                    }
                }
            },
        );
    }

    Shaded {
        image: frame.downsample(factor as usize),
        factor: factor as usize,
        coverage,
        slot_of_id,
    }
}

/// Alpha clamped to 0..=1; a missing (NaN) alpha counts as opaque.
fn opacity(color: Rgba) -> f32 {
    let a = color.0[3];
    if a.is_nan() { 1.0 } else { a.clamp(0.0, 1.0) }
}

/// The supersampling factor actually used: requested, clamped to 1..=4, and lowered
/// until the buffer fits [`MAX_SAMPLES`].
fn supersampling(camera: &Camera, requested: u32) -> u32 {
    let pixels = u64::from(camera.width()) * u64::from(camera.height());
    let mut factor = requested.clamp(1, 4);
    while factor > 1 && pixels * u64::from(factor * factor) > MAX_SAMPLES {
        factor -= 1;
    }
    factor
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::Point;

    fn camera(width: u32, height: u32) -> Camera {
        Camera::look_at(
            Point::origin(),
            Point::new(1.0, 0.0, 0.0),
            Vec3::z(),
            1.0,
            width,
            height,
        )
        .expect("valid camera")
    }

    #[test]
    fn supersampling_is_clamped_and_bounded_by_memory() {
        assert_eq!(supersampling(&camera(100, 100), 0), 1);
        assert_eq!(supersampling(&camera(100, 100), 9), 4);
        assert_eq!(supersampling(&camera(1024, 768), 2), 2);
        assert_eq!(supersampling(&camera(1024, 768), 4), 4);
        assert_eq!(supersampling(&camera(2048, 2048), 4), 2);
        assert_eq!(supersampling(&camera(4096, 4096), 2), 1);
    }

    #[test]
    fn nan_alpha_is_opaque() {
        assert_eq!(opacity(Rgba([0.0, 0.0, 0.0, f32::NAN])), 1.0);
        assert_eq!(opacity(Rgba([0.0, 0.0, 0.0, 2.0])), 1.0);
        assert_eq!(opacity(Rgba([0.0, 0.0, 0.0, -1.0])), 0.0);
    }
}
