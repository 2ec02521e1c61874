//! Uniform grid (cell-linked list) built by counting sort.

use crate::inputs::validate;
use crate::{Domain, NeighborError, NeighborList, NeighborSearch, par};
use glam::DVec2;

/// A uniform grid of square-ish cells no smaller than the search radius:
/// each particle's neighbours lie in its own cell and the eight around it.
///
/// Along a periodic axis the grid spans the domain and wraps; along an open
/// axis it spans the particles' bounding box (so particles that have left the
/// domain are still found). Particles are bucketed by a counting sort, so a
/// build is linear in the particle count, and buffers are reused between
/// builds.
#[derive(Debug, Clone, Default)]
pub struct UniformGrid {
    cell_of: Vec<u32>,
    cell_start: Vec<u32>,
    sorted: Vec<u32>,
    scratch: par::RowScratch,
}

/// Geometry of one build's grid.
#[derive(Debug, Clone, Copy)]
struct Layout {
    origin: DVec2,
    inv_cell: DVec2,
    n: [usize; 2],
    periodic: [bool; 2],
}

impl Layout {
    fn new(positions: &[DVec2], radius: f64, domain: &Domain) -> Self {
        let mut lo = DVec2::splat(f64::INFINITY);
        let mut hi = DVec2::splat(f64::NEG_INFINITY);
        for p in positions {
            lo = lo.min(*p);
            hi = hi.max(*p);
        }
        let mut origin = DVec2::ZERO;
        let mut extent = DVec2::ZERO;
        for axis in 0..2 {
            if domain.periodic[axis] {
                origin[axis] = domain.min[axis];
                extent[axis] = domain.max[axis] - domain.min[axis];
            } else if positions.is_empty() {
                extent[axis] = radius;
            } else {
                origin[axis] = lo[axis];
                extent[axis] = (hi[axis] - lo[axis]).max(radius);
            }
        }
        // Cells no smaller than the radius; coarsen when the particles are so
        // sparse that the cell array would dwarf the particle arrays.
        // The 1e-9 margin keeps the rounding of cell coordinates from ever
        // putting two particles closer than R two cells apart.
        let mut cell = radius * (1.0 + 1e-9);
        let budget = 4 * positions.len() + 64;
        let n = loop {
            let nx = ((extent.x / cell).floor() as usize).max(1);
            let ny = ((extent.y / cell).floor() as usize).max(1);
            if nx.saturating_mul(ny) <= budget {
                break [nx, ny];
            }
            cell *= 2.0;
        };
        let inv_cell = DVec2::new(n[0] as f64 / extent.x, n[1] as f64 / extent.y);
        Self {
            origin,
            inv_cell,
            n,
            periodic: domain.periodic,
        }
    }

    /// Cell coordinates of a point, clamped into the grid (clamping keeps
    /// neighbours within one cell of each other, so nothing is missed).
    #[inline]
    fn coords(&self, p: DVec2) -> [usize; 2] {
        let mut c = [0usize; 2];
        for axis in 0..2 {
            let f = ((p[axis] - self.origin[axis]) * self.inv_cell[axis]).floor();
            let max = (self.n[axis] - 1) as f64;
            c[axis] = f.clamp(0.0, max) as usize;
        }
        c
    }

    #[inline]
    fn index(&self, c: [usize; 2]) -> usize {
        c[1] * self.n[0] + c[0]
    }

    /// The distinct cell coordinates `c−1, c, c+1` along one axis, wrapped on
    /// a periodic axis, cut at the ends of an open one.
    #[inline]
    fn stencil(&self, axis: usize, c: usize) -> ([usize; 3], usize) {
        let n = self.n[axis];
        let mut out = [0usize; 3];
        let mut k = 0;
        for d in [-1isize, 0, 1] {
            let v = c as isize + d;
            let v = if self.periodic[axis] {
                v.rem_euclid(n as isize) as usize
            } else if v < 0 || v >= n as isize {
                continue;
            } else {
                v as usize
            };
            if !out[..k].contains(&v) {
                out[k] = v;
                k += 1;
            }
        }
        (out, k)
    }
}

impl NeighborSearch for UniformGrid {
    fn name(&self) -> &'static str {
        "grid"
    }

    fn build(
        &mut self,
        positions: &[DVec2],
        radius: f64,
        domain: &Domain,
        out: &mut NeighborList,
    ) -> Result<(), NeighborError> {
        validate(positions, radius, domain)?;
        let layout = Layout::new(positions, radius, domain);
        let n_cells = layout.n[0] * layout.n[1];

        // Counting sort of particles by cell.
        self.cell_of.clear();
        self.cell_of.extend(
            positions
                .iter()
                .map(|p| layout.index(layout.coords(*p)) as u32),
        );
        self.cell_start.clear();
        self.cell_start.resize(n_cells + 1, 0);
        for &c in &self.cell_of {
            self.cell_start[c as usize + 1] += 1;
        }
        for c in 0..n_cells {
            self.cell_start[c + 1] += self.cell_start[c];
        }
        self.sorted.clear();
        self.sorted.resize(positions.len(), 0);
        let mut fill = self.cell_start[..n_cells].to_vec();
        for (i, &c) in self.cell_of.iter().enumerate() {
            self.sorted[fill[c as usize] as usize] = i as u32;
            fill[c as usize] += 1;
        }

        let cell_start = &self.cell_start;
        let sorted = &self.sorted;
        par::build_rows(
            positions,
            radius,
            domain,
            out,
            &mut self.scratch,
            // Each particle is in one cell and the stencil's cells are
            // distinct, so no candidate is offered twice.
            true,
            |i, row| {
                let c = layout.coords(positions[i]);
                let (sx, nx) = layout.stencil(0, c[0]);
                let (sy, ny) = layout.stencil(1, c[1]);
                for &cy in &sy[..ny] {
                    // Cells side by side in a grid row are consecutive in
                    // `sorted`: offer each run of them as one slice.
                    let mut run: Option<(usize, usize)> = None;
                    for &cx in &sx[..nx] {
                        let cell = layout.index([cx, cy]);
                        run = match run {
                            Some((a, b)) if b == cell => Some((a, cell + 1)),
                            Some((a, b)) => {
                                row.offer(&sorted[cell_start[a] as usize..cell_start[b] as usize]);
                                Some((cell, cell + 1))
                            }
                            None => Some((cell, cell + 1)),
                        };
                    }
                    if let Some((a, b)) = run {
                        row.offer(&sorted[cell_start[a] as usize..cell_start[b] as usize]);
                    }
                }
            },
        );
        Ok(())
    }
}
