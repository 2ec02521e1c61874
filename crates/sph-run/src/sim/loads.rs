//! The load the liquid puts on each wall: the penalty contact's part and
//! the wall model's pair terms, as forces and torques about each wall's
//! torque centre.

use super::Simulation;
use glam::DVec2;
use serde::Serialize;
use sph_boundary::{BoundarySurface, Surface};
use sph_core::Domain;

/// The load the liquid puts on one wall (per metre of depth).
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, serde::Deserialize)]
pub struct WallLoad {
    /// Force on the wall, `(x, y)` (N/m).
    pub force: [f64; 2],
    /// Torque on the wall about its torque centre (N·m/m), positive
    /// anticlockwise.
    pub torque: f64,
}

impl WallLoad {
    /// The sum of two loads.
    pub fn plus(self, o: WallLoad) -> WallLoad {
        WallLoad {
            force: [self.force[0] + o.force[0], self.force[1] + o.force[1]],
            torque: self.torque + o.torque,
        }
    }
}

/// The walls' loads at one instant, in their two parts (one entry a wall).
#[derive(Debug, Clone, PartialEq, Serialize, serde::Deserialize)]
pub struct WallLoads {
    /// The penalty contact (models 1 and 2).
    pub contact: Vec<WallLoad>,
    /// The ghosts' or wall particles' pair terms (models 2 and 3), with,
    /// on a turning wall, the part of the viscous stress that a Laplacian
    /// viscous term's pairs leave out ([`Simulation::turning_stress`]).
    pub pairs: Vec<WallLoad>,
}

impl WallLoads {
    /// Each wall's whole load.
    pub fn total(&self) -> Vec<WallLoad> {
        self.contact
            .iter()
            .zip(&self.pairs)
            .map(|(c, p)| c.plus(*p))
            .collect()
    }
}

impl Simulation {
    /// The load the liquid puts on each wall at the last evaluation, in
    /// two parts: the penalty contact (with the step's friction cap, as the
    /// step applied it) and, under models 2 and 3, the pressure and viscous
    /// pair terms of the wall's ghosts or wall particles. Forces (x, y) and
    /// torques about the wall's torque centre (N and N·m per metre of
    /// depth), the negative of what the step applied to the liquid; each
    /// particle's share acts at its closest point on the surface. Summed in
    /// particle order, so they do not depend on the thread count.
    pub fn wall_loads(&self) -> WallLoads {
        let p = &self.particles;
        let field = self.plan.wall_accels(self);
        let pairs = (0..self.walls.len())
            .map(|w| {
                let wall = &self.walls.surfaces()[w];
                self.load_of(w, |i| {
                    let a = field[w][i];
                    (a != DVec2::ZERO).then(|| {
                        let x = nearest_copy(&self.domain, wall, p.x[i]);
                        (wall.project(x).point, -p.m[i] * a)
                    })
                })
                .plus(self.turning_stress(w))
            })
            .collect();
        let contact = (0..self.walls.len())
            .map(|w| self.contact.load(&self.walls, w, p, 0..p.len()))
            .collect();
        WallLoads { contact, pairs }
    }

    /// The load on wall `w` from the viscous stress's part `μ (∇u)ᵀ·n`,
    /// which the pair terms of a Laplacian viscous term (whose traction is
    /// `μ ∂u/∂n`) do not carry. On a no-slip wall the liquid's velocity
    /// along the wall is the wall's, and the liquid is incompressible, so
    /// this part is the wall's own rigid motion's: `−μ ω n⊥` for a wall
    /// turning at `ω`, whatever the flow. Its force is `−μ ω (∫ n ds)⊥`
    /// (zero on a closed wall) and its torque `−μ ω ∫ (x − c)·n ds`
    /// (`∓2 μ ω A` for a closed wall of area `A`, the liquid outside or
    /// inside). Zero on a wall that does not turn, under a model without
    /// no-slip, and under a central (artificial) viscous term, whose pairs
    /// carry the whole stress.
    pub fn turning_stress(&self, w: usize) -> WallLoad {
        let wall = &self.walls.surfaces()[w];
        let omega = wall.angular_velocity;
        if omega == 0.0
            || !self.scene.wall_model.is_no_slip()
            || !self.derived.viscous.traction_is_normal_derivative()
        {
            return WallLoad::default();
        }
        let mu = self.scene.material.rho0 * self.derived.nu;
        let clip = (self.domain.min, self.domain.max);
        let (normal, moment) = wall.wetted_normal_integrals(self.walls.torque_centre(w), clip);
        let force = -mu * omega * normal.perp();
        WallLoad {
            force: [force.x, force.y],
            torque: -mu * omega * moment,
        }
    }

    /// Sums the loads `share(i)` (point of action and force on the wall)
    /// over the particles into wall `w`'s load, in particle order.
    fn load_of(&self, w: usize, share: impl Fn(usize) -> Option<(DVec2, DVec2)>) -> WallLoad {
        let centre = self.walls.torque_centre(w);
        let (mut force, mut torque) = (DVec2::ZERO, 0.0);
        for i in 0..self.particles.len() {
            if let Some((point, f)) = share(i) {
                force += f;
                torque += (point - centre).perp_dot(f);
            }
        }
        WallLoad {
            force: [force.x, force.y],
            torque,
        }
    }
}

/// The periodic copy of `x` (shifted by whole periods along the domain's
/// periodic axes) nearest to `wall`'s surface: a particle beside a
/// periodic edge meets a wall near the opposite edge through that copy.
pub(crate) fn nearest_copy(domain: &Domain, wall: &BoundarySurface, x: DVec2) -> DVec2 {
    let l = domain.lengths();
    let periods = |a: usize| if domain.periodic[a] { -1..=1 } else { 0..=0 };
    // The particle itself first: a copy replaces it only when strictly
    // nearer (beside a plane along a periodic axis every copy ties).
    let mut best = (wall.signed_distance(x).abs(), x);
    for i in periods(0) {
        for j in periods(1) {
            let y = x + DVec2::new(i as f64 * l.x, j as f64 * l.y);
            let d = wall.signed_distance(y).abs();
            if d < best.0 {
                best = (d, y);
            }
        }
    }
    best.1
}
