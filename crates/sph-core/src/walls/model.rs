//! The wall model's lifecycle ([`WallModel`]) and the registry of the
//! models a run chooses from: [`WallModelKind`] (the scene's name for each,
//! and what the rest of the run must know of it), [`AnyWallModel`] (the
//! built model with its state) and [`crate::with_wall_model`].
//!
//! Adding a wall model is one file in this folder with its state as a type
//! implementing [`WallModel`] and the [`WallTerm`] it lends the passes,
//! plus its entry here: a [`WallModelKind`] variant with an arm in each of
//! its methods, an [`AnyWallModel`] variant with its arm of
//! [`crate::with_wall_model`], and, if it keeps state that the scene does
//! not rebuild, a [`ModelMemory`] variant.

use super::{DummyModel, MirrorModel, MirrorWithWallLayer, NoWall, SemiAnalyticModel, WallTerm};
use crate::anderson::Anderson;
use crate::eos::Eos;
use crate::forces::Fields;
use crate::particles::Particles;
use crate::viscosity::PairViscosity;
use crate::{Kernel, KernelKind};
use glam::DVec2;
use serde::{Deserialize, Serialize};
use sph_boundary::BoundarySurface;
use sph_neighbors::{Domain, NeighborError, NeighborList, NeighborSearch};

/// What a wall model's term reads of the run besides its own state.
#[derive(Debug)]
pub struct TermInputs<'a, K, V> {
    /// Smoothing kernel.
    pub kernel: &'a K,
    /// The viscous pair term the fluid uses.
    pub viscosity: &'a V,
    /// The fluid's neighbour list.
    pub list: &'a NeighborList,
    /// Domain (for minimum images).
    pub domain: &'a Domain,
    /// Fluid positions.
    pub x: &'a [DVec2],
    /// Fluid masses.
    pub m: &'a [f64],
    /// Body force per unit mass.
    pub body_force: DVec2,
    /// The equation of state.
    pub eos: &'a Eos,
}

impl<K, V> Clone for TermInputs<'_, K, V> {
    fn clone(&self) -> Self {
        *self
    }
}
impl<K, V> Copy for TermInputs<'_, K, V> {}

/// Where the walls are: what a wall model reads of the run outside the
/// fluid's fields.
#[derive(Debug, Clone, Copy)]
pub struct Setting<'a> {
    /// Domain (for minimum images).
    pub domain: &'a Domain,
    /// The fluid's neighbour list.
    pub list: &'a NeighborList,
    /// Body force per unit mass.
    pub body_force: DVec2,
    /// The equation of state.
    pub eos: &'a Eos,
}

/// One implicit viscous solve's parameters: `(I − θ dt L) v = v + θ dt c`
/// with the laminar operator of coefficient `nu` (`ν/K`).
#[derive(Debug, Clone, Copy)]
pub struct ImplicitStep {
    /// `θ` (1: backward Euler, ½: Crank–Nicolson).
    pub theta: f64,
    /// The step (s).
    pub dt: f64,
    /// The operator's coefficient `ν/K` (m²/s).
    pub nu: f64,
}

/// The implicit viscous solver as a wall model drives it
/// (`crate::implicit::ImplicitViscosity`, with the `implicit` feature): the
/// operator `L` is factorised for the step; the walls' constant `c` may be
/// refreshed between solves.
pub trait ViscousSolve {
    /// Why a solve failed.
    type Error;
    /// Solves `(I − θ dt L) v_new = v + θ dt c` in place (`v` holds the
    /// right-hand side's velocities on entry), masses `m`.
    fn solve(&self, theta: f64, dt: f64, m: &[f64], v: &mut [DVec2]) -> Result<(), Self::Error>;
    /// Takes the walls' constant `c` from `wall`'s laminar rows at the
    /// fields `f`, operator coefficient `nu`.
    fn refresh_wall_constant<W: WallTerm>(&mut self, wall: &W, f: &Fields<'_>, nu: f64);
}

/// A wall model: its state, and what it does at each stage of a step.
///
/// The step calls, in order: [`WallModel::build_list`] whenever the
/// neighbour list is rebuilt; [`WallModel::walls_moved`] after the walls
/// move; [`WallModel::prepare`] after the contact pass (which marks the
/// particles near a wall); the density pass with [`WallModel::term`];
/// [`WallModel::after_density`]; the force pass with the term again; and,
/// under an implicit viscous scheme, [`WallModel::close_implicit`]. The
/// defaults are those of a model without state.
pub trait WallModel: Send + Sync {
    /// The model's contribution to the fluid's sums, borrowing its state.
    type Term<'a, K: Kernel + 'a, V: PairViscosity + 'a>: WallTerm
    where
        Self: 'a;

    /// The fluid's neighbour list of positions `x` within `radius` (the
    /// model's own particles joining the build where it has them).
    fn build_list(
        &mut self,
        search: &mut dyn NeighborSearch,
        x: &[DVec2],
        radius: f64,
        domain: &Domain,
        list: &mut NeighborList,
    ) -> Result<(), NeighborError> {
        search.build(x, radius, domain, list)
    }

    /// The walls have moved (their poses and motions are those of the
    /// step's end).
    fn walls_moved(&mut self, _walls: &[BoundarySurface], _domain: &Domain) {}

    /// The walls were set to a saved pose (a resumed run).
    fn walls_restored(&mut self, walls: &[BoundarySurface], domain: &Domain) {
        self.walls_moved(walls, domain);
    }

    /// Whether the model's own particles are in the neighbour list and
    /// move with their walls (their displacement then counts toward the
    /// list's skin).
    fn moves_in_list(&self) -> bool {
        false
    }

    /// After the contact pass, before the density pass: `x` the fluid's
    /// positions, `candidates` the particles that can be near a wall (all
    /// when `None`), `setting` the fluid's current neighbour list.
    fn prepare(
        &mut self,
        _walls: &[BoundarySurface],
        _x: &[DVec2],
        _support: f64,
        _candidates: Option<&[u32]>,
        _setting: Setting<'_>,
    ) {
    }

    /// After the density pass, before the force pass (the fluid's
    /// densities, pressures and predicted velocities are current).
    fn after_density<K: Kernel>(&mut self, _kernel: &K, _setting: Setting<'_>, _p: &Particles) {}

    /// How much the model's stand-ins raise the stiffest fluid particle's
    /// explicit viscous coupling above what the time step's viscous limit
    /// allows for (`0`: not at all); the limit is divided by one plus it.
    /// Current after [`WallModel::after_density`].
    fn viscous_gain(&self) -> f64 {
        0.0
    }

    /// The model's term.
    fn term<'a, K: Kernel, V: PairViscosity>(
        &'a self,
        inputs: TermInputs<'a, K, V>,
    ) -> Self::Term<'a, K, V>;

    /// The implicit viscous solve of a step, on the solver's factor of
    /// this step: `p.v` holds the right-hand side's velocities on entry
    /// and the new velocities on return. Returns the number of solves.
    fn close_implicit<K: Kernel, V: PairViscosity, S: ViscousSolve>(
        &mut self,
        _kernel: &K,
        _viscosity: &V,
        _setting: Setting<'_>,
        solver: &mut S,
        step: ImplicitStep,
        p: &mut Particles,
    ) -> Result<u64, S::Error> {
        solver.solve(step.theta, step.dt, &p.m, &mut p.v)?;
        Ok(1)
    }

    /// Each of the `n` particles' mark of nearness to a wall, for the
    /// contact pass to set where the model wants it (model 2's frames):
    /// anything but `u32::MAX` for a particle within a support of some
    /// wall. Marks of particles the pass does not visit keep their value.
    fn near_marks(&mut self, _n: usize) -> Option<&mut [u32]> {
        None
    }

    /// Whether wall particles stand behind some wall (a leak then got past
    /// them, not past the contact alone).
    fn has_wall_particles(&self) -> bool {
        false
    }

    /// The parts of wall `wall` whose terms add up to its force
    /// ([`WallTerm::accel`]'s `only`).
    fn parts_of(&self, wall: usize) -> Vec<usize> {
        vec![wall]
    }

    /// What the model keeps between steps that the scene does not rebuild
    /// (a checkpoint carries it).
    fn memory(&self) -> ModelMemory {
        ModelMemory::None
    }

    /// Takes back what [`WallModel::memory`] gave; an error says what does
    /// not match.
    fn restore(&mut self, memory: ModelMemory) -> Result<(), String> {
        match memory {
            ModelMemory::None => Ok(()),
            other => Err(format!("no memory expected, got {other:?}")),
        }
    }

    /// Bytes held.
    fn memory_bytes(&self) -> usize {
        0
    }
}

/// Model 1: the walls act only through the penalty contact; no term.
#[derive(Debug, Clone, Copy, Default)]
pub struct PenaltyOnly;

impl WallModel for PenaltyOnly {
    type Term<'a, K: Kernel + 'a, V: PairViscosity + 'a> = NoWall;

    fn term<'a, K: Kernel, V: PairViscosity>(&'a self, _: TermInputs<'a, K, V>) -> NoWall {
        NoWall
    }

    fn parts_of(&self, _: usize) -> Vec<usize> {
        Vec::new()
    }
}

/// How the walls act on the liquid: the scene's choice of wall model
/// (`wall_model`), one for all its walls.
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize, Default,
)]
#[serde(rename_all = "snake_case")]
pub enum WallModelKind {
    /// Model 1, the paper's: penalty contact (25)–(26) and Coulomb friction
    /// (27)–(28) on each particle that comes within the contact radius;
    /// nothing else (a particle beside a wall misses the part of its kernel
    /// support inside the wall).
    #[default]
    Penalty,
    /// Model 2: mirror ghosts reflected across the analytic surfaces,
    /// computed on the fly, with no-slip velocity and hydrostatic pressure;
    /// the penalty contact stays as the guard against leaks, without
    /// friction (the ghosts give the no-slip condition).
    Mirror,
    /// Model 3: fixed wall (dummy) particles, a kernel support deep behind
    /// each surface on the fluid's lattice, with pressure and no-slip
    /// velocity extrapolated from the fluid (Adami, Hu & Adams 2012); no
    /// penalty contact.
    Dummy,
    /// Model 4: the walls' analytic surfaces themselves: every sum
    /// renormalised by the liquid's share `γ` of the kernel support, exact
    /// from the geometry, with the wall's pressure and shear as kernel
    /// integrals over its solid (no wall particles, no ghosts); the
    /// penalty contact stays as a backstop a quarter spacing from the
    /// surface, without friction.
    SemiAnalytic,
}

impl WallModelKind {
    /// Every model, in order.
    pub const ALL: [WallModelKind; 4] = [
        WallModelKind::Penalty,
        WallModelKind::Mirror,
        WallModelKind::Dummy,
        WallModelKind::SemiAnalytic,
    ];

    /// The name scenes and the command line use.
    pub fn name(self) -> &'static str {
        match self {
            WallModelKind::Penalty => "penalty",
            WallModelKind::Mirror => "mirror",
            WallModelKind::Dummy => "dummy",
            WallModelKind::SemiAnalytic => "semi_analytic",
        }
    }

    /// One line on what the model is, for a run's description.
    pub fn describe(self) -> &'static str {
        match self {
            WallModelKind::Penalty => "1 (penalty contact and friction)",
            WallModelKind::Mirror => "2 (mirror ghosts, penalty guard)",
            WallModelKind::Dummy => "3 (Adami dummy particles)",
            WallModelKind::SemiAnalytic => "4 (semi-analytic surfaces: exact kernel integrals)",
        }
    }

    /// How near a wall (in lattice spacings) the liquid's lattice sites are
    /// kept when a region is filled: under model 1 the contact's rest
    /// distance, half a spacing; beside mirror images a quarter (the
    /// images then sit at least half a spacing from the particles); in
    /// front of wall particles the band they leave ([`super::DUMMY_BAND`]).
    pub fn fill_clearance(self) -> f64 {
        match self {
            WallModelKind::Penalty | WallModelKind::SemiAnalytic => 0.5 * (1.0 - 1e-9),
            WallModelKind::Mirror => 0.25,
            WallModelKind::Dummy => super::DUMMY_BAND,
        }
    }

    /// Whether wall particles stand behind a wall, `images_continue` telling
    /// whether the wall's mirror images would continue the liquid's lattice
    /// (a plane or box whose faces lie midway between two rows of sites,
    /// at rest across itself; see [`MirrorWithWallLayer`]).
    pub fn stands_behind(self, images_continue: bool) -> bool {
        match self {
            WallModelKind::Penalty | WallModelKind::SemiAnalytic => false,
            WallModelKind::Mirror => !images_continue,
            WallModelKind::Dummy => true,
        }
    }

    /// Whether the walls' Coulomb friction acts (where the model gives no
    /// no-slip condition of its own: friction would add a second drag).
    pub fn has_friction(self) -> bool {
        match self {
            WallModelKind::Penalty => true,
            WallModelKind::Mirror | WallModelKind::Dummy | WallModelKind::SemiAnalytic => false,
        }
    }

    /// The penalty contact's reach in lattice spacings where no wall
    /// particles stand behind the wall: the rest distance of model 1 (and
    /// model 2's guard), half a spacing; a quarter under model 4, whose
    /// contact is a backstop inside the band where the liquid rests.
    pub fn contact_reach(self) -> f64 {
        match self {
            WallModelKind::SemiAnalytic => 0.25,
            _ => 0.5,
        }
    }

    /// Whether the model holds the liquid to the wall's velocity (no slip)
    /// through its pair terms, so that the viscous stress at the wall is
    /// the liquid's shear against the wall's motion.
    pub fn is_no_slip(self) -> bool {
        match self {
            WallModelKind::Penalty => false,
            WallModelKind::Mirror | WallModelKind::Dummy | WallModelKind::SemiAnalytic => true,
        }
    }

    /// The built model of walls `s.walls` (model 1 where there are none).
    pub fn build(self, s: &WallSetup<'_>) -> AnyWallModel {
        if s.walls.is_empty() {
            return AnyWallModel::Penalty(PenaltyOnly);
        }
        match self {
            WallModelKind::Penalty => AnyWallModel::Penalty(PenaltyOnly),
            WallModelKind::Mirror => MirrorWithWallLayer::build(s),
            WallModelKind::Dummy => AnyWallModel::Dummy(Box::new(DummyModel::build(s))),
            WallModelKind::SemiAnalytic => {
                AnyWallModel::SemiAnalytic(Box::new(SemiAnalyticModel::build(s, s.wall_nu)))
            }
        }
    }
}

impl std::str::FromStr for WallModelKind {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        let names: Vec<&str> = WallModelKind::ALL.iter().map(|m| m.name()).collect();
        WallModelKind::ALL
            .into_iter()
            .find(|m| m.name() == s)
            .ok_or_else(|| {
                format!(
                    "unknown wall model `{s}` (expected one of {})",
                    names.join(", ")
                )
            })
    }
}

/// What a wall model is built from: the walls, the liquid's lattice and
/// what the models' stand-ins need of the physics.
#[derive(Debug, Clone, Copy)]
pub struct WallSetup<'a> {
    /// The walls, placed at the start.
    pub walls: &'a [BoundarySurface],
    /// Whether wall particles stand behind each wall
    /// ([`WallModelKind::stands_behind`]).
    pub behind: &'a [bool],
    /// Whether the wall particles move with a wall that does not map onto
    /// itself, or carry a velocity that changes, so that they are placed
    /// again as the walls move.
    pub follow: bool,
    /// Whether the wall particles of a surface that turns onto itself (a
    /// circle turning about its centre) turn with it, rather than stand in
    /// place carrying its velocity. The summation density reads their
    /// positions only, so held particles are a staircase the liquid slides
    /// over; the continuity equation reads their velocity, so held
    /// particles that carry the surface's speed look to it like a smooth
    /// turning wall.
    pub carry_turns: bool,
    /// The kernel and smoothing length `h` (m).
    pub kernel: KernelKind,
    /// Smoothing length (m).
    pub h: f64,
    /// The first liquid region's lattice: a site and the spacings (m).
    pub lattice: (DVec2, DVec2),
    /// Domain and periodic axes.
    pub domain: &'a Domain,
    /// Kernel support radius (m).
    pub support: f64,
    /// The equation of state.
    pub eos: &'a Eos,
    /// The laminar viscosity `ν` (m²/s), whose wall balance the ghost
    /// velocities carry; `None` under the artificial viscosity.
    pub laminar_nu: Option<f64>,
    /// The kinematic viscosity of the wall's shear under model 4: the
    /// laminar `ν`, or the artificial term's effective `α h c / C`.
    pub wall_nu: Option<f64>,
    /// The laminar operator's lattice sum `K` on the liquid's lattice
    /// (model 4 completes the operator's moments to it).
    pub laminar_sum: f64,
}

/// What a wall model keeps between steps that the scene does not rebuild,
/// as a checkpoint carries it.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub enum ModelMemory {
    /// Nothing.
    None,
    /// The wall particles' implicit viscous fixed point (model 3, and model
    /// 2's layer): the directions earlier steps explored.
    GhostIteration(Box<Anderson>),
}

/// The wall model a run uses, with its state.
#[derive(Debug, Clone)]
pub enum AnyWallModel {
    /// Model 1 (or no walls).
    Penalty(PenaltyOnly),
    /// Model 2.
    Mirror(MirrorModel),
    /// Model 3 (boxed: its state is the largest).
    Dummy(Box<DummyModel>),
    /// Model 2 where some wall is not a plane or a box: images across the
    /// planes and boxes, wall particles behind the others.
    MirrorLayered(Box<MirrorWithWallLayer>),
    /// Model 4.
    SemiAnalytic(Box<SemiAnalyticModel>),
}

/// Runs `$e` with `$m` bound to the concrete model inside an
/// [`AnyWallModel`] (a reference, shared or mutable as the expression is):
/// one match, each arm monomorphised for its model.
#[macro_export]
macro_rules! with_wall_model {
    ($any:expr, |$m:ident| $e:expr) => {
        match $any {
            $crate::walls::AnyWallModel::Penalty($m) => $e,
            $crate::walls::AnyWallModel::Mirror($m) => $e,
            $crate::walls::AnyWallModel::Dummy($m) => $e,
            $crate::walls::AnyWallModel::MirrorLayered($m) => $e,
            $crate::walls::AnyWallModel::SemiAnalytic($m) => $e,
        }
    };
}

impl AnyWallModel {
    /// [`WallModel::build_list`].
    pub fn build_list(
        &mut self,
        search: &mut dyn NeighborSearch,
        x: &[DVec2],
        radius: f64,
        domain: &Domain,
        list: &mut NeighborList,
    ) -> Result<(), NeighborError> {
        with_wall_model!(self, |m| m.build_list(search, x, radius, domain, list))
    }

    /// [`WallModel::walls_moved`].
    pub fn walls_moved(&mut self, walls: &[BoundarySurface], domain: &Domain) {
        with_wall_model!(self, |m| m.walls_moved(walls, domain))
    }

    /// [`WallModel::walls_restored`].
    pub fn walls_restored(&mut self, walls: &[BoundarySurface], domain: &Domain) {
        with_wall_model!(self, |m| m.walls_restored(walls, domain))
    }

    /// [`WallModel::moves_in_list`].
    pub fn moves_in_list(&self) -> bool {
        with_wall_model!(self, |m| m.moves_in_list())
    }

    /// [`WallModel::prepare`].
    pub fn prepare(
        &mut self,
        walls: &[BoundarySurface],
        x: &[DVec2],
        support: f64,
        candidates: Option<&[u32]>,
        setting: Setting<'_>,
    ) {
        with_wall_model!(self, |m| m.prepare(walls, x, support, candidates, setting))
    }

    /// [`WallModel::after_density`].
    pub fn after_density<K: Kernel>(&mut self, kernel: &K, setting: Setting<'_>, p: &Particles) {
        with_wall_model!(self, |m| m.after_density(kernel, setting, p))
    }

    /// [`WallModel::viscous_gain`].
    pub fn viscous_gain(&self) -> f64 {
        with_wall_model!(self, |m| m.viscous_gain())
    }

    /// [`WallModel::near_marks`].
    pub fn near_marks(&mut self, n: usize) -> Option<&mut [u32]> {
        with_wall_model!(self, |m| m.near_marks(n))
    }

    /// [`WallModel::has_wall_particles`].
    pub fn has_wall_particles(&self) -> bool {
        with_wall_model!(self, |m| m.has_wall_particles())
    }

    /// [`WallModel::parts_of`].
    pub fn parts_of(&self, wall: usize) -> Vec<usize> {
        with_wall_model!(self, |m| m.parts_of(wall))
    }

    /// [`WallModel::memory_bytes`].
    pub fn memory_bytes(&self) -> usize {
        with_wall_model!(self, |m| m.memory_bytes())
    }

    /// [`WallModel::memory`].
    pub fn memory(&self) -> ModelMemory {
        with_wall_model!(self, |m| m.memory())
    }

    /// [`WallModel::restore`].
    pub fn restore(&mut self, memory: ModelMemory) -> Result<(), String> {
        with_wall_model!(self, |m| m.restore(memory))
    }
}
