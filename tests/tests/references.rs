//! References resolved from the scene's own walls, errors taken at the
//! particles, and wall loads that balance the driving force.
//!
//! Each reported error is checked against one computed here, from the
//! particles' positions in `particles.csv` and the analytic formula written
//! out again in this file.

use sph_run::Scene;
use sph_run::Status;
use sph_tests::{case, run};
use std::f64::consts::PI;
use std::path::Path;

/// `(x, y, vx, p)` of every particle in `particles.csv`, by column name.
fn particles(out: &Path) -> Vec<(f64, f64, f64, f64)> {
    let text = std::fs::read_to_string(out.join("particles.csv")).unwrap();
    let mut lines = text.lines();
    let head: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |name: &str| head.iter().position(|h| *h == name).unwrap();
    let (x, y, vx, p) = (col("x"), col("y"), col("vx"), col("p"));
    lines
        .map(|l| {
            let v: Vec<f64> = l.split(',').map(|c| c.parse().unwrap()).collect();
            (v[x], v[y], v[vx], v[p])
        })
        .collect()
}

/// Plane channel flow from rest between walls at `s = 0` (speed `u0`) and
/// `s = l` (speed `u1`), body force `f`, at time `t`.
fn channel(s: f64, t: f64, l: f64, f: f64, nu: f64, u0: f64, u1: f64) -> f64 {
    let mut u = u0 + (u1 - u0) * s / l + f * s * (l - s) / (2.0 * nu);
    for n in 1..2000 {
        let k = n as f64;
        let decay = (-k * k * PI * PI * nu * t / (l * l)).exp();
        let sine = (k * PI * s / l).sin();
        // Poiseuille part (odd modes) and Couette part.
        if n % 2 == 1 {
            u -= 4.0 * f * l * l / (nu * PI.powi(3) * k.powi(3)) * sine * decay;
        }
        let sign = if n % 2 == 0 { 1.0 } else { -1.0 };
        u -= 2.0 * (u0 - sign * u1) / (k * PI) * sine * decay;
    }
    u
}

fn rms(e: &[f64]) -> f64 {
    (e.iter().map(|x| x * x).sum::<f64>() / e.len() as f64).sqrt()
}

/// A 1 mm channel whose walls sit at `y0` and `y0 + 1 mm` inside a domain
/// taller on both sides, with the walls sliding at `u0` and `u1`.
fn offset_channel(y0: f64, force: f64, u0: f64, u1: f64, reference: &str) -> Scene {
    let y1 = y0 + 1e-3;
    let text = format!(
        r#"Scene(
    name: "offset",
    domain: DomainSpec(min: (0.0, {lo}), max: (0.001, {hi}), periodic: (true, false)),
    fluid: [Region(min: (0.0, {y0}), max: (0.001, {y1}))],
    resolution: particles(300),
    material: Material(rho0: 1000.0, sound_speed: 0.01, gamma: 7.0),
    viscosity: laminar(nu: 1e-6),
    density: continuity,
    body_force: ({force}, 0.0),
    walls: [
        WallSpec(shape: plane(point: (0.0, {y0}), normal: (0.0, 1.0)), velocity: ({u0}, 0.0)),
        WallSpec(shape: plane(point: (0.0, {y1}), normal: (0.0, -1.0)), velocity: ({u1}, 0.0)),
    ],
    wall_model: mirror,
    time: TimeSpec(end: 1.0),
    probes: ProbeSpec(error_times: [0.1]),
    reference: {reference},
)"#,
        lo = y0 - 7e-4,
        hi = y1 + 4e-4,
    );
    Scene::load(&text, "offset.ron", &[]).expect("a valid scene")
}

#[test]
fn channel_references_follow_walls_placed_anywhere() {
    // (what, lower wall height, force, lower and upper wall speeds, name)
    let cases = [
        (
            "Poiseuille, walls inside a taller domain",
            2e-3,
            1e-4,
            0.0,
            0.0,
            "poiseuille",
        ),
        (
            "Couette, both walls moving",
            -1.5e-3,
            0.0,
            -0.5e-5,
            1e-5,
            "couette",
        ),
        ("Couette-Poiseuille", 0.3e-3, 1e-4, 0.0, 1e-5, "poiseuille"),
    ];
    for (what, y0, f, u0, u1, name) in cases {
        let scene = offset_channel(y0, f, u0, u1, name);
        let (s, out) = run(&scene, &format!("ref-{name}-{y0}"));
        assert_eq!(s.status, Status::Completed, "{what}");
        let e = s.reference_errors.clone().expect("a reference");
        // The steady scale: the largest |u| of the steady profile.
        let steady: Vec<f64> = (0..=1000)
            .map(|k| channel(1e-3 * k as f64 / 1000.0, 1e9, 1e-3, f, 1e-6, u0, u1).abs())
            .collect();
        let scale = steady.iter().copied().fold(0.0, f64::max);
        assert!(
            (e.scale / scale - 1.0).abs() < 1e-3,
            "{what}: scale {} vs {scale}",
            e.scale
        );
        let errs: Vec<f64> = particles(&out)
            .iter()
            .map(|&(_, y, vx, _)| vx - channel(y - y0, s.end_time, 1e-3, f, 1e-6, u0, u1))
            .collect();
        let mine = rms(&errs) / scale;
        assert_eq!(e.particles, errs.len(), "{what}");
        assert!(
            (e.l2 / mine - 1.0).abs() < 0.01,
            "{what}: reported L2 {} against {mine} computed here",
            e.l2
        );
        // And the flow itself is right: mirror walls at ~300 particles.
        assert!(e.l2 < 0.01, "{what}: L2 {}", e.l2);
        // The transient error is given against both scales.
        let t = &s.reference_errors_at[0];
        assert!(t.scale_at_time <= t.scale * (1.0 + 1e-9), "{what}: {t:?}");
        let same_rms = t.l2_at_time * t.scale_at_time / (t.l2 * t.scale);
        assert!((same_rms - 1.0).abs() < 1e-12, "{what}: {t:?}");
        let _ = std::fs::remove_dir_all(out);
    }
}

#[test]
fn hydrostatic_reference_takes_the_depth_from_the_floor() {
    // A tank whose floor is at y = 0.05 m, filled 0.1 m deep.
    let text = r#"Scene(
    name: "raised-tank",
    domain: DomainSpec(min: (-0.01, 0.04), max: (0.11, 0.21), periodic: (false, false)),
    fluid: [Region(min: (0.0, 0.05), max: (0.1, 0.15))],
    resolution: particles(400),
    material: Material(rho0: 1000.0, sound_speed: 10.0, gamma: 7.0),
    viscosity: artificial(alpha: 0.1, beta: 0.0),
    density: continuity,
    body_force: (0.0, -9.81),
    walls: [WallSpec(shape: box(min: (0.0, 0.05), max: (0.1, 0.2)))],
    wall_model: dummy,
    time: TimeSpec(end: 0.3),
    probes: ProbeSpec(slab: 0.5, centre_band: 0.2),
    reference: hydrostatic,
)"#;
    let scene = Scene::load(text, "tank.ron", &[]).unwrap();
    let (s, out) = run(&scene, "raised-tank");
    let e = s.reference_errors.clone().expect("a reference");
    let depth_pressure = 1000.0 * 9.81 * 0.1;
    assert!(
        (e.scale / depth_pressure - 1.0).abs() < 1e-12,
        "scale {}",
        e.scale
    );
    let below = 0.15 - 2.0 * s.derived.h;
    let errs: Vec<f64> = particles(&out)
        .iter()
        .filter(|p| p.1 < below)
        .map(|&(_, y, _, p)| p - 1000.0 * 9.81 * (0.15 - y))
        .collect();
    let mine = rms(&errs) / depth_pressure;
    assert_eq!(e.particles, errs.len());
    assert!(
        (e.l2 / mine - 1.0).abs() < 0.01,
        "reported {} against {mine}",
        e.l2
    );
    assert!(e.l2 < 0.01, "L2 {}", e.l2);
    let _ = std::fs::remove_dir_all(out);
}

#[test]
fn wall_loads_balance_the_body_force_in_a_steady_channel() {
    // In a steady periodic channel the liquid's momentum does not change,
    // and its pair forces cancel in pairs, so the loads it puts on the two
    // walls add up to the body force on it, M g, whatever the wall model.
    // Measured at 289 particles, t = 1 s, mean of the last tenth: within
    // 0.01% under models 2 and 3; the penalty model's friction, capped per
    // step as the step applies it, within 0.5%.
    for wall in ["penalty", "mirror", "dummy"] {
        let mut o = vec![
            "resolution.particles=300".to_string(),
            format!("wall_model={wall}"),
            "probes.error_times=[]".into(),
        ];
        if wall == "penalty" {
            o.push("material.background_pressure=0.001".into());
        }
        let o: Vec<&str> = o.iter().map(String::as_str).collect();
        let scene = case("poiseuille", &o);
        let (s, out) = run(&scene, &format!("balance-{wall}"));
        let drive = 1000.0 * 1e-3 * 1e-3 * 1e-4;
        let fx: f64 = s
            .wall_loads
            .iter()
            .map(|w| w.mean_last_tenth.force[0])
            .sum();
        let fy: f64 = s
            .wall_loads
            .iter()
            .map(|w| w.mean_last_tenth.force[1])
            .sum();
        assert!(
            (fx / drive - 1.0).abs() < 0.005,
            "{wall}: walls carry {fx}, drive {drive}"
        );
        assert!(fy.abs() < 0.005 * drive, "{wall}: net normal load {fy}");
        // The series is written, one row per wall and sample.
        let text = std::fs::read_to_string(out.join("wall_forces.csv")).unwrap();
        assert!(text.starts_with("t,wall,fx,fy,torque,impulse_x,impulse_y,angular_impulse\n"));
        assert!(text.lines().count() > 2 * 300, "{wall}");
        let _ = std::fs::remove_dir_all(out);
    }
}

#[test]
fn wall_torques_and_force_coefficients_follow_their_definitions() {
    // The same run with the upper wall's torque taken about two points:
    // τ(c1) − τ(c2) = (c2 − c1) × F for the same force F.
    let base = [
        "resolution.particles=300",
        "time.end=0.2",
        "probes.error_times=[]",
        "probes.reference_speed=1.25e-5",
        "probes.reference_length=1e-3",
    ];
    let mut with_centre = base.to_vec();
    with_centre.push("walls.1.torque_centre=(0.0005, 0.002)");
    let (a, out_a) = run(&case("poiseuille", &base), "torque-a");
    let (b, out_b) = run(&case("poiseuille", &with_centre), "torque-b");
    let (la, lb) = (&a.wall_loads[1].last, &b.wall_loads[1].last);
    assert_eq!(la.force, lb.force);
    let (dx, dy) = (0.0005, 0.002);
    let expect = la.torque - (dx * lb.force[1] - dy * lb.force[0]);
    assert!(
        (lb.torque - expect).abs() <= 1e-9 * (dy * la.force[0].abs()),
        "{} vs {expect}",
        lb.torque
    );
    // The coefficients are the mean load over ½ ρ0 U² L.
    let q = 0.5 * 1000.0 * 1.25e-5 * 1.25e-5 * 1e-3;
    for w in &a.wall_loads {
        let m = &w.mean_last_tenth;
        assert_eq!(w.drag_coefficient, Some(m.force[0] / q));
        assert_eq!(w.lift_coefficient, Some(m.force[1] / q));
    }
    let _ = std::fs::remove_dir_all(out_a);
    let _ = std::fs::remove_dir_all(out_b);
}
