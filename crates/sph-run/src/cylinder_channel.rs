//! A cylinder at rest in an open channel: the geometry reference
//! `schafer_turek` reads from a scene, and the published solutions of
//! Schäfer & Turek's confined-cylinder benchmark (1996) it is compared
//! with.
//!
//! The benchmark's channel is `22 D` long and `4.1 D` high, the cylinder's
//! centre `2 D` from the inlet and `2 D` above the lower wall (so `0.05 D`
//! below the centreline: the small lift), with a parabolic inflow of mean
//! `Ū` and `Re = Ū D / ν`. Case 2D-1 is the steady flow at `Re = 20`.
//! The coefficients are `C_D = 2 F_x / (ρ Ū² D)` and
//! `C_L = 2 F_y / (ρ Ū² D)`, the pressure difference
//! `Δp = p(front) − p(back)` between the cylinder's upstream and downstream
//! points on the centre's height, and the recirculation length `L_a` the
//! distance from the back point to where the axial velocity on that line
//! turns positive again.

use crate::fields::FieldError;
use crate::scene::{OpenFlow, Reference, Scene, Side};
use glam::DVec2;
use serde::{Deserialize, Serialize};

/// The cylinder and channel of a `schafer_turek` scene.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CylinderChannel {
    /// The cylinder's index in `scene.walls`.
    pub wall: usize,
    /// Its centre (m).
    pub centre: DVec2,
    /// Its diameter `D` (m).
    pub diameter: f64,
    /// The domain's lower corner (m).
    pub origin: DVec2,
    /// The channel's length and height (m).
    pub size: DVec2,
    /// Whether the inflow is a parabola across the whole side (the
    /// benchmark's).
    pub parabolic: bool,
}

/// A published value of one benchmark quantity: the reference solution
/// and the range the 1996 paper gave as the benchmark's answer.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Published {
    /// The converged finite-element value.
    pub value: f64,
    /// Schäfer & Turek's (1996) lower and upper bounds.
    pub range: [f64; 2],
}

/// The published solution of one benchmark case, in the benchmark's own
/// units (`ρ = 1`, `Ū = 0.2 m/s`, `D = 0.1 m`): Δp and `L_a` scale as
/// `ρ Ū²` and `D` for another liquid or size.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct BenchmarkSolution {
    /// The case's name (`2D-1`).
    pub case: &'static str,
    /// Its Reynolds number `Ū D / ν`.
    pub reynolds: f64,
    /// Drag coefficient.
    pub drag_coefficient: Published,
    /// Lift coefficient.
    pub lift_coefficient: Published,
    /// Pressure difference front − back (Pa, at `ρ Ū² = 0.04 Pa`).
    pub pressure_difference: Published,
    /// Recirculation length (m, at `D = 0.1 m`).
    pub recirculation_length: Published,
    /// Where the converged values come from.
    pub source: &'static str,
}

/// Case 2D-1 (steady, `Re = 20`). The converged values are those of the
/// FEATFLOW group's benchmark computations (Turek and co-workers, TU
/// Dortmund; John & Matthies 2001, IJNMF 37, give the same digits); the
/// ranges are Table 4 of Schäfer & Turek (1996). The recirculation length's
/// value is the range's centre.
pub const CASE_2D1: BenchmarkSolution = BenchmarkSolution {
    case: "2D-1",
    reynolds: 20.0,
    drag_coefficient: Published {
        value: 5.57953523384,
        range: [5.57, 5.59],
    },
    lift_coefficient: Published {
        value: 0.010618948146,
        range: [0.0104, 0.0110],
    },
    pressure_difference: Published {
        value: 0.11752016697,
        range: [0.1172, 0.1176],
    },
    recirculation_length: Published {
        value: 0.0847,
        range: [0.0842, 0.0852],
    },
    source: "FEATFLOW benchmark computations (Q2/P1 finite elements, TU Dortmund); ranges of Schäfer & Turek (1996)",
};

/// The benchmark's mean inflow speed, density and diameter, in which
/// [`CASE_2D1`]'s dimensional values are given.
pub const BENCHMARK_SCALES: (f64, f64, f64) = (0.2, 1.0, 0.1);

impl CylinderChannel {
    /// The cylinder channel of `scene`, or why reference `schafer_turek`
    /// does not fit it: an inlet on `x_min` and an outlet on `x_max`,
    /// plane walls along the domain's lower and upper edges, and one
    /// circle wall at rest with the liquid outside, wholly inside the
    /// channel.
    pub fn of(scene: &Scene) -> Result<CylinderChannel, FieldError> {
        let refuse = |m: &str| Err(FieldError::new("reference", format!("schafer_turek {m}")));
        let inlet = |o: &&crate::scene::OpenBoundarySpec| {
            o.side == Side::XMin && matches!(o.flow, OpenFlow::Inlet { .. })
        };
        let Some(inflow) = scene.open_boundaries.iter().find(inlet) else {
            return refuse("needs an inlet on x_min (open_boundaries)");
        };
        let outlet = scene
            .open_boundaries
            .iter()
            .any(|o| o.side == Side::XMax && matches!(o.flow, OpenFlow::Outlet { .. }));
        if !outlet {
            return refuse("needs an outlet on x_max (open_boundaries)");
        }
        if !scene.plane_walls_along_y_edges() {
            return refuse(
                "needs plane walls along the domain's lower and upper edges, the liquid between them",
            );
        }
        let d = &scene.domain;
        let (origin, top) = (DVec2::from(d.min), DVec2::from(d.max));
        let circles: Vec<(usize, sph_boundary::Circle)> = (scene.walls.iter().enumerate())
            .filter_map(|(k, w)| match w.shape.to_shape() {
                sph_boundary::Shape::HalfPlane(_) => None,
                sph_boundary::Shape::Circle(c) => Some(Some((k, c))),
                _ => Some(None),
            })
            .collect::<Option<Vec<_>>>()
            .unwrap_or_default();
        let [(wall, c)] = circles[..] else {
            return refuse(
                "needs exactly one circle wall (the cylinder) besides the channel's two plane walls",
            );
        };
        if c.fluid_inside {
            return Err(FieldError::new(
                format!("walls[{wall}].shape.circle.fluid_inside"),
                "schafer_turek's cylinder has the liquid outside: set it false",
            ));
        }
        if !scene.walls[wall].motion.is_rest() {
            return Err(FieldError::new(
                format!("walls[{wall}].motion"),
                "schafer_turek's cylinder is at rest",
            ));
        }
        let inside =
            (0..2).all(|a| c.center[a] - c.radius > origin[a] && c.center[a] + c.radius < top[a]);
        if !inside {
            return Err(FieldError::new(
                format!("walls[{wall}].shape"),
                "schafer_turek's cylinder must lie wholly inside the channel",
            ));
        }
        let parabolic = matches!(
            inflow.flow,
            OpenFlow::Inlet {
                velocity: crate::scene::InflowProfile::Parabola { .. },
                ..
            }
        );
        Ok(CylinderChannel {
            wall,
            centre: c.center,
            diameter: 2.0 * c.radius,
            origin,
            size: top - origin,
            parabolic,
        })
    }

    /// The cylinder's upstream and downstream points on its centre's
    /// height, where `Δp` is read.
    pub fn front_and_back(&self) -> [DVec2; 2] {
        let r = DVec2::new(0.5 * self.diameter, 0.0);
        [self.centre - r, self.centre + r]
    }

    /// The benchmark case this scene is, if any: the benchmark's
    /// proportions (length `22 D`, height `4.1 D`, centre `2 D` from the
    /// inlet and the lower wall, to 1e-6 of `D`), a parabolic inflow, and
    /// the case's Reynolds number to 1% (`reynolds`, the run's `Ū D / ν`).
    pub fn benchmark(&self, reynolds: f64) -> Option<&'static BenchmarkSolution> {
        let d = self.diameter;
        let near = |a: f64, b: f64| (a - b).abs() <= 1e-6 * d;
        let shaped = near(self.size.x, 22.0 * d)
            && near(self.size.y, 4.1 * d)
            && near(self.centre.x - self.origin.x, 2.0 * d)
            && near(self.centre.y - self.origin.y, 2.0 * d);
        let case = &CASE_2D1;
        (shaped && self.parabolic && (reynolds / case.reynolds - 1.0).abs() <= 0.01).then_some(case)
    }
}

/// Whether `scene` is a `schafer_turek` scene.
pub fn asked(scene: &Scene) -> bool {
    scene.reference == Reference::SchaferTurek
}
