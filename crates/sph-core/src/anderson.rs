//! Anderson acceleration of a fixed-point iteration `x = g(x)` (type II,
//! Walker & Ni 2011): each new iterate combines the last few images
//! `g(x_i)` so that their residuals `g(x_i) − x_i` combine to the least
//! one. On an affine contraction it is GMRES in disguise and reaches the
//! fixed point in a few steps where the plain iteration takes dozens.

use glam::DVec2;
use serde::{Deserialize, Serialize};

/// Differences kept (the depth of the least-squares fit).
pub const DEPTH: usize = 5;

/// The memory of an Anderson iteration (type II): the differences of the
/// last few residuals `f_i = g(x_i) − x_i` and images `g(x_i)`, and the
/// last iterate's pair. On an affine map `g(x) = J x + b` the differences
/// `Δf = (J − I) Δx`, `Δg = J Δx` depend on `J` alone, so they stay valid
/// for a new `b`: a sequence of fixed points whose maps share (nearly) the
/// same `J`, such as one per time step, may keep them from one to the next
/// ([`Anderson::restart`]), and the first step of the next one then jumps
/// along the directions already explored.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Anderson {
    /// `(Δf, Δg)`, oldest first, at most [`DEPTH`].
    diffs: std::collections::VecDeque<(Vec<DVec2>, Vec<DVec2>)>,
    /// `(f, g)` of the last iterate of the current fixed point.
    last: Option<(Vec<DVec2>, Vec<DVec2>)>,
}

impl Anderson {
    /// Starts a new fixed point, keeping the differences of the last ones.
    pub fn restart(&mut self) {
        self.last = None;
    }

    /// Forgets everything.
    pub fn clear(&mut self) {
        self.diffs.clear();
        self.last = None;
    }

    /// Records the iterate whose residual is `f = g(x) − x` and image `g`,
    /// and returns the next iterate: `x = g − Σ_j γ_j Δg_j`, with `γ` the
    /// least-squares fit of `f` by the kept `Δf_j` (normal equations, a
    /// relative ridge of 1e-12 against a singular fit); `g` itself when no
    /// difference is kept. Differences of another length (a map of another
    /// size) are dropped.
    pub fn next(&mut self, f: Vec<DVec2>, g: Vec<DVec2>) -> Vec<DVec2> {
        let diff =
            |a: &[DVec2], b: &[DVec2]| a.iter().zip(b).map(|(a, b)| *a - *b).collect::<Vec<_>>();
        self.diffs.retain(|d| d.0.len() == f.len());
        if let Some((fl, gl)) = self.last.take()
            && fl.len() == f.len()
        {
            self.diffs.push_back((diff(&f, &fl), diff(&g, &gl)));
            if self.diffs.len() > DEPTH {
                self.diffs.pop_front();
            }
        }
        let x = self.combine(&f, &g);
        self.last = Some((f, g));
        x
    }

    /// `g − Σ_j γ_j Δg_j` for the kept differences.
    fn combine(&self, f: &[DVec2], g: &[DVec2]) -> Vec<DVec2> {
        let k = self.diffs.len();
        if k == 0 {
            return g.to_vec();
        }
        let dot = |a: &[DVec2], b: &[DVec2]| a.iter().zip(b).map(|(a, b)| a.dot(*b)).sum::<f64>();
        let mut a = vec![vec![0.0; k]; k];
        let mut rhs = vec![0.0; k];
        for (i, (row, r)) in a.iter_mut().zip(rhs.iter_mut()).enumerate() {
            for (aij, dj) in row.iter_mut().zip(&self.diffs) {
                *aij = dot(&self.diffs[i].0, &dj.0);
            }
            *r = dot(&self.diffs[i].0, f);
        }
        let trace: f64 = (0..k).map(|i| a[i][i]).sum();
        for (i, row) in a.iter_mut().enumerate() {
            row[i] += 1e-12 * trace.max(f64::MIN_POSITIVE);
        }
        let Some(gamma) = solve_small(a, rhs) else {
            return g.to_vec();
        };
        let mut x = g.to_vec();
        for (gj, (_, dg)) in gamma.iter().zip(&self.diffs) {
            for (xi, d) in x.iter_mut().zip(dg) {
                *xi -= *gj * *d;
            }
        }
        x
    }
}

/// Gaussian elimination with partial pivoting on a small dense system;
/// `None` if it is singular.
pub(crate) fn solve_small(mut a: Vec<Vec<f64>>, mut b: Vec<f64>) -> Option<Vec<f64>> {
    let n = b.len();
    for c in 0..n {
        let p = (c..n).max_by(|&i, &j| a[i][c].abs().total_cmp(&a[j][c].abs()))?;
        if a[p][c] == 0.0 || !a[p][c].is_finite() {
            return None;
        }
        a.swap(c, p);
        b.swap(c, p);
        let pivot = a[c].clone();
        for r in c + 1..n {
            let m = a[r][c] / pivot[c];
            for (x, y) in a[r][c..].iter_mut().zip(&pivot[c..]) {
                *x -= m * y;
            }
            b[r] -= m * b[c];
        }
    }
    let mut x = vec![0.0; n];
    for r in (0..n).rev() {
        let s: f64 = (r + 1..n).map(|k| a[r][k] * x[k]).sum();
        x[r] = (b[r] - s) / a[r][r];
    }
    Some(x)
}

#[cfg(test)]
mod tests {
    use super::{Anderson, solve_small};
    use glam::DVec2;

    /// `g(x) = A x + b` on two particles (four unknowns), `A` a
    /// contraction like the dummy walls' map.
    const A: [[f64; 4]; 4] = [
        [0.75, 0.1, 0.0, 0.05],
        [0.0, 0.5, 0.2, 0.0],
        [0.1, 0.0, 0.3, 0.1],
        [0.0, 0.05, 0.0, 0.6],
    ];

    fn affine(b: [f64; 4]) -> impl Fn(&[DVec2]) -> Vec<DVec2> {
        move |x: &[DVec2]| {
            let flat = [x[0].x, x[0].y, x[1].x, x[1].y];
            let y: Vec<f64> = (0..4)
                .map(|i| (0..4).map(|j| A[i][j] * flat[j]).sum::<f64>() + b[i])
                .collect();
            vec![DVec2::new(y[0], y[1]), DVec2::new(y[2], y[3])]
        }
    }

    /// Iterates `g` from zero to a residual of 1e-12; returns the fixed
    /// point and the evaluations of `g` it took.
    fn solve(anderson: &mut Anderson, g: impl Fn(&[DVec2]) -> Vec<DVec2>) -> (Vec<DVec2>, usize) {
        anderson.restart();
        let mut x = vec![DVec2::ZERO; 2];
        for steps in 1..=20 {
            let gx = g(&x);
            let f: Vec<DVec2> = gx.iter().zip(&x).map(|(g, x)| *g - *x).collect();
            if f.iter().map(|v| v.length()).fold(0.0, f64::max) < 1e-12 {
                return (x, steps);
            }
            x = anderson.next(f, gx);
        }
        panic!("not converged in 20 evaluations");
    }

    fn assert_fixed_point(x: &[DVec2], b: [f64; 4]) {
        let flat = [x[0].x, x[0].y, x[1].x, x[1].y];
        for i in 0..4 {
            let r = flat[i] - (0..4).map(|j| A[i][j] * flat[j]).sum::<f64>() - b[i];
            assert!(r.abs() < 1e-10, "{r}");
        }
    }

    #[test]
    fn anderson_reaches_an_affine_fixed_point_in_a_few_steps() {
        // The plain iteration needs dozens of steps for 1e-12; Anderson, on
        // an affine map GMRES, five in exact arithmetic (four unknowns) and
        // at most seven to 1e-12 in floating point.
        let b = [1.0, -2.0, 0.5, 3.0];
        let mut anderson = Anderson::default();
        let (x, steps) = solve(&mut anderson, affine(b));
        assert!(steps <= 7, "{steps} evaluations");
        assert_fixed_point(&x, b);
        // A second map with the same `A`: the kept differences span the
        // four unknowns, so the secant step after the first evaluation is
        // exact but for round-off, and one more step clears 1e-12.
        let b2 = [-3.0, 0.25, 2.0, 1.0];
        let (x2, steps2) = solve(&mut anderson, affine(b2));
        assert!(steps2 <= 3, "{steps2} evaluations");
        assert_fixed_point(&x2, b2);
        // Forgotten, it takes the full count again.
        anderson.clear();
        let (_, steps3) = solve(&mut anderson, affine(b2));
        assert!(steps3 >= 5, "{steps3} evaluations");
        assert_eq!(
            solve_small(vec![vec![0.0, 0.0], vec![0.0, 0.0]], vec![1.0, 1.0]),
            None
        );
    }
}
