//! Smoothing kernels `W(r, h)` in 2D.
//!
//! Each kernel is symmetric, normalised (`∫ W dA = 1`), compactly supported,
//! monotone decreasing in `r` and tends to a Dirac delta as `h → 0` (paper
//! §II, properties 1–4). Kernels are small `Copy` values holding `h` and
//! their precomputed constants, so the hot loops are monomorphised per
//! kernel; [`KernelKind`] is the run-time choice a scene makes.

use crate::lanes::Num;
use crate::radial::{RadialPolynomial, combine, product, truncated_power};
use glam::DVec2;
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// A radially symmetric 2D smoothing kernel with compact support.
pub trait Kernel: Copy + Send + Sync + std::fmt::Debug {
    /// Smoothing length `h`.
    fn h(&self) -> f64;
    /// Support radius `κ h` beyond which `W = 0`.
    fn support(&self) -> f64;
    /// `W(r)` for one distance or four at once (the pair loops' form, see
    /// [`crate::lanes`]): one formula, so a wall model's pair and a fluid
    /// pair at the same distance get the same number.
    fn w_at<N: Num>(&self, r: N) -> N;
    /// `∂W/∂r` (non-positive), for one distance or four at once.
    fn dw_dr_at<N: Num>(&self, r: N) -> N;
    /// `W(r)`.
    #[inline(always)]
    fn w(&self, r: f64) -> f64 {
        self.w_at(r)
    }
    /// `∂W/∂r` (non-positive).
    #[inline(always)]
    fn dw_dr(&self, r: f64) -> f64 {
        self.dw_dr_at(r)
    }
    /// `∇_i W_ij = (∂W/∂r) r_ij / |r_ij|`, zero at `r = 0`.
    #[inline(always)]
    fn grad(&self, rij: DVec2, r: f64) -> DVec2 {
        if r > 0.0 {
            rij * (self.dw_dr(r) / r)
        } else {
            DVec2::ZERO
        }
    }
    /// `W(0)`, the self contribution to a summation.
    #[inline]
    fn w0(&self) -> f64 {
        self.w(0.0)
    }
    /// `W(r)` as a piecewise polynomial of `r`, for integrals of the
    /// kernel over a wall's solid in closed form.
    fn radial_polynomial(&self) -> RadialPolynomial;
}

/// Cubic B-spline (Monaghan & Lattanzio 1985), the paper's kernel: support
/// `2h`, `σ = 10 / (7 π h²)`, with `q = r/h`,
/// `W = σ (1 − 1.5 q² + 0.75 q³)` for `q < 1`, `σ (2 − q)³ / 4` for `1 ≤ q < 2`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CubicSpline {
    h: f64,
    inv_h: f64,
    sigma: f64,
}

impl CubicSpline {
    /// The kernel for smoothing length `h`.
    pub fn new(h: f64) -> Self {
        Self {
            h,
            inv_h: 1.0 / h,
            sigma: 10.0 / (7.0 * PI * h * h),
        }
    }
}

impl Kernel for CubicSpline {
    #[inline(always)]
    fn h(&self) -> f64 {
        self.h
    }
    #[inline(always)]
    fn support(&self) -> f64 {
        2.0 * self.h
    }
    // Written branch-free as `σ [(2−q)³₊/4 − (1−q)³₊]`, which equals both
    // pieces of the definition (expand the cubes), so the pair loops carry
    // no unpredictable branch on `q`.
    #[inline(always)]
    fn w_at<N: Num>(&self, r: N) -> N {
        let q = r * r.lit(self.inv_h);
        let z = r.lit(0.0);
        let a = (r.lit(2.0) - q).max(z);
        let b = (r.lit(1.0) - q).max(z);
        r.lit(self.sigma) * (r.lit(0.25) * a * a * a - b * b * b)
    }
    #[inline(always)]
    fn dw_dr_at<N: Num>(&self, r: N) -> N {
        let q = r * r.lit(self.inv_h);
        let z = r.lit(0.0);
        let a = (r.lit(2.0) - q).max(z);
        let b = (r.lit(1.0) - q).max(z);
        r.lit(self.sigma * self.inv_h) * (r.lit(3.0) * b * b - r.lit(0.75) * a * a)
    }
    fn radial_polynomial(&self) -> RadialPolynomial {
        let outer = combine(&[(0.25, truncated_power(2.0, 3))]);
        let inner = combine(&[(1.0, outer.clone()), (-1.0, truncated_power(1.0, 3))]);
        RadialPolynomial::from_q(self.sigma, self.h, &[0.0, 1.0, 2.0], &[inner, outer])
    }
}

/// Wendland C2 (Wendland 1995) in 2D: support `2h`,
/// `W = 7/(4 π h²) (1 − q/2)⁴ (2q + 1)` for `q < 2`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WendlandC2 {
    h: f64,
    inv_h: f64,
    alpha: f64,
}

impl WendlandC2 {
    /// The kernel for smoothing length `h`.
    pub fn new(h: f64) -> Self {
        Self {
            h,
            inv_h: 1.0 / h,
            alpha: 7.0 / (4.0 * PI * h * h),
        }
    }
}

impl Kernel for WendlandC2 {
    #[inline(always)]
    fn h(&self) -> f64 {
        self.h
    }
    #[inline(always)]
    fn support(&self) -> f64 {
        2.0 * self.h
    }
    #[inline(always)]
    fn w_at<N: Num>(&self, r: N) -> N {
        let q = r * r.lit(self.inv_h);
        let t = (r.lit(1.0) - r.lit(0.5) * q).max(r.lit(0.0));
        let t2 = t * t;
        r.lit(self.alpha) * t2 * t2 * (r.lit(2.0) * q + r.lit(1.0))
    }
    #[inline(always)]
    fn dw_dr_at<N: Num>(&self, r: N) -> N {
        let q = r * r.lit(self.inv_h);
        let t = (r.lit(1.0) - r.lit(0.5) * q).max(r.lit(0.0));
        r.lit(-5.0 * self.alpha * self.inv_h) * q * t * t * t
    }
    fn radial_polynomial(&self) -> RadialPolynomial {
        // (1 − q/2)⁴ (2q + 1) = (2 − q)⁴ (2q + 1) / 16.
        let p = product(
            &combine(&[(1.0 / 16.0, truncated_power(2.0, 4))]),
            &[1.0, 2.0],
        );
        RadialPolynomial::from_q(self.alpha, self.h, &[0.0, 2.0], &[p])
    }
}

/// Quintic spline (Morris 1996) in 2D: support `3h`, `σ = 7 / (478 π h²)`,
/// `W = σ [(3−q)⁵ − 6 (2−q)⁵ + 15 (1−q)⁵]`, each bracket only where positive.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct QuinticSpline {
    h: f64,
    inv_h: f64,
    sigma: f64,
}

impl QuinticSpline {
    /// The kernel for smoothing length `h`.
    pub fn new(h: f64) -> Self {
        Self {
            h,
            inv_h: 1.0 / h,
            sigma: 7.0 / (478.0 * PI * h * h),
        }
    }
}

impl Kernel for QuinticSpline {
    #[inline(always)]
    fn h(&self) -> f64 {
        self.h
    }
    #[inline(always)]
    fn support(&self) -> f64 {
        3.0 * self.h
    }
    #[inline(always)]
    fn w_at<N: Num>(&self, r: N) -> N {
        let q = r * r.lit(self.inv_h);
        let z = r.lit(0.0);
        let (a, b, c) = (
            (r.lit(3.0) - q).max(z),
            (r.lit(2.0) - q).max(z),
            (r.lit(1.0) - q).max(z),
        );
        r.lit(self.sigma) * (pow4(a) * a - r.lit(6.0) * pow4(b) * b + r.lit(15.0) * pow4(c) * c)
    }
    #[inline(always)]
    fn dw_dr_at<N: Num>(&self, r: N) -> N {
        let q = r * r.lit(self.inv_h);
        let z = r.lit(0.0);
        let (a, b, c) = (
            (r.lit(3.0) - q).max(z),
            (r.lit(2.0) - q).max(z),
            (r.lit(1.0) - q).max(z),
        );
        r.lit(self.sigma * self.inv_h)
            * (r.lit(-5.0) * pow4(a) + r.lit(30.0) * pow4(b) - r.lit(75.0) * pow4(c))
    }
    fn radial_polynomial(&self) -> RadialPolynomial {
        let outer = truncated_power(3.0, 5);
        let middle = combine(&[(1.0, outer.clone()), (-6.0, truncated_power(2.0, 5))]);
        let inner = combine(&[(1.0, middle.clone()), (15.0, truncated_power(1.0, 5))]);
        RadialPolynomial::from_q(
            self.sigma,
            self.h,
            &[0.0, 1.0, 2.0, 3.0],
            &[inner, middle, outer],
        )
    }
}

#[inline(always)]
fn pow4<N: Num>(x: N) -> N {
    let x2 = x * x;
    x2 * x2
}

/// The kernel a scene chooses.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum KernelKind {
    /// [`CubicSpline`], support 2h (the paper's).
    #[default]
    CubicSpline,
    /// [`WendlandC2`], support 2h.
    WendlandC2,
    /// [`QuinticSpline`], support 3h.
    QuinticSpline,
}

impl KernelKind {
    /// Every kernel, in a fixed order.
    pub const ALL: [KernelKind; 3] = [
        KernelKind::CubicSpline,
        KernelKind::WendlandC2,
        KernelKind::QuinticSpline,
    ];

    /// Support radius in units of `h` (2 or 3).
    pub fn support_factor(self) -> f64 {
        match self {
            KernelKind::CubicSpline | KernelKind::WendlandC2 => 2.0,
            KernelKind::QuinticSpline => 3.0,
        }
    }

    /// The range of `h/dx` over which this kernel's lattice sum
    /// `Σ_j (m_j/ρ_j) W_ij` stays within 1% of one on a square lattice
    /// (checked by the tests; Wendland C2 needs more neighbours than the
    /// splines), capped at 2.5 where the neighbour count, hence the cost,
    /// grows with no gain. Scenes are held to it.
    pub fn h_over_dx_range(self) -> (f64, f64) {
        match self {
            KernelKind::CubicSpline => (0.9, 2.5),
            KernelKind::WendlandC2 => (1.4, 2.5),
            KernelKind::QuinticSpline => (0.8, 2.5),
        }
    }

    /// The name used in scenes.
    pub fn name(self) -> &'static str {
        match self {
            KernelKind::CubicSpline => "cubic_spline",
            KernelKind::WendlandC2 => "wendland_c2",
            KernelKind::QuinticSpline => "quintic_spline",
        }
    }
}

/// Runs `$body` with `$k` bound to the concrete kernel of `$kind` for
/// smoothing length `$h`, so the body is compiled once per kernel.
///
/// ```
/// use sph_core::{with_kernel, Kernel, KernelKind};
/// let support = with_kernel!(KernelKind::QuinticSpline, 0.1, |k| k.support());
/// assert!((support - 0.3).abs() < 1e-15);
/// ```
#[macro_export]
macro_rules! with_kernel {
    ($kind:expr, $h:expr, |$k:ident| $body:expr) => {
        match $kind {
            $crate::KernelKind::CubicSpline => {
                let $k = $crate::CubicSpline::new($h);
                $body
            }
            $crate::KernelKind::WendlandC2 => {
                let $k = $crate::WendlandC2::new($h);
                $body
            }
            $crate::KernelKind::QuinticSpline => {
                let $k = $crate::QuinticSpline::new($h);
                $body
            }
        }
    };
}
