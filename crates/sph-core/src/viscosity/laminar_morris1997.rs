//! The laminar viscosity of Morris, Fox & Zhu (1997), normalised on the
//! particle lattice.

use super::{Neighbour, Pair, PairViscosity, lattice_sum};
use crate::Kernel;
use crate::lanes::Num;
use glam::DVec2;
use serde::{Deserialize, Serialize};

/// Laminar viscosity of Morris, Fox & Zhu (1997), with kinematic viscosity
/// `ν` (dynamic `μ = ρ ν`), normalised on the particle lattice:
/// `Σ_j m_j (μ_i + μ_j) F_ij v_ij / (ρ_i ρ_j K)`, `F_ij = (∂W/∂r)/r`
/// (`docs/model.md` §4).
///
/// Morris's form is `r_ij·∇_i W_ij / (r² + η²)`; since `r_ij·∇_i W_ij =
/// F_ij r²` and `F_ij` stays finite as `r → 0` for every kernel here, the
/// division needs no guard and `η` is dropped: with the usual `η² = 0.01 h²`
/// it removes 1–1.7% of the viscosity at nearest-neighbour distances, a
/// bias that does not shrink with resolution at fixed `h/dx`.
///
/// `K = −½ Σ_j V_j F(r_j) r_j²` is the operator's own sum on the initial
/// lattice ([`laminar_lattice_sum`]); its continuum value is 1, on a
/// lattice it differs by up to a few percent depending on the kernel and
/// `h/dx`. Dividing by it makes the operator turn a parabolic or shear
/// field on the lattice into exactly `ν ∇²v`. The factor is one constant
/// for all pairs, so the term stays antisymmetric in `i ↔ j` and conserves
/// linear momentum; like Morris's term it acts along `v_ij`, not `r_ij`, so
/// it does not conserve angular momentum.
///
/// `K` holds while the rows stay in register: where they slide past each
/// other (any shear) each row samples the kernel at other offsets and the
/// operator's second moment drifts from `K` (by up to 1.6% for the cubic
/// spline at `h = 1.3 dx`). With `per_particle` the constant gives way to
/// each particle's own tensor `B_i` ([`crate::laminar_tensors::LaminarTensors`]), the pair
/// carrying `r̂·½(B_i + B_j) r̂`: still antisymmetric in `i ↔ j`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Laminar {
    /// Kinematic viscosity `ν` (m²/s).
    pub nu: f64,
    /// The lattice normalisation `1/K` (1: Morris's operator unnormalised,
    /// and under `per_particle`, whose tensors hold the normalisation).
    pub norm: f64,
    /// Whether each pair is normalised by the particles' tensors `B`
    /// rather than by the lattice constant.
    #[serde(default)]
    pub per_particle: bool,
}

impl Laminar {
    /// Morris's operator without lattice normalisation (`1/K = 1`).
    pub fn new(nu: f64) -> Self {
        Self {
            nu,
            norm: 1.0,
            per_particle: false,
        }
    }

    /// The operator normalised on a rectangular lattice of spacings
    /// `spacing` (the scene's initial lattice) for `kernel`.
    pub fn on_lattice<K: Kernel>(nu: f64, kernel: &K, spacing: DVec2) -> Self {
        Self {
            nu,
            norm: 1.0 / laminar_lattice_sum(kernel, spacing),
            per_particle: false,
        }
    }

    /// The operator normalised particle by particle
    /// ([`crate::laminar_tensors::LaminarTensors`]).
    pub fn per_particle(nu: f64) -> Self {
        Self {
            nu,
            norm: 1.0,
            per_particle: true,
        }
    }

    /// The coefficient the pair terms carry, `ν / K` (m²/s).
    #[inline(always)]
    pub fn coefficient(&self) -> f64 {
        self.nu * self.norm
    }
}

impl PairViscosity for Laminar {
    #[inline(always)]
    fn accel<N: Num, J: Neighbour<N>>(&self, p: &Pair<N, J>) -> (N, N) {
        let k = morris_coefficient(p.m_j, self.coefficient(), p.inv_rho_i, p.j.inv_rho(), p.f);
        let k = if self.per_particle {
            k * tensor_factor(p.lap_i, p.j.lap(), p.rx, p.ry, p.r2)
        } else {
            k
        };
        (k * p.vx, k * p.vy)
    }
    fn reads_tensors(&self) -> bool {
        self.per_particle
    }
}

/// The coefficient `K_ij` of the laminar term written as a linear operator,
/// `dv_i/dt += K_ij (v_i − v_j)`: `K_ij = m_j ν' (1/ρ_i + 1/ρ_j) F_ij`, with
/// `F_ij = (∂W/∂r)/r` and `ν' = ν/K` the normalised coefficient
/// ([`Laminar::coefficient`]). [`Laminar`] adds exactly this term; the
/// implicit operator and the wall models' share of it use it too.
/// For one pair or four at once (`N`, see [`Num`]).
#[inline(always)]
pub fn morris_coefficient<N: Num>(m_j: N, nu_op: f64, inv_rho_i: f64, inv_rho_j: N, f: N) -> N {
    m_j * m_j.lit(nu_op) * (m_j.lit(inv_rho_i) + inv_rho_j) * f
}

/// The laminar operator's lattice sum `K = −½ Σ_j V F(r_j) r_j²` over a
/// rectangular lattice of spacings `spacing` (`V = dx dy`): the factor by
/// which Morris's operator without regulariser scales `ν ∇²v` there (exactly,
/// for a shear or parabolic field on a lattice with the symmetries of a
/// square one). Its continuum value is `−½ ∫ F r² dA = 1`.
pub fn laminar_lattice_sum<K: Kernel>(kernel: &K, spacing: DVec2) -> f64 {
    let v = spacing.x * spacing.y;
    -0.5 * v * lattice_sum(kernel, spacing, |_, r| kernel.dw_dr(r) * r)
}

/// The pair factor `φ_ij = r̂·½(B_i + B_j) r̂` of the laminar term
/// normalised particle by particle, for one pair or four (`N`): `lap_i`
/// and `lap_j` the two tensors (`xx`, `xy`, `yy`), `r = (rx, ry)` the
/// separation, `r2 = |r|²`. Zero at `r = 0`, where Morris's term carries
/// nothing.
#[inline(always)]
pub fn tensor_factor<N: Num>(lap_i: [f64; 3], lap_j: [N; 3], rx: N, ry: N, r2: N) -> N {
    let bxx = rx.lit(lap_i[0]) + lap_j[0];
    let bxy = rx.lit(lap_i[1]) + lap_j[1];
    let byy = rx.lit(lap_i[2]) + lap_j[2];
    let q = (bxx * rx + (bxy + bxy) * ry) * rx + byy * ry * ry;
    q * rx.lit(0.5) / r2.max(rx.lit(f64::MIN_POSITIVE))
}

/// [`tensor_factor`] for the pair of particle `i` and neighbour `j`
/// (`None`: a wall's stand-in, which takes `B_i`) at separation `r`, from
/// the tensors' arrays `lap` (`crate::particles::Fields::lap`); 1 where
/// the arrays are empty (the lattice constant is then in the pair's
/// coefficient).
#[inline]
pub fn held_tensor_factor(lap: [&[f64]; 3], i: usize, j: Option<usize>, r: DVec2) -> f64 {
    if lap[0].is_empty() {
        return 1.0;
    }
    let bi = lap.map(|b| b[i]);
    let bj = j.map_or(bi, |j| lap.map(|b| b[j]));
    tensor_factor(bi, bj, r.x, r.y, r.length_squared())
}
