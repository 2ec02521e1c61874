//! A scene's open boundaries resolved: each side's place, inward normal,
//! buffer band and compiled inflow, with the checks that refuse a band
//! thinner than the kernel support, an inlet on a periodic axis or inside
//! a wall, and an inlet whose liquid has nowhere to go.

use crate::expr::Expr;
use crate::fields::{Check, FieldError, fail, finite, positive};
use crate::scene::{
    InflowProfile, OpenBoundarySpec, OpenFlow, OutletVelocity, OutletWaves, Scene, Side,
};
use glam::DVec2;
use sph_boundary::Surface;

/// The thickest band a scene may ask for, in spacings.
pub const MAX_LAYERS: u32 = 64;

/// One open boundary, ready for the step.
#[derive(Debug, Clone)]
pub struct Opening {
    /// The side of the domain.
    pub side: Side,
    /// The axis normal to the side.
    pub axis: usize,
    /// The side's coordinate along `axis` (m).
    pub at: f64,
    /// The inward normal's sign along `axis` (+1 or −1).
    pub inward: f64,
    /// The side's extent along the other axis (m): `[lower, upper]`.
    pub span: [f64; 2],
    /// Lattice rows in the band.
    pub layers: u32,
    /// The band's thickness, `layers` spacings (m).
    pub band: f64,
    /// What it imposes.
    pub kind: OpeningKind,
}

/// What an opening imposes.
#[derive(Debug, Clone)]
pub enum OpeningKind {
    /// An inlet: the inflow speed, its ramp, and the band's pressure if
    /// imposed.
    Inlet {
        /// Inflow speed along the side.
        speed: Inflow,
        /// Ramp time (s).
        ramp: f64,
        /// Imposed pressure (Pa), or `None` to extrapolate it.
        pressure: Option<f64>,
    },
    /// An outlet: the reference pressure and how the velocity is set.
    Outlet {
        /// Imposed pressure (Pa).
        pressure: f64,
        /// Extrapolated or held velocity.
        velocity: OutletVelocity,
        /// Under a non-reflecting outlet, the relaxation time of the mean
        /// outflow (s); `None` for a reflecting one.
        absorbing: Option<f64>,
    },
}

/// An inflow speed profile, compiled.
#[derive(Debug, Clone)]
pub enum Inflow {
    /// The same speed everywhere.
    Uniform(f64),
    /// `4 max ŝ (1 − ŝ)` with `ŝ` the fraction of the side's length.
    Parabola(f64),
    /// A formula of `s` and `t` (boxed: a parsed formula is large).
    Expression(Box<Expr>),
}

impl Inflow {
    /// The speed into the domain at coordinate `s` along a side of length
    /// `length`, at time `t`, before the ramp.
    pub fn speed(&self, s: f64, length: f64, t: f64) -> f64 {
        match self {
            Inflow::Uniform(u) => *u,
            Inflow::Parabola(max) => {
                let f = (s / length).clamp(0.0, 1.0);
                4.0 * max * f * (1.0 - f)
            }
            Inflow::Expression(e) => e.eval(&[s, t]),
        }
    }
}

/// The ramp factor `(1 − cos(π t / ramp)) / 2` up to `ramp`, then 1.
pub fn ramp_factor(t: f64, ramp: f64) -> f64 {
    if ramp <= 0.0 || t >= ramp {
        1.0
    } else {
        0.5 * (1.0 - (std::f64::consts::PI * t.max(0.0) / ramp).cos())
    }
}

impl Opening {
    /// The inward unit normal.
    pub fn normal(&self) -> DVec2 {
        let mut n = DVec2::ZERO;
        n[self.axis] = self.inward;
        n
    }

    /// How far `x` lies inside the domain past the side (negative in the
    /// band).
    pub fn depth(&self, x: DVec2) -> f64 {
        self.inward * (x[self.axis] - self.at)
    }

    /// The coordinate along the side from its lower end.
    pub fn along(&self, x: DVec2) -> f64 {
        x[1 - self.axis] - self.span[0]
    }

    /// The side's length.
    pub fn length(&self) -> f64 {
        self.span[1] - self.span[0]
    }

    /// The mirror image of `x` across the side.
    pub fn mirror(&self, x: DVec2) -> DVec2 {
        let mut m = x;
        m[self.axis] = 2.0 * self.at - x[self.axis];
        m
    }

    /// The inlet's velocity at `x` and time `t` (zero for an outlet).
    pub fn inflow(&self, x: DVec2, t: f64) -> DVec2 {
        match &self.kind {
            OpeningKind::Inlet { speed, ramp, .. } => {
                let u = speed.speed(self.along(x), self.length(), t) * ramp_factor(t, *ramp);
                self.normal() * u
            }
            OpeningKind::Outlet { .. } => DVec2::ZERO,
        }
    }

    /// Whether this is an inlet.
    pub fn is_inlet(&self) -> bool {
        matches!(self.kind, OpeningKind::Inlet { .. })
    }
}

/// The scene's openings at lattice spacing `spacing` (per axis) and kernel
/// support `support`, checked; the error names the field.
pub fn resolve(s: &Scene, spacing: [f64; 2], support: f64) -> Result<Vec<Opening>, FieldError> {
    let d = &s.domain;
    let mut out: Vec<Opening> = Vec::new();
    for (k, o) in s.open_boundaries.iter().enumerate() {
        let f = format!("open_boundaries[{k}]");
        let axis = o.side.axis();
        if d.periodic[axis] {
            return Err(FieldError::new(
                format!("{f}.side"),
                format!(
                    "{} lies across the periodic {} axis: an open boundary needs domain.periodic[{axis}] false",
                    o.side.name(),
                    ["x", "y"][axis]
                ),
            ));
        }
        if let Some(j) = out.iter().position(|p| p.side == o.side) {
            return Err(FieldError::new(
                format!("{f}.side"),
                format!("open_boundaries[{j}] already lies on {}", o.side.name()),
            ));
        }
        let dx = spacing[axis];
        let needed = (support / dx - 1e-9).ceil().max(1.0) as u32;
        let layers = if o.layers == 0 { needed } else { o.layers };
        if layers < needed {
            return Err(FieldError::new(
                format!("{f}.layers"),
                format!(
                    "{layers} spacings ({:.3e} m) is thinner than the kernel support {support:.3e} m: the liquid beside the side would miss part of its support; give at least {needed} (or 0 for that)",
                    f64::from(layers) * dx
                ),
            ));
        }
        if layers > MAX_LAYERS {
            return Err(FieldError::new(
                format!("{f}.layers"),
                format!(
                    "{layers} spacings: at most {MAX_LAYERS} (a band needs only a support, {needed})"
                ),
            ));
        }
        let at = if o.side.inward() > 0.0 {
            d.min[axis]
        } else {
            d.max[axis]
        };
        let kind = kind_of(&f, o, d.max[axis] - d.min[axis], s.material.sound_speed)?;
        let opening = Opening {
            side: o.side,
            axis,
            at,
            inward: o.side.inward(),
            span: [d.min[1 - axis], d.max[1 - axis]],
            layers,
            band: f64::from(layers) * dx,
            kind,
        };
        clear_of_walls(&f, &opening, s)?;
        if let OpeningKind::Inlet { speed, .. } = &opening.kind {
            inflow_is_inward(&f, &opening, speed, s.time.end)?;
        }
        out.push(opening);
    }
    if let Some(k) = out.iter().position(Opening::is_inlet)
        && !out.iter().any(|o| !o.is_inlet())
    {
        return Err(FieldError::new(
            format!("open_boundaries[{k}]"),
            "an inlet needs an outlet: the liquid it brings in has nowhere to go, and the domain would fill until the density bound stops the run",
        ));
    }
    Ok(out)
}

/// What opening `o` (`f` its field) imposes; `across` is the domain's
/// extent across its side and `sound_speed` the liquid's `c0`, which set a
/// non-reflecting outlet's default relaxation time.
fn kind_of(
    f: &str,
    o: &OpenBoundarySpec,
    across: f64,
    sound_speed: f64,
) -> Result<OpeningKind, FieldError> {
    Ok(match &o.flow {
        OpenFlow::Inlet {
            velocity,
            ramp,
            pressure,
        } => {
            crate::fields::non_negative(&format!("{f}.flow.ramp"), *ramp)?;
            if let Some(p) = pressure {
                finite(&format!("{f}.flow.pressure"), *p)?;
            }
            let field = format!("{f}.flow.velocity");
            let speed = match velocity {
                InflowProfile::Uniform(u) => {
                    positive(&field, *u)?;
                    Inflow::Uniform(*u)
                }
                InflowProfile::Parabola { max } => {
                    positive(&format!("{field}.max"), *max)?;
                    Inflow::Parabola(*max)
                }
                InflowProfile::Expression { speed, constants } => {
                    crate::expr::check_constants(&format!("{field}.constants"), constants)?;
                    let e = Expr::parse(speed, &["s", "t"], constants)
                        .map_err(|m| FieldError::new(format!("{field}.speed"), m))?;
                    Inflow::Expression(Box::new(e))
                }
            };
            OpeningKind::Inlet {
                speed,
                ramp: *ramp,
                pressure: *pressure,
            }
        }
        OpenFlow::Outlet {
            pressure,
            velocity,
            waves,
            relaxation,
        } => {
            finite(&format!("{f}.flow.pressure"), *pressure)?;
            let absorbing = match (waves, relaxation) {
                (OutletWaves::Reflecting, Some(_)) => {
                    return Err(FieldError::new(
                        format!("{f}.flow.relaxation"),
                        "a relaxation time belongs to a non-reflecting outlet: set waves: non_reflecting, or leave it out",
                    ));
                }
                (OutletWaves::Reflecting, None) => None,
                (OutletWaves::NonReflecting, Some(tau)) => {
                    positive(&format!("{f}.flow.relaxation"), *tau)?;
                    Some(*tau)
                }
                (OutletWaves::NonReflecting, None) => Some(4.0 * across / sound_speed),
            };
            OpeningKind::Outlet {
                pressure: *pressure,
                velocity: *velocity,
                absorbing,
            }
        }
    })
}

/// The band must continue the liquid straight out of the domain: along
/// the side, the points on the fluid side of every wall are the same at
/// the side and through the band, and some are.
fn clear_of_walls(f: &str, o: &Opening, s: &Scene) -> Check {
    let walls: Vec<_> = s.walls.iter().map(|w| w.shape.to_shape()).collect();
    const SAMPLES: usize = 64;
    let point = |k: usize, depth: f64| {
        let mut x = DVec2::ZERO;
        x[1 - o.axis] = o.span[0] + (k as f64 + 0.5) / SAMPLES as f64 * o.length();
        x[o.axis] = o.at - o.inward * depth;
        x
    };
    let blocking = |x: DVec2| walls.iter().position(|w| w.signed_distance(x) < 0.0);
    let mut open = 0;
    for k in 0..SAMPLES {
        let at_side = blocking(point(k, 0.0));
        open += usize::from(at_side.is_none());
        for depth in [0.5 * o.band, o.band] {
            let inside = blocking(point(k, depth));
            if inside.is_some() != at_side.is_some() {
                let j = inside.or(at_side).unwrap_or(0);
                return fail(
                    format!("{f}.side"),
                    format!(
                        "walls[{j}] crosses the band beyond {}: an open boundary's band must continue the liquid straight out of the domain, so the walls beside it must run through the band unchanged",
                        o.side.name()
                    ),
                );
            }
        }
    }
    if open == 0 {
        return fail(
            format!("{f}.side"),
            format!(
                "{} lies wholly inside the walls' solid: no liquid can pass it",
                o.side.name()
            ),
        );
    }
    Ok(())
}

/// An inlet's speed must be finite and not negative along its side over
/// the run (sampled at 65 points and 9 times).
fn inflow_is_inward(f: &str, o: &Opening, speed: &Inflow, end: f64) -> Check {
    for it in 0..=8 {
        let t = end * it as f64 / 8.0;
        for k in 0..=64 {
            let s = o.length() * k as f64 / 64.0;
            let u = speed.speed(s, o.length(), t);
            if !u.is_finite() || u < 0.0 {
                return fail(
                    format!("{f}.flow.velocity"),
                    format!(
                        "the inflow speed is {u} at s = {s:.3e} m, t = {t:.3e} s: an inlet's speed must be finite and point into the domain (not negative)"
                    ),
                );
            }
        }
    }
    Ok(())
}
