//! Where the wall particles of a particle-based wall model sit.
//!
//! The conventional alternative to analytic surfaces fills the solid behind
//! each wall with a few layers of fixed particles (dummy particles, Adami,
//! Hu & Adams 2012, J. Comput. Phys. 231:7057). Continuing the fluid's own
//! lattice through the wall places them at the spacing the fluid has, so a
//! particle beside a flat wall sees a full kernel support.

use crate::{BoundarySurface, Surface};
use glam::DVec2;

/// Lattice points `origin + (i, j) ∘ spacing` inside `[min, max)` whose
/// signed distance to at least one surface is below `band` (behind it, or
/// less than `band ≥ 0` in front of it) and that lie no deeper than `depth`
/// behind any surface. Each point comes with the index of the surface it
/// lies deepest behind, or closest in front of (whose velocity it takes);
/// a tie (depths within a billionth of the spacing, a site on a corner's
/// bisector) goes to the first of them listed.
///
/// With `band = 0` the points are the solid's. A positive band takes the
/// lattice sites just in front of a curved or skew surface as well, which
/// the liquid, kept `band` away from every wall, leaves free: the liquid's
/// and the wall's particles then tile the plane with no void between them.
///
/// Points are listed row by row (y outer, x inner), so the set and its
/// order depend only on the arguments.
///
/// ```
/// use glam::DVec2;
/// use sph_boundary::{wall_lattice, BoundarySurface, Contact, ContactSpec, HalfPlane, Shape};
///
/// let floor = BoundarySurface::fixed(
///     Shape::HalfPlane(HalfPlane::new(DVec2::ZERO, DVec2::Y)),
///     Contact::new(ContactSpec::Stiffness { k_s: 1.0, b_s: 0.0 }, 1.0),
/// );
/// // Fluid lattice at (i + 1/2) · 0.1; three layers of wall below y = 0.
/// let pts = wall_lattice(
///     &[floor],
///     DVec2::new(0.05, 0.05),
///     DVec2::new(0.1, 0.1),
///     DVec2::new(0.0, -0.3),
///     DVec2::new(1.0, 1.0),
///     0.3,
///     0.0,
/// );
/// assert_eq!(pts.len(), 30);
/// assert!(pts.iter().all(|(p, wall)| p.y < 0.0 && p.y > -0.3 && *wall == 0));
/// ```
pub fn wall_lattice(
    surfaces: &[BoundarySurface],
    origin: DVec2,
    spacing: DVec2,
    min: DVec2,
    max: DVec2,
    depth: f64,
    band: f64,
) -> Vec<(DVec2, usize)> {
    let mut out = Vec::new();
    if surfaces.is_empty() || !(spacing.x > 0.0 && spacing.y > 0.0) {
        return out;
    }
    // Depths within this of each other are a tie (a site on the bisector
    // of a corner), which goes to the first surface listed: otherwise the
    // round-off in each distance would pick, and mirror-image corners
    // could go to different walls.
    let tie = 1e-9 * spacing.x.min(spacing.y);
    let first = ((min - origin) / spacing).floor();
    let last = ((max - origin) / spacing).ceil();
    let (i0, i1) = (first.x as i64, last.x as i64);
    let (j0, j1) = (first.y as i64, last.y as i64);
    for j in j0..=j1 {
        for i in i0..=i1 {
            let p = origin + DVec2::new(i as f64, j as f64) * spacing;
            if p.x < min.x || p.x >= max.x || p.y < min.y || p.y >= max.y {
                continue;
            }
            let mut deepest = (0usize, f64::INFINITY);
            let mut too_deep = false;
            for (k, s) in surfaces.iter().enumerate() {
                let d = s.signed_distance(p);
                too_deep |= d < -depth;
                if d < deepest.1 - tie {
                    deepest = (k, d);
                }
            }
            if deepest.1 < band && !too_deep {
                out.push((p, deepest.0));
            }
        }
    }
    out
}
