//! Stokes' second problem: the liquid above a plate oscillating along itself.

/// Stokes' second problem in a channel: the wall at `y = 0` slides along
/// itself at `U sin(ωt + φ)`, the wall at `y = H` is at rest, and the
/// periodic state is
///
/// `u(y, t) = Im[U e^{i(ωt+φ)} sinh(k(H − y)) / sinh(kH)]`, `k = (1 + i)/δ`,
///
/// with the penetration depth `δ = √(2ν/ω)`; for `H ≫ δ` it is
/// `U e^{−y/δ} sin(ωt + φ − y/δ)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StokesPlate {
    /// Amplitude `U` of the wall's velocity (m/s).
    pub amplitude: f64,
    /// Angular frequency `ω` (rad/s).
    pub omega: f64,
    /// Phase `φ` (rad).
    pub phase: f64,
    /// Channel depth `H` (m).
    pub depth: f64,
    /// Kinematic viscosity `ν` (m²/s).
    pub nu: f64,
}

impl StokesPlate {
    /// Penetration depth `δ = √(2ν/ω)`.
    pub fn penetration(&self) -> f64 {
        (2.0 * self.nu / self.omega).sqrt()
    }

    /// Velocity along the wall at height `y` and time `t`, in the form
    /// `e^{−ky} (1 − e^{−2k(H−y)}) / (1 − e^{−2kH})`, which no depth
    /// overflows.
    pub fn velocity(&self, y: f64, t: f64) -> f64 {
        // Complex numbers as (re, im).
        let mul = |a: (f64, f64), b: (f64, f64)| (a.0 * b.0 - a.1 * b.1, a.0 * b.1 + a.1 * b.0);
        let div = |a: (f64, f64), b: (f64, f64)| {
            let d = b.0 * b.0 + b.1 * b.1;
            ((a.0 * b.0 + a.1 * b.1) / d, (a.1 * b.0 - a.0 * b.1) / d)
        };
        // e^{−k s} with k = (1 + i)/δ.
        let decay = |s: f64| {
            let q = s / self.penetration();
            let m = (-q).exp();
            (m * q.cos(), -m * q.sin())
        };
        let one_minus = |z: (f64, f64)| (1.0 - z.0, -z.1);
        let h = self.depth;
        let ratio = div(
            mul(decay(y), one_minus(decay(2.0 * (h - y)))),
            one_minus(decay(2.0 * h)),
        );
        let arg = self.omega * t + self.phase;
        let wave = (arg.cos(), arg.sin());
        self.amplitude * mul(wave, ratio).1
    }

    /// Reynolds number `U δ / ν`.
    pub fn reynolds(&self) -> f64 {
        self.amplitude * self.penetration() / self.nu
    }
}
