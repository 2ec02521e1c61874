//! The sweep's report: the paper's figures 4–6 redrawn, run time against
//! error for every method, and the neighbour searches' cost and identity.

use super::{RunResult, RunSpec, ViscModel, WallModelKind, observed_order};
use crate::plot::{Series, chart};
use sph_neighbors::Strategy;
use std::fmt::Write as _;
use std::path::Path;

pub(super) fn write(dir: &Path, name: &str, text: &str) -> Result<(), String> {
    sph_run::output::write_atomic(&dir.join(name), text.as_bytes())
        .map_err(|e| format!("{}: {e}", dir.join(name).display()))
}

fn svg(dir: &Path, name: &str, r: Result<String, String>) -> Result<(), String> {
    write(dir, name, &r?)
}

/// What the report's sections read: the full runs, the strategy checks,
/// the folder.
struct Report<'a> {
    rows: &'a [(&'a RunSpec, RunResult)],
    checks: &'a [(&'a RunSpec, RunResult)],
    out: &'a Path,
}

impl Report<'_> {
    /// The runs of viscosity model `v` with the first strategy and wall
    /// model.
    fn pick(&self, v: ViscModel) -> Vec<&(&RunSpec, RunResult)> {
        let first_strategy = self.rows.first().map(|r| r.0.neighbors);
        let first_walls = self.rows.first().map(|r| r.0.walls);
        self.rows
            .iter()
            .filter(|(s, _)| {
                s.viscosity == v
                    && Some(s.neighbors) == first_strategy
                    && Some(s.walls) == first_walls
            })
            .collect()
    }

    /// Their velocity (or pressure) profiles, one series a count.
    fn profiles(&self, v: ViscModel, pressure: bool) -> Vec<Series> {
        self.pick(v)
            .iter()
            .map(|(_, r)| {
                (
                    format!("N = {}", r.particles),
                    if pressure {
                        r.pressure.clone()
                    } else {
                        r.profile.clone()
                    },
                )
            })
            .collect()
    }
}

/// Plots and `report.md`: the header, the paper's figures 6 and 5, run
/// time against error, the neighbour searches' cost and identity.
pub(super) fn report(
    all: &[(&RunSpec, RunResult)],
    out: &Path,
    missing: usize,
) -> Result<(), String> {
    // The study's figures use the full runs; the strategy checks feed the
    // identity check and the neighbour-search cost.
    let rows: Vec<(&RunSpec, RunResult)> = all.iter().filter(|r| !r.0.check).cloned().collect();
    let checks: Vec<(&RunSpec, RunResult)> = all.iter().filter(|r| r.0.check).cloned().collect();
    let cx = Report {
        rows: &rows,
        checks: &checks,
        out,
    };
    let mut md = String::new();
    header(&cx, &mut md, missing);
    fixed_alpha(&cx, &mut md)?;
    by_rule(&cx, &mut md)?;
    time_against_error(&cx, &mut md)?;
    searches(&cx, &mut md)?;
    write(out, "report.md", &md)
}

/// The report's title and what was run.
fn header(cx: &Report<'_>, md: &mut String, missing: usize) {
    let (rows, checks) = (cx.rows, cx.checks);
    let _ = writeln!(md, "# Sweep report\n");
    let _ = writeln!(
        md,
        "{} runs{}{}, each on {} thread(s) (wall times below are per run). Every run's outputs are under `runs/<key>/`; `runs.csv` has one row per run.\n",
        rows.len(),
        if checks.is_empty() {
            String::new()
        } else {
            format!(
                " to the end with the {} strategy and {} strategy checks (the first {} steps of every run with each strategy)",
                checks
                    .iter()
                    .find(|c| Some(c.0.neighbors) == rows.first().map(|r| r.0.neighbors))
                    .map_or("first", |c| c.0.neighbors.name()),
                checks.len(),
                checks.first().map_or(0, |c| c.1.steps)
            )
        },
        if missing > 0 {
            format!(" ({missing} of the matrix missing)")
        } else {
            String::new()
        },
        rows.first().map_or(0, |r| r.1.threads)
    );
}
/// The profiles with the paper's fixed α (its figure 6).
fn fixed_alpha(cx: &Report<'_>, md: &mut String) -> Result<(), String> {
    let out = cx.out;
    let pick = |v: ViscModel| cx.pick(v);
    let profiles = |v: ViscModel, pressure: bool| cx.profiles(v, pressure);
    // Figure 6: profiles with the paper's fixed alpha.
    let fixed = pick(ViscModel::Fixed);
    if !fixed.is_empty() {
        svg(
            out,
            "fig6_profiles.svg",
            chart(
                "Velocity profiles, fixed artificial viscosity (paper fig. 6)",
                "y across the channel (m)",
                "mean axial velocity (m/s)",
                &profiles(ViscModel::Fixed, false),
                false,
                false,
            ),
        )?;
        svg(
            out,
            "fig6_pressure.svg",
            chart(
                "Pressure profiles, fixed artificial viscosity (paper fig. 6)",
                "y across the channel (m)",
                "mean pressure (Pa)",
                &profiles(ViscModel::Fixed, true),
                false,
                false,
            ),
        )?;
        let lo = fixed.first().map(|r| (r.1.particles, r.1.peak_velocity));
        let hi = fixed.last().map(|r| (r.1.particles, r.1.peak_velocity));
        let _ = writeln!(
            md,
            "## Profiles with the paper's fixed α (figure 6)\n\n![](fig6_profiles.svg)\n\n![](fig6_pressure.svg)\n"
        );
        if let (Some(lo), Some(hi)) = (lo, hi) {
            // How parabolic the profiles are: the least R² of a fitted parabola.
            let r2 = fixed
                .iter()
                .filter_map(|(_, r)| sph_run::probes::fit_parabola(&r.profile).map(|f| f.1))
                .fold(f64::INFINITY, f64::min);
            let intact: Vec<String> = fixed
                .iter()
                .filter(|(_, r)| r.bin_count_spread == 0.0)
                .map(|(_, r)| r.particles.to_string())
                .collect();
            let _ = writeln!(
                md,
                "A parabola fitted to each final profile explains at least {:.2}% of its variance (R² ≥ {:.4}). The peak {} with the particle count, from {:.4e} m/s at {} particles to {:.4e} m/s at {} ({:+.1}%){}. With a fixed α the artificial viscosity acts like `ν = α h c / C` (`C` measured on the lattice, about 16–19), which falls with `h` as the count grows; the Poiseuille peak `F L²/(8ν)` would rise in proportion (the `implied_nu` column gives the viscosity each peak implies). The bin-count spread is the standard deviation over the mean of the final profile's bin counts: 0 means the initial lattice is still intact (rows sliding as layers, a metastable, faster state), a few percent a disordered liquid. {}\n",
                100.0 * r2,
                r2,
                if hi.1 > lo.1 {
                    "grows"
                } else {
                    "does not grow"
                },
                lo.1,
                lo.0,
                hi.1,
                hi.0,
                100.0 * (hi.1 / lo.1 - 1.0),
                if hi.1 > lo.1 {
                    ": the paper's observation"
                } else {
                    ""
                },
                if intact.is_empty() {
                    "Every run ended disordered.".to_string()
                } else {
                    format!(
                        "Runs that ended with the lattice intact: {} particles.",
                        intact.join(", ")
                    )
                }
            );
        }
        let _ = writeln!(
            md,
            "| particles | α | ν = αhc/C (m²/s) | peak (m/s) | implied ν (m²/s) | wall slip (m/s) | bin-count spread | settling (s) | wall time (s) |\n|---|---|---|---|---|---|---|---|---|"
        );
        for (_, r) in &fixed {
            let _ = writeln!(
                md,
                "| {} | {:.4} | {:.3e} | {:.4e} | {:.3e} | {:.2e} | {:.3} | {} | {:.2} |",
                r.particles,
                r.alpha,
                r.nu,
                r.peak_velocity,
                r.implied_nu,
                r.wall_slip,
                r.bin_count_spread,
                settling_cell(r.settling_time, 4),
                r.wall_time
            );
        }
        md.push('\n');
        // The particles at the end of each fixed-α run.
        let mut pictures = Vec::new();
        for (_, r) in &fixed {
            let from = r.dir.join("particles.svg");
            if let Ok(bytes) = std::fs::read(&from) {
                let name = format!("particles_{}.svg", r.particles);
                sph_run::output::write_atomic(&out.join(&name), &bytes)
                    .map_err(|e| format!("{}: {e}", out.join(&name).display()))?;
                pictures.push(format!("![{} particles]({name})", r.particles));
            }
        }
        if !pictures.is_empty() {
            let _ = writeln!(
                md,
                "The particles at the end of each fixed-α run, coloured by speed:\n\n{}\n",
                pictures.join("\n\n")
            );
        }
        settling_and_cost(cx, md, &fixed)?;
    }
    Ok(())
}

/// Settling and compute time against the particle count, fixed α (the
/// paper's figure 4).
fn settling_and_cost(
    cx: &Report<'_>,
    md: &mut String,
    fixed: &[&(&RunSpec, RunResult)],
) -> Result<(), String> {
    let out = cx.out;
    // Figure 4: settling and compute time.
    let series_of = |f: &dyn Fn(&RunResult) -> f64| -> Vec<(f64, f64)> {
        fixed
            .iter()
            .map(|(_, r)| (r.particles as f64, f(r)))
            .collect()
    };
    svg(
        out,
        "fig4_settling.svg",
        chart(
            "Settling time of the centre velocity (paper fig. 4)",
            "particles",
            "settling time (simulated s)",
            &[("fixed α".into(), series_of(&|r| r.settling_time))],
            false,
            false,
        ),
    )?;
    svg(
        out,
        "fig4_compute.svg",
        chart(
            "Compute time against particle count",
            "particles",
            "wall-clock time (s)",
            &[
                ("whole run".into(), series_of(&|r| r.wall_time)),
                ("until settled".into(), series_of(&|r| r.settling_wall_time)),
            ],
            true,
            true,
        ),
    )?;
    let settle: Vec<f64> = fixed.iter().map(|r| r.1.settling_time).collect();
    let walls: Vec<f64> = fixed.iter().map(|r| r.1.wall_time).collect();
    let rising = |v: &[f64]| v.windows(2).all(|w| w[1] > w[0]);
    let _ = writeln!(
        md,
        "## Settling and compute time (figure 4)\n\n![](fig4_settling.svg)\n\n![](fig4_compute.svg)\n\nWith a fixed α the viscous time `L²/ν` grows with the count (`ν ∝ h`), so the paper expects settling to take longer at higher counts. Measured settling times (simulated s, by count): {}; they {} with the count. Settling is judged on the noisy centre velocity (a few percent of particle noise at these counts), so single runs scatter{}. Wall times (s): {}; they {} with the count (the step shrinks with `h` and each step costs in proportion to the count; log-log axes).\n",
        settle
            .iter()
            .map(|t| settling_cell(*t, 3))
            .collect::<Vec<_>>()
            .join(", "),
        if rising(&settle) {
            "rise monotonically"
        } else {
            "do not rise monotonically"
        },
        if settle.iter().any(|t| t.is_nan()) {
            "; \"not settled\" marks a run whose centre velocity was never inside the settle band before the last tenth of its samples (it fluctuates by more than the band, or had not settled when the run ended; `runs.csv` has NaN there)"
        } else {
            ""
        },
        walls
            .iter()
            .map(|t| format!("{t:.1}"))
            .collect::<Vec<_>>()
            .join(", "),
        if rising(&walls) {
            "rise monotonically"
        } else {
            "do not rise monotonically"
        },
    );
    Ok(())
}
/// The profiles with α by rule and with laminar viscosity (figure 5).
fn by_rule(cx: &Report<'_>, md: &mut String) -> Result<(), String> {
    let out = cx.out;
    let pick = |v: ViscModel| cx.pick(v);
    let profiles = |v: ViscModel, pressure: bool| cx.profiles(v, pressure);
    // Figure 5: compensated by rule.
    let comp = pick(ViscModel::Compensated);
    let lam = pick(ViscModel::Laminar);
    if !comp.is_empty() || !lam.is_empty() {
        let _ = writeln!(md, "## Compensated by rule (figure 5)\n");
        for (v, runs) in [(ViscModel::Compensated, &comp), (ViscModel::Laminar, &lam)] {
            if runs.is_empty() {
                continue;
            }
            let name = format!("fig5_{}.svg", v.name());
            svg(
                out,
                &name,
                chart(
                    &format!(
                        "Velocity profiles, {} viscosity (paper fig. 5, by rule)",
                        v.name()
                    ),
                    "y across the channel (m)",
                    "mean axial velocity (m/s)",
                    &profiles(v, false),
                    false,
                    false,
                ),
            )?;
            let peaks: Vec<f64> = runs.iter().map(|r| r.1.peak_velocity).collect();
            let (pmin, pmax) = peaks
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |a, p| {
                    (a.0.min(*p), a.1.max(*p))
                });
            let _ = writeln!(
                md,
                "![]({name})\n\n{}: every run has `ν = {:.3e} m²/s`; the peaks span {:.4e} to {:.4e} m/s, a spread of {:.1}% of the largest (the fixed-α runs spread by the amount above).\n",
                if v == ViscModel::Compensated {
                    "Artificial viscosity with `α = C ν/(h c)` chosen per resolution (at the finest count that α is the scene's own, so that run is the fixed-α run, made once)"
                } else {
                    "Laminar (Morris) viscosity"
                },
                runs[0].1.nu,
                pmin,
                pmax,
                100.0 * (pmax - pmin) / pmax
            );
        }
    }
    Ok(())
}
/// Run time against error and the convergence of every method.
fn time_against_error(cx: &Report<'_>, md: &mut String) -> Result<(), String> {
    let (rows, out) = (cx.rows, cx.out);
    let first_strategy = rows.first().map(|r| r.0.neighbors);
    // Run time against error, and convergence, for every method (wall
    // model × viscosity) with the first strategy.
    let mut methods: Vec<(WallModelKind, ViscModel)> = rows
        .iter()
        .filter(|r| Some(r.0.neighbors) == first_strategy)
        .map(|r| (r.0.walls, r.0.viscosity))
        .collect();
    methods.sort();
    methods.dedup();
    let method_rows = |w: WallModelKind, v: ViscModel| -> Vec<&(&RunSpec, RunResult)> {
        let mut m: Vec<_> = rows
            .iter()
            .filter(|(s, _)| {
                s.walls == w && s.viscosity == v && Some(s.neighbors) == first_strategy
            })
            .collect();
        m.sort_by_key(|r| r.1.particles);
        m
    };
    let label = |w: WallModelKind, v: ViscModel| format!("{} walls, {}", w.name(), v.name());
    let front: Vec<Series> = methods
        .iter()
        .map(|&(w, v)| {
            let pts = method_rows(w, v)
                .iter()
                .map(|(_, r)| (r.wall_time, r.l2_error))
                .collect();
            (label(w, v), pts)
        })
        .collect();
    if front.iter().any(|s| s.1.iter().any(|p| p.1.is_finite())) {
        svg(
            out,
            "front.svg",
            chart(
                "Run time against error",
                "wall-clock time (s)",
                "relative L2 error of the profile",
                &front,
                true,
                true,
            ),
        )?;
        let _ = writeln!(
            md,
            "## Run time against error\n\n![](front.svg)\n\nEach point is one run; the error is the relative L2 distance of the binned profile from the scene's analytic reference (plane Poiseuille flow for a channel that names none) for the run's own viscosity, normalised by the analytic scale. A method is better where it reaches lower error for less wall time.\n"
        );
        let _ = writeln!(
            md,
            "| walls | viscosity | particles | L2 error | max error | wall time (s) |\n|---|---|---|---|---|---|"
        );
        for &(w, v) in &methods {
            for (_, r) in method_rows(w, v) {
                let _ = writeln!(
                    md,
                    "| {} | {} | {} | {:.3e} | {:.3e} | {:.2} |",
                    w.name(),
                    v.name(),
                    r.particles,
                    r.l2_error,
                    r.max_error,
                    r.wall_time
                );
            }
        }
        md.push('\n');
        let orders: Vec<(String, usize, Option<f64>)> = methods
            .iter()
            .map(|&(w, v)| {
                let pts: Vec<(f64, f64)> = method_rows(w, v)
                    .iter()
                    .filter(|r| r.1.l2_error > 0.0 && r.1.l2_error.is_finite())
                    .map(|r| (r.1.particles as f64, r.1.l2_error))
                    .collect();
                (label(w, v), pts.len(), observed_order(&pts))
            })
            .collect();
        if orders.iter().any(|o| o.2.is_some()) {
            let _ = writeln!(
                md,
                "## Convergence\n\nObserved order `p` in the particle spacing, `error ∝ dx^p` with `dx ∝ N^(-1/2)`, the least-squares slope of log error against log dx over each method's runs (at least three). The paper's fixed α cannot converge to the profile of one viscosity: its ν grows with h.\n\n| method | runs | observed order |\n|---|---|---|"
            );
            for (name, n, p) in orders {
                let _ = writeln!(
                    md,
                    "| {name} | {n} | {} |",
                    p.map_or("–".to_string(), |p| format!("{p:.2}"))
                );
            }
            md.push('\n');
        }
    }
    Ok(())
}
/// The neighbour searches: their cost, and the identity of their results.
fn searches(cx: &Report<'_>, md: &mut String) -> Result<(), String> {
    let (rows, checks, out) = (cx.rows, cx.checks, cx.out);
    let first_walls = rows.first().map(|r| r.0.walls);
    // Neighbour search cost: from the strategy checks when there are any
    // (every strategy ran the same steps), else from the full runs.
    let timed: &[(&RunSpec, RunResult)] = if checks.is_empty() { rows } else { checks };
    let mut strategies: Vec<Strategy> = timed.iter().map(|r| r.0.neighbors).collect();
    strategies.sort_by_key(|s| s.name());
    strategies.dedup();
    let nb: Vec<Series> = strategies
        .iter()
        .map(|st| {
            let mut pts: Vec<(f64, f64)> = timed
                .iter()
                .filter(|r| r.0.neighbors == *st && Some(r.0.walls) == first_walls)
                .filter(|r| r.0.viscosity == timed[0].0.viscosity)
                .map(|r| (r.1.particles as f64, r.1.neighbor_time_per_build))
                .collect();
            pts.sort_by(|a, b| a.0.total_cmp(&b.0));
            (st.name().to_string(), pts)
        })
        .collect();
    svg(
        out,
        "neighbors.svg",
        chart(
            "Neighbour-search cost per list build",
            "particles",
            "time per build (s)",
            &nb,
            true,
            true,
        ),
    )?;
    let table: Vec<String> = nb
        .iter()
        .map(|(name, pts)| {
            format!(
                "{name}: {}",
                pts.iter()
                    .map(|(n, t)| format!("{:.0} µs at {n}", 1e6 * t))
                    .collect::<Vec<_>>()
                    .join(", ")
            )
        })
        .collect();
    let _ = writeln!(
        md,
        "## Neighbour search\n\n![](neighbors.svg)\n\nTime per neighbour-list build (a list is rebuilt only when a particle has moved half the Verlet skin), for each strategy, {}: {}.\n",
        if checks.is_empty() {
            "from the full runs"
        } else {
            "from the strategy checks, where every strategy ran the same steps"
        },
        table.join("; ")
    );
    // Identity across strategies: pairs of runs that differ only in it.
    let mut checked = 0;
    let mut differ = Vec::new();
    for (s, r) in timed {
        for (t, q) in timed {
            if s.particles == t.particles
                && s.walls == t.walls
                && s.viscosity == t.viscosity
                && s.neighbors.name() < t.neighbors.name()
            {
                checked += 1;
                let same = r.profile_bytes == q.profile_bytes
                    && r.state_digest == q.state_digest
                    && r.steps == q.steps
                    && r.peak_velocity.to_bits() == q.peak_velocity.to_bits()
                    && r.settling_time.to_bits() == q.settling_time.to_bits();
                if !same {
                    differ.push(format!(
                        "{} particles, {}: {} vs {}",
                        s.particles,
                        s.viscosity.name(),
                        s.neighbors.name(),
                        t.neighbors.name()
                    ));
                }
            }
        }
    }
    let _ = writeln!(
        md,
        "## The neighbour strategy does not change the physics\n"
    );
    if checked == 0 {
        let _ = writeln!(
            md,
            "Only one strategy was run, so there was nothing to compare.\n"
        );
    } else if differ.is_empty() {
        let _ = writeln!(
            md,
            "{checked} pairs of runs differing only in the neighbour strategy were compared{}: every one has a bit-identical end state (the digest of every particle's position, velocity and density), final profile, step count, peak velocity and settling time.{}\n",
            if checks.is_empty() {
                ""
            } else {
                " over the strategy checks"
            },
            if checks.is_empty() {
                ""
            } else {
                " The full runs were made with the first strategy only (`--strategy-steps full` runs every strategy to the end)."
            }
        );
    } else {
        let _ = writeln!(
            md,
            "{checked} pairs compared; **{} differ**:\n\n{}\n",
            differ.len(),
            differ
                .iter()
                .map(|d| format!("- {d}"))
                .collect::<Vec<_>>()
                .join("\n")
        );
    }
    Ok(())
}

/// A settling time for the report's tables: `digits` decimals, or "not
/// settled" for a run whose signal never stayed in the band (NaN).
fn settling_cell(t: f64, digits: usize) -> String {
    if t.is_nan() {
        "not settled".into()
    } else {
        format!("{t:.digits$}")
    }
}
