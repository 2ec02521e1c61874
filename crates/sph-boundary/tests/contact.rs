//! A single particle against a wall, integrated with kick-drift-kick
//! leapfrog: resting penetration, restitution, friction, no force out of
//! contact, and no energy created.

use glam::DVec2;
use sph_boundary::{BoundarySurface, Contact, ContactSpec, HalfPlane, Shape};

/// The floor `y = 0` (fluid above).
fn floor(contact: Contact) -> BoundarySurface {
    BoundarySurface::fixed(
        Shape::HalfPlane(HalfPlane::new(DVec2::ZERO, DVec2::Y)),
        contact,
    )
}

/// Integrates one particle of mass `m` under gravity `g` against `wall` for
/// `steps` steps of `dt`; `each` sees (position, velocity) after every step.
fn integrate(
    wall: &BoundarySurface,
    m: f64,
    g: DVec2,
    (mut x, mut v): (DVec2, DVec2),
    dt: f64,
    steps: usize,
    mut each: impl FnMut(DVec2, DVec2),
) -> (DVec2, DVec2) {
    let acc = |x: DVec2, v: DVec2| g + wall.contact_force(x, v) / m;
    let mut a = acc(x, v);
    for _ in 0..steps {
        v += 0.5 * dt * a;
        x += dt * v;
        // Velocity for the force: predicted to the end of the step.
        a = acc(x, v + 0.5 * dt * a);
        v += 0.5 * dt * a;
        each(x, v);
    }
    (x, v)
}

#[test]
fn resting_penetration_is_mg_over_ks() {
    let m = 0.01;
    let g = 9.81;
    let contact = Contact::new(
        ContactSpec::Frequency {
            omega: 400.0,
            zeta: 0.3,
        },
        m,
    );
    let wall = floor(contact);
    let period = std::f64::consts::TAU / 400.0;
    let dt = period / 200.0;
    let (x, v) = integrate(
        &wall,
        m,
        DVec2::new(0.0, -g),
        (DVec2::new(0.0, 0.01), DVec2::ZERO),
        dt,
        40_000,
        |_, _| {},
    );
    let expect = contact.static_penetration(m * g);
    assert!((expect - m * g / contact.k_s).abs() < 1e-18);
    // At rest the only error is round-off: the equilibrium of the spring.
    assert!(
        ((-x.y) - expect).abs() < 1e-9 * expect,
        "{} vs {expect}",
        -x.y
    );
    assert!(v.length() < 1e-9);
}

#[test]
fn bounce_loses_the_energy_the_damping_ratio_predicts() {
    let m = 0.02;
    for zeta in [0.0, 0.05, 0.2, 0.5] {
        let contact = Contact::new(
            ContactSpec::Frequency {
                omega: 1000.0,
                zeta,
            },
            m,
        );
        let wall = floor(contact);
        let v0 = 0.5;
        let dt = std::f64::consts::TAU / 1000.0 / 2000.0;
        let mut deepest = 0.0f64;
        let (_, v) = integrate(
            &wall,
            m,
            DVec2::ZERO,
            (DVec2::new(0.0, 1e-4), DVec2::new(0.0, -v0)),
            dt,
            40_000,
            |x, _| deepest = deepest.max(-x.y),
        );
        let e = contact.restitution(m);
        let energy_ratio = (v.length() / v0).powi(2);
        // Leapfrog with dt = T/2000: the restitution to about 1e-3 (the
        // damper's jump at release is resolved to one step).
        assert!(
            (energy_ratio - e * e).abs() < 2e-3,
            "zeta {zeta}: kept {energy_ratio}, predicted {}",
            e * e
        );
        assert!(v.y > 0.0);
        if zeta == 0.0 {
            let pen = contact.max_penetration(v0, m);
            assert!((deepest - pen).abs() < 1e-3 * pen);
        }
    }
}

#[test]
fn sliding_particle_decelerates_at_mu_g() {
    let m = 0.01;
    let g = 9.81;
    let mu = 0.3;
    let contact = Contact::new(
        ContactSpec::Frequency {
            omega: 2000.0,
            zeta: 0.7,
        },
        m,
    )
    .with_friction(mu, 1e-4);
    let wall = floor(contact);
    let dt = 1e-6;
    // Settle first (no tangential motion), then launch along x.
    let (x, mut v) = integrate(
        &wall,
        m,
        DVec2::new(0.0, -g),
        (DVec2::new(0.0, 0.0), DVec2::ZERO),
        dt,
        20_000,
        |_, _| {},
    );
    v.x = 1.0;
    let t = 0.2;
    let (_, v_end) = integrate(
        &wall,
        m,
        DVec2::new(0.0, -g),
        (x, v),
        dt,
        (t / dt) as usize,
        |_, _| {},
    );
    let decel = (1.0 - v_end.x) / t;
    assert!(
        (decel - mu * g).abs() < 1e-6 * mu * g,
        "{decel} vs {}",
        mu * g
    );
    // And it comes to rest, it does not reverse.
    let (_, v_stop) = integrate(
        &wall,
        m,
        DVec2::new(0.0, -g),
        (x, v),
        dt,
        (0.5 / dt) as usize,
        |_, _| {},
    );
    assert!(v_stop.x.abs() < 1e-3 && v_stop.x >= -1e-12, "{}", v_stop.x);
}

#[test]
fn no_force_out_of_contact() {
    let contact = Contact::new(ContactSpec::Stiffness { k_s: 1e4, b_s: 3.0 }, 1.0)
        .with_friction(0.5, 1e-3)
        .with_radius(0.01);
    let wall = floor(contact);
    for y in [0.0100001, 0.02, 1.0, 1e9] {
        assert_eq!(
            wall.contact_force(DVec2::new(0.3, y), DVec2::new(1.0, -2.0)),
            DVec2::ZERO
        );
    }
    // Exactly at the contact radius: no penetration yet.
    assert_eq!(
        wall.contact_force(DVec2::new(0.3, 0.01), DVec2::new(1.0, -2.0)),
        DVec2::ZERO
    );
    assert!(wall.contact_force(DVec2::new(0.3, 0.009), DVec2::ZERO).y > 0.0);
}

#[test]
fn contact_never_adds_energy() {
    let m = 0.05;
    let mut s = 99u64;
    let mut rnd = || {
        s = s
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (s >> 11) as f64 / (1u64 << 53) as f64
    };
    for _ in 0..200 {
        let zeta = 0.3 * rnd();
        let mu = rnd();
        let contact =
            Contact::new(ContactSpec::Frequency { omega: 500.0, zeta }, m).with_friction(mu, 1e-6);
        let wall = floor(contact);
        let speed = 0.1 + rnd();
        let angle = -0.1 - 2.9 * rnd(); // downward, any slant
        let v0 = DVec2::from_angle(angle) * speed;
        let dt = std::f64::consts::TAU / 500.0 / 1000.0;
        let e0 = 0.5 * m * v0.length_squared();
        let mut worst = f64::NEG_INFINITY;
        let (x, v) = integrate(
            &wall,
            m,
            DVec2::ZERO,
            (DVec2::new(0.0, 1e-3), v0),
            dt,
            20_000,
            |x, v| {
                // Kinetic plus spring energy during contact.
                let pen = (-x.y).max(0.0);
                let e = 0.5 * m * v.length_squared() + 0.5 * contact.k_s * pen * pen;
                worst = worst.max(e);
            },
        );
        assert!(x.y > 0.0, "left the contact");
        let e1 = 0.5 * m * v.length_squared();
        // Frictionless and undamped, the energy is kept to the integrator's
        // O(dt²) error; here dissipation always wins by orders of magnitude.
        assert!(e1 <= e0 * (1.0 + 1e-6), "gained energy: {e0} -> {e1}");
        assert!(
            worst <= e0 * (1.0 + 1e-4),
            "energy peaked above the start: {e0} -> {worst}"
        );
    }
}

#[test]
fn stepped_friction_sticks_instead_of_chattering() {
    // A particle pressed on the floor, sliding slowly, with a step so long
    // that one step of full Coulomb friction would reverse its motion.
    let m = 0.01;
    let contact =
        Contact::new(ContactSpec::Stiffness { k_s: 1e3, b_s: 0.0 }, m).with_friction(0.5, 1e-9);
    let wall = floor(contact);
    let proj = sph_boundary::Surface::project(&wall, DVec2::new(0.0, -1e-3));
    let v = DVec2::new(1e-4, 0.0);
    let dt = 1e-3;
    let free = contact.force(&proj, v);
    let stepped = contact.force_stepped(&proj, v, m, dt);
    // Normal part untouched; friction capped at m v / dt (stops it exactly).
    assert_eq!(free.y, stepped.y);
    assert!((free.x + 0.5 * 1.0).abs() < 1e-12, "{}", free.x);
    assert!((stepped.x + m * 1e-4 / dt).abs() < 1e-15, "{}", stepped.x);
    assert!((v.x + stepped.x / m * dt).abs() < 1e-18);
    // Fast sliding is plain Coulomb friction.
    let fast = contact.force_stepped(&proj, DVec2::new(10.0, 0.0), m, dt);
    assert!((fast.x + 0.5).abs() < 1e-12);
}
