//! The walls' loads integrated over the steps (`Simulation::wall_impulses`,
//! the `impulse_*` columns of `wall_forces.csv`, the summary's
//! `mean_last_tenth`).
//!
//! A kick-drift-kick step changes the liquid's momentum by `dt/2` times
//! the sum of the two evaluations' forces, and the fluid's own pair terms
//! cancel in pairs (`m_i m_j (p_i/ρ_i² + p_j/ρ_j²) ∇W_ij` on `i` and its
//! negative on `j`, the viscous pairs likewise). So over any run of steps
//! the liquid's momentum change is the body force's impulse less the
//! walls' integrated loads, to round-off, under every wall model and
//! shape. The summary's mean over the last tenth is the difference of the
//! integrated loads over that time, as `wall_forces.csv` gives them.

use sph_core::DVec2;
use sph_run::{Simulation, Status};
use sph_tests::{case, columns, run};

/// The liquid's momentum `Σ m v` (kg·m/s per metre of depth).
fn momentum(sim: &Simulation) -> DVec2 {
    let p = &sim.particles;
    (0..p.len()).map(|i| p.m[i] * p.v[i]).sum()
}

/// The walls' integrated force, summed over the walls.
fn impulse(sim: &Simulation) -> DVec2 {
    sim.wall_impulses()
        .total()
        .iter()
        .map(|l| DVec2::new(l.force[0], l.force[1]))
        .sum()
}

/// The momentum balance's residual over `steps` steps after `settle`
/// steps, relative to the body force's impulse over them plus the walls'
/// (the sizes of what balances).
fn residual(name: &str, overrides: &[&str], settle: usize, steps: usize) -> f64 {
    let scene = case(name, overrides);
    let g = DVec2::from(scene.body_force);
    let mut sim = Simulation::new(&scene).expect("builds");
    let mass: f64 = sim.particles.m.iter().sum();
    for _ in 0..settle {
        sim.step(f64::INFINITY).expect("steps");
    }
    let (p0, j0, t0) = (momentum(&sim), impulse(&sim), sim.time);
    for _ in 0..steps {
        sim.step(f64::INFINITY).expect("steps");
    }
    let (p1, j1, t1) = (momentum(&sim), impulse(&sim), sim.time);
    let body = mass * g * (t1 - t0);
    let walls = j1 - j0;
    let r = (p1 - p0) - (body - walls);
    let scale = body.length() + walls.length();
    assert!(scale > 0.0, "{name}: nothing to balance");
    eprintln!(
        "{name} {overrides:?}: |ΔP − (G − J)| = {:.3e} of {:.3e} ({:.2e})",
        r.length(),
        scale,
        r.length() / scale
    );
    r.length() / scale
}

/// Every wall model, plane walls, circles and a box: the balance holds
/// to round-off. The residual is that of summing some 10⁵–10⁶ pair
/// terms, each exact to a few ulps, against the impulses they make; the
/// bound `1e-9` is far above it and far below any missed share (one
/// particle's wall term in one step is some 1e-4 of the total here).
#[test]
fn the_walls_impulses_and_the_body_force_balance_the_liquids_momentum() {
    let cases: &[(&str, &[&str])] = &[
        ("poiseuille", &["resolution.particles=300"]),
        (
            "poiseuille",
            &["resolution.particles=300", "wall_model=dummy"],
        ),
        (
            "poiseuille",
            &["resolution.particles=300", "wall_model=semi_analytic"],
        ),
        ("tube", &["resolution.particles=300"]),
        ("dam_break", &["resolution.particles=300"]),
        ("cylinder_array", &["resolution.particles=400"]),
        (
            "cylinder_array",
            &["resolution.particles=400", "wall_model=mirror"],
        ),
        ("taylor_couette", &["resolution.particles=400"]),
    ];
    for (name, overrides) in cases {
        let r = residual(name, overrides, 40, 200);
        assert!(r < 1e-9, "{name} {overrides:?}: residual {r:.3e}");
    }
}

/// The summary's mean load over the last tenth is the difference of the
/// integrated loads `wall_forces.csv` gives over that time, and the
/// instantaneous rows scatter about it.
#[test]
fn the_summarys_mean_is_the_integrated_loads_difference() {
    let scene = case(
        "poiseuille",
        &[
            "resolution.particles=300",
            "time.end=0.2",
            "probes.error_times=[]",
            "wall_model=dummy",
        ],
    );
    let (s, out) = run(&scene, "impulse-mean");
    assert_eq!(s.status, Status::Completed);
    let cols = columns(
        &out.join("wall_forces.csv"),
        &["t", "wall", "fx", "impulse_x", "angular_impulse"],
    );
    for (w, load) in s.wall_loads.iter().enumerate() {
        let rows: Vec<usize> = (0..cols[0].len())
            .filter(|&k| cols[1][k] == w as f64)
            .collect();
        let last = *rows.last().expect("rows");
        let first = rows
            .iter()
            .copied()
            .find(|&k| cols[0][k] >= cols[0][last] - load.mean_span * (1.0 + 1e-12))
            .expect("a first row");
        let span = cols[0][last] - cols[0][first];
        assert!((span - load.mean_span).abs() <= 1e-12 * span, "wall {w}");
        let mean = (cols[3][last] - cols[3][first]) / span;
        // The file's numbers are printed to 17 significant digits.
        let tol = 1e-12 * (cols[3][last].abs() / span).max(mean.abs());
        assert!(
            (mean - load.mean_last_tenth.force[0]).abs() <= tol,
            "wall {w}: {mean} from the file, {} in the summary",
            load.mean_last_tenth.force[0]
        );
        // The integrated torque starts at zero and the force's integral
        // grows with the mean wall load (the walls hold the flow back).
        assert_eq!(cols[4][rows[0]], 0.0);
        assert!(cols[3][last].abs() > 0.0);
    }
    let _ = std::fs::remove_dir_all(out);
}

/// The same loads and integrals on one thread as on two.
#[test]
fn the_integrated_loads_do_not_depend_on_the_thread_count() {
    let scene = case(
        "cylinder_array",
        &["resolution.particles=1800", "wall_model=dummy"],
    );
    let steps = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .expect("a pool");
        pool.install(|| {
            let mut sim = Simulation::new(&scene).expect("builds");
            for _ in 0..60 {
                sim.step(f64::INFINITY).expect("steps");
            }
            (sim.wall_loads().clone(), sim.wall_impulses().clone())
        })
    };
    let (one, two) = (steps(1), steps(2));
    assert_eq!(one, two);
}
