//! Circular Couette flow between concentric cylinders.

/// Steady circular Couette (Taylor–Couette) flow between concentric
/// circles of radii `R1 < R2` turning at angular velocities `ω1`, `ω2`:
/// the azimuthal velocity `u_θ(r) = A r + B / r` with
/// `A = (ω2 R2² − ω1 R1²) / (R2² − R1²)`,
/// `B = (ω1 − ω2) R1² R2² / (R2² − R1²)`, no radial velocity, and the
/// pressure rising outwards as `dp/dr = ρ u_θ² / r` (stable below the
/// Taylor number of the first instability; in 2D there is none).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TaylorCouette {
    /// Inner radius `R1` (m).
    pub inner: f64,
    /// Outer radius `R2` (m).
    pub outer: f64,
    /// Inner circle's angular velocity `ω1` (rad/s, counter-clockwise).
    pub omega_inner: f64,
    /// Outer circle's angular velocity `ω2` (rad/s).
    pub omega_outer: f64,
    /// Kinematic viscosity `ν` (m²/s).
    pub nu: f64,
}

impl TaylorCouette {
    /// `(A, B)` of `u_θ = A r + B / r`.
    pub fn coefficients(&self) -> (f64, f64) {
        let (r1, r2) = (self.inner * self.inner, self.outer * self.outer);
        let a = (self.omega_outer * r2 - self.omega_inner * r1) / (r2 - r1);
        let b = (self.omega_inner - self.omega_outer) * r1 * r2 / (r2 - r1);
        (a, b)
    }

    /// Azimuthal velocity `u_θ(r)`.
    pub fn speed(&self, r: f64) -> f64 {
        let (a, b) = self.coefficients();
        a * r + b / r
    }

    /// Velocity `(u, v)` at `(x, y)` from the common centre.
    pub fn velocity(&self, x: f64, y: f64) -> [f64; 2] {
        let r = x.hypot(y);
        if r == 0.0 {
            return [0.0, 0.0];
        }
        let u = self.speed(r) / r;
        [-u * y, u * x]
    }

    /// The faster circle's surface speed, `max(|ω1| R1, |ω2| R2)`.
    pub fn scale(&self) -> f64 {
        (self.omega_inner * self.inner)
            .abs()
            .max((self.omega_outer * self.outer).abs())
    }

    /// Viscous time scale of the gap, `(R2 − R1)² / ν`.
    pub fn time_scale(&self) -> f64 {
        let g = self.outer - self.inner;
        g * g / self.nu
    }

    /// Reynolds number of the gap, `scale · (R2 − R1) / ν`.
    pub fn reynolds(&self) -> f64 {
        self.scale() * (self.outer - self.inner) / self.nu
    }
}
