//! Output files, each written whole or not at all (write a temporary file
//! in the same folder, then rename it over the target).

use crate::probes::{Bin, Sample};
use crate::sim::Simulation;
use plotters::prelude::*;
use std::fmt::Write as _;
use std::io::Write as _;
use std::path::{Path, PathBuf};

/// Writes `bytes` to `path` atomically.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    let dir = path.parent().unwrap_or(Path::new("."));
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "out".into());
    let tmp = dir.join(format!(".{name}.tmp-{}", std::process::id()));
    fault_point();
    let written = std::fs::File::create(&tmp).and_then(|mut f| {
        f.write_all(bytes)?;
        f.sync_all()
    });
    // A failed write (a full disk) leaves no partial temporary behind.
    written
        .and_then(|()| std::fs::rename(&tmp, path))
        .inspect_err(|_| {
            let _ = std::fs::remove_file(&tmp);
        })
}

/// Test hook: with `SPH_TEST_ABORT_AT_WRITE=k` in the environment the
/// process aborts (as a `kill -9` would end it) at the `k`-th atomic write
/// (from 0), so tests can stop a run at every write point in turn.
fn fault_point() {
    use std::sync::atomic::{AtomicUsize, Ordering};
    static WRITES: AtomicUsize = AtomicUsize::new(0);
    static AT: std::sync::OnceLock<Option<usize>> = std::sync::OnceLock::new();
    let at = AT.get_or_init(|| {
        std::env::var("SPH_TEST_ABORT_AT_WRITE")
            .ok()
            .and_then(|v| v.parse().ok())
    });
    if let Some(k) = at
        && WRITES.fetch_add(1, Ordering::SeqCst) == *k
    {
        std::process::abort();
    }
}

/// Creates the output folder and proves it writable, before any work.
pub fn prepare_dir(dir: &Path) -> std::io::Result<()> {
    std::fs::create_dir_all(dir)?;
    let probe = dir.join(format!(".write-test-{}", std::process::id()));
    std::fs::write(&probe, b"")?;
    std::fs::remove_file(&probe)
}

fn num(v: f64) -> String {
    if v.is_finite() {
        format!("{v:e}")
    } else {
        String::new()
    }
}

/// `profile.csv`: `y,u_mean,count`, plus `u_analytic` when a reference exists.
pub fn profile_csv(bins: &[Bin], analytic: Option<&dyn Fn(f64) -> f64>) -> String {
    let mut s = String::from("y,u_mean,count");
    if analytic.is_some() {
        s.push_str(",u_analytic");
    }
    s.push('\n');
    for b in bins {
        let _ = write!(s, "{},{},{}", num(b.y), num(b.u_mean), b.count);
        if let Some(f) = analytic {
            let _ = write!(s, ",{}", num(f(b.y)));
        }
        s.push('\n');
    }
    s
}

/// `pressure.csv`: `y,p_mean,count`, plus `p_analytic` with a hydrostatic
/// reference.
pub fn pressure_csv(bins: &[Bin], analytic: Option<&dyn Fn(f64) -> f64>) -> String {
    let mut s = String::from("y,p_mean,count");
    if analytic.is_some() {
        s.push_str(",p_analytic");
    }
    s.push('\n');
    for b in bins {
        let _ = write!(s, "{},{},{}", num(b.y), num(b.p_mean), b.count);
        if let Some(f) = analytic {
            let _ = write!(s, ",{}", num(f(b.y)));
        }
        s.push('\n');
    }
    s
}

/// `wall_forces.csv`: `t,wall,fx,fy,torque`, the load the liquid puts on
/// each wall at each sample (N/m and N·m/m per metre of depth).
pub fn wall_forces_csv(series: &[crate::run::WallSample]) -> String {
    let mut s = String::from("t,wall,fx,fy,torque\n");
    for x in series {
        let t = &x.t;
        for (w, l) in x.loads.total().iter().enumerate() {
            let _ = writeln!(
                s,
                "{},{w},{},{},{}",
                num(*t),
                num(l.force[0]),
                num(l.force[1]),
                num(l.torque)
            );
        }
    }
    s
}

/// `timeseries.csv`: `t,u_centre,kinetic_energy,max_density_deviation`.
pub fn timeseries_csv(samples: &[Sample]) -> String {
    let mut s = String::from("t,u_centre,kinetic_energy,max_density_deviation\n");
    for x in samples {
        let _ = writeln!(
            s,
            "{},{},{},{}",
            num(x.t),
            num(x.u_centre),
            num(x.kinetic_energy),
            num(x.max_density_deviation)
        );
    }
    s
}

/// `particles.csv`: `id,x,y,vx,vy,rho,p,m`, one row per fluid particle.
pub fn particles_csv(sim: &Simulation) -> String {
    let p = &sim.particles;
    let mut s = String::with_capacity(p.len() * 120);
    s.push_str("id,x,y,vx,vy,rho,p,m\n");
    for i in 0..p.len() {
        let _ = writeln!(
            s,
            "{},{:e},{:e},{:e},{:e},{:e},{:e},{:e}",
            p.id[i],
            p.x[i].x,
            p.x[i].y,
            p.v[i].x,
            p.v[i].y,
            p.rho[i],
            sim.pressure(i),
            p.m[i]
        );
    }
    s
}

fn plot_err<E: std::fmt::Debug>(e: E) -> std::io::Error {
    std::io::Error::other(format!("plotting failed: {e:?}"))
}

fn range(values: impl Iterator<Item = f64>) -> (f64, f64) {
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

/// `profile.svg`: mean axial velocity against position across the channel,
/// with the analytic curve when there is one.
pub fn profile_svg(
    bins: &[Bin],
    analytic: Option<&dyn Fn(f64) -> f64>,
    title: &str,
) -> std::io::Result<String> {
    let mut out = String::new();
    {
        let root = SVGBackend::with_string(&mut out, (720, 480)).into_drawing_area();
        root.fill(&WHITE).map_err(plot_err)?;
        let pts: Vec<(f64, f64)> = bins
            .iter()
            .filter(|b| b.u_mean.is_finite())
            .map(|b| (b.y, b.u_mean))
            .collect();
        let (y0, y1) = range(bins.iter().map(|b| b.y));
        let curve: Vec<(f64, f64)> = analytic
            .map(|f| {
                (0..=200)
                    .map(|k| {
                        let y = y0 + (y1 - y0) * k as f64 / 200.0;
                        (y, f(y))
                    })
                    .collect()
            })
            .unwrap_or_default();
        let (u0, u1) = range(
            pts.iter()
                .map(|p| p.1)
                .chain(curve.iter().map(|p| p.1))
                .chain([0.0]),
        );
        let mut chart = ChartBuilder::on(&root)
            .caption(title, ("sans-serif", 20))
            .margin(12)
            .x_label_area_size(44)
            .y_label_area_size(72)
            .build_cartesian_2d(y0..y1, u0..u1)
            .map_err(plot_err)?;
        chart
            .configure_mesh()
            .x_desc("y across the channel (m)")
            .y_desc("mean axial velocity u (m/s)")
            .x_label_formatter(&|v| format!("{v:.2e}"))
            .y_label_formatter(&|v| format!("{v:.2e}"))
            .draw()
            .map_err(plot_err)?;
        if !curve.is_empty() {
            chart
                .draw_series(LineSeries::new(curve, RED.stroke_width(2)))
                .map_err(plot_err)?
                .label("analytic")
                .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], RED));
        }
        chart
            .draw_series(LineSeries::new(pts.clone(), BLUE.stroke_width(1)))
            .map_err(plot_err)?;
        chart
            .draw_series(pts.iter().map(|p| Circle::new(*p, 3, BLUE.filled())))
            .map_err(plot_err)?
            .label("SPH, central slab")
            .legend(|(x, y)| Circle::new((x + 10, y), 3, BLUE.filled()));
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.8))
            .border_style(BLACK)
            .position(SeriesLabelPosition::LowerMiddle)
            .draw()
            .map_err(plot_err)?;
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
        let root = SVGBackend::with_string(&mut out, (720, 480)).into_drawing_area();
        root.fill(&WHITE).map_err(plot_err)?;
        let pts: Vec<(f64, f64)> = samples
            .iter()
            .filter(|s| s.u_centre.is_finite())
            .map(|s| (s.t, s.u_centre))
            .collect();
        let (t0, t1) = range(pts.iter().map(|p| p.0).chain([0.0]));
        let curve: Vec<(f64, f64)> = analytic
            .map(|f| {
                (0..=200)
                    .map(|k| {
                        let t = t1.max(0.0) * k as f64 / 200.0;
                        (t, f(t))
                    })
                    .collect()
            })
            .unwrap_or_default();
        let u_final = pts.last().map(|p| p.1).unwrap_or(0.0);
        let (u0, u1) = range(
            pts.iter()
                .map(|p| p.1)
                .chain(curve.iter().map(|p| p.1))
                .chain([0.0, u_final * (1.0 + band)]),
        );
        let mut chart = ChartBuilder::on(&root)
            .caption(title, ("sans-serif", 20))
            .margin(12)
            .x_label_area_size(44)
            .y_label_area_size(72)
            .build_cartesian_2d(t0..t1, u0..u1)
            .map_err(plot_err)?;
        chart
            .configure_mesh()
            .x_desc("simulated time t (s)")
            .y_desc("centre velocity (m/s)")
            .x_label_formatter(&|v| format!("{v:.2e}"))
            .y_label_formatter(&|v| format!("{v:.2e}"))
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
                .draw_series(LineSeries::new(curve, RED.stroke_width(2)))
                .map_err(plot_err)?
                .label("analytic")
                .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], RED));
        }
        chart
            .draw_series(LineSeries::new(pts, BLUE.stroke_width(2)))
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
                .label(format!("settled ({:.0}% band) at {ts:.3e} s", band * 100.0))
                .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], GREEN));
        }
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.8))
            .border_style(BLACK)
            .position(SeriesLabelPosition::LowerRight)
            .draw()
            .map_err(plot_err)?;
        root.present().map_err(plot_err)?;
    }
    Ok(out)
}

/// VTK frames for ParaView: one binary `.vtu` (raw appended data) per frame
/// under `vtk/` and a `particles.pvd` collection listing them.
pub struct VtkSeries {
    dir: PathBuf,
    frames: Vec<(f64, String)>,
}

impl VtkSeries {
    /// A series written into `out/vtk/`, continuing `frames` (empty for a
    /// new run).
    pub fn new(out: &Path, frames: Vec<(f64, String)>) -> std::io::Result<Self> {
        let dir = out.join("vtk");
        std::fs::create_dir_all(&dir)?;
        Ok(Self { dir, frames })
    }

    /// The frames written so far: (time, file relative to the output folder).
    pub fn frames(&self) -> &[(f64, String)] {
        &self.frames
    }

    /// Writes the current state as the next frame and rewrites the `.pvd`.
    pub fn write_frame(&mut self, sim: &Simulation) -> std::io::Result<()> {
        let name = format!("frame_{:05}.vtu", self.frames.len());
        write_atomic(&self.dir.join(&name), &vtu(sim))?;
        self.frames.push((sim.time, format!("vtk/{name}")));
        let mut pvd = String::from(
            "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"1.0\" byte_order=\"LittleEndian\">\n<Collection>\n",
        );
        for (t, f) in &self.frames {
            let _ = writeln!(pvd, "<DataSet timestep=\"{t:e}\" part=\"0\" file=\"{f}\"/>");
        }
        pvd.push_str("</Collection>\n</VTKFile>\n");
        let parent = self.dir.parent().unwrap_or(Path::new("."));
        write_atomic(&parent.join("particles.pvd"), pvd.as_bytes())
    }
}

/// A `.vtu` of the particles as vertices, with velocity, density, pressure
/// and mass, in raw appended binary (UInt64 block headers).
fn vtu(sim: &Simulation) -> Vec<u8> {
    let p = &sim.particles;
    let n = p.len();
    let mut arrays: Vec<(&str, usize, Vec<u8>, &str)> = Vec::new();
    let mut pts = Vec::with_capacity(n * 24);
    for x in &p.x {
        for c in [x.x, x.y, 0.0] {
            pts.extend_from_slice(&c.to_le_bytes());
        }
    }
    let mut vel = Vec::with_capacity(n * 24);
    for v in &p.v {
        for c in [v.x, v.y, 0.0] {
            vel.extend_from_slice(&c.to_le_bytes());
        }
    }
    let f64s = |xs: &[f64]| xs.iter().flat_map(|v| v.to_le_bytes()).collect::<Vec<u8>>();
    let conn: Vec<u8> = (0..n as i64).flat_map(|i| i.to_le_bytes()).collect();
    let offs: Vec<u8> = (1..=n as i64).flat_map(|i| i.to_le_bytes()).collect();
    let types: Vec<u8> = vec![1u8; n]; // VTK_VERTEX
    arrays.push(("Points", 3, pts, "Float64"));
    arrays.push(("velocity", 3, vel, "Float64"));
    arrays.push(("density", 1, f64s(&p.rho), "Float64"));
    arrays.push(("pressure", 1, f64s(&sim.pressures()), "Float64"));
    arrays.push(("mass", 1, f64s(&p.m), "Float64"));
    arrays.push(("connectivity", 1, conn, "Int64"));
    arrays.push(("offsets", 1, offs, "Int64"));
    arrays.push(("types", 1, types, "UInt8"));
    let mut offset = 0usize;
    let mut tags = Vec::new();
    for (name, comps, data, ty) in &arrays {
        tags.push(format!(
            "<DataArray type=\"{ty}\" Name=\"{name}\" NumberOfComponents=\"{comps}\" format=\"appended\" offset=\"{offset}\"/>"
        ));
        offset += 8 + data.len();
    }
    let mut xml = String::new();
    let _ = write!(
        xml,
        "<?xml version=\"1.0\"?>\n<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\">\n<UnstructuredGrid>\n<Piece NumberOfPoints=\"{n}\" NumberOfCells=\"{n}\">\n<Points>{}</Points>\n<PointData>{}{}{}{}</PointData>\n<Cells>{}{}{}</Cells>\n</Piece>\n</UnstructuredGrid>\n<AppendedData encoding=\"raw\">\n_",
        tags[0], tags[1], tags[2], tags[3], tags[4], tags[5], tags[6], tags[7]
    );
    let mut bytes = xml.into_bytes();
    for (_, _, data, _) in &arrays {
        bytes.extend_from_slice(&(data.len() as u64).to_le_bytes());
        bytes.extend_from_slice(data);
    }
    bytes.extend_from_slice(b"\n</AppendedData>\n</VTKFile>\n");
    bytes
}
