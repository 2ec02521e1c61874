//! Model 3: fixed wall (dummy) particles with extrapolated pressure and
//! no-slip velocity, after Adami, Hu & Adams (2012), "A generalized wall
//! boundary condition for smoothed particle hydrodynamics", J. Comput.
//! Phys. 231:7057–7075.
//!
//! A few layers of particles fill the solid behind each wall at the fluid's
//! spacing (see `sph_boundary::wall_lattice`). Each step, before the
//! momentum equation, every wall particle `b` takes from the fluid
//! particles `f` around it
//!
//! - the pressure `p_b = (Σ_f p_f W_bf + (g − a_b)·Σ_f ρ_f r_bf W_bf) / Σ_f W_bf`
//!   (Adami et al. eq. 27, with `r_bf = x_b − x_f` and `a_b` the
//!   acceleration of the wall's point at `x_b`, zero for a wall at rest or
//!   in uniform translation, centripetal for a turning one), and from it the
//!   density `ρ_b` by the inverse of the equation of state;
//! - the velocity `ṽ_b = Σ_f v_f W_bf / Σ_f W_bf` and from it the no-slip
//!   ghost velocity used in the viscous term, extrapolated linearly through
//!   the surface: `v_b = v_w + β_b (v_w − ṽ_b)`, `β_b = d_b / h̄_b`, where
//!   `d_b` is the wall particle's depth behind the surface and `h̄_b` the
//!   height above it of the point `ṽ_b` belongs to, the kernel-weighted
//!   centroid of the same fluid neighbours (floored at a quarter spacing,
//!   so that one particle grazing the surface cannot amplify its noise).
//!   A linear shear `v_w + γ d` is then continued exactly behind any
//!   surface, so the no-slip condition holds on the surface itself wherever
//!   the lattice cuts it. Adami et al.'s `v_b = 2 v_w − ṽ_b` (eqs. 22–23)
//!   is `β_b = 1`: it puts the no-slip point midway between the fluid and
//!   the wall particles, on the surface only where the lattice is aligned
//!   with it; beside a circle the drag of a cylinder array then scatters by
//!   ±10% with the lattice's offset (`docs/validation.md`).
//!
//! Under a laminar viscosity `ν` the extrapolation is quadratic: where the
//! liquid moves with the wall the tangential momentum balance gives the
//! profile's curvature, `∂²v_t/∂n² = −(g − a_w)_t/ν` (the pressure's
//! tangential gradient left out, as under model 2:
//! `super::mirror_ghosts`), and a profile `v_w + a s + c s²` sampled by
//! the Shepard sum at its heights `s_f` continues to depth `d_b` as
//! `v_b = v_w + β_b (v_w − ṽ_b) + c d_b (d_b + ⟨s²⟩/h̄_b)`, with
//! `c = ∂²v_t/∂n²/2` and `⟨s²⟩ = Σ_f s_f² W_bf / Σ_f W_bf`. A
//! body-force-driven channel's parabola is then continued exactly.
//!
//! The fluid then sums the wall particles like its own neighbours: with the
//! mass `m_b = ρ0 V_b` of the lattice cell in the summation density, with the
//! wall's own velocity in the continuity equation, and with `p_b/ρ_b²` and the
//! ghost velocity in the momentum equation.
//!
//! The wall's velocity `v_w` at a wall particle is that of the surface's
//! point closest to it, `v + ω × (p_c − c)` (the no-slip condition holds on
//! the surface; for a rigid motion this differs from the particle's own
//! velocity only tangentially, so the continuity equation sees the same
//! normal motion). A wall whose motion maps it onto
//! itself (a plane sliding along itself, a circle turning about its
//! centre) keeps its particles in place, each carrying the surface
//! velocity, so the layer covers the wall at all times; any other wall
//! carries its particles with it ([`DummyParticles::place`]). Under the
//! summation density, which reads the particles' positions and not their
//! velocity, a circle turning about its centre turns its particles too
//! ([`super::WallSetup::carry_turns`]): held, they are the staircase the
//! lattice cuts from the circle, and the liquid slides over it.

use super::{
    ImplicitStep, ModelMemory, Setting, TermInputs, ViscousSolve, WallModel, WallSetup, WallTerm,
};
use crate::anderson;
use crate::eos::{Eos, EquationOfState};
use crate::forces::Fields;
use crate::forces::{OwnFields, PairGeometry, pair_momentum};
use crate::particles::Particles;
use crate::viscosity::{PairViscosity, Values, held_tensor_factor, morris_coefficient};
use crate::{Kernel, par};
use glam::DVec2;
use sph_boundary::{BoundarySurface, Surface, wall_lattice};
use sph_neighbors::{Domain, NeighborError, NeighborList, NeighborSearch};

/// The band in front of every surface, in lattice spacings, whose lattice
/// sites are wall particles rather than liquid: the liquid starts at least
/// this far from a wall, and the sites it leaves free beside a curved or
/// skew surface carry the wall (with a ghost velocity interpolated between
/// the wall's and the liquid's), so no void opens between the two. Beside a
/// surface aligned with the lattice (rows half a spacing from it) the band
/// holds no site.
pub const BAND: f64 = 0.25;

/// The state of one wall particle that the fluid reads.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DummyState {
    /// Density from the extrapolated pressure.
    pub rho: f64,
    /// `1/ρ_b`.
    pub inv_rho: f64,
    /// `p_b/ρ_b²`.
    pub pr2: f64,
    /// Sound speed at `ρ_b`.
    pub c: f64,
    /// No-slip ghost velocity `v_w + β_b (v_w − ṽ_b)`.
    pub v_ghost: DVec2,
    /// `max(β_b − 1, 0) / Σ_f W_bf`: times `W_bf`, how much more of fluid
    /// particle `f`'s own velocity the ghost carries (with the opposite
    /// sign) than Adami et al.'s `β = 1` would.
    pub gain: f64,
}

/// The wall particles of a scene and their lists to and from the fluid.
#[derive(Debug, Clone, Default)]
pub struct DummyParticles {
    /// Positions when every wall is at its starting place.
    pub x0: Vec<DVec2>,
    /// Current positions (moved with their walls).
    pub x: Vec<DVec2>,
    /// The wall each particle belongs to.
    pub wall: Vec<u32>,
    /// The wall velocity each particle's ghost velocity is extrapolated
    /// about: that of the surface's point closest to it (a turning wall's
    /// own point at the particle is slower by `ω d`, and the ghost would
    /// impose it).
    pub v_wall: Vec<DVec2>,
    /// The velocity each particle enters the continuity equation with:
    /// zero for a particle held in place on a plane that slides along
    /// itself and ends (the domain is not periodic along it: the plane's
    /// speed would not cancel where its particles end, in a cavity's
    /// corners, and would compress the liquid there); the surface's
    /// velocity `v_wall` otherwise: on an endless sliding plane (a
    /// periodic channel's wall, whose liquid would otherwise feel the held
    /// rows' ripple as it slides past them) and on a circle turning about
    /// its centre (whose held staircase would be a rough wall).
    pub v_move: Vec<DVec2>,
    /// The acceleration of the wall's point at each particle.
    pub a_wall: Vec<DVec2>,
    /// Each particle's depth behind its wall's surface, `d_b > 0` (m); NaN
    /// until [`DummyParticles::place`] has placed it.
    pub depth: Vec<f64>,
    /// The unit normal into the fluid at each particle's foot on its wall.
    pub normal: Vec<DVec2>,
    /// The least height above the surface the ghost velocity's
    /// extrapolation divides by: a quarter of the lattice spacing.
    pub lever_floor: f64,
    /// Whether the particles of a circle turning about its centre turn
    /// with it ([`super::WallSetup::carry_turns`]) rather than stay at
    /// `x0`.
    pub carry_turns: bool,
    /// `1/ν` of the laminar viscosity whose wall balance the ghost
    /// velocities carry (zero: the linear extrapolation alone;
    /// [`DummyModel::with_laminar_viscosity`]).
    pub inv_nu: f64,
    /// The lattice cell's volume `V_b`, each particle's volume in the
    /// sums of particle shifting (the place it holds, whatever the
    /// density its extrapolated pressure gives it).
    pub volume: f64,
    /// Mass `ρ0 V_b`.
    pub m: Vec<f64>,
    /// Extrapolated state.
    pub state: Vec<DummyState>,
    /// For each fluid particle, its wall-particle neighbours.
    pub fluid_to_wall: NeighborList,
    /// For each wall particle, its fluid neighbours.
    pub wall_to_fluid: NeighborList,
    /// The implicit solve's fixed point on the ghost velocities: the
    /// directions its last steps explored.
    pub anderson: anderson::Anderson,
}

impl DummyParticles {
    /// Wall particles at `points` (each with its wall index), of lattice
    /// cell volume `volume`, at rest at the reference density.
    pub fn new(points: &[(DVec2, usize)], volume: f64, eos: &Eos) -> Self {
        let n = points.len();
        let rho0 = eos.rho0();
        let p0 = eos.pressure(rho0);
        Self {
            x0: points.iter().map(|p| p.0).collect(),
            x: points.iter().map(|p| p.0).collect(),
            wall: points.iter().map(|p| p.1 as u32).collect(),
            v_wall: vec![DVec2::ZERO; n],
            v_move: vec![DVec2::ZERO; n],
            a_wall: vec![DVec2::ZERO; n],
            depth: vec![f64::NAN; n],
            normal: vec![DVec2::ZERO; n],
            lever_floor: 0.25 * volume.sqrt(),
            carry_turns: false,
            inv_nu: 0.0,
            volume,
            m: vec![rho0 * volume; n],
            state: vec![
                DummyState {
                    rho: rho0,
                    inv_rho: 1.0 / rho0,
                    pr2: p0 / (rho0 * rho0),
                    c: eos.c0(),
                    v_ghost: DVec2::ZERO,
                    gain: 0.0,
                };
                n
            ],
            fluid_to_wall: NeighborList::default(),
            wall_to_fluid: NeighborList::default(),
            anderson: anderson::Anderson::default(),
        }
    }

    /// Number of wall particles.
    pub fn len(&self) -> usize {
        self.x.len()
    }

    /// Whether there are none.
    pub fn is_empty(&self) -> bool {
        self.x.is_empty()
    }

    /// Places every particle where its wall's motion has taken it, and
    /// gives it the velocity and acceleration of the wall's point there.
    /// The particles of a wall whose motion maps it onto itself
    /// ([`BoundarySurface::motion_is_tangential`]) stay at `x0`.
    pub fn place(&mut self, walls: &[BoundarySurface], domain: &Domain) {
        let motions: Vec<_> = walls.iter().map(|w| w.motion()).collect();
        let turned: Vec<bool> = (walls.iter())
            .map(|w| self.carry_turns && w.turn_is_invisible())
            .collect();
        let fixed: Vec<bool> = (walls.iter().zip(&turned))
            .map(|(w, &t)| w.motion_is_tangential() && !t)
            .collect();
        for b in 0..self.x.len() {
            let w = self.wall[b] as usize;
            let x = if turned[w] {
                let s = &walls[w];
                DVec2::from_angle(s.angle).rotate(self.x0[b] - s.centre) + s.centre + s.offset
            } else if fixed[w] {
                self.x0[b]
            } else {
                walls[w].to_world(self.x0[b])
            };
            self.x[b] = domain.wrap(x);
            let proj = walls[w].project(x);
            self.depth[b] = -proj.distance;
            self.normal[b] = proj.normal;
            let foot = if motions[w].angular_velocity == 0.0 {
                x
            } else {
                proj.point
            };
            self.v_wall[b] = motions[w].velocity_at(foot);
            // A held particle of a plane sliding along itself that ends
            // (the domain is not periodic along it) enters at rest.
            let t = proj.normal.perp();
            let endless = (t.y.abs() < 1e-12 && domain.periodic[0])
                || (t.x.abs() < 1e-12 && domain.periodic[1]);
            self.v_move[b] = if fixed[w] && motions[w].angular_velocity == 0.0 && !endless {
                DVec2::ZERO
            } else {
                self.v_wall[b]
            };
            self.a_wall[b] = motions[w].acceleration_at(x);
        }
    }

    /// Bytes held.
    pub fn memory_bytes(&self) -> usize {
        use std::mem::size_of;
        (self.x0.capacity() + self.x.capacity()) * size_of::<DVec2>()
            + (self.v_wall.capacity() + self.v_move.capacity()) * size_of::<DVec2>()
            + (self.a_wall.capacity() + self.normal.capacity()) * size_of::<DVec2>()
            + self.depth.capacity() * 8
            + self.wall.capacity() * 4
            + self.m.capacity() * 8
            + self.state.capacity() * size_of::<DummyState>()
            + self.fluid_to_wall.memory_bytes()
            + self.wall_to_fluid.memory_bytes()
    }
}

/// Model 3's state: the wall particles, their lists to and from the
/// fluid, and the scratch of the combined neighbour build.
#[derive(Debug, Clone, Default)]
pub struct DummyModel {
    particles: DummyParticles,
    /// Fluid then wall positions, for the combined neighbour build.
    x_all: Vec<DVec2>,
    /// The combined list before it is split.
    list_all: NeighborList,
    /// Whether some wall's particles change with time: they move with a
    /// wall that does not map onto itself, or carry a velocity that
    /// changes (a belt's stay put with a fixed velocity, set once).
    follow: bool,
    /// `Σ_j |F(r_j)|` over the lattice around a particle with a full
    /// support: the scale of a particle's explicit viscous coupling.
    lattice_coupling: f64,
    /// [`WallModel::viscous_gain`] at the last extrapolation.
    gain: f64,
}

/// `Σ_j |F(r_j)|`, `F = (∂W/∂r)/r`, over the lattice of `spacing` about a
/// site (the site itself excluded).
fn lattice_coupling<K: Kernel>(kernel: &K, spacing: DVec2) -> f64 {
    let reach = (kernel.support() / spacing.x.min(spacing.y)).ceil() as i64;
    let mut s = 0.0;
    for j in -reach..=reach {
        for i in -reach..=reach {
            if i != 0 || j != 0 {
                let g = PairGeometry::new(kernel, i as f64 * spacing.x, j as f64 * spacing.y);
                s += g.f.abs();
            }
        }
    }
    s
}

impl DummyModel {
    /// The ghost velocities carry the profile's curvature that the
    /// momentum balance at the wall implies for the laminar kinematic
    /// viscosity `nu` (m²/s) (module docs).
    pub fn with_laminar_viscosity(mut self, nu: f64) -> Self {
        self.particles.inv_nu = 1.0 / nu;
        self
    }

    /// The wall particles of setup `s`: the lattice of the first liquid
    /// region continued a kernel support deep behind every wall `k` with
    /// `s.behind[k]`, within the domain along periodic axes and up to a
    /// support beyond it along open ones, placed with the walls as they
    /// are now (a lattice site behind another wall, or nearer to it, is
    /// left to that wall's model), with the laminar wall balance where the
    /// viscosity is laminar.
    pub fn build(s: &WallSetup<'_>) -> Self {
        let model = crate::with_kernel!(s.kernel, s.h, |k| Self::behind(&k, s));
        match s.laminar_nu {
            Some(nu) => model.with_laminar_viscosity(nu),
            None => model,
        }
    }

    /// [`DummyModel::build`] for kernel `kernel`, without the laminar
    /// balance.
    fn behind<K: Kernel>(kernel: &K, s: &WallSetup<'_>) -> Self {
        let (origin, spacing) = s.lattice;
        let (domain, support) = (s.domain, s.support);
        let (mut lo, mut hi) = (domain.min, domain.max);
        for axis in 0..2 {
            if !domain.periodic[axis] {
                lo[axis] -= support;
                hi[axis] += support;
            }
        }
        let band = BAND * spacing.x.min(spacing.y);
        let mut points = wall_lattice(s.walls, origin, spacing, lo, hi, support, band);
        points.retain(|p| s.behind[p.1]);
        let mut particles = DummyParticles::new(&points, spacing.x * spacing.y, s.eos);
        particles.carry_turns = s.carry_turns;
        particles.place(s.walls, domain);
        Self {
            particles,
            follow: s.follow,
            lattice_coupling: lattice_coupling(kernel, spacing),
            ..Self::default()
        }
    }

    /// The largest extra explicit viscous coupling a fluid particle gets
    /// from the ghost velocities' extrapolation, over a full support's:
    /// `max_f Σ_b |F_fb| W_bf max(β_b − 1, 0) / Σ_f' W_bf' / Σ_j |F(r_j)|`.
    /// A ghost carrying `β_b W_bf / Σ W_bf` of particle `f`'s velocity
    /// with the opposite sign stiffens `f`'s viscous coupling to it by that
    /// much; Adami et al.'s `β = 1` is what the time step's viscous limit
    /// was set for, so only the excess over it counts. Beside a plane on
    /// the lattice the lever exceeds one only for wall particles deeper than
    /// the fluid's nearest, whose coupling is weak, and the gain is a few
    /// percent; beside a circle whose lattice leaves a liquid particle close
    /// to the surface, the particles behind it take much of its velocity,
    /// and the step must shorten (a Wendland `h = 1.5 dx` annulus is
    /// unstable at the full viscous limit without it).
    fn coupling_gain<K: Kernel>(&self, kernel: &K, domain: &Domain, x: &[DVec2]) -> f64 {
        let d = &self.particles;
        if self.lattice_coupling <= 0.0 || d.state.iter().all(|s| s.gain == 0.0) {
            return 0.0;
        }
        let worst = par::max_of(x.len(), |f| {
            let mut g = 0.0;
            for &b in d.fluid_to_wall.neighbors(f) {
                let b = b as usize;
                let gain = d.state[b].gain;
                if gain > 0.0 {
                    let r = domain.min_image(x[f] - d.x[b]);
                    let pg = PairGeometry::new(kernel, r.x, r.y);
                    g += pg.f.abs() * kernel.w(pg.r) * gain;
                }
            }
            g
        });
        worst / self.lattice_coupling
    }

    /// The wall particles.
    pub fn particles(&self) -> &DummyParticles {
        &self.particles
    }

    /// The wall particles, to extrapolate into.
    pub(super) fn particles_mut(&mut self) -> &mut DummyParticles {
        &mut self.particles
    }

    /// Whether the wall particles move with their walls (or change their
    /// velocity) as the walls move.
    pub fn follows(&self) -> bool {
        self.follow
    }
}

impl WallModel for DummyModel {
    type Term<'a, K: Kernel + 'a, V: PairViscosity + 'a> = AdamiDummies<'a, K, V>;

    fn has_wall_particles(&self) -> bool {
        true
    }

    fn memory(&self) -> ModelMemory {
        ModelMemory::GhostIteration(Box::new(self.particles.anderson.clone()))
    }

    fn restore(&mut self, memory: ModelMemory) -> Result<(), String> {
        match memory {
            ModelMemory::GhostIteration(a) => {
                self.particles.anderson = *a;
                Ok(())
            }
            other => Err(format!("wall particles' memory expected, got {other:?}")),
        }
    }

    /// One build over the fluid and the wall particles together, then
    /// split: the fluid's list, each fluid particle's wall neighbours and
    /// each wall particle's fluid neighbours.
    fn build_list(
        &mut self,
        search: &mut dyn NeighborSearch,
        x: &[DVec2],
        radius: f64,
        domain: &Domain,
        list: &mut NeighborList,
    ) -> Result<(), NeighborError> {
        let d = &mut self.particles;
        self.x_all.clear();
        self.x_all.extend_from_slice(x);
        self.x_all.extend_from_slice(&d.x);
        search.build(&self.x_all, radius, domain, &mut self.list_all)?;
        self.list_all
            .split_into(x.len(), list, &mut d.fluid_to_wall, &mut d.wall_to_fluid);
        Ok(())
    }

    fn walls_moved(&mut self, walls: &[BoundarySurface], domain: &Domain) {
        if self.follow {
            self.particles.place(walls, domain);
        }
    }

    fn walls_restored(&mut self, walls: &[BoundarySurface], domain: &Domain) {
        self.particles.place(walls, domain);
    }

    fn moves_in_list(&self) -> bool {
        self.follow
    }

    fn after_density<K: Kernel>(&mut self, kernel: &K, s: Setting<'_>, p: &Particles) {
        extrapolate_dummies(
            kernel,
            &mut self.particles,
            s.domain,
            (&p.x, &p.v_eval, &p.rho_eval, &p.pr2),
            s.body_force,
            s.eos,
        );
        self.gain = self.coupling_gain(kernel, s.domain, &p.x);
    }

    fn viscous_gain(&self) -> f64 {
        self.gain
    }

    fn term<'a, K: Kernel, V: PairViscosity>(
        &'a self,
        t: TermInputs<'a, K, V>,
    ) -> AdamiDummies<'a, K, V> {
        AdamiDummies {
            kernel: t.kernel,
            viscosity: t.viscosity,
            domain: t.domain,
            x: t.x,
            dummies: &self.particles,
        }
    }

    /// The wall particles' ghost velocities depend on the fluid's new
    /// ones, so the solve is a fixed point on the ghosts: extrapolate them
    /// from the velocities, refresh the walls' constant, solve (same
    /// factor). The map is affine and a contraction (the walls' share of
    /// each diagonal is below one), but its leading eigenvalue is near −1
    /// at a step well above the viscous limit (a ghost takes the opposite
    /// of the velocity beside it). Anderson acceleration (Walker & Ni 2011)
    /// reaches the fixed point in a few solves, and keeps the directions
    /// it explored from one step to the next, where the map's linear part
    /// hardly changes (`ghost_fixed_point`).
    fn close_implicit<K: Kernel, V: PairViscosity, S: ViscousSolve>(
        &mut self,
        kernel: &K,
        viscosity: &V,
        s: Setting<'_>,
        solver: &mut S,
        step: ImplicitStep,
        p: &mut Particles,
    ) -> Result<u64, S::Error> {
        ghost_fixed_point(
            kernel,
            &mut self.particles,
            s,
            solver,
            step,
            p,
            |d, solver, p, v| {
                let term = AdamiDummies {
                    kernel,
                    viscosity,
                    domain: s.domain,
                    x: &p.x,
                    dummies: d,
                };
                solver.refresh_wall_constant(&term, &Fields::of(p, v), step.nu);
            },
        )
    }

    fn memory_bytes(&self) -> usize {
        self.particles.memory_bytes()
            + self.x_all.capacity() * std::mem::size_of::<DVec2>()
            + self.list_all.memory_bytes()
    }
}

/// The implicit viscous solve under wall particles (the doc of
/// [`DummyModel`]'s [`WallModel::close_implicit`]). The unknowns of the
/// fixed point are the wall particles' ghost velocities `y`, the only way
/// the fluid's new velocities enter their own operator: `h(y)` solves with
/// the walls' constant of `y` (`constant(d, solver, p, v)` takes it from
/// the model's whole term at ghost state `d`) and extrapolates the ghosts
/// from the solution. The first `y` is extrapolated from the velocities at
/// the start of the step, `v^n = 2 (v* − dt/2 a) − v_eval` (the closing
/// kick's right-hand side `v*` less the force pass's half kick is
/// `v^{n+½}`, and the first pass set `v_eval = v^{n+½} + (v^{n+½} − v^n)`):
/// the ghosts change little over a step, and the first solve starts close.
/// Anderson acceleration on `y` stops once the ghosts move by less than
/// 1e-6 of the largest velocity in one solve; the fluid's velocities, which
/// the ghosts reach through a contraction, are then as close. The ghosts
/// and the constant are left as the kept velocities give them.
pub(super) fn ghost_fixed_point<K: Kernel, S: ViscousSolve>(
    kernel: &K,
    dummies: &mut DummyParticles,
    s: Setting<'_>,
    solver: &mut S,
    step: ImplicitStep,
    p: &mut Particles,
    constant: impl Fn(&DummyParticles, &mut S, &Particles, &[DVec2]),
) -> Result<u64, S::Error> {
    let ImplicitStep { theta, dt, .. } = step;
    let rhs = p.v.clone();
    let scale = rhs.iter().map(|v| v.length()).fold(0.0, f64::max);
    let tol = 1e-6 * scale.max(f64::MIN_POSITIVE);
    let extrapolate = |d: &mut DummyParticles, p: &Particles, v: &[DVec2]| {
        extrapolate_dummies(
            kernel,
            d,
            s.domain,
            (&p.x, v, &p.rho_eval, &p.pr2),
            s.body_force,
            s.eos,
        );
    };
    let ghosts = |d: &DummyParticles| d.state.iter().map(|g| g.v_ghost).collect::<Vec<_>>();
    let half = 0.5 * dt;
    let start: Vec<DVec2> = (rhs.iter().zip(&p.a).zip(&p.v_eval))
        .map(|((r, a), ve)| 2.0 * (*r - half * *a) - *ve)
        .collect();
    extrapolate(dummies, p, &start);
    let mut y = ghosts(dummies);
    let mut anderson = std::mem::take(&mut dummies.anderson);
    anderson.restart();
    let mut solves = 0;
    let mut result = Ok(());
    for _ in 0..200 {
        constant(dummies, solver, p, &p.v);
        p.v.clone_from(&rhs);
        if let Err(e) = solver.solve(theta, dt, &p.m, &mut p.v) {
            result = Err(e);
            break;
        }
        solves += 1;
        extrapolate(dummies, p, &p.v);
        let hy = ghosts(dummies);
        let f: Vec<DVec2> = hy.iter().zip(&y).map(|(h, y)| *h - *y).collect();
        let residual = f.iter().map(|v| v.length()).fold(0.0, f64::max);
        if residual <= tol {
            break;
        }
        y = anderson.next(f, hy);
        for (g, y) in dummies.state.iter_mut().zip(&y) {
            g.v_ghost = *y;
        }
    }
    dummies.anderson = anderson;
    result?;
    constant(dummies, solver, p, &p.v);
    Ok(solves)
}

/// The extrapolation of Adami et al. (2012, eq. 27) and the linear one of
/// the velocity through the surface (module docs): each wall particle's
/// pressure, density and ghost velocity from the fluid around it. A wall
/// particle with no fluid in reach keeps the rest state and the wall's
/// velocity; one not yet placed on its wall (depth NaN) takes `β = 1`. The
/// liquid's fields are `(x, v, rho, pr2)`: positions, predicted velocities,
/// and the densities and `p/ρ²` at which the pair sums are evaluated.
pub fn extrapolate_dummies<K: Kernel>(
    kernel: &K,
    dummies: &mut DummyParticles,
    domain: &Domain,
    (x, v, rho, pr2): (&[DVec2], &[DVec2], &[f64], &[f64]),
    body_force: DVec2,
    eos: &Eos,
) {
    let DummyParticles {
        x: xb,
        v_wall,
        a_wall,
        depth,
        normal,
        state,
        lever_floor,
        inv_nu,
        wall_to_fluid,
        ..
    } = dummies;
    let floor = *lever_floor;
    let inv_nu = *inv_nu;
    let p_rest = eos.pressure(eos.rho0());
    par::for_each_mut(state, |b, s| {
        let (mut sw, mut sp, mut sr, mut sv) = (0.0, 0.0, DVec2::ZERO, DVec2::ZERO);
        let (mut sg, mut ss) = (DVec2::ZERO, 0.0);
        let (nb, db) = (normal[b], depth[b]);
        for &f in wall_to_fluid.neighbors(b) {
            let f = f as usize;
            let r = domain.min_image(xb[b] - x[f]);
            let w = kernel.w(r.length());
            sw += w;
            sp += (pr2[f] * rho[f] * rho[f]) * w;
            sr += (rho[f] * w) * r;
            sv += w * v[f];
            sg += w * r;
            if inv_nu != 0.0 {
                let s = -nb.dot(r) - db;
                ss += w * s * s;
            }
        }
        let vw = v_wall[b];
        let (pb, v_tilde) = if sw > 0.0 {
            ((sp + (body_force - a_wall[b]).dot(sr)) / sw, sv / sw)
        } else {
            (p_rest, vw)
        };
        // The lever of the linear extrapolation through the surface: the
        // depth of the wall particle over the height above the surface of
        // its fluid neighbours' kernel-weighted centroid, `x_b − sg/sw`.
        let (beta, lever) = if sw > 0.0 && db.is_finite() {
            let above = (-nb.dot(sg / sw) - db).max(floor);
            (db / above, above)
        } else {
            (1.0, f64::NAN)
        };
        // The quadratic term of the wall balance's curvature.
        let bend = if inv_nu != 0.0 && lever.is_finite() {
            let forcing = body_force - a_wall[b];
            let half_curvature = -0.5 * inv_nu * (forcing - forcing.dot(nb) * nb);
            half_curvature * (db * (db + ss / sw / lever))
        } else {
            DVec2::ZERO
        };
        let rho_b = eos.density(pb);
        let inv = 1.0 / rho_b;
        *s = DummyState {
            rho: rho_b,
            inv_rho: inv,
            pr2: pb * inv * inv,
            c: eos.sound_speed(rho_b),
            v_ghost: vw + beta * (vw - v_tilde) + bend,
            gain: if sw > 0.0 {
                (beta - 1.0).max(0.0) / sw
            } else {
                0.0
            },
        };
    });
}

/// The dummy-particle wall term.
pub struct AdamiDummies<'a, K, V> {
    /// Smoothing kernel.
    pub kernel: &'a K,
    /// The viscous pair term the fluid uses.
    pub viscosity: &'a V,
    /// Domain (for minimum images).
    pub domain: &'a Domain,
    /// Fluid positions.
    pub x: &'a [DVec2],
    /// The wall particles.
    pub dummies: &'a DummyParticles,
}

impl<K: Kernel, V: PairViscosity> WallTerm for AdamiDummies<'_, K, V> {
    fn stand_ins(&self, i: usize, liquid: &super::Liquid<'_>, f: &mut dyn FnMut(super::StandIn)) {
        let d = self.dummies;
        let xi = self.x[i];
        for &b in d.fluid_to_wall.neighbors(i) {
            let b = b as usize;
            f(super::StandIn {
                r: self.domain.min_image(xi - d.x[b]),
                volume: d.volume,
                v: if liquid.v.is_some() {
                    d.state[b].v_ghost
                } else {
                    DVec2::ZERO
                },
                rho: d.state[b].rho,
            });
        }
    }

    fn stand_in_rows(&self, liquid: &super::Liquid<'_>) -> Option<super::StandInRows<'_>> {
        let d = self.dummies;
        Some(super::StandInRows {
            list: &d.fluid_to_wall,
            x: &d.x,
            volume: vec![d.volume; d.x.len()],
            v: if liquid.v.is_some() {
                d.state.iter().map(|s| s.v_ghost).collect()
            } else {
                Vec::new()
            },
            rho: d.state.iter().map(|s| s.rho).collect(),
        })
    }

    fn fills_walls(&self) -> bool {
        true
    }

    #[inline]
    fn density(&self, i: usize) -> f64 {
        let d = self.dummies;
        let xi = self.x[i];
        let mut s = 0.0;
        for &b in d.fluid_to_wall.neighbors(i) {
            let b = b as usize;
            s += d.m[b] * self.kernel.w(self.domain.min_image(xi - d.x[b]).length());
        }
        s
    }

    #[inline]
    fn continuity(&self, i: usize, v: &[DVec2]) -> f64 {
        let d = self.dummies;
        let xi = self.x[i];
        let vi = v[i];
        let mut s = 0.0;
        for &b in d.fluid_to_wall.neighbors(i) {
            let b = b as usize;
            let r = self.domain.min_image(xi - d.x[b]);
            let vb = d.v_move[b];
            s += d.m[b] * (vi - vb).dot(self.kernel.grad(r, r.length()));
        }
        s
    }

    #[inline]
    fn accel(&self, i: usize, f: &Fields<'_>, only: Option<usize>) -> DVec2 {
        let d = self.dummies;
        let xi = f.x[i];
        let vi = f.v[i];
        let pri = f.pr2[i];
        let own = OwnFields::of(f, i);
        let (mut ax, mut ay) = (0.0, 0.0);
        for &b in d.fluid_to_wall.neighbors(i) {
            let b = b as usize;
            if only.is_some_and(|o| o != d.wall[b] as usize) {
                continue;
            }
            let s = d.state[b];
            let rij = self.domain.min_image(xi - d.x[b]);
            let vij = vi - s.v_ghost;
            let (tx, ty) = pair_momentum(
                self.viscosity,
                &PairGeometry::new(self.kernel, rij.x, rij.y),
                (vij.x, vij.y),
                pri + s.pr2,
                d.m[b],
                &own,
                Values {
                    rho: s.rho,
                    inv_rho: s.inv_rho,
                    c: s.c,
                    lap: own.lap,
                },
            );
            ax += tx;
            ay += ty;
        }
        DVec2::new(ax, ay)
    }

    /// The wall particles' ghost velocities are taken as they were last
    /// extrapolated (lagged): each adds `K` to the diagonal and `−K v_b` to
    /// the constant, so the operator keeps the fluid's sparsity pattern.
    fn laminar_row(
        &self,
        i: usize,
        f: &Fields<'_>,
        nu: f64,
        _off: &mut dyn FnMut(usize, f64),
    ) -> (f64, DVec2) {
        let d = self.dummies;
        let xi = f.x[i];
        let (mut diag, mut c) = (0.0, DVec2::ZERO);
        for &b in d.fluid_to_wall.neighbors(i) {
            let b = b as usize;
            let s = d.state[b];
            let rij = self.domain.min_image(xi - d.x[b]);
            let g = PairGeometry::new(self.kernel, rij.x, rij.y);
            let k = morris_coefficient(d.m[b], nu, f.inv_rho[i], s.inv_rho, g.f)
                * held_tensor_factor(f.lap, i, None, rij);
            diag += k;
            c -= k * s.v_ghost;
        }
        (diag, c)
    }
}
