//! The viscous operators on a particle lattice: the laminar term turns a
//! parabolic velocity field into `ν u''` for every kernel over its whole
//! `h/dx` range, and the artificial term into `(α h c / C) u''` with the
//! lattice constant `C` of `artificial_lattice_constant`.
//!
//! The accelerations come from the production pair sum
//! (`forces::particle_accel`, the sum the step's fused passes share) at the
//! particle in the middle of a square lattice, far from its edges.

use glam::DVec2;
use sph_core::forces::{Fields, particle_accel};
use sph_core::viscosity::{artificial_lattice_constant, laminar_lattice_sum};
use sph_core::{
    Artificial, Domain, Kernel, KernelKind, Laminar, NeighborList, PairViscosity, Particles,
    with_kernel,
};
use sph_neighbors::{NeighborSearch, UniformGrid};

const RHO0: f64 = 1000.0;

/// A square lattice of spacing `dx` about the origin with velocity
/// `(b y + a y², 0)`, zero pressure and sound speed `c`; returns the
/// acceleration of the particle at the origin.
fn accel_at_centre<K: Kernel, V: PairViscosity>(
    kernel: &K,
    visc: &V,
    dx: f64,
    a: f64,
    b: f64,
    c: f64,
) -> DVec2 {
    let half = (kernel.support() / dx).ceil() as i64 + 2;
    let mut x = Vec::new();
    let mut centre = 0;
    for j in -half..=half {
        for i in -half..=half {
            if (i, j) == (0, 0) {
                centre = x.len();
            }
            x.push(DVec2::new(i as f64 * dx, j as f64 * dx));
        }
    }
    let mut p = Particles::at_rest(x, RHO0 * dx * dx, RHO0);
    for k in 0..p.len() {
        let y = p.x[k].y;
        p.v[k] = DVec2::new(b * y + a * y * y, 0.0);
        p.c[k] = c;
    }
    let ext = (half + 1) as f64 * dx;
    let domain = Domain::new(DVec2::splat(-ext), DVec2::splat(ext), [false, false]);
    let mut list = NeighborList::default();
    UniformGrid::default()
        .build(&p.x, kernel.support(), &domain, &mut list)
        .unwrap();
    particle_accel(kernel, visc, &list, &domain, &Fields::of(&p, &p.v), centre)
}

/// `n` values evenly over each kernel's supported `h/dx` range, ends
/// included.
fn h_ratios(kind: KernelKind, n: usize) -> Vec<f64> {
    let (lo, hi) = kind.h_over_dx_range();
    (0..n)
        .map(|k| lo + (hi - lo) * k as f64 / (n - 1) as f64)
        .collect()
}

const KINDS: [KernelKind; 3] = [
    KernelKind::CubicSpline,
    KernelKind::WendlandC2,
    KernelKind::QuinticSpline,
];

#[test]
fn laminar_operator_gives_nu_u_second_derivative_for_every_kernel_and_h() {
    let (dx, nu, a) = (1e-3, 1e-6, 3.0);
    for kind in KINDS {
        for ratio in h_ratios(kind, 17) {
            let h = ratio * dx;
            with_kernel!(kind, h, |k| {
                let lam = Laminar::on_lattice(nu, &k, DVec2::splat(dx));
                // Pure parabola and parabola plus shear: ν u'' = 2 a ν either way.
                for b in [0.0, 5e-3] {
                    let acc = accel_at_centre(&k, &lam, dx, a, b, 1.0);
                    let implied = acc.x / (2.0 * a);
                    assert!(
                        (implied / nu - 1.0).abs() < 1e-3,
                        "{kind:?} h/dx = {ratio}: implied ν = {:.6} ν",
                        implied / nu
                    );
                    assert!(
                        acc.y.abs() < 1e-9 * acc.x.abs(),
                        "{kind:?}: a_y = {}",
                        acc.y
                    );
                }
                // Morris's operator without the normalisation is off by the
                // lattice sum, which is not 1 on the lattice.
                let raw = accel_at_centre(&k, &Laminar::new(nu), dx, a, 0.0, 1.0).x / (2.0 * a);
                let sum = laminar_lattice_sum(&k, DVec2::splat(dx));
                assert!(
                    (raw / nu - sum).abs() < 1e-9,
                    "{kind:?} {ratio}: {raw} vs {sum}"
                );
            });
        }
    }
}

#[test]
fn laminar_lattice_sum_tends_to_one_as_the_kernel_widens() {
    // The sum approximates −½ ∫ F r² dA = 1; wide kernels sample it finely.
    for kind in KINDS {
        let (_, hi) = kind.h_over_dx_range();
        let k = with_kernel!(kind, hi, |k| laminar_lattice_sum(&k, DVec2::ONE));
        assert!((k - 1.0).abs() < 3e-3, "{kind:?}: {k}");
    }
}

#[test]
fn artificial_viscosity_represents_alpha_h_c_over_its_lattice_constant() {
    let (dx, c, alpha, a) = (1e-3, 10.0, 0.05, 3.0);
    for kind in KINDS {
        for ratio in h_ratios(kind, 9) {
            let h = ratio * dx;
            with_kernel!(kind, h, |k| {
                let constant = artificial_lattice_constant(&k, DVec2::splat(dx));
                let nu = alpha * h * c / constant;
                let visc = Artificial { alpha, beta: 0.0 };
                // At the vertex of a parabola, and where a shear dominates
                // every pair's approach (the switch then keeps exactly the
                // pairs approaching along the shear: half of them).
                for b in [0.0, 10.0 * a * k.support()] {
                    let acc = accel_at_centre(&k, &visc, dx, a, b, c);
                    let implied = acc.x / (2.0 * a);
                    assert!(
                        (implied / nu - 1.0).abs() < 1e-3,
                        "{kind:?} h/dx = {ratio}, b = {b}: implied ν = {:.6} of α h c / C",
                        implied / nu
                    );
                }
                // The continuum value of C is 16; on the lattice it stays
                // within the range measured over the kernels' h/dx ranges.
                assert!(
                    (16.0..34.0).contains(&constant),
                    "{kind:?} {ratio}: C = {constant}"
                );
            });
        }
    }
    // Wide kernels approach the continuum value.
    let k = with_kernel!(KernelKind::QuinticSpline, 2.5, |k| {
        artificial_lattice_constant(&k, DVec2::ONE)
    });
    assert!((k - 16.0).abs() < 0.3, "{k}");
}
