//! The viscosities a scene can choose: the one registration of each.
//!
//! A viscosity is its pair term in `sph_core::viscosity` (one file, one
//! formula for one pair or four) and its entry here: the scene's spec
//! ([`ViscositySpec`]) with its checks and its resolution on the lattice,
//! the resolved term ([`Viscous`]) with its line in `sph check`'s
//! printout, and the step compiled for it (`Viscous::plan`). Every
//! exhaustive match on either type is in this file, so the compiler names
//! every place a new variant must reach.

use crate::fields::{Check, non_negative, positive};
use crate::plan::{Passes, Plan, Resolved};
use glam::DVec2;
use serde::{Deserialize, Serialize};
use sph_core::implicit::ViscousScheme;
use sph_core::viscosity::{
    alpha_for_nu, artificial_effective_nu, artificial_lattice_constant, laminar_lattice_sum,
};
use sph_core::{Artificial, KernelKind, Laminar, NoViscosity, with_kernel};
use std::sync::Arc;

/// Viscosity model.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum ViscositySpec {
    /// The paper's: Monaghan's artificial viscosity (14) with fixed `α, β`.
    Artificial {
        /// Linear coefficient.
        alpha: f64,
        /// Quadratic coefficient.
        beta: f64,
    },
    /// Artificial viscosity with `α = C ν/(h c_s)` chosen per resolution so
    /// it represents the kinematic viscosity `ν` (`C` measured on the
    /// lattice: `sph_core::viscosity::artificial_lattice_constant`).
    ArtificialForNu {
        /// Target kinematic viscosity (m²/s).
        nu: f64,
        /// Quadratic coefficient.
        beta: f64,
    },
    /// Laminar viscosity of Morris et al. (1997) with kinematic viscosity `ν`.
    Laminar {
        /// Kinematic viscosity (m²/s).
        nu: f64,
        /// How the operator is normalised: by its sum on the initial
        /// lattice (`lattice`, the default) or by each particle's own
        /// tensor (`particle`), which holds where rows slide past each
        /// other.
        #[serde(default)]
        normalisation: LaminarNormalisation,
    },
}

/// How the laminar operator is normalised (`docs/model.md` §4).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum LaminarNormalisation {
    /// By its sum `K` on the initial lattice: exact while the rows stay in
    /// register (`sph_core::viscosity::laminar_lattice_sum`).
    #[default]
    Lattice,
    /// By each particle's tensor `B_i`, measured every evaluation from its
    /// neighbours and the walls' stand-ins: exact on any sheared lattice
    /// (`sph_core::laminar_tensors::LaminarTensors`). Needs every wall to be
    /// filled by its model's stand-ins (mirror or dummy walls).
    Particle,
}

/// The viscous term a run uses, resolved on its lattice.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Viscous {
    /// Monaghan's artificial viscosity with the resolved `α`.
    Artificial(Artificial),
    /// Morris laminar viscosity.
    Laminar(Laminar),
}

/// A scene's viscosity resolved on its lattice: the term, its kinematic
/// viscosity and the lattice constants of both operators.
#[derive(Debug, Clone, Copy)]
pub struct Resolution {
    /// The term.
    pub viscous: Viscous,
    /// Its kinematic viscosity `ν` (m²/s): the laminar one, or the
    /// effective `α h c_s / C` of the artificial one.
    pub nu: f64,
    /// The laminar operator's lattice sum `K` (continuum value 1).
    pub laminar_sum: f64,
    /// `C` in `ν = α h c_s / C` (16 in the continuum).
    pub artificial_constant: f64,
}

impl Viscous {
    /// Whether the term's pair forces across a wall carry the traction
    /// `μ ∂u/∂n` of the Laplacian `μ∇²u` (Morris's form, not central)
    /// rather than the stress `μ(∇u + ∇uᵀ)·n`. Monaghan's central pair
    /// force carries a symmetric stress: a rigid turn strains no pair.
    pub fn traction_is_normal_derivative(&self) -> bool {
        match self {
            Viscous::Laminar(_) => true,
            Viscous::Artificial(_) => false,
        }
    }
}

impl ViscositySpec {
    /// The scene's checks of the spec's fields.
    pub fn check(&self) -> Check {
        match *self {
            ViscositySpec::Artificial { alpha, beta } => {
                non_negative("viscosity.alpha", alpha)?;
                non_negative("viscosity.beta", beta)
            }
            ViscositySpec::ArtificialForNu { nu, beta } => {
                positive("viscosity.nu", nu)?;
                non_negative("viscosity.beta", beta)
            }
            ViscositySpec::Laminar { nu, .. } => positive("viscosity.nu", nu),
        }
    }

    /// The kinematic viscosity the scene fixes, whatever the resolution
    /// (`None` where a hand-tuned `α` leaves it to the lattice).
    pub fn fixed_nu(&self) -> Option<f64> {
        match *self {
            ViscositySpec::Artificial { .. } => None,
            ViscositySpec::ArtificialForNu { nu, .. } | ViscositySpec::Laminar { nu, .. } => {
                Some(nu)
            }
        }
    }

    /// The laminar term's `ν` (the wall models' ghost velocities carry its
    /// wall balance; an implicit scheme solves it).
    pub fn laminar_nu(&self) -> Option<f64> {
        match *self {
            ViscositySpec::Laminar { nu, .. } => Some(nu),
            ViscositySpec::Artificial { .. } | ViscositySpec::ArtificialForNu { .. } => None,
        }
    }

    /// Whether the laminar term is normalised by each particle's tensor.
    pub fn per_particle(&self) -> bool {
        matches!(
            self,
            ViscositySpec::Laminar {
                normalisation: LaminarNormalisation::Particle,
                ..
            }
        )
    }

    /// The artificial term's quadratic coefficient `β` (0 without one).
    pub fn beta(&self) -> f64 {
        match *self {
            ViscositySpec::Artificial { beta, .. }
            | ViscositySpec::ArtificialForNu { beta, .. } => beta,
            ViscositySpec::Laminar { .. } => 0.0,
        }
    }

    /// Whether `α` is the scene's own, fixed by hand (the paper's way).
    pub fn is_hand_tuned(&self) -> bool {
        match self {
            ViscositySpec::Artificial { .. } => true,
            ViscositySpec::ArtificialForNu { .. } | ViscositySpec::Laminar { .. } => false,
        }
    }

    /// The term on the lattice of spacings `spacing` (the first region's,
    /// which the dummy wall particles continue) for kernel `kernel` at
    /// smoothing length `h` and sound speed `c0`.
    pub fn resolve(&self, kernel: KernelKind, h: f64, spacing: DVec2, c0: f64) -> Resolution {
        let (laminar_sum, artificial_constant) = with_kernel!(kernel, h, |k| (
            laminar_lattice_sum(&k, spacing),
            artificial_lattice_constant(&k, spacing)
        ));
        let (viscous, nu) = match *self {
            ViscositySpec::Artificial { alpha, beta } => (
                Viscous::Artificial(Artificial { alpha, beta }),
                artificial_effective_nu(alpha, h, c0, artificial_constant),
            ),
            ViscositySpec::ArtificialForNu { nu, beta } => (
                Viscous::Artificial(Artificial {
                    alpha: alpha_for_nu(nu, h, c0, artificial_constant),
                    beta,
                }),
                nu,
            ),
            ViscositySpec::Laminar { nu, normalisation } => (
                Viscous::Laminar(match normalisation {
                    LaminarNormalisation::Lattice => Laminar {
                        nu,
                        norm: 1.0 / laminar_sum,
                        per_particle: false,
                    },
                    LaminarNormalisation::Particle => Laminar::per_particle(nu),
                }),
                nu,
            ),
        };
        Resolution {
            viscous,
            nu,
            laminar_sum,
            artificial_constant,
        }
    }
}

impl Viscous {
    /// The artificial term's resolved `α`, if that is the term.
    pub fn alpha(&self) -> Option<f64> {
        match self {
            Viscous::Artificial(a) => Some(a.alpha),
            Viscous::Laminar(_) => None,
        }
    }

    /// The linear operator's coefficient `ν/K` an implicit scheme solves
    /// with, if the term has one.
    pub fn implicit_coefficient(&self) -> Option<f64> {
        match self {
            Viscous::Laminar(l) => Some(l.coefficient()),
            Viscous::Artificial(_) => None,
        }
    }

    /// The line `sph check` prints of the term (`nu`, `constant`: the
    /// run's `ν` and the artificial lattice constant `C`).
    pub fn describe(&self, nu: f64, constant: f64, scheme: ViscousScheme) -> String {
        match self {
            Viscous::Artificial(a) => format!(
                "artificial, alpha = {:.4}, beta = {}; effective nu = alpha h c / C = {nu:.4e} m²/s (C = {constant:.3} on this lattice)",
                a.alpha, a.beta
            ),
            Viscous::Laminar(l) => format!(
                "laminar (Morris), nu = {:.4e} m²/s, {}{}",
                l.nu,
                if l.per_particle {
                    "normalised by each particle's tensor, "
                } else {
                    ""
                },
                match scheme {
                    ViscousScheme::Explicit => "explicit",
                    ViscousScheme::BackwardEuler =>
                        "implicit backward Euler (no viscous step limit)",
                    ViscousScheme::CrankNicolson =>
                        "implicit Crank-Nicolson (no viscous step limit)",
                }
            ),
        }
    }

    /// The step compiled for kernel `kind` at smoothing length `h` and this
    /// term, which an implicit solve takes out of the force pass when
    /// `implicit`.
    pub(crate) fn plan<S: Passes + 'static>(
        self,
        kind: KernelKind,
        h: f64,
        implicit: bool,
    ) -> Arc<dyn Plan<S>> {
        with_kernel!(kind, h, |kernel| match self {
            Viscous::Laminar(l) if implicit => Arc::new(Resolved {
                kernel,
                force: NoViscosity,
                scene: l,
            }) as Arc<dyn Plan<S>>,
            Viscous::Laminar(l) => Arc::new(Resolved {
                kernel,
                force: l,
                scene: l,
            }),
            Viscous::Artificial(a) => Arc::new(Resolved {
                kernel,
                force: a,
                scene: a,
            }),
        })
    }
}
