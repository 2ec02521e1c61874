//! `cargo xtask calibrate` recovers a parameter whose answer is known: the
//! viscosity of a laminar channel with mirror walls, from a reference run
//! made with another value than the fit starts from.

use xtask::calibrate::{self, CalibrateConfig, Match};

#[test]
fn the_fit_recovers_the_viscosity_of_the_reference_run() {
    let out = sph_tests::temp_dir("calibrate");
    let text = sph_run::cases::get("poiseuille").unwrap().to_string();
    let cfg = CalibrateConfig {
        scene: (text, "poiseuille".into()),
        // The reference's ν is the scene's, 1e-6 m²/s; the fit starts 70% above.
        overrides: vec![],
        reference: 576,
        particles: vec![289, 576],
        matching: Match::Profile,
        params: vec!["viscosity.nu".into()],
        start: Some(vec![1.7e-6]),
        tolerance: 0.02,
        xtol: 1e-3,
        ftol: 0.0,
        max_runs: 25,
        out: out.clone(),
        jobs: 2,
    };
    let c = calibrate::calibrate(&cfg).unwrap();
    calibrate::report(&cfg, &c).unwrap();
    let nu = |k: usize| c.fits[k].best().values[0];
    // At the reference's own count the runs are the same at ν = 1e-6, so the
    // fit finds it to its width (xtol = 0.1% in ln ν).
    assert!((nu(1) / 1e-6 - 1.0).abs() < 1e-3, "576: {:e}", nu(1));
    // At half the particles the steady profile differs from the reference's
    // by its discretisation error, under 0.5% of the peak for mirror walls
    // at both counts (docs/validation.md); the fitted ν differs by as much.
    assert!((nu(0) / 1e-6 - 1.0).abs() < 5e-3, "289: {:e}", nu(0));
    assert!(c.fits.iter().all(|f| f.converged));
    assert!(c.fits[0].best().mismatch.profile < 0.005);
    // The table holds what the fit found, and reading it back gives the
    // override that reproduces the best run.
    let table = sph_run::calibration::Calibration::load(&out).unwrap();
    assert_eq!(table.entries.len(), 2);
    assert_eq!(table.entries[0].values[0].to_bits(), nu(0).to_bits());
    let mut scene = sph_run::Scene::parse(sph_run::cases::get("poiseuille").unwrap(), "p").unwrap();
    scene.resolution = sph_run::scene::Resolution::Particles(289);
    let over = table.overrides_for(&scene, "calibration.json").unwrap();
    let applied = sph_run::overrides::apply(&scene, &over).unwrap();
    assert_eq!(
        sph_run::overrides::get_number(&applied, "viscosity.nu")
            .unwrap()
            .to_bits(),
        nu(0).to_bits()
    );
    for f in ["report.md", "fits.csv", "fig5_calibrated.svg", "cost.svg"] {
        assert!(out.join(f).is_file(), "{f}");
    }
    // Resumable: a second calibration reads every run back and finds the same.
    let runs = std::fs::read_dir(out.join("runs")).unwrap().count();
    let again = calibrate::calibrate(&cfg).unwrap();
    assert_eq!(std::fs::read_dir(out.join("runs")).unwrap().count(), runs);
    assert_eq!(again.fits[0].best().values[0].to_bits(), nu(0).to_bits());
    let _ = std::fs::remove_dir_all(&out);
}

#[test]
fn bad_calibrations_are_refused_before_any_run() {
    let out = sph_tests::temp_dir("calibrate-bad");
    let text = sph_run::cases::get("poiseuille").unwrap().to_string();
    let cfg = |params: Vec<&str>, start: Option<Vec<f64>>| CalibrateConfig {
        scene: (text.clone(), "poiseuille".into()),
        overrides: vec![],
        reference: 289,
        particles: vec![289],
        matching: Match::Profile,
        params: params.into_iter().map(String::from).collect(),
        start,
        tolerance: 0.02,
        xtol: 1e-3,
        ftol: 0.0,
        max_runs: 5,
        out: out.clone(),
        jobs: 1,
    };
    // A path the scene does not have, a number-less path, a start value
    // per parameter missing: each named, and nothing run.
    let e = calibrate::calibrate(&cfg(vec!["viscosity.alpha"], None)).unwrap_err();
    assert!(
        e.contains("viscosity.alpha") && e.contains("unknown key"),
        "{e}"
    );
    let e = calibrate::calibrate(&cfg(vec!["name"], None)).unwrap_err();
    assert!(e.contains("not a number"), "{e}");
    let e = calibrate::calibrate(&cfg(vec!["viscosity.nu"], Some(vec![1e-6, 2e-6]))).unwrap_err();
    assert!(e.contains("--start"), "{e}");
    assert!(!out.join("runs").exists());
}
