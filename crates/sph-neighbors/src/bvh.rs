//! Neighbour search on parry2d-f64's bounding-volume hierarchy.

use crate::inputs::validate;
use crate::{Domain, NeighborError, NeighborList, NeighborSearch, par};
use glam::DVec2;
use parry2d_f64::bounding_volume::Aabb;
use parry2d_f64::partitioning::{Bvh, BvhBuildStrategy};

/// A BVH over the particle positions (degenerate point boxes), queried with
/// the box `[x − R, x + R]` of each particle and, near a periodic seam, with
/// that box shifted by one period. The hierarchy is rebuilt every call.
///
/// It exists to let users measure what a general-purpose spatial index costs
/// beside the uniform grid; it answers exactly the same question.
#[derive(Default)]
pub struct BvhSearch {
    leaves: Vec<Aabb>,
    scratch: par::RowScratch,
}

impl std::fmt::Debug for BvhSearch {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("BvhSearch")
            .field("leaves", &self.leaves.len())
            .finish()
    }
}

impl NeighborSearch for BvhSearch {
    fn name(&self) -> &'static str {
        "bvh"
    }

    fn build(
        &mut self,
        positions: &[DVec2],
        radius: f64,
        domain: &Domain,
        out: &mut NeighborList,
    ) -> Result<(), NeighborError> {
        validate(positions, radius, domain)?;
        self.leaves.clear();
        self.leaves
            .extend(positions.iter().map(|p| Aabb::new(*p, *p)));
        let bvh = Bvh::from_leaves(BvhBuildStrategy::Binned, &self.leaves);
        let len = domain.lengths();
        // Query with a slightly inflated radius: the exact predicate is
        // applied afterwards, and the margin absorbs the rounding of the
        // shifted coordinates (a pair at min-image distance just under R
        // must never be missed at the seam).
        let reach = radius * (1.0 + 1e-9);
        par::build_rows(
            positions,
            radius,
            domain,
            out,
            &mut self.scratch,
            // A point near a seam may match two shifted queries.
            false,
            |i, row| {
                let p = positions[i];
                // Shifts to query along each axis: the box itself, plus one
                // periodic image when the box crosses the seam.
                let shifts = |axis: usize| -> ([f64; 2], usize) {
                    let mut s = [0.0, 0.0];
                    let mut k = 1;
                    if domain.periodic[axis] {
                        if p[axis] - reach <= domain.min[axis] {
                            s[k] = len[axis];
                            k += 1;
                        } else if p[axis] + reach >= domain.max[axis] {
                            s[k] = -len[axis];
                            k += 1;
                        }
                    }
                    (s, k)
                };
                let (sx, kx) = shifts(0);
                let (sy, ky) = shifts(1);
                row.offer_collected(|buf| {
                    for &dy in &sy[..ky] {
                        for &dx in &sx[..kx] {
                            let c = p + DVec2::new(dx, dy);
                            let query = Aabb::new(c - DVec2::splat(reach), c + DVec2::splat(reach));
                            buf.extend(bvh.intersect_aabb(&query));
                        }
                    }
                });
            },
        );
        Ok(())
    }
}
