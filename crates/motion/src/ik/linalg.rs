//! The 6 × 6 algebra of one damped least-squares step, written out for the one size IK uses.
//!
//! nalgebra's generic `J * Jᵀ`, `cholesky()`, `solve` and `Jᵀ * y` were ~15 % of a stance
//! search's CPU (column views, strides and loops over the padded 10 columns). These functions
//! perform the same floating-point operations in the same order, so every value has the same
//! bits: J Jᵀ is summed column by column from the first, and only its lower triangle is formed
//! (the products commute, so it is exactly symmetric and the factorisation reads no more).

use nalgebra::Vector6;

use crate::chain::{Jacobian, MAX_VARS};

/// The lower triangle (row ≥ column) of J Jᵀ, row-major; the upper entries are unused.
#[derive(Debug, Clone, Copy)]
pub(super) struct Gram([[f64; 6]; 6]);

// Index loops with constant bounds: the compiler unrolls them into straight-line code
// without bounds checks, which iterator chains over the rows did not get.
#[allow(clippy::needless_range_loop)]
impl Gram {
    /// J Jᵀ of a Jacobian whose columns from `n` on are zero.
    pub(super) fn of(jac: &Jacobian, n: usize) -> Gram {
        let j = jac.as_slice();
        let mut g = [[0.0; 6]; 6];
        if n > 0 {
            for r in 0..6 {
                for c in 0..=r {
                    g[r][c] = j[r] * j[c];
                }
            }
        }
        for k in 1..n.min(MAX_VARS) {
            let col = &j[k * 6..k * 6 + 6];
            for r in 0..6 {
                for c in 0..=r {
                    g[r][c] += col[r] * col[c];
                }
            }
        }
        // The zero columns add +0: the same value, but a -0 sum turns +0.
        if n < MAX_VARS {
            for r in 0..6 {
                for c in 0..=r {
                    g[r][c] += 0.0;
                }
            }
        }
        Gram(g)
    }

    /// Solves (J Jᵀ + λ² I) y = e by Cholesky factorisation, as nalgebra's `cholesky()` and
    /// `solve` do it; `None` when the matrix is not positive definite.
    pub(super) fn solve_damped(&self, lambda2: f64, e: &Vector6<f64>) -> Option<[f64; 6]> {
        let mut l = self.0;
        for i in 0..6 {
            for c in 0..i {
                // The identity's off-diagonal zeros times λ² are +0 too.
                l[i][c] += 0.0;
            }
            l[i][i] += lambda2;
        }
        for j in 0..6 {
            for k in 0..j {
                let f = l[j][k];
                for i in j..6 {
                    l[i][j] -= f * l[i][k];
                }
            }
            let d = l[j][j];
            // nalgebra refuses a zero, a negative and a NaN pivot.
            if d.is_nan() || d <= 0.0 {
                return None;
            }
            let d = d.sqrt();
            l[j][j] = d;
            for i in j + 1..6 {
                l[i][j] /= d;
            }
        }
        let mut y = [e[0], e[1], e[2], e[3], e[4], e[5]];
        // L z = e, then Lᵀ y = z.
        for i in 0..6 {
            let v = y[i] / l[i][i];
            y[i] = v;
            for r in i + 1..6 {
                y[r] -= v * l[r][i];
            }
        }
        for i in (0..6).rev() {
            let mut dot = 0.0;
            for r in i + 1..6 {
                dot += l[r][i] * y[r];
            }
            y[i] = (y[i] - dot) / l[i][i];
        }
        Some(y)
    }
}

/// Jᵀ y for the first `n` columns (the rest of the result is zero).
pub(super) fn jt_times(jac: &Jacobian, y: &[f64; 6], n: usize) -> [f64; MAX_VARS] {
    let j = jac.as_slice();
    let mut out = [0.0; MAX_VARS];
    for (o, col) in out.iter_mut().zip(j.chunks_exact(6)).take(n) {
        *o = col[0] * y[0]
            + col[1] * y[1]
            + col[2] * y[2]
            + col[3] * y[3]
            + col[4] * y[4]
            + col[5] * y[5];
    }
    out
}

#[cfg(test)]
mod tests {
    use nalgebra::{Matrix6, SVector};
    use rand::{RngExt, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    use super::*;

    fn bits(v: &[f64]) -> Vec<u64> {
        v.iter().map(|x| x.to_bits()).collect()
    }

    /// The nalgebra code the functions replace, as `descend` had it.
    fn reference(jac: &Jacobian, lambda: f64, e: &Vector6<f64>) -> Option<[f64; MAX_VARS]> {
        let jjt: Matrix6<f64> = jac * jac.transpose();
        let jjt = jjt + Matrix6::identity() * (lambda * lambda);
        let y = jjt.cholesky()?.solve(e);
        let dq: SVector<f64, MAX_VARS> = jac.transpose() * y;
        Some(dq.into())
    }

    #[test]
    fn the_written_out_step_has_the_bits_of_nalgebras() {
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        let mut solved = 0;
        for trial in 0..4000 {
            let n = 1 + trial % MAX_VARS;
            let mut jac = Jacobian::zeros();
            for k in 0..n {
                for r in 0..6 {
                    // Exact zeros (a slide's angular rows, an axis's own component) and signed ones.
                    jac[(r, k)] = match rng.random_range(0..8) {
                        0 => 0.0,
                        1 => -0.0,
                        _ => rng.random_range(-1.5..1.5),
                    };
                }
            }
            let lambda = [1e-6, 1e-3, 0.2, 8.0, 1e-12, 0.0][trial % 6];
            let e = Vector6::from_fn(|_, _| rng.random_range(-0.5..0.5));
            let ours = Gram::of(&jac, n)
                .solve_damped(lambda * lambda, &e)
                .map(|y| jt_times(&jac, &y, n));
            match (ours, reference(&jac, lambda, &e)) {
                (Some(a), Some(b)) => {
                    solved += 1;
                    assert_eq!(bits(&a[..n]), bits(&b[..n]), "trial {trial}");
                }
                (None, None) => {}
                (a, b) => panic!("trial {trial}: {a:?} vs {b:?}"),
            }
        }
        assert!(solved > 3000, "{solved}");
    }

    #[test]
    fn a_singular_matrix_is_refused() {
        let mut jac = Jacobian::zeros();
        jac[(0, 0)] = 1.0;
        let e = Vector6::repeat(1.0);
        assert!(Gram::of(&jac, 1).solve_damped(0.0, &e).is_none());
        assert!(Gram::of(&jac, 1).solve_damped(1e-6, &e).is_some());
    }
}
