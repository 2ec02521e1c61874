//! Wall models: what a wall adds to the density and momentum sums of the
//! fluid particles beside it.
//!
//! The paper's walls (model 1, `sph_boundary::contact`) act only through a
//! per-particle penalty force; a particle near them is missing the part of
//! its kernel support that lies inside the wall, so its summation density is
//! low and its viscous stencil one-sided. The models here fill that part:
//!
//! - [`MirrorGhosts`] (model 2): each neighbour reflected across the analytic
//!   surface, computed on the fly from the surface projections, with the
//!   no-slip velocity `2 v_w − v_j` and a hydrostatic pressure correction; no
//!   stored wall particles beside planes and boxes. Behind a circle,
//!   polygon or polyline, whose images would not continue the lattice,
//!   [`MirrorWithWallLayer`] puts model 3's wall particles instead.
//! - [`AdamiDummies`] (model 3): a few layers of fixed wall particles whose
//!   pressure and velocity are extrapolated from the fluid (Adami, Hu &
//!   Adams 2012), the conventional baseline.
//! - [`SemiAnalytic`] (model 4): no stand-ins at all; the sums are
//!   renormalised by the liquid's share `γ` of each support and the wall's
//!   pressure and shear are kernel integrals over its solid, taken from the
//!   analytic surface ([`solid_fraction`], [`HalfPlaneTable`]).
//!
//! A model is a [`WallModel`]: a type that owns its state (the mirror
//! model's faces and frames, the dummy model's wall particles and their
//! lists) and its lifecycle (how it joins the neighbour build, what it
//! prepares each step, how it closes an implicit viscous solve), and
//! lends a [`WallTerm`]: three per-particle sums that the fused passes
//! ([`crate::fused`]) add to the fluid's own. A scene without such walls
//! runs [`PenaltyOnly`], whose term [`NoWall`] is compiled away. A run
//! holds its model as an [`AnyWallModel`], and [`crate::with_wall_model`]
//! runs code monomorphised for each.

mod dummy_adami2012;
mod mirror_ghosts;
mod mirror_with_wall_layer;
mod model;
mod penalty_contact;
mod semi_analytic;
pub mod solid_fraction;

pub use dummy_adami2012::{
    AdamiDummies, BAND as DUMMY_BAND, DummyModel, DummyParticles, extrapolate_dummies,
};
pub use mirror_ghosts::{Frame, ImageList, ImageSource, MirrorGhosts, MirrorModel};
pub use mirror_with_wall_layer::{MirrorAndLayer, MirrorWithWallLayer};
pub use model::{
    AnyWallModel, ImplicitStep, ModelMemory, PenaltyOnly, Setting, TermInputs, ViscousSolve,
    WallModel, WallModelKind, WallSetup,
};
pub use penalty_contact::{ContactInputs, ContactPass};
pub use semi_analytic::{
    GAMMA_FLOOR, HalfPlaneMoments, HalfPlaneTable, RowTable, SemiAnalytic, SemiAnalyticModel,
    WallShare,
};

use crate::forces::Fields;
use glam::DVec2;
use sph_neighbors::NeighborList;

/// The contribution of the walls to fluid particle `i`'s sums.
pub trait WallTerm: Sync {
    /// Added to the summation density (8): `Σ_b m_b W_ib` over the wall's
    /// stand-ins `b`.
    fn density(&self, i: usize) -> f64;

    /// Added to the continuity rate (10): `Σ_b m_b (v_i − v_b)·∇_i W_ib`,
    /// with `v` the fluid's predicted velocities.
    fn continuity(&self, i: usize, v: &[DVec2]) -> f64;

    /// The summation density (8) of particle `i` from the fluid's own sum
    /// `fluid`: the wall's stand-ins added ([`WallTerm::density`]), or the
    /// sum renormalised by the liquid's share of the support (model 4).
    #[inline(always)]
    fn summation(&self, i: usize, fluid: f64) -> f64 {
        fluid + self.density(i)
    }

    /// The continuity rate (10) of particle `i`, density `rho_i`, from the
    /// fluid's own sum `fluid`: the stand-ins' share added
    /// ([`WallTerm::continuity`]), or the renormalised rate with the wall's
    /// term (model 4).
    #[inline(always)]
    fn continuity_rate(&self, i: usize, fluid: f64, v: &[DVec2], rho_i: f64) -> f64 {
        let _ = rho_i;
        fluid + self.continuity(i, v)
    }

    /// Added to the momentum equation (13): the pressure and viscous terms
    /// of the wall's stand-ins on particle `i`; with `only = Some(w)`, those
    /// of wall `w` alone (for the force each wall exerts; the mirror model
    /// counts faces, and gives a corner's images to its first face).
    fn accel(&self, i: usize, f: &Fields<'_>, only: Option<usize>) -> DVec2;

    /// The wall's share of row `i` of the linear laminar viscous operator
    /// (Morris et al. 1997, kinematic viscosity `nu`), for implicit
    /// viscosity: the wall's viscous acceleration on `i` is
    /// `diag · v_i + Σ_j k_j v_j + c`; `off(j, k_j)` receives the
    /// off-diagonal coefficients (each `j` a neighbour of `i`, or `i`
    /// itself), and the returned pair is `(diag, c)`.
    fn laminar_row(
        &self,
        _i: usize,
        _f: &Fields<'_>,
        _nu: f64,
        _off: &mut dyn FnMut(usize, f64),
    ) -> (f64, DVec2) {
        (0.0, DVec2::ZERO)
    }

    /// Calls `f` with each of the wall's stand-ins within reach of fluid
    /// particle `i` ([`StandIn`]; an image's volume is its particle's),
    /// given the liquid's fields. The sums of particle shifting
    /// (`crate::shifting`) see the wall's side through them.
    fn stand_ins(&self, _i: usize, _liquid: &Liquid<'_>, _f: &mut dyn FnMut(StandIn)) {}

    /// The same stand-ins as [`WallTerm::stand_ins`], where they are
    /// particles of their own (wall particles): fluid particle `i` sees
    /// those of row `i` of [`StandInRows::list`], in its order, so that the
    /// pair passes can take them four at a time. `None` where the model
    /// makes them particle by particle (mirror images) or has none.
    fn stand_in_rows(&self, _liquid: &Liquid<'_>) -> Option<StandInRows<'_>> {
        None
    }

    /// Whether the stand-ins fill the side of every wall, so that a sum
    /// over the fluid and [`WallTerm::stand_ins`] is complete beside any
    /// wall (the particle shifting then keeps its part normal to a wall).
    fn fills_walls(&self) -> bool {
        false
    }

    /// The walls' side of fluid particle `i`'s concentration sums where
    /// the model gives each solid as the share of the support it fills
    /// rather than as stand-ins ([`SideShare`]), for a particle moving at
    /// `v_i`; `None` far from every wall, and for models with stand-ins or
    /// none.
    fn side_share(&self, _i: usize, _v_i: DVec2) -> Option<SideShare> {
        None
    }

    /// Whether [`WallTerm::side_share`] gives the walls' side beside every
    /// wall.
    fn shares_walls(&self) -> bool {
        false
    }
}

/// The walls' side of a particle's concentration sums, as stand-ins of
/// the particle's own volume filling each solid would give it: the share
/// `Σ_w γ_s,w` of the support in the solids, its gradient `Σ_w ∇γ_s,w`
/// (pointing into the solids), and the velocity's gradient terms with the
/// stand-ins at the no-slip mirror of the particle's velocity, `2 v_w −
/// v_i`: `Σ_w 2 (v_w − v_i)_x ∇γ_s,w` and the same with `y`.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct SideShare {
    /// `Σ_w γ_s,w`.
    pub share: f64,
    /// `Σ_w ∇γ_s,w`.
    pub grad: DVec2,
    /// `Σ_w 2 (v_w − v_i)_x ∇γ_s,w` and `Σ_w 2 (v_w − v_i)_y ∇γ_s,w`.
    pub grad_v: [DVec2; 2],
}

/// What a wall's stand-ins read of the liquid.
#[derive(Debug, Clone, Copy)]
pub struct Liquid<'a> {
    /// Each particle's volume `m/ρ`.
    pub volume: &'a [f64],
    /// Densities.
    pub rho: &'a [f64],
    /// Velocities, where the stand-ins' velocities are wanted.
    pub v: Option<&'a [DVec2]>,
}

/// One of a wall's stand-ins (a mirror image, a wall particle) as particle
/// shifting sees it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StandIn {
    /// `r_ib = x_i − x_b`.
    pub r: DVec2,
    /// Its volume `V_b`.
    pub volume: f64,
    /// Its velocity (that of the no-slip condition; zero when the fluid's
    /// velocities were not given).
    pub v: DVec2,
    /// Its density.
    pub rho: f64,
}

/// A wall model's stand-ins as particles in rows ([`WallTerm::stand_in_rows`]):
/// the fluid particles' rows of them and their fields, each as
/// [`StandIn`] gives it.
#[derive(Debug, Clone)]
pub struct StandInRows<'a> {
    /// Row `i`: the stand-ins of fluid particle `i`.
    pub list: &'a NeighborList,
    /// Their positions (m).
    pub x: &'a [DVec2],
    /// Their volumes.
    pub volume: Vec<f64>,
    /// Their velocities (empty when the liquid's velocities were not
    /// given).
    pub v: Vec<DVec2>,
    /// Their densities.
    pub rho: Vec<f64>,
}

/// No wall contribution (model 1, or no walls).
#[derive(Debug, Clone, Copy, Default)]
pub struct NoWall;

impl WallTerm for NoWall {
    #[inline(always)]
    fn density(&self, _: usize) -> f64 {
        0.0
    }
    #[inline(always)]
    fn continuity(&self, _: usize, _: &[DVec2]) -> f64 {
        0.0
    }
    #[inline(always)]
    fn accel(&self, _: usize, _: &Fields<'_>, _: Option<usize>) -> DVec2 {
        DVec2::ZERO
    }
}
