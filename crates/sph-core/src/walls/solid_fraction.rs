//! The share of a kernel's support that lies in a wall's solid, and its
//! gradient, in closed form: the geometry a semi-analytic wall condition
//! renormalises its sums by (the liquid's share `γ = 1 − γ_solid`).
//!
//! For a region `P` and a particle at `x`, `γ_P(x) = ∫_P W(|y − x|) dy`.
//! With `M(r) = ∫_0^r W(ρ) ρ dρ`, the field `F = (y − x) M(r)/r²` has
//! divergence `W`, so by the divergence theorem `γ_P` is a sum over the
//! straight edges of `P`: `Σ_e h_e ∫_e M(r)/r² ds`, `h_e = (y − x)·n_e`
//! the edge's distance from `x` along its outward normal (constant on the
//! edge) and `r = √(h_e² + s²)`. Its gradient is `∇γ_P = −∮ W n ds`,
//! `−Σ_e n_e ∫_e W(r) ds`. A kernel is a piecewise polynomial of `r`
//! ([`RadialPolynomial`]), so both integrands are sums of `r^m`, and
//! `∫ (h² + s²)^{m/2} ds` has closed forms (polynomials, `atan`, `asinh`),
//! split where `r` crosses the kernel's breaks. Corners need nothing of
//! their own: they are where two edges' sums meet. A half-plane is one
//! endless edge closed at infinity, where the field adds one half.

use crate::Kernel;
use crate::radial::RadialPolynomial;
use glam::DVec2;

/// The kernel integrals over straight-edged solids for one kernel.
#[derive(Debug, Clone)]
pub struct SolidIntegrals {
    /// `W(r)`.
    w: RadialPolynomial,
    /// On each piece `p`, the constant `C_p` of `M(r) = C_p + Σ_k c_pk
    /// r^{k+2}/(k+2)`.
    m_constant: Vec<f64>,
    /// `M` beyond the support, `1/(2π)` for a normalised kernel.
    m_total: f64,
}

impl SolidIntegrals {
    /// The integrals for kernel `k`.
    pub fn new<K: Kernel>(k: &K) -> Self {
        let w = k.radial_polynomial();
        let mut m_constant = Vec::with_capacity(w.coeffs.len());
        let mut m_at_break = 0.0;
        for (p, c) in w.coeffs.iter().enumerate() {
            let (b0, b1) = (w.breaks[p], w.breaks[p + 1]);
            let poly = |r: f64| -> f64 {
                c.iter()
                    .enumerate()
                    .map(|(k, ck)| ck * r.powi(k as i32 + 2) / (k as f64 + 2.0))
                    .sum()
            };
            let constant = m_at_break - poly(b0);
            m_constant.push(constant);
            m_at_break = constant + poly(b1);
        }
        Self {
            w,
            m_constant,
            m_total: m_at_break,
        }
    }

    /// `(γ_P, ∇γ_P)` at `x` for the polygon `P` through `vertices`
    /// (counter-clockwise, closed by its last edge back to the first).
    pub fn polygon(&self, x: DVec2, vertices: &[DVec2]) -> (f64, DVec2) {
        let n = vertices.len();
        let (mut gamma, mut grad) = (0.0, DVec2::ZERO);
        for i in 0..n {
            let (a, b) = (vertices[i], vertices[(i + 1) % n]);
            let (g, d) = self.edge(x, a, b);
            gamma += g;
            grad += d;
        }
        (gamma, grad)
    }

    /// `(γ_S, ∇γ_S)` at `x` for the solid half-plane behind the line
    /// through `point` whose unit normal `normal` points out of the solid.
    pub fn half_plane(&self, x: DVec2, point: DVec2, normal: DVec2) -> (f64, DVec2) {
        let h = (point - x).dot(normal);
        let (h_a, b) = self.line_integrals(h, f64::NEG_INFINITY, f64::INFINITY);
        (0.5 + h_a, -normal * b)
    }

    /// `(γ_S, ∇γ_S)` at `x` for the wedge `S` where the solids of two
    /// half-planes overlap (each given by a point of its line and its unit
    /// normal out of the solid); `None` when the lines are parallel (the
    /// solids are then nested or apart, never a wedge). The wedge's
    /// boundary is two rays from the lines' crossing, closed at infinity
    /// where the field adds `θ/(2π)` for an opening angle `θ`.
    pub fn wedge(&self, x: DVec2, a: (DVec2, DVec2), b: (DVec2, DVec2)) -> Option<(f64, DVec2)> {
        let ((pa, na), (pb, nb)) = (a, b);
        let cross = na.perp_dot(nb);
        if cross.abs() < 1e-12 {
            return None;
        }
        // The crossing v: (v − pa)·na = 0 and (v − pb)·nb = 0.
        let (ca, cb) = (pa.dot(na), pb.dot(nb));
        let v = DVec2::new(ca * nb.y - cb * na.y, na.x * cb - nb.x * ca) / cross;
        let (mut gamma, mut grad) = (0.0, DVec2::ZERO);
        let mut dirs = [DVec2::ZERO; 2];
        for (k, (n, other)) in [(na, nb), (nb, na)].into_iter().enumerate() {
            // Along the edge with the outward normal on its right.
            let t = n.perp();
            let h = (v - x).dot(n);
            let s_v = (v - x).dot(t);
            // The ray inside the other solid: forward if t leads into it.
            let (s0, s1, out) = if t.dot(other) < 0.0 {
                (s_v, f64::INFINITY, t)
            } else {
                (f64::NEG_INFINITY, s_v, -t)
            };
            let (h_a, w) = self.line_integrals(h, s0, s1);
            gamma += h_a;
            grad -= n * w;
            dirs[k] = out;
        }
        let theta = dirs[0].dot(dirs[1]).clamp(-1.0, 1.0).acos();
        Some((gamma + self.m_total * theta, grad))
    }

    /// One edge `a → b` of a counter-clockwise boundary (outward normal on
    /// its right): its terms of `γ` and of `∇γ`.
    fn edge(&self, x: DVec2, a: DVec2, b: DVec2) -> (f64, DVec2) {
        let len = (b - a).length();
        if len == 0.0 {
            return (0.0, DVec2::ZERO);
        }
        let t = (b - a) / len;
        let normal = DVec2::new(t.y, -t.x);
        let h = (a - x).dot(normal);
        let (h_a, w) = self.line_integrals(h, (a - x).dot(t), (b - x).dot(t));
        (h_a, -normal * w)
    }

    /// `(h ∫ M(r)/r² ds, ∫ W(r) ds)` over `s0 ≤ s ≤ s1` on the line at
    /// distance `h` (signed) from the particle, `r = √(h² + s²)`.
    fn line_integrals(&self, h: f64, s0: f64, s1: f64) -> (f64, f64) {
        if s1 <= s0 {
            return (0.0, 0.0);
        }
        // Cut where r crosses a break of the kernel (its support included).
        let mut cuts = vec![s0, s1];
        for &b in &self.w.breaks[1..] {
            if b > h.abs() {
                let s = (b * b - h * h).sqrt();
                cuts.extend([-s, s].into_iter().filter(|c| *c > s0 && *c < s1));
            }
        }
        cuts.sort_by(f64::total_cmp);
        let (mut m_part, mut w_part) = (0.0, 0.0);
        for pair in cuts.windows(2) {
            let (u, v) = (pair[0], pair[1]);
            if v <= u {
                continue;
            }
            let piece = if u.is_finite() && v.is_finite() {
                let mid = 0.5 * (u + v);
                self.w.piece((h * h + mid * mid).sqrt())
            } else {
                None
            };
            let j = |m: i32| line_power(h, m, v) - line_power(h, m, u);
            match piece {
                None => m_part += self.m_total * h_line_inverse_square(h, u, v),
                Some(p) => {
                    let c = &self.w.coeffs[p];
                    m_part += self.m_constant[p] * h_line_inverse_square(h, u, v);
                    for (k, ck) in c.iter().enumerate() {
                        let jk = j(k as i32);
                        m_part += h * ck / (k as f64 + 2.0) * jk;
                        w_part += ck * jk;
                    }
                }
            }
        }
        (m_part, w_part)
    }
}

/// `(γ_D, ∇γ_D)` for a solid disc, from a table over the distance to its
/// centre (a disc's share depends on nothing else), built once per circle.
///
/// The share is `∫ W(ρ) ρ φ(ρ) dρ`, `φ` the angle of the circle of radius
/// `ρ` about the particle that lies in the disc; its derivative along the
/// distance is `−a ∫ W(|y − x|) cos t dt` over the disc's rim. Both are
/// integrated by Gauss–Legendre on pieces split at the kernel's breaks and
/// at the rim's nearest and farthest distance, with a cosine change of
/// variable that takes out the square-root ends, and the table is read by
/// cubic Hermite interpolation between its nodes.
#[derive(Debug, Clone)]
pub struct DiscTable {
    radius: f64,
    /// Distances `D_0 < … < D_n` from the centre, across the rim's band
    /// of one support.
    nodes: Vec<f64>,
    /// `γ_D` and `dγ_D/dD` at each node.
    values: Vec<(f64, f64)>,
}

/// Gauss–Legendre nodes and weights on `[−1, 1]`, 16 points.
const GAUSS16: [(f64, f64); 8] = [
    (0.095_012_509_837_637_44, 0.189_450_610_455_068_5),
    (0.281_603_550_779_258_9, 0.182_603_415_044_923_6),
    (0.458_016_777_657_227_4, 0.169_156_519_395_002_5),
    (0.617_876_244_402_643_8, 0.149_595_988_816_576_7),
    (0.755_404_408_355_003, 0.124_628_971_255_533_9),
    (0.865_631_202_387_831_7, 0.095_158_511_682_492_78),
    (0.944_575_023_073_232_6, 0.062_253_523_938_647_89),
    (0.989_400_934_991_649_9, 0.027_152_459_411_754_095),
];

/// Cubic Hermite interpolation on `[0, 1]` of step `h`: value and
/// derivative from the end values `v0, v1` and slopes `s0, s1`.
#[inline]
pub(crate) fn hermite(v0: f64, s0: f64, v1: f64, s1: f64, t: f64, h: f64) -> (f64, f64) {
    let (t2, t3) = (t * t, t * t * t);
    let value = (2.0 * t3 - 3.0 * t2 + 1.0) * v0
        + (t3 - 2.0 * t2 + t) * h * s0
        + (-2.0 * t3 + 3.0 * t2) * v1
        + (t3 - t2) * h * s1;
    let slope = (6.0 * t2 - 6.0 * t) / h * v0
        + (3.0 * t2 - 4.0 * t + 1.0) * s0
        + (-6.0 * t2 + 6.0 * t) / h * v1
        + (3.0 * t2 - 2.0 * t) * s1;
    (value, slope)
}

/// `∫_lo^hi f` by 16-point Gauss–Legendre in `θ` with `x = lo + (hi − lo)
/// (1 − cos θ)/2`, on `pieces` equal parts of `[0, π]`.
pub(crate) fn integrate(lo: f64, hi: f64, pieces: usize, f: impl Fn(f64) -> f64) -> f64 {
    if hi <= lo {
        return 0.0;
    }
    let half = 0.5 * (hi - lo);
    let step = std::f64::consts::PI / pieces as f64;
    let mut sum = 0.0;
    for k in 0..pieces {
        let mid = (k as f64 + 0.5) * step;
        for &(z, w) in &GAUSS16 {
            for t in [mid - 0.5 * step * z, mid + 0.5 * step * z] {
                let x = lo + half * (1.0 - t.cos());
                sum += w * 0.5 * step * half * t.sin() * f(x);
            }
        }
    }
    sum
}

impl DiscTable {
    /// The table of a disc of `radius` for the kernel `w`, `nodes + 1`
    /// distances across the band `|D − radius| < support`.
    pub fn new(integrals: &SolidIntegrals, radius: f64, nodes: usize) -> Self {
        let w = &integrals.w;
        let support = w.support();
        let (lo, hi) = ((radius - support).max(0.0), radius + support);
        let nodes: Vec<f64> = (0..=nodes)
            .map(|i| lo + (hi - lo) * i as f64 / nodes as f64)
            .collect();
        let values = nodes
            .iter()
            .map(|&d| (disc_share(w, radius, d), disc_slope(w, radius, d)))
            .collect();
        Self {
            radius,
            nodes,
            values,
        }
    }

    /// `(γ_D, ∇γ_D)` at `x` for the disc about `centre`.
    pub fn at(&self, x: DVec2, centre: DVec2) -> (f64, DVec2) {
        let r = x - centre;
        let d = r.length();
        let (first, last) = (self.nodes[0], *self.nodes.last().unwrap_or(&0.0));
        if d >= last {
            return (0.0, DVec2::ZERO);
        }
        if d < first {
            return (1.0, DVec2::ZERO);
        }
        let n = self.nodes.len() - 1;
        let step = (last - first) / n as f64;
        let k = (((d - first) / step) as usize).min(n - 1);
        let t = (d - self.nodes[k]) / step;
        let ((g0, s0), (g1, s1)) = (self.values[k], self.values[k + 1]);
        // Cubic Hermite on [D_k, D_k+1].
        let (g, slope) = hermite(g0, s0, g1, s1, t, step);
        let dir = if d > 0.0 { r / d } else { DVec2::ZERO };
        (g, dir * slope)
    }

    /// The disc's radius.
    pub fn radius(&self) -> f64 {
        self.radius
    }
}

/// `∫ W(ρ) ρ φ(ρ) dρ` for a particle at distance `d` from the centre of a
/// disc of radius `a`.
fn disc_share(w: &RadialPolynomial, a: f64, d: f64) -> f64 {
    let support = w.support();
    let inside_whole = (a - d).max(0.0).min(support);
    // The circles about the particle wholly inside the disc.
    let mut total = 0.0;
    let mut cuts: Vec<f64> = w
        .breaks
        .iter()
        .copied()
        .filter(|b| *b < inside_whole)
        .collect();
    cuts.push(inside_whole);
    for p in cuts.windows(2) {
        total += 2.0 * std::f64::consts::PI * integrate(p[0], p[1], 2, |r| w.eval(r) * r);
    }
    // The circles that cross the rim.
    let (lo, hi) = ((a - d).abs(), (a + d).min(support));
    if hi > lo && d > 0.0 {
        let mut cuts: Vec<f64> = w
            .breaks
            .iter()
            .copied()
            .filter(|b| *b > lo && *b < hi)
            .collect();
        cuts.insert(0, lo);
        cuts.push(hi);
        for p in cuts.windows(2) {
            total += integrate(p[0], p[1], 4, |r| {
                let c = ((d * d + r * r - a * a) / (2.0 * d * r)).clamp(-1.0, 1.0);
                w.eval(r) * r * 2.0 * c.acos()
            });
        }
    }
    total
}

/// `dγ_D/dD = −a ∫_0^{2π} W(|y(t) − x|) cos t dt`, the rim `y(t)` seen
/// from a particle on the positive axis at distance `d`.
fn disc_slope(w: &RadialPolynomial, a: f64, d: f64) -> f64 {
    // |y − x|² = a² + d² − 2 a d cos t; by symmetry twice the half rim,
    // split where the distance crosses the kernel's breaks.
    let dist = |t: f64| (a * a + d * d - 2.0 * a * d * t.cos()).max(0.0).sqrt();
    let mut cuts = vec![0.0, std::f64::consts::PI];
    for &b in &w.breaks[1..] {
        if a * d > 0.0 {
            let c = (a * a + d * d - b * b) / (2.0 * a * d);
            if c.abs() < 1.0 {
                cuts.push(c.acos());
            }
        }
    }
    cuts.sort_by(f64::total_cmp);
    let mut total = 0.0;
    for p in cuts.windows(2) {
        total += integrate(p[0], p[1], 4, |t| w.eval(dist(t)) * t.cos());
    }
    -2.0 * a * total
}

/// `h ∫_u^v ds / (h² + s²)`, `sign(h) (atan(v/|h|) − atan(u/|h|))` (zero
/// on the line itself, `h = 0`).
fn h_line_inverse_square(h: f64, u: f64, v: f64) -> f64 {
    if h == 0.0 {
        return 0.0;
    }
    let a = h.abs();
    h.signum() * ((v / a).atan() - (u / a).atan())
}

/// An antiderivative in `s` of `(h² + s²)^{m/2}` for `m ≥ 0`, at `s`.
fn line_power(h: f64, m: i32, s: f64) -> f64 {
    let h2 = h * h;
    if m % 2 == 0 {
        // Σ_i C(k, i) h^{2(k−i)} s^{2i+1} / (2i + 1), k = m/2.
        let k = m / 2;
        let mut binom = 1.0;
        let mut sum = 0.0;
        for i in 0..=k {
            sum += binom * h2.powi(k - i) * s.powi(2 * i + 1) / f64::from(2 * i + 1);
            binom = binom * f64::from(k - i) / f64::from(i + 1);
        }
        return sum;
    }
    // Odd: J_m = (s r^m + m h² J_{m−2}) / (m + 1), from h² J_{−1} =
    // h² asinh(s/|h|) (which is zero on the line itself).
    let r = (h2 + s * s).sqrt();
    let mut h2_j = if h == 0.0 {
        0.0
    } else {
        h2 * (s / h.abs()).asinh()
    };
    let mut j = 0.0;
    let mut k = 1;
    while k <= m {
        j = (s * r.powi(k) + f64::from(k) * h2_j) / f64::from(k + 1);
        h2_j = h2 * j;
        k += 2;
    }
    j
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{CubicSpline, QuinticSpline, WendlandC2};
    use std::f64::consts::PI;

    /// `∫_0^ρ f(σ) σ^e dσ` for the piecewise polynomial `f`.
    fn radial_moment(f: &RadialPolynomial, rho: f64, e: i32) -> f64 {
        let mut total = 0.0;
        for (p, c) in f.coeffs.iter().enumerate() {
            let (b0, b1) = (f.breaks[p], f.breaks[p + 1].min(rho));
            if b1 <= b0 {
                break;
            }
            let prim = |r: f64| -> f64 {
                c.iter()
                    .enumerate()
                    .map(|(k, ck)| ck * r.powi(k as i32 + e + 1) / f64::from(k as i32 + e + 1))
                    .sum()
            };
            total += prim(b1) - prim(b0);
        }
        total
    }

    /// `dW/dr` as a piecewise polynomial.
    fn derivative(f: &RadialPolynomial) -> RadialPolynomial {
        RadialPolynomial {
            breaks: f.breaks.clone(),
            coeffs: f
                .coeffs
                .iter()
                .map(|c| {
                    c.iter()
                        .enumerate()
                        .skip(1)
                        .map(|(k, ck)| k as f64 * ck)
                        .collect()
                })
                .collect(),
        }
    }

    /// `(γ_P, ∇γ_P)` by quadrature in polar coordinates about `x`: along
    /// each ray, the parts inside `P` give `M(ρ₂) − M(ρ₁)` and, for the
    /// gradient, `−e(θ) [N(ρ₂) − N(ρ₁)]` with `N(ρ) = ∫_0^ρ W'(σ) σ dσ`;
    /// Gauss–Legendre in `θ` on fine pieces split at the vertices'
    /// directions.
    fn polar(w: &RadialPolynomial, x: DVec2, vertices: &[DVec2]) -> (f64, DVec2) {
        let dw = derivative(w);
        let n = vertices.len();
        let inside_at = |e: DVec2| -> Vec<(f64, f64)> {
            // Crossings of the ray x + t e with every edge.
            let mut ts: Vec<f64> = Vec::new();
            for i in 0..n {
                let (a, b) = (vertices[i], vertices[(i + 1) % n]);
                let d = b - a;
                let den = e.perp_dot(d);
                if den.abs() < 1e-300 {
                    continue;
                }
                let t = (a - x).perp_dot(d) / den;
                let u = (a - x).perp_dot(e) / den;
                if t > 0.0 && (0.0..1.0).contains(&u) {
                    ts.push(t);
                }
            }
            ts.sort_by(f64::total_cmp);
            if ts.len() % 2 == 1 {
                ts.insert(0, 0.0);
            }
            ts.chunks(2).map(|c| (c[0], c[1])).collect()
        };
        let mut angles: Vec<f64> = vertices
            .iter()
            .map(|v| (*v - x).to_angle().rem_euclid(2.0 * PI))
            .collect();
        let pieces = 4000;
        angles.extend((0..=pieces).map(|i| 2.0 * PI * f64::from(i) / f64::from(pieces)));
        angles.sort_by(f64::total_cmp);
        // Eight-point Gauss–Legendre.
        let nodes = [
            (0.183_434_642_495_649_8, 0.362_683_783_378_362),
            (0.525_532_409_916_329, 0.313_706_645_877_887_3),
            (0.796_666_477_413_626_7, 0.222_381_034_453_374_5),
            (0.960_289_856_497_536_3, 0.101_228_536_290_376_26),
        ];
        let (mut g, mut grad) = (0.0, DVec2::ZERO);
        for pair in angles.windows(2) {
            let (a, b) = (pair[0], pair[1]);
            if b - a < 1e-15 {
                continue;
            }
            let (mid, half) = (0.5 * (a + b), 0.5 * (b - a));
            for (z, wt) in nodes.iter().flat_map(|&(z, w)| [(z, w), (-z, w)]) {
                let th = mid + half * z;
                let e = DVec2::from_angle(th);
                for (r1, r2) in inside_at(e) {
                    g += half * wt * (radial_moment(w, r2, 1) - radial_moment(w, r1, 1));
                    grad -= e * half * wt * (radial_moment(&dw, r2, 1) - radial_moment(&dw, r1, 1));
                }
            }
        }
        (g, grad)
    }

    fn check<K: Kernel>(k: K) {
        let s = SolidIntegrals::new(&k);
        assert!(
            (s.m_total - 1.0 / (2.0 * PI)).abs() < 1e-13,
            "{k:?}: {}",
            s.m_total
        );
        let h = k.h();
        let square: Vec<DVec2> = [(0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0)]
            .iter()
            .map(|&(a, b)| DVec2::new(a, b) * 2.0 * h)
            .collect();
        let wedge: Vec<DVec2> = [(0.0, 0.0), (3.0, 0.4), (0.3, 1.1)]
            .iter()
            .map(|&(a, b)| DVec2::new(a, b) * h)
            .collect();
        // An L, not convex.
        let ell: Vec<DVec2> = [
            (0.0, 0.0),
            (2.0, 0.0),
            (2.0, 0.5),
            (0.5, 0.5),
            (0.5, 2.0),
            (0.0, 2.0),
        ]
        .iter()
        .map(|&(a, b)| DVec2::new(a, b) * h)
        .collect();
        let points = [
            (0.3, -0.2),
            (-0.4, -0.5),
            (1.1, 0.7),
            (0.25, 0.25),
            (2.1, 1.9),
            (0.6, 0.55),
        ];
        for poly in [&square, &wedge, &ell] {
            for &(a, b) in &points {
                let x = DVec2::new(a, b) * h;
                let (g, d) = s.polygon(x, poly);
                let (gq, dq) = polar(&k.radial_polynomial(), x, poly);
                assert!((g - gq).abs() < 1e-10, "{k:?} {poly:?} at {x}: {g} vs {gq}");
                assert!(
                    (d - dq).length() * h < 1e-10,
                    "{k:?} {poly:?} at {x}: {d} vs {dq}"
                );
            }
        }
        // The half-plane y < 0: one half on its line, the kernel's share
        // in a strip beyond, and a polygon far larger than the support.
        let big: Vec<DVec2> = [(-50.0, -50.0), (50.0, -50.0), (50.0, 0.0), (-50.0, 0.0)]
            .iter()
            .map(|&(a, b)| DVec2::new(a, b) * h)
            .collect();
        for d in [0.0, 0.1, 0.7, 1.3, 2.2, -0.4, -1.9, 3.5] {
            let x = DVec2::new(0.3 * h, d * h);
            let (g, grad) = s.half_plane(x, DVec2::ZERO, DVec2::Y);
            let (gp, gradp) = s.polygon(x, &big);
            assert!((g - gp).abs() < 1e-10, "{k:?} d = {d}: {g} vs {gp}");
            assert!((grad - gradp).length() * h < 1e-10, "{k:?} d = {d}");
            if d == 0.0 {
                assert!((g - 0.5).abs() < 1e-13);
            }
            if d * h >= k.support() {
                assert!(g.abs() < 1e-13 && grad.length() < 1e-13);
            }
        }
        // Deep inside the solid, the whole kernel.
        let deep = DVec2::new(0.1 * h, -10.0 * h);
        assert!((s.polygon(deep, &big).0 - 1.0).abs() < 1e-13);
        assert!((s.half_plane(deep, DVec2::ZERO, DVec2::Y).0 - 1.0).abs() < 1e-13);
    }

    /// A disc's table against a polygon of 20,000 sides with the disc's
    /// area (its rim within 3e-8 radii of the circle's), at distances
    /// across the rim's band, inside and outside.
    #[test]
    fn a_disc_s_table_is_its_integral() {
        for k in [0, 1, 2] {
            let (s, h) = match k {
                0 => (SolidIntegrals::new(&CubicSpline::new(1.0)), 1.0),
                1 => (SolidIntegrals::new(&WendlandC2::new(1.0)), 1.0),
                _ => (SolidIntegrals::new(&QuinticSpline::new(1.0)), 1.0),
            };
            for a in [4.0 * h, 10.0 * h, 1.5 * h] {
                let table = DiscTable::new(&s, a, 2000);
                let n = 20_000;
                let scale = (2.0 * PI / n as f64 / (2.0 * PI / n as f64).sin()).sqrt();
                let poly: Vec<DVec2> = (0..n)
                    .map(|i| DVec2::from_angle(2.0 * PI * i as f64 / n as f64) * a * scale)
                    .collect();
                for f in [-1.2, -0.6, -0.25, 0.0, 0.13, 0.5, 0.9, 1.7, 2.6] {
                    let x = DVec2::from_angle(0.3) * (a + f * h);
                    let (g, d) = table.at(x, DVec2::ZERO);
                    let (gp, dp) = s.polygon(x, &poly);
                    assert!(
                        (g - gp).abs() < 1e-8,
                        "kernel {k}, a = {a}, f = {f}: {g} vs {gp}"
                    );
                    assert!(
                        (d - dp).length() * h < 1e-8,
                        "kernel {k}, a = {a}, f = {f}: {d} vs {dp}"
                    );
                }
            }
        }
    }

    #[test]
    fn the_solid_fraction_is_the_kernel_s_integral_over_the_solid() {
        for h in [1.0, 3e-5] {
            check(CubicSpline::new(h));
            check(WendlandC2::new(h));
            check(QuinticSpline::new(h));
        }
    }

    /// Two half-planes' overlap against the polygon of the same wedge
    /// truncated far beyond the support: a right-angled corner, an acute
    /// one and an obtuse one, particles in the liquid, in one solid and in
    /// the wedge itself.
    #[test]
    fn a_wedge_is_its_truncated_polygon() {
        let k = CubicSpline::new(0.7);
        let s = SolidIntegrals::new(&k);
        let far = 100.0;
        let v = DVec2::new(0.3, -0.2);
        for (da, db) in [(0.0f64, 90.0f64), (10.0, 55.0), (-20.0, 110.0)] {
            // Rays from v at angles da and db, the wedge between them.
            let (ua, ub) = (
                DVec2::from_angle(da.to_radians()),
                DVec2::from_angle(db.to_radians()),
            );
            // Normals out of the wedge: ray a's points away from ub.
            let na = -ua.perp();
            let nb = ub.perp();
            assert!(na.dot(ub) < 0.0 && nb.dot(ua) < 0.0);
            let poly = [v, v + far * ua, v + far * (ua + ub), v + far * ub];
            for x in [
                v + DVec2::new(-0.3, -0.4),
                v + 0.5 * (ua + ub),
                v + 0.2 * ua - 0.3 * na,
                v - 0.6 * (ua + ub),
                v + 1.1 * ub - 0.2 * nb,
            ] {
                let (g, d) = s.wedge(x, (v + 3.0 * ua, na), (v - 2.0 * ub, nb)).unwrap();
                let (gp, dp) = s.polygon(x, &poly);
                assert!((g - gp).abs() < 1e-10, "{da}, {db}, {x}: {g} vs {gp}");
                assert!(
                    (d - dp).length() * k.h() < 1e-10,
                    "{da}, {db}, {x}: {d} vs {dp}"
                );
            }
        }
        assert!(
            s.wedge(v, (v, DVec2::Y), (v + DVec2::X, -DVec2::Y))
                .is_none()
        );
    }
}
