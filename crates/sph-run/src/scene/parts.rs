//! The parts of a scene besides its walls: the domain and its fluid
//! regions, the resolution, the material, the physics options, time,
//! probes, output, the watchdog, the reference and the initial fields.

use super::*;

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
    /// The section (m along x) at which reference `developed_channel`
    /// compares the profile; by default four fifths of the way from the
    /// inlet to the outlet.
    pub station: Option<f64>,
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
    /// Fully developed plane Poiseuille flow in an open channel: an inlet
    /// on `x_min` and an outlet on `x_max`, plane walls along the domain's
    /// y edges. At the section `probes.station` the profile, averaged over
    /// the run's last quarter, is compared with the parabola whose mean is
    /// the inlets' mass flux over the section's density and height
    /// (`summary.developed_channel`).
    DevelopedChannel,
    /// A cylinder at rest in an open channel, Schäfer & Turek's (1996)
    /// confined-cylinder benchmark: an inlet on `x_min`, an outlet on
    /// `x_max`, plane walls along the domain's y edges and one circle wall
    /// with the liquid outside. The cylinder's drag and lift coefficients
    /// over the inflow's mean speed and its diameter, the pressure
    /// difference across it and the recirculation length behind it,
    /// averaged over the run's last quarter (`summary.cylinder_channel`,
    /// `cylinder.svg`), against the benchmark's published solution where
    /// the scene is the benchmark (case 2D-1: its proportions, a parabolic
    /// inflow, `Re = 20`).
    SchaferTurek,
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
            station: None,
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
