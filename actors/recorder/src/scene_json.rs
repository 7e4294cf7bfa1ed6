//! The `foxglove.SceneUpdate` JSON of the visualization channel, written straight into a
//! string. Building a `serde_json::Value` tree per frame (a map per pose, per colour, per
//! vector) was most of the recorder's time beside the solving worker: an Obstacles-dual episode
//! draws ~400 frames of the whole robot. Numbers are written with 6 decimals at most (a
//! micrometre, a millionth of a quaternion), which is far below what a viewer shows and makes
//! the file a third shorter than shortest-round-trip floats.

use std::fmt::Write as _;

use world::{Pose, Rgba, Shape};

/// Appends `x` with at most 6 decimals, trailing zeros dropped (`1.5`, `-0.000123`, `2`).
/// Non-finite values, which JSON cannot carry, are written as 0.
pub(crate) fn number(out: &mut String, x: f64) {
    const SCALE: f64 = 1e6;
    if !x.is_finite() || (x * SCALE).abs() >= i64::MAX as f64 {
        out.push('0');
        return;
    }
    let v = (x * SCALE).round() as i64;
    if v < 0 {
        out.push('-');
    }
    let v = v.unsigned_abs();
    let (int, mut frac) = (v / 1_000_000, v % 1_000_000);
    let _ = write!(out, "{int}");
    if frac == 0 {
        return;
    }
    let mut digits = 6;
    while frac % 10 == 0 {
        frac /= 10;
        digits -= 1;
    }
    let _ = write!(out, ".{frac:0digits$}");
}

fn xyz(out: &mut String, x: f64, y: f64, z: f64) {
    out.push_str("{\"x\":");
    number(out, x);
    out.push_str(",\"y\":");
    number(out, y);
    out.push_str(",\"z\":");
    number(out, z);
    out.push('}');
}

fn pose(out: &mut String, p: &Pose) {
    let t = p.translation.vector;
    let q = p.rotation.coords;
    out.push_str("{\"position\":");
    xyz(out, t.x, t.y, t.z);
    out.push_str(",\"orientation\":{\"x\":");
    number(out, q.x);
    out.push_str(",\"y\":");
    number(out, q.y);
    out.push_str(",\"z\":");
    number(out, q.z);
    out.push_str(",\"w\":");
    number(out, q.w);
    out.push_str("}}");
}

fn color(out: &mut String, c: &Rgba) {
    let [r, g, b, a] = c.0;
    out.push_str("{\"r\":");
    number(out, f64::from(r));
    out.push_str(",\"g\":");
    number(out, f64::from(g));
    out.push_str(",\"b\":");
    number(out, f64::from(b));
    out.push_str(",\"a\":");
    number(out, f64::from(a));
    out.push('}');
}

/// One primitive (`{"pose":…,"size":…,"color":…}`), after a comma if the list is not empty.
fn primitive(list: &mut String, p: &Pose, size: (f64, f64, f64), c: &Rgba, cylinder: bool) {
    if !list.is_empty() {
        list.push(',');
    }
    list.push_str("{\"pose\":");
    pose(list, p);
    list.push_str(",\"size\":");
    xyz(list, size.0, size.1, size.2);
    if cylinder {
        list.push_str(",\"bottom_scale\":1,\"top_scale\":1");
    }
    list.push_str(",\"color\":");
    color(list, c);
    list.push('}');
}

/// Scratch lists of an entity's primitives, kept between frames to spare allocations.
#[derive(Default)]
pub(crate) struct EntityWriter {
    cubes: String,
    spheres: String,
    cylinders: String,
}

impl EntityWriter {
    /// Appends one `foxglove.SceneEntity` (id `id`, stamped `ns`) of `shapes` to `out`.
    pub(crate) fn entity(
        &mut self,
        out: &mut String,
        id: &str,
        ns: u64,
        shapes: impl Iterator<Item = (Shape, Pose, Rgba)>,
    ) {
        self.cubes.clear();
        self.spheres.clear();
        self.cylinders.clear();
        for (shape, p, c) in shapes {
            match shape {
                Shape::Box { half_extents: h } => primitive(
                    &mut self.cubes,
                    &p,
                    (2.0 * h.x, 2.0 * h.y, 2.0 * h.z),
                    &c,
                    false,
                ),
                Shape::Sphere { radius: r } => {
                    let d = 2.0 * r;
                    primitive(&mut self.spheres, &p, (d, d, d), &c, false)
                }
                Shape::Cylinder {
                    radius: r,
                    half_length: l,
                } => primitive(
                    &mut self.cylinders,
                    &p,
                    (2.0 * r, 2.0 * r, 2.0 * l),
                    &c,
                    true,
                ),
                Shape::Capsule {
                    radius: r,
                    half_length: l,
                } => {
                    let d = 2.0 * r;
                    primitive(&mut self.cylinders, &p, (d, d, 2.0 * l), &c, true);
                    for z in [-l, l] {
                        let cap = p * Pose::translation(0.0, 0.0, z);
                        primitive(&mut self.spheres, &cap, (d, d, d), &c, false);
                    }
                }
            }
        }
        let id = serde_json::to_string(id).unwrap_or_else(|_| "\"?\"".to_string());
        let _ = write!(
            out,
            "{{\"timestamp\":{{\"sec\":{},\"nsec\":{}}},\"frame_id\":\"world\",\"id\":{id},\
             \"lifetime\":{{\"sec\":0,\"nsec\":0}},\"frame_locked\":false,\"metadata\":[],\
             \"arrows\":[],\"cubes\":[{}],\"spheres\":[{}],\"cylinders\":[{}],\"lines\":[],\
             \"triangles\":[],\"texts\":[],\"models\":[]}}",
            ns / 1_000_000_000,
            ns % 1_000_000_000,
            self.cubes,
            self.spheres,
            self.cylinders
        );
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn num(x: f64) -> String {
        let mut s = String::new();
        number(&mut s, x);
        s
    }

    #[test]
    fn numbers_are_json_and_within_a_micro_unit() {
        assert_eq!(num(0.0), "0");
        assert_eq!(num(-0.0), "0");
        assert_eq!(num(2.0), "2");
        assert_eq!(num(1.5), "1.5");
        assert_eq!(num(-0.000123), "-0.000123");
        assert_eq!(num(0.0000004), "0");
        assert_eq!(num(-3.0000005), "-3.000001");
        assert_eq!(num(f64::NAN), "0");
        assert_eq!(num(f64::INFINITY), "0");
        for &x in &[
            0.1234567,
            -7.654321,
            12345.678901,
            1e-7,
            -0.5,
            0.999_999_9,
            3.3,
        ] {
            let back: f64 = serde_json::from_str(&num(x)).expect("a JSON number");
            assert!((back - x).abs() <= 5e-7, "{x} -> {}", num(x));
        }
    }

    #[test]
    fn an_entity_is_valid_json_with_each_kind_of_primitive() {
        let c = Rgba([0.5, 0.25, 1.0, 1.0]);
        let p = Pose::translation(1.0, -2.0, 0.5);
        let shapes = vec![
            (
                Shape::Box {
                    half_extents: world::Vec3::new(0.1, 0.2, 0.3),
                },
                p,
                c,
            ),
            (Shape::Sphere { radius: 0.05 }, p, c),
            (
                Shape::Capsule {
                    radius: 0.02,
                    half_length: 0.1,
                },
                p,
                c,
            ),
        ];
        let mut out = String::new();
        EntityWriter::default().entity(&mut out, "body/\"odd\"", 1_500_000_000, shapes.into_iter());
        let v: serde_json::Value = serde_json::from_str(&out).expect("valid JSON");
        assert_eq!(v["id"], "body/\"odd\"");
        assert_eq!(v["timestamp"]["sec"], 1);
        assert_eq!(v["timestamp"]["nsec"], 500_000_000);
        assert_eq!(v["cubes"][0]["size"]["y"], 0.4);
        assert_eq!(v["cubes"][0]["pose"]["position"]["y"], -2.0);
        assert_eq!(
            v["spheres"].as_array().map(Vec::len),
            Some(3),
            "sphere + 2 caps"
        );
        assert_eq!(v["cylinders"][0]["top_scale"], 1);
        assert_eq!(v["spheres"][1]["pose"]["position"]["z"], 0.4);
        assert_eq!(v["cubes"][0]["color"]["g"], 0.25);
    }
}
