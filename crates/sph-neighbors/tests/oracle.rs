//! The grid and the BVH must return exactly the brute-force oracle's lists.

use glam::DVec2;
use proptest::prelude::*;
use sph_neighbors::{
    BruteForce, BvhSearch, Domain, NeighborError, NeighborList, NeighborSearch, UniformGrid,
};

fn lists(positions: &[DVec2], radius: f64, domain: &Domain) -> [NeighborList; 3] {
    let mut out: [NeighborList; 3] = Default::default();
    BruteForce::default()
        .build(positions, radius, domain, &mut out[0])
        .unwrap();
    UniformGrid::default()
        .build(positions, radius, domain, &mut out[1])
        .unwrap();
    BvhSearch::default()
        .build(positions, radius, domain, &mut out[2])
        .unwrap();
    out
}

fn assert_agree(positions: &[DVec2], radius: f64, domain: &Domain) {
    let [brute, grid, bvh] = lists(positions, radius, domain);
    assert_eq!(brute.len(), positions.len());
    assert_eq!(grid, brute, "grid differs from oracle");
    assert_eq!(bvh, brute, "bvh differs from oracle");
}

/// The oracle's own definition, checked independently: symmetric, no self,
/// sorted, and exactly the pairs closer than the radius by minimum image.
fn assert_oracle_definition(positions: &[DVec2], radius: f64, domain: &Domain) {
    let mut brute = NeighborList::default();
    BruteForce::default()
        .build(positions, radius, domain, &mut brute)
        .unwrap();
    let l = domain.lengths();
    for i in 0..positions.len() {
        let row = brute.neighbors(i);
        assert!(row.windows(2).all(|w| w[0] < w[1]));
        for j in 0..positions.len() {
            // Independent minimum image with round(), over all images.
            let mut d = positions[i] - positions[j];
            for axis in 0..2 {
                if domain.periodic[axis] {
                    d[axis] -= l[axis] * (d[axis] / l[axis]).round();
                }
            }
            let expect = i != j && d.length_squared() < radius * radius;
            assert_eq!(row.contains(&(j as u32)), expect, "pair ({i},{j})");
        }
    }
}

fn domain_strategy() -> impl Strategy<Value = Domain> {
    (0.5f64..3.0, 0.5f64..3.0, any::<bool>(), any::<bool>()).prop_map(|(lx, ly, px, py)| {
        Domain::new(
            DVec2::new(-0.3, 0.1),
            DVec2::new(-0.3 + lx, 0.1 + ly),
            [px, py],
        )
    })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(3000))]

    /// Random particles (some outside open axes) and random radii.
    #[test]
    fn random_sets_match_oracle(
        domain in domain_strategy(),
        raw in prop::collection::vec((0.0f64..1.0, -0.1f64..1.1), 0..120),
        rfrac in 0.02f64..0.5,
    ) {
        let l = domain.lengths();
        let radius = rfrac * l.x.min(l.y);
        let positions: Vec<DVec2> = raw.iter().map(|&(u, v)| {
            let mut p = domain.min + DVec2::new(u, v) * l;
            p = domain.wrap(p);
            p
        }).collect();
        assert_agree(&positions, radius, &domain);
    }

    /// Lattices whose points sit exactly on cell edges and on the periodic
    /// seam, at the radius spacing itself (pairs at exactly `R` are excluded).
    #[test]
    fn lattice_on_cell_edges(
        nx in 1usize..12, ny in 1usize..12, mult in 1usize..4, px: bool, py: bool,
    ) {
        let dx = 0.1;
        let radius = dx * mult as f64;
        let lx = (nx.max(2 * mult)) as f64 * dx;
        let ly = (ny.max(2 * mult)) as f64 * dx;
        let domain = Domain::new(DVec2::ZERO, DVec2::new(lx, ly), [px, py]);
        let positions: Vec<DVec2> = (0..ny).flat_map(|j| (0..nx).map(move |i| {
            DVec2::new(i as f64 * dx, j as f64 * dx)
        })).collect();
        assert_agree(&positions, radius, &domain);
    }
}

#[test]
fn oracle_matches_its_definition() {
    let domain = Domain::new(DVec2::ZERO, DVec2::new(1.0, 0.7), [true, true]);
    let mut s = 12345u64;
    let mut next = || {
        s = s
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (s >> 11) as f64 / (1u64 << 53) as f64
    };
    let positions: Vec<DVec2> = (0..300).map(|_| DVec2::new(next(), 0.7 * next())).collect();
    assert_oracle_definition(&positions, 0.12, &domain);
    let open = Domain::new(DVec2::ZERO, DVec2::new(1.0, 0.7), [false, false]);
    assert_oracle_definition(&positions, 0.2, &open);
}

#[test]
fn periodic_seam_pairs() {
    let domain = Domain::new(DVec2::ZERO, DVec2::new(1.0, 1.0), [true, true]);
    // Corner particles see each other through both seams.
    let positions = vec![
        DVec2::new(0.01, 0.01),
        DVec2::new(0.99, 0.99),
        DVec2::new(0.99, 0.01),
        DVec2::new(0.01, 0.99),
        DVec2::new(0.0, 0.5),
        DVec2::new(1.0, 0.5), // the same point as the previous, by periodicity
    ];
    let [brute, ..] = lists(&positions, 0.05, &domain);
    assert_eq!(brute.neighbors(0), &[1, 2, 3]);
    assert_eq!(brute.neighbors(4), &[5]);
    assert_agree(&positions, 0.05, &domain);
}

#[test]
fn coincident_single_and_empty() {
    let domain = Domain::new(DVec2::ZERO, DVec2::new(1.0, 1.0), [true, false]);
    let p = DVec2::new(0.5, 0.5);
    let [brute, ..] = lists(&[p, p, p], 0.1, &domain);
    assert_eq!(brute.neighbors(0), &[1, 2]);
    assert_eq!(brute.neighbors(2), &[0, 1]);
    assert_agree(&[p, p, p], 0.1, &domain);
    let [brute, ..] = lists(&[p], 0.1, &domain);
    assert_eq!(brute.len(), 1);
    assert!(brute.neighbors(0).is_empty());
    assert_agree(&[p], 0.1, &domain);
    let [brute, ..] = lists(&[], 0.1, &domain);
    assert!(brute.is_empty());
    assert_agree(&[], 0.1, &domain);
}

#[test]
fn bad_inputs_are_refused() {
    let domain = Domain::new(DVec2::ZERO, DVec2::new(1.0, 1.0), [true, false]);
    let mut out = NeighborList::default();
    let mut grid = UniformGrid::default();
    let p = [DVec2::new(0.5, 0.5)];
    assert_eq!(
        grid.build(&p, 0.0, &domain, &mut out),
        Err(NeighborError::BadRadius(0.0))
    );
    assert!(matches!(
        grid.build(&p, 0.6, &domain, &mut out),
        Err(NeighborError::PeriodTooShort { axis: 0, .. })
    ));
    assert!(matches!(
        grid.build(&[DVec2::new(f64::NAN, 0.0)], 0.1, &domain, &mut out),
        Err(NeighborError::NonFinite { index: 0, .. })
    ));
    assert!(matches!(
        grid.build(&[DVec2::new(1.5, 0.0)], 0.1, &domain, &mut out),
        Err(NeighborError::NotWrapped { index: 0, .. })
    ));
    // Open axes accept particles anywhere.
    assert!(
        grid.build(&[DVec2::new(0.5, 7.0)], 0.1, &domain, &mut out)
            .is_ok()
    );
}

#[test]
fn far_outliers_on_open_axes() {
    // A sparse cloud with an outlier far away must not blow up the grid.
    let domain = Domain::new(DVec2::ZERO, DVec2::new(1.0, 1.0), [false, false]);
    let mut positions: Vec<DVec2> = (0..50).map(|i| DVec2::new(0.01 * i as f64, 0.5)).collect();
    positions.push(DVec2::new(1.0e6, -3.0e5));
    assert_agree(&positions, 0.015, &domain);
}

proptest! {
    /// Splitting a list built over two sets laid end to end gives exactly
    /// the within-first-set pairs, the first→second pairs and the
    /// second→first pairs, each found here by direct distance tests.
    #[test]
    fn split_lists_are_the_cross_pairs(
        pts in proptest::collection::vec((0.0f64..1.0, 0.0f64..1.0), 2..60),
        cut in 0usize..60,
        radius in 0.05f64..0.4,
    ) {
        let x: Vec<DVec2> = pts.iter().map(|&(a, b)| DVec2::new(a, b)).collect();
        let nf = cut.min(x.len());
        let domain = Domain::new(DVec2::ZERO, DVec2::ONE, [true, false]);
        let mut all = NeighborList::default();
        UniformGrid::default().build(&x, radius, &domain, &mut all).unwrap();
        let (mut aa, mut ab, mut ba) = Default::default();
        all.split_into(nf, &mut aa, &mut ab, &mut ba);
        prop_assert_eq!(aa.len(), nf);
        prop_assert_eq!(ab.len(), nf);
        prop_assert_eq!(ba.len(), x.len() - nf);
        let near = |i: usize, j: usize| i != j && domain.min_image(x[i] - x[j]).length() < radius;
        for i in 0..nf {
            let want: Vec<u32> = (0..nf).filter(|&j| near(i, j)).map(|j| j as u32).collect();
            prop_assert_eq!(aa.neighbors(i), &want[..]);
            let want: Vec<u32> = (nf..x.len()).filter(|&j| near(i, j)).map(|j| (j - nf) as u32).collect();
            prop_assert_eq!(ab.neighbors(i), &want[..]);
        }
        for w in 0..x.len() - nf {
            let want: Vec<u32> = (0..nf).filter(|&j| near(w + nf, j)).map(|j| j as u32).collect();
            prop_assert_eq!(ba.neighbors(w), &want[..]);
        }
    }
}
