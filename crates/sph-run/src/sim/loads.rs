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
    /// Per wall, the particles within a support and a margin of it
    /// (ascending), each with its periodic copy nearest the wall when
    /// taken, while `slack` is set: only they can be within a support of
    /// it until the particles and the walls have moved the margin since.
    near: Vec<Vec<(u32, DVec2)>>,
    /// That margin (m).
    margin: f64,
    /// Each particle's acceleration from the wall term alone at the last
    /// force pass, where that pass wrote it.
    accel: Vec<DVec2>,
    /// Evaluate every wall's part again for every particle, ignoring what
    /// the force pass wrote (for tests: the results must agree).
    pub(crate) evaluate_all: bool,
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
            margin: 0.0,
            accel: Vec::new(),
            evaluate_all: false,
            slack: None,
        }
    }

    /// The buffer of `n` particles the force pass writes the wall term's
    /// accelerations into.
    pub(crate) fn wall_accels(&mut self, n: usize) -> &mut [DVec2] {
        self.accel.resize(n, DVec2::ZERO);
        &mut self.accel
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
        let entry = std::mem::size_of::<(u32, DVec2)>();
        let near: usize = self.near.iter().map(|v| v.capacity() * entry).sum();
        near + self.accel.capacity() * std::mem::size_of::<DVec2>()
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
    /// `visc`), added to their integrals; `captured`: the force pass
    /// wrote the wall term's accelerations.
    pub(crate) fn record_loads<K: Kernel, V: PairViscosity>(
        &mut self,
        kernel: &K,
        visc: &V,
        dt: f64,
        captured: bool,
    ) {
        self.take_near();
        let contact = self.contact.loads(&self.walls, &self.particles);
        let captured = captured && !self.loads.evaluate_all;
        let pairs = self.pair_loads_with(kernel, visc, captured);
        self.loads.record(WallLoads { contact, pairs }, dt);
    }

    /// Takes each wall's near particles again once the particles and the
    /// walls may have moved the margin since they were taken: those within
    /// a support (the wall term's reach) and a margin of the wall, the
    /// margin the neighbour list's skin (at least a tenth of a support),
    /// so that they are taken again about as often as the list is built.
    /// The distance from a wall's surface to the nearest periodic copy of
    /// a point changes by no more than the point moves.
    fn take_near(&mut self) {
        let support = self.derived.support;
        let moved = self.lists.moved_abs + self.walls.max_shift(support, &self.domain);
        let stage = &mut self.loads;
        if stage.slack.is_some_and(|s| s + moved < stage.margin) {
            return;
        }
        stage.margin = (self.lists.radius - support).max(0.1 * support);
        let (x, domain, far) = (&self.particles.x, &self.domain, support + stage.margin);
        for (w, near) in self.walls.surfaces().iter().zip(&mut stage.near) {
            near.clear();
            near.extend((0..x.len() as u32).filter_map(|i| {
                let y = nearest_copy(domain, w, x[i as usize]);
                (w.signed_distance(y).abs() <= far).then_some((i, y))
            }));
        }
        stage.slack = Some(moved);
    }

    /// Per wall, the load of the pressure and viscous terms its ghosts,
    /// wall particles or surface put on the liquid at the last evaluation
    /// (zero under model 1), with the viscous term `visc`, plus the part of
    /// a turning wall's stress those terms leave out
    /// ([`Self::turning_stress`]). Each particle's share is its mass times
    /// the wall's acceleration on it, acting at its closest surface point;
    /// the shares are summed in particle order. A wall's term reaches no
    /// particle farther than a support from it, so the acceleration the
    /// force pass wrote (`captured`) is the whole share of a particle
    /// within a support of one wall; for one within a support of several,
    /// each wall's part is evaluated again.
    fn pair_loads_with<K: Kernel, V: PairViscosity>(
        &self,
        kernel: &K,
        visc: &V,
        captured: bool,
    ) -> Vec<WallLoad> {
        let p = &self.particles;
        let f = Fields::of(p, &p.v_eval).with_tensors(self.stages.tensors());
        let reach = self.derived.support;
        // Each wall's particles within reach, with their closest points on
        // it, from the copy nearest it when they were taken: the one a
        // particle's position now lies within half a period of (it has
        // moved less than the margin since, and may have wrapped).
        let lengths = self.domain.lengths();
        let periodic = self.domain.periodic;
        let same_copy = |now: DVec2, then: DVec2| {
            let mut y = now;
            for a in (0..2).filter(|&a| periodic[a]) {
                y[a] += ((then[a] - now[a]) / lengths[a]).round() * lengths[a];
            }
            y
        };
        let within: Vec<Vec<(usize, DVec2)>> = (self.walls.surfaces().iter())
            .zip(&self.loads.near)
            .map(|(wall, near)| {
                (near.iter())
                    .filter_map(|&(i, then)| {
                        let proj = wall.project(same_copy(p.x[i as usize], then));
                        (proj.distance.abs() <= reach).then_some((i as usize, proj.point))
                    })
                    .collect()
            })
            .collect();
        let mut walls_near = vec![0u8; if captured { p.len() } else { 0 }];
        for &(i, _) in within.iter().flatten().filter(|_| captured) {
            walls_near[i] = walls_near[i].saturating_add(1);
        }
        (0..self.walls.len())
            .map(|w| {
                // Model 2 counts faces: a wall's force is its faces' sum.
                let parts = self.model.parts_of(w);
                if parts.is_empty() {
                    return self.turning_stress(w);
                }
                let centre = self.walls.torque_centre(w);
                let shares: Vec<(DVec2, f64)> = with_wall_term!(
                    &self.model,
                    setting!(self),
                    kernel,
                    visc,
                    &p.x,
                    &p.m,
                    |term| {
                        (within[w].par_iter())
                            .with_min_len(NEAR_GRAIN)
                            .filter_map(|&(i, point)| {
                                let a: DVec2 = if captured && walls_near[i] == 1 {
                                    self.loads.accel[i]
                                } else {
                                    parts.iter().map(|&k| term.accel(i, &f, Some(k))).sum()
                                };
                                (a != DVec2::ZERO).then(|| {
                                    let force = -p.m[i] * a;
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

#[cfg(test)]
mod tests {
    use crate::scene::Scene;

    /// The loads from the force pass's accelerations agree with each
    /// wall's part evaluated again, to round-off: four plane walls meeting
    /// at corners (the cavity), a circle in a periodic cell, a box.
    #[test]
    fn the_force_pass_accelerations_give_the_walls_loads() {
        for (case, over) in [
            ("cavity", vec!["resolution.particles=400"]),
            (
                "cavity",
                vec!["resolution.particles=400", "wall_model=mirror"],
            ),
            ("cylinder_array", vec!["resolution.particles=400"]),
            (
                "dam_break",
                vec!["resolution.particles=300", "wall_model=dummy"],
            ),
        ] {
            let text = crate::cases::get(case).expect("built-in case");
            let o: Vec<String> = over.iter().map(|s| s.to_string()).collect();
            let scene = Scene::load(text, case, &o).expect("valid scene");
            let run = |all: bool| {
                let mut sim = crate::Simulation::new(&scene).expect("builds");
                sim.loads.evaluate_all = all;
                for _ in 0..50 {
                    sim.step(f64::INFINITY).expect("steps");
                }
                (
                    sim.state_digest(),
                    sim.wall_loads().clone(),
                    sim.wall_impulses().clone(),
                )
            };
            let (a, b) = (run(false), run(true));
            assert_eq!(a.0, b.0, "{case}: the loads changed the run");
            let scale: f64 = (a.1.pairs.iter())
                .map(|l| l.force[0].hypot(l.force[1]))
                .fold(0.0, f64::max);
            assert!(scale > 0.0, "{case}");
            for (x, y) in a.1.pairs.iter().zip(&b.1.pairs) {
                let d = (x.force[0] - y.force[0]).hypot(x.force[1] - y.force[1]);
                assert!(d <= 1e-12 * scale, "{case}: {x:?} against {y:?}");
            }
        }
    }
}
