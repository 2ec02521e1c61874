//! Piecewise polynomials of the distance `r`: a kernel written as the sum
//! of monomials `c_k r^k` on each interval between its breakpoints, the
//! form the exact kernel integrals over a wall's solid need
//! (`crate::walls::solid_fraction`).

/// `f(r) = Σ_k c[p][k] r^k` for `breaks[p] ≤ r < breaks[p + 1]`, zero from
/// the last break on (the support radius).
#[derive(Debug, Clone, PartialEq)]
pub struct RadialPolynomial {
    /// `0 = b_0 < b_1 < … < b_n`, the last the support radius.
    pub breaks: Vec<f64>,
    /// The monomial coefficients in `r` on each of the `n` pieces.
    pub coeffs: Vec<Vec<f64>>,
}

impl RadialPolynomial {
    /// A kernel `σ P_p(r/h)` from its pieces in `q = r/h` (breaks in `q`,
    /// coefficients of `q^k`).
    pub fn from_q(sigma: f64, h: f64, breaks_q: &[f64], pieces_q: &[Vec<f64>]) -> Self {
        let coeffs = pieces_q
            .iter()
            .map(|c| {
                c.iter()
                    .enumerate()
                    .map(|(k, &ck)| sigma * ck / h.powi(k as i32))
                    .collect()
            })
            .collect();
        Self {
            breaks: breaks_q.iter().map(|b| b * h).collect(),
            coeffs,
        }
    }

    /// The support radius (the last break).
    pub fn support(&self) -> f64 {
        *self.breaks.last().unwrap_or(&0.0)
    }

    /// The piece `r` lies in, `None` at or beyond the support.
    pub fn piece(&self, r: f64) -> Option<usize> {
        (0..self.coeffs.len()).find(|&p| r < self.breaks[p + 1])
    }

    /// `f(r)`.
    pub fn eval(&self, r: f64) -> f64 {
        self.piece(r).map_or(0.0, |p| horner(&self.coeffs[p], r))
    }

    /// `f'(r)/r`, finite at `r = 0` where the linear coefficient vanishes
    /// (every kernel's `W'(0) = 0`).
    pub fn slope_over_r(&self, r: f64) -> f64 {
        self.piece(r).map_or(0.0, |p| {
            let c = &self.coeffs[p];
            let linear = match c.get(1) {
                Some(&c1) if c1 != 0.0 => c1 / r,
                _ => 0.0,
            };
            let rest: Vec<f64> = (2..c.len()).map(|k| k as f64 * c[k]).collect();
            linear + horner(&rest, r)
        })
    }
}

/// `Σ_k c_k x^k`.
pub fn horner(c: &[f64], x: f64) -> f64 {
    c.iter().rev().fold(0.0, |acc, &ck| acc * x + ck)
}

/// The coefficients of `(a − q)^n` in powers of `q`.
pub fn truncated_power(a: f64, n: u32) -> Vec<f64> {
    // Binomial expansion: C(n, k) a^(n−k) (−q)^k.
    let mut c = Vec::with_capacity(n as usize + 1);
    let mut binom = 1.0;
    for k in 0..=n {
        let sign = if k % 2 == 0 { 1.0 } else { -1.0 };
        c.push(sign * binom * a.powi((n - k) as i32));
        binom = binom * f64::from(n - k) / f64::from(k + 1);
    }
    c
}

/// `Σ_i w_i p_i`, polynomials by their coefficients.
pub fn combine(terms: &[(f64, Vec<f64>)]) -> Vec<f64> {
    let len = terms.iter().map(|(_, p)| p.len()).max().unwrap_or(0);
    let mut out = vec![0.0; len];
    for (w, p) in terms {
        for (o, c) in out.iter_mut().zip(p) {
            *o += w * c;
        }
    }
    out
}

/// The product of two polynomials.
pub fn product(a: &[f64], b: &[f64]) -> Vec<f64> {
    let mut out = vec![0.0; a.len() + b.len() - 1];
    for (i, x) in a.iter().enumerate() {
        for (j, y) in b.iter().enumerate() {
            out[i + j] += x * y;
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{CubicSpline, Kernel, QuinticSpline, WendlandC2};

    fn matches<K: Kernel>(k: K) {
        let p = k.radial_polynomial();
        assert!((p.support() - k.support()).abs() < 1e-15 * k.support());
        for i in 0..=400 {
            let r = k.support() * f64::from(i) / 380.0;
            let (a, b) = (p.eval(r), k.w(r));
            assert!((a - b).abs() <= 1e-13 * k.w0(), "{k:?} at {r}: {a} vs {b}");
        }
    }

    #[test]
    fn the_kernels_pieces_are_the_kernels() {
        for h in [1.0, 0.37, 2e-5] {
            matches(CubicSpline::new(h));
            matches(WendlandC2::new(h));
            matches(QuinticSpline::new(h));
        }
        assert_eq!(truncated_power(2.0, 3), vec![8.0, -12.0, 6.0, -1.0]);
    }
}
