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

    /// The minimum-image map of this domain as a small value for hot loops
    /// ([`MinImage::min_image`] gives [`Self::min_image`]'s result bit for
    /// bit, from two numbers per axis held in registers instead of the
    /// domain's corners and flags read back per pair).
    #[inline]
    pub fn image(&self) -> MinImage {
        let l = self.lengths();
        let axis = |periodic: bool, l: f64| {
            if periodic {
                (0.5 * l, l)
            } else {
                (f64::INFINITY, 0.0)
            }
        };
        let (hx, lx) = axis(self.periodic[0], l.x);
        let (hy, ly) = axis(self.periodic[1], l.y);
        MinImage {
            half: DVec2::new(hx, hy),
            period: DVec2::new(lx, ly),
        }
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

/// [`Domain::min_image`] precomputed for the pair loops: half a period and
/// the period per axis (`∞` and 0 along an axis that is not periodic, where
/// the shift never applies).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MinImage {
    half: DVec2,
    period: DVec2,
}

impl MinImage {
    /// Half the period per axis (`∞` along an axis that is not periodic).
    #[inline(always)]
    pub fn half(&self) -> DVec2 {
        self.half
    }

    /// The period per axis (0 along an axis that is not periodic).
    #[inline(always)]
    pub fn period(&self) -> DVec2 {
        self.period
    }

    /// Minimum-image separation, as [`Domain::min_image`].
    #[inline(always)]
    pub fn min_image(&self, mut d: DVec2) -> DVec2 {
        if d.x > self.half.x {
            d.x -= self.period.x;
        } else if d.x < -self.half.x {
            d.x += self.period.x;
        }
        if d.y > self.half.y {
            d.y -= self.period.y;
        } else if d.y < -self.half.y {
            d.y += self.period.y;
        }
        d
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn min_image_and_wrap() {
        let d = Domain::new(DVec2::ZERO, DVec2::new(2.0, 1.0), [true, false]);
        assert_eq!(d.min_image(DVec2::new(1.5, 0.7)), DVec2::new(-0.5, 0.7));
        let img = d.image();
        for v in [
            DVec2::new(1.5, 0.7),
            DVec2::new(-1.5, -0.7),
            DVec2::new(0.3, -2.9),
            DVec2::new(-0.99, 0.0),
        ] {
            assert_eq!(img.min_image(v), d.min_image(v));
        }
        assert_eq!(d.min_image(DVec2::new(-1.5, -0.7)), DVec2::new(0.5, -0.7));
        assert_eq!(d.wrap(DVec2::new(2.0, 5.0)), DVec2::new(0.0, 5.0));
        assert_eq!(d.wrap(DVec2::new(-0.5, 0.0)), DVec2::new(1.5, 0.0));
        assert_eq!(d.wrap(DVec2::new(-1e-18, 0.0)).x, 0.0);
    }
}
