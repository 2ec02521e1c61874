//! The surface trait and a surface placed in a scene.

use crate::{Contact, Shape};
use glam::DVec2;

/// The projection of a point onto a surface.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Projection {
    /// The closest point `p_c` on the surface.
    pub point: DVec2,
    /// Unit normal `λ_N` at `p_c` (17), pointing into the fluid.
    pub normal: DVec2,
    /// Signed distance `f(p)`: positive on the fluid side, negative past the
    /// surface (then `−distance` is the penetration depth).
    pub distance: f64,
}

/// An analytic boundary surface: the zero set of `f`, fluid where `f > 0`.
pub trait Surface {
    /// Projects `p` onto the surface (closest point, normal, signed distance).
    fn project(&self, p: DVec2) -> Projection;

    /// Signed distance `f(p)`, positive on the fluid side.
    fn signed_distance(&self, p: DVec2) -> f64 {
        self.project(p).distance
    }

    /// Closest point `p_c` on the surface.
    fn closest_point(&self, p: DVec2) -> DVec2 {
        self.project(p).point
    }

    /// Unit normal `λ_N` (17) at the closest point, into the fluid.
    fn normal(&self, p: DVec2) -> DVec2 {
        self.project(p).normal
    }
}

/// A surface as a scene uses it: a shape, the rigid velocity it moves with
/// (a Couette lid slides along itself), its displacement so far, and its
/// contact law.
#[derive(Debug, Clone)]
pub struct BoundarySurface {
    /// The geometry, in its own frame.
    pub shape: Shape,
    /// Rigid translation velocity of the surface (m/s).
    pub velocity: DVec2,
    /// Displacement of the shape's frame from where it was defined (m).
    pub offset: DVec2,
    /// Penalty contact and friction parameters.
    pub contact: Contact,
}

impl BoundarySurface {
    /// A surface at rest.
    pub fn fixed(shape: Shape, contact: Contact) -> Self {
        Self {
            shape,
            velocity: DVec2::ZERO,
            offset: DVec2::ZERO,
            contact,
        }
    }

    /// Moves the surface by `velocity · dt`.
    pub fn advance(&mut self, dt: f64) {
        self.offset += self.velocity * dt;
    }

    /// Contact force (25)–(28) on a particle at `p` moving at `v`; zero out
    /// of contact. The deformation rate is taken relative to the surface.
    #[inline]
    pub fn contact_force(&self, p: DVec2, v: DVec2) -> DVec2 {
        let proj = self.project(p);
        self.contact.force(&proj, v - self.velocity)
    }
}

impl Surface for BoundarySurface {
    #[inline]
    fn project(&self, p: DVec2) -> Projection {
        if self.offset == DVec2::ZERO {
            return self.shape.project(p);
        }
        let mut proj = self.shape.project(p - self.offset);
        proj.point += self.offset;
        proj
    }
}
