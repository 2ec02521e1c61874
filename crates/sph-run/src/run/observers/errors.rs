//! The errors against the scene's analytic reference at the times
//! `probes.error_times` names: each step is cut to land on the next one.

use super::{Observer, Tick, decode, encode};
use crate::probes::{Probes, ReferenceErrors};
use crate::reference::Analytic;
use crate::run::summary::Summary;
use crate::sim::Simulation;
use crate::writer::{WriteError, Writer};

/// The reference errors at the scene's chosen times.
pub(crate) struct ErrorTimes {
    probes: Probes,
    reference: Option<Analytic>,
    times: Vec<f64>,
    eps: f64,
    /// The errors at the times passed so far.
    done: Vec<ReferenceErrors>,
}

impl ErrorTimes {
    /// The errors of a run of `sim` against `reference`.
    pub(crate) fn new(sim: &Simulation, reference: Option<Analytic>) -> Self {
        Self {
            probes: Probes::new(sim),
            reference,
            times: sim.scene.probes.error_times.clone(),
            eps: 1e-12 * sim.scene.time.end,
            done: Vec::new(),
        }
    }
}

impl Observer for ErrorTimes {
    fn name(&self) -> &'static str {
        "error_times"
    }

    fn next_stop(&self) -> Option<f64> {
        self.times.get(self.done.len()).copied()
    }

    fn observe(&mut self, sim: &Simulation, tick: &Tick<'_>, _: &Writer) -> Result<(), WriteError> {
        if tick.closing {
            return Ok(());
        }
        if let (Some(t), Some(r)) = (self.next_stop(), self.reference)
            && sim.time >= t - self.eps
        {
            self.done.push(errors_against(sim, r, &self.probes));
        }
        Ok(())
    }

    fn finish(&mut self, _: &Simulation, _: &super::End<'_>, summary: &mut Summary) {
        summary.reference_errors_at.clone_from(&self.done);
    }

    fn save(&self) -> Vec<u8> {
        encode(&self.done)
    }

    fn restore(&mut self, bytes: &[u8]) -> Result<(), String> {
        self.done = decode(bytes)?;
        Ok(())
    }
}

/// The errors of `sim`'s present state against its scene's analytic
/// reference, as `summary.json`'s `reference_errors` reports them at the
/// end (the same particles, the same scales); `None` where the scene has
/// no reference or its reference fixes no field at the particles (the
/// cylinder array's drag, the cavity's tables).
pub fn reference_errors(sim: &Simulation) -> Option<ReferenceErrors> {
    Analytic::resolved(&sim.scene, sim.derived.nu)
        .filter(|r| r.has_field())
        .map(|r| errors_against(sim, r, &Probes::new(sim)))
}

/// The errors against the reference at the current time, particle by
/// particle.
pub(crate) fn errors_against(sim: &Simulation, r: Analytic, probes: &Probes) -> ReferenceErrors {
    let p = &sim.particles;
    let (mut se, mut n, mut mx) = (0.0, 0usize, 0.0f64);
    // Pressure is compared below the free surface only (two smoothing
    // lengths down: the kernel is truncated at the surface).
    let top = match r {
        Analytic::Hydrostatic(h) => h.top - 2.0 * sim.derived.h,
        _ => f64::INFINITY,
    };
    for i in 0..p.len() {
        let x = p.x[i];
        let e = match r {
            Analytic::Channel(..) if probes.in_slab(x.x) => {
                p.v[i].x - r.velocity(x.y, sim.time).unwrap_or(f64::NAN)
            }
            Analytic::StokesPlate(..) if probes.in_slab(x.x) => {
                p.v[i].x - r.velocity(x.y, sim.time).unwrap_or(f64::NAN)
            }
            Analytic::TaylorGreen(..) | Analytic::TaylorCouette(..) => {
                let u = r.velocity_at([x.x, x.y], sim.time).unwrap_or([f64::NAN; 2]);
                (p.v[i] - glam::DVec2::from(u)).length()
            }
            Analytic::Hydrostatic(h) if x.y < top => sim.pressure(i) - h.pressure(x.y),
            _ => continue,
        };
        se += e * e;
        n += 1;
        mx = mx.max(e.abs());
    }
    let rms = (se / n.max(1) as f64).sqrt();
    let (scale, now) = (r.scale(), r.scale_at(sim.time));
    ReferenceErrors {
        quantity: if r.is_flow() { "velocity" } else { "pressure" }.into(),
        time: sim.time,
        particles: n,
        scale,
        l2: rms / scale,
        max: mx / scale,
        scale_at_time: now,
        l2_at_time: rms / now,
        max_at_time: mx / now,
    }
}
