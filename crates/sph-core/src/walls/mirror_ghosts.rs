//! Model 2: mirror ghosts across analytic surfaces, computed on the fly.
//!
//! For a fluid particle `i` within a kernel support of a wall, each fluid
//! neighbour `j` (and `i` itself) near the same wall is reflected across the
//! wall's tangent line at `j`'s closest point: `x_j' = x_j − 2 d_j n_j`, with
//! `d_j` the signed distance and `n_j` the normal into the fluid. The ghost
//! carries `j`'s mass and density, the no-slip velocity `v_j' = 2 v_w − v_j`
//! (both components reversed relative to the wall, so the wall is
//! impermeable and sticky), and the pressure the body force implies at the
//! ghost's place, `p_j' = p_j + ρ_j g·(x_j' − x_j)`. This is the
//! fictitious-particle idea of Libersky et al. (1993) and Morris, Fox & Zhu
//! (1997, whose boundary particles carry the velocity extrapolated so that
//! it vanishes on the wall), with the ghosts taken from the surface
//! projections rather than stored.
//!
//! For a flat wall the ghosts of an aligned lattice continue it exactly, so
//! the summation density beside the wall is that of the interior. Points on
//! the same side of a line are closer to each other than to their mirror
//! images, so every ghost within the support of `i` is the image of a
//! neighbour already in `i`'s list: the term needs no search of its own.
//! Corners (two walls within one support) get each wall's ghosts but not the
//! doubly reflected ones.

use super::WallTerm;
use crate::forces::Fields;
use crate::viscosity::{Pair, PairViscosity};
use crate::{Kernel, Tait};
use glam::DVec2;
use sph_neighbors::{Domain, NeighborList};

/// One particle's distance and normal to one wall.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Frame {
    /// Signed distance `d` to the wall, clamped at 0 for a particle past it
    /// (its ghost then sits on the surface); [`Frame::FAR`] when the particle
    /// is a kernel support or more from the wall.
    pub d: f64,
    /// Unit normal into the fluid at the closest point.
    pub n: DVec2,
}

impl Frame {
    /// The distance marking a particle too far from the wall to matter.
    pub const FAR: f64 = f64::MAX;

    /// The frame of a particle at signed distance `distance` with normal
    /// `normal`, for a kernel of support radius `support`.
    #[inline]
    pub fn new(distance: f64, normal: DVec2, support: f64) -> Self {
        if distance < support {
            Self {
                d: distance.max(0.0),
                n: normal,
            }
        } else {
            Self {
                d: Self::FAR,
                n: DVec2::ZERO,
            }
        }
    }
}

/// The mirror-ghost wall term.
pub struct MirrorGhosts<'a, K, V> {
    /// Smoothing kernel.
    pub kernel: &'a K,
    /// The viscous pair term the fluid uses.
    pub viscosity: &'a V,
    /// Fluid neighbour list.
    pub list: &'a NeighborList,
    /// Domain (for minimum images).
    pub domain: &'a Domain,
    /// Fluid positions.
    pub x: &'a [DVec2],
    /// Fluid masses.
    pub m: &'a [f64],
    /// Frames of every particle to every wall, particle-major:
    /// `frames[i · walls + w]`.
    pub frames: &'a [Frame],
    /// Each wall's rigid velocity.
    pub wall_velocity: &'a [DVec2],
    /// Body force per unit mass (for the ghosts' hydrostatic pressure).
    pub body_force: DVec2,
    /// The equation of state (the ghost density at the corrected pressure).
    pub eos: &'a Tait,
}

impl<K: Kernel, V: PairViscosity> MirrorGhosts<'_, K, V> {
    #[inline(always)]
    fn walls(&self) -> usize {
        self.wall_velocity.len()
    }

    /// Calls `f(j, r_ij')` for each ghost within reach of `i` (its own
    /// included, as `j = i`) of wall `w`, where `r_ij' = x_i − x_j'`.
    #[inline(always)]
    fn ghosts(&self, i: usize, w: usize, mut f: impl FnMut(usize, DVec2)) {
        let nw = self.walls();
        let fi = self.frames[i * nw + w];
        if fi.d == Frame::FAR {
            return;
        }
        let reach = self.kernel.support() - fi.d;
        f(i, 2.0 * fi.d * fi.n);
        let xi = self.x[i];
        for &j in self.list.neighbors(i) {
            let j = j as usize;
            let fj = self.frames[j * nw + w];
            if fj.d < reach {
                f(j, self.domain.min_image(xi - self.x[j]) + 2.0 * fj.d * fj.n);
            }
        }
    }
}

impl<K: Kernel, V: PairViscosity> WallTerm for MirrorGhosts<'_, K, V> {
    #[inline]
    fn density(&self, i: usize) -> f64 {
        let mut s = 0.0;
        for w in 0..self.walls() {
            self.ghosts(i, w, |j, r| s += self.m[j] * self.kernel.w(r.length()));
        }
        s
    }

    #[inline]
    fn continuity(&self, i: usize, v: &[DVec2]) -> f64 {
        let mut s = 0.0;
        let vi = v[i];
        for w in 0..self.walls() {
            let vw2 = 2.0 * self.wall_velocity[w];
            self.ghosts(i, w, |j, r| {
                let ghost_v = vw2 - v[j];
                s += self.m[j] * (vi - ghost_v).dot(self.kernel.grad(r, r.length()));
            });
        }
        s
    }

    #[inline]
    fn accel(&self, i: usize, f: &Fields<'_>, only: Option<usize>) -> DVec2 {
        let nw = self.walls();
        let h = self.kernel.h();
        let eps = 0.01 * h * h;
        let vi = f.v[i];
        let pri = f.pr2[i];
        let mut acc = DVec2::ZERO;
        for w in 0..nw {
            if only.is_some_and(|o| o != w) {
                continue;
            }
            let vw2 = 2.0 * self.wall_velocity[w];
            self.ghosts(i, w, |j, rij| {
                let fj = self.frames[j * nw + w];
                let r2 = rij.length_squared();
                let r = r2.sqrt();
                let d = 1.0 / (r * (r2 + eps)).max(f64::MIN_POSITIVE);
                let fij = self.kernel.dw_dr(r) * (r2 + eps) * d;
                let m_j = f.m[j];
                // p_j' = p_j + ρ_j g·(x_j' − x_j), x_j' − x_j = −2 d_j n_j.
                let dp = -2.0 * fj.d * f.rho[j] * self.body_force.dot(fj.n);
                let (rho_g, inv_rho_g, pr2_g, c_g) = if dp == 0.0 {
                    (f.rho[j], f.inv_rho[j], f.pr2[j], f.c[j])
                } else {
                    let p = f.pr2[j] * f.rho[j] * f.rho[j] + dp;
                    let rho = self.eos.density(p);
                    let inv = 1.0 / rho;
                    (rho, inv, p * inv * inv, self.eos.sound_speed(rho))
                };
                acc -= (m_j * (pri + pr2_g) * fij) * rij;
                acc += self.viscosity.accel(&Pair {
                    rij,
                    r2,
                    vij: vi - (vw2 - f.v[j]),
                    f: fij,
                    inv_r2e: r * d,
                    rho_i: f.rho[i],
                    rho_j: rho_g,
                    inv_rho_i: f.inv_rho[i],
                    inv_rho_j: inv_rho_g,
                    c_i: f.c[i],
                    c_j: c_g,
                    m_j,
                    h,
                });
            });
        }
        acc
    }
}
