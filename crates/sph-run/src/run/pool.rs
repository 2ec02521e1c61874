//! Where a run's loop runs: on a worker of rayon's pool, with the pool's
//! other workers kept awake between the step's parallel passes.

use std::time::Instant;

/// Runs `f` on a worker of rayon's pool (here, if this thread is one), so
/// that each parallel pass starts without handing work across threads
/// (which otherwise costs a context switch per pass).
pub(crate) fn on_a_worker<R: Send>(f: impl FnOnce() -> R + Send) -> R {
    if rayon::current_thread_index().is_some() {
        f()
    } else {
        let mut result = None;
        rayon::scope(|_| result = Some(f()));
        result.expect("the scope ran the closure")
    }
}

/// Runs `f` (on a worker of rayon's pool) while the pool's other workers
/// wait for work awake, looking for it without going to sleep.
///
/// A step is three or four parallel passes with a little serial work
/// between them; at a few thousand particles each pass lasts tens of
/// microseconds, and a worker that fell asleep between two passes costs a
/// wake-up (a context switch) per pass, which at that size costs as much
/// as the second thread gains. Only where every thread has a core of its
/// own; an idle waiter also yields to the operating system, so other
/// processes still get their turn. Results do not depend on it (the passes
/// are the same; only who runs them changes).
pub(crate) fn with_workers_awake<R>(f: impl FnOnce() -> R) -> R {
    use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
    let others = rayon::current_num_threads().saturating_sub(1);
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    if others == 0 || others + 1 > cores || rayon::current_thread_index().is_none() {
        return f();
    }
    let stop = AtomicBool::new(false);
    let started = AtomicUsize::new(0);
    /// Tells the waiters to stop when dropped, so a panic in `f` cannot
    /// leave the scope waiting for them forever.
    struct Stop<'a>(&'a AtomicBool);
    impl Drop for Stop<'_> {
        fn drop(&mut self) {
            self.0.store(true, Ordering::Release);
        }
    }
    let mut out = None;
    rayon::in_place_scope(|s| {
        let guard = Stop(&stop);
        for _ in 0..others {
            s.spawn(|_| {
                started.fetch_add(1, Ordering::AcqRel);
                while !stop.load(Ordering::Acquire) {
                    if rayon::yield_now() != Some(rayon::Yield::Executed) {
                        std::thread::yield_now();
                    }
                }
            });
        }
        // Wait (a bounded time, running nothing ourselves: this thread
        // must not start a waiter) for the waiters to be taken up. If some
        // worker is busy elsewhere (another run in this process), go on
        // without holding any of them.
        let t0 = Instant::now();
        while started.load(Ordering::Acquire) < others && t0.elapsed().as_millis() < 20 {
            std::hint::spin_loop();
        }
        if started.load(Ordering::Acquire) < others {
            stop.store(true, Ordering::Release);
        }
        out = Some(f());
        drop(guard);
    });
    out.expect("the scope ran the closure")
}
