//! The one place that decides whether per-particle loops run on rayon.

use crate::{Domain, MinImage, NeighborList};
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

/// One row of the list under construction: candidates offered to it are
/// kept when they pass the one exact predicate, `j ≠ i` and
/// `|min_image(x_i − x_j)|² < R²`.
pub(crate) struct Row<'a> {
    rows: &'a mut Vec<u32>,
    buf: &'a mut Vec<u32>,
    positions: &'a [DVec2],
    image: MinImage,
    xi: DVec2,
    i: u32,
    r2: f64,
}

impl Row<'_> {
    /// Tests every candidate and keeps those within the radius, in the
    /// order offered. The test is branch-free (a kept candidate advances
    /// the write cursor): about a third of a grid's candidates are kept, a
    /// rate no branch predictor guesses.
    #[inline]
    pub(crate) fn offer(&mut self, candidates: &[u32]) {
        let start = self.rows.len();
        self.rows.resize(start + candidates.len(), 0);
        let out = &mut self.rows[start..];
        let mut w = 0;
        for (k, &j) in candidates.iter().enumerate() {
            let d = self.image.min_image(self.xi - self.positions[j as usize]);
            let keep = (d.length_squared() < self.r2) & (j != self.i);
            // `w ≤ k < out.len()`; the write is discarded unless kept.
            debug_assert!(w <= k);
            out[w.min(k)] = j;
            w += usize::from(keep);
        }
        self.rows.truncate(start + w);
    }

    /// Offers the candidates `collect` pushes into a scratch buffer, for
    /// strategies that find them one at a time.
    #[inline]
    pub(crate) fn offer_collected(&mut self, collect: impl FnOnce(&mut Vec<u32>)) {
        let mut buf = std::mem::take(self.buf);
        buf.clear();
        collect(&mut buf);
        self.offer(&buf);
        *self.buf = buf;
    }
}

/// Sorts a short, nearly sorted row (a grid's cells are visited in the order
/// a reordering leaves the particles in) by insertion; long rows by the
/// library's sort.
fn sort_row(row: &mut [u32]) {
    if row.len() > 48 {
        row.sort_unstable();
        return;
    }
    for k in 1..row.len() {
        let v = row[k];
        let mut m = k;
        while m > 0 && row[m - 1] > v {
            row[m] = row[m - 1];
            m -= 1;
        }
        row[m] = v;
    }
}

/// Builds `out` from a candidate generator shared by every strategy.
///
/// `candidates(i, row)` offers the row of `i` indices that *may* be its
/// neighbours ([`Row::offer`], any number of times); the row applies the one
/// exact predicate, then it is sorted (and, unless `unique` promises that no
/// candidate is offered twice, deduplicated), so every strategy yields the
/// same list.
pub(crate) fn build_rows<F>(
    positions: &[DVec2],
    radius: f64,
    domain: &Domain,
    out: &mut NeighborList,
    scratch: &mut RowScratch,
    unique: bool,
    candidates: F,
) where
    F: Fn(usize, &mut Row<'_>) + Sync + Send,
{
    let n = positions.len();
    let r2 = radius * radius;
    let image = domain.image();
    let n_chunks = n.div_ceil(CHUNK);
    let fill = |c: usize, (rows, counts, buf): &mut (Vec<u32>, Vec<u32>, Vec<u32>)| {
        rows.clear();
        counts.clear();
        let lo = c * CHUNK;
        let hi = (lo + CHUNK).min(n);
        for i in lo..hi {
            let start = rows.len();
            let mut row = Row {
                rows: &mut *rows,
                buf: &mut *buf,
                positions,
                image,
                xi: positions[i],
                i: i as u32,
                r2,
            };
            candidates(i, &mut row);
            let row = &mut rows[start..];
            sort_row(row);
            let mut w = row.len();
            if !unique {
                w = 0;
                for k in 0..row.len() {
                    if k == 0 || row[k] != row[w - 1] {
                        row[w] = row[k];
                        w += 1;
                    }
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
