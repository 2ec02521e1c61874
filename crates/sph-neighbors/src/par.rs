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
    /// Tests every candidate and keeps those within the radius (in the
    /// order offered; the row is sorted afterwards). Four candidates at a
    /// time with AVX2 where the processor has it ([`crate::simd::avx2`]),
    /// otherwise one at a time; both apply the same IEEE operations, so
    /// they keep the same candidates.
    #[inline]
    pub(crate) fn offer(&mut self, candidates: &[u32]) {
        #[cfg(target_arch = "x86_64")]
        if crate::simd::avx2() && self.positions.len() < (1 << 30) {
            // SAFETY: the processor has AVX2, and every index is below
            // 2^30, so `2 j` fits the 32-bit gather offsets.
            unsafe { self.offer_avx2(candidates) };
            return;
        }
        self.offer_scalar(candidates);
    }

    /// [`Self::offer`] one candidate at a time, branch-free: a kept
    /// candidate advances the write cursor (about a third of a grid's
    /// candidates are kept, a rate no branch predictor guesses).
    #[inline]
    pub(crate) fn offer_scalar(&mut self, candidates: &[u32]) {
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

    /// [`Self::offer`] four candidates at a time: the separations, the
    /// minimum image and `|r|² < R²` in one AVX2 register per axis, the kept
    /// indices packed to the front by a shuffle from a table and stored
    /// four at a time.
    ///
    /// # Safety
    /// The processor has AVX2, every candidate is below
    /// `positions.len()`, and `positions.len() < 2^30`.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    unsafe fn offer_avx2(&mut self, candidates: &[u32]) {
        use std::arch::x86_64::*;
        let n = self.positions.len();
        let start = self.rows.len();
        // Room for the four-wide stores past the last kept index.
        self.rows.reserve(candidates.len() + 4);
        let pos = self.positions.as_ptr().cast::<f64>();
        let (half, period) = (self.image.half(), self.image.period());
        let mut w = 0usize;
        let mut chunks = candidates.chunks_exact(4);
        // SAFETY (whole block): AVX2 is available (caller); every gathered
        // index is checked below `n` per chunk; stores stay within the
        // reserved capacity (`start + w + 4 ≤ start + candidates.len() + 4`).
        unsafe {
            let base = self.rows.as_mut_ptr().add(start);
            let (xi, yi) = (_mm256_set1_pd(self.xi.x), _mm256_set1_pd(self.xi.y));
            let (hx, px) = (_mm256_set1_pd(half.x), _mm256_set1_pd(period.x));
            let (hy, py) = (_mm256_set1_pd(half.y), _mm256_set1_pd(period.y));
            let r2 = _mm256_set1_pd(self.r2);
            let me = _mm_set1_epi32(self.i as i32);
            // Lane-wise minimum image, as `MinImage::min_image`.
            let image = |d: __m256d, h: __m256d, p: __m256d| {
                let nh = _mm256_sub_pd(_mm256_setzero_pd(), h);
                let up = _mm256_cmp_pd::<_CMP_GT_OQ>(d, h);
                let down = _mm256_cmp_pd::<_CMP_LT_OQ>(d, nh);
                let e = _mm256_blendv_pd(d, _mm256_add_pd(d, p), down);
                _mm256_blendv_pd(e, _mm256_sub_pd(d, p), up)
            };
            let test4 = |c: &[u32; 4], w: &mut usize| {
                let top = c[0].max(c[1]).max(c[2]).max(c[3]);
                assert!((top as usize) < n, "neighbour candidate out of range");
                let load = |j: u32| _mm_loadu_pd(pos.add(2 * j as usize));
                // [x_a y_a x_b y_b] and [x_c y_c x_d y_d] → x and y lanes.
                let ab = _mm256_insertf128_pd::<1>(_mm256_castpd128_pd256(load(c[0])), load(c[2]));
                let cd = _mm256_insertf128_pd::<1>(_mm256_castpd128_pd256(load(c[1])), load(c[3]));
                let xs = _mm256_unpacklo_pd(ab, cd);
                let ys = _mm256_unpackhi_pd(ab, cd);
                let dx = image(_mm256_sub_pd(xi, xs), hx, px);
                let dy = image(_mm256_sub_pd(yi, ys), hy, py);
                let d2 = _mm256_add_pd(_mm256_mul_pd(dx, dx), _mm256_mul_pd(dy, dy));
                let near = _mm256_movemask_pd(_mm256_cmp_pd::<_CMP_LT_OQ>(d2, r2)) as usize;
                let idx = _mm_loadu_si128(c.as_ptr().cast());
                let me_mask = _mm_movemask_ps(_mm_castsi128_ps(_mm_cmpeq_epi32(idx, me))) as usize;
                let keep = near & !me_mask;
                let packed = _mm_shuffle_epi8(idx, _mm_loadu_si128(PACK[keep].as_ptr().cast()));
                _mm_storeu_si128(base.add(*w).cast(), packed);
                *w += keep.count_ones() as usize;
            };
            for c in &mut chunks {
                test4(&[c[0], c[1], c[2], c[3]], &mut w);
            }
            let r = chunks.remainder();
            if !r.is_empty() {
                // Padded with `i` itself, which the test never keeps.
                let l = r.len() - 1;
                let pad = |k: usize| if k <= l { r[k] } else { self.i };
                test4(&[pad(0), pad(1), pad(2), self.i], &mut w);
            }
            self.rows.set_len(start + w);
        }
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

/// `PACK[m]`: the byte shuffle that moves the 32-bit lanes whose bits are
/// set in `m` to the front, in order (the other bytes are zeroed).
#[cfg(target_arch = "x86_64")]
static PACK: [[u8; 16]; 16] = {
    let mut t = [[0x80u8; 16]; 16];
    let mut m = 0;
    while m < 16 {
        let mut out = 0;
        let mut lane = 0;
        while lane < 4 {
            if m & (1 << lane) != 0 {
                let mut b = 0;
                while b < 4 {
                    t[m][4 * out + b] = (4 * lane + b) as u8;
                    b += 1;
                }
                out += 1;
            }
            lane += 1;
        }
        m += 1;
    }
    t
};

#[cfg(test)]
mod tests {
    use super::Row;
    use crate::Domain;
    use glam::DVec2;

    /// The kept candidates of `i` by one path.
    fn kept(x: &[DVec2], domain: &Domain, r: f64, i: usize, cands: &[u32], simd: bool) -> Vec<u32> {
        let (mut rows, mut buf) = (Vec::new(), Vec::new());
        let mut row = Row {
            rows: &mut rows,
            buf: &mut buf,
            positions: x,
            image: domain.image(),
            xi: x[i],
            i: i as u32,
            r2: r * r,
        };
        if simd {
            #[cfg(target_arch = "x86_64")]
            if std::is_x86_feature_detected!("avx2") {
                // SAFETY: AVX2 checked; candidates are indices into `x`.
                unsafe { row.offer_avx2(cands) };
                return rows;
            }
        }
        row.offer_scalar(cands);
        rows
    }

    #[test]
    fn four_at_a_time_keeps_what_one_at_a_time_keeps() {
        // Points on a coarse lattice (so many distances tie exactly with
        // the radius) plus random ones, periodic in x, open in y; every
        // candidate list length from 0 to 11, the particle itself included.
        let domain = Domain::new(DVec2::ZERO, DVec2::new(1.0, 1.0), [true, false]);
        let mut s = 5u64;
        let mut rnd = || {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (s >> 11) as f64 / (1u64 << 53) as f64
        };
        // Spacing 1/8 and radius 1/4: exact distances equal to the radius.
        let mut x: Vec<DVec2> = (0..64)
            .map(|k| DVec2::new((k % 8) as f64 * 0.125, (k / 8) as f64 * 0.125))
            .collect();
        x.extend((0..200).map(|_| DVec2::new(rnd(), rnd())));
        let r = 0.25;
        let mut compared = 0;
        for i in 0..x.len() {
            for len in 0..12 {
                let cands: Vec<u32> = (0..len)
                    .map(|k| ((i + 1 + 7 * k) % x.len()) as u32)
                    .chain(std::iter::once(i as u32))
                    .collect();
                let a = kept(&x, &domain, r, i, &cands, false);
                let b = kept(&x, &domain, r, i, &cands, true);
                assert_eq!(a, b, "particle {i}, {len} candidates");
                compared += a.len();
            }
            // Every point a candidate (the exact ties of the lattice).
            let all: Vec<u32> = (0..x.len() as u32).collect();
            assert_eq!(
                kept(&x, &domain, r, i, &all, false),
                kept(&x, &domain, r, i, &all, true),
                "particle {i}, every point"
            );
        }
        assert!(compared > 1000, "the test keeps candidates: {compared}");
    }
}
