//! The walls of a run: their surfaces, how each moves in time, the poses
//! the neighbour list was built at, and the centres their torques are
//! taken about.

use crate::motion::{Motion, MotionState};
use glam::DVec2;
use serde::{Deserialize, Serialize};
use sph_boundary::BoundarySurface;
use sph_core::Domain;

/// One wall's pose and motion, as a checkpoint carries it.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub(crate) struct WallState {
    offset: DVec2,
    /// Displacement at the last list build.
    ref_offset: DVec2,
    angle: f64,
    /// Angle at the last list build.
    ref_angle: f64,
    velocity: DVec2,
    angular_velocity: f64,
    acceleration: DVec2,
    angular_acceleration: f64,
}

/// The walls and their motion.
#[derive(Debug, Clone)]
pub struct Walls {
    /// The boundary surfaces, in the scene's order.
    surfaces: Vec<BoundarySurface>,
    /// Each wall's motion in time.
    motions: Vec<Motion>,
    /// Wall displacements at the last list build.
    ref_offsets: Vec<DVec2>,
    /// Wall angles at the last list build.
    ref_angles: Vec<f64>,
    /// Each wall's torque centre in its own frame (it moves with the wall).
    torque_centres: Vec<DVec2>,
    /// Whether every wall is at rest.
    at_rest: bool,
}

/// Sets a surface's motion to `m`.
pub(crate) fn set_motion(w: &mut BoundarySurface, m: MotionState) {
    w.velocity = m.velocity;
    w.angular_velocity = m.angular_velocity;
    w.acceleration = m.acceleration;
    w.angular_acceleration = m.angular_acceleration;
}

impl Walls {
    /// Surfaces with their motions (set to the motion at `t = 0`) and
    /// torque centres, each at its rest pose.
    pub(crate) fn new(
        surfaces: Vec<BoundarySurface>,
        motions: Vec<Motion>,
        torque_centres: Vec<DVec2>,
    ) -> Self {
        let at_rest = motions
            .iter()
            .zip(&surfaces)
            .all(|(m, w)| m.is_steady() && w.velocity == DVec2::ZERO && w.angular_velocity == 0.0);
        let n = surfaces.len();
        Self {
            surfaces,
            motions,
            ref_offsets: vec![DVec2::ZERO; n],
            ref_angles: vec![0.0; n],
            torque_centres,
            at_rest,
        }
    }

    /// The surfaces.
    pub fn surfaces(&self) -> &[BoundarySurface] {
        &self.surfaces
    }

    /// Each wall's motion in time.
    pub(crate) fn motions(&self) -> &[Motion] {
        &self.motions
    }

    /// Whether there are no walls.
    pub fn is_empty(&self) -> bool {
        self.surfaces.is_empty()
    }

    /// How many walls.
    pub fn len(&self) -> usize {
        self.surfaces.len()
    }

    /// How far wall `k`'s farthest point travels by turning over the run
    /// to `t_end`: its reach from the centre of rotation times `∫ |ω| dt`
    /// (trapezoidal over 512 intervals; exact for a constant or a ramp
    /// that does not change sign). Zero for a wall that does not turn; a
    /// turning plane (no farthest point) is not counted.
    pub(crate) fn turned_arc(&self, k: usize, t_end: f64) -> f64 {
        const N: usize = 512;
        let m = &self.motions[k];
        let dt = t_end / N as f64;
        let omega = |i: usize| m.at(i as f64 * dt, dt).angular_velocity.abs();
        let turned: f64 = (0..N).map(|i| 0.5 * (omega(i) + omega(i + 1)) * dt).sum();
        let reach = self.surfaces[k].shape.reach(m.centre);
        if turned == 0.0 || !reach.is_finite() {
            0.0
        } else {
            turned * reach
        }
    }

    /// Whether every wall is at rest for the whole run.
    pub(crate) fn at_rest(&self) -> bool {
        self.at_rest
    }

    /// Wall `k`'s torque centre where the wall now is.
    pub(crate) fn torque_centre(&self, k: usize) -> DVec2 {
        self.surfaces[k].to_world(self.torque_centres[k])
    }

    /// Advances every wall's pose over the step `dt` from time `t`
    /// (midpoint rule; a steady motion by `v dt`, `ω dt` exactly) and sets
    /// the motion of the step's end.
    pub(crate) fn advance(&mut self, t: f64, dt: f64) {
        for (w, m) in self.surfaces.iter_mut().zip(&self.motions) {
            if m.is_steady() {
                w.advance(dt);
            } else {
                let mid = m.at(t + 0.5 * dt, dt);
                w.offset += mid.velocity * dt;
                w.angle += mid.angular_velocity * dt;
                set_motion(w, m.at(t + dt, dt));
            }
        }
    }

    /// The farthest any point within the domain (or a support `support`
    /// beyond it) fixed to wall `k` has moved since the last list build:
    /// the displacement plus the turn times the largest distance from the
    /// centre (a turn that leaves the shape as it is moves none of it).
    pub(crate) fn shift(&self, k: usize, support: f64, domain: &Domain) -> f64 {
        let w = &self.surfaces[k];
        let mut shift = (w.offset - self.ref_offsets[k]).length();
        let turn = (w.angle - self.ref_angles[k]).abs();
        if turn > 0.0 && !w.turn_is_invisible() {
            let c = w.centre + w.offset;
            let s = support;
            let (lo, hi) = (domain.min - DVec2::splat(s), domain.max + DVec2::splat(s));
            let far = [lo, hi, DVec2::new(lo.x, hi.y), DVec2::new(hi.x, lo.y)]
                .iter()
                .map(|q| (*q - c).length())
                .fold(0.0, f64::max);
            shift += turn.min(std::f64::consts::PI) * far;
        }
        shift
    }

    /// The largest [`Self::shift`] of any wall.
    pub(crate) fn max_shift(&self, support: f64, domain: &Domain) -> f64 {
        (0..self.len())
            .map(|k| self.shift(k, support, domain))
            .fold(0.0, f64::max)
    }

    /// The displacements of the walls whose motion carries their wall
    /// particles along (not along themselves), since the last list build.
    pub(crate) fn carried_shifts<'a>(
        &'a self,
        support: f64,
        domain: &'a Domain,
    ) -> impl Iterator<Item = f64> + 'a {
        (0..self.len())
            .filter(|&k| !self.surfaces[k].motion_is_tangential())
            .map(move |k| self.shift(k, support, domain))
    }

    /// A list was built: the walls' poses now are those it was built at.
    pub(crate) fn mark_reference(&mut self) {
        for (r, w) in self.ref_offsets.iter_mut().zip(&self.surfaces) {
            *r = w.offset;
        }
        for (r, w) in self.ref_angles.iter_mut().zip(&self.surfaces) {
            *r = w.angle;
        }
    }

    /// Every wall's pose `(offset, angle)`.
    pub(crate) fn poses(&self) -> Vec<(DVec2, f64)> {
        self.surfaces.iter().map(|w| (w.offset, w.angle)).collect()
    }

    /// Every wall's pose at the last list build.
    pub(crate) fn reference_poses(&self) -> Vec<(DVec2, f64)> {
        self.ref_offsets
            .iter()
            .copied()
            .zip(self.ref_angles.iter().copied())
            .collect()
    }

    /// Puts every wall at `poses` (its motion unchanged).
    pub(crate) fn set_poses(&mut self, poses: &[(DVec2, f64)]) {
        for (w, pose) in self.surfaces.iter_mut().zip(poses) {
            (w.offset, w.angle) = *pose;
        }
    }

    /// Takes `poses` as those of the last list build.
    pub(crate) fn set_reference_poses(&mut self, poses: &[(DVec2, f64)]) {
        for (k, (o, a)) in poses.iter().enumerate() {
            self.ref_offsets[k] = *o;
            self.ref_angles[k] = *a;
        }
    }

    /// What a checkpoint carries.
    pub(crate) fn states(&self) -> Vec<WallState> {
        (self.surfaces.iter().enumerate())
            .map(|(k, w)| WallState {
                offset: w.offset,
                ref_offset: self.ref_offsets[k],
                angle: w.angle,
                ref_angle: self.ref_angles[k],
                velocity: w.velocity,
                angular_velocity: w.angular_velocity,
                acceleration: w.acceleration,
                angular_acceleration: w.angular_acceleration,
            })
            .collect()
    }

    /// Takes back the poses and motions a checkpoint carried (one for each
    /// wall).
    pub(crate) fn restore(&mut self, states: &[WallState]) {
        for (k, s) in states.iter().enumerate() {
            let w = &mut self.surfaces[k];
            w.offset = s.offset;
            w.angle = s.angle;
            w.velocity = s.velocity;
            w.angular_velocity = s.angular_velocity;
            w.acceleration = s.acceleration;
            w.angular_acceleration = s.angular_acceleration;
            self.ref_offsets[k] = s.ref_offset;
            self.ref_angles[k] = s.ref_angle;
        }
    }
}
