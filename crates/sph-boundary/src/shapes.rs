//! The shapes a boundary surface can take.

use crate::{Projection, Surface};
use glam::DVec2;
use parry2d_f64::query::PointQueryWithLocation;
use parry2d_f64::shape::{Polyline as ParryPolyline, SegmentPointLocation};
use serde::{Deserialize, Serialize};

/// Why a shape could not be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ShapeError {
    /// A length, radius or coordinate is not a finite number of the right sign.
    #[error("{0}")]
    Invalid(String),
}

/// A straight wall: the line through `point` with unit normal `normal`
/// pointing into the fluid, `f(x) = λ_N · (x − point)`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct HalfPlane {
    /// A point on the wall.
    pub point: DVec2,
    /// Unit normal into the fluid.
    pub normal: DVec2,
}

impl HalfPlane {
    /// A wall through `point` with the fluid on the side of `normal` (it is
    /// normalised here).
    pub fn new(point: DVec2, normal: DVec2) -> Self {
        Self {
            point,
            normal: normal.normalize(),
        }
    }
}

impl Surface for HalfPlane {
    #[inline(always)]
    fn project(&self, p: DVec2) -> Projection {
        let d = self.normal.dot(p - self.point);
        Projection {
            point: p - d * self.normal,
            normal: self.normal,
            distance: d,
        }
    }
}

/// A circle of radius `radius` about `center`, with the fluid inside (a
/// container) or outside (an obstacle).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Circle {
    /// Centre.
    pub center: DVec2,
    /// Radius (m).
    pub radius: f64,
    /// `true`: fluid inside the circle; `false`: fluid outside.
    pub fluid_inside: bool,
}

impl Surface for Circle {
    #[inline]
    fn project(&self, p: DVec2) -> Projection {
        let d = p - self.center;
        let r = d.length();
        // At the centre every direction is closest; pick +x.
        let u = if r > 0.0 { d / r } else { DVec2::X };
        let point = self.center + self.radius * u;
        if self.fluid_inside {
            Projection {
                point,
                normal: -u,
                distance: self.radius - r,
            }
        } else {
            Projection {
                point,
                normal: u,
                distance: r - self.radius,
            }
        }
    }
}

/// An axis-aligned box `[min, max]` with the fluid inside (a tank).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct BoxInterior {
    /// Lower-left corner.
    pub min: DVec2,
    /// Upper-right corner.
    pub max: DVec2,
}

impl Surface for BoxInterior {
    #[inline]
    fn project(&self, p: DVec2) -> Projection {
        let q = p.clamp(self.min, self.max);
        if q == p {
            // Inside: the nearest side wins (ties go to the first listed).
            let sides = [
                (p.x - self.min.x, DVec2::X),
                (self.max.x - p.x, -DVec2::X),
                (p.y - self.min.y, DVec2::Y),
                (self.max.y - p.y, -DVec2::Y),
            ];
            let (d, n) = sides
                .into_iter()
                .fold(sides[0], |best, s| if s.0 < best.0 { s } else { best });
            Projection {
                point: p - d * n,
                normal: n,
                distance: d,
            }
        } else {
            let out = q - p;
            let dist = out.length();
            Projection {
                point: q,
                normal: out / dist,
                distance: -dist,
            }
        }
    }
}

/// Sign and normal from a parry projection onto a polyline: `side > 0` means
/// the fluid side. On the boundary itself the normal falls back to `fallback`.
fn oriented(p: DVec2, point: DVec2, fluid_side: bool, fallback: DVec2) -> Projection {
    let to_p = p - point;
    let dist = to_p.length();
    let normal = if dist > 1e-300 {
        if fluid_side {
            to_p / dist
        } else {
            -to_p / dist
        }
    } else {
        fallback
    };
    Projection {
        point,
        normal,
        distance: if fluid_side { dist } else { -dist },
    }
}

/// Left normal of the direction `a → b` (unit).
fn left_normal(a: DVec2, b: DVec2) -> DVec2 {
    let d = (b - a).normalize_or_zero();
    DVec2::new(-d.y, d.x)
}

/// A closed simple polygon, projected with parry2d-f64, with the fluid
/// inside or outside. Vertices may be given in either orientation.
#[derive(Clone)]
pub struct Polygon {
    line: ParryPolyline,
    vertices: Vec<DVec2>,
    /// `true`: fluid inside the polygon.
    pub fluid_inside: bool,
}

impl std::fmt::Debug for Polygon {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Polygon")
            .field("vertices", &self.vertices)
            .field("fluid_inside", &self.fluid_inside)
            .finish()
    }
}

impl Polygon {
    /// A polygon through `vertices` (at least three, finite, not all on one
    /// line); it is reoriented counter-clockwise.
    pub fn new(mut vertices: Vec<DVec2>, fluid_inside: bool) -> Result<Self, ShapeError> {
        if vertices.len() < 3 {
            return Err(ShapeError::Invalid(format!(
                "a polygon needs at least 3 vertices, got {}",
                vertices.len()
            )));
        }
        if vertices.iter().any(|v| !v.is_finite()) {
            return Err(ShapeError::Invalid("polygon vertex is not finite".into()));
        }
        let n = vertices.len();
        let area2: f64 = (0..n)
            .map(|i| vertices[i].perp_dot(vertices[(i + 1) % n]))
            .sum();
        if area2 == 0.0 {
            return Err(ShapeError::Invalid("polygon has zero area".into()));
        }
        if area2 < 0.0 {
            vertices.reverse();
        }
        for i in 0..n {
            if vertices[i] == vertices[(i + 1) % n] {
                return Err(ShapeError::Invalid(format!(
                    "polygon has a repeated vertex at index {i}"
                )));
            }
        }
        let indices = (0..n as u32).map(|i| [i, (i + 1) % n as u32]).collect();
        let line = ParryPolyline::new(vertices.clone(), Some(indices));
        Ok(Self {
            line,
            vertices,
            fluid_inside,
        })
    }

    /// The vertices, counter-clockwise.
    pub fn vertices(&self) -> &[DVec2] {
        &self.vertices
    }
}

impl Surface for Polygon {
    fn project(&self, p: DVec2) -> Projection {
        let (proj, (seg, _)) = self.line.project_local_point_assuming_solid_interior_ccw(p);
        let n = self.vertices.len();
        let a = self.vertices[seg as usize];
        let b = self.vertices[(seg as usize + 1) % n];
        let inward = left_normal(a, b);
        let fluid_side = proj.is_inside == self.fluid_inside;
        let fallback = if self.fluid_inside { inward } else { -inward };
        oriented(p, proj.point, fluid_side, fallback)
    }
}

/// An open polyline wall, projected with parry2d-f64, with the fluid on the
/// left of the direction of travel from the first vertex to the last.
///
/// Near a vertex the side is decided by the sum of the two adjacent edges'
/// normals (a pseudo-normal), so the sign is consistent around corners.
#[derive(Clone)]
pub struct Polyline {
    line: ParryPolyline,
    vertices: Vec<DVec2>,
}

impl std::fmt::Debug for Polyline {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Polyline")
            .field("vertices", &self.vertices)
            .finish()
    }
}

impl Polyline {
    /// A polyline through `vertices` (at least two, finite, consecutive ones
    /// distinct).
    pub fn new(vertices: Vec<DVec2>) -> Result<Self, ShapeError> {
        if vertices.len() < 2 {
            return Err(ShapeError::Invalid(format!(
                "a polyline needs at least 2 vertices, got {}",
                vertices.len()
            )));
        }
        if vertices.iter().any(|v| !v.is_finite()) {
            return Err(ShapeError::Invalid("polyline vertex is not finite".into()));
        }
        if let Some(i) = vertices.windows(2).position(|w| w[0] == w[1]) {
            return Err(ShapeError::Invalid(format!(
                "polyline has a repeated vertex at index {i}"
            )));
        }
        let line = ParryPolyline::new(vertices.clone(), None);
        Ok(Self { line, vertices })
    }

    /// The vertices, in order.
    pub fn vertices(&self) -> &[DVec2] {
        &self.vertices
    }
}

impl Surface for Polyline {
    fn project(&self, p: DVec2) -> Projection {
        let (proj, (seg, loc)) = self.line.project_local_point_and_get_location(p, false);
        let s = seg as usize;
        let (a, b) = (self.vertices[s], self.vertices[s + 1]);
        let n_seg = left_normal(a, b);
        let pseudo = match loc {
            SegmentPointLocation::OnVertex(0) if s > 0 => {
                n_seg + left_normal(self.vertices[s - 1], a)
            }
            SegmentPointLocation::OnVertex(1) if s + 2 < self.vertices.len() => {
                n_seg + left_normal(b, self.vertices[s + 2])
            }
            _ => n_seg,
        };
        let side = pseudo.dot(p - proj.point);
        oriented(p, proj.point, side >= 0.0, n_seg)
    }
}

/// Every shape, as one type (enum dispatch keeps the contact loop free of
/// virtual calls).
#[derive(Debug, Clone)]
pub enum Shape {
    /// Straight wall.
    HalfPlane(HalfPlane),
    /// Circle, fluid inside or outside.
    Circle(Circle),
    /// Axis-aligned box, fluid inside.
    Box(BoxInterior),
    /// Closed polygon (parry2d-f64).
    Polygon(Polygon),
    /// Open polyline (parry2d-f64).
    Polyline(Polyline),
}

impl Surface for Shape {
    #[inline]
    fn project(&self, p: DVec2) -> Projection {
        match self {
            Shape::HalfPlane(s) => s.project(p),
            Shape::Circle(s) => s.project(p),
            Shape::Box(s) => s.project(p),
            Shape::Polygon(s) => s.project(p),
            Shape::Polyline(s) => s.project(p),
        }
    }
}

impl Shape {
    /// Whether mirror images across the surface's faces complete a kernel
    /// support beside every point of it: a plane's (a line without ends)
    /// and a box's (four lines meeting at right angles, whose corners the
    /// images reflected across both sides fill). A circle's images across
    /// its tangent do not continue a lattice; a polygon's or polyline's
    /// edges end at vertices, where single reflections overlap or leave
    /// gaps. The mirror model puts a layer of wall particles behind those.
    pub fn mirrors_completely(&self) -> bool {
        matches!(self, Shape::HalfPlane(_) | Shape::Box(_))
    }

    /// The largest distance from `c` to a point of the surface: how far
    /// the surface's farthest point moves per radian when it turns about
    /// `c` (infinite for a plane, which has no farthest point).
    pub fn reach(&self, c: DVec2) -> f64 {
        let farthest = |v: &[DVec2]| v.iter().map(|p| (*p - c).length()).fold(0.0, f64::max);
        match self {
            Shape::HalfPlane(_) => f64::INFINITY,
            Shape::Circle(k) => (k.center - c).length() + k.radius,
            Shape::Box(b) => farthest(&[
                b.min,
                b.max,
                DVec2::new(b.min.x, b.max.y),
                DVec2::new(b.max.x, b.min.y),
            ]),
            Shape::Polygon(p) => farthest(p.vertices()),
            Shape::Polyline(l) => farthest(l.vertices()),
        }
    }

    /// The smooth pieces of the surface: a box as its four sides (inward
    /// half-planes), a polygon or polyline as its edges (segments with the
    /// fluid on the left), a plane or circle as itself. Mirror images are
    /// taken across one piece at a time; a corner is where two pieces meet.
    pub fn faces(&self) -> Vec<Shape> {
        let segment = |a: DVec2, b: DVec2| {
            Shape::Polyline(Polyline::new(vec![a, b]).expect("an edge of a valid shape"))
        };
        match self {
            Shape::HalfPlane(_) | Shape::Circle(_) => vec![self.clone()],
            Shape::Box(b) => vec![
                Shape::HalfPlane(HalfPlane::new(b.min, DVec2::Y)),
                Shape::HalfPlane(HalfPlane::new(b.max, -DVec2::Y)),
                Shape::HalfPlane(HalfPlane::new(b.min, DVec2::X)),
                Shape::HalfPlane(HalfPlane::new(b.max, -DVec2::X)),
            ],
            Shape::Polygon(p) => {
                let v = p.vertices();
                let n = v.len();
                (0..n)
                    .map(|i| {
                        let (a, b) = (v[i], v[(i + 1) % n]);
                        // Counter-clockwise: the inside is on the left.
                        if p.fluid_inside {
                            segment(a, b)
                        } else {
                            segment(b, a)
                        }
                    })
                    .collect()
            }
            Shape::Polyline(l) => l
                .vertices()
                .windows(2)
                .map(|w| segment(w[0], w[1]))
                .collect(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn v(x: f64, y: f64) -> DVec2 {
        DVec2::new(x, y)
    }

    fn close(a: DVec2, b: DVec2) -> bool {
        (a - b).length() < 1e-12
    }

    #[test]
    fn half_plane_hand_cases() {
        // Wall along y = 1 with the fluid below (normal −y).
        let w = HalfPlane::new(v(0.0, 1.0), v(0.0, -2.0));
        let p = w.project(v(0.3, 0.25));
        assert!((p.distance - 0.75).abs() < 1e-15);
        assert!(close(p.point, v(0.3, 1.0)));
        assert!(close(p.normal, v(0.0, -1.0)));
        assert!((w.signed_distance(v(5.0, 1.5)) + 0.5).abs() < 1e-15);
        // An inclined wall x + y = 1, fluid toward the origin.
        let w = HalfPlane::new(v(1.0, 0.0), v(-1.0, -1.0));
        let p = w.project(v(1.0, 1.0));
        assert!((p.distance + std::f64::consts::FRAC_1_SQRT_2).abs() < 1e-15);
        assert!(close(p.point, v(0.5, 0.5)));
    }

    #[test]
    fn circle_hand_cases() {
        let c = Circle {
            center: v(1.0, 1.0),
            radius: 2.0,
            fluid_inside: true,
        };
        let p = c.project(v(1.0, 2.5));
        assert!((p.distance - 0.5).abs() < 1e-15);
        assert!(close(p.point, v(1.0, 3.0)));
        assert!(close(p.normal, v(0.0, -1.0)));
        let p = c.project(v(4.0, 1.0));
        assert!((p.distance + 1.0).abs() < 1e-15);
        let o = Circle {
            fluid_inside: false,
            ..c
        };
        let p = o.project(v(4.0, 1.0));
        assert!((p.distance - 1.0).abs() < 1e-15);
        assert!(close(p.normal, v(1.0, 0.0)));
        assert!(close(p.point, v(3.0, 1.0)));
    }

    #[test]
    fn the_farthest_point_of_each_shape() {
        let o = v(0.0, 0.0);
        let c = Shape::Circle(Circle {
            center: v(1.0, 0.0),
            radius: 0.5,
            fluid_inside: false,
        });
        assert!((c.reach(o) - 1.5).abs() < 1e-15);
        assert!((c.reach(v(1.0, 0.0)) - 0.5).abs() < 1e-15);
        let b = Shape::Box(BoxInterior {
            min: v(-1.0, -2.0),
            max: v(3.0, 1.0),
        });
        assert!((b.reach(o) - 13f64.sqrt()).abs() < 1e-15);
        let sq = [v(-0.3, -0.3), v(0.3, -0.3), v(0.3, 0.3), v(-0.3, 0.3)];
        let p = Shape::Polygon(Polygon::new(sq.to_vec(), false).unwrap());
        assert!((p.reach(o) - 0.3 * 2f64.sqrt()).abs() < 1e-15);
        assert!(
            Shape::HalfPlane(HalfPlane::new(o, v(0.0, 1.0)))
                .reach(o)
                .is_infinite()
        );
    }

    #[test]
    fn box_hand_cases() {
        let b = BoxInterior {
            min: v(0.0, 0.0),
            max: v(2.0, 1.0),
        };
        let p = b.project(v(1.9, 0.5));
        assert!((p.distance - 0.1).abs() < 1e-15);
        assert!(close(p.point, v(2.0, 0.5)));
        assert!(close(p.normal, v(-1.0, 0.0)));
        let p = b.project(v(0.7, -0.2));
        assert!((p.distance + 0.2).abs() < 1e-15);
        assert!(close(p.point, v(0.7, 0.0)));
        assert!(close(p.normal, v(0.0, 1.0)));
        // Outside a corner: distance to the corner.
        let p = b.project(v(3.0, 2.0));
        assert!((p.distance + 2f64.sqrt()).abs() < 1e-15);
        assert!(close(p.point, v(2.0, 1.0)));
    }

    #[test]
    fn polygon_hand_cases() {
        // The unit square, given clockwise: it is reoriented.
        let sq = Polygon::new(
            vec![v(0.0, 0.0), v(0.0, 1.0), v(1.0, 1.0), v(1.0, 0.0)],
            true,
        )
        .unwrap();
        let p = sq.project(v(0.5, 0.2));
        assert!((p.distance - 0.2).abs() < 1e-14);
        assert!(close(p.point, v(0.5, 0.0)));
        assert!(close(p.normal, v(0.0, 1.0)));
        let p = sq.project(v(1.5, 0.5));
        assert!((p.distance + 0.5).abs() < 1e-14);
        assert!(close(p.normal, v(-1.0, 0.0)));
        let out = Polygon::new(sq.vertices().to_vec(), false).unwrap();
        assert!((out.signed_distance(v(1.5, 0.5)) - 0.5).abs() < 1e-14);
        assert!(Polygon::new(vec![v(0.0, 0.0), v(1.0, 1.0)], true).is_err());
        assert!(Polygon::new(vec![v(0.0, 0.0), v(1.0, 1.0), v(2.0, 2.0)], true).is_err());
    }

    #[test]
    fn polyline_hand_cases() {
        // Floor from (0,0) to (2,0) then up to (2,1): fluid on the left (above
        // the floor, left of the riser).
        let l = Polyline::new(vec![v(0.0, 0.0), v(2.0, 0.0), v(2.0, 1.0)]).unwrap();
        let p = l.project(v(1.0, 0.3));
        assert!((p.distance - 0.3).abs() < 1e-14);
        assert!(close(p.normal, v(0.0, 1.0)));
        let p = l.project(v(1.0, -0.3));
        assert!((p.distance + 0.3).abs() < 1e-14);
        assert!(close(p.normal, v(0.0, 1.0)));
        let p = l.project(v(1.8, 0.5));
        assert!((p.distance - 0.2).abs() < 1e-14);
        assert!(close(p.normal, v(-1.0, 0.0)));
        // Outside the convex corner (2,0): behind the wall.
        let p = l.project(v(2.5, -0.5));
        assert!(p.distance < 0.0);
        assert!(close(p.point, v(2.0, 0.0)));
    }

    fn shapes() -> Vec<Shape> {
        vec![
            Shape::HalfPlane(HalfPlane::new(v(0.1, 0.2), v(0.3, 1.0))),
            Shape::Circle(Circle {
                center: v(0.2, -0.1),
                radius: 0.8,
                fluid_inside: true,
            }),
            Shape::Circle(Circle {
                center: v(0.2, -0.1),
                radius: 0.8,
                fluid_inside: false,
            }),
            Shape::Box(BoxInterior {
                min: v(-1.0, -0.5),
                max: v(1.0, 0.5),
            }),
            Shape::Polygon(
                Polygon::new(vec![v(-1.0, -1.0), v(1.2, -0.8), v(0.1, 1.1)], true).unwrap(),
            ),
        ]
    }

    #[test]
    fn faces_of_a_box_and_a_polygon_give_their_distance_inside() {
        let b = Shape::Box(BoxInterior {
            min: DVec2::new(0.0, 0.0),
            max: DVec2::new(2.0, 1.0),
        });
        let sq = Shape::Polygon(
            Polygon::new(
                vec![
                    DVec2::new(0.0, 0.0),
                    DVec2::new(0.0, 1.0),
                    DVec2::new(2.0, 1.0),
                    DVec2::new(2.0, 0.0),
                ],
                true,
            )
            .unwrap(),
        );
        for shape in [b, sq] {
            let faces = shape.faces();
            assert_eq!(faces.len(), 4);
            for k in 0..200 {
                let p = DVec2::new(
                    0.01 + 1.98 * ((k * 37) % 100) as f64 / 100.0,
                    0.01 + 0.98 * ((k * 61) % 100) as f64 / 100.0,
                );
                let near = faces
                    .iter()
                    .map(|f| f.signed_distance(p))
                    .fold(f64::INFINITY, f64::min);
                assert!(faces.iter().all(|f| f.signed_distance(p) > 0.0), "{p}");
                assert!((near - shape.signed_distance(p)).abs() < 1e-12, "{p}");
            }
        }
    }

    proptest! {
        /// For every shape: the closest point lies on the surface (distance
        /// zero there), `p = p_c + f(p) λ_N`, and the normal is unit.
        #[test]
        fn projection_consistency(x in -2.0f64..2.0, y in -2.0f64..2.0) {
            let p = v(x, y);
            for s in shapes() {
                let pr = s.project(p);
                prop_assert!((pr.normal.length() - 1.0).abs() < 1e-12);
                prop_assert!(s.signed_distance(pr.point).abs() < 1e-9, "{s:?}");
                prop_assert!((pr.point + pr.distance * pr.normal - p).length() < 1e-9, "{s:?}");
            }
        }
    }
}
