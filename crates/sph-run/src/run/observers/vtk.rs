//! VTK frames for ParaView every `output.vtk_interval`: one binary `.vtu`
//! per frame under `vtk/` and the `particles.pvd` collection listing them.

use super::{Observer, Tick, decode, encode};
use crate::output::{pvd, vtu};
use crate::sim::Simulation;
use crate::writer::{WriteError, Writer};
use serde::{Deserialize, Serialize};

/// The collection of the frames.
pub(crate) const PVD: &str = "particles.pvd";
/// The folder of the frames.
pub(crate) const FRAMES: &str = "vtk/";
/// The files and folders this observer writes.
pub(crate) const FILES: &[&str] = &[PVD, FRAMES];

#[derive(Debug, Clone, Default, Serialize, Deserialize)]
struct State {
    /// Simulated time of the next frame.
    next: f64,
    /// The frames written so far: (time, file relative to the output
    /// folder).
    frames: Vec<(f64, String)>,
}

/// The VTK series of a run.
pub(crate) struct Vtk {
    interval: f64,
    eps: f64,
    state: State,
}

impl Vtk {
    /// The series of a run of `sim`, if its scene asks for one.
    pub(crate) fn new(sim: &Simulation) -> Option<Self> {
        let interval = sim.scene.output.vtk_interval?;
        Some(Self {
            interval,
            eps: 1e-12 * sim.scene.time.end,
            state: State {
                next: interval,
                frames: Vec::new(),
            },
        })
    }

    /// Writes the current state as the next frame and rewrites the
    /// collection.
    fn frame(&mut self, sim: &Simulation, out: &Writer) -> Result<(), WriteError> {
        let name = format!("{FRAMES}frame_{:05}.vtu", self.state.frames.len());
        out.put(&name, &vtu(sim))?;
        self.state.frames.push((sim.time, name));
        out.put(PVD, pvd(&self.state.frames).as_bytes())
    }
}

impl Observer for Vtk {
    fn name(&self) -> &'static str {
        "vtk"
    }

    fn start(&mut self, sim: &Simulation, out: &Writer) -> Result<(), WriteError> {
        self.frame(sim, out)
    }

    fn observe(
        &mut self,
        sim: &Simulation,
        tick: &Tick<'_>,
        out: &Writer,
    ) -> Result<(), WriteError> {
        if tick.closing || sim.time < self.state.next - self.eps {
            return Ok(());
        }
        self.frame(sim, out)?;
        self.state.next += self.interval;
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
