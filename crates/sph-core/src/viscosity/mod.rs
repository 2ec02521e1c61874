//! Viscous pair terms for the momentum equation, each in a file named
//! after its method and paper: [`Artificial`] (Monaghan 1992, the paper's
//! eq. 14) and [`Laminar`] (Morris, Fox & Zhu 1997).
//!
//! A [`PairViscosity`] adds, for one neighbour `j`, its contribution to
//! `dv_i/dt`. Every term here is antisymmetric under `i ↔ j` (for equal
//! pair data), so it conserves total linear momentum; the artificial term
//! acts along `r_ij` and also conserves angular momentum.

mod artificial_monaghan1992;
mod laminar_morris1997;

pub use artificial_monaghan1992::{
    Artificial, alpha_for_nu, artificial_effective_nu, artificial_lattice_constant,
};
pub use laminar_morris1997::{
    Laminar, held_tensor_factor, laminar_lattice_sum, morris_coefficient, tensor_factor,
};

use crate::Kernel;
use crate::lanes::{Lanes, Num};
use crate::particles::Fields;
use glam::DVec2;
use serde::{Deserialize, Serialize};

/// Everything a pair term may need about the pair `(i, j)`, for one pair
/// (`N = f64`: a wall model's stand-in) or four (`N` four lanes: a block
/// of the fluid's pair loops, see [`crate::lanes`]). Neighbour `j`'s own
/// fields are read through `J` ([`Neighbour`]), only by the terms that use
/// them.
#[derive(Debug, Clone, Copy)]
pub struct Pair<N, J> {
    /// `r_ij = x_i − x_j` (minimum image), `x` component.
    pub rx: N,
    /// `r_ij`, `y` component.
    pub ry: N,
    /// `|r_ij|²`.
    pub r2: N,
    /// `v_ij = v_i − v_j`, `x` component.
    pub vx: N,
    /// `v_ij`, `y` component.
    pub vy: N,
    /// `F_ij = (∂W/∂r)/r`, so that `∇_i W_ij = F_ij r_ij`.
    pub f: N,
    /// `1 / (|r_ij|² + 0.01 h²)`.
    pub inv_r2e: N,
    /// `m_j`.
    pub m_j: N,
    /// `ρ_i`.
    pub rho_i: f64,
    /// `1/ρ_i`.
    pub inv_rho_i: f64,
    /// `c_i`.
    pub c_i: f64,
    /// Smoothing length `h`.
    pub h: f64,
    /// Particle `i`'s normalisation tensor `B_i` of the laminar operator
    /// (`xx`, `xy`, `yy`; [`crate::laminar_tensors::LaminarTensors`]), zero where the lattice
    /// constant normalises it.
    pub lap_i: [f64; 3],
    /// Neighbour `j`'s own fields.
    pub j: J,
}

/// Neighbour `j`'s own fields as a pair term reads them: held (a wall
/// model's stand-in, [`Values`]) or gathered on demand (a block of fluid
/// neighbours).
pub trait Neighbour<N> {
    /// `ρ_j`.
    fn rho(&self) -> N;
    /// `1/ρ_j`.
    fn inv_rho(&self) -> N;
    /// `c_j`.
    fn c(&self) -> N;
    /// `B_j`, the laminar operator's normalisation tensor (`xx`, `xy`,
    /// `yy`), read only by a term normalised particle by particle.
    fn lap(&self) -> [N; 3];
}

/// A neighbour's fields, held.
#[derive(Debug, Clone, Copy)]
pub struct Values<N> {
    /// `ρ_j`.
    pub rho: N,
    /// `1/ρ_j`.
    pub inv_rho: N,
    /// `c_j`.
    pub c: N,
    /// `B_j` (a wall's stand-in takes the particle's own `B_i`).
    pub lap: [N; 3],
}

impl<N: Copy> Neighbour<N> for Values<N> {
    #[inline(always)]
    fn rho(&self) -> N {
        self.rho
    }
    #[inline(always)]
    fn inv_rho(&self) -> N {
        self.inv_rho
    }
    #[inline(always)]
    fn c(&self) -> N {
        self.c
    }
    #[inline(always)]
    fn lap(&self) -> [N; 3] {
        self.lap
    }
}

/// A block of four fluid neighbours' fields, gathered when read.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Gathered<'a, L: Lanes> {
    pub(crate) isa: L::Isa,
    /// The four neighbours, each checked to be below the fields' length.
    pub(crate) j: &'a [usize; 4],
    /// The fields the neighbours' values come from, all of one length.
    pub(crate) fields: &'a Fields<'a>,
}

impl<L: Lanes> Neighbour<L> for Gathered<'_, L> {
    #[inline(always)]
    fn rho(&self) -> L {
        // SAFETY: the pair loops build a Gathered only from a checked
        // block of indices into fields of one length.
        unsafe { L::gather(self.isa, self.fields.rho, self.j) }
    }
    #[inline(always)]
    fn inv_rho(&self) -> L {
        // SAFETY: as for `rho`.
        unsafe { L::gather(self.isa, self.fields.inv_rho, self.j) }
    }
    #[inline(always)]
    fn c(&self) -> L {
        // SAFETY: as for `rho`.
        unsafe { L::gather(self.isa, self.fields.c, self.j) }
    }
    #[inline(always)]
    fn lap(&self) -> [L; 3] {
        // SAFETY: as for `rho`; a term that reads `B` runs only on fields
        // whose tensors are of the fields' length (checked where the sums
        // are built, `forces::Rates::new`).
        self.fields
            .lap
            .map(|b| unsafe { L::gather(self.isa, b, self.j) })
    }
}

/// A viscous contribution of neighbour `j` to `dv_i/dt`.
pub trait PairViscosity: Copy + Send + Sync + std::fmt::Debug {
    /// Whether the term acts at all (a wall model adds its own shear only
    /// where the fluid's pair term carries one).
    const ACTS: bool = true;

    /// Whether the term reads the particles' normalisation tensors `B`
    /// ([`crate::laminar_tensors::LaminarTensors`], [`Neighbour::lap`]).
    fn reads_tensors(&self) -> bool {
        false
    }

    /// The contribution (m/s²), `(x, y)` components, for one pair or four:
    /// one formula, so a wall model's stand-in and a fluid neighbour in the
    /// same place get the same numbers.
    fn accel<N: Num, J: Neighbour<N>>(&self, pair: &Pair<N, J>) -> (N, N);
}

/// No viscosity (inviscid Euler equations).
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct NoViscosity;

impl PairViscosity for NoViscosity {
    const ACTS: bool = false;

    #[inline(always)]
    fn accel<N: Num, J: Neighbour<N>>(&self, p: &Pair<N, J>) -> (N, N) {
        (p.rx.lit(0.0), p.rx.lit(0.0))
    }
}

/// The lattice points `(a dx, b dy)`, `(a, b) ≠ 0`, inside `kernel`'s
/// support, each passed to `f`; returns the sum of what `f` returns, in a
/// fixed order.
pub(crate) fn lattice_sum<K: Kernel>(
    kernel: &K,
    spacing: DVec2,
    f: impl Fn(DVec2, f64) -> f64,
) -> f64 {
    let s = kernel.support();
    let (na, nb) = ((s / spacing.x) as i64 + 1, (s / spacing.y) as i64 + 1);
    let mut sum = 0.0;
    for a in -na..=na {
        for b in -nb..=nb {
            let r = DVec2::new(a as f64 * spacing.x, b as f64 * spacing.y);
            let len = r.length();
            if (a, b) != (0, 0) && len < s {
                sum += f(r, len);
            }
        }
    }
    sum
}

/// Two terms together (for example laminar viscosity plus a little
/// artificial viscosity for stability).
impl<A: PairViscosity, B: PairViscosity> PairViscosity for (A, B) {
    #[inline(always)]
    fn accel<N: Num, J: Neighbour<N>>(&self, p: &Pair<N, J>) -> (N, N) {
        let (a, b) = (self.0.accel(p), self.1.accel(p));
        (a.0 + b.0, a.1 + b.1)
    }
    fn reads_tensors(&self) -> bool {
        self.0.reads_tensors() || self.1.reads_tensors()
    }
}
