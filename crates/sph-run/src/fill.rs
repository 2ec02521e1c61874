//! The liquid at the start: lattice sites in the fluid regions, cut by the
//! walls and by the scene's `subtract` shapes.
//!
//! A site is liquid when it lies inside one of `scene.fluid`, inside none of
//! `scene.subtract`, and on the fluid side of every wall by at least the
//! wall model's clearance ([`clearance`]). So a channel with a cylinder in
//! it is one rectangle and a circle wall: the sites inside the cylinder
//! (and, under penalty walls, those closer to its surface than half a
//! spacing) are not liquid.
//!
//! The clearance follows from what each wall model puts behind the
//! surface. Mirror images and dummy particles continue the liquid's
//! lattice through the wall, so the liquid's lattice cells and theirs tile
//! the plane only when the sites on the fluid side are liquid: the sites
//! within half a spacing of a curved or skew wall, left empty, would leave
//! a void along the wall (on average a quarter of a spacing deep) that the
//! kernel sums see as missing liquid. Under those models only the sites
//! within a quarter spacing of a wall are left out, so that no particle
//! starts pressed against the surface. A penalty wall acts through its
//! contact radius, half a spacing by default, and liquid starts there.

use crate::scene::{Region, Resolution, Scene};
use glam::DVec2;
use sph_boundary::{Shape, Surface};

/// How far from every wall a lattice site of spacing `dx` must lie to be
/// liquid: half a spacing (the default contact radius) under penalty
/// walls; a quarter of a spacing under mirror and dummy walls, whose images
/// and wall particles continue the lattice through the wall (the void left
/// along a curved wall is then an eighth of a spacing deep on average,
/// and no particle starts closer to the surface than a quarter spacing).
/// An aligned lattice's first row, half a spacing from a wall along the
/// region's edge, is liquid under every model.
pub fn clearance(scene: &Scene, dx: f64) -> f64 {
    scene.wall_model.fill_clearance() * dx
}

/// The particles a scene starts with, and how the regions were cut.
#[derive(Debug, Clone, PartialEq)]
pub struct Fill {
    /// Positions.
    pub x: Vec<DVec2>,
    /// Masses `ρ0 dx dy` of each region's lattice cell.
    pub m: Vec<f64>,
    /// Each region's lattice spacing along x and y (m).
    pub spacing: Vec<[f64; 2]>,
    /// Each region's first lattice site, from which its lattice continues
    /// (m).
    pub origin: Vec<[f64; 2]>,
    /// Each region's lattice sites before any cut.
    pub sites: Vec<usize>,
    /// Each region's liquid particles after the cuts.
    pub kept: Vec<usize>,
    /// Sites each wall removed (counted for the first wall that removes a
    /// site).
    pub removed_by_wall: Vec<usize>,
    /// Sites each `subtract` shape removed (first shape only).
    pub removed_by_subtract: Vec<usize>,
    /// Lattice rows of the first region.
    pub rows: usize,
    /// The area the liquid fills (m²): a region nothing was cut from counts
    /// its own area, a cut one its cells.
    pub area: f64,
}

/// The lattice spacing a scene asks for before any cut: `resolution`'s
/// spacing, or `sqrt(A/N)` over the regions' total area `A`.
pub fn nominal_spacing(s: &Scene) -> f64 {
    let area: f64 = s.fluid.iter().map(Region::area).sum();
    match s.resolution {
        Resolution::Particles(n) => (area / n as f64).sqrt(),
        Resolution::Spacing(dx) => dx,
    }
}

/// Each region's lattice `(nx, ny)` at target spacing `dx`: a rectangle's
/// own lattice (at least one row and one column), a circle's or polygon's
/// bounding block of the domain-anchored lattice; in `u128` so that no
/// count overflows before it is bounded.
pub fn lattice_counts(s: &Scene, dx: f64) -> Vec<(u128, u128)> {
    let count = |len: f64, round: bool| -> u128 {
        let c = if round {
            (len / dx).round()
        } else {
            (len / dx).ceil() + 1.0
        };
        if c.is_finite() && c < 1e30 {
            (c as u128).max(1)
        } else {
            u128::MAX / 4
        }
    };
    s.fluid
        .iter()
        .map(|r| {
            let (lo, hi) = r.bounds();
            let rect = matches!(r, Region::Rect { .. });
            (count(hi[0] - lo[0], rect), count(hi[1] - lo[1], rect))
        })
        .collect()
}

/// The target spacing after the cuts: for `resolution: particles(N)`, the
/// spacing at which the liquid left after the cuts holds about `N`
/// particles. Uncut scenes keep [`nominal_spacing`] exactly.
pub fn spacing(s: &Scene) -> f64 {
    let dx0 = nominal_spacing(s);
    let Resolution::Particles(n) = s.resolution else {
        return dx0;
    };
    let first = sample(s, dx0, &walls(s));
    let total: usize = first.sites.iter().sum();
    let kept = first.x.len();
    if kept == total || kept == 0 {
        return dx0;
    }
    // The liquid's area is about kept · dx0²; two refinements land within
    // a lattice row of the count.
    let mut dx = (kept as f64 * dx0 * dx0 / n as f64).sqrt();
    let again = sample(s, dx, &walls(s)).x.len();
    if again > 0 {
        dx *= (again as f64 / n as f64).sqrt();
    }
    dx
}

/// The scene's wall shapes (validated scenes only).
fn walls(s: &Scene) -> Vec<Shape> {
    s.walls.iter().map(|w| w.shape.to_shape()).collect()
}

/// Fills a validated scene's regions at its target [`spacing`].
pub fn fill(s: &Scene) -> Fill {
    sample(s, spacing(s), &walls(s))
}

/// Fills the regions at target spacing `dx`, cut by `walls` and
/// `s.subtract`.
pub fn sample(s: &Scene, dx: f64, walls: &[Shape]) -> Fill {
    let rho0 = s.material.rho0;
    let counts = lattice_counts(s, dx);
    let mut out = Fill {
        x: Vec::new(),
        m: Vec::new(),
        spacing: Vec::new(),
        origin: Vec::new(),
        sites: Vec::new(),
        kept: Vec::new(),
        removed_by_wall: vec![0; walls.len()],
        removed_by_subtract: vec![0; s.subtract.len()],
        rows: 0,
        area: 0.0,
    };
    let dmin = s.domain.min;
    for (k, (r, &(nx, ny))) in s.fluid.iter().zip(&counts).enumerate() {
        let (nx, ny) = (nx as usize, ny as usize);
        let (lo, hi) = r.bounds();
        // The lattice: a rectangle's own, else the domain-anchored one.
        let (d, first, cols, rows) = match r {
            Region::Rect { .. } => {
                let d = [(hi[0] - lo[0]) / nx as f64, (hi[1] - lo[1]) / ny as f64];
                (d, [0usize, 0usize], nx, ny)
            }
            _ => {
                let i0 = ((lo[0] - dmin[0]) / dx - 0.5).floor().max(0.0) as usize;
                let j0 = ((lo[1] - dmin[1]) / dx - 0.5).floor().max(0.0) as usize;
                ([dx, dx], [i0, j0], nx, ny)
            }
        };
        let base = match r {
            Region::Rect { .. } => lo,
            _ => dmin,
        };
        if k == 0 {
            out.rows = rows;
        }
        let clear = clearance(s, d[0].min(d[1]));
        let start = out.x.len();
        let mut sites = 0;
        for j in first[1]..first[1] + rows {
            for i in first[0]..first[0] + cols {
                let p = [
                    base[0] + (i as f64 + 0.5) * d[0],
                    base[1] + (j as f64 + 0.5) * d[1],
                ];
                if !matches!(r, Region::Rect { .. }) && !r.contains(p) {
                    continue;
                }
                sites += 1;
                if let Some(q) = s.subtract.iter().position(|c| c.contains(p)) {
                    out.removed_by_subtract[q] += 1;
                    continue;
                }
                let pv = DVec2::new(p[0], p[1]);
                if let Some(w) = walls.iter().position(|w| {
                    let d = w.project(pv).distance;
                    d < clear || d <= 0.0
                }) {
                    out.removed_by_wall[w] += 1;
                    continue;
                }
                out.x.push(pv);
                out.m.push(rho0 * d[0] * d[1]);
            }
        }
        let kept = out.x.len() - start;
        out.area += if kept == sites && matches!(r, Region::Rect { .. }) {
            r.area()
        } else {
            kept as f64 * d[0] * d[1]
        };
        out.spacing.push(d);
        out.origin.push([
            base[0] + (first[0] as f64 + 0.5) * d[0],
            base[1] + (first[1] as f64 + 0.5) * d[1],
        ]);
        out.sites.push(sites);
        out.kept.push(kept);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::{ShapeSpec, WallModelKind, WallSpec};

    fn channel() -> Scene {
        let mut s = Scene::default();
        s.domain.min = [0.0, 0.0];
        s.domain.max = [0.02, 0.01];
        s.fluid = vec![Region::rect([0.0, 0.0], [0.02, 0.01])];
        s.resolution = Resolution::Particles(800);
        s.wall_model = WallModelKind::Mirror;
        s.walls = vec![
            wall(ShapeSpec::Plane {
                point: [0.0, 0.0],
                normal: [0.0, 1.0],
            }),
            wall(ShapeSpec::Plane {
                point: [0.0, 0.01],
                normal: [0.0, -1.0],
            }),
        ];
        s
    }

    fn wall(shape: ShapeSpec) -> WallSpec {
        WallSpec {
            shape,
            contact: Default::default(),
            friction: 0.0,
            slip_eps: None,
            contact_radius: None,
            velocity: [0.0, 0.0],
            torque_centre: None,
            motion: Default::default(),
        }
    }

    #[test]
    fn walls_along_a_regions_edges_cut_nothing() {
        let s = channel();
        let f = fill(&s);
        assert_eq!(f.x.len(), 800);
        assert_eq!(f.kept, f.sites);
        assert_eq!(f.area, 0.02 * 0.01);
    }

    #[test]
    fn an_obstacle_under_penalty_walls_removes_the_sites_within_half_a_spacing() {
        let mut s = channel();
        s.wall_model = crate::scene::WallModelKind::Penalty;
        let (c, r) = ([0.01, 0.005], 0.002);
        s.walls.push(wall(ShapeSpec::Circle {
            center: c,
            radius: r,
            fluid_inside: false,
        }));
        let f = fill(&s);
        let dx = f.spacing[0][0].min(f.spacing[0][1]);
        for p in &f.x {
            let d = ((p.x - c[0]).powi(2) + (p.y - c[1]).powi(2)).sqrt() - r;
            assert!(
                d >= 0.5 * dx * (1.0 - 1e-9),
                "site {p} is {d} from the circle"
            );
        }
        // The count is refined back to about the 800 asked for: within a
        // ring of sites around the obstacle.
        let ring = 2.0 * std::f64::consts::PI * r / dx;
        assert!(
            (f.x.len() as f64 - 800.0).abs() < ring,
            "{} particles",
            f.x.len()
        );
        assert!(f.removed_by_wall[2] > 0);
        // The cut area is the circle grown by about half a spacing.
        let hole = std::f64::consts::PI * (r + 0.5 * dx).powi(2);
        let cell = f.spacing[0][0] * f.spacing[0][1];
        let left = 0.02 * 0.01 - hole;
        assert!(((f.area - left) / left).abs() < 0.03, "area {}", f.area);
        assert!((f.area - f.x.len() as f64 * cell).abs() < 1e-12);
    }

    #[test]
    fn an_obstacle_under_dummy_walls_leaves_the_sites_beyond_a_quarter_spacing_liquid() {
        let mut s = channel();
        s.wall_model = crate::scene::WallModelKind::Dummy;
        let (c, r) = ([0.01, 0.005], 0.002);
        s.walls.push(wall(ShapeSpec::Circle {
            center: c,
            radius: r,
            fluid_inside: false,
        }));
        s.resolution = Resolution::Spacing(2.5e-4);
        let f = fill(&s);
        let dx = 2.5e-4;
        // The lattice's sites a quarter spacing or more outside the circle,
        // counted directly.
        let mut outside = 0;
        for j in 0..40 {
            for i in 0..80 {
                let p = [(i as f64 + 0.5) * dx, (j as f64 + 0.5) * dx];
                if ((p[0] - c[0]).powi(2) + (p[1] - c[1]).powi(2)).sqrt() - r >= 0.25 * dx {
                    outside += 1;
                }
            }
        }
        assert_eq!(f.x.len(), outside);
        // Their cells tile the channel less the circle grown by an eighth
        // of a spacing (the mean void) to within half a ring of cells.
        let left = 0.02 * 0.01 - std::f64::consts::PI * (r + 0.125 * dx).powi(2);
        let ring = 2.0 * std::f64::consts::PI * r * dx;
        assert!((f.area - left).abs() < 0.5 * ring, "area {}", f.area);
    }

    #[test]
    fn a_circle_region_holds_its_area_and_subtract_cuts_a_hole() {
        let mut s = channel();
        s.walls.clear();
        s.domain.periodic = [true, true];
        s.fluid = vec![Region::Circle {
            center: [0.01, 0.005],
            radius: 0.004,
        }];
        s.resolution = Resolution::Spacing(1e-4);
        let f = fill(&s);
        let disc = std::f64::consts::PI * 0.004f64.powi(2);
        let n = disc / 1e-8;
        assert!((f.x.len() as f64 - n).abs() < 2.0 * std::f64::consts::PI * 40.0);
        s.subtract = vec![Region::Polygon {
            vertices: vec![
                [0.009, 0.004],
                [0.011, 0.004],
                [0.011, 0.006],
                [0.009, 0.006],
            ],
        }];
        let g = fill(&s);
        // A 2 mm square holds 20 × 20 sites of the 0.1 mm lattice.
        assert_eq!(f.x.len() - g.x.len(), 400);
        assert_eq!(g.removed_by_subtract, vec![400]);
    }

    #[test]
    fn a_polygon_contains_its_inside_only() {
        let tri = Region::Polygon {
            vertices: vec![[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]],
        };
        assert!(tri.contains([0.2, 0.2]));
        assert!(!tri.contains([0.6, 0.6]));
        assert!(!tri.contains([-0.1, 0.5]));
        assert!((tri.area() - 0.5).abs() < 1e-15);
    }
}
