//! What `sph check` reports of a scene before it runs: the quantities
//! derived from it (particle count, spacing, smoothing length, mass,
//! viscosity, time-step limits, predicted steps, reference scales), as the
//! text the command prints and as one structured record.

use crate::sim::{Derived, Simulation};
use serde::Serialize;

/// A scene's check: the record [`describe`] prints, for callers that read
/// the numbers rather than the text (the Python bindings' `check()`).
#[derive(Debug, Clone, Serialize)]
pub struct Report {
    /// The scene's name.
    pub scene: String,
    /// Its description.
    pub description: String,
    /// The quantities derived from the scene.
    pub derived: Derived,
    /// The viscosity in words, with its coefficients.
    pub viscosity: String,
    /// The wall model in words (`None` without walls).
    pub wall_model: Option<String>,
    /// The density scheme and integrator in words.
    pub density: String,
    /// The kernel's name.
    pub kernel: String,
    /// The neighbour search's name.
    pub neighbors: String,
    /// The text `sph check` prints.
    pub text: String,
}

impl Report {
    /// The check of the simulation built from a scene (before any step).
    pub fn of(sim: &Simulation) -> Report {
        let s = &sim.scene;
        let d = &sim.derived;
        Report {
            scene: s.name.clone(),
            description: s.description.clone(),
            derived: d.clone(),
            viscosity: d
                .viscous
                .describe(d.nu, d.artificial_constant, s.viscous_scheme),
            wall_model: (!s.walls.is_empty()).then(|| s.wall_model.describe().to_string()),
            density: density_scheme(sim).to_string(),
            kernel: s.kernel.name().to_string(),
            neighbors: s.neighbors.name().to_string(),
            text: describe(sim),
        }
    }
}

/// The density scheme and integrator in words.
fn density_scheme(sim: &Simulation) -> &'static str {
    match (sim.scene.density, sim.scene.integrator) {
        (crate::scene::DensityMode::Summation, _) => {
            "summation (8), velocity Verlet (two pair passes per step)"
        }
        (_, crate::scene::Integrator::Verlet) => {
            "continuity (10), velocity Verlet with the density as a position (two pair passes per step)"
        }
        (_, crate::scene::Integrator::Heun) => {
            "continuity (10), Heun: rates at the predicted state (one pair pass per step)"
        }
    }
}

/// The line of a cavity scene's references: where its converged solution
/// comes from (shipped, a cache file, or solved when the run starts) and
/// Ghia et al.'s tables, if they tabulated the number.
fn cavity_reference(sim: &Simulation, o: &mut String) {
    use crate::cavity::reference::{Source, available, cache_dir, solved_at};
    use std::fmt::Write;
    let Some(crate::reference::Analytic::LidCavity(c)) =
        crate::reference::Analytic::resolved(&sim.scene, sim.derived.nu)
    else {
        return;
    };
    let re = c.reynolds();
    let source = match available(re) {
        Some(Source::Cached(file)) => format!("cached in {}", file.display()),
        Some(_) => "shipped".to_string(),
        None => format!(
            "solved at Re = {} when the run starts (about a minute), {}",
            solved_at(re),
            cache_dir().map_or("not cached (no cache folder)".to_string(), |d| format!(
                "cached in {}",
                d.display()
            ))
        ),
    };
    let ghia = c.ghia.map_or("none at this Re".to_string(), |g| {
        format!("Re = {}", g.number())
    });
    let _ = writeln!(
        o,
        "cavity       converged centrelines {source}; Ghia et al.'s tables: {ghia}"
    );
}

/// How far (in lattice spacings) a turning wall may carry its surface past
/// the liquid over a run without particle shifting before the run warns:
/// beside a circle turning at 2 rad/s (radius 0.34 mm in a 1 mm container,
/// 1,000 particles, `c = 0.02 m/s`) the particles already clump once the
/// surface has moved about 4 spacings (nearest-neighbour distance down to
/// 0.56 of a spacing), while the shipped Taylor–Couette case turns its
/// circle by under one.
pub const CLUMPING_SPACINGS: f64 = 4.0;

/// Each open boundary's band and, for an inlet, its mass flux at the
/// run's end (`ρ0 ∫ u ds` by the midpoint rule over 256 intervals) with
/// the particles it creates per second and over the run.
fn open_boundaries(sim: &Simulation, o: &mut String) {
    use std::fmt::Write;
    let Some((openings, _)) = sim.openings() else {
        return;
    };
    let (rho0, end) = (sim.scene.material.rho0, sim.scene.time.end);
    let mass = sim.derived.mass;
    let banded = (sim.particles.zone.iter()).filter(|&&z| z != sph_core::Zone::Fluid);
    let _ = writeln!(o, "bands        {} particles at the start", banded.count());
    for (k, op) in openings.iter().enumerate() {
        let band = format!("band {} spacings ({:.3e} m)", op.layers, op.band);
        match &op.kind {
            crate::open::OpeningKind::Inlet { .. } => {
                const N: usize = 256;
                let ds = op.length() / N as f64;
                let flux: f64 = (0..N)
                    .map(|j| {
                        let mut x = glam::DVec2::ZERO;
                        x[op.axis] = op.at;
                        x[1 - op.axis] = op.span[0] + (j as f64 + 0.5) * ds;
                        rho0 * op.inflow(x, end).length() * ds
                    })
                    .sum();
                let _ = writeln!(
                    o,
                    "open {k}       {} inlet, {band}: mass flux {flux:.4e} kg/s per metre of depth at t = {end:.3e} s, {:.4e} particles/s (about {:.0} over the run at that rate)",
                    op.side.name(),
                    flux / mass,
                    flux / mass * end
                );
            }
            crate::open::OpeningKind::Outlet {
                pressure,
                velocity,
                absorbing,
            } => {
                let _ = writeln!(
                    o,
                    "open {k}       {} outlet, {band}: pressure {pressure:.4e} Pa, velocity {}, {}",
                    op.side.name(),
                    match velocity {
                        crate::scene::OutletVelocity::Extrapolated => "extrapolated",
                        crate::scene::OutletVelocity::Held => "held",
                    },
                    match absorbing {
                        None => "reflecting".to_string(),
                        Some(tau) => format!("non-reflecting (relaxation {tau:.3e} s)"),
                    }
                );
            }
        }
    }
}

/// A warning for a run whose walls turn their surface past the liquid by
/// more than [`CLUMPING_SPACINGS`] with no particle shifting, naming the
/// wall that turns farthest. The pressure noise of liquid sheared past a
/// turning wall takes particles below the background pressure, where SPH's
/// tensile instability pairs them up and opens voids; the kernel sums of
/// that arrangement read the density high at an unchanged number of
/// particles per area (a uniform rise of the mean density and pressure),
/// and the walls' loads move with it (`docs/validation.md`, the turning
/// square). Particle shifting keeps the arrangement even.
pub fn clumping_warning(sim: &Simulation) -> Option<String> {
    if sim.scene.particle_shifting != crate::scene::ShiftingSpec::None {
        return None;
    }
    let dx = sim.derived.dx;
    let (k, arc) = (0..sim.walls.len())
        .map(|k| (k, sim.walls.turned_arc(k, sim.scene.time.end)))
        .max_by(|a, b| a.1.total_cmp(&b.1))?;
    (arc > CLUMPING_SPACINGS * dx).then(|| {
        format!(
            "walls[{k}] turns its surface {:.0} lattice spacings past the liquid by t = {} s with no particle shifting: the particles will clump (the tensile instability where the pressure falls below the background), which reads the density and pressure high and moves the walls' loads; set particle_shifting (fickian; docs/validation.md, the turning square)",
            arc / dx,
            sim.scene.time.end
        )
    })
}

/// What `sph check` prints: the scene's particles, spacing, smoothing
/// length, viscosity, walls, density scheme, time-step limits (the binding
/// one named), predicted steps, the reference's scales and the neighbour
/// search, one line each.
pub fn describe(sim: &Simulation) -> String {
    use std::fmt::Write;
    let d = &sim.derived;
    let s = &sim.scene;
    let mut o = String::new();
    let _ = writeln!(o, "scene        {} — {}", s.name, s.description);
    let _ = writeln!(o, "particles    {}", d.particles);
    if d.lattice_sites != d.particles {
        let cuts: Vec<String> = d
            .removed_by_wall
            .iter()
            .enumerate()
            .filter(|(_, n)| **n > 0)
            .map(|(k, n)| format!("walls[{k}] {n}"))
            .chain(
                d.removed_by_subtract
                    .iter()
                    .enumerate()
                    .map(|(k, n)| format!("subtract[{k}] {n}")),
            )
            .collect();
        let _ = writeln!(
            o,
            "             of {} lattice sites in the regions; removed: {}",
            d.lattice_sites,
            cuts.join(", ")
        );
    }
    let _ = writeln!(
        o,
        "dx           {:.4e} m  (regions: {:?})",
        d.dx, d.region_spacing
    );
    let _ = writeln!(
        o,
        "h            {:.4e} m  (h/dx = {}, {} kernel, support {:.4e} m)",
        d.h,
        s.h_over_dx,
        s.kernel.name(),
        d.support
    );
    let _ = writeln!(o, "mass         {:.4e} kg/m", d.mass);
    let _ = writeln!(
        o,
        "viscosity    {}",
        d.viscous
            .describe(d.nu, d.artificial_constant, s.viscous_scheme)
    );
    if !s.walls.is_empty() {
        let _ = writeln!(
            o,
            "walls        {} surface(s), wall model {}",
            s.walls.len(),
            s.wall_model.describe()
        );
    }
    let _ = writeln!(o, "density      {}", density_scheme(sim));
    let l = d.limits;
    let _ = writeln!(
        o,
        "time step    acoustic {:.3e} s, viscous {:.3e} s, force {:.3e} s, contact {:.3e} s -> {:.3e} s ({:?} binds)",
        l.acoustic,
        l.viscous,
        l.force,
        l.contact,
        l.dt(),
        d.binding
    );
    let _ = writeln!(
        o,
        "steps        about {:.0} to t = {} s{}",
        d.predicted_steps,
        s.time.end,
        if s.time.until_settled {
            " (at most; the run stops once settled)"
        } else {
            ""
        }
    );
    if let Some(peak) = d.expected_peak {
        let _ = write!(
            o,
            "reference    {:?}: {} {:.4e} m/s, Re = {:.4e}",
            s.reference,
            if matches!(
                s.reference,
                crate::scene::Reference::Poiseuille | crate::scene::Reference::Couette
            ) {
                "peak"
            } else {
                "speed scale"
            },
            peak,
            d.reynolds.unwrap_or(f64::NAN),
        );
        if let Some(t) = d.expected_settling_time {
            let _ = write!(
                o,
                ", settling ({}% band) at {t:.4e} s",
                crate::plots::percent(s.time.settle_band)
            );
        }
        o.push('\n');
        cavity_reference(sim, &mut o);
    } else if s.domain.periodic[0] && !s.domain.periodic[1] && s.body_force[0] != 0.0 {
        let l = d.channel_width;
        let peak = s.body_force[0] * l * l / (8.0 * d.nu);
        let _ = writeln!(
            o,
            "estimate     no-slip Poiseuille with nu = {:.4e}: peak {:.4e} m/s, Re = {:.3e}",
            d.nu,
            peak,
            peak * l / d.nu
        );
    }
    for (i, w) in d.walls.iter().enumerate() {
        let _ = writeln!(
            o,
            "wall {i}       k_s = {:.3e}, omega = {:.3e} rad/s, zeta = {:.3}, mu_k = {}, contact radius {:.3e} m, dt limit {:.3e} s",
            w.k_s, w.omega, w.zeta, w.friction, w.contact_radius, w.dt_limit
        );
    }
    open_boundaries(sim, &mut o);
    let _ = writeln!(o, "neighbours   {}", s.neighbors.name());
    if let Some(warning) = clumping_warning(sim) {
        let _ = writeln!(o, "warning      {warning}");
    }
    o
}
