//! A scene's walls: their shapes, contact laws and motions.

use super::*;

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
    /// each component a constant, ramp, sinusoid or formula of `t`. Always
    /// written out (at rest too), so that `--set walls.1.motion.…` reaches
    /// a wall that the scene file leaves at rest.
    #[serde(default)]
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
