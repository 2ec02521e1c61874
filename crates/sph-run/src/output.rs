//! The contents of a run's output files: the profiles, time series and
//! wall loads as CSV, the particles as CSV and as VTK frames.

use crate::probes::{Bin, Sample};
use crate::sim::Simulation;
use std::fmt::Write as _;

pub use crate::writer::write_atomic;

fn num(v: f64) -> String {
    if v.is_finite() {
        format!("{v:e}")
    } else {
        String::new()
    }
}

/// `profile.csv`: `y,u_mean,count`, plus `u_analytic` when a reference exists.
pub fn profile_csv(bins: &[Bin], analytic: Option<&dyn Fn(f64) -> f64>, coord: &str) -> String {
    let mut s = format!("{coord},u_mean,count");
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
pub fn pressure_csv(bins: &[Bin], analytic: Option<&dyn Fn(f64) -> f64>, coord: &str) -> String {
    let mut s = format!("{coord},p_mean,count");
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

/// `wall_forces.csv`: `t,wall,fx,fy,torque,impulse_x,impulse_y,angular_impulse`:
/// the load the liquid puts on each wall at each sample, instantaneous (N/m
/// and N·m/m per metre of depth), and its integral from the run's start to
/// the sample (N·s/m and N·m·s/m). The difference of two rows' integrals
/// over the time between them is the exact mean load over that interval.
pub fn wall_forces_csv(series: &[crate::probes::WallSample]) -> String {
    let mut s = String::from("t,wall,fx,fy,torque,impulse_x,impulse_y,angular_impulse\n");
    for x in series {
        let t = &x.t;
        let integrals = x.impulses.total();
        for (w, (l, j)) in x.loads.total().iter().zip(&integrals).enumerate() {
            let _ = writeln!(
                s,
                "{},{w},{},{},{},{},{},{}",
                num(*t),
                num(l.force[0]),
                num(l.force[1]),
                num(l.torque),
                num(j.force[0]),
                num(j.force[1]),
                num(j.torque)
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

/// `particles.csv`: `id,x,y,vx,vy,rho,p,m`, one row per liquid particle
/// (the buffer bands of open boundaries left out), in storage order.
pub fn particles_csv(sim: &Simulation) -> String {
    let p = &sim.particles;
    let mut s = String::with_capacity(p.len() * 120);
    s.push_str("id,x,y,vx,vy,rho,p,m\n");
    for i in (0..p.len()).filter(|&i| p.zone[i] == sph_core::Zone::Fluid) {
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

/// A `particles.pvd` collection listing the VTK frames `frames` (time,
/// file relative to the output folder).
pub fn pvd(frames: &[(f64, String)]) -> String {
    let mut pvd = String::from(
        "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"1.0\" byte_order=\"LittleEndian\">\n<Collection>\n",
    );
    for (t, f) in frames {
        let _ = writeln!(pvd, "<DataSet timestep=\"{t:e}\" part=\"0\" file=\"{f}\"/>");
    }
    pvd.push_str("</Collection>\n</VTKFile>\n");
    pvd
}

/// A `.vtu` of the particles as vertices, with velocity, density, pressure
/// and mass, in raw appended binary (UInt64 block headers).
pub fn vtu(sim: &Simulation) -> Vec<u8> {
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
