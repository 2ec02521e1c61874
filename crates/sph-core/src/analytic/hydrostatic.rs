//! Liquid at rest in a tank under gravity.

/// Hydrostatic pressure in a liquid at rest under gravity `g` (downwards,
/// along −y) with its free surface at `y = top` above a floor at `y =
/// floor`: `p(y) = ρ0 g (top − y) + p_b`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Hydrostatic {
    /// Density `ρ0`.
    pub rho0: f64,
    /// Gravity magnitude `g` (m/s²).
    pub g: f64,
    /// Height of the free surface (m).
    pub top: f64,
    /// Height of the floor (m).
    pub floor: f64,
    /// Pressure at the free surface (the background pressure), Pa.
    pub background: f64,
}

impl Hydrostatic {
    /// `p(y)`, clamped to the surface pressure above the surface.
    pub fn pressure(&self, y: f64) -> f64 {
        self.rho0 * self.g * (self.top - y).max(0.0) + self.background
    }

    /// The pressure the liquid's weight adds at the floor, `ρ0 g (top −
    /// floor)`: the scale of the pressure errors.
    pub fn floor_pressure(&self) -> f64 {
        self.rho0 * self.g * (self.top - self.floor)
    }
}
