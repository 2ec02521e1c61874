//! The `sph` command line: `sph run`, `sph check`, `sph cases`.
#![forbid(unsafe_code)]

use clap::{Parser, Subcommand};
use sph_neighbors::Strategy;
use sph_run::{
    EXIT_BAD_INPUT, EXIT_INTERRUPTED, EXIT_IO, EXIT_SIMULATION, MAX_THREADS_PER_CORE, RunError,
    RunOptions, Scene, Simulation, cases, read_scene_source,
};
use std::path::PathBuf;
use std::process::ExitCode;

/// SPH simulator of confined, nearly incompressible liquid flow in 2D, with
/// walls as boundary surfaces.
#[derive(Parser)]
#[command(name = "sph", version, about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

/// Scene-selection arguments shared by `run` and `check`.
#[derive(clap::Args)]
struct SceneArgs {
    /// Scene file (RON) or built-in case name; default: the paper's tube.
    scene: Option<String>,
    /// Fluid particle count (the nearest lattice keeping the aspect ratio).
    #[arg(long)]
    particles: Option<usize>,
    /// Neighbour search strategy.
    #[arg(long)]
    neighbors: Option<Strategy>,
    /// Override any scene value by its path, e.g. `--set viscosity.alpha=0.05`.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    set: Vec<String>,
    /// Apply the values fitted for this run's particle count by `cargo
    /// xtask calibrate` (the folder holding its calibration.json); `--set`
    /// still wins over them.
    #[arg(long, value_name = "DIR")]
    calibration: Option<PathBuf>,
}

#[derive(Subcommand)]
enum Command {
    /// Run a scene and write its outputs.
    Run {
        #[command(flatten)]
        scene: SceneArgs,
        /// Output folder (default: `out/<scene name>/`).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Worker threads (default: all cores).
        #[arg(long)]
        threads: Option<usize>,
        /// No progress output.
        #[arg(long)]
        quiet: bool,
        /// Write a restartable checkpoint.bin every this many simulated seconds.
        #[arg(long, value_name = "SECONDS")]
        checkpoint_every: Option<f64>,
        /// Stop at the first step reaching this simulated time, with a
        /// checkpoint (continue later with --resume).
        #[arg(long, value_name = "SECONDS")]
        stop_at: Option<f64>,
        /// Continue the run whose checkpoint.bin is in DIR (outputs go there).
        #[arg(long, value_name = "DIR", conflicts_with_all = ["scene", "particles", "neighbors", "set", "calibration", "out"])]
        resume: Option<PathBuf>,
        /// With --resume: go on with a checkpoint written by other code.
        #[arg(long, requires = "resume")]
        allow_code_change: bool,
    },
    /// Validate a scene and print what the run will be.
    Check {
        #[command(flatten)]
        scene: SceneArgs,
    },
    /// List the built-in scenes.
    Cases,
}

fn load(args: &SceneArgs) -> Result<Scene, sph_run::SceneError> {
    let (text, file) = read_scene_source(args.scene.as_deref())?;
    let mut over = Vec::new();
    if let Some(n) = args.particles {
        over.push(format!("resolution.particles={n}"));
    }
    if let Some(s) = args.neighbors {
        over.push(format!("neighbors={}", s.name()));
    }
    if let Some(dir) = &args.calibration {
        let table = sph_run::calibration::Calibration::load(dir)?;
        let scene = Scene::load(&text, &file, &over)?;
        let table_file = dir.join(sph_run::calibration::FILE).display().to_string();
        over.extend(table.overrides_for(&scene, &table_file)?);
    }
    over.extend(args.set.iter().cloned());
    Scene::load(&text, &file, &over)
}

fn init_logging() {
    let filter = tracing_subscriber::EnvFilter::try_from_default_env()
        .unwrap_or_else(|_| tracing_subscriber::EnvFilter::new("info"));
    tracing_subscriber::fmt()
        .with_env_filter(filter)
        .with_writer(std::io::stderr)
        .with_target(false)
        // A log line that cannot be written (the disk that holds standard
        // error is full) is dropped; the default reports it with a
        // panicking `eprintln!`.
        .log_internal_errors(false)
        .with_ansi(std::io::IsTerminal::is_terminal(&std::io::stderr()))
        .compact()
        .init();
}

/// Writes to standard output. A reader that has gone (a closed pipe, as
/// under `| head`) is no error of the command: what it did not read is
/// dropped, and the run's files are already written.
fn say(text: std::fmt::Arguments) {
    use std::io::Write;
    let _ = std::io::stdout().lock().write_fmt(text);
}

/// Writes a line to standard error. A diagnostic that cannot be written
/// (the disk that holds the log is full) is dropped: the exit code still
/// says what happened.
fn tell_line(text: std::fmt::Arguments) {
    use std::io::Write;
    let mut err = std::io::stderr().lock();
    let _ = err.write_fmt(text).and_then(|()| err.write_all(b"\n"));
}

/// `eprintln!` that never panics: see [`tell_line`].
macro_rules! tell {
    ($($t:tt)*) => {
        tell_line(format_args!($($t)*))
    };
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    init_logging();
    match cli.command {
        Command::Cases => {
            for (name, text) in cases::CASES {
                let desc = Scene::parse(text, name)
                    .map(|s| s.description)
                    .unwrap_or_default();
                say(format_args!("{name:<12} {desc}\n"));
            }
            ExitCode::SUCCESS
        }
        Command::Check { scene } => match load(&scene) {
            Err(e) => {
                tell!("error: {e}");
                ExitCode::from(EXIT_BAD_INPUT as u8)
            }
            Ok(s) => match Simulation::new(&s) {
                Ok(sim) => {
                    say(format_args!("{}", sph_run::check::describe(&sim)));
                    ExitCode::SUCCESS
                }
                Err(e) => {
                    tell!("error: the scene cannot start: {e}");
                    ExitCode::from(EXIT_BAD_INPUT as u8)
                }
            },
        },
        Command::Run {
            scene,
            out,
            threads,
            quiet,
            checkpoint_every,
            stop_at,
            resume,
            allow_code_change,
        } => {
            for (flag, v) in [
                ("--checkpoint-every", checkpoint_every),
                ("--stop-at", stop_at),
            ] {
                if let Some(v) = v
                    && !(v.is_finite() && v > 0.0)
                {
                    tell!("error: {flag} must be a positive number of seconds, got {v}");
                    return ExitCode::from(EXIT_BAD_INPUT as u8);
                }
            }
            let s = if resume.is_some() {
                None
            } else {
                match load(&scene) {
                    Ok(s) => Some(s),
                    Err(e) => {
                        tell!("error: {e}");
                        return ExitCode::from(EXIT_BAD_INPUT as u8);
                    }
                }
            };
            let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
            if let Some(t) = threads
                && (t == 0 || t > MAX_THREADS_PER_CORE * cores)
            {
                tell!(
                    "error: --threads {t}: must be between 1 and {} ({MAX_THREADS_PER_CORE} per core on this machine's {cores}); leave it out for one per core",
                    MAX_THREADS_PER_CORE * cores
                );
                return ExitCode::from(EXIT_BAD_INPUT as u8);
            }
            if let Some(t) = threads
                && let Err(e) = rayon::ThreadPoolBuilder::new()
                    .num_threads(t)
                    .build_global()
            {
                tell!("error: --threads {t}: {e}");
                return ExitCode::from(EXIT_BAD_INPUT as u8);
            }
            let out = match (&resume, &s) {
                (Some(dir), _) => dir.clone(),
                (None, Some(s)) => out.unwrap_or_else(|| PathBuf::from("out").join(&s.name)),
                (None, None) => unreachable!("a scene is loaded unless resuming"),
            };
            let opts = RunOptions {
                out: out.clone(),
                progress: !quiet,
                checkpoint_every,
                stop_at,
                allow_code_change,
            };
            // SIGINT and SIGTERM stop the run at the end of its step, with
            // its outputs so far and a checkpoint.
            if let Err(e) = ctrlc::set_handler(sph_run::request_stop) {
                tracing::warn!("cannot catch SIGINT/SIGTERM: {e}");
            }
            let result = match &s {
                Some(s) => sph_run::run(s, &opts),
                None => sph_run::resume(&opts),
            };
            match result {
                Ok(summary) if sph_run::stop_requested() => {
                    say(format_args!("{}\n", report(&summary, &out)));
                    tell!(
                        "interrupted at t = {:.6e} s: outputs so far and a checkpoint are in {}; go on with `sph run --resume {}`",
                        summary.end_time,
                        out.display(),
                        out.display()
                    );
                    ExitCode::from(EXIT_INTERRUPTED as u8)
                }
                Ok(summary) => {
                    say(format_args!("{}\n", report(&summary, &out)));
                    ExitCode::SUCCESS
                }
                Err(e @ (RunError::Resume { .. } | RunError::Scene(_))) => {
                    tell!("error: {e}");
                    ExitCode::from(EXIT_BAD_INPUT as u8)
                }
                Err(e @ RunError::Busy(_)) => {
                    tell!("error: {e}");
                    ExitCode::from(EXIT_IO as u8)
                }
                Err(e @ RunError::Io { .. }) => {
                    tell!("error: {e}");
                    ExitCode::from(EXIT_IO as u8)
                }
                Err(e @ RunError::Reference(_)) => {
                    tell!("error: {e} (nothing was written)");
                    ExitCode::from(EXIT_SIMULATION as u8)
                }
                Err(e) => {
                    tell!(
                        "error: {e}\n(the summary and time series up to the failure are in {})",
                        out.display()
                    );
                    ExitCode::from(EXIT_SIMULATION as u8)
                }
            }
        }
    }
}

/// The lines `sph run` prints at the end.
fn report(s: &sph_run::Summary, out: &std::path::Path) -> String {
    use std::fmt::Write;
    let mut o = String::new();
    let _ = writeln!(
        o,
        "{}: {} particles, {} steps to t = {:.4e} s in {:.2} s ({:.3e} particle-steps/s, {} threads)",
        s.scene.name,
        s.derived.particles,
        s.steps,
        s.end_time,
        s.wall_time,
        s.particle_steps_per_second,
        s.threads
    );
    let _ = writeln!(
        o,
        "centre velocity {:.4e} m/s, peak {:.4e} m/s, max |rho/rho0 - 1| = {:.2e}, particles outside: {}",
        s.final_centre_velocity, s.peak_velocity, s.max_density_deviation, s.particles_outside
    );
    if let Some(st) = s.settling {
        let _ = write!(
            o,
            "settled ({}% band) at t = {:.4e} s ({:.2} s wall)",
            sph_run::plots::percent(st.band),
            st.time,
            st.wall_time
        );
        if let Some(a) = st.analytic_time {
            let _ = write!(o, "; analytic {:.4e} s", a);
        }
        o.push('\n');
    }
    let decaying = s.decay.is_some();
    if let Some(d) = s.decay {
        let _ = writeln!(
            o,
            "kinetic energy decay rate {:.5e} 1/s, analytic {:.5e} 1/s ({:+.3}%); E(t)/E(0) = {:.4e}, analytic {:.4e}",
            d.rate,
            d.expected_rate,
            100.0 * d.relative_error,
            d.final_ratio,
            d.expected_final_ratio
        );
    }
    if let Some(d) = s.array_drag {
        let _ = writeln!(
            o,
            "cylinder array (c = {:.4}, a = {:.2} dx): superficial velocity {:.5e} m/s, K = gL²/(νU) = {:.4}, Sangani & Acrivos {:.4} ({:+.2}%); cylinder load / Mg = {:.4}",
            d.solid_fraction,
            d.radius_over_dx,
            d.superficial_velocity,
            d.drag_coefficient,
            d.reference_drag_coefficient,
            100.0 * d.relative_error,
            d.load_balance
        );
    }
    if let Some(c) = &s.cavity {
        let _ = writeln!(
            o,
            "centrelines at Re = {:.6} against the converged solution (averaged over t = {:.3}–{:.3} s, {} samples): RMS {:.3}% of U (u {:.3}%, v {:.3}%); u_min {:+.2}%, v_max {:+.2}%, v_min {:+.2}%",
            c.reynolds,
            c.from,
            c.to,
            c.samples,
            100.0 * c.rms_converged,
            100.0 * c.rms_u_converged,
            100.0 * c.rms_v_converged,
            100.0 * c.extrema_errors_converged[0],
            100.0 * c.extrema_errors_converged[1],
            100.0 * c.extrema_errors_converged[2]
        );
        if let (Some(re), Some(rms), Some(u), Some(v), Some(e)) =
            (c.ghia_reynolds, c.rms, c.rms_u, c.rms_v, c.extrema_errors)
        {
            let _ = writeln!(
                o,
                "centrelines against Ghia et al.'s tables at Re = {re}: RMS {:.3}% of U (u {:.3}%, v {:.3}%); u_min {:+.2}%, v_max {:+.2}%, v_min {:+.2}%",
                100.0 * rms,
                100.0 * u,
                100.0 * v,
                100.0 * e[0],
                100.0 * e[1],
                100.0 * e[2]
            );
        }
    }
    let cavity = s.cavity.is_some();
    if let Some(f) = s
        .profile_fit
        .filter(|_| !decaying && s.array_drag.is_none() && !cavity)
    {
        let _ = writeln!(
            o,
            "profile: parabola explains {:.4}% of the variance, asymmetry {:.2e}",
            100.0 * f.r_squared,
            f.asymmetry
        );
    }
    if let Some(r) = &s.reference_errors {
        let _ = if decaying {
            writeln!(
                o,
                "against the analytic velocity field at the end: L2 {:.3e}, max {:.3e} (relative to the peak speed then, {:.4e} m/s)",
                r.l2_at_time, r.max_at_time, r.scale_at_time
            )
        } else {
            writeln!(
                o,
                "against the analytic {} profile: L2 {:.3e}, max {:.3e} (relative to {:.4e})",
                r.quantity, r.l2, r.max, r.scale
            )
        };
    }
    for r in &s.reference_errors_at {
        let _ = writeln!(
            o,
            "  at t = {:.4e} s (transient): L2 {:.3e}, max {:.3e}",
            r.time, r.l2, r.max
        );
    }
    if let Some(t) = s.stopped_at {
        let _ = writeln!(
            o,
            "stopped at t = {t:.4e} s with a checkpoint: continue with `sph run --resume {}`",
            out.display()
        );
    }
    let _ = write!(o, "outputs in {}", out.display());
    o
}
