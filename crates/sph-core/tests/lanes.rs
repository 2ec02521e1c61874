//! The pair loops give the same bits on the AVX2 lanes as on the portable
//! lanes (`sph_core::lanes`), for every kernel and viscous term, on a
//! disordered periodic state with pairs beyond the support (a skin), a
//! pair at zero distance and pairs across the periodic seam. On a machine
//! without AVX2 both sides are the portable lanes and the test only checks
//! that the sums are finite.

use sph_core::density::{
    continuity_midpoint_at, continuity_midpoint_at_portable, summation_at, summation_at_portable,
};
use sph_core::forces::{Fields, particle_rates, particle_rates_portable};
use sph_core::{
    Artificial, CubicSpline, DVec2, Domain, Kernel, Laminar, NeighborList, NoViscosity,
    PairViscosity, QuinticSpline, WendlandC2,
};
use sph_neighbors::{NeighborSearch, UniformGrid};

struct State {
    domain: Domain,
    x: Vec<DVec2>,
    v: Vec<DVec2>,
    m: Vec<f64>,
    rho: Vec<f64>,
    inv_rho: Vec<f64>,
    pr2: Vec<f64>,
    c: Vec<f64>,
}

/// A 24 × 24 lattice shaken by a fixed pseudo-random sequence, with
/// velocities, densities and pressures that vary from particle to particle,
/// and one particle put exactly on top of another.
fn state() -> State {
    let mut seed = 0x2545_f491_4f6c_dd1du64;
    let mut rnd = move || {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        (seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5
    };
    let side = 24;
    let dx = 1.0 / side as f64;
    let domain = Domain::new(DVec2::ZERO, DVec2::new(1.0, 1.0), [true, false]);
    let mut x: Vec<DVec2> = (0..side * side)
        .map(|k| {
            let p = DVec2::new((k % side) as f64 + 0.5, (k / side) as f64 + 0.5) * dx;
            domain.wrap(p + 0.3 * dx * DVec2::new(rnd(), rnd()))
        })
        .collect();
    x[7] = x[8];
    let n = x.len();
    let v = (0..n).map(|_| DVec2::new(rnd(), rnd())).collect();
    let rho: Vec<f64> = (0..n).map(|_| 1000.0 * (1.0 + 0.01 * rnd())).collect();
    let inv_rho = rho.iter().map(|r| 1.0 / r).collect();
    let pr2 = rho
        .iter()
        .map(|r| 100.0 * (r / 1000.0 - 1.0) / (r * r))
        .collect();
    let c = (0..n).map(|_| 20.0 + rnd()).collect();
    let m = (0..n)
        .map(|_| dx * dx * 1000.0 * (1.0 + 0.1 * rnd()))
        .collect();
    State {
        domain,
        x,
        v,
        m,
        rho,
        inv_rho,
        pr2,
        c,
    }
}

fn list(s: &State, radius: f64) -> NeighborList {
    let mut list = NeighborList::default();
    UniformGrid::default()
        .build(&s.x, radius, &s.domain, &mut list)
        .unwrap();
    list
}

fn check<K: Kernel, V: PairViscosity>(kernel: K, visc: V, what: &str) {
    let s = state();
    // A 20% skin: pairs beyond the support must add exactly zero.
    let list = list(&s, 1.2 * kernel.support());
    assert!(list.mean_neighbors() > 10.0);
    let f = Fields {
        x: &s.x,
        v: &s.v,
        rho: &s.rho,
        inv_rho: &s.inv_rho,
        pr2: &s.pr2,
        c: &s.c,
        m: &s.m,
        lap: [&[], &[], &[]],
    };
    let bits = |a: f64| a.to_bits();
    for i in 0..s.x.len() {
        let (d1, a1) = particle_rates(&kernel, &visc, &list, &s.domain, &f, i);
        let (d2, a2) = particle_rates_portable(&kernel, &visc, &list, &s.domain, &f, i);
        assert!(d1.is_finite() && a1.is_finite(), "{what}: particle {i}");
        assert_eq!(
            [bits(d1), bits(a1.x), bits(a1.y)],
            [bits(d2), bits(a2.x), bits(a2.y)],
            "{what}: rates of particle {i}"
        );
        let r1 = summation_at(&kernel, &list, &s.domain, &s.x, &s.m, i);
        let r2 = summation_at_portable(&kernel, &list, &s.domain, &s.x, &s.m, i);
        assert!(r1 > 0.0, "{what}: density of particle {i}");
        assert_eq!(bits(r1), bits(r2), "{what}: summation of particle {i}");
        for half in [0.0, 1e-3] {
            let c1 = continuity_midpoint_at(&kernel, &list, &s.domain, (&s.x, &s.v, &s.m), half, i);
            let c2 = continuity_midpoint_at_portable(
                &kernel,
                &list,
                &s.domain,
                (&s.x, &s.v, &s.m),
                half,
                i,
            );
            assert!(c1.is_finite(), "{what}: continuity of particle {i}");
            assert_eq!(bits(c1), bits(c2), "{what}: continuity of particle {i}");
        }
    }
}

#[test]
fn avx2_lanes_give_the_portable_lanes_bits_for_every_kernel_and_viscosity() {
    eprintln!("AVX2 lanes in use: {}", sph_core::lanes::avx2());
    let h = 1.3 / 24.0;
    let art = Artificial {
        alpha: 0.1,
        beta: 0.2,
    };
    let lam = Laminar::new(1e-3);
    check(CubicSpline::new(h), art, "cubic, artificial");
    check(CubicSpline::new(h), lam, "cubic, laminar");
    check(CubicSpline::new(h), NoViscosity, "cubic, none");
    check(
        WendlandC2::new(h),
        (lam, art),
        "Wendland, laminar + artificial",
    );
    check(QuinticSpline::new(h), art, "quintic, artificial");
}
