//! `cargo xtask bench`: throughput, time per phase and peak memory of the
//! step loop, across particle counts, neighbour strategies and thread
//! counts, each configuration in its own `sph` process (so its peak memory
//! is its own), repeated, reported as medians with their spread.

use crate::plot::{Series, chart};
use crate::say;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::Command;

/// What a bench runs.
#[derive(Debug, Clone)]
pub struct BenchConfig {
    /// Built-in scenes or scene files.
    pub scenes: Vec<String>,
    /// Particle counts.
    pub particles: Vec<usize>,
    /// Strategies (`grid`, `bvh`, `brute`; brute only up to 10,000 particles).
    pub neighbors: Vec<String>,
    /// Thread counts.
    pub threads: Vec<usize>,
    /// Repetitions of each configuration.
    pub repeats: usize,
    /// Particle-steps each run aims for (its step count is this over N,
    /// between 10 and 2000).
    pub work: f64,
    /// Output folder.
    pub out: PathBuf,
    /// Scene overrides (`key=value`) applied to every run, e.g.
    /// `integrator=heun`.
    pub set: Vec<String>,
    /// Variants of every scene: a label and its overrides, crossed with the
    /// other axes (kernels × wall models, say); one empty variant for the
    /// scene as it is.
    pub variants: Vec<(String, Vec<String>)>,
    /// The `sph` binary.
    pub sph: PathBuf,
}

/// One measured run.
#[derive(Debug, Clone)]
pub struct Sample {
    scene: String,
    particles: u64,
    strategy: String,
    threads: usize,
    repeat: usize,
    steps: u64,
    wall: f64,
    rate: f64,
    /// Seconds per step of: neighbours, density, forces, contact,
    /// integration, probes, wall loads, particle shifting.
    phases: [f64; 8],
    /// Neighbour-list builds per thousand steps.
    builds: f64,
    peak_memory: f64,
    state_bytes: f64,
    neighbors_mean: f64,
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(|a, b| a.total_cmp(b));
    let n = v.len();
    if n == 0 {
        f64::NAN
    } else if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

fn run_one(
    cfg: &BenchConfig,
    scene: &str,
    variant: &(String, Vec<String>),
    n: usize,
    strategy: &str,
    threads: usize,
    rep: usize,
) -> Result<Sample, String> {
    let steps = ((cfg.work / n as f64).round() as u64).clamp(10, 2000);
    let tag: String = variant
        .0
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '.' {
                c
            } else {
                '_'
            }
        })
        .collect();
    let dir = cfg.out.join("runs").join(format!(
        "{}{tag}-{n}-{strategy}-{threads}-{rep}",
        Path::new(scene)
            .file_stem()
            .map_or(scene.into(), |s| s.to_string_lossy().into_owned())
    ));
    let out = Command::new(&cfg.sph)
        .args(["run", scene, "--quiet", "--particles", &n.to_string()])
        .args(["--neighbors", strategy, "--threads", &threads.to_string()])
        .args(["--set", &format!("time.max_steps={steps}")])
        .args(["--set", "time.end=1e9", "--set", "time.until_settled=false"])
        .args([
            "--set",
            "output.particles=false",
            "--set",
            "output.plots=false",
        ])
        .args(["--set", "probes.sample_interval=1e9"])
        .args(cfg.set.iter().flat_map(|o| ["--set", o.as_str()]))
        .args(variant.1.iter().flat_map(|o| ["--set", o.as_str()]))
        .arg("--out")
        .arg(&dir)
        .env("RUST_LOG", "warn")
        .output()
        .map_err(|e| format!("{}: {e}", cfg.sph.display()))?;
    if !out.status.success() {
        return Err(format!(
            "{scene} N={n} {strategy} {threads} threads: {}",
            String::from_utf8_lossy(&out.stderr)
        ));
    }
    let v = sph_run::Summary::read(&dir).map_err(|e| e.to_string())?;
    let steps = v.steps.max(1);
    let p = &v.phases;
    let phases = [
        p.neighbors,
        p.density,
        p.forces,
        p.contact,
        p.integration,
        p.probes,
        p.wall_loads,
        p.shifting,
    ]
    .map(|t| t / steps as f64);
    // Throughput of the step loop itself (the phases), not of the set-up.
    let loop_time: f64 = phases.iter().sum::<f64>() * steps as f64;
    let particles = v.derived.particles as u64;
    Ok(Sample {
        scene: format!("{}{}", v.scene.name, variant.0),
        particles,
        strategy: strategy.to_string(),
        threads,
        repeat: rep,
        steps,
        wall: v.wall_time,
        rate: particles as f64 * steps as f64 / loop_time,
        phases,
        builds: 1000.0 * v.list_builds as f64 / steps as f64,
        peak_memory: v.peak_memory_bytes.map_or(f64::NAN, |b| b as f64),
        state_bytes: v.state_bytes_per_particle,
        neighbors_mean: v.mean_neighbors,
    })
}

/// Runs the bench and writes `bench.csv`, `bench.md` and `bench.svg`.
pub fn run(cfg: &BenchConfig) -> Result<(), String> {
    std::fs::create_dir_all(&cfg.out).map_err(|e| format!("{}: {e}", cfg.out.display()))?;
    let samples = measure(cfg)?;
    write_csv(cfg, &samples)?;
    let mut md = String::new();
    let series = tables(cfg, &samples, &mut md);
    md.push_str("\n![](bench.svg)\n");
    let svg = chart(
        "Cost per particle-step",
        "particles",
        "ns per particle-step",
        &series,
        true,
        true,
    )?;
    sph_run::output::write_atomic(&cfg.out.join("bench.svg"), svg.as_bytes())
        .map_err(|e| e.to_string())?;
    sph_run::output::write_atomic(&cfg.out.join("bench.md"), md.as_bytes())
        .map_err(|e| e.to_string())?;
    say!("wrote {}", cfg.out.join("bench.md").display());
    Ok(())
}

/// Every configuration once per repetition, the repetitions outermost, so
/// that a configuration's runs are spread over the bench's time (a shared
/// machine's slow minutes then fall on all configurations alike).
fn measure(cfg: &BenchConfig) -> Result<Vec<Sample>, String> {
    let mut samples = Vec::new();
    let plain = vec![(String::new(), Vec::new())];
    let variants = if cfg.variants.is_empty() {
        &plain
    } else {
        &cfg.variants
    };
    for rep in 0..cfg.repeats {
        for scene in &cfg.scenes {
            for variant in variants {
                for &n in &cfg.particles {
                    for strategy in &cfg.neighbors {
                        if strategy == "brute" && n > 10_000 {
                            continue;
                        }
                        for &t in &cfg.threads {
                            let s = run_one(cfg, scene, variant, n, strategy, t, rep)?;
                            say!(
                                "{:<10} {:>8} {:<5} {} thr #{}: {:.3e} particle-steps/s, {:.0} B/particle peak",
                                s.scene,
                                s.particles,
                                s.strategy,
                                s.threads,
                                rep,
                                s.rate,
                                s.peak_memory / s.particles as f64
                            );
                            samples.push(s);
                        }
                    }
                }
            }
        }
    }
    Ok(samples)
}

/// `bench.csv`: every run.
fn write_csv(cfg: &BenchConfig, samples: &[Sample]) -> Result<(), String> {
    let mut csv = String::from(
        "scene,particles,strategy,threads,repeat,steps,wall_time,particle_steps_per_second,neighbors_s_per_step,density_s_per_step,forces_s_per_step,contact_s_per_step,integration_s_per_step,probes_s_per_step,wall_loads_s_per_step,shifting_s_per_step,list_builds_per_1000_steps,peak_memory_bytes,state_bytes_per_particle,mean_neighbors\n",
    );
    for s in samples {
        let _ = write!(
            csv,
            "{},{},{},{},{},{},{:e},{:e}",
            s.scene, s.particles, s.strategy, s.threads, s.repeat, s.steps, s.wall, s.rate
        );
        for p in s.phases {
            let _ = write!(csv, ",{p:e}");
        }
        let _ = writeln!(
            csv,
            ",{:e},{:e},{:e},{:e}",
            s.builds, s.peak_memory, s.state_bytes, s.neighbors_mean
        );
    }
    sph_run::output::write_atomic(&cfg.out.join("bench.csv"), csv.as_bytes())
        .map_err(|e| e.to_string())?;
    Ok(())
}

/// The tables of `bench.md` (medians and spreads per configuration, the
/// thread scaling); returns the figure's series.
fn tables(cfg: &BenchConfig, samples: &[Sample], md: &mut String) -> Vec<Series> {
    // Medians and spreads per configuration.
    let mut keys: Vec<(String, u64, String, usize)> = Vec::new();
    for s in samples {
        let k = (s.scene.clone(), s.particles, s.strategy.clone(), s.threads);
        if !keys.contains(&k) {
            keys.push(k);
        }
    }
    md.push_str(
        "# Benchmark\n\nEach configuration ran in its own `sph` process, repeated; figures are medians with the min–max spread in brackets. Throughput counts the step loop only (set-up excluded). The machine is shared and noisy: compare ratios measured in one run.\n\nOVERRIDES| scene | particles | strategy | threads | particle-steps/s | ns per particle-step | neighbours | density | forces | contact | wall loads | integration | shifting | list builds per 1,000 steps | peak B/particle | state B/particle | neighbours/particle |\n|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n",
    );
    *md = md.replace(
        "OVERRIDES",
        &if cfg.set.is_empty() {
            String::new()
        } else {
            format!(
                "Scene overrides for every run: `{}`.\n\n",
                cfg.set.join("`, `")
            )
        },
    );
    let mut series: std::collections::BTreeMap<String, Vec<(f64, f64)>> = Default::default();
    for (scene, n, st, t) in &keys {
        let group: Vec<&Sample> = samples
            .iter()
            .filter(|s| {
                &s.scene == scene && s.particles == *n && &s.strategy == st && s.threads == *t
            })
            .collect();
        let rates: Vec<f64> = group.iter().map(|s| s.rate).collect();
        let med = median(rates.clone());
        let lo = rates.iter().cloned().fold(f64::INFINITY, f64::min);
        let hi = rates.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
        let ph = |k: usize| {
            median(
                group
                    .iter()
                    .map(|s| s.phases[k] / s.particles as f64 * 1e9)
                    .collect(),
            )
        };
        let _ = writeln!(
            md,
            "| {scene} | {n} | {st} | {t} | {med:.3e} [{lo:.2e}–{hi:.2e}] | {:.0} | {:.1} | {:.1} | {:.1} | {:.1} | {:.1} | {:.1} | {:.1} | {:.0} | {:.0} | {:.0} | {:.1} |",
            1e9 / med,
            ph(0),
            ph(1),
            ph(2),
            ph(3),
            ph(6),
            ph(4),
            ph(7),
            median(group.iter().map(|s| s.builds).collect()),
            median(
                group
                    .iter()
                    .map(|s| s.peak_memory / s.particles as f64)
                    .collect()
            ),
            median(group.iter().map(|s| s.state_bytes).collect()),
            median(group.iter().map(|s| s.neighbors_mean).collect()),
        );
        series
            .entry(format!("{scene} {st} {t} thr"))
            .or_default()
            .push((*n as f64, 1e9 / med));
    }
    md.push_str("\nPhase columns are nanoseconds per particle-step.\n");
    // Thread scaling: each configuration's median against its one-thread run.
    let med_of = |scene: &str, n: u64, st: &str, t: usize| {
        median(
            samples
                .iter()
                .filter(|s| {
                    s.scene == scene && s.particles == n && s.strategy == st && s.threads == t
                })
                .map(|s| s.rate)
                .collect(),
        )
    };
    let best_of = |scene: &str, n: u64, st: &str, t: usize| {
        (samples.iter())
            .filter(|s| s.scene == scene && s.particles == n && s.strategy == st && s.threads == t)
            .map(|s| s.rate)
            .fold(f64::NAN, f64::max)
    };
    let mut scaling = String::new();
    for (scene, n, st, t) in &keys {
        if *t == 1 {
            continue;
        }
        let one = med_of(scene, *n, st, 1);
        if one.is_finite() {
            let _ = writeln!(
                scaling,
                "| {scene} | {n} | {st} | {t} | {:.2}× | {:.2}× |",
                med_of(scene, *n, st, *t) / one,
                best_of(scene, *n, st, *t) / best_of(scene, *n, st, 1)
            );
        }
    }
    if !scaling.is_empty() {
        let _ = write!(
            md,
            "\n| scene | particles | strategy | threads | over one thread (medians) | (best of each) |\n|---|---|---|---|---|---|\n{scaling}"
        );
    }
    series.into_iter().collect()
}
