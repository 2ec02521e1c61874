//! Building a run from a validated scene, one named step at a time: the
//! liquid's lattice, the viscous term with its lattice constants, the
//! walls with their contact laws and motions, the quantities the summary
//! reports, the particles' initial state, the wall model, the stages.

use super::buffers::BufferStage;
use super::diffusion::DiffusionStage;
use super::implicit::ImplicitStage;
use super::lists::{ListPolicy, NeighborLists};
use super::passes::DensityScheme;
use super::report::{Derived, Extremes, PhaseTimes, WallInfo};
use super::shift::ShiftStage;
use super::walls::{Walls, set_motion};
use super::watchdog::Watchdog;
use super::{ContactStage, LoadStage, Simulation, Stages, StepError};
use crate::fill::Fill;
use crate::motion::Motion;
use crate::reference::Analytic;
use crate::scene::*;
use crate::viscosity::Resolution;
use glam::DVec2;
use sph_boundary::{BoundarySurface, Contact, ContactSpec, Shape};
use sph_core::laminar_tensors::LaminarTensors;
use sph_core::walls::{AnyWallModel, WallSetup};
use sph_core::{Domain, Eos, EquationOfState, Particles};

/// The most lattice sites of the domain among which a run seeks its wall
/// particles (model 3's, or model 2's behind walls it does not image): a
/// hundred times the largest benchmark's liquid, about a second of search.
pub const MAX_WALL_LATTICE_SITES: f64 = 1e8;

fn dvec(p: [f64; 2]) -> DVec2 {
    DVec2::new(p[0], p[1])
}

fn scene_error(FieldError { field, message }: FieldError) -> StepError {
    StepError::Scene { field, message }
}

/// The walls' surfaces with their contact laws and motions, and each
/// wall's law for the summary; `served[k]` tells whether wall particles
/// stand behind wall `k` (their contact then only guards against leaks).
fn walls_of(
    scene: &Scene,
    served: &[bool],
    (h, dx, mass): (f64, f64, f64),
) -> Result<(Walls, Vec<WallInfo>), StepError> {
    let c0 = scene.material.sound_speed;
    let (mut surfaces, mut motions, mut infos) = (Vec::new(), Vec::new(), Vec::new());
    for (w, &particles_behind) in scene.walls.iter().zip(served) {
        let spec = match w.contact {
            ContactLaw::Stiffness { k_s, b_s } => ContactSpec::Stiffness { k_s, b_s },
            ContactLaw::Frequency { omega, zeta } => ContactSpec::Frequency { omega, zeta },
            ContactLaw::Acoustic { ratio, zeta } => ContactSpec::Frequency {
                omega: ratio * c0 / h,
                zeta,
            },
        };
        let slip_eps = w.slip_eps.unwrap_or(1e-3 * c0);
        // Model 3's contact is a guard against leaks only: it acts on
        // particles past the surface, where the dummy particles failed
        // to hold them; so is model 2's on a circle, polygon or
        // polyline, which has model 3's particles behind it.
        let radius = w.contact_radius.unwrap_or(if particles_behind {
            0.0
        } else {
            scene.wall_model.contact_reach() * dx
        });
        // Model 2's ghosts give the no-slip condition; friction would
        // add a second, unphysical wall drag on the first row.
        let friction = if scene.wall_model.has_friction() {
            w.friction
        } else {
            0.0
        };
        let contact = Contact::new(spec, mass)
            .with_friction(friction, slip_eps)
            .with_radius(radius);
        let mut surface = BoundarySurface::fixed(w.shape.to_shape(), contact);
        let pivot = match (w.torque_centre, &w.shape) {
            (_, ShapeSpec::Circle { center, .. }) => dvec(*center),
            (Some(c), _) => dvec(c),
            _ => DVec2::ZERO,
        };
        let field = format!("walls[{}].motion", surfaces.len());
        let motion = Motion::of(&w.motion, w.velocity, pivot, &field).map_err(scene_error)?;
        surface.centre = motion.centre;
        set_motion(&mut surface, motion.at(0.0, 0.0));
        motions.push(motion);
        infos.push(WallInfo {
            k_s: contact.k_s,
            b_s: contact.b_s,
            omega: contact.natural_frequency(mass),
            zeta: contact.damping_ratio(mass),
            friction,
            slip_eps,
            contact_radius: radius,
            dt_limit: contact.max_time_step(mass, scene.timestep.contact),
        });
        surfaces.push(surface);
    }
    let torque_centres: Vec<DVec2> = scene
        .walls
        .iter()
        .map(|w| match (w.torque_centre, &w.shape) {
            (Some(c), _) => dvec(c),
            (None, ShapeSpec::Circle { center, .. }) => dvec(*center),
            (None, _) => DVec2::ZERO,
        })
        .collect();
    Ok((Walls::new(surfaces, motions, torque_centres), infos))
}

/// The particles on their lattice sites, at the reference's hydrostatic
/// density where the liquid starts at rest under one, with the scene's
/// initial velocity and pressure fields.
fn initial_particles(
    scene: &Scene,
    filled: &Fill,
    (mass, eos): (f64, &Eos),
    reference: Option<Analytic>,
) -> Result<Particles, StepError> {
    let mut particles = Particles::at_rest(filled.x.clone(), mass, scene.material.rho0);
    particles.m.clone_from(&filled.m);
    let n = particles.len();
    let initial = crate::initial::InitialField::of(scene, reference).map_err(scene_error)?;
    if let Some(r) = reference
        && r.pressure(0.0).is_some()
    {
        // A liquid at rest starts at its hydrostatic density.
        for i in 0..n {
            let p = r.pressure(particles.x[i].y).expect("pressure reference");
            particles.rho[i] = eos.density(p);
        }
    }
    if !initial.at_rest() {
        for i in 0..n {
            let u = initial.velocity(particles.x[i]);
            particles.v[i] = u;
            particles.v_eval[i] = u;
        }
    }
    for i in 0..n {
        if let Some(p) = initial.pressure(particles.x[i]) {
            particles.rho[i] = eos.density(p);
            particles.rho_eval[i] = particles.rho[i];
        }
    }
    Ok(particles)
}

/// The quantities the summary reports of the scene before the run.
fn derive(
    scene: &Scene,
    filled: &Fill,
    visc: &Resolution,
    infos: Vec<WallInfo>,
    contact_period: Option<f64>,
) -> Derived {
    let n = filled.x.len();
    let dx = (filled.area / n as f64).sqrt();
    let h = scene.h_over_dx * dx;
    let (y0, y1) = crate::reference::across(scene);
    let reference = Analytic::resolved(scene, visc.nu);
    let expected_peak = reference.filter(|r| r.is_flow()).map(|r| r.scale());
    let body = dvec(scene.body_force);
    // An implicit viscous term sets no step limit.
    let nu_limit = if scene.viscous_scheme.theta().is_some() {
        0.0
    } else {
        visc.nu
    };
    let limits = scene.timestep.limits(
        h,
        scene.material.sound_speed,
        expected_peak.unwrap_or(0.0).abs(),
        nu_limit,
        body.length(),
        contact_period,
    );
    Derived {
        particles: n,
        lattice_sites: filled.sites.iter().sum(),
        removed_by_wall: filled.removed_by_wall.clone(),
        removed_by_subtract: filled.removed_by_subtract.clone(),
        dx,
        region_spacing: filled.spacing.clone(),
        rows: filled.rows,
        h,
        support: h * scene.kernel.support_factor(),
        mass: scene.material.rho0 * dx * dx,
        viscous: visc.viscous,
        nu: visc.nu,
        laminar_lattice_sum: visc.laminar_sum,
        artificial_constant: visc.artificial_constant,
        channel_width: y1 - y0,
        expected_peak,
        reynolds: reference.and_then(|r| r.reynolds()),
        expected_settling_time: reference.and_then(|r| r.settling_time(scene.time.settle_band)),
        limits,
        binding: limits.binding(),
        predicted_steps: scene.time.end / limits.dt(),
        walls: infos,
    }
}

/// The wall particles are found among the lattice sites of the domain
/// (widened by a support along open sides): refuses a domain so much
/// larger than the spacing that the search would not end.
fn check_wall_lattice(domain: &Domain, support: f64, spacing: DVec2) -> Result<(), StepError> {
    let (lo, hi) = (domain.min, domain.max);
    let sites = |axis: usize| {
        let widen = if domain.periodic[axis] {
            0.0
        } else {
            2.0 * support
        };
        ((hi[axis] - lo[axis] + widen) / spacing[axis]).ceil() + 1.0
    };
    let count = sites(0) * sites(1);
    if count.is_nan() || count > MAX_WALL_LATTICE_SITES {
        return Err(StepError::Scene {
            field: "domain".into(),
            message: format!(
                "the wall particles are sought among the domain's lattice sites, \
                 {count:.3e} of them at spacing {:.3e} m, more than {MAX_WALL_LATTICE_SITES:.0e}: \
                 shrink the domain to the liquid and its walls, or coarsen the resolution",
                spacing.x.min(spacing.y)
            ),
        });
    }
    Ok(())
}

/// The scene's wall model with its state, of the walls `walls` with wall
/// particles behind those `behind` says.
fn wall_model(scene: &Scene, walls: &Walls, behind: &[bool], s: WallSetup<'_>) -> AnyWallModel {
    // The wall particles change with time where they move with a wall that
    // does not map onto itself, turn with a circle (`carry_turns`), or
    // carry a velocity that changes (a belt's stay put with a fixed
    // velocity, set once).
    let follow = (walls.motions().iter())
        .zip(walls.surfaces())
        .zip(behind)
        .any(|((m, w), &b)| {
            let turns_with = s.carry_turns && w.turn_is_invisible() && w.angular_velocity != 0.0;
            b && (!m.is_steady() || !w.motion_is_tangential() || turns_with)
        });
    scene.wall_model.build(&WallSetup { follow, ..s })
}

/// The stages the scene asks for.
fn stages(scene: &Scene, d: &Derived, eos: &Eos, contact_period: Option<f64>) -> Stages {
    let body = dvec(scene.body_force);
    let one_pass = scene.density == DensityMode::Continuity && scene.integrator == Integrator::Heun;
    let nu_implicit = d.viscous.implicit_coefficient().unwrap_or(f64::NAN);
    Stages {
        shift: (scene.particle_shifting.law())
            .map(|law| ShiftStage::new(law, d, scene.density == DensityMode::Summation)),
        diffusion: match scene.density_diffusion {
            DiffusionSpec::Molteni { delta } => Some(DiffusionStage::new(delta, d.h, *eos, body)),
            DiffusionSpec::None => None,
        },
        implicit: (scene.viscous_scheme.theta())
            .map(|theta| ImplicitStage::new(theta, nu_implicit)),
        tensors: (scene.viscosity.per_particle())
            .then(|| LaminarTensors::new(1.0 / d.laminar_lattice_sum)),
        density: DensityScheme {
            mode: scene.density,
            one_pass,
        },
        body,
        contact_period,
        buffers: None,
    }
}

/// The buffer bands of the open boundaries, on the liquid's lattice
/// continued through each side: lattice sites beyond the side within the
/// band, along the side's whole length, on the fluid side of every wall
/// by the fill's clearance. An inlet's start at its inflow velocity of
/// time 0, an outlet's at rest; both at the density of their imposed
/// pressure (the reference density where the inlet's is extrapolated).
fn fill_bands(
    scene: &Scene,
    filled: &Fill,
    openings: &[crate::open::Opening],
    p: &mut Particles,
    eos: &Eos,
) {
    use crate::open::OpeningKind;
    let (o, sp) = (dvec(filled.origin[0]), dvec(filled.spacing[0]));
    let mass = scene.material.rho0 * sp.x * sp.y;
    let walls: Vec<Shape> = scene.walls.iter().map(|w| w.shape.to_shape()).collect();
    let clearance = crate::fill::clearance(scene, sp.x.min(sp.y));
    if p.is_empty() {
        return;
    }
    for opening in openings {
        let (a, b) = (opening.axis, 1 - opening.axis);
        // Sites `o[a] + k sp[a]` with depth in [−band, 0).
        let beyond = opening.at - opening.inward * opening.band;
        let (lo, hi) = (beyond.min(opening.at), beyond.max(opening.at));
        let k0 = ((lo - o[a]) / sp[a] - 1e-9).ceil() as i64;
        let k1 = ((hi - o[a]) / sp[a] + 1e-9).floor() as i64;
        let j0 = ((opening.span[0] - o[b]) / sp[b] - 1e-9).ceil() as i64;
        let j1 = ((opening.span[1] - o[b]) / sp[b] + 1e-9).floor() as i64;
        let (zone, pressure) = match &opening.kind {
            OpeningKind::Inlet { pressure, .. } => (sph_core::Zone::Inlet, *pressure),
            OpeningKind::Outlet { pressure, .. } => (sph_core::Zone::Outlet, Some(*pressure)),
        };
        let rho = pressure.map_or(eos.rho0(), |pr| eos.density(pr));
        for k in k0..=k1 {
            for j in j0..=j1 {
                let mut x = DVec2::ZERO;
                x[a] = o[a] + k as f64 * sp[a];
                x[b] = o[b] + j as f64 * sp[b];
                let d = opening.depth(x);
                if !(d < 0.0 && d >= -opening.band) {
                    continue;
                }
                if walls.iter().any(|w| {
                    use sph_boundary::Surface;
                    w.signed_distance(x) < clearance
                }) {
                    continue;
                }
                let v = opening.inflow(x, 0.0);
                let id = p.len() as u32;
                let i = p.spawn_from(0, x, v, id, zone);
                p.m[i] = mass;
                p.rho[i] = rho;
                p.rho_eval[i] = rho;
            }
        }
    }
}

/// The domain widened beyond each opening by its band and a support, so
/// that the band's particles, and those an outlet is about to remove,
/// stay inside it.
fn widened(d: Domain, openings: &[crate::open::Opening], support: f64) -> Domain {
    let (mut min, mut max) = (d.min, d.max);
    for o in openings {
        let reach = o.band + support;
        if o.inward > 0.0 {
            min[o.axis] -= reach;
        } else {
            max[o.axis] += reach;
        }
    }
    Domain::new(min, max, d.periodic)
}

impl Simulation {
    /// Builds the run of a validated scene and takes its first evaluation.
    pub fn new(scene: &Scene) -> Result<Self, StepError> {
        let scene = scene.clone();
        let filled = crate::fill::fill(&scene);
        let n = filled.x.len();
        let dx = (filled.area / n as f64).sqrt();
        let h = scene.h_over_dx * dx;
        let mass = scene.material.rho0 * dx * dx;
        let eos = scene.material.equation_of_state();
        let lattice_origin = dvec(filled.origin[0]);
        let spacing = dvec(filled.spacing[0]);
        let c0 = scene.material.sound_speed;
        let visc = scene.viscosity.resolve(scene.kernel, h, spacing, c0);
        let served: Vec<bool> = (scene.walls.iter())
            .map(|w| {
                let continues = images_continue_lattice(w, lattice_origin, spacing);
                scene.wall_model.stands_behind(continues)
            })
            .collect();
        let (walls, infos) = walls_of(&scene, &served, (h, dx, mass))?;
        let contact_period = (walls.surfaces().iter())
            .map(|w| w.contact.max_time_step(mass, 1.0))
            .reduce(f64::min);
        let derived = derive(&scene, &filled, &visc, infos, contact_period);
        let domain = Domain::new(
            dvec(scene.domain.min),
            dvec(scene.domain.max),
            scene.domain.periodic,
        );
        let reference = Analytic::resolved(&scene, visc.nu);
        let mut particles = initial_particles(&scene, &filled, (mass, &eos), reference)?;
        let openings = crate::open::resolve(&scene, filled.spacing[0], derived.support)
            .map_err(scene_error)?;
        let (domain, buffers) = if openings.is_empty() {
            (domain, None)
        } else {
            let first = particles.len() as u32;
            fill_bands(&scene, &filled, &openings, &mut particles, &eos);
            let domain = widened(domain, &openings, derived.support);
            let band = first..particles.len() as u32;
            (
                domain,
                Some(BufferStage::new(openings, band, derived.support)),
            )
        };
        if scene.wall_model != WallModelKind::Penalty
            && !walls.is_empty()
            && eos.background() != 0.0
        {
            tracing::warn!(
                "wall model {} with a background pressure of {} Pa: models 2 and 3 need none, and a background pressure gives the particle lattice a shear stiffness that slows sheared flow (3.5% on the Poiseuille benchmark); set material.background_pressure = 0",
                scene.wall_model.name(),
                eos.background()
            );
        }
        if served.iter().any(|&s| s) {
            check_wall_lattice(&domain, derived.support, spacing)?;
        }
        let setup = WallSetup {
            walls: walls.surfaces(),
            behind: &served,
            follow: false,
            carry_turns: scene.density == DensityMode::Summation,
            kernel: scene.kernel,
            h,
            lattice: (lattice_origin, spacing),
            domain: &domain,
            support: derived.support,
            eos: &eos,
            // The ghost velocities carry the laminar wall balance's
            // curvature.
            laminar_nu: scene.viscosity.laminar_nu(),
            wall_nu: Some(visc.nu),
            laminar_sum: visc.laminar_sum,
        };
        let model = wall_model(&scene, &walls, &served, setup);
        let mut stages = stages(&scene, &derived, &eos, contact_period);
        stages.buffers = buffers;
        let policy = ListPolicy {
            support: derived.support,
            skin: scene.neighbor_skin,
            adaptive: scene.adaptive_skin,
            build_cost: 4.0 / stages.pair_passes() as f64,
            reorder_every: u64::from(scene.reorder_every),
        };
        let theta = scene.viscous_scheme.theta();
        let plan = derived.viscous.plan(scene.kernel, h, theta.is_some());
        let mut sim = Simulation {
            lists: NeighborLists::new(scene.neighbors.make(), policy),
            contact: ContactStage::default(),
            loads: LoadStage::new(walls.len()),
            watchdog: Watchdog::new(scene.watchdog),
            limits: derived.limits,
            scene,
            derived,
            domain,
            particles,
            walls,
            eos,
            time: 0.0,
            steps: 0,
            phases: PhaseTimes::default(),
            extremes: Extremes::default(),
            model,
            stages,
            plan: std::sync::Arc::clone(&plan),
        };
        plan.evaluate(&mut sim, 0.0)?;
        Ok(sim)
    }
}

/// Whether a wall's mirror images continue the liquid's lattice: a plane
/// or box (`Shape::mirrors_completely`) that neither turns nor moves
/// across itself, whose every face is a lattice line midway between two
/// rows of sites. Reflected
/// across a face tilted against the lattice, or lying at another offset
/// from its rows, the lattice becomes a rotated or shifted copy, and the
/// summation density beside the wall is off by up to a fifth (a plane a
/// fifth of a spacing from midway: +8% on average, 21% at worst; tilted by
/// 20°: −7% and 24%).
fn images_continue_lattice(wall: &WallSpec, origin: DVec2, spacing: DVec2) -> bool {
    if wall.motion.angular_velocity != Signal::Constant(0.0) {
        return false;
    }
    // `c` midway between rows `o + k s` (to a millionth of a spacing).
    let midway = |c: f64, o: f64, s: f64| {
        let k = (c - o) / s - 0.5;
        (k - k.round()).abs() < 1e-6
    };
    // Whether the wall keeps still along axis `k`.
    let still =
        |k: usize| wall.velocity[k] == 0.0 && wall.motion.velocity[k] == Signal::Constant(0.0);
    match wall.shape.to_shape() {
        Shape::HalfPlane(p) if p.normal.y == 0.0 => {
            still(0) && midway(p.point.x, origin.x, spacing.x)
        }
        Shape::HalfPlane(p) if p.normal.x == 0.0 => {
            still(1) && midway(p.point.y, origin.y, spacing.y)
        }
        Shape::Box(b) => {
            still(0)
                && still(1)
                && midway(b.min.x, origin.x, spacing.x)
                && midway(b.max.x, origin.x, spacing.x)
                && midway(b.min.y, origin.y, spacing.y)
                && midway(b.max.y, origin.y, spacing.y)
        }
        _ => false,
    }
}
