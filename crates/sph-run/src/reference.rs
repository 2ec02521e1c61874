//! The analytic solution a scene names, resolved from the scene's own walls.
//!
//! A flow reference (`poiseuille`, `couette`) is the plane channel flow
//! between the scene's two plane walls across `y`, wherever they are, with
//! each wall's own sliding velocity and the body force along the channel; a
//! hydrostatic reference takes its depth from the floor under the liquid
//! to the free surface. [`Analytic::of`] refuses, naming the field, a
//! reference that does not fit its scene.

use crate::scene::FieldError;
use crate::scene::{Reference, Scene, ShapeSpec};
use sph_core::analytic::{
    ChannelFlow, CylinderArray, GhiaRe, Hydrostatic, LidCavity, MAX_STEADY_RE, StokesPlate,
    TaylorCouette, TaylorGreen,
};

/// A resolved analytic reference.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Analytic {
    /// Plane channel (Couette–Poiseuille) flow between the channel's walls,
    /// the lower one at `y0`.
    Channel(ChannelFlow, f64),
    /// Hydrostatic pressure below the initial free surface.
    Hydrostatic(Hydrostatic),
    /// The Taylor–Green vortex, `x, y` measured from the domain's corner
    /// (the second field).
    TaylorGreen(TaylorGreen, [f64; 2]),
    /// Circular Couette flow about the centre (the second field).
    TaylorCouette(TaylorCouette, [f64; 2]),
    /// Stokes' second problem above the oscillating lower wall at `y0`.
    StokesPlate(StokesPlate, f64),
    /// Stokes flow through a square array of cylinders (one per periodic
    /// cell).
    CylinderArray(CylinderArray),
    /// The lid-driven cavity at a steady Reynolds number.
    LidCavity(LidCavity),
}

/// The cavity of a lid-driven scene: a square closed domain whose top
/// plane wall slides along x at a constant speed, every other wall at
/// rest, at a Reynolds number up to [`MAX_STEADY_RE`] (where the steady
/// flow the reference describes exists).
fn lid_cavity(scene: &Scene, nu: f64) -> Result<LidCavity, FieldError> {
    let d = &scene.domain;
    if d.periodic != [false, false] {
        return refuse(
            "domain.periodic",
            "`lid_driven_cavity` needs a closed domain (periodic along neither axis)",
        );
    }
    let (lx, ly) = (d.max[0] - d.min[0], d.max[1] - d.min[1]);
    if (lx - ly).abs() > 1e-9 * lx.max(ly) {
        return refuse(
            "domain",
            format!("`lid_driven_cavity` compares with the square cavity: got {lx} × {ly}"),
        );
    }
    if scene.body_force != [0.0, 0.0] {
        return refuse(
            "body_force",
            "`lid_driven_cavity` is driven by its lid alone",
        );
    }
    let mut lid = None;
    for (k, w) in scene.walls.iter().enumerate() {
        if !w.motion.is_rest() {
            return refuse(
                &format!("walls[{k}].motion"),
                "`lid_driven_cavity` needs the lid's constant `velocity` and every other wall at rest",
            );
        }
        if w.velocity == [0.0, 0.0] {
            continue;
        }
        let on_top = matches!(w.shape, ShapeSpec::Plane { point, normal }
            if normal[0] == 0.0 && normal[1] < 0.0 && (point[1] - d.max[1]).abs() <= 1e-9 * ly);
        if !on_top || w.velocity[1] != 0.0 || lid.is_some() {
            return refuse(
                &format!("walls[{k}].velocity"),
                "`lid_driven_cavity` needs one moving wall, the top plane (normal −y at the domain's top), sliding along x",
            );
        }
        lid = Some(w.velocity[0]);
    }
    let Some(speed) = lid else {
        return refuse(
            "walls",
            "`lid_driven_cavity` needs a top plane wall sliding along x",
        );
    };
    let Some(scene_nu) = scene.viscosity.fixed_nu() else {
        return refuse(
            "viscosity",
            "`lid_driven_cavity` needs the Reynolds number fixed by the scene: `laminar(nu)` or `artificial_for_nu(nu, beta)`",
        );
    };
    let re = speed.abs() * lx / scene_nu;
    if re > MAX_STEADY_RE {
        return refuse(
            "viscosity",
            format!(
                "`lid_driven_cavity` compares with the steady flow, given up to Re = U L / ν = {MAX_STEADY_RE} (the square cavity's flow turns unsteady near Re = 8,000), got {re:.6}"
            ),
        );
    }
    Ok(LidCavity {
        origin: d.min,
        side: lx,
        speed,
        nu,
        ghia: GhiaRe::of(re),
    })
}

/// The cell of a cylinder-array scene: a doubly periodic square domain, one
/// circle wall at rest inside it with the liquid outside, a body force
/// along x.
fn array_cell(scene: &Scene, nu: f64) -> Result<CylinderArray, FieldError> {
    let d = &scene.domain;
    if d.periodic != [true, true] {
        return refuse(
            "domain.periodic",
            "`cylinder_array` needs a domain periodic along x and y (one cell of the array)",
        );
    }
    let (lx, ly) = (d.max[0] - d.min[0], d.max[1] - d.min[1]);
    if (lx - ly).abs() > 1e-9 * lx.max(ly) {
        return refuse(
            "domain",
            format!(
                "`cylinder_array` compares with the square array: the cell must be square, got {lx} × {ly}"
            ),
        );
    }
    let [wall] = scene.walls.as_slice() else {
        return refuse(
            "walls",
            format!(
                "`cylinder_array` needs exactly one wall (the cylinder), got {}",
                scene.walls.len()
            ),
        );
    };
    let ShapeSpec::Circle {
        center,
        radius,
        fluid_inside: false,
    } = wall.shape
    else {
        return refuse(
            "walls[0].shape",
            "`cylinder_array` needs a circle with the liquid outside (`fluid_inside: false`)",
        );
    };
    for (axis, &x) in center.iter().enumerate() {
        if x - radius <= d.min[axis] || x + radius >= d.max[axis] {
            return refuse(
                "walls[0].shape",
                "`cylinder_array` needs the circle inside the cell, clear of its edges",
            );
        }
    }
    if !wall.motion.is_rest() || wall.velocity != [0.0, 0.0] {
        return refuse(
            "walls[0].motion",
            "`cylinder_array` needs the cylinder at rest",
        );
    }
    let g = scene.body_force;
    if g[0] == 0.0 || g[1] != 0.0 {
        return refuse(
            "body_force",
            "`cylinder_array` is driven by a body force along x only",
        );
    }
    let a = CylinderArray {
        cell: lx,
        radius,
        force: g[0],
        nu,
    };
    if a.drag_coefficient().is_none() {
        return refuse(
            "walls[0].shape.radius",
            format!(
                "`cylinder_array`: the solid fraction π a²/L² = {:.4} is beyond the reference's range (0, {}]",
                a.solid_fraction(),
                sph_core::analytic::SQUARE_ARRAY_MAX_FRACTION
            ),
        );
    }
    Ok(a)
}

/// The oscillating plate of a Stokes-plate scene: the channel's lower wall
/// sliding along x at a sinusoid about zero, the upper one at rest.
fn oscillating(scene: &Scene, nu: f64) -> Result<(StokesPlate, f64), FieldError> {
    use crate::motion::Signal;
    if !scene.domain.periodic[0] || scene.domain.periodic[1] {
        return refuse(
            "reference",
            "`stokes_plate` needs a channel periodic along x and not along y",
        );
    }
    let ch = Channel::of(scene).map_err(|e| {
        FieldError::new(e.field, format!("reference `stokes_plate`: {}", e.message))
    })?;
    if scene.body_force != [0.0, 0.0] {
        return refuse("body_force", "`stokes_plate` is driven by its wall alone");
    }
    let (lo, hi) = (&scene.walls[ch.lower], &scene.walls[ch.upper]);
    let field = format!("walls[{}].motion", ch.lower);
    let Signal::Sine {
        amplitude,
        frequency,
        phase,
        mean,
    } = lo.motion.velocity[0]
    else {
        return refuse(
            &format!("{field}.velocity[0]"),
            "`stokes_plate` needs the lower wall to slide at `sine(amplitude, frequency, phase)`",
        );
    };
    if mean != 0.0 || frequency <= 0.0 || amplitude == 0.0 {
        return refuse(
            &format!("{field}.velocity[0]"),
            "`stokes_plate` needs a sinusoid about zero with a positive frequency and an amplitude",
        );
    }
    if lo.motion.velocity[1] != Signal::Constant(0.0)
        || lo.motion.angular_velocity != Signal::Constant(0.0)
        || lo.velocity != [0.0, 0.0]
    {
        return refuse(
            &field,
            "`stokes_plate` needs the lower wall to slide along x only",
        );
    }
    if !hi.motion.is_rest() || hi.velocity != [0.0, 0.0] {
        return refuse(
            &format!("walls[{}].motion", ch.upper),
            "`stokes_plate` needs the upper wall at rest",
        );
    }
    Ok((
        StokesPlate {
            amplitude,
            omega: std::f64::consts::TAU * frequency,
            phase,
            depth: ch.width(),
            nu,
        },
        ch.y0,
    ))
}

/// The annulus of a Taylor–Couette scene: two concentric circle walls, the
/// liquid outside the inner one and inside the outer one, each turning
/// about the common centre (and not translating).
fn annulus(scene: &Scene, nu: f64) -> Result<(TaylorCouette, [f64; 2]), FieldError> {
    let mut inner = None;
    let mut outer = None;
    for (k, w) in scene.walls.iter().enumerate() {
        let ShapeSpec::Circle {
            center,
            radius,
            fluid_inside,
        } = w.shape
        else {
            return refuse(
                &format!("walls[{k}].shape"),
                "`taylor_couette` needs exactly two circle walls and no others",
            );
        };
        let field = format!("walls[{k}].motion");
        let centre = glam::DVec2::from(center);
        let m = crate::motion::Motion::of(&w.motion, w.velocity, centre, &field)?;
        if m.centre != centre {
            return refuse(
                &format!("{field}.centre"),
                "`taylor_couette` needs each circle to turn about its own centre",
            );
        }
        let translates = w.velocity != [0.0, 0.0]
            || w.motion
                .velocity
                .iter()
                .any(|s| *s != crate::motion::Signal::Constant(0.0));
        if translates {
            return refuse(
                &format!("{field}.velocity"),
                "`taylor_couette` needs circles that turn in place, without translating",
            );
        }
        let Some(omega) = m.final_angular_velocity() else {
            return refuse(
                &format!("{field}.angular_velocity"),
                "`taylor_couette` is steady: the angular velocity must be a constant or a ramp",
            );
        };
        let slot = if fluid_inside { &mut outer } else { &mut inner };
        if slot.is_some() {
            return refuse(
                &format!("walls[{k}].shape"),
                "`taylor_couette` needs one circle with the liquid outside (the inner) and one with it inside (the outer)",
            );
        }
        *slot = Some((center, radius, omega));
    }
    let (Some(i), Some(o)) = (inner, outer) else {
        return refuse(
            "walls",
            "`taylor_couette` needs one circle with the liquid outside (the inner) and one with it inside (the outer)",
        );
    };
    let d = ((i.0[0] - o.0[0]).powi(2) + (i.0[1] - o.0[1]).powi(2)).sqrt();
    if d > 1e-9 * o.1 {
        return refuse(
            "walls",
            "the two circles of `taylor_couette` must share their centre",
        );
    }
    if i.1 >= o.1 {
        return refuse(
            "walls",
            format!(
                "the inner circle (radius {}) must be smaller than the outer one (radius {})",
                i.1, o.1
            ),
        );
    }
    if i.2 == o.2 {
        return refuse(
            "walls",
            "`taylor_couette` needs the circles to turn at different angular velocities",
        );
    }
    if scene.body_force != [0.0, 0.0] {
        return refuse(
            "body_force",
            "`taylor_couette` is driven by its walls alone",
        );
    }
    Ok((
        TaylorCouette {
            inner: i.1,
            outer: o.1,
            omega_inner: i.2,
            omega_outer: o.2,
            nu,
        },
        o.0,
    ))
}

/// The channel of a scene: two plane walls across `y` (normals `±y`), the
/// lower one facing up, with the liquid between them.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Channel {
    /// Index of the lower wall in `scene.walls`.
    pub lower: usize,
    /// Index of the upper wall.
    pub upper: usize,
    /// Height of the lower wall (m).
    pub y0: f64,
    /// Height of the upper wall (m).
    pub y1: f64,
}

impl Channel {
    /// `y1 − y0`.
    pub fn width(&self) -> f64 {
        self.y1 - self.y0
    }

    /// The channel of `scene`, or why it has none: every wall must be a
    /// plane across `y`, exactly one facing up below exactly one facing
    /// down. The error names the field at fault.
    pub fn of(scene: &Scene) -> Result<Channel, FieldError> {
        let (mut lower, mut upper) = (Vec::new(), Vec::new());
        for (k, w) in scene.walls.iter().enumerate() {
            let field = format!("walls[{k}].shape");
            match &w.shape {
                ShapeSpec::Plane { point, normal } if normal[0].abs() <= 1e-9 * normal[1].abs() => {
                    if normal[1] > 0.0 {
                        lower.push((k, point[1]));
                    } else {
                        upper.push((k, point[1]));
                    }
                }
                ShapeSpec::Plane { .. } => {
                    return Err(FieldError::new(
                        field,
                        "is a plane not parallel to x: a channel's walls run along x (normals ±y)",
                    ));
                }
                _ => {
                    return Err(FieldError::new(
                        field,
                        "is not a plane: a plane channel has only its two plane walls",
                    ));
                }
            }
        }
        let count = |v: &[(usize, f64)], which: &str| -> Result<(usize, f64), FieldError> {
            match v {
                [one] => Ok(*one),
                _ => Err(FieldError::new(
                    "walls",
                    format!(
                        "a plane channel needs exactly one {which} wall, found {}",
                        v.len()
                    ),
                )),
            }
        };
        let (lo, y0) = count(&lower, "lower (normal +y)")?;
        let (hi, y1) = count(&upper, "upper (normal −y)")?;
        if y1 <= y0 {
            return Err(FieldError::new(
                format!("walls[{hi}].shape"),
                format!("the upper wall (y = {y1}) must lie above the lower one (y = {y0})"),
            ));
        }
        Ok(Channel {
            lower: lo,
            upper: hi,
            y0,
            y1,
        })
    }
}

/// The extent across the flow that profiles bin over: the channel's walls
/// where the scene is a plane channel, the domain's `y` extent otherwise.
pub fn across(scene: &Scene) -> (f64, f64) {
    match Channel::of(scene) {
        Ok(c) => (c.y0, c.y1),
        Err(_) => (scene.domain.min[1], scene.domain.max[1]),
    }
}

/// Reference `developed_channel` needs an inlet on `x_min`, an outlet on
/// `x_max`, plane walls along the domain's y edges and a section inside
/// the domain.
fn developed_channel(scene: &Scene) -> Result<(), FieldError> {
    use crate::scene::{OpenFlow, Side};
    let has = |side: Side, inlet: bool| {
        (scene.open_boundaries.iter())
            .any(|o| o.side == side && matches!(o.flow, OpenFlow::Inlet { .. }) == inlet)
    };
    if !(has(Side::XMin, true) && has(Side::XMax, false)) {
        return refuse(
            "reference",
            "developed_channel needs an inlet on x_min and an outlet on x_max (open_boundaries)",
        );
    }
    let d = &scene.domain;
    if !scene.plane_walls_along_y_edges() {
        return refuse(
            "reference",
            "developed_channel needs plane walls along the domain's lower and upper edges, the liquid between them",
        );
    }
    if let Some(x) = scene.probes.station
        && !(x > d.min[0] && x < d.max[0])
    {
        return refuse(
            "probes.station",
            format!(
                "{x} m lies outside the channel [{}, {}] m",
                d.min[0], d.max[0]
            ),
        );
    }
    Ok(())
}

fn refuse<T>(field: &str, message: impl Into<String>) -> Result<T, FieldError> {
    Err(FieldError::new(field, message))
}

impl Analytic {
    /// The reference of `scene` with the run's (effective) viscosity `nu`,
    /// or why the scene's reference does not fit it (the field and the
    /// reason).
    pub fn of(scene: &Scene, nu: f64) -> Result<Option<Analytic>, FieldError> {
        match scene.reference {
            Reference::None => Ok(None),
            r @ (Reference::Poiseuille | Reference::Couette) => channel_flow(scene, nu, r),
            Reference::TaylorGreen => taylor_green(scene, nu),
            Reference::TaylorCouette => {
                let (tc, c) = annulus(scene, nu)?;
                Ok(Some(Analytic::TaylorCouette(tc, c)))
            }
            Reference::StokesPlate => {
                let (sp, y0) = oscillating(scene, nu)?;
                Ok(Some(Analytic::StokesPlate(sp, y0)))
            }
            Reference::CylinderArray => Ok(Some(Analytic::CylinderArray(array_cell(scene, nu)?))),
            Reference::LidDrivenCavity => Ok(Some(Analytic::LidCavity(lid_cavity(scene, nu)?))),
            Reference::Hydrostatic => hydrostatic(scene),
            Reference::DevelopedChannel => developed_channel(scene).map(|()| None),
            Reference::SchaferTurek => {
                crate::cylinder_channel::CylinderChannel::of(scene).map(|_| None)
            }
        }
    }

    /// [`Analytic::of`] for a scene that passed validation (which refuses a
    /// reference that does not fit).
    pub fn resolved(scene: &Scene, nu: f64) -> Option<Analytic> {
        Analytic::of(scene, nu).ok().flatten()
    }

    /// Axial velocity at height `y` and time `t`, for flow references.
    pub fn velocity(&self, y: f64, t: f64) -> Option<f64> {
        match self {
            Analytic::Channel(c, y0) => Some(c.transient(y - y0, t)),
            Analytic::StokesPlate(s, y0) => Some(s.velocity(y - y0, t)),
            _ => None,
        }
    }

    /// The profile's velocity at the bin coordinate `s` and time `t`: the
    /// axial velocity at height `s` across a channel, the (steady)
    /// azimuthal velocity at radius `s` of circular Couette flow.
    pub fn profile_velocity(&self, s: f64, t: f64) -> Option<f64> {
        match self {
            Analytic::Channel(c, y0) => Some(c.transient(s - y0, t)),
            Analytic::TaylorCouette(tc, _) => Some(tc.speed(s)),
            Analytic::StokesPlate(p, y0) => Some(p.velocity(s - y0, t)),
            _ => None,
        }
    }

    /// Whether the reference has a profile over one coordinate (across a
    /// channel, or over the radius of an annulus).
    pub fn has_profile(&self) -> bool {
        matches!(
            self,
            Analytic::Channel(..) | Analytic::TaylorCouette(..) | Analytic::StokesPlate(..)
        )
    }

    /// The velocity vector at `p` and time `t`, for flow references.
    pub fn velocity_at(&self, p: [f64; 2], t: f64) -> Option<[f64; 2]> {
        match self {
            Analytic::Channel(c, y0) => Some([c.transient(p[1] - y0, t), 0.0]),
            Analytic::TaylorGreen(v, o) => Some(v.velocity(p[0] - o[0], p[1] - o[1], t)),
            Analytic::TaylorCouette(v, o) => Some(v.velocity(p[0] - o[0], p[1] - o[1])),
            Analytic::StokesPlate(s, y0) => Some([s.velocity(p[1] - y0, t), 0.0]),
            Analytic::Hydrostatic(_) | Analytic::CylinderArray(_) | Analytic::LidCavity(_) => None,
        }
    }

    /// Whether the reference fixes a field at the particles (a velocity or
    /// a pressure) that `reference_errors` compares; the cylinder array's
    /// is a drag coefficient, the cavity's its centrelines' tabulated
    /// points.
    pub fn has_field(&self) -> bool {
        !matches!(self, Analytic::CylinderArray(_) | Analytic::LidCavity(_))
    }

    /// Whether this is a flow (velocity) reference.
    pub fn is_flow(&self) -> bool {
        !matches!(self, Analytic::Hydrostatic(..))
    }

    /// Whether this is a plane channel flow (with a profile across `y`).
    pub fn is_channel(&self) -> bool {
        matches!(self, Analytic::Channel(..))
    }

    /// Centre velocity at time `t`, for flow references.
    pub fn centre_velocity(&self, t: f64) -> Option<f64> {
        match self {
            Analytic::Channel(c, _) => Some(c.transient(0.5 * c.width, t)),
            Analytic::TaylorCouette(tc, _) => Some(tc.speed(0.5 * (tc.inner + tc.outer))),
            Analytic::CylinderArray(a) => Some(a.superficial_velocity()),
            _ => None,
        }
    }

    /// Pressure at height `y`, for the hydrostatic reference.
    pub fn pressure(&self, y: f64) -> Option<f64> {
        match self {
            Analytic::Hydrostatic(h) => Some(h.pressure(y)),
            _ => None,
        }
    }

    /// The steady scale errors are normalised by: the largest steady speed
    /// across the channel (the Poiseuille peak, the faster wall's speed), or
    /// the pressure the liquid's weight adds at the floor, `ρ0 g H`.
    pub fn scale(&self) -> f64 {
        match self {
            Analytic::Channel(c, _) => c.steady_scale(),
            Analytic::Hydrostatic(h) => h.floor_pressure(),
            Analytic::TaylorGreen(v, _) => v.speed,
            Analytic::TaylorCouette(v, _) => v.scale(),
            Analytic::StokesPlate(s, _) => s.amplitude.abs(),
            Analytic::CylinderArray(a) => a.superficial_velocity().abs(),
            Analytic::LidCavity(c) => c.speed.abs(),
        }
    }

    /// The scale at time `t`: the largest `|u(y, t)|` across the channel
    /// (the centreline velocity `U(t)` of Poiseuille flow); the steady scale
    /// for the hydrostatic reference.
    pub fn scale_at(&self, t: f64) -> f64 {
        match self {
            Analytic::Channel(c, _) => c.scale_at(t),
            Analytic::Hydrostatic(h) => h.floor_pressure(),
            Analytic::TaylorGreen(v, _) => v.speed_at(t),
            Analytic::TaylorCouette(v, _) => v.scale(),
            Analytic::StokesPlate(s, _) => s.amplitude.abs(),
            Analytic::CylinderArray(a) => a.superficial_velocity().abs(),
            Analytic::LidCavity(c) => c.speed.abs(),
        }
    }

    /// Analytic settling time of the centre velocity.
    pub fn settling_time(&self, band: f64) -> Option<f64> {
        match self {
            Analytic::Channel(c, _) => Some(c.settling_time(band)),
            _ => None,
        }
    }

    /// Reynolds number `U L / ν` of a flow reference.
    pub fn reynolds(&self) -> Option<f64> {
        match self {
            Analytic::Channel(c, _) => Some(c.reynolds()),
            Analytic::TaylorGreen(v, _) => Some(v.reynolds()),
            Analytic::TaylorCouette(v, _) => Some(v.reynolds()),
            Analytic::StokesPlate(s, _) => Some(s.reynolds()),
            Analytic::CylinderArray(a) => Some(a.reynolds()),
            Analytic::LidCavity(c) => Some(c.reynolds()),
            Analytic::Hydrostatic(_) => None,
        }
    }
}

/// A plane channel's reference (`poiseuille` or `couette`, `r`): the
/// channel between two plane walls across y, driven along x.
fn channel_flow(scene: &Scene, nu: f64, r: Reference) -> Result<Option<Analytic>, FieldError> {
    let g = scene.body_force;
    let name = if r == Reference::Poiseuille {
        "poiseuille"
    } else {
        "couette"
    };
    if !scene.domain.periodic[0] || scene.domain.periodic[1] {
        return refuse(
            "reference",
            format!("`{name}` needs a channel periodic along x and not along y"),
        );
    }
    let ch = Channel::of(scene)
        .map_err(|e| FieldError::new(e.field, format!("reference `{name}`: {}", e.message)))?;
    if g[1].abs() > 1e-12 * g[0].abs().max(f64::MIN_POSITIVE) {
        return refuse(
            "body_force",
            format!(
                "reference `{name}`: the body force must lie along the channel (x), got y component {}",
                g[1]
            ),
        );
    }
    for k in [ch.lower, ch.upper] {
        if scene.walls[k].velocity[1] != 0.0 {
            return refuse(
                &format!("walls[{k}].velocity"),
                format!(
                    "reference `{name}`: a channel wall may only slide along x, got a y velocity"
                ),
            );
        }
    }
    let (u0, u1) = (
        scene.walls[ch.lower].velocity[0],
        scene.walls[ch.upper].velocity[0],
    );
    if r == Reference::Poiseuille && g[0] == 0.0 {
        return refuse(
            "body_force",
            "reference `poiseuille` needs a body force along x",
        );
    }
    if r == Reference::Couette && u0 == u1 {
        return refuse(
            "walls",
            "reference `couette` needs the two channel walls to slide at different velocities along x",
        );
    }
    Ok(Some(Analytic::Channel(
        ChannelFlow {
            width: ch.width(),
            force: g[0],
            nu,
            lower: u0,
            upper: u1,
        },
        ch.y0,
    )))
}

/// The Taylor–Green vortex in a doubly periodic box.
fn taylor_green(scene: &Scene, nu: f64) -> Result<Option<Analytic>, FieldError> {
    let g = scene.body_force;
    let crate::scene::VelocityField::TaylorGreen { speed, length } = scene.initial.velocity else {
        return refuse(
            "reference",
            "`taylor_green` needs `initial: InitialSpec(velocity: taylor_green(speed: U, length: L))`",
        );
    };
    let d = &scene.domain;
    if d.periodic != [true, true] {
        return refuse(
            "domain.periodic",
            "`taylor_green` needs a domain periodic along x and y",
        );
    }
    for (axis, name) in ["x", "y"].iter().enumerate() {
        let periods = (d.max[axis] - d.min[axis]) / length;
        if (periods - periods.round()).abs() > 1e-9 * periods.max(1.0) || periods.round() < 1.0 {
            return refuse(
                "initial.velocity.length",
                format!(
                    "the domain's {name} length must be a whole number of vortex periods L = {length}, got {periods} periods"
                ),
            );
        }
    }
    if !scene.walls.is_empty() {
        return refuse("walls", "the Taylor–Green vortex is exact without walls");
    }
    if g != [0.0, 0.0] {
        return refuse(
            "body_force",
            "the Taylor–Green vortex decays without a body force",
        );
    }
    Ok(Some(Analytic::TaylorGreen(
        TaylorGreen {
            speed,
            length,
            nu,
            rho0: scene.material.rho0,
        },
        d.min,
    )))
}

/// Liquid at rest in a tank under gravity, with a free surface.
fn hydrostatic(scene: &Scene) -> Result<Option<Analytic>, FieldError> {
    let g = scene.body_force;
    if g[1] >= 0.0 || g[0] != 0.0 {
        return refuse(
            "body_force",
            "reference `hydrostatic` needs gravity along −y only (x = 0, y < 0)",
        );
    }
    let bottom = scene
        .fluid
        .iter()
        .map(|r| r.bounds().0[1])
        .fold(f64::INFINITY, f64::min);
    let top = scene
        .fluid
        .iter()
        .map(|r| r.bounds().1[1])
        .fold(f64::NEG_INFINITY, f64::max);
    let tol = 1e-9 * (top - bottom);
    // The floor: the highest upward-facing plane or box bottom
    // at or below the liquid.
    let floor = scene
        .walls
        .iter()
        .filter_map(|w| match &w.shape {
            ShapeSpec::Plane { point, normal }
                if normal[0].abs() <= 1e-9 * normal[1].abs() && normal[1] > 0.0 =>
            {
                Some(point[1])
            }
            ShapeSpec::Box { min, .. } => Some(min[1]),
            _ => None,
        })
        .filter(|&y| y <= bottom + tol)
        .fold(f64::NEG_INFINITY, f64::max);
    if !floor.is_finite() {
        return refuse(
            "reference",
            "`hydrostatic` needs a floor under the liquid: a plane wall with normal +y, or a box",
        );
    }
    Ok(Some(Analytic::Hydrostatic(Hydrostatic {
        rho0: scene.material.rho0,
        g: -g[1],
        top,
        floor,
        background: scene.material.background_pressure,
    })))
}
