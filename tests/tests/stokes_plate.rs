//! Stokes' second problem: a plane oscillating along itself, its velocity
//! a sinusoid in time (`walls[0].motion`), drags the liquid above it into
//! the periodic state `u = U exp(−y/δ) cos(ωt − y/δ)`. The run starts from
//! that state (an initial-field formula), so the velocity of every particle
//! after two periods is compared with the formula, under mirror and dummy
//! walls, at two resolutions.

use sph_tests::{case, run};
use std::path::Path;

const U: f64 = 1e-4;
const DELTA: f64 = 1.25e-4;
const NU: f64 = 1e-6;

/// L2 of the velocity error over `U` from `particles.csv` at time `t`.
fn error(out: &Path, t: f64) -> f64 {
    let omega = 2.0 * NU / (DELTA * DELTA);
    let text = std::fs::read_to_string(out.join("particles.csv")).unwrap();
    let mut lines = text.lines();
    let head: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |n: &str| head.iter().position(|h| *h == n).unwrap();
    let (y, vx, vy) = (col("y"), col("vx"), col("vy"));
    let (mut se, mut n) = (0.0, 0usize);
    for l in lines {
        let c: Vec<f64> = l.split(',').map(|s| s.parse().unwrap()).collect();
        let u = U * (-c[y] / DELTA).exp() * (omega * t - c[y] / DELTA).cos();
        se += (c[vx] - u).powi(2) + c[vy].powi(2);
        n += 1;
    }
    (se / n as f64).sqrt() / U
}

#[test]
fn the_oscillating_plate_keeps_the_periodic_state_and_converges() {
    for model in ["mirror", "dummy"] {
        let mut e = Vec::new();
        for n in [256, 1024] {
            let scene = case(
                "stokes_plate",
                &[
                    &format!("resolution.particles={n}"),
                    &format!("wall_model={model}"),
                ],
            );
            let (s, out) = run(&scene, &format!("stokes-{model}-{n}"));
            assert_eq!(s.status, "completed");
            e.push(error(&out, s.end_time));
        }
        // Measured: mirror 0.27% → 0.065%, dummy 0.32% → 0.092% (and
        // 0.017% / 0.031% at 4,096): second order for mirror images, 1.7
        // for dummy particles. A plate at rest leaves 22%.
        assert!(e[1] < 0.0015, "{model}: {e:?}");
        assert!(e[0] / e[1] > 2.5, "{model} does not converge: {e:?}");
    }
}
