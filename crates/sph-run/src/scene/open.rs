//! Open boundaries in scene files: inlets and outlets on the domain's
//! straight sides.
//!
//! An open boundary is a side of the domain (along an axis that is not
//! periodic) with a buffer band outside it, `layers` lattice spacings
//! thick: at least one kernel support, so that the liquid beside the side
//! sees a full support. An inlet's band holds particles on the liquid's
//! lattice that move at the inflow velocity and become liquid as they
//! cross the side, each replaced by a new particle one band behind; an
//! outlet's band takes the liquid that crosses its side, carries it on
//! with an extrapolated (or held) velocity and the reference pressure, and
//! removes it at the band's far side (`docs/model.md`, open boundaries).

use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// One open boundary.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OpenBoundarySpec {
    /// The side of the domain it lies on.
    pub side: Side,
    /// Inlet or outlet, with what it imposes.
    pub flow: OpenFlow,
    /// Thickness of the buffer band in lattice spacings; 0 takes the
    /// fewest whole spacings that cover the kernel support.
    #[serde(default)]
    pub layers: u32,
}

/// A side of the domain's rectangle.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Side {
    /// The side `x = domain.min.x` (inward normal +x).
    XMin,
    /// The side `x = domain.max.x` (inward normal −x).
    XMax,
    /// The side `y = domain.min.y` (inward normal +y).
    YMin,
    /// The side `y = domain.max.y` (inward normal −y).
    YMax,
}

impl Side {
    /// The axis the side is normal to (0 for x, 1 for y).
    pub fn axis(self) -> usize {
        match self {
            Side::XMin | Side::XMax => 0,
            Side::YMin | Side::YMax => 1,
        }
    }

    /// The sign of the inward normal along [`Self::axis`].
    pub fn inward(self) -> f64 {
        match self {
            Side::XMin | Side::YMin => 1.0,
            Side::XMax | Side::YMax => -1.0,
        }
    }

    /// The name in scene files.
    pub fn name(self) -> &'static str {
        match self {
            Side::XMin => "x_min",
            Side::XMax => "x_max",
            Side::YMin => "y_min",
            Side::YMax => "y_max",
        }
    }
}

/// What an open boundary is.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum OpenFlow {
    /// Liquid enters at a prescribed velocity normal to the side.
    Inlet {
        /// The inflow speed (m/s, into the domain) along the side.
        velocity: InflowProfile,
        /// The inflow rises from rest over this time (s) as
        /// `(1 − cos(π t / ramp)) / 2`; 0 starts it at full speed.
        #[serde(default)]
        ramp: f64,
        /// The band's pressure (Pa); by default extrapolated from the
        /// liquid beside the side (the usual choice with an imposed
        /// velocity, so that the inlet carries the pressure the flow
        /// needs).
        #[serde(default)]
        pressure: Option<f64>,
    },
    /// Liquid leaves; the band carries the reference pressure.
    Outlet {
        /// The pressure imposed in the band (Pa).
        #[serde(default)]
        pressure: f64,
        /// How the band's velocity is set.
        #[serde(default)]
        velocity: OutletVelocity,
        /// What the band does to the sound waves that reach the side.
        #[serde(default)]
        waves: OutletWaves,
        /// Under `waves: non_reflecting`, the time (s) over which the band's
        /// pressure returns to `pressure` as the outflow changes; by default
        /// `4 L / c0`, `L` the domain's extent across the side (the period
        /// of the slowest sound wave between an inlet and the outlet).
        #[serde(default)]
        relaxation: Option<f64>,
    },
}

/// The inflow speed along an inlet's side.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum InflowProfile {
    /// The same speed (m/s) across the side.
    Uniform(f64),
    /// A parabola across the side's whole length, zero at its ends and
    /// `max` (m/s) midway.
    Parabola {
        /// The peak speed (m/s).
        max: f64,
    },
    /// A formula of `s`, the coordinate along the side from the domain's
    /// lower corner (m), and the time `t` (s), with named constants.
    Expression {
        /// The formula, e.g. `"4*U*s*(H - s)/H^2"`.
        speed: String,
        /// Named constants the formula may use.
        #[serde(default)]
        constants: BTreeMap<String, f64>,
    },
}

/// How an outlet's band sets its velocity.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum OutletVelocity {
    /// Each band particle takes the liquid's velocity at its mirror image
    /// across the side (a zero normal gradient), by Shepard interpolation.
    #[default]
    Extrapolated,
    /// Each band particle keeps the velocity it crossed the side with (the
    /// "do-nothing" outlet).
    Held,
}

/// What an outlet's band does to the sound waves that reach its side.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum OutletWaves {
    /// The band holds the reference pressure: a wave reaching the side is
    /// sent back with its pressure inverted (an open pipe's end), so a
    /// start-up's pressure waves ring between an inlet and the outlet.
    #[default]
    Reflecting,
    /// The band's pressure follows the outgoing acoustic characteristic,
    /// `p = p_ref + ρ0 c0 (U − Ū)`, `U` the band's mean outward velocity and
    /// `Ū` its running mean over the relaxation time: a plane wave leaving
    /// the domain meets the pressure it carries and passes out, while the
    /// mean pressure stays at `p_ref`.
    NonReflecting,
}

impl OpenFlow {
    /// Whether this is an inlet.
    pub fn is_inlet(&self) -> bool {
        matches!(self, OpenFlow::Inlet { .. })
    }
}
