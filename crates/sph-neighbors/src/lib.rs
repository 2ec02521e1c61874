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
mod inputs;
mod list;
mod par;
mod search;
pub mod simd;

pub use brute::BruteForce;
pub use bvh::BvhSearch;
pub use domain::{Domain, MinImage};
pub use grid::UniformGrid;
pub use list::NeighborList;
pub use search::{NeighborError, NeighborSearch, Strategy};
