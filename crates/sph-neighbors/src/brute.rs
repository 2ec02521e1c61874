//! The brute-force oracle: every pair is a candidate.

use crate::inputs::validate;
use crate::{Domain, NeighborError, NeighborList, NeighborSearch, par};
use glam::DVec2;

/// Tests every pair, O(N²). The reference the faster strategies must match
/// exactly; usable for scenes of a few thousand particles.
#[derive(Debug, Clone, Default)]
pub struct BruteForce {
    scratch: par::RowScratch,
}

impl NeighborSearch for BruteForce {
    fn name(&self) -> &'static str {
        "brute"
    }

    fn build(
        &mut self,
        positions: &[DVec2],
        radius: f64,
        domain: &Domain,
        out: &mut NeighborList,
    ) -> Result<(), NeighborError> {
        validate(positions, radius, domain)?;
        let all: Vec<u32> = (0..positions.len() as u32).collect();
        par::build_rows(
            positions,
            radius,
            domain,
            out,
            &mut self.scratch,
            true,
            |_, row| row.offer(&all[..]),
        );
        Ok(())
    }
}
