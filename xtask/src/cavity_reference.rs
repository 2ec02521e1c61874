//! A converged reference for the lid-driven cavity's centrelines, independent
//! of Ghia, Ghia & Shin's (1982) tables: the steady stream-function /
//! vorticity equations on uniform grids, second-order central differences,
//! extrapolated to zero spacing (Richardson).
//!
//! In units of the side `L` and the lid speed `U`, with `u = ∂ψ/∂y`,
//! `v = −∂ψ/∂x` and `ω = ∂v/∂x − ∂u/∂y`:
//!
//! - `∇²ψ = −ω`, `ψ = 0` on the four walls;
//! - `(1/Re) ∇²ω = u ∂ω/∂x + v ∂ω/∂y`, the wall vorticity from Thom's
//!   formula, `ω_w = −2 ψ_1 / h² − 2 U_w / h` (`ψ_1` the value one node
//!   inside, `U_w = U` on the lid and 0 on the other walls).
//!
//! The grids have `n = 128 · 2^k` cells a side, so that Ghia's points
//! (`y = k/128`, printed to four digits) are nodes of every grid and no
//! interpolation enters. Each grid is solved by Newton's method on the
//! coupled equations (faer's sparse LU), from the coarser grid's solution
//! interpolated, until every residual is below [`TOLERANCE`]. The observed
//! order between the three finest grids is printed per point, and the
//! extrapolation `f_h + (f_h − f_2h) / (2^p − 1)` uses `p = 2`.
//!
//! The extrapolated values are stored as
//! [`sph_core::analytic::CavityConverged`], which every cavity run is
//! compared with besides Ghia's tables.

use crate::{say, say_err};
use faer::Mat;
use faer::prelude::Solve;
use faer::sparse::{SparseColMat, Triplet};
use sph_core::analytic::{GhiaRe, GhiaTable};
use std::path::Path;

/// The largest residual of either discrete equation (scaled by `h²`) at
/// which a grid's solution is taken as converged.
pub const TOLERANCE: f64 = 1e-12;

/// The highest Reynolds number solved from rest; above it the solution is
/// continued from half the Reynolds number.
const CONTINUATION: f64 = 100.0;

/// Newton steps allowed per grid.
const MAX_NEWTON: usize = 30;

/// One grid's steady solution: `ψ` and `ω` at the `(n + 1)²` nodes, row by
/// row from `y = 0`.
pub struct Grid {
    /// Cells a side.
    pub n: usize,
    /// Stream function.
    pub psi: Vec<f64>,
    /// Vorticity.
    pub omega: Vec<f64>,
    /// Outer iterations taken.
    pub iterations: usize,
}

impl Grid {
    fn at(&self, i: usize, j: usize) -> usize {
        j * (self.n + 1) + i
    }

    /// `u = ∂ψ/∂y` on the vertical centreline at the node nearest `y`.
    pub fn u_centre(&self, y: f64) -> f64 {
        let n = self.n;
        let j = (y * n as f64).round() as usize;
        if j == 0 {
            return 0.0;
        }
        if j == n {
            return 1.0;
        }
        let i = n / 2;
        (self.psi[self.at(i, j + 1)] - self.psi[self.at(i, j - 1)]) * n as f64 / 2.0
    }

    /// `v = −∂ψ/∂x` on the horizontal centreline at the node nearest `x`.
    pub fn v_centre(&self, x: f64) -> f64 {
        let n = self.n;
        let i = (x * n as f64).round() as usize;
        if i == 0 || i == n {
            return 0.0;
        }
        let j = n / 2;
        -(self.psi[self.at(i + 1, j)] - self.psi[self.at(i - 1, j)]) * n as f64 / 2.0
    }

    /// The primary vortex's extrema on this grid: the least `u` along
    /// `x = 1/2`, the largest and least `v` along `y = 1/2`, each from the
    /// parabola through the extreme node and its two neighbours.
    pub fn extrema(&self) -> [f64; 3] {
        let n = self.n;
        let h = 1.0 / n as f64;
        let u: Vec<f64> = (1..n).map(|j| self.u_centre(j as f64 * h)).collect();
        let v: Vec<f64> = (1..n).map(|i| self.v_centre(i as f64 * h)).collect();
        [extremum(&u, -1.0), extremum(&v, 1.0), extremum(&v, -1.0)]
    }

    /// The solution on the grid of twice the cells, bilinearly
    /// interpolated (a start for its iteration).
    fn refined(&self) -> (Vec<f64>, Vec<f64>) {
        let m = 2 * self.n;
        let mut psi = vec![0.0; (m + 1) * (m + 1)];
        let mut omega = psi.clone();
        for j in 0..=m {
            for i in 0..=m {
                let (i0, j0) = (i / 2, j / 2);
                let (i1, j1) = (i.div_ceil(2), j.div_ceil(2));
                let avg = |f: &[f64]| {
                    0.25 * (f[self.at(i0, j0)]
                        + f[self.at(i1, j0)]
                        + f[self.at(i0, j1)]
                        + f[self.at(i1, j1)])
                };
                psi[j * (m + 1) + i] = avg(&self.psi);
                omega[j * (m + 1) + i] = avg(&self.omega);
            }
        }
        (psi, omega)
    }
}

/// The largest (`sign = 1`) or least (`sign = −1`) value of equally spaced
/// samples, refined by the parabola through the extreme sample and its
/// neighbours.
fn extremum(f: &[f64], sign: f64) -> f64 {
    let k = (1..f.len() - 1)
        .max_by(|&a, &b| (sign * f[a]).total_cmp(&(sign * f[b])))
        .expect("a line of at least three samples");
    let (a, b, c) = (f[k - 1], f[k], f[k + 1]);
    let curvature = a - 2.0 * b + c;
    if curvature == 0.0 {
        b
    } else {
        b - (c - a).powi(2) / (8.0 * curvature)
    }
}

/// The residual of the discrete equations at `x` (`ψ`, `ω` interleaved per
/// node), each scaled by `h²`, and, if `jacobian` is given, the Jacobian's
/// entries pushed to it.
fn residual(
    n: usize,
    re: f64,
    x: &[f64],
    f: &mut [f64],
    mut jacobian: Option<&mut Vec<Triplet<usize, usize, f64>>>,
) {
    let w = n + 1;
    let h = 1.0 / n as f64;
    let c = re / 4.0;
    let node = |i: usize, j: usize| j * w + i;
    let psi = |k: usize| 2 * k;
    let om = |k: usize| 2 * k + 1;
    let mut put = |r: usize, col: usize, v: f64| {
        if let Some(t) = jacobian.as_deref_mut() {
            t.push(Triplet::new(r, col, v));
        }
    };
    for j in 0..=n {
        for i in 0..=n {
            let k = node(i, j);
            let edge_i = i == 0 || i == n;
            let edge_j = j == 0 || j == n;
            if edge_i || edge_j {
                // ψ = 0 on the walls.
                f[psi(k)] = x[psi(k)];
                put(psi(k), psi(k), 1.0);
                if edge_i && edge_j {
                    // A corner's vorticity enters no stencil.
                    f[om(k)] = x[om(k)];
                    put(om(k), om(k), 1.0);
                    continue;
                }
                // Thom: h² ω_w + 2 ψ_1 + 2 U_w h = 0.
                let (inner, speed) = if j == n {
                    (node(i, n - 1), 1.0)
                } else if j == 0 {
                    (node(i, 1), 0.0)
                } else if i == 0 {
                    (node(1, j), 0.0)
                } else {
                    (node(n - 1, j), 0.0)
                };
                f[om(k)] = h * h * x[om(k)] + 2.0 * x[psi(inner)] + 2.0 * speed * h;
                put(om(k), om(k), h * h);
                put(om(k), psi(inner), 2.0);
                continue;
            }
            let (e, wst, no, so) = (k + 1, k - 1, k + w, k - w);
            // ∇²ψ + ω = 0.
            f[psi(k)] = x[psi(e)] + x[psi(wst)] + x[psi(no)] + x[psi(so)] - 4.0 * x[psi(k)]
                + h * h * x[om(k)];
            for q in [e, wst, no, so] {
                put(psi(k), psi(q), 1.0);
            }
            put(psi(k), psi(k), -4.0);
            put(psi(k), om(k), h * h);
            // ∇²ω − Re (u ∂ω/∂x + v ∂ω/∂y) = 0.
            let dpy = x[psi(no)] - x[psi(so)];
            let dpx = x[psi(e)] - x[psi(wst)];
            let dox = x[om(e)] - x[om(wst)];
            let doy = x[om(no)] - x[om(so)];
            f[om(k)] = x[om(e)] + x[om(wst)] + x[om(no)] + x[om(so)]
                - 4.0 * x[om(k)]
                - c * (dpy * dox - dpx * doy);
            put(om(k), om(e), 1.0 - c * dpy);
            put(om(k), om(wst), 1.0 + c * dpy);
            put(om(k), om(no), 1.0 + c * dpx);
            put(om(k), om(so), 1.0 - c * dpx);
            put(om(k), om(k), -4.0);
            put(om(k), psi(no), -c * dox);
            put(om(k), psi(so), c * dox);
            put(om(k), psi(e), c * doy);
            put(om(k), psi(wst), -c * doy);
        }
    }
}

/// Solves the steady cavity at `re` on a grid of `n` cells a side by
/// Newton's method on the coupled equations (faer's sparse LU for each
/// step), from `start` (a grid of half the cells, or of as many) or from
/// rest (whose first step is the Stokes flow), through lower Reynolds
/// numbers above 100 (from the solution at half the number, or at 100).
pub fn solve(n: usize, re: f64, start: Option<&Grid>) -> Result<Grid, String> {
    let w = n + 1;
    let (psi0, omega0) = match start {
        Some(g) if g.n * 2 == n => g.refined(),
        Some(g) if g.n == n => (g.psi.clone(), g.omega.clone()),
        _ if re > CONTINUATION => {
            // Newton from rest does not reach a Reynolds number this high:
            // continue from the solution at a lower one.
            let lower = solve(n, (re / 2.0).max(CONTINUATION), None)?;
            (lower.psi, lower.omega)
        }
        _ => (vec![0.0; w * w], vec![0.0; w * w]),
    };
    let mut x: Vec<f64> = psi0
        .iter()
        .zip(&omega0)
        .flat_map(|(&p, &o)| [p, o])
        .collect();
    let m = x.len();
    let mut f = vec![0.0; m];
    let mut triplets = Vec::new();
    let mut iterations = 0;
    loop {
        triplets.clear();
        residual(n, re, &x, &mut f, Some(&mut triplets));
        let norm = f.iter().fold(0.0_f64, |a, r| a.max(r.abs()));
        if !norm.is_finite() {
            return Err(format!("the Newton iteration diverged on {n} cells"));
        }
        if norm < TOLERANCE {
            break;
        }
        if iterations == MAX_NEWTON {
            return Err(format!(
                "no convergence on {n} cells in {MAX_NEWTON} Newton steps (residual {norm:.1e})"
            ));
        }
        iterations += 1;
        let a = SparseColMat::<usize, f64>::try_new_from_triplets(m, m, &triplets)
            .map_err(|e| format!("the Jacobian on {n} cells: {e:?}"))?;
        let lu = a
            .sp_lu()
            .map_err(|e| format!("the LU factorisation on {n} cells: {e:?}"))?;
        let mut rhs = Mat::<f64>::from_fn(m, 1, |r, _| -f[r]);
        lu.solve_in_place(rhs.as_mut());
        for r in 0..m {
            x[r] += rhs[(r, 0)];
        }
    }
    Ok(Grid {
        n,
        psi: x.iter().step_by(2).copied().collect(),
        omega: x.iter().skip(1).step_by(2).copied().collect(),
        iterations,
    })
}

/// The centreline values of a sequence of grids at a table's interior
/// points, and their extrapolation.
pub struct Column {
    /// `(position, Ghia's value)` of each interior point.
    pub points: Vec<(f64, f64)>,
    /// The value on each grid, coarse to fine, per point.
    pub grids: Vec<Vec<f64>>,
    /// `f_h + (f_h − f_2h) / 3` from the two finest grids.
    pub extrapolated: Vec<f64>,
}

fn column(table: &GhiaTable, grids: &[Grid], value: impl Fn(&Grid, f64) -> f64) -> Column {
    let points: Vec<(f64, f64)> = table
        .iter()
        .copied()
        .filter(|&(s, _)| s > 0.0 && s < 1.0)
        .collect();
    let vals: Vec<Vec<f64>> = grids
        .iter()
        .map(|g| points.iter().map(|&(s, _)| value(g, s)).collect())
        .collect();
    let k = vals.len();
    let extrapolated = (0..points.len())
        .map(|p| vals[k - 1][p] + (vals[k - 1][p] - vals[k - 2][p]) / 3.0)
        .collect();
    Column {
        points,
        grids: vals,
        extrapolated,
    }
}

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
        if f.len() < 4 || f[2].is_empty() || f[3].is_empty() {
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
/// centrelines (each grid, the extrapolation, Ghia's), the observed order,
/// the RMS of Ghia's values and of each grid against the extrapolation,
/// and, for each run folder in `runs`, its RMS against Ghia and against the
/// extrapolation.
pub fn run(re: GhiaRe, levels: usize, runs: &[std::path::PathBuf]) -> Result<(), String> {
    if levels < 3 {
        return Err("--levels: at least 3 grids are needed for an observed order".into());
    }
    let (tu, tv) = re.tables();
    let reynolds = re.number();
    let mut grids: Vec<Grid> = Vec::new();
    for k in 0..levels {
        let n = 128 << k;
        let t = std::time::Instant::now();
        let g = solve(n, reynolds, grids.last())?;
        say_err!(
            "grid {n} x {n}: {} iterations, {:.1} s",
            g.iterations,
            t.elapsed().as_secs_f64()
        );
        grids.push(g);
    }
    let cu = column(tu, &grids, Grid::u_centre);
    let cv = column(tv, &grids, Grid::v_centre);
    let ns: Vec<String> = grids.iter().map(|g| format!("n={}", g.n)).collect();
    say!(
        "| line | s | {} | extrapolated | Ghia | order |",
        ns.join(" | ")
    );
    say!("|---|---|{}---|---|---|", "---|".repeat(ns.len()));
    let mut orders = Vec::new();
    for (name, c) in [("u", &cu), ("v", &cv)] {
        for (p, &(s, ghia)) in c.points.iter().enumerate() {
            let k = c.grids.len();
            let d1 = c.grids[k - 2][p] - c.grids[k - 3][p];
            let d2 = c.grids[k - 1][p] - c.grids[k - 2][p];
            let order = (d1 / d2).abs().log2();
            orders.push(order);
            let vals: Vec<String> = c.grids.iter().map(|g| format!("{:.5}", g[p])).collect();
            say!(
                "| {name} | {s:.4} | {} | {:.5} | {ghia:.5} | {order:.2} |",
                vals.join(" | "),
                c.extrapolated[p]
            );
        }
    }
    let all = |c: &Column, f: &dyn Fn(&Column) -> Vec<f64>| f(c);
    let ghia: Vec<f64> = cu
        .points
        .iter()
        .chain(&cv.points)
        .map(|&(_, g)| g)
        .collect();
    let exact: Vec<f64> = [&cu, &cv]
        .iter()
        .flat_map(|c| all(c, &|c| c.extrapolated.clone()))
        .collect();
    let ex: Vec<[f64; 3]> = grids.iter().map(Grid::extrema).collect();
    let k = ex.len();
    let ex_star: Vec<f64> = (0..3)
        .map(|e| ex[k - 1][e] + (ex[k - 1][e] - ex[k - 2][e]) / 3.0)
        .collect();
    say!();
    for (e, name) in ["u_min", "v_max", "v_min"].iter().enumerate() {
        let vals: Vec<String> = ex.iter().map(|x| format!("{:.5}", x[e])).collect();
        say!(
            "{name}: {} -> extrapolated {:.5}",
            vals.join(", "),
            ex_star[e]
        );
    }
    say!(
        "\nas sph_core::analytic::CavityConverged:\n    u: [{}],\n    v: [{}],\n    extrema: [{}],",
        cu.extrapolated
            .iter()
            .map(|x| format!("{x:.6}"))
            .collect::<Vec<_>>()
            .join(", "),
        cv.extrapolated
            .iter()
            .map(|x| format!("{x:.6}"))
            .collect::<Vec<_>>()
            .join(", "),
        ex_star
            .iter()
            .map(|x| format!("{x:.6}"))
            .collect::<Vec<_>>()
            .join(", ")
    );
    orders.sort_by(f64::total_cmp);
    say!(
        "\nobserved order between the three finest grids: median {:.2} (range {:.2}-{:.2})",
        orders[orders.len() / 2],
        orders[0],
        orders[orders.len() - 1]
    );
    say!(
        "Ghia against the extrapolation: RMS {:.3}% of U",
        100.0 * rms(&ghia, &exact)
    );
    for (k, g) in grids.iter().enumerate() {
        let mine: Vec<f64> = cu.grids[k].iter().chain(&cv.grids[k]).copied().collect();
        say!(
            "grid {} against the extrapolation: RMS {:.4}%, against Ghia {:.3}%",
            g.n,
            100.0 * rms(&mine, &exact),
            100.0 * rms(&mine, &ghia)
        );
    }
    for dir in runs {
        let (u, v) = read_run(&dir.join("cavity.csv"))?;
        if u.len() != cu.points.len() || v.len() != cv.points.len() {
            return Err(format!(
                "{}: {} u and {} v points where the table has {} and {}",
                dir.join("cavity.csv").display(),
                u.len(),
                v.len(),
                cu.points.len(),
                cv.points.len()
            ));
        }
        let sph: Vec<f64> = u.iter().chain(&v).copied().collect();
        say!(
            "{}: RMS against Ghia {:.3}%, against the extrapolation {:.3}%",
            dir.display(),
            100.0 * rms(&sph, &ghia),
            100.0 * rms(&sph, &exact)
        );
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use sph_core::analytic::{CONVERGED_RE100, CONVERGED_RE1000};

    /// The two coarser grids extrapolate to the stored solution: their
    /// extrapolation differs from the stored one (of the two finer grids) by
    /// the next order of the error, measured at under 2e-5 of `U`.
    #[test]
    fn the_coarse_grids_extrapolate_to_the_stored_solution_at_re_100() {
        let coarse = solve(128, 100.0, None).unwrap();
        let fine = solve(256, 100.0, Some(&coarse)).unwrap();
        let grids = [coarse, fine];
        let (tu, tv) = GhiaRe::Re100.tables();
        let cu = column(tu, &grids, Grid::u_centre);
        let cv = column(tv, &grids, Grid::v_centre);
        for (mine, stored) in cu
            .extrapolated
            .iter()
            .zip(&CONVERGED_RE100.u)
            .chain(cv.extrapolated.iter().zip(&CONVERGED_RE100.v))
        {
            assert!((mine - stored).abs() < 2e-5, "{mine} against {stored}");
        }
        // The second-order error itself: the 128-cell grid is 0.05% of U
        // RMS from the limit, four times the 256-cell grid's.
        let e: Vec<f64> = (0..2)
            .map(|k| {
                let g: Vec<f64> = cu.grids[k].iter().chain(&cv.grids[k]).copied().collect();
                let r: Vec<f64> = CONVERGED_RE100
                    .u
                    .iter()
                    .chain(&CONVERGED_RE100.v)
                    .copied()
                    .collect();
                rms(&g, &r)
            })
            .collect();
        assert!(
            (e[0] / e[1] - 4.0).abs() < 0.1,
            "error ratio {}",
            e[0] / e[1]
        );
    }

    /// The stored extrema against published high-accuracy solutions: Marchi,
    /// Suero & Araki (2009, 1024² cells with repeated Richardson
    /// extrapolation) at Re = 100, and Botella & Peyret (1998, Chebyshev
    /// collocation with the corner singularity subtracted) at Re = 1000, both
    /// given to seven digits. The stored values are rounded to six.
    #[test]
    fn the_stored_extrema_match_published_converged_solutions() {
        let marchi = [-0.2140424, 0.1795728, -0.2538030];
        let botella = [-0.3885698, 0.3769447, -0.5270771];
        for (stored, published) in CONVERGED_RE100
            .extrema
            .iter()
            .zip(marchi)
            .chain(CONVERGED_RE1000.extrema.iter().zip(botella))
        {
            assert!(
                (stored - published).abs() < 1e-5,
                "{stored} against {published}"
            );
        }
    }

    #[test]
    fn an_extremum_between_samples_is_the_parabola_s() {
        // Samples of 1 − (x − 0.3)² at x = 0, 0.25, 0.5, 0.75.
        let f: Vec<f64> = [0.0, 0.25, 0.5, 0.75]
            .iter()
            .map(|x: &f64| 1.0 - (x - 0.3).powi(2))
            .collect();
        assert!((extremum(&f, 1.0) - 1.0).abs() < 1e-12);
    }
}
