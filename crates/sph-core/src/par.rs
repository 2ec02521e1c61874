//! The one switch between rayon and sequential per-particle loops.

/// Calls `f(i, &mut out[i])` for every element; on rayon's pool with the
/// `parallel` feature. Each call writes only its own element.
#[cfg(feature = "parallel")]
#[inline]
pub(crate) fn for_each_mut<T: Send>(out: &mut [T], f: impl Fn(usize, &mut T) + Sync + Send) {
    use rayon::prelude::*;
    out.par_iter_mut()
        .with_min_len(256)
        .enumerate()
        .for_each(|(i, o)| f(i, o));
}

/// Sequential fallback without the `parallel` feature.
#[cfg(not(feature = "parallel"))]
#[inline]
pub(crate) fn for_each_mut<T: Send>(out: &mut [T], f: impl Fn(usize, &mut T) + Sync + Send) {
    out.iter_mut().enumerate().for_each(|(i, o)| f(i, o));
}

/// Two outputs at once (same contract as [`for_each_mut`]).
#[cfg(feature = "parallel")]
#[inline]
pub(crate) fn for_each_mut2<A: Send, B: Send>(
    a: &mut [A],
    b: &mut [B],
    f: impl Fn(usize, &mut A, &mut B) + Sync + Send,
) {
    use rayon::prelude::*;
    a.par_iter_mut()
        .zip(b.par_iter_mut())
        .with_min_len(256)
        .enumerate()
        .for_each(|(i, (x, y))| f(i, x, y));
}

/// Sequential fallback without the `parallel` feature.
#[cfg(not(feature = "parallel"))]
#[inline]
pub(crate) fn for_each_mut2<A: Send, B: Send>(
    a: &mut [A],
    b: &mut [B],
    f: impl Fn(usize, &mut A, &mut B) + Sync + Send,
) {
    a.iter_mut()
        .zip(b.iter_mut())
        .enumerate()
        .for_each(|(i, (x, y))| f(i, x, y));
}

/// `f(i, &mut a[i], &mut b[i])` for every `i`, reducing the results with
/// `op` (which must be associative and commutative for the answer not to
/// depend on the thread count: maxima and logical ands are).
#[inline]
pub(crate) fn zip2_reduce<A: Send, B: Send, R: Copy + Send + Sync>(
    a: &mut [A],
    b: &mut [B],
    id: R,
    op: impl Fn(R, R) -> R + Sync + Send,
    f: impl Fn(usize, &mut A, &mut B) -> R + Sync + Send,
) -> R {
    #[cfg(feature = "parallel")]
    {
        use rayon::prelude::*;
        (a, b)
            .into_par_iter()
            .with_min_len(256)
            .enumerate()
            .map(|(i, (a, b))| f(i, a, b))
            .reduce(|| id, &op)
    }
    #[cfg(not(feature = "parallel"))]
    {
        a.iter_mut()
            .zip(b.iter_mut())
            .enumerate()
            .fold(id, |acc, (i, (a, b))| op(acc, f(i, a, b)))
    }
}

/// As [`zip2_reduce`] over four slices.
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
    #[cfg(feature = "parallel")]
    {
        use rayon::prelude::*;
        (a, b, c, d)
            .into_par_iter()
            .with_min_len(256)
            .enumerate()
            .map(|(i, (a, b, c, d))| f(i, a, b, c, d))
            .reduce(|| id, &op)
    }
    #[cfg(not(feature = "parallel"))]
    {
        a.iter_mut()
            .zip(b.iter_mut())
            .zip(c.iter_mut())
            .zip(d.iter_mut())
            .enumerate()
            .fold(id, |acc, (i, (((a, b), c), d))| op(acc, f(i, a, b, c, d)))
    }
}

/// As [`zip2_reduce`] over five slices.
#[inline]
#[allow(clippy::too_many_arguments)]
pub(crate) fn zip5_reduce<A: Send, B: Send, C: Send, D: Send, E: Send, R: Copy + Send + Sync>(
    a: &mut [A],
    b: &mut [B],
    c: &mut [C],
    d: &mut [D],
    e: &mut [E],
    id: R,
    op: impl Fn(R, R) -> R + Sync + Send,
    f: impl Fn(usize, &mut A, &mut B, &mut C, &mut D, &mut E) -> R + Sync + Send,
) -> R {
    #[cfg(feature = "parallel")]
    {
        use rayon::prelude::*;
        (a, b, c, d, e)
            .into_par_iter()
            .with_min_len(256)
            .enumerate()
            .map(|(i, (a, b, c, d, e))| f(i, a, b, c, d, e))
            .reduce(|| id, &op)
    }
    #[cfg(not(feature = "parallel"))]
    {
        a.iter_mut()
            .zip(b.iter_mut())
            .zip(c.iter_mut())
            .zip(d.iter_mut())
            .zip(e.iter_mut())
            .enumerate()
            .fold(id, |acc, (i, ((((a, b), c), d), e))| {
                op(acc, f(i, a, b, c, d, e))
            })
    }
}
