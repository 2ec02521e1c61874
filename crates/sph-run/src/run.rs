//! One run from a scene to its output folder.

use crate::checkpoint::LoopState;
use crate::outdir::OutDir;
use crate::output::{self, VtkSeries, write_atomic};
use crate::probes::{self, Bin, Probes, Sample};
use crate::reference::Analytic;
use crate::scene::Scene;
use crate::sim::{Derived, PhaseTimes, Simulation, StepError, WallLoad};
use serde::Serialize;
use sph_core::{Limit, TimeStepLimits};
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::time::Instant;

pub use crate::probes::{ReferenceErrors, WallSample};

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
}

impl From<crate::outdir::ClaimError> for RunError {
    fn from(e: crate::outdir::ClaimError) -> Self {
        match e {
            crate::outdir::ClaimError::Io { path, source } => RunError::Io { path, source },
            busy => RunError::Busy(busy),
        }
    }
}

fn io(path: &Path) -> impl FnOnce(std::io::Error) -> RunError + '_ {
    move |source| RunError::Io {
        path: path.to_path_buf(),
        source,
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

/// Settling of the centre velocity.
#[derive(Debug, Clone, Copy, Serialize, serde::Deserialize)]
pub struct Settling {
    /// Band, a fraction of the final value.
    #[serde(deserialize_with = "sph_core::nonfinite::null_as_nan")]
    pub band: f64,
    /// Simulated settling time (s).
    #[serde(deserialize_with = "sph_core::nonfinite::null_as_nan")]
    pub time: f64,
    /// Wall-clock time the run took to get there (s).
    #[serde(deserialize_with = "sph_core::nonfinite::null_as_nan")]
    pub wall_time: f64,
    /// Analytic settling time, where there is a reference (s).
    pub analytic_time: Option<f64>,
    /// `(time − analytic_time) / analytic_time`.
    pub relative_error: Option<f64>,
}

/// The parabola fitted to the final profile.
#[derive(Debug, Clone, Copy, Serialize, serde::Deserialize)]
pub struct ProfileFit {
    /// `u ≈ c0 + c1 y + c2 y²`.
    pub coefficients: [f64; 3],
    /// Fraction of the profile's variance the parabola explains.
    #[serde(deserialize_with = "sph_core::nonfinite::null_as_nan")]
    pub r_squared: f64,
    /// `max |u(y) − u(L − y)| / max |u|` over mirrored bins.
    #[serde(deserialize_with = "sph_core::nonfinite::null_as_nan")]
    pub asymmetry: f64,
    /// Where the parabola peaks (m).
    #[serde(deserialize_with = "sph_core::nonfinite::null_as_nan")]
    pub vertex_y: f64,
}

/// One wall's load from the liquid over the run.
#[derive(Debug, Clone, PartialEq, Serialize, serde::Deserialize)]
pub struct WallLoadSummary {
    /// The wall's index in `scene.walls`.
    pub wall: usize,
    /// The load at the end.
    pub last: WallLoad,
    /// The mean over the last tenth of the simulated time: of the contact
    /// part exactly (from its impulse), of the pair part over the samples
    /// in that tenth.
    pub mean_last_tenth: WallLoad,
    /// Samples in that mean.
    pub samples_in_mean: usize,
    /// Drag coefficient of the mean, `F_x / (½ ρ0 U² L)`, with the scene's
    /// `probes.reference_speed` and `probes.reference_length`.
    pub drag_coefficient: Option<f64>,
    /// Lift coefficient of the mean, `F_y / (½ ρ0 U² L)`.
    pub lift_coefficient: Option<f64>,
}

impl WallSample {
    /// The sample of `sim`'s current state.
    pub fn of(sim: &Simulation) -> Self {
        Self {
            t: sim.time,
            loads: sim.wall_loads(),
            contact_impulse: sim.contact.impulse.clone(),
        }
    }
}

/// The per-wall summary of a series of wall loads: the contact part of the
/// mean over the last tenth from the impulses (exact), the pair part from
/// the samples in that tenth.
fn summarise_loads(series: &[WallSample], scene: &Scene) -> Vec<WallLoadSummary> {
    let Some(last) = series.last() else {
        return Vec::new();
    };
    let t_from = last.t - 0.1 * (last.t - series[0].t);
    let first = series
        .iter()
        .position(|s| s.t >= t_from)
        .unwrap_or(series.len() - 1);
    let tail = &series[first..];
    let span = last.t - series[first].t;
    let dynamic = match (scene.probes.reference_speed, scene.probes.reference_length) {
        (Some(u), Some(l)) => Some(0.5 * scene.material.rho0 * u * u * l),
        _ => None,
    };
    let totals = last.loads.total();
    (0..totals.len())
        .map(|w| {
            let n = tail.len() as f64;
            let pair = |f: &dyn Fn(&WallLoad) -> f64| {
                tail.iter().map(|s| f(&s.loads.pairs[w])).sum::<f64>() / n
            };
            let contact = |f: &dyn Fn(&WallLoad) -> f64| {
                if span > 0.0 {
                    (f(&last.contact_impulse[w]) - f(&series[first].contact_impulse[w])) / span
                } else {
                    f(&last.loads.contact[w])
                }
            };
            let part = |f: &dyn Fn(&WallLoad) -> f64| pair(f) + contact(f);
            let mean = WallLoad {
                force: [part(&|l| l.force[0]), part(&|l| l.force[1])],
                torque: part(&|l| l.torque),
            };
            WallLoadSummary {
                wall: w,
                last: totals[w],
                mean_last_tenth: mean,
                samples_in_mean: tail.len(),
                drag_coefficient: dynamic.map(|q| mean.force[0] / q),
                lift_coefficient: dynamic.map(|q| mean.force[1] / q),
            }
        })
        .collect()
}

/// How a run ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Status {
    /// It reached its end time, or settled.
    Completed,
    /// It stopped where `--stop-at` asked, with a checkpoint to resume from.
    Interrupted,
    /// The watchdog, the solver or the neighbour search stopped it; the
    /// summary's `error` says why.
    Failed,
}

impl std::fmt::Display for Status {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Status::Completed => "completed",
            Status::Interrupted => "interrupted",
            Status::Failed => "failed",
        })
    }
}

/// Everything `summary.json` holds.
#[derive(Debug, Clone, Serialize, serde::Deserialize)]
pub struct Summary {
    /// How the run ended.
    pub status: Status,
    /// What went wrong, for a failed run.
    pub error: Option<String>,
    /// The watchdog's diagnosis, when it stopped the run.
    pub diagnosis: Option<crate::sim::Diagnosis>,
    /// The scene with every default filled in.
    pub scene: Scene,
    /// Derived quantities.
    pub derived: Derived,
    /// Worker threads.
    pub threads: usize,
    /// Steps taken.
    pub steps: u64,
    /// Simulated end time (s).
    #[serde(deserialize_with = "sph_core::nonfinite::null_as_nan")]
    pub end_time: f64,
    /// Whether the run stopped because the centre velocity had settled.
    pub stopped_settled: bool,
    /// Where an interrupted run (`--stop-at`) stopped; `--resume` goes on.
    pub stopped_at: Option<f64>,
    /// Wall-clock time of the run (s).
    #[serde(deserialize_with = "sph_core::nonfinite::null_as_nan")]
    pub wall_time: f64,
    /// Particle-steps per wall-clock second.
    #[serde(deserialize_with = "sph_core::nonfinite::null_as_nan")]
    pub particle_steps_per_second: f64,
    /// Wall-clock time per phase (s).
    pub phases: PhaseTimes,
    /// Settling of the centre velocity.
    pub settling: Option<Settling>,
    /// Centre velocity at the end (m/s).
    #[serde(deserialize_with = "sph_core::nonfinite::null_as_nan")]
    pub final_centre_velocity: f64,
    /// Largest bin mean of the final profile (m/s).
    #[serde(deserialize_with = "sph_core::nonfinite::null_as_nan")]
    pub peak_velocity: f64,
    /// Effective kinematic viscosity implied by the peak,
    /// `F L² / (8 u_max)` (m²/s), for a driven channel.
    pub implied_nu: Option<f64>,
    /// Mean axial velocity of the bins next to the walls (m/s).
    pub wall_slip_velocity: Option<f64>,
    /// Spread of the particle counts of the final profile's bins (standard
    /// deviation over mean). With the default one bin per lattice row it is
    /// 0 while the initial lattice is intact (rows sliding over each other
    /// as layers, a metastable state that feels less artificial viscosity)
    /// and a few percent once the liquid is disordered: read it before
    /// taking a "settled" profile for the steady one.
    #[serde(default)]
    pub bin_count_spread: Option<f64>,
    /// The parabola fitted to the final profile.
    pub profile_fit: Option<ProfileFit>,
    /// Errors against the analytic reference at the end.
    pub reference_errors: Option<ReferenceErrors>,
    /// Errors against the reference's transient at `probes.error_times`.
    pub reference_errors_at: Vec<ReferenceErrors>,
    /// The kinetic energy's decay against the reference's, for a decaying
    /// flow (the Taylor–Green vortex).
    #[serde(default)]
    pub decay: Option<Decay>,
    /// The drag coefficient of a cylinder array's cell against Sangani &
    /// Acrivos (reference `cylinder_array`).
    #[serde(default)]
    pub array_drag: Option<ArrayDrag>,
    /// The lid-driven cavity's averaged centrelines against Ghia et al.
    /// (reference `lid_driven_cavity`).
    #[serde(default)]
    pub cavity: Option<crate::cavity::CavityResult>,
    /// What the implicit viscous solver did (implicit schemes only).
    pub implicit: Option<crate::sim::ImplicitCounts>,
    /// Largest `max |ρ/ρ0 − 1|` over the run.
    #[serde(deserialize_with = "sph_core::nonfinite::null_as_nan")]
    pub max_density_deviation: f64,
    /// `max |ρ/ρ0 − 1|` at the end.
    #[serde(deserialize_with = "sph_core::nonfinite::null_as_nan")]
    pub final_density_deviation: f64,
    /// Particles past a wall by more than half a spacing or out of the domain.
    pub particles_outside: usize,
    /// Deepest wall penetration over the run, in spacings.
    #[serde(deserialize_with = "sph_core::nonfinite::null_as_nan")]
    pub max_penetration_dx: f64,
    /// Each wall's load from the liquid: at the end, averaged over the last
    /// tenth of the run, and as force coefficients where the scene gives a
    /// reference speed and length (`wall_forces.csv` has the series).
    pub wall_loads: Vec<WallLoadSummary>,
    /// Peak resident memory of the process (bytes; Linux), the high-water
    /// mark up to the end of the run.
    pub peak_memory_bytes: Option<u64>,
    /// Bytes per particle of the particle arrays and the neighbour list.
    #[serde(deserialize_with = "sph_core::nonfinite::null_as_nan")]
    pub state_bytes_per_particle: f64,
    /// Mean neighbours per particle at the end.
    #[serde(deserialize_with = "sph_core::nonfinite::null_as_nan")]
    pub mean_neighbors: f64,
    /// [`crate::SOURCE_HASH`] of the program that made the run.
    pub source_hash: String,
    /// Neighbour-list builds over the run (the initial one included: `stale`
    /// starts true).
    pub list_builds: u64,
    /// FNV-1a hash (hex) of the bits of every particle's position,
    /// velocity and density at the end, in storage order: two runs with
    /// the same digest ended in the same state bit for bit.
    pub state_digest: String,
    /// The time-step limits of the last step.
    pub final_limits: TimeStepLimits,
    /// The limit that bound the last step.
    pub final_binding: Limit,
}

fn reference_of(sim: &Simulation) -> Option<Analytic> {
    Analytic::resolved(&sim.scene, sim.derived.nu)
}

fn fit(bins: &[Bin]) -> Option<ProfileFit> {
    let pts: Vec<(f64, f64)> = bins
        .iter()
        .filter(|b| b.u_mean.is_finite())
        .map(|b| (b.y, b.u_mean))
        .collect();
    let (c, r2) = probes::fit_parabola(&pts)?;
    let n = bins.len();
    let umax = pts.iter().map(|p| p.1.abs()).fold(0.0, f64::max);
    let mut asym: f64 = 0.0;
    for b in 0..n / 2 {
        let (u, v) = (bins[b].u_mean, bins[n - 1 - b].u_mean);
        if u.is_finite() && v.is_finite() {
            asym = asym.max((u - v).abs());
        }
    }
    Some(ProfileFit {
        coefficients: c,
        r_squared: r2,
        asymmetry: if umax > 0.0 { asym / umax } else { 0.0 },
        vertex_y: if c[2] != 0.0 {
            -c[1] / (2.0 * c[2])
        } else {
            f64::NAN
        },
    })
}

/// Standard deviation over mean of the bins' particle counts; `None`
/// without bins or particles.
fn count_spread(bins: &[Bin]) -> Option<f64> {
    let n = bins.len() as f64;
    let mean = bins.iter().map(|b| b.count as f64).sum::<f64>() / n;
    (mean > 0.0).then(|| {
        let var = bins
            .iter()
            .map(|b| (b.count as f64 - mean).powi(2))
            .sum::<f64>()
            / n;
        var.sqrt() / mean
    })
}

/// The errors against the reference at the current time, particle by
/// particle.
fn errors_against(sim: &Simulation, r: Analytic, probes: &Probes) -> ReferenceErrors {
    let p = &sim.particles;
    let (mut se, mut n, mut mx) = (0.0, 0usize, 0.0f64);
    // Pressure is compared below the free surface only (two smoothing
    // lengths down: the kernel is truncated at the surface).
    let top = match r {
        Analytic::Hydrostatic(h) => h.top - 2.0 * sim.derived.h,
        _ => f64::INFINITY,
    };
    for i in 0..p.len() {
        let x = p.x[i];
        let e = match r {
            Analytic::Channel(..) if probes.in_slab(x.x) => {
                p.v[i].x - r.velocity(x.y, sim.time).unwrap_or(f64::NAN)
            }
            Analytic::StokesPlate(..) if probes.in_slab(x.x) => {
                p.v[i].x - r.velocity(x.y, sim.time).unwrap_or(f64::NAN)
            }
            Analytic::TaylorGreen(..) | Analytic::TaylorCouette(..) => {
                let u = r.velocity_at([x.x, x.y], sim.time).unwrap_or([f64::NAN; 2]);
                (p.v[i] - glam::DVec2::from(u)).length()
            }
            Analytic::Hydrostatic(h) if x.y < top => sim.pressure(i) - h.pressure(x.y),
            _ => continue,
        };
        se += e * e;
        n += 1;
        mx = mx.max(e.abs());
    }
    let rms = (se / n.max(1) as f64).sqrt();
    let (scale, now) = (r.scale(), r.scale_at(sim.time));
    ReferenceErrors {
        quantity: if r.is_flow() { "velocity" } else { "pressure" }.into(),
        time: sim.time,
        particles: n,
        scale,
        l2: rms / scale,
        max: mx / scale,
        scale_at_time: now,
        l2_at_time: rms / now,
        max_at_time: mx / now,
    }
}

/// Runs a validated scene and writes its outputs into `opts.out`.
///
/// The step loop itself runs on a worker of rayon's pool, so each parallel
/// pass starts without handing work across threads (which otherwise costs
/// a context switch per pass).
pub fn run(scene: &Scene, opts: &RunOptions) -> Result<Summary, RunError> {
    if rayon::current_thread_index().is_some() {
        run_here(scene, opts)
    } else {
        let mut result = None;
        rayon::scope(|_| result = Some(run_here(scene, opts)));
        result.expect("the scope ran the closure")
    }
}

fn run_here(scene: &Scene, opts: &RunOptions) -> Result<Summary, RunError> {
    // Built before anything is written: a scene that cannot start leaves
    // no folder behind.
    let sim = Simulation::new(scene).map_err(RunError::Scene)?;
    let dir = OutDir::claim(&opts.out)?;
    let run_id = dir.start_fresh().map_err(io(&opts.out))?;
    with_workers_awake(|| run_loop(sim, None, opts, run_id))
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
fn with_workers_awake<R>(f: impl FnOnce() -> R) -> R {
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

/// Continues the run whose `checkpoint.bin` is in `opts.out`, writing its
/// outputs there; the result is bit-identical to an uninterrupted run.
pub fn resume(opts: &RunOptions) -> Result<Summary, RunError> {
    let go = || {
        let file = opts.out.join("checkpoint.bin");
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
        // The earlier piece's other outputs go; its checkpoint, VTK series
        // and run id are continued.
        dir.clear(&["checkpoint.bin", "vtk", "particles.pvd", ".run"])
            .map_err(io(&opts.out))?;
        let run_id = state.run_id.clone();
        with_workers_awake(|| run_loop(sim, Some(state), opts, run_id))
    };
    if rayon::current_thread_index().is_some() {
        go()
    } else {
        let mut result = None;
        rayon::scope(|_| result = Some(go()));
        result.expect("the scope ran the closure")
    }
}

fn run_loop(
    mut sim: Simulation,
    resumed: Option<LoopState>,
    opts: &RunOptions,
    run_id: String,
) -> Result<Summary, RunError> {
    let out = &opts.out;
    let scene = sim.scene.clone();
    let scene = &scene;
    let wall0 = Instant::now();
    let probes = Probes::new(&sim);
    let reference = reference_of(&sim);
    let end = scene.time.end;
    let interval = scene.probes.sample_interval.unwrap_or(end / 400.0);
    let band = scene.time.settle_band;
    let span = tracing::info_span!("run", scene = %scene.name, particles = sim.derived.particles);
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
    let fresh = resumed.is_none();
    let mut st = resumed.unwrap_or_else(|| LoopState {
        samples: vec![probes.sample(&sim, 0.0)],
        next_sample: interval,
        next_vtk: scene.output.vtk_interval.unwrap_or(f64::INFINITY),
        vtk_frames: Vec::new(),
        next_log: 0.1 * end,
        next_checkpoint: opts.checkpoint_every.unwrap_or(f64::INFINITY),
        wall_before: 0.0,
        errors_at: Vec::new(),
        wall_loads: if sim.walls.is_empty() {
            Vec::new()
        } else {
            vec![WallSample::of(&sim)]
        },
        run_id,
        cavity: Default::default(),
    });
    if !fresh
        && let Some(every) = opts.checkpoint_every
        && !st.next_checkpoint.is_finite()
    {
        st.next_checkpoint = sim.time + every;
    }
    let wall_before = st.wall_before;
    let wall = |t0: Instant| wall_before + secs(t0);
    let mut vtk = match scene.output.vtk_interval {
        Some(_) => {
            let mut v = VtkSeries::new(out, std::mem::take(&mut st.vtk_frames)).map_err(io(out))?;
            if fresh {
                v.write_frame(&sim).map_err(io(out))?;
            }
            Some(v)
        }
        None => None,
    };
    let bar = (opts.progress && std::io::stderr().is_terminal()).then(|| {
        let b = indicatif::ProgressBar::new(1000);
        b.set_style(
            indicatif::ProgressStyle::with_template(
                "{spinner} [{elapsed_precise}] {wide_bar} {percent:>3}% ETA {eta} {msg}",
            )
            .expect("valid template"),
        );
        b
    });
    let mut stopped_settled = false;
    let mut interrupted = false;
    let mut failure: Option<StepError> = None;
    let eps = 1e-12 * end;
    let max_steps = scene.time.max_steps.unwrap_or(u64::MAX);
    let steps0 = sim.steps;
    while sim.time < end - eps && sim.steps < max_steps {
        let next_error = scene.probes.error_times.get(st.errors_at.len()).copied();
        if let Err(e) = sim.step(next_error.map_or(end, |t| t.min(end))) {
            failure = Some(e);
            break;
        }
        if let (Some(t_err), Some(r)) = (next_error, reference)
            && sim.time >= t_err - eps
        {
            let t = Instant::now();
            st.errors_at.push(errors_against(&sim, r, &probes));
            sim.phases.probes += t.elapsed().as_secs_f64();
        }
        if sim.time >= st.next_sample - eps {
            let t = Instant::now();
            st.samples.push(probes.sample(&sim, wall(wall0)));
            if let Some(Analytic::LidCavity(c)) = reference
                && sim.time >= (1.0 - crate::cavity::WINDOW) * end - eps
            {
                st.cavity.add(&sim, &c);
            }
            if !sim.walls.is_empty() {
                st.wall_loads.push(WallSample::of(&sim));
            }
            st.next_sample += interval;
            if scene.time.until_settled && probes::settled_now(&st.samples, band) {
                stopped_settled = true;
            }
            sim.phases.probes += t.elapsed().as_secs_f64();
        }
        if sim.time >= st.next_vtk - eps {
            let t = Instant::now();
            if let Some(v) = vtk.as_mut() {
                v.write_frame(&sim).map_err(io(out))?;
            }
            st.next_vtk += scene.output.vtk_interval.unwrap_or(f64::INFINITY);
            sim.phases.probes += t.elapsed().as_secs_f64();
        }
        let stop_here =
            opts.stop_at.is_some_and(|ts| sim.time >= ts - eps) || crate::stop_requested();
        if sim.time >= st.next_checkpoint - eps || (stop_here && !stopped_settled) {
            let t = Instant::now();
            st.next_checkpoint += opts.checkpoint_every.unwrap_or(f64::INFINITY);
            st.wall_before = wall(wall0);
            st.vtk_frames = vtk
                .as_ref()
                .map(|v| v.frames().to_vec())
                .unwrap_or_default();
            crate::checkpoint::save(&sim, &st, out).map_err(io(out))?;
            sim.phases.probes += t.elapsed().as_secs_f64();
        }
        if stop_here && !stopped_settled {
            interrupted = true;
        }
        if sim.steps.is_multiple_of(64) || stopped_settled || interrupted {
            let rate = (sim.steps - steps0) as f64 / secs(wall0).max(1e-9);
            if let Some(b) = &bar {
                b.set_position((1000.0 * sim.time / end) as u64);
                b.set_message(format!(
                    "t={:.3e}s step {} ({:.0} steps/s)",
                    sim.time, sim.steps, rate
                ));
            } else if opts.progress && sim.time >= st.next_log {
                tracing::info!(
                    "t = {:.4e} s of {:.4e} ({:.0}%), step {}, {:.0} steps/s",
                    sim.time,
                    end,
                    100.0 * sim.time / end,
                    sim.steps,
                    rate
                );
                st.next_log += 0.1 * end;
            }
        }
        if stopped_settled || interrupted {
            break;
        }
    }
    let mut samples = std::mem::take(&mut st.samples);
    if let Some(b) = &bar {
        b.finish_and_clear();
    }
    // Always end the series with the final state.
    if failure.is_none() && samples.last().is_none_or(|s| s.t < sim.time) {
        samples.push(probes.sample(&sim, wall(wall0)));
    }
    let mut wall_series = std::mem::take(&mut st.wall_loads);
    if failure.is_none()
        && !sim.walls.is_empty()
        && wall_series.last().is_none_or(|w| w.t < sim.time)
    {
        wall_series.push(WallSample::of(&sim));
    }
    let wall = wall(wall0);
    let t_out = Instant::now();
    let settle = probes::settling(&samples, band).map(|(time, wall_time)| {
        let analytic_time = reference.and_then(|r| r.settling_time(band));
        Settling {
            band,
            time,
            wall_time,
            analytic_time,
            relative_error: analytic_time.map(|a| (time - a) / a),
        }
    });
    let bins = if failure.is_none() {
        probes.profile(&sim)
    } else {
        Vec::new()
    };
    // A parabola describes a channel's profile only.
    let profile_fit = fit(&bins).filter(|_| reference.is_none_or(|r| r.is_channel()));
    let peak = bins
        .iter()
        .map(|b| b.u_mean)
        .filter(|u| u.is_finite())
        .fold(f64::NEG_INFINITY, f64::max);
    let channel = sim.derived.channel_width;
    let force = scene.body_force[0];
    let driven = !scene.domain.periodic[1] && scene.domain.periodic[0] && force != 0.0;
    let reference_errors = reference
        .filter(|r| !bins.is_empty() && r.has_field())
        .map(|r| errors_against(&sim, r, &probes));
    let decay = match reference {
        Some(Analytic::TaylorGreen(v, _)) if failure.is_none() => {
            Decay::fit(&samples, v.energy_decay_rate())
        }
        _ => None,
    };
    let wall_loads = summarise_loads(&wall_series, scene);
    let array_drag = match reference {
        Some(Analytic::CylinderArray(a)) if failure.is_none() => {
            ArrayDrag::of(&a, &samples, &wall_loads, &sim)
        }
        _ => None,
    };
    let cavity = match reference {
        Some(Analytic::LidCavity(c)) if failure.is_none() => {
            crate::cavity::CavityResult::of(&st.cavity, &c, sim.time)
        }
        _ => None,
    };
    let wall_bins: Vec<f64> = [bins.first(), bins.last()]
        .into_iter()
        .flatten()
        .map(|b| b.u_mean)
        .filter(|u| u.is_finite())
        .collect();
    let summary = Summary {
        status: if failure.is_some() {
            Status::Failed
        } else if interrupted {
            Status::Interrupted
        } else {
            Status::Completed
        },
        error: failure.as_ref().map(|e| e.to_string()),
        diagnosis: match &failure {
            Some(StepError::Watchdog(d)) => Some((**d).clone()),
            _ => None,
        },
        scene: sim.scene.clone(),
        derived: sim.derived.clone(),
        threads: rayon::current_num_threads(),
        steps: sim.steps,
        end_time: sim.time,
        stopped_settled,
        wall_time: wall,
        particle_steps_per_second: sim.derived.particles as f64 * sim.steps as f64
            / wall.max(1e-12),
        stopped_at: interrupted.then_some(sim.time),
        phases: sim.phases,
        settling: settle,
        final_centre_velocity: samples.last().map_or(f64::NAN, |s| s.u_centre),
        peak_velocity: peak,
        implied_nu: (driven && peak > 0.0).then(|| force * channel * channel / (8.0 * peak)),
        wall_slip_velocity: (driven && !wall_bins.is_empty())
            .then(|| wall_bins.iter().sum::<f64>() / wall_bins.len() as f64),
        bin_count_spread: count_spread(&bins),
        profile_fit,
        reference_errors,
        reference_errors_at: std::mem::take(&mut st.errors_at),
        decay,
        array_drag,
        cavity,
        implicit: sim.implicit_counts(),
        max_density_deviation: sim.watchdog.max_density_deviation,
        final_density_deviation: sim.extremes.density_dev,
        particles_outside: sim.particles_outside(),
        wall_loads,
        peak_memory_bytes: peak_memory(),
        state_bytes_per_particle: sim.state_bytes() as f64 / sim.derived.particles.max(1) as f64,
        max_penetration_dx: sim.watchdog.max_penetration,
        mean_neighbors: sim.neighbor_list().mean_neighbors(),
        source_hash: crate::SOURCE_HASH.to_string(),
        list_builds: sim.list_builds(),
        state_digest: sim.state_digest(),
        final_limits: sim.limits,
        final_binding: sim.limits.binding(),
    };
    if let (Some(Analytic::LidCavity(c)), Some(_)) = (reference, &summary.cavity) {
        let path = out.join("cavity.csv");
        write_atomic(&path, crate::cavity::cavity_csv(&st.cavity, &c).as_bytes())
            .map_err(|source| RunError::Io { path, source })?;
        if scene.output.plots {
            let title = format!(
                "{}: centrelines, N = {}, averaged over t = {:.3}–{:.3} s",
                scene.name, sim.derived.particles, st.cavity.from, sim.time
            );
            let svg = crate::plots::cavity_svg(&crate::cavity::plot_data(&st.cavity, &c), &title)
                .map_err(io(out))?;
            let path = out.join("cavity.svg");
            write_atomic(&path, svg.as_bytes()).map_err(|source| RunError::Io { path, source })?;
        }
    }
    write_outputs(
        &sim,
        &summary,
        &samples,
        &wall_series,
        (&bins, probes.coordinate()),
        reference,
        out,
    )?;
    tracing::debug!(seconds = secs(t_out), "outputs written");
    match failure {
        Some(e) => Err(RunError::Simulation(e)),
        None => Ok(summary),
    }
}

/// How fast the kinetic energy decayed, against the analytic rate.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, serde::Deserialize)]
pub struct Decay {
    /// The rate `λ` of the least-squares fit `ln E(t) = ln E0 − λ t` over
    /// the time series (1/s).
    pub rate: f64,
    /// The analytic rate (1/s).
    pub expected_rate: f64,
    /// `rate / expected_rate − 1`.
    pub relative_error: f64,
    /// `E(t_end) / E(0)` measured, and analytic.
    pub final_ratio: f64,
    /// `exp(−expected_rate · t_end)`.
    pub expected_final_ratio: f64,
    /// Samples in the fit.
    pub samples: usize,
}

impl Decay {
    /// Fits the kinetic energy series; `None` with fewer than three samples
    /// of positive energy.
    pub fn fit(samples: &[Sample], expected_rate: f64) -> Option<Decay> {
        let pts: Vec<(f64, f64)> = samples
            .iter()
            .filter(|s| s.kinetic_energy > 0.0 && s.kinetic_energy.is_finite())
            .map(|s| (s.t, s.kinetic_energy.ln()))
            .collect();
        if pts.len() < 3 {
            return None;
        }
        let n = pts.len() as f64;
        let (mt, me) = (
            pts.iter().map(|p| p.0).sum::<f64>() / n,
            pts.iter().map(|p| p.1).sum::<f64>() / n,
        );
        let stt: f64 = pts.iter().map(|p| (p.0 - mt).powi(2)).sum();
        let ste: f64 = pts.iter().map(|p| (p.0 - mt) * (p.1 - me)).sum();
        if stt <= 0.0 {
            return None;
        }
        let rate = -ste / stt;
        let (first, last) = (pts[0], pts[pts.len() - 1]);
        Some(Decay {
            rate,
            expected_rate,
            relative_error: rate / expected_rate - 1.0,
            final_ratio: (last.1 - first.1).exp(),
            expected_final_ratio: (-expected_rate * (last.0 - first.0)).exp(),
            samples: pts.len(),
        })
    }
}

/// A cylinder array's drag: the superficial velocity `U` averaged over the
/// last tenth of the time series, the drag coefficient `K = g L² / (ν U)`
/// it implies against Sangani & Acrivos's, and the cylinder's own load.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, serde::Deserialize)]
pub struct ArrayDrag {
    /// Solid fraction `c = π a² / L²`.
    pub solid_fraction: f64,
    /// The cylinder's radius in lattice spacings.
    pub radius_over_dx: f64,
    /// Superficial velocity, the mean over the last tenth (m/s).
    pub superficial_velocity: f64,
    /// `g L² / (ν K_ref)` (m/s).
    pub reference_superficial_velocity: f64,
    /// `K = g L² / (ν U)` measured.
    pub drag_coefficient: f64,
    /// Sangani & Acrivos's `K(c)`.
    pub reference_drag_coefficient: f64,
    /// `K / K_ref − 1`.
    pub relative_error: f64,
    /// The cylinder's mean x load over the last tenth against the liquid's
    /// weight along the flow, `M g` (one when the liquid is steady: the
    /// cylinder alone holds it back).
    pub load_balance: f64,
    /// Reynolds number on the diameter, `U 2a / ν`, measured.
    pub reynolds: f64,
    /// Samples in the mean.
    pub samples: usize,
}

impl ArrayDrag {
    fn of(
        a: &sph_core::analytic::CylinderArray,
        samples: &[Sample],
        loads: &[WallLoadSummary],
        sim: &Simulation,
    ) -> Option<ArrayDrag> {
        let (first, last) = (samples.first()?, samples.last()?);
        let from = last.t - 0.1 * (last.t - first.t);
        let tail: Vec<f64> = samples
            .iter()
            .filter(|s| s.t >= from)
            .map(|s| s.u_centre)
            .collect();
        let u = tail.iter().sum::<f64>() / tail.len() as f64;
        let k = a.implied_drag_coefficient(u);
        let k_ref = a.drag_coefficient()?;
        let weight: f64 = sim.particles.m.iter().sum::<f64>() * a.force;
        Some(ArrayDrag {
            solid_fraction: a.solid_fraction(),
            radius_over_dx: a.radius / sim.derived.dx,
            superficial_velocity: u,
            reference_superficial_velocity: a.superficial_velocity(),
            drag_coefficient: k,
            reference_drag_coefficient: k_ref,
            relative_error: k / k_ref - 1.0,
            load_balance: loads
                .first()
                .map_or(f64::NAN, |l| l.mean_last_tenth.force[0] / weight),
            reynolds: u.abs() * 2.0 * a.radius / a.nu,
            samples: tail.len(),
        })
    }
}

/// `VmHWM` of this process from `/proc/self/status`.
fn peak_memory() -> Option<u64> {
    let text = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = text.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kb: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb * 1024)
}

fn secs(t0: Instant) -> f64 {
    t0.elapsed().as_secs_f64()
}

fn write_outputs(
    sim: &Simulation,
    summary: &Summary,
    samples: &[Sample],
    wall_series: &[WallSample],
    (bins, coord): (&[Bin], &str),
    reference: Option<Analytic>,
    out: &Path,
) -> Result<(), RunError> {
    let scene = &sim.scene;
    let put = |name: &str, bytes: &[u8]| {
        let path = out.join(name);
        write_atomic(&path, bytes).map_err(|source| RunError::Io { path, source })
    };
    put("timeseries.csv", output::timeseries_csv(samples).as_bytes())?;
    if !wall_series.is_empty() {
        put(
            "wall_forces.csv",
            output::wall_forces_csv(wall_series).as_bytes(),
        )?;
    }
    if summary.status == Status::Failed {
        // The state the watchdog stopped at, for diagnosis (not a result).
        put(
            "particles_at_failure.csv",
            output::particles_csv(sim).as_bytes(),
        )?;
    }
    let t_end = sim.time;
    let flow = reference.filter(|r| r.has_profile());
    let steady = flow.map(|r| move |y: f64| r.profile_velocity(y, t_end).unwrap_or(f64::NAN));
    let centre = flow.map(|r| move |t: f64| r.centre_velocity(t).unwrap_or(f64::NAN));
    let analytic = steady.as_ref().map(|f| f as &dyn Fn(f64) -> f64);
    let hydro = reference
        .filter(|r| r.pressure(0.0).is_some())
        .map(|r| move |y: f64| r.pressure(y).unwrap_or(f64::NAN));
    let analytic_p = hydro.as_ref().map(|f| f as &dyn Fn(f64) -> f64);
    if !bins.is_empty() {
        put(
            "profile.csv",
            output::profile_csv(bins, analytic, coord).as_bytes(),
        )?;
        put(
            "pressure.csv",
            output::pressure_csv(bins, analytic_p, coord).as_bytes(),
        )?;
        if scene.output.particles {
            put("particles.csv", output::particles_csv(sim).as_bytes())?;
        }
        if scene.output.plots {
            let radial = coord == "r";
            let title = format!(
                "{}: profiles across the {}, N = {}, t = {} s",
                scene.name,
                if radial { "gap" } else { "channel" },
                sim.derived.particles,
                crate::plots::log_tick(sim.time)
            );
            let svg = crate::plots::profile_svg(bins, analytic, analytic_p, radial, &title)
                .map_err(io(out))?;
            put("profile.svg", svg.as_bytes())?;
        }
    }
    if scene.output.plots {
        let title = format!(
            "{}: particles at t = {} s, coloured by speed",
            scene.name,
            crate::plots::log_tick(sim.time)
        );
        let svg = crate::plots::particles_svg(sim, &title).map_err(io(out))?;
        put("particles.svg", svg.as_bytes())?;
        let title = format!(
            "{}: centre velocity, N = {}",
            scene.name, sim.derived.particles
        );
        let svg = crate::plots::settling_svg(
            samples,
            scene.time.settle_band,
            summary.settling.map(|s| s.time),
            centre.as_ref().map(|f| f as &dyn Fn(f64) -> f64),
            &title,
        )
        .map_err(io(out))?;
        put("settling.svg", svg.as_bytes())?;
        if let Some(d) = summary.decay {
            let title = format!(
                "{}: kinetic energy decay, N = {}",
                scene.name, sim.derived.particles
            );
            let svg = crate::plots::decay_svg(samples, d.expected_rate, &title).map_err(io(out))?;
            put("decay.svg", svg.as_bytes())?;
        }
    }
    let json = serde_json::to_string_pretty(summary).map_err(|e| RunError::Io {
        path: out.join("summary.json"),
        source: std::io::Error::other(e),
    })?;
    // The summary goes last: its presence means every other output is whole.
    put("summary.json", json.as_bytes())
}
