//! Wall model 4 (`semi_analytic`, `docs/model.md` §4.4): the walls' own
//! surfaces, no wall particles and no ghosts. Channel flows against their
//! analytic profiles at resolutions CI affords, every kernel, walls away
//! from the domain's edges; the scene check's refusal of a wall it cannot
//! integrate.
//!
//! The bounds come from the measurements in `docs/validation.md` ("Wall
//! model 4"), each about 1.3 to 2 times the measured value.

use sph_run::Status;
use sph_tests::{case, run};

/// Steady Poiseuille L2 (of the peak, t = 1 s) at ~300 and ~1000
/// particles, and the observed order between them.
fn poiseuille_pair(extra: &[&str], tag: &str) -> (f64, f64, f64) {
    let mut errors = Vec::new();
    let mut dx = Vec::new();
    for n in [300, 1000] {
        let count = format!("resolution.particles={n}");
        let mut o = vec!["wall_model=semi_analytic", count.as_str()];
        o.extend_from_slice(extra);
        let scene = case("poiseuille", &o);
        let (s, out) = run(&scene, &format!("semi-{tag}-{n}"));
        assert_eq!(s.particles_outside, 0, "{tag} at {n}");
        // No stand-ins, yet the renormalised density stays at ρ0 (measured
        // 2.3e-5 at most).
        assert!(
            s.max_density_deviation < 1e-4,
            "{tag} at {n}: {}",
            s.max_density_deviation
        );
        errors.push(s.reference_errors.expect("a reference").l2);
        dx.push(s.derived.dx);
        let _ = std::fs::remove_dir_all(out);
    }
    let order = (errors[0] / errors[1]).ln() / (dx[0] / dx[1]).ln();
    (errors[0], errors[1], order)
}

#[test]
fn poiseuille_converges_at_second_order_under_every_kernel() {
    // Measured (L2 at 289 / 1024 particles, order):
    //   cubic 1.3    2.42e-3 / 7.81e-4, 1.79
    //   Wendland 1.4 2.08e-3 / 5.20e-4, 2.19
    //   quintic 1.2  2.68e-3 / 7.68e-4, 1.98
    for (kernel, ratio, at_1000) in [
        ("cubic_spline", "1.3", 1.1e-3),
        ("wendland_c2", "1.4", 8e-4),
        ("quintic_spline", "1.2", 1.1e-3),
    ] {
        let k = format!("kernel={kernel}");
        let r = format!("h_over_dx={ratio}");
        let (e300, e1000, order) = poiseuille_pair(&[&k, &r], kernel);
        assert!(
            e1000 < at_1000,
            "{kernel}: L2 {e1000} at 1000 (300: {e300})"
        );
        assert!(
            order > 1.6,
            "{kernel}: observed order {order} ({e300} → {e1000})"
        );
    }
}

#[test]
fn walls_away_from_the_domain_s_edges_give_the_same_flow() {
    // The walls are surfaces, not the domain's edges: a domain reaching
    // past them changes nothing the model computes (measured: identical).
    let inside = case(
        "poiseuille",
        &["wall_model=semi_analytic", "resolution.particles=300"],
    );
    let mut wide = inside.clone();
    wide.domain.min[1] = -4e-4;
    wide.domain.max[1] = 1.3e-3;
    let (a, out_a) = run(&inside, "semi-edges-a");
    let (b, out_b) = run(&wide, "semi-edges-b");
    let (ea, eb) = (
        a.reference_errors.expect("reference").l2,
        b.reference_errors.expect("reference").l2,
    );
    assert!((ea - eb).abs() <= 1e-9 * ea.max(1e-12), "{ea} vs {eb}");
    let _ = std::fs::remove_dir_all(out_a);
    let _ = std::fs::remove_dir_all(out_b);
}

#[test]
fn couette_is_exact_to_round_off_and_its_transient_converges() {
    // The velocity's continuation through the wall is exact for a linear
    // profile: measured steady L2 8.7e-7 at 289 particles; transient at
    // t = 0.1 s 1.08e-3 (289) and 3.0e-4 (1024).
    let scene = case(
        "couette",
        &["wall_model=semi_analytic", "resolution.particles=300"],
    );
    let (s, out) = run(&scene, "semi-couette");
    let e = s.reference_errors.expect("a reference");
    assert!(e.l2 < 1e-5, "steady L2 {}", e.l2);
    assert!(
        s.reference_errors_at[0].l2 < 2e-3,
        "{:?}",
        s.reference_errors_at[0]
    );
    let _ = std::fs::remove_dir_all(out);
}

#[test]
fn the_implicit_viscous_rows_carry_the_wall_s_shear() {
    // Crank–Nicolson with the wall's shear in its rows: measured steady L2
    // 2.38e-3 at 289 particles (the explicit step: 2.42e-3).
    let scene = case(
        "poiseuille_implicit",
        &["wall_model=semi_analytic", "resolution.particles=300"],
    );
    let (s, out) = run(&scene, "semi-implicit");
    assert!(matches!(s.status, Status::Completed), "{:?}", s.status);
    let e = s.reference_errors.expect("a reference");
    assert!(e.l2 < 4e-3, "L2 {}", e.l2);
    let _ = std::fs::remove_dir_all(out);
}

#[test]
fn a_polyline_wall_is_refused_by_the_check() {
    let mut scene = case("poiseuille", &["wall_model=semi_analytic"]);
    scene.walls[0].shape = sph_run::scene::ShapeSpec::Polyline {
        vertices: vec![[-0.1, 0.0], [1.1e-3, 0.0]],
    };
    let err = scene
        .validate("poiseuille")
        .expect_err("a polyline has no solid");
    let text = err.to_string();
    assert!(text.contains("walls[0].shape"), "{text}");
    assert!(text.contains("semi_analytic"), "{text}");
}
