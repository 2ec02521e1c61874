//! The walls' loads from the liquid at every time-series sample
//! (`wall_forces.csv`), and each wall's load over the run in the summary.

use super::{End, Observer, Tick, decode, encode};
use crate::probes::WallSample;
use crate::run::summary::Summary;
use crate::scene::Scene;
use crate::sim::{Simulation, WallLoad};
use crate::writer::{WriteError, Writer};
use serde::Serialize;

/// Each wall's load at each sample and its integral from the start,
/// `t,wall,fx,fy,torque,impulse_x,impulse_y,angular_impulse`.
pub(crate) const WALL_FORCES: &str = "wall_forces.csv";
/// The files this observer writes.
pub(crate) const FILES: &[&str] = &[WALL_FORCES];

/// One wall's load from the liquid over the run.
#[derive(Debug, Clone, PartialEq, Serialize, serde::Deserialize)]
pub struct WallLoadSummary {
    /// The wall's index in `scene.walls`.
    pub wall: usize,
    /// The load at the end.
    pub last: WallLoad,
    /// The mean over the last tenth of the simulated time (from the first
    /// sample in it to the end), exact: the difference of the integrated
    /// loads over the time between them.
    pub mean_last_tenth: WallLoad,
    /// The simulated time that mean is taken over (s).
    pub mean_span: f64,
    /// Drag coefficient of the mean, `F_x / (½ ρ0 U² L)`, with the scene's
    /// `probes.reference_speed` and `probes.reference_length`.
    pub drag_coefficient: Option<f64>,
    /// Lift coefficient of the mean, `F_y / (½ ρ0 U² L)`.
    pub lift_coefficient: Option<f64>,
}

impl WallSample {
    /// The sample of `sim`'s current state.
    pub fn of(sim: &Simulation) -> Self {
        Self {
            t: sim.time,
            loads: sim.wall_loads().clone(),
            impulses: sim.wall_impulses().clone(),
        }
    }
}

/// The per-wall summary of a series of wall loads: the mean over the last
/// tenth from the integrated loads (exact).
fn summarise_loads(series: &[WallSample], scene: &Scene) -> Vec<WallLoadSummary> {
    let Some(last) = series.last() else {
        return Vec::new();
    };
    let t_from = last.t - 0.1 * (last.t - series[0].t);
    let first = series
        .iter()
        .position(|s| s.t >= t_from)
        .unwrap_or(series.len() - 1);
    let span = last.t - series[first].t;
    let dynamic = match (scene.probes.reference_speed, scene.probes.reference_length) {
        (Some(u), Some(l)) => Some(0.5 * scene.material.rho0 * u * u * l),
        _ => None,
    };
    let totals = last.loads.total();
    let (from, to) = (series[first].impulses.total(), last.impulses.total());
    (0..totals.len())
        .map(|w| {
            let mean = if span > 0.0 {
                to[w].minus(from[w]).times(1.0 / span)
            } else {
                totals[w]
            };
            WallLoadSummary {
                wall: w,
                last: totals[w],
                mean_last_tenth: mean,
                mean_span: span,
                drag_coefficient: dynamic.map(|q| mean.force[0] / q),
                lift_coefficient: dynamic.map(|q| mean.force[1] / q),
            }
        })
        .collect()
}

/// The walls' loads at the samples (scenes with walls).
pub(crate) struct WallForces {
    series: Vec<WallSample>,
}

impl WallForces {
    /// The loads of a run of `sim`, the first taken now.
    pub(crate) fn new(sim: &Simulation) -> Self {
        Self {
            series: if sim.walls.is_empty() {
                Vec::new()
            } else {
                vec![WallSample::of(sim)]
            },
        }
    }
}

impl Observer for WallForces {
    fn name(&self) -> &'static str {
        "wall_forces"
    }

    fn observe(&mut self, sim: &Simulation, tick: &Tick<'_>, _: &Writer) -> Result<(), WriteError> {
        let Some(s) = tick.sample else {
            return Ok(());
        };
        let closing_due = self.series.last().is_none_or(|w| w.t < s.t);
        if !sim.walls.is_empty() && (!tick.closing || closing_due) {
            self.series.push(WallSample::of(sim));
        }
        Ok(())
    }

    fn finish(&mut self, _: &Simulation, _: &End<'_>, summary: &mut Summary) {
        summary.wall_loads = summarise_loads(&self.series, &summary.scene);
    }

    fn write(&self, _: &Simulation, _: &Summary, out: &Writer) -> Result<(), WriteError> {
        if self.series.is_empty() {
            return Ok(());
        }
        out.put(
            WALL_FORCES,
            crate::output::wall_forces_csv(&self.series).as_bytes(),
        )
    }

    fn save(&self) -> Vec<u8> {
        encode(&self.series)
    }

    fn restore(&mut self, bytes: &[u8]) -> Result<(), String> {
        self.series = decode(bytes)?;
        Ok(())
    }
}
