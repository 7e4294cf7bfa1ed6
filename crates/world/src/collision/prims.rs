//! Closed-form overlap tests between the checker's primitives, all in world coordinates.

use nalgebra::{Matrix3, Vector3};

use super::env::max;

/// A ball.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Sphere {
    pub c: Vector3<f64>,
    pub r: f64,
}

/// An oriented box: centre, axes as columns of `rot`, half extents.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Obb {
    pub c: Vector3<f64>,
    pub rot: Matrix3<f64>,
    pub h: Vector3<f64>,
}

/// A solid cylinder: centre, unit axis, radius, half length.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Cyl {
    pub c: Vector3<f64>,
    pub axis: Vector3<f64>,
    pub r: f64,
    pub h: f64,
}

/// A capsule: segment centre, unit axis, radius, half length of the segment.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Caps {
    pub c: Vector3<f64>,
    pub axis: Vector3<f64>,
    pub r: f64,
    pub h: f64,
}

#[inline]
pub(crate) fn sphere_sphere(a: &Sphere, b: &Sphere) -> bool {
    let r = a.r + b.r;
    (a.c - b.c).norm_squared() <= r * r
}

#[inline]
pub(crate) fn sphere_obb(s: &Sphere, o: &Obb) -> bool {
    let d = o.rot.tr_mul(&(s.c - o.c));
    let mut dist2 = 0.0;
    for i in 0..3 {
        let e = d[i].abs() - o.h[i];
        if e > 0.0 {
            dist2 += e * e;
        }
    }
    dist2 <= s.r * s.r
}

#[inline]
pub(crate) fn sphere_cyl(s: &Sphere, c: &Cyl) -> bool {
    let v = s.c - c.c;
    let a = v.dot(&c.axis);
    let radial2 = max(v.norm_squared() - a * a, 0.0);
    let da = max(a.abs() - c.h, 0.0);
    let rl = radial2.sqrt();
    let dr = max(rl - c.r, 0.0);
    da * da + dr * dr <= s.r * s.r
}

#[inline]
pub(crate) fn sphere_capsule(s: &Sphere, c: &Caps) -> bool {
    let v = s.c - c.c;
    let a = v.dot(&c.axis).clamp(-c.h, c.h);
    let r = s.r + c.r;
    (v - c.axis * a).norm_squared() <= r * r
}

/// Separating-axis test of two oriented boxes (touching counts as overlap).
pub(crate) fn obb_obb(a: &Obb, b: &Obb) -> bool {
    // Work in a's frame: r = a^T b, t = a^T (cb - ca).
    let r = a.rot.tr_mul(&b.rot);
    let t = a.rot.tr_mul(&(b.c - a.c));
    let eps = 1e-9;
    let ar = r.abs().add_scalar(eps);
    for i in 0..3 {
        let ra = a.h[i];
        let rb = b.h[0] * ar[(i, 0)] + b.h[1] * ar[(i, 1)] + b.h[2] * ar[(i, 2)];
        if t[i].abs() > ra + rb {
            return false;
        }
    }
    for j in 0..3 {
        let ra = a.h[0] * ar[(0, j)] + a.h[1] * ar[(1, j)] + a.h[2] * ar[(2, j)];
        let rb = b.h[j];
        let tj = t[0] * r[(0, j)] + t[1] * r[(1, j)] + t[2] * r[(2, j)];
        if tj.abs() > ra + rb {
            return false;
        }
    }
    for i in 0..3 {
        let (i1, i2) = ((i + 1) % 3, (i + 2) % 3);
        for j in 0..3 {
            let (j1, j2) = ((j + 1) % 3, (j + 2) % 3);
            let ra = a.h[i1] * ar[(i2, j)] + a.h[i2] * ar[(i1, j)];
            let rb = b.h[j1] * ar[(i, j2)] + b.h[j2] * ar[(i, j1)];
            let tv = (t[i2] * r[(i1, j)] - t[i1] * r[(i2, j)]).abs();
            if tv > ra + rb {
                return false;
            }
        }
    }
    true
}

/// The oriented box around a cylinder or capsule (axis along the box's z).
pub(crate) fn obb_around(c: &Vector3<f64>, axis: &Vector3<f64>, r: f64, h: f64) -> Obb {
    let helper = if axis.x.abs() < 0.9 {
        Vector3::x()
    } else {
        Vector3::y()
    };
    let u = axis.cross(&helper).normalize();
    let v = axis.cross(&u);
    Obb {
        c: *c,
        rot: Matrix3::from_columns(&[u, v, *axis]),
        h: Vector3::new(r, r, h),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Rotation3;

    fn obb(c: [f64; 3], yaw: f64, h: [f64; 3]) -> Obb {
        Obb {
            c: Vector3::from(c),
            rot: *Rotation3::from_euler_angles(0.0, 0.0, yaw).matrix(),
            h: Vector3::from(h),
        }
    }

    #[test]
    fn sat_separates_and_overlaps() {
        let a = obb([0.0, 0.0, 0.0], 0.0, [0.5, 0.5, 0.5]);
        assert!(obb_obb(&a, &obb([0.99, 0.0, 0.0], 0.0, [0.5, 0.5, 0.5])));
        assert!(!obb_obb(&a, &obb([1.01, 0.0, 0.0], 0.0, [0.5, 0.5, 0.5])));
        // Rotated 45 degrees: the corner reaches 0.5 * sqrt(2).
        assert!(obb_obb(
            &a,
            &obb(
                [1.2, 0.0, 0.0],
                std::f64::consts::FRAC_PI_4,
                [0.5, 0.5, 0.5]
            )
        ));
        assert!(!obb_obb(
            &a,
            &obb(
                [1.22, 0.0, 0.0],
                std::f64::consts::FRAC_PI_4,
                [0.5, 0.5, 0.5]
            )
        ));
    }

    #[test]
    fn sphere_tests_are_exact() {
        let s = |x: f64, y: f64, z: f64, r: f64| Sphere {
            c: Vector3::new(x, y, z),
            r,
        };
        let b = obb([0.0, 0.0, 0.0], 0.0, [0.5, 0.5, 0.5]);
        assert!(sphere_obb(&s(0.6, 0.6, 0.0, 0.1415), &b));
        assert!(!sphere_obb(&s(0.6, 0.6, 0.0, 0.141), &b));
        let c = Cyl {
            c: Vector3::zeros(),
            axis: Vector3::z(),
            r: 0.1,
            h: 0.2,
        };
        assert!(sphere_cyl(&s(0.15, 0.0, 0.0, 0.051), &c));
        assert!(!sphere_cyl(&s(0.15, 0.0, 0.0, 0.049), &c));
        assert!(!sphere_cyl(&s(0.13, 0.0, 0.23, 0.04), &c));
        let k = Caps {
            c: Vector3::zeros(),
            axis: Vector3::z(),
            r: 0.1,
            h: 0.2,
        };
        assert!(sphere_capsule(&s(0.0, 0.0, 0.39, 0.1), &k));
        assert!(!sphere_capsule(&s(0.0, 0.0, 0.41, 0.1), &k));
    }
}
