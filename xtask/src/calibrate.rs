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

use crate::plot::{Series, chart};
use crate::sweep::{RunResult, read_result, run_dir, run_key};
use sph_run::calibration::{Calibration, CalibrationEntry};
use sph_run::scene::{Resolution, ViscositySpec};
use sph_run::{RunOptions, Scene};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};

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
            println!("  {}: failed: {e}", scene.name);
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
    let cores = std::thread::available_parallelism().map_or(2, |n| n.get());
    let threads = (cores / jobs).max(1);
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
    println!(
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
    let next = AtomicUsize::new(0);
    let fits: Mutex<Vec<Option<Result<CountFit, String>>>> =
        Mutex::new(vec![None; cfg.particles.len()]);
    std::thread::scope(|scope| {
        for _ in 0..jobs {
            scope.spawn(|| {
                let pool = pool().expect("thread pool");
                loop {
                    let k = next.fetch_add(1, Ordering::SeqCst);
                    let Some(&n) = cfg.particles.get(k) else {
                        break;
                    };
                    let r = pool.install(|| fit_count(cfg, &base, n, &reference, has_rule, beta));
                    fits.lock().expect("lock")[k] = Some(r);
                }
            });
        }
    });
    let fits = fits
        .into_inner()
        .expect("lock")
        .into_iter()
        .map(|f| f.expect("every count was fitted"))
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
        println!(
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

/// A memo of `f` by the bits of its argument: Brent and the bracket may
/// ask for a point twice.
struct Memo<'a, F: FnMut(f64) -> Result<f64, String>> {
    f: &'a mut F,
    seen: Vec<(u64, f64)>,
    evals: usize,
}

impl<F: FnMut(f64) -> Result<f64, String>> Memo<'_, F> {
    fn at(&mut self, x: f64) -> Result<f64, String> {
        if let Some(&(_, v)) = self.seen.iter().find(|(b, _)| *b == x.to_bits()) {
            return Ok(v);
        }
        let v = (self.f)(x)?;
        self.evals += 1;
        self.seen.push((x.to_bits(), v));
        Ok(v)
    }
}

/// Minimises `f` from `x0`: a downhill bracket with steps growing by the
/// golden ratio from `step`, then Brent's method until the minimum is
/// known within `±xtol`, `f` is below `ftol`, or `max_evals` evaluations
/// were made. Returns whether it stopped on a tolerance.
pub fn brent_minimise(
    f: &mut impl FnMut(f64) -> Result<f64, String>,
    x0: f64,
    step: f64,
    xtol: f64,
    ftol: f64,
    max_evals: usize,
) -> Result<bool, String> {
    const GOLD: f64 = 1.618_033_988_749_895;
    const CGOLD: f64 = 0.381_966_011_250_105;
    let mut m = Memo {
        f,
        seen: Vec::new(),
        evals: 0,
    };
    let (mut a, mut fa) = (x0, m.at(x0)?);
    if fa <= ftol {
        return Ok(true);
    }
    let (mut b, mut fb) = (x0 + step, m.at(x0 + step)?);
    if fb > fa {
        std::mem::swap(&mut a, &mut b);
        std::mem::swap(&mut fa, &mut fb);
    }
    // Downhill from a through b until f rises at c.
    let mut c = b + GOLD * (b - a);
    let mut fc = m.at(c)?;
    while fc < fb {
        if fb <= ftol {
            return Ok(true);
        }
        if m.evals >= max_evals {
            return Ok(false);
        }
        a = b;
        (b, fb) = (c, fc);
        c = b + GOLD * (b - a);
        fc = m.at(c)?;
    }
    let (mut lo, mut hi) = if a < c { (a, c) } else { (c, a) };
    let (mut x, mut fx) = (b, fb);
    let (mut w, mut fw) = (b, fb);
    let (mut v, mut fv) = (b, fb);
    let (mut d, mut e) = (0.0f64, 0.0f64);
    let tol1 = 0.5 * xtol;
    loop {
        let xm = 0.5 * (lo + hi);
        if (x - xm).abs() <= 2.0 * tol1 - 0.5 * (hi - lo) || fx <= ftol {
            return Ok(true);
        }
        if m.evals >= max_evals {
            return Ok(false);
        }
        let golden = |x: f64| if x >= xm { lo - x } else { hi - x };
        if e.abs() > tol1 {
            // A parabola through x, w and v.
            let r = (x - w) * (fx - fv);
            let mut q = (x - v) * (fx - fw);
            let mut p = (x - v) * q - (x - w) * r;
            q = 2.0 * (q - r);
            if q > 0.0 {
                p = -p;
            }
            q = q.abs();
            let e_prev = e;
            e = d;
            if !p.is_finite()
                || p.abs() >= (0.5 * q * e_prev).abs()
                || p <= q * (lo - x)
                || p >= q * (hi - x)
            {
                e = golden(x);
                d = CGOLD * e;
            } else {
                d = p / q;
                let u = x + d;
                if u - lo < 2.0 * tol1 || hi - u < 2.0 * tol1 {
                    d = tol1.copysign(xm - x);
                }
            }
        } else {
            e = golden(x);
            d = CGOLD * e;
        }
        let u = if d.abs() >= tol1 {
            x + d
        } else {
            x + tol1.copysign(d)
        };
        let fu = m.at(u)?;
        if fu <= fx {
            if u >= x {
                lo = x;
            } else {
                hi = x;
            }
            (v, fv) = (w, fw);
            (w, fw) = (x, fx);
            (x, fx) = (u, fu);
        } else {
            if u < x {
                lo = u;
            } else {
                hi = u;
            }
            if fu <= fw || w == x {
                (v, fv) = (w, fw);
                (w, fw) = (u, fu);
            } else if fu <= fv || v == x || v == w {
                (v, fv) = (u, fu);
            }
        }
    }
}

/// Minimises `f` over several variables by the Nelder–Mead simplex from
/// `x0` (first simplex: `x0` and `x0 + step e_k`), until every vertex is
/// within `xtol` of the best in every coordinate, the best is below
/// `ftol`, or `max_evals` evaluations were made. Returns whether it
/// stopped on a tolerance.
pub fn nelder_mead(
    f: &mut impl FnMut(&[f64]) -> Result<f64, String>,
    x0: &[f64],
    step: f64,
    xtol: f64,
    ftol: f64,
    max_evals: usize,
) -> Result<bool, String> {
    let n = x0.len();
    let mut evals = 0;
    let mut eval = |x: &[f64], evals: &mut usize| {
        *evals += 1;
        f(x)
    };
    let mut simplex: Vec<(Vec<f64>, f64)> = Vec::with_capacity(n + 1);
    let fx0 = eval(x0, &mut evals)?;
    simplex.push((x0.to_vec(), fx0));
    for k in 0..n {
        let mut x = x0.to_vec();
        x[k] += step;
        let fx = eval(&x, &mut evals)?;
        simplex.push((x, fx));
    }
    loop {
        simplex.sort_by(|a, b| a.1.total_cmp(&b.1));
        let best = simplex[0].clone();
        let size = simplex
            .iter()
            .flat_map(|(x, _)| x.iter().zip(&best.0).map(|(a, b)| (a - b).abs()))
            .fold(0.0, f64::max);
        if best.1 <= ftol || size <= xtol {
            return Ok(true);
        }
        if evals >= max_evals {
            return Ok(false);
        }
        let worst = simplex[n].clone();
        let centroid: Vec<f64> = (0..n)
            .map(|k| simplex[..n].iter().map(|(x, _)| x[k]).sum::<f64>() / n as f64)
            .collect();
        let along = |t: f64| -> Vec<f64> {
            centroid
                .iter()
                .zip(&worst.0)
                .map(|(c, w)| c + t * (c - w))
                .collect()
        };
        let xr = along(1.0);
        let fr = eval(&xr, &mut evals)?;
        if fr < best.1 {
            let xe = along(2.0);
            let fe = eval(&xe, &mut evals)?;
            simplex[n] = if fe < fr { (xe, fe) } else { (xr, fr) };
        } else if fr < simplex[n - 1].1 {
            simplex[n] = (xr, fr);
        } else {
            let (xc, fc) = if fr < worst.1 {
                let xc = along(0.5);
                let fc = eval(&xc, &mut evals)?;
                (xc, fc)
            } else {
                let xc = along(-0.5);
                let fc = eval(&xc, &mut evals)?;
                (xc, fc)
            };
            if fc < worst.1.min(fr) {
                simplex[n] = (xc, fc);
            } else {
                // Shrink towards the best.
                for vertex in simplex.iter_mut().skip(1) {
                    let x: Vec<f64> = vertex
                        .0
                        .iter()
                        .zip(&best.0)
                        .map(|(x, b)| b + 0.5 * (x - b))
                        .collect();
                    let fx = eval(&x, &mut evals)?;
                    *vertex = (x, fx);
                }
            }
        }
    }
}

/// `(a, b)` of `y = a x^b` by least squares in logarithms (at least two
/// points with positive coordinates).
pub fn power_law(pts: &[(f64, f64)]) -> Option<(f64, f64)> {
    let logs: Vec<(f64, f64)> = pts
        .iter()
        .filter(|p| p.0 > 0.0 && p.1 > 0.0 && p.0.is_finite() && p.1.is_finite())
        .map(|p| (p.0.ln(), p.1.ln()))
        .collect();
    if logs.len() < 2 {
        return None;
    }
    let n = logs.len() as f64;
    let mx = logs.iter().map(|p| p.0).sum::<f64>() / n;
    let my = logs.iter().map(|p| p.1).sum::<f64>() / n;
    let sxx: f64 = logs.iter().map(|p| (p.0 - mx).powi(2)).sum();
    if sxx <= 0.0 {
        return None;
    }
    let sxy: f64 = logs.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    let b = sxy / sxx;
    Some(((my - b * mx).exp(), b))
}

fn pct(x: f64) -> String {
    if x.is_finite() {
        format!("{:.2}%", 100.0 * x)
    } else {
        "–".into()
    }
}

/// The calibration table (`calibration.json`) of a calibration.
pub fn table(cfg: &CalibrateConfig, c: &Calibrated) -> Result<Calibration, String> {
    let base = Scene::parse(&cfg.scene.0, &cfg.scene.1).map_err(|e| e.to_string())?;
    Ok(Calibration {
        version: sph_run::calibration::VERSION,
        scene: base.name,
        params: cfg.params.clone(),
        reference_particles: cfg.reference,
        matching: cfg.matching.name().into(),
        entries: c
            .fits
            .iter()
            .map(|f| CalibrationEntry {
                particles: f.particles,
                values: f.best().values.clone(),
                mismatch: f.best().mismatch.value(cfg.matching),
            })
            .collect(),
    })
}

fn write(path: &Path, text: &str) -> Result<(), String> {
    sph_run::output::write_atomic(path, text.as_bytes())
        .map_err(|e| format!("{}: {e}", path.display()))
}

/// Writes `calibration.json`, `fits.csv` (every run), the figures and
/// `report.md` into the calibration folder.
pub fn report(cfg: &CalibrateConfig, c: &Calibrated) -> Result<(), String> {
    let out = &cfg.out;
    let table = table(cfg, c)?;
    write(
        &out.join(sph_run::calibration::FILE),
        &serde_json::to_string_pretty(&table).map_err(|e| e.to_string())?,
    )?;
    let m = cfg.matching;
    let r = &c.reference;
    // Every run of every fit.
    let mut csv = String::from("particles_requested,kind");
    for p in &cfg.params {
        let _ = write!(csv, ",{p}");
    }
    csv.push_str(
        ",profile_mismatch,peak_mismatch,settling_mismatch,particles,settling_time,wall_time,key\n",
    );
    for f in &c.fits {
        let rows = f
            .rule
            .iter()
            .map(|e| ("rule", e))
            .chain(f.history.iter().map(|e| ("fit", e)));
        for (kind, e) in rows {
            let _ = write!(csv, "{},{kind}", f.particles);
            for v in &e.values {
                let _ = write!(csv, ",{v:e}");
            }
            let rr = e.result.as_ref();
            let _ = writeln!(
                csv,
                ",{:e},{:e},{:e},{},{:e},{:e},{}",
                e.mismatch.profile,
                e.mismatch.peak,
                e.mismatch.settling,
                rr.map_or(0, |x| x.particles),
                rr.map_or(f64::NAN, |x| x.settling_time),
                rr.map_or(f64::NAN, |x| x.wall_time),
                e.key
            );
        }
    }
    write(&out.join("fits.csv"), &csv)?;

    // Figure 5 redrawn: the reference profile, the calibrated ones and the rule's.
    let mut profiles: Vec<Series> = vec![(
        format!("reference, {} particles", r.particles),
        r.profile.clone(),
    )];
    for f in &c.fits {
        if let Some(b) = &f.best().result {
            profiles.push((format!("{} calibrated", b.particles), b.profile.clone()));
        }
        if let Some(Some(rr)) = f.rule.as_ref().map(|e| &e.result) {
            profiles.push((format!("{} rule", rr.particles), rr.profile.clone()));
        }
    }
    let mm = |s: &[(f64, f64)]| s.iter().map(|p| (p.0 * 1e3, p.1)).collect::<Vec<_>>();
    let profiles: Vec<Series> = profiles.into_iter().map(|(n, p)| (n, mm(&p))).collect();
    write(
        &out.join("fig5_calibrated.svg"),
        &chart(
            "Final velocity profiles: calibrated and by rule, against the reference",
            "y (mm)",
            "u (m/s)",
            &profiles,
            false,
            false,
        )?,
    )?;

    // Cost of equivalence: mismatch against wall time.
    let point = |e: &Evaluation| {
        e.result
            .as_ref()
            .map(|x| (x.wall_time, 100.0 * e.mismatch.value(m)))
    };
    let mut cost: Vec<Series> = vec![
        (
            "calibrated".into(),
            c.fits.iter().filter_map(|f| point(f.best())).collect(),
        ),
        ("reference".into(), vec![(r.wall_time, 0.0)]),
    ];
    if c.has_rule {
        cost.push((
            "rule".into(),
            c.fits
                .iter()
                .filter_map(|f| f.rule.as_ref().and_then(point))
                .collect(),
        ));
    }
    let times: Vec<f64> = cost.iter().flat_map(|s| s.1.iter().map(|p| p.0)).collect();
    let (t0, t1) = times
        .iter()
        .fold((f64::INFINITY, 0.0f64), |(a, b), &t| (a.min(t), b.max(t)));
    if t0.is_finite() {
        cost.push((
            format!("tolerance {}", pct(cfg.tolerance)),
            vec![(t0, 100.0 * cfg.tolerance), (t1, 100.0 * cfg.tolerance)],
        ));
    }
    write(
        &out.join("cost.svg"),
        &chart(
            &format!("Cost of equivalence ({} mismatch)", m.name()),
            "wall time (s)",
            "mismatch (%)",
            &cost,
            true,
            false,
        )?,
    )?;

    // The fitted α(h) law beside the rule's.
    let mut law_text = String::new();
    if c.has_rule {
        let fitted: Vec<(f64, f64)> = c
            .fits
            .iter()
            .filter_map(|f| f.best().result.as_ref().map(|x| (x.h, f.best().values[0])))
            .collect();
        // The law is fitted over the counts that reach the tolerance (an
        // equivalence), or over all where fewer than two do (a compromise).
        let equivalent: Vec<(f64, f64)> = c
            .fits
            .iter()
            .filter(|f| f.best().mismatch.value(m) <= cfg.tolerance)
            .filter_map(|f| f.best().result.as_ref().map(|x| (x.h, f.best().values[0])))
            .collect();
        let (law_pts, law_kind) = if equivalent.len() >= 2 {
            (&equivalent, "over the counts within the tolerance")
        } else {
            (
                &fitted,
                "over every calibrated count; fewer than two are within the tolerance, so it \
                 describes the best compromise at each count, not an equivalence",
            )
        };
        let rule: Vec<(f64, f64)> = c
            .fits
            .iter()
            .filter_map(|f| f.rule.as_ref()?.result.as_ref().map(|x| (x.h, x.alpha)))
            .collect();
        let mut series: Vec<Series> = vec![
            ("calibrated".into(), mm(&fitted)),
            ("rule C ν_ref/(h c)".into(), mm(&rule)),
        ];
        if let Some((a, b)) = power_law(law_pts) {
            let (h0, h1) = law_pts.iter().fold((f64::INFINITY, 0.0f64), |(x, y), p| {
                (x.min(p.0), y.max(p.0))
            });
            let line: Vec<(f64, f64)> = (0..=20)
                .map(|i| {
                    let h = h0 * (h1 / h0).powf(i as f64 / 20.0);
                    (h, a * h.powf(b))
                })
                .collect();
            series.push((format!("fit α = {a:.3e} h^{b:.2}"), mm(&line)));
            let _ = writeln!(
                law_text,
                "Fitted law `α = {a:.4e} · h^{b:.3}` (h in m), {law_kind}; the rule's is \
                 `α ∝ h^-1`."
            );
        }
        write(
            &out.join("alpha_law.svg"),
            &chart(
                "Calibrated α against the smoothing length",
                "h (mm)",
                "α",
                &series,
                true,
                true,
            )?,
        )?;
    }

    // The text, from the numbers.
    let mut md = String::new();
    let _ = writeln!(md, "# Calibration of `{}`\n", table.scene);
    let _ = writeln!(
        md,
        "Reference: {} particles (requested {}), wall time {:.1} s, peak {:.4e} m/s, settling time {}. \
         Fitted: {}; matched: {} (`{}`). Tolerance asked: {}.\n",
        r.particles,
        cfg.reference,
        r.wall_time,
        r.peak_velocity,
        if r.settling_time.is_finite() {
            format!("{:.4} s", r.settling_time)
        } else {
            "none (not settled)".into()
        },
        cfg.params
            .iter()
            .map(|p| format!("`{p}`"))
            .collect::<Vec<_>>()
            .join(", "),
        m.name(),
        match m {
            Match::Profile => "RMS of the profile difference over the reference peak",
            Match::Peak => "relative peak difference",
            Match::Settling => "relative settling-time difference",
            Match::All => "profile + peak + settling",
        },
        pct(cfg.tolerance),
    );
    let mut head = String::from("| particles | ");
    for p in &cfg.params {
        let _ = write!(head, "{p} | ");
    }
    head.push_str("profile L2 | peak | settling | runs | converged | wall time / reference's |");
    if c.has_rule {
        head.push_str(" rule α | rule profile L2 | rule peak |");
    }
    let cols = head.matches('|').count() - 1;
    let _ = writeln!(md, "{head}\n|{}", "---|".repeat(cols));
    for f in &c.fits {
        let b = f.best();
        let n = b
            .result
            .as_ref()
            .map_or(f.particles as u64, |x| x.particles);
        let _ = write!(md, "| {n} | ");
        for v in &b.values {
            let _ = write!(md, "{v:.5e} | ");
        }
        let _ = write!(
            md,
            "{} | {} | {} | {} | {} | {} |",
            pct(b.mismatch.profile),
            pct(b.mismatch.peak),
            pct(b.mismatch.settling),
            f.history.len(),
            if f.converged { "yes" } else { "no (run limit)" },
            b.result.as_ref().map_or("–".into(), |x| format!(
                "{:.3}",
                x.wall_time / r.wall_time
            )),
        );
        if let Some(rule) = &f.rule {
            let _ = write!(
                md,
                " {:.5e} | {} | {} |",
                rule.values[0],
                pct(rule.mismatch.profile),
                pct(rule.mismatch.peak)
            );
        }
        md.push('\n');
    }
    md.push('\n');
    // The cheapest count within the tolerance.
    let meets: Vec<(&CountFit, &RunResult)> = c
        .fits
        .iter()
        .filter(|f| f.best().mismatch.value(m) <= cfg.tolerance)
        .filter_map(|f| f.best().result.as_ref().map(|x| (f, x)))
        .collect();
    match meets
        .iter()
        .min_by(|a, b| a.1.wall_time.total_cmp(&b.1.wall_time))
    {
        Some((f, x)) => {
            let _ = writeln!(
                md,
                "Cheapest count within {}: **{} particles** ({} mismatch {}), {:.1} s of wall time \
                 against the reference's {:.1} s ({:.1}× faster).\n",
                pct(cfg.tolerance),
                x.particles,
                m.name(),
                pct(f.best().mismatch.value(m)),
                x.wall_time,
                r.wall_time,
                r.wall_time / x.wall_time
            );
        }
        None => {
            let closest = c.fits.iter().min_by(|a, b| {
                a.best()
                    .mismatch
                    .value(m)
                    .total_cmp(&b.best().mismatch.value(m))
            });
            let _ = writeln!(
                md,
                "No calibrated count is within {}; the closest is {} particles at {}.\n",
                pct(cfg.tolerance),
                closest.map_or(0, |f| f
                    .best()
                    .result
                    .as_ref()
                    .map_or(f.particles as u64, |x| x.particles)),
                closest.map_or("–".into(), |f| pct(f.best().mismatch.value(m)))
            );
        }
    }
    // What limits the match where it stays above the tolerance: the part of
    // the profile difference that a change of the wall slip explains.
    for f in &c.fits {
        let b = f.best();
        let Some(x) = &b.result else { continue };
        if b.mismatch.profile <= cfg.tolerance {
            continue;
        }
        let slip = (x.wall_slip - r.wall_slip).abs() / r.peak_velocity;
        // The peaks the fit's runs reached, and the values that gave them.
        let done: Vec<(&Evaluation, &RunResult)> = f
            .history
            .iter()
            .filter_map(|e| e.result.as_ref().map(|x| (e, x)))
            .collect();
        let (p_lo, p_hi) = done
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), (_, x)| {
                (a.min(x.peak_velocity), b.max(x.peak_velocity))
            });
        let range = |k: usize| {
            done.iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), (e, _)| {
                    (a.min(e.values[k]), b.max(e.values[k]))
                })
        };
        let tried = cfg
            .params
            .iter()
            .enumerate()
            .map(|(k, p)| {
                let (a, b) = range(k);
                format!("`{p}` from {a:.3e} to {b:.3e}")
            })
            .collect::<Vec<_>>()
            .join(", ");
        let reach = if r.peak_velocity > p_hi || r.peak_velocity < p_lo {
            // The viscosity each run's peak implies, F L²/(8 u_max): its least
            // value is the dissipation this count keeps whatever the parameter.
            let nu_min = done
                .iter()
                .map(|(_, x)| x.implied_nu)
                .filter(|v| v.is_finite())
                .fold(f64::INFINITY, f64::min);
            format!(
                " No run of the fit reaches the reference's peak: over {tried} ({} runs) the \
                 peaks span {p_lo:.4} to {p_hi:.4} m/s against the reference's {:.4} m/s, so \
                 what holds this count back is not a value of the parameter{}.{}",
                done.len(),
                r.peak_velocity,
                if cfg.params.len() == 1 { "" } else { "s" },
                if nu_min.is_finite() && r.implied_nu.is_finite() && nu_min > r.implied_nu {
                    format!(
                        " The least viscosity a run of this count shows, `F L²/(8 u_max)`, is \
                         {nu_min:.3e} m²/s, above the reference's {:.3e} m²/s: the coarse \
                         liquid dissipates more than the reference does even where the fitted \
                         term is small.",
                        r.implied_nu
                    )
                } else {
                    String::new()
                }
            )
        } else {
            String::new()
        };
        // Runs within 5% of the best values: how much the measure moves
        // between nearly equal parameters (the noise of the end state).
        let near: Vec<f64> = done
            .iter()
            .filter(|(e, _)| {
                e.values
                    .iter()
                    .zip(&b.values)
                    .all(|(v, w)| (v / w - 1.0).abs() <= 0.05)
            })
            .map(|(e, _)| e.mismatch.value(m))
            .collect();
        let noise = if near.len() >= 3 {
            let (lo, hi) = near
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
                    (a.min(v), b.max(v))
                });
            format!(
                " The {} runs within 5% of the best values have {} mismatches from {} to {}: \
                 the end state varies that much between nearly equal parameters, so the fit \
                 cannot place the optimum closer than that noise.",
                near.len(),
                m.name(),
                pct(lo),
                pct(hi)
            )
        } else {
            String::new()
        };
        let _ = writeln!(
            md,
            "- {} particles: the best profile is {} off.{reach}{noise} Its wall slip is {:.4} m/s against \
             the reference's {:.4} m/s ({} of the reference peak){}",
            x.particles,
            pct(b.mismatch.profile),
            x.wall_slip,
            r.wall_slip,
            pct(slip),
            if slip.is_finite() && slip >= 0.5 * b.mismatch.profile {
                ": the slip at the walls accounts for much of the difference; fit a wall \
                 parameter too (`--param viscosity.alpha,walls.*.friction`)."
            } else {
                ": the slip explains little of it; the shape of the profile differs."
            }
        );
    }
    md.push('\n');
    md.push_str(&law_text);
    let _ = writeln!(
        md,
        "\nFigures: `fig5_calibrated.svg` (profiles), `cost.svg` (mismatch against wall time){}. \
         Every run is in `fits.csv`; the values per count in `calibration.json`, which \
         `sph run SCENE --particles N --calibration {}` applies.",
        if c.has_rule {
            ", `alpha_law.svg` (α against h)"
        } else {
            ""
        },
        out.display()
    );
    write(&out.join("report.md"), &md)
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
