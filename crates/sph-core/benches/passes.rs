//! Density, force and particle-shifting passes on a periodic lattice (about
//! 20 neighbours each).

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use glam::DVec2;
use sph_core::forces::{Fields, accelerations, pressure_fields};
use sph_core::shifting::{Law, Volumes, concentration};
use sph_core::{CubicSpline, Domain, Kernel, Laminar, NeighborList, Particles, density};
use sph_neighbors::{NeighborSearch, UniformGrid};

fn setup(n_side: usize) -> (Particles, Domain, NeighborList, CubicSpline) {
    let dx = 1.0 / n_side as f64;
    let domain = Domain::new(DVec2::ZERO, DVec2::ONE, [true, true]);
    let x = (0..n_side * n_side)
        .map(|k| {
            DVec2::new(
                ((k % n_side) as f64 + 0.5) * dx,
                ((k / n_side) as f64 + 0.5) * dx,
            )
        })
        .collect();
    let mut p = Particles::at_rest(x, 1000.0 * dx * dx, 1000.0);
    p.c.iter_mut().for_each(|c| *c = 10.0);
    let k = CubicSpline::new(1.3 * dx);
    let mut list = NeighborList::default();
    UniformGrid::default()
        .build(&p.x, k.support(), &domain, &mut list)
        .unwrap();
    (p, domain, list, k)
}

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("passes");
    g.sample_size(10);
    for n_side in [55usize, 316] {
        let (mut p, domain, list, k) = setup(n_side);
        let n = p.len();
        g.bench_with_input(BenchmarkId::new("density", n), &n, |b, _| {
            b.iter(|| density::summation(&k, &list, &domain, &p.x, &p.m, &mut p.rho))
        });
        let mut a = vec![DVec2::ZERO; n];
        let (inv_rho, pr2) = pressure_fields(&p.rho, &vec![0.0; n]);
        g.bench_with_input(BenchmarkId::new("forces_laminar", n), &n, |b, _| {
            b.iter(|| {
                accelerations(
                    &k,
                    &Laminar::new(1e-6),
                    &list,
                    &domain,
                    Fields {
                        x: &p.x,
                        v: &p.v,
                        rho: &p.rho,
                        inv_rho: &inv_rho,
                        pr2: &pr2,
                        c: &p.c,
                        m: &p.m,
                        lap: [&[], &[], &[]],
                    },
                    DVec2::X,
                    &mut a,
                )
            })
        });
        // The shift's sums, under each law, with and without the field's
        // gradients of the Taylor correction.
        let mut out = Vec::new();
        let laws = [
            ("fickian", Law::Fickian { coefficient: 2.0 }),
            ("background", Law::Background { pressure: 100.0 }),
        ];
        for (name, law) in laws {
            for carry in [false, true] {
                let id = format!("shift_{name}{}", if carry { "_taylor" } else { "" });
                let vols = Volumes::of(&p, carry.then_some(&p.v[..]));
                g.bench_with_input(BenchmarkId::new(id, n), &n, |b, _| {
                    b.iter(|| {
                        let walls = &sph_core::walls::NoWall;
                        concentration(
                            &k,
                            &list,
                            &domain,
                            vols,
                            walls,
                            (&law, 1.0 / n_side as f64),
                            &mut out,
                        )
                    })
                });
            }
        }
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
