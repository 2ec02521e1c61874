//! Scene files: everything a run needs, in the physics's words and SI units.
//!
//! A scene is a RON file (see `cases/tube.ron` for a commented example and
//! `docs/scenes.md` for every field). Every field has a default, so a short
//! scene is enough; [`Scene::load`] parses, applies `--set` overrides and
//! validates, and the error of a bad scene names the file, the line and
//! column (syntax) or the field (values) and what is wrong.

use glam::DVec2;
use serde::{Deserialize, Serialize};
use sph_boundary::{BoxInterior, Circle, HalfPlane, Polygon, Polyline, Shape};
pub use sph_core::implicit::ViscousScheme;
pub use sph_core::integrate::Integrator;
pub use sph_core::walls::WallModelKind;
use sph_core::{Eos, KernelKind, Linear, Tait, TimeStepRule};
use sph_neighbors::Strategy;
use std::collections::BTreeMap;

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

/// The simulation rectangle.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct DomainSpec {
    /// Lower-left corner (m).
    pub min: [f64; 2],
    /// Upper-right corner (m).
    pub max: [f64; 2],
    /// Whether x and y are periodic.
    pub periodic: [bool; 2],
}

/// A region of fluid (or of space cut out of it).
///
/// A rectangle gets its own lattice, `round(width/dx) × round(height/dx)`
/// sites filling it exactly (so its spacing may differ slightly from `dx`
/// along each axis, and a periodic domain filled by one rectangle has no
/// seam). A circle or polygon is sampled by the square lattice of spacing
/// `dx` anchored at the domain's lower-left corner, sites at
/// `min + (i + ½, j + ½) dx`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum Region {
    /// Axis-aligned rectangle (`Region(min: …, max: …)` is the same).
    #[serde(alias = "Region")]
    Rect {
        /// Lower-left corner (m).
        min: [f64; 2],
        /// Upper-right corner (m).
        max: [f64; 2],
    },
    /// Disc.
    Circle {
        /// Centre (m).
        center: [f64; 2],
        /// Radius (m).
        radius: f64,
    },
    /// Simple closed polygon, vertices in either orientation.
    Polygon {
        /// Vertices (m), at least three.
        vertices: Vec<[f64; 2]>,
    },
}

impl Region {
    /// A rectangle.
    pub fn rect(min: [f64; 2], max: [f64; 2]) -> Region {
        Region::Rect { min, max }
    }

    /// The bounding box `(min, max)`.
    pub fn bounds(&self) -> ([f64; 2], [f64; 2]) {
        match self {
            Region::Rect { min, max } => (*min, *max),
            Region::Circle { center, radius } => (
                [center[0] - radius, center[1] - radius],
                [center[0] + radius, center[1] + radius],
            ),
            Region::Polygon { vertices } => {
                let mut lo = [f64::INFINITY; 2];
                let mut hi = [f64::NEG_INFINITY; 2];
                for v in vertices {
                    for a in 0..2 {
                        lo[a] = lo[a].min(v[a]);
                        hi[a] = hi[a].max(v[a]);
                    }
                }
                (lo, hi)
            }
        }
    }

    /// The area (m²).
    pub fn area(&self) -> f64 {
        match self {
            Region::Rect { min, max } => (max[0] - min[0]) * (max[1] - min[1]),
            Region::Circle { radius, .. } => std::f64::consts::PI * radius * radius,
            Region::Polygon { vertices } => {
                let n = vertices.len();
                0.5 * (0..n)
                    .map(|i| {
                        let (a, b) = (vertices[i], vertices[(i + 1) % n]);
                        a[0] * b[1] - b[0] * a[1]
                    })
                    .sum::<f64>()
                    .abs()
            }
        }
    }

    /// Whether `p` lies inside (boundary included).
    pub fn contains(&self, p: [f64; 2]) -> bool {
        match self {
            Region::Rect { min, max } => {
                p[0] >= min[0] && p[0] <= max[0] && p[1] >= min[1] && p[1] <= max[1]
            }
            Region::Circle { center, radius } => {
                let (dx, dy) = (p[0] - center[0], p[1] - center[1]);
                dx * dx + dy * dy <= radius * radius
            }
            Region::Polygon { vertices } => {
                // Even-odd rule on a horizontal ray.
                let n = vertices.len();
                let mut inside = false;
                for i in 0..n {
                    let (a, b) = (vertices[i], vertices[(i + n - 1) % n]);
                    if (a[1] > p[1]) != (b[1] > p[1]) {
                        let x = a[0] + (p[1] - a[1]) * (b[0] - a[0]) / (b[1] - a[1]);
                        if p[0] < x {
                            inside = !inside;
                        }
                    }
                }
                inside
            }
        }
    }
}

/// A scene value refused: the path of its field (as `--set` names it) and
/// what is wrong with it.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("field `{field}`: {message}")]
pub struct FieldError {
    /// The field's path, e.g. `walls[1].motion.velocity`.
    pub field: String,
    /// What is wrong, with the value found.
    pub message: String,
}

impl FieldError {
    /// The error for `field`.
    pub fn new(field: impl Into<String>, message: impl Into<String>) -> Self {
        Self {
            field: field.into(),
            message: message.into(),
        }
    }
}

/// Lattice spacing, given directly or through a particle count.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Resolution {
    /// About this many fluid particles in all (the lattice nearest to it
    /// that keeps each region's aspect ratio; the summary gives the count).
    Particles(usize),
    /// Lattice spacing `dx` (m).
    Spacing(f64),
}

/// The liquid and its equation of state (15)–(16).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Material {
    /// Reference density `ρ0` (kg/m³).
    pub rho0: f64,
    /// Numerical sound speed `c_s` (m/s), about ten times the fastest flow.
    pub sound_speed: f64,
    /// Which equation of state gives the pressure: Tait's (the paper's) or
    /// the linear one.
    pub eos: EosKind,
    /// Tait exponent `γ` (7 for water); the linear equation has none.
    pub gamma: f64,
    /// Background pressure `p_b` (Pa) that keeps the liquid pressed against
    /// its walls (so wall friction has a normal load to act with).
    pub background_pressure: f64,
}

/// The equation of state `p(ρ)`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum EosKind {
    /// Tait's equation (15)–(16): `p = ρ0 c_s²/γ ((ρ/ρ0)^γ − 1) + p_b`.
    #[default]
    Tait,
    /// The linear equation `p = c_s² (ρ − ρ0) + p_b` (Tait's at `γ = 1`).
    Linear,
}

impl Material {
    /// The equation of state this material resolves to.
    pub fn equation_of_state(&self) -> Eos {
        match self.eos {
            EosKind::Tait => Eos::Tait(Tait {
                rho0: self.rho0,
                c0: self.sound_speed,
                gamma: self.gamma,
                background: self.background_pressure,
            }),
            EosKind::Linear => Eos::Linear(Linear {
                rho0: self.rho0,
                c0: self.sound_speed,
                background: self.background_pressure,
            }),
        }
    }
}

/// Viscosity model.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum ViscositySpec {
    /// The paper's: Monaghan's artificial viscosity (14) with fixed `α, β`.
    Artificial {
        /// Linear coefficient.
        alpha: f64,
        /// Quadratic coefficient.
        beta: f64,
    },
    /// Artificial viscosity with `α = C ν/(h c_s)` chosen per resolution so
    /// it represents the kinematic viscosity `ν` (`C` measured on the
    /// lattice: `sph_core::viscosity::artificial_lattice_constant`).
    ArtificialForNu {
        /// Target kinematic viscosity (m²/s).
        nu: f64,
        /// Quadratic coefficient.
        beta: f64,
    },
    /// Laminar viscosity of Morris et al. (1997) with kinematic viscosity `ν`.
    Laminar {
        /// Kinematic viscosity (m²/s).
        nu: f64,
    },
}

/// Particle shifting.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum ShiftingSpec {
    /// Particles move with the flow only.
    #[default]
    None,
    /// Fickian shifting down the concentration gradient (Lind et al. 2012,
    /// Skillen et al. 2013).
    Fickian {
        /// `A` in `D = A h |v| dt` (1–6 in the literature; 2 is usual).
        coefficient: f64,
        /// Largest shift per step, in lattice spacings.
        max_shift: f64,
        /// Whether a shifted particle takes the field's velocity and
        /// density at its new place to first order (Lind et al.'s Taylor
        /// correction, `sph_core::shifting::Concentration::carried`);
        /// default `false`, the particle keeps its own. At `A ≤ 30` it
        /// brings the Taylor–Green field closer (0.90% → 0.77% at 2,500
        /// particles); at `A ≥ 50` the extrapolation adds energy where
        /// particles leave the crowded stagnation points, and the
        /// Taylor–Green run stops.
        #[serde(default)]
        taylor: bool,
    },
    /// A background pressure acting on the particles' positions only (the
    /// transport velocity of Adami, Hu & Adams 2013, as a displacement):
    /// `δr = −(dt²/2) (p_b/m) Σ_j (V_i² + V_j²) ∇W_ij`, at every speed.
    Background {
        /// `p_b` (Pa); Adami et al. take `ρ0 c0²`.
        pressure: f64,
        /// Largest shift per step, in lattice spacings.
        max_shift: f64,
        /// As for [`ShiftingSpec::Fickian`]'s.
        #[serde(default)]
        taylor: bool,
        /// Whether the formulation's momentum correction is added: the
        /// divergence of the extra stress `A = ρ v ⊗ (ṽ − v)`, with
        /// `ṽ − v` the shift over the step
        /// (`sph_core::shifting::stress_correction`); default `false`.
        #[serde(default)]
        stress: bool,
    },
}

impl ShiftingSpec {
    /// The shift's law, its cap in spacings and what it does to the
    /// shifted particles' fields, or `None` when the particles move with
    /// the flow only.
    pub fn law(&self) -> Option<sph_core::shifting::Shifting> {
        use sph_core::shifting::{Law, Shifting};
        match *self {
            ShiftingSpec::None => None,
            ShiftingSpec::Fickian {
                coefficient,
                max_shift,
                taylor,
            } => Some(Shifting {
                law: Law::Fickian { coefficient },
                max_shift,
                taylor,
                stress: false,
            }),
            ShiftingSpec::Background {
                pressure,
                max_shift,
                taylor,
                stress,
            } => Some(Shifting {
                law: Law::Background { pressure },
                max_shift,
                taylor,
                stress,
            }),
        }
    }
}

/// Density diffusion.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum DiffusionSpec {
    /// The continuity equation as it is.
    #[default]
    None,
    /// Molteni & Colagrossi (2009).
    Molteni {
        /// `δ` in the coefficient `δ h c0`.
        delta: f64,
    },
}

/// How density is obtained.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum DensityMode {
    /// Summation (8), recomputed every step.
    Summation,
    /// Continuity equation (10), integrated in time.
    Continuity,
}

/// A boundary surface.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WallSpec {
    /// Geometry.
    pub shape: ShapeSpec,
    /// Normal contact law (25)–(26).
    #[serde(default)]
    pub contact: ContactLaw,
    /// Kinetic friction coefficient `μ_k` (27)–(28).
    #[serde(default)]
    pub friction: f64,
    /// Friction regularisation speed `v_ε` (m/s); default `1e-3 c_s`.
    #[serde(default)]
    pub slip_eps: Option<f64>,
    /// Contact radius (m); default half the lattice spacing, the distance
    /// of the first lattice row from a wall; zero under dummy walls, whose
    /// contact only guards against particles past the surface.
    #[serde(default)]
    pub contact_radius: Option<f64>,
    /// Rigid velocity of the surface (m/s), e.g. a Couette lid.
    #[serde(default)]
    pub velocity: [f64; 2],
    /// The point the wall's torque is taken about (m), moving with the
    /// wall; default a circle's centre, else the origin.
    #[serde(default)]
    pub torque_centre: Option<[f64; 2]>,
    /// Rigid motion in time: a translation and a rotation about a centre,
    /// each component a constant, ramp, sinusoid or formula of `t`.
    #[serde(default, skip_serializing_if = "MotionSpec::is_rest")]
    pub motion: MotionSpec,
}

/// Surface geometry.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum ShapeSpec {
    /// Straight wall through `point`, fluid on the side of `normal`.
    Plane {
        /// A point on the wall.
        point: [f64; 2],
        /// Normal into the fluid.
        normal: [f64; 2],
    },
    /// Circle.
    Circle {
        /// Centre.
        center: [f64; 2],
        /// Radius.
        radius: f64,
        /// Fluid inside (container) or outside (obstacle).
        fluid_inside: bool,
    },
    /// Axis-aligned box with the fluid inside.
    Box {
        /// Lower-left corner.
        min: [f64; 2],
        /// Upper-right corner.
        max: [f64; 2],
    },
    /// Closed polygon.
    Polygon {
        /// Vertices, either orientation.
        vertices: Vec<[f64; 2]>,
        /// Fluid inside or outside.
        fluid_inside: bool,
    },
    /// Open polyline, fluid on the left of the direction of travel.
    Polyline {
        /// Vertices in order.
        vertices: Vec<[f64; 2]>,
    },
}

/// Normal contact law of a wall.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum ContactLaw {
    /// Absolute stiffness `k_s` (N/m) and damping `b_s` (N·s/m).
    Stiffness {
        /// Spring constant.
        k_s: f64,
        /// Damping coefficient.
        b_s: f64,
    },
    /// Natural frequency `ω` (rad/s) and damping ratio `ζ` per particle mass.
    Frequency {
        /// Natural frequency.
        omega: f64,
        /// Damping ratio.
        zeta: f64,
    },
    /// Frequency tied to the resolution: `ω = ratio · c_s / h`, damping
    /// ratio `ζ`. With `ratio ≤ 1.25` the contact never binds the time step
    /// before the acoustic limit does, at any particle count.
    Acoustic {
        /// `ω h / c_s`.
        ratio: f64,
        /// Damping ratio.
        zeta: f64,
    },
}

impl Default for ContactLaw {
    fn default() -> Self {
        ContactLaw::Acoustic {
            ratio: 1.0,
            zeta: 0.2,
        }
    }
}

/// When a run ends.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct TimeSpec {
    /// End time (s); with `until_settled`, the longest the run may go.
    pub end: f64,
    /// Stop as soon as the centre velocity has settled.
    pub until_settled: bool,
    /// Settling band, a fraction of the final value (0.02: 2%).
    pub settle_band: f64,
    /// Stop after this many steps whatever the time (benchmarks).
    pub max_steps: Option<u64>,
}

/// What is measured during and after the run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ProbeSpec {
    /// Number of bins across the channel; default one per lattice row.
    pub bins: Option<usize>,
    /// Fraction of the channel length, centred, over which profiles average.
    pub slab: f64,
    /// Fraction of the width, about the centreline, over which the centre
    /// velocity averages.
    pub centre_band: f64,
    /// Simulated time between time-series samples; default `end / 400`.
    pub sample_interval: Option<f64>,
    /// Simulated times (s, ascending, before `time.end`) at which the
    /// profile is also compared with the reference's transient; the step is
    /// cut to land on each. Empty by default.
    pub error_times: Vec<f64>,
    /// Speed `U` (m/s) the drag and lift coefficients of the walls are
    /// normalised by, `C = F / (½ ρ0 U² L)`; with `reference_length`.
    pub reference_speed: Option<f64>,
    /// Length `L` (m) of the force coefficients (a cylinder's diameter).
    pub reference_length: Option<f64>,
}

/// The run watchdog: after every step, the run stops with a diagnosis at
/// the first of these bounds broken (and at any non-finite value).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct WatchdogSpec {
    /// Largest `|ρ/ρ0 − 1|` allowed (a weakly compressible model has broken
    /// down well before 10%).
    pub max_density_deviation: f64,
    /// Deepest penetration past a wall's contact surface, in lattice
    /// spacings (beyond half a spacing the particle is leaking).
    pub max_penetration: f64,
    /// Largest `|v| / c_s` (runaway kinetic energy: at Mach 1 the weakly
    /// compressible model no longer holds).
    pub max_mach: f64,
}

impl Default for WatchdogSpec {
    fn default() -> Self {
        Self {
            max_density_deviation: 0.1,
            max_penetration: 0.5,
            max_mach: 1.0,
        }
    }
}

/// What a run writes.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct OutputSpec {
    /// Write `particles.csv` with the final state.
    pub particles: bool,
    /// Write `profile.svg` and `settling.svg`.
    pub plots: bool,
    /// Simulated time between VTK frames (`vtk/*.vtu` plus `particles.pvd`);
    /// none by default.
    pub vtk_interval: Option<f64>,
}

/// An analytic solution to compare with.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum Reference {
    /// None.
    #[default]
    None,
    /// Plane Poiseuille flow between the domain's y walls, driven by the
    /// body force's x component, with the scene's (effective) viscosity.
    Poiseuille,
    /// Plane Couette flow between the domain's y walls, the upper one moving
    /// at the fastest wall velocity of the scene.
    Couette,
    /// Hydrostatic pressure `ρ0 g (H − y) + p_b` below the free surface at
    /// the top of the fluid regions, with `g = −body_force.y`. The liquid
    /// starts at the hydrostatic density.
    Hydrostatic,
    /// The decaying Taylor–Green vortex of `initial.velocity:
    /// taylor_green(…)` in a doubly periodic domain without walls: the
    /// velocity field at the end, and the decay rate of the kinetic energy
    /// against `16π²ν/L²`.
    TaylorGreen,
    /// Steady circular Couette flow between two concentric circle walls,
    /// the liquid between them, each turning about the common centre at
    /// its wall's (final) angular velocity: `u_θ = A r + B/r`; the profile
    /// is binned over the radius.
    TaylorCouette,
    /// Stokes' second problem: the channel's lower plane wall sliding
    /// along itself at `sine(amplitude, frequency, phase)` (`walls[k].motion`),
    /// the upper one at rest, no body force; the periodic state across the
    /// channel (start from it with an `initial` formula).
    StokesPlate,
    /// Steady Stokes flow through a square array of cylinders: one circle
    /// wall at rest with the liquid outside, in a doubly periodic square
    /// cell, driven by a body force along x. The superficial velocity (the
    /// liquid's momentum over `ρ0 L²`, the run's centre velocity) gives the
    /// drag coefficient `K = g L² / (ν U)`, compared with Sangani & Acrivos
    /// (1982) at the cell's solid fraction (at most 0.3); the summary's
    /// `array_drag`.
    CylinderArray,
    /// The lid-driven cavity at Re = 100 or 1000: a square, closed domain,
    /// its top plane wall (normal −y at the domain's top) sliding along x
    /// at a constant speed `U` with `U L / ν = 100` or `1000` (to 1%),
    /// every other wall at rest,
    /// no body force. The centreline velocities averaged over the last
    /// quarter of the run are compared with Ghia, Ghia & Shin (1982) at
    /// their tabulated points (the summary's `cavity`, `cavity.csv`,
    /// `cavity.svg`).
    LidDrivenCavity,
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

impl Default for DomainSpec {
    fn default() -> Self {
        Self {
            min: [0.0, 0.0],
            max: [0.02, 0.01],
            periodic: [true, false],
        }
    }
}

impl Default for Material {
    fn default() -> Self {
        Self {
            rho0: 1000.0,
            sound_speed: 20.0,
            eos: EosKind::Tait,
            gamma: 7.0,
            background_pressure: 0.0,
        }
    }
}

impl Default for TimeSpec {
    fn default() -> Self {
        Self {
            end: 1.0,
            until_settled: false,
            settle_band: 0.02,
            max_steps: None,
        }
    }
}

impl Default for ProbeSpec {
    fn default() -> Self {
        Self {
            bins: None,
            slab: 1.0,
            centre_band: 0.1,
            sample_interval: None,
            error_times: Vec::new(),
            reference_speed: None,
            reference_length: None,
        }
    }
}

impl Default for OutputSpec {
    fn default() -> Self {
        Self {
            particles: true,
            plots: true,
            vtk_interval: None,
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

impl ShapeSpec {
    /// The analytic surface this shape describes (validated scenes only:
    /// a polygon or polyline the validation refused panics here).
    pub fn to_shape(&self) -> Shape {
        let dvec = |p: [f64; 2]| DVec2::new(p[0], p[1]);
        match self {
            ShapeSpec::Plane { point, normal } => {
                Shape::HalfPlane(HalfPlane::new(dvec(*point), dvec(*normal)))
            }
            ShapeSpec::Circle {
                center,
                radius,
                fluid_inside,
            } => Shape::Circle(Circle {
                center: dvec(*center),
                radius: *radius,
                fluid_inside: *fluid_inside,
            }),
            ShapeSpec::Box { min, max } => Shape::Box(BoxInterior {
                min: dvec(*min),
                max: dvec(*max),
            }),
            ShapeSpec::Polygon {
                vertices,
                fluid_inside,
            } => Shape::Polygon(
                Polygon::new(vertices.iter().map(|v| dvec(*v)).collect(), *fluid_inside)
                    .expect("validated polygon"),
            ),
            ShapeSpec::Polyline { vertices } => Shape::Polyline(
                Polyline::new(vertices.iter().map(|v| dvec(*v)).collect())
                    .expect("validated polyline"),
            ),
        }
    }
}

/// One component of a wall's motion as a function of time.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum Signal {
    /// A constant value.
    Constant(f64),
    /// From 0 at `t = 0` linearly to `to` at `t = time`, held after.
    Ramp {
        /// The final value.
        to: f64,
        /// The ramp's duration (s).
        time: f64,
    },
    /// `mean + amplitude · sin(2π frequency t + phase)`.
    Sine {
        /// Amplitude.
        amplitude: f64,
        /// Frequency (Hz).
        frequency: f64,
        /// Phase (rad).
        #[serde(default)]
        phase: f64,
        /// Mean value.
        #[serde(default)]
        mean: f64,
    },
    /// A formula of the time `t` and the motion's constants.
    Expression(String),
}

impl Default for Signal {
    fn default() -> Self {
        Signal::Constant(0.0)
    }
}

/// A wall's motion as a scene gives it (`walls[k].motion`).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct MotionSpec {
    /// Named constants the expressions may use.
    pub constants: BTreeMap<String, f64>,
    /// The translation velocity's components (m/s).
    pub velocity: [Signal; 2],
    /// The angular velocity (rad/s, counter-clockwise).
    pub angular_velocity: Signal,
    /// The centre of rotation where the wall starts (m); default a
    /// circle's centre, else the wall's torque centre, else the origin.
    pub centre: Option<[f64; 2]>,
}

impl MotionSpec {
    /// Whether the spec moves nothing.
    pub fn is_rest(&self) -> bool {
        self.velocity.iter().all(|s| *s == Signal::Constant(0.0))
            && self.angular_velocity == Signal::Constant(0.0)
    }
}

/// The initial fields of a scene.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(default, deny_unknown_fields)]
pub struct InitialSpec {
    /// Named constants the formulas may use, e.g. `{"U": 1e-3, "L": 1e-3}`.
    pub constants: BTreeMap<String, f64>,
    /// The initial velocity.
    pub velocity: VelocityField,
    /// The initial pressure `p(x, y)` (Pa) as a formula; none: the liquid
    /// starts at `ρ0` (or at the hydrostatic density under the hydrostatic
    /// reference). Needs `density: continuity` (a summation density follows
    /// from the positions alone).
    pub pressure: Option<String>,
}

/// An initial velocity field.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum VelocityField {
    /// At rest.
    #[default]
    Rest,
    /// The same velocity everywhere (m/s).
    Uniform([f64; 2]),
    /// The Taylor–Green vortex of a doubly periodic square of side `length`:
    /// `u = U sin(2πx/L) cos(2πy/L)`, `v = −U cos(2πx/L) sin(2πy/L)`, with
    /// `x, y` measured from the domain's lower-left corner. Its pressure is
    /// `p = ρ0 U²/4 (cos(4πx/L) + cos(4πy/L))` (give it as `pressure` to
    /// start from the exact state).
    TaylorGreen {
        /// Peak speed `U` (m/s).
        speed: f64,
        /// Period `L` (m).
        length: f64,
    },
    /// The steady profile of the scene's channel reference (`poiseuille` or
    /// `couette`), along x.
    Poiseuille,
    /// Formulas `u(x, y)`, `v(x, y)` (m/s).
    Expression {
        /// x component.
        u: String,
        /// y component.
        v: String,
    },
}
