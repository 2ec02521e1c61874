//! The lid-driven cavity's measurement: the centreline velocities averaged
//! over the last quarter of the run, against the converged solution at the
//! scene's Reynolds number ([`mod@reference`], solved by [`solver`]) and
//! Ghia, Ghia & Shin's (1982) tables where they tabulated it.
//!
//! At each time-series sample from `0.75 t_end` on, the velocity is
//! interpolated from the particles (a kernel-weighted linear least-squares
//! fit, [`interpolate_at`], exact for a linear field beside a wall where a
//! Shepard sum is not) at Ghia et al.'s
//! interior points and along the two centrelines (`u` along `x = L/2`, `v`
//! along `y = L/2`), and the sums are kept. At the end, the errors are the
//! RMS over the 30 tabulated interior points (the two wall points of each
//! table are the boundary condition, not a result) over the lid speed, and
//! the primary vortex's extrema (the least `u`, the largest and least `v`)
//! are read from the averaged lines.

pub mod reference;
pub mod solver;

use crate::sim::Simulation;
use glam::DVec2;
use serde::{Deserialize, Serialize};
use sph_core::analytic::{CavityConverged, LidCavity, U_POINTS, V_POINTS};
use sph_core::{Kernel, with_kernel};

/// Points along each centreline for the extrema (between a twentieth of the
/// side from either wall).
pub const LINE_POINTS: usize = 91;

/// The fraction of the run, counted from its end, the averages cover.
pub const WINDOW: f64 = 0.25;

/// The running sums of the interpolated centreline velocities.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct CavitySums {
    /// Samples summed.
    pub samples: usize,
    /// Time of the first sample summed (s).
    pub from: f64,
    /// `Σ u` at Ghia's interior points of Table I ([`U_POINTS`]).
    pub u_ghia: Vec<f64>,
    /// `Σ v` at Ghia's interior points of Table II ([`V_POINTS`]).
    pub v_ghia: Vec<f64>,
    /// `Σ u` along `x = L/2` at [`line()`]'s heights.
    pub u_line: Vec<f64>,
    /// `Σ v` along `y = L/2` at [`line()`]'s abscissae.
    pub v_line: Vec<f64>,
}

/// The interior points of a Ghia table (the walls' rows left out).
fn interior(table: &[(f64, f64)]) -> impl Iterator<Item = (f64, f64)> + '_ {
    table.iter().copied().filter(|&(s, _)| s > 0.0 && s < 1.0)
}

/// The walls' rows of a centreline: `(position, value/U)` at either end,
/// the lid's `u = 1` at the top of the `u` line.
fn walls(u_line: bool) -> [(f64, f64); 2] {
    [(1.0, if u_line { 1.0 } else { 0.0 }), (0.0, 0.0)]
}

/// The fractions of the side [`CavitySums::u_line`] samples.
pub fn line() -> Vec<f64> {
    (0..LINE_POINTS)
        .map(|k| 0.05 + 0.9 * k as f64 / (LINE_POINTS - 1) as f64)
        .collect()
}

/// The velocity interpolated from the particles at `points`
/// ([`interpolate_at`]).
fn interpolate(sim: &Simulation, points: &[DVec2]) -> Vec<DVec2> {
    let p = &sim.particles;
    let d = &sim.derived;
    let volume: Vec<f64> = p.m.iter().zip(&p.rho).map(|(m, r)| m / r).collect();
    with_kernel!(sim.scene.kernel, d.h, |k| {
        interpolate_at(&k, &sim.domain, &p.x, &p.v, &volume, points)
    })
}

/// The velocity at each of `points` from the particles at `x` (velocities
/// `v`, volumes `volume`) by the kernel-weighted linear least-squares fit
/// `v(x) ≈ a + B (x − p)` over the particles within the support, whose
/// `a` is the value: first-order consistent, so a linear field is
/// reproduced exactly wherever the support is cut (beside a wall). The
/// Shepard sum `Σ V_j v_j W / Σ V_j W` it reduces to in its zeroth order
/// is off there by the gradient times the offset of the neighbours'
/// centroid; it is the fallback where the fit's moments are singular
/// (fewer than three particles not on one line), and NaN where no particle
/// is in reach.
pub fn interpolate_at<K: Kernel>(
    kernel: &K,
    domain: &sph_neighbors::Domain,
    x: &[DVec2],
    v: &[DVec2],
    volume: &[f64],
    points: &[DVec2],
) -> Vec<DVec2> {
    let support = kernel.support();
    let h = kernel.h();
    let cells = Cells::new(domain, x, support);
    let mut near = Vec::new();
    points
        .iter()
        .map(|&q| {
            // Moments of φ = (1, r/h) and of φ v, with r = x_j − q, over
            // the particles in reach taken in index order.
            cells.around(q, &mut near);
            let mut m = glam::DMat3::ZERO;
            let (mut b0, mut b1, mut b2) = (DVec2::ZERO, DVec2::ZERO, DVec2::ZERO);
            for &j in &near {
                let j = j as usize;
                let r = domain.min_image(x[j] - q);
                let d = r.length();
                if d < support {
                    let w = volume[j] * kernel.w(d);
                    let phi = glam::DVec3::new(1.0, r.x / h, r.y / h);
                    m += glam::DMat3::from_cols(w * phi.x * phi, w * phi.y * phi, w * phi.z * phi);
                    b0 += w * v[j];
                    b1 += w * phi.y * v[j];
                    b2 += w * phi.z * v[j];
                }
            }
            let shepard = m.x_axis.x;
            if shepard <= 0.0 {
                return DVec2::NAN;
            }
            // The moments scaled by the Shepard sum: a lattice cell's worth
            // of neighbours gives a determinant of order one.
            let det = (m * (1.0 / shepard)).determinant();
            if det.abs() < 1e-6 {
                return b0 / shepard;
            }
            // The first row of M⁻¹ gives the value a.
            let inv = m.inverse();
            let row = glam::DVec3::new(inv.x_axis.x, inv.y_axis.x, inv.z_axis.x);
            row.x * b0 + row.y * b1 + row.z * b2
        })
        .collect()
}

/// The particles bucketed in cells at least a support wide, so that the
/// particles within a support of a point lie in its cell and the eight
/// around it (periodic axes wrapped; a particle slightly outside an open
/// side counts in the nearest cell).
struct Cells<'a> {
    domain: &'a sph_neighbors::Domain,
    /// Cells along x and y, and their sides.
    n: [usize; 2],
    side: DVec2,
    /// `start[c]..start[c + 1]` indexes cell `c`'s particles in `order`.
    start: Vec<u32>,
    order: Vec<u32>,
}

impl<'a> Cells<'a> {
    fn new(domain: &'a sph_neighbors::Domain, x: &[DVec2], support: f64) -> Self {
        let len = domain.lengths();
        let count = |l: f64| ((l / support).floor() as usize).clamp(1, 1 << 12);
        let n = [count(len.x), count(len.y)];
        let side = DVec2::new(len.x / n[0] as f64, len.y / n[1] as f64);
        let mut cells = Self {
            domain,
            n,
            side,
            start: vec![0; n[0] * n[1] + 1],
            order: vec![0; x.len()],
        };
        for &p in x {
            let c = cells.index(cells.cell(p));
            cells.start[c + 1] += 1;
        }
        for k in 1..cells.start.len() {
            cells.start[k] += cells.start[k - 1];
        }
        let mut fill = cells.start.clone();
        for (j, &p) in x.iter().enumerate() {
            let c = cells.index(cells.cell(p));
            cells.order[fill[c] as usize] = j as u32;
            fill[c] += 1;
        }
        cells
    }

    /// The cell of point `p` (clamped into the grid).
    fn cell(&self, p: DVec2) -> [i64; 2] {
        let d = p - self.domain.min;
        let c = |d: f64, side: f64, n: usize| ((d / side).floor() as i64).clamp(0, n as i64 - 1);
        [
            c(d.x, self.side.x, self.n[0]),
            c(d.y, self.side.y, self.n[1]),
        ]
    }

    fn index(&self, c: [i64; 2]) -> usize {
        c[1] as usize * self.n[0] + c[0] as usize
    }

    /// The particles in `q`'s cell and the eight around it, in index
    /// order, each once, into `out`.
    fn around(&self, q: DVec2, out: &mut Vec<u32>) {
        out.clear();
        let c = self.cell(q);
        for dy in -1..=1 {
            for dx in -1..=1 {
                let mut k = [c[0] + dx, c[1] + dy];
                let mut inside = true;
                for (a, k) in k.iter_mut().enumerate() {
                    let n = self.n[a] as i64;
                    if self.domain.periodic[a] {
                        *k = k.rem_euclid(n);
                    } else if !(0..n).contains(k) {
                        inside = false;
                    }
                }
                if inside {
                    let c = self.index(k);
                    let (a, b) = (self.start[c] as usize, self.start[c + 1] as usize);
                    out.extend_from_slice(&self.order[a..b]);
                }
            }
        }
        out.sort_unstable();
        out.dedup();
    }
}

impl CavitySums {
    /// Adds the current state. A lid sliding along −x drives the mirror
    /// image (about `x = L/2`) of the flow under a lid along +x, with `v`
    /// the same and `u` reversed; its lines are read in that mirror
    /// (`x → L − x`, `v → −v`), so that over the (negative) lid speed they
    /// compare with the references' +x values point by point.
    pub fn add(&mut self, sim: &Simulation, c: &LidCavity) {
        let o = DVec2::from(c.origin);
        let mirror = c.speed < 0.0;
        let at = |x: f64, y: f64| o + c.side * DVec2::new(if mirror { 1.0 - x } else { x }, y);
        let flip = if mirror { -1.0 } else { 1.0 };
        let lines = line();
        let mut pts: Vec<DVec2> = U_POINTS.iter().map(|&y| at(0.5, y)).collect();
        pts.extend(V_POINTS.iter().map(|&x| at(x, 0.5)));
        pts.extend(lines.iter().map(|&y| at(0.5, y)));
        pts.extend(lines.iter().map(|&x| at(x, 0.5)));
        let v = interpolate(sim, &pts);
        let (nu, nv) = (U_POINTS.len(), V_POINTS.len());
        let n = LINE_POINTS;
        if self.samples == 0 {
            self.from = sim.time;
            self.u_ghia = vec![0.0; nu];
            self.v_ghia = vec![0.0; nv];
            self.u_line = vec![0.0; n];
            self.v_line = vec![0.0; n];
        }
        for (sum, q) in self.u_ghia.iter_mut().zip(&v[..nu]) {
            *sum += q.x;
        }
        for (sum, q) in self.v_ghia.iter_mut().zip(&v[nu..nu + nv]) {
            *sum += flip * q.y;
        }
        for (sum, q) in self.u_line.iter_mut().zip(&v[nu + nv..nu + nv + n]) {
            *sum += q.x;
        }
        for (sum, q) in self.v_line.iter_mut().zip(&v[nu + nv + n..]) {
            *sum += flip * q.y;
        }
        self.samples += 1;
    }
}

/// The averaged centrelines against the converged solution and Ghia et al.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CavityResult {
    /// Samples averaged.
    pub samples: usize,
    /// The averaging window (s).
    pub from: f64,
    /// Its end (s).
    pub to: f64,
    /// The scene's `Re = U L / ν`.
    #[serde(default)]
    pub reynolds: f64,
    /// The Reynolds number of Ghia et al.'s tables compared with (within
    /// 1% of the scene's), if they tabulated one.
    #[serde(default)]
    pub ghia_reynolds: Option<f64>,
    /// RMS of `u/U − u_Ghia` over Table I's 15 interior points.
    pub rms_u: Option<f64>,
    /// RMS of `v/U − v_Ghia` over Table II's 15 interior points.
    pub rms_v: Option<f64>,
    /// RMS over all 30.
    pub rms: Option<f64>,
    /// Least `u/U` along `x = L/2` (Ghia at Re = 100: −0.21090 at
    /// y = 0.4531; at 1000: −0.38289 at y = 0.1719).
    pub u_min: f64,
    /// Largest `v/U` along `y = L/2` (Ghia at Re = 100: 0.17527 at
    /// x = 0.2344; at 1000: 0.37095 at x = 0.1563).
    pub v_max: f64,
    /// Least `v/U` along `y = L/2` (Ghia at Re = 100: −0.24533 at
    /// x = 0.8047; at 1000: −0.51550 at x = 0.9063).
    pub v_min: f64,
    /// Each extremum over the table's (its least `u`, largest and least
    /// `v`), less one.
    pub extrema_errors: Option<[f64; 3]>,
    /// RMS of the 30 points' velocities over `U` against the converged
    /// solution at the same points ([`sph_core::analytic::CavityConverged`];
    /// Ghia's tables themselves are 0.40% from it at Re = 100).
    pub rms_converged: f64,
    /// The same over the 15 points of `u` along `x = L/2`.
    #[serde(default)]
    pub rms_u_converged: f64,
    /// The same over the 15 points of `v` along `y = L/2`.
    #[serde(default)]
    pub rms_v_converged: f64,
    /// Each extremum over the converged solution's, less one.
    pub extrema_errors_converged: [f64; 3],
}

impl CavityResult {
    /// The result of `sums` for the cavity `c`, against the converged
    /// solution `conv` at its Reynolds number, at the run's end `to`;
    /// `None` without samples.
    pub fn of(
        sums: &CavitySums,
        c: &LidCavity,
        conv: &CavityConverged,
        to: f64,
    ) -> Option<CavityResult> {
        if sums.samples == 0 {
            return None;
        }
        let n = sums.samples as f64;
        let u = c.speed;
        // The mean square of `sum/n/U − reference`, and the count.
        let ms = |sum: &[f64], reference: &mut dyn Iterator<Item = f64>| {
            let e: Vec<f64> = sum
                .iter()
                .zip(reference)
                .map(|(s, r)| s / n / u - r)
                .collect();
            e.iter().map(|e| e * e).sum::<f64>() / e.len() as f64
        };
        let least = |v: &[f64]| v.iter().map(|s| s / n / u).fold(f64::INFINITY, f64::min);
        let most = |v: &[f64]| {
            v.iter()
                .map(|s| s / n / u)
                .fold(f64::NEG_INFINITY, f64::max)
        };
        let (u_min, v_max, v_min) = (least(&sums.u_line), most(&sums.v_line), least(&sums.v_line));
        let ghia = c.tables().map(|(tu, tv)| {
            let su = ms(&sums.u_ghia, &mut interior(tu).map(|p| p.1));
            let sv = ms(&sums.v_ghia, &mut interior(tv).map(|p| p.1));
            let extrema = [
                u_min / tu.iter().map(|p| p.1).fold(f64::INFINITY, f64::min) - 1.0,
                v_max / tv.iter().map(|p| p.1).fold(f64::NEG_INFINITY, f64::max) - 1.0,
                v_min / tv.iter().map(|p| p.1).fold(f64::INFINITY, f64::min) - 1.0,
            ];
            (su, sv, extrema)
        });
        let su = ms(&sums.u_ghia, &mut conv.u.iter().copied());
        let sv = ms(&sums.v_ghia, &mut conv.v.iter().copied());
        let [cu, cvmax, cvmin] = conv.extrema;
        Some(CavityResult {
            samples: sums.samples,
            from: sums.from,
            to,
            reynolds: c.reynolds(),
            ghia_reynolds: c.ghia.map(|g| g.number()),
            rms_u: ghia.map(|g| g.0.sqrt()),
            rms_v: ghia.map(|g| g.1.sqrt()),
            rms: ghia.map(|g| (0.5 * (g.0 + g.1)).sqrt()),
            u_min,
            v_max,
            v_min,
            extrema_errors: ghia.map(|g| g.2),
            rms_converged: (0.5 * (su + sv)).sqrt(),
            rms_u_converged: su.sqrt(),
            rms_v_converged: sv.sqrt(),
            extrema_errors_converged: [u_min / cu - 1.0, v_max / cvmax - 1.0, v_min / cvmin - 1.0],
        })
    }
}

/// `cavity.csv`: the averaged centrelines, Ghia et al.'s points and the
/// converged solution, one row per point: `line` (`u` along x = L/2 or `v`
/// along y = L/2), `s` (the fraction of the side along the line), `sph`
/// (over `U`; empty at the walls' rows), `ghia` (Ghia's value where they
/// tabulated the scene's Reynolds number, empty elsewhere), `converged`
/// (the converged solution at Ghia's interior points, the boundary
/// condition at the walls' rows, empty along the lines).
pub fn cavity_csv(sums: &CavitySums, c: &LidCavity, conv: &CavityConverged) -> String {
    let n = sums.samples.max(1) as f64;
    let mut o = String::from("line,s,sph,ghia,converged\n");
    let lines = line();
    let tables = c.tables();
    let cell = |v: Option<f64>| v.map(|v| v.to_string()).unwrap_or_default();
    for (k, (name, sum, points, along, exact)) in [
        ("u", &sums.u_ghia, &U_POINTS, &sums.u_line, &conv.u),
        ("v", &sums.v_ghia, &V_POINTS, &sums.v_line, &conv.v),
    ]
    .into_iter()
    .enumerate()
    {
        let table = tables.map(|t| if k == 0 { t.0 } else { t.1 });
        let ghia = |p: usize| table.map(|t| t[p + 1].1);
        for (p, ((s, x), r)) in sum.iter().zip(points).zip(exact).enumerate() {
            o.push_str(&format!(
                "{name},{x},{},{},{r}\n",
                s / n / c.speed,
                cell(ghia(p))
            ));
        }
        for (x, w) in walls(k == 0) {
            o.push_str(&format!("{name},{x},,{},{w}\n", cell(table.map(|_| w))));
        }
        for (x, s) in lines.iter().zip(along.iter()) {
            o.push_str(&format!("{name},{x},{},,\n", s / n / c.speed));
        }
    }
    o
}

/// One centreline for the plot, each part ordered along the line.
pub struct CentreLine {
    /// The run's averaged `(s, value/U)`.
    pub sph: Vec<(f64, f64)>,
    /// Ghia et al.'s tabulated points (empty where they did not tabulate
    /// the scene's Reynolds number).
    pub ghia: Vec<(f64, f64)>,
    /// The converged solution at Ghia's points and the walls.
    pub converged: Vec<(f64, f64)>,
}

/// The averaged lines, Ghia's tables and the converged solution at their
/// points, for the plot.
pub fn plot_data(sums: &CavitySums, c: &LidCavity, conv: &CavityConverged) -> [CentreLine; 2] {
    let n = sums.samples.max(1) as f64;
    let lines = line();
    let pts = |v: &[f64]| -> Vec<(f64, f64)> {
        lines
            .iter()
            .zip(v)
            .map(|(x, s)| (*x, s / n / c.speed))
            .collect()
    };
    let sorted = |mut v: Vec<(f64, f64)>| {
        v.sort_by(|a, b| a.0.total_cmp(&b.0));
        v
    };
    let at_points = |points: &[f64], values: &[f64], u_line: bool| {
        let mut v: Vec<_> = points.iter().copied().zip(values.iter().copied()).collect();
        v.extend(walls(u_line));
        sorted(v)
    };
    let tables = c.tables();
    [
        CentreLine {
            sph: pts(&sums.u_line),
            ghia: tables.map(|t| sorted(t.0.to_vec())).unwrap_or_default(),
            converged: at_points(&U_POINTS, &conv.u, true),
        },
        CentreLine {
            sph: pts(&sums.v_line),
            ghia: tables.map(|t| sorted(t.1.to_vec())).unwrap_or_default(),
            converged: at_points(&V_POINTS, &conv.v, false),
        },
    ]
}

#[cfg(test)]
mod tests {
    use super::*;
    use sph_core::CubicSpline;
    use sph_neighbors::Domain;

    /// Particles on a unit lattice below `y = 0` only (a wall's cut
    /// support), carrying a linear shear: the fit returns it exactly at a
    /// point beside the edge, where the Shepard sum reads low.
    #[test]
    fn the_fit_reproduces_a_linear_field_where_the_support_is_cut() {
        let dx = 0.1;
        let (mut x, mut v) = (Vec::new(), Vec::new());
        for i in -20..=20 {
            for j in -20..0 {
                let p = DVec2::new(i as f64 * dx, (j as f64 + 0.5) * dx);
                x.push(p);
                v.push(DVec2::new(1.0 + 3.0 * p.y, 0.5 - 2.0 * p.x + p.y));
            }
        }
        let vol = vec![dx * dx; x.len()];
        let k = CubicSpline::new(1.3 * dx);
        let domain = Domain::new(DVec2::splat(-10.0), DVec2::splat(10.0), [false, false]);
        let q = DVec2::new(0.013, -0.02);
        let exact = DVec2::new(1.0 + 3.0 * q.y, 0.5 - 2.0 * q.x + q.y);
        let fit = interpolate_at(&k, &domain, &x, &v, &vol, &[q])[0];
        assert!((fit - exact).length() < 1e-12, "{fit} against {exact}");
        // The Shepard sum: the neighbours' centroid lies below q, so its u
        // is low by 3 times that offset.
        let (mut s, mut w) = (DVec2::ZERO, 0.0);
        for (p, vp) in x.iter().zip(&v) {
            let wj = k.w((*p - q).length());
            s += wj * *vp;
            w += wj;
        }
        assert!((s / w - exact).x < -0.05, "{} against {exact}", s / w);
    }
}
