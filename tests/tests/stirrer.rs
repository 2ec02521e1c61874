//! A square stirrer turning in a circular container keeps the liquid's
//! volume once particle shifting keeps the particles from clumping.
//!
//! Without shifting, the pressure noise of the liquid sheared past the
//! turning walls takes particles below the (zero) background pressure,
//! where the tensile instability pairs them up and opens voids
//! (nearest-neighbour distance 0.69 of a spacing on average at 3 s, in no
//! preferred direction); the kernel sums of that arrangement read the
//! density high with the number of particles per area unchanged, so the
//! mean density and pressure climb uniformly, by about 1.2% at
//! `c = 0.02 m/s` over 3 s (falling as about `1/c`), and particles slip to
//! within a few hundredths of a spacing of the faces. Fickian shifting with
//! the summation density keeps the arrangement even: the run checks the
//! liquid's volume, the clearance at the faces and the torques' balance,
//! and that a run without shifting is warned about.

use sph_run::{Scene, Simulation, Status};
use sph_tests::{columns, run};

const HALF_SIDE: f64 = 3e-4;
const OMEGA: f64 = 2.0;
const END: f64 = 2.0;

/// The turning square to `END` with further overrides.
fn stirrer(extra: &[&str]) -> Scene {
    sph_tests::square_stirrer(END, extra)
}

#[test]
fn a_shifted_liquid_keeps_its_volume_beside_a_turning_square() {
    let plain = Simulation::new(&stirrer(&[])).expect("builds");
    let warning = sph_run::check::clumping_warning(&plain).expect("a warning");
    assert!(
        warning.contains("walls[0]") && warning.contains("particle_shifting"),
        "{warning}"
    );
    let scene = stirrer(&[
        "density=summation",
        r#"particle_shifting={"fickian":{"coefficient":30,"max_shift":0.2}}"#,
    ]);
    let sim = Simulation::new(&scene).expect("builds");
    assert!(sph_run::check::clumping_warning(&sim).is_none());
    let (dx, n0) = (sim.derived.dx, sim.derived.particles);
    let rho0 = scene.material.rho0;
    let (s, out) = run(&scene, "stirrer-shifted");
    assert_eq!(s.status, Status::Completed);
    let c = columns(&out.join("particles.csv"), &["x", "y", "rho", "m"]);
    let _ = std::fs::remove_dir_all(out);
    assert_eq!(c[0].len(), n0, "no particle lost");

    // The liquid's volume Σ m/ρ against its volume at rest, N m/ρ0.
    // Measured: −0.26% at 1,000 particles (t = 2 s; −0.27% at 3 and 8 s;
    // unshifted −1.2% at 3 s);
    // the residual is the summation's reading of an isotropic but no
    // longer lattice-like arrangement. A bound of 0.6% is half the
    // unshifted figure.
    let volume: f64 = (c[3].iter().zip(&c[2])).map(|(m, rho)| m / rho).sum();
    let at_rest = c[3].iter().sum::<f64>() / rho0;
    let change = volume / at_rest - 1.0;
    eprintln!("volume change {change:+.4e}");
    assert!(change.abs() < 6e-3, "volume {change}");

    // Clearance at the faces, in the square's turned frame. Measured: at
    // least 0.23 spacings (unshifted: a particle 0.035 spacings inside a
    // face at 3 s); the liquid is filled half a spacing off.
    let (sin, cos) = (-OMEGA * END).sin_cos();
    let clearance = (c[0].iter().zip(&c[1]))
        .map(|(&x, &y)| {
            let (u, v) = (cos * x - sin * y, sin * x + cos * y);
            u.abs().max(v.abs()) - HALF_SIDE
        })
        .fold(f64::INFINITY, f64::min);
    eprintln!("least clearance {:.3} dx", clearance / dx);
    assert!(clearance > 0.15 * dx, "clearance {}", clearance / dx);

    // The stirrer's torque and its container's balance once the spin-up has
    // decayed (viscous time about 0.5 s over the widest gap), up to the
    // angular momentum the shift itself carries (it moves particles with
    // their velocities): measured 2.4% at 2 s, 1.9% at 3 and 8 s (0.75–1.2%
    // unshifted, `turning_torques.rs`).
    let (stirrer, container) = (
        s.wall_loads[0].mean_last_tenth.torque,
        s.wall_loads[1].mean_last_tenth.torque,
    );
    let balance = (stirrer + container) / container;
    eprintln!("stirrer {stirrer:.4e}, container {container:.4e}, balance {balance:+.4}");
    assert!(container > 0.0 && balance.abs() < 0.03, "balance {balance}");
}

/// The shipped Taylor–Couette annulus with its inner circle turning 40
/// times faster (2 rad/s, the sound speed raised to 0.4 m/s to keep the
/// case's Mach number, 1,000 particles, t = 1 s): the surface slides about
/// 20 spacings past the liquid instead of under one. Unshifted, the
/// clumped liquid's velocity field is 4.9% (RMS of `ω1 R1`) from the exact
/// `A r + B/r` (0.64% at the case's own speed); Fickian shifting under the
/// continuity density brings it to 1.24%. (Under the summation density
/// the shifted run is 36% off, with radial velocities of a quarter of the
/// wall's speed: not understood, `docs/validation.md`.)
#[test]
fn a_fast_turning_circle_keeps_its_couette_profile_with_shifting() {
    let over = [
        "resolution.particles=1000",
        "walls.0.motion.angular_velocity.constant=2.0",
        "material.sound_speed=0.4",
    ];
    let plain = sph_tests::case("taylor_couette", &over);
    let sim = Simulation::new(&plain).expect("builds");
    assert!(sph_run::check::clumping_warning(&sim).is_some());
    let shift = r#"particle_shifting={"fickian":{"coefficient":30,"max_shift":0.2}}"#;
    let shifted = sph_tests::case("taylor_couette", &[over[0], over[1], over[2], shift]);
    let l2 = |scene: &Scene, tag: &str| {
        let (s, out) = run(scene, tag);
        let _ = std::fs::remove_dir_all(out);
        assert_eq!(s.status, Status::Completed, "{tag}");
        s.reference_errors.expect("a reference").l2
    };
    let (unshifted, shifted) = (l2(&plain, "tc-fast"), l2(&shifted, "tc-fast-shifted"));
    eprintln!("velocity L2: unshifted {unshifted:.4e}, shifted {shifted:.4e}");
    // Measured 4.90e-2 and 1.24e-2; the bound for the shifted run sits
    // between its figure and the unshifted one's, and the unshifted must
    // stay well above it (the test would pass vacuously if the fast turn
    // did not disturb the liquid).
    assert!(shifted < 2e-2, "shifted {shifted}");
    assert!(unshifted > 2.0 * shifted, "unshifted {unshifted}");
}

/// Under the summation density, which reads the wall particles' positions
/// only, a circle turning about its centre turns its wall particles with
/// it: the shipped annulus under summation at 1,000 particles is 0.54%
/// (RMS of `ω1 R1`) from the exact profile, against 5.9% with the particles
/// held in place (a staircase the liquid slides over) and 0.64% under the
/// case's continuity density. The bound sits between the two figures.
#[test]
fn the_summation_density_turns_a_circles_wall_particles_with_it() {
    let scene = sph_tests::case(
        "taylor_couette",
        &["resolution.particles=1000", "density=summation"],
    );
    let (s, out) = run(&scene, "tc-summation");
    let _ = std::fs::remove_dir_all(out);
    assert_eq!(s.status, Status::Completed);
    let l2 = s.reference_errors.expect("a reference").l2;
    eprintln!("velocity L2 under summation: {l2:.4e}");
    assert!(l2 < 1e-2, "L2 {l2}");
}
