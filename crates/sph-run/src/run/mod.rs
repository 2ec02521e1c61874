//! One run from a scene to its output folder: the step loop, with the
//! observers that watch it (`observers`), the checkpoints it writes
//! (`checkpoints`) and the summary it ends with (`summary`); and its stop
//! rules alone, for stepping by hand ([`Stepper`]).

mod checkpoints;
pub(crate) mod observers;
mod pool;
mod stepper;
mod summary;

pub use crate::probes::{ReferenceErrors, WallSample};
pub use observers::cylinder_array::ArrayDrag;
pub use observers::cylinder_channel::{BenchmarkComparison, CylinderChannelResult};
pub use observers::errors::reference_errors;
pub use observers::open_flow::{DevelopedChannel, OpenFlux};
pub use observers::outputs;
pub use observers::taylor_green::Decay;
pub use observers::wall_forces::WallLoadSummary;
pub use stepper::{Finished, Stepper};
pub use summary::{ProfileFit, Settling, Status, Summary};

use crate::checkpoint::LoopState;
use crate::outdir::OutDir;
use crate::scene::Scene;
use crate::sim::{Simulation, StepError};
use crate::writer::{WriteError, Writer};
use checkpoints::Checkpoints;
use observers::{End, Observers, Tick};
use std::path::PathBuf;
use std::time::Instant;

/// `summary.json`, written last: its presence means every other output of
/// the run is whole.
pub(crate) const SUMMARY: &str = "summary.json";
/// The files the loop itself writes.
pub(crate) const SUMMARY_FILES: &[&str] = &[SUMMARY];

/// Why a run did not complete.
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    /// The output folder could not be prepared or a file not written.
    #[error("{path}: {source}")]
    Io {
        /// File or folder.
        path: PathBuf,
        /// Cause.
        source: std::io::Error,
    },
    /// A checkpoint could not be resumed.
    #[error("{path}: {message}")]
    Resume {
        /// The checkpoint file.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
    /// The simulation failed; the summary and time series up to the last
    /// good step were written.
    #[error("simulation failed: {0}")]
    Simulation(#[from] StepError),
    /// The scene cannot start (its first evaluation fails); nothing was
    /// written.
    #[error("the scene cannot start: {0}")]
    Scene(StepError),
    /// Another run holds the output folder.
    #[error("{0}")]
    Busy(crate::outdir::ClaimError),
    /// The scene's reference could not be computed; nothing was written.
    #[error("the scene's reference: {0}")]
    Reference(String),
}

impl From<crate::outdir::ClaimError> for RunError {
    fn from(e: crate::outdir::ClaimError) -> Self {
        match e {
            crate::outdir::ClaimError::Io { path, source } => RunError::Io { path, source },
            busy => RunError::Busy(busy),
        }
    }
}

impl From<WriteError> for RunError {
    fn from(WriteError { path, source }: WriteError) -> Self {
        RunError::Io { path, source }
    }
}

/// Options of a run that are not part of the scene.
#[derive(Debug, Clone, Default)]
pub struct RunOptions {
    /// Output folder.
    pub out: PathBuf,
    /// Show a progress bar (on a terminal) or periodic log lines.
    pub progress: bool,
    /// Write `checkpoint.bin` every this many simulated seconds.
    pub checkpoint_every: Option<f64>,
    /// Stop (with a checkpoint) at the first step that reaches this time.
    pub stop_at: Option<f64>,
    /// Resume a checkpoint written by other code.
    pub allow_code_change: bool,
}

/// Runs a validated scene and writes its outputs into `opts.out`.
///
/// The step loop itself runs on a worker of rayon's pool, so each parallel
/// pass starts without handing work across threads (which otherwise costs
/// a context switch per pass).
pub fn run(scene: &Scene, opts: &RunOptions) -> Result<Summary, RunError> {
    pool::on_a_worker(|| {
        // Built before anything is written: a scene that cannot start
        // leaves no folder behind.
        let sim = Simulation::new(scene).map_err(RunError::Scene)?;
        observers::cavity::prepare(&sim).map_err(RunError::Reference)?;
        let dir = OutDir::claim(&opts.out)?;
        let run_id = dir.start_fresh(outputs())?;
        pool::with_workers_awake(|| run_loop(sim, None, opts, run_id))
    })
}

/// Continues the run whose `checkpoint.bin` is in `opts.out`, writing its
/// outputs there; the result is bit-identical to an uninterrupted run.
pub fn resume(opts: &RunOptions) -> Result<Summary, RunError> {
    pool::on_a_worker(|| {
        let file = opts.out.join(crate::checkpoint::FILE);
        if !file.is_file() {
            return Err(RunError::Resume {
                path: file,
                message: "no checkpoint to resume".into(),
            });
        }
        let dir = OutDir::claim(&opts.out)?;
        let check = crate::checkpoint::ResumeCheck {
            run_id: dir.run_id(),
            allow_code_change: opts.allow_code_change,
        };
        let (sim, state) =
            crate::checkpoint::load(&opts.out, &check).map_err(|e| RunError::Resume {
                path: file.clone(),
                message: e.to_string(),
            })?;
        observers::cavity::prepare(&sim).map_err(RunError::Reference)?;
        // The earlier piece's other outputs go; its checkpoint, VTK series
        // and run id are continued.
        let mut keep = crate::checkpoint::FILES.to_vec();
        keep.extend(observers::vtk::FILES);
        keep.extend(crate::outdir::FILES);
        dir.clear(outputs(), &keep)?;
        let run_id = state.run_id.clone();
        pool::with_workers_awake(|| run_loop(sim, Some(state), opts, run_id))
    })
}

/// Steps `sim` to the end of its scene (or until it settles, is
/// interrupted or fails), the observers watching each step, then writes
/// every observer's files and the summary.
fn run_loop(
    mut sim: Simulation,
    resumed: Option<LoopState>,
    opts: &RunOptions,
    run_id: String,
) -> Result<Summary, RunError> {
    let out = Writer::new(&opts.out, outputs());
    let end = sim.scene.time.end;
    let span =
        tracing::info_span!("run", scene = %sim.scene.name, particles = sim.derived.particles);
    let _enter = span.enter();
    tracing::info!(
        particles = sim.derived.particles,
        dx = sim.derived.dx,
        h = sim.derived.h,
        predicted_steps = sim.derived.predicted_steps.round(),
        binding = ?sim.derived.binding,
        resumed_at = resumed.as_ref().map(|_| sim.time),
        "starting"
    );
    if let Some(warning) = crate::check::clumping_warning(&sim) {
        tracing::warn!("{warning}");
    }
    let mut observers = Observers::new(&sim, opts.progress);
    let mut checkpoints = Checkpoints::new(&sim, opts, run_id);
    match &resumed {
        Some(state) => {
            observers
                .restore(&state.observers)
                .map_err(|message| RunError::Resume {
                    path: out.path(crate::checkpoint::FILE),
                    message,
                })?;
            checkpoints.resume(&sim, state);
        }
        None => observers.start(&sim, &out)?,
    }
    let wall0 = Instant::now();
    let wall_before = checkpoints.wall_before();
    let wall = |t0: Instant| wall_before + t0.elapsed().as_secs_f64();
    let (mut settled, mut interrupted, mut failure) = (false, false, None);
    let eps = 1e-12 * end;
    let max_steps = sim.scene.time.max_steps.unwrap_or(u64::MAX);
    while sim.time < end - eps && sim.steps < max_steps {
        let t_max = observers.next_stop().map_or(end, |t| t.min(end));
        if let Err(e) = sim.step(t_max) {
            failure = Some(e);
            break;
        }
        let t = Instant::now();
        let sample = observers.series.take(&sim, wall(wall0));
        let tick = Tick {
            sample: sample.as_ref(),
            closing: false,
        };
        observers.observe(&sim, &tick, &out)?;
        settled = observers.series.settled();
        let stop_here =
            opts.stop_at.is_some_and(|ts| sim.time >= ts - eps) || crate::stop_requested();
        if checkpoints.due(&sim) || (stop_here && !settled) {
            checkpoints.save(&sim, &observers, wall(wall0), &out)?;
        }
        interrupted = stop_here && !settled;
        sim.phases.probes += t.elapsed().as_secs_f64();
        if settled || interrupted {
            break;
        }
    }
    if failure.is_none() {
        let closing = observers.series.close(&sim, wall(wall0));
        if let Some(s) = &closing {
            let tick = Tick {
                sample: Some(s),
                closing: true,
            };
            observers.observe(&sim, &tick, &out)?;
        }
    }
    let t_out = Instant::now();
    let mut summary = Summary::base(&sim, failure.as_ref(), (interrupted, settled), wall(wall0));
    let samples = observers.series.samples().to_vec();
    let end = End {
        failed: failure.is_some(),
        samples: &samples,
    };
    observers.finish(&sim, end, &mut summary, &out)?;
    let json = serde_json::to_string_pretty(&summary).map_err(|e| RunError::Io {
        path: out.path(SUMMARY),
        source: std::io::Error::other(e),
    })?;
    // The summary goes last: its presence means every other output is whole.
    out.put(SUMMARY, json.as_bytes())?;
    tracing::debug!(seconds = t_out.elapsed().as_secs_f64(), "outputs written");
    match failure {
        Some(e) => Err(RunError::Simulation(e)),
        None => Ok(summary),
    }
}
