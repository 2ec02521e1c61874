//! The one switch between rayon and sequential per-particle loops.

use crate::lanes::{AnyLanes, half_of, sum_of, sums2_of};
use sph_neighbors::NeighborList;

/// Calls `f(i, &mut out[i])` for every element; on rayon's pool with the
/// `parallel` feature. Each call writes only its own element.
///
/// The pool may split the elements down to [`ITEM_GRAIN`] a piece: the
/// callers' elements are mostly a neighbour sum each (a wall particle's
/// extrapolation, an operator row), and a few hundred of them, under two
/// walls of a small scene, must still reach both threads.
#[cfg(feature = "parallel")]
#[inline]
pub(crate) fn for_each_mut<T: Send>(out: &mut [T], f: impl Fn(usize, &mut T) + Sync + Send) {
    use rayon::prelude::*;
    out.par_iter_mut()
        .with_min_len(ITEM_GRAIN)
        .enumerate()
        .for_each(|(i, o)| f(i, o));
}

/// Sequential fallback without the `parallel` feature.
#[cfg(not(feature = "parallel"))]
#[inline]
pub(crate) fn for_each_mut<T: Send>(out: &mut [T], f: impl Fn(usize, &mut T) + Sync + Send) {
    out.iter_mut().enumerate().for_each(|(i, o)| f(i, o));
}

/// Calls `f(i, &mut out[i])` for every element, each element a piece of
/// work of its own (a batch of particles); on rayon's pool with the
/// `parallel` feature.
#[cfg(feature = "parallel")]
#[inline]
pub(crate) fn for_each_piece_mut<T: Send>(out: &mut [T], f: impl Fn(usize, &mut T) + Sync + Send) {
    use rayon::prelude::*;
    out.par_iter_mut().enumerate().for_each(|(i, o)| f(i, o));
}

/// Sequential fallback without the `parallel` feature.
#[cfg(not(feature = "parallel"))]
#[inline]
pub(crate) fn for_each_piece_mut<T: Send>(out: &mut [T], f: impl Fn(usize, &mut T) + Sync + Send) {
    out.iter_mut().enumerate().for_each(|(i, o)| f(i, o));
}

/// The largest of `f(i)` over `0..n` (and `0.0`); on rayon's pool with the
/// `parallel` feature. A maximum does not depend on the order it is taken
/// in, so neither does the answer on the thread count.
#[cfg(feature = "parallel")]
#[inline]
pub(crate) fn max_of(n: usize, f: impl Fn(usize) -> f64 + Sync + Send) -> f64 {
    use rayon::prelude::*;
    (0..n)
        .into_par_iter()
        .with_min_len(ITEM_GRAIN)
        .map(f)
        .reduce(|| 0.0, f64::max)
}

/// Sequential fallback without the `parallel` feature.
#[cfg(not(feature = "parallel"))]
#[inline]
pub(crate) fn max_of(n: usize, f: impl Fn(usize) -> f64 + Sync + Send) -> f64 {
    (0..n).map(f).fold(0.0, f64::max)
}

/// `f(i, &mut a[i], &mut b[i], &mut c[i], &mut d[i])` for every `i`,
/// reducing the results with `op` (which must be associative and
/// commutative for the answer not to depend on the thread count: maxima
/// and logical ands are).
///
/// For per-particle work without neighbours (a kick, a drift, the
/// equation of state, a contact projection): below
/// [`LIGHT_PARALLEL_MIN`] elements the pass runs on the calling thread,
/// where handing half of it to another would cost more than it saves.
#[inline]
pub(crate) fn zip4_reduce<A: Send, B: Send, C: Send, D: Send, R: Copy + Send + Sync>(
    a: &mut [A],
    b: &mut [B],
    c: &mut [C],
    d: &mut [D],
    id: R,
    op: impl Fn(R, R) -> R + Sync + Send,
    f: impl Fn(usize, &mut A, &mut B, &mut C, &mut D) -> R + Sync + Send,
) -> R {
    // Chunks folded by a plain loop, whose running value stays in
    // registers (rayon's per-element map and reduce kept it in memory, a
    // store and a load per particle on the critical path).
    let lens = [a.len(), b.len(), c.len(), d.len()];
    assert!(
        lens.iter().all(|&l| l == lens[0]),
        "slices of unequal length"
    );
    let chunk = |k: usize, a: &mut [A], b: &mut [B], c: &mut [C], d: &mut [D]| -> R {
        let base = k * ROW_CHUNK;
        let mut acc = id;
        for (q, (((a, b), c), d)) in a
            .iter_mut()
            .zip(b.iter_mut())
            .zip(c.iter_mut())
            .zip(d.iter_mut())
            .enumerate()
        {
            acc = op(acc, f(base + q, a, b, c, d));
        }
        acc
    };
    #[cfg(feature = "parallel")]
    if lens[0] >= LIGHT_PARALLEL_MIN {
        use rayon::prelude::*;
        return (
            a.par_chunks_mut(ROW_CHUNK),
            b.par_chunks_mut(ROW_CHUNK),
            c.par_chunks_mut(ROW_CHUNK),
            d.par_chunks_mut(ROW_CHUNK),
        )
            .into_par_iter()
            .enumerate()
            .map(|(k, (a, b, c, d))| chunk(k, a, b, c, d))
            .reduce(|| id, &op);
    }
    a.chunks_mut(ROW_CHUNK)
        .zip(b.chunks_mut(ROW_CHUNK))
        .zip(c.chunks_mut(ROW_CHUNK))
        .zip(d.chunks_mut(ROW_CHUNK))
        .enumerate()
        .fold(id, |acc, (k, (((a, b), c), d))| {
            op(acc, chunk(k, a, b, c, d))
        })
}

/// [`zip4_reduce`] over three slices.
#[inline]
pub(crate) fn zip3_reduce<A: Send, B: Send, C: Send, R: Copy + Send + Sync>(
    a: &mut [A],
    b: &mut [B],
    c: &mut [C],
    id: R,
    op: impl Fn(R, R) -> R + Sync + Send,
    f: impl Fn(usize, &mut A, &mut B, &mut C) -> R + Sync + Send,
) -> R {
    let mut units = vec![(); a.len()];
    zip4_reduce(a, b, c, &mut units, id, op, |i, a, b, c, _| f(i, a, b, c))
}

/// [`zip4_reduce`] over two slices.
#[inline]
pub(crate) fn zip2_reduce<A: Send, B: Send, R: Copy + Send + Sync>(
    a: &mut [A],
    b: &mut [B],
    id: R,
    op: impl Fn(R, R) -> R + Sync + Send,
    f: impl Fn(usize, &mut A, &mut B) -> R + Sync + Send,
) -> R {
    let mut units = vec![(); a.len()];
    zip3_reduce(a, b, &mut units, id, op, |i, a, b, _| f(i, a, b))
}

/// [`zip4_reduce`] over one slice.
#[inline]
pub(crate) fn reduce_mut<A: Send, R: Copy + Send + Sync>(
    a: &mut [A],
    id: R,
    op: impl Fn(R, R) -> R + Sync + Send,
    f: impl Fn(usize, &mut A) -> R + Sync + Send,
) -> R {
    let mut units = vec![(); a.len()];
    zip2_reduce(a, &mut units, id, op, |i, a, _| f(i, a))
}

/// The fewest elements [`for_each_mut`] and [`max_of`] hand the pool in
/// one piece.
const ITEM_GRAIN: usize = 32;

/// The fewest elements [`zip4_reduce`] splits across the pool: at a few
/// nanoseconds an element, a pass over fewer lasts about as long as a
/// hand-off between two threads.
const LIGHT_PARALLEL_MIN: usize = 4096;

/// The chunk length of the row-pair passes: a multiple of two, so that
/// every chunk but the last holds whole pairs of particles.
const ROW_CHUNK: usize = 256;

/// The most particles a pass takes by half rows ([`half_rows`]): beyond,
/// the sums of every particle ([`crate::lanes::RowSumBase::Acc`], up to
/// 24 bytes each) would add to the memory bound of a large scene.
const HALF_ROWS_MAX: usize = 1 << 18;

/// Whether the pair passes take each pair once for both particles
/// ([`crate::lanes::half_row`]): when they run on one thread (the pool has
/// one, or the build has no `parallel` feature) over at most
/// `HALF_ROWS_MAX` particles, unless the environment variable
/// `SPH_FULL_ROWS` is set (to anything but empty or `0`: for benchmarks of
/// the difference; the results are the same either way).
pub(crate) fn half_rows(n: usize) -> bool {
    use std::sync::OnceLock;
    static FULL: OnceLock<bool> = OnceLock::new();
    let full = *FULL.get_or_init(|| {
        std::env::var_os("SPH_FULL_ROWS").is_some_and(|v| !v.is_empty() && v != "0")
    });
    #[cfg(feature = "parallel")]
    let one_thread = rayon::current_num_threads() == 1;
    #[cfg(not(feature = "parallel"))]
    let one_thread = true;
    one_thread && !full && n <= HALF_ROWS_MAX
}

macro_rules! rows_reduce {
    ($(#[$doc:meta])* $name:ident; $($s:ident: $t:ident),+) => {
        $(#[$doc])*
        #[inline]
        #[allow(clippy::too_many_arguments)]
        pub(crate) fn $name<S: AnyLanes + Sync, $($t: Send,)+ R: Copy + Send + Sync>(
            $($s: &mut [$t],)+
            sum: &S,
            list: &NeighborList,
            id: R,
            op: impl Fn(R, R) -> R + Sync + Send,
            f: impl Fn(usize, S::Acc, $(&mut $t,)+) -> R + Sync + Send,
        ) -> R
        where
            S::Acc: Send,
        {
            let lens = [$($s.len(),)+];
            assert!(lens.iter().all(|&l| l == lens[0]), "slices of unequal length");
            if half_rows(lens[0]) {
                // One particle after another, each pair once for both.
                let mut others: Vec<S::Acc> = (0..lens[0]).map(|i| sum.start(i)).collect();
                let mut acc = id;
                for i in 0..lens[0] {
                    let x = half_of(sum, list, i, &mut others);
                    acc = op(acc, f(i, x, $(&mut $s[i],)+));
                }
                return acc;
            }
            let chunk = |c: usize, $($s: &mut [$t],)+| -> R {
                let base = c * ROW_CHUNK;
                let len = [$($s.len(),)+][0];
                let mut acc = id;
                let mut k = 0;
                while k + 1 < len {
                    let (x0, x1) = sums2_of(sum, list, base + k, base + k + 1);
                    acc = op(acc, f(base + k, x0, $(&mut $s[k],)+));
                    acc = op(acc, f(base + k + 1, x1, $(&mut $s[k + 1],)+));
                    k += 2;
                }
                if k < len {
                    acc = op(acc, f(base + k, sum_of(sum, list, base + k), $(&mut $s[k],)+));
                }
                acc
            };
            #[cfg(feature = "parallel")]
            {
                use rayon::prelude::*;
                ($($s.par_chunks_mut(ROW_CHUNK),)+)
                    .into_par_iter()
                    .enumerate()
                    .map(|(c, ($($s,)+))| chunk(c, $($s,)+))
                    .reduce(|| id, &op)
            }
            #[cfg(not(feature = "parallel"))]
            {
                rows_reduce!(@seq chunk, id, op; $($s),+)
            }
        }
    };
    (@seq $chunk:ident, $id:ident, $op:ident; $a:ident) => {
        $a.chunks_mut(ROW_CHUNK)
            .enumerate()
            .fold($id, |acc, (c, $a)| $op(acc, $chunk(c, $a)))
    };
    (@seq $chunk:ident, $id:ident, $op:ident; $a:ident, $b:ident) => {
        $a.chunks_mut(ROW_CHUNK)
            .zip($b.chunks_mut(ROW_CHUNK))
            .enumerate()
            .fold($id, |acc, (c, ($a, $b))| $op(acc, $chunk(c, $a, $b)))
    };
    (@seq $chunk:ident, $id:ident, $op:ident; $a:ident, $b:ident, $c:ident) => {
        $a.chunks_mut(ROW_CHUNK)
            .zip($b.chunks_mut(ROW_CHUNK))
            .zip($c.chunks_mut(ROW_CHUNK))
            .enumerate()
            .fold($id, |acc, (k, (($a, $b), $c))| $op(acc, $chunk(k, $a, $b, $c)))
    };
    (@seq $chunk:ident, $id:ident, $op:ident; $a:ident, $b:ident, $c:ident, $d:ident) => {
        $a.chunks_mut(ROW_CHUNK)
            .zip($b.chunks_mut(ROW_CHUNK))
            .zip($c.chunks_mut(ROW_CHUNK))
            .zip($d.chunks_mut(ROW_CHUNK))
            .enumerate()
            .fold($id, |acc, (k, ((($a, $b), $c), $d))| $op(acc, $chunk(k, $a, $b, $c, $d)))
    };
    (@seq $chunk:ident, $id:ident, $op:ident; $a:ident, $b:ident, $c:ident, $d:ident, $e:ident) => {
        $a.chunks_mut(ROW_CHUNK)
            .zip($b.chunks_mut(ROW_CHUNK))
            .zip($c.chunks_mut(ROW_CHUNK))
            .zip($d.chunks_mut(ROW_CHUNK))
            .zip($e.chunks_mut(ROW_CHUNK))
            .enumerate()
            .fold($id, |acc, (k, (((($a, $b), $c), $d), $e))| {
                $op(acc, $chunk(k, $a, $b, $c, $d, $e))
            })
    };
}

rows_reduce!(
    /// As [`rows_reduce2`] over one slice.
    rows_reduce1; a: A
);
rows_reduce!(
    /// `f(i, sum_i, &mut a[i], &mut b[i])` for every `i`, reduced with `op`
    /// (associative and commutative), where `sum_i` is particle `i`'s
    /// neighbour sum `sum` over its row of `list`
    /// ([`crate::lanes::row_sum`]). On several threads, chunks of whole
    /// pairs of particles go to the pool, each pair's rows walked side by
    /// side ([`crate::lanes::row_sums2`]); on one, the particles are taken
    /// in order by half rows ([`half_rows`], [`crate::lanes::half_row`]).
    /// Every sum, and therefore every result, is the same bit for bit
    /// either way and whichever way the chunks are cut.
    rows_reduce2; a: A, b: B
);
rows_reduce!(
    /// As [`rows_reduce2`] over three slices.
    rows_reduce3; a: A, b: B, c: C
);
rows_reduce!(
    /// As [`rows_reduce2`] over four slices.
    rows_reduce4; a: A, b: B, c: C, d: D
);
rows_reduce!(
    /// As [`rows_reduce2`] over five slices.
    rows_reduce5; a: A, b: B, c: C, d: D, e: E
);
