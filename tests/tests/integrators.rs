//! The two continuity-density integrators (`integrator: verlet | heun`)
//! are both second order in time: on an acoustic transient (the tank
//! released from uniform density, so its pressure waves carry the motion)
//! the difference between runs at `dt` and `dt/2` shrinks four-fold when
//! the step is halved again.

use sph_run::Simulation;
use sph_tests::case;

/// Densities and velocities at `t_end` with the step rule scaled by `f`.
fn state_at(integrator: &str, wall: &str, f: f64, t_end: f64) -> (Vec<f64>, Vec<f64>) {
    let set = format!("integrator={integrator}");
    let wm = format!("wall_model={wall}");
    let mut scene = case("hydrostatic", &["resolution.particles=400", &set, &wm]);
    scene.timestep.cfl *= f;
    let mut sim = Simulation::new(&scene).expect("builds");
    while sim.time < t_end {
        sim.step(t_end).expect("steps");
    }
    let p = &sim.particles;
    (p.rho.clone(), p.v.iter().map(|v| v.y).collect())
}

fn distance(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).powi(2))
        .sum::<f64>()
        .sqrt()
}

#[test]
fn verlet_and_heun_are_second_order_on_an_acoustic_transient() {
    // 2 ms of the tank's first compression wave (c = 10 m/s), each wall
    // model. A second-order scheme gives ratios near 4; Heun with its
    // density prediction removed (pressure at ρ^{n+½}) was measured at
    // 2.1–2.3, Verlet and Heun as written at 3.9–4.2 (model 2). (Model 1 is
    // left out: its penalty contact switches on at a contact radius, a
    // non-smooth force that by itself brings the velocity ratio down to
    // 1.2, measured under Verlet.)
    let t_end = 2e-3;
    for wall in ["mirror", "dummy"] {
        for integrator in ["verlet", "heun"] {
            let s: Vec<_> = [1.0, 0.5, 0.25]
                .iter()
                .map(|&f| state_at(integrator, wall, f, t_end))
                .collect();
            let rho = distance(&s[0].0, &s[1].0) / distance(&s[1].0, &s[2].0);
            let v = distance(&s[0].1, &s[1].1) / distance(&s[1].1, &s[2].1);
            eprintln!("{wall}/{integrator}: density ratio {rho:.3}, velocity ratio {v:.3}");
            for (what, r) in [("density", rho), ("velocity", v)] {
                assert!(
                    (3.2..5.0).contains(&r),
                    "{wall}/{integrator}: {what} differences shrink by {r:.2} when dt halves, not ~4"
                );
            }
        }
    }
}
