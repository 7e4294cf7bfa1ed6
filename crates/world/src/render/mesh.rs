//! Triangle meshes of the primitive shapes, in the shape's own frame.
//!
//! Every triangle winds counter-clockwise seen from outside, so its geometric normal
//! points out of the solid; the renderer relies on this for back-face culling.
//! Round shapes are surfaces of revolution about local z (the URDF axis) built from one
//! profile, so the cylinder, sphere and capsule share one code path.

use std::f64::consts::{FRAC_PI_2, TAU};

use crate::geometry::{Shape, Vec3};

/// Segments around the axis of round shapes: smooth enough at kitchen-object scale.
const SEGMENTS: usize = 32;
/// Latitude steps per hemisphere of spheres and capsule caps.
const CAP_RINGS: usize = 8;

/// An indexed triangle mesh with one shading normal per vertex.
#[derive(Debug, Clone, Default)]
pub(crate) struct Mesh {
    /// Vertex positions.
    pub positions: Vec<Vec3>,
    /// Unit shading normals, one per vertex.
    pub normals: Vec<Vec3>,
    /// Counter-clockwise triangles (seen from outside) into `positions`.
    pub triangles: Vec<[u32; 3]>,
}

/// A point of a surface-of-revolution profile: radius, height, and the normal's radial
/// and axial parts.
#[derive(Debug, Clone, Copy)]
struct ProfilePoint {
    radius: f64,
    z: f64,
    normal_radial: f64,
    normal_z: f64,
}

impl Mesh {
    /// The mesh of `shape`; negative sizes are taken by magnitude.
    pub(crate) fn of(shape: &Shape) -> Mesh {
        match *shape {
            Shape::Box { half_extents } => box_mesh(half_extents.abs()),
            Shape::Cylinder {
                radius,
                half_length,
            } => lathe(&cylinder_profile(radius.abs(), half_length.abs())),
            Shape::Sphere { radius } => lathe(&capsule_profile(radius.abs(), 0.0)),
            Shape::Capsule {
                radius,
                half_length,
            } => lathe(&capsule_profile(radius.abs(), half_length.abs())),
        }
    }

    fn push_vertex(&mut self, position: Vec3, normal: Vec3) -> u32 {
        let index = self.positions.len() as u32;
        self.positions.push(position);
        self.normals.push(normal);
        index
    }
}

fn box_mesh(h: Vec3) -> Mesh {
    let mut mesh = Mesh::default();
    for axis in 0..3 {
        for sign in [1.0, -1.0] {
            let normal = Vec3::ith(axis, sign);
            // (u, v, normal) is right-handed, so u, v walk counter-clockwise about it.
            let (mut u, mut v) = (
                Vec3::ith((axis + 1) % 3, 1.0),
                Vec3::ith((axis + 2) % 3, 1.0),
            );
            if sign < 0.0 {
                std::mem::swap(&mut u, &mut v);
            }
            let centre = normal.component_mul(&h);
            let (du, dv) = (u.component_mul(&h), v.component_mul(&h));
            let corners = [
                centre - du - dv,
                centre + du - dv,
                centre + du + dv,
                centre - du + dv,
            ];
            let first = mesh.positions.len() as u32;
            for corner in corners {
                mesh.push_vertex(corner, normal);
            }
            mesh.triangles.push([first, first + 1, first + 2]);
            mesh.triangles.push([first, first + 2, first + 3]);
        }
    }
    mesh
}

fn cylinder_profile(radius: f64, half_length: f64) -> Vec<ProfilePoint> {
    let p = |radius, z, normal_radial, normal_z| ProfilePoint {
        radius,
        z,
        normal_radial,
        normal_z,
    };
    // Repeated points with different normals give the rims sharp edges.
    vec![
        p(0.0, half_length, 0.0, 1.0),
        p(radius, half_length, 0.0, 1.0),
        p(radius, half_length, 1.0, 0.0),
        p(radius, -half_length, 1.0, 0.0),
        p(radius, -half_length, 0.0, -1.0),
        p(0.0, -half_length, 0.0, -1.0),
    ]
}

/// Two hemispherical caps joined by a cylinder of `half_length` (a sphere when zero).
fn capsule_profile(radius: f64, half_length: f64) -> Vec<ProfilePoint> {
    let mut profile = Vec::with_capacity(2 * CAP_RINGS + 2);
    for (offset, from, to) in [
        (half_length, FRAC_PI_2, 0.0),
        (-half_length, 0.0, -FRAC_PI_2),
    ] {
        for i in 0..=CAP_RINGS {
            let latitude = from + (to - from) * i as f64 / CAP_RINGS as f64;
            let (s, c) = latitude.sin_cos();
            // cos(pi/2) is 6e-17, not 0: snap the poles so they make no sliver triangles.
            let c = if latitude.abs() == FRAC_PI_2 { 0.0 } else { c };
            profile.push(ProfilePoint {
                radius: radius * c,
                z: offset + radius * s,
                normal_radial: c,
                normal_z: s,
            });
        }
    }
    profile
}

/// Revolves a top-to-bottom profile about z.
fn lathe(profile: &[ProfilePoint]) -> Mesh {
    let mut mesh = Mesh::default();
    let ring = SEGMENTS + 1; // the seam vertex is repeated so indices stay simple
    for point in profile {
        for j in 0..ring {
            let (s, c) = (TAU * j as f64 / SEGMENTS as f64).sin_cos();
            mesh.push_vertex(
                Vec3::new(point.radius * c, point.radius * s, point.z),
                Vec3::new(
                    point.normal_radial * c,
                    point.normal_radial * s,
                    point.normal_z,
                ),
            );
        }
    }
    for i in 0..profile.len().saturating_sub(1) {
        let (a, b) = (profile[i], profile[i + 1]);
        if (a.radius - b.radius).abs() < 1e-12 * (1.0 + a.radius) && (a.z - b.z).abs() < 1e-12 {
            continue; // a crease: same position, new normal, no area
        }
        for j in 0..SEGMENTS {
            let here = (i * ring + j) as u32;
            let next = here + 1;
            let (below, below_next) = (here + ring as u32, next + ring as u32);
            // Down the profile then around the axis is counter-clockwise seen from outside.
            if a.radius > 0.0 {
                mesh.triangles.push([here, below, next]);
            }
            if b.radius > 0.0 {
                mesh.triangles.push([below, below_next, next]);
            }
        }
    }
    mesh
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    fn shapes() -> Vec<Shape> {
        vec![
            Shape::Box {
                half_extents: Vec3::new(0.3, 0.2, 0.1),
            },
            Shape::Cylinder {
                radius: 0.1,
                half_length: 0.4,
            },
            Shape::Sphere { radius: 0.25 },
            Shape::Capsule {
                radius: 0.05,
                half_length: 0.2,
            },
        ]
    }

    #[test]
    fn triangles_face_outwards_and_agree_with_normals() {
        for shape in shapes() {
            let mesh = Mesh::of(&shape);
            assert!(!mesh.triangles.is_empty());
            for t in &mesh.triangles {
                let [a, b, c] = t.map(|i| mesh.positions[i as usize]);
                let n = (b - a).cross(&(c - a));
                assert!(n.norm() > 1e-12, "{shape:?}: degenerate triangle");
                let centroid = (a + b + c) / 3.0;
                assert!(n.dot(&centroid) > 0.0, "{shape:?}: inward triangle");
                for i in *t {
                    assert!(
                        n.dot(&mesh.normals[i as usize]) > 0.0,
                        "{shape:?}: normal flips"
                    );
                }
            }
        }
    }

    #[test]
    fn vertices_lie_on_the_surface() {
        let sphere = Mesh::of(&Shape::Sphere { radius: 0.25 });
        assert!(
            sphere
                .positions
                .iter()
                .all(|p| (p.norm() - 0.25).abs() < 1e-12)
        );
        let capsule = Mesh::of(&Shape::Capsule {
            radius: 0.05,
            half_length: 0.2,
        });
        let z_max = capsule
            .positions
            .iter()
            .map(|p| p.z)
            .fold(f64::MIN, f64::max);
        assert!((z_max - 0.25).abs() < 1e-12);
        let cylinder = Mesh::of(&Shape::Cylinder {
            radius: 0.1,
            half_length: 0.4,
        });
        for p in &cylinder.positions {
            assert!(p.xy().norm() <= 0.1 + 1e-12 && p.z.abs() <= 0.4 + 1e-12);
        }
    }

    #[test]
    fn surface_area_approaches_the_exact_one() {
        let area = |m: &Mesh| {
            m.triangles
                .iter()
                .map(|t| {
                    let [a, b, c] = t.map(|i| m.positions[i as usize]);
                    (b - a).cross(&(c - a)).norm() / 2.0
                })
                .sum::<f64>()
        };
        let sphere = area(&Mesh::of(&Shape::Sphere { radius: 1.0 }));
        assert!((sphere / (4.0 * PI) - 1.0).abs() < 0.03, "{sphere}");
        let cube = area(&Mesh::of(&Shape::Box {
            half_extents: Vec3::repeat(0.5),
        }));
        assert!((cube - 6.0).abs() < 1e-12);
    }
}
