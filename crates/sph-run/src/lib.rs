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
pub mod checkpoint;
pub mod expr;
pub mod fields;
pub mod fill;
pub mod fit;
pub mod hash;
pub mod initial;
pub mod motion;
pub mod outdir;
pub mod output;
pub mod overrides;
pub mod plan;
pub mod plots;
pub mod probes;
pub mod read;
pub mod reference;
pub mod run;
pub mod scene;
pub mod sim;
pub mod validate;
pub mod viscosity;
pub mod writer;

pub use hash::{Fnv1a, SOURCE_HASH, fnv1a};
pub use run::{RunError, RunOptions, Status, Summary, resume, run};

pub use scene::{Scene, SceneError};
pub use sim::Simulation;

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

/// The largest scene file read (bytes).
pub const MAX_SCENE_BYTES: u64 = 16 << 20;

/// Reads a scene given on the command line: a file path, or the name of a
/// built-in case; `None` is the default case. Returns the text and the name
/// errors should use.
pub fn read_scene_source(arg: Option<&str>) -> Result<(String, String), SceneError> {
    let Some(arg) = arg else {
        let text = cases::get(cases::DEFAULT).expect("default case exists");
        return Ok((text.to_string(), format!("<built-in {}>", cases::DEFAULT)));
    };
    let path = std::path::Path::new(arg);
    if path.exists() {
        let err = |message: String| SceneError::Io {
            file: arg.to_string(),
            message,
        };
        let meta = std::fs::metadata(path).map_err(|e| err(e.to_string()))?;
        if !meta.is_file() {
            return Err(err(
                "not a regular file (a scene is read from a file)".into()
            ));
        }
        if meta.len() > MAX_SCENE_BYTES {
            return Err(err(format!(
                "{} bytes is more than the {MAX_SCENE_BYTES} a scene file may hold",
                meta.len()
            )));
        }
        use std::io::Read;
        let mut text = String::new();
        std::fs::File::open(path)
            .and_then(|f| f.take(MAX_SCENE_BYTES + 1).read_to_string(&mut text))
            .map_err(|e| err(e.to_string()))?;
        if text.len() as u64 > MAX_SCENE_BYTES {
            return Err(err(format!(
                "more than the {MAX_SCENE_BYTES} bytes a scene file may hold"
            )));
        }
        return Ok((text, arg.to_string()));
    }
    if let Some(text) = cases::get(arg) {
        return Ok((text.to_string(), format!("<built-in {arg}>")));
    }
    let names: Vec<&str> = cases::CASES.iter().map(|c| c.0).collect();
    Err(SceneError::Io {
        file: arg.to_string(),
        message: format!(
            "no such file, and not a built-in case ({})",
            names.join(", ")
        ),
    })
}
