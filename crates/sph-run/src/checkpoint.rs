//! Restartable state: `checkpoint.bin` holds everything a run needs to go
//! on bit-identically — the scene, the particle arrays, the positions the
//! neighbour list was built from, the walls' poses and motions, the running
//! maxima and the probes' time series.
//!
//! Layout: the ASCII magic `SPHCKPT:`, then the run's state serialised
//! with `postcard` (a compact binary serde format: numbers as their exact
//! little-endian bits, lengths and integers as varints) whose first field
//! is the format version [`FORMAT`], then an FNV-1a checksum (u64 LE) of
//! everything before it. The scene travels as its RON text, the form its
//! hash is taken of. The checkpoint carries the run's identity: the hash of
//! the code that wrote it ([`crate::SOURCE_HASH`]), the hash of its scene
//! and the run id of its output folder. Written atomically. [`load`]
//! refuses a file whose checksum, version, scene hash or run id does not
//! match, and one written by other code unless told to go on.

use crate::scene::Scene;
use crate::sim::{Extremes, ListMemory, PhaseTimes, Simulation, StepError, WallState};
use crate::writer::{WriteError, Writer};
use glam::DVec2;
use serde::{Deserialize, Serialize};
use std::borrow::Cow;
use std::path::Path;

const MAGIC: &[u8; 8] = b"SPHCKPT:";

/// The layout version of the serialised state; a file of another version is
/// refused by name.
pub const FORMAT: u32 = 9;

/// The checkpoint's file.
pub const FILE: &str = "checkpoint.bin";
/// The files this module writes.
pub(crate) const FILES: &[&str] = &[FILE];

/// The run loop's own state, saved with the simulation.
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
pub struct LoopState {
    /// The run id of the output folder the run writes into.
    pub run_id: String,
    /// Wall-clock seconds spent before this piece of the run.
    pub wall_before: f64,
    /// Simulated time of the next checkpoint.
    pub next_checkpoint: f64,
    /// Each observer's state, by name.
    pub observers: Vec<(String, Vec<u8>)>,
}

/// The particle arrays, borrowed when saving and owned when loading.
#[derive(Debug, Serialize, Deserialize)]
struct Arrays<'a> {
    x: Cow<'a, [DVec2]>,
    v: Cow<'a, [DVec2]>,
    v_eval: Cow<'a, [DVec2]>,
    a: Cow<'a, [DVec2]>,
    rho: Cow<'a, [f64]>,
    drho: Cow<'a, [f64]>,
    rho_eval: Cow<'a, [f64]>,
    c: Cow<'a, [f64]>,
    inv_rho: Cow<'a, [f64]>,
    pr2: Cow<'a, [f64]>,
    m: Cow<'a, [f64]>,
    id: Cow<'a, [u32]>,
    /// Each particle's zone ([`sph_core::Zone::code`]).
    zone: Vec<u8>,
}

/// Everything a checkpoint holds.
#[derive(Debug, Serialize, Deserialize)]
struct Checkpoint<'a> {
    /// [`FORMAT`] of the program that wrote the file.
    format: u32,
    /// [`crate::SOURCE_HASH`] of the program that wrote the file.
    source_hash: String,
    /// FNV-1a hash (hex) of the scene's RON text.
    scene_hash: String,
    /// The scene as RON text (every default filled in).
    scene: String,
    time: f64,
    steps: u64,
    /// The neighbour list's bookkeeping (the list is rebuilt from it).
    lists: ListMemory,
    extremes: Extremes,
    /// The watchdog's maxima over the run: density deviation, penetration,
    /// the last step's penetration.
    watchdog: [f64; 3],
    walls: Vec<WallState>,
    phases: PhaseTimes,
    /// The walls' loads at the last evaluation and integrated so far.
    wall_loads: crate::sim::LoadMemory,
    run: LoopState,
    particles: Arrays<'a>,
    /// What the wall model keeps between steps.
    wall_model: sph_core::walls::ModelMemory,
    /// The open boundaries' next particle id and the mass through each
    /// side.
    open: Option<crate::sim::OpenMemory>,
}

/// Writes the checkpoint of `sim` and the loop's state `run`.
pub fn save(sim: &Simulation, run: &LoopState, out: &Writer) -> Result<(), WriteError> {
    let p = &sim.particles;
    let w = &sim.watchdog;
    let c = Checkpoint {
        format: FORMAT,
        source_hash: crate::SOURCE_HASH.to_string(),
        scene_hash: scene_hash(&sim.scene),
        scene: sim.scene.to_ron(),
        time: sim.time,
        steps: sim.steps,
        lists: sim.lists.memory(),
        extremes: sim.extremes,
        watchdog: [
            w.max_density_deviation,
            w.max_penetration,
            w.step_penetration,
        ],
        walls: sim.walls.states(),
        phases: sim.phases,
        wall_loads: sim.loads.memory(),
        run: run.clone(),
        particles: Arrays {
            x: Cow::Borrowed(&p.x),
            v: Cow::Borrowed(&p.v),
            v_eval: Cow::Borrowed(&p.v_eval),
            a: Cow::Borrowed(&p.a),
            rho: Cow::Borrowed(&p.rho),
            drho: Cow::Borrowed(&p.drho),
            rho_eval: Cow::Borrowed(&p.rho_eval),
            c: Cow::Borrowed(&p.c),
            inv_rho: Cow::Borrowed(&p.inv_rho),
            pr2: Cow::Borrowed(&p.pr2),
            m: Cow::Borrowed(&p.m),
            id: Cow::Borrowed(&p.id),
            zone: p.zone.iter().map(|z| z.code()).collect(),
        },
        wall_model: sim.model.memory(),
        open: sim.open_memory(),
    };
    let mut bytes = MAGIC.to_vec();
    bytes = postcard::to_extend(&c, bytes)
        .map_err(|e| WriteError::at(&out.path(FILE), std::io::Error::other(e)))?;
    let sum = crate::fnv1a(&bytes);
    bytes.extend_from_slice(&sum.to_le_bytes());
    out.put(FILE, &bytes)
}

fn scene_hash(scene: &Scene) -> String {
    format!("{:016x}", crate::fnv1a(scene.to_ron().as_bytes()))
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
    /// The file is intact but not this folder's run, or not this code's.
    #[error("{0}")]
    Identity(String),
}

/// What [`load`] accepts.
#[derive(Debug, Clone, Default)]
pub struct ResumeCheck {
    /// The run id of the folder (`DIR/.run`); the checkpoint must carry it.
    pub run_id: Option<String>,
    /// Go on with a checkpoint written by other code (results may then
    /// differ from a run made in one piece).
    pub allow_code_change: bool,
}

/// Reads `dir/checkpoint.bin` back into a simulation and its loop state.
pub fn load(dir: &Path, check: &ResumeCheck) -> Result<(Simulation, LoopState), ResumeError> {
    let file = std::fs::read(dir.join(FILE))?;
    if file.len() < 24 {
        return Err(ResumeError::Format("truncated".into()));
    }
    let (bytes, sum) = file.split_at(file.len() - 8);
    if crate::fnv1a(bytes) != u64::from_le_bytes(sum.try_into().expect("8 bytes")) {
        return Err(ResumeError::Format(
            "damaged: its checksum does not match its contents".into(),
        ));
    }
    let Some(body) = bytes.strip_prefix(MAGIC) else {
        return Err(ResumeError::Format(
            "wrong magic: not a checkpoint of this version of sph (a run written by an older version cannot be resumed; start it again)".into(),
        ));
    };
    let (format, _) = postcard::take_from_bytes::<u32>(body)
        .map_err(|e| ResumeError::Format(format!("damaged: {e}")))?;
    if format != FORMAT {
        return Err(ResumeError::Format(format!(
            "format version {format}, this program reads {FORMAT}: start the run again"
        )));
    }
    let h: Checkpoint =
        postcard::from_bytes(body).map_err(|e| ResumeError::Format(format!("damaged: {e}")))?;
    let scene =
        Scene::parse(&h.scene, "<checkpoint>").map_err(|e| ResumeError::Format(e.to_string()))?;
    if h.scene_hash != scene_hash(&scene) {
        return Err(ResumeError::Format(
            "damaged: its scene does not match the scene hash it carries".into(),
        ));
    }
    if h.source_hash != crate::SOURCE_HASH && !check.allow_code_change {
        return Err(ResumeError::Identity(format!(
            "written by other code (source hash {}, this program {}): results would differ from a run made in one piece; pass --allow-code-change to go on anyway",
            h.source_hash,
            crate::SOURCE_HASH
        )));
    }
    if let Some(id) = &check.run_id
        && *id != h.run.run_id
    {
        return Err(ResumeError::Identity(format!(
            "belongs to another run (run id {}) than the one that last started in this folder ({id})",
            if h.run.run_id.is_empty() {
                "none"
            } else {
                &h.run.run_id
            }
        )));
    }
    if check.run_id.is_none() {
        return Err(ResumeError::Identity(
            "the folder has no run id (.run): it was not written by a run that can be resumed"
                .into(),
        ));
    }
    scene
        .validate("<checkpoint>")
        .map_err(|e| ResumeError::Format(e.to_string()))?;
    let mut sim = Simulation::new(&scene)?;
    let a = h.particles;
    // Open boundaries change the count as the run goes: the arrays must
    // then agree with each other, and otherwise with the scene.
    let n = if scene.open_boundaries.is_empty() {
        sim.particles.len()
    } else {
        a.x.len()
    };
    let lengths = [
        a.x.len(),
        a.v.len(),
        a.v_eval.len(),
        a.a.len(),
        h.lists.x_ref.len(),
    ]
    .into_iter()
    .chain([a.rho.len(), a.drho.len(), a.rho_eval.len(), a.c.len()])
    .chain([a.inv_rho.len(), a.pr2.len(), a.m.len(), a.id.len()])
    .chain([a.zone.len()]);
    let walls_match = h.walls.len() == sim.walls.len();
    if lengths.into_iter().any(|l| l != n) || !walls_match {
        return Err(ResumeError::Format(
            "particle or wall count does not match the scene".into(),
        ));
    }
    let p = &mut sim.particles;
    p.x = a.x.into_owned();
    p.v = a.v.into_owned();
    p.v_eval = a.v_eval.into_owned();
    p.a = a.a.into_owned();
    p.rho = a.rho.into_owned();
    p.drho = a.drho.into_owned();
    p.rho_eval = a.rho_eval.into_owned();
    p.c = a.c.into_owned();
    p.inv_rho = a.inv_rho.into_owned();
    p.pr2 = a.pr2.into_owned();
    p.m = a.m.into_owned();
    p.id = a.id.into_owned();
    p.zone = (a.zone.iter())
        .map(|&c| sph_core::Zone::from_code(c))
        .collect::<Option<Vec<_>>>()
        .ok_or_else(|| ResumeError::Format("damaged: a particle's zone is unknown".into()))?;
    if !sim.restore_open(h.open) {
        return Err(ResumeError::Format(
            "the open boundaries' memory does not match the scene's open boundaries".into(),
        ));
    }
    sim.time = h.time;
    sim.steps = h.steps;
    sim.walls.restore(&h.walls);
    sim.extremes = h.extremes;
    let w = &mut sim.watchdog;
    [
        w.max_density_deviation,
        w.max_penetration,
        w.step_penetration,
    ] = h.watchdog;
    sim.phases = h.phases;
    if !sim.loads.restore(h.wall_loads) {
        return Err(ResumeError::Format(
            "the walls' loads do not match the scene's walls".into(),
        ));
    }
    sim.model.walls_restored(sim.walls.surfaces(), &sim.domain);
    sim.model.restore(h.wall_model).map_err(|e| {
        ResumeError::Format(format!(
            "the wall model's memory does not match the scene's wall model: {e}"
        ))
    })?;
    let r = h.lists.radius;
    if !(r.is_finite() && r >= sim.derived.support) {
        return Err(ResumeError::Format(format!(
            "list radius {r} is below the kernel support {}",
            sim.derived.support
        )));
    }
    sim.lists.restore(h.lists);
    // The list as it was: built from the positions of its last build.
    sim.rebuild_as_before()?;
    Ok((sim, h.run))
}
