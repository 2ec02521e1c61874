//! `cargo xtask timestep`: the transient error of each viscous scheme
//! against the time-step size, and its observed order.
//!
//! Each run of the scene goes to the same time `t` with the step scaled by
//! the time-step rule's `cfl` (the implicit schemes have no viscous limit,
//! so the acoustic limit, proportional to `cfl`, sets the step). Two
//! errors are reported, both RMS over the particles and relative to the
//! analytic peak: against a run of the same scene with a step eight times
//! finer than the finest in the study (Crank–Nicolson; this isolates the
//! time discretisation, so its slope is the scheme's order), and against
//! the analytic transient (which adds the spatial error, the floor a finer
//! step cannot go below). The explicit scheme, whose step its stability
//! limit fixes, is one point for comparison.

use sph_run::Scene;
use sph_run::reference::Analytic;
use sph_run::scene::ViscousScheme;
use sph_run::sim::Simulation;
use std::fmt::Write as _;
use std::path::Path;
use std::time::Instant;

/// One run of the study.
#[derive(Debug, Clone)]
pub struct StudyRow {
    /// Viscous scheme.
    pub scheme: ViscousScheme,
    /// Time-step rule `cfl`.
    pub cfl: f64,
    /// Steps to `t`.
    pub steps: u64,
    /// Mean step `t / steps` (s).
    pub dt: f64,
    /// RMS velocity difference from the fine-step reference run, over the
    /// analytic peak.
    pub error_vs_reference: f64,
    /// RMS difference from the analytic transient, over the analytic peak.
    pub error_vs_analytic: f64,
    /// Wall-clock time of the run (s).
    pub wall_time: f64,
}

/// The study's result: its rows and each implicit scheme's observed order.
#[derive(Debug, Clone)]
pub struct Study {
    /// Simulated time every run goes to (s).
    pub time: f64,
    /// Fluid particles.
    pub particles: usize,
    /// The runs.
    pub rows: Vec<StudyRow>,
    /// `(scheme, order)` from the least-squares slope of
    /// `ln error_vs_reference` against `ln dt`.
    pub orders: Vec<(ViscousScheme, Option<f64>)>,
}

fn run_to(scene: &Scene, t: f64) -> Result<(Simulation, f64), String> {
    let t0 = Instant::now();
    let mut sim = Simulation::new(scene).map_err(|e| e.to_string())?;
    let eps = 1e-12 * t;
    while sim.time < t - eps {
        sim.step(t).map_err(|e| e.to_string())?;
    }
    Ok((sim, t0.elapsed().as_secs_f64()))
}

/// Runs the study of `scene` (it needs a velocity reference and laminar
/// viscosity) at time `t` for the implicit `schemes` over the `cfls`.
pub fn study(
    scene: &Scene,
    schemes: &[ViscousScheme],
    cfls: &[f64],
    t: f64,
) -> Result<Study, String> {
    let Some(nu) = scene.viscosity.laminar_nu() else {
        return Err("the time-step study needs `viscosity: laminar(nu: ...)`".into());
    };
    let reference = Analytic::resolved(scene, nu)
        .filter(|r| r.is_flow())
        .ok_or("the time-step study needs a velocity reference (poiseuille or couette)")?;
    let scale = reference.scale();
    let finest = cfls.iter().copied().fold(f64::INFINITY, f64::min);
    if !(finest > 0.0 && finest.is_finite()) {
        return Err("--cfl needs positive values".into());
    }
    let mut fine = scene.clone();
    fine.viscous_scheme = ViscousScheme::CrankNicolson;
    fine.timestep.cfl = finest / 8.0;
    let (fine_sim, _) = run_to(&fine, t)?;
    // Particle by particle through their ids: runs of different lengths
    // reorder their particles at different times.
    let v_ref = fine_sim.particles.in_id_order(&fine_sim.particles.v);
    let measure = |scheme: ViscousScheme, cfl: f64| -> Result<StudyRow, String> {
        let mut s = scene.clone();
        s.viscous_scheme = scheme;
        s.timestep.cfl = cfl;
        let (sim, wall_time) = run_to(&s, t)?;
        let p = &sim.particles;
        let n = p.len() as f64;
        let (mut e_ref, mut e_an) = (0.0, 0.0);
        for ((x, v), v0) in p
            .in_id_order(&p.x)
            .iter()
            .zip(&p.in_id_order(&p.v))
            .zip(&v_ref)
        {
            e_ref += ((*v - *v0).length() / scale).powi(2);
            let u = reference.velocity(x.y, sim.time).unwrap_or(f64::NAN);
            e_an += ((v.x - u) / scale).powi(2) + (v.y / scale).powi(2);
        }
        Ok(StudyRow {
            scheme,
            cfl,
            steps: sim.steps,
            dt: sim.time / sim.steps.max(1) as f64,
            error_vs_reference: (e_ref / n).sqrt(),
            error_vs_analytic: (e_an / n).sqrt(),
            wall_time,
        })
    };
    let mut rows = Vec::new();
    for &scheme in schemes {
        for &cfl in cfls {
            rows.push(measure(scheme, cfl)?);
        }
    }
    let orders = schemes
        .iter()
        .map(|&scheme| {
            let pts: Vec<(f64, f64)> = rows
                .iter()
                .filter(|r| r.scheme == scheme)
                .map(|r| (r.dt, r.error_vs_reference))
                .collect();
            (scheme, sph_run::fit::observed_order(&pts))
        })
        .collect();
    // The explicit baseline at its own (stability-limited) step.
    rows.push(measure(ViscousScheme::Explicit, scene.timestep.cfl)?);
    Ok(Study {
        time: t,
        particles: fine_sim.particles.len(),
        rows,
        orders,
    })
}

/// Writes `timestep.csv` and `timestep.md` into `out`.
pub fn write(study: &Study, out: &Path) -> Result<(), String> {
    std::fs::create_dir_all(out).map_err(|e| format!("{}: {e}", out.display()))?;
    let mut csv =
        String::from("scheme,cfl,steps,dt,error_vs_reference,error_vs_analytic,wall_time\n");
    for r in &study.rows {
        let _ = writeln!(
            csv,
            "{},{},{},{:e},{:e},{:e},{}",
            r.scheme.name(),
            r.cfl,
            r.steps,
            r.dt,
            r.error_vs_reference,
            r.error_vs_analytic,
            r.wall_time
        );
    }
    let mut md = String::new();
    let _ = writeln!(
        md,
        "# Transient error against the time step\n\n{} particles, compared at t = {} s. Errors are RMS over the particles, relative to the analytic peak: against a Crank–Nicolson run with a step eight times finer than the finest here (the time-discretisation error alone), and against the analytic transient (with the spatial error, the floor).\n\n| scheme | cfl | steps | dt (s) | error vs fine step | error vs analytic | wall time (s) |\n|---|---|---|---|---|---|---|",
        study.particles, study.time
    );
    for r in &study.rows {
        let _ = writeln!(
            md,
            "| {} | {} | {} | {:.3e} | {:.3e} | {:.3e} | {:.3} |",
            r.scheme.name(),
            r.cfl,
            r.steps,
            r.dt,
            r.error_vs_reference,
            r.error_vs_analytic,
            r.wall_time
        );
    }
    let _ = writeln!(md, "\n| scheme | observed order in dt |\n|---|---|");
    for (s, o) in &study.orders {
        let _ = writeln!(
            md,
            "| {} | {} |",
            s.name(),
            o.map_or("–".into(), |o| format!("{o:.2}"))
        );
    }
    let _ = writeln!(
        md,
        "\nTo pick a step for a wanted accuracy: the error against the fine step scales as `dt^p` with the order above; the explicit scheme's step is fixed by its stability limit `0.125 h²/ν`."
    );
    for (name, text) in [("timestep.csv", csv), ("timestep.md", md)] {
        sph_run::output::write_atomic(&out.join(name), text.as_bytes())
            .map_err(|e| format!("{}: {e}", out.join(name).display()))?;
    }
    Ok(())
}
