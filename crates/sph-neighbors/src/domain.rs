//! The rectangular simulation domain and its periodic axes.

use glam::DVec2;
use serde::{Deserialize, Serialize};

/// An axis-aligned rectangle `[min, max]`; an axis marked periodic wraps
/// around (a particle leaving at `max` re-enters at `min`), so separations
/// along it are taken by minimum image.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Domain {
    /// Lower-left corner.
    pub min: DVec2,
    /// Upper-right corner.
    pub max: DVec2,
    /// Whether x (index 0) and y (index 1) are periodic.
    pub periodic: [bool; 2],
}

impl Domain {
    /// A domain from its corners and periodic axes.
    pub fn new(min: DVec2, max: DVec2, periodic: [bool; 2]) -> Self {
        Self { min, max, periodic }
    }

    /// Side lengths `max − min`.
    #[inline]
    pub fn lengths(&self) -> DVec2 {
        self.max - self.min
    }

    /// Minimum-image separation: `d` shifted by whole periods along periodic
    /// axes into `[−L/2, L/2]`. Valid for `|d| < 1.5 L`, which holds for the
    /// difference of two wrapped positions.
    #[inline(always)]
    pub fn min_image(&self, mut d: DVec2) -> DVec2 {
        if self.periodic[0] {
            let l = self.max.x - self.min.x;
            if d.x > 0.5 * l {
                d.x -= l;
            } else if d.x < -0.5 * l {
                d.x += l;
            }
        }
        if self.periodic[1] {
            let l = self.max.y - self.min.y;
            if d.y > 0.5 * l {
                d.y -= l;
            } else if d.y < -0.5 * l {
                d.y += l;
            }
        }
        d
    }

    /// Wraps a position into `[min, max)` along periodic axes; other axes are
    /// left alone.
    #[inline]
    pub fn wrap(&self, mut p: DVec2) -> DVec2 {
        for axis in 0..2 {
            if self.periodic[axis] {
                let lo = self.min[axis];
                let l = self.max[axis] - lo;
                let mut v = p[axis];
                if v < lo || v >= lo + l {
                    v = lo + (v - lo).rem_euclid(l);
                    // rem_euclid can round up to exactly l.
                    if v >= lo + l {
                        v = lo;
                    }
                }
                p[axis] = v;
            }
        }
        p
    }

    /// Whether `p` lies inside the closed rectangle.
    #[inline]
    pub fn contains(&self, p: DVec2) -> bool {
        p.x >= self.min.x && p.x <= self.max.x && p.y >= self.min.y && p.y <= self.max.y
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn min_image_and_wrap() {
        let d = Domain::new(DVec2::ZERO, DVec2::new(2.0, 1.0), [true, false]);
        assert_eq!(d.min_image(DVec2::new(1.5, 0.7)), DVec2::new(-0.5, 0.7));
        assert_eq!(d.min_image(DVec2::new(-1.5, -0.7)), DVec2::new(0.5, -0.7));
        assert_eq!(d.wrap(DVec2::new(2.0, 5.0)), DVec2::new(0.0, 5.0));
        assert_eq!(d.wrap(DVec2::new(-0.5, 0.0)), DVec2::new(1.5, 0.0));
        assert_eq!(d.wrap(DVec2::new(-1e-18, 0.0)).x, 0.0);
    }
}
