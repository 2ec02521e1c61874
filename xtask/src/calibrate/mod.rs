//! `cargo xtask calibrate`: the cheapest particle count that reproduces a
//! reference run, with a scene parameter fitted per count.
//!
//! The paper tunes the artificial viscosity of a coarse run by hand until
//! its response matches a fine one. Here the reference (`N_ref` particles)
//! runs once; for each coarse count the chosen parameters (scene paths,
//! `viscosity.alpha` by default) are fitted so that the coarse run's
//! response matches the reference's:
//!
//! - `profile`: the RMS distance of the two final velocity profiles on a
//!   common grid of [`GRID`] points across the overlap of their bins, over
//!   the reference's peak;
//! - `peak`: the relative difference of the peak bin velocities;
//! - `settling`: the relative difference of the settling times (a run that
//!   never settles counts its end time, a lower bound of its settling time);
//! - `all`: the sum of the three.
//!
//! Every evaluation is a whole run (stopped where the scene stops it: once
//! settled, or at its end). One parameter is fitted by Brent's method
//! (parabolic steps safeguarded by golden sections) on the logarithm of the
//! parameter, after a downhill bracket from the start value; several at once
//! by the Nelder–Mead simplex, also in logarithms. Parameters must be
//! positive. Runs are kept under `runs/<hash of scene and code>` like the
//! sweep's, so an interrupted calibration resumes where it stopped, and a
//! repeated one runs nothing.
//!
//! Where the parameter is `viscosity.alpha` of an artificial viscosity, each
//! count also runs the rule `α = C ν_ref/(h c)` (`ν_ref` the reference run's
//! effective viscosity, `C` the lattice constant), which is the fit's start
//! value and the comparison the report draws.

mod optimise;
mod report;

pub use optimise::{brent_minimise, nelder_mead, power_law};
pub use report::{report, table};

use crate::say;
use crate::sweep::{RunResult, read_result, run_dir, run_key};
use sph_run::calibration::{Calibration, CalibrationEntry};
use sph_run::scene::{Resolution, ViscositySpec};
use sph_run::{RunOptions, Scene};
use std::path::{Path, PathBuf};
use std::sync::Mutex;

/// Points of the common grid the profiles are compared on.
pub const GRID: usize = 65;

/// What the fit matches.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Match {
    /// The final velocity profile (RMS over the reference peak).
    Profile,
    /// The peak bin velocity.
    Peak,
    /// The settling time.
    Settling,
    /// The sum of the three.
    All,
}

impl Match {
    /// Name in flags and tables.
    pub fn name(self) -> &'static str {
        match self {
            Match::Profile => "profile",
            Match::Peak => "peak",
            Match::Settling => "settling",
            Match::All => "all",
        }
    }
}

impl std::str::FromStr for Match {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "profile" => Ok(Match::Profile),
            "peak" => Ok(Match::Peak),
            "settling" => Ok(Match::Settling),
            "all" => Ok(Match::All),
            o => Err(format!(
                "unknown match `{o}` (profile, peak, settling, all)"
            )),
        }
    }
}

/// What a calibration runs.
#[derive(Debug, Clone)]
pub struct CalibrateConfig {
    /// Scene text and the name errors use.
    pub scene: (String, String),
    /// Overrides applied to every run.
    pub overrides: Vec<String>,
    /// Requested particle count of the reference run.
    pub reference: usize,
    /// Requested particle counts to calibrate.
    pub particles: Vec<usize>,
    /// What is matched.
    pub matching: Match,
    /// Parameters fitted (scene paths).
    pub params: Vec<String>,
    /// Start values (one per parameter); default: the rule's `α`, or the
    /// scene's values.
    pub start: Option<Vec<f64>>,
    /// The mismatch a user accepts: the report names the cheapest count
    /// that meets it.
    pub tolerance: f64,
    /// Stop once the parameter is known to this relative width.
    pub xtol: f64,
    /// Stop once the mismatch is below this.
    pub ftol: f64,
    /// Most runs per count.
    pub max_runs: usize,
    /// Output folder.
    pub out: PathBuf,
    /// Counts calibrated at once (the cores are shared out among them).
    pub jobs: usize,
}

/// The mismatch of one run against the reference, each a fraction.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Mismatch {
    /// RMS distance of the profiles over the reference's peak.
    pub profile: f64,
    /// `|u_peak − u_peak,ref| / u_peak,ref`.
    pub peak: f64,
    /// `|t_settle − t_settle,ref| / t_settle,ref` (NaN without a reference
    /// settling time).
    pub settling: f64,
}

impl Mismatch {
    /// A failed run: infinitely far.
    pub const FAILED: Mismatch = Mismatch {
        profile: f64::INFINITY,
        peak: f64::INFINITY,
        settling: f64::INFINITY,
    };

    /// The run `r` against the reference `reference`.
    pub fn of(r: &RunResult, reference: &RunResult) -> Mismatch {
        let settle = |x: &RunResult| {
            if x.settling_time.is_finite() {
                x.settling_time
            } else {
                x.end_time
            }
        };
        Mismatch {
            profile: profile_distance(&r.profile, &reference.profile),
            peak: ((r.peak_velocity - reference.peak_velocity) / reference.peak_velocity).abs(),
            settling: if reference.settling_time.is_finite() {
                ((settle(r) - reference.settling_time) / reference.settling_time).abs()
            } else {
                f64::NAN
            },
        }
    }

    /// The measure the fit minimises.
    pub fn value(&self, m: Match) -> f64 {
        match m {
            Match::Profile => self.profile,
            Match::Peak => self.peak,
            Match::Settling => self.settling,
            Match::All => self.profile + self.peak + self.settling,
        }
    }
}

/// Linear interpolation of a profile sorted by `y`, clamped at its ends.
fn interpolate(p: &[(f64, f64)], y: f64) -> f64 {
    let k = p.partition_point(|q| q.0 < y);
    if k == 0 {
        return p[0].1;
    }
    if k == p.len() {
        return p[p.len() - 1].1;
    }
    let (a, b) = (p[k - 1], p[k]);
    if b.0 == a.0 {
        return a.1;
    }
    a.1 + (b.1 - a.1) * (y - a.0) / (b.0 - a.0)
}

/// RMS distance of two profiles `(y, u)` on [`GRID`] points spread evenly
/// over the overlap of their bin centres, over the largest `|u|` of `reference`.
pub fn profile_distance(profile: &[(f64, f64)], reference: &[(f64, f64)]) -> f64 {
    let clean = |p: &[(f64, f64)]| {
        let mut v: Vec<(f64, f64)> = p
            .iter()
            .copied()
            .filter(|q| q.0.is_finite() && q.1.is_finite())
            .collect();
        v.sort_by(|a, b| a.0.total_cmp(&b.0));
        v
    };
    let (a, r) = (clean(profile), clean(reference));
    if a.len() < 2 || r.len() < 2 {
        return f64::INFINITY;
    }
    let lo = a[0].0.max(r[0].0);
    let hi = a[a.len() - 1].0.min(r[r.len() - 1].0);
    let scale = r.iter().map(|q| q.1.abs()).fold(0.0, f64::max);
    if hi <= lo || scale <= 0.0 {
        return f64::INFINITY;
    }
    let sum: f64 = (0..GRID)
        .map(|i| {
            let y = lo + (hi - lo) * i as f64 / (GRID - 1) as f64;
            (interpolate(&a, y) - interpolate(&r, y)).powi(2)
        })
        .sum();
    (sum / GRID as f64).sqrt() / scale
}

/// One run of a fit.
#[derive(Debug, Clone)]
pub struct Evaluation {
    /// The parameters' values.
    pub values: Vec<f64>,
    /// The run's folder name.
    pub key: String,
    /// The run, if it completed.
    pub result: Option<RunResult>,
    /// Against the reference.
    pub mismatch: Mismatch,
}

/// The fit at one particle count.
#[derive(Debug, Clone)]
pub struct CountFit {
    /// Requested count.
    pub particles: usize,
    /// The values the fit started from.
    pub start: Vec<f64>,
    /// Every run of the fit, in order.
    pub history: Vec<Evaluation>,
    /// The index in `history` of the best run.
    pub best: usize,
    /// Whether it stopped on a tolerance (not on the run limit).
    pub converged: bool,
    /// The rule's run (`α = C ν_ref/(h c)`), where it applies.
    pub rule: Option<Evaluation>,
}

impl CountFit {
    /// The best run.
    pub fn best(&self) -> &Evaluation {
        &self.history[self.best]
    }
}

/// A whole calibration.
#[derive(Debug, Clone)]
pub struct Calibrated {
    /// The reference run.
    pub reference: RunResult,
    /// One fit per count, in the order asked.
    pub fits: Vec<CountFit>,
    /// Whether the rule applies (the parameter is an artificial `α`).
    pub has_rule: bool,
}

/// Whether a folder holds a failed run of exactly this scene and code.
fn failed_before(dir: &Path, scene: &Scene) -> bool {
    sph_run::Summary::read(dir).is_ok_and(|s| {
        s.status == sph_run::Status::Failed
            && s.source_hash == sph_run::SOURCE_HASH
            && &s.scene == scene
    })
}

/// Runs `scene` (or reads it back if this code ran it before) under
/// `root/runs/<key>`; `Ok(None)` where the run failed (its folder keeps
/// the failed run's outputs).
fn run_cached(root: &Path, scene: &Scene) -> Result<(String, Option<RunResult>), String> {
    let key = run_key(scene);
    let dir = run_dir(root, &key);
    if let Some(r) = read_result(&dir, scene) {
        return Ok((key, Some(r)));
    }
    if failed_before(&dir, scene) {
        return Ok((key, None));
    }
    let opts = RunOptions {
        out: dir.clone(),
        progress: false,
        ..Default::default()
    };
    match sph_run::run(scene, &opts) {
        Ok(_) => {}
        Err(sph_run::RunError::Simulation(e)) => {
            say!("  {}: failed: {e}", scene.name);
            return Ok((key, None));
        }
        Err(e) => return Err(format!("{}: {e}", scene.name)),
    }
    let r = read_result(&dir, scene)
        .ok_or_else(|| format!("{}: the run left no readable summary", dir.display()))?;
    Ok((key, Some(r)))
}

/// The scene at `n` particles with the calibration's common settings.
fn at_count(base: &Scene, n: usize) -> Scene {
    let mut s = base.clone();
    s.resolution = Resolution::Particles(n);
    s.output.plots = false;
    s.output.vtk_interval = None;
    s
}

/// `base` with the parameters set, named after the fit.
fn with_values(base: &Scene, params: &[String], values: &[f64]) -> Result<Scene, String> {
    let over: Vec<String> = params
        .iter()
        .zip(values)
        .map(|(p, v)| format!("{p}={v:?}"))
        .collect();
    let s = sph_run::overrides::apply(base, &over).map_err(
        |sph_run::scene::FieldError {
             field: k,
             message: m,
         }| format!("--param {k}: {m}"),
    )?;
    s.validate("<calibrate>").map_err(|e| e.to_string())?;
    Ok(s)
}

/// The whole calibration: the reference, then every count (`jobs` at a
/// time), each fit from its start values.
pub fn calibrate(cfg: &CalibrateConfig) -> Result<Calibrated, String> {
    if cfg.params.is_empty() {
        return Err("--param: no parameter to fit".into());
    }
    if cfg.particles.is_empty() {
        return Err("--particles: no count to calibrate".into());
    }
    if let Some(st) = &cfg.start
        && st.len() != cfg.params.len()
    {
        return Err(format!(
            "--start: {} values for {} parameters",
            st.len(),
            cfg.params.len()
        ));
    }
    let (text, file) = &cfg.scene;
    let base = Scene::load(text, file, &cfg.overrides).map_err(|e| e.to_string())?;
    for p in &cfg.params {
        sph_run::overrides::get_number(&base, p).map_err(
            |sph_run::scene::FieldError {
                 field: k,
                 message: m,
             }| format!("--param {k}: {m}"),
        )?;
    }
    std::fs::create_dir_all(&cfg.out).map_err(|e| format!("{}: {e}", cfg.out.display()))?;
    let jobs = cfg.jobs.max(1).min(cfg.particles.len());
    let threads = crate::jobs::threads_per_job(jobs);
    let pool = || {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .map_err(|e| format!("thread pool: {e}"))
    };
    // The reference runs on as many threads as each fit's runs, so that
    // their wall times compare.
    let mut reference_scene = at_count(&base, cfg.reference);
    reference_scene.name = format!("{}-{}-reference", base.name, cfg.reference);
    say!(
        "calibrate: reference, {} particles, {threads} thread(s)",
        cfg.reference
    );
    let (_, reference) = pool()?.install(|| run_cached(&cfg.out, &reference_scene))?;
    let reference = reference.ok_or("the reference run failed (see its summary.json)")?;
    if cfg.matching != Match::Profile
        && cfg.matching != Match::Peak
        && !reference.settling_time.is_finite()
    {
        return Err(format!(
            "--match {}: the reference run did not settle, so it has no settling time to match",
            cfg.matching.name()
        ));
    }
    let has_rule = cfg.params.len() == 1
        && cfg.params[0] == "viscosity.alpha"
        && base.viscosity.is_hand_tuned();
    let beta = base.viscosity.beta();
    let fits = crate::jobs::map(&cfg.particles, jobs, threads, |_, &n| {
        fit_count(cfg, &base, n, &reference, has_rule, beta)
    })
    .into_iter()
    .collect::<Result<Vec<_>, _>>()?;
    Ok(Calibrated {
        reference,
        fits,
        has_rule,
    })
}

fn fit_count(
    cfg: &CalibrateConfig,
    base: &Scene,
    n: usize,
    reference: &RunResult,
    has_rule: bool,
    beta: f64,
) -> Result<CountFit, String> {
    let scene = at_count(base, n);
    let rule = if has_rule {
        let mut s = scene.clone();
        s.viscosity = ViscositySpec::ArtificialForNu {
            nu: reference.nu,
            beta,
        };
        s.name = format!("{}-{n}-rule", base.name);
        let (key, r) = run_cached(&cfg.out, &s)?;
        let alpha = r.as_ref().map_or(f64::NAN, |r| r.alpha);
        let mismatch = r
            .as_ref()
            .map_or(Mismatch::FAILED, |r| Mismatch::of(r, reference));
        Some(Evaluation {
            values: vec![alpha],
            key,
            result: r,
            mismatch,
        })
    } else {
        None
    };
    let start: Vec<f64> = match (&cfg.start, &rule) {
        (Some(st), _) => st.clone(),
        (None, Some(r)) if r.values[0].is_finite() => r.values.clone(),
        _ => cfg
            .params
            .iter()
            .map(|p| {
                sph_run::overrides::get_number(&scene, p).map_err(
                    |sph_run::scene::FieldError {
                         field: k,
                         message: m,
                     }| format!("{k}: {m}"),
                )
            })
            .collect::<Result<_, _>>()?,
    };
    if let Some(v) = start.iter().find(|v| !(v.is_finite() && **v > 0.0)) {
        return Err(format!(
            "{n} particles: start value {v} is not positive (the fit works on logarithms; give --start)"
        ));
    }
    let history = Mutex::new(Vec::<Evaluation>::new());
    let mut objective = |u: &[f64]| -> Result<f64, String> {
        let values: Vec<f64> = u.iter().map(|x| x.exp()).collect();
        let mut s = with_values(&scene, &cfg.params, &values)?;
        s.name = format!("{}-{n}-fit", base.name);
        let (key, r) = run_cached(&cfg.out, &s)?;
        let mismatch = r
            .as_ref()
            .map_or(Mismatch::FAILED, |r| Mismatch::of(r, reference));
        let value = mismatch.value(cfg.matching);
        say!(
            "  {n:>6} particles: {} -> {} mismatch {:.4}%",
            cfg.params
                .iter()
                .zip(&values)
                .map(|(p, v)| format!("{p}={v:.6e}"))
                .collect::<Vec<_>>()
                .join(" "),
            cfg.matching.name(),
            100.0 * value
        );
        history.lock().expect("lock").push(Evaluation {
            values,
            key,
            result: r,
            mismatch,
        });
        // A failed run (or a NaN measure) is as far as can be.
        Ok(if value.is_nan() { f64::INFINITY } else { value })
    };
    let u0: Vec<f64> = start.iter().map(|v| v.ln()).collect();
    let converged = if u0.len() == 1 {
        let mut f1 = |x: f64| objective(&[x]);
        brent_minimise(&mut f1, u0[0], 2f64.ln(), cfg.xtol, cfg.ftol, cfg.max_runs)?
    } else {
        nelder_mead(
            &mut objective,
            &u0,
            1.5f64.ln(),
            cfg.xtol,
            cfg.ftol,
            cfg.max_runs,
        )?
    };
    let history = history.into_inner().expect("lock");
    let best = history
        .iter()
        .enumerate()
        .min_by(|a, b| {
            let (x, y) = (
                a.1.mismatch.value(cfg.matching),
                b.1.mismatch.value(cfg.matching),
            );
            x.total_cmp(&y)
        })
        .map(|(i, _)| i)
        .ok_or("no run was made")?;
    Ok(CountFit {
        particles: n,
        start,
        history,
        best,
        converged,
        rule,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    type Seen = std::rc::Rc<std::cell::RefCell<Vec<f64>>>;
    type Case = (fn(f64) -> f64, f64);

    fn counted(f: impl Fn(f64) -> f64) -> (impl FnMut(f64) -> Result<f64, String>, Seen) {
        let seen = std::rc::Rc::new(std::cell::RefCell::new(Vec::new()));
        let s = seen.clone();
        (
            move |x| {
                s.borrow_mut().push(x);
                Ok(f(x))
            },
            seen,
        )
    }

    fn best(seen: &[f64], f: impl Fn(f64) -> f64) -> f64 {
        *seen
            .iter()
            .min_by(|a, b| f(**a).total_cmp(&f(**b)))
            .unwrap()
    }

    #[test]
    fn brent_finds_smooth_and_kinked_minima_to_its_tolerance() {
        // A parabola, a kink (the distance of two profiles near a match),
        // and a minimum behind the start.
        let cases: [Case; 3] = [
            (|x| (x - 3.0).powi(2) + 1.0, 3.0),
            (|x| (x - 1.3).abs(), 1.3),
            (|x| ((x + 2.0) * (x + 2.0) + 0.1).sqrt(), -2.0),
        ];
        for (f, xmin) in cases {
            let (mut g, seen) = counted(f);
            assert!(brent_minimise(&mut g, 0.0, 0.7, 1e-4, 0.0, 60).unwrap());
            let x = best(&seen.borrow(), f);
            assert!((x - xmin).abs() < 1e-4, "{x} vs {xmin}");
            assert!(seen.borrow().len() < 60);
        }
        // The run limit stops it and says so.
        let (mut g, _) = counted(|x| (x - 50.0).powi(2));
        assert!(!brent_minimise(&mut g, 0.0, 0.1, 1e-6, 0.0, 5).unwrap());
        // A failed evaluation (infinite) bounds the bracket like a rise.
        let f = |x: f64| {
            if x > 2.0 {
                f64::INFINITY
            } else {
                (x - 1.5).powi(2)
            }
        };
        let (mut g, seen) = counted(f);
        assert!(brent_minimise(&mut g, 0.0, 1.0, 1e-4, 0.0, 60).unwrap());
        assert!((best(&seen.borrow(), f) - 1.5).abs() < 1e-4);
    }

    #[test]
    fn nelder_mead_finds_a_two_parameter_minimum() {
        let mut best = (f64::INFINITY, vec![]);
        let mut f = |x: &[f64]| {
            let v = (x[0] - 1.0).powi(2) + 3.0 * (x[1] + 0.5).powi(2) + 0.5 * x[0] * x[1];
            if v < best.0 {
                best = (v, x.to_vec());
            }
            Ok(v)
        };
        assert!(nelder_mead(&mut f, &[0.0, 0.0], 0.4, 1e-6, -1.0, 400).unwrap());
        // The minimum of the quadratic: ∇ = 0 at (1.1064, -0.5922).
        let (x, y) = (best.1[0], best.1[1]);
        assert!(
            (2.0 * (x - 1.0) + 0.5 * y).abs() < 1e-4 && (6.0 * (y + 0.5) + 0.5 * x).abs() < 1e-4,
            "{x} {y}"
        );
    }

    #[test]
    fn power_law_and_profile_distance() {
        let pts: Vec<(f64, f64)> = [1e-4, 2e-4, 5e-4]
            .iter()
            .map(|&h: &f64| (h, 3.0 * h.powf(-1.2)))
            .collect();
        let (a, b) = power_law(&pts).unwrap();
        assert!((a / 3.0 - 1.0).abs() < 1e-9 && (b + 1.2).abs() < 1e-9);
        assert!(power_law(&pts[..1]).is_none());
        // The same profile binned on other points is 0 away (it is linear
        // between bins); scaled by 1.02 it is 2% of the RMS over the peak.
        let r: Vec<(f64, f64)> = (0..11).map(|i| (i as f64 * 0.1, 1.0 + i as f64)).collect();
        let p: Vec<(f64, f64)> = (0..21)
            .map(|i| (i as f64 * 0.05, 1.0 + i as f64 * 0.5))
            .collect();
        assert!(profile_distance(&p, &r) < 1e-12);
        let q: Vec<(f64, f64)> = r.iter().map(|&(y, u)| (y, 1.02 * u)).collect();
        let rms = ((0..GRID)
            .map(|i| (1.0 + 10.0 * i as f64 / (GRID - 1) as f64).powi(2))
            .sum::<f64>()
            / GRID as f64)
            .sqrt();
        assert!((profile_distance(&q, &r) - 0.02 * rms / 11.0).abs() < 1e-12);
        assert!(profile_distance(&q[..1], &r).is_infinite());
    }
}
