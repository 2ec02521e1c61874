//! Runs checked against analytic flows (`docs/model.md` §5) at resolutions CI can
//! afford, for each wall model, with laminar viscosity.
//!
//! The bounds come from the table measured at these resolutions (README,
//! "Validation"): each is about twice the measured error, and every one is
//! within the targets (3% at ~300 particles, 2% for the transient
//! and the hydrostatic pressure).

use sph_run::Status;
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
    // Measured at 289 particles, L2 at the particles of the steady scale,
    // t = 1 s:
    //   Poiseuille: penalty 2.06%, mirror 0.0049%, dummy 0.0054%
    //   Couette:    penalty 2.44%, mirror 0.0001%, dummy 0.007%
    // Transient (t = 0.1, 0.2, 0.4 s) under 0.13% for models 2 and 3 of the
    // steady scale, under 0.21% of the scale at that time U(t).
    let table = [
        ("poiseuille", "penalty", 0.025),
        ("poiseuille", "mirror", 1e-4),
        ("poiseuille", "dummy", 1e-4),
        ("couette", "penalty", 0.03),
        ("couette", "mirror", 2e-4),
        ("couette", "dummy", 2e-4),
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
                    t.l2 < 0.004 && t.l2_at_time < 0.004,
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
    // one must equal Verlet's but for that (measured: 1.3e-10 of the peak,
    // on errors of 5e-5 to 9e-4). A slip in the fused pass's continuity or
    // viscous sums would show here.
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
                (v - h).abs() < 1e-8,
                "{wall}: Heun's L2 {h} against Verlet's {v}"
            );
        }
    }
}

#[test]
fn mirror_and_dummy_walls_converge_for_every_kernel_and_h() {
    // Poiseuille from rest, 289 → 1225 particles (dx ratio 2.06), each
    // kernel at its usual h/dx and two others. The transient at t = 0.2 s
    // converges at second order under both models and every kernel
    // (measured 2.00–2.02; L2 at 1,225 particles 1.3e-4 to 5.4e-4 of the
    // peak). A bias of the operator that does not shrink at fixed h/dx (a
    // regulariser, an uncorrected lattice sum) stalls the error and fails
    // the order. Near steady (t = 1 s) the ghosts' parabola leaves the
    // profile within 2e-4 of the peak at 1,225 particles for every kernel
    // (measured 5e-7 with the quintic at h = 1.5 dx to 1.3e-4 with the
    // cubic at h = dx); continued by the odd reflection alone, it was
    // 0.9e-3 to 2.5e-3. There the error no longer falls with the spacing:
    // the rows have slid a fraction of a spacing past each other, the same
    // fraction at every resolution, and the cubic spline's sums feel the
    // deformed lattice most. The kernels and h/dx are those of the
    // validation tables (`cargo xtask validation`).
    for (kernel, ratio) in xtask::validation::KERNELS {
        for wall in ["mirror", "dummy"] {
            let (mut errors, mut steady) = (Vec::new(), Vec::new());
            let mut dx = Vec::new();
            for n in [300, 1200] {
                let mut o = model(wall);
                let (res, k, h) = (
                    format!("resolution.particles={n}"),
                    format!("kernel={kernel}"),
                    format!("h_over_dx={ratio}"),
                );
                o.extend([
                    res.as_str(),
                    k.as_str(),
                    h.as_str(),
                    "probes.error_times=[0.2]",
                ]);
                let tag = format!("conv-{kernel}-{ratio}-{wall}-{n}");
                let (s, out) = run(&case("poiseuille", &o), &tag);
                errors.push(s.reference_errors_at[0].l2);
                steady.push(s.reference_errors.unwrap().l2);
                dx.push(s.derived.dx);
                let _ = std::fs::remove_dir_all(out);
            }
            let order = (errors[0] / errors[1]).ln() / (dx[0] / dx[1]).ln();
            assert!(
                order >= 1.5 && errors[1] < 0.004,
                "{kernel} h/dx = {ratio}, {wall}: errors at 0.2 s {errors:?}, order {order}"
            );
            assert!(
                steady[1] < 2e-4,
                "{kernel} h/dx = {ratio}, {wall}: errors at 1 s {steady:?}"
            );
        }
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
    // Measured at 400 particles (t = 0.3 s), L2 at the particles below the
    // surface, of ρ0 g H: penalty 20% (8% more than 2h from every wall: the
    // penalty model has no wall particles, so a particle beside a wall
    // misses part of its kernel support and its pressure is off by up to
    // the whole scale), mirror 0.42%, dummy 0.33%. Without its corner
    // images the mirror model compressed the liquid into the box's corners
    // (10% at 2025 particles, stopped by the watchdog).
    for (wall, bound) in [("penalty", 0.25), ("mirror", 0.01), ("dummy", 0.01)] {
        let scene = case(
            "hydrostatic",
            &[
                "resolution.particles=400",
                "time.end=0.3",
                &format!("wall_model={wall}"),
            ],
        );
        let (s, out) = run(&scene, &format!("hydro-{wall}"));
        assert_eq!(s.status, Status::Completed);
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
