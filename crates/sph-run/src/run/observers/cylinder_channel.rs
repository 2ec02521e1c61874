//! A cylinder in an open channel (reference `schafer_turek`): its drag
//! and lift coefficients, the pressure difference across it and the
//! recirculation length behind it, over the run's last quarter, against
//! Schäfer & Turek's benchmark where the scene is the benchmark
//! (`summary.cylinder_channel`, `cylinder.svg`).
//!
//! The coefficients are the cylinder's mean load over the last quarter
//! (from its integrated load at the samples, exact) over `½ ρ0 Ū² D`: a
//! steady flow's load is the signal, and the longer mean halves the
//! noise a tenth would leave. `Ū` is the inlet's
//! mean speed across its side at the run's end. The pressure at the
//! cylinder's front and back points and the axial velocity along the
//! line behind it are interpolated from the liquid by the kernel-weighted
//! linear least-squares fit (first-order consistent where the wall cuts
//! the support) at every sample; the recirculation ends where that
//! velocity first turns positive, found on points a quarter spacing apart
//! out to four diameters and placed by linear interpolation between them.

use super::{End, Observer, Tick, decode, encode};
use crate::cylinder_channel::{BENCHMARK_SCALES, BenchmarkSolution, CylinderChannel};
use crate::run::summary::Summary;
use crate::sim::Simulation;
use crate::writer::{WriteError, Writer};
use glam::DVec2;
use serde::{Deserialize, Serialize};
use sph_core::{EquationOfState, Zone};

/// The cylinder's coefficients against time.
pub(crate) const CYLINDER_SVG: &str = "cylinder.svg";
/// The files this observer writes.
pub(crate) const FILES: &[&str] = &[CYLINDER_SVG];

/// The cylinder's loads, pressure difference and wake in an open
/// channel, over the run's last quarter.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CylinderChannelResult {
    /// The inlet's mean speed across its side at the end, `Ū` (m/s).
    #[serde(deserialize_with = "sph_core::nonfinite::null_as_nan")]
    pub mean_inflow_speed: f64,
    /// `Ū D / ν`.
    #[serde(deserialize_with = "sph_core::nonfinite::null_as_nan")]
    pub reynolds: f64,
    /// The cylinder's diameter in lattice spacings.
    pub diameter_over_dx: f64,
    /// `C_D = 2 F_x / (ρ0 Ū² D)`.
    #[serde(deserialize_with = "sph_core::nonfinite::null_as_nan")]
    pub drag_coefficient: f64,
    /// `C_L = 2 F_y / (ρ0 Ū² D)`.
    #[serde(deserialize_with = "sph_core::nonfinite::null_as_nan")]
    pub lift_coefficient: f64,
    /// `Δp = p(front) − p(back)` (Pa), the mean over the samples.
    #[serde(deserialize_with = "sph_core::nonfinite::null_as_nan")]
    pub pressure_difference: f64,
    /// The recirculation length `L_a` (m), the mean over the samples (0
    /// where the flow does not separate).
    #[serde(deserialize_with = "sph_core::nonfinite::null_as_nan")]
    pub recirculation_length: f64,
    /// The simulated time the means are taken over (s).
    pub mean_span: f64,
    /// Samples in the pressure and wake means.
    pub samples: usize,
    /// The benchmark's solution scaled to the scene (`Δp` by `ρ0 Ū²`, `L_a`
    /// by `D`), where the scene is the benchmark.
    pub benchmark: Option<BenchmarkComparison>,
}

/// The benchmark's values for the scene and the run's relative errors
/// against them.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BenchmarkComparison {
    /// The case and where its values come from.
    pub case: String,
    /// Source of the converged values.
    pub source: String,
    /// Converged drag coefficient, and Schäfer & Turek's range.
    pub drag_coefficient: f64,
    /// The 1996 range of the drag coefficient.
    pub drag_coefficient_range: [f64; 2],
    /// Converged lift coefficient.
    pub lift_coefficient: f64,
    /// The 1996 range of the lift coefficient.
    pub lift_coefficient_range: [f64; 2],
    /// Converged pressure difference at the scene's `ρ0 Ū²` (Pa).
    pub pressure_difference: f64,
    /// The 1996 range at the scene's scale (Pa).
    pub pressure_difference_range: [f64; 2],
    /// The recirculation length at the scene's `D` (m).
    pub recirculation_length: f64,
    /// The 1996 range at the scene's scale (m).
    pub recirculation_length_range: [f64; 2],
    /// `C_D / C_D,ref − 1`.
    #[serde(deserialize_with = "sph_core::nonfinite::null_as_nan")]
    pub drag_error: f64,
    /// `C_L / C_L,ref − 1`.
    #[serde(deserialize_with = "sph_core::nonfinite::null_as_nan")]
    pub lift_error: f64,
    /// `Δp / Δp_ref − 1`.
    #[serde(deserialize_with = "sph_core::nonfinite::null_as_nan")]
    pub pressure_difference_error: f64,
    /// `L_a / L_a,ref − 1`.
    #[serde(deserialize_with = "sph_core::nonfinite::null_as_nan")]
    pub recirculation_length_error: f64,
}

/// What one sample holds.
#[derive(Debug, Clone, Copy, Default, Serialize, Deserialize)]
struct Point {
    t: f64,
    /// The cylinder's load (N/m).
    force: [f64; 2],
    /// Its integral from the start (N·s/m).
    impulse: [f64; 2],
    /// Pressure at the front and back points (Pa).
    p: [f64; 2],
    /// Recirculation length (m).
    wake: f64,
}

/// Watches the cylinder.
pub(crate) struct CylinderChannelObserver {
    geometry: CylinderChannel,
    points: Vec<Point>,
}

impl CylinderChannelObserver {
    /// The observer of `sim`'s cylinder; `None` unless the scene asks for
    /// reference `schafer_turek`.
    pub(crate) fn new(sim: &Simulation) -> Option<Self> {
        if !crate::cylinder_channel::asked(&sim.scene) {
            return None;
        }
        let geometry = CylinderChannel::of(&sim.scene).ok()?;
        Some(Self {
            geometry,
            points: Vec::new(),
        })
    }

    /// The pressure at the front and back points and the recirculation
    /// length, now.
    fn measure(&self, sim: &Simulation) -> ([f64; 2], f64) {
        let g = &self.geometry;
        let p = &sim.particles;
        let support = sim.derived.support;
        let dx = sim.derived.dx;
        let [front, back] = g.front_and_back();
        let reach = 4.0 * g.diameter;
        // The liquid within a support of the two points and of the line
        // behind the cylinder.
        let near = |x: DVec2| {
            let on_line = x.x > back.x - support
                && x.x < back.x + reach + support
                && (x.y - back.y).abs() < support;
            on_line || (x - front).length() < support
        };
        let (mut xs, mut vals, mut vol) = (Vec::new(), Vec::new(), Vec::new());
        for i in (0..p.len()).filter(|&i| p.zone[i] == Zone::Fluid && near(p.x[i])) {
            xs.push(p.x[i]);
            vals.push(DVec2::new(sim.pressure(i), p.v[i].x));
            vol.push(p.m[i] / p.rho[i]);
        }
        let step = 0.25 * dx;
        let count = (reach / step).ceil() as usize;
        let mut at = vec![front, back];
        at.extend((1..=count).map(|k| back + DVec2::new(k as f64 * step, 0.0)));
        let f = sph_core::with_kernel!(sim.scene.kernel, sim.derived.h, |k| {
            crate::cavity::interpolate_at(&k, &sim.domain, &xs, &vals, &vol, &at)
        });
        let pressure = [f[0].x, f[1].x];
        let u: Vec<f64> = f[2..].iter().map(|q| q.y).collect();
        let wake = if u.first().is_none_or(|&u0| u0.is_nan() || u0 >= 0.0) {
            0.0
        } else {
            match u.windows(2).position(|w| w[0] < 0.0 && w[1] >= 0.0) {
                Some(k) => {
                    let (a, b) = (u[k], u[k + 1]);
                    (k as f64 + 1.0 + a / (a - b)) * step
                }
                None => f64::NAN,
            }
        };
        (pressure, wake)
    }

    /// The inlet's mean speed across its side at time `t`.
    fn mean_inflow(sim: &Simulation, t: f64) -> f64 {
        let Some((openings, _)) = sim.openings() else {
            return f64::NAN;
        };
        let Some(o) = openings.iter().find(|o| o.is_inlet()) else {
            return f64::NAN;
        };
        let n = 400;
        let along = 1 - o.axis;
        let sum: f64 = (0..n)
            .map(|k| {
                let mut x = DVec2::ZERO;
                x[o.axis] = o.at;
                x[along] = o.span[0] + (k as f64 + 0.5) / n as f64 * (o.span[1] - o.span[0]);
                o.inflow(x, t).dot(o.normal())
            })
            .sum();
        sum / n as f64
    }
}

/// The mean of `f` over `points` ignoring NaN.
fn mean(points: &[Point], f: impl Fn(&Point) -> f64) -> f64 {
    let v: Vec<f64> = points.iter().map(f).filter(|x| x.is_finite()).collect();
    if v.is_empty() {
        f64::NAN
    } else {
        v.iter().sum::<f64>() / v.len() as f64
    }
}

fn comparison(
    b: &BenchmarkSolution,
    r: &CylinderChannelResult,
    rho0: f64,
    diameter: f64,
) -> BenchmarkComparison {
    let (u_b, rho_b, d_b) = BENCHMARK_SCALES;
    let ps = rho0 * r.mean_inflow_speed.powi(2) / (rho_b * u_b * u_b);
    let ls = diameter / d_b;
    let scaled = |v: [f64; 2], s: f64| [v[0] * s, v[1] * s];
    let dp = b.pressure_difference.value * ps;
    let la = b.recirculation_length.value * ls;
    BenchmarkComparison {
        case: b.case.into(),
        source: b.source.into(),
        drag_coefficient: b.drag_coefficient.value,
        drag_coefficient_range: b.drag_coefficient.range,
        lift_coefficient: b.lift_coefficient.value,
        lift_coefficient_range: b.lift_coefficient.range,
        pressure_difference: dp,
        pressure_difference_range: scaled(b.pressure_difference.range, ps),
        recirculation_length: la,
        recirculation_length_range: scaled(b.recirculation_length.range, ls),
        drag_error: r.drag_coefficient / b.drag_coefficient.value - 1.0,
        lift_error: r.lift_coefficient / b.lift_coefficient.value - 1.0,
        pressure_difference_error: r.pressure_difference / dp - 1.0,
        recirculation_length_error: r.recirculation_length / la - 1.0,
    }
}

impl Observer for CylinderChannelObserver {
    fn name(&self) -> &'static str {
        "cylinder_channel"
    }

    fn observe(&mut self, sim: &Simulation, tick: &Tick<'_>, _: &Writer) -> Result<(), WriteError> {
        if tick.sample.is_none() || self.points.last().is_some_and(|q| q.t >= sim.time) {
            return Ok(());
        }
        let (p, wake) = self.measure(sim);
        let load = sim.wall_loads().total()[self.geometry.wall];
        let impulse = sim.wall_impulses().total()[self.geometry.wall];
        self.points.push(Point {
            t: sim.time,
            force: [load.force[0], load.force[1]],
            impulse: impulse.force,
            p,
            wake,
        });
        Ok(())
    }

    fn finish(&mut self, sim: &Simulation, end: &End<'_>, summary: &mut Summary) {
        let Some(last) = self.points.last() else {
            return;
        };
        if end.failed {
            return;
        }
        let g = &self.geometry;
        let first = self.points[0].t;
        let from = last.t - 0.25 * (last.t - first);
        let tail: Vec<Point> = self
            .points
            .iter()
            .filter(|q| q.t >= from)
            .copied()
            .collect();
        let start = tail[0];
        let span = last.t - start.t;
        let force = if span > 0.0 {
            [0, 1].map(|k| (last.impulse[k] - start.impulse[k]) / span)
        } else {
            last.force
        };
        let u = Self::mean_inflow(sim, sim.time);
        let rho0 = sim.eos.rho0();
        let q = 0.5 * rho0 * u * u * g.diameter;
        let reynolds = u * g.diameter / sim.derived.nu;
        let mut r = CylinderChannelResult {
            mean_inflow_speed: u,
            reynolds,
            diameter_over_dx: g.diameter / sim.derived.dx,
            drag_coefficient: force[0] / q,
            lift_coefficient: force[1] / q,
            pressure_difference: mean(&tail, |q| q.p[0] - q.p[1]),
            recirculation_length: mean(&tail, |q| q.wake),
            mean_span: span,
            samples: tail.len(),
            benchmark: None,
        };
        r.benchmark = g
            .benchmark(reynolds)
            .map(|b| comparison(b, &r, rho0, g.diameter));
        summary.cylinder_channel = Some(r);
    }

    fn write(&self, sim: &Simulation, summary: &Summary, out: &Writer) -> Result<(), WriteError> {
        let Some(r) = &summary.cylinder_channel else {
            return Ok(());
        };
        let q = 0.5 * sim.eos.rho0() * r.mean_inflow_speed.powi(2) * self.geometry.diameter;
        let series = |k: usize| -> Vec<(f64, f64)> {
            (self.points.iter())
                .map(|p| (p.t, p.force[k] / q))
                .filter(|p| p.1.is_finite())
                .collect()
        };
        let b = r.benchmark.as_ref();
        let svg = crate::plots::coefficients_svg(
            [&series(0), &series(1)],
            [b.map(|b| b.drag_coefficient), b.map(|b| b.lift_coefficient)],
            [r.drag_coefficient, r.lift_coefficient],
            &format!("{}: the cylinder's load", summary.scene.name),
        )
        .map_err(|e| WriteError::at(&out.path(CYLINDER_SVG), e))?;
        out.put(CYLINDER_SVG, svg.as_bytes())
    }

    fn save(&self) -> Vec<u8> {
        encode(&self.points)
    }

    fn restore(&mut self, bytes: &[u8]) -> Result<(), String> {
        self.points = decode(bytes)?;
        Ok(())
    }
}
