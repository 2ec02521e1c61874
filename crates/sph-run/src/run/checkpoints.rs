//! When a run writes its checkpoint (`--checkpoint-every`, `--stop-at`, a
//! stop signal), and what the checkpoint carries of the loop: the run id,
//! the wall-clock time so far and every observer's state.

use super::RunOptions;
use super::observers::Observers;
use crate::checkpoint::LoopState;
use crate::sim::Simulation;
use crate::writer::{WriteError, Writer};

/// The checkpoints' schedule.
pub(crate) struct Checkpoints {
    every: Option<f64>,
    /// Simulated time of the next checkpoint.
    next: f64,
    eps: f64,
    /// Wall-clock seconds spent before this piece of the run.
    wall_before: f64,
    /// The run id of the output folder the run writes into.
    run_id: String,
}

impl Checkpoints {
    /// The schedule of a fresh run of `sim`.
    pub(crate) fn new(sim: &Simulation, opts: &RunOptions, run_id: String) -> Self {
        Self {
            every: opts.checkpoint_every,
            next: opts.checkpoint_every.unwrap_or(f64::INFINITY),
            eps: 1e-12 * sim.scene.time.end,
            wall_before: 0.0,
            run_id,
        }
    }

    /// Goes on from a checkpoint's loop state (a run resumed with
    /// `--checkpoint-every` where the first piece had none checkpoints from
    /// now on).
    pub(crate) fn resume(&mut self, sim: &Simulation, state: &LoopState) {
        self.wall_before = state.wall_before;
        self.next = state.next_checkpoint;
        if let Some(every) = self.every
            && !self.next.is_finite()
        {
            self.next = sim.time + every;
        }
    }

    /// Wall-clock seconds spent before this piece of the run.
    pub(crate) fn wall_before(&self) -> f64 {
        self.wall_before
    }

    /// Whether the schedule asks for a checkpoint now.
    pub(crate) fn due(&self, sim: &Simulation) -> bool {
        sim.time >= self.next - self.eps
    }

    /// Writes the checkpoint of `sim` and the observers, `wall` seconds
    /// into the run, and moves the schedule on.
    pub(crate) fn save(
        &mut self,
        sim: &Simulation,
        observers: &Observers,
        wall: f64,
        out: &Writer,
    ) -> Result<(), WriteError> {
        self.next += self.every.unwrap_or(f64::INFINITY);
        let state = LoopState {
            run_id: self.run_id.clone(),
            wall_before: wall,
            next_checkpoint: self.next,
            observers: observers.save(),
        };
        crate::checkpoint::save(sim, &state, out)
    }
}
