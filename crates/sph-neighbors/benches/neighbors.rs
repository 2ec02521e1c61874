//! Build plus one query pass of each strategy on a perturbed lattice with
//! about 20 neighbours per particle (radius 2.6 dx), periodic in x.

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use glam::DVec2;
use sph_neighbors::{Domain, NeighborList, Strategy};

fn lattice(n: usize) -> (Vec<DVec2>, Domain, f64) {
    let nx = ((n as f64 * 2.0).sqrt()).round() as usize;
    let ny = n.div_ceil(nx);
    let dx = 1.0 / ny as f64;
    let domain = Domain::new(
        DVec2::ZERO,
        DVec2::new(nx as f64 * dx, ny as f64 * dx),
        [true, false],
    );
    let mut s = 7u64;
    let mut jitter = || {
        s = s.wrapping_mul(6364136223846793005).wrapping_add(1);
        ((s >> 11) as f64 / (1u64 << 53) as f64 - 0.5) * 0.2 * dx
    };
    let mut x = Vec::with_capacity(nx * ny);
    for j in 0..ny {
        for i in 0..nx {
            let p = DVec2::new(
                (i as f64 + 0.5) * dx + jitter(),
                (j as f64 + 0.5) * dx + jitter(),
            );
            x.push(domain.wrap(p));
        }
    }
    (x, domain, 2.6 * dx)
}

/// The build alone, as the step loop pays it at every rebuild.
fn build_only(c: &mut Criterion) {
    let mut group = c.benchmark_group("build_only");
    group.sample_size(20);
    for n in [3_000usize, 100_000] {
        let (x, domain, radius) = lattice(n);
        for strategy in [Strategy::Grid, Strategy::Bvh] {
            let mut search = strategy.make();
            let mut list = NeighborList::default();
            group.bench_with_input(BenchmarkId::new(strategy.name(), n), &n, |b, _| {
                b.iter(|| {
                    search.build(&x, radius, &domain, &mut list).unwrap();
                    std::hint::black_box(list.total_pairs())
                })
            });
        }
    }
    group.finish();
}

fn bench(c: &mut Criterion) {
    let mut group = c.benchmark_group("neighbor_build");
    group.sample_size(10);
    for n in [3_000usize, 100_000] {
        let (x, domain, radius) = lattice(n);
        for strategy in Strategy::ALL {
            if strategy == Strategy::Brute && n > 10_000 {
                continue;
            }
            let mut search = strategy.make();
            let mut list = NeighborList::default();
            group.bench_with_input(BenchmarkId::new(strategy.name(), n), &n, |b, _| {
                b.iter(|| {
                    search.build(&x, radius, &domain, &mut list).unwrap();
                    // One query pass: a sum over every pair.
                    let mut acc = 0.0;
                    for i in 0..list.len() {
                        for (_, r) in list.pairs(i, &x, &domain) {
                            acc += r.length_squared();
                        }
                    }
                    std::hint::black_box(acc)
                })
            });
        }
    }
    group.finish();
}

criterion_group!(benches, build_only, bench);
criterion_main!(benches);
