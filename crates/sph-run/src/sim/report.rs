//! What a run reports of itself: the quantities derived from the scene
//! before it starts, the time per phase, the running maxima, the implicit
//! solver's counts.

use crate::viscosity::Viscous;
use serde::Serialize;
use sph_core::TimeStepLimits;

/// One wall's resolved contact law, for the summary.
#[derive(Debug, Clone, Copy, Serialize, serde::Deserialize)]
pub struct WallInfo {
    /// Stiffness `k_s` (N/m per unit depth).
    #[serde(deserialize_with = "sph_core::nonfinite::null_as_nan")]
    pub k_s: f64,
    /// Damping `b_s`.
    #[serde(deserialize_with = "sph_core::nonfinite::null_as_nan")]
    pub b_s: f64,
    /// Natural frequency `sqrt(k_s/m)` (rad/s).
    #[serde(deserialize_with = "sph_core::nonfinite::null_as_nan")]
    pub omega: f64,
    /// Damping ratio.
    #[serde(deserialize_with = "sph_core::nonfinite::null_as_nan")]
    pub zeta: f64,
    /// Friction coefficient.
    #[serde(deserialize_with = "sph_core::nonfinite::null_as_nan")]
    pub friction: f64,
    /// Friction regularisation speed (m/s).
    #[serde(deserialize_with = "sph_core::nonfinite::null_as_nan")]
    pub slip_eps: f64,
    /// Contact radius (m).
    #[serde(deserialize_with = "sph_core::nonfinite::null_as_nan")]
    pub contact_radius: f64,
    /// Time-step limit this wall sets (s).
    #[serde(deserialize_with = "sph_core::nonfinite::null_as_nan")]
    pub dt_limit: f64,
}

/// Quantities derived from the scene before the run.
#[derive(Debug, Clone, Serialize, serde::Deserialize)]
pub struct Derived {
    /// Fluid particle count.
    pub particles: usize,
    /// Lattice sites in the fluid regions before the walls' and
    /// `subtract`'s cuts.
    pub lattice_sites: usize,
    /// Sites each wall removed from the regions (inside it or within half a
    /// spacing of it).
    pub removed_by_wall: Vec<usize>,
    /// Sites each `subtract` shape removed.
    pub removed_by_subtract: Vec<usize>,
    /// Nominal lattice spacing `sqrt(area/N)` (m).
    #[serde(deserialize_with = "sph_core::nonfinite::null_as_nan")]
    pub dx: f64,
    /// Lattice spacing of each region along x and y (m).
    pub region_spacing: Vec<[f64; 2]>,
    /// Lattice rows of the first region across the channel.
    pub rows: usize,
    /// Smoothing length (m).
    #[serde(deserialize_with = "sph_core::nonfinite::null_as_nan")]
    pub h: f64,
    /// Kernel support radius (m).
    #[serde(deserialize_with = "sph_core::nonfinite::null_as_nan")]
    pub support: f64,
    /// Nominal particle mass `ρ0 dx²` (kg per metre of depth).
    #[serde(deserialize_with = "sph_core::nonfinite::null_as_nan")]
    pub mass: f64,
    /// The viscous term, with `α` resolved.
    pub viscous: Viscous,
    /// Kinematic viscosity of the run: `ν` of the laminar term, or the
    /// effective `α h c_s / C` of the artificial one (m²/s).
    #[serde(deserialize_with = "sph_core::nonfinite::null_as_nan")]
    pub nu: f64,
    /// The laminar operator's sum on the initial lattice, `K = −½ Σ_j V
    /// F_j r_j²` (continuum value 1): the laminar term is divided by it.
    #[serde(deserialize_with = "sph_core::nonfinite::null_as_nan")]
    pub laminar_lattice_sum: f64,
    /// `C` in `ν = α h c_s / C` for the artificial viscosity, measured on
    /// the initial lattice (16 in the continuum).
    #[serde(deserialize_with = "sph_core::nonfinite::null_as_nan")]
    pub artificial_constant: f64,
    /// Width of the channel across the flow: between the two plane walls
    /// across `y` of a plane channel, else the domain's extent in `y` (m).
    #[serde(deserialize_with = "sph_core::nonfinite::null_as_nan")]
    pub channel_width: f64,
    /// Analytic steady peak velocity, where the scene has a reference (m/s).
    pub expected_peak: Option<f64>,
    /// Reynolds number `u_max L / ν` of the reference.
    pub reynolds: Option<f64>,
    /// Analytic settling time of the centre velocity (s).
    pub expected_settling_time: Option<f64>,
    /// The time-step limits at the start (with the expected peak velocity
    /// and the body force as the speeds and accelerations).
    pub limits: TimeStepLimits,
    /// The limit that binds.
    pub binding: sph_core::Limit,
    /// `time.end / dt`.
    #[serde(deserialize_with = "sph_core::nonfinite::null_as_nan")]
    pub predicted_steps: f64,
    /// Each wall's contact law.
    pub walls: Vec<WallInfo>,
}

/// What the implicit viscous solver did over a run (of this process: a
/// resumed run counts from its resumption).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, serde::Deserialize)]
pub struct ImplicitCounts {
    /// Symbolic analyses (one per neighbour-list build).
    pub symbolic_factorisations: u64,
    /// Numeric Cholesky factorisations (one per step).
    pub numeric_factorisations: u64,
    /// Triangular solves (model 3 iterates several per step).
    pub solves: u64,
}

/// Wall-clock time spent in each phase of the step.
#[derive(Debug, Clone, Copy, Default, Serialize, serde::Deserialize)]
pub struct PhaseTimes {
    /// Neighbour list builds.
    pub neighbors: f64,
    /// Density (summation or continuity) and the equation of state.
    pub density: f64,
    /// Pressure, viscous and body forces.
    pub forces: f64,
    /// Wall contact and the wall model's preparations.
    pub contact: f64,
    /// The walls' loads and their integrals (step 12).
    #[serde(default)]
    pub wall_loads: f64,
    /// Kicks, drifts and the step-size reductions.
    pub integration: f64,
    /// Particle shifting: the concentration's pass, the shifts and the
    /// fields they carry (and the momentum correction's pass).
    #[serde(default)]
    pub shifting: f64,
    /// Probes and outputs during the run.
    pub probes: f64,
}

impl PhaseTimes {
    /// Sum of all phases (s).
    pub fn total(&self) -> f64 {
        self.neighbors
            + self.density
            + self.forces
            + self.contact
            + self.wall_loads
            + self.integration
            + self.shifting
            + self.probes
    }
}

/// Running maxima that set the next step and feed the watchdog.
#[derive(Debug, Clone, Copy, Default, Serialize, serde::Deserialize)]
pub struct Extremes {
    /// `max |v|`.
    pub v_max: f64,
    /// `max |a|`.
    pub a_max: f64,
    /// `max c`.
    pub c_max: f64,
    /// `max |ρ/ρ0 − 1|`.
    pub density_dev: f64,
    /// The wall model's [`sph_core::walls::WallModel::viscous_gain`]: the
    /// viscous limit of the next step is divided by one plus it.
    #[serde(default)]
    pub viscous_gain: f64,
}
