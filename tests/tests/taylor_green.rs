//! The Taylor–Green vortex: a doubly periodic flow without walls, started
//! from the exact solution, decays at the analytic rate and converges to it
//! with resolution.
//!
//! The run's reported decay rate and field error are checked against values
//! computed here from `timeseries.csv` and `particles.csv` with the formula
//! written out again.

use sph_tests::{case, columns, run};
use std::f64::consts::PI;

#[test]
fn the_vortex_decays_at_its_analytic_rate_and_converges() {
    // U = 1, L = 1, ν = 0.01: energy rate 16π²ν.
    let rate = 16.0 * PI * PI * 0.01;
    let mut errors = Vec::new();
    for n in [900, 2500] {
        let scene = case("taylor_green", &[&format!("resolution.particles={n}")]);
        let (s, out) = run(&scene, &format!("tg{n}"));
        let d = s.decay.expect("a decay fit");
        // The fit, redone from the time series.
        let c = columns(&out.join("timeseries.csv"), &["t", "kinetic_energy"]);
        let (t, e): (Vec<f64>, Vec<f64>) = (c[0].clone(), c[1].iter().map(|e| e.ln()).collect());
        let k = t.len() as f64;
        let (mt, me) = (t.iter().sum::<f64>() / k, e.iter().sum::<f64>() / k);
        let stt: f64 = t.iter().map(|t| (t - mt).powi(2)).sum();
        let ste: f64 = t.iter().zip(&e).map(|(t, e)| (t - mt) * (e - me)).sum();
        let fitted = -ste / stt;
        assert!(
            (fitted - d.rate).abs() < 1e-9 * rate,
            "{fitted} vs {}",
            d.rate
        );
        assert!((d.expected_rate - rate).abs() < 1e-12 * rate);
        // The velocity field at the end against the formula.
        let p = columns(&out.join("particles.csv"), &["x", "y", "vx", "vy"]);
        let a = (-0.5 * rate * s.end_time).exp();
        let mut se = 0.0;
        for (((x, y), vx), vy) in p[0].iter().zip(&p[1]).zip(&p[2]).zip(&p[3]) {
            let (x, y) = (2.0 * PI * x, 2.0 * PI * y);
            let (u, v) = (a * x.sin() * y.cos(), -a * x.cos() * y.sin());
            se += (vx - u).powi(2) + (vy - v).powi(2);
        }
        let l2 = (se / p[0].len() as f64).sqrt() / a;
        let reported = s.reference_errors.as_ref().unwrap().l2_at_time;
        assert!((l2 - reported).abs() < 1e-6, "{l2} vs {reported}");
        errors.push((d.relative_error.abs(), l2));
    }
    // The target: the decay rate within 0.5% at 2,500 particles, and both
    // errors smaller than at 900 (first order in the spacing or better).
    let ((r900, l900), (r2500, l2500)) = (errors[0], errors[1]);
    assert!(r2500 < 0.005, "decay rate error {r2500} at 2,500 particles");
    assert!(r2500 < r900 && l2500 < l900, "no convergence: {errors:?}");
    assert!(l2500 < 0.015, "velocity L2 {l2500} at 2,500 particles");
}

#[test]
fn the_taylor_correction_brings_the_shifted_field_closer() {
    // With `taylor: true` a shifted particle takes the field's velocity at
    // its new place to first order instead of carrying its own across the
    // streamlines; at the case's coefficient the field at the end is
    // closer to the exact one (1.98% → 1.78% measured at 900 particles).
    let field_error = |taylor: bool| {
        let shifting = format!(
            r#"particle_shifting={{"fickian":{{"coefficient":30,"max_shift":0.2,"taylor":{taylor}}}}}"#
        );
        let scene = case("taylor_green", &["resolution.particles=900", &shifting]);
        let (s, _) = run(&scene, &format!("tg-taylor-{taylor}"));
        s.reference_errors.expect("a reference").l2_at_time
    };
    let (plain, carried) = (field_error(false), field_error(true));
    eprintln!("velocity L2 at the end: {plain:.3e} carried unchanged, {carried:.3e} corrected");
    assert!(carried < 0.95 * plain, "{carried} against {plain}");
}
