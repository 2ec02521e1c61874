//! Particle shifting: regularisation of the particle distribution, by one
//! of two laws ([`Law`]).
//!
//! Particles that follow a sheared or straining flow exactly gather along
//! its streamlines and open gaps elsewhere (the stagnation points of a
//! vortex, a lid's corners), and the SPH operators lose accuracy on the
//! disordered set. Shifting moves each particle, before its step's drift,
//! down the gradient of the particle concentration `C_i = Σ_j V_j W_ij`.
//!
//! - **Fickian** (Lind, Xu, Stansby & Rogers 2012, with the velocity-scaled
//!   diffusion coefficient of Skillen et al. 2013):
//!   `δr_i = −D_i ∇C_i`, `D_i = A h |v_i| dt`,
//!   `∇C_i = Σ_j V_j (1 + R (W_ij / W(Δx))^n) ∇_i W_ij`, `R = 0.2`, `n = 4`
//!   (the second term, after Monaghan's tensile correction, also pushes
//!   apart pairs that close up). Particles at rest are not shifted.
//! - **Background pressure** (the transport velocity of Adami, Hu & Adams
//!   2013, eq. 13–16, as a displacement): a uniform pressure `p_b` acting
//!   on the particles' positions only,
//!   `δr_i = −(dt²/2) (p_b/m_i) Σ_j (V_i² + V_j²) ∇_i W_ij`,
//!   which is zero on a uniform lattice and pushes each particle from
//!   crowds into gaps at every speed, in the corners of a cavity as
//!   between its streamlines. Where the run asks for it, the
//!   formulation's momentum correction is added as well
//!   ([`stress_correction`]): the divergence of its extra stress
//!   `A = ρ v ⊗ (ṽ − v)`, with `ṽ − v = δr/dt` the particle's velocity
//!   relative to the flow, the momentum the flow carries through the
//!   particles as they drift across it.
//!
//! The shift is at most a fraction of the spacing per
//! step. The sums take the walls' stand-ins (mirror images, wall
//! particles) as they take the fluid's neighbours, so that beside a wall
//! a particle is pushed to where its lattice would put it, half a spacing
//! from the wall. Where the model gives each solid as the share of the
//! support it fills (the fourth wall model) the background pressure's
//! sums take the solids' shares as stand-ins of the particle's own volume
//! would give them ([`crate::walls::SideShare`]); the Fickian law's, whose
//! tensile term those shares do not carry, do not. Where the sum misses
//! the wall's side (penalty walls, and the Fickian law beside the shares)
//! the shift's component along the wall's normal is removed: particles
//! slide along the wall but are neither pushed into it nor drawn away
//! from it.
//! At a free surface (a concentration well below one away from any wall)
//! the particle is not shifted. The shifted particle keeps its velocity
//! and density, or, where the run asks for it, takes those of the field at
//! its new place to first order (Lind et al.'s Taylor correction,
//! [`Concentration::carried`]): `v_i += (δr_i·∇) v_i`, `ρ_i += δr_i·∇ρ_i`,
//! with the gradients `∇φ_i = Σ_j V_j (φ_j − φ_i) ∇_i W_ij` from the same
//! pass. The correction is first order in the shift: at large shifts (a
//! strong coefficient) its extrapolation adds energy where particles leave
//! a crowd at a stagnation point for the faster flow around it.

use crate::lanes::{AnyCpu, Lanes, Num, RowSum, RowSumBase, each_lane, min_image, sum_from_of};
use crate::walls::{Liquid, SideShare, WallTerm};
use crate::{Kernel, par};
use glam::DVec2;
use sph_neighbors::{Domain, NeighborList};

/// The tensile term's weight `R`.
pub const TENSILE_WEIGHT: f64 = 0.2;
/// The tensile term's exponent `n`.
pub const TENSILE_EXPONENT: i32 = 4;
/// Below this concentration a particle away from walls is taken to be at a
/// free surface and is not shifted.
pub const FREE_SURFACE_CONCENTRATION: f64 = 0.85;

/// The liquid's particles as the concentration sees them: positions,
/// masses and densities (so volumes `V_j = m_j/ρ_j`), and velocities.
#[derive(Debug, Clone, Copy)]
pub struct Volumes<'a> {
    /// Positions (m).
    pub x: &'a [DVec2],
    /// Masses.
    pub m: &'a [f64],
    /// Densities.
    pub rho: &'a [f64],
    /// Velocities (m/s), when the shift is to carry the field
    /// ([`Concentration::carried`]); without them the gradients of
    /// velocity and density are not gathered (left zero).
    pub v: Option<&'a [DVec2]>,
    /// Whether the density's gradient is gathered with the velocity's
    /// (where the density is summed afresh after the shift, what the shift
    /// carries of it is overwritten, and it need not be).
    pub density_gradient: bool,
}

impl<'a> Volumes<'a> {
    /// The particles' positions, masses and densities, with the
    /// velocities `v` when given (and then the density's gradient too).
    pub fn of(p: &'a crate::particles::Particles, v: Option<&'a [DVec2]>) -> Self {
        Self {
            x: &p.x,
            m: &p.m,
            rho: &p.rho,
            v,
            density_gradient: true,
        }
    }
}

/// One particle's concentration and the gradients its shift needs.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Concentration {
    /// `C_i = Σ_j V_j W_ij`, self term included.
    pub c: f64,
    /// `∇C_i` with the tensile term (the Fickian law's; zero under the
    /// background pressure's).
    pub grad: DVec2,
    /// `Σ_j (V_i² + V_j²) ∇_i W_ij`, the background pressure's weights
    /// (zero under the Fickian law).
    pub pair: DVec2,
    /// `∇v_x` and `∇v_y` at the particle (zero unless the velocities were
    /// given).
    pub grad_v: [DVec2; 2],
    /// `∇ρ` at the particle (likewise, and zero unless
    /// [`Volumes::density_gradient`]).
    pub grad_rho: DVec2,
}

/// How far a particle moves down its concentration gradient in one step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Law {
    /// `δr = −A h |v| dt ∇C` (Lind et al. 2012; Skillen et al. 2013).
    Fickian {
        /// `A`.
        coefficient: f64,
    },
    /// `δr = −(dt²/2) (p_b/m) Σ_j (V_i² + V_j²) ∇W` (Adami et al. 2013).
    Background {
        /// `p_b` (Pa); `ρ0 c0²` in Adami et al.
        pressure: f64,
    },
}

/// A step's shift: its law, its cap, and what it does to the shifted
/// particle's fields.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Shifting {
    /// How far a particle moves.
    pub law: Law,
    /// The largest shift in a step, in lattice spacings.
    pub max_shift: f64,
    /// Whether a shifted particle takes the field's velocity and density
    /// at its new place ([`Concentration::carried`]).
    pub taylor: bool,
    /// Whether the transport-velocity formulation's momentum correction
    /// ([`stress_correction`]) is added to the velocities.
    pub stress: bool,
}

impl Law {
    /// The shift of a particle of velocity `v` and mass `m` over a step
    /// `dt` at smoothing length `h`, before any cap or wall's constraint.
    #[inline]
    pub fn displacement(&self, g: &Concentration, v: DVec2, m: f64, h: f64, dt: f64) -> DVec2 {
        match *self {
            Law::Fickian { coefficient } => -(coefficient * h * dt * v.length()) * g.grad,
            Law::Background { pressure } => -(0.5 * dt * dt * pressure / m) * g.pair,
        }
    }
}

impl Concentration {
    /// The velocity and density of the field a shift `d` away, to first
    /// order.
    #[inline]
    pub fn carried(&self, d: DVec2, v: DVec2, rho: f64) -> (DVec2, f64) {
        (
            v + DVec2::new(d.dot(self.grad_v[0]), d.dot(self.grad_v[1])),
            rho + d.dot(self.grad_rho),
        )
    }
}

/// Each particle's concentration `C_i` (self term included), its gradient
/// the sum the shift's `law` takes (`∇C_i` with the tensile term, or the
/// background pressure's weights `Σ_j (V_i² + V_j²) ∇_i W_ij`), and (given
/// the velocities) the gradients of velocity and density `Σ_j V_j (φ_j −
/// φ_i) ∇_i W_ij`; `dx` is the lattice spacing of the tensile term's
/// `W(Δx)`. The sums take the walls' stand-ins as well
/// ([`WallTerm::stand_ins`]: mirror images, wall particles, with the
/// no-slip velocity and the density the momentum sum gives them), so that
/// beside a wall that a model fills they are complete: a particle is
/// pushed to the place its lattice would give it against the wall, and
/// the field's gradients are those of the field continued through it.
/// Under the background pressure they take the solids' shares where the
/// model gives those instead ([`WallTerm::side_share`]). Returns whether
/// the sums are complete beside every wall, so that the shift may keep
/// its part normal to a wall.
///
/// One pair pass: the fluid's neighbours four at a time on the rows of
/// the density and force passes ([`crate::lanes`], each pair once for both
/// particles on one thread), the wall's stand-ins after them (four at a
/// time where they are wall particles in rows,
/// [`WallTerm::stand_in_rows`], else one by one), every term by one
/// formula.
pub fn concentration<K: Kernel, W: WallTerm + ?Sized>(
    kernel: &K,
    list: &NeighborList,
    domain: &Domain,
    p: Volumes<'_>,
    wall: &W,
    (law, dx): (&Law, f64),
    out: &mut Vec<Concentration>,
) -> bool {
    let Volumes {
        x,
        m,
        rho,
        v,
        density_gradient,
    } = p;
    assert!(
        m.len() == x.len() && rho.len() == x.len() && v.is_none_or(|v| v.len() == x.len()),
        "fields of unequal length"
    );
    out.resize(x.len(), Concentration::default());
    let volume: Vec<f64> = m.iter().zip(rho).map(|(m, rho)| m / rho).collect();
    let fickian = matches!(law, Law::Fickian { .. });
    let sum = ConcentrationSum {
        kernel,
        image: domain.image(),
        x,
        m,
        rho,
        volume: &volume,
        v: v.unwrap_or(&[]),
        inv_w_dx: 1.0 / kernel.w(dx),
    };
    let liquid = Liquid {
        volume: &volume,
        rho,
        v,
    };
    let (a, b, c) = (list, wall, &liquid);
    match (fickian, v.is_some(), density_gradient) {
        (true, true, true) => gather::<_, _, true, 9>(&sum, a, b, c, out),
        (true, true, false) => gather::<_, _, true, 7>(&sum, a, b, c, out),
        (true, false, _) => gather::<_, _, true, 3>(&sum, a, b, c, out),
        (false, true, true) => gather::<_, _, false, 9>(&sum, a, b, c, out),
        (false, true, false) => gather::<_, _, false, 7>(&sum, a, b, c, out),
        (false, false, _) => gather::<_, _, false, 3>(&sum, a, b, c, out),
    }
    wall.fills_walls() || (!fickian && wall.shares_walls())
}

/// The concentration's pass for one law (`FICKIAN`) and the first `N` of
/// the [`Sums`] (3: none of the field's gradients, 7: the velocity's, 9:
/// the density's too): the fluid's rows, then each particle's stand-ins.
fn gather<K: Kernel, W: WallTerm + ?Sized, const FICKIAN: bool, const N: usize>(
    sum: &ConcentrationSum<'_, K>,
    list: &NeighborList,
    wall: &W,
    liquid: &Liquid<'_>,
    out: &mut [Concentration],
) {
    let laned = LanedSum::<'_, '_, K, FICKIAN, N>(sum);
    let v_of = |i: usize| liquid.v.map_or(DVec2::ZERO, |v| v[i]);
    let rows = wall.stand_in_rows(liquid);
    let walls = rows.as_ref().map(|r| {
        let ends = Ends {
            x: r.x,
            volume: &r.volume,
            v: &r.v,
            rho: &r.rho,
        };
        (
            r.list,
            WallRowSum::<'_, '_, K, FICKIAN, N> {
                liquid: sum,
                walls: ends,
            },
        )
    });
    par::rows_reduce1(
        out,
        &laned,
        list,
        (),
        |_, _| (),
        |i, acc, o| {
            if let Some((rows, walls)) = &walls {
                *o = Concentration::from_sums::<FICKIAN, N>(sum_from_of(walls, rows, i, acc));
                return;
            }
            let mut acc = acc;
            let own = sum.own_one(i);
            wall.stand_ins(i, liquid, &mut |b| {
                let geo = Geometry::new(sum.kernel, b.r.x, b.r.y);
                let t = terms::<f64, FICKIAN, N>(
                    sum.inv_w_dx,
                    &own,
                    &geo,
                    &Other {
                        volume: b.volume,
                        vx: b.v.x,
                        vy: b.v.y,
                        rho: b.rho,
                    },
                );
                for (a, t) in acc.iter_mut().zip(t) {
                    *a += t;
                }
            });
            if !FICKIAN && let Some(side) = wall.side_share(i, v_of(i)) {
                add_side::<N>(&mut acc, &side, liquid.volume[i]);
            }
            *o = Concentration::from_sums::<FICKIAN, N>(acc);
        },
    );
}

/// Adds the walls' side given as shares ([`WallTerm::side_share`]) to the
/// background pressure's sums of a particle of volume `volume`: the
/// stand-ins take the particle's own volume, so their weights `(V_i² +
/// V_i²) ∇W` sum to `2 V_i ∇γ_s`, and their density its own (no term in
/// `∇ρ`).
fn add_side<const N: usize>(acc: &mut Sums<N>, side: &SideShare, volume: f64) {
    let pair = 2.0 * volume * side.grad;
    let terms = [
        side.share,
        pair.x,
        pair.y,
        side.grad_v[0].x,
        side.grad_v[0].y,
        side.grad_v[1].x,
        side.grad_v[1].y,
    ];
    for (a, t) in acc.iter_mut().zip(terms) {
        *a += t;
    }
}

/// The first `S` sums of the concentration's pass, of these nine in this
/// order: `C`, the law's vector (`∇C` or the background pressure's
/// weights), `∇v_x`, `∇v_y`, `∇ρ`.
type Sums<const S: usize> = [f64; S];

impl Concentration {
    /// The concentration of the pass's first `S` sums under the Fickian law
    /// (`FICKIAN`) or the background pressure's (the rest zero).
    fn from_sums<const FICKIAN: bool, const S: usize>(s: Sums<S>) -> Self {
        let at = |k: usize| s.get(k).copied().unwrap_or(0.0);
        let law = DVec2::new(at(1), at(2));
        Self {
            c: at(0),
            grad: if FICKIAN { law } else { DVec2::ZERO },
            pair: if FICKIAN { DVec2::ZERO } else { law },
            grad_v: [DVec2::new(at(3), at(4)), DVec2::new(at(5), at(6))],
            grad_rho: DVec2::new(at(7), at(8)),
        }
    }
}

/// The liquid the concentration's pass reads.
struct ConcentrationSum<'a, K> {
    kernel: &'a K,
    image: sph_neighbors::MinImage,
    x: &'a [DVec2],
    m: &'a [f64],
    rho: &'a [f64],
    volume: &'a [f64],
    /// Velocities (empty unless the field's gradients are gathered).
    v: &'a [DVec2],
    /// `1/W(Δx)`, the tensile term's scale.
    inv_w_dx: f64,
}

/// A particle's own values in a pair's terms (`i` of `(i, j)`).
#[derive(Clone, Copy)]
struct Own<N> {
    x: N,
    y: N,
    /// `V_i` and `V_i²`.
    volume: N,
    volume2: N,
    vx: N,
    vy: N,
    rho: N,
}

/// The other end of a pair (`j` of `(i, j)`, or a stand-in), as `i`'s terms
/// read it.
#[derive(Clone, Copy)]
struct Other<N> {
    volume: N,
    vx: N,
    vy: N,
    rho: N,
}

/// A pair's kernel: `W_ij` and `∇_i W_ij = r_ij (∂W/∂r)/r` (zero at
/// `r = 0` and beyond the support).
#[derive(Clone, Copy)]
struct Geometry<N> {
    w: N,
    gx: N,
    gy: N,
}

impl<N: Num> Geometry<N> {
    /// The kernel of separation `r_ij = (rx, ry)`.
    #[inline(always)]
    fn new<K: Kernel>(kernel: &K, rx: N, ry: N) -> Self {
        let r = (rx * rx + ry * ry).sqrt();
        let zero = rx.lit(0.0);
        let f = N::select_gt(r, zero, kernel.dw_dr_at(r) / r, zero);
        Self {
            w: kernel.w_at(r),
            gx: rx * f,
            gy: ry * f,
        }
    }

    /// The same pair seen from its other end (`r_ji = −r_ij`: the gradient
    /// negated exactly).
    #[inline(always)]
    fn reversed(self) -> Self {
        Self {
            w: self.w,
            gx: -self.gx,
            gy: -self.gy,
        }
    }
}

/// One neighbour's (or stand-in's) terms in particle `i`'s first `S`
/// [`Sums`]:
/// `V_j W_ij`; `(1 + R (W_ij/W(Δx))ⁿ) V_j ∇W_ij` (`1/W(Δx)` taken once) (`FICKIAN`) or
/// `(V_i² + V_j²) ∇W_ij`; and `V_j (φ_j − φ_i) ∇W_ij` for `φ = v_x, v_y`
/// (`S ≥ 7`) and `ρ` (`S = 9`); the rest zero. The neighbour's terms for
/// `i` are this formula with the two ends exchanged, bit for bit.
#[inline(always)]
fn terms<N: Num, const FICKIAN: bool, const S: usize>(
    inv_w_dx: f64,
    own: &Own<N>,
    g: &Geometry<N>,
    other: &Other<N>,
) -> [N; S] {
    let zero = g.w.lit(0.0);
    let vol = other.volume;
    let (gwx, gwy) = (vol * g.gx, vol * g.gy);
    let law = if FICKIAN {
        let q = g.w * g.w.lit(inv_w_dx);
        let q2 = q * q;
        debug_assert_eq!(TENSILE_EXPONENT, 4);
        let f = g.w.lit(1.0) + g.w.lit(TENSILE_WEIGHT) * (q2 * q2);
        (f * gwx, f * gwy)
    } else {
        let s = own.volume2 + vol * vol;
        (s * g.gx, s * g.gy)
    };
    let (mut a, mut b, mut c, mut d, mut e, mut f) = (zero, zero, zero, zero, zero, zero);
    if S >= 7 {
        let (du, dv) = (other.vx - own.vx, other.vy - own.vy);
        (a, b, c, d) = (du * gwx, du * gwy, dv * gwx, dv * gwy);
    }
    if S >= 9 {
        let dr = other.rho - own.rho;
        (e, f) = (dr * gwx, dr * gwy);
    }
    let all = [vol * g.w, law.0, law.1, a, b, c, d, e, f];
    std::array::from_fn(|k| all[k])
}

impl<K: Kernel> ConcentrationSum<'_, K> {
    /// Particle `i`'s own values, one number each.
    #[inline(always)]
    fn own_one(&self, i: usize) -> Own<f64> {
        self.own_lanes(AnyCpu, i)
    }

    /// Particle `i`'s own values, splat.
    #[inline(always)]
    fn own_lanes<N: Num>(&self, isa: N::Isa, i: usize) -> Own<N> {
        let l = |a| N::splat(isa, a);
        let vi = self.v.get(i).copied().unwrap_or(DVec2::ZERO);
        let vol = self.volume[i];
        Own {
            x: l(self.x[i].x),
            y: l(self.x[i].y),
            volume: l(vol),
            volume2: l(vol * vol),
            vx: l(vi.x),
            vy: l(vi.y),
            rho: l(self.rho[i]),
        }
    }

    /// Block `j` of the particles `ends` (the liquid's own, or a wall's)
    /// seen from `own`: the pairs' kernels, and the far ends as the first
    /// `S` of the [`Sums`] read them (velocities with `S ≥ 7`, densities
    /// with `S = 9`).
    ///
    /// # Safety
    /// Every index of `j` is below the length of `ends`' fields.
    #[inline(always)]
    unsafe fn block_of<L: Lanes, const S: usize>(
        &self,
        isa: L::Isa,
        own: &Own<L>,
        ends: Ends<'_>,
        j: &[usize; 4],
    ) -> (Geometry<L>, Other<L>) {
        let (half, period) = (self.image.half(), self.image.period());
        // SAFETY: the caller checked every index of `j`.
        let ((xj, yj), volume) =
            unsafe { (L::gather2(isa, ends.x, j), L::gather(isa, ends.volume, j)) };
        let rx = min_image(own.x - xj, half.x, period.x);
        let ry = min_image(own.y - yj, half.y, period.y);
        let zero = L::splat(isa, 0.0);
        let mut other = Other {
            volume,
            vx: zero,
            vy: zero,
            rho: zero,
        };
        if S >= 7 {
            // SAFETY: as above (the velocities are of the fields' length
            // when their gradient is gathered).
            (other.vx, other.vy) = unsafe { L::gather2(isa, ends.v, j) };
        }
        if S >= 9 {
            // SAFETY: as above.
            other.rho = unsafe { L::gather(isa, ends.rho, j) };
        }
        (Geometry::new(self.kernel, rx, ry), other)
    }

    /// The liquid's particles as far ends of its pairs.
    #[inline(always)]
    fn liquid(&self) -> Ends<'_> {
        Ends {
            x: self.x,
            volume: self.volume,
            v: self.v,
            rho: self.rho,
        }
    }
}

/// The far ends of a pass's pairs: positions, volumes, velocities (empty
/// unless their gradient is gathered) and densities.
#[derive(Clone, Copy)]
struct Ends<'a> {
    x: &'a [DVec2],
    volume: &'a [f64],
    v: &'a [DVec2],
    rho: &'a [f64],
}

/// The stand-ins' terms in the liquid's sums where they are wall particles
/// in rows ([`WallTerm::stand_in_rows`]), four at a time: the far ends are
/// the wall's particles, which gather no sums of their own.
struct WallRowSum<'s, 'a, K, const FICKIAN: bool, const S: usize> {
    liquid: &'s ConcentrationSum<'a, K>,
    walls: Ends<'s>,
}

impl<K: Kernel, const FICKIAN: bool, const S: usize> RowSumBase
    for WallRowSum<'_, '_, K, FICKIAN, S>
{
    type Acc = Sums<S>;
    #[inline(always)]
    fn len(&self) -> usize {
        self.walls.x.len()
    }
    #[inline(always)]
    fn start(&self, _: usize) -> Sums<S> {
        [0.0; S]
    }
}

impl<L: Lanes, K: Kernel, const FICKIAN: bool, const S: usize> RowSum<L>
    for WallRowSum<'_, '_, K, FICKIAN, S>
{
    type Own = Own<L>;
    #[inline(always)]
    fn own(&self, isa: L::Isa, i: usize) -> Own<L> {
        self.liquid.own_lanes(isa, i)
    }
    #[inline(always)]
    unsafe fn block(
        &self,
        isa: L::Isa,
        own: &Own<L>,
        j: &[usize; 4],
        k: usize,
        acc: Sums<S>,
    ) -> Sums<S> {
        // SAFETY: the caller checked every index of `j`.
        let (g, other) = unsafe { self.liquid.block_of::<L, S>(isa, own, self.walls, j) };
        let t = terms::<L, FICKIAN, S>(self.liquid.inv_w_dx, own, &g, &other);
        let mut out = acc;
        for (o, t) in out.iter_mut().zip(t) {
            *o = t.add_in_order(*o, k);
        }
        out
    }
    /// The fluid particle's terms only: a wall particle has no sums
    /// (`others` is left as it is).
    #[inline(always)]
    unsafe fn block_both(
        &self,
        isa: L::Isa,
        own: &Own<L>,
        j: &[usize; 4],
        k: usize,
        acc: Sums<S>,
        _others: &mut [Sums<S>],
    ) -> Sums<S> {
        // SAFETY: the caller checked every index of `j`.
        unsafe { RowSum::<L>::block(self, isa, own, j, k, acc) }
    }
}

/// [`ConcentrationSum`] as the neighbour sum of one law and the first `S`
/// of the [`Sums`] ([`crate::lanes::RowSum`]).
struct LanedSum<'s, 'a, K, const FICKIAN: bool, const S: usize>(&'s ConcentrationSum<'a, K>);

impl<K: Kernel, const FICKIAN: bool, const S: usize> RowSumBase
    for LanedSum<'_, '_, K, FICKIAN, S>
{
    type Acc = Sums<S>;
    #[inline(always)]
    fn len(&self) -> usize {
        self.0.x.len()
    }
    #[inline(always)]
    fn start(&self, i: usize) -> Sums<S> {
        let mut s = [0.0; S];
        s[0] = self.0.kernel.w0() * self.0.m[i] / self.0.rho[i];
        s
    }
}

impl<L: Lanes, K: Kernel, const FICKIAN: bool, const S: usize> RowSum<L>
    for LanedSum<'_, '_, K, FICKIAN, S>
{
    type Own = Own<L>;
    #[inline(always)]
    fn own(&self, isa: L::Isa, i: usize) -> Own<L> {
        self.0.own_lanes(isa, i)
    }
    #[inline(always)]
    unsafe fn block(
        &self,
        isa: L::Isa,
        own: &Own<L>,
        j: &[usize; 4],
        k: usize,
        acc: Sums<S>,
    ) -> Sums<S> {
        // SAFETY: the caller checked every index of `j`.
        let (g, other) = unsafe { self.0.block_of::<L, S>(isa, own, self.0.liquid(), j) };
        let t = terms::<L, FICKIAN, S>(self.0.inv_w_dx, own, &g, &other);
        let mut out = acc;
        for (o, t) in out.iter_mut().zip(t).take(S) {
            *o = t.add_in_order(*o, k);
        }
        out
    }
    #[inline(always)]
    unsafe fn block_both(
        &self,
        isa: L::Isa,
        own: &Own<L>,
        j: &[usize; 4],
        k: usize,
        acc: Sums<S>,
        others: &mut [Sums<S>],
    ) -> Sums<S> {
        // SAFETY: the caller checked every index of `j`.
        let (g, other) = unsafe { self.0.block_of::<L, S>(isa, own, self.0.liquid(), j) };
        let t = terms::<L, FICKIAN, S>(self.0.inv_w_dx, own, &g, &other);
        // The neighbours' terms for `i`: the ends exchanged.
        let theirs = Own {
            x: own.x,
            y: own.y,
            volume: other.volume,
            volume2: other.volume * other.volume,
            vx: other.vx,
            vy: other.vy,
            rho: other.rho,
        };
        let mine = Other {
            volume: own.volume,
            vx: own.vx,
            vy: own.vy,
            rho: own.rho,
        };
        let back = terms::<L, FICKIAN, S>(self.0.inv_w_dx, &theirs, &g.reversed(), &mine);
        let mut out = acc;
        for c in 0..S {
            out[c] = t[c].add_in_order(out[c], k);
            let b = back[c].to_array();
            each_lane(k, |q| {
                debug_assert!(j[q] < others.len());
                // SAFETY: the caller checked every index of `j` against
                // `others`.
                unsafe { others.get_unchecked_mut(j[q])[c] += b[q] };
            });
        }
        out
    }
}

/// The transport-velocity formulation's momentum correction (Adami, Hu &
/// Adams 2013): each particle's acceleration
/// `(1/m_i) Σ_j (V_i² + V_j²) ½ (A_i + A_j)·∇_i W_ij`, the SPH form of
/// `(1/ρ) ∇·A` with the extra stress `A = ρ v ⊗ u`, `u = ṽ − v` the
/// particle's velocity relative to the flow (its shift over the step).
/// `(A·∇W)_α = ρ v_α (u·∇W)`, with `u[i]` particle `i`'s relative
/// velocity. From fluid neighbours only: a wall's stand-ins move with the
/// wall and carry no such stress. `p.v` must hold the velocities. One
/// pair pass on the lanes, as [`concentration`].
pub fn stress_correction<K: Kernel>(
    kernel: &K,
    list: &NeighborList,
    domain: &Domain,
    p: Volumes<'_>,
    u: &[DVec2],
    out: &mut Vec<DVec2>,
) {
    let Volumes { x, m, rho, v, .. } = p;
    let v = v.expect("the stress correction needs the velocities");
    assert!(
        [m.len(), rho.len(), v.len(), u.len()]
            .iter()
            .all(|&n| n == x.len()),
        "fields of unequal length"
    );
    out.resize(x.len(), DVec2::ZERO);
    // ρ v and V² per particle.
    let a: Vec<DVec2> = rho.iter().zip(v).map(|(&r, &v)| r * v).collect();
    let volume2: Vec<f64> = m
        .iter()
        .zip(rho)
        .map(|(m, rho)| {
            let vol = m / rho;
            vol * vol
        })
        .collect();
    let sum = StressSum {
        kernel,
        image: domain.image(),
        x,
        a: &a,
        u,
        volume2: &volume2,
    };
    par::rows_reduce1(
        out,
        &sum,
        list,
        (),
        |_, _| (),
        |i, s, o| {
            *o = DVec2::new(s[0], s[1]) / m[i];
        },
    );
}

/// The momentum correction's sum ([`stress_correction`]) as a neighbour
/// sum ([`crate::lanes::RowSum`]).
struct StressSum<'a, K> {
    kernel: &'a K,
    image: sph_neighbors::MinImage,
    x: &'a [DVec2],
    /// `ρ v` per particle.
    a: &'a [DVec2],
    /// The relative velocities.
    u: &'a [DVec2],
    /// `V²` per particle.
    volume2: &'a [f64],
}

impl<K: Kernel> RowSumBase for StressSum<'_, K> {
    type Acc = [f64; 2];
    #[inline(always)]
    fn len(&self) -> usize {
        self.x.len()
    }
    #[inline(always)]
    fn start(&self, _: usize) -> [f64; 2] {
        [0.0; 2]
    }
}

impl<K: Kernel> StressSum<'_, K> {
    /// Block `j`'s terms for `i` (`own`: `x_i`, `ρ_i v_i`, `u_i`, `V_i²`):
    /// `(V_i² + V_j²) ½ (ρ_i v_i (u_i·∇W) + ρ_j v_j (u_j·∇W))`, odd in the
    /// pair (the neighbour's terms for `i` are their negation, bit for bit).
    ///
    /// # Safety
    /// Every index of `j` is below the fields' length.
    #[inline(always)]
    unsafe fn pairs<L: Lanes>(&self, isa: L::Isa, own: &[L; 7], j: &[usize; 4]) -> (L, L) {
        let [xi, yi, aix, aiy, uix, uiy, vol2_i] = *own;
        let (half, period) = (self.image.half(), self.image.period());
        // SAFETY: the caller checked every index of `j`.
        let ((xj, yj), (ajx, ajy), (ujx, ujy), vol2_j) = unsafe {
            (
                L::gather2(isa, self.x, j),
                L::gather2(isa, self.a, j),
                L::gather2(isa, self.u, j),
                L::gather(isa, self.volume2, j),
            )
        };
        let rx = min_image(xi - xj, half.x, period.x);
        let ry = min_image(yi - yj, half.y, period.y);
        let g = Geometry::new(self.kernel, rx, ry);
        let di = uix * g.gx + uiy * g.gy;
        let dj = ujx * g.gx + ujy * g.gy;
        let h = L::splat(isa, 0.5);
        let s = vol2_i + vol2_j;
        (
            s * (h * (aix * di + ajx * dj)),
            s * (h * (aiy * di + ajy * dj)),
        )
    }
}

impl<L: Lanes, K: Kernel> RowSum<L> for StressSum<'_, K> {
    type Own = [L; 7];
    #[inline(always)]
    fn own(&self, isa: L::Isa, i: usize) -> [L; 7] {
        let (x, a, u) = (self.x[i], self.a[i], self.u[i]);
        [x.x, x.y, a.x, a.y, u.x, u.y, self.volume2[i]].map(|q| L::splat(isa, q))
    }
    #[inline(always)]
    unsafe fn block(
        &self,
        isa: L::Isa,
        own: &[L; 7],
        j: &[usize; 4],
        k: usize,
        acc: [f64; 2],
    ) -> [f64; 2] {
        // SAFETY: the caller checked every index of `j`.
        let (sx, sy) = unsafe { self.pairs(isa, own, j) };
        [sx.add_in_order(acc[0], k), sy.add_in_order(acc[1], k)]
    }
    #[inline(always)]
    unsafe fn block_both(
        &self,
        isa: L::Isa,
        own: &[L; 7],
        j: &[usize; 4],
        k: usize,
        acc: [f64; 2],
        others: &mut [[f64; 2]],
    ) -> [f64; 2] {
        // SAFETY: the caller checked every index of `j`.
        let (sx, sy) = unsafe { self.pairs(isa, own, j) };
        let (bx, by) = ((-sx).to_array(), (-sy).to_array());
        each_lane(k, |q| {
            debug_assert!(j[q] < others.len());
            // SAFETY: the caller checked every index of `j` against
            // `others`.
            let o = unsafe { others.get_unchecked_mut(j[q]) };
            o[0] += bx[q];
            o[1] += by[q];
        });
        [sx.add_in_order(acc[0], k), sy.add_in_order(acc[1], k)]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::CubicSpline;
    use sph_neighbors::Strategy;

    /// A doubly periodic square lattice of `n × n` sites of spacing `dx`.
    fn lattice(n: usize, dx: f64) -> (Domain, Vec<DVec2>) {
        let domain = Domain::new(DVec2::ZERO, DVec2::splat(n as f64 * dx), [true, true]);
        let x = (0..n * n)
            .map(|k| DVec2::new((k % n) as f64 + 0.5, (k / n) as f64 + 0.5) * dx)
            .collect();
        (domain, x)
    }

    #[test]
    fn a_regular_lattice_has_unit_concentration_and_no_gradient() {
        let dx = 0.1;
        let n = 20;
        let (domain, x) = lattice(n, dx);
        let m = vec![1000.0 * dx * dx; x.len()];
        let rho = vec![1000.0; x.len()];
        let kernel = CubicSpline::new(1.3 * dx);
        // A uniform shear u = γ y, and a density rising along x.
        let gamma = 2.0;
        let v: Vec<DVec2> = x.iter().map(|p| DVec2::new(gamma * p.y, 0.0)).collect();
        let mut list = NeighborList::default();
        Strategy::Grid
            .make()
            .build(&x, kernel.support(), &domain, &mut list)
            .unwrap();
        let mut out = Vec::new();
        let fick = Law::Fickian { coefficient: 30.0 };
        let (pb, dt) = (1.0e4, 1.0e-4);
        let background = Law::Background { pressure: pb };
        let conc = |x: &[DVec2], law: &Law, out: &mut Vec<Concentration>| {
            let p = Volumes {
                x,
                m: &m,
                rho: &rho,
                v: Some(&v),
                density_gradient: true,
            };
            let walls = &crate::walls::NoWall;
            concentration(&kernel, &list, &domain, p, walls, (law, dx), out)
        };
        conc(&x, &fick, &mut out);
        for (k, o) in out.iter().enumerate() {
            assert!((o.c - 1.0).abs() < 0.01, "C = {}", o.c);
            assert!(o.grad.length() * dx < 1e-12, "∇C = {}", o.grad);
            // Away from the periodic seam along y (where the shear's
            // velocity jumps), the gradient of the linear field is `γ ŷ`
            // times the lattice's moment `M = −Σ_j V_j y_ij ∂W_ij/∂y`
            // (1.0105 for the cubic spline at h = 1.3 dx: the difference
            // form is exact for a linear field up to that normalisation).
            let row = k / n;
            if (3..n - 3).contains(&row) {
                let du = o.grad_v[0];
                let moment: f64 = list
                    .neighbors(k)
                    .iter()
                    .map(|&j| {
                        let r = domain.min_image(x[k] - x[j as usize]);
                        -(m[0] / rho[0]) * r.y * kernel.grad(r, r.length()).y
                    })
                    .sum();
                assert!((moment - 1.0).abs() < 0.02, "M = {moment}");
                assert!(
                    (du.y - gamma * moment).abs() < 1e-9 && du.x.abs() < 1e-9,
                    "∇u = {du}"
                );
                assert!(o.grad_v[1].length() < 1e-9 && o.grad_rho.length() < 1e-9);
                // A shift of a tenth of a spacing across the shear takes
                // the velocity of the new place.
                let d = DVec2::new(0.0, 0.1 * dx);
                let (vn, _) = o.carried(d, v[k], rho[k]);
                let exact = gamma * (x[k].y + d.y);
                assert!(
                    (vn.x - exact).abs() < 0.02 * gamma * d.y,
                    "{} vs {exact}",
                    vn.x
                );
            }
        }
        let mut weights = Vec::new();
        conc(&x, &background, &mut weights);
        for o in &weights {
            assert!(o.pair.length() * dx < 1e-12 * dx * dx, "Σ = {}", o.pair);
        }
        // Displace one particle: the gradient at it points back towards
        // the crowd it moved into, so −∇C moves it back.
        let mut y = x.clone();
        let k = 10 * n + 10;
        y[k].x += 0.2 * dx;
        conc(&y, &fick, &mut out);
        assert!(out[k].grad.x > 0.0, "∇C = {}", out[k].grad);
        // The background pressure's shift moves it back too, by the same
        // direction and, with the lattice's uniform volumes, by
        // `(dt²/2)(p_b/ρ) 2 Σ_j V_j ∇W`, which is `∇C` without the tensile
        // term.
        conc(&y, &background, &mut weights);
        let d = background.displacement(&weights[k], DVec2::ZERO, m[k], kernel.h(), dt);
        assert!(d.x < 0.0 && d.y.abs() < 1e-12 * dx, "δr = {d}");
        let plain: DVec2 = list
            .neighbors(k)
            .iter()
            .map(|&j| {
                let r = domain.min_image(y[k] - y[j as usize]);
                (m[0] / rho[0]) * kernel.grad(r, r.length())
            })
            .sum();
        let expect = -(dt * dt * pb / rho[k]) * plain;
        assert!(
            (d - expect).length() < 1e-12 * expect.length(),
            "{d} vs {expect}"
        );
        // The Fickian law does not move a particle at rest.
        assert_eq!(
            fick.displacement(&out[k], DVec2::ZERO, m[k], kernel.h(), dt),
            DVec2::ZERO
        );
    }

    /// The pair-by-pair sums the pass must reproduce: the concentration
    /// and the momentum correction written as plain loops over each
    /// particle's row.
    fn plain_sums(
        kernel: &CubicSpline,
        list: &NeighborList,
        domain: &Domain,
        p: Volumes<'_>,
        (fickian, dx): (bool, f64),
        u: &[DVec2],
    ) -> (Vec<Concentration>, Vec<DVec2>) {
        let Volumes { x, m, rho, v, .. } = p;
        let v = v.expect("velocities");
        let vol: Vec<f64> = m.iter().zip(rho).map(|(m, r)| m / r).collect();
        let inv_w_dx = 1.0 / kernel.w(dx);
        let mut conc = Vec::new();
        let mut stress = Vec::new();
        for i in 0..x.len() {
            let mut o = Concentration {
                c: kernel.w0() * m[i] / rho[i],
                ..Concentration::default()
            };
            let mut s = DVec2::ZERO;
            for &j in list.neighbors(i) {
                let j = j as usize;
                let rij = domain.min_image(x[i] - x[j]);
                let r = rij.length();
                let w = kernel.w(r);
                let grad = kernel.grad(rij, r);
                let gw = vol[j] * grad;
                o.c += vol[j] * w;
                if fickian {
                    let f = 1.0 + TENSILE_WEIGHT * (w * inv_w_dx).powi(TENSILE_EXPONENT);
                    o.grad += f * gw;
                } else {
                    o.pair += (vol[i] * vol[i] + vol[j] * vol[j]) * grad;
                }
                let dv = v[j] - v[i];
                o.grad_v[0] += dv.x * gw;
                o.grad_v[1] += dv.y * gw;
                o.grad_rho += (rho[j] - rho[i]) * gw;
                let half = 0.5 * (rho[i] * v[i] * u[i].dot(grad) + rho[j] * v[j] * u[j].dot(grad));
                s += (vol[i] * vol[i] + vol[j] * vol[j]) * half;
            }
            conc.push(o);
            stress.push(s / m[i]);
        }
        (conc, stress)
    }

    /// The pass over the lanes, by half rows on one thread and by whole
    /// rows on two, gives the plain loop's sums bit for bit (up to the
    /// sign of a zero, which `==` does not tell) on a disordered,
    /// periodic set of unequal masses and densities, under both laws.
    #[cfg(feature = "parallel")]
    #[test]
    fn the_laned_pass_is_the_plain_sum_on_any_thread_count() {
        let dx = 0.1;
        let n = 16;
        let (domain, mut x) = lattice(n, dx);
        let mut seed = 7u64;
        let mut rand = || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        for p in &mut x {
            *p = domain.wrap(*p + 0.3 * dx * DVec2::new(rand(), rand()));
        }
        let m: Vec<f64> = (0..x.len()).map(|_| 10.0 * (1.0 + 0.1 * rand())).collect();
        let rho: Vec<f64> = (0..x.len())
            .map(|_| 1000.0 * (1.0 + 0.02 * rand()))
            .collect();
        let v: Vec<DVec2> = (0..x.len()).map(|_| DVec2::new(rand(), rand())).collect();
        let u: Vec<DVec2> = (0..x.len()).map(|_| DVec2::new(rand(), rand())).collect();
        let kernel = CubicSpline::new(1.3 * dx);
        let mut list = NeighborList::default();
        // A skin: pairs beyond the support must add nothing.
        Strategy::Grid
            .make()
            .build(&x, 1.2 * kernel.support(), &domain, &mut list)
            .unwrap();
        for law in [
            Law::Fickian { coefficient: 1.0 },
            Law::Background { pressure: 1.0 },
        ] {
            let fickian = matches!(law, Law::Fickian { .. });
            let p = Volumes {
                x: &x,
                m: &m,
                rho: &rho,
                v: Some(&v),
                density_gradient: true,
            };
            let (want, want_stress) = plain_sums(&kernel, &list, &domain, p, (fickian, dx), &u);
            for threads in [1, 2] {
                let pool = rayon::ThreadPoolBuilder::new()
                    .num_threads(threads)
                    .build()
                    .unwrap();
                let (mut got, mut stress) = (Vec::new(), Vec::new());
                pool.install(|| {
                    let walls = &crate::walls::NoWall;
                    concentration(&kernel, &list, &domain, p, walls, (&law, dx), &mut got);
                    stress_correction(&kernel, &list, &domain, p, &u, &mut stress);
                });
                assert_eq!(got, want, "{law:?} on {threads} threads");
                assert_eq!(stress, want_stress, "{law:?} on {threads} threads");
                // Without the density's gradient, or without the
                // velocities, the rest is the same and what is left out is
                // not gathered.
                let no_rho = Volumes {
                    density_gradient: false,
                    ..p
                };
                let bare = Volumes { v: None, ..p };
                for (vols, velocity) in [(no_rho, true), (bare, false)] {
                    pool.install(|| {
                        let walls = &crate::walls::NoWall;
                        concentration(&kernel, &list, &domain, vols, walls, (&law, dx), &mut got);
                    });
                    for (g, w) in got.iter().zip(&want) {
                        assert_eq!((g.c, g.grad, g.pair), (w.c, w.grad, w.pair));
                        let grad_v = if velocity { w.grad_v } else { [DVec2::ZERO; 2] };
                        assert_eq!(g.grad_v, grad_v);
                        assert_eq!(g.grad_rho, DVec2::ZERO);
                    }
                }
            }
        }
    }

    #[test]
    fn the_stress_correction_is_the_divergence_of_a_linear_stress() {
        let dx = 0.1;
        let n = 20;
        let (domain, x) = lattice(n, dx);
        let (rho0, vol) = (1000.0, dx * dx);
        let m = vec![rho0 * vol; x.len()];
        let rho = vec![rho0; x.len()];
        let kernel = CubicSpline::new(1.3 * dx);
        let mut list = NeighborList::default();
        Strategy::Grid
            .make()
            .build(&x, kernel.support(), &domain, &mut list)
            .unwrap();
        // A uniform flow `U x̂` and a relative velocity `β y ŷ`: the stress
        // is `A_xy = ρ U β y`, whose divergence is `ρ U β x̂`.
        let (big_u, beta) = (0.5, 3.0);
        let v = vec![DVec2::new(big_u, 0.0); x.len()];
        let u: Vec<DVec2> = x.iter().map(|p| DVec2::new(0.0, beta * p.y)).collect();
        let vols = Volumes {
            x: &x,
            m: &m,
            rho: &rho,
            v: Some(&v),
            density_gradient: true,
        };
        let mut a = Vec::new();
        stress_correction(&kernel, &list, &domain, vols, &u, &mut a);
        for (k, ak) in a.iter().enumerate() {
            let row = k / n;
            if !(3..n - 3).contains(&row) {
                continue;
            }
            // The sum is exact for a linear stress up to the lattice's
            // moment `M = −Σ_j V_j y_ij ∂W_ij/∂y`, as for the gradients
            // above.
            let moment: f64 = list
                .neighbors(k)
                .iter()
                .map(|&j| {
                    let r = domain.min_image(x[k] - x[j as usize]);
                    -vol * r.y * kernel.grad(r, r.length()).y
                })
                .sum();
            let want = big_u * beta * moment;
            assert!(
                (ak.x - want).abs() < 1e-9 * want && ak.y.abs() < 1e-9 * want,
                "{ak} vs ({want}, 0)"
            );
        }
        // A uniform relative velocity has no divergence: no correction.
        let uniform = vec![DVec2::new(0.3, -0.2); x.len()];
        stress_correction(&kernel, &list, &domain, vols, &uniform, &mut a);
        assert!(a.iter().all(|ak| ak.length() < 1e-9 * big_u * 0.3 / dx));
    }
}
