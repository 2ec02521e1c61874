//! The load the liquid puts on each wall: the penalty contact's part and
//! the wall model's pair terms, as forces and torques about each wall's
//! torque centre, at the last evaluation and integrated over the steps.

use super::{Simulation, setting, with_wall_term};
use glam::DVec2;
use rayon::prelude::*;
use serde::Serialize;
use sph_boundary::{BoundarySurface, Surface};
use sph_core::forces::Fields;
use sph_core::{Domain, Kernel, PairViscosity};

/// Near-wall particles a task of the loads' parallel sum takes at least.
const NEAR_GRAIN: usize = 64;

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

    /// The load times `s`.
    pub fn times(self, s: f64) -> WallLoad {
        WallLoad {
            force: [s * self.force[0], s * self.force[1]],
            torque: s * self.torque,
        }
    }

    /// The difference of two loads, `self − o`.
    pub fn minus(self, o: WallLoad) -> WallLoad {
        WallLoad {
            force: [self.force[0] - o.force[0], self.force[1] - o.force[1]],
            torque: self.torque - o.torque,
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
    /// Zero loads on `walls` walls.
    pub fn zero(walls: usize) -> Self {
        Self {
            contact: vec![WallLoad::default(); walls],
            pairs: vec![WallLoad::default(); walls],
        }
    }

    /// Each wall's whole load.
    pub fn total(&self) -> Vec<WallLoad> {
        self.contact
            .iter()
            .zip(&self.pairs)
            .map(|(c, p)| c.plus(*p))
            .collect()
    }
}

/// The walls' loads at the last evaluation and integrated over the steps.
///
/// A kick-drift-kick step applies an evaluation's accelerations in two
/// half kicks, the closing one of its step and the opening one of the
/// next: over a step `dt` the liquid's momentum changes by
/// `dt/2 (A_n + A_{n+1})`. The impulses are summed by the same rule, so
/// that over any interval between steps the walls' impulses, the body
/// force's and the liquid's momentum change balance to round-off (the
/// fluid's own pair terms cancel in pairs), and an impulse's difference
/// over an interval divided by its length is the exact mean load there.
#[derive(Debug, Clone)]
pub struct LoadStage {
    /// The loads at the last evaluation.
    pub(crate) now: WallLoads,
    /// Each wall's load integrated over the steps so far, in the same two
    /// parts (N·s/m and N·m·s/m).
    pub(crate) impulse: WallLoads,
    /// Per wall, the particles within two supports of it (ascending)
    /// while `slack` is set: only they can be within a support of it until
    /// the particles and the walls have moved a support since.
    near: Vec<Vec<u32>>,
    /// How far the particles and walls had moved since the last list
    /// build when `near` was taken; `None` when it must be taken again.
    slack: Option<f64>,
}

/// What the loads' stage keeps between steps (a checkpoint carries it).
#[derive(Debug, Clone, PartialEq, Serialize, serde::Deserialize)]
pub(crate) struct LoadMemory {
    /// The loads at the last evaluation.
    pub(crate) now: WallLoads,
    /// The loads integrated so far.
    pub(crate) impulse: WallLoads,
}

impl LoadStage {
    /// The stage of `walls` walls, before the first evaluation.
    pub(crate) fn new(walls: usize) -> Self {
        Self {
            now: WallLoads::zero(walls),
            impulse: WallLoads::zero(walls),
            near: vec![Vec::new(); walls],
            slack: None,
        }
    }

    /// The evaluation closing a step `dt` gave the loads `now` (`dt = 0`
    /// at a run's first evaluation, which integrates nothing).
    fn record(&mut self, now: WallLoads, dt: f64) {
        if dt > 0.0 {
            let add = |acc: &mut [WallLoad], before: &[WallLoad], after: &[WallLoad]| {
                for ((a, b), c) in acc.iter_mut().zip(before).zip(after) {
                    *a = a.plus(b.plus(*c).times(0.5 * dt));
                }
            };
            add(&mut self.impulse.contact, &self.now.contact, &now.contact);
            add(&mut self.impulse.pairs, &self.now.pairs, &now.pairs);
        }
        self.now = now;
    }

    /// Forgets the near-wall particles (after a neighbour-list build, from
    /// which the displacement bound restarts, and which may reorder them).
    pub(crate) fn forget_near(&mut self) {
        self.slack = None;
    }

    /// What a checkpoint keeps.
    pub(crate) fn memory(&self) -> LoadMemory {
        LoadMemory {
            now: self.now.clone(),
            impulse: self.impulse.clone(),
        }
    }

    /// Takes back what [`Self::memory`] gave; `false` (and nothing taken)
    /// if it is not of as many walls.
    pub(crate) fn restore(&mut self, m: LoadMemory) -> bool {
        let n = self.near.len();
        let fits = |l: &WallLoads| l.contact.len() == n && l.pairs.len() == n;
        if !(fits(&m.now) && fits(&m.impulse)) {
            return false;
        }
        self.now = m.now;
        self.impulse = m.impulse;
        self.slack = None;
        true
    }

    /// Bytes held.
    pub(crate) fn memory_bytes(&self) -> usize {
        self.near.iter().map(|v| v.capacity() * 4).sum()
    }
}

impl Simulation {
    /// The load the liquid puts on each wall at the last evaluation, in
    /// two parts: the penalty contact (with the step's friction cap, as the
    /// step applied it) and, under models 2 to 4, the pressure and viscous
    /// pair terms of the wall's ghosts, wall particles or surface. Forces
    /// (x, y) and torques about the wall's torque centre (N and N·m per
    /// metre of depth), the negative of what the step applied to the
    /// liquid; each particle's share acts at its closest point on the
    /// surface. Summed in particle order, so they do not depend on the
    /// thread count.
    pub fn wall_loads(&self) -> &WallLoads {
        &self.loads.now
    }

    /// Each wall's load integrated over the run so far (N·s/m and
    /// N·m·s/m) by the trapezoidal rule over the steps, as the kicks apply
    /// the loads: the difference of two values over the time between them
    /// is the exact mean load over that interval.
    pub fn wall_impulses(&self) -> &WallLoads {
        &self.loads.impulse
    }

    /// The walls' loads of the evaluation closing a step `dt` (the
    /// contact pass's, and the wall term's with the scene's viscous term
    /// `visc`), added to their integrals.
    pub(crate) fn record_loads<K: Kernel, V: PairViscosity>(
        &mut self,
        kernel: &K,
        visc: &V,
        dt: f64,
    ) {
        self.take_near();
        let contact = self.contact.loads(&self.walls, &self.particles);
        let pairs = self.pair_loads_with(kernel, visc);
        self.loads.record(WallLoads { contact, pairs }, dt);
    }

    /// Takes each wall's near particles again once the particles and the
    /// walls may have moved a support since they were taken: those within
    /// two supports of the wall, where a support is the wall term's reach.
    /// The distance from a wall's surface to the nearest periodic copy of
    /// a point changes by no more than the point moves.
    fn take_near(&mut self) {
        let support = self.derived.support;
        let moved = self.lists.moved_abs + self.walls.max_shift(support, &self.domain);
        if self.loads.slack.is_some_and(|s| s + moved < support) {
            return;
        }
        let (x, domain) = (&self.particles.x, &self.domain);
        for (w, near) in self.walls.surfaces().iter().zip(&mut self.loads.near) {
            near.clear();
            near.extend((0..x.len() as u32).filter(|&i| {
                let y = nearest_copy(domain, w, x[i as usize]);
                w.signed_distance(y).abs() <= 2.0 * support
            }));
        }
        self.loads.slack = Some(moved);
    }

    /// Per wall, the load of the pressure and viscous terms its ghosts,
    /// wall particles or surface put on the liquid at the last evaluation
    /// (zero under model 1), with the viscous term `visc`, plus the part of
    /// a turning wall's stress those terms leave out
    /// ([`Self::turning_stress`]). Each particle's share is its mass times
    /// the wall's acceleration on it, acting at its closest surface point;
    /// the shares are summed in particle order.
    fn pair_loads_with<K: Kernel, V: PairViscosity>(&self, kernel: &K, visc: &V) -> Vec<WallLoad> {
        let p = &self.particles;
        let f = Fields::of(p, &p.v_eval);
        let reach = self.derived.support;
        (0..self.walls.len())
            .map(|w| {
                // Model 2 counts faces: a wall's force is its faces' sum.
                let parts = self.model.parts_of(w);
                if parts.is_empty() {
                    return self.turning_stress(w);
                }
                let wall = &self.walls.surfaces()[w];
                let centre = self.walls.torque_centre(w);
                let near = &self.loads.near[w];
                let shares: Vec<(DVec2, f64)> = with_wall_term!(
                    &self.model,
                    setting!(self),
                    kernel,
                    visc,
                    &p.x,
                    &p.m,
                    |term| {
                        (near.par_iter())
                            .with_min_len(NEAR_GRAIN)
                            .filter_map(|&i| {
                                let i = i as usize;
                                let x = nearest_copy(&self.domain, wall, p.x[i]);
                                if wall.signed_distance(x).abs() > reach {
                                    return None;
                                }
                                let a: DVec2 =
                                    parts.iter().map(|&k| term.accel(i, &f, Some(k))).sum();
                                (a != DVec2::ZERO).then(|| {
                                    let force = -p.m[i] * a;
                                    let point = wall.project(x).point;
                                    (force, (point - centre).perp_dot(force))
                                })
                            })
                            .collect()
                    }
                );
                let (mut force, mut torque) = (DVec2::ZERO, 0.0);
                for (f, t) in shares {
                    force += f;
                    torque += t;
                }
                WallLoad {
                    force: [force.x, force.y],
                    torque,
                }
                .plus(self.turning_stress(w))
            })
            .collect()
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
