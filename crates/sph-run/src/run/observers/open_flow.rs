//! The open boundaries' mass fluxes (`summary.open_boundaries`), and, for
//! reference `developed_channel`, the velocity profile at a section of the
//! channel against the fully developed parabola
//! (`summary.developed_channel`).
//!
//! The fluxes are the least-squares slopes of the mass each side has
//! passed against time, over the samples of the run's second half. The profile is compared at the
//! particles: each liquid particle in a slab one channel height wide
//! about the section, at each sample of the run's last quarter, against
//! the parabola at its own height (the particles of a sheared channel
//! flow travel in lanes that need not sit at the lattice's rows, so bin
//! means would compare lanes with bins).

use super::{End, Observer, Tick, decode, encode};
use crate::run::summary::Summary;
use crate::scene::{OpenFlow, Reference};
use crate::sim::Simulation;
use serde::{Deserialize, Serialize};
use sph_core::{EquationOfState, Zone};

/// One open boundary's flux.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct OpenFlux {
    /// The side (`x_min`, …).
    pub side: String,
    /// `inlet` or `outlet`.
    pub kind: String,
    /// Mass passed over the whole run (kg per unit depth): into the domain
    /// at an inlet, out of it at an outlet.
    #[serde(deserialize_with = "sph_core::nonfinite::null_as_nan")]
    pub mass: f64,
    /// Mean mass flux over the run's second half (kg/s per unit depth),
    /// the least-squares slope of the mass passed against time.
    #[serde(deserialize_with = "sph_core::nonfinite::null_as_nan")]
    pub flux: f64,
}

/// The profile at a section of an open channel against the developed
/// parabola.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DevelopedChannel {
    /// The section's position along the flow (m).
    #[serde(deserialize_with = "sph_core::nonfinite::null_as_nan")]
    pub station: f64,
    /// The channel's height (m).
    #[serde(deserialize_with = "sph_core::nonfinite::null_as_nan")]
    pub height: f64,
    /// The inlets' mass flux over the run's second half (kg/s per unit
    /// depth).
    #[serde(deserialize_with = "sph_core::nonfinite::null_as_nan")]
    pub inflow_mass_flux: f64,
    /// The liquid's mean density in the slab over the samples (kg/m³).
    #[serde(deserialize_with = "sph_core::nonfinite::null_as_nan")]
    pub mean_density: f64,
    /// The mean velocity the mass flux implies at the slab's density,
    /// `Q / (ρ̄ H)` (m/s).
    #[serde(deserialize_with = "sph_core::nonfinite::null_as_nan")]
    pub mean_velocity: f64,
    /// The mean axial velocity of the slab's particles, measured (m/s).
    #[serde(deserialize_with = "sph_core::nonfinite::null_as_nan")]
    pub measured_mean_velocity: f64,
    /// RMS over the slab's particles and the samples of (`u_i` − the
    /// parabola at the particle's height), over the parabola's peak
    /// `1.5 Q / (ρ̄ H)`: the error at the particles, their noise included.
    #[serde(deserialize_with = "sph_core::nonfinite::null_as_nan")]
    pub l2: f64,
    /// The same against the parabola of the inlet's nominal flux at the
    /// reference density, `Q / (ρ0 H)`: it adds the compressibility's
    /// change of the volume flux.
    #[serde(deserialize_with = "sph_core::nonfinite::null_as_nan")]
    pub l2_at_rho0: f64,
    /// RMS transverse velocity of the slab's particles over the peak.
    #[serde(deserialize_with = "sph_core::nonfinite::null_as_nan")]
    pub transverse_rms: f64,
    /// Samples in the average.
    pub samples: usize,
}

/// Watches the open boundaries.
pub(crate) struct OpenBoundaries {
    state: State,
    /// Whether the scene asks for the developed-channel profile.
    channel: Option<Section>,
}

/// The section's geometry.
#[derive(Debug, Clone, Copy)]
struct Section {
    station: f64,
    y0: f64,
    height: f64,
}

#[derive(Debug, Clone, Default, Serialize, Deserialize)]
struct State {
    /// `(t, mass passed by each opening)` at each sample.
    passed: Vec<(f64, Vec<f64>)>,
    /// Sums over samples and the slab's particles: the profile's
    /// coordinate `s = y/H` times the axial velocity, and its powers, for
    /// the errors against any parabola `6 U s (1 − s)`: `Σ u`, `Σ u²`,
    /// `Σ u q`, `Σ q²` with `q = 6 s (1 − s)`.
    sum_u: f64,
    sum_u2: f64,
    sum_uq: f64,
    sum_q2: f64,
    /// Sums over samples: slab density, squared transverse velocity,
    /// particle count.
    sum_rho: f64,
    sum_vy2: f64,
    particles: usize,
    samples: usize,
}

impl OpenBoundaries {
    /// The observer of `sim`'s open boundaries; `None` without any.
    pub(crate) fn new(sim: &Simulation) -> Option<Self> {
        sim.openings()?;
        let s = &sim.scene;
        let channel = (s.reference == Reference::DevelopedChannel).then(|| {
            let (x0, x1) = (s.domain.min[0], s.domain.max[0]);
            let inlet_at_min = s.open_boundaries.iter().any(|o| {
                o.side == crate::scene::Side::XMin && matches!(o.flow, OpenFlow::Inlet { .. })
            });
            let station = s.probes.station.unwrap_or(if inlet_at_min {
                x0 + 0.8 * (x1 - x0)
            } else {
                x1 - 0.8 * (x1 - x0)
            });
            let height = s.domain.max[1] - s.domain.min[1];
            Section {
                station,
                y0: s.domain.min[1],
                height,
            }
        });
        Some(Self {
            state: State::default(),
            channel,
        })
    }

    /// The profile's sums at one sample.
    fn add_profile(&mut self, sim: &Simulation, c: Section) {
        let p = &sim.particles;
        let st = &mut self.state;
        for i in 0..p.len() {
            if p.zone[i] != Zone::Fluid || (p.x[i].x - c.station).abs() > 0.5 * c.height {
                continue;
            }
            let s = (p.x[i].y - c.y0) / c.height;
            let (u, q) = (p.v[i].x, 6.0 * s * (1.0 - s));
            st.sum_u += u;
            st.sum_u2 += u * u;
            st.sum_uq += u * q;
            st.sum_q2 += q * q;
            st.sum_rho += p.rho[i];
            st.sum_vy2 += p.v[i].y * p.v[i].y;
            st.particles += 1;
        }
        st.samples += 1;
    }

    /// Each opening's mean mass flux over the second half of the samples:
    /// the least-squares slope of the mass passed against time (the mass
    /// passes a column of particles at a time, a step the slope between two
    /// samples alone would carry whole).
    fn fluxes(&self) -> Vec<f64> {
        let s = &self.state.passed;
        let Some(last) = s.last() else {
            return Vec::new();
        };
        let tail: Vec<&(f64, Vec<f64>)> = s.iter().filter(|p| p.0 >= 0.5 * last.0).collect();
        let n = tail.len() as f64;
        let t_mean = tail.iter().map(|p| p.0).sum::<f64>() / n;
        let stt: f64 = tail.iter().map(|p| (p.0 - t_mean).powi(2)).sum();
        (0..last.1.len())
            .map(|k| {
                if tail.len() < 2 || stt <= 0.0 {
                    return f64::NAN;
                }
                let m_mean = tail.iter().map(|p| p.1[k]).sum::<f64>() / n;
                let stm: f64 = tail
                    .iter()
                    .map(|p| (p.0 - t_mean) * (p.1[k] - m_mean))
                    .sum();
                stm / stt
            })
            .collect()
    }

    fn channel_result(&self, sim: &Simulation, c: Section, inflow: f64) -> DevelopedChannel {
        let st = &self.state;
        let n = st.particles.max(1) as f64;
        let rho_bar = st.sum_rho / n;
        let mean = inflow / (rho_bar * c.height);
        let mean0 = inflow / (sim.eos.rho0() * c.height);
        // The mean of (u − U q)² over the particles and samples, from the
        // sums, over the peak 1.5 U.
        let l2 = |u_mean: f64| {
            let e2 = (st.sum_u2 - 2.0 * u_mean * st.sum_uq + u_mean * u_mean * st.sum_q2) / n;
            e2.max(0.0).sqrt() / (1.5 * u_mean)
        };
        DevelopedChannel {
            station: c.station,
            height: c.height,
            inflow_mass_flux: inflow,
            mean_density: rho_bar,
            mean_velocity: mean,
            measured_mean_velocity: st.sum_u / n,
            l2: l2(mean),
            l2_at_rho0: l2(mean0),
            transverse_rms: (st.sum_vy2 / n).sqrt() / (1.5 * mean),
            samples: st.samples,
        }
    }
}

impl Observer for OpenBoundaries {
    fn name(&self) -> &'static str {
        "open_flow"
    }

    fn observe(
        &mut self,
        sim: &Simulation,
        tick: &Tick<'_>,
        _out: &crate::writer::Writer,
    ) -> Result<(), crate::writer::WriteError> {
        if tick.sample.is_none() {
            return Ok(());
        }
        if let Some((_, crossed)) = sim.openings() {
            self.state.passed.push((sim.time, crossed.to_vec()));
        }
        if let Some(c) = self.channel
            && sim.time >= 0.75 * sim.scene.time.end
        {
            self.add_profile(sim, c);
        }
        Ok(())
    }

    fn finish(&mut self, sim: &Simulation, end: &End<'_>, summary: &mut Summary) {
        let Some((openings, crossed)) = sim.openings() else {
            return;
        };
        let fluxes = self.fluxes();
        summary.open_boundaries = (openings.iter().enumerate())
            .map(|(k, o)| OpenFlux {
                side: o.side.name().into(),
                kind: if o.is_inlet() { "inlet" } else { "outlet" }.into(),
                mass: crossed[k],
                flux: fluxes.get(k).copied().unwrap_or(f64::NAN),
            })
            .collect();
        if let Some(c) = self.channel
            && !end.failed
            && self.state.samples > 0
        {
            let inflow: f64 = (openings.iter().zip(&fluxes))
                .filter(|(o, _)| o.is_inlet())
                .map(|(_, f)| *f)
                .sum();
            summary.developed_channel = Some(self.channel_result(sim, c, inflow));
        }
    }

    fn save(&self) -> Vec<u8> {
        encode(&self.state)
    }

    fn restore(&mut self, bytes: &[u8]) -> Result<(), String> {
        self.state = decode(bytes)?;
        Ok(())
    }
}
