//! Least-squares fits the analyses need (the parabola through a profile,
//! a convergence order), solved by faer's Householder QR rather than by
//! normal equations, which square the condition number.

use faer::Mat;
use faer::prelude::SolveLstsq;

/// The coefficients `c` minimising `Σ_i (Σ_k c_k φ_k(x_i) − y_i)²` over the
/// `n_basis` functions that `basis(x, φ)` writes into `φ`. `None` when
/// there are fewer points than functions or the result is not finite (a
/// rank-deficient design).
pub fn least_squares(
    n_basis: usize,
    points: &[(f64, f64)],
    basis: impl Fn(f64, &mut [f64]),
) -> Option<Vec<f64>> {
    let n = points.len();
    if n < n_basis || n_basis == 0 {
        return None;
    }
    let mut a = Mat::<f64>::zeros(n, n_basis);
    let mut rhs = Mat::<f64>::zeros(n, 1);
    let mut phi = vec![0.0; n_basis];
    for (i, &(x, y)) in points.iter().enumerate() {
        basis(x, &mut phi);
        for (k, v) in phi.iter().enumerate() {
            a[(i, k)] = *v;
        }
        rhs[(i, 0)] = y;
    }
    a.qr().solve_lstsq_in_place(rhs.as_mut());
    let c: Vec<f64> = (0..n_basis).map(|k| rhs[(k, 0)]).collect();
    c.iter().all(|v| v.is_finite()).then_some(c)
}

/// The observed order `p` of `error ≈ C h^p` from `(h, error)` pairs: the
/// least-squares slope of `ln error` against `ln h`. `None` with fewer
/// than two usable points (positive and finite).
///
/// ```
/// let pts: Vec<(f64, f64)> = [0.1, 0.05, 0.025].iter().map(|&h| (h, 3.0 * h * h)).collect();
/// let p = sph_run::fit::observed_order(&pts).unwrap();
/// assert!((p - 2.0).abs() < 1e-10);
/// ```
pub fn observed_order(points: &[(f64, f64)]) -> Option<f64> {
    let logs: Vec<(f64, f64)> = points
        .iter()
        .filter(|(h, e)| *h > 0.0 && *e > 0.0 && h.is_finite() && e.is_finite())
        .map(|(h, e)| (h.ln(), e.ln()))
        .collect();
    if logs.len() < 2 {
        return None;
    }
    let c = least_squares(2, &logs, |x, phi| {
        phi[0] = 1.0;
        phi[1] = x;
    })?;
    Some(c[1])
}
