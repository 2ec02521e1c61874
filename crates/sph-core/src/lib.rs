//! SPH physics on particles, in 2D (paper §II).
//!
//! - [`kernel`]: smoothing kernels `W(r, h)` behind one trait: the cubic
//!   B-spline of Monaghan & Lattanzio (1985, the paper's), Wendland C2 and
//!   the quintic spline.
//! - [`lanes`]: the pair loops' four-pairs-at-a-time arithmetic, portable
//!   or AVX2 (chosen at run time), bit-identical either way.
//! - [`particles`]: the particle state as a struct of arrays.
//! - [`density`]: density by summation (8) and its rate by the continuity
//!   equation (10).
//! - [`eos`]: equations of state behind one trait: Tait (15)–(16) and the
//!   linear one.
//! - [`viscosity`]: Monaghan's artificial viscosity (14) and the laminar
//!   viscosity of Morris, Fox & Zhu (1997), as pair terms.
//! - [`forces`]: the momentum equation (13) in its symmetric `p/ρ²` form with
//!   a viscous pair term and a body force, as one gather pass.
//! - [`integrate`]: kick-drift-kick leapfrog.
//! - [`fused`]: the same step as three fused passes, for the step loop.
//! - [`timestep`]: the time-step rule and which of its limits binds.
//! - `implicit` (feature `implicit`): the laminar viscous term solved
//!   implicitly (backward Euler or Crank–Nicolson) with faer's sparse
//!   Cholesky.
//! - [`walls`]: wall models that give particles beside a wall the part of
//!   their support the wall hides: mirror ghosts on analytic surfaces and
//!   Adami's dummy particles.
//! - [`analytic`]: plane Poiseuille and Couette flows and the Taylor–Green
//!   vortex, the references runs are checked against.
//!
//! Every per-particle loop is gather-style: particle `i` writes only its own
//! entries, reading its neighbours in ascending order, so results are
//! bit-identical whatever the thread count.
//!
//! Summation density (8) on a doubly periodic lattice of water: every
//! particle gets `ρ0` to within the kernel's lattice error.
//!
//! ```
//! use sph_core::{CubicSpline, DVec2, Domain, Kernel, NeighborList, density};
//! use sph_neighbors::{NeighborSearch, UniformGrid};
//!
//! let (n, dx, rho0) = (20, 1e-3, 1000.0);
//! let domain = Domain::new(DVec2::ZERO, DVec2::splat(n as f64 * dx), [true, true]);
//! let x: Vec<DVec2> = (0..n * n)
//!     .map(|k| DVec2::new((k % n) as f64 + 0.5, (k / n) as f64 + 0.5) * dx)
//!     .collect();
//! let m = vec![rho0 * dx * dx; x.len()];
//! let kernel = CubicSpline::new(1.3 * dx);
//! let mut list = NeighborList::default();
//! UniformGrid::default().build(&x, kernel.support(), &domain, &mut list).unwrap();
//! let mut rho = vec![0.0; x.len()];
//! density::summation(&kernel, &list, &domain, &x, &m, &mut rho);
//! assert!(rho.iter().all(|r| (r / rho0 - 1.0).abs() < 0.01));
//! ```
#![warn(missing_docs)]

pub mod analytic;
pub mod anderson;
pub mod density;
pub mod density_diffusion;
pub mod eos;
pub mod forces;
pub mod fused;
#[cfg(feature = "implicit")]
pub mod implicit;
pub mod integrate;
pub mod kernel;
pub mod laminar_tensors;
pub mod lanes;
pub mod nonfinite;
mod par;
pub mod particles;
pub mod radial;
pub mod shifting;
pub mod timestep;
pub mod viscosity;
pub mod walls;

pub use eos::{Eos, EquationOfState, Linear, Tait};
pub use kernel::{CubicSpline, Kernel, KernelKind, QuinticSpline, WendlandC2};
pub use particles::{Particles, Zone};
pub use timestep::{Limit, TimeStepLimits, TimeStepRule};
pub use viscosity::{Artificial, Laminar, NoViscosity, PairViscosity};

pub use glam::DVec2;
pub use sph_neighbors::{Domain, NeighborList};
