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
