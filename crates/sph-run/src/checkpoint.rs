//! Restartable state: `checkpoint.bin` holds everything a run needs to go
//! on bit-identically — the scene, the particle arrays, the positions the
//! neighbour list was built from, the walls' displacements, the running
//! maxima and the probes' time series.
//!
//! Layout: the ASCII magic `SPHCKPT2` (version 2: the evaluation density
//! in place of the pressure, since the continuity step predicts the
//! density; version 1 files are refused), the length of a RON header (u64 LE),
//! the header, then the particle arrays as little-endian `f64` (and `u32`
//! for ids), in the order of [`ARRAYS`]. Written atomically.

use crate::output::write_atomic;
use crate::probes::Sample;
use crate::scene::Scene;
use crate::sim::{Extremes, PhaseTimes, Simulation, StepError};
use glam::DVec2;
use serde::{Deserialize, Serialize};
use std::path::Path;

const MAGIC: &[u8; 8] = b"SPHCKPT2";

/// Names of the stored arrays, in file order (vectors first, as x then y).
pub const ARRAYS: [&str; 13] = [
    "x", "v", "v_eval", "a", "x_ref", "rho", "drho", "rho_eval", "c", "inv_rho", "pr2", "m", "id",
];

/// The run loop's own state, saved with the simulation.
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
pub struct LoopState {
    /// Time series so far.
    pub samples: Vec<Sample>,
    /// Simulated time of the next sample.
    pub next_sample: f64,
    /// Simulated time of the next VTK frame.
    pub next_vtk: f64,
    /// VTK frames written so far: (time, file).
    pub vtk_frames: Vec<(f64, String)>,
    /// Simulated time of the next plain progress line.
    pub next_log: f64,
    /// Simulated time of the next checkpoint.
    pub next_checkpoint: f64,
    /// Wall-clock seconds spent before this piece of the run.
    pub wall_before: f64,
    /// Errors against the reference at the `probes.error_times` passed.
    #[serde(default)]
    pub errors_at: Vec<crate::run::ReferenceErrors>,
    /// The walls' loads at each sample so far (scenes with walls).
    #[serde(default)]
    pub wall_loads: Vec<crate::run::WallSample>,
}

#[derive(Debug, Serialize, Deserialize)]
struct Header {
    scene: Scene,
    particles: usize,
    time: f64,
    steps: u64,
    stale: bool,
    rebuilds: u64,
    /// The list's radius (the adaptive skin chooses it per build).
    #[serde(default)]
    list_radius: Option<f64>,
    /// Step count at the last list build.
    #[serde(default)]
    steps_at_build: u64,
    extremes: Extremes,
    max_density_deviation: f64,
    max_penetration: f64,
    step_penetration: f64,
    wall_offsets: Vec<[f64; 2]>,
    /// Wall displacements at the last list build.
    #[serde(default)]
    wall_ref_offsets: Vec<[f64; 2]>,
    phases: PhaseTimes,
    /// The walls' contact impulses so far.
    #[serde(default)]
    contact_impulse: Vec<crate::sim::WallLoad>,
    run: LoopState,
}

/// Writes `dir/checkpoint.bin`.
pub fn save(sim: &Simulation, run: &LoopState, dir: &Path) -> std::io::Result<()> {
    let header = Header {
        scene: sim.scene.clone(),
        particles: sim.particles.len(),
        time: sim.time,
        steps: sim.steps,
        stale: sim.stale,
        rebuilds: sim.rebuilds,
        list_radius: Some(sim.list_radius),
        steps_at_build: sim.steps_at_build,
        extremes: sim.extremes,
        max_density_deviation: sim.max_density_deviation,
        max_penetration: sim.max_penetration,
        step_penetration: sim.step_penetration,
        wall_offsets: sim.walls.iter().map(|w| [w.offset.x, w.offset.y]).collect(),
        wall_ref_offsets: sim.wall_ref_offsets.iter().map(|o| [o.x, o.y]).collect(),
        phases: sim.phases,
        contact_impulse: sim.contact_impulse.clone(),
        run: run.clone(),
    };
    let text = ron::to_string(&header).map_err(std::io::Error::other)?;
    let p = &sim.particles;
    let n = p.len();
    let mut bytes = Vec::with_capacity(32 + text.len() + n * 8 * 16);
    bytes.extend_from_slice(MAGIC);
    bytes.extend_from_slice(&(text.len() as u64).to_le_bytes());
    bytes.extend_from_slice(text.as_bytes());
    for arr in [&p.x, &p.v, &p.v_eval, &p.a, &sim.x_ref] {
        for q in arr.iter() {
            bytes.extend_from_slice(&q.x.to_le_bytes());
            bytes.extend_from_slice(&q.y.to_le_bytes());
        }
    }
    for arr in [&p.rho, &p.drho, &p.rho_eval, &p.c, &p.inv_rho, &p.pr2, &p.m] {
        for q in arr.iter() {
            bytes.extend_from_slice(&q.to_le_bytes());
        }
    }
    for q in &p.id {
        bytes.extend_from_slice(&q.to_le_bytes());
    }
    write_atomic(&dir.join("checkpoint.bin"), &bytes)
}

/// Why a checkpoint could not be read.
#[derive(Debug, thiserror::Error)]
pub enum ResumeError {
    /// Missing or unreadable file.
    #[error("{0}")]
    Io(#[from] std::io::Error),
    /// Not a checkpoint of this program, or damaged.
    #[error("not a valid checkpoint: {0}")]
    Format(String),
    /// The stored scene no longer builds.
    #[error("the checkpoint's scene cannot be rebuilt: {0}")]
    Build(#[from] StepError),
}

struct Reader<'a> {
    bytes: &'a [u8],
    at: usize,
}

impl Reader<'_> {
    fn take(&mut self, n: usize) -> Result<&[u8], ResumeError> {
        let end = self
            .at
            .checked_add(n)
            .filter(|e| *e <= self.bytes.len())
            .ok_or_else(|| ResumeError::Format("truncated".into()))?;
        let s = &self.bytes[self.at..end];
        self.at = end;
        Ok(s)
    }
    fn f64(&mut self) -> Result<f64, ResumeError> {
        Ok(f64::from_le_bytes(
            self.take(8)?.try_into().expect("8 bytes"),
        ))
    }
}

/// Reads `dir/checkpoint.bin` back into a simulation and its loop state.
pub fn load(dir: &Path) -> Result<(Simulation, LoopState), ResumeError> {
    let bytes = std::fs::read(dir.join("checkpoint.bin"))?;
    let mut r = Reader {
        bytes: &bytes,
        at: 0,
    };
    if r.take(8)? != MAGIC {
        return Err(ResumeError::Format(
            "wrong magic: not a checkpoint of this version of sph (a run written by an older version cannot be resumed; start it again)".into(),
        ));
    }
    let len = u64::from_le_bytes(r.take(8)?.try_into().expect("8 bytes")) as usize;
    let text = std::str::from_utf8(r.take(len)?).map_err(|e| ResumeError::Format(e.to_string()))?;
    let h: Header = ron::from_str(text).map_err(|e| ResumeError::Format(e.to_string()))?;
    h.scene
        .validate("<checkpoint>")
        .map_err(|e| ResumeError::Format(e.to_string()))?;
    let mut sim = Simulation::new(&h.scene)?;
    let n = h.particles;
    if sim.particles.len() != n || h.wall_offsets.len() != sim.walls.len() {
        return Err(ResumeError::Format(
            "particle or wall count does not match the scene".into(),
        ));
    }
    let mut vecs: Vec<Vec<DVec2>> = Vec::new();
    for _ in 0..5 {
        let mut v = Vec::with_capacity(n);
        for _ in 0..n {
            let x = r.f64()?;
            let y = r.f64()?;
            v.push(DVec2::new(x, y));
        }
        vecs.push(v);
    }
    let mut scalars: Vec<Vec<f64>> = Vec::new();
    for _ in 0..7 {
        let mut v = Vec::with_capacity(n);
        for _ in 0..n {
            v.push(r.f64()?);
        }
        scalars.push(v);
    }
    let mut ids = Vec::with_capacity(n);
    for _ in 0..n {
        ids.push(u32::from_le_bytes(r.take(4)?.try_into().expect("4 bytes")));
    }
    if r.at != bytes.len() {
        return Err(ResumeError::Format("trailing bytes".into()));
    }
    let p = &mut sim.particles;
    let mut vi = vecs.into_iter();
    p.x = vi.next().expect("5 vectors");
    p.v = vi.next().expect("5 vectors");
    p.v_eval = vi.next().expect("5 vectors");
    p.a = vi.next().expect("5 vectors");
    sim.x_ref = vi.next().expect("5 vectors");
    let mut si = scalars.into_iter();
    p.rho = si.next().expect("7 arrays");
    p.drho = si.next().expect("7 arrays");
    p.rho_eval = si.next().expect("7 arrays");
    p.c = si.next().expect("7 arrays");
    p.inv_rho = si.next().expect("7 arrays");
    p.pr2 = si.next().expect("7 arrays");
    p.m = si.next().expect("7 arrays");
    p.id = ids;
    sim.time = h.time;
    sim.steps = h.steps;
    sim.rebuilds = h.rebuilds;
    sim.extremes = h.extremes;
    sim.max_density_deviation = h.max_density_deviation;
    sim.max_penetration = h.max_penetration;
    sim.step_penetration = h.step_penetration;
    sim.phases = h.phases;
    if h.contact_impulse.len() == sim.contact_impulse.len() {
        sim.contact_impulse = h.contact_impulse;
    }
    for (w, o) in sim.walls.iter_mut().zip(&h.wall_offsets) {
        w.offset = DVec2::new(o[0], o[1]);
    }
    for (r, o) in sim.wall_ref_offsets.iter_mut().zip(&h.wall_ref_offsets) {
        *r = DVec2::new(o[0], o[1]);
    }
    if let Some(d) = &mut sim.dummies {
        let offsets: Vec<DVec2> = sim.walls.iter().map(|w| w.offset).collect();
        d.place(&offsets, &sim.domain);
    }
    sim.stale = h.stale;
    sim.steps_at_build = h.steps_at_build;
    if let Some(r) = h.list_radius {
        if !(r.is_finite() && r >= sim.derived.support) {
            return Err(ResumeError::Format(format!(
                "list radius {r} is below the kernel support {}",
                sim.derived.support
            )));
        }
        sim.list_radius = r;
    }
    // The list as it was: built from the positions of its last build.
    sim.rebuild_as_before()?;
    Ok((sim, h.run))
}
