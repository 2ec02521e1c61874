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

    /// The wetted surface's normal integrals `(∫ n ds, ∫ (x − o)·n ds)`,
    /// with `n` the unit normal into the liquid and `o` a point, over the
    /// surface where it is now. A closed shape (circle, box, polygon) gives
    /// `(0, ±2A)` with `A` its area (`+` with the liquid outside); a
    /// polyline sums its edges; a plane, being endless, is taken over its
    /// chord inside the box `clip` (`(min, max)`, the domain).
    ///
    /// These are what a rigid wall's viscous traction needs beyond the
    /// normal derivative: on a no-slip wall turning at `ω` the stress
    /// `μ(∇u + ∇uᵀ)·n` exceeds `μ ∂u/∂n` by `μ (∇u)ᵀ·n = −μ ω n⊥`, whose
    /// force is `−μ ω (∫ n ds)⊥` and whose torque about `o` is
    /// `−μ ω ∫ (x − o)·n ds`.
    pub fn wetted_normal_integrals(&self, o: DVec2, clip: (DVec2, DVec2)) -> (DVec2, f64) {
        // Each segment's (∫ n ds, ∫ (x − o)·n ds), the liquid on its left.
        let segment = |a: DVec2, b: DVec2| {
            let n_len = (b - a).perp();
            (n_len, (0.5 * (a + b) - o).dot(n_len))
        };
        let closed =
            |area: f64, outside: bool| (DVec2::ZERO, if outside { 2.0 } else { -2.0 } * area);
        match &self.shape {
            Shape::Circle(c) => closed(std::f64::consts::PI * c.radius * c.radius, !c.fluid_inside),
            Shape::Box(b) => closed((b.max - b.min).x * (b.max - b.min).y, false),
            Shape::Polygon(p) => {
                let v = p.vertices();
                let area2: f64 = (0..v.len())
                    .map(|i| v[i].perp_dot(v[(i + 1) % v.len()]))
                    .sum();
                closed(0.5 * area2.abs(), !p.fluid_inside)
            }
            Shape::Polyline(l) => l
                .vertices()
                .windows(2)
                .map(|w| segment(self.to_world(w[0]), self.to_world(w[1])))
                .fold((DVec2::ZERO, 0.0), |(n, m), (dn, dm)| (n + dn, m + dm)),
            Shape::HalfPlane(h) => {
                let point = self.to_world(h.point);
                let normal = self.to_world(h.point + h.normal) - point;
                // The line `point + s t` with the liquid on the left of `t`.
                let t = -normal.perp();
                let (mut lo, mut hi) = (f64::NEG_INFINITY, f64::INFINITY);
                for k in 0..2 {
                    let (p, d) = (point[k], t[k]);
                    let (a, b) = (clip.0[k], clip.1[k]);
                    if d == 0.0 {
                        if p < a || p > b {
                            return (DVec2::ZERO, 0.0);
                        }
                    } else {
                        let (s0, s1) = ((a - p) / d, (b - p) / d);
                        lo = lo.max(s0.min(s1));
                        hi = hi.min(s0.max(s1));
                    }
                }
                if hi <= lo {
                    return (DVec2::ZERO, 0.0);
                }
                segment(point + lo * t, point + hi * t)
            }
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

    /// The wetted normal integrals against their values worked by hand
    /// (`±2A` for closed shapes, a segment's and a chord's), and a closed
    /// shape's unchanged when it is moved and turned.
    #[test]
    fn wetted_normal_integrals_are_the_surface_s() {
        use crate::shapes::{BoxInterior, Polygon, Polyline};
        let contact = contact();
        let o = DVec2::new(0.1, -0.2);
        let clip = (DVec2::new(-2.0, -2.0), DVec2::new(2.0, 2.0));
        let pi = std::f64::consts::PI;
        let circle = |inside| {
            Shape::Circle(Circle {
                center: DVec2::new(0.3, 0.0),
                radius: 0.5,
                fluid_inside: inside,
            })
        };
        let square = vec![
            DVec2::new(0.0, 0.0),
            DVec2::new(1.0, 0.0),
            DVec2::new(1.0, 1.0),
            DVec2::new(0.0, 1.0),
        ];
        let cases = [
            (circle(false), DVec2::ZERO, 2.0 * pi * 0.25),
            (circle(true), DVec2::ZERO, -2.0 * pi * 0.25),
            (
                Shape::Box(BoxInterior {
                    min: DVec2::new(-1.0, -0.5),
                    max: DVec2::new(1.0, 0.5),
                }),
                DVec2::ZERO,
                -4.0,
            ),
            (
                Shape::Polygon(Polygon::new(square.clone(), false).unwrap()),
                DVec2::ZERO,
                2.0,
            ),
            (
                Shape::Polygon(Polygon::new(square.clone(), true).unwrap()),
                DVec2::ZERO,
                -2.0,
            ),
            // The segment (0,0)–(1,0), liquid above: ∫ n ds = (0, 1),
            // ∫ (x − o)·n ds = −o_y.
            (
                Shape::Polyline(Polyline::new(square[..2].to_vec()).unwrap()),
                DVec2::Y,
                0.2,
            ),
            // The line y = 0.5 across the box, liquid below: the chord
            // from x = −2 to 2, n = (0, −1).
            (
                Shape::HalfPlane(HalfPlane::new(DVec2::new(0.0, 0.5), -DVec2::Y)),
                DVec2::new(0.0, -4.0),
                -4.0 * (0.5 + 0.2),
            ),
        ];
        for (shape, normal, moment) in cases {
            let mut s = BoundarySurface::fixed(shape.clone(), contact);
            let (n, m) = s.wetted_normal_integrals(o, clip);
            assert!((n - normal).length() < 1e-12, "{shape:?}: {n}");
            assert!((m - moment).abs() < 1e-12, "{shape:?}: {m} vs {moment}");
            // Moved and turned, a closed shape's integrals stay.
            s.offset = DVec2::new(0.2, 0.1);
            s.angle = 0.7;
            if normal == DVec2::ZERO {
                let (n2, m2) = s.wetted_normal_integrals(o, clip);
                assert!(
                    n2.length() < 1e-12 && (m2 - moment).abs() < 1e-12,
                    "{shape:?}"
                );
            }
        }
    }
}
