//! The one place that decides whether per-particle loops run on rayon.

use crate::{Domain, NeighborList};
use glam::DVec2;

/// Particles per work unit when rows are built in parallel.
const CHUNK: usize = 512;

/// Chunks built at once before they are appended to the list: bounds the
/// extra memory of a build to `GROUP · CHUNK` rows whatever the particle
/// count (rather than a second copy of the whole list).
const GROUP: usize = 16;

/// Per-chunk row buffers kept between builds, so a warmed-up step loop
/// allocates nothing to rebuild its neighbour list.
#[derive(Debug, Clone, Default)]
pub(crate) struct RowScratch {
    bufs: Vec<(Vec<u32>, Vec<u32>, Vec<u32>)>,
}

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
    scratch: &mut RowScratch,
    candidates: F,
) where
    F: Fn(usize, &mut Vec<u32>) + Sync + Send,
{
    let n = positions.len();
    let r2 = radius * radius;
    let n_chunks = n.div_ceil(CHUNK);
    let fill = |c: usize, (rows, counts, buf): &mut (Vec<u32>, Vec<u32>, Vec<u32>)| {
        rows.clear();
        counts.clear();
        let lo = c * CHUNK;
        let hi = (lo + CHUNK).min(n);
        for i in lo..hi {
            buf.clear();
            candidates(i, buf);
            let start = rows.len();
            let xi = positions[i];
            for &j in buf.iter() {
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
    };
    out.offsets.clear();
    out.indices.clear();
    out.offsets.reserve(n + 1);
    out.offsets.push(0);
    let mut off = 0u64;
    let mut g = 0;
    while g < n_chunks {
        let hi = (g + GROUP).min(n_chunks);
        if scratch.bufs.len() < hi - g {
            scratch.bufs.resize_with(hi - g, Default::default);
        }
        let bufs = &mut scratch.bufs[..hi - g];
        #[cfg(feature = "parallel")]
        {
            use rayon::prelude::*;
            bufs.par_iter_mut()
                .enumerate()
                .for_each(|(k, b)| fill(g + k, b));
        }
        #[cfg(not(feature = "parallel"))]
        bufs.iter_mut()
            .enumerate()
            .for_each(|(k, b)| fill(g + k, b));
        if g == 0 {
            // Reserve the whole list once, from the first group's density of
            // pairs (plus 10%), so it is not regrown by doubling.
            let pairs: usize = bufs.iter().map(|b| b.0.len()).sum();
            let done: usize = bufs.iter().map(|b| b.1.len()).sum();
            let estimate = (pairs as f64 / done.max(1) as f64 * n as f64 * 1.1) as usize;
            out.indices
                .reserve(estimate.saturating_sub(out.indices.capacity()));
        }
        for (rows, counts, _) in bufs.iter() {
            out.indices.extend_from_slice(rows);
            for &c in counts {
                off += c as u64;
                assert!(off <= u32::MAX as u64, "neighbour list exceeds 2^32 pairs");
                out.offsets.push(off as u32);
            }
        }
        g = hi;
    }
}
