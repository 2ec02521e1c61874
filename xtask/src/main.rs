//! `cargo xtask`: studies made of many runs.
//!
//!     cargo xtask sweep [--scene FILE] [--particles 300,600,1000,2000,3000]
//!                       [--neighbors grid,bvh] [--walls penalty,mirror,dummy]
//!                       [--viscosity fixed,compensated,laminar,laminar_be,laminar_cn] [--set [model:]key=value]...
//!                       [--out DIR] [--shard i/n] [--jobs J] [--strategy-steps N|full]
//!     cargo xtask sweep collect --from DIR [--from DIR]... [same matrix flags] [--out DIR]
//!     cargo xtask validation [--quick] [--out DIR]
//!     cargo xtask cavity-reference [--re RE] [--levels 3] [--run DIR]...
//!     cargo xtask calibrate [--scene S] [--reference N] [--particles N1,N2,…]
//!                           [--match profile|peak|settling|all] [--param PATH[,PATH]]
//!                           [--start V[,V]] [--tolerance T] [--set key=value]... [--out DIR]
#![forbid(unsafe_code)]

use clap::{Args, Parser, Subcommand};
use sph_neighbors::Strategy;
use std::path::PathBuf;
use std::process::ExitCode;
use xtask::sweep::{self, SweepConfig, ViscModel, WallModelKind};
use xtask::{say, say_err};

#[derive(Parser)]
#[command(name = "xtask", about = "Studies made of many runs of the sph driver")]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// The paper's particle-count study, crossed with strategies and models.
    Sweep {
        #[command(flatten)]
        args: SweepArgs,
        #[command(subcommand)]
        action: Option<SweepAction>,
    },
    /// Deliberately hard runs, classified stable or unstable, and the stable
    /// region against the time-step rule.
    Stress {
        /// A smaller matrix (for a quick look).
        #[arg(long)]
        quick: bool,
        /// Output folder.
        #[arg(long, default_value = "out/stress")]
        out: PathBuf,
    },
    /// Every case with an analytic reference, over particle counts, wall
    /// models and kernels: the validation tables.
    Validation {
        /// The smallest counts only (for a quick look).
        #[arg(long)]
        quick: bool,
        /// Output folder.
        #[arg(long, default_value = "out/validation")]
        out: PathBuf,
    },
    /// The cheapest particle count that reproduces a reference run: a scene
    /// parameter (the artificial viscosity's α by default) fitted per count.
    Calibrate(CalibrateArgs),
    /// The transient error of the implicit viscous schemes against the time
    /// step, and their observed orders.
    Timestep(TimestepArgs),
    /// A converged finite-difference reference for the lid-driven cavity's
    /// centrelines at Ghia et al.'s points (Richardson-extrapolated), Ghia's
    /// tables against it where they tabulated the number, and runs'
    /// `cavity.csv` against both.
    CavityReference {
        /// Reynolds number, up to 5000 (Ghia et al. tabulated 100, 400,
        /// 1000, 3200 and 5000).
        #[arg(long, default_value_t = 100.0)]
        re: f64,
        /// Grids of 128, 256, … cells a side (at least 3).
        #[arg(long, default_value_t = 3)]
        levels: usize,
        /// Run folders whose `cavity.csv` is compared.
        #[arg(long = "run", value_name = "DIR")]
        runs: Vec<PathBuf>,
    },
    /// Throughput, time per phase and peak memory across particle counts,
    /// strategies and thread counts.
    Bench(BenchArgs),
}

#[derive(Args)]
struct CalibrateArgs {
    /// Scene file or built-in case (default: the tube).
    #[arg(long)]
    scene: Option<String>,
    /// Particle count of the reference run.
    #[arg(long, default_value_t = 3000)]
    reference: usize,
    /// Particle counts to calibrate.
    #[arg(long, value_delimiter = ',', default_value = "300,600,1000")]
    particles: Vec<usize>,
    /// What to match: the final velocity profile, the peak, the settling
    /// time, or the sum of the three.
    #[arg(long = "match", default_value = "profile")]
    matching: xtask::calibrate::Match,
    /// Scene paths of the parameters to fit (positive numbers), e.g.
    /// `viscosity.alpha` or `viscosity.alpha,walls.*.friction`.
    #[arg(
        long = "param",
        value_delimiter = ',',
        default_value = "viscosity.alpha"
    )]
    params: Vec<String>,
    /// Start values, one per parameter (default: the rule's α, or the
    /// scene's values).
    #[arg(long, value_delimiter = ',')]
    start: Option<Vec<f64>>,
    /// The mismatch accepted: the report names the cheapest count within it.
    #[arg(long, default_value_t = 0.02)]
    tolerance: f64,
    /// Stop once the parameter is known to this relative width.
    #[arg(long, default_value_t = 0.002)]
    xtol: f64,
    /// Stop once the mismatch is below this.
    #[arg(long, default_value_t = 1e-3)]
    ftol: f64,
    /// Most runs per count.
    #[arg(long, default_value_t = 20)]
    max_runs: usize,
    /// Override a scene value for every run.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    set: Vec<String>,
    /// Counts calibrated at once.
    #[arg(long, default_value_t = 2)]
    jobs: usize,
    /// Output folder (default out/calibrate/<scene name>).
    #[arg(long)]
    out: Option<PathBuf>,
}

#[derive(Args)]
struct TimestepArgs {
    /// Scene file or built-in case.
    #[arg(long, default_value = "poiseuille_implicit")]
    scene: String,
    /// Particle count.
    #[arg(long, default_value_t = 1000)]
    particles: usize,
    /// Time-step rule `cfl` values (the step scales with them).
    #[arg(long, value_delimiter = ',', default_value = "0.2,0.1,0.05,0.025")]
    cfl: Vec<f64>,
    /// Simulated time the runs are compared at (s).
    #[arg(long, default_value_t = 0.1)]
    time: f64,
    /// Override a scene value.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    set: Vec<String>,
    /// Output folder.
    #[arg(long, default_value = "out/timestep")]
    out: PathBuf,
}

#[derive(Args)]
struct BenchArgs {
    /// Scenes (built-in names or files).
    #[arg(long, value_delimiter = ',', default_value = "poiseuille,box")]
    scenes: Vec<String>,
    /// Particle counts.
    #[arg(
        long,
        value_delimiter = ',',
        default_value = "300,1000,3000,10000,100000,1000000"
    )]
    particles: Vec<usize>,
    /// Neighbour strategies (brute only up to 10,000 particles).
    #[arg(long, value_delimiter = ',', default_value = "grid,bvh")]
    neighbors: Vec<String>,
    /// Thread counts.
    #[arg(long, value_delimiter = ',', default_value = "1,2")]
    threads: Vec<usize>,
    /// Repetitions.
    #[arg(long, default_value_t = 3)]
    repeats: usize,
    /// Particle-steps per run (steps = work / N, within 10..2000).
    #[arg(long, default_value_t = 2e7)]
    work: f64,
    /// Output folder.
    #[arg(long, default_value = "out/bench")]
    out: PathBuf,
    /// A scene override for every run (repeatable), e.g.
    /// `--set integrator=heun`.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    set: Vec<String>,
    /// Kernels to cross, each with its `h/dx`, e.g.
    /// `cubic_spline:1.3,wendland_c2:1.5,quintic_spline:1.0` (default:
    /// the scene's).
    #[arg(long, value_delimiter = ',')]
    kernels: Vec<String>,
    /// Wall models to cross, e.g. `penalty,mirror,dummy` (default: the
    /// scene's).
    #[arg(long, value_delimiter = ',')]
    walls: Vec<WallModelKind>,
}

#[derive(Subcommand)]
enum SweepAction {
    /// Merge the runs of shards (folders given by --from) into one runs.csv,
    /// plots and report.
    Collect {
        /// Sweep folders the shards wrote.
        #[arg(long, required = true)]
        from: Vec<PathBuf>,
    },
}

#[derive(Args)]
struct SweepArgs {
    /// Scene file or built-in case (default: the tube).
    #[arg(long, global = true)]
    scene: Option<String>,
    /// Particle counts.
    #[arg(
        long,
        global = true,
        value_delimiter = ',',
        default_value = "300,600,1000,2000,3000"
    )]
    particles: Vec<usize>,
    /// Neighbour strategies.
    #[arg(long, global = true, value_delimiter = ',', default_value = "grid,bvh")]
    neighbors: Vec<Strategy>,
    /// Wall models.
    #[arg(long, global = true, value_delimiter = ',', default_value = "penalty")]
    walls: Vec<WallModelKind>,
    /// Viscosity models.
    #[arg(
        long,
        global = true,
        value_delimiter = ',',
        default_value = "fixed,compensated,laminar"
    )]
    viscosity: Vec<ViscModel>,
    /// Override a scene value for every run, or with a wall model's name
    /// first (`penalty:material.background_pressure=0.001`) for that
    /// model's runs only. Models 2 and 3 run without background pressure.
    #[arg(long = "set", global = true, value_name = "[MODEL:]KEY=VALUE")]
    set: Vec<String>,
    /// Sweep folder (default out/sweep/<scene name>).
    #[arg(long, global = true)]
    out: Option<PathBuf>,
    /// Run only slice i of n (0-based), e.g. 0/4.
    #[arg(long, global = true)]
    shard: Option<String>,
    /// Runs at once; the cores are shared out among them. At the paper's
    /// counts two runs of one thread each finish a matrix sooner than one
    /// run of two threads, hence the default.
    #[arg(long, global = true, default_value_t = 2)]
    jobs: usize,
    /// With several neighbour strategies: run the matrix to the end with
    /// the first one and check every strategy on the first N steps of each
    /// run (end states compared bit for bit, list-build cost measured), or
    /// `full` to run every strategy to the end.
    #[arg(long, global = true, default_value = "2000", value_parser = parse_strategy_steps)]
    strategy_steps: StrategySteps,
}

/// `--strategy-steps`: a step count or `full`.
#[derive(Debug, Clone, Copy)]
struct StrategySteps(Option<u64>);

fn parse_strategy_steps(s: &str) -> Result<StrategySteps, String> {
    if s == "full" {
        return Ok(StrategySteps(None));
    }
    match s.parse::<u64>() {
        Ok(n) if n > 0 => Ok(StrategySteps(Some(n))),
        _ => Err(format!(
            "expected a positive step count or `full`, got `{s}`"
        )),
    }
}

fn main() -> ExitCode {
    match Cli::parse().command {
        Command::Sweep { args, action } => sweep_command(args, action),
        Command::Stress { quick, out } => finish(xtask::stress::run(&out, quick), None),
        Command::Validation { quick, out } => finish(
            xtask::validation::run(&out, quick),
            Some(out.join("validation.md")),
        ),
        Command::Calibrate(a) => calibrate(a),
        Command::Timestep(a) => timestep(a),
        Command::CavityReference { re, levels, runs } => {
            match xtask::cavity_reference::run(re, levels, &runs) {
                Ok(()) => ExitCode::SUCCESS,
                Err(e) => {
                    say_err!("error: {e}");
                    ExitCode::from(2)
                }
            }
        }
        Command::Bench(a) => bench(a),
    }
}

/// Exit 0 (naming the report, if there is one) or 1 with the error.
fn finish(r: Result<(), String>, report: Option<PathBuf>) -> ExitCode {
    match r {
        Ok(()) => {
            if let Some(p) = report {
                say!("report: {}", p.display());
            }
            ExitCode::SUCCESS
        }
        Err(e) => {
            say_err!("error: {e}");
            ExitCode::from(1)
        }
    }
}

/// `cargo xtask calibrate`.
fn calibrate(a: CalibrateArgs) -> ExitCode {
    let source = match scene_source(a.scene.as_deref()) {
        Ok(s) => s,
        Err(code) => return code,
    };
    for (flag, v) in [
        ("--tolerance", a.tolerance),
        ("--xtol", a.xtol),
        ("--ftol", a.ftol),
    ] {
        if !(v.is_finite() && v >= 0.0) {
            say_err!("error: {flag} must be a number ≥ 0, got {v}");
            return ExitCode::from(2);
        }
    }
    let name = sph_run::Scene::parse(&source.0, &source.1)
        .map(|s| s.name)
        .unwrap_or_else(|_| "scene".into());
    let cfg = xtask::calibrate::CalibrateConfig {
        scene: source,
        overrides: a.set,
        reference: a.reference,
        particles: a.particles,
        matching: a.matching,
        params: a.params,
        start: a.start,
        tolerance: a.tolerance,
        xtol: a.xtol,
        ftol: a.ftol,
        max_runs: a.max_runs.max(3),
        out: (a.out).unwrap_or_else(|| PathBuf::from("out").join("calibrate").join(&name)),
        jobs: a.jobs,
    };
    let r = xtask::calibrate::calibrate(&cfg).and_then(|c| xtask::calibrate::report(&cfg, &c));
    finish(r, Some(cfg.out.join("report.md")))
}

/// `cargo xtask sweep` and `cargo xtask sweep collect`.
fn sweep_command(args: SweepArgs, action: Option<SweepAction>) -> ExitCode {
    let scene = match scene_source(args.scene.as_deref()) {
        Ok(s) => s,
        Err(code) => return code,
    };
    let name = sph_run::Scene::parse(&scene.0, &scene.1)
        .map(|s| s.name)
        .unwrap_or_else(|_| "scene".into());
    let shard = match args.shard.as_deref().map(parse_shard).transpose() {
        Ok(s) => s,
        Err(e) => {
            say_err!("error: --shard: {e}");
            return ExitCode::from(2);
        }
    };
    let cfg = SweepConfig {
        scene,
        overrides: args.set,
        particles: args.particles,
        neighbors: args.neighbors,
        walls: args.walls,
        viscosity: args.viscosity,
        out: args
            .out
            .unwrap_or_else(|| PathBuf::from("out").join("sweep").join(&name)),
        shard,
        jobs: args.jobs,
        strategy_steps: args.strategy_steps.0,
    };
    let specs = match sweep::plan(&cfg) {
        Ok(s) => s,
        Err(e) => {
            say_err!("error: {e}");
            return ExitCode::from(2);
        }
    };
    let result = match action {
        Some(SweepAction::Collect { from }) => {
            sweep::collect(&specs, &from, &cfg.out).map(|missing| {
                say!(
                    "collected {} of {} runs into {}",
                    specs.len() - missing,
                    specs.len(),
                    cfg.out.display()
                );
            })
        }
        None => sweep::run(&cfg, &specs).and_then(|_| {
            if cfg.shard.is_some() {
                say!("shard done; merge the shards with `cargo xtask sweep collect --from …`");
                Ok(())
            } else {
                sweep::collect(&specs, std::slice::from_ref(&cfg.out), &cfg.out).map(|_| {
                    say!("report: {}", cfg.out.join("report.md").display());
                })
            }
        }),
    };
    finish(result, None)
}

/// The scene's text and name from a file or built-in case, or the exit
/// code of a bad one (its error printed).
fn scene_source(arg: Option<&str>) -> Result<(String, String), ExitCode> {
    sph_run::read_scene_source(arg).map_err(|e| {
        say_err!("error: {e}");
        ExitCode::from(2)
    })
}

fn parse_shard(s: &str) -> Result<(usize, usize), String> {
    let (i, n) = s.split_once('/').ok_or("expected i/n")?;
    let i: usize = i.parse().map_err(|e| format!("{e}"))?;
    let n: usize = n.parse().map_err(|e| format!("{e}"))?;
    if n == 0 || i >= n {
        return Err(format!("need 0 <= i < n, got {i}/{n}"));
    }
    Ok((i, n))
}

/// The bench's variants: every kernel (with its `h/dx`) crossed with every
/// wall model, each a label and its overrides.
fn bench_variants(
    kernels: &[String],
    walls: &[WallModelKind],
) -> Result<Vec<(String, Vec<String>)>, String> {
    let mut ks: Vec<(String, Vec<String>)> = Vec::new();
    for k in kernels {
        let (name, ratio) = k
            .split_once(':')
            .ok_or_else(|| format!("--kernels {k}: expected KERNEL:H_OVER_DX"))?;
        let r: f64 = ratio
            .parse()
            .map_err(|_| format!("--kernels {k}: `{ratio}` is not a number"))?;
        ks.push((
            format!(" {name} {r}"),
            vec![format!("kernel={name}"), format!("h_over_dx={r}")],
        ));
    }
    if ks.is_empty() {
        ks.push((String::new(), Vec::new()));
    }
    let ws: Vec<(String, Vec<String>)> = if walls.is_empty() {
        vec![(String::new(), Vec::new())]
    } else {
        walls
            .iter()
            .map(|w| {
                (
                    format!(" {}", w.name()),
                    vec![format!("wall_model={}", w.name())],
                )
            })
            .collect()
    };
    Ok(if kernels.is_empty() && walls.is_empty() {
        Vec::new()
    } else {
        ks.iter()
            .flat_map(|k| {
                ws.iter().map(move |w| {
                    (
                        format!("{}{}", k.0, w.0),
                        k.1.iter().chain(&w.1).cloned().collect(),
                    )
                })
            })
            .collect()
    })
}

/// Builds the `sph` binary (release) and runs the bench with it.
fn bench(a: BenchArgs) -> ExitCode {
    let variants = match bench_variants(&a.kernels, &a.walls) {
        Ok(v) => v,
        Err(e) => {
            say_err!("error: {e}");
            return ExitCode::from(2);
        }
    };
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let status = std::process::Command::new(cargo)
        .args(["build", "--release", "-p", "sph-run", "--bin", "sph"])
        .status();
    if !status.is_ok_and(|s| s.success()) {
        say_err!("error: could not build the sph binary");
        return ExitCode::from(1);
    }
    let exe = std::env::current_exe().ok();
    let sph = exe
        .as_ref()
        .and_then(|e| e.parent())
        .map(|d| d.join("sph"))
        .unwrap_or_else(|| PathBuf::from("target/release/sph"));
    let cfg = xtask::bench::BenchConfig {
        scenes: a.scenes,
        particles: a.particles,
        neighbors: a.neighbors,
        threads: a.threads,
        repeats: a.repeats,
        work: a.work,
        out: a.out,
        set: a.set,
        variants,
        sph,
    };
    finish(xtask::bench::run(&cfg), None)
}

/// `cargo xtask timestep`.
fn timestep(a: TimestepArgs) -> ExitCode {
    let (particles, cfl, time, mut set, out) = (a.particles, &a.cfl, a.time, a.set, &a.out);
    let loaded = sph_run::read_scene_source(Some(&a.scene)).and_then(|(text, file)| {
        set.insert(0, format!("resolution.particles={particles}"));
        sph_run::Scene::load(&text, &file, &set)
    });
    let scene = match loaded {
        Ok(s) => s,
        Err(e) => {
            say_err!("error: {e}");
            return ExitCode::from(2);
        }
    };
    let schemes = [
        sph_run::scene::ViscousScheme::BackwardEuler,
        sph_run::scene::ViscousScheme::CrankNicolson,
    ];
    match xtask::timestep::study(&scene, &schemes, cfl, time)
        .and_then(|s| xtask::timestep::write(&s, out).map(|()| s))
    {
        Ok(s) => {
            for (scheme, order) in &s.orders {
                say!("{}: observed order {:?}", scheme.name(), order);
            }
            say!("report: {}", out.join("timestep.md").display());
            ExitCode::SUCCESS
        }
        Err(e) => {
            say_err!("error: {e}");
            ExitCode::from(1)
        }
    }
}
