//! The calibration's outputs: `calibration.json`, `fits.csv`, the figures
//! and `report.md`.

use super::*;
use crate::plot::{Series, chart};
use std::fmt::Write as _;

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
    let table = table(cfg, c)?;
    write(
        &cfg.out.join(sph_run::calibration::FILE),
        &serde_json::to_string_pretty(&table).map_err(|e| e.to_string())?,
    )?;
    fits_csv(cfg, c)?;
    profiles_figure(cfg, c)?;
    cost_figure(cfg, c)?;
    let law_text = alpha_law(cfg, c)?;
    let mut md = String::new();
    report_table(cfg, c, &table, &mut md);
    cheapest(cfg, c, &mut md);
    slip_limits(cfg, c, &mut md);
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
        cfg.out.display()
    );
    write(&cfg.out.join("report.md"), &md)
}

/// Millimetres across for the figures: `(y, u)` with `y` in mm.
fn mm(s: &[(f64, f64)]) -> Vec<(f64, f64)> {
    s.iter().map(|p| (p.0 * 1e3, p.1)).collect()
}

/// `fits.csv`: every run of every fit.
fn fits_csv(cfg: &CalibrateConfig, c: &Calibrated) -> Result<(), String> {
    let out = &cfg.out;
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

    Ok(())
}

/// Figure 5 redrawn: the reference profile, the calibrated ones and the
/// rule's.
fn profiles_figure(cfg: &CalibrateConfig, c: &Calibrated) -> Result<(), String> {
    let (out, r) = (&cfg.out, &c.reference);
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

    Ok(())
}

/// The cost of equivalence: mismatch against wall time.
fn cost_figure(cfg: &CalibrateConfig, c: &Calibrated) -> Result<(), String> {
    let (out, m, r) = (&cfg.out, cfg.matching, &c.reference);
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

    Ok(())
}

/// The fitted α(h) law beside the rule's (its figure, and its line of
/// the report).
fn alpha_law(cfg: &CalibrateConfig, c: &Calibrated) -> Result<String, String> {
    let (out, m) = (&cfg.out, cfg.matching);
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

    Ok(law_text)
}

/// The report's title, reference and table of the fits.
fn report_table(cfg: &CalibrateConfig, c: &Calibrated, table: &Calibration, md: &mut String) {
    let (m, r) = (cfg.matching, &c.reference);
    // The text, from the numbers.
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
}

/// The cheapest count within the tolerance.
fn cheapest(cfg: &CalibrateConfig, c: &Calibrated, md: &mut String) {
    let (m, r) = (cfg.matching, &c.reference);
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
}

/// What limits the match where it stays above the tolerance.
fn slip_limits(cfg: &CalibrateConfig, c: &Calibrated, md: &mut String) {
    let (m, r) = (cfg.matching, &c.reference);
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
}
