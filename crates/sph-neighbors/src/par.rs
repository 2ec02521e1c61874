//! The one place that decides whether per-particle loops run on rayon.

use crate::{Domain, NeighborList};
use glam::DVec2;

/// Particles per work unit when rows are built in parallel.
const CHUNK: usize = 512;

/// Builds `out` from a candidate generator shared by every strategy.
///
/// `candidates(i, buf)` pushes indices that *may* be neighbours of `i`
/// (duplicates and `i` itself allowed). This function applies the one exact
/// predicate, `j ≠ i` and `|min_image(x_i − x_j)|² < R²`, then sorts and
/// deduplicates each row, so every strategy yields the same list.
pub(crate) fn build_rows<F>(
    positions: &[DVec2],
    radius: f64,
    domain: &Domain,
    out: &mut NeighborList,
    candidates: F,
) where
    F: Fn(usize, &mut Vec<u32>) + Sync + Send,
{
    let n = positions.len();
    let r2 = radius * radius;
    let n_chunks = n.div_ceil(CHUNK);
    let chunk = |c: usize| {
        let lo = c * CHUNK;
        let hi = (lo + CHUNK).min(n);
        let mut rows = Vec::with_capacity((hi - lo) * 24);
        let mut counts = Vec::with_capacity(hi - lo);
        let mut buf = Vec::with_capacity(64);
        for i in lo..hi {
            buf.clear();
            candidates(i, &mut buf);
            let start = rows.len();
            let xi = positions[i];
            for &j in &buf {
                if j as usize != i
                    && domain
                        .min_image(xi - positions[j as usize])
                        .length_squared()
                        < r2
                {
                    rows.push(j);
                }
            }
            let row = &mut rows[start..];
            row.sort_unstable();
            let mut w = 0;
            for k in 0..row.len() {
                if k == 0 || row[k] != row[w - 1] {
                    row[w] = row[k];
                    w += 1;
                }
            }
            rows.truncate(start + w);
            counts.push(w as u32);
        }
        (rows, counts)
    };
    #[cfg(feature = "parallel")]
    let chunks: Vec<(Vec<u32>, Vec<u32>)> = {
        use rayon::prelude::*;
        (0..n_chunks).into_par_iter().map(chunk).collect()
    };
    #[cfg(not(feature = "parallel"))]
    let chunks: Vec<(Vec<u32>, Vec<u32>)> = (0..n_chunks).map(chunk).collect();
    out.assemble(&chunks);
}
