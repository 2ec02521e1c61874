//! A decaying shear wave on sliding rows: `u = sin 2πy`, `v = 0` in the
//! doubly periodic unit square, `ν = 0.01`, no walls, no shifting. The
//! exact solution keeps its shape and decays as `exp(−4π²νt)`, so its
//! kinetic energy as `exp(−8π²νt)`. The shear slides the lattice's rows
//! past each other by several spacings over the run, which is what the
//! laminar operator's normalisation must survive.

use sph_tests::{case, columns, run};
use std::f64::consts::PI;

/// The kinetic energy's decay rate over `t ∈ [0.1, 1]` (least squares on
/// its logarithm), relative to the exact `8π²ν`, minus one.
fn rate_error(kernel: &str, h_over_dx: f64, n: usize, normalisation: &str) -> f64 {
    let scene = case(
        "taylor_green",
        &[
            &format!("resolution.particles={n}"),
            &format!("kernel={kernel}"),
            &format!("h_over_dx={h_over_dx}"),
            &format!("viscosity.laminar.normalisation={normalisation}"),
            r#"initial.velocity={"expression":{"u":"sin(2*PI*y)","v":"0"}}"#,
            "initial.pressure=null",
            "particle_shifting=none",
            "reference=none",
        ],
    );
    let tag = format!("shear-{kernel}-{h_over_dx}-{n}-{normalisation}");
    let (s, out) = run(&scene, &tag);
    assert!(s.end_time >= 1.0 - 1e-12, "the run ends at t = 1");
    let c = columns(&out.join("timeseries.csv"), &["t", "kinetic_energy"]);
    let (t, e): (Vec<f64>, Vec<f64>) = (c[0].iter().zip(&c[1]))
        .filter(|(t, _)| **t >= 0.1)
        .map(|(t, e)| (*t, e.ln()))
        .unzip();
    let k = t.len() as f64;
    assert!(k >= 10.0, "{k} samples");
    let (mt, me) = (t.iter().sum::<f64>() / k, e.iter().sum::<f64>() / k);
    let stt: f64 = t.iter().map(|t| (t - mt).powi(2)).sum();
    let ste: f64 = t.iter().zip(&e).map(|(t, e)| (t - mt) * (e - me)).sum();
    let _ = std::fs::remove_dir_all(&out);
    -ste / stt / (8.0 * PI * PI * 0.01) - 1.0
}

/// The issue's target: normalised particle by particle, the decay rate is
/// within 0.2% of the exact one at 10,000 particles for each kernel at
/// its usual `h/dx`, and closer than at 2,500 (the operator converges;
/// the error left is the kernel's smoothing of `sin 2πy`, second order in
/// `h`). Under the lattice constant the cubic spline at 1.3 decays too
/// fast by more than twice that, and more at 10,000 than at 2,500: its
/// sliding rows see a larger second moment than the lattice in register
/// (`sph_core::laminar_tensors::LaminarTensors`).
#[test]
fn the_particle_normalisation_holds_the_laminar_rate_on_sliding_rows() {
    let mut seen = Vec::new();
    for (kernel, hdx) in [
        ("cubic_spline", 1.3),
        ("wendland_c2", 1.5),
        ("quintic_spline", 1.0),
    ] {
        let coarse = rate_error(kernel, hdx, 2500, "particle");
        let fine = rate_error(kernel, hdx, 10_000, "particle");
        seen.push(format!("{kernel} {hdx}: {coarse:+.4} -> {fine:+.4}"));
        assert!(fine.abs() < 2e-3, "{kernel} at {hdx}: {seen:?}");
        assert!(fine.abs() < coarse.abs(), "{kernel} at {hdx}: {seen:?}");
    }
    let coarse = rate_error("cubic_spline", 1.3, 2500, "lattice");
    let fine = rate_error("cubic_spline", 1.3, 10_000, "lattice");
    eprintln!("{seen:?}; cubic under the lattice constant {coarse:+.4} -> {fine:+.4}");
    assert!(fine > 4e-3 && fine > coarse, "{coarse} -> {fine}");
}

/// The tensor is measured over the liquid and the walls' stand-ins, so a
/// wall model that puts none behind its walls is refused with the field
/// named; without walls, or under mirror and dummy walls, the scene stands.
#[test]
fn the_particle_normalisation_needs_walls_with_stand_ins() {
    let per_particle = "viscosity.laminar.normalisation=particle";
    for wall in ["penalty", "semi_analytic"] {
        let mut scene = case("poiseuille", &[&format!("wall_model={wall}")]);
        scene.viscosity = case("poiseuille", &[per_particle]).viscosity;
        let text = scene
            .validate("poiseuille")
            .expect_err("no stand-ins")
            .to_string();
        assert!(text.contains("viscosity.normalisation"), "{text}");
        assert!(text.contains(wall), "{text}");
    }
    for wall in ["mirror", "dummy"] {
        let scene = case("poiseuille", &[&format!("wall_model={wall}"), per_particle]);
        assert!(scene.validate("poiseuille").is_ok());
    }
    assert!(case("taylor_green", &[per_particle]).validate("tg").is_ok());
}
