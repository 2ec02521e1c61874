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

/// The rigid motion of a surface at one instant: a translation velocity
/// and an angular velocity about a centre, with their rates. A point `x`
/// fixed to the surface moves at `v + ω × (x − c)` and accelerates at
/// `a + α × (x − c) − ω² (x − c)` (in 2D `ω × r = ω (−r_y, r_x)`).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct RigidMotion {
    /// Velocity of the centre (m/s).
    pub velocity: DVec2,
    /// Angular velocity `ω`, counter-clockwise (rad/s).
    pub angular_velocity: f64,
    /// The centre `c` the surface turns about, where it is now (m).
    pub centre: DVec2,
    /// Acceleration of the centre (m/s²).
    pub acceleration: DVec2,
    /// Angular acceleration `α` (rad/s²).
    pub angular_acceleration: f64,
}

impl RigidMotion {
    /// Velocity of the surface's point at `x`, `v + ω × (x − c)`.
    #[inline]
    pub fn velocity_at(&self, x: DVec2) -> DVec2 {
        if self.angular_velocity == 0.0 {
            return self.velocity;
        }
        self.velocity + self.angular_velocity * (x - self.centre).perp()
    }

    /// Acceleration of the surface's point at `x`,
    /// `a + α × (x − c) − ω² (x − c)`.
    #[inline]
    pub fn acceleration_at(&self, x: DVec2) -> DVec2 {
        if self.angular_velocity == 0.0 && self.angular_acceleration == 0.0 {
            return self.acceleration;
        }
        let r = x - self.centre;
        self.acceleration + self.angular_acceleration * r.perp()
            - self.angular_velocity * self.angular_velocity * r
    }

    /// Whether every point of the surface moves at one velocity with no
    /// acceleration (a wall at rest or in uniform translation).
    #[inline]
    pub fn is_uniform(&self) -> bool {
        self.angular_velocity == 0.0
            && self.angular_acceleration == 0.0
            && self.acceleration == DVec2::ZERO
    }
}

/// A surface as a scene uses it: a shape, where the rigid motion has taken
/// it so far (a displacement of its frame and a turn about its centre), how
/// it moves now, and its contact law.
#[derive(Debug, Clone)]
pub struct BoundarySurface {
    /// The geometry, in its own frame.
    pub shape: Shape,
    /// Rigid translation velocity of the surface (m/s).
    pub velocity: DVec2,
    /// Angular velocity about [`BoundarySurface::centre`] (rad/s,
    /// counter-clockwise).
    pub angular_velocity: f64,
    /// Acceleration of the centre (m/s²).
    pub acceleration: DVec2,
    /// Angular acceleration (rad/s²).
    pub angular_acceleration: f64,
    /// The centre of rotation, in the shape's own frame (m).
    pub centre: DVec2,
    /// Displacement of the shape's frame from where it was defined (m).
    pub offset: DVec2,
    /// Angle the shape has turned through about its centre (rad).
    pub angle: f64,
    /// Penalty contact and friction parameters.
    pub contact: Contact,
}

impl BoundarySurface {
    /// A surface at rest.
    pub fn fixed(shape: Shape, contact: Contact) -> Self {
        Self {
            shape,
            velocity: DVec2::ZERO,
            angular_velocity: 0.0,
            acceleration: DVec2::ZERO,
            angular_acceleration: 0.0,
            centre: DVec2::ZERO,
            offset: DVec2::ZERO,
            angle: 0.0,
            contact,
        }
    }

    /// Moves the surface by `velocity · dt` and turns it by
    /// `angular_velocity · dt`.
    pub fn advance(&mut self, dt: f64) {
        self.offset += self.velocity * dt;
        self.angle += self.angular_velocity * dt;
    }

    /// The motion now, with the centre where it is now.
    #[inline]
    pub fn motion(&self) -> RigidMotion {
        RigidMotion {
            velocity: self.velocity,
            angular_velocity: self.angular_velocity,
            centre: self.centre + self.offset,
            acceleration: self.acceleration,
            angular_acceleration: self.angular_acceleration,
        }
    }

    /// Velocity of the surface's point at `x`, `v + ω × (x − c)`.
    #[inline]
    pub fn velocity_at(&self, x: DVec2) -> DVec2 {
        self.motion().velocity_at(x)
    }

    /// Whether turning the shape about its centre leaves it as it is (a
    /// circle about its own centre): its turn then moves no point of it.
    pub fn turn_is_invisible(&self) -> bool {
        match &self.shape {
            Shape::Circle(c) => c.center == self.centre,
            _ => false,
        }
    }

    /// Whether the motion maps the surface onto itself at every instant (a
    /// plane sliding along itself, a circle turning about its centre): the
    /// liquid then sees the surface fixed in place, moving only
    /// tangentially, like an endless belt.
    pub fn motion_is_tangential(&self) -> bool {
        let turn_ok = (self.angular_velocity == 0.0 && self.angular_acceleration == 0.0)
            || self.turn_is_invisible();
        let slide_ok = match &self.shape {
            Shape::HalfPlane(p) => {
                self.velocity.dot(p.normal) == 0.0 && self.acceleration.dot(p.normal) == 0.0
            }
            _ => self.velocity == DVec2::ZERO && self.acceleration == DVec2::ZERO,
        };
        turn_ok && slide_ok
    }

    /// Maps a point of the shape's own frame to where the motion has
    /// taken it.
    #[inline]
    pub fn to_world(&self, q: DVec2) -> DVec2 {
        if self.angle == 0.0 || self.turn_is_invisible() {
            return q + self.offset;
        }
        let rot = DVec2::from_angle(self.angle);
        rot.rotate(q - self.centre) + self.centre + self.offset
    }

    /// Projects `p` onto `face` (this surface's shape or one of its
    /// [`Shape::faces`]), carried by the surface's displacement and turn.
    #[inline]
    pub fn project_face(&self, face: &Shape, p: DVec2) -> Projection {
        if self.offset == DVec2::ZERO && (self.angle == 0.0 || self.turn_is_invisible()) {
            return face.project(p);
        }
        if self.angle == 0.0 || self.turn_is_invisible() {
            let mut proj = face.project(p - self.offset);
            proj.point += self.offset;
            return proj;
        }
        let rot = DVec2::from_angle(self.angle);
        let back = DVec2::from_angle(-self.angle);
        let q = back.rotate(p - self.offset - self.centre) + self.centre;
        let proj = face.project(q);
        Projection {
            point: rot.rotate(proj.point - self.centre) + self.centre + self.offset,
            normal: rot.rotate(proj.normal),
            distance: proj.distance,
        }
    }

    /// Contact force (25)–(28) on a particle at `p` moving at `v`; zero out
    /// of contact. The deformation rate is taken relative to the surface's
    /// point of contact, `v − (v_w + ω × (p_c − c))`.
    #[inline]
    pub fn contact_force(&self, p: DVec2, v: DVec2) -> DVec2 {
        let proj = self.project(p);
        self.contact.force(&proj, v - self.velocity_at(proj.point))
    }
}

impl Surface for BoundarySurface {
    #[inline]
    fn project(&self, p: DVec2) -> Projection {
        self.project_face(&self.shape, p)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Circle, ContactSpec, HalfPlane};

    fn contact() -> Contact {
        Contact::new(ContactSpec::Stiffness { k_s: 1.0, b_s: 0.0 }, 1.0)
    }

    #[test]
    fn a_turned_plane_projects_as_the_plane_turned() {
        let mut s = BoundarySurface::fixed(
            Shape::HalfPlane(HalfPlane::new(DVec2::ZERO, DVec2::Y)),
            contact(),
        );
        s.centre = DVec2::new(1.0, 0.0);
        s.angle = std::f64::consts::FRAC_PI_2;
        // Turned a quarter about (1, 0): the wall is x = 1, fluid at x < 1.
        let p = s.project(DVec2::new(0.25, 3.0));
        assert!((p.distance - 0.75).abs() < 1e-12);
        assert!((p.normal - DVec2::new(-1.0, 0.0)).length() < 1e-12);
        assert!((p.point - DVec2::new(1.0, 3.0)).length() < 1e-12);
    }

    #[test]
    fn surface_velocity_and_acceleration_of_a_turning_circle() {
        let mut s = BoundarySurface::fixed(
            Shape::Circle(Circle {
                center: DVec2::new(2.0, 1.0),
                radius: 0.5,
                fluid_inside: false,
            }),
            contact(),
        );
        s.centre = DVec2::new(2.0, 1.0);
        s.angular_velocity = 4.0;
        s.angle = 0.3;
        assert!(s.turn_is_invisible() && s.motion_is_tangential());
        let x = DVec2::new(2.5, 1.0);
        assert_eq!(s.velocity_at(x), DVec2::new(0.0, 2.0));
        assert_eq!(s.motion().acceleration_at(x), DVec2::new(-8.0, 0.0));
        // Turning a circle about its centre moves none of it.
        assert_eq!(s.project(x).distance, 0.0);
        s.velocity = DVec2::X;
        assert!(!s.motion_is_tangential());
    }
}
