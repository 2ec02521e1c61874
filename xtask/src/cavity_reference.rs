//! A converged reference for the lid-driven cavity's centrelines at any
//! steady Reynolds number, independent of Ghia, Ghia & Shin's (1982)
//! tables: the solver of `sph_run::cavity::solver` on grids of
//! `128 · 2^k` cells, the centrelines of each grid at Ghia's points, the
//! Richardson extrapolation, the observed order, Ghia's table against it
//! where they tabulated the number, and runs' `cavity.csv` against both.
//!
//! The extrapolated values are what [`sph_core::analytic::CavityConverged`]
//! stores at Ghia's five numbers; at any other, a run solves the same
//! three grids itself and caches the result
//! (`sph_run::cavity::reference`).

use crate::{say, say_err};
use sph_core::analytic::{GhiaRe, MAX_STEADY_RE, U_POINTS, V_POINTS};
use sph_run::cavity::solver::{self, Grid};
use std::path::Path;

/// RMS of `a − b` over both columns' points (units of `U`).
fn rms(a: &[f64], b: &[f64]) -> f64 {
    (a.iter().zip(b).map(|(x, y)| (x - y).powi(2)).sum::<f64>() / a.len() as f64).sqrt()
}

/// A run's `cavity.csv`: the averaged SPH velocities at Ghia's `u` and `v`
/// points, in the tables' order.
fn read_run(path: &Path) -> Result<(Vec<f64>, Vec<f64>), String> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| format!("{}: cannot read: {e}", path.display()))?;
    let (mut u, mut v) = (Vec::new(), Vec::new());
    for (k, line) in text.lines().enumerate().skip(1) {
        let f: Vec<&str> = line.split(',').collect();
        if f.len() < 5 || f[2].is_empty() || f[4].is_empty() {
            continue;
        }
        let sph: f64 = f[2].parse().map_err(|_| {
            format!(
                "{}: line {}: column sph is not a number",
                path.display(),
                k + 1
            )
        })?;
        match f[0] {
            "u" => u.push(sph),
            "v" => v.push(sph),
            _ => {}
        }
    }
    Ok((u, v))
}

/// Solves on `128 · 2^k` cells for `k < levels`, prints the table of the
/// centrelines (each grid, the extrapolation, Ghia's where tabulated), the
/// observed order, the RMS of Ghia's values and of each grid against the
/// extrapolation, the values to store, and, for each run folder in `runs`,
/// its RMS against the extrapolation (and Ghia).
pub fn run(re: f64, levels: usize, runs: &[std::path::PathBuf]) -> Result<(), String> {
    if levels < 3 {
        return Err("--levels: at least 3 grids are needed for an observed order".into());
    }
    if !(re > 0.0 && re <= MAX_STEADY_RE) {
        return Err(format!(
            "--re: the steady cavity is solved for 0 < Re <= {MAX_STEADY_RE}, not {re}"
        ));
    }
    let ghia = GhiaRe::of(re)
        .filter(|g| g.number() == re)
        .map(GhiaRe::tables);
    let ghia_values: Option<Vec<f64>> =
        ghia.map(|(tu, tv)| tu[1..16].iter().chain(&tv[1..16]).map(|p| p.1).collect());
    let mut grids: Vec<Grid> = Vec::new();
    for k in 0..levels {
        let n = 128 << k;
        let t = std::time::Instant::now();
        let g = solver::solve(n, re, grids.last())?;
        say_err!(
            "grid {n} x {n}: {} Newton steps, {:.1} s",
            g.iterations,
            t.elapsed().as_secs_f64()
        );
        grids.push(g);
    }
    let rows: Vec<Vec<f64>> = grids.iter().map(solver::values).collect();
    let k = rows.len();
    let exact = solver::extrapolate(&rows[k - 2], &rows[k - 1]);
    let orders = solver::observed_orders(&rows);
    let ns: Vec<String> = grids.iter().map(|g| format!("n={}", g.n)).collect();
    say!(
        "| line | s | {} | extrapolated | Ghia | order |",
        ns.join(" | ")
    );
    say!("|---|---|{}---|---|---|", "---|".repeat(ns.len()));
    let points = U_POINTS
        .iter()
        .map(|s| ("u", s))
        .chain(V_POINTS.iter().map(|s| ("v", s)));
    for (p, (name, s)) in points.enumerate() {
        let vals: Vec<String> = rows.iter().map(|r| format!("{:.5}", r[p])).collect();
        let g = ghia_values
            .as_ref()
            .map_or("-".to_string(), |g| format!("{:.5}", g[p]));
        say!(
            "| {name} | {s:.4} | {} | {:.5} | {g} | {:.2} |",
            vals.join(" | "),
            exact[p],
            orders[p]
        );
    }
    say!();
    for (e, name) in ["u_min", "v_max", "v_min"].iter().enumerate() {
        let vals: Vec<String> = rows.iter().map(|r| format!("{:.5}", r[30 + e])).collect();
        say!(
            "{name}: {} -> extrapolated {:.5}",
            vals.join(", "),
            exact[30 + e]
        );
    }
    let six = |v: &[f64]| {
        v.iter()
            .map(|x| format!("{x:.6}"))
            .collect::<Vec<_>>()
            .join(", ")
    };
    say!(
        "\nas sph_core::analytic::CavityConverged:\n    u: [{}],\n    v: [{}],\n    extrema: [{}],",
        six(&exact[..15]),
        six(&exact[15..30]),
        six(&exact[30..])
    );
    let mut sorted = orders[..30].to_vec();
    sorted.sort_by(f64::total_cmp);
    say!(
        "\nobserved order between the three finest grids: median {:.2} (range {:.2}-{:.2})",
        sorted[15],
        sorted[0],
        sorted[29]
    );
    if let Some(g) = &ghia_values {
        say!(
            "Ghia against the extrapolation: RMS {:.3}% of U",
            100.0 * rms(g, &exact[..30])
        );
        let worst = (0..30)
            .max_by(|&a, &b| (g[a] - exact[a]).abs().total_cmp(&(g[b] - exact[b]).abs()))
            .unwrap_or(0);
        let (line, s) = if worst < 15 {
            ("u", U_POINTS[worst])
        } else {
            ("v", V_POINTS[worst - 15])
        };
        let without: Vec<usize> = (0..30).filter(|&p| p != worst).collect();
        let pick = |v: &[f64]| without.iter().map(|&p| v[p]).collect::<Vec<f64>>();
        say!(
            "Ghia's farthest point: {line} at {s:.4}, {:.5} against {:.5} ({:+.3} U); RMS without it {:.3}%",
            g[worst],
            exact[worst],
            g[worst] - exact[worst],
            100.0 * rms(&pick(g), &pick(&exact))
        );
    }
    for (g, r) in grids.iter().zip(&rows) {
        let against_ghia = ghia_values.as_ref().map_or(String::new(), |gv| {
            format!(", against Ghia {:.3}%", 100.0 * rms(&r[..30], gv))
        });
        say!(
            "grid {} against the extrapolation: RMS {:.4}%{against_ghia}",
            g.n,
            100.0 * rms(&r[..30], &exact[..30])
        );
    }
    for dir in runs {
        let (u, v) = read_run(&dir.join("cavity.csv"))?;
        if u.len() != 15 || v.len() != 15 {
            return Err(format!(
                "{}: {} u and {} v points where the tables have 15 and 15",
                dir.join("cavity.csv").display(),
                u.len(),
                v.len(),
            ));
        }
        let sph: Vec<f64> = u.iter().chain(&v).copied().collect();
        let against_ghia = ghia_values.as_ref().map_or(String::new(), |gv| {
            format!(", against Ghia {:.3}%", 100.0 * rms(&sph, gv))
        });
        say!(
            "{}: RMS against the extrapolation {:.3}%{against_ghia}",
            dir.display(),
            100.0 * rms(&sph, &exact[..30])
        );
    }
    Ok(())
}
