//! What every neighbour search shares: the trait, its errors, the
//! scene's choice of strategy and the checks of its inputs.

use crate::{BruteForce, BvhSearch, Domain, NeighborList, UniformGrid};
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
