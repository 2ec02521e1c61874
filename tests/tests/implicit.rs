//! Implicit laminar viscosity (backward Euler, Crank–Nicolson): the steady
//! profile without the viscous step limit, and each scheme's order in time.

use sph_run::scene::ViscousScheme;
use sph_tests::{case, run};

#[test]
fn implicit_schemes_reach_the_steady_profile_in_a_few_steps() {
    // Measured at 289 particles, t = 0.6 s, Mach 0.1 (poiseuille_implicit):
    // explicit 822 steps, L2 0.50%; implicit 6 steps, L2 0.58–0.73% under
    // models 2 and 3. The implicit step is the acoustic one, ~140 times the
    // viscous limit 0.125 h²/ν that binds the explicit run.
    let base = ["resolution.particles=300", "time.end=0.6"];
    let (explicit, out) = run(
        &case(
            "poiseuille_implicit",
            &[&base[..], &["viscous_scheme=explicit"]].concat(),
        ),
        "impl-explicit",
    );
    let _ = std::fs::remove_dir_all(out);
    assert!(explicit.reference_errors.as_ref().unwrap().l2 < 0.01);
    for wall in ["mirror", "dummy"] {
        for scheme in ["backward_euler", "crank_nicolson"] {
            let w = format!("wall_model={wall}");
            let v = format!("viscous_scheme={scheme}");
            let scene = case("poiseuille_implicit", &[&base[..], &[&w, &v]].concat());
            let (s, out) = run(&scene, &format!("impl-{wall}-{scheme}"));
            let e = s.reference_errors.expect("a reference").l2;
            assert!(e < 0.015, "{wall}/{scheme}: L2 {e}");
            assert!(
                s.steps * 50 < explicit.steps,
                "{wall}/{scheme}: {} steps",
                s.steps
            );
            assert_eq!(s.final_limits.viscous, f64::INFINITY);
            assert_eq!(s.particles_outside, 0);
            let _ = std::fs::remove_dir_all(out);
        }
    }
}

#[test]
fn backward_euler_is_first_order_and_crank_nicolson_second_in_time() {
    // Measured at 1024 particles (cargo xtask timestep): 0.96 and 2.23.
    // Here 300 particles, t = 0.1 s, the step halved three times.
    let scene = case("poiseuille_implicit", &["resolution.particles=300"]);
    let study = xtask::timestep::study(
        &scene,
        &[ViscousScheme::BackwardEuler, ViscousScheme::CrankNicolson],
        &[0.05, 0.025, 0.0125, 0.00625],
        0.1,
    )
    .unwrap();
    let order = |s: ViscousScheme| {
        study
            .orders
            .iter()
            .find(|o| o.0 == s)
            .and_then(|o| o.1)
            .expect("an order")
    };
    let (be, cn) = (
        order(ViscousScheme::BackwardEuler),
        order(ViscousScheme::CrankNicolson),
    );
    assert!((0.8..1.25).contains(&be), "backward Euler order {be}");
    assert!((1.7..2.6).contains(&cn), "Crank–Nicolson order {cn}");
    // At the same step Crank–Nicolson is the more accurate.
    for (b, c) in study
        .rows
        .iter()
        .filter(|r| r.scheme == ViscousScheme::BackwardEuler)
        .zip(
            study
                .rows
                .iter()
                .filter(|r| r.scheme == ViscousScheme::CrankNicolson),
        )
    {
        assert!(c.error_vs_reference < b.error_vs_reference);
    }
}
