//! The step loop's passes, fused where the physics allows.
//!
//! A kick-drift-kick step (see [`crate::integrate`]) needs, per particle,
//! only its own state between neighbour sums, so it runs as a few passes
//! over the particles instead of a dozen.
//!
//! With summation density (8), the density of a particle needs its
//! neighbours' positions and the force needs their pressures, so there are
//! two neighbour passes:
//!
//! 1. [`begin_step`]: first kick, drift, velocity prediction;
//! 2. [`summation_and_pressure`]: the density (a neighbour sum) and, for
//!    the same particle, the equation of state;
//! 3. [`forces_and_kick`]: the momentum equation (a neighbour sum), any
//!    per-particle force such as wall contact, and the closing kick.
//!
//! With continuity density (10) under [`crate::integrate::Integrator::Verlet`]
//! the same three passes run, pass 2 being [`continuity_and_pressure`]
//! (the density drifted by the midpoint rule, from the half-step velocities
//! and separations).
//! Under [`crate::integrate::Integrator::Heun`] the density is predicted to
//! the end of the step like the velocity (`ρ* = ρ^{n+½} + dt/2 dρ^n/dt`,
//! the counterpart of `v* = v^{n+½} + dt/2 a^n`) and one neighbour pass
//! gives both rates:
//!
//! 1. [`begin_step`]: first kicks of `v` and `ρ`, drift, prediction `v*`;
//! 2. [`predicted_pressure`]: `ρ*` and the equation of state there;
//! 3. [`continuity_forces_and_kick`]: `dρ/dt` (10) and `dv/dt` (13) at
//!    `(x^{n+1}, v*, ρ*)` from one pass over each particle's neighbours,
//!    and the closing kicks of both.
//!
//! The predicted density changes the pressure the force sees by
//! `dt/2 (dρ^{n+1}/dt − dρ^n/dt) = O(dt²)`, so the step stays second order
//! and saves the second pass over every pair (its square root, division,
//! kernel and gathers); the price is acoustic stability margin (see
//! [`crate::integrate::Integrator`]).
//!
//! Each pass writes only particle `i`'s entries and reduces only maxima and
//! logical ands, so results are bit-identical on any thread count. Every
//! pass also reports whether what it wrote is finite.

use crate::density::{ContinuityMidpoint, Summation};
use crate::forces::{Fields, Rates};

use crate::eos::{Eos, EquationOfState};
use crate::particles::Particles;
use crate::viscosity::PairViscosity;
use crate::walls::WallTerm;
use crate::{Kernel, par};
use glam::DVec2;
use sph_neighbors::{Domain, NeighborList};

/// What every pair pass reads besides the fields: the kernel, the viscous
/// pair term (the force passes'), the wall model's term, the neighbour
/// list and the domain.
#[derive(Debug)]
pub struct PairPass<'a, K, V, W> {
    /// Smoothing kernel.
    pub kernel: &'a K,
    /// The viscous pair term of the force passes.
    pub viscosity: &'a V,
    /// The wall model's term (`crate::walls::NoWall` for none).
    pub wall: &'a W,
    /// The neighbour list of the current positions.
    pub list: &'a NeighborList,
    /// Domain and periodic axes.
    pub domain: &'a Domain,
}

impl<K, V, W> Clone for PairPass<'_, K, V, W> {
    fn clone(&self) -> Self {
        *self
    }
}
impl<K, V, W> Copy for PairPass<'_, K, V, W> {}

/// The equation of state's outputs a density pass writes per particle.
#[derive(Debug)]
pub struct PressureOut<'a> {
    /// Sound speed `c_i`.
    pub c: &'a mut [f64],
    /// `1/ρ_i`.
    pub inv_rho: &'a mut [f64],
    /// `P_i = p_i/ρ_i²`.
    pub pr2: &'a mut [f64],
}

/// The density and its rate, as a continuity pass writes them.
#[derive(Debug)]
pub struct DensityOut<'a> {
    /// `dρ_i/dt`.
    pub drho: &'a mut [f64],
    /// `ρ_i`, drifted or kicked by the rate.
    pub rho: &'a mut [f64],
}

/// The accelerations and velocities a force pass writes (the closing
/// kick).
#[derive(Debug)]
pub struct KickOut<'a> {
    /// `a_i`.
    pub a: &'a mut [DVec2],
    /// `v_i`, kicked by `half · a_i`.
    pub v: &'a mut [DVec2],
    /// Where given, each particle's acceleration from the wall model's
    /// term alone (its share of `a_i`), for the walls' loads.
    pub wall: Option<&'a mut [DVec2]>,
}

/// The accelerations besides the pair sums: the body force `g` and a
/// per-particle `extra(i)` (the wall contact).
#[derive(Debug, Clone, Copy)]
pub struct Forcing<E> {
    /// Body force per unit mass.
    pub body_force: DVec2,
    /// Per-particle acceleration.
    pub extra: E,
}

/// Maxima the density pass reports.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct DensityMaxima {
    /// `max c_i`.
    pub c_max: f64,
    /// `max |ρ_i/ρ0 − 1|`.
    pub density_dev: f64,
    /// Whether every density and pressure is finite.
    pub finite: bool,
}

impl DensityMaxima {
    fn merge(a: Self, b: Self) -> Self {
        Self {
            c_max: a.c_max.max(b.c_max),
            density_dev: a.density_dev.max(b.density_dev),
            finite: a.finite && b.finite,
        }
    }
    const START: Self = Self {
        c_max: 0.0,
        density_dev: 0.0,
        finite: true,
    };
}

/// Maxima the force pass reports.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ForceMaxima {
    /// `max |v_i|` after the closing kick.
    pub v_max: f64,
    /// `max |a_i|`.
    pub a_max: f64,
    /// Whether every velocity and acceleration is finite.
    pub finite: bool,
}

impl ForceMaxima {
    fn merge(a: Self, b: Self) -> Self {
        Self {
            v_max: a.v_max.max(b.v_max),
            a_max: a.a_max.max(b.a_max),
            finite: a.finite && b.finite,
        }
    }
    const START: Self = Self {
        v_max: 0.0,
        a_max: 0.0,
        finite: true,
    };
    /// One particle's contribution, with `|v|²` and `|a|²` in place of the
    /// norms: a pass reduces the squares and takes two square roots at the
    /// end ([`Self::norms`]), the same maxima bit for bit (the square root
    /// is correctly rounded and monotone, and `DVec2::length` is the root
    /// of the same dot product).
    #[inline(always)]
    fn of_squares(v: DVec2, a: DVec2, finite: bool) -> Self {
        Self {
            v_max: v.length_squared(),
            a_max: a.length_squared(),
            finite,
        }
    }
    /// The maxima of squares reduced from [`Self::of_squares`] as norms.
    fn norms(self) -> Self {
        Self {
            v_max: self.v_max.sqrt(),
            a_max: self.a_max.sqrt(),
            ..self
        }
    }
}

/// How far the particles have moved since the last neighbour-list build
/// (minimum-image displacements `d_i = x_i − x_ref,i`), as the Verlet-list
/// rebuild test needs it.
///
/// A pair absent from a list built with radius `R + s` was at least
/// `R + s` apart; it can have come within the support `R` only if
/// `|d_i − c| + |d_j − c| > s` for **every** common shift `c` (the list
/// stores indices, not separations, so a common translation changes
/// nothing). The test therefore takes the better of `c = 0` (the largest
/// displacement, [`Self::max2`]) and `c` = the centre of the displacements'
/// bounding box (half its diagonal, [`Self::spread2`]): a channel flow that
/// carries every particle downstream rebuilds as seldom as its shear, not
/// its speed, demands.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Displacement {
    /// `max_i |d_i|²`.
    pub max2: f64,
    /// Componentwise minimum of the `d_i`.
    pub lo: DVec2,
    /// Componentwise maximum of the `d_i`.
    pub hi: DVec2,
}

impl Displacement {
    /// No displacement seen yet (the identity of [`Self::merge`]).
    pub const NONE: Self = Self {
        max2: 0.0,
        lo: DVec2::splat(f64::INFINITY),
        hi: DVec2::splat(f64::NEG_INFINITY),
    };

    /// One displacement.
    #[inline]
    pub fn of(d: DVec2) -> Self {
        Self {
            max2: d.length_squared(),
            lo: d,
            hi: d,
        }
    }

    /// Both sets of displacements together (exact: only maxima and minima).
    #[inline]
    pub fn merge(a: Self, b: Self) -> Self {
        Self {
            max2: a.max2.max(b.max2),
            lo: a.lo.min(b.lo),
            hi: a.hi.max(b.hi),
        }
    }

    /// `(|hi − lo| / 2)²`: the largest `|d_i − c|²` can be with `c` the
    /// box's centre (0 when nothing moved or nothing was seen).
    pub fn spread2(&self) -> f64 {
        if self.lo.x > self.hi.x {
            return 0.0;
        }
        (0.5 * (self.hi - self.lo)).length_squared()
    }

    /// The better of the two bounds on `|d_i − c|`: how far any particle
    /// may have moved towards any other, at most, is twice this.
    pub fn bound(&self) -> f64 {
        self.max2.min(self.spread2()).sqrt()
    }

    /// Whether a list built with a skin `skin` may miss a pair now: the
    /// particles can have closed a gap of `skin` under both common shifts.
    pub fn exceeds_half(&self, skin: f64) -> bool {
        self.bound() >= 0.5 * skin
    }
}

/// Pass 1 of a step of size `dt` on the particles `p`: `v += dt/2 a`,
/// (`ρ += dt/2 dρ/dt` when `kick_density`: continuity density under
/// [`crate::integrate::Integrator::Heun`]; Verlet drifts the density in
/// [`continuity_and_pressure`] instead), `x = wrap(x + dt v)`,
/// `v_eval = v + dt/2 a`. Returns the minimum-image displacements from
/// `x_ref` (the positions at the last neighbour-list build,
/// [`Displacement`]), the farthest any particle lies outside the domain
/// along an open axis (0 when none does), and whether every position is
/// finite.
pub fn begin_step(
    p: &mut Particles,
    x_ref: &[DVec2],
    kick_density: bool,
    dt: f64,
    domain: &Domain,
) -> (Displacement, f64, bool) {
    let half = 0.5 * dt;
    let Particles {
        x,
        v,
        v_eval,
        rho,
        a,
        drho,
        ..
    } = p;
    let (a, drho) = (&*a, &*drho);
    par::zip4_reduce(
        x,
        v,
        v_eval,
        rho,
        (Displacement::NONE, 0.0f64, true),
        |p, q| (Displacement::merge(p.0, q.0), p.1.max(q.1), p.2 && q.2),
        |i, x, v, ve, r| {
            let ai = a[i];
            *v += half * ai;
            if kick_density {
                *r += half * drho[i];
            }
            *x = domain.wrap(*x + dt * *v);
            *ve = *v + half * ai;
            let d = domain.min_image(*x - x_ref[i]);
            let mut out: f64 = 0.0;
            for axis in 0..2 {
                if !domain.periodic[axis] {
                    out = out
                        .max(domain.min[axis] - x[axis])
                        .max(x[axis] - domain.max[axis]);
                }
            }
            (Displacement::of(d), out, x.is_finite())
        },
    )
}

/// The equation of state for one particle of density `rho`: its sound
/// speed, `1/ρ` and `p/ρ²`, and its contribution to the maxima.
#[inline(always)]
fn pressure_state<E: EquationOfState>(
    eos: &E,
    inv_rho0: f64,
    rho: f64,
    c: &mut f64,
    inv_rho: &mut f64,
    pr2: &mut f64,
) -> DensityMaxima {
    let (pp, cc) = eos.state(rho);
    *c = cc;
    *inv_rho = 1.0 / rho;
    *pr2 = pp * *inv_rho * *inv_rho;
    DensityMaxima {
        c_max: cc,
        density_dev: (rho * inv_rho0 - 1.0).abs(),
        finite: pp.is_finite() && cc.is_finite(),
    }
}

/// Pass 2, continuity mode under [`crate::integrate::Integrator::Heun`]:
/// the predicted density
/// `ρ*_i = ρ_i + half · dρ_i/dt` (after the first half-kick, so `ρ*` is
/// `ρ^{n+½}` kicked on by the last rate) and the equation of state at `ρ*`: `c_i`,
/// `1/ρ*_i` and `P_i = p_i/ρ*_i²` for [`continuity_forces_and_kick`]. The
/// maxima are those of `ρ*` (the step after uses `c_max`).
pub fn predicted_pressure(
    rho: &[f64],
    drho: &[f64],
    eos: &Eos,
    half: f64,
    rho_eval: &mut [f64],
    out: PressureOut<'_>,
) -> DensityMaxima {
    let PressureOut { c, inv_rho, pr2 } = out;
    // One match, then the pass monomorphised for the equation inside.
    crate::eos::with_eos!(eos, eos => {
        let inv_rho0 = 1.0 / eos.rho0();
        par::zip4_reduce(
            rho_eval,
            c,
            inv_rho,
            pr2,
            DensityMaxima::START,
            DensityMaxima::merge,
            |i, re, ci, ir, pri| {
                *re = rho[i] + half * drho[i];
                pressure_state(eos, inv_rho0, *re, ci, ir, pri)
            },
        )
    })
}

/// Pass 3, continuity mode under [`crate::integrate::Integrator::Heun`]:
/// for each particle, one pass over its
/// neighbours ([`crate::forces::particle_rates`]) gives
/// `dρ_i/dt = Σ_j m_j (v_i − v_j)·∇_i W_ij` (10) and
/// `a_i = − Σ_j m_j (p_i/ρ_i² + p_j/ρ_j²) ∇_i W_ij + Σ_j visc_ij + g` (13)
/// at `f` (positions at the end of the step, `f.v = v*`, `f.rho = ρ*` and
/// the pressure fields of [`predicted_pressure`]), plus the wall model's
/// shares of both and the per-particle `extra(i)` (wall contact); then
/// the closing kicks `ρ_i += half · dρ_i/dt`, `v_i += half · a_i`.
///
/// Returns the force maxima and the largest `|ρ_i/ρ0 − 1|` after the kick.
pub fn continuity_forces_and_kick<K, V, W, E>(
    pass: PairPass<'_, K, V, W>,
    f: Fields<'_>,
    forcing: Forcing<E>,
    rho0: f64,
    half: f64,
    density: DensityOut<'_>,
    kick: KickOut<'_>,
) -> (ForceMaxima, f64)
where
    K: Kernel,
    V: PairViscosity,
    W: WallTerm,
    E: Fn(usize) -> DVec2 + Sync + Send,
{
    let PairPass {
        kernel,
        viscosity,
        wall,
        list,
        domain,
    } = pass;
    let Forcing { body_force, extra } = forcing;
    let (
        DensityOut { drho, rho },
        KickOut {
            a,
            v,
            wall: wall_out,
        },
    ) = (density, kick);
    let inv_rho0 = 1.0 / rho0;
    let sum = Rates::<K, V, true>::new(kernel, viscosity, domain.image(), &f);
    type Max = (ForceMaxima, f64);
    let merge = |p: Max, q: Max| (ForceMaxima::merge(p.0, q.0), p.1.max(q.1));
    let row = |i: usize,
               (s, ax, ay): (f64, f64, f64),
               dr: &mut f64,
               r: &mut f64,
               ai: &mut DVec2,
               vi: &mut DVec2,
               wi: Option<&mut DVec2>| {
        let acc = DVec2::new(ax, ay);
        let s = wall.continuity_rate(i, s, f.v, *r);
        let aw = wall.accel(i, &f, None);
        let total = acc + body_force + extra(i) + aw;
        if let Some(wi) = wi {
            *wi = aw;
        }
        *dr = s;
        *r += half * s;
        *ai = total;
        *vi += half * total;
        (
            ForceMaxima::of_squares(
                *vi,
                total,
                total.is_finite() && vi.is_finite() && r.is_finite(),
            ),
            (*r * inv_rho0 - 1.0).abs(),
        )
    };
    let start = (ForceMaxima::START, 0.0f64);
    let (m, dev) = match wall_out {
        None => par::rows_reduce4(
            drho,
            rho,
            a,
            v,
            &sum,
            list,
            start,
            merge,
            |i, x, dr, r, ai, vi| row(i, x, dr, r, ai, vi, None),
        ),
        Some(aw) => par::rows_reduce5(
            drho,
            rho,
            a,
            v,
            aw,
            &sum,
            list,
            start,
            merge,
            |i, x, dr, r, ai, vi, wi| row(i, x, dr, r, ai, vi, Some(wi)),
        ),
    };
    (m.norms(), dev)
}

/// Pass 2, continuity mode under [`crate::integrate::Integrator::Verlet`]:
/// `dρ_i/dt = Σ_j m_j (v_i − v_j)·∇_i W_ij` (10) at the half step
/// ([`crate::density::continuity_midpoint_at`]: velocities
/// `v_half = v^{n+½}`, separations `x^{n+1} − half v^{n+½}`), plus the wall
/// model's share `wall` at `v_half`, the density drift by the midpoint rule
/// `ρ_i += 2 half · dρ_i/dt` (the density drifts with the positions, from
/// the same velocities), then the equation of state: `c_i`, `1/ρ_i` and
/// `P_i = p_i/ρ_i²` for the force pass, which needs every neighbour's new
/// density first.
pub fn continuity_and_pressure<K: Kernel, V, W: WallTerm>(
    pass: PairPass<'_, K, V, W>,
    (x, v_half, m): (&[DVec2], &[DVec2], &[f64]),
    eos: &Eos,
    half: f64,
    density: DensityOut<'_>,
    out: PressureOut<'_>,
) -> DensityMaxima {
    let PairPass {
        kernel,
        wall,
        list,
        domain,
        ..
    } = pass;
    let (DensityOut { drho, rho }, PressureOut { c, inv_rho, pr2 }) = (density, out);
    // One match, then the pass monomorphised for the equation inside.
    crate::eos::with_eos!(eos, eos => {
        let inv_rho0 = 1.0 / eos.rho0();
        let sum = ContinuityMidpoint::new(kernel, domain.image(), x, v_half, m, half);
        par::rows_reduce5(
            drho,
            rho,
            c,
            inv_rho,
            pr2,
            &sum,
            list,
            DensityMaxima::START,
            DensityMaxima::merge,
            |i, s, dr, r, ci, ir, pri| {
                let s = wall.continuity_rate(i, s, v_half, *r);
                *dr = s;
                *r += 2.0 * half * s;
                pressure_state(eos, inv_rho0, *r, ci, ir, pri)
            },
        )
    })
}

/// Pass 2, summation mode: `ρ_i = Σ_j m_j W_ij` (8) at positions `x` and
/// masses `m`, plus the wall model's share, into `rho`, then the equation
/// of state: `c_i`, `1/ρ_i` and `P_i = p_i/ρ_i²` for the force pass.
pub fn summation_and_pressure<K: Kernel, V, W: WallTerm>(
    pass: PairPass<'_, K, V, W>,
    (x, m): (&[DVec2], &[f64]),
    eos: &Eos,
    rho: &mut [f64],
    out: PressureOut<'_>,
) -> DensityMaxima {
    let PairPass {
        kernel,
        wall,
        list,
        domain,
        ..
    } = pass;
    let PressureOut { c, inv_rho, pr2 } = out;
    // One match, then the pass monomorphised for the equation inside.
    crate::eos::with_eos!(eos, eos => {
        let inv_rho0 = 1.0 / eos.rho0();
        let sum = Summation::new(kernel, domain.image(), x, m);
        par::rows_reduce4(
            rho,
            c,
            inv_rho,
            pr2,
            &sum,
            list,
            DensityMaxima::START,
            DensityMaxima::merge,
            |i, s, r, ci, ir, pri| {
                let s = wall.summation(i, s);
                *r = s;
                pressure_state(eos, inv_rho0, s, ci, ir, pri)
            },
        )
    })
}

/// Pass 3: `a_i = − Σ_j m_j (p_i/ρ_i² + p_j/ρ_j²) ∇_i W_ij + Σ_j visc_ij + g
/// + (extra(i) + wall_i)` (13), with `wall_i` the wall model's share,
/// then the closing kick `v_i += half · a_i`.
///
/// `f.v` must be the predicted velocities (not `v`, which this pass
/// writes). `extra(i)` is a per-particle acceleration (wall contact).
pub fn forces_and_kick<K, V, W, E>(
    pass: PairPass<'_, K, V, W>,
    f: Fields<'_>,
    forcing: Forcing<E>,
    half: f64,
    kick: KickOut<'_>,
) -> ForceMaxima
where
    K: Kernel,
    V: PairViscosity,
    W: WallTerm,
    E: Fn(usize) -> DVec2 + Sync + Send,
{
    let PairPass {
        kernel,
        viscosity,
        wall,
        list,
        domain,
    } = pass;
    let Forcing { body_force, extra } = forcing;
    let KickOut {
        a,
        v,
        wall: wall_out,
    } = kick;
    let sum = Rates::<K, V, false>::new(kernel, viscosity, domain.image(), &f);
    let row = |i: usize,
               (_, ax, ay): (f64, f64, f64),
               ai: &mut DVec2,
               vi: &mut DVec2,
               wi: Option<&mut DVec2>| {
        let acc = DVec2::new(ax, ay);
        let aw = wall.accel(i, &f, None);
        let total = acc + body_force + (extra(i) + aw);
        if let Some(wi) = wi {
            *wi = aw;
        }
        *ai = total;
        *vi += half * total;
        ForceMaxima::of_squares(*vi, total, total.is_finite() && vi.is_finite())
    };
    let (start, merge) = (ForceMaxima::START, ForceMaxima::merge);
    match wall_out {
        None => par::rows_reduce2(a, v, &sum, list, start, merge, |i, x, ai, vi| {
            row(i, x, ai, vi, None)
        }),
        Some(aw) => par::rows_reduce3(a, v, aw, &sum, list, start, merge, |i, x, ai, vi, wi| {
            row(i, x, ai, vi, Some(wi))
        }),
    }
    .norms()
}

#[cfg(test)]
mod tests {
    use super::Displacement;
    use glam::DVec2;
    use sph_neighbors::{Domain, NeighborList, NeighborSearch, UniformGrid};

    #[test]
    fn a_common_translation_has_no_spread() {
        let d = [DVec2::new(0.3, -0.1); 5]
            .into_iter()
            .map(Displacement::of)
            .fold(Displacement::NONE, Displacement::merge);
        assert_eq!(d.spread2(), 0.0);
        assert!((d.max2 - 0.1).abs() < 1e-15);
        assert!(!d.exceeds_half(0.01));
        assert_eq!(Displacement::NONE.spread2(), 0.0);
    }

    #[test]
    fn a_list_not_stale_by_either_bound_holds_every_pair() {
        // Random lattice, a list with a skin, then displacements made of a
        // large common drift plus a shear and noise kept (by scaling) just
        // inside the test: every pair now within the support must be in
        // the old list.
        let domain = Domain::new(DVec2::ZERO, DVec2::new(1.0, 0.5), [true, false]);
        let mut s = 11u64;
        let mut rnd = || {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (s >> 11) as f64 / (1u64 << 53) as f64
        };
        let (nx, ny) = (60, 30);
        let dx = 1.0 / nx as f64;
        let mut x = Vec::new();
        for j in 0..ny {
            for i in 0..nx {
                x.push(DVec2::new(
                    (i as f64 + 0.5 + 0.3 * (rnd() - 0.5)) * dx,
                    (j as f64 + 0.5 + 0.3 * (rnd() - 0.5)) * dx,
                ));
            }
        }
        let (r, skin) = (2.6 * dx, 0.1 * 2.6 * dx);
        let mut old = NeighborList::default();
        let mut grid = UniformGrid::default();
        grid.build(&x, r + skin, &domain, &mut old).unwrap();
        for trial in 0..20 {
            let drift = DVec2::new(5.0 * skin * rnd(), 0.0);
            let raw: Vec<DVec2> = x
                .iter()
                .map(|p| {
                    let shear = DVec2::new(p.y * skin, 0.0);
                    let noise = DVec2::new(rnd() - 0.5, rnd() - 0.5) * skin;
                    shear + noise
                })
                .collect();
            let box_of = |k: f64| {
                raw.iter()
                    .map(|d| Displacement::of(drift + k * *d))
                    .fold(Displacement::NONE, Displacement::merge)
            };
            // The largest scaling of the shear and noise the test accepts.
            let (mut lo, mut hi) = (0.0, 4.0);
            for _ in 0..60 {
                let m = 0.5 * (lo + hi);
                if box_of(m).exceeds_half(skin) {
                    hi = m;
                } else {
                    lo = m;
                }
            }
            assert!(!box_of(lo).exceeds_half(skin));
            assert!(
                box_of(lo).max2 >= 0.25 * skin * skin,
                "drift alone trips the plain bound"
            );
            let moved: Vec<DVec2> = x
                .iter()
                .zip(&raw)
                .map(|(p, d)| domain.wrap(*p + drift + lo * *d))
                .collect();
            let mut now = NeighborList::default();
            grid.build(&moved, r, &domain, &mut now).unwrap();
            for i in 0..x.len() {
                for j in now.neighbors(i) {
                    assert!(
                        old.neighbors(i).binary_search(j).is_ok(),
                        "trial {trial}: pair ({i}, {j}) missing from the old list"
                    );
                }
            }
        }
    }
}

#[cfg(test)]
mod row_pair_tests {
    use crate::density::{ContinuityMidpoint, Summation};
    use crate::forces::{Fields, Rates};
    use crate::lanes::{
        AnyCpu, AnyLanes, Portable, half_of, half_row, row_sum, row_sums2, sum_of, sums2_of,
    };
    use crate::{Artificial, CubicSpline, Kernel, Laminar, NoViscosity};
    use glam::DVec2;
    use sph_neighbors::{Domain, NeighborList, NeighborSearch, UniformGrid};

    /// Every pair of particles `(i, k)`, also far apart and in either
    /// order, summed two at a time gives each one's sum alone, bit for
    /// bit: on the portable lanes, and dispatched (AVX2 where there is).
    fn check<S: AnyLanes>(sum: &S, list: &NeighborList, n: usize, what: &str)
    where
        S::Acc: PartialEq + std::fmt::Debug,
    {
        for i in 0..n {
            for k in [(i + 1) % n, (i + 7) % n, (i + n / 2) % n, i] {
                let (a, b) = sums2_of(sum, list, i, k);
                assert_eq!(a, sum_of(sum, list, i), "{what} {i} with {k}");
                assert_eq!(b, sum_of(sum, list, k), "{what} {k} with {i}");
                let (a, b) = row_sums2::<Portable, S>(AnyCpu, sum, list, i, k);
                assert_eq!(
                    a,
                    row_sum::<Portable, S>(AnyCpu, sum, list, i),
                    "{what} portable {i}"
                );
                assert_eq!(
                    b,
                    row_sum::<Portable, S>(AnyCpu, sum, list, k),
                    "{what} portable {k}"
                );
            }
        }
    }

    /// Taken by half rows, particle after particle, every particle gets
    /// its row's sum bit for bit: on the portable lanes, and dispatched.
    fn check_half<S: AnyLanes>(sum: &S, list: &NeighborList, n: usize, what: &str)
    where
        S::Acc: PartialEq + std::fmt::Debug,
    {
        let mut pairs = 0;
        for dispatched in [false, true] {
            let mut others: Vec<S::Acc> = (0..n).map(|i| sum.start(i)).collect();
            for i in 0..n {
                let (got, want) = if dispatched {
                    (half_of(sum, list, i, &mut others), sum_of(sum, list, i))
                } else {
                    (
                        half_row::<Portable, S>(AnyCpu, sum, list, i, &mut others),
                        row_sum::<Portable, S>(AnyCpu, sum, list, i),
                    )
                };
                assert_eq!(got, want, "{what} {i} (dispatched: {dispatched})");
                pairs += list.neighbors(i).len();
            }
        }
        assert!(pairs > 10 * n, "{what}: too few pairs ({pairs})");
    }

    /// A jittered lattice with a free surface and one periodic axis: row
    /// lengths from a handful (corners) to the full support plus skin.
    fn lattice() -> (Domain, Vec<DVec2>, f64) {
        let domain = Domain::new(DVec2::ZERO, DVec2::new(1.0, 0.6), [true, false]);
        let (nx, ny) = (24, 14);
        let dx = 1.0 / nx as f64;
        let mut x = Vec::new();
        for j in 0..ny {
            for i in 0..nx {
                let w = (i * 7 + j * 13) as f64;
                x.push(DVec2::new(
                    (i as f64 + 0.5 + 0.3 * w.sin()) * dx,
                    (j as f64 + 0.5 + 0.3 * (1.7 * w).cos()) * dx,
                ));
            }
        }
        (domain, x, dx)
    }

    /// Runs `$check` on every neighbour sum, with every viscosity, over
    /// [`lattice`] with unequal densities, pressures and sound speeds, and
    /// unequal or equal masses.
    macro_rules! for_every_sum {
        ($check:ident) => {{
            let (domain, x, dx) = lattice();
            let n = x.len();
            let v: Vec<DVec2> = x.iter().map(|p| DVec2::new(p.y.sin(), 0.3 * p.x)).collect();
            // Unequal masses, then one mass for all (the sums' shortcut).
            for m in [
                (0..n)
                    .map(|k| dx * dx * (1000.0 + k as f64))
                    .collect::<Vec<f64>>(),
                vec![dx * dx * 1000.0; n],
            ] {
                let rho: Vec<f64> = (0..n).map(|k| 1000.0 + (k % 5) as f64).collect();
                let inv_rho: Vec<f64> = rho.iter().map(|r| 1.0 / r).collect();
                let pr2: Vec<f64> = (0..n).map(|k| (k % 3) as f64 * 1e-3).collect();
                let c: Vec<f64> = (0..n).map(|k| 20.0 + (k % 7) as f64 * 0.1).collect();
                let kernel = CubicSpline::new(1.3 * dx);
                let mut list = NeighborList::default();
                UniformGrid::default()
                    .build(&x, 1.1 * kernel.support(), &domain, &mut list)
                    .unwrap();
                let lens: Vec<usize> = (0..n).map(|i| list.neighbors(i).len()).collect();
                assert!(
                    lens.iter().min() < lens.iter().max(),
                    "rows of one length only"
                );
                let image = domain.image();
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
                $check(
                    &Summation::new(&kernel, image, &x, &m),
                    &list,
                    n,
                    "summation",
                );
                $check(
                    &ContinuityMidpoint::new(&kernel, image, &x, &v, &m, 1e-3),
                    &list,
                    n,
                    "continuity",
                );
                let av = Artificial {
                    alpha: 0.1,
                    beta: 0.2,
                };
                let lam = Laminar::new(1e-3);
                $check(
                    &Rates::<_, _, true>::new(&kernel, &av, image, &f),
                    &list,
                    n,
                    "rates",
                );
                $check(
                    &Rates::<_, _, false>::new(&kernel, &lam, image, &f),
                    &list,
                    n,
                    "forces",
                );
                $check(
                    &Rates::<_, _, true>::new(&kernel, &(lam, av), image, &f),
                    &list,
                    n,
                    "rates, both viscosities",
                );
                $check(
                    &Rates::<_, _, false>::new(&kernel, &NoViscosity, image, &f),
                    &list,
                    n,
                    "forces, inviscid",
                );
            }
        }};
    }

    #[test]
    fn two_rows_side_by_side_give_each_row_its_own_sum() {
        for_every_sum!(check);
    }

    #[test]
    fn half_rows_give_every_particle_its_row_sum() {
        for_every_sum!(check_half);
    }
}
