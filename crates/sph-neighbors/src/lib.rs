//! Who is near whom: fixed-radius neighbour search for 2D SPH.
//!
//! Every strategy answers the same question: for each particle `i`, the set of
//! particles `j ≠ i` whose minimum-image separation `r_ij = x_i − x_j` satisfies
//! `|r_ij| < R` for the search radius `R` (the kernel's support). The answer is
//! a compact CSR list ([`NeighborList`]) that every physics pass of a time step
//! reuses; rows are sorted by `j`, so the list is identical whichever strategy
//! built it, and sums over it are bit-identical.
//!
//! Strategies:
//! - [`UniformGrid`]: cell-linked list by counting sort, cells no smaller than
//!   `R`; linear in the particle count.
//! - [`BvhSearch`]: a bounding-volume hierarchy from `parry2d-f64`.
//! - [`BruteForce`]: every pair; the oracle the others are tested against.
//!
//! ```
//! use glam::DVec2;
//! use sph_neighbors::{Domain, NeighborList, NeighborSearch, UniformGrid};
//!
//! let domain = Domain::new(DVec2::ZERO, DVec2::new(1.0, 1.0), [true, false]);
//! let x = vec![DVec2::new(0.05, 0.5), DVec2::new(0.95, 0.5), DVec2::new(0.5, 0.5)];
//! let mut list = NeighborList::default();
//! UniformGrid::default().build(&x, 0.2, &domain, &mut list).unwrap();
//! // Particles 0 and 1 are neighbours through the periodic seam in x.
//! assert_eq!(list.neighbors(0), &[1]);
//! assert_eq!(list.neighbors(2), &[] as &[u32]);
//! ```
#![warn(missing_docs)]

mod brute;
mod bvh;
mod domain;
mod grid;
mod list;
mod par;
pub mod simd;

pub use brute::BruteForce;
pub use bvh::BvhSearch;
pub use domain::{Domain, MinImage};
pub use grid::UniformGrid;
pub use list::NeighborList;

use glam::DVec2;
use serde::{Deserialize, Serialize};

/// Why a neighbour search refused its input.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum NeighborError {
    /// The search radius is not a positive finite number.
    #[error("search radius must be positive and finite, got {0}")]
    BadRadius(f64),
    /// A periodic axis is shorter than twice the search radius, so a particle
    /// could see two images of the same neighbour.
    #[error(
        "periodic axis {axis} has length {length}, less than twice the search radius {radius}: minimum image is ambiguous"
    )]
    PeriodTooShort {
        /// 0 for x, 1 for y.
        axis: usize,
        /// Length of the periodic axis.
        length: f64,
        /// Search radius.
        radius: f64,
    },
    /// A particle position is NaN or infinite.
    #[error("particle {index} has a non-finite position ({x}, {y})")]
    NonFinite {
        /// Particle index.
        index: usize,
        /// x coordinate.
        x: f64,
        /// y coordinate.
        y: f64,
    },
    /// A particle lies outside the periodic range of the domain (positions
    /// must be wrapped with [`Domain::wrap`] before a search).
    #[error("particle {index} at ({x}, {y}) lies outside the periodic range of the domain")]
    NotWrapped {
        /// Particle index.
        index: usize,
        /// x coordinate.
        x: f64,
        /// y coordinate.
        y: f64,
    },
}

/// A fixed-radius neighbour search.
///
/// Implementations keep whatever acceleration structure they need between
/// calls (so a step loop allocates nothing once warmed up) and must return
/// exactly the set defined in the crate documentation.
pub trait NeighborSearch: Send + Sync {
    /// Short name of the strategy (`grid`, `bvh`, `brute`).
    fn name(&self) -> &'static str;

    /// Builds the neighbour list of `positions` for search radius `radius` in
    /// `domain`, overwriting `out`.
    fn build(
        &mut self,
        positions: &[DVec2],
        radius: f64,
        domain: &Domain,
        out: &mut NeighborList,
    ) -> Result<(), NeighborError>;
}

/// The available strategies, as a scene or the command line names them.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum Strategy {
    /// Uniform grid (cell-linked list); the default.
    #[default]
    Grid,
    /// parry2d-f64 bounding-volume hierarchy.
    Bvh,
    /// Every pair, O(N²): the oracle, for tests and tiny scenes.
    Brute,
}

impl Strategy {
    /// Every strategy, in a fixed order.
    pub const ALL: [Strategy; 3] = [Strategy::Grid, Strategy::Bvh, Strategy::Brute];

    /// A fresh search object of this strategy.
    pub fn make(self) -> Box<dyn NeighborSearch> {
        match self {
            Strategy::Grid => Box::new(UniformGrid::default()),
            Strategy::Bvh => Box::new(BvhSearch::default()),
            Strategy::Brute => Box::new(BruteForce::default()),
        }
    }

    /// The name used in scenes and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Strategy::Grid => "grid",
            Strategy::Bvh => "bvh",
            Strategy::Brute => "brute",
        }
    }
}

impl std::str::FromStr for Strategy {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "grid" => Ok(Strategy::Grid),
            "bvh" => Ok(Strategy::Bvh),
            "brute" => Ok(Strategy::Brute),
            other => Err(format!(
                "unknown neighbour strategy `{other}` (expected grid, bvh or brute)"
            )),
        }
    }
}

/// Checks the inputs every strategy shares: radius, finiteness, wrapping and
/// period length.
pub(crate) fn validate(
    positions: &[DVec2],
    radius: f64,
    domain: &Domain,
) -> Result<(), NeighborError> {
    if !(radius.is_finite() && radius > 0.0) {
        return Err(NeighborError::BadRadius(radius));
    }
    let len = domain.lengths();
    for axis in 0..2 {
        if domain.periodic[axis] && len[axis] < 2.0 * radius {
            return Err(NeighborError::PeriodTooShort {
                axis,
                length: len[axis],
                radius,
            });
        }
    }
    for (index, p) in positions.iter().enumerate() {
        if !p.is_finite() {
            return Err(NeighborError::NonFinite {
                index,
                x: p.x,
                y: p.y,
            });
        }
        for axis in 0..2 {
            if domain.periodic[axis] && (p[axis] < domain.min[axis] || p[axis] > domain.max[axis]) {
                return Err(NeighborError::NotWrapped {
                    index,
                    x: p.x,
                    y: p.y,
                });
            }
        }
    }
    Ok(())
}
