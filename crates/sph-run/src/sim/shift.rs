//! Particle shifting as a stage of the step (`sph_core::shifting`): the
//! concentration's sums, each particle's shift (capped, none at a free
//! surface, along a wall the stand-ins do not fill), the momentum
//! correction, and the shift applied with the Taylor correction.

use super::report::Derived;
use glam::DVec2;
use rayon::prelude::*;
use sph_boundary::{BoundarySurface, Surface};
use sph_core::shifting::{Concentration, Shifting, Volumes};
use sph_core::walls::WallTerm;
use sph_core::{Domain, Kernel, NeighborList, Particles};

/// The shifting law of a run and its scratch arrays.
#[derive(Debug, Clone)]
pub(crate) struct ShiftStage {
    /// The law and its options.
    shifting: Shifting,
    /// Whether the density is summed afresh after the shift (so that the
    /// Taylor correction need not carry it).
    summed: bool,
    /// Smoothing length, lattice spacing and support (m).
    h: f64,
    dx: f64,
    support: f64,
    /// Each particle's concentration and its gradient.
    concentration: Vec<Concentration>,
    /// Each particle's shift in the step (`None` at a free surface).
    shifts: Vec<Option<DVec2>>,
    /// The momentum correction's accelerations.
    accel: Vec<DVec2>,
    /// The particles' velocities relative to the flow (the momentum
    /// correction's).
    relative: Vec<DVec2>,
}

/// Where a shift is taken: the liquid's list, its domain and the walls.
#[derive(Debug, Clone, Copy)]
pub(crate) struct ShiftSetting<'a> {
    /// The neighbour list of the current positions.
    pub(crate) list: &'a NeighborList,
    /// Domain and periodic axes.
    pub(crate) domain: &'a Domain,
    /// The walls.
    pub(crate) walls: &'a [BoundarySurface],
}

impl ShiftStage {
    /// The stage of law `shifting` on a run of lengths `d`, whose density
    /// is summed from the positions at each evaluation (`summed`) or not.
    pub(crate) fn new(shifting: Shifting, d: &Derived, summed: bool) -> Self {
        Self {
            shifting,
            summed,
            h: d.h,
            dx: d.dx,
            support: d.support,
            concentration: Vec::new(),
            shifts: Vec::new(),
            accel: Vec::new(),
            relative: Vec::new(),
        }
    }

    /// The stage's pair passes in a step: the concentration's, and the
    /// momentum correction's where the law adds it.
    pub(crate) fn pair_passes(&self) -> usize {
        1 + usize::from(self.shifting.stress)
    }

    /// The concentration's sums at the current positions (before the
    /// step's drift), on the neighbour list of those positions, with the
    /// wall model's term `wall` (its stand-ins complete the sums beside the
    /// walls where it has them). Returns whether they are complete beside
    /// every wall ([`sph_core::shifting::concentration`]), for
    /// [`Self::apply`].
    pub(crate) fn measure<K: Kernel, W: WallTerm>(
        &mut self,
        k: &K,
        wall: &W,
        s: ShiftSetting<'_>,
        p: &Particles,
    ) -> bool {
        let taylor = self.shifting.taylor;
        sph_core::shifting::concentration(
            k,
            s.list,
            s.domain,
            Volumes {
                density_gradient: !self.summed,
                ..Volumes::of(p, taylor.then_some(&p.v[..]))
            },
            wall,
            (&self.shifting.law, self.dx),
            &mut self.concentration,
        )
    }

    /// Shifts the particles by the sums [`Self::measure`] took (`filled`:
    /// whether the walls' stand-ins completed them); the drift's
    /// displacement check then covers the shift too. Under the
    /// transport-velocity formulation's momentum correction, the shifts
    /// over `dt` are the particles' velocities relative to the flow, and
    /// the correction's acceleration, at the positions before the shift,
    /// is added to the velocities over the step.
    pub(crate) fn apply<K: Kernel>(
        &mut self,
        k: &K,
        s: ShiftSetting<'_>,
        p: &mut Particles,
        dt: f64,
        filled: bool,
    ) {
        let Shifting {
            law,
            max_shift,
            taylor,
            stress,
        } = self.shifting;
        let (h, dx, support) = (self.h, self.dx, self.support);
        let buf = &self.concentration;
        let cap = max_shift * dx;
        let walls = s.walls;
        // One particle's shift: none at a free surface, at most the cap,
        // and along the wall beside one unless the wall model's stand-ins
        // complete the sums there.
        let shift_of = |x: DVec2, v: DVec2, m: f64, g: &Concentration| {
            let mut d = law.displacement(g, v, m, h, dt);
            let thin = g.c < sph_core::shifting::FREE_SURFACE_CONCENTRATION;
            let mut near = false;
            // Where the stand-ins complete the sums, the walls matter only
            // to tell a wall from a free surface.
            if !filled || thin {
                for w in walls {
                    let proj = w.project(x);
                    if proj.distance < support {
                        near = true;
                        if !filled {
                            d -= d.dot(proj.normal) * proj.normal;
                        }
                    }
                }
            }
            if !near && thin {
                return None;
            }
            let len = d.length();
            Some(if len > cap { d * (cap / len) } else { d })
        };
        let shifts = &mut self.shifts;
        shifts.resize(p.len(), None);
        shifts
            .par_iter_mut()
            .zip(p.x.par_iter())
            .zip(p.v.par_iter())
            .zip(p.m.par_iter())
            .zip(buf.par_iter())
            .for_each(|((((d, &x), &v), &m), g)| *d = shift_of(x, v, m, g));
        if stress {
            self.relative.clear();
            (self.relative).extend(shifts.iter().map(|d| d.unwrap_or(DVec2::ZERO) / dt));
            sph_core::shifting::stress_correction(
                k,
                s.list,
                s.domain,
                Volumes::of(p, Some(&p.v[..])),
                &self.relative,
                &mut self.accel,
            );
        }
        let domain = s.domain;
        let accel = stress.then_some(&self.accel[..]);
        p.x.par_iter_mut()
            .zip(p.v.par_iter_mut())
            .zip(p.rho.par_iter_mut())
            .zip(buf.par_iter())
            .enumerate()
            .for_each(|(i, (((x, v), rho), g))| {
                if let Some(d) = shifts[i] {
                    *x = domain.wrap(*x + d);
                    if taylor {
                        (*v, *rho) = g.carried(d, *v, *rho);
                    }
                }
                if let Some(a) = accel {
                    *v += dt * a[i];
                }
            });
    }
}
