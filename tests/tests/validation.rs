//! Runs checked against analytic flows (MODEL.md §5) at resolutions CI can
//! afford, with the paper's penalty-and-friction walls and laminar viscosity.

use sph_tests::{case, run};

#[test]
fn poiseuille_and_couette_profiles_at_300_particles() {
    // Measured at 300 particles: Poiseuille L2 1.1%, Couette L2 1.6% of the
    // analytic scale at t = 1 s (2.5 viscous settling times). 3% is the
    // issue's bound for ~300 particles.
    for (name, bound) in [("poiseuille", 0.03), ("couette", 0.03)] {
        let scene = case(name, &["resolution.particles=300"]);
        let (s, out) = run(&scene, name);
        let e = s.reference_errors.expect("a reference");
        assert!(e.l2 < bound, "{name}: L2 {} ≥ {bound}", e.l2);
        assert!(
            s.max_density_deviation < 0.01,
            "{name}: {}",
            s.max_density_deviation
        );
        assert_eq!(s.particles_outside, 0);
        let _ = std::fs::remove_dir_all(out);
    }
}

#[test]
fn frictionless_walls_cannot_hold_the_flow() {
    // The check above must fail when the wall model is broken: without
    // friction the surfaces cannot hold the liquid back and it accelerates
    // as a plug, far from the parabola.
    let scene = case(
        "poiseuille",
        &[
            "resolution.particles=300",
            "walls.0.friction=0",
            "walls.1.friction=0",
            "time.end=0.5",
        ],
    );
    let (s, out) = run(&scene, "frictionless");
    assert!(s.reference_errors.unwrap().l2 > 0.3);
    let _ = std::fs::remove_dir_all(out);
}

#[test]
fn hydrostatic_tank_keeps_its_liquid() {
    let scene = case("hydrostatic", &["resolution.particles=400", "time.end=0.3"]);
    let (s, out) = run(&scene, "hydro");
    assert_eq!(s.status, "completed");
    assert_eq!(s.particles_outside, 0);
    // Pressure grows with depth below the surface, bin after bin.
    let text = std::fs::read_to_string(out.join("pressure.csv")).unwrap();
    let p: Vec<f64> = text
        .lines()
        .skip(1)
        .filter_map(|l| l.split(',').nth(1)?.parse().ok())
        .collect();
    assert!(p.len() >= 4);
    assert!(p.windows(2).all(|w| w[0] > w[1]), "{p:?}");
    let _ = std::fs::remove_dir_all(out);
}
