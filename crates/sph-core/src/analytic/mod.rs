//! Analytic reference flows (`docs/model.md` §5) for validating runs.

mod cavity;
mod channel;
mod cylinder_array;
mod hydrostatic;
mod stokes_plate;
mod taylor_couette;
mod taylor_green;

pub use cavity::*;
pub use channel::*;
pub use cylinder_array::*;
pub use hydrostatic::*;
pub use stokes_plate::*;
pub use taylor_couette::*;
pub use taylor_green::*;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn square_array_drag_is_the_table_at_its_points_and_the_expansion_when_dilute() {
        for &(c, k) in &SANGANI_ACRIVOS_SQUARE[..4] {
            let got = square_array_drag(c).unwrap();
            assert!((got / k - 1.0).abs() < 1e-12, "{c}: {got} vs {k}");
        }
        // The expansion agrees with the table to 0.1% where it is dilute.
        for &(c, k) in &SANGANI_ACRIVOS_SQUARE[..2] {
            assert!((square_array_drag_series(c) / k - 1.0).abs() < 1e-3);
        }
        // Dilute limit: the table's ratio to the expansion tends to one.
        let c = 0.01;
        assert!((square_array_drag(c).unwrap() / square_array_drag_series(c) - 1.0).abs() < 1e-4);
        // Monotone between the points, and refused beyond the range.
        let mut last = 0.0;
        for i in 1..=300 {
            let k = square_array_drag(i as f64 * 1e-3).unwrap();
            assert!(k > last);
            last = k;
        }
        assert!(square_array_drag(0.31).is_none() && square_array_drag(0.0).is_none());
        let a = CylinderArray {
            cell: 2.0,
            radius: (0.1f64 * 4.0 / std::f64::consts::PI).sqrt(),
            force: 3.0,
            nu: 0.5,
        };
        assert!((a.solid_fraction() - 0.1).abs() < 1e-14);
        let u = a.superficial_velocity();
        assert!((u - 3.0 * 4.0 / (0.5 * 24.83)).abs() < 1e-12);
        assert!((a.implied_drag_coefficient(u) - 24.83).abs() < 1e-12);
    }

    #[test]
    fn stokes_plate_meets_its_walls_and_the_diffusion_equation() {
        let s = StokesPlate {
            amplitude: 2.0,
            omega: 3.0,
            phase: 0.4,
            depth: 1.5,
            nu: 0.2,
        };
        for t in [0.0, 0.7, 2.0] {
            assert!((s.velocity(0.0, t) - 2.0 * (3.0 * t + 0.4).sin()).abs() < 1e-12);
            assert!(s.velocity(1.5, t).abs() < 1e-12);
        }
        // u_t = ν u_yy at interior points.
        let (y, t, e) = (0.6, 1.1, 1e-3);
        let ut = (s.velocity(y, t + e) - s.velocity(y, t - e)) / (2.0 * e);
        let uyy = (s.velocity(y + e, t) - 2.0 * s.velocity(y, t) + s.velocity(y - e, t)) / (e * e);
        assert!((ut - 0.2 * uyy).abs() < 1e-5 * ut.abs().max(1.0));
        // Deep channel: the semi-infinite solution.
        let deep = StokesPlate { depth: 100.0, ..s };
        let d = deep.penetration();
        let semi = 2.0 * (-0.3 / d).exp() * (3.0 * 0.9 + 0.4 - 0.3 / d).sin();
        assert!((deep.velocity(0.3, 0.9) - semi).abs() < 1e-12);
    }

    #[test]
    fn taylor_couette_meets_both_circles_and_the_momentum_balance() {
        let tc = TaylorCouette {
            inner: 0.5,
            outer: 2.0,
            omega_inner: 3.0,
            omega_outer: -1.0,
            nu: 0.1,
        };
        assert!((tc.speed(0.5) - 1.5).abs() < 1e-14);
        assert!((tc.speed(2.0) + 2.0).abs() < 1e-14);
        // The azimuthal momentum balance: d/dr (1/r d(r u)/dr) = 0.
        let q = |r: f64| {
            let h = 1e-4;
            let ru = |r: f64| r * tc.speed(r);
            ((ru(r + h) - ru(r - h)) / (2.0 * h)) / r
        };
        for r in [0.7, 1.1, 1.6] {
            let h = 1e-3;
            assert!(((q(r + h) - q(r - h)) / (2.0 * h)).abs() < 1e-5);
        }
        let v = tc.velocity(0.0, 1.0);
        assert!((v[0] + tc.speed(1.0)).abs() < 1e-14 && v[1] == 0.0);
    }

    #[test]
    fn taylor_green_is_divergence_free_and_decays_at_its_rate() {
        let tg = TaylorGreen {
            speed: 2.0,
            length: 0.5,
            nu: 1e-3,
            rho0: 1000.0,
        };
        // Central differences of the velocity: the divergence vanishes to
        // the differences' truncation, the vorticity equation holds.
        let e = 1e-6;
        for &(x, y) in &[(0.1, 0.2), (0.37, 0.05), (0.25, 0.4)] {
            let du = tg.velocity(x + e, y, 0.0)[0] - tg.velocity(x - e, y, 0.0)[0];
            let dv = tg.velocity(x, y + e, 0.0)[1] - tg.velocity(x, y - e, 0.0)[1];
            assert!(((du + dv) / (2.0 * e)).abs() < 1e-6);
        }
        let t = 3.0;
        let ratio = tg.speed_at(t).powi(2) / tg.speed.powi(2);
        let exact = (-16.0 * std::f64::consts::PI.powi(2) * tg.nu * t / 0.25).exp();
        assert!((ratio - exact).abs() < 1e-14);
    }

    #[test]
    fn poiseuille_morris_benchmark() {
        let p = Poiseuille {
            width: 1e-3,
            force: 1e-4,
            nu: 1e-6,
        };
        assert!((p.peak() - 1.25e-5).abs() < 1e-18);
        assert!((p.reynolds() - 1.25e-2).abs() < 1e-15);
        // Starts at rest, ends steady.
        for y in [0.1e-3, 0.5e-3, 0.77e-3] {
            assert!(p.transient(y, 0.0).abs() < 1e-12 * p.peak());
            assert!((p.transient(y, 10.0) - p.steady(y)).abs() < 1e-12 * p.peak());
        }
        // Slowest mode: centre within 2% after about 0.4 L²/ν (`docs/model.md` §5).
        let ts = p.settling_time(0.02) / p.time_scale();
        assert!((0.35..0.45).contains(&ts), "{ts}");
    }

    #[test]
    fn hydrostatic_and_couette_settling() {
        let h = Hydrostatic {
            rho0: 1000.0,
            g: 9.81,
            top: 0.5,
            floor: 0.1,
            background: 7.0,
        };
        assert!((h.pressure(0.0) - (4905.0 + 7.0)).abs() < 1e-9);
        assert_eq!(h.pressure(0.6), 7.0);
        assert!((h.floor_pressure() - 1000.0 * 9.81 * 0.4).abs() < 1e-9);
        let c = Couette {
            width: 1e-3,
            lid_speed: 2e-5,
            nu: 1e-6,
        };
        let t = c.settling_time(0.02);
        // Past it the centre stays within 2% of U/2; just before, it is not.
        assert!((c.transient(0.5e-3, 1.01 * t) / 1e-5 - 1.0).abs() < 0.02);
        assert!((c.transient(0.5e-3, 0.99 * t) / 1e-5 - 1.0).abs() > 0.02);
    }

    #[test]
    fn couette_limits() {
        let c = Couette {
            width: 1e-3,
            lid_speed: 2e-5,
            nu: 1e-6,
        };
        assert!((c.transient(0.5e-3, 10.0) - 1e-5).abs() < 1e-15);
        assert!(c.transient(0.5e-3, 1e-6).abs() < 1e-7);
    }

    #[test]
    fn channel_flow_reduces_to_couette_and_poiseuille() {
        let (l, nu) = (1e-3, 1e-6);
        let c = Couette {
            width: l,
            lid_speed: 2e-5,
            nu,
        };
        let g = ChannelFlow {
            width: l,
            force: 0.0,
            nu,
            lower: 0.0,
            upper: 2e-5,
        };
        let p = Poiseuille {
            width: l,
            force: 1e-4,
            nu,
        };
        let gp = ChannelFlow {
            force: 1e-4,
            upper: 0.0,
            ..g
        };
        for t in [0.01, 0.1, 0.5] {
            for y in [0.1e-3, 0.5e-3, 0.9e-3] {
                assert!((g.transient(y, t) - c.transient(y, t)).abs() < 1e-12 * 2e-5);
                assert!((gp.transient(y, t) - p.transient(y, t)).abs() < 1e-12 * p.peak());
            }
        }
        assert!((gp.steady_scale() - p.peak()).abs() < 1e-15);
        assert_eq!(g.steady_scale(), 2e-5);
    }

    #[test]
    fn channel_flow_with_both_walls_moving() {
        // Walls at U0 and U1: the steady profile is linear between them, the
        // flow starts at rest inside and meets the walls' speeds at the walls.
        let f = ChannelFlow {
            width: 2.0,
            force: 0.0,
            nu: 0.5,
            lower: -1.0,
            upper: 3.0,
        };
        assert!((f.steady(1.0) - 1.0).abs() < 1e-15);
        assert!((f.transient(1.0, 100.0) - 1.0).abs() < 1e-12);
        assert!(f.transient(1.0, 1e-4).abs() < 1e-3);
        assert!((f.transient(0.0, 0.3) + 1.0).abs() < 1e-12);
        assert!((f.transient(2.0, 0.3) - 3.0).abs() < 1e-9);
        // The transient satisfies the diffusion equation: a finite-difference
        // check of u_t = ν u_yy at one interior point.
        let (y, t, e) = (0.7, 0.2, 1e-4);
        let ut = (f.transient(y, t + e) - f.transient(y, t - e)) / (2.0 * e);
        let uyy =
            (f.transient(y + e, t) - 2.0 * f.transient(y, t) + f.transient(y - e, t)) / (e * e);
        assert!(
            (ut - 0.5 * uyy).abs() < 1e-4 * ut.abs().max(1.0),
            "{ut} {uyy}"
        );
        assert_eq!(f.steady_scale(), 3.0);
    }
}
