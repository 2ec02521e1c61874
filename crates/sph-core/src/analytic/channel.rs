//! Plane channel flows from rest: Poiseuille, Couette, and the two together.

/// Plane Poiseuille flow between walls at `y = 0` and `y = L`, driven by a
/// body force per unit mass `F` along the walls, kinematic viscosity `ν`,
/// starting from rest (Morris, Fox & Zhu 1997):
///
/// `u(y,t) = F/(2ν) y (L − y) − Σ_{n≥0} 4 F L² / (ν π³ (2n+1)³) sin(π y (2n+1)/L) exp(−(2n+1)² π² ν t / L²)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Poiseuille {
    /// Channel width `L` (m).
    pub width: f64,
    /// Body force per unit mass `F` (m/s²).
    pub force: f64,
    /// Kinematic viscosity `ν` (m²/s).
    pub nu: f64,
}

impl Poiseuille {
    /// Steady velocity `F y (L − y) / (2ν)`.
    pub fn steady(&self, y: f64) -> f64 {
        self.force * y * (self.width - y) / (2.0 * self.nu)
    }

    /// Peak (centreline) steady velocity `F L² / (8ν)`.
    pub fn peak(&self) -> f64 {
        self.force * self.width * self.width / (8.0 * self.nu)
    }

    /// Mean steady velocity `F L² / (12ν)`.
    pub fn mean(&self) -> f64 {
        self.force * self.width * self.width / (12.0 * self.nu)
    }

    /// Transient velocity `u(y, t)` by the series, summed until its terms
    /// fall below 1e-16 of the peak.
    pub fn transient(&self, y: f64, t: f64) -> f64 {
        let l = self.width;
        let pi = std::f64::consts::PI;
        let mut u = self.steady(y);
        let scale = 4.0 * self.force * l * l / (self.nu * pi.powi(3));
        for n in 0..10_000 {
            let k = (2 * n + 1) as f64;
            let decay = (-k * k * pi * pi * self.nu * t / (l * l)).exp();
            let term = scale / (k * k * k) * (pi * y * k / l).sin() * decay;
            u -= term;
            if scale / (k * k * k) * decay < 1e-16 * self.peak() {
                break;
            }
        }
        u
    }

    /// Viscous time scale `L² / ν`.
    pub fn time_scale(&self) -> f64 {
        self.width * self.width / self.nu
    }

    /// Settling time of the centreline velocity into a band `±band` (a
    /// fraction) of its final value: the first time after which
    /// `|u(L/2, t) − u_max| ≤ band · u_max` holds for good. The approach is
    /// monotone, so it is the root of `u(L/2, t) = (1 − band) u_max`.
    pub fn settling_time(&self, band: f64) -> f64 {
        let target = (1.0 - band) * self.peak();
        let (mut lo, mut hi) = (0.0, 10.0 * self.time_scale());
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if self.transient(0.5 * self.width, mid) < target {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        0.5 * (lo + hi)
    }

    /// Reynolds number `u_max L / ν`.
    pub fn reynolds(&self) -> f64 {
        self.peak() * self.width / self.nu
    }
}

/// Plane Couette flow: lower wall at `y = 0` fixed, upper wall at `y = L`
/// moving at `U`, from rest:
/// `u(y,t) = U y/L + Σ_{n≥1} 2U/(nπ) (−1)ⁿ sin(nπ y/L) exp(−n² π² ν t / L²)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Couette {
    /// Gap `L` (m).
    pub width: f64,
    /// Lid speed `U` (m/s).
    pub lid_speed: f64,
    /// Kinematic viscosity `ν` (m²/s).
    pub nu: f64,
}

impl Couette {
    /// Steady linear profile `U y / L`.
    pub fn steady(&self, y: f64) -> f64 {
        self.lid_speed * y / self.width
    }

    /// Transient velocity by the series.
    pub fn transient(&self, y: f64, t: f64) -> f64 {
        let l = self.width;
        let pi = std::f64::consts::PI;
        let mut u = self.steady(y);
        if t <= 0.0 {
            return if y >= l { self.lid_speed } else { 0.0 };
        }
        for n in 1..100_000 {
            let k = n as f64;
            let decay = (-k * k * pi * pi * self.nu * t / (l * l)).exp();
            let amp = 2.0 * self.lid_speed / (k * pi) * decay;
            let sign = if n % 2 == 0 { 1.0 } else { -1.0 };
            u += sign * amp * (k * pi * y / l).sin();
            if amp < 1e-16 * self.lid_speed {
                break;
            }
        }
        u
    }
}

impl Couette {
    /// Settling time of the centre velocity into `±band` of `U/2` (the
    /// approach is from below and monotone once the first mode dominates;
    /// found by bisection on the last exit from the band).
    pub fn settling_time(&self, band: f64) -> f64 {
        let target = 0.5 * self.lid_speed;
        let tol = band * target.abs();
        let scale = self.width * self.width / self.nu;
        let (mut lo, mut hi) = (0.0, 10.0 * scale);
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if (self.transient(0.5 * self.width, mid) - target).abs() > tol {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        0.5 * (lo + hi)
    }
}

/// Plane channel flow between walls at `y = 0` and `y = L` that slide along
/// themselves at `U_0` (lower) and `U_1` (upper), driven by a body force per
/// unit mass `F` along them, from rest: the sum of plane Poiseuille flow
/// ([`Poiseuille`]) and the general Couette flow, exact since the problem is
/// linear. Its Couette part is
/// `u(y,t) = U_0 + (U_1 − U_0) y/L + Σ_{n≥1} b_n sin(nπ y/L) exp(−n² π² ν t / L²)`,
/// `b_n = −2 (U_0 − (−1)ⁿ U_1) / (nπ)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ChannelFlow {
    /// Channel width `L` (m).
    pub width: f64,
    /// Body force per unit mass `F` along the channel (m/s²).
    pub force: f64,
    /// Kinematic viscosity `ν` (m²/s).
    pub nu: f64,
    /// Velocity of the lower wall along the channel, `U_0` (m/s).
    pub lower: f64,
    /// Velocity of the upper wall along the channel, `U_1` (m/s).
    pub upper: f64,
}

impl ChannelFlow {
    fn poiseuille(&self) -> Poiseuille {
        Poiseuille {
            width: self.width,
            force: self.force,
            nu: self.nu,
        }
    }

    /// Steady profile `U_0 + (U_1 − U_0) y/L + F y (L − y)/(2ν)`.
    pub fn steady(&self, y: f64) -> f64 {
        self.lower + (self.upper - self.lower) * y / self.width + self.poiseuille().steady(y)
    }

    /// Transient velocity `u(y, t)` from rest, by the two series.
    pub fn transient(&self, y: f64, t: f64) -> f64 {
        let l = self.width;
        let pi = std::f64::consts::PI;
        let mut u = if self.force != 0.0 {
            self.poiseuille().transient(y, t)
        } else {
            0.0
        };
        let (u0, u1) = (self.lower, self.upper);
        u += u0 + (u1 - u0) * y / l;
        if t <= 0.0 {
            // The series at t = 0 is the steady Couette part's negative.
            return u - (u0 + (u1 - u0) * y / l);
        }
        let speed = u0.abs().max(u1.abs());
        if speed == 0.0 {
            return u;
        }
        for n in 1..100_000 {
            let k = n as f64;
            let decay = (-k * k * pi * pi * self.nu * t / (l * l)).exp();
            let sign = if n % 2 == 0 { 1.0 } else { -1.0 };
            let b = -2.0 * (u0 - sign * u1) / (k * pi);
            u += b * decay * (k * pi * y / l).sin();
            if 2.0 * speed / (k * pi) * decay < 1e-16 * speed {
                break;
            }
        }
        u
    }

    /// The largest `|u|` of the steady profile over the channel: the
    /// Poiseuille peak `F L²/(8ν)` between walls at rest, the faster wall's
    /// speed in Couette flow.
    pub fn steady_scale(&self) -> f64 {
        let mut m = self.lower.abs().max(self.upper.abs());
        if self.force != 0.0 {
            // The steady profile's vertex, where it lies inside.
            let s =
                0.5 * self.width + (self.upper - self.lower) * self.nu / (self.force * self.width);
            if (0.0..=self.width).contains(&s) {
                m = m.max(self.steady(s).abs());
            }
        }
        m
    }

    /// The largest `|u(y, t)|` over the channel at time `t` (on 201 points
    /// across it): the centreline velocity `U(t)` of Poiseuille flow.
    pub fn scale_at(&self, t: f64) -> f64 {
        (0..=200)
            .map(|k| self.transient(self.width * k as f64 / 200.0, t).abs())
            .fold(0.0, f64::max)
    }

    /// Settling time of the centre velocity into `±band` of its steady
    /// value (of the steady scale where that value is 0; bisection on the last time outside the band, on a grid of
    /// 400 times up to `10 L²/ν` first, so a non-monotone approach is
    /// judged by its last exit).
    pub fn settling_time(&self, band: f64) -> f64 {
        let c = 0.5 * self.width;
        let target = self.steady(c);
        let tol = band
            * if target != 0.0 {
                target.abs()
            } else {
                self.steady_scale()
            };
        let outside = |t: f64| (self.transient(c, t) - target).abs() > tol;
        let end = 10.0 * self.width * self.width / self.nu;
        let mut lo = 0.0;
        for k in (0..400).rev() {
            let t = end * k as f64 / 400.0;
            if outside(t) {
                lo = t;
                break;
            }
        }
        let mut hi = lo + end / 400.0;
        for _ in 0..100 {
            let mid = 0.5 * (lo + hi);
            if outside(mid) {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        0.5 * (lo + hi)
    }

    /// Reynolds number `U L / ν` with `U` the [`Self::steady_scale`].
    pub fn reynolds(&self) -> f64 {
        self.steady_scale() * self.width / self.nu
    }
}
