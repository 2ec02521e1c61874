//! The `sph` driver: scene files, the step loop, probes, outputs and plots.
//!
//! The data flow of one run: a RON scene is parsed and validated
//! ([`scene`]), built into a [`sim::Simulation`] (particles on a lattice,
//! walls, the physics terms the scene enables), stepped, measured by the
//! [`probes`] and written by [`output`] — every file atomically.
#![warn(missing_docs)]

pub mod cases;
pub mod checkpoint;
pub mod fit;
pub mod output;
pub mod overrides;
pub mod probes;
pub mod reference;
pub mod run;
pub mod scene;
pub mod sim;
pub mod validate;

pub use run::{RunError, RunOptions, Summary, resume, run};

/// A hash of the source of the crates that decide a run's result and of
/// `Cargo.lock` (see `build.rs`): written into every `summary.json`, and
/// part of the key under which `cargo xtask sweep` keeps finished runs, so
/// a code change re-runs them.
pub const SOURCE_HASH: &str = env!("SPH_SOURCE_HASH");
pub use scene::{Scene, SceneError};
pub use sim::Simulation;

/// Exit code of a refused scene or bad command line.
pub const EXIT_BAD_INPUT: i32 = 2;
/// Exit code of a run that failed while stepping.
pub const EXIT_SIMULATION: i32 = 3;
/// Exit code of an I/O failure.
pub const EXIT_IO: i32 = 1;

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
        return std::fs::read_to_string(path)
            .map(|t| (t, arg.to_string()))
            .map_err(|e| SceneError::Io {
                file: arg.to_string(),
                message: e.to_string(),
            });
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
