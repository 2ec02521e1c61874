//! The progress of a run: a bar on a terminal, else a log line every
//! tenth of the run. Writes no file.

use super::{Observer, Tick, decode, encode};
use crate::sim::Simulation;
use crate::writer::{WriteError, Writer};
use std::io::IsTerminal;
use std::time::Instant;

/// The bar or the log lines.
pub(crate) struct Progress {
    bar: Option<indicatif::ProgressBar>,
    end: f64,
    /// Simulated time of the next log line.
    next_log: f64,
    /// Steps and wall clock when this piece of the run started (for the
    /// rate).
    steps0: u64,
    wall0: Instant,
}

impl Progress {
    /// The progress of a run of `sim`.
    pub(crate) fn new(sim: &Simulation) -> Self {
        let end = sim.scene.time.end;
        let bar = std::io::stderr().is_terminal().then(|| {
            let b = indicatif::ProgressBar::new(1000);
            b.set_style(
                indicatif::ProgressStyle::with_template(
                    "{spinner} [{elapsed_precise}] {wide_bar} {percent:>3}% ETA {eta} {msg}",
                )
                .expect("valid template"),
            );
            b
        });
        Self {
            bar,
            end,
            next_log: 0.1 * end,
            steps0: sim.steps,
            wall0: Instant::now(),
        }
    }
}

impl Drop for Progress {
    fn drop(&mut self) {
        if let Some(b) = &self.bar {
            b.finish_and_clear();
        }
    }
}

impl Observer for Progress {
    fn name(&self) -> &'static str {
        "progress"
    }

    fn observe(&mut self, sim: &Simulation, tick: &Tick<'_>, _: &Writer) -> Result<(), WriteError> {
        if tick.closing || !sim.steps.is_multiple_of(64) {
            return Ok(());
        }
        let rate = (sim.steps - self.steps0) as f64 / self.wall0.elapsed().as_secs_f64().max(1e-9);
        if let Some(b) = &self.bar {
            b.set_position((1000.0 * sim.time / self.end) as u64);
            b.set_message(format!(
                "t={:.3e}s step {} ({:.0} steps/s)",
                sim.time, sim.steps, rate
            ));
        } else if sim.time >= self.next_log {
            tracing::info!(
                "t = {:.4e} s of {:.4e} ({:.0}%), step {}, {:.0} steps/s",
                sim.time,
                self.end,
                100.0 * sim.time / self.end,
                sim.steps,
                rate
            );
            self.next_log += 0.1 * self.end;
        }
        Ok(())
    }

    fn save(&self) -> Vec<u8> {
        encode(&self.next_log)
    }

    fn restore(&mut self, bytes: &[u8]) -> Result<(), String> {
        self.next_log = decode(bytes)?;
        Ok(())
    }
}
