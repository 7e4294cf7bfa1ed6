//! The sample buffers and the triangle pipeline: transform, cull, clip, shade, rasterise.
//!
//! Depth is stored as 1/z (z = camera-frame depth), which is affine in screen space, so
//! it interpolates exactly with the barycentric weights; 0 means "nothing here".

use image::{Rgba as Pixel, RgbaImage};

use super::camera::Camera;
use super::mesh::Mesh;
use crate::geometry::{Pose, Rgba, Vec3};

/// Nearest depth drawn, in metres: triangles are clipped against this plane.
const NEAR: f64 = 0.01;

/// Colour, depth and item-index samples at the (supersampled) render resolution.
pub(crate) struct Frame {
    pub width: usize,
    pub height: usize,
    /// Linear-in-value RGB, 0..=1.
    pub color: Vec<[f32; 3]>,
    /// 1 / depth of the nearest opaque surface; 0 where there is none.
    pub inv_depth: Vec<f32>,
    /// Index + 1 of the opaque item seen at each sample; 0 for floor and background.
    pub item: Vec<u32>,
    /// Background colour at the top row.
    top: Rgba,
    /// Background colour at the bottom row.
    bottom: Rgba,
}

/// The fixed lights, expressed in the camera frame.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Lighting {
    /// Unit vector towards the key light.
    pub towards_key: Vec3,
    pub ambient: f64,
    pub key: f64,
    /// A light at the eye: keeps faces turned away from the key light apart.
    pub head: f64,
}

impl Lighting {
    /// Brightness factor for a surface point `p` with unit normal `n` (camera frame).
    fn shade(&self, p: &Vec3, n: &Vec3) -> f64 {
        let to_eye = -p.normalize();
        let value = self.ambient
            + self.key * n.dot(&self.towards_key).max(0.0)
            + self.head * n.dot(&to_eye).max(0.0);
        value.clamp(0.0, 1.0)
    }
}

/// A vertex after projection: pixel position, 1/depth and shade/depth (for
/// perspective-correct interpolation).
#[derive(Debug, Clone, Copy)]
struct ScreenVertex {
    x: f64,
    y: f64,
    inv_z: f64,
    shade_over_z: f64,
}

/// A camera-frame vertex with its shade, before projection.
#[derive(Debug, Clone, Copy)]
struct ViewVertex {
    p: Vec3,
    shade: f64,
}

impl Frame {
    /// A frame filled with a vertical gradient from `top` to `bottom`.
    pub fn new(width: usize, height: usize, top: Rgba, bottom: Rgba) -> Frame {
        let mut frame = Frame {
            width,
            height,
            color: Vec::with_capacity(width * height),
            inv_depth: vec![0.0; width * height],
            item: vec![0; width * height],
            top,
            bottom,
        };
        for y in 0..height {
            let c = frame.background(y);
            frame.color.extend(std::iter::repeat_n(c, width));
        }
        frame
    }

    /// An infinite checkered floor at world height `floor.height`, fading into the
    /// background with distance. Drawn after the opaque items, only where nothing
    /// nearer is, so hidden floor samples cost no shading; it clears the item there.
    pub fn draw_floor(&mut self, camera: &Camera, floor: &super::Floor, lighting: f32) {
        let eye = camera.eye();
        // Written as positive tests so NaN settings also leave the background alone.
        let seen_from_above = eye.z > floor.height;
        let tiled = floor.tile > 0.0;
        if !seen_from_above || !tiled {
            return;
        }
        let rotation = camera.world_from_camera().rotation;
        let f = camera.focal_px();
        // The world direction of the ray through a sample (camera-frame z = 1, so the hit
        // parameter is the depth) is affine in the sample position: step it, don't rotate.
        let step_x = rotation * Vec3::new(1.0 / f, 0.0, 0.0);
        let step_y = rotation * Vec3::new(0.0, 1.0 / f, 0.0);
        let corner = rotation
            * Vec3::new(
                (0.5 - camera.principal_x()) / f,
                (0.5 - camera.principal_y()) / f,
                1.0,
            );
        let (drop, inv_tile) = (floor.height - eye.z, 1.0 / floor.tile);
        let inv_fade = 1.0 / floor.fade_distance.max(1e-6);
        for y in 0..self.height {
            let background = self.background(y);
            let row = corner + step_y * y as f64;
            // dir.z is affine along the row: both ends upwards means the whole row is.
            if row.z >= 0.0 && (row + step_x * self.width as f64).z >= 0.0 {
                continue;
            }
            for x in 0..self.width {
                let dir = row + step_x * x as f64;
                let downwards = dir.z < 0.0;
                if !downwards {
                    continue;
                }
                let depth = drop / dir.z;
                let i = y * self.width + x;
                let inv_depth = (1.0 / depth) as f32;
                if inv_depth < self.inv_depth[i] {
                    continue; // behind an item
                }
                let (hx, hy) = (eye.x + dir.x * depth, eye.y + dir.y * depth);
                let odd = (floor_i64(hx * inv_tile) + floor_i64(hy * inv_tile)) & 1 == 1;
                let base = floor.colors[usize::from(odd)];
                let fog = ((depth * inv_fade) as f32).clamp(0.0, 1.0);
                let fog = fog * fog * (3.0 - 2.0 * fog);
                self.color[i] = std::array::from_fn(|k| {
                    base.0[k] * lighting * (1.0 - fog) + background[k] * fog
                });
                self.inv_depth[i] = inv_depth;
                self.item[i] = 0;
            }
        }
    }

    /// The background colour of sample row `y`.
    fn background(&self, y: usize) -> [f32; 3] {
        let t = (y as f32 + 0.5) / self.height as f32;
        std::array::from_fn(|i| self.top.0[i] * (1.0 - t) + self.bottom.0[i] * t)
    }

    /// Darkens samples where the visible item changes, so shapes read apart.
    pub fn outline(&mut self, strength: f32) {
        if strength <= 0.0 {
            return;
        }
        let keep = 1.0 - strength.min(1.0);
        let (w, h) = (self.width, self.height);
        for y in 0..h {
            for x in 0..w {
                let i = y * w + x;
                let me = self.item[i];
                let differs = (x > 0 && self.item[i - 1] != me)
                    || (x + 1 < w && self.item[i + 1] != me)
                    || (y > 0 && self.item[i - w] != me)
                    || (y + 1 < h && self.item[i + w] != me);
                if differs {
                    self.color[i] = self.color[i].map(|c| c * keep);
                }
            }
        }
    }

    /// Box-filters `factor` x `factor` samples into one opaque pixel each.
    pub fn downsample(&self, factor: usize) -> RgbaImage {
        let factor = factor.max(1);
        let (w, h) = (self.width / factor, self.height / factor);
        let norm = 1.0 / (factor * factor) as f32;
        RgbaImage::from_fn(w as u32, h as u32, |x, y| {
            let mut sum = [0.0f32; 3];
            for sy in 0..factor {
                let row = (y as usize * factor + sy) * self.width + x as usize * factor;
                for c in &self.color[row..row + factor] {
                    for k in 0..3 {
                        sum[k] += c[k];
                    }
                }
            }
            let [r, g, b] = sum.map(|s| to_byte(s * norm));
            Pixel([r, g, b, 255])
        })
    }
}

/// `v.floor() as i64` without the libm call (saturating like `as`).
fn floor_i64(v: f64) -> i64 {
    let t = v as i64;
    t - i64::from((t as f64) > v)
}

/// A colour channel in 0..=1 to a byte (NaN becomes 0).
pub(crate) fn to_byte(value: f32) -> u8 {
    // + 0.5 and truncation rounds (values are non-negative) without a libm call.
    (value.clamp(0.0, 1.0) * 255.0 + 0.5) as u8
}

/// Calls `fragment(sample index, 1/depth, shade/depth)` for every sample covered by a
/// front-facing triangle of `mesh` placed at `camera_from_shape`. The shade comes
/// divided by depth (it interpolates affinely that way); [`shade_at`] recovers it,
/// which callers do only for samples that pass their depth test.
pub(crate) fn for_each_fragment(
    camera: &Camera,
    mesh: &Mesh,
    camera_from_shape: &Pose,
    lighting: &Lighting,
    mut fragment: impl FnMut(usize, f32, f32),
) {
    let points: Vec<Vec3> = mesh
        .positions
        .iter()
        .map(|p| camera_from_shape.transform_vector(p) + camera_from_shape.translation.vector)
        .collect();
    let shades: Vec<f64> = mesh
        .normals
        .iter()
        .zip(&points)
        .map(|(n, p)| lighting.shade(p, &camera_from_shape.rotation.transform_vector(n)))
        .collect();
    let (width, height) = (camera.width() as usize, camera.height() as usize);
    for triangle in &mesh.triangles {
        let [a, b, c] = triangle.map(|i| ViewVertex {
            p: points[i as usize],
            shade: shades[i as usize],
        });
        let normal = (b.p - a.p).cross(&(c.p - a.p));
        // The eye is at the origin: a triangle faces it when its normal points back at it.
        let facing = normal.dot(&a.p) < 0.0; // false for NaN (non-finite poses)
        if !facing {
            continue;
        }
        let mut clipped = [a; 4];
        let count = clip_near(&[a, b, c], &mut clipped);
        let screen = |v: &ViewVertex| {
            let (x, y) = camera.camera_to_pixel(&v.p);
            ScreenVertex {
                x,
                y,
                inv_z: 1.0 / v.p.z,
                shade_over_z: v.shade / v.p.z,
            }
        };
        for k in 1..count.saturating_sub(1) {
            let tri = [
                screen(&clipped[0]),
                screen(&clipped[k]),
                screen(&clipped[k + 1]),
            ];
            rasterize(width, height, tri, &mut fragment);
        }
    }
}

/// The shade of a fragment from its 1/depth and shade/depth.
pub(crate) fn shade_at(inv_z: f32, shade_over_z: f32) -> f32 {
    shade_over_z / inv_z
}

/// Sutherland–Hodgman against z = NEAR; writes up to four vertices, returns how many.
fn clip_near(input: &[ViewVertex; 3], out: &mut [ViewVertex; 4]) -> usize {
    let mut count = 0;
    for i in 0..3 {
        let (cur, next) = (input[i], input[(i + 1) % 3]);
        let (cur_in, next_in) = (cur.p.z >= NEAR, next.p.z >= NEAR);
        if cur_in {
            out[count] = cur;
            count += 1;
        }
        if cur_in != next_in {
            let t = (NEAR - cur.p.z) / (next.p.z - cur.p.z);
            out[count] = ViewVertex {
                p: cur.p + (next.p - cur.p) * t,
                shade: cur.shade + (next.shade - cur.shade) * t,
            };
            count += 1;
        }
    }
    count
}

/// Twice the signed area of (a, b, p); positive when p is left of a→b in y-down pixels
/// seen as a right-handed plane.
fn edge(a: &ScreenVertex, b: &ScreenVertex, x: f64, y: f64) -> f64 {
    (b.x - a.x) * (y - a.y) - (b.y - a.y) * (x - a.x)
}

/// Whether samples exactly on edge a→b belong to this triangle. Of two triangles
/// sharing an edge (traversed in opposite directions) exactly one owns it, so no sample
/// is drawn twice or missed.
fn owns_edge(a: &ScreenVertex, b: &ScreenVertex) -> bool {
    let (dx, dy) = (b.x - a.x, b.y - a.y);
    dy < 0.0 || (dy == 0.0 && dx > 0.0)
}

fn rasterize(
    width: usize,
    height: usize,
    tri: [ScreenVertex; 3],
    fragment: &mut impl FnMut(usize, f32, f32),
) {
    if !tri.iter().all(|v| v.x.is_finite() && v.y.is_finite()) {
        return;
    }
    let [a, mut b, mut c] = tri;
    let mut area = edge(&a, &b, c.x, c.y);
    if area < 0.0 {
        std::mem::swap(&mut b, &mut c);
        area = -area;
    }
    let has_area = area > 1e-12;
    if !has_area {
        return;
    }
    let x0 = a.x.min(b.x).min(c.x).floor().max(0.0);
    let x1 = a.x.max(b.x).max(c.x).ceil().min(width as f64);
    let y0 = a.y.min(b.y).min(c.y).floor().max(0.0);
    let y1 = a.y.max(b.y).max(c.y).ceil().min(height as f64);
    if !(x0 < x1 && y0 < y1) {
        return;
    }
    let (x0, x1, y0, y1) = (x0 as usize, x1 as usize, y0 as usize, y1 as usize);
    // Each edge function weights the vertex opposite it.
    let edges = [(b, c), (c, a), (a, b)];
    let owns = edges.map(|(p, q)| owns_edge(&p, &q));
    let step_x = edges.map(|(p, q)| -(q.y - p.y));
    let inv_area = 1.0 / area;
    let verts = [a, b, c];
    let inv_z_dx = (0..3).map(|k| step_x[k] * verts[k].inv_z).sum::<f64>() * inv_area;
    let shade_over_z_dx = (0..3)
        .map(|k| step_x[k] * verts[k].shade_over_z)
        .sum::<f64>()
        * inv_area;
    let (px0, py0) = (x0 as f64 + 0.5, y0 as f64 + 0.5);
    for y in y0..y1 {
        let py = py0 + (y - y0) as f64;
        let w_row = edges.map(|(p, q)| edge(&p, &q, px0, py));
        // Each edge function is linear along the row: solve for where all three are
        // non-negative and walk only that span (one sample of slack each side for
        // rounding; the exact test below decides).
        let (mut lo, mut hi) = (0.0f64, (x1 - x0) as f64);
        for k in 0..3 {
            let (value, slope) = (w_row[k], step_x[k]);
            if slope > 0.0 {
                lo = lo.max(-value / slope);
            } else if slope < 0.0 {
                hi = hi.min(value / -slope);
            } else if value < 0.0 {
                hi = -1.0;
            }
        }
        if hi < lo {
            continue;
        }
        let start = x0 + (lo.floor() as usize).saturating_sub(1);
        let end = x1.min(x0 + hi.ceil() as usize + 2);
        let offset = (start - x0) as f64;
        let mut w = [0, 1, 2].map(|k| w_row[k] + step_x[k] * offset);
        // 1/z and shade/z are affine in the image too: step them along the row.
        let mut inv_z = (0..3).map(|k| w[k] * verts[k].inv_z).sum::<f64>() * inv_area;
        let mut shade_over_z = (0..3).map(|k| w[k] * verts[k].shade_over_z).sum::<f64>() * inv_area;
        let row = y * width;
        for x in start..end {
            let inside = (0..3).all(|k| w[k] > 0.0 || (w[k] == 0.0 && owns[k]));
            if inside {
                fragment(row + x, inv_z as f32, shade_over_z as f32);
            }
            for k in 0..3 {
                w[k] += step_x[k];
            }
            inv_z += inv_z_dx;
            shade_over_z += shade_over_z_dx;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn vertex(x: f64, y: f64) -> ScreenVertex {
        ScreenVertex {
            x,
            y,
            inv_z: 1.0,
            shade_over_z: 1.0,
        }
    }

    #[test]
    fn shared_edges_cover_each_sample_once() {
        // A square split along its diagonal, sample centres on the diagonal included.
        let mut hits = [0u32; 16];
        let quad = [
            vertex(0.5, 0.5),
            vertex(3.5, 0.5),
            vertex(3.5, 3.5),
            vertex(0.5, 3.5),
        ];
        for tri in [[quad[0], quad[1], quad[2]], [quad[0], quad[2], quad[3]]] {
            rasterize(4, 4, tri, &mut |i, _, _| hits[i] += 1);
        }
        // Samples strictly inside the square or on its diagonal: each exactly once.
        for y in 0..4 {
            for x in 0..4 {
                let count = hits[y * 4 + x];
                assert!(count <= 1, "sample ({x}, {y}) drawn {count} times");
            }
        }
        assert_eq!(hits[5], 1); // (1.5, 1.5) on the diagonal
        assert_eq!(hits[10], 1); // (2.5, 2.5) on the diagonal
        assert_eq!(hits[6], 1); // (2.5, 1.5) off the diagonal
    }

    /// Deterministic pseudo-random numbers in [lo, hi) for test triangles.
    fn lcg(state: &mut u64, lo: f64, hi: f64) -> f64 {
        *state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        lo + (hi - lo) * ((*state >> 11) as f64 / (1u64 << 53) as f64)
    }

    #[test]
    fn row_spans_cover_exactly_what_a_full_scan_covers() {
        let (w, h) = (48usize, 32usize);
        let mut state = 7u64;
        for _ in 0..500 {
            let mut v = || vertex(lcg(&mut state, -20.0, 68.0), lcg(&mut state, -20.0, 52.0));
            let tri = [v(), v(), v()];
            let mut fast = vec![false; w * h];
            rasterize(w, h, tri, &mut |i, _, _| fast[i] = true);
            // Reference: the same inside test at every sample of the image.
            let [a, mut b, mut c] = tri;
            if edge(&a, &b, c.x, c.y) < 0.0 {
                std::mem::swap(&mut b, &mut c);
            }
            let has_area = edge(&a, &b, c.x, c.y) > 1e-12;
            let edges = [(b, c), (c, a), (a, b)];
            for y in 0..h {
                for x in 0..w {
                    let (px, py) = (x as f64 + 0.5, y as f64 + 0.5);
                    let inside = has_area
                        && edges.iter().all(|(p, q)| {
                            let e = edge(p, q, px, py);
                            e > 0.0 || (e == 0.0 && owns_edge(p, q))
                        });
                    assert_eq!(fast[y * w + x], inside, "sample ({x}, {y}) of {tri:?}");
                }
            }
        }
    }

    #[test]
    fn winding_does_not_matter_and_degenerates_draw_nothing() {
        let mut a = 0;
        rasterize(
            8,
            8,
            [vertex(0.0, 0.0), vertex(8.0, 0.0), vertex(0.0, 8.0)],
            &mut |_, _, _| a += 1,
        );
        let mut b = 0;
        rasterize(
            8,
            8,
            [vertex(0.0, 0.0), vertex(0.0, 8.0), vertex(8.0, 0.0)],
            &mut |_, _, _| b += 1,
        );
        assert_eq!(a, b);
        assert!(a > 20);
        let mut none = 0;
        rasterize(
            8,
            8,
            [vertex(0.0, 0.0), vertex(4.0, 4.0), vertex(8.0, 8.0)],
            &mut |_, _, _| none += 1,
        );
        rasterize(
            8,
            8,
            [vertex(f64::NAN, 0.0), vertex(4.0, 4.0), vertex(8.0, 0.0)],
            &mut |_, _, _| none += 1,
        );
        assert_eq!(none, 0);
    }

    #[test]
    fn clipping_keeps_the_part_in_front() {
        let v = |z| ViewVertex {
            p: Vec3::new(0.0, 0.0, z),
            shade: 1.0,
        };
        let mut out = [v(0.0); 4];
        assert_eq!(clip_near(&[v(1.0), v(2.0), v(3.0)], &mut out), 3);
        assert_eq!(clip_near(&[v(-1.0), v(2.0), v(3.0)], &mut out), 4);
        assert!(out.iter().all(|o| o.p.z >= NEAR - 1e-12));
        assert_eq!(clip_near(&[v(-1.0), v(-2.0), v(3.0)], &mut out), 3);
        assert_eq!(clip_near(&[v(-1.0), v(-2.0), v(-3.0)], &mut out), 0);
    }
}
