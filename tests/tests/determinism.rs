//! Same scene, same result: every neighbour strategy and any thread count
//! give bit-identical particle states.

use sph_run::Simulation;
use sph_tests::case;

/// Every particle's position, velocity and density, bit for bit.
type State = Vec<(u64, u64, u64, u64, u64)>;

fn state(scene: &sph_run::Scene, steps: usize) -> State {
    state_and_builds(scene, steps).0
}

/// The end state bit for bit, and the neighbour-list builds it took.
fn state_and_builds(scene: &sph_run::Scene, steps: usize) -> (State, u64) {
    let mut sim = Simulation::new(scene).expect("builds");
    for _ in 0..steps {
        sim.step(f64::INFINITY).expect("steps");
    }
    let p = &sim.particles;
    let builds = sim.list_builds();
    let state = (0..p.len())
        .map(|i| {
            (
                p.x[i].x.to_bits(),
                p.x[i].y.to_bits(),
                p.v[i].x.to_bits(),
                p.v[i].y.to_bits(),
                p.rho[i].to_bits(),
            )
        })
        .collect();
    (state, builds)
}

#[test]
fn strategies_and_threads_agree_bit_for_bit() {
    // Enough steps for several neighbour-list rebuilds (forced by a zero
    // skin) and for the walls to act, under each wall model (model 3 also
    // splits a combined fluid-and-wall list; on the Couette case its wall
    // particles move with the lid).
    // The one-pass Heun step too (its fused pass writes only particle i's
    // entries, like the others).
    for (name, wall, integrator) in [
        ("tube", "penalty", "verlet"),
        ("tube", "mirror", "verlet"),
        ("tube", "dummy", "verlet"),
        ("tube", "penalty", "heun"),
        ("tube", "dummy", "heun"),
        ("couette", "dummy", "verlet"),
        ("poiseuille_implicit", "mirror", "verlet"),
        ("poiseuille_implicit", "dummy", "heun"),
        ("couette", "semi_analytic", "verlet"),
        ("poiseuille_implicit", "semi_analytic", "heun"),
    ] {
        agree(name, wall, integrator, &[]);
    }
}

/// The laminar term normalised by each particle's tensor, measured with
/// the walls' stand-ins: explicit beside moving wall particles, and in the
/// implicit solve under both models that fill their walls.
#[test]
fn the_particle_normalisation_agrees_bit_for_bit() {
    let per_particle = ["viscosity.laminar.normalisation=particle"];
    agree("couette", "dummy", "verlet", &per_particle);
    agree("poiseuille_implicit", "mirror", "verlet", &per_particle);
    agree("poiseuille_implicit", "dummy", "heun", &per_particle);
}

/// 300 steps of case `name` at 400 particles with a zero skin under wall
/// model `wall` and `integrator` (and the overrides `extra`) end in the
/// same state on every neighbour strategy and on 1, 2 and 3 threads.
fn agree(name: &str, wall: &str, integrator: &str, extra: &[&str]) {
    let mut o = vec![
        "resolution.particles=400".to_string(),
        "neighbor_skin=0".to_string(),
        format!("wall_model={wall}"),
        format!("integrator={integrator}"),
    ];
    o.extend(extra.iter().map(|e| e.to_string()));
    let o: Vec<&str> = o.iter().map(String::as_str).collect();
    let mut base = case(name, &o);
    if name == "tube" {
        base.body_force = [2000.0, 0.0];
    } else if name == "poiseuille_implicit" {
        // The implicit solve (faer, sequential) and model 3's fixed
        // point, with a new symbolic factorisation every step.
        base.timestep.cfl = 0.02;
    } else {
        // A fast lid, so the wall particles cross lattice cells.
        base.walls[1].velocity = [0.002, 0.0];
    }
    let reference = state(&base, 300);
    for strategy in ["bvh", "brute"] {
        let mut s = base.clone();
        s.neighbors = strategy.parse().unwrap();
        assert!(
            state(&s, 300) == reference,
            "{name}/{wall}/{integrator}: {strategy} differs from grid"
        );
    }
    for threads in [1, 2, 3] {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        let got = pool.install(|| state(&base, 300));
        assert!(
            got == reference,
            "{name}/{wall}/{integrator}: {threads} threads differ"
        );
    }
}

#[test]
fn outputs_do_not_depend_on_threads_or_strategy() {
    // Whole runs through the driver: every output file but the summary
    // (which records wall times) is byte-identical.
    let scene = case(
        "tube",
        &[
            "resolution.particles=300",
            "time.end=0.01",
            "time.until_settled=false",
        ],
    );
    let run_in = |threads: usize, strategy: &str, tag: &str| {
        let mut s = scene.clone();
        s.neighbors = strategy.parse().unwrap();
        let out = sph_tests::temp_dir(tag);
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            sph_run::run(
                &s,
                &sph_run::RunOptions {
                    out: out.clone(),
                    progress: false,
                    ..Default::default()
                },
            )
        })
        .unwrap();
        out
    };
    let a = run_in(1, "grid", "det-a");
    for (threads, strategy, tag) in [
        (2, "grid", "det-b"),
        (2, "bvh", "det-c"),
        (1, "brute", "det-d"),
    ] {
        let b = run_in(threads, strategy, tag);
        for f in [
            "particles.csv",
            "profile.csv",
            "pressure.csv",
            "timeseries.csv",
        ] {
            let x = std::fs::read(a.join(f)).unwrap();
            let y = std::fs::read(b.join(f)).unwrap();
            assert!(x == y, "{f} differs with {threads} threads and {strategy}");
        }
        let _ = std::fs::remove_dir_all(b);
    }
    let _ = std::fs::remove_dir_all(a);
}

#[test]
fn the_verlet_skin_does_not_change_explicit_results() {
    // Pairs beyond the support add exactly zero, and rows are sorted, so a
    // list with more of them (a larger skin, rebuilt less often) gives the
    // same sums bit for bit, under every wall model.
    for wall in ["penalty", "mirror", "dummy"] {
        let base = case(
            "tube",
            &["resolution.particles=300", &format!("wall_model={wall}")],
        );
        let mut reference = None;
        let mut builds = Vec::new();
        // Fixed skins, then the adaptive skin starting from two of them.
        for (skin, adaptive) in [
            (0.0, false),
            (0.05, false),
            (0.1, false),
            (0.3, false),
            (0.05, true),
            (0.3, true),
        ] {
            let mut s = base.clone();
            s.neighbor_skin = skin;
            s.adaptive_skin = adaptive;
            let (got, b) = state_and_builds(&s, 400);
            builds.push(b);
            match &reference {
                None => reference = Some(got),
                Some(r) => assert!(
                    got == *r,
                    "{wall}: skin {skin} (adaptive: {adaptive}) differs from skin 0"
                ),
            }
        }
        // The adaptive skin did choose its own lists: it built a different
        // number of them than the fixed skin it started from.
        assert_eq!(builds[0], 401, "{wall}: skin 0 rebuilds every step");
        assert!(
            builds[4] != builds[1] && builds[5] != builds[3],
            "{wall}: adaptive skin built as often as the fixed one: {builds:?}"
        );
    }
}
