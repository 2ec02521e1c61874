//! The validation tables of the channel flows and the tank: plane
//! Poiseuille and Couette flow and the hydrostatic tank, run over particle
//! counts, wall models and kernels, with the errors each run's
//! `summary.json` reports (at the particles, against the steady scale and
//! against the scale at the time of a transient error). The other cases
//! with a reference (Taylor–Green, Taylor–Couette, Stokes' oscillating
//! plate) are reproduced by the `sph run` commands in `docs/validation.md`.
//!
//! `cargo xtask validation` writes `out/validation/validation.md` (the
//! tables of `docs/validation.md`) and `runs.csv`; `--quick` runs the
//! smallest counts only.

use crate::say_err;
use sph_run::{RunOptions, Scene, Summary};
use std::fmt::Write as _;
use std::path::Path;

/// One run of the matrix.
#[derive(Debug, Clone)]
struct Spec {
    table: &'static str,
    case: &'static str,
    walls: &'static str,
    kernel: &'static str,
    h_over_dx: f64,
    particles: usize,
    overrides: Vec<String>,
}

/// The time (s) the transient error's order is taken at: the flow has
/// risen to 86% of its steady peak, and the operator's discretisation,
/// not the lattice's slow deformation, sets the error.
const TRANSIENT_TIME: f64 = 0.2;

/// The L2 error at [`TRANSIENT_TIME`] among a run's probe times.
fn transient_l2(r: &Summary) -> Option<f64> {
    r.reference_errors_at
        .iter()
        .find(|t| (t.time - TRANSIENT_TIME).abs() < 1e-9)
        .map(|t| t.l2)
}

fn spec(
    table: &'static str,
    case: &'static str,
    walls: &'static str,
    kernel: &'static str,
    h_over_dx: f64,
    particles: usize,
) -> Spec {
    let mut overrides = vec![
        format!("wall_model={walls}"),
        format!("resolution.particles={particles}"),
        format!("kernel={kernel}"),
        format!("h_over_dx={h_over_dx}"),
    ];
    if walls == "penalty" && case != "hydrostatic" {
        // Model 1's friction needs a normal load.
        overrides.push("material.background_pressure=0.001".into());
    }
    if table == "kernels" {
        overrides.push(format!("probes.error_times=[{TRANSIENT_TIME}]"));
    }
    Spec {
        table,
        case,
        walls,
        kernel,
        h_over_dx,
        particles,
        overrides,
    }
}

/// The kernels and `h/dx` of the kernel table: each kernel at its usual
/// ratio and two others.
pub const KERNELS: [(&str, f64); 9] = [
    ("cubic_spline", 1.3),
    ("cubic_spline", 1.0),
    ("cubic_spline", 1.7),
    ("wendland_c2", 1.5),
    ("wendland_c2", 1.8),
    ("wendland_c2", 2.2),
    ("quintic_spline", 1.0),
    ("quintic_spline", 1.2),
    ("quintic_spline", 1.5),
];

fn matrix(quick: bool) -> Vec<Spec> {
    let counts: &[usize] = if quick {
        &[300]
    } else {
        &[300, 600, 1000, 2000, 3000]
    };
    let mut v = Vec::new();
    for case in ["poiseuille", "couette"] {
        for walls in crate::models::every_wall_model() {
            for &n in counts {
                v.push(spec(case, case, walls, "cubic_spline", 1.3, n));
            }
        }
    }
    let kernel_counts: &[usize] = if quick { &[300] } else { &[300, 1200, 3000] };
    for (k, r) in KERNELS {
        for walls in crate::models::no_slip_wall_models() {
            for &n in kernel_counts {
                v.push(spec("kernels", "poiseuille", walls, k, r, n));
            }
        }
    }
    let tank_counts: &[usize] = if quick { &[400] } else { &[400, 1000, 2000] };
    for walls in crate::models::every_wall_model() {
        for &n in tank_counts {
            v.push(spec(
                "hydrostatic",
                "hydrostatic",
                walls,
                "cubic_spline",
                1.3,
                n,
            ));
        }
    }
    v
}

fn run_one(s: &Spec, out: &Path) -> Result<Summary, String> {
    let text = sph_run::cases::get(s.case).ok_or("unknown case")?;
    let scene = Scene::load(text, s.case, &s.overrides).map_err(|e| e.to_string())?;
    let dir = out.join("runs").join(format!(
        "{}-{}-{}-{}-{}",
        s.table, s.walls, s.kernel, s.h_over_dx, s.particles
    ));
    sph_run::run(
        &scene,
        &RunOptions {
            out: dir,
            progress: false,
            ..Default::default()
        },
    )
    .map_err(|e| e.to_string())
}

fn pct(x: f64) -> String {
    format!("{:.3}%", 100.0 * x)
}

/// Observed order of `e` against `dx` by least squares on the logarithms.
fn order(dx: &[f64], e: &[f64]) -> f64 {
    let n = dx.len() as f64;
    let (x, y): (Vec<f64>, Vec<f64>) = dx.iter().zip(e).map(|(d, e)| (d.ln(), e.ln())).unzip();
    let (mx, my) = (x.iter().sum::<f64>() / n, y.iter().sum::<f64>() / n);
    let sxy: f64 = x.iter().zip(&y).map(|(a, b)| (a - mx) * (b - my)).sum();
    let sxx: f64 = x.iter().map(|a| (a - mx).powi(2)).sum();
    sxy / sxx
}

/// Runs the matrix (two runs at a time, one thread each) and writes
/// `validation.md` and `runs.csv` into `out`.
pub fn run(out: &Path, quick: bool) -> Result<(), String> {
    std::fs::create_dir_all(out).map_err(|e| format!("{}: {e}", out.display()))?;
    let specs = matrix(quick);
    // Two runs at a time, each on its own one-thread pool, longest first.
    let mut queue: Vec<usize> = (0..specs.len()).collect();
    queue.sort_by_key(|&k| std::cmp::Reverse(specs[k].particles));
    let ran = crate::jobs::map(&queue, 2, 1, |_, &k| {
        let s = &specs[k];
        let r = run_one(s, out);
        say_err!(
            "{} {} {} {} {}: {}",
            s.table,
            s.walls,
            s.kernel,
            s.h_over_dx,
            s.particles,
            match &r {
                Ok(s) => format!("{} in {:.1} s", s.status, s.wall_time),
                Err(e) => e.clone(),
            }
        );
        r
    });
    // Back in the matrix's order.
    let mut results: Vec<Option<Result<Summary, String>>> = specs.iter().map(|_| None).collect();
    for (&k, r) in queue.iter().zip(ran) {
        results[k] = Some(r);
    }
    let results: Vec<Result<Summary, String>> = results
        .into_iter()
        .map(|r| r.expect("every run ran"))
        .collect();
    let mut csv = String::from(
        "table,case,walls,kernel,h_over_dx,particles,status,dx,l2,max,l2_transient,l2_transient_at_time,settling_error,max_density_deviation,particles_outside,wall_load_balance,steps,wall_time\n",
    );
    let mut md = String::new();
    let _ = writeln!(
        md,
        "Errors at the particles, `sqrt(mean (q_i − q_ref(x_i))²)` over the steady scale (the Poiseuille peak, the faster wall's speed, `ρ0 g H`); transient errors also over the scale at their time, `U(t)`. Two runs at a time, one thread each; wall times depend on the machine.\n"
    );
    let ok: Vec<(&Spec, &Summary)> = specs
        .iter()
        .zip(&results)
        .filter_map(|(s, r)| r.as_ref().ok().map(|r| (s, r)))
        .collect();
    runs_csv(&ok, &mut csv);
    channel_tables(&ok, &mut md, out)?;
    kernel_table(&ok, &mut md);
    hydrostatic_table(&ok, &mut md);
    let failed: Vec<String> = specs
        .iter()
        .zip(&results)
        .filter_map(|(s, r)| {
            r.as_ref().err().map(|e| {
                format!(
                    "{} {} {} {} {}: {e}",
                    s.table, s.walls, s.kernel, s.h_over_dx, s.particles
                )
            })
        })
        .collect();
    if !failed.is_empty() {
        let _ = writeln!(md, "\nRuns that failed:\n");
        for f in &failed {
            let _ = writeln!(md, "- {f}");
        }
    }
    for (name, text) in [("runs.csv", &csv), ("validation.md", &md)] {
        let path = out.join(name);
        sph_run::output::write_atomic(&path, text.as_bytes())
            .map_err(|e| format!("{}: {e}", path.display()))?;
    }
    Ok(())
}

/// One row of `runs.csv` per run that completed.
fn runs_csv(ok: &[(&Spec, &Summary)], csv: &mut String) {
    for (s, r) in ok {
        let e = r.reference_errors.as_ref();
        let tr: Vec<String> = r.reference_errors_at.iter().map(|t| pct(t.l2)).collect();
        let tr_now: Vec<String> = r
            .reference_errors_at
            .iter()
            .map(|t| pct(t.l2_at_time))
            .collect();
        let balance = balance(s, r);
        let _ = writeln!(
            csv,
            "{},{},{},{},{},{},{},{:e},{:e},{:e},{},{},{:e},{:e},{},{:e},{},{:.3}",
            s.table,
            s.case,
            s.walls,
            s.kernel,
            s.h_over_dx,
            r.derived.particles,
            r.status,
            r.derived.dx,
            e.map_or(f64::NAN, |e| e.l2),
            e.map_or(f64::NAN, |e| e.max),
            tr.join(" "),
            tr_now.join(" "),
            r.settling
                .and_then(|x| x.relative_error)
                .unwrap_or(f64::NAN),
            r.max_density_deviation,
            r.particles_outside,
            balance.unwrap_or(f64::NAN),
            r.steps,
            r.wall_time
        );
    }
}

/// The plane Poiseuille and Couette tables, with each wall model's
/// observed order.
fn channel_tables(ok: &[(&Spec, &Summary)], md: &mut String, out: &Path) -> Result<(), String> {
    for (table, title) in [
        (
            "poiseuille",
            "Plane Poiseuille flow (cubic spline, h = 1.3 dx)",
        ),
        ("couette", "Plane Couette flow (cubic spline, h = 1.3 dx)"),
    ] {
        let _ = writeln!(
            md,
            "### {title}\n\n| wall model | particles | L2 (t = 1 s) | max | L2 at 0.1 / 0.2 / 0.4 s (steady scale) | (scale at that time) | settling time error | max \\|ρ/ρ0 − 1\\| | wall loads / M g | steps | wall time (s) |\n|---|---|---|---|---|---|---|---|---|---|---|"
        );
        for (s, r) in ok.iter().filter(|(s, _)| s.table == table) {
            let e = r.reference_errors.as_ref().expect("a reference");
            let tr: Vec<String> = r.reference_errors_at.iter().map(|t| pct(t.l2)).collect();
            let now: Vec<String> = r
                .reference_errors_at
                .iter()
                .map(|t| pct(t.l2_at_time))
                .collect();
            let _ = writeln!(
                md,
                "| {} | {} | {} | {} | {} | {} | {} | {:.1e} | {} | {} | {:.2} |",
                s.walls,
                r.derived.particles,
                pct(e.l2),
                pct(e.max),
                tr.join(" / "),
                now.join(" / "),
                r.settling
                    .and_then(|x| x.relative_error)
                    .map_or("–".into(), |x| format!("{:+.2}%", 100.0 * x)),
                r.max_density_deviation,
                balance(s, r).map_or("–".into(), |b| format!("{b:.4}")),
                r.steps,
                r.wall_time
            );
        }
        // The convergence figure: L2 against the particle count per model.
        let series: Vec<crate::plot::Series> = crate::models::every_wall_model()
            .iter()
            .map(|walls| {
                (
                    walls.to_string(),
                    ok.iter()
                        .filter(|(s, _)| s.table == table && s.walls == *walls)
                        .map(|(_, r)| {
                            (
                                r.derived.particles as f64,
                                100.0 * r.reference_errors.as_ref().map_or(f64::NAN, |e| e.l2),
                            )
                        })
                        .filter(|p| p.1 > 0.0)
                        .collect(),
                )
            })
            .filter(|s: &crate::plot::Series| !s.1.is_empty())
            .collect();
        if !series.is_empty() {
            let name = format!("{table}_convergence.svg");
            let svg = crate::plot::chart(
                &format!("{title}: error at t = 1 s"),
                "particles",
                "L2 at the particles (% of the steady scale)",
                &series,
                true,
                true,
            )?;
            sph_run::output::write_atomic(&out.join(&name), svg.as_bytes())
                .map_err(|e| format!("{}: {e}", out.join(&name).display()))?;
            let _ = writeln!(md, "\n![{title}: L2 against particle count]({name})");
        }
        for walls in crate::models::every_wall_model() {
            let rows: Vec<(f64, f64)> = ok
                .iter()
                .filter(|(s, _)| s.table == table && s.walls == walls)
                .map(|(_, r)| (r.derived.dx, r.reference_errors.as_ref().unwrap().l2))
                .collect();
            if rows.iter().all(|r| r.1 < 1e-6) && !rows.is_empty() {
                let _ = writeln!(
                    md,
                    "\nObserved order ({walls}): none, the steady error is at round-off"
                );
            } else if rows.len() >= 2 {
                let (dx, e): (Vec<f64>, Vec<f64>) = rows.into_iter().unzip();
                let transient: Vec<(f64, f64)> = ok
                    .iter()
                    .filter(|(s, _)| s.table == table && s.walls == walls)
                    .filter_map(|(_, r)| Some((r.derived.dx, transient_l2(r)?)))
                    .collect();
                let at_transient = if transient.len() >= 2 {
                    let (tdx, te): (Vec<f64>, Vec<f64>) = transient.into_iter().unzip();
                    format!(", {:.2} at t = {TRANSIENT_TIME} s", order(&tdx, &te))
                } else {
                    String::new()
                };
                let _ = writeln!(
                    md,
                    "\nObserved order ({walls}, least squares over the counts): {:.2} at t = 1 s{at_transient}",
                    order(&dx, &e)
                );
            }
        }
        md.push('\n');
    }
    Ok(())
}

/// Poiseuille under every kernel and `h/dx`.
fn kernel_table(ok: &[(&Spec, &Summary)], md: &mut String) {
    let _ = writeln!(
        md,
        "### Kernels: Poiseuille, L2 at the particles\n\n| kernel | h/dx | wall model | L2 at t = {TRANSIENT_TIME} s by particle count | observed order | L2 at t = 1 s |\n|---|---|---|---|---|---|"
    );
    for (k, ratio) in KERNELS {
        for walls in crate::models::no_slip_wall_models() {
            let rows: Vec<(usize, f64, f64, f64)> = ok
                .iter()
                .filter(|(s, _)| {
                    s.table == "kernels"
                        && s.kernel == k
                        && s.h_over_dx == ratio
                        && s.walls == walls
                })
                .map(|(_, r)| {
                    (
                        r.derived.particles,
                        r.derived.dx,
                        transient_l2(r).unwrap_or(f64::NAN),
                        r.reference_errors.as_ref().unwrap().l2,
                    )
                })
                .collect();
            let cells: Vec<String> = rows
                .iter()
                .map(|(n, _, e, _)| format!("{n}: {}", pct(*e)))
                .collect();
            let steady: Vec<String> = rows.iter().map(|r| pct(r.3)).collect();
            let ord = if rows.len() >= 2 {
                let dx: Vec<f64> = rows.iter().map(|r| r.1).collect();
                let e: Vec<f64> = rows.iter().map(|r| r.2).collect();
                format!("{:.2}", order(&dx, &e))
            } else {
                "–".into()
            };
            let _ = writeln!(
                md,
                "| {k} | {ratio} | {walls} | {} | {ord} | {} |",
                cells.join(", "),
                steady.join(" / ")
            );
        }
    }
}

/// The hydrostatic tank.
fn hydrostatic_table(ok: &[(&Spec, &Summary)], md: &mut String) {
    let _ = writeln!(
        md,
        "\n### Hydrostatic tank\n\n| wall model | particles | pressure L2 | max | particles lost | max \\|ρ/ρ0 − 1\\| | steps | wall time (s) |\n|---|---|---|---|---|---|---|---|"
    );
    for (s, r) in ok.iter().filter(|(s, _)| s.table == "hydrostatic") {
        let e = r.reference_errors.as_ref().expect("a reference");
        let _ = writeln!(
            md,
            "| {} | {} | {} | {} | {} | {:.1e} | {} | {:.2} |",
            s.walls,
            r.derived.particles,
            pct(e.l2),
            pct(e.max),
            r.particles_outside,
            r.max_density_deviation,
            r.steps,
            r.wall_time
        );
    }
}

/// The walls' mean load along the channel over the body force on the
/// liquid, for a driven channel.
fn balance(s: &Spec, r: &Summary) -> Option<f64> {
    let g = r.scene.body_force[0];
    if s.case != "poiseuille" || g == 0.0 {
        return None;
    }
    let fluid: f64 = r.scene.fluid.iter().map(|f| f.area()).sum();
    let drive = r.scene.material.rho0 * fluid * g;
    Some(
        r.wall_loads
            .iter()
            .map(|w| w.mean_last_tenth.force[0])
            .sum::<f64>()
            / drive,
    )
}
