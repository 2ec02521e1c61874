//! `cargo xtask sweep`: the paper's study over particle counts, crossed with
//! neighbour strategies, wall models and viscosity models.
//!
//! Each run is a resolved scene; its output folder is named by a hash of
//! that scene and of the code that runs it ([`sph_run::SOURCE_HASH`]), so a
//! run whose `summary.json` exists (it is written last) for the same scene
//! and code is not run again, and a code change re-runs everything: an interrupted sweep loses only the
//! runs in flight, and `--shard i/n` slices can run anywhere and be merged
//! by `collect`.

use crate::say;
use serde::Serialize;
use sph_neighbors::Strategy;
use sph_run::scene::{Reference, ViscositySpec};
use sph_run::{RunOptions, Scene, Simulation};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Instant;

/// How the viscosity of a run is set.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum ViscModel {
    /// The paper's: artificial viscosity with the scene's fixed `α`.
    Fixed,
    /// Artificial viscosity with `α = C ν/(h c)` per resolution (`C` the
    /// lattice constant of `sph_core::viscosity::artificial_lattice_constant`), `ν` the
    /// effective viscosity of the finest run with fixed `α` (the paper's
    /// hand compensation, done by rule).
    Compensated,
    /// Laminar (Morris) viscosity with that same `ν`.
    Laminar,
    /// Laminar viscosity integrated implicitly, backward Euler.
    LaminarBe,
    /// Laminar viscosity integrated implicitly, Crank–Nicolson.
    LaminarCn,
}

impl ViscModel {
    /// Name in flags and tables.
    pub fn name(self) -> &'static str {
        match self {
            ViscModel::Fixed => "fixed",
            ViscModel::Compensated => "compensated",
            ViscModel::Laminar => "laminar",
            ViscModel::LaminarBe => "laminar_be",
            ViscModel::LaminarCn => "laminar_cn",
        }
    }
}

impl std::str::FromStr for ViscModel {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "fixed" => Ok(ViscModel::Fixed),
            "compensated" => Ok(ViscModel::Compensated),
            "laminar" => Ok(ViscModel::Laminar),
            "laminar_be" => Ok(ViscModel::LaminarBe),
            "laminar_cn" => Ok(ViscModel::LaminarCn),
            o => Err(format!(
                "unknown viscosity model `{o}` (fixed, compensated, laminar, laminar_be, laminar_cn)"
            )),
        }
    }
}

/// Wall models a sweep can cross: the paper's penalty surfaces, mirror
/// ghosts and dummy particles (`sph_run::scene::WallModelKind`).
pub use sph_run::scene::WallModelKind;

mod report;
use report::{report, write};

/// What a sweep runs.
#[derive(Debug, Clone)]
pub struct SweepConfig {
    /// Scene text and the name errors use.
    pub scene: (String, String),
    /// Overrides applied to every run.
    pub overrides: Vec<String>,
    /// Particle counts.
    pub particles: Vec<usize>,
    /// Neighbour strategies.
    pub neighbors: Vec<Strategy>,
    /// Wall models.
    pub walls: Vec<WallModelKind>,
    /// Viscosity models.
    pub viscosity: Vec<ViscModel>,
    /// Sweep folder (`out/sweep/<scene name>` by default).
    pub out: PathBuf,
    /// `(i, n)`: run only the i-th of n slices.
    pub shard: Option<(usize, usize)>,
    /// Runs at once (threads are shared out among them).
    pub jobs: usize,
    /// With several strategies: `Some(n)` runs the full matrix with the
    /// first strategy only and checks the others on the first `n` steps of
    /// every run (each strategy, the first included, runs those `n` steps
    /// and their end states are compared bit for bit); `None` runs every
    /// strategy to the end.
    pub strategy_steps: Option<u64>,
}

/// One run of the matrix.
#[derive(Debug, Clone)]
pub struct RunSpec {
    /// Requested particle count.
    pub particles: usize,
    /// Strategy.
    pub neighbors: Strategy,
    /// Wall model.
    pub walls: WallModelKind,
    /// Viscosity model.
    pub viscosity: ViscModel,
    /// The resolved scene.
    pub scene: Scene,
    /// Hash of the scene: the run's folder name.
    pub key: String,
    /// A strategy check: the first `strategy_steps` steps of a run, for
    /// the identity check and the neighbour-search cost, not for the
    /// study's figures.
    pub check: bool,
}

/// The folder name of a run: a hash of its resolved scene and of the code
/// that runs it ([`sph_run::SOURCE_HASH`]), so that a code change runs it
/// again.
pub fn run_key(scene: &Scene) -> String {
    let text = format!("{}\n{}", scene.to_ron(), sph_run::SOURCE_HASH);
    format!("{:016x}", sph_run::fnv1a(text.as_bytes()))
}

/// The reference viscosity `ν_ref` and `α` of the base scene at the finest
/// resolution of the sweep.
fn reference_nu(base: &Scene, finest: usize) -> Result<(f64, f64), String> {
    let mut s = base.clone();
    s.resolution = sph_run::scene::Resolution::Particles(finest);
    let sim = Simulation::new(&s).map_err(|e| e.to_string())?;
    // A hand-tuned α stands for `α h c / C`, with the lattice constant `C`
    // of that resolution.
    let nu = base.viscosity.fixed_nu().unwrap_or(sim.derived.nu);
    Ok((nu, base.viscosity.beta()))
}

/// `model:key=value` → `(model, key=value)`, for an override that names a
/// wall model before its key.
fn scoped_override(o: &str) -> Option<(&str, &str)> {
    let (head, rest) = o.split_once(':')?;
    let key_end = o.find('=')?;
    (head.len() < key_end && !head.contains('.')).then_some((head, rest))
}

/// The whole matrix, in a fixed order.
pub fn plan(cfg: &SweepConfig) -> Result<Vec<RunSpec>, String> {
    let (text, file) = &cfg.scene;
    // `model:key=value` applies to the runs of that wall model only.
    let (scoped, common): (Vec<String>, Vec<String>) = cfg
        .overrides
        .iter()
        .cloned()
        .partition(|o| scoped_override(o).is_some());
    for o in &scoped {
        let (model, _) = scoped_override(o).expect("scoped");
        model
            .parse::<WallModelKind>()
            .map_err(|e| format!("--set {o}: {e}"))?;
    }
    let base = Scene::load(text, file, &common).map_err(|e| e.to_string())?;
    let finest = *cfg.particles.iter().max().ok_or("no particle counts")?;
    let (nu_ref, beta) = reference_nu(&base, finest)?;
    let channel = base.domain.periodic[0] && !base.domain.periodic[1];
    let mut specs = Vec::new();
    for &n in &cfg.particles {
        for &walls in &cfg.walls {
            for &visc in &cfg.viscosity {
                // Full runs with every strategy, or with the first only
                // plus a short check run per strategy.
                let kinds: Vec<(Strategy, bool)> = match cfg.strategy_steps {
                    Some(_) if cfg.neighbors.len() > 1 => {
                        std::iter::once((cfg.neighbors[0], false))
                            .chain(cfg.neighbors.iter().map(|&st| (st, true)))
                            .collect()
                    }
                    _ => cfg.neighbors.iter().map(|&st| (st, false)).collect(),
                };
                for (strategy, check) in kinds {
                    let mut s = base.clone();
                    s.resolution = sph_run::scene::Resolution::Particles(n);
                    s.neighbors = strategy;
                    s.wall_model = walls;
                    // Models 2 and 3 need no background pressure, and a
                    // background pressure stiffens the lattice against
                    // shear (README, "Validation"): they run without.
                    if walls != WallModelKind::Penalty {
                        s.material.background_pressure = 0.0;
                    }
                    let mine: Vec<String> = scoped
                        .iter()
                        .filter_map(|o| scoped_override(o))
                        .filter(|(m, _)| *m == walls.name())
                        .map(|(_, kv)| kv.to_string())
                        .collect();
                    if !mine.is_empty() {
                        s = sph_run::overrides::apply(&s, &mine).map_err(
                            |sph_run::scene::FieldError { field, message }| {
                                format!("--set {}:{field}: {message}", walls.name())
                            },
                        )?;
                    }
                    // At the finest count the compensated α is the fixed
                    // one (ν_ref is that run's ν): the same run, made once.
                    let hand_tuned = base.viscosity.is_hand_tuned();
                    let same_as_fixed = visc == ViscModel::Compensated && n == finest && hand_tuned;
                    s.viscosity = match visc {
                        ViscModel::Fixed if hand_tuned => base.viscosity,
                        ViscModel::Compensated if same_as_fixed => base.viscosity,
                        ViscModel::Fixed | ViscModel::Compensated => {
                            ViscositySpec::ArtificialForNu { nu: nu_ref, beta }
                        }
                        ViscModel::Laminar | ViscModel::LaminarBe | ViscModel::LaminarCn => {
                            ViscositySpec::Laminar {
                                nu: nu_ref,
                                normalisation: Default::default(),
                            }
                        }
                    };
                    s.viscous_scheme = match visc {
                        ViscModel::LaminarBe => sph_run::scene::ViscousScheme::BackwardEuler,
                        ViscModel::LaminarCn => sph_run::scene::ViscousScheme::CrankNicolson,
                        _ => sph_run::scene::ViscousScheme::Explicit,
                    };
                    // A channel without a reference of its own is compared
                    // with plane Poiseuille flow.
                    if channel && base.reference == Reference::None {
                        s.reference = Reference::Poiseuille;
                    }
                    if check {
                        let steps = cfg.strategy_steps.expect("check runs have a length");
                        s.time.max_steps = Some(steps);
                        s.time.until_settled = false;
                        s.output.plots = false;
                    }
                    s.name = format!(
                        "{}-{}-{}-{}-{}{}",
                        base.name,
                        n,
                        walls.name(),
                        if same_as_fixed {
                            ViscModel::Fixed.name()
                        } else {
                            visc.name()
                        },
                        strategy.name(),
                        if check { "-check" } else { "" }
                    );
                    s.validate("<sweep>").map_err(|e| e.to_string())?;
                    // Keyed by the scene and the code that runs it.
                    let key = run_key(&s);
                    specs.push(RunSpec {
                        particles: n,
                        neighbors: strategy,
                        walls,
                        viscosity: visc,
                        scene: s,
                        key,
                        check,
                    });
                }
            }
        }
    }
    Ok(specs)
}

/// The observed convergence order from `(particles, error)` pairs, at
/// least three: the order in the spacing `dx ∝ N^(-1/2)`, fitted by least
/// squares (`sph_run::fit::observed_order`).
pub fn observed_order(pts: &[(f64, f64)]) -> Option<f64> {
    if pts.len() < 3 {
        return None;
    }
    let in_dx: Vec<(f64, f64)> = pts.iter().map(|&(n, e)| (1.0 / n.sqrt(), e)).collect();
    sph_run::fit::observed_order(&in_dx)
}

/// Where a run of key `key` lives under a study's folder `root`.
pub fn run_dir(root: &Path, key: &str) -> PathBuf {
    root.join("runs").join(key)
}

/// Values of one finished run, read from its `summary.json`.
#[derive(Debug, Clone, Default)]
pub struct RunResult {
    /// Actual particle count.
    pub particles: u64,
    /// `α` used (artificial viscosity), else NaN.
    pub alpha: f64,
    /// Kinematic viscosity of the run.
    pub nu: f64,
    /// Smoothing length (m).
    pub h: f64,
    /// Steps.
    pub steps: u64,
    /// Simulated end time.
    pub end_time: f64,
    /// Whether it stopped on settling.
    pub stopped_settled: bool,
    /// Settling time (simulated).
    pub settling_time: f64,
    /// Wall time to settle.
    pub settling_wall_time: f64,
    /// Peak bin velocity.
    pub peak_velocity: f64,
    /// Final centre velocity.
    pub centre_velocity: f64,
    /// `F L²/(8 u_max)`.
    pub implied_nu: f64,
    /// Mean velocity of the wall bins.
    pub wall_slip: f64,
    /// Spread of the final profile's bin counts (0: the lattice is intact).
    pub bin_count_spread: f64,
    /// Relative L2 error against the analytic profile.
    pub l2_error: f64,
    /// Relative max error.
    pub max_error: f64,
    /// Largest density deviation.
    pub max_density_deviation: f64,
    /// Particles outside.
    pub particles_outside: u64,
    /// Wall time of the run.
    pub wall_time: f64,
    /// Neighbour-search time per step.
    pub neighbor_time_per_step: f64,
    /// Neighbour-search time per list build.
    pub neighbor_time_per_build: f64,
    /// The end state's digest (`summary.json`'s `state_digest`).
    pub state_digest: String,
    /// Particle-steps per second.
    pub particle_steps_per_second: f64,
    /// Worker threads the run had.
    pub threads: u64,
    /// `(y, u_mean)` of the final profile.
    pub profile: Vec<(f64, f64)>,
    /// `(y, p_mean)` of the final pressure profile.
    pub pressure: Vec<(f64, f64)>,
    /// The profile file's bytes (for the identity check).
    pub profile_bytes: Vec<u8>,
    /// The run's folder.
    pub dir: PathBuf,
}

/// `(first column, second column)` of a profile output (`y` or `r`, then
/// the bin mean), with the file's bytes; empty where it is absent.
fn read_profile(path: &Path, mean: &str) -> (Vec<(f64, f64)>, Vec<u8>) {
    let bytes = std::fs::read(path).unwrap_or_default();
    let pts = ["y", "r"]
        .iter()
        .find_map(|axis| sph_run::read::columns(path, &[axis, mean]).ok())
        .map(|c| c[0].iter().copied().zip(c[1].iter().copied()).collect())
        .unwrap_or_default();
    (pts, bytes)
}

/// Reads a finished run from its folder: `None` if it is absent, for
/// another scene or other code, or did not complete.
pub fn read_result(dir: &Path, scene: &Scene) -> Option<RunResult> {
    let s = sph_run::Summary::read(dir).ok()?;
    if &s.scene != scene
        || s.status != sph_run::Status::Completed
        || s.source_hash != sph_run::SOURCE_HASH
    {
        return None;
    }
    let (profile, profile_bytes) = read_profile(&dir.join("profile.csv"), "u_mean");
    let (pressure, _) = read_profile(&dir.join("pressure.csv"), "p_mean");
    let alpha = s.derived.viscous.alpha().unwrap_or(f64::NAN);
    let nan = f64::NAN;
    let errors = s.reference_errors.as_ref();
    Some(RunResult {
        particles: s.derived.particles as u64,
        alpha,
        nu: s.derived.nu,
        h: s.derived.h,
        steps: s.steps,
        end_time: s.end_time,
        stopped_settled: s.stopped_settled,
        settling_time: s.settling.map_or(nan, |t| t.time),
        settling_wall_time: s.settling.map_or(nan, |t| t.wall_time),
        peak_velocity: s.peak_velocity,
        centre_velocity: s.final_centre_velocity,
        implied_nu: s.implied_nu.unwrap_or(nan),
        wall_slip: s.wall_slip_velocity.unwrap_or(nan),
        bin_count_spread: s.bin_count_spread.unwrap_or(nan),
        l2_error: errors.map_or(nan, |e| e.l2),
        max_error: errors.map_or(nan, |e| e.max),
        max_density_deviation: s.max_density_deviation,
        particles_outside: s.particles_outside as u64,
        wall_time: s.wall_time,
        neighbor_time_per_step: s.phases.neighbors / s.steps.max(1) as f64,
        neighbor_time_per_build: s.phases.neighbors / s.list_builds.max(1) as f64,
        state_digest: s.state_digest,
        particle_steps_per_second: s.particle_steps_per_second,
        threads: s.threads as u64,
        profile,
        pressure,
        profile_bytes,
        dir: dir.to_path_buf(),
    })
}

/// Runs the matrix (or this shard's slice of it), skipping finished runs;
/// returns how many ran.
pub fn run(cfg: &SweepConfig, specs: &[RunSpec]) -> Result<usize, String> {
    let mine: Vec<&RunSpec> = specs
        .iter()
        .enumerate()
        .filter(|(i, _)| cfg.shard.is_none_or(|(k, n)| i % n == k))
        .map(|(_, s)| s)
        .filter(|s| read_result(&run_dir(&cfg.out, &s.key), &s.scene).is_none())
        .collect();
    // A run that two cells of the matrix share (the compensated run at the
    // finest count is the fixed one) is made once.
    let mut seen = std::collections::HashSet::new();
    let mut mine: Vec<&RunSpec> = mine.into_iter().filter(|s| seen.insert(&s.key)).collect();
    // Longest first (full runs by particle count, then the short checks),
    // so the last runs in flight are short ones and no core idles long at
    // the end; which run goes where does not change any result.
    mine.sort_by_key(|s| (s.check, std::cmp::Reverse(s.particles)));
    let total = mine.len();
    say!(
        "sweep: {} runs in the matrix, {} in this slice still to run",
        specs.len(),
        total
    );
    let jobs = cfg.jobs.max(1).min(total.max(1));
    let done = AtomicUsize::new(0);
    let t0 = Instant::now();
    let outcomes = crate::jobs::map(
        &mine,
        jobs,
        crate::jobs::threads_per_job(jobs),
        |_, spec| {
            let out = run_dir(&cfg.out, &spec.key);
            let r = sph_run::run(
                &spec.scene,
                &RunOptions {
                    out,
                    progress: false,
                    ..Default::default()
                },
            );
            let d = done.fetch_add(1, Ordering::SeqCst) + 1;
            match r {
                Ok(s) => {
                    say!(
                        "[{d}/{total}] {:>5} particles {:<11} {:<5} {:<7}: {:.1} s wall, {} steps ({:.0} s elapsed)",
                        s.derived.particles,
                        spec.viscosity.name(),
                        spec.neighbors.name(),
                        spec.walls.name(),
                        s.wall_time,
                        s.steps,
                        t0.elapsed().as_secs_f64()
                    );
                    None
                }
                Err(e) => {
                    say!("[{d}/{total}] {} failed: {e}", spec.scene.name);
                    Some(format!("{}: {e}", spec.scene.name))
                }
            }
        },
    );
    let errors: Vec<String> = outcomes.into_iter().flatten().collect();
    if errors.is_empty() {
        Ok(total)
    } else {
        Err(format!(
            "{} runs failed:\n{}",
            errors.len(),
            errors.join("\n")
        ))
    }
}

/// Columns of `runs.csv` that are measurements of the machine (they differ
/// between two executions of the same run); they come last.
pub const TIMING_COLUMNS: usize = 4;

/// Reads every run of the matrix from the first of `from` that holds it and
/// writes `runs.csv`, the plots and `report.md` into `out`. Returns how many
/// runs were missing.
pub fn collect(specs: &[RunSpec], from: &[PathBuf], out: &Path) -> Result<usize, String> {
    std::fs::create_dir_all(out).map_err(|e| format!("{}: {e}", out.display()))?;
    let mut rows: Vec<(&RunSpec, RunResult)> = Vec::new();
    let mut missing = 0;
    for spec in specs {
        let r = from
            .iter()
            .find_map(|root| read_result(&run_dir(root, &spec.key), &spec.scene));
        match r {
            Some(r) => rows.push((spec, r)),
            None => missing += 1,
        }
    }
    let mut csv = String::from(
        "particles_requested,particles,neighbors,walls,viscosity,run,alpha,nu,steps,end_time,stopped_settled,settling_time,peak_velocity,centre_velocity,implied_nu,wall_slip_velocity,l2_error,max_error,max_density_deviation,particles_outside,bin_count_spread,state_digest,key,wall_time,settling_wall_time,neighbor_time_per_step,particle_steps_per_second\n",
    );
    for (s, r) in &rows {
        let _ = writeln!(
            csv,
            "{},{},{},{},{},{},{:e},{:e},{},{:e},{},{:e},{:e},{:e},{:e},{:e},{:e},{:e},{:e},{},{:e},{},{},{:e},{:e},{:e},{:e}",
            s.particles,
            r.particles,
            s.neighbors.name(),
            s.walls.name(),
            s.viscosity.name(),
            if s.check { "check" } else { "full" },
            r.alpha,
            r.nu,
            r.steps,
            r.end_time,
            r.stopped_settled,
            r.settling_time,
            r.peak_velocity,
            r.centre_velocity,
            r.implied_nu,
            r.wall_slip,
            r.l2_error,
            r.max_error,
            r.max_density_deviation,
            r.particles_outside,
            r.bin_count_spread,
            r.state_digest,
            s.key,
            r.wall_time,
            r.settling_wall_time,
            r.neighbor_time_per_step,
            r.particle_steps_per_second
        );
    }
    write(out, "runs.csv", &csv)?;
    report(&rows, out, missing)?;
    Ok(missing)
}

#[cfg(test)]
mod tests {
    use super::observed_order;

    #[test]
    fn observed_order_of_a_power_law() {
        // error = 3 dx² with dx = N^(-1/2): order 2 exactly.
        let pts: Vec<(f64, f64)> = [300.0, 1000.0, 3000.0, 10000.0]
            .iter()
            .map(|&n: &f64| (n, 3.0 / n))
            .collect();
        assert!((observed_order(&pts).unwrap() - 2.0).abs() < 1e-12);
        assert_eq!(observed_order(&pts[..2]), None);
    }
}
