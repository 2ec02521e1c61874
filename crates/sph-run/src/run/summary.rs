//! `summary.json`: what a run reports of itself, the run's own part of it
//! (status, timings, the end state), and the fields the observers fill.

use super::observers::cylinder_array::ArrayDrag;
use super::observers::taylor_green::Decay;
use super::observers::wall_forces::WallLoadSummary;
use crate::probes::ReferenceErrors;
use crate::scene::Scene;
use crate::sim::{Derived, PhaseTimes, Simulation, StepError};
use serde::Serialize;
use sph_core::{Limit, TimeStepLimits};

/// Settling of the centre velocity.
#[derive(Debug, Clone, Copy, Serialize, serde::Deserialize)]
pub struct Settling {
    /// Band, a fraction of the final value.
    #[serde(deserialize_with = "sph_core::nonfinite::null_as_nan")]
    pub band: f64,
    /// Simulated settling time (s).
    #[serde(deserialize_with = "sph_core::nonfinite::null_as_nan")]
    pub time: f64,
    /// Wall-clock time the run took to get there (s).
    #[serde(deserialize_with = "sph_core::nonfinite::null_as_nan")]
    pub wall_time: f64,
    /// Analytic settling time, where there is a reference (s).
    pub analytic_time: Option<f64>,
    /// `(time − analytic_time) / analytic_time`.
    pub relative_error: Option<f64>,
}

/// The parabola fitted to the final profile.
#[derive(Debug, Clone, Copy, Serialize, serde::Deserialize)]
pub struct ProfileFit {
    /// `u ≈ c0 + c1 y + c2 y²`.
    pub coefficients: [f64; 3],
    /// Fraction of the profile's variance the parabola explains.
    #[serde(deserialize_with = "sph_core::nonfinite::null_as_nan")]
    pub r_squared: f64,
    /// `max |u(y) − u(L − y)| / max |u|` over mirrored bins.
    #[serde(deserialize_with = "sph_core::nonfinite::null_as_nan")]
    pub asymmetry: f64,
    /// Where the parabola peaks (m).
    #[serde(deserialize_with = "sph_core::nonfinite::null_as_nan")]
    pub vertex_y: f64,
}

/// One wall's load from the liquid over the run.

#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Status {
    /// It reached its end time, or settled.
    Completed,
    /// It stopped where `--stop-at` asked, with a checkpoint to resume from.
    Interrupted,
    /// The watchdog, the solver or the neighbour search stopped it; the
    /// summary's `error` says why.
    Failed,
}

impl std::fmt::Display for Status {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Status::Completed => "completed",
            Status::Interrupted => "interrupted",
            Status::Failed => "failed",
        })
    }
}

/// Everything `summary.json` holds.
#[derive(Debug, Clone, Serialize, serde::Deserialize)]
pub struct Summary {
    /// How the run ended.
    pub status: Status,
    /// What went wrong, for a failed run.
    pub error: Option<String>,
    /// The watchdog's diagnosis, when it stopped the run.
    pub diagnosis: Option<crate::sim::Diagnosis>,
    /// The scene with every default filled in.
    pub scene: Scene,
    /// Derived quantities.
    pub derived: Derived,
    /// Worker threads.
    pub threads: usize,
    /// Steps taken.
    pub steps: u64,
    /// Simulated end time (s).
    #[serde(deserialize_with = "sph_core::nonfinite::null_as_nan")]
    pub end_time: f64,
    /// Whether the run stopped because the centre velocity had settled.
    pub stopped_settled: bool,
    /// Where an interrupted run (`--stop-at`) stopped; `--resume` goes on.
    pub stopped_at: Option<f64>,
    /// Wall-clock time of the run (s).
    #[serde(deserialize_with = "sph_core::nonfinite::null_as_nan")]
    pub wall_time: f64,
    /// Particle-steps per wall-clock second.
    #[serde(deserialize_with = "sph_core::nonfinite::null_as_nan")]
    pub particle_steps_per_second: f64,
    /// Wall-clock time per phase (s).
    pub phases: PhaseTimes,
    /// Settling of the centre velocity.
    pub settling: Option<Settling>,
    /// Centre velocity at the end (m/s).
    #[serde(deserialize_with = "sph_core::nonfinite::null_as_nan")]
    pub final_centre_velocity: f64,
    /// Largest bin mean of the final profile (m/s).
    #[serde(deserialize_with = "sph_core::nonfinite::null_as_nan")]
    pub peak_velocity: f64,
    /// Effective kinematic viscosity implied by the peak,
    /// `F L² / (8 u_max)` (m²/s), for a driven channel.
    pub implied_nu: Option<f64>,
    /// Mean axial velocity of the bins next to the walls (m/s).
    pub wall_slip_velocity: Option<f64>,
    /// Spread of the particle counts of the final profile's bins (standard
    /// deviation over mean). With the default one bin per lattice row it is
    /// 0 while the initial lattice is intact (rows sliding over each other
    /// as layers, a metastable state that feels less artificial viscosity)
    /// and a few percent once the liquid is disordered: read it before
    /// taking a "settled" profile for the steady one.
    #[serde(default)]
    pub bin_count_spread: Option<f64>,
    /// The parabola fitted to the final profile.
    pub profile_fit: Option<ProfileFit>,
    /// Errors against the analytic reference at the end.
    pub reference_errors: Option<ReferenceErrors>,
    /// Errors against the reference's transient at `probes.error_times`.
    pub reference_errors_at: Vec<ReferenceErrors>,
    /// The kinetic energy's decay against the reference's, for a decaying
    /// flow (the Taylor–Green vortex).
    #[serde(default)]
    pub decay: Option<Decay>,
    /// The drag coefficient of a cylinder array's cell against Sangani &
    /// Acrivos (reference `cylinder_array`).
    #[serde(default)]
    pub array_drag: Option<ArrayDrag>,
    /// Each open boundary's mass passed and mean flux (`open_boundaries`).
    #[serde(default)]
    pub open_boundaries: Vec<super::OpenFlux>,
    /// The profile at a section of an open channel against the developed
    /// parabola (reference `developed_channel`).
    #[serde(default)]
    pub developed_channel: Option<super::DevelopedChannel>,
    /// A cylinder's loads, pressure difference and wake in an open
    /// channel, against Schäfer & Turek's benchmark where the scene is it
    /// (reference `schafer_turek`).
    #[serde(default)]
    pub cylinder_channel: Option<super::CylinderChannelResult>,
    /// The lid-driven cavity's averaged centrelines against Ghia et al.
    /// (reference `lid_driven_cavity`).
    #[serde(default)]
    pub cavity: Option<crate::cavity::CavityResult>,
    /// What the implicit viscous solver did (implicit schemes only).
    pub implicit: Option<crate::sim::ImplicitCounts>,
    /// Largest `max |ρ/ρ0 − 1|` over the run.
    #[serde(deserialize_with = "sph_core::nonfinite::null_as_nan")]
    pub max_density_deviation: f64,
    /// `max |ρ/ρ0 − 1|` at the end.
    #[serde(deserialize_with = "sph_core::nonfinite::null_as_nan")]
    pub final_density_deviation: f64,
    /// Particles past a wall by more than half a spacing or out of the domain.
    pub particles_outside: usize,
    /// Deepest wall penetration over the run, in spacings.
    #[serde(deserialize_with = "sph_core::nonfinite::null_as_nan")]
    pub max_penetration_dx: f64,
    /// Each wall's load from the liquid: at the end, averaged over the last
    /// tenth of the run, and as force coefficients where the scene gives a
    /// reference speed and length (`wall_forces.csv` has the series).
    pub wall_loads: Vec<WallLoadSummary>,
    /// Peak resident memory of the process (bytes; Linux), the high-water
    /// mark up to the end of the run.
    pub peak_memory_bytes: Option<u64>,
    /// Bytes per particle of the particle arrays and the neighbour list.
    #[serde(deserialize_with = "sph_core::nonfinite::null_as_nan")]
    pub state_bytes_per_particle: f64,
    /// Mean neighbours per particle at the end.
    #[serde(deserialize_with = "sph_core::nonfinite::null_as_nan")]
    pub mean_neighbors: f64,
    /// [`crate::SOURCE_HASH`] of the program that made the run.
    pub source_hash: String,
    /// Neighbour-list builds over the run (the initial one included: `stale`
    /// starts true).
    pub list_builds: u64,
    /// FNV-1a hash (hex) of the bits of every particle's position,
    /// velocity and density at the end, in storage order: two runs with
    /// the same digest ended in the same state bit for bit.
    pub state_digest: String,
    /// The time-step limits of the last step.
    pub final_limits: TimeStepLimits,
    /// The limit that bound the last step.
    pub final_binding: Limit,
}

impl Summary {
    /// The run's own part of the summary of `sim` at its end (`failure`:
    /// why it stopped early; `interrupted`: stopped for a checkpoint), the
    /// observers' fields empty; `wall` the wall-clock seconds of the run.
    pub(crate) fn base(
        sim: &Simulation,
        failure: Option<&StepError>,
        (interrupted, stopped_settled): (bool, bool),
        wall: f64,
    ) -> Summary {
        Summary {
            status: if failure.is_some() {
                Status::Failed
            } else if interrupted {
                Status::Interrupted
            } else {
                Status::Completed
            },
            error: failure.map(|e| e.to_string()),
            diagnosis: match failure {
                Some(StepError::Watchdog(d)) => Some((**d).clone()),
                _ => None,
            },
            scene: sim.scene.clone(),
            derived: sim.derived.clone(),
            threads: rayon::current_num_threads(),
            steps: sim.steps,
            end_time: sim.time,
            stopped_settled,
            wall_time: wall,
            particle_steps_per_second: sim.derived.particles as f64 * sim.steps as f64
                / wall.max(1e-12),
            stopped_at: interrupted.then_some(sim.time),
            phases: sim.phases,
            settling: None,
            final_centre_velocity: f64::NAN,
            peak_velocity: f64::NAN,
            implied_nu: None,
            wall_slip_velocity: None,
            bin_count_spread: None,
            profile_fit: None,
            reference_errors: None,
            reference_errors_at: Vec::new(),
            decay: None,
            array_drag: None,
            open_boundaries: Vec::new(),
            developed_channel: None,
            cylinder_channel: None,
            cavity: None,
            implicit: sim.implicit_counts(),
            max_density_deviation: sim.watchdog.max_density_deviation,
            final_density_deviation: sim.extremes.density_dev,
            particles_outside: sim.particles_outside(),
            wall_loads: Vec::new(),
            peak_memory_bytes: peak_memory(),
            state_bytes_per_particle: sim.state_bytes() as f64
                / sim.derived.particles.max(1) as f64,
            max_penetration_dx: sim.watchdog.max_penetration,
            mean_neighbors: sim.neighbor_list().mean_neighbors(),
            source_hash: crate::SOURCE_HASH.to_string(),
            list_builds: sim.list_builds(),
            state_digest: sim.state_digest(),
            final_limits: sim.limits,
            final_binding: sim.limits.binding(),
        }
    }
}

/// `VmHWM` of this process from `/proc/self/status`.
fn peak_memory() -> Option<u64> {
    let text = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = text.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kb: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb * 1024)
}
