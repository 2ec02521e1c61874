//! The torque a turning wall feels: circular Couette flow with the inner
//! circle turning, the outer one turning, and both turning opposite ways.
//! Each circle's mean torque over the last tenth must be the exact
//! `∓4π μ B` per unit depth, and the two must balance (the liquid's
//! angular momentum is steady), under every viscous readout the walls use:
//! the pair terms' `μ ∂u/∂n` plus the turning wall's own `μ (∇u)ᵀ·n`.

use sph_core::analytic::TaylorCouette;
use sph_run::{Scene, Status};
use sph_tests::run;
use std::f64::consts::PI;

const R2: f64 = 1e-3;
const NU: f64 = 1e-6;
const RHO0: f64 = 1000.0;

/// The shipped annulus with the inner radius `r1` and the circles turning
/// at `w1` and `w2` (rad/s), at `particles` particles.
fn annulus(r1: f64, w1: f64, w2: f64, particles: usize) -> Scene {
    let text = sph_run::cases::get("taylor_couette").unwrap();
    let inner = "circle(center: (0.0, 0.0), radius: 0.0005, fluid_inside: false),\n            motion: (angular_velocity: constant(0.05)),";
    let outer = "WallSpec(shape: circle(center: (0.0, 0.0), radius: 0.001, fluid_inside: true))";
    assert!(
        text.contains(inner) && text.contains(outer),
        "the shipped annulus changed"
    );
    let text = text
        .replace(
            inner,
            &format!("circle(center: (0.0, 0.0), radius: {r1:?}, fluid_inside: false),\n            motion: (angular_velocity: constant({w1:?})),"),
        )
        .replace(
            outer,
            &format!("WallSpec(shape: circle(center: (0.0, 0.0), radius: 0.001, fluid_inside: true), motion: (angular_velocity: constant({w2:?})))"),
        );
    Scene::load(
        &text,
        "taylor_couette",
        &[format!("resolution.particles={particles}")],
    )
    .expect("valid scene")
}

/// The relative errors of the torques on the inner and outer circles
/// (means over the last tenth) against `∓4π μ B`, and of their sum.
fn torque_errors(r1: f64, w1: f64, w2: f64, particles: usize) -> [f64; 3] {
    let tag = format!("tq-{r1}-{w1}-{w2}-{particles}");
    let (s, out) = run(&annulus(r1, w1, w2, particles), &tag);
    assert_eq!(s.status, Status::Completed, "{tag}");
    let _ = std::fs::remove_dir_all(out);
    let exact = TaylorCouette {
        inner: r1,
        outer: R2,
        omega_inner: w1,
        omega_outer: w2,
        nu: NU,
    };
    let (_, b) = exact.coefficients();
    let want = -4.0 * PI * RHO0 * NU * b;
    let inner = s.wall_loads[0].mean_last_tenth.torque;
    let outer = s.wall_loads[1].mean_last_tenth.torque;
    let e = [
        inner / want - 1.0,
        -outer / want - 1.0,
        (inner + outer) / want,
    ];
    eprintln!(
        "{tag}: inner {:+.3}%, outer {:+.3}%, sum {:+.3}% of 4πμ|B|",
        100.0 * e[0],
        100.0 * e[1],
        100.0 * e[2]
    );
    e
}

/// Each torque and the balance within `tol` of `4π μ |B|`.
fn check(r1: f64, w1: f64, w2: f64, tol: f64) {
    let e = torque_errors(r1, w1, w2, 3000);
    assert!(
        e.iter().all(|e| e.abs() < tol),
        "R1 = {r1}, ω = ({w1}, {w2}): {e:?}"
    );
}

// Measured at 3,000 particles (inner, outer, sum), in % of 4πμ|B|: radius
// ratio 0.5 — inner turning −0.6, +0.6, −1.2; outer turning +0.3, −2.0,
// +2.3; counter-rotating −0.2, −0.1, −0.1; ratio 0.7 — +0.5, +1.1, −0.6;
// +0.3, −0.5, +0.8; +0.8, +0.9, −0.2. Before the turning wall's stress
// part was counted, the turning inner circle read 39% low and a turning
// outer one 5.96 times the torque. The bound is the largest of these with
// a third of it to spare; what is left is the pair readout's discretisation
// at the turning wall, which converges (next test).
const TOLERANCE: f64 = 0.03;

#[test]
fn the_turning_inner_circle_reads_its_torque() {
    check(5e-4, 0.05, 0.0, TOLERANCE);
    check(7e-4, 0.05, 0.0, TOLERANCE);
}

#[test]
fn the_turning_outer_circle_reads_its_torque() {
    check(5e-4, 0.0, 0.05, TOLERANCE);
    check(7e-4, 0.0, 0.05, TOLERANCE);
}

#[test]
fn counter_rotating_circles_read_their_torques() {
    check(5e-4, 0.05, -0.025, TOLERANCE);
    check(7e-4, 0.05, -0.025, TOLERANCE);
}

/// The turning outer circle's error falls with resolution (3.5% at 1,000
/// particles, 2.0% at 3,000, 1.1% at 12,000 measured); at radius ratio 0.3
/// the wall's own stress part is five times the torque, so the pair
/// readout's error counts five times over (9% at 3,000 measured).
#[test]
fn a_turning_wall_s_torque_converges() {
    let coarse = torque_errors(5e-4, 0.0, 0.05, 1000)[1].abs();
    let fine = torque_errors(5e-4, 0.0, 0.05, 3000)[1].abs();
    assert!(fine < 0.75 * coarse, "{coarse} -> {fine}");
    let narrow = torque_errors(3e-4, 0.0, 0.05, 3000)[1].abs();
    assert!(narrow < 0.12, "{narrow}");
}

/// A square stirrer (half-side 0.3 mm, 2 rad/s) in the shipped annulus's
/// outer circle: the torques on the stirrer and on the container at rest
/// balance once the spin-up (viscous time about 0.5 s over the widest gap)
/// has decayed. Measured from the integrated loads over the last tenth to
/// t = 2 s: 1.16% of the container's torque at 1,000 particles (0.85% at
/// 2,000 to t = 3 s). Without the turning wall's stress part,
/// `2 μ ω A` (a third of the torque here), they would differ by a third.
#[test]
fn a_turning_square_and_its_container_balance_their_torques() {
    let scene = sph_tests::square_stirrer(2.0, &[]);
    let (s, out) = run(&scene, "stirrer");
    assert_eq!(s.status, Status::Completed);
    let _ = std::fs::remove_dir_all(out);
    let (stirrer, container) = (
        s.wall_loads[0].mean_last_tenth.torque,
        s.wall_loads[1].mean_last_tenth.torque,
    );
    let mu_omega_area = RHO0 * NU * 2.0 * 0.0006 * 0.0006;
    assert!(container > 4.0 * mu_omega_area, "container {container}");
    let balance = (stirrer + container) / container;
    eprintln!("stirrer {stirrer:.4e}, container {container:.4e}, balance {balance:+.4}");
    assert!(balance.abs() < 0.02, "balance {balance}");
}
