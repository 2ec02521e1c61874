//! The laminar operator normalised particle by particle: a symmetric
//! tensor `B_i` for each particle that makes Morris's operator give
//! exactly `ν ∇²v` for any quadratic field on that particle's own
//! neighbourhood, whatever the register of the rows around it.
//!
//! Morris's term with pair factor `φ_ij = r̂·B̄ r̂`, `B̄ = ½(B_i + B_j)`,
//! acting on `v = v_i + ∇v·(x − x_i) + ½ ∇∇v:(x − x_i)²` gives, where
//! the neighbourhood is centrosymmetric (a lattice, sheared or not) and
//! `B_j = B_i`, `a_i = −ν Σ_j w_j F_ij φ_ij r_k r_l ∂_k ∂_l v` with
//! `w_j = ½ m_j (1/ρ_i + 1/ρ_j)`. That is `ν ∇²v` when
//! `−Σ_j w_j F_ij φ_ij r_k r_l = δ_kl`: three linear equations in the
//! three entries of `B_i`, whose matrix holds the fourth moments
//! `T_klmn = −Σ_j w_j F_ij r_k r_l r_m r_n / r²`. On the lattice in
//! register `B_i = I/K` (the lattice constant, [`crate::viscosity::laminar_lattice_sum`]);
//! where rows have slid the moments follow them and the operator stays
//! exact. The correction is a second-moment renormalisation of the
//! Laplacian, akin to the corrected second-derivative operators of
//! Fatehi & Manzari (2011) but without their first-derivative term, which
//! vanishes on centrosymmetric neighbourhoods.
//!
//! The sums run over the fluid neighbours and the wall's stand-ins
//! ([`crate::walls::WallTerm::stand_ins`]), so beside a wall that a model
//! fills the neighbourhood is complete. Where it is not (a free surface,
//! a wall no model fills), the tensor would make up for the missing
//! liquid: there `B_i` goes smoothly back to the lattice constant as the
//! particle's own second moment `K_i = −½ Σ_j w_j F_ij r_ij²` falls from
//! [`FULL_SUPPORT`] to [`CUT_SUPPORT`] times the lattice's `K`. (A
//! disordered but complete neighbourhood stays within a few percent of
//! `K`.)

use crate::forces::PairGeometry;
use crate::lanes::{Lanes, Masses, RowSum, RowSumBase, each_lane, min_image};
use crate::walls::{Liquid, WallTerm};
use crate::{Kernel, par};
use glam::DVec2;
use sph_neighbors::{Domain, NeighborList};

/// The share of the lattice's second moment `K` at and above which a
/// particle's support counts as full (its tensor is used as measured).
pub const FULL_SUPPORT: f64 = 0.95;

/// The share of the lattice's second moment `K` at and below which a
/// particle's support counts as cut (the lattice constant normalises its
/// pairs).
pub const CUT_SUPPORT: f64 = 0.85;

/// The particles' normalisation tensors `B_i` of the laminar operator, one
/// array per entry (`xx`, `xy`, `yy`), measured at the evaluation's
/// positions and densities.
#[derive(Debug, Clone, Default)]
pub struct LaminarTensors {
    xx: Vec<f64>,
    xy: Vec<f64>,
    yy: Vec<f64>,
    /// The lattice normalisation `1/K`, where the support is cut.
    lattice: f64,
    volume: Vec<f64>,
    inv_rho: Vec<f64>,
}

impl LaminarTensors {
    /// Tensors that fall back on the lattice normalisation `lattice`
    /// (`1/K`) where a particle's support is cut.
    pub fn new(lattice: f64) -> Self {
        Self {
            lattice,
            ..Self::default()
        }
    }

    /// The three entries' arrays, `[xx, xy, yy]`, as the pair passes read
    /// them (`crate::particles::Fields::lap`).
    pub fn slices(&self) -> [&[f64]; 3] {
        [&self.xx, &self.xy, &self.yy]
    }

    /// Measures every particle's tensor from its neighbours in `list`
    /// (positions `x`, masses `m`, densities `rho`) and the stand-ins of
    /// the wall term `wall`. The fluid's pairs are taken four at a time
    /// ([`crate::lanes`]), the stand-ins after them one by one.
    pub fn measure<K: Kernel, W: WallTerm + ?Sized>(
        &mut self,
        kernel: &K,
        (list, domain): (&NeighborList, &Domain),
        (x, m, rho): (&[DVec2], &[f64], &[f64]),
        wall: &W,
    ) {
        let n = x.len();
        assert!(m.len() == n && rho.len() == n, "fields of unequal length");
        self.volume.clear();
        self.volume.extend(m.iter().zip(rho).map(|(m, r)| m / r));
        self.inv_rho.clear();
        self.inv_rho.extend(rho.iter().map(|r| 1.0 / r));
        for arr in [&mut self.xx, &mut self.xy, &mut self.yy] {
            arr.resize(n, 0.0);
        }
        let liquid = Liquid {
            volume: &self.volume,
            rho,
            v: None,
        };
        let sum = MomentSum {
            kernel,
            image: domain.image(),
            x,
            m: Masses::new(m),
            inv_rho: &self.inv_rho,
        };
        let lattice = self.lattice;
        let (xx, xy, yy) = (&mut self.xx, &mut self.xy, &mut self.yy);
        par::rows_reduce3(
            xx,
            xy,
            yy,
            &sum,
            list,
            (),
            |_, _| (),
            |i, t, bxx, bxy, byy| {
                let mut moments = Moments { t };
                let inv_rho_i = sum.inv_rho[i];
                wall.stand_ins(i, &liquid, &mut |b| {
                    let g = PairGeometry::new(kernel, b.r.x, b.r.y);
                    // w = ½ (1/ρ_i + 1/ρ_b) m_b, m_b = V_b ρ_b.
                    let w = 0.5 * (inv_rho_i + 1.0 / b.rho) * (b.volume * b.rho);
                    moments.add(b.r, g.r2, -w * g.f);
                });
                [*bxx, *bxy, *byy] = moments.tensor(lattice);
            },
        );
    }
}

/// The fluid's share of the fourth moments as a neighbour sum
/// ([`crate::lanes::RowSum`]): `T_klmn = −Σ_j w_j F_ij r_k r_l r_m r_n / r²`
/// with `w_j = ½ m_j (1/ρ_i + 1/ρ_j)`, as `[xxxx, xxxy, xxyy, xyyy, yyyy]`.
struct MomentSum<'a, K> {
    kernel: &'a K,
    image: sph_neighbors::MinImage,
    x: &'a [DVec2],
    m: Masses<'a>,
    inv_rho: &'a [f64],
}

/// Particle `i`'s own values in [`MomentSum`].
struct MomentOwn<L> {
    x: L,
    y: L,
    inv_rho: L,
    m: f64,
}

impl<K> MomentSum<'_, K> {
    /// Block `j` seen from particle `i` (`own`): the geometric part of the
    /// five terms, `−F/r²` times the squares (the same from either end of
    /// a pair), `½ (1/ρ_i + 1/ρ_j)` and the masses `m_j`.
    ///
    /// # Safety
    /// Every index of `j` is below the fields' length.
    #[inline(always)]
    unsafe fn pairs<L: Lanes>(
        &self,
        isa: L::Isa,
        own: &MomentOwn<L>,
        j: &[usize; 4],
    ) -> ([L; 5], L, L)
    where
        K: Kernel,
    {
        // SAFETY: the caller checked every index of `j`.
        let ((xj, yj), m_j, inv_rho_j) = unsafe {
            (
                L::gather2(isa, self.x, j),
                self.m.gather::<L>(isa, j),
                L::gather(isa, self.inv_rho, j),
            )
        };
        let (half, period) = (self.image.half(), self.image.period());
        let rx = min_image(own.x - xj, half.x, period.x);
        let ry = min_image(own.y - yj, half.y, period.y);
        let g = PairGeometry::new(self.kernel, rx, ry);
        let q = -g.f / g.r2.max(L::splat(isa, f64::MIN_POSITIVE));
        let (x2, y2, xy) = (rx * rx, ry * ry, rx * ry);
        let geo = [
            q * x2 * x2,
            q * x2 * xy,
            q * x2 * y2,
            q * xy * y2,
            q * y2 * y2,
        ];
        (geo, L::splat(isa, 0.5) * (own.inv_rho + inv_rho_j), m_j)
    }
}

impl<K: Kernel> RowSumBase for MomentSum<'_, K> {
    type Acc = [f64; 5];
    #[inline(always)]
    fn len(&self) -> usize {
        self.x.len()
    }
    #[inline(always)]
    fn start(&self, _: usize) -> [f64; 5] {
        [0.0; 5]
    }
}

impl<L: Lanes, K: Kernel> RowSum<L> for MomentSum<'_, K> {
    type Own = MomentOwn<L>;
    #[inline(always)]
    fn own(&self, isa: L::Isa, i: usize) -> MomentOwn<L> {
        MomentOwn {
            x: L::splat(isa, self.x[i].x),
            y: L::splat(isa, self.x[i].y),
            inv_rho: L::splat(isa, self.inv_rho[i]),
            m: self.m.of(i),
        }
    }
    #[inline(always)]
    unsafe fn block(
        &self,
        isa: L::Isa,
        own: &MomentOwn<L>,
        j: &[usize; 4],
        k: usize,
        acc: [f64; 5],
    ) -> [f64; 5] {
        // SAFETY: the caller checked every index of `j`.
        let (geo, half_sum, m_j) = unsafe { self.pairs(isa, own, j) };
        let w = half_sum * m_j;
        let mut out = acc;
        for (o, g) in out.iter_mut().zip(geo) {
            *o = (w * g).add_in_order(*o, k);
        }
        out
    }
    #[inline(always)]
    unsafe fn block_both(
        &self,
        isa: L::Isa,
        own: &MomentOwn<L>,
        j: &[usize; 4],
        k: usize,
        acc: [f64; 5],
        others: &mut [[f64; 5]],
    ) -> [f64; 5] {
        // SAFETY: the caller checked every index of `j` and of `others`.
        let (geo, half_sum, m_j) = unsafe { self.pairs(isa, own, j) };
        // The moments are even in `r`: the neighbour's row has the same
        // geometric part, weighed by `m_i` (its `½ (1/ρ_j + 1/ρ_i)` the
        // same number).
        let (w, w_back) = (half_sum * m_j, half_sum * L::splat(isa, own.m));
        let mut out = acc;
        for (c, g) in geo.into_iter().enumerate() {
            out[c] = (w * g).add_in_order(out[c], k);
            let back = (w_back * g).to_array();
            each_lane(k, |q| {
                debug_assert!(j[q] < others.len());
                // SAFETY: as above.
                unsafe { others.get_unchecked_mut(j[q])[c] += back[q] };
            });
        }
        out
    }
}

/// The fourth moments `T` of one particle's neighbourhood.
#[derive(Debug, Clone, Copy, Default)]
struct Moments {
    /// `T_xxxx`, `T_xxxy`, `T_xxyy`, `T_xyyy`, `T_yyyy`.
    t: [f64; 5],
}

impl Moments {
    /// One neighbour at `r` (`r2 = |r|²`) with weight `g = −w F` (zero
    /// at `r = 0`).
    fn add(&mut self, r: DVec2, r2: f64, g: f64) {
        let (x2, y2, xy) = (r.x * r.x, r.y * r.y, r.x * r.y);
        let g = g / r2.max(f64::MIN_POSITIVE);
        self.t[0] += g * x2 * x2;
        self.t[1] += g * x2 * xy;
        self.t[2] += g * x2 * y2;
        self.t[3] += g * xy * y2;
        self.t[4] += g * y2 * y2;
    }

    /// The particle's second moment `K_i = −½ Σ w F r²`, from the fourth
    /// moments (`r² = (x² + y²)²/r²`).
    fn second(&self) -> f64 {
        0.5 * (self.t[0] + 2.0 * self.t[2] + self.t[4])
    }

    /// `B` solving `T_klmn B_mn = δ_kl`, blended towards `lattice · I` as
    /// the support is cut; `lattice · I` where the moments give no
    /// positive-definite `B`.
    fn tensor(&self, lattice: f64) -> [f64; 3] {
        let fallback = [lattice, 0.0, lattice];
        let share = self.second() * lattice;
        let s = ((share - CUT_SUPPORT) / (FULL_SUPPORT - CUT_SUPPORT)).clamp(0.0, 1.0);
        if s == 0.0 {
            return fallback;
        }
        let [a, b, c, d, e] = self.t;
        // Rows xx, xy, yy; unknowns Bxx, Bxy, Byy:
        // [a 2b c; b 2c d; c 2d e] B = [1 0 1].
        let m = [[a, 2.0 * b, c], [b, 2.0 * c, d], [c, 2.0 * d, e]];
        let det = det3(m);
        let scale = (a + e).powi(3);
        // Also false for a NaN determinant.
        let solvable = det > 1e-9 * scale;
        if !solvable {
            return fallback;
        }
        let rhs = [1.0, 0.0, 1.0];
        let col = |k: usize| {
            let mut mk = m;
            for (row, &r) in mk.iter_mut().zip(&rhs) {
                row[k] = r;
            }
            det3(mk) / det
        };
        let t = [col(0), col(1), col(2)];
        let positive = t[0] > 0.0 && t[2] > 0.0 && t[0] * t[2] > t[1] * t[1];
        if !positive {
            return fallback;
        }
        let s = s * s * (3.0 - 2.0 * s);
        [
            fallback[0] + s * (t[0] - fallback[0]),
            s * t[1],
            fallback[2] + s * (t[2] - fallback[2]),
        ]
    }
}

/// The determinant of a 3×3 matrix given by rows.
fn det3(m: [[f64; 3]; 3]) -> f64 {
    m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1])
        - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
        + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0])
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::viscosity::tensor_factor;
    use crate::{CubicSpline, QuinticSpline, WendlandC2};

    /// The moments of a lattice whose row `b` is shifted by `b δ` along
    /// `x` (spacing 1), seen from the origin, each neighbour of weight
    /// `V = 1`.
    fn sheared<K: Kernel>(k: &K, delta: f64) -> Moments {
        let mut mo = Moments::default();
        let reach = (k.support() + 1.0) as i64 + 1;
        for b in -reach..=reach {
            for a in -3 * reach..=3 * reach {
                let r = DVec2::new(a as f64 + b as f64 * delta, b as f64);
                let r2 = r.length_squared();
                if r2 == 0.0 || r2 >= k.support() * k.support() {
                    continue;
                }
                let len = r2.sqrt();
                mo.add(r, r2, -k.dw_dr(len) / len);
            }
        }
        mo
    }

    /// The operator's second moment `−Σ F φ r_k r_l` under the tensor
    /// `b` (both ends alike), on the sheared lattice.
    fn second_moment<K: Kernel>(k: &K, delta: f64, b: [f64; 3]) -> [f64; 3] {
        let reach = (k.support() + 1.0) as i64 + 1;
        let mut out = [0.0; 3];
        for row in -reach..=reach {
            for a in -3 * reach..=3 * reach {
                let r = DVec2::new(a as f64 + row as f64 * delta, row as f64);
                let r2 = r.length_squared();
                if r2 == 0.0 || r2 >= k.support() * k.support() {
                    continue;
                }
                let len = r2.sqrt();
                let phi = tensor_factor(b, b, r.x, r.y, r2);
                let g = -k.dw_dr(len) / len * phi;
                out[0] += g * r.x * r.x;
                out[1] += g * r.x * r.y;
                out[2] += g * r.y * r.y;
            }
        }
        out
    }

    /// On a lattice sheared by any offset the tensor makes the operator's
    /// second moment the identity (to round-off), for every kernel at
    /// its usual `h/dx`; in register it is the lattice constant's `I/K`.
    #[test]
    fn the_tensor_makes_the_second_moment_exact_on_sheared_rows() {
        fn check<K: Kernel>(k: &K, what: &str) {
            let lattice = 1.0 / crate::viscosity::laminar_lattice_sum(k, DVec2::ONE);
            let b0 = sheared(k, 0.0).tensor(lattice);
            assert!((b0[0] / lattice - 1.0).abs() < 1e-12, "{what}: {b0:?}");
            assert!(b0[1].abs() < 1e-12 && (b0[2] / lattice - 1.0).abs() < 1e-12);
            for delta in [0.1, 0.25, 0.37, 0.5, 0.81] {
                let b = sheared(k, delta).tensor(lattice);
                let mo = second_moment(k, delta, b);
                for (got, want) in mo.iter().zip([1.0, 0.0, 1.0]) {
                    assert!((got - want).abs() < 1e-12, "{what} δ = {delta}: {mo:?}");
                }
                // Without it the moment drifts from the lattice's.
                let plain = second_moment(k, delta, [lattice, 0.0, lattice]);
                assert!(
                    (plain[2] - 1.0).abs() > 1e-5,
                    "{what} δ = {delta}: {plain:?}"
                );
            }
        }
        check(&CubicSpline::new(1.3), "cubic 1.3");
        check(&WendlandC2::new(1.5), "wendland 1.5");
        check(&QuinticSpline::new(1.0), "quintic 1.0");
        check(&CubicSpline::new(1.7), "cubic 1.7");
    }

    /// A cut support falls back on the lattice constant, smoothly: the
    /// moments of a full neighbourhood scaled so that its second moment is
    /// a given share of the lattice's.
    #[test]
    fn a_cut_support_takes_the_lattice_constant() {
        let k = CubicSpline::new(1.3);
        let lattice = 1.0 / crate::viscosity::laminar_lattice_sum(&k, DVec2::ONE);
        let full = sheared(&k, 0.3);
        let scaled = |share: f64| {
            let f = share / (full.second() * lattice);
            Moments {
                t: full.t.map(|t| t * f),
            }
        };
        assert_eq!(scaled(CUT_SUPPORT).tensor(lattice), [lattice, 0.0, lattice]);
        assert_eq!(scaled(0.3).tensor(lattice), [lattice, 0.0, lattice]);
        let at_full = scaled(FULL_SUPPORT).tensor(lattice);
        let f = FULL_SUPPORT / (full.second() * lattice);
        let exact = full.tensor(lattice).map(|b| b / f);
        for k in 0..3 {
            assert!(
                (at_full[k] - exact[k]).abs() < 1e-12,
                "{at_full:?} {exact:?}"
            );
        }
        // Halfway the blend is halfway (the smooth step's midpoint).
        let mid_share = 0.5 * (CUT_SUPPORT + FULL_SUPPORT);
        let half = scaled(mid_share).tensor(lattice);
        let g = mid_share / (full.second() * lattice);
        let own = full.tensor(lattice).map(|b| b / g);
        let fallback = [lattice, 0.0, lattice];
        for k in 0..3 {
            let mid = 0.5 * (fallback[k] + own[k]);
            assert!((half[k] - mid).abs() < 1e-12, "{half:?} {own:?}");
        }
        assert_eq!(Moments::default().tensor(lattice), fallback);
    }
}
