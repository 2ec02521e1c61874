//! Runs checked against analytic flows (MODEL.md §5) at resolutions CI can
//! afford, for each wall model, with laminar viscosity.
//!
//! The bounds come from the table measured at these resolutions (README,
//! "Validation"): each is about twice the measured error, and every one is
//! within the targets (3% at ~300 particles, 2% for the transient
//! and the hydrostatic pressure).

use sph_tests::{case, run};

/// The overrides that select a wall model on the Poiseuille and Couette
/// cases (model 1's friction needs the background pressure as its load).
fn model(name: &str) -> Vec<&'static str> {
    match name {
        "penalty" => vec!["wall_model=penalty", "material.background_pressure=0.001"],
        "mirror" => vec!["wall_model=mirror"],
        "dummy" => vec!["wall_model=dummy"],
        _ => unreachable!(),
    }
}

#[test]
fn every_wall_model_gives_the_poiseuille_and_couette_profiles_at_300_particles() {
    // Measured at 289 particles, L2 of the analytic scale at t = 1 s:
    //   Poiseuille: penalty 1.10%, mirror 0.51%, dummy 0.68%
    //   Couette:    penalty 1.59%, mirror 0.0004%, dummy 0.032%
    // Transient (t = 0.1, 0.2, 0.4 s) under 1.1% for models 2 and 3.
    let table = [
        ("poiseuille", "penalty", 0.025),
        ("poiseuille", "mirror", 0.01),
        ("poiseuille", "dummy", 0.012),
        ("couette", "penalty", 0.03),
        ("couette", "mirror", 0.002),
        ("couette", "dummy", 0.002),
    ];
    for (case_name, wall, bound) in table {
        let mut o = model(wall);
        o.push("resolution.particles=300");
        let scene = case(case_name, &o);
        let (s, out) = run(&scene, &format!("{case_name}-{wall}"));
        let e = s.reference_errors.expect("a reference");
        assert!(e.l2 < bound, "{case_name}/{wall}: L2 {} ≥ {bound}", e.l2);
        assert_eq!(s.particles_outside, 0, "{case_name}/{wall}");
        assert_eq!(s.reference_errors_at.len(), 3, "{case_name}/{wall}");
        if wall != "penalty" {
            for t in &s.reference_errors_at {
                assert!(
                    t.l2 < 0.02,
                    "{case_name}/{wall} at t = {}: {}",
                    t.time,
                    t.l2
                );
            }
            // The walls complete the kernel support: the density stays at
            // ρ0 to 1e-4 (measured 2.2e-5), where model 1 leaves 3.6e-3.
            assert!(
                s.max_density_deviation < 1e-4,
                "{case_name}/{wall}: {}",
                s.max_density_deviation
            );
            let settling = s.settling.expect("settles");
            let err = settling.relative_error.expect("analytic settling time");
            assert!(err.abs() < 0.05, "{case_name}/{wall}: settling error {err}");
        } else {
            assert!(s.max_density_deviation < 0.01);
        }
        let _ = std::fs::remove_dir_all(out);
    }
}

#[test]
fn heun_and_verlet_give_the_same_poiseuille_flow() {
    // The one-pass Heun step changes only the pressure the force sees, by
    // O(dt²) of the density rate; in Poiseuille flow the pressure is uniform
    // and the rate is round-off, so its profile errors against the analytic
    // one must equal Verlet's but for round-off (measured: 1e-9 relative).
    // A slip in the fused pass's continuity or viscous sums would show here.
    for wall in ["mirror", "dummy"] {
        let mut errors = Vec::new();
        for integrator in ["verlet", "heun"] {
            let mut o = model(wall);
            o.push("resolution.particles=300");
            let set = format!("integrator={integrator}");
            o.push(&set);
            let scene = case("poiseuille", &o);
            let (s, out) = run(&scene, &format!("heun-{wall}-{integrator}"));
            let mut e: Vec<f64> = s.reference_errors_at.iter().map(|t| t.l2).collect();
            e.push(s.reference_errors.expect("a reference").l2);
            assert!(s.max_density_deviation < 1e-4, "{wall}/{integrator}");
            errors.push(e);
            let _ = std::fs::remove_dir_all(out);
        }
        for (v, h) in errors[0].iter().zip(&errors[1]) {
            assert!(
                (v - h).abs() < 1e-6 * v,
                "{wall}: Heun's L2 {h} against Verlet's {v}"
            );
        }
    }
}

#[test]
fn mirror_and_dummy_walls_converge_at_second_order() {
    // Measured on Poiseuille, L2 at 289 / 1024 / 3025 particles:
    //   mirror 0.506% / 0.147% / 0.054%, dummy 0.684% / 0.245% / 0.112%;
    // observed orders in dx 1.95 (mirror) and 1.62 (dummy) from the first
    // pair. Here 300 and 1200 particles: the order must exceed 1.3.
    for wall in ["mirror", "dummy"] {
        let mut errors = Vec::new();
        let mut dx = Vec::new();
        for n in [300, 1200] {
            let mut o = model(wall);
            let res = format!("resolution.particles={n}");
            o.push(&res);
            let (s, out) = run(&case("poiseuille", &o), &format!("conv-{wall}-{n}"));
            errors.push(s.reference_errors.unwrap().l2);
            dx.push(s.derived.dx);
            let _ = std::fs::remove_dir_all(out);
        }
        let order = (errors[0] / errors[1]).ln() / (dx[0] / dx[1]).ln();
        assert!(order > 1.3, "{wall}: errors {errors:?}, order {order}");
    }
}

#[test]
fn frictionless_penalty_walls_cannot_hold_the_flow() {
    // The check above must fail when the wall model is broken: without
    // friction the paper's surfaces cannot hold the liquid back and it
    // accelerates as a plug, far from the parabola.
    let mut o = model("penalty");
    o.extend([
        "resolution.particles=300",
        "walls.0.friction=0",
        "walls.1.friction=0",
        "time.end=0.5",
        "probes.error_times=[]",
    ]);
    let (s, out) = run(&case("poiseuille", &o), "frictionless");
    assert!(s.reference_errors.unwrap().l2 > 0.3);
    let _ = std::fs::remove_dir_all(out);
}

#[test]
fn hydrostatic_tank_keeps_its_liquid_under_every_wall_model() {
    // Measured at 400 particles (t = 0.3 s), L2 of ρ0 g H below the
    // surface: penalty 6.9%, mirror 1.0%, dummy 0.94% (0.55% and 0.57% at
    // 1024 particles, t = 0.5 s). Without its corner images the mirror
    // model compressed the liquid into the box's corners (10% at 2025
    // particles, stopped by the watchdog).
    for (wall, bound) in [("penalty", 0.12), ("mirror", 0.02), ("dummy", 0.02)] {
        let scene = case(
            "hydrostatic",
            &[
                "resolution.particles=400",
                "time.end=0.3",
                &format!("wall_model={wall}"),
            ],
        );
        let (s, out) = run(&scene, &format!("hydro-{wall}"));
        assert_eq!(s.status, "completed");
        assert_eq!(s.particles_outside, 0, "{wall}");
        let e = s.reference_errors.expect("a reference");
        assert!(e.l2 < bound, "{wall}: pressure L2 {} ≥ {bound}", e.l2);
        // Pressure grows with depth below the surface, bin after bin.
        let text = std::fs::read_to_string(out.join("pressure.csv")).unwrap();
        let p: Vec<f64> = text
            .lines()
            .skip(1)
            .filter_map(|l| l.split(',').nth(1)?.parse().ok())
            .collect();
        assert!(p.len() >= 4);
        assert!(p.windows(2).all(|w| w[0] > w[1]), "{wall}: {p:?}");
        let _ = std::fs::remove_dir_all(out);
    }
}
