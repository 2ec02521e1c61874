//! The lid-driven cavity at Re = 100 against Ghia, Ghia & Shin (1982): a
//! closed square, the top plane sliding along itself, under dummy walls,
//! with the background pressure's shift and the summation density.
//! The centreline velocities averaged over the last quarter of the run are
//! recomputed here from `cavity.csv` against the tables written out again;
//! the primary vortex must turn the right way and approach Ghia's with
//! resolution.

use sph_run::Status;
use sph_tests::{case, run};

/// Ghia et al., Table I at Re = 100, interior points `(y/L, u/U)`.
const U_TABLE: [(f64, f64); 15] = [
    (0.9766, 0.84123),
    (0.9688, 0.78871),
    (0.9609, 0.73722),
    (0.9531, 0.68717),
    (0.8516, 0.23151),
    (0.7344, 0.00332),
    (0.6172, -0.13641),
    (0.5000, -0.20581),
    (0.4531, -0.21090),
    (0.2813, -0.15662),
    (0.1719, -0.10150),
    (0.1016, -0.06434),
    (0.0703, -0.04775),
    (0.0625, -0.04192),
    (0.0547, -0.03717),
];

#[test]
fn the_cavity_centrelines_approach_ghia_with_resolution() {
    let mut rms = Vec::new();
    for n in [400, 900] {
        let scene = case("cavity", &[&format!("resolution.particles={n}")]);
        let (s, out) = run(&scene, &format!("cavity{n}"));
        assert_eq!(s.status, Status::Completed);
        assert_eq!(s.particles_outside, 0);
        let c = s.cavity.clone().expect("the cavity's centrelines");
        // 101 samples in the last quarter of 20 s (one every 0.05 s).
        assert!(c.samples >= 100 && (c.from - 15.0).abs() < 0.1, "{c:?}");
        // u along x = L/2 at Ghia's points, recomputed from the file.
        // Both lines against the converged solution, from its column.
        let f = std::fs::read_to_string(out.join("cavity.csv")).unwrap();
        let mut se = 0.0;
        let mut k = 0;
        let (mut se_conv, mut k_conv) = (0.0, 0);
        for line in f.lines().skip(1) {
            let v: Vec<&str> = line.split(',').collect();
            if v[0] == "u" && !v[2].is_empty() && !v[3].is_empty() {
                let (y, sph, ghia): (f64, f64, f64) = (
                    v[1].parse().unwrap(),
                    v[2].parse().unwrap(),
                    v[3].parse().unwrap(),
                );
                assert_eq!((y, ghia), U_TABLE[k]);
                se += (sph - ghia).powi(2);
                k += 1;
            }
            if !v[2].is_empty() && !v[4].is_empty() {
                let (sph, exact): (f64, f64) = (v[2].parse().unwrap(), v[4].parse().unwrap());
                se_conv += (sph - exact).powi(2);
                k_conv += 1;
            }
        }
        assert_eq!(k, U_TABLE.len());
        let rms_u = (se / k as f64).sqrt();
        let ghia_rms_u = c.rms_u.expect("Ghia tabulated Re = 100");
        assert!(
            (rms_u - ghia_rms_u).abs() < 1e-12,
            "{rms_u} vs {ghia_rms_u}"
        );
        assert_eq!(k_conv, 30);
        let rms_conv = (se_conv / k_conv as f64).sqrt();
        assert!(
            (rms_conv - c.rms_converged).abs() < 1e-12,
            "{rms_conv} vs {}",
            c.rms_converged
        );
        // The primary vortex turns clockwise: u < 0 below the centre and
        // v > 0 left of it, v < 0 right of it.
        assert!(
            c.u_min < -0.15 && c.v_max > 0.12 && c.v_min < -0.15,
            "{c:?}"
        );
        rms.push((c.rms.unwrap(), c.rms_converged));
    }
    // Measured 1.71% and 0.71% RMS of U against Ghia, 1.95% and 0.90%
    // against the converged solution (2,500 particles: 0.32%, 0.48%).
    assert!(rms[1].0 < 0.7 * rms[0].0, "{rms:?}");
    assert!(rms[1].1 < 0.7 * rms[0].1, "{rms:?}");
    assert!(rms[1].0 < 0.02 && rms[1].1 < 0.02, "{rms:?}");
}

/// The case's background pressure on the particles' positions (Adami et
/// al.'s transport velocity as a shift), with the field carried along or
/// not, keeps the particles from gathering along the streamlines, and the
/// vortex strengthens towards Ghia's and the converged solution's.
#[test]
fn the_background_pressures_shift_brings_the_cavity_closer_to_ghia() {
    let runs: Vec<_> = [
        "none",
        r#"{"background":{"pressure":100,"max_shift":0.2}}"#,
        r#"{"background":{"pressure":100,"max_shift":0.2,"taylor":true}}"#,
    ]
    .iter()
    .enumerate()
    .map(|(k, shift)| {
        let scene = case(
            "cavity",
            &[
                "resolution.particles=900",
                &format!("particle_shifting={shift}"),
            ],
        );
        let (s, _) = run(&scene, &format!("cavity_background{k}"));
        assert_eq!(s.status, Status::Completed);
        assert_eq!(s.particles_outside, 0);
        s.cavity.expect("the cavity's centrelines")
    })
    .collect();
    let plain = &runs[0];
    // Measured against Ghia 1.89% RMS without, 0.78% with the shift, 0.71%
    // carrying the field, the extrema from -11.4/-8.7/-14.9% to
    // -4.4/-4.7/-5.8% and -3.4/-2.5/-3.4%; against the converged solution
    // 2.19%, 1.06% and 0.90%.
    for shifted in &runs[1..] {
        assert!(
            shifted.rms.unwrap() < 0.8 * plain.rms.unwrap(),
            "{plain:?}\n{shifted:?}"
        );
        assert!(
            shifted.rms_converged < 0.8 * plain.rms_converged,
            "{plain:?}\n{shifted:?}"
        );
        let pairs = plain
            .extrema_errors
            .unwrap()
            .into_iter()
            .zip(shifted.extrema_errors.unwrap())
            .chain(
                plain
                    .extrema_errors_converged
                    .into_iter()
                    .zip(shifted.extrema_errors_converged),
            );
        for (a, b) in pairs {
            assert!(b.abs() < a.abs(), "{plain:?}\n{shifted:?}");
        }
    }
}

#[test]
fn a_cavity_without_a_steady_reference_is_refused() {
    for (set, field) in [
        // Re = U L / ν = 10,000: beyond the steady references (5,000).
        ("viscosity.laminar.nu=0.0001", "viscosity"),
        ("walls.0.velocity=[1.0, 0.0]", "walls[0].velocity"),
        ("body_force=[0.0, -1.0]", "body_force"),
        ("domain.periodic=[true, false]", "domain.periodic"),
    ] {
        let text = sph_run::cases::get("cavity").unwrap();
        let e = sph_run::Scene::load(text, "cavity.ron", &[set.to_string()])
            .expect_err("refused")
            .to_string();
        assert!(e.contains(field), "{set}: {e}");
    }
}

#[test]
fn the_cavity_is_compared_with_the_table_of_its_reynolds_number() {
    use sph_run::reference::Analytic;
    // Re = U L / ν = 1000: Ghia et al.'s Re = 1000 tables, whose vortex is
    // stronger (u_min −0.38289, v_max 0.37095, v_min −0.51550).
    let scene = case("cavity", &["viscosity.laminar.nu=0.001"]);
    let Ok(Some(Analytic::LidCavity(c))) = Analytic::of(&scene, 0.001) else {
        panic!("a cavity reference at Re = 1000");
    };
    assert_eq!(c.ghia, Some(sph_core::analytic::GhiaRe::Re1000));
    let (u, v) = c.tables().unwrap();
    assert_eq!(u, &sph_core::analytic::GHIA_RE1000_U);
    assert_eq!(v, &sph_core::analytic::GHIA_RE1000_V);
    let least = u.iter().map(|p| p.1).fold(f64::INFINITY, f64::min);
    assert_eq!(least, -0.38289);
    // The shipped case is at Re = 100.
    let Ok(Some(Analytic::LidCavity(c))) = Analytic::of(&case("cavity", &[]), 0.01) else {
        panic!("a cavity reference at Re = 100");
    };
    assert_eq!(c.tables().unwrap().0, &sph_core::analytic::GHIA_RE100_U);
    // Re = 500: no table, the converged solution alone.
    let Ok(Some(Analytic::LidCavity(c))) =
        Analytic::of(&case("cavity", &["viscosity.laminar.nu=0.002"]), 0.002)
    else {
        panic!("a cavity reference at Re = 500");
    };
    assert_eq!((c.ghia, c.reynolds()), (None, 500.0));
}

/// A lid sliding along −x drives the mirror image of the +x cavity: read
/// in the mirror, its centrelines over the (negative) lid speed are the
/// +x run's, point by point, to round-off grown over the run, so both
/// compare with the same references. Under dummy walls this also needs the
/// corners' wall particles shared alike in both (a site on a corner's
/// bisector goes to the first wall listed, not to whichever distance the
/// round-off makes smaller: before, the two runs differed by 0.021 `U`).
#[test]
fn a_lid_sliding_the_other_way_reads_the_same_centrelines() {
    let rows = |speed: f64| {
        let scene = case(
            "cavity",
            &[
                "resolution.particles=400",
                "time.end=2.0",
                "output.plots=false",
                &format!("walls.1.velocity=[{speed}, 0.0]"),
            ],
        );
        let (s, out) = run(&scene, &format!("cavity_lid{speed}"));
        assert_eq!(s.status, Status::Completed);
        let f = std::fs::read_to_string(out.join("cavity.csv")).unwrap();
        let sph: Vec<f64> = f
            .lines()
            .skip(1)
            .filter_map(|l| l.split(',').nth(2).and_then(|v| v.parse().ok()))
            .collect();
        (s.cavity.unwrap(), sph)
    };
    let (plus, a) = rows(1.0);
    let (minus, b) = rows(-1.0);
    assert_eq!(a.len(), 30 + 2 * 91);
    let worst = a
        .iter()
        .zip(&b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max);
    // Measured 1.9e-13; a reading that is not mirrored
    // puts the v line backwards and of the wrong sign, off by O(0.1).
    assert!(worst < 1e-6, "largest difference {worst:e}");
    assert!((plus.rms_converged - minus.rms_converged).abs() < 1e-6);
}
