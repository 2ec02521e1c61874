//! The momentum equation (13): pressure and viscous pair terms.

use crate::lanes::{
    AnyCpu, Lanes, Masses, Num, Portable, RowSum, RowSumBase, each_lane, min_image, row_sum, sum_of,
};
use crate::viscosity::{Gathered, Neighbour, Pair, PairViscosity};
use crate::{Kernel, par};
use glam::DVec2;
use sph_neighbors::{Domain, MinImage, NeighborList};

pub use crate::particles::Fields;

/// `1/ρ_i` and `p_i/ρ_i²` from densities and pressures, for callers that
/// hold only those (the step loop gets them from its density pass).
pub fn pressure_fields(rho: &[f64], p: &[f64]) -> (Vec<f64>, Vec<f64>) {
    let inv: Vec<f64> = rho.iter().map(|r| 1.0 / r).collect();
    let pr2 = p.iter().zip(&inv).map(|(p, i)| p * i * i).collect();
    (inv, pr2)
}

/// The geometry of a pair `(i, j)` as the pair terms use it, for one pair
/// or four ([`Num`]): `r_ij`, `|r_ij|²`, `r`, and, from one square root
/// and one division, `d = 1/(r (r² + 0.01 h²))`, so that `1/r = (r² +
/// 0.01 h²) d` gives `F_ij = (∂W/∂r)/r` and `r d = 1/(r² + 0.01 h²)` the
/// viscous terms' regularised inverse square.
#[derive(Debug, Clone, Copy)]
pub struct PairGeometry<N> {
    /// `r_ij = x_i − x_j`, `x` component (minimum image).
    pub rx: N,
    /// `r_ij`, `y` component.
    pub ry: N,
    /// `|r_ij|²`.
    pub r2: N,
    /// `|r_ij|`.
    pub r: N,
    /// `1/(r (r² + 0.01 h²))` (finite at `r = 0`).
    pub d: N,
    /// `F_ij = (∂W/∂r)/r`, so that `∇_i W_ij = F_ij r_ij` (zero at
    /// `r = 0` and beyond the support).
    pub f: N,
    /// The kernel's smoothing length `h`.
    pub h: f64,
}

impl<N: Num> PairGeometry<N> {
    /// The geometry of separation `(rx, ry)` under `kernel`.
    #[inline(always)]
    pub fn new<K: Kernel>(kernel: &K, rx: N, ry: N) -> Self {
        let h = kernel.h();
        let eps = rx.lit(0.01 * h * h);
        let r2 = rx * rx + ry * ry;
        let r = r2.sqrt();
        let d = rx.lit(1.0) / (r * (r2 + eps)).max(rx.lit(f64::MIN_POSITIVE));
        let f = kernel.dw_dr_at(r) * ((r2 + eps) * d);
        Self {
            rx,
            ry,
            r2,
            r,
            d,
            f,
            h,
        }
    }
}

/// The momentum equation's (13) term of one pair, or of four: neighbour
/// (or wall stand-in) `j` of mass `m_j` and velocity difference
/// `v_ij = (vx, vy)`, with `pr2 = p_i/ρ_i² + p_j/ρ_j²`:
/// `−m_j (p_i/ρ_i² + p_j/ρ_j²) ∇_i W_ij + visc_ij`.
///
/// The one place the term is written: the fluid's pair loops take it four
/// pairs at a time, the wall models one stand-in at a time.
#[inline(always)]
pub fn pair_momentum<N: Num, V: PairViscosity, J: Neighbour<N>>(
    viscosity: &V,
    g: &PairGeometry<N>,
    (vx, vy): (N, N),
    pr2: N,
    m_j: N,
    own: &OwnFields,
    j: J,
) -> (N, N) {
    let q = m_j * pr2 * g.f;
    let (qx, qy) = viscosity.accel(&Pair {
        rx: g.rx,
        ry: g.ry,
        r2: g.r2,
        vx,
        vy,
        f: g.f,
        inv_r2e: g.r * g.d,
        m_j,
        rho_i: own.rho,
        inv_rho_i: own.inv_rho,
        c_i: own.c,
        h: g.h,
        lap_i: own.lap,
        j,
    });
    (qx - q * g.rx, qy - q * g.ry)
}

/// Particle `i`'s own fields that its pair terms read: `ρ_i`, `1/ρ_i`,
/// `c_i`, `B_i`.
#[derive(Debug, Clone, Copy)]
pub struct OwnFields {
    /// `ρ_i`.
    pub rho: f64,
    /// `1/ρ_i`.
    pub inv_rho: f64,
    /// `c_i`.
    pub c: f64,
    /// `B_i`, the laminar operator's normalisation tensor (zero where the
    /// fields carry none).
    pub lap: [f64; 3],
}

impl OwnFields {
    /// Particle `i`'s.
    #[inline(always)]
    pub fn of(f: &Fields<'_>, i: usize) -> Self {
        Self {
            rho: f.rho[i],
            inv_rho: f.inv_rho[i],
            c: f.c[i],
            lap: if f.lap[0].is_empty() {
                [0.0; 3]
            } else {
                f.lap.map(|b| b[i])
            },
        }
    }
}

/// The neighbour sum of the momentum equation for particle `i`:
/// `− Σ_j m_j (p_i/ρ_i² + p_j/ρ_j²) ∇_i W_ij + Σ_j visc_ij` (13).
///
/// Per pair it takes one square root and one division: with
/// `d = 1/(r (r² + 0.01 h²))`, both `1/r = (r² + 0.01h²) d` (for
/// `∇W = (∂W/∂r / r) r_ij`) and `1/(r² + 0.01 h²) = r d` (for the viscous
/// terms) follow by multiplication. Pairs beyond the support (a Verlet
/// skin) contribute exactly zero, since the kernels vanish there. The pairs
/// are taken four at a time ([`crate::lanes`]), each pair's pressure and
/// viscous terms added to its lane together.
#[inline]
pub fn particle_accel<K: Kernel, V: PairViscosity>(
    kernel: &K,
    viscosity: &V,
    list: &NeighborList,
    domain: &Domain,
    f: &Fields<'_>,
    i: usize,
) -> DVec2 {
    let sum = Rates::<K, V, false>::new(kernel, viscosity, domain.image(), f);
    let (_, ax, ay) = sum_of(&sum, list, i);
    DVec2::new(ax, ay)
}

/// Both neighbour sums of a continuity-density step for particle `i`, from
/// one pass over its neighbours: the continuity rate
/// `dρ_i/dt = Σ_j m_j (v_i − v_j)·∇_i W_ij` (10) and the momentum sum of
/// [`particle_accel`] (13). Each pair's geometry (minimum image, `r`,
/// `∇W`) is computed once and serves both (one square root and one
/// division per pair, as [`particle_accel`] describes); the momentum sum is
/// [`particle_accel`]'s bit for bit, the continuity sum
/// [`crate::density::continuity_at`]'s up to rounding (`1/r` is taken by
/// multiplication here).
#[inline]
pub fn particle_rates<K: Kernel, V: PairViscosity>(
    kernel: &K,
    viscosity: &V,
    list: &NeighborList,
    domain: &Domain,
    f: &Fields<'_>,
    i: usize,
) -> (f64, DVec2) {
    let sum = Rates::<K, V, true>::new(kernel, viscosity, domain.image(), f);
    let (dr, ax, ay) = sum_of(&sum, list, i);
    (dr, DVec2::new(ax, ay))
}

/// [`particle_rates`] on the portable lanes whatever the processor: the
/// reference the AVX2 lanes are checked against (bit for bit).
pub fn particle_rates_portable<K: Kernel, V: PairViscosity>(
    kernel: &K,
    viscosity: &V,
    list: &NeighborList,
    domain: &Domain,
    f: &Fields<'_>,
    i: usize,
) -> (f64, DVec2) {
    let sum = Rates::<K, V, true>::new(kernel, viscosity, domain.image(), f);
    let (dr, ax, ay) = row_sum::<Portable, _>(AnyCpu, &sum, list, i);
    (dr, DVec2::new(ax, ay))
}

/// The neighbour sums of [`particle_rates`] (the continuity sum only when
/// `DENSITY`) as a neighbour sum ([`crate::lanes::RowSum`]): `(dρ/dt, a_x,
/// a_y)`.
pub(crate) struct Rates<'a, K, V, const DENSITY: bool> {
    kernel: &'a K,
    viscosity: &'a V,
    half: DVec2,
    period: DVec2,
    f: &'a Fields<'a>,
    m: Masses<'a>,
}

impl<'a, K: Kernel, V: PairViscosity, const DENSITY: bool> Rates<'a, K, V, DENSITY> {
    /// The sums over the fields `f` (checked to be of one length).
    pub(crate) fn new(kernel: &'a K, viscosity: &'a V, image: MinImage, f: &'a Fields<'a>) -> Self {
        let n = f.x.len();
        assert!(
            [
                f.v.len(),
                f.rho.len(),
                f.inv_rho.len(),
                f.pr2.len(),
                f.c.len(),
                f.m.len()
            ] == [n; 6],
            "fields of unequal length"
        );
        let tensors = f.lap.map(|b| b.len());
        assert!(
            tensors == [n; 3] || (tensors == [0; 3] && !viscosity.reads_tensors()),
            "the laminar tensors are not of the fields' length"
        );
        Self {
            kernel,
            viscosity,
            half: image.half(),
            period: image.period(),
            f,
            m: Masses::new(f.m),
        }
    }
}

/// What the pair loop of [`Rates`] needs of particle `i` itself.
#[derive(Clone, Copy)]
pub(crate) struct RatesOwn<L> {
    x: L,
    y: L,
    vx: L,
    vy: L,
    pr2: L,
    fields: OwnFields,
    m: f64,
}

/// The part of a block of [`Rates`] that does not depend on whose mass
/// weighs it: the pair geometry, `v_ij` and `P_i + P_j`.
struct RatesGeometry<L> {
    g: PairGeometry<L>,
    vx: L,
    vy: L,
    /// `P_i + P_j`.
    pr2: L,
}

impl<K: Kernel, V: PairViscosity, const DENSITY: bool> RowSumBase for Rates<'_, K, V, DENSITY> {
    type Acc = (f64, f64, f64);
    #[inline(always)]
    fn len(&self) -> usize {
        self.f.x.len()
    }
    #[inline(always)]
    fn start(&self, _: usize) -> Self::Acc {
        (0.0, 0.0, 0.0)
    }
}

impl<K: Kernel, V: PairViscosity, const DENSITY: bool> Rates<'_, K, V, DENSITY> {
    /// The geometry of block `j` seen from particle `i` (`own`).
    ///
    /// # Safety
    /// Every index of `j` is below the fields' length.
    #[inline(always)]
    unsafe fn geometry<L: Lanes>(
        &self,
        isa: L::Isa,
        own: &RatesOwn<L>,
        j: &[usize; 4],
    ) -> RatesGeometry<L> {
        let f = self.f;
        // SAFETY: the caller checked every index of `j` against the
        // length of every field.
        let ((xj, yj), (vxj, vyj), pr2_j) = unsafe {
            (
                L::gather2(isa, f.x, j),
                L::gather2(isa, f.v, j),
                L::gather(isa, f.pr2, j),
            )
        };
        let rx = min_image(own.x - xj, self.half.x, self.period.x);
        let ry = min_image(own.y - yj, self.half.y, self.period.y);
        RatesGeometry {
            g: PairGeometry::new(self.kernel, rx, ry),
            vx: own.vx - vxj,
            vy: own.vy - vyj,
            pr2: own.pr2 + pr2_j,
        }
    }

    /// The block's terms `(dρ/dt, a_x, a_y)` for particle `i` weighed by
    /// the masses `m` (`m_j` in `i`'s own sum). With `m = m_i`, they are
    /// the terms of the neighbours' rows for `i`, the density term as it
    /// is and the accelerations negated, bit for bit.
    #[inline(always)]
    fn terms<L: Lanes>(
        &self,
        isa: L::Isa,
        own: &RatesOwn<L>,
        rg: &RatesGeometry<L>,
        j: &[usize; 4],
        m: L,
    ) -> (L, L, L) {
        let g = &rg.g;
        let dr = if DENSITY {
            m * g.f * (rg.vx * g.rx + rg.vy * g.ry)
        } else {
            L::splat(isa, 0.0)
        };
        let (ax, ay) = pair_momentum(
            self.viscosity,
            g,
            (rg.vx, rg.vy),
            rg.pr2,
            m,
            &own.fields,
            Gathered {
                isa,
                j,
                fields: self.f,
            },
        );
        (dr, ax, ay)
    }
}

impl<L: Lanes, K: Kernel, V: PairViscosity, const DENSITY: bool> RowSum<L>
    for Rates<'_, K, V, DENSITY>
{
    type Own = RatesOwn<L>;
    #[inline(always)]
    fn own(&self, isa: L::Isa, i: usize) -> RatesOwn<L> {
        let f = self.f;
        let l = |a| L::splat(isa, a);
        RatesOwn {
            x: l(f.x[i].x),
            y: l(f.x[i].y),
            vx: l(f.v[i].x),
            vy: l(f.v[i].y),
            pr2: l(f.pr2[i]),
            fields: OwnFields::of(f, i),
            m: f.m[i],
        }
    }
    #[inline(always)]
    unsafe fn block(
        &self,
        isa: L::Isa,
        own: &RatesOwn<L>,
        j: &[usize; 4],
        k: usize,
        (dr, ax, ay): Self::Acc,
    ) -> Self::Acc {
        // SAFETY: the caller checked every index of `j` against the
        // length of every field.
        let (g, m_j) = unsafe { (self.geometry(isa, own, j), self.m.gather::<L>(isa, j)) };
        let (tr, tx, ty) = self.terms(isa, own, &g, j, m_j);
        (
            if DENSITY { tr.add_in_order(dr, k) } else { dr },
            tx.add_in_order(ax, k),
            ty.add_in_order(ay, k),
        )
    }
    #[inline(always)]
    unsafe fn block_both(
        &self,
        isa: L::Isa,
        own: &RatesOwn<L>,
        j: &[usize; 4],
        k: usize,
        (dr, ax, ay): Self::Acc,
        others: &mut [Self::Acc],
    ) -> Self::Acc {
        // SAFETY: the caller checked every index of `j` against the
        // length of every field and of `others`.
        let (g, m_j) = unsafe { (self.geometry(isa, own, j), self.m.gather::<L>(isa, j)) };
        let (tr, tx, ty) = self.terms(isa, own, &g, j, m_j);
        // With one mass for all, `m_i = m_j`: the neighbours' terms are
        // these very numbers.
        let (br, bx, by) = if self.m.uniform() {
            (tr, tx, ty)
        } else {
            self.terms(isa, own, &g, j, L::splat(isa, own.m))
        };
        let (br, bx, by) = (br.to_array(), bx.to_array(), by.to_array());
        each_lane(k, |q| {
            debug_assert!(j[q] < others.len());
            // SAFETY: as above.
            let o = unsafe { others.get_unchecked_mut(j[q]) };
            if DENSITY {
                o.0 += br[q];
            }
            // The neighbour's row adds `−bx`: `o + (−b)` is `o − b`.
            o.1 -= bx[q];
            o.2 -= by[q];
        });
        (
            if DENSITY { tr.add_in_order(dr, k) } else { dr },
            tx.add_in_order(ax, k),
            ty.add_in_order(ay, k),
        )
    }
}

/// Accelerations from the momentum equation (13) plus a body force `g`:
/// `dv_i/dt = − Σ_j m_j (p_i/ρ_i² + p_j/ρ_j²) ∇_i W_ij + Σ_j visc_ij + g`,
/// the symmetric form that conserves linear and angular momentum. Wall
/// contact is added by the caller. (The step loop uses the same sum through
/// [`crate::fused::forces_and_kick`].)
pub fn accelerations<K: Kernel, V: PairViscosity>(
    kernel: &K,
    viscosity: &V,
    list: &NeighborList,
    domain: &Domain,
    f: Fields<'_>,
    body_force: DVec2,
    a: &mut [DVec2],
) {
    let sum = Rates::<K, V, false>::new(kernel, viscosity, domain.image(), &f);
    par::for_each_mut(a, |i, out| {
        let (_, ax, ay) = sum_of(&sum, list, i);
        *out = DVec2::new(ax, ay) + body_force;
    });
}

#[cfg(test)]
mod tests {
    use super::{OwnFields, PairGeometry, pair_momentum};
    use crate::lanes::{AnyCpu, Lanes, Portable};
    use crate::particles::Fields;
    use crate::viscosity::{Gathered, PairViscosity, Values};
    use crate::{Artificial, CubicSpline, Kernel, Laminar, NoViscosity, QuinticSpline, WendlandC2};
    use glam::DVec2;

    /// The momentum term of one pair, taken as a wall model takes its
    /// stand-ins (one `f64`, the neighbour's fields held), is lane `k` of
    /// the same term taken four pairs at a time (the neighbours' fields
    /// gathered), bit for bit: a stand-in and a fluid neighbour in the
    /// same place get the same numbers.
    fn one_pair_is_its_lane<K: Kernel, V: PairViscosity>(kernel: &K, visc: &V) {
        let n = 9;
        let x: Vec<DVec2> = (0..n)
            .map(|k| DVec2::new(0.37 * k as f64 - 1.1, 0.21 * (k * k % 5) as f64 - 0.4) * 1e-3)
            .collect();
        let v: Vec<DVec2> = (0..n)
            .map(|k| DVec2::new((k as f64).sin(), -(k as f64).cos()) * 1e-3)
            .collect();
        let rho: Vec<f64> = (0..n).map(|k| 1000.0 + 3.0 * k as f64).collect();
        let inv_rho: Vec<f64> = rho.iter().map(|r| 1.0 / r).collect();
        let pr2: Vec<f64> = (0..n).map(|k| 1e-3 * (k as f64 - 4.0)).collect();
        let c: Vec<f64> = (0..n).map(|k| 0.5 + 0.01 * k as f64).collect();
        let m: Vec<f64> = (0..n).map(|k| 1e-3 * (1.0 + 0.1 * k as f64)).collect();
        let f = Fields {
            x: &x,
            v: &v,
            rho: &rho,
            inv_rho: &inv_rho,
            pr2: &pr2,
            c: &c,
            m: &m,
            lap: [&[], &[], &[]],
        };
        let i = 0;
        let own = OwnFields::of(&f, i);
        for j in [[1, 2, 3, 4], [5, 6, 7, 8], [8, 1, 5, 2]] {
            let l = |a: [f64; 4]| Portable(a);
            let (rx, ry) = (l(j.map(|j| x[i].x - x[j].x)), l(j.map(|j| x[i].y - x[j].y)));
            let g = PairGeometry::new(kernel, rx, ry);
            let vel = (l(j.map(|j| v[i].x - v[j].x)), l(j.map(|j| v[i].y - v[j].y)));
            let pr = l(j.map(|j| pr2[i] + pr2[j]));
            let mj = l(j.map(|j| m[j]));
            let gathered = Gathered {
                isa: AnyCpu,
                j: &j,
                fields: &f,
            };
            let (ax, ay) = pair_momentum(visc, &g, vel, pr, mj, &own, gathered);
            for (k, &jk) in j.iter().enumerate() {
                let r = x[i] - x[jk];
                let g1 = PairGeometry::new(kernel, r.x, r.y);
                let dv = v[i] - v[jk];
                let held = Values {
                    rho: rho[jk],
                    inv_rho: inv_rho[jk],
                    c: c[jk],
                    lap: [0.0; 3],
                };
                let (bx, by) =
                    pair_momentum(visc, &g1, (dv.x, dv.y), pr2[i] + pr2[jk], m[jk], &own, held);
                assert_eq!(bx.to_bits(), ax.to_array()[k].to_bits(), "x, pair {jk}");
                assert_eq!(by.to_bits(), ay.to_array()[k].to_bits(), "y, pair {jk}");
                assert_eq!(g1.f.to_bits(), g.f.to_array()[k].to_bits());
            }
        }
    }

    #[test]
    fn a_wall_stand_in_gets_the_fluid_pairs_numbers() {
        let h = 1.3e-3;
        let art = Artificial {
            alpha: 0.1,
            beta: 0.2,
        };
        let lam = Laminar {
            nu: 1e-6,
            norm: 1.03,
            per_particle: false,
        };
        one_pair_is_its_lane(&CubicSpline::new(h), &art);
        one_pair_is_its_lane(&CubicSpline::new(h), &lam);
        one_pair_is_its_lane(&QuinticSpline::new(h), &(lam, art));
        one_pair_is_its_lane(&WendlandC2::new(h), &lam);
        one_pair_is_its_lane(&QuinticSpline::new(h), &NoViscosity);
    }
}
