//! The `sph` driver: scene files, the step loop, probes, outputs and plots.
//!
//! The data flow of one run: a RON scene is parsed and validated
//! ([`scene`]), built into a [`sim::Simulation`] (particles on a lattice,
//! walls, the physics terms the scene enables), stepped, measured by the
//! [`probes`] and written by [`output`] — every file atomically.
//!
//! Build a scene, step it, read a result: the Morris et al. (1997)
//! Poiseuille benchmark at 300 particles, first stepped by hand, then run
//! whole with its outputs and its error against the analytic start-up flow.
//!
//! ```
//! use sph_run::{RunOptions, Scene, Simulation, cases, scene::Resolution};
//!
//! let mut scene = Scene::parse(cases::get("poiseuille").unwrap(), "poiseuille").unwrap();
//! scene.resolution = Resolution::Particles(300);
//! scene.time.end = 0.2;
//!
//! // Step by hand: the liquid starts at rest and the body force drives it.
//! let mut sim = Simulation::new(&scene).unwrap();
//! while sim.time < 0.05 {
//!     sim.step(0.05).unwrap();
//! }
//! let mean_u = sim.particles.v.iter().map(|v| v.x).sum::<f64>() / sim.particles.len() as f64;
//! assert!(mean_u > 0.0 && mean_u < sim.derived.expected_peak.unwrap());
//!
//! // Or run it whole: every output is written, and the summary holds the
//! // error at the particles against the analytic solution.
//! let out = std::env::temp_dir().join(format!("sph-doc-{}", std::process::id()));
//! let summary = sph_run::run(&scene, &RunOptions { out: out.clone(), ..Default::default() }).unwrap();
//! let err = summary.reference_errors.unwrap();
//! assert!(err.l2 < 0.02, "L2 {}", err.l2);
//! assert!(out.join("profile.csv").is_file());
//! std::fs::remove_dir_all(&out).unwrap();
//! ```
#![forbid(unsafe_code)]
#![warn(missing_docs)]

pub mod calibration;
pub mod cases;
pub mod cavity;
pub mod check;
pub mod checkpoint;
pub mod cylinder_channel;
pub mod expr;
pub mod fields;
pub mod fill;
pub mod fit;
pub mod hash;
pub mod initial;
pub mod load;
pub mod motion;
pub mod open;
pub mod outdir;
pub mod output;
pub mod overrides;
pub mod plan;
pub mod plots;
pub mod probes;
pub mod process;
pub mod read;
pub mod reference;
pub mod run;
pub mod scene;
pub mod sim;
pub mod validate;
pub mod viscosity;
pub mod writer;

pub use hash::{Fnv1a, SOURCE_HASH, fnv1a};
pub use load::{MAX_SCENE_BYTES, read_scene_source};
pub use process::{
    EXIT_BAD_INPUT, EXIT_INTERRUPTED, EXIT_IO, EXIT_SIMULATION, MAX_THREADS_PER_CORE, clear_stop,
    request_stop, stop_requested,
};
pub use run::{Finished, RunError, RunOptions, Status, Stepper, Summary, resume, run};

pub use scene::{Scene, SceneError};
pub use sim::Simulation;
