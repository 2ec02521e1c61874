//! `cargo xtask stress`: deliberately hard runs, each classified stable or
//! unstable with the watchdog's reason, and the stable region compared
//! with the time-step rule's prediction (stable at a step factor ≤ 1).

use crate::say;
use plotters::prelude::*;
use sph_run::sim::StepError;
use sph_run::{RunError, RunOptions, Scene};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// One stress run.
#[derive(Debug, Clone)]
pub struct Case {
    /// Group of the matrix (`step_force`, `contact`, `particles`, `dam_break`).
    pub group: &'static str,
    /// Kernel and density mode.
    pub method: String,
    /// Multiplier of the rule's time step.
    pub dt_factor: f64,
    /// Multiplier of the scene's body force.
    pub force_factor: f64,
    /// Contact frequency ratio `ω h / c` (tube walls).
    pub contact_ratio: f64,
    /// Requested particle count.
    pub particles: usize,
    /// The scene.
    pub scene: Scene,
}

/// Outcome of one run.
#[derive(Debug, Clone)]
pub struct Outcome {
    /// `stable` or `unstable`.
    pub status: &'static str,
    /// The watchdog's quantity (or the failure) for unstable runs.
    pub reason: String,
    /// Step and time of the failure (or the end).
    pub step: u64,
    /// Simulated time reached.
    pub time: f64,
    /// Deepest wall penetration, in spacings.
    pub penetration: f64,
    /// Largest density deviation.
    pub density_dev: f64,
}

fn load(name: &str, overrides: &[String]) -> Result<Scene, String> {
    let text = sph_run::cases::get(name).ok_or(format!("no case {name}"))?;
    Scene::load(text, name, overrides).map_err(|e| e.to_string())
}

/// The matrix: time-step factor × force factor per kernel and density
/// mode; contact stiffness from too soft to too stiff; low and high
/// particle counts; the dam break at several step factors.
pub fn plan(quick: bool) -> Result<Vec<Case>, String> {
    let mut cases = Vec::new();
    step_against_force_cases(quick, &mut cases)?;
    wall_cases(quick, &mut cases)?;
    contact_cases(quick, &mut cases)?;
    size_and_dam_break_cases(quick, &mut cases)?;
    Ok(cases)
}

/// The overrides every tube case starts from.
fn base() -> Vec<String> {
    vec![
        "resolution.particles=300".to_string(),
        "time.end=0.04".into(),
        "time.until_settled=false".into(),
        "output.plots=false".into(),
        "output.particles=false".into(),
    ]
}

/// Every limit of the step rule scaled by `f`.
fn scaled(f: f64) -> Vec<String> {
    vec![
        format!("timestep.cfl={}", 0.25 * f),
        format!("timestep.viscous={}", 0.125 * f),
        format!("timestep.force={}", 0.25 * f),
        format!("timestep.contact={}", 0.1 * f),
    ]
}

/// Density update: continuity under either integrator, or summation.
const DENSITIES: [(&str, &[&str]); 3] = [
    ("continuity", &["density=continuity"]),
    (
        "continuity_heun",
        &["density=continuity", "integrator=heun"],
    ),
    ("summation", &["density=summation"]),
];

/// The time step against the body force, for every kernel and density
/// update.
fn step_against_force_cases(quick: bool, cases: &mut Vec<Case>) -> Result<(), String> {
    let dt_factors: &[f64] = if quick {
        &[1.0, 4.0]
    } else {
        &[0.5, 1.0, 2.0, 4.0, 8.0]
    };
    let forces: &[f64] = if quick {
        &[1.0, 100.0]
    } else {
        &[1.0, 10.0, 100.0, 1000.0]
    };
    let densities = DENSITIES;
    let base = base();
    for kernel in ["cubic_spline", "wendland_c2", "quintic_spline"] {
        for (density, set) in densities {
            let h = if kernel == "wendland_c2" { 1.5 } else { 1.3 };
            for &f in dt_factors {
                for &g in forces {
                    let mut o = base.to_vec();
                    o.extend(scaled(f));
                    o.push(format!("kernel={kernel}"));
                    o.push(format!("h_over_dx={h}"));
                    o.extend(set.iter().map(|x| x.to_string()));
                    o.push(format!("body_force=[{}, 0]", 9.81 * g));
                    cases.push(Case {
                        group: "step_force",
                        method: format!("{kernel}+{density}"),
                        dt_factor: f,
                        force_factor: g,
                        contact_ratio: 1.0,
                        particles: 300,
                        scene: load("tube", &o)?,
                    });
                }
            }
        }
    }
    Ok(())
}

/// Every wall model under each density update.
fn wall_cases(quick: bool, cases: &mut Vec<Case>) -> Result<(), String> {
    let densities = DENSITIES;
    let base = base();
    // Wall models: does each keep summation and continuity density stable
    // next to its walls, and up to which step? Models 2 and 3 run without
    // background pressure, as the sweep runs them.
    for wall in crate::models::every_wall_model() {
        for (density, set) in densities {
            for &f in if quick {
                &[1.0][..]
            } else {
                &[1.0, 2.0, 4.0][..]
            } {
                for &g in if quick { &[1.0][..] } else { &[1.0, 10.0][..] } {
                    let mut o = base.to_vec();
                    o.extend(scaled(f));
                    o.push(format!("wall_model={wall}"));
                    o.extend(set.iter().map(|x| x.to_string()));
                    o.push(format!("body_force=[{}, 0]", 9.81 * g));
                    if wall != "penalty" {
                        o.push("material.background_pressure=0".into());
                    }
                    cases.push(Case {
                        group: "walls",
                        method: format!("{wall}+{density}"),
                        dt_factor: f,
                        force_factor: g,
                        contact_ratio: 1.0,
                        particles: 300,
                        scene: load("tube", &o)?,
                    });
                }
            }
        }
    }
    Ok(())
}

/// The contact's stiffness against a push into the lower wall.
fn contact_cases(quick: bool, cases: &mut Vec<Case>) -> Result<(), String> {
    let base = base();
    // Contact stiffness: the push is a strong body force into the lower wall.
    let ratios: &[f64] = if quick {
        &[0.01, 1.0]
    } else {
        &[0.003, 0.01, 0.1, 1.0, 3.0, 10.0]
    };
    for &r in ratios {
        for &g in if quick {
            &[10.0][..]
        } else {
            &[1.0, 10.0, 100.0][..]
        } {
            let mut o = base.to_vec();
            for w in 0..2 {
                o.push(format!(
                    r#"walls.{w}.contact={{"acoustic":{{"ratio":{r},"zeta":0.2}}}}"#
                ));
            }
            o.push(format!("body_force=[9.81, {}]", -9.81 * g));
            cases.push(Case {
                group: "contact",
                method: "cubic_spline+continuity".into(),
                dt_factor: 1.0,
                force_factor: g,
                contact_ratio: r,
                particles: 300,
                scene: load("tube", &o)?,
            });
        }
    }
    Ok(())
}

/// The smallest and a large particle count, and the dam break.
fn size_and_dam_break_cases(quick: bool, cases: &mut Vec<Case>) -> Result<(), String> {
    let densities = DENSITIES;
    let base = base();
    for &n in if quick {
        &[100usize][..]
    } else {
        &[100usize, 3000][..]
    } {
        let mut o = base.to_vec();
        o[0] = format!("resolution.particles={n}");
        cases.push(Case {
            group: "particles",
            method: "cubic_spline+continuity".into(),
            dt_factor: 1.0,
            force_factor: 1.0,
            contact_ratio: 1.0,
            particles: n,
            scene: load("tube", &o)?,
        });
    }
    for (density, set) in &densities[..2] {
        for &f in if quick {
            &[1.0][..]
        } else {
            &[1.0, 2.0, 4.0][..]
        } {
            let mut o = vec!["output.plots=false".into(), "output.particles=false".into()];
            o.extend(scaled(f));
            o.extend(set.iter().map(|x| x.to_string()));
            cases.push(Case {
                group: "dam_break",
                method: format!("cubic_spline+{density}"),
                dt_factor: f,
                force_factor: 1.0,
                contact_ratio: 1.0,
                particles: 800,
                scene: load("dam_break", &o)?,
            });
        }
    }
    Ok(())
}

fn classify(r: Result<sph_run::Summary, RunError>, out: &Path) -> Outcome {
    let read = || -> (f64, f64) {
        sph_run::Summary::read(out).map_or((f64::NAN, f64::NAN), |s| {
            (s.max_penetration_dx, s.max_density_deviation)
        })
    };
    match r {
        Ok(s) => Outcome {
            status: "stable",
            reason: String::new(),
            step: s.steps,
            time: s.end_time,
            penetration: s.max_penetration_dx,
            density_dev: s.max_density_deviation,
        },
        Err(e) => {
            let (penetration, density_dev) = read();
            let (reason, step, time) = match &e {
                RunError::Simulation(StepError::Watchdog(d)) => {
                    (d.quantity.clone(), d.step, d.time)
                }
                other => (other.to_string(), 0, f64::NAN),
            };
            Outcome {
                status: "unstable",
                reason,
                step,
                time,
                penetration,
                density_dev,
            }
        }
    }
}

/// Runs the matrix (two runs at a time, one thread each) and writes
/// `stress.csv`, one stable-region plot per method and `report.md`.
pub fn run(out: &Path, quick: bool) -> Result<(), String> {
    let cases = plan(quick)?;
    std::fs::create_dir_all(out).map_err(|e| format!("{}: {e}", out.display()))?;
    let cores = std::thread::available_parallelism().map_or(2, |n| n.get());
    let results: Vec<Outcome> = crate::jobs::map(&cases, cores, 1, |k, c| {
        let dir: PathBuf = out.join("runs").join(format!("{k:03}"));
        let r = sph_run::run(
            &c.scene,
            &RunOptions {
                out: dir.clone(),
                progress: false,
                ..Default::default()
            },
        );
        let o = classify(r, &dir);
        say!(
            "[{}/{}] {:<10} {:<28} dt×{:<4} force×{:<5} contact {:<5} N={:<5} {:<8} {}",
            k + 1,
            cases.len(),
            c.group,
            c.method,
            c.dt_factor,
            c.force_factor,
            c.contact_ratio,
            c.particles,
            o.status,
            o.reason
        );
        o
    });
    let mut csv = String::from(
        "group,method,dt_factor,force_factor,contact_ratio,particles,status,reason,step,time,max_penetration_dx,max_density_deviation\n",
    );
    for (c, o) in cases.iter().zip(&results) {
        let _ = writeln!(
            csv,
            "{},{},{},{},{},{},{},{},{},{:e},{:e},{:e}",
            c.group,
            c.method,
            c.dt_factor,
            c.force_factor,
            c.contact_ratio,
            c.particles,
            o.status,
            o.reason.replace(',', ";"),
            o.step,
            o.time,
            o.penetration,
            o.density_dev
        );
    }
    sph_run::output::write_atomic(&out.join("stress.csv"), csv.as_bytes())
        .map_err(|e| e.to_string())?;
    report(&cases, &results, out)
}

fn region_svg(method: &str, pts: &[(f64, f64, bool)]) -> Result<String, String> {
    let mut s = String::new();
    {
        let root = SVGBackend::with_string(&mut s, (620, 460)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| e.to_string())?;
        let mut chart = ChartBuilder::on(&root)
            .caption(format!("Stable region: {method}"), ("sans-serif", 18))
            .margin(12)
            .x_label_area_size(44)
            .y_label_area_size(60)
            .build_cartesian_2d((0.35f64..11.0).log_scale(), (0.5f64..2000.0).log_scale())
            .map_err(|e| e.to_string())?;
        chart
            .configure_mesh()
            .x_desc("time step / the rule's step")
            .y_desc("body force / the tube's")
            .draw()
            .map_err(|e| e.to_string())?;
        chart
            .draw_series(std::iter::once(PathElement::new(
                vec![(1.0, 0.5), (1.0, 2000.0)],
                BLACK.stroke_width(1),
            )))
            .map_err(|e| e.to_string())?
            .label("the rule's step")
            .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLACK));
        chart
            .draw_series(
                pts.iter()
                    .filter(|p| p.2)
                    .map(|p| Circle::new((p.0, p.1), 6, GREEN.filled())),
            )
            .map_err(|e| e.to_string())?
            .label("stable")
            .legend(|(x, y)| Circle::new((x + 10, y), 5, GREEN.filled()));
        chart
            .draw_series(
                pts.iter()
                    .filter(|p| !p.2)
                    .map(|p| Cross::new((p.0, p.1), 6, RED.stroke_width(2))),
            )
            .map_err(|e| e.to_string())?
            .label("stopped by the watchdog")
            .legend(|(x, y)| Cross::new((x + 10, y), 5, RED.stroke_width(2)));
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .position(SeriesLabelPosition::UpperRight)
            .draw()
            .map_err(|e| e.to_string())?;
        root.present().map_err(|e| e.to_string())?;
    }
    Ok(s)
}

fn report(cases: &[Case], results: &[Outcome], out: &Path) -> Result<(), String> {
    let mut md = String::new();
    step_against_force(cases, results, out, &mut md)?;
    verlet_against_heun(cases, results, &mut md);
    wall_models(cases, results, &mut md);
    walls_section(cases, results, &mut md);
    sph_run::output::write_atomic(&out.join("report.md"), md.as_bytes())
        .map_err(|e| e.to_string())?;
    say!("wrote {}", out.join("report.md").display());
    Ok(())
}

/// The time step against the body force: each method's stable region.
fn step_against_force(
    cases: &[Case],
    results: &[Outcome],
    out: &Path,
    md: &mut String,
) -> Result<(), String> {
    md.push_str(
        "# Stress report\n\nEach run is classified stable (it reached its end time) or unstable (the watchdog stopped it; the reason is the broken bound). `stress.csv` has every run.\n\n## Time step against body force\n\nThe rule's step is `min(0.25 h/(c+|v|), 0.125 h²/ν, 0.25 sqrt(h/|a|), 0.1 π sqrt(m/k_s))`; factor 1 is what it predicts to be safe. Each cell gives, for one method and force, the largest step factor up to which every run was stable and the first factor that failed (with the reason); \"fails at every step\" means even half the rule's step failed, so the limit is not the step's but the model's (the reason says which bound).\n\n| method | force ×1 | ×10 | ×100 | ×1000 |\n|---|---|---|---|---|\n",
    );
    let mut methods: Vec<String> = cases
        .iter()
        .filter(|c| c.group == "step_force")
        .map(|c| c.method.clone())
        .collect();
    methods.dedup();
    let mut step_limits: Vec<f64> = Vec::new();
    let mut model_limited = 0;
    let mut cells = 0;
    for m in &methods {
        let runs: Vec<(&Case, &Outcome)> = cases
            .iter()
            .zip(results)
            .filter(|(c, _)| c.group == "step_force" && &c.method == m)
            .collect();
        let pts: Vec<(f64, f64, bool)> = runs
            .iter()
            .map(|(c, o)| (c.dt_factor, c.force_factor, o.status == "stable"))
            .collect();
        let file = format!("region_{}.svg", m.replace('+', "_"));
        let svg = region_svg(m, &pts)?;
        sph_run::output::write_atomic(&out.join(&file), svg.as_bytes())
            .map_err(|e| e.to_string())?;
        let mut row = format!("| {m} |");
        for g in [1.0, 10.0, 100.0, 1000.0] {
            let mut fs: Vec<&(&Case, &Outcome)> =
                runs.iter().filter(|(c, _)| c.force_factor == g).collect();
            if fs.is_empty() {
                row.push_str(" – |");
                continue;
            }
            cells += 1;
            fs.sort_by(|a, b| a.0.dt_factor.total_cmp(&b.0.dt_factor));
            let last_ok = fs
                .iter()
                .take_while(|r| r.1.status == "stable")
                .last()
                .map(|r| r.0.dt_factor);
            let first_bad = fs.iter().find(|r| r.1.status != "stable");
            match (last_ok, first_bad) {
                (Some(f), None) => {
                    let _ = write!(row, " stable to ×{f} (all tested) |");
                }
                (Some(f), Some(b)) => {
                    step_limits.push(f);
                    let _ = write!(
                        row,
                        " stable to ×{f}; ×{} fails: {} |",
                        b.0.dt_factor, b.1.reason
                    );
                }
                (None, Some(b)) => {
                    model_limited += 1;
                    let _ = write!(
                        row,
                        " fails at every step: {} (step {}) |",
                        b.1.reason, b.1.step
                    );
                }
                (None, None) => row.push_str(" – |"),
            }
        }
        md.push_str(&row);
        md.push('\n');
    }
    md.push('\n');
    for m in &methods {
        let _ = writeln!(md, "![](region_{}.svg)\n", m.replace('+', "_"));
    }
    let (lo, hi) = step_limits
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |a, f| {
            (a.0.min(*f), a.1.max(*f))
        });
    if !step_limits.is_empty() {
        let _ = writeln!(
            md,
            "Where the step was the limit, the largest stable factor lay between ×{lo} and ×{hi} of the rule's step{}.",
            if lo >= 1.0 {
                ": the rule is conservative by that margin, and no run at or below the rule's step failed for a step reason"
            } else {
                ": **some runs failed at or below the rule's step**"
            }
        );
    }
    // Why the model-limited cells fail, from the data.
    let mut why: Vec<String> = Vec::new();
    for (c, o) in cases
        .iter()
        .zip(results)
        .filter(|(c, _)| c.group == "step_force" && c.dt_factor == 0.5)
    {
        if o.status != "stable" {
            let density = c.method.split('+').nth(1).unwrap_or("");
            why.push(format!("{density} density: {}", o.reason));
        }
    }
    why.sort();
    why.dedup();
    let _ = writeln!(
        md,
        " {model_limited} of {cells} method-and-force cells fail at every step; there the broken bound belongs to the model, not to the step ({}). Summation density loses a large part of its value in the rows next to a wall without wall particles (the truncated kernel sum), which the density bound catches at once; a driving force strong enough that the steady flow would outrun the sound speed is caught by the speed bound however small the step.\n",
        why.join("; ")
    );
    Ok(())
}

/// Verlet against Heun on the same scenes, continuity density.
fn verlet_against_heun(cases: &[Case], results: &[Outcome], md: &mut String) {
    // Verlet against Heun: the same scenes, continuity density.
    let _ = writeln!(
        md,
        "## Integrators: Verlet and Heun\n\nContinuity density under `integrator: verlet` (two pair passes per step) and `heun` (one pass, rates at the predicted state); largest density deviation of the same runs (body force ×1; the dam break at 800 particles).\n\n| scene, method | step factor | verlet | heun | heun / verlet |\n|---|---|---|---|---|"
    );
    let mut ratios_at: Vec<(f64, f64)> = Vec::new();
    for (c, o) in cases.iter().zip(results).filter(|(c, _)| {
        (c.group == "step_force" || c.group == "walls" || c.group == "dam_break")
            && c.force_factor == 1.0
            && c.method.ends_with("+continuity")
    }) {
        let twin = format!("{}_heun", c.method);
        let Some((_, h)) = cases.iter().zip(results).find(|(d, _)| {
            d.group == c.group
                && d.method == twin
                && d.dt_factor == c.dt_factor
                && d.force_factor == c.force_factor
        }) else {
            continue;
        };
        let cell = |o: &Outcome| {
            if o.status == "stable" {
                format!("{:.2e}", o.density_dev)
            } else {
                format!("{} ({})", o.status, o.reason)
            }
        };
        let ratio = if o.status == "stable" && h.status == "stable" {
            let r = h.density_dev / o.density_dev;
            ratios_at.push((c.dt_factor, r));
            format!("{r:.2}")
        } else {
            "–".into()
        };
        let _ = writeln!(
            md,
            "| {} {} | {} | {} | {} | {} |",
            c.group,
            c.method.trim_end_matches("+continuity"),
            c.dt_factor,
            cell(o),
            cell(h),
            ratio
        );
    }
    let span = |f: f64| {
        ratios_at
            .iter()
            .filter(|(d, _)| *d == f)
            .fold((f64::INFINITY, f64::NEG_INFINITY), |a, (_, r)| {
                (a.0.min(*r), a.1.max(*r))
            })
    };
    for f in [1.0, 2.0] {
        let (lo, hi) = span(f);
        if lo.is_finite() {
            let _ = writeln!(
                md,
                "\nAt ×{f} the rule's step, Heun's density deviation is {lo:.2}–{hi:.2} times Verlet's where both are stable."
            );
        }
    }
    md.push('\n');
}

/// The wall models under the same stress.
fn wall_models(cases: &[Case], results: &[Outcome], md: &mut String) {
    // Wall models.
    let _ = writeln!(
        md,
        "## Wall models and density\n\nThe tube at 300 particles under each wall model (models 2 and 3 without background pressure), with summation and continuity density (continuity under both integrators), at the rule's step and at 2× and 4× it, body force ×1 and ×10.\n\n| wall model + density | step factor | force × | status | reason | max density deviation |\n|---|---|---|---|---|---|"
    );
    for (c, o) in cases
        .iter()
        .zip(results)
        .filter(|(c, _)| c.group == "walls")
    {
        let _ = writeln!(
            md,
            "| {} | {} | {} | {} | {} | {:.2e} |",
            c.method, c.dt_factor, c.force_factor, o.status, o.reason, o.density_dev
        );
    }
    let summation_ok: Vec<&str> = crate::models::every_wall_model()
        .into_iter()
        .filter(|w| {
            cases.iter().zip(results).any(|(c, o)| {
                c.group == "walls"
                    && c.method == format!("{w}+summation")
                    && c.dt_factor == 1.0
                    && o.status == "stable"
            })
        })
        .collect();
    let _ = writeln!(
        md,
        "\nSummation density at the rule's step is stable under: {}. Model 1 leaves the rows beside a wall short of their kernel support; models 2 and 3 fill it.\n",
        if summation_ok.is_empty() {
            "no wall model".to_string()
        } else {
            summation_ok.join(", ")
        }
    );
}

/// The walls: leaks and the contact's stiffness.
fn walls_section(cases: &[Case], results: &[Outcome], md: &mut String) {
    // Walls.
    let _ = writeln!(
        md,
        "## Leak-proof walls\n\nA strong body force pushes the liquid into the lower wall; the contact frequency is `ω = ratio · c/h` (the scenes use ratio 1).\n\n| contact ratio | force × | status | reason | deepest penetration (spacings) |\n|---|---|---|---|---|"
    );
    for (c, o) in cases
        .iter()
        .zip(results)
        .filter(|(c, _)| c.group == "contact")
    {
        let _ = writeln!(
            md,
            "| {} | {} | {} | {} | {:.3} |",
            c.contact_ratio, c.force_factor, o.status, o.reason, o.penetration
        );
    }
    let stable_pen = cases
        .iter()
        .zip(results)
        .filter(|(c, o)| o.status == "stable" && c.dt_factor <= 1.0)
        .map(|(_, o)| o.penetration)
        .filter(|p| p.is_finite())
        .fold(0.0f64, f64::max);
    let leaks_unflagged = cases
        .iter()
        .zip(results)
        .filter(|(_, o)| o.status == "stable" && o.penetration > 0.5)
        .count();
    let _ = writeln!(
        md,
        "\nOver every stable run at or below the rule's step, the deepest penetration was {stable_pen:.3} spacings (the bound is 0.5); stable runs with a penetration beyond half a spacing: {leaks_unflagged}. Contacts too soft for their load are stopped by the watchdog with the reason `wall penetration / dx` instead of losing particles.\n"
    );
    let _ = writeln!(
        md,
        "## Particle counts and the dam break\n\n| group | particles | step factor | status | reason | max density deviation |\n|---|---|---|---|---|---|"
    );
    for (c, o) in cases
        .iter()
        .zip(results)
        .filter(|(c, _)| c.group == "particles" || c.group == "dam_break")
    {
        let _ = writeln!(
            md,
            "| {} | {} | {} | {} | {} | {:.3e} |",
            c.group, c.particles, c.dt_factor, o.status, o.reason, o.density_dev
        );
    }
}
