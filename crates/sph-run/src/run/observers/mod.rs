//! What watches a run between its steps, each in its own file and each
//! owning the files it writes: the time series, the reference errors at
//! chosen times, the walls' loads, the final profiles, the particles, the
//! VTK frames, the case analyses (Taylor–Green decay, cylinder-array drag,
//! cavity centrelines) and the progress line.
//!
//! The loop (`super::run_loop`) takes a time-series sample when one is due
//! and hands each observer the step, with the sample if there was one
//! ([`Tick`]); when the run ends each observer adds its results to the
//! summary ([`Observer::finish`], in the order of [`Observers::new`], so a
//! later one may read an earlier one's fields) and writes its files
//! ([`Observer::write`]). A checkpoint carries each observer's state under
//! its name.
//!
//! Adding an observer is one file here and its two lines in this file: its
//! construction in [`Observers::new`] and its files in [`outputs`].

pub(crate) mod cavity;
pub(crate) mod cylinder_array;
pub(crate) mod cylinder_channel;
pub(crate) mod errors;
pub(crate) mod open_flow;
pub(crate) mod particles;
pub(crate) mod profile;
pub(crate) mod progress;
pub(crate) mod series;
pub(crate) mod taylor_green;
pub(crate) mod vtk;
pub(crate) mod wall_forces;

use super::summary::Summary;
use crate::probes::Sample;
use crate::reference::Analytic;
use crate::sim::Simulation;
use crate::writer::{WriteError, Writer};
use series::Series;

/// Every file and folder (ending in `/`) a run may write, each named once
/// by the module that writes it, `summary.json` first: what a fresh run
/// clears, and all the [`Writer`] accepts.
pub fn outputs() -> &'static [&'static str] {
    static ALL: std::sync::OnceLock<Vec<&'static str>> = std::sync::OnceLock::new();
    ALL.get_or_init(|| {
        [
            super::SUMMARY_FILES,
            series::FILES,
            wall_forces::FILES,
            profile::FILES,
            particles::FILES,
            vtk::FILES,
            taylor_green::FILES,
            cavity::FILES,
            cylinder_channel::FILES,
            crate::checkpoint::FILES,
            crate::outdir::FILES,
        ]
        .concat()
    })
}

/// What the loop tells the observers after a step.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Tick<'a> {
    /// The time-series sample of this step, if one was due.
    pub(crate) sample: Option<&'a Sample>,
    /// Whether this is the closing sample, taken after the last step
    /// (not a step of its own).
    pub(crate) closing: bool,
}

/// How the run ended, for the observers' results.
#[derive(Debug, Clone, Copy)]
pub(crate) struct End<'a> {
    /// Whether the run failed (the watchdog, the solver or the search
    /// stopped it): its final state is not a result.
    pub(crate) failed: bool,
    /// The time series, closing sample included.
    pub(crate) samples: &'a [Sample],
}

/// One of the things that watch a run.
pub(crate) trait Observer {
    /// Its name in a checkpoint.
    fn name(&self) -> &'static str;
    /// A fresh run starts, at its first evaluation.
    fn start(&mut self, _sim: &Simulation, _out: &Writer) -> Result<(), WriteError> {
        Ok(())
    }
    /// A time the next step must end at, not pass (a time it looks at).
    fn next_stop(&self) -> Option<f64> {
        None
    }
    /// After a step (or the closing sample).
    fn observe(
        &mut self,
        _sim: &Simulation,
        _tick: &Tick<'_>,
        _out: &Writer,
    ) -> Result<(), WriteError> {
        Ok(())
    }
    /// The run has ended: the observer's results into the summary.
    fn finish(&mut self, _sim: &Simulation, _end: &End<'_>, _summary: &mut Summary) {}
    /// Its files, once every observer has finished.
    fn write(
        &self,
        _sim: &Simulation,
        _summary: &Summary,
        _out: &Writer,
    ) -> Result<(), WriteError> {
        Ok(())
    }
    /// Its state, for a checkpoint.
    fn save(&self) -> Vec<u8> {
        Vec::new()
    }
    /// Its state back from a checkpoint.
    fn restore(&mut self, _bytes: &[u8]) -> Result<(), String> {
        Ok(())
    }
}

/// The observers of a run: the time series first (its samples feed the
/// others), then the rest in the order they finish.
pub(crate) struct Observers {
    /// The time series.
    pub(crate) series: Series,
    /// The others.
    rest: Vec<Box<dyn Observer>>,
}

/// A checkpoint's record of the observers: each one's state by name.
pub(crate) type Saved = Vec<(String, Vec<u8>)>;

impl Observers {
    /// The observers a run of `sim` needs (the case analyses only where the
    /// scene's reference asks for them).
    pub(crate) fn new(sim: &Simulation, progress: bool) -> Self {
        let reference = Analytic::resolved(&sim.scene, sim.derived.nu);
        let mut rest: Vec<Box<dyn Observer>> = vec![
            Box::new(errors::ErrorTimes::new(sim, reference)),
            Box::new(wall_forces::WallForces::new(sim)),
            Box::new(profile::Profile::new(sim, reference)),
            Box::new(particles::ParticleFiles::new(sim)),
        ];
        if let Some(v) = vtk::Vtk::new(sim) {
            rest.push(Box::new(v));
        }
        if let Some(Analytic::TaylorGreen(v, _)) = reference {
            rest.push(Box::new(taylor_green::TaylorGreen::new(v)));
        }
        if let Some(Analytic::CylinderArray(a)) = reference {
            rest.push(Box::new(cylinder_array::CylinderArray::new(a)));
        }
        if let Some(Analytic::LidCavity(c)) = reference {
            rest.push(Box::new(cavity::Cavity::new(sim, c)));
        }
        if let Some(o) = open_flow::OpenBoundaries::new(sim) {
            rest.push(Box::new(o));
        }
        if let Some(c) = cylinder_channel::CylinderChannelObserver::new(sim) {
            rest.push(Box::new(c));
        }
        if progress {
            rest.push(Box::new(progress::Progress::new(sim)));
        }
        Self {
            series: Series::new(sim, reference),
            rest,
        }
    }

    fn all(&self) -> impl Iterator<Item = &dyn Observer> {
        std::iter::once(&self.series as &dyn Observer).chain(self.rest.iter().map(|o| &**o))
    }

    fn all_mut(&mut self) -> impl Iterator<Item = &mut dyn Observer> {
        std::iter::once(&mut self.series as &mut dyn Observer)
            .chain(self.rest.iter_mut().map(|o| &mut **o as &mut dyn Observer))
    }

    /// A fresh run starts.
    pub(crate) fn start(&mut self, sim: &Simulation, out: &Writer) -> Result<(), WriteError> {
        self.all_mut().try_for_each(|o| o.start(sim, out))
    }

    /// The earliest time some observer wants the next step to end at.
    pub(crate) fn next_stop(&self) -> Option<f64> {
        self.all().filter_map(|o| o.next_stop()).reduce(f64::min)
    }

    /// Hands every observer the step `tick`.
    pub(crate) fn observe(
        &mut self,
        sim: &Simulation,
        tick: &Tick<'_>,
        out: &Writer,
    ) -> Result<(), WriteError> {
        self.rest
            .iter_mut()
            .try_for_each(|o| o.observe(sim, tick, out))
    }

    /// Every observer's results into `summary`, then every observer's
    /// files.
    pub(crate) fn finish(
        &mut self,
        sim: &Simulation,
        end: End<'_>,
        summary: &mut Summary,
        out: &Writer,
    ) -> Result<(), WriteError> {
        for o in self.all_mut() {
            o.finish(sim, &end, summary);
        }
        self.all().try_for_each(|o| o.write(sim, summary, out))
    }

    /// Every observer's state, for a checkpoint.
    pub(crate) fn save(&self) -> Saved {
        self.all()
            .map(|o| (o.name().to_string(), o.save()))
            .collect()
    }

    /// Every observer's state back from a checkpoint: each one present in
    /// `saved` by name takes its state (a missing one starts afresh).
    pub(crate) fn restore(&mut self, saved: &Saved) -> Result<(), String> {
        for o in self.all_mut() {
            if let Some((_, bytes)) = saved.iter().find(|(n, _)| n == o.name()) {
                o.restore(bytes)
                    .map_err(|e| format!("observer {}: {e}", o.name()))?;
            }
        }
        Ok(())
    }
}

/// The postcard encoding of an observer's state.
pub(crate) fn encode<T: serde::Serialize>(state: &T) -> Vec<u8> {
    postcard::to_allocvec(state).expect("an observer's state serialises")
}

/// An observer's state back from [`encode`]'s bytes.
pub(crate) fn decode<T: serde::de::DeserializeOwned>(bytes: &[u8]) -> Result<T, String> {
    postcard::from_bytes(bytes).map_err(|e| e.to_string())
}
