//! The decaying Taylor–Green vortex in a doubly periodic box.

/// The Taylor–Green vortex of a doubly periodic square of side `L`, an
/// exact solution of the Navier–Stokes equations that decays by viscosity
/// alone (`k = 2π/L`, `x, y` from the square's corner):
///
/// `u = U sin(kx) cos(ky) e^{−2νk²t}`, `v = −U cos(kx) sin(ky) e^{−2νk²t}`,
/// `p = ρ0 U²/4 (cos(2kx) + cos(2ky)) e^{−4νk²t}`,
///
/// so its kinetic energy decays as `E(t) = E(0) exp(−16π²νt/L²)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TaylorGreen {
    /// Peak speed `U` at `t = 0` (m/s).
    pub speed: f64,
    /// Period `L` (m).
    pub length: f64,
    /// Kinematic viscosity `ν` (m²/s).
    pub nu: f64,
    /// Density `ρ0` (kg/m³).
    pub rho0: f64,
}

impl TaylorGreen {
    fn k(&self) -> f64 {
        std::f64::consts::TAU / self.length
    }

    /// The kinetic energy's decay rate `16π²ν/L²` (1/s).
    pub fn energy_decay_rate(&self) -> f64 {
        4.0 * self.nu * self.k() * self.k()
    }

    /// The peak speed at time `t`, `U e^{−8π²νt/L²}`.
    pub fn speed_at(&self, t: f64) -> f64 {
        self.speed * (-0.5 * self.energy_decay_rate() * t).exp()
    }

    /// Velocity `(u, v)` at `(x, y)` from the square's corner, time `t`.
    pub fn velocity(&self, x: f64, y: f64, t: f64) -> [f64; 2] {
        let (k, a) = (self.k(), self.speed_at(t));
        [
            a * (k * x).sin() * (k * y).cos(),
            -a * (k * x).cos() * (k * y).sin(),
        ]
    }

    /// Pressure (gauge, zero mean) at `(x, y)`, time `t`.
    pub fn pressure(&self, x: f64, y: f64, t: f64) -> f64 {
        let (k, a) = (self.k(), self.speed_at(t));
        0.25 * self.rho0 * a * a * ((2.0 * k * x).cos() + (2.0 * k * y).cos())
    }

    /// Reynolds number `U L / ν`.
    pub fn reynolds(&self) -> f64 {
        self.speed * self.length / self.nu
    }
}
