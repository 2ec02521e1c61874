//! Helpers shared by the end-to-end tests in `tests/tests/`.
#![forbid(unsafe_code)]

use sph_run::{RunOptions, Scene, Summary};
use std::path::PathBuf;

/// A fresh, empty folder under the system temp dir.
pub fn temp_dir(tag: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!(
        "sph-test-{tag}-{}-{:?}",
        std::process::id(),
        std::thread::current().id()
    ));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

/// A built-in case with `key=value` overrides.
pub fn case(name: &str, overrides: &[&str]) -> Scene {
    let text = sph_run::cases::get(name).expect("built-in case");
    let o: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
    Scene::load(text, name, &o).expect("valid scene")
}

/// Runs a scene quietly into a temp folder.
pub fn run(scene: &Scene, tag: &str) -> (Summary, PathBuf) {
    let out = temp_dir(tag);
    let summary = sph_run::run(
        scene,
        &RunOptions {
            out: out.clone(),
            progress: false,
            ..Default::default()
        },
    )
    .expect("run completes");
    (summary, out)
}

/// Columns of a CSV output by name, in the order of `names`.
pub fn columns(path: &std::path::Path, names: &[&str]) -> Vec<Vec<f64>> {
    sph_run::read::columns(path, names).unwrap_or_else(|e| panic!("{e}"))
}

/// The shipped Taylor–Couette annulus with its inner circle replaced by a
/// square of half-side 0.3 mm turning at 2 rad/s about its centre, the
/// outer circle at rest, no reference, 1,000 particles, `c = 0.02 m/s`,
/// to `t = end`, with further `key=value` overrides.
pub fn square_stirrer(end: f64, overrides: &[&str]) -> Scene {
    let text = sph_run::cases::get("taylor_couette").expect("built-in case");
    let inner = "circle(center: (0.0, 0.0), radius: 0.0005, fluid_inside: false),\n            motion: (angular_velocity: constant(0.05)),";
    let reference = "reference: taylor_couette,";
    assert!(
        text.contains(inner) && text.contains(reference),
        "the shipped annulus changed"
    );
    let square = "polygon(vertices: [(-0.0003, -0.0003), (0.0003, -0.0003), (0.0003, 0.0003), (-0.0003, 0.0003)], fluid_inside: false),\n            motion: (angular_velocity: constant(2.0)),";
    let mut o = vec![
        "resolution.particles=1000".to_string(),
        "material.sound_speed=0.02".to_string(),
        format!("time.end={end}"),
    ];
    o.extend(overrides.iter().map(|s| s.to_string()));
    Scene::load(
        &text
            .replace(inner, square)
            .replace(reference, "reference: none,"),
        "stirrer",
        &o,
    )
    .expect("valid scene")
}
