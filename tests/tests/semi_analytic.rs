//! Wall model 4 (`semi_analytic`, `docs/model.md` §4.4): the walls' own
//! surfaces, no wall particles and no ghosts. Channel flows against their
//! analytic profiles at resolutions CI affords, every kernel, walls away
//! from the domain's edges; the scene check's refusal of a wall it cannot
//! integrate.
//!
//! The bounds come from the measurements in `docs/validation.md` ("Wall
//! model 4"), each about 1.3 to 2 times the measured value.

use sph_run::Status;
use sph_tests::{case, run};

/// Poiseuille L2 (of the peak) at ~300 and ~1000 particles: near steady
/// (t = 1 s) at each, the transient at t = 0.1 s at each, and the
/// transient's observed order between them.
fn poiseuille_pair(extra: &[&str], tag: &str) -> ([f64; 2], [f64; 2], f64) {
    let (mut steady, mut transient, mut dx) = ([0.0; 2], [0.0; 2], [0.0; 2]);
    for (k, n) in [300, 1000].into_iter().enumerate() {
        let count = format!("resolution.particles={n}");
        let mut o = vec!["wall_model=semi_analytic", count.as_str()];
        o.extend_from_slice(extra);
        let scene = case("poiseuille", &o);
        let (s, out) = run(&scene, &format!("semi-{tag}-{n}"));
        assert_eq!(s.particles_outside, 0, "{tag} at {n}");
        // No stand-ins, yet the renormalised density stays at ρ0 (measured
        // 2.4e-5 at most).
        assert!(
            s.max_density_deviation < 1e-4,
            "{tag} at {n}: {}",
            s.max_density_deviation
        );
        steady[k] = s.reference_errors.expect("a reference").l2;
        transient[k] = s.reference_errors_at[0].l2;
        dx[k] = s.derived.dx;
        let _ = std::fs::remove_dir_all(out);
    }
    let order = (transient[0] / transient[1]).ln() / (dx[0] / dx[1]).ln();
    (steady, transient, order)
}

#[test]
fn poiseuille_converges_at_second_order_under_every_kernel() {
    // Measured (L2 near steady at 289 / 1024 particles; at t = 0.1 s at
    // 289 / 1024, order):
    //   cubic 1.3    3.8e-5 / 4.1e-5; 1.26e-3 / 3.56e-4, 2.00
    //   Wendland 1.4 5.7e-5 / 9.0e-5; 1.30e-3 / 3.66e-4, 2.00
    //   quintic 1.2  4.4e-6 / 5.5e-6; 1.59e-3 / 4.49e-4, 2.00
    // Near steady the error is the sliding rows' residue that the mirror
    // and dummy models leave too (5e-5, `docs/validation.md`), not the
    // wall's: the bound 1.5e-4 is 1.7 times the largest. A wall slip would
    // show as a steady offset of the profile several times larger (the
    // tangential hydrostatic continuation's drag was 2.4e-3 at 289).
    for kernel in ["cubic_spline:1.3", "wendland_c2:1.4", "quintic_spline:1.2"] {
        let (name, ratio) = kernel.split_once(':').expect("kernel:ratio");
        let k = format!("kernel={name}");
        let r = format!("h_over_dx={ratio}");
        let (steady, transient, order) = poiseuille_pair(&[&k, &r], name);
        for e in steady {
            assert!(e < 1.5e-4, "{name}: steady L2 {steady:?}");
        }
        assert!(
            order > 1.8,
            "{name}: observed order {order} at t = 0.1 s ({transient:?})"
        );
    }
}

/// The Poiseuille channel at 400 particles driven by `force` (m/s²) with
/// sound speed `c` (m/s) to `end` (s): completed, its largest density
/// deviation and its L2 at the end.
fn driven_channel(force: &str, c: &str, end: &str, tag: &str) -> (f64, f64) {
    let (force, c, end) = (
        format!("body_force=[{force},0]"),
        format!("material.sound_speed={c}"),
        format!("time.end={end}"),
    );
    let scene = case(
        "poiseuille",
        &[
            "wall_model=semi_analytic",
            "resolution.particles=400",
            end.as_str(),
            force.as_str(),
            c.as_str(),
        ],
    );
    let (s, out) = run(&scene, tag);
    assert!(
        matches!(s.status, Status::Completed),
        "{tag}: {:?}",
        s.status
    );
    let e = s.reference_errors.expect("a reference").l2;
    let _ = std::fs::remove_dir_all(out);
    (s.max_density_deviation, e)
}

/// A channel driven hard enough that its rows slide some two hundred
/// spacings past each other (Re = U L/ν = 5, Mach 0.05, to t = 2 s, 400
/// particles): the first row stays a row.
#[test]
fn sheared_rows_stay_in_order_beside_the_surfaces() {
    // Measured: density deviation 2.6e-3 (dummy walls 2.7e-3), L2 3.0e-3
    // (dummy 3.8e-3). With the wall's continuity term taken as the exact
    // `ρ (v − v_w)·∇γ_s` the first row broke up: 3.4e-2 and 5.2e-2.
    let (density, l2) = driven_channel("0.04", "0.1", "2", "semi-sheared-rows");
    assert!(density < 1e-2, "density deviation {density}");
    assert!(l2 < 1.5e-2, "L2 {l2}");
}

/// The same channel driven ten times harder (Re = 50, Mach 0.05, to
/// t = 1 s): the rows slide some thousand spacings.
#[test]
fn an_inertial_channel_keeps_its_rows() {
    // Measured (400 particles): density deviation 2.7e-3, L2 at t = 0.4 s
    // 1.48e-2 and at t = 1 s 1.4e-2 (dummy walls: 1.3e-2, 1.35e-2, 1.7e-1,
    // their first row drifting). With the walls' density and uniform
    // pressure taken from the exact `γ_s` (completed sums, no rows) the
    // first row's zig-zag grew from round-off until the watchdog stopped
    // the run at t = 0.74 s.
    let scene = case(
        "poiseuille",
        &[
            "wall_model=semi_analytic",
            "resolution.particles=400",
            "time.end=1",
            "body_force=[0.4,0]",
            "material.sound_speed=1",
        ],
    );
    let (s, out) = run(&scene, "semi-inertial-rows");
    assert!(matches!(s.status, Status::Completed), "{:?}", s.status);
    let density = s.max_density_deviation;
    // Peak speed 0.05 m/s against c = 1 m/s: density swings of order
    // Ma² = 2.5e-3; 1e-2 leaves room for the start-up transient.
    assert!(density < 1e-2, "density deviation {density}");
    let at = (s.reference_errors_at.iter())
        .find(|r| (r.time - 0.4).abs() < 1e-9)
        .expect("the error at t = 0.4 s");
    assert!(at.l2 < 2.5e-2, "L2 at 0.4 s {}", at.l2);
    // The profile holds to the end: a wall row that drifted would carry
    // the error well past that (dummy walls reach 0.17).
    let end = s.reference_errors.as_ref().expect("a reference").l2;
    assert!(end < 2.5e-2, "L2 at t = 1 s {end}");
    let _ = std::fs::remove_dir_all(out);
}

/// The paper's tube (continuity, artificial viscosity, a background
/// pressure of 1 kPa, Re about 100) runs under the surfaces to t = 0.5 s.
#[test]
fn the_paper_s_tube_runs_beside_the_surfaces() {
    // Measured (400 particles): completed, density deviation 6.5e-3
    // (dummy walls 9.4e-3), nothing outside or past a wall. Without the
    // rows the watchdog stopped it at t = 0.38 s.
    let scene = case(
        "tube",
        &[
            "wall_model=semi_analytic",
            "resolution.particles=400",
            "time.end=0.5",
        ],
    );
    let (s, out) = run(&scene, "semi-tube");
    assert!(matches!(s.status, Status::Completed), "{:?}", s.status);
    assert_eq!(s.particles_outside, 0);
    assert!(s.max_penetration_dx == 0.0, "{}", s.max_penetration_dx);
    assert!(
        s.max_density_deviation < 0.03,
        "density deviation {}",
        s.max_density_deviation
    );
    let _ = std::fs::remove_dir_all(out);
}

/// The hydrostatic tank (a box taken as its four sides' planes, a free
/// surface, continuity, artificial viscosity): the pressure at every
/// particle against `ρ0 g (H − y)`.
///
/// Under the case's own settings (cubic spline at `h/dx = 1.3`, `c0 = 10`
/// m/s) the bulk's error binds, not the walls': the kernel's lattice
/// moment `Σ V r ⊗ ∇W` is 1.05% off the identity at `h/dx = 1.3` (0.09% at
/// 2.0), which scales the hydrostatic gradient the particles settle to,
/// and the column's compression is `g H/c0² = 1%`. At `h/dx = 2`, `c0 =
/// 40` m/s and δ-SPH the bulk is accurate and the walls are measured.
#[test]
fn the_tank_holds_its_hydrostatic_pressure() {
    // Measured at 400 particles, the case's settings: pressure L2 0.83% of
    // ρ0 g H, the same as the tank of three planes.
    let scene = case(
        "hydrostatic",
        &["wall_model=semi_analytic", "resolution.particles=400"],
    );
    let (s, out) = run(&scene, "semi-tank");
    assert!(matches!(s.status, Status::Completed), "{:?}", s.status);
    assert_eq!(s.particles_outside, 0);
    let e = s.reference_errors.expect("a reference").l2;
    assert!(e < 1.5e-2, "pressure L2 {e}");
    let _ = std::fs::remove_dir_all(out);
    // The bulk made accurate: measured 0.10% at 400 particles (dummy walls
    // 0.23%), 0.090% at 1,024 and at 2,025 (dummy 0.15%, 0.13%): the
    // lattice moment's 0.09% floor. The target is 0.3%.
    let scene = case(
        "hydrostatic",
        &[
            "wall_model=semi_analytic",
            "resolution.particles=400",
            "h_over_dx=2.0",
            "material.sound_speed=40",
            "density_diffusion.molteni.delta=0.1",
        ],
    );
    let (s, out) = run(&scene, "semi-tank-bulk");
    assert!(matches!(s.status, Status::Completed), "{:?}", s.status);
    let e = s.reference_errors.expect("a reference").l2;
    assert!(e < 3e-3, "pressure L2 {e}");
    let _ = std::fs::remove_dir_all(out);
}

/// A box's corners at a wide support: the liquid in the box, cubic spline
/// at `h/dx = 1.7` (four spacings' reach), runs to its end with the
/// density near `ρ0 (1 + g H/c0²)`.
#[test]
fn a_box_s_corners_hold_at_a_wide_support() {
    // Measured at 400 particles: completes, density deviation 0.97%,
    // pressure L2 0.74%. When the box was integrated as its polygon, with
    // the fluid's deficit at its corners, the watchdog stopped it at t =
    // 0.03 s by a lower corner (and at h/dx = 2.0).
    let scene = case(
        "hydrostatic",
        &[
            "wall_model=semi_analytic",
            "resolution.particles=400",
            "h_over_dx=1.7",
            "density_diffusion.molteni.delta=0.1",
        ],
    );
    let (s, out) = run(&scene, "semi-box-wide");
    assert!(matches!(s.status, Status::Completed), "{:?}", s.status);
    assert!(
        s.max_density_deviation < 1.5e-2,
        "density deviation {}",
        s.max_density_deviation
    );
    let e = s.reference_errors.expect("a reference").l2;
    assert!(e < 1.5e-2, "pressure L2 {e}");
    let _ = std::fs::remove_dir_all(out);
}

/// The square array of cylinders (continuity density, a disc's exact
/// share from its table): the run completes, the density stays near ρ0,
/// and the drag against Sangani & Acrivos approaches the table with the
/// resolution.
#[test]
fn the_cylinder_array_runs_and_its_drag_approaches_the_table() {
    // Measured: drag +4.7% at 400 particles, +3.7% at 1,000 (dummy walls
    // -2.1% at 400); density deviation 5.8e-4 and 4.3e-3. Before the
    // continuity term completed the fluid's sum the density drifted beside
    // the circle until the watchdog stopped the run.
    let mut errors = Vec::new();
    for n in [400, 1000] {
        let count = format!("resolution.particles={n}");
        let scene = case(
            "cylinder_array",
            &["wall_model=semi_analytic", count.as_str()],
        );
        let (s, out) = run(&scene, &format!("semi-array-{n}"));
        assert!(matches!(s.status, Status::Completed), "{:?}", s.status);
        assert!(
            s.max_density_deviation < 8e-3,
            "{n}: density deviation {}",
            s.max_density_deviation
        );
        let d = s.array_drag.expect("the array's drag");
        errors.push(d.relative_error);
        let _ = std::fs::remove_dir_all(out);
    }
    assert!(errors.iter().all(|e| e.abs() < 0.08), "{errors:?}");
    assert!(errors[1].abs() < errors[0].abs(), "{errors:?}");
}

#[test]
fn walls_away_from_the_domain_s_edges_give_the_same_flow() {
    // The walls are surfaces, not the domain's edges: a domain reaching
    // past them changes nothing the model computes (measured: identical).
    let inside = case(
        "poiseuille",
        &["wall_model=semi_analytic", "resolution.particles=300"],
    );
    let mut wide = inside.clone();
    wide.domain.min[1] = -4e-4;
    wide.domain.max[1] = 1.3e-3;
    let (a, out_a) = run(&inside, "semi-edges-a");
    let (b, out_b) = run(&wide, "semi-edges-b");
    let (ea, eb) = (
        a.reference_errors.expect("reference").l2,
        b.reference_errors.expect("reference").l2,
    );
    assert!((ea - eb).abs() <= 1e-9 * ea.max(1e-12), "{ea} vs {eb}");
    let _ = std::fs::remove_dir_all(out_a);
    let _ = std::fs::remove_dir_all(out_b);
}

#[test]
fn couette_is_exact_to_round_off_and_its_transient_converges() {
    // The velocity's continuation through the wall is exact for a linear
    // profile: measured steady L2 8.7e-7 at 289 particles; transient at
    // t = 0.1 s 1.08e-3 (289) and 3.0e-4 (1024).
    let scene = case(
        "couette",
        &["wall_model=semi_analytic", "resolution.particles=300"],
    );
    let (s, out) = run(&scene, "semi-couette");
    let e = s.reference_errors.expect("a reference");
    assert!(e.l2 < 1e-5, "steady L2 {}", e.l2);
    assert!(
        s.reference_errors_at[0].l2 < 2e-3,
        "{:?}",
        s.reference_errors_at[0]
    );
    let _ = std::fs::remove_dir_all(out);
}

#[test]
fn the_implicit_viscous_rows_carry_the_wall_s_shear() {
    // Crank–Nicolson with the wall's shear in its rows. At the case's
    // step the error at t = 0.5 s is the scheme's in time, shared by every
    // wall model (measured at 289 particles: 4.12e-3 here, 4.10e-3 under
    // mirror walls, 4.13e-3 under dummy walls); the wall's rows must not
    // add to it: within 2% of the mirror model's.
    let run_with = |wall: &str| {
        let model = format!("wall_model={wall}");
        let scene = case(
            "poiseuille_implicit",
            &[model.as_str(), "resolution.particles=300"],
        );
        let (s, out) = run(&scene, &format!("semi-implicit-{wall}"));
        assert!(matches!(s.status, Status::Completed), "{:?}", s.status);
        let _ = std::fs::remove_dir_all(out);
        s.reference_errors.expect("a reference").l2
    };
    let (semi, mirror) = (run_with("semi_analytic"), run_with("mirror"));
    assert!(
        (semi - mirror).abs() < 0.02 * mirror,
        "semi-analytic {semi}, mirror {mirror}"
    );
}

#[test]
fn a_polyline_wall_is_refused_by_the_check() {
    let mut scene = case("poiseuille", &["wall_model=semi_analytic"]);
    scene.walls[0].shape = sph_run::scene::ShapeSpec::Polyline {
        vertices: vec![[-0.1, 0.0], [1.1e-3, 0.0]],
    };
    let err = scene
        .validate("poiseuille")
        .expect_err("a polyline has no solid");
    let text = err.to_string();
    assert!(text.contains("walls[0].shape"), "{text}");
    assert!(text.contains("semi_analytic"), "{text}");
}
