//! The paper's tube end to end: the profile is a parabola, symmetric about
//! the centreline, and nothing leaks through the walls.

use sph_tests::{case, run};

#[test]
fn short_tube_run_gives_a_symmetric_parabola() {
    // 700 particles until the centre velocity settles; the whole periodic
    // length is the slab. (At 300 particles, 12 rows, the rows stuck to the
    // walls by friction make the binned profile a parabola plus a thin wall
    // layer, and the quadratic explains 98.98% of it; from about 500
    // particles on it explains more than 99%.)
    let scene = case("tube", &["resolution.particles=700"]);
    let (s, out) = run(&scene, "tube");
    assert_eq!(s.status, "completed");
    assert!(s.stopped_settled, "the tube settles well before 1.5 s");
    let fit = s.profile_fit.expect("a profile");
    // The paper's qualitative result: a parabola. A quadratic explains
    // > 99% of the variance of the binned profile (noise of ~25 particles
    // a bin leaves about 0.5% unexplained at this resolution).
    assert!(fit.r_squared > 0.99, "R² = {}", fit.r_squared);
    // Symmetric about the centreline: mirrored bins agree to 5% of the peak
    // (bin means of ~25 particles fluctuate by 2–3%) and the vertex sits
    // within 2% of the width from the centre.
    assert!(fit.asymmetry < 0.05, "asymmetry {}", fit.asymmetry);
    let h = scene.domain.max[1] - scene.domain.min[1];
    assert!(
        (fit.vertex_y - 0.5 * h).abs() < 0.02 * h,
        "vertex at {} of {h}",
        fit.vertex_y
    );
    // A downstream flow (curvature negative), nothing lost, density kept.
    assert!(fit.coefficients[2] < 0.0 && s.peak_velocity > 0.0);
    assert_eq!(s.particles_outside, 0);
    assert!(s.max_penetration_dx < 0.5, "{}", s.max_penetration_dx);
    assert!(s.max_density_deviation < 0.05);
    // Friction at the walls carries the driving force: their tangential
    // forces sum to minus the body force on the liquid, within the noise.
    let drive = scene.body_force[0] * scene.material.rho0 * 0.02 * 0.01;
    let friction: f64 = s.final_wall_forces.iter().map(|f| f[1]).sum();
    assert!(
        (friction + drive).abs() < 0.25 * drive,
        "friction {friction} vs drive {drive}"
    );
    for f in [
        "summary.json",
        "profile.csv",
        "pressure.csv",
        "timeseries.csv",
        "particles.csv",
        "profile.svg",
        "settling.svg",
    ] {
        assert!(out.join(f).is_file(), "{f} missing");
    }
    let _ = std::fs::remove_dir_all(out);
}
