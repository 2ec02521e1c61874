//! Studies made of many runs of the `sph` driver.
//!
//! - [`sweep`]: the paper's study over particle counts, crossed with
//!   neighbour strategies, wall models and viscosity models; resumable,
//!   shardable, with a report.
//! - [`calibrate`]: the cheapest particle count that reproduces a reference
//!   run, with a scene parameter fitted per count (the paper's hand tuning
//!   of the artificial viscosity, done by a minimiser).
//! - [`bench`](mod@bench): throughput, phase times and memory of the step loop.
//! - [`stress`]: deliberately hard runs and the stable region.
//! - [`timestep`]: the transient error of each viscous scheme against the
//!   time step, and its observed order.
//! - [`validation`]: every case with an analytic reference over counts,
//!   wall models and kernels: the tables of `docs/validation.md`.
//!
//! The sweep's observed convergence order, from `(particles, error)` pairs:
//! an error that falls as `dx²` (`dx ∝ N^(-1/2)`) has order 2.
//!
//! ```
//! let pts: Vec<(f64, f64)> = [300.0, 1000.0, 3000.0].iter().map(|&n| (n, 0.5 / n)).collect();
//! let p = xtask::sweep::observed_order(&pts).unwrap();
//! assert!((p - 2.0).abs() < 1e-9);
//! ```
#![forbid(unsafe_code)]
#![warn(missing_docs)]

pub mod bench;
pub mod calibrate;
pub mod cavity_reference;
pub mod jobs;
pub mod models;
pub mod plot;
pub mod stress;
pub mod sweep;
pub mod timestep;
pub mod validation;

/// Prints a line to standard output. A line nobody can read (the reader
/// has gone, the disk that holds the output is full) is dropped: a study's
/// progress line is not worth a panic.
#[macro_export]
macro_rules! say {
    ($($t:tt)*) => {{
        use std::io::Write as _;
        let _ = writeln!(std::io::stdout(), $($t)*);
    }};
}

/// [`say!`] to standard error.
#[macro_export]
macro_rules! say_err {
    ($($t:tt)*) => {{
        use std::io::Write as _;
        let _ = writeln!(std::io::stderr(), $($t)*);
    }};
}
