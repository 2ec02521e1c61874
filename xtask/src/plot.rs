//! Line charts for study reports (SVG), labelled like a run's figures
//! (`sph_run::plots`): engineering notation on linear axes, every tick
//! labelled on log axes, the legend in the emptiest corner.

use plotters::coord::combinators::BindKeyPoints;
use plotters::prelude::*;
use sph_run::plots::{engineering, legend_place, log_tick, tick};

/// One named series of points.
pub type Series = (String, Vec<(f64, f64)>);

const COLORS: [RGBColor; 8] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(23, 190, 207),
];

fn bounds(series: &[Series], axis: usize, log: bool) -> (f64, f64) {
    let vals = series
        .iter()
        .flat_map(|s| s.1.iter())
        .map(|p| if axis == 0 { p.0 } else { p.1 });
    let vals: Vec<f64> = vals
        .filter(|v| v.is_finite() && (!log || *v > 0.0))
        .collect();
    let lo = vals.iter().cloned().fold(f64::INFINITY, f64::min);
    let hi = vals.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
    if !lo.is_finite() {
        return (if log { 1.0 } else { 0.0 }, if log { 10.0 } else { 1.0 });
    }
    if log {
        (lo / 1.3, hi * 1.3)
    } else if hi - lo <= 1e-300 {
        (lo - 1.0, hi + 1.0)
    } else {
        let pad = 0.05 * (hi - lo);
        (lo - pad, hi + pad)
    }
}

/// The labelled ticks of a log axis over `[lo, hi]`: 1, 2 and 5 times each
/// power of ten inside it, or every digit where that gives fewer than
/// three; and the light mesh lines, every digit.
pub fn log_keys(lo: f64, hi: f64) -> (Vec<f64>, Vec<f64>) {
    let of = |mantissas: &[f64]| -> Vec<f64> {
        if !(lo > 0.0 && hi > lo && lo.is_finite() && hi.is_finite()) {
            return Vec::new();
        }
        let (k0, k1) = (lo.log10().floor() as i32, hi.log10().ceil() as i32);
        (k0..=k1)
            .flat_map(|k| mantissas.iter().map(move |m| m * 10f64.powi(k)))
            .filter(|v| *v >= lo && *v <= hi)
            .collect()
    };
    let digits: Vec<f64> = (1..10).map(f64::from).collect();
    let mut bold = of(&[1.0, 2.0, 5.0]);
    if bold.len() < 3 {
        bold = of(&digits);
    }
    (bold, of(&digits))
}

/// A line chart with markers, one line per series, as SVG text.
pub fn chart(
    title: &str,
    x_desc: &str,
    y_desc: &str,
    series: &[Series],
    log_x: bool,
    log_y: bool,
) -> Result<String, String> {
    let mut out = String::new();
    {
        let root = SVGBackend::with_string(&mut out, (760, 500)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| e.to_string())?;
        let (x0, x1) = bounds(series, 0, log_x);
        let (y0, mut y1) = bounds(series, 1, log_y);
        // The legend's box: about 20 px per entry on a plot of about 430.
        let legend_h = ((series.len() as f64 * 20.0 + 16.0) / 430.0).min(0.6);
        let (mut corner, covered) = legend_place(
            series.iter().flat_map(|s| s.1.iter().copied()),
            (x0, x1),
            (y0, y1),
            (log_x, log_y),
            (0.32, legend_h),
        );
        if covered > 0 {
            // No corner is free: raise the top so the data stay below the
            // legend, which goes upper right.
            y1 = if log_y {
                y0 * (y1 / y0).powf(1.0 / (1.0 - legend_h))
            } else {
                y0 + (y1 - y0) / (1.0 - legend_h)
            };
            corner = SeriesLabelPosition::UpperRight;
        }
        let (fx, sx) = if log_x {
            (1.0, String::new())
        } else {
            engineering(x0, x1)
        };
        let (fy, sy) = if log_y {
            (1.0, String::new())
        } else {
            engineering(y0, y1)
        };
        let (spx, spy) = ((x1 - x0) * fx, (y1 - y0) * fy);
        let x_label = |v: &f64| {
            if log_x {
                log_tick(*v)
            } else {
                tick(v * fx, spx)
            }
        };
        let y_label = |v: &f64| {
            if log_y {
                log_tick(*v)
            } else {
                tick(v * fy, spy)
            }
        };
        macro_rules! draw {
            ($chart:expr) => {{
                let mut chart = $chart;
                chart
                    .configure_mesh()
                    .x_desc(format!("{x_desc}{sx}"))
                    .y_desc(format!("{y_desc}{sy}"))
                    .x_labels(12)
                    .y_labels(12)
                    .x_label_formatter(&x_label)
                    .y_label_formatter(&y_label)
                    .draw()
                    .map_err(|e| e.to_string())?;
                for (k, (name, pts)) in series.iter().enumerate() {
                    let color = COLORS[k % COLORS.len()];
                    let pts: Vec<(f64, f64)> = pts
                        .iter()
                        .cloned()
                        .filter(|p| {
                            p.0.is_finite()
                                && p.1.is_finite()
                                && (!log_x || p.0 > 0.0)
                                && (!log_y || p.1 > 0.0)
                        })
                        .collect();
                    chart
                        .draw_series(LineSeries::new(pts.clone(), color.stroke_width(2)))
                        .map_err(|e| e.to_string())?
                        .label(name.clone())
                        .legend(move |(x, y)| {
                            PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(2))
                        });
                    chart
                        .draw_series(pts.iter().map(|p| Circle::new(*p, 3, color.filled())))
                        .map_err(|e| e.to_string())?;
                }
                chart
                    .configure_series_labels()
                    .background_style(WHITE.mix(0.85))
                    .border_style(BLACK)
                    .position(corner.clone())
                    .draw()
                    .map_err(|e| e.to_string())?;
            }};
        }
        macro_rules! builder {
            () => {
                ChartBuilder::on(&root)
                    .caption(title, ("sans-serif", 20))
                    .margin(12)
                    .x_label_area_size(44)
                    .y_label_area_size(80)
            };
        }
        let (bx, lx) = log_keys(x0, x1);
        let (by, ly) = log_keys(y0, y1);
        let log_range = |a: f64, b: f64, bold: Vec<f64>, light: Vec<f64>| {
            (a..b)
                .log_scale()
                .with_key_points(bold)
                .with_light_points(light)
        };
        match (log_x, log_y) {
            (false, false) => draw!(
                builder!()
                    .build_cartesian_2d(x0..x1, y0..y1)
                    .map_err(|e| e.to_string())?
            ),
            (true, false) => draw!(
                builder!()
                    .build_cartesian_2d(log_range(x0, x1, bx, lx), y0..y1)
                    .map_err(|e| e.to_string())?
            ),
            (false, true) => draw!(
                builder!()
                    .build_cartesian_2d(x0..x1, log_range(y0, y1, by, ly))
                    .map_err(|e| e.to_string())?
            ),
            (true, true) => draw!(
                builder!()
                    .build_cartesian_2d(log_range(x0, x1, bx, lx), log_range(y0, y1, by, ly))
                    .map_err(|e| e.to_string())?
            ),
        }
        root.present().map_err(|e| e.to_string())?;
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn log_axes_get_labelled_ticks() {
        // Over a decade and a half: 1, 2, 5 of each power of ten.
        let (bold, light) = log_keys(250.0, 3500.0);
        assert_eq!(bold, vec![500.0, 1000.0, 2000.0]);
        assert_eq!(light.len(), 10);
        // Within less than a decade: every digit.
        let (bold, _) = log_keys(0.031, 0.089);
        assert_eq!(bold.len(), 5);
        assert!((bold[0] - 0.04).abs() < 1e-15);
        assert!(log_keys(-1.0, 2.0).0.is_empty());
    }
}
