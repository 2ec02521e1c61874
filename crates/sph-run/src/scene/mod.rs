//! Scene files: everything a run needs, in the physics's words and SI units.
//!
//! A scene is a RON file (see `cases/tube.ron` for a commented example and
//! `docs/scenes.md` for every field). Every field has a default, so a short
//! scene is enough; [`Scene::load`] parses, applies `--set` overrides and
//! validates, and the error of a bad scene names the file, the line and
//! column (syntax) or the field (values) and what is wrong.

mod open;
mod parts;
mod walls;

pub use crate::fields::FieldError;
pub use crate::viscosity::{LaminarNormalisation, ViscositySpec};
use glam::DVec2;
pub use open::*;
pub use parts::*;
use serde::{Deserialize, Serialize};
use sph_boundary::{BoxInterior, Circle, HalfPlane, Polygon, Polyline, Shape};
pub use sph_core::implicit::ViscousScheme;
pub use sph_core::integrate::Integrator;
pub use sph_core::walls::WallModelKind;
use sph_core::{Eos, KernelKind, Linear, Tait, TimeStepRule};
use sph_neighbors::Strategy;
use std::collections::BTreeMap;
pub use walls::*;

/// A whole scene.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Scene {
    /// Short name; the default output folder is `out/<name>/`.
    pub name: String,
    /// One line saying what the scene is.
    pub description: String,
    /// The rectangle the particles live in and its periodic axes.
    pub domain: DomainSpec,
    /// Regions filled with fluid on a regular lattice at the start. The
    /// liquid is every lattice site inside a region, outside every shape of
    /// `subtract`, and on the fluid side of every wall at least half a
    /// spacing from it (so a region may overlap the walls and obstacles).
    pub fluid: Vec<Region>,
    /// Shapes cut out of the fluid regions (lattice sites inside them are
    /// removed): holes without a wall, e.g. a bubble of empty space.
    pub subtract: Vec<Region>,
    /// The initial velocity (and optionally pressure) field.
    pub initial: InitialSpec,
    /// How finely the fluid is sampled.
    pub resolution: Resolution,
    /// The liquid.
    pub material: Material,
    /// Viscosity model.
    pub viscosity: ViscositySpec,
    /// How the laminar viscous term is integrated: `explicit`, or implicitly
    /// by `backward_euler` or `crank_nicolson` (faer's sparse Cholesky; the
    /// time step then drops its viscous limit).
    pub viscous_scheme: ViscousScheme,
    /// Density by summation (8) or by the continuity equation (10).
    pub density: DensityMode,
    /// Particle regularisation: `none`; `fickian(coefficient: A,
    /// max_shift: f)`, the shifting of Lind et al. (2012) with `D = A h |v|
    /// dt` (Skillen et al. 2013); or `background(pressure: p_b, max_shift:
    /// f)`, the displacement of Adami et al.'s (2013) transport velocity;
    /// each step's shift at most `f` spacings (`sph_core::shifting`). Keeps sheared and straining flows (vortices,
    /// cavities, flow past obstacles) from gathering their particles into
    /// lines; works with every wall model.
    pub particle_shifting: ShiftingSpec,
    /// Density diffusion in the continuity equation: `none`, or
    /// `molteni(delta: δ)`, the δ-SPH term of Molteni & Colagrossi (2009),
    /// a diffusion of coefficient `δ h c0` with the hydrostatic part taken
    /// out (`sph_core::density_diffusion`; `δ = 0.1` is usual). Removes the
    /// acoustic noise at the spacing's scale that a sheared or singular
    /// flow (a lid's corners) would otherwise grow at higher sound speeds.
    pub density_diffusion: DiffusionSpec,
    /// How a continuity step couples density and velocity: `verlet` (two
    /// passes over the neighbour pairs, no acoustic growth) or `heun` (one
    /// pass over the pairs, so cheaper per step, with less stability margin
    /// above the step rule).
    pub integrator: Integrator,
    /// Smoothing kernel.
    pub kernel: KernelKind,
    /// Smoothing length over particle spacing, `h/dx`.
    pub h_over_dx: f64,
    /// Body force per unit mass `g` (m/s²), e.g. the axial driving force.
    pub body_force: [f64; 2],
    /// Boundary surfaces.
    pub walls: Vec<WallSpec>,
    /// Inlets and outlets on the domain's open sides (`scene::open`).
    pub open_boundaries: Vec<OpenBoundarySpec>,
    /// How the walls act on the fluid beside them (the same surfaces for
    /// every model).
    pub wall_model: WallModelKind,
    /// Neighbour search strategy.
    pub neighbors: Strategy,
    /// Verlet skin, a fraction of the kernel support: the neighbour list is
    /// built for `support · (1 + skin)` and rebuilt only once some particle
    /// has moved half the skin, so it always holds every pair closer than
    /// the support. 0 rebuilds every step (and turns `adaptive_skin` off).
    /// With `adaptive_skin` this is the first list's skin.
    pub neighbor_skin: f64,
    /// Choose each list's skin from how fast the particles moved apart
    /// since the last build, to make list builds plus pair passes cheapest
    /// (a fast channel flow wants a wider skin than a liquid at rest).
    /// Explicit results do not depend on it; off when `neighbor_skin` is 0.
    pub adaptive_skin: bool,
    /// Every this many steps the particles are reordered by grid cell
    /// (cells of the list radius, row by row) and the neighbour list is
    /// rebuilt for the new order, so that neighbours stay close in memory as
    /// the liquid mixes; 0 never reorders. Runs shorter than this are
    /// unaffected. Reordering changes only the order of the pair sums
    /// (results move at round-off), identically with every neighbour
    /// strategy, skin and thread count.
    pub reorder_every: u32,
    /// When the run ends.
    pub time: TimeSpec,
    /// Time-step rule coefficients.
    pub timestep: TimeStepRule,
    /// What is measured.
    pub probes: ProbeSpec,
    /// What is written.
    pub output: OutputSpec,
    /// Bounds the run is stopped at, with a diagnosis.
    pub watchdog: WatchdogSpec,
    /// The analytic solution the scene is compared with, if any.
    pub reference: Reference,
}

impl Default for Scene {
    /// The paper's tube (see `cases/tube.ron` for the reasoning).
    fn default() -> Self {
        Scene {
            name: "scene".into(),
            description: String::new(),
            domain: DomainSpec::default(),
            fluid: vec![Region::rect([0.0, 0.0], [0.02, 0.01])],
            subtract: Vec::new(),
            initial: Default::default(),
            resolution: Resolution::Particles(1000),
            material: Material::default(),
            viscosity: ViscositySpec::Artificial {
                alpha: 0.1,
                beta: 0.0,
            },
            viscous_scheme: ViscousScheme::Explicit,
            density: DensityMode::Continuity,
            particle_shifting: ShiftingSpec::None,
            density_diffusion: DiffusionSpec::None,
            integrator: Integrator::Verlet,
            kernel: KernelKind::CubicSpline,
            h_over_dx: 1.3,
            body_force: [9.81, 0.0],
            walls: Vec::new(),
            open_boundaries: Vec::new(),
            wall_model: WallModelKind::Penalty,
            neighbors: Strategy::Grid,
            neighbor_skin: 0.05,
            adaptive_skin: true,
            reorder_every: 200,
            time: TimeSpec::default(),
            timestep: TimeStepRule::default(),
            probes: ProbeSpec::default(),
            output: OutputSpec::default(),
            watchdog: WatchdogSpec::default(),
            reference: Reference::None,
        }
    }
}

/// Why a scene was refused.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SceneError {
    /// The file could not be read.
    #[error("{file}: {message}")]
    Io {
        /// File.
        file: String,
        /// Reason.
        message: String,
    },
    /// The text is not a valid scene (RON syntax or type).
    #[error("{file}:{line}:{col}: {message}")]
    Syntax {
        /// File.
        file: String,
        /// 1-based line.
        line: usize,
        /// 1-based column.
        col: usize,
        /// Reason.
        message: String,
    },
    /// A value is out of range or inconsistent.
    #[error("{file}: field `{field}`: {message}")]
    Field {
        /// File.
        file: String,
        /// Field path, e.g. `walls[0].friction`.
        field: String,
        /// Reason.
        message: String,
    },
}

impl Scene {
    /// Whether the scene has plane walls along the domain's lower and
    /// upper edges, each facing the liquid between them (an open or
    /// periodic channel's).
    pub fn plane_walls_along_y_edges(&self) -> bool {
        let d = &self.domain;
        let plane_at = |y: f64, ny: f64| {
            self.walls.iter().any(|w| match w.shape.to_shape() {
                sph_boundary::Shape::HalfPlane(p) => {
                    p.normal.x == 0.0
                        && p.normal.y * ny > 0.0
                        && (p.point.y - y).abs() < 1e-9 * (d.max[1] - d.min[1])
                }
                _ => false,
            })
        };
        plane_at(d.min[1], 1.0) && plane_at(d.max[1], -1.0)
    }

    /// Parses scene text; `file` names it in errors.
    pub fn parse(text: &str, file: &str) -> Result<Scene, SceneError> {
        ron::from_str::<Scene>(text).map_err(|e| SceneError::Syntax {
            file: file.to_string(),
            line: e.span.start.line,
            col: e.span.start.col,
            message: e.code.to_string(),
        })
    }

    /// The scene as RON text (every default filled in).
    pub fn to_ron(&self) -> String {
        ron::ser::to_string_pretty(self, ron::ser::PrettyConfig::default())
            .unwrap_or_else(|e| format!("/* could not serialise the scene: {e} */"))
    }
}
