//! The lid-driven cavity's converged reference: the steady
//! stream-function / vorticity equations on uniform grids, second-order
//! central differences, extrapolated to zero spacing (Richardson).
//!
//! In units of the side `L` and the lid speed `U`, with `u = ∂ψ/∂y`,
//! `v = −∂ψ/∂x` and `ω = ∂v/∂x − ∂u/∂y`:
//!
//! - `∇²ψ = −ω`, `ψ = 0` on the four walls;
//! - `(1/Re) ∇²ω = u ∂ω/∂x + v ∂ω/∂y`, the wall vorticity from Thom's
//!   formula, `ω_w = −2 ψ_1 / h² − 2 U_w / h` (`ψ_1` the value one node
//!   inside, `U_w = U` on the lid and 0 on the other walls).
//!
//! The grids have `n = 128 · 2^k` cells a side, so that Ghia et al.'s
//! points (`y = k/128`, printed to four digits) are nodes of every grid and
//! no interpolation enters. Each grid is solved by Newton's method on the
//! coupled equations (faer's sparse LU), from the coarser grid's solution
//! interpolated, until every residual is below [`TOLERANCE`]. The
//! extrapolation `f_h + (f_h − f_2h) / (2^p − 1)` uses `p = 2`, the order
//! the grids show ([`Converged::orders`]).

use faer::Mat;
use faer::prelude::Solve;
use faer::sparse::{SparseColMat, Triplet};
use sph_core::analytic::{CavityConverged, U_POINTS, V_POINTS};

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

/// The centreline values of one grid at Ghia et al.'s points and its
/// extrema: `u` at [`U_POINTS`], `v` at [`V_POINTS`], then
/// [`Grid::extrema`], as one row of 33.
pub fn values(g: &Grid) -> Vec<f64> {
    let mut row: Vec<f64> = U_POINTS.iter().map(|&y| g.u_centre(y)).collect();
    row.extend(V_POINTS.iter().map(|&x| g.v_centre(x)));
    row.extend(g.extrema());
    row
}

/// `f_h + (f_h − f_2h) / 3`, the second-order Richardson extrapolation
/// of `fine` (spacing `h`) and `coarse` (`2h`).
pub fn extrapolate(coarse: &[f64], fine: &[f64]) -> Vec<f64> {
    coarse
        .iter()
        .zip(fine)
        .map(|(c, f)| f + (f - c) / 3.0)
        .collect()
}

/// The observed order at each value of three grids halving their
/// spacing, `log2 |(f_2h − f_4h) / (f_h − f_2h)|`.
pub fn observed_orders(rows: &[Vec<f64>]) -> Vec<f64> {
    let k = rows.len();
    (0..rows[k - 1].len())
        .map(|p| {
            let d1 = rows[k - 2][p] - rows[k - 3][p];
            let d2 = rows[k - 1][p] - rows[k - 2][p];
            (d1 / d2).abs().log2()
        })
        .collect()
}

/// A converged reference and how it was reached.
#[derive(Debug, Clone)]
pub struct Converged {
    /// The extrapolated values.
    pub solution: CavityConverged,
    /// Cells a side of each grid solved.
    pub grids: Vec<usize>,
    /// The observed order between the three finest grids at each of the
    /// 30 points (the extrema left out: a parabola's vertex converges less
    /// regularly), least to largest.
    pub orders: Vec<f64>,
}

/// Grids a converged reference is solved on: 128, 256 and 512 cells.
pub const LEVELS: usize = 3;

/// Solves the cavity at `re` on `128 · 2^k` cells for `k < levels` (at
/// least three) and extrapolates the two finest. `progress` hears of each
/// grid solved and the seconds it took.
pub fn converged(
    re: f64,
    levels: usize,
    mut progress: impl FnMut(&Grid, f64),
) -> Result<Converged, String> {
    if levels < 3 {
        return Err("at least 3 grids are needed for an observed order".into());
    }
    let mut grids: Vec<Grid> = Vec::new();
    let mut rows = Vec::new();
    for k in 0..levels {
        let t = std::time::Instant::now();
        let g = solve(128 << k, re, grids.last())?;
        progress(&g, t.elapsed().as_secs_f64());
        rows.push(values(&g));
        grids.push(g);
    }
    let k = rows.len();
    let x = extrapolate(&rows[k - 2], &rows[k - 1]);
    let mut orders = observed_orders(&rows);
    orders.truncate(30);
    orders.sort_by(f64::total_cmp);
    let mut solution = CavityConverged {
        u: [0.0; 15],
        v: [0.0; 15],
        extrema: [0.0; 3],
    };
    solution.u.copy_from_slice(&x[..15]);
    solution.v.copy_from_slice(&x[15..30]);
    solution.extrema.copy_from_slice(&x[30..]);
    Ok(Converged {
        solution,
        grids: grids.iter().map(|g| g.n).collect(),
        orders,
    })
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
        let rows = [values(&coarse), values(&fine)];
        let x = extrapolate(&rows[0], &rows[1]);
        let stored: Vec<f64> = CONVERGED_RE100
            .u
            .iter()
            .chain(&CONVERGED_RE100.v)
            .copied()
            .collect();
        for (mine, stored) in x.iter().zip(&stored) {
            assert!((mine - stored).abs() < 2e-5, "{mine} against {stored}");
        }
        // The second-order error itself: the 128-cell grid is 0.05% of U
        // RMS from the limit, four times the 256-cell grid's.
        let e: Vec<f64> = rows.iter().map(|r| rms(&r[..30], &stored)).collect();
        assert!(
            (e[0] / e[1] - 4.0).abs() < 0.1,
            "error ratio {}",
            e[0] / e[1]
        );
    }

    fn rms(a: &[f64], b: &[f64]) -> f64 {
        (a.iter().zip(b).map(|(x, y)| (x - y).powi(2)).sum::<f64>() / a.len() as f64).sqrt()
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
