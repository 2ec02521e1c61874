//! The process around a run: its exit codes, the worker threads it may
//! take, and the stop a signal asks for.

/// Exit code of a refused scene or bad command line.
pub const EXIT_BAD_INPUT: i32 = 2;
/// Exit code of a run that failed while stepping.
pub const EXIT_SIMULATION: i32 = 3;
/// Exit code of an I/O failure.
pub const EXIT_IO: i32 = 1;
/// Exit code of a run stopped by SIGINT or SIGTERM (after writing its
/// outputs so far, with status `interrupted`, and a checkpoint).
pub const EXIT_INTERRUPTED: i32 = 130;
/// The most worker threads `--threads` accepts, per core.
pub const MAX_THREADS_PER_CORE: usize = 4;

static STOP: std::sync::atomic::AtomicBool = std::sync::atomic::AtomicBool::new(false);

/// Asks every run in this process to stop cleanly at the end of its
/// current step (the `sph` binary calls it on SIGINT and SIGTERM).
pub fn request_stop() {
    STOP.store(true, std::sync::atomic::Ordering::SeqCst);
}

/// Whether [`request_stop`] was called.
pub fn stop_requested() -> bool {
    STOP.load(std::sync::atomic::Ordering::Relaxed)
}

/// Withdraws a stop asked for by [`request_stop`], so that a process that
/// goes on after an interrupted run (a Python interpreter) can start another.
pub fn clear_stop() {
    STOP.store(false, std::sync::atomic::Ordering::SeqCst);
}
