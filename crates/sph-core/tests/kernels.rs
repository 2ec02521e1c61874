//! Kernel properties that mathematics fixes.

use sph_core::{CubicSpline, Kernel, KernelKind, QuinticSpline, WendlandC2, with_kernel};
use std::f64::consts::PI;

/// `∫ f(r) dr` over `[a, b]` by composite Simpson with `n` (even) intervals.
fn simpson(f: impl Fn(f64) -> f64, a: f64, b: f64, n: usize) -> f64 {
    let h = (b - a) / n as f64;
    let mut s = f(a) + f(b);
    for k in 1..n {
        s += f(a + k as f64 * h) * if k % 2 == 1 { 4.0 } else { 2.0 };
    }
    s * h / 3.0
}

/// `∫ W dA = 2π ∫ W(r) r dr`, split at the kernel's breakpoints (multiples
/// of h) where it is only piecewise smooth.
fn area_integral<K: Kernel>(k: &K) -> f64 {
    let h = k.h();
    let pieces = (k.support() / h).round() as usize;
    (0..pieces)
        .map(|p| {
            simpson(
                |r| 2.0 * PI * r * k.w(r),
                p as f64 * h,
                (p + 1) as f64 * h,
                2000,
            )
        })
        .sum()
}

#[test]
fn normalised_to_one() {
    for h in [1e-3, 0.37, 2.0] {
        for kind in KernelKind::ALL {
            let total = with_kernel!(kind, h, |k| area_integral(&k));
            assert!((total - 1.0).abs() < 1e-6, "{kind:?} h={h}: {total}");
        }
    }
}

/// `Σ_j (m_j/ρ_j) W_ij = dx² Σ_j W(|x_i − x_j|)` on an unbounded square
/// lattice, for the particle at the origin.
fn lattice_sum<K: Kernel>(k: &K, dx: f64) -> f64 {
    let n = (k.support() / dx).ceil() as i64 + 1;
    let mut s = 0.0;
    for a in -n..=n {
        for b in -n..=n {
            let r = dx * ((a * a + b * b) as f64).sqrt();
            s += k.w(r);
        }
    }
    s * dx * dx
}

#[test]
fn lattice_sum_is_one_over_the_supported_range() {
    let dx = 0.01;
    for kind in KernelKind::ALL {
        let (lo, hi) = kind.h_over_dx_range();
        let steps = 40;
        for s in 0..=steps {
            let ratio = lo + (hi - lo) * s as f64 / steps as f64;
            let sum = with_kernel!(kind, ratio * dx, |k| lattice_sum(&k, dx));
            assert!((sum - 1.0).abs() < 1e-2, "{kind:?} h/dx={ratio}: {sum}");
        }
    }
}

#[test]
fn zero_at_and_beyond_support() {
    for kind in KernelKind::ALL {
        with_kernel!(kind, 0.5, |k| {
            let s = k.support();
            for r in [s, s * (1.0 + 1e-12), 1.5 * s, 1e6] {
                assert_eq!(k.w(r), 0.0, "{kind:?} r={r}");
                assert_eq!(k.dw_dr(r), 0.0, "{kind:?} r={r}");
            }
            // And it approaches zero continuously.
            assert!(k.w(s * (1.0 - 1e-6)) < 1e-12 * k.w0());
        });
    }
}

#[test]
fn gradient_is_the_derivative() {
    for kind in KernelKind::ALL {
        with_kernel!(kind, 0.2, |k| {
            let eps = 1e-7;
            let n = 500;
            for s in 1..n {
                let r = k.support() * s as f64 / n as f64;
                let fd = (k.w(r + eps) - k.w(r - eps)) / (2.0 * eps);
                let scale = k.w0() / k.h();
                assert!(
                    (k.dw_dr(r) - fd).abs() < 1e-6 * scale,
                    "{kind:?} r={r}: {} vs {fd}",
                    k.dw_dr(r)
                );
            }
            // The vector gradient is dW/dr along r_ij.
            let rij = glam::DVec2::new(0.03, -0.04);
            let g = k.grad(rij, rij.length());
            assert!((g - rij / 0.05 * k.dw_dr(0.05)).length() < 1e-12 * k.w0());
            assert_eq!(k.grad(glam::DVec2::ZERO, 0.0), glam::DVec2::ZERO);
        });
    }
}

#[test]
fn monotone_decreasing() {
    for kind in KernelKind::ALL {
        with_kernel!(kind, 1.0, |k| {
            let n = 10_000;
            let mut prev = k.w(0.0);
            for s in 1..=n {
                let r = k.support() * s as f64 / n as f64;
                let w = k.w(r);
                assert!(w <= prev, "{kind:?} increases at r={r}");
                assert!(k.dw_dr(r) <= 0.0);
                prev = w;
            }
        });
    }
}

#[test]
fn paper_cubic_spline_values() {
    // Hand values of the paper's kernel: σ = 10/(7πh²).
    let k = CubicSpline::new(1.0);
    let sigma = 10.0 / (7.0 * PI);
    assert!((k.w(0.0) - sigma).abs() < 1e-15);
    assert!((k.w(1.0) - 0.25 * sigma).abs() < 1e-15);
    assert!((k.w(1.5) - sigma * 0.25 * 0.125).abs() < 1e-15);
    let w = WendlandC2::new(1.0);
    assert!((w.w(0.0) - 7.0 / (4.0 * PI)).abs() < 1e-15);
    let q = QuinticSpline::new(1.0);
    assert!((q.w(0.0) - 7.0 / (478.0 * PI) * (243.0 - 192.0 + 15.0)).abs() < 1e-15);
}
