//! Inlets and outlets (`open_boundaries`): a plug flow passes through an
//! open channel unchanged, the developing channel carries its inflow to
//! the outlet and reaches the developed parabola, the result does not
//! depend on the thread count or the neighbour strategy, a resumed run is
//! bit-identical, and bad open boundaries are refused by field.

use sph_run::{RunOptions, Scene, Simulation, Status};
use sph_tests::{case, run, temp_dir};

/// The shipped open channel with the walls taken away and y periodic: a
/// plug flow at the inflow speed, an exact solution an open boundary must
/// pass unchanged.
fn plug(overrides: &[&str]) -> Scene {
    let mut s = case("channel_inflow", overrides);
    s.walls.clear();
    s.domain.periodic = [false, true];
    s.reference = sph_run::scene::Reference::None;
    s
}

#[test]
fn plug_flow_passes_through_unchanged() {
    for density in ["continuity", "summation"] {
        let scene = plug(&[&format!("density={density}"), "time.end=0.8"]);
        plug_flow(&scene, density);
    }
}

fn plug_flow(scene: &Scene, density: &str) {
    let sim = Simulation::new(scene).unwrap();
    let fluid0 = (sim.particles.zone.iter())
        .filter(|&&z| z == sph_core::Zone::Fluid)
        .count();
    let rows = sim.derived.rows;
    let (s, out) = run(scene, &format!("open-plug-{density}"));
    assert_eq!(s.status, Status::Completed, "{density}");
    // Mass: every column the inlet lets in, the outlet lets out, in step.
    let [inlet, outlet] = [&s.open_boundaries[0], &s.open_boundaries[1]];
    assert_eq!(
        (inlet.kind.as_str(), outlet.kind.as_str()),
        ("inlet", "outlet")
    );
    let rel = (outlet.flux / inlet.flux - 1.0).abs();
    assert!(rel < 1e-3, "{density}: flux out/in − 1 = {rel:e}");
    let q = scene.material.rho0 * 0.01 * 0.001;
    let rel = (inlet.flux / q - 1.0).abs();
    assert!(rel < 1e-3, "{density}: inflow {} vs {q}", inlet.flux);
    let cols = sph_tests::columns(&out.join("particles.csv"), &["vx", "vy"]);
    let n = cols[0].len();
    assert!(
        n.abs_diff(fluid0) <= rows,
        "{density}: {n} liquid particles at the end, {fluid0} at the start ({rows} per column)"
    );
    // Uniform in y: no transverse velocity beyond round-off (measured
    // 1e-14 U).
    let vy = cols[1].iter().fold(0.0f64, |m, v| m.max(v.abs()));
    assert!(
        vy < 1e-9 * 0.01,
        "{density}: transverse velocity {vy:e} m/s"
    );
    // The velocity inlet and pressure outlet both reflect sound, so the
    // ramp's standing wave (±1.6% of U under continuity, ±2.3% under
    // summation) rings on; its mean over the second half is the inflow
    // speed (measured within 0.03%).
    let series = sph_tests::columns(&out.join("timeseries.csv"), &["t", "u_centre"]);
    let half: Vec<f64> = (series[0].iter().zip(&series[1]))
        .filter(|(t, _)| **t >= 0.4)
        .map(|(_, u)| *u)
        .collect();
    let mean = half.iter().sum::<f64>() / half.len() as f64;
    assert!(
        (mean / 0.01 - 1.0).abs() < 5e-3,
        "{density}: mean centre velocity {mean:e} m/s"
    );
    let _ = std::fs::remove_dir_all(out);
}

/// The ramp's standing wave over the last quarter of a plug flow through
/// an outlet that reflects or not: the largest `|u_centre/ū − 1|`.
fn ringing(waves: sph_run::scene::OutletWaves, density: &str) -> f64 {
    let mut scene = plug(&[&format!("density={density}"), "time.end=0.8"]);
    let sph_run::scene::OpenFlow::Outlet { waves: w, .. } = &mut scene.open_boundaries[1].flow
    else {
        panic!("the channel's second opening is its outlet");
    };
    *w = waves;
    let (s, out) = run(&scene, &format!("open-ringing-{waves:?}-{density}"));
    assert_eq!(s.status, Status::Completed, "{waves:?}");
    let series = sph_tests::columns(&out.join("timeseries.csv"), &["t", "u_centre"]);
    let tail: Vec<f64> = (series[0].iter().zip(&series[1]))
        .filter(|(t, _)| **t >= 0.6)
        .map(|(_, u)| *u)
        .collect();
    let mean = tail.iter().sum::<f64>() / tail.len() as f64;
    assert!(
        (mean / 0.01 - 1.0).abs() < 5e-3,
        "{waves:?}: mean centre velocity {mean:e} m/s"
    );
    let _ = std::fs::remove_dir_all(out);
    tail.iter()
        .fold(0.0f64, |m, u| m.max((u / mean - 1.0).abs()))
}

#[test]
fn a_non_reflecting_outlet_lets_the_start_up_wave_out() {
    use sph_run::scene::OutletWaves;
    // A velocity inlet and a pressure outlet make the channel a pipe closed
    // at one end and open at the other: the ramp's wave rings on (measured
    // ±1.2% of U over t = 0.6–0.8 s under continuity density, ±1.7% under
    // summation). The non-reflecting outlet takes a plane wave out whole,
    // so the ringing is gone by then (measured below 5e-5 under both: what
    // is left is the part of the start-up slower than the relaxation time).
    for density in ["continuity", "summation"] {
        let reflecting = ringing(OutletWaves::Reflecting, density);
        let absorbing = ringing(OutletWaves::NonReflecting, density);
        assert!(
            reflecting > 5e-3,
            "{density}: reflecting outlet: ringing {reflecting:e}"
        );
        assert!(
            absorbing < 1e-3,
            "{density}: non-reflecting outlet: ringing {absorbing:e} (reflecting {reflecting:e})"
        );
    }
}

#[test]
fn the_developing_channel_reaches_the_parabola_and_balances_its_fluxes() {
    let scene = case("channel_inflow", &["time.end=1.5"]);
    let (s, out) = run(&scene, "open-channel");
    assert_eq!(s.status, Status::Completed);
    let [inlet, outlet] = [&s.open_boundaries[0], &s.open_boundaries[1]];
    // Steady: what comes in over the second half goes out (the transient
    // of the ramp is over after a flow-through time of 1 s).
    let rel = (outlet.flux / inlet.flux - 1.0).abs();
    assert!(rel < 1e-2, "flux out/in − 1 = {rel:e}");
    // At 8 L the profile is the parabola of the inflow's flux: 2.3% at
    // 1,000 particles (ten rows across, particle noise included) and 1.8%
    // at 3,000 (`docs/validation.md`); a profile still flat from the
    // uniform inlet would be 12% off.
    let d = s.developed_channel.expect("developed_channel");
    assert!(d.l2 < 0.03, "L2 {}", d.l2);
    assert!(
        (d.measured_mean_velocity / d.mean_velocity - 1.0).abs() < 0.02,
        "mean velocity {} against the flux's {}",
        d.measured_mean_velocity,
        d.mean_velocity
    );
    let _ = std::fs::remove_dir_all(out);
}

fn digest(scene: &Scene) -> (String, usize) {
    let mut sim = Simulation::new(scene).unwrap();
    while sim.time < scene.time.end {
        sim.step(scene.time.end).unwrap();
    }
    (sim.state_digest(), sim.particles.len())
}

#[test]
fn open_boundaries_agree_on_every_strategy_and_thread_count() {
    // Long enough for columns to enter and leave, and for a reorder.
    let base = case(
        "channel_inflow",
        &[
            "resolution.particles=300",
            "time.end=0.15",
            "reorder_every=50",
        ],
    );
    let reference = digest(&base);
    for strategy in ["bvh", "brute"] {
        let mut s = base.clone();
        s.neighbors = strategy.parse().unwrap();
        assert!(digest(&s) == reference, "{strategy} differs from grid");
    }
    for threads in [1, 2, 3] {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        assert!(
            pool.install(|| digest(&base)) == reference,
            "{threads} threads differ"
        );
    }
}

#[test]
fn a_resumed_open_channel_is_bit_identical() {
    use sph_run::scene::OutletWaves;
    // The non-reflecting outlet's running mean outflow is state the
    // checkpoint must carry.
    for waves in [OutletWaves::Reflecting, OutletWaves::NonReflecting] {
        let mut scene = case(
            "channel_inflow",
            &["resolution.particles=300", "time.end=0.2"],
        );
        let sph_run::scene::OpenFlow::Outlet { waves: w, .. } = &mut scene.open_boundaries[1].flow
        else {
            panic!("the channel's second opening is its outlet");
        };
        *w = waves;
        resumes_bit_identical(&scene, &format!("{waves:?}"));
    }
}

fn resumes_bit_identical(scene: &Scene, tag: &str) {
    let opts = |out: &std::path::Path| RunOptions {
        out: out.to_path_buf(),
        progress: false,
        ..Default::default()
    };
    let whole = temp_dir(&format!("open-whole-{tag}"));
    let a = sph_run::run(scene, &opts(&whole)).unwrap();
    let piece = temp_dir(&format!("open-piece-{tag}"));
    let mut o = opts(&piece);
    o.stop_at = Some(0.0917);
    let first = sph_run::run(scene, &o).unwrap();
    assert_eq!(first.status, Status::Interrupted, "{tag}");
    let b = sph_run::resume(&opts(&piece)).unwrap();
    assert_eq!(a.steps, b.steps, "{tag}");
    assert_eq!(a.state_digest, b.state_digest, "{tag}");
    assert_eq!(a.open_boundaries, b.open_boundaries, "{tag}");
    for f in ["particles.csv", "timeseries.csv"] {
        let x = std::fs::read(whole.join(f)).unwrap();
        let y = std::fs::read(piece.join(f)).unwrap();
        assert!(x == y, "{tag}: {f} differs after resuming");
    }
    let _ = std::fs::remove_dir_all(whole);
    let _ = std::fs::remove_dir_all(piece);
}

/// The shipped case's text with `from` replaced by `to`, loaded: the
/// field the error names.
fn refused(from: &str, to: &str) -> String {
    let text = sph_run::cases::get("channel_inflow").unwrap();
    assert!(text.contains(from), "{from}");
    let text = text.replace(from, to);
    match Scene::load(&text, "channel_inflow.ron", &[]) {
        Ok(_) => panic!("accepted {to}"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn bad_open_boundaries_are_refused_by_field() {
    let e = refused("periodic: (false, false)", "periodic: (true, false)");
    assert!(
        e.contains("open_boundaries[0].side") && e.contains("periodic"),
        "{e}"
    );
    let e = refused(
        "inlet(velocity: uniform(0.01), ramp: 0.1)),",
        "inlet(velocity: uniform(0.01), ramp: 0.1), layers: 1),",
    );
    assert!(
        e.contains("open_boundaries[0].layers") && e.contains("support"),
        "{e}"
    );
    let e = refused(
        "        OpenBoundarySpec(side: x_max, flow: outlet(pressure: 0.0)),\n",
        "",
    );
    assert!(
        e.contains("open_boundaries[0]") && e.contains("needs an outlet"),
        "{e}"
    );
    let e = refused("uniform(0.01)", "expression(speed: \"0.01 - 4*t\")");
    assert!(
        e.contains("open_boundaries[0].flow.velocity") && e.contains("negative"),
        "{e}"
    );
    let e = refused("uniform(0.01)", "uniform(-0.01)");
    assert!(e.contains("open_boundaries[0].flow.velocity"), "{e}");
    // A wall across the inlet's band.
    let e = refused(
        "    walls: [\n",
        "    walls: [\n        WallSpec(shape: plane(point: (-0.0001, 0.0), normal: (1.0, 0.0))),\n",
    );
    assert!(
        e.contains("open_boundaries[0].side") && e.contains("walls[0]"),
        "{e}"
    );
    let e = refused(
        "outlet(pressure: 0.0)",
        "outlet(pressure: 0.0, relaxation: Some(1.0))",
    );
    assert!(
        e.contains("open_boundaries[1].flow.relaxation") && e.contains("non_reflecting"),
        "{e}"
    );
    let e = refused(
        "outlet(pressure: 0.0)",
        "outlet(pressure: 0.0, waves: non_reflecting, relaxation: Some(-1.0))",
    );
    assert!(e.contains("open_boundaries[1].flow.relaxation"), "{e}");
    let e = refused("side: x_max", "side: x_min");
    assert!(
        e.contains("open_boundaries[1].side") && e.contains("already"),
        "{e}"
    );
}

/// The benchmark case's text with `from` replaced by `to`, loaded: the
/// field the error names.
fn refused_cylinder(from: &str, to: &str) -> String {
    let text = sph_run::cases::get("schafer_turek_2d1").unwrap();
    assert!(text.contains(from), "{from}");
    let text = text.replace(from, to);
    match Scene::load(&text, "schafer_turek_2d1.ron", &[]) {
        Ok(_) => panic!("accepted {to}"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn a_cylinder_channel_that_is_not_one_is_refused_by_field() {
    let circle =
        "        WallSpec(shape: circle(center: (0.2, 0.2), radius: 0.05, fluid_inside: false)),\n";
    let e = refused_cylinder(circle, "");
    assert!(
        e.contains("reference") && e.contains("exactly one circle"),
        "{e}"
    );
    let e = refused_cylinder(
        "fluid_inside: false)),",
        "fluid_inside: false), motion: (angular_velocity: constant(1.0))),",
    );
    assert!(
        e.contains("walls[2].motion") && e.contains("at rest"),
        "{e}"
    );
    let e = refused_cylinder("center: (0.2, 0.2)", "center: (0.2, 0.39)");
    assert!(e.contains("walls[2].shape") && e.contains("inside"), "{e}");
}

#[test]
fn the_coarse_confined_cylinder_reads_its_benchmark() {
    // Case 2D-1 at D/5 (about 2,300 particles, 6 s): measured C_D +17%,
    // Δp +18%, L_a 0.040 m (the benchmark's 0.085), outflux/influx −0.1%
    // (at D/10: C_D +0.9–2.2%; docs/validation.md). What the coarse level
    // must show: it is read as the benchmark, the drag is the benchmark's
    // to within the coarse level's error, the flow separates behind the
    // cylinder, and the channel passes its inflow.
    let scene = case("schafer_turek_2d1", &["resolution.spacing=0.02"]);
    let (s, out) = run(&scene, "open-cylinder");
    assert_eq!(s.status, Status::Completed);
    let c = s.cylinder_channel.as_ref().expect("the cylinder's result");
    let b = c.benchmark.as_ref().expect("the scene is case 2D-1");
    assert_eq!(b.case, "2D-1");
    assert!((c.reynolds / 20.0 - 1.0).abs() < 1e-4, "Re {}", c.reynolds);
    assert!(
        b.drag_error.abs() < 0.25,
        "C_D {} against {}",
        c.drag_coefficient,
        b.drag_coefficient
    );
    assert!(
        c.pressure_difference > 0.0 && b.pressure_difference_error.abs() < 0.4,
        "Δp {} against {}",
        c.pressure_difference,
        b.pressure_difference
    );
    assert!(
        c.recirculation_length > 0.0 && c.recirculation_length < 2.0 * b.recirculation_length,
        "L_a {}",
        c.recirculation_length
    );
    let [inlet, outlet] = [&s.open_boundaries[0], &s.open_boundaries[1]];
    let rel = (outlet.flux / inlet.flux - 1.0).abs();
    assert!(rel < 0.01, "flux out/in − 1 = {rel:e}");
    assert!(out.join("cylinder.svg").exists());
    let _ = std::fs::remove_dir_all(out);
}
