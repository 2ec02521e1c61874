//! A built simulation and its time step.
//!
//! [`Simulation::new`] turns a validated [`Scene`] into particles on their
//! lattice, walls, the equation of state and the chosen physics terms
//! (`build`); [`Simulation::step`] advances one kick-drift-kick step, the
//! recipe in `step` over stages that own their state:
//!
//! | stage | file | owns |
//! |---|---|---|
//! | the neighbour list with its skin | `lists` | the search, the list, the positions it was built at |
//! | the walls' motion | `walls` | surfaces, motions, the poses of the last build, torque centres |
//! | the penalty contact | `contact` | the contact pass, its candidates |
//! | the pair passes | `passes` | (none: density and forces on the particle arrays) |
//! | particle shifting | `shift` | the law, the concentration, the shifts |
//! | density diffusion | `diffusion` | the coefficients, the rates |
//! | the implicit viscous solve | `implicit` | the factor and its pattern |
//! | the open boundaries | `buffers` | the openings, the next particle id, the mass through each side |
//! | the watchdog | `watchdog` | the bounds, the maxima over the run |
//! | the wall loads | `loads` | the loads of the last evaluation, their integrals, the particles near each wall |
//!
//! The wall model (`sph_core::walls::AnyWallModel`) owns its own state.
//! The kernel and the viscous term are chosen once (`crate::plan`): the
//! whole step is compiled for the scene's pair, and a step makes one
//! dynamic call.

mod buffers;
mod build;
mod contact;
mod diffusion;
mod implicit;
mod lists;
mod loads;
mod passes;
mod report;
mod shift;
mod step;
mod walls;
mod watchdog;

pub use crate::viscosity::Viscous;
pub use build::MAX_WALL_LATTICE_SITES;
pub use contact::ContactStage;
pub(crate) use loads::{LoadMemory, LoadStage};
pub use loads::{WallLoad, WallLoads};
pub use report::{Derived, Extremes, ImplicitCounts, PhaseTimes, WallInfo};
pub use walls::Walls;
pub use watchdog::{Diagnosis, StepError, Watchdog};

pub(crate) use lists::{ListMemory, NeighborLists};
pub(crate) use walls::WallState;

use crate::plan::Plan;
use crate::scene::Scene;
use diffusion::DiffusionStage;
use glam::DVec2;
use implicit::ImplicitStage;
use passes::DensityScheme;
use shift::ShiftStage;
use sph_boundary::Surface;
use sph_core::laminar_tensors::LaminarTensors;
use sph_core::walls::AnyWallModel;
use sph_core::{Domain, Eos, EquationOfState, NeighborList, Particles, TimeStepLimits};
use std::sync::Arc;

/// A simulation ready to step.
pub struct Simulation {
    /// The scene, every default resolved.
    pub scene: Scene,
    /// Derived quantities.
    pub derived: Derived,
    /// Domain and periodic axes.
    pub domain: Domain,
    /// Fluid particles.
    pub particles: Particles,
    /// The walls and their motion.
    pub walls: Walls,
    /// Equation of state.
    pub eos: Eos,
    /// Simulated time (s).
    pub time: f64,
    /// Steps taken.
    pub steps: u64,
    /// Time per phase so far.
    pub phases: PhaseTimes,
    /// The limits of the last step.
    pub limits: TimeStepLimits,
    /// Maxima after the last evaluation.
    pub extremes: Extremes,
    /// The watchdog and the maxima over the run.
    pub watchdog: Watchdog,
    /// The penalty contact.
    pub contact: ContactStage,
    /// The walls' loads and their integrals over the steps.
    pub(crate) loads: LoadStage,
    /// The wall model and its state (`sph_core::walls`).
    pub model: AnyWallModel,
    /// The neighbour list and what decides when it is rebuilt.
    pub(crate) lists: NeighborLists,
    /// The step's optional stages.
    stages: Stages,
    /// The kernel and viscous term, resolved once (`crate::plan`).
    plan: Arc<dyn Plan<Simulation>>,
}

/// What the open boundaries keep between steps.
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
pub(crate) struct OpenMemory {
    /// The identifier of the next particle an inlet creates.
    next_id: u32,
    /// The mass through each opening so far.
    crossed: Vec<f64>,
    /// Each opening's running mean outflow (non-reflecting outlets).
    outflow: Vec<buffers::MeanOutflow>,
}

/// The stages a scene may leave out, and the constants of the step.
struct Stages {
    /// Particle shifting, if the scene asks for it.
    shift: Option<ShiftStage>,
    /// Density diffusion, if the scene asks for it.
    diffusion: Option<DiffusionStage>,
    /// The implicit viscous solve (implicit schemes only).
    implicit: Option<ImplicitStage>,
    /// The laminar operator's per-particle tensors, where the scene
    /// normalises it so.
    tensors: Option<LaminarTensors>,
    /// How the density is taken.
    density: DensityScheme,
    /// Body force per unit mass.
    body: DVec2,
    /// The shortest contact period of the walls (the contact's step limit).
    contact_period: Option<f64>,
    /// The open boundaries' buffer bands, if the scene has any.
    buffers: Option<buffers::BufferStage>,
}

impl Stages {
    /// The laminar tensors' arrays for the pair passes (empty under the
    /// lattice constant).
    fn tensors(&self) -> [&[f64]; 3] {
        self.tensors
            .as_ref()
            .map_or([&[], &[], &[]], LaminarTensors::slices)
    }

    /// The liquid's pair passes in a step: the density and force passes
    /// (one fused pass under continuity with Heun's integrator), the
    /// shift's, the density diffusion's and the laminar tensors'.
    fn pair_passes(&self) -> usize {
        let density = if self.density.one_pass { 1 } else { 2 };
        density
            + self.shift.as_ref().map_or(0, ShiftStage::pair_passes)
            + usize::from(self.diffusion.is_some())
            + usize::from(self.tensors.is_some())
    }
}

/// The wall model's term for the liquid at positions `$x`, masses `$m`,
/// with a kernel and viscous term, bound to `$t` for `$e`: each model its
/// own monomorphised code.
macro_rules! with_wall_term {
    ($model:expr, $setting:expr, $kernel:expr, $visc:expr, $x:expr, $m:expr, |$t:ident| $e:expr) => {{
        let s: sph_core::walls::Setting<'_> = $setting;
        sph_core::with_wall_model!($model, |wm| {
            #[allow(unused_imports)]
            use sph_core::walls::{WallModel as _, WallTerm as _};
            let $t = &wm.term(sph_core::walls::TermInputs {
                kernel: $kernel,
                viscosity: $visc,
                list: s.list,
                domain: s.domain,
                x: $x,
                m: $m,
                body_force: s.body_force,
                eos: s.eos,
            });
            $e
        })
    }};
}
pub(crate) use with_wall_term;

/// The setting a wall model reads (`sph_core::walls::Setting`), from a
/// simulation's fields one by one (so that the others stay free to
/// borrow).
macro_rules! setting {
    ($sim:ident) => {
        sph_core::walls::Setting {
            domain: &$sim.domain,
            list: &$sim.lists.list,
            body_force: $sim.stages.body,
            eos: &$sim.eos,
        }
    };
}
pub(crate) use setting;

impl Simulation {
    /// Advances one step; the size comes from the time-step rule, cut so
    /// as not to pass `t_max`.
    pub fn step(&mut self, t_max: f64) -> Result<f64, StepError> {
        let plan = Arc::clone(&self.plan);
        plan.step(self, t_max)
    }

    /// The walls' surfaces.
    pub fn surfaces(&self) -> &[sph_boundary::BoundarySurface] {
        self.walls.surfaces()
    }

    /// Counts of the implicit viscous solver so far; `None` when the
    /// viscosity is explicit.
    pub fn implicit_counts(&self) -> Option<ImplicitCounts> {
        self.stages.implicit.as_ref().map(ImplicitStage::counts)
    }

    /// The neighbour list of the current positions.
    pub fn neighbor_list(&self) -> &NeighborList {
        &self.lists.list
    }

    /// Neighbour-list builds so far (the first included).
    pub fn list_builds(&self) -> u64 {
        self.lists.builds
    }

    /// FNV-1a hash (16 hex digits) of the bits of every particle's
    /// position, velocity and density, in storage order.
    pub fn state_digest(&self) -> String {
        let p = &self.particles;
        let mut h = crate::hash::Fnv1a::new();
        for i in 0..p.len() {
            for x in [p.x[i].x, p.x[i].y, p.v[i].x, p.v[i].y, p.rho[i]] {
                h.write(&x.to_bits().to_le_bytes());
            }
        }
        format!("{:016x}", h.finish())
    }

    /// The pressures `p(ρ_i)` of the particles' densities, by the equation
    /// of state (15) (the step keeps only `p/ρ²` at its evaluation density).
    pub fn pressures(&self) -> Vec<f64> {
        (0..self.particles.len())
            .map(|i| self.pressure(i))
            .collect()
    }

    /// Particle `i`'s pressure `p(ρ_i)` (see [`Self::pressures`]).
    pub fn pressure(&self, i: usize) -> f64 {
        self.eos.state(self.particles.rho[i]).0
    }

    /// Bytes held by the particle arrays, the neighbour list and the step's
    /// scratch arrays.
    pub fn state_bytes(&self) -> usize {
        self.particles.memory_bytes()
            + self.lists.memory_bytes()
            + self.model.memory_bytes()
            + self.contact.memory_bytes()
            + self.loads.memory_bytes()
    }

    /// Particles that have left the fluid's space: past a wall by more than
    /// half a spacing, or outside the domain along an open axis.
    pub fn particles_outside(&self) -> usize {
        let tol = 0.5 * self.derived.dx;
        self.particles
            .x
            .iter()
            .filter(|x| {
                let past_wall =
                    (self.walls.surfaces().iter()).any(|w| w.signed_distance(**x) < -tol);
                let out = (0..2).any(|a| {
                    !self.domain.periodic[a]
                        && (x[a] < self.domain.min[a] - tol || x[a] > self.domain.max[a] + tol)
                });
                past_wall || out
            })
            .count()
    }

    /// What the open boundaries keep between steps, for a checkpoint.
    pub(crate) fn open_memory(&self) -> Option<OpenMemory> {
        self.stages.buffers.as_ref().map(|b| OpenMemory {
            next_id: b.next_id,
            crossed: b.crossed.clone(),
            outflow: b.outflow.clone(),
        })
    }

    /// Restores [`Self::open_memory`]; false when it does not fit the
    /// scene's open boundaries.
    pub(crate) fn restore_open(&mut self, m: Option<OpenMemory>) -> bool {
        match (self.stages.buffers.as_mut(), m) {
            (None, None) => true,
            (Some(b), Some(m))
                if m.crossed.len() == b.crossed.len() && m.outflow.len() == b.outflow.len() =>
            {
                b.next_id = m.next_id;
                b.crossed = m.crossed;
                b.outflow = m.outflow;
                true
            }
            _ => false,
        }
    }

    /// The open boundaries, with the mass each has passed so far (kg per
    /// unit depth: into the domain at an inlet, out of it at an outlet).
    pub fn openings(&self) -> Option<(&[crate::open::Opening], &[f64])> {
        (self.stages.buffers.as_ref()).map(|b| (b.openings.as_slice(), b.crossed.as_slice()))
    }

    /// Builds the neighbour list of the current positions (the wall
    /// model's particles joining the build where it has them); the walls'
    /// poses become those the list was built at.
    pub(crate) fn rebuild(&mut self) -> Result<(), StepError> {
        self.lists
            .build(&mut self.model, &self.particles.x, &self.domain)?;
        self.walls.mark_reference();
        self.contact.pass.forget_candidates();
        self.loads.forget_near();
        Ok(())
    }

    /// Rebuilds the list as it was at its last build (positions `x_ref`,
    /// walls at the poses of that build), for a resumed run; the current
    /// state is left as it is.
    pub(crate) fn rebuild_as_before(&mut self) -> Result<(), StepError> {
        let stale = self.lists.stale;
        let x_now = std::mem::replace(&mut self.particles.x, self.lists.x_ref.clone());
        let (poses, reference) = (self.walls.poses(), self.walls.reference_poses());
        self.walls.set_poses(&reference);
        self.model
            .walls_restored(self.walls.surfaces(), &self.domain);
        let r = self.rebuild();
        self.particles.x = x_now;
        self.walls.set_poses(&poses);
        self.model
            .walls_restored(self.walls.surfaces(), &self.domain);
        self.walls.set_reference_poses(&reference);
        self.lists.stale = stale;
        self.lists
            .measure_from_reference(&self.particles.x, &self.domain);
        r
    }
}
