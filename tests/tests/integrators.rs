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
    // By particle id: runs of different step counts may reorder at
    // different times.
    let p = &sim.particles;
    let v = p.in_id_order(&p.v);
    (p.in_id_order(&p.rho), v.iter().map(|v| v.y).collect())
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

/// The largest `|ρ/ρ0 − 1|` of the tube at 300 particles run to
/// `t = 0.04 s` with every coefficient of the step rule scaled by `f`, or
/// the watchdog's reason when it stops the run.
fn tube_density_deviation(integrator: &str, wall: &str, f: f64) -> Result<f64, String> {
    let set = format!("integrator={integrator}");
    let wm = format!("wall_model={wall}");
    let mut overrides = vec!["resolution.particles=300", &set, &wm];
    let bp = "material.background_pressure=0";
    if wall != "penalty" {
        overrides.push(bp);
    }
    let mut scene = case("tube", &overrides);
    scene.timestep.cfl *= f;
    scene.timestep.viscous *= f;
    scene.timestep.force *= f;
    scene.timestep.contact *= f;
    let mut sim = Simulation::new(&scene).expect("builds");
    let rho0 = scene.material.rho0;
    let mut dev: f64 = 0.0;
    let t_end = 0.04;
    while sim.time < t_end {
        sim.step(t_end).map_err(|e| e.to_string())?;
        for r in &sim.particles.rho {
            dev = dev.max((r / rho0 - 1.0).abs());
        }
    }
    Ok(dev)
}

#[test]
fn verlet_holds_four_times_the_step_rule_where_heun_fails() {
    // Verlet drifts the density by the midpoint rule, which is neutral on
    // the undamped acoustic modes (growth factor 1 per step while
    // ω dt < 2); Heun's growth factor exceeds one at every step (1.027 at
    // ω dt = 0.5), held back only by the viscosity. At four times the
    // rule's step Verlet keeps the density noise it has at the rule's step
    // (1.8e-3 to 3.8e-3 measured by `cargo xtask stress`; under 1%, the
    // compressibility the sound speed is chosen for), while Heun runs away
    // until the watchdog stops it. (Verlet's earlier form, which kicked the
    // density like a velocity, also failed here.)
    for wall in ["penalty", "mirror"] {
        let at_rule = tube_density_deviation("verlet", wall, 1.0).expect("stable at the rule");
        let at_4 = tube_density_deviation("verlet", wall, 4.0)
            .unwrap_or_else(|e| panic!("{wall}: Verlet fails at 4x the rule: {e}"));
        eprintln!("{wall}: verlet density deviation {at_rule:.3e} at the rule, {at_4:.3e} at 4x");
        assert!(at_4 < 0.01, "{wall}: density deviation {at_4} at 4x");
        let heun = tube_density_deviation("heun", wall, 4.0);
        eprintln!("{wall}: heun at 4x: {heun:?}");
        assert!(
            heun.as_ref().is_err_and(|e| e.contains("density")),
            "{wall}: Heun at 4x the rule was expected to fail on its density, got {heun:?}"
        );
    }
}
