//! The time series: the centre velocity, kinetic energy and density
//! deviation at every `probes.sample_interval`, the settling of the centre
//! velocity (`docs/model.md` §6) and, under `time.until_settled`, the stop
//! once it has settled.

use super::{End, Observer, decode, encode};
use crate::output;
use crate::probes::{self, Probes, Sample};
use crate::reference::Analytic;
use crate::run::summary::{Settling, Summary};
use crate::sim::Simulation;
use crate::writer::{WriteError, Writer};
use serde::{Deserialize, Serialize};

/// The time series, `t,u_centre,kinetic_energy,max_density_deviation`.
pub(crate) const TIMESERIES: &str = "timeseries.csv";
/// The centre velocity against time, with the settling band.
pub(crate) const SETTLING_SVG: &str = "settling.svg";
/// The files this observer writes.
pub(crate) const FILES: &[&str] = &[TIMESERIES, SETTLING_SVG];

#[derive(Debug, Clone, Serialize, Deserialize)]
struct State {
    /// The samples so far.
    samples: Vec<Sample>,
    /// Simulated time of the next sample.
    next: f64,
}

/// The time series and its schedule.
pub(crate) struct Series {
    probes: Probes,
    reference: Option<Analytic>,
    /// Seconds between samples.
    interval: f64,
    /// The settling band, a fraction of the final value.
    band: f64,
    /// Stop once settled.
    until_settled: bool,
    /// Times closer than this count as equal.
    eps: f64,
    state: State,
    /// Whether the centre velocity has settled (the run then stops).
    settled: bool,
}

impl Series {
    /// The series of a run of `sim`, its first sample taken now.
    pub(crate) fn new(sim: &Simulation, reference: Option<Analytic>) -> Self {
        let s = &sim.scene;
        let end = s.time.end;
        let interval = s.probes.sample_interval.unwrap_or(end / 400.0);
        let probes = Probes::new(sim);
        Self {
            state: State {
                samples: vec![probes.sample(sim, 0.0)],
                next: interval,
            },
            probes,
            reference,
            interval,
            band: s.time.settle_band,
            until_settled: s.time.until_settled,
            eps: 1e-12 * end,
            settled: false,
        }
    }

    /// The sample of the step just taken, when one is due (`wall`: the
    /// run's wall-clock seconds so far).
    pub(crate) fn take(&mut self, sim: &Simulation, wall: f64) -> Option<Sample> {
        if sim.time < self.state.next - self.eps {
            return None;
        }
        let s = self.probes.sample(sim, wall);
        self.state.samples.push(s);
        self.state.next += self.interval;
        if self.until_settled && probes::settled_now(&self.state.samples, self.band) {
            self.settled = true;
        }
        Some(s)
    }

    /// The closing sample: the series always ends with the final state.
    pub(crate) fn close(&mut self, sim: &Simulation, wall: f64) -> Option<Sample> {
        let due = (self.state.samples.last()).is_none_or(|s| s.t < sim.time);
        due.then(|| {
            let s = self.probes.sample(sim, wall);
            self.state.samples.push(s);
            s
        })
    }

    /// Whether the centre velocity has settled and the run is to stop.
    pub(crate) fn settled(&self) -> bool {
        self.settled
    }

    /// The samples so far.
    pub(crate) fn samples(&self) -> &[Sample] {
        &self.state.samples
    }
}

impl Observer for Series {
    fn name(&self) -> &'static str {
        "series"
    }

    fn finish(&mut self, _sim: &Simulation, _end: &End<'_>, summary: &mut Summary) {
        let band = self.band;
        let samples = &self.state.samples;
        summary.settling = probes::settling(samples, band).map(|(time, wall_time)| {
            let analytic_time = self.reference.and_then(|r| r.settling_time(band));
            Settling {
                band,
                time,
                wall_time,
                analytic_time,
                relative_error: analytic_time.map(|a| (time - a) / a),
            }
        });
        summary.final_centre_velocity = samples.last().map_or(f64::NAN, |s| s.u_centre);
    }

    fn write(&self, sim: &Simulation, summary: &Summary, out: &Writer) -> Result<(), WriteError> {
        let samples = &self.state.samples;
        out.put(TIMESERIES, output::timeseries_csv(samples).as_bytes())?;
        let scene = &sim.scene;
        if scene.output.plots {
            let flow = self.reference.filter(|r| r.has_profile());
            let centre = flow.map(|r| move |t: f64| r.centre_velocity(t).unwrap_or(f64::NAN));
            let title = format!(
                "{}: centre velocity, N = {}",
                scene.name, sim.derived.particles
            );
            let svg = crate::plots::settling_svg(
                samples,
                scene.time.settle_band,
                summary.settling.map(|s| s.time),
                centre.as_ref().map(|f| f as &dyn Fn(f64) -> f64),
                &title,
            )
            .map_err(|e| WriteError::at(&out.path(SETTLING_SVG), e))?;
            out.put(SETTLING_SVG, svg.as_bytes())?;
        }
        Ok(())
    }

    fn save(&self) -> Vec<u8> {
        encode(&self.state)
    }

    fn restore(&mut self, bytes: &[u8]) -> Result<(), String> {
        self.state = decode(bytes)?;
        Ok(())
    }
}
