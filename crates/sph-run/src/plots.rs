//! The figures of a run (SVG): the velocity and pressure profiles across
//! the channel (the paper's figure 6), the centre velocity against time,
//! and the particles at the end coloured by speed with the walls drawn.
//!
//! Axes are labelled in engineering notation: each linear axis is scaled
//! by the power of a thousand that brings its largest value between 1 and
//! 1000, the power named in the axis title (`u (m/s) ×10⁻³`), and ticks
//! carry the decimals their spacing needs. Log axes label every tick.
//! Legends go in the corner of the plot that holds the fewest points.

use crate::probes::{Bin, Sample};
use crate::sim::Simulation;
use plotters::coord::Shift;
use plotters::prelude::*;
use sph_boundary::Shape;

fn plot_err<E: std::fmt::Debug>(e: E) -> std::io::Error {
    std::io::Error::other(format!("plotting failed: {e:?}"))
}

/// `(factor, suffix)`: values times `factor` lie in `[1, 1000)` at the
/// axis's largest magnitude (a power of a thousand), `suffix` names it for
/// the axis title (empty for no scaling).
pub fn engineering(lo: f64, hi: f64) -> (f64, String) {
    let m = lo.abs().max(hi.abs());
    if !(m.is_finite() && m > 0.0) {
        return (1.0, String::new());
    }
    let e = (m.log10() / 3.0).floor() as i32 * 3;
    if e == 0 {
        return (1.0, String::new());
    }
    let sup = |c: char| match c {
        '-' => '⁻',
        '0' => '⁰',
        '1' => '¹',
        '2' => '²',
        '3' => '³',
        '4' => '⁴',
        '5' => '⁵',
        '6' => '⁶',
        '7' => '⁷',
        '8' => '⁸',
        '9' => '⁹',
        c => c,
    };
    (
        10f64.powi(-e),
        format!(" ×10{}", e.to_string().chars().map(sup).collect::<String>()),
    )
}

/// A tick label of `v` on an axis spanning `span` (both in the axis's
/// scaled units): as many decimals as a tenth of the span needs.
pub fn tick(v: f64, span: f64) -> String {
    let step = (span.abs() / 10.0).max(1e-300);
    let decimals = (-step.log10().floor()).clamp(0.0, 6.0) as usize;
    let s = format!("{v:.decimals$}");
    // No "-0.0".
    if s.trim_start_matches('-')
        .chars()
        .all(|c| c == '0' || c == '.')
    {
        s.trim_start_matches('-').to_string()
    } else {
        s
    }
}

/// A tick label on a log axis: plain decimals between 0.001 and 10⁴,
/// else `2e-5`.
pub fn log_tick(v: f64) -> String {
    if !(v.is_finite() && v > 0.0) {
        return String::new();
    }
    let s = if (1e-3..1e4).contains(&v) {
        let d = (-(v.log10().floor()) + 1.0).clamp(0.0, 6.0) as usize;
        format!("{v:.d$}")
    } else {
        format!("{v:.1e}")
    };
    // Trailing zeros of the mantissa off: 0.50 → 0.5, 2.0e-5 → 2e-5.
    if let Some((m, e)) = s.split_once('e') {
        let m = if m.contains('.') {
            m.trim_end_matches('0').trim_end_matches('.')
        } else {
            m
        };
        format!("{m}e{e}")
    } else if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}

/// The corner of `[x0, x1] × [y0, y1]` whose box of 30% of the width by
/// 20% of the height (about a legend's size) holds the fewest of `points`:
/// where the legend covers the least data.
pub fn legend_corner(
    points: impl Iterator<Item = (f64, f64)>,
    x: (f64, f64),
    y: (f64, f64),
    log: (bool, bool),
) -> SeriesLabelPosition {
    legend_place(points, x, y, log, (0.3, 0.2)).0
}

/// The corner whose box of `size` (fractions of the width and height)
/// holds the fewest of `points`, and how many it holds: upper right, upper
/// left, lower right, lower left, the first of equals.
pub fn legend_place(
    points: impl Iterator<Item = (f64, f64)>,
    (x0, x1): (f64, f64),
    (y0, y1): (f64, f64),
    log: (bool, bool),
    (w, h): (f64, f64),
) -> (SeriesLabelPosition, usize) {
    let frac = |v: f64, a: f64, b: f64, log: bool| {
        if log {
            (v.ln() - a.ln()) / (b.ln() - a.ln())
        } else {
            (v - a) / (b - a)
        }
    };
    let mut count = [0usize; 4];
    for (x, y) in points {
        let (fx, fy) = (frac(x, x0, x1, log.0), frac(y, y0, y1, log.1));
        if !(fx.is_finite() && fy.is_finite()) {
            continue;
        }
        let left = fx <= w;
        let right = fx >= 1.0 - w;
        let low = fy <= h;
        let high = fy >= 1.0 - h;
        for (k, hit) in [high && right, high && left, low && right, low && left]
            .into_iter()
            .enumerate()
        {
            count[k] += hit as usize;
        }
    }
    let k = (0..4).min_by_key(|&k| count[k]).unwrap_or(0);
    let pos = [
        SeriesLabelPosition::UpperRight,
        SeriesLabelPosition::UpperLeft,
        SeriesLabelPosition::LowerRight,
        SeriesLabelPosition::LowerLeft,
    ][k]
        .clone();
    (pos, count[k])
}

/// The padded range of finite values.
pub fn range(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in values.filter(|v| v.is_finite()) {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    if !lo.is_finite() {
        return (0.0, 1.0);
    }
    if hi - lo <= 1e-300 {
        let pad = if lo == 0.0 { 1.0 } else { 0.1 * lo.abs() };
        return (lo - pad, hi + pad);
    }
    let pad = 0.05 * (hi - lo);
    (lo - pad, hi + pad)
}

/// A fraction as a percentage with up to three decimals and no trailing
/// zeros: `0.02` → `2`, `0.002` → `0.2`.
pub fn percent(fraction: f64) -> String {
    let s = format!("{:.3}", 100.0 * fraction);
    s.trim_end_matches('0').trim_end_matches('.').to_string()
}

/// One panel: measured points (joined) and an optional analytic curve.
struct Panel<'a> {
    title: String,
    x_desc: &'a str,
    y_desc: &'a str,
    points: Vec<(f64, f64)>,
    points_label: &'a str,
    curve: Vec<(f64, f64)>,
    /// The reference curve's legend (red line); `"analytic"` by default.
    curve_label: &'a str,
    /// A second reference, drawn as markers without a line, and its legend.
    markers: Option<(Vec<(f64, f64)>, &'a str)>,
}

fn draw_panel(area: &DrawingArea<SVGBackend, Shift>, p: &Panel) -> std::io::Result<()> {
    let (x0, x1) = range(p.points.iter().chain(&p.curve).map(|q| q.0));
    let (y0, y1) = range(p.points.iter().chain(&p.curve).map(|q| q.1).chain([0.0]));
    let (fx, sx) = engineering(x0, x1);
    let (fy, sy) = engineering(y0, y1);
    let mut chart = ChartBuilder::on(area)
        .caption(&p.title, ("sans-serif", 18))
        .margin(12)
        .x_label_area_size(44)
        .y_label_area_size(64)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(plot_err)?;
    let (spx, spy) = ((x1 - x0) * fx, (y1 - y0) * fy);
    chart
        .configure_mesh()
        .x_desc(format!("{}{sx}", p.x_desc))
        .y_desc(format!("{}{sy}", p.y_desc))
        .x_label_formatter(&|v| tick(v * fx, spx))
        .y_label_formatter(&|v| tick(v * fy, spy))
        .draw()
        .map_err(plot_err)?;
    if !p.curve.is_empty() {
        chart
            .draw_series(LineSeries::new(p.curve.clone(), RED.stroke_width(2)))
            .map_err(plot_err)?
            .label(p.curve_label)
            .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], RED));
    }
    if let Some((marks, label)) = &p.markers {
        chart
            .draw_series(
                marks
                    .iter()
                    .map(|q| Cross::new(*q, 5, GREEN.mix(0.9).stroke_width(2))),
            )
            .map_err(plot_err)?
            .label(*label)
            .legend(|(x, y)| Cross::new((x + 10, y), 5, GREEN.stroke_width(2)));
    }
    chart
        .draw_series(LineSeries::new(p.points.clone(), BLUE.stroke_width(1)))
        .map_err(plot_err)?;
    chart
        .draw_series(p.points.iter().map(|q| Circle::new(*q, 3, BLUE.filled())))
        .map_err(plot_err)?
        .label(p.points_label)
        .legend(|(x, y)| Circle::new((x + 10, y), 3, BLUE.filled()));
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .position(legend_corner(
            p.points.iter().chain(&p.curve).copied(),
            (x0, x1),
            (y0, y1),
            (false, false),
        ))
        .draw()
        .map_err(plot_err)?;
    Ok(())
}

/// Two panels side by side under one title, 1200 × 480.
fn two_panels(title: &str, panels: [&Panel; 2]) -> std::io::Result<String> {
    let mut out = String::new();
    {
        let root = SVGBackend::with_string(&mut out, (1200, 480)).into_drawing_area();
        root.fill(&WHITE).map_err(plot_err)?;
        let root = root.titled(title, ("sans-serif", 20)).map_err(plot_err)?;
        let (left, right) = root.split_horizontally(600);
        draw_panel(&left, panels[0])?;
        draw_panel(&right, panels[1])?;
        root.present().map_err(plot_err)?;
    }
    Ok(out)
}

fn sampled(f: Option<&dyn Fn(f64) -> f64>, (a, b): (f64, f64)) -> Vec<(f64, f64)> {
    f.map(|f| {
        (0..=200)
            .map(|k| {
                let y = a + (b - a) * k as f64 / 200.0;
                (y, f(y))
            })
            .filter(|q| q.1.is_finite())
            .collect()
    })
    .unwrap_or_default()
}

/// `profile.svg`: the mean axial velocity (left) and the mean pressure
/// (right) across the channel, each with its analytic curve when there is
/// one (the paper's figure 6).
pub fn profile_svg(
    bins: &[Bin],
    analytic_u: Option<&dyn Fn(f64) -> f64>,
    analytic_p: Option<&dyn Fn(f64) -> f64>,
    radial: bool,
    title: &str,
) -> std::io::Result<String> {
    let span = {
        let (a, b) = range(bins.iter().map(|b| b.y));
        // The bins' centres, without the padding.
        (a + (b - a) / 22.0, b - (b - a) / 22.0)
    };
    let (y_desc, u_desc) = if radial {
        (
            "r, distance from the centre (m)",
            "mean azimuthal velocity u_θ (m/s)",
        )
    } else {
        ("y across the channel (m)", "mean axial velocity u (m/s)")
    };
    let u = Panel {
        title: "velocity".into(),
        x_desc: y_desc,
        y_desc: u_desc,
        points: bins
            .iter()
            .filter(|b| b.u_mean.is_finite())
            .map(|b| (b.y, b.u_mean))
            .collect(),
        points_label: "SPH, bin means",
        curve: sampled(analytic_u, span),
        curve_label: "analytic",
        markers: None,
    };
    let p = Panel {
        title: "pressure".into(),
        x_desc: y_desc,
        y_desc: "mean pressure p (Pa)",
        points: bins
            .iter()
            .filter(|b| b.p_mean.is_finite())
            .map(|b| (b.y, b.p_mean))
            .collect(),
        points_label: "SPH, bin means",
        curve: sampled(analytic_p, span),
        curve_label: "analytic",
        markers: None,
    };
    two_panels(title, [&u, &p])
}

/// `cylinder.svg`: a cylinder's drag (left) and lift (right) coefficients
/// at the samples against time, each with its benchmark value as a line
/// where there is one and its mean over the last quarter as a cross at the
/// end.
pub fn coefficients_svg(
    series: [&[(f64, f64)]; 2],
    benchmark: [Option<f64>; 2],
    mean: [f64; 2],
    title: &str,
) -> std::io::Result<String> {
    let panel = |k: usize, name: &'static str| {
        let pts = series[k];
        let (t0, t1) = (
            pts.first().map_or(0.0, |p| p.0),
            pts.last().map_or(1.0, |p| p.0),
        );
        Panel {
            title: name.into(),
            x_desc: "simulated time t (s)",
            y_desc: name,
            points: pts.to_vec(),
            points_label: "SPH, at the samples",
            curve: benchmark[k].map_or(Vec::new(), |b| vec![(t0, b), (t1, b)]),
            curve_label: "benchmark",
            markers: mean[k]
                .is_finite()
                .then(|| (vec![(t1, mean[k])], "mean over the last quarter")),
        }
    };
    two_panels(title, [&panel(0, "drag C_D"), &panel(1, "lift C_L")])
}

/// `cavity.svg`: the lid-driven cavity's averaged centreline velocities,
/// `u/U` along `x = L/2` (left, against `y/L`) and `v/U` along `y = L/2`
/// (right, against `x/L`), each with Ghia et al.'s points joined and the
/// converged solution at their points as crosses (the converged solution
/// joined where Ghia did not tabulate the Reynolds number).
pub fn cavity_svg(lines: &[crate::cavity::CentreLine; 2], title: &str) -> std::io::Result<String> {
    let mut out = String::new();
    {
        let root = SVGBackend::with_string(&mut out, (1200, 480)).into_drawing_area();
        root.fill(&WHITE).map_err(plot_err)?;
        let root = root.titled(title, ("sans-serif", 20)).map_err(plot_err)?;
        let (left, right) = root.split_horizontally(600);
        for (area, line, (name, x_desc, y_desc)) in [
            (&left, &lines[0], ("u along x = L/2", "y / L", "u / U")),
            (&right, &lines[1], ("v along y = L/2", "x / L", "v / U")),
        ] {
            draw_panel(
                area,
                &Panel {
                    title: name.into(),
                    x_desc,
                    y_desc,
                    points: line.sph.clone(),
                    points_label: "SPH, time-averaged",
                    // Without a Ghia table at this number, the converged
                    // solution is the joined curve.
                    curve: if line.ghia.is_empty() {
                        line.converged.clone()
                    } else {
                        line.ghia.clone()
                    },
                    curve_label: if line.ghia.is_empty() {
                        "converged solution"
                    } else {
                        "Ghia et al. 1982"
                    },
                    markers: (!line.ghia.is_empty())
                        .then(|| (line.converged.clone(), "converged solution")),
                },
            )?;
        }
        root.present().map_err(plot_err)?;
    }
    Ok(out)
}

/// `settling.svg`: centre velocity against time, with the settling band
/// around the final value and the settling time marked.
pub fn settling_svg(
    samples: &[Sample],
    band: f64,
    settle: Option<f64>,
    analytic: Option<&dyn Fn(f64) -> f64>,
    title: &str,
) -> std::io::Result<String> {
    let mut out = String::new();
    {
        let root = SVGBackend::with_string(&mut out, (760, 480)).into_drawing_area();
        root.fill(&WHITE).map_err(plot_err)?;
        let pts: Vec<(f64, f64)> = samples
            .iter()
            .filter(|s| s.u_centre.is_finite())
            .map(|s| (s.t, s.u_centre))
            .collect();
        let (t0, t1) = range(pts.iter().map(|p| p.0).chain([0.0]));
        let curve = sampled(analytic, (0.0, t1.max(0.0)));
        let u_final = pts.last().map(|p| p.1).unwrap_or(0.0);
        let (u0, u1) = range(
            pts.iter()
                .map(|p| p.1)
                .chain(curve.iter().map(|p| p.1))
                .chain([0.0, u_final * (1.0 + band)]),
        );
        let (ft, st) = engineering(t0, t1);
        let (fu, su) = engineering(u0, u1);
        let mut chart = ChartBuilder::on(&root)
            .caption(title, ("sans-serif", 20))
            .margin(12)
            .x_label_area_size(44)
            .y_label_area_size(64)
            .build_cartesian_2d(t0..t1, u0..u1)
            .map_err(plot_err)?;
        let (spt, spu) = ((t1 - t0) * ft, (u1 - u0) * fu);
        chart
            .configure_mesh()
            .x_desc(format!("simulated time t (s){st}"))
            .y_desc(format!("centre velocity (m/s){su}"))
            .x_label_formatter(&|v| tick(v * ft, spt))
            .y_label_formatter(&|v| tick(v * fu, spu))
            .draw()
            .map_err(plot_err)?;
        for k in [-1.0, 1.0] {
            let u = u_final * (1.0 + k * band);
            chart
                .draw_series(LineSeries::new(vec![(t0, u), (t1, u)], BLACK.mix(0.4)))
                .map_err(plot_err)?;
        }
        if !curve.is_empty() {
            chart
                .draw_series(LineSeries::new(curve.clone(), RED.stroke_width(2)))
                .map_err(plot_err)?
                .label("analytic")
                .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], RED));
        }
        chart
            .draw_series(LineSeries::new(pts.clone(), BLUE.stroke_width(2)))
            .map_err(plot_err)?
            .label("SPH centre velocity")
            .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLUE));
        if let Some(ts) = settle {
            chart
                .draw_series(LineSeries::new(
                    vec![(ts, u0), (ts, u1)],
                    GREEN.stroke_width(2),
                ))
                .map_err(plot_err)?
                .label(format!(
                    "settled ({}% band) at {} s",
                    percent(band),
                    log_tick(ts)
                ))
                .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], GREEN));
        }
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .position(legend_corner(
                pts.iter().chain(&curve).copied(),
                (t0, t1),
                (u0, u1),
                (false, false),
            ))
            .draw()
            .map_err(plot_err)?;
        root.present().map_err(plot_err)?;
    }
    Ok(out)
}

/// `decay.svg`: the kinetic energy over its initial value against time, with
/// the analytic exponential `exp(−rate t)`.
pub fn decay_svg(samples: &[Sample], rate: f64, title: &str) -> std::io::Result<String> {
    let mut out = String::new();
    {
        let root = SVGBackend::with_string(&mut out, (760, 480)).into_drawing_area();
        root.fill(&WHITE).map_err(plot_err)?;
        let e0 = samples.first().map_or(1.0, |s| s.kinetic_energy);
        let pts: Vec<(f64, f64)> = samples
            .iter()
            .map(|s| (s.t, s.kinetic_energy / e0))
            .filter(|p| p.1 > 0.0 && p.1.is_finite())
            .collect();
        let t0 = 0.0;
        let t1 = pts.last().map_or(1.0, |p| p.0).max(f64::MIN_POSITIVE);
        let curve: Vec<(f64, f64)> = (0..=200)
            .map(|k| {
                let t = t0 + (t1 - t0) * k as f64 / 200.0;
                (t, (-rate * t).exp())
            })
            .collect();
        let (ft, st) = engineering(t0, t1);
        let mut chart = ChartBuilder::on(&root)
            .caption(title, ("sans-serif", 20))
            .margin(12)
            .x_label_area_size(44)
            .y_label_area_size(64)
            .build_cartesian_2d(t0..t1, 0.0..1.05)
            .map_err(plot_err)?;
        let spt = (t1 - t0) * ft;
        chart
            .configure_mesh()
            .x_desc(format!("simulated time t (s){st}"))
            .y_desc("kinetic energy E(t) / E(0)")
            .x_label_formatter(&|v| tick(v * ft, spt))
            .y_label_formatter(&|v| tick(*v, 1.05))
            .draw()
            .map_err(plot_err)?;
        chart
            .draw_series(LineSeries::new(curve.clone(), RED.stroke_width(2)))
            .map_err(plot_err)?
            .label("analytic exp(−16π²νt/L²)")
            .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], RED));
        chart
            .draw_series(LineSeries::new(pts.clone(), BLUE.stroke_width(2)))
            .map_err(plot_err)?
            .label("SPH")
            .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLUE));
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .position(plotters::chart::SeriesLabelPosition::UpperRight)
            .draw()
            .map_err(plot_err)?;
        root.present().map_err(plot_err)?;
    }
    Ok(out)
}

/// A colour of the viridis-like map for `t` in `[0, 1]`.
pub fn speed_colour(t: f64) -> RGBColor {
    const STOPS: [(f64, [f64; 3]); 5] = [
        (0.0, [68.0, 1.0, 84.0]),
        (0.25, [59.0, 82.0, 139.0]),
        (0.5, [33.0, 145.0, 140.0]),
        (0.75, [94.0, 201.0, 98.0]),
        (1.0, [253.0, 231.0, 37.0]),
    ];
    let t = if t.is_finite() {
        t.clamp(0.0, 1.0)
    } else {
        0.0
    };
    let k = STOPS.iter().position(|s| s.0 >= t).unwrap_or(4).max(1);
    let (a, b) = (STOPS[k - 1], STOPS[k]);
    let w = (t - a.0) / (b.0 - a.0);
    let c = |i: usize| (a.1[i] + w * (b.1[i] - a.1[i])).round() as u8;
    RGBColor(c(0), c(1), c(2))
}

/// The most particles `particles.svg` draws (every k-th beyond it, said in
/// its title).
pub const MAX_DRAWN: usize = 20_000;

/// `particles.svg`: every fluid particle at the end of the run as a dot
/// coloured by its speed (scale on the right), the walls as black lines,
/// the domain as a grey frame.
pub fn particles_svg(sim: &Simulation, title: &str) -> std::io::Result<String> {
    let (lo, hi) = (sim.domain.min, sim.domain.max);
    let (w, h) = (hi.x - lo.x, hi.y - lo.y);
    // The plot keeps the domain's aspect ratio, within 400–1100 pixels wide.
    let width = 1000u32;
    let plot_h = ((900.0 * h / w).clamp(200.0, 1100.0)) as u32;
    let height = plot_h + 110;
    let p = &sim.particles;
    let n = p.len();
    let stride = n.div_ceil(MAX_DRAWN).max(1);
    let speeds: Vec<f64> = p.v.iter().map(|v| v.length()).collect();
    let vmax = speeds
        .iter()
        .copied()
        .filter(|v| v.is_finite())
        .fold(0.0, f64::max);
    let mut out = String::new();
    {
        let root = SVGBackend::with_string(&mut out, (width, height)).into_drawing_area();
        root.fill(&WHITE).map_err(plot_err)?;
        let (main, bar) = root.split_horizontally(width - 130);
        let (fx, sx) = engineering(lo.x, hi.x);
        let (fy, sy) = engineering(lo.y, hi.y);
        let full = if stride > 1 {
            format!("{title} (every {stride}th of {n})")
        } else {
            title.to_string()
        };
        let mut chart = ChartBuilder::on(&main)
            .caption(full, ("sans-serif", 18))
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(60)
            .build_cartesian_2d(lo.x..hi.x, lo.y..hi.y)
            .map_err(plot_err)?;
        chart
            .configure_mesh()
            .disable_mesh()
            .x_desc(format!("x (m){sx}"))
            .y_desc(format!("y (m){sy}"))
            .x_label_formatter(&|v| tick(v * fx, w * fx))
            .y_label_formatter(&|v| tick(v * fy, h * fy))
            .draw()
            .map_err(plot_err)?;
        // Dot radius: about half a spacing on screen, at least one pixel.
        let px_per_m = (width - 200) as f64 / w;
        let r = ((0.45 * sim.derived.dx * px_per_m).round() as i32).clamp(1, 8);
        chart
            .draw_series((0..n).step_by(stride).map(|i| {
                let t = if vmax > 0.0 { speeds[i] / vmax } else { 0.0 };
                Circle::new((p.x[i].x, p.x[i].y), r, speed_colour(t).filled())
            }))
            .map_err(plot_err)?;
        // The walls where they are now.
        for wall in sim.walls.surfaces() {
            for line in wall_lines(wall, lo, hi) {
                chart
                    .draw_series(LineSeries::new(line, BLACK.stroke_width(2)))
                    .map_err(plot_err)?;
            }
        }
        chart
            .draw_series(LineSeries::new(
                vec![
                    (lo.x, lo.y),
                    (hi.x, lo.y),
                    (hi.x, hi.y),
                    (lo.x, hi.y),
                    (lo.x, lo.y),
                ],
                BLACK.mix(0.3),
            ))
            .map_err(plot_err)?;
        // The speed scale.
        let (fv, sv) = engineering(0.0, vmax);
        let mut scale = ChartBuilder::on(&bar)
            .margin_top(40)
            .margin_bottom(52)
            .margin_right(12)
            .y_label_area_size(56)
            .build_cartesian_2d(0.0..1.0, 0.0..vmax.max(1e-300))
            .map_err(plot_err)?;
        scale
            .configure_mesh()
            .disable_mesh()
            .disable_x_axis()
            .y_label_style(("sans-serif", 14))
            .axis_desc_style(("sans-serif", 15))
            .y_desc(format!("speed (m/s){sv}"))
            .y_label_formatter(&|v| tick(v * fv, vmax * fv))
            .draw()
            .map_err(plot_err)?;
        let steps = 64;
        scale
            .draw_series((0..steps).map(|k| {
                let a = vmax * k as f64 / steps as f64;
                let b = vmax * (k + 1) as f64 / steps as f64;
                Rectangle::new(
                    [(0.0, a), (1.0, b)],
                    speed_colour((k as f64 + 0.5) / steps as f64).filled(),
                )
            }))
            .map_err(plot_err)?;
        root.present().map_err(plot_err)?;
    }
    Ok(out)
}

/// The wall's outline inside the domain, as polylines.
fn wall_lines(
    wall: &sph_boundary::BoundarySurface,
    lo: glam::DVec2,
    hi: glam::DVec2,
) -> Vec<Vec<(f64, f64)>> {
    let at = |p: glam::DVec2| {
        let q = wall.to_world(p);
        (q.x, q.y)
    };
    match &wall.shape {
        Shape::HalfPlane(pl) => {
            // The line through the point along the tangent, clipped to the
            // domain's box by its parameter range.
            let p0 = wall.to_world(pl.point);
            let t = wall.to_world(pl.point + glam::DVec2::new(-pl.normal.y, pl.normal.x)) - p0;
            let (mut a, mut b) = (f64::NEG_INFINITY, f64::INFINITY);
            for k in 0..2 {
                let (o, d, l, u) = (p0[k], t[k], lo[k], hi[k]);
                if d.abs() < 1e-300 {
                    if o < l || o > u {
                        return vec![];
                    }
                } else {
                    let (s0, s1) = ((l - o) / d, (u - o) / d);
                    a = a.max(s0.min(s1));
                    b = b.min(s0.max(s1));
                }
            }
            if a > b {
                return vec![];
            }
            let (q0, q1) = (p0 + t * a, p0 + t * b);
            vec![vec![(q0.x, q0.y), (q1.x, q1.y)]]
        }
        Shape::Circle(c) => vec![
            (0..=128)
                .map(|k| {
                    let th = std::f64::consts::TAU * k as f64 / 128.0;
                    at(c.center + c.radius * glam::DVec2::new(th.cos(), th.sin()))
                })
                .collect(),
        ],
        Shape::Box(b) => vec![
            [
                b.min,
                glam::DVec2::new(b.max.x, b.min.y),
                b.max,
                glam::DVec2::new(b.min.x, b.max.y),
                b.min,
            ]
            .into_iter()
            .map(at)
            .collect(),
        ],
        Shape::Polygon(poly) => {
            let v = poly.vertices();
            vec![v.iter().chain(v.first()).map(|&p| at(p)).collect()]
        }
        Shape::Polyline(line) => vec![line.vertices().iter().map(|&p| at(p)).collect()],
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn axes_read_in_engineering_notation() {
        assert_eq!(engineering(0.0, 1.25e-5), (1e6, " ×10⁻⁶".to_string()));
        assert_eq!(engineering(-2.0, 800.0), (1.0, String::new()));
        assert_eq!(engineering(0.0, 2.0e-3).1, " ×10⁻³");
        assert_eq!(engineering(0.0, 4.0e4).1, " ×10³");
        assert_eq!(tick(1.8, 2.0), "1.8");
        assert_eq!(tick(12.0, 12.5), "12");
        assert_eq!(tick(0.25, 2.5), "0.2");
        assert_eq!(tick(0.25, 0.9), "0.25");
        assert_eq!(tick(-0.0001, 1.0), "0.0");
        assert_eq!(tick(250.0, 900.0), "250");
        assert_eq!(log_tick(0.5), "0.5");
        assert_eq!(log_tick(20.0), "20");
        assert_eq!(log_tick(2e-5), "2e-5");
        assert_eq!(log_tick(0.002), "0.002");
        assert_eq!(log_tick(1.5e5), "1.5e5");
    }

    #[test]
    fn the_legend_goes_where_the_data_are_not() {
        // Points along the diagonal leave the upper left corner free.
        let diag = (0..50).map(|k| (k as f64, k as f64));
        assert_eq!(
            legend_corner(diag, (0.0, 49.0), (0.0, 49.0), (false, false)),
            SeriesLabelPosition::UpperLeft
        );
        // A channel profile (an arch) leaves the upper corners empty: at
        // 30% of the width from either side it is below 84% of its peak.
        let arch = (0..50).map(|k| (k as f64, k as f64 * (49.0 - k as f64)));
        let pos = legend_corner(arch, (0.0, 49.0), (0.0, 600.0), (false, false));
        assert_eq!(pos, SeriesLabelPosition::UpperRight);
        // Data high on the right leave the upper left.
        let ramp = (0..50).map(|k| (k as f64, (k as f64).powi(3)));
        let pos = legend_corner(ramp, (0.0, 49.0), (0.0, 49f64.powi(3)), (false, false));
        assert_eq!(pos, SeriesLabelPosition::UpperLeft);
    }

    #[test]
    fn the_speed_scale_runs_from_dark_to_bright() {
        let lum = |c: RGBColor| 0.3 * c.0 as f64 + 0.59 * c.1 as f64 + 0.11 * c.2 as f64;
        let mut last = -1.0;
        for k in 0..=20 {
            let l = lum(speed_colour(k as f64 / 20.0));
            assert!(l > last, "{k}");
            last = l;
        }
        assert_eq!(speed_colour(f64::NAN), speed_colour(0.0));
    }
}
