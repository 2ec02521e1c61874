//! Circular Couette flow between two concentric circles, the inner one
//! turning: the steady azimuthal velocity `u_θ = A r + B/r` checks a
//! turning wall's surface velocity `ω × (x − c)` under dummy walls, curved
//! walls on both sides of the liquid, and the radial profile.
//!
//! The error is recomputed here from `particles.csv` with the solution
//! written out again, and the torque the liquid puts on the outer (fixed)
//! circle is checked against `4π μ B` per unit depth.

use sph_run::Status;
use sph_tests::{case, columns, run};
use std::f64::consts::PI;

const R1: f64 = 5e-4;
const R2: f64 = 1e-3;
const OMEGA: f64 = 0.05;
const MU: f64 = 1e-3;

fn coefficients() -> (f64, f64) {
    let d = R2 * R2 - R1 * R1;
    (-OMEGA * R1 * R1 / d, OMEGA * R1 * R1 * R2 * R2 / d)
}

fn u_theta(r: f64) -> f64 {
    let (a, b) = coefficients();
    a * r + b / r
}

#[test]
fn the_turning_inner_circle_drives_the_analytic_profile_and_converges() {
    let scale = OMEGA * R1;
    let mut errors = Vec::new();
    for n in [1000, 3000] {
        let scene = case(
            "taylor_couette",
            &[
                &format!("resolution.particles={n}"),
                "output.particles=true",
            ],
        );
        let (s, out) = run(&scene, &format!("tc{n}"));
        assert_eq!(s.status, Status::Completed);
        assert_eq!(s.particles_outside, 0);
        let r = s
            .reference_errors
            .clone()
            .expect("errors against the reference");
        assert!((r.scale - scale).abs() < 1e-12 * scale);
        // The field error, recomputed.
        let p = columns(&out.join("particles.csv"), &["x", "y", "vx", "vy"]);
        let mut se = 0.0;
        for (((x, y), vx), vy) in p[0].iter().zip(&p[1]).zip(&p[2]).zip(&p[3]) {
            let rr = x.hypot(*y);
            let u = u_theta(rr) / rr;
            se += (vx + u * y).powi(2) + (vy - u * x).powi(2);
        }
        let l2 = (se / p[0].len() as f64).sqrt() / scale;
        assert!((l2 - r.l2).abs() < 1e-9 * r.l2, "{l2} vs {}", r.l2);
        // The profile is binned over the radius and carries the solution.
        let prof = columns(&out.join("profile.csv"), &["r", "u_mean", "u_analytic"]);
        for (rr, ua) in prof[0].iter().zip(&prof[2]) {
            assert!(*rr > R1 && *rr < R2);
            assert!((ua - u_theta(*rr)).abs() < 1e-12 * scale);
        }
        // The outer circle's torque against 4π μ B (the liquid turns it
        // the way the inner circle turns).
        let (_, b) = coefficients();
        let torque = 4.0 * PI * MU * b;
        let outer = s.wall_loads[1].mean_last_tenth.torque;
        assert!(
            ((outer - torque) / torque).abs() < 0.03,
            "torque {outer} vs {torque}"
        );
        errors.push(r.l2);
    }
    // 0.64% and 0.49% measured: the error falls with resolution and is
    // within the 0.5% the flow is held to at 3,000 particles, to a tenth.
    assert!(errors[1] < 0.85 * errors[0], "{errors:?}");
    assert!(errors[1] < 0.0055, "{errors:?}");
}
