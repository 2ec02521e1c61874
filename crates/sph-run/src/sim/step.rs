//! The step, as a recipe over the stages (`docs/design.md`, "One step").
//!
//! [`Simulation::step_with`] is one kick-drift-kick step; its second half,
//! [`Simulation::evaluate_with`], is also the evaluation a run starts
//! from. Both are compiled for the scene's kernel and viscous term
//! (`crate::plan`).

use super::contact::ContactSetting;
use super::lists::cell_order;
use super::passes::{self, PairInputs};
use super::shift::ShiftSetting;
use super::watchdog::{Moment, Scan};
use super::{Extremes, Simulation, StepError, setting, with_wall_term};
use crate::plan::{Passes, Resolved};
use glam::DVec2;
use sph_core::fused::{self, Displacement};
use sph_core::{EquationOfState, Kernel, NoViscosity, PairViscosity};
use std::time::Instant;

/// Seconds since `t0`, added to a phase's time.
fn lap(phase: &mut f64, t0: &mut Instant) {
    let now = Instant::now();
    *phase += (now - *t0).as_secs_f64();
    *t0 = now;
}

impl Passes for Simulation {
    type Error = StepError;

    /// One step of the size the step rule gives, cut so as not to pass
    /// `t_max`.
    fn step_with<K: Kernel, V: PairViscosity, R: PairViscosity>(
        &mut self,
        terms: &Resolved<K, V, R>,
        t_max: f64,
    ) -> Result<f64, StepError> {
        let kernel = &terms.kernel;
        // 1. The step rule: acoustic, viscous, force and contact limits.
        let dt = self.time_step(t_max)?;
        let mut t0 = Instant::now();
        // 2. Particle shifting and 3. density diffusion, on the list of the
        //    current positions.
        if self.stages.shift.is_some() {
            self.shift(kernel, dt);
            lap(&mut self.phases.shifting, &mut t0);
        }
        if let Some(d) = self.stages.diffusion.as_mut() {
            d.run(
                kernel,
                &self.lists.list,
                &self.domain,
                &mut self.particles,
                dt,
            );
            lap(&mut self.phases.density, &mut t0);
        }
        // 4. First kick, drift and the predicted velocity (and density).
        let kick_density = self.stages.density.one_pass;
        let p = &mut self.particles;
        let (moved, outside, finite) =
            fused::begin_step(p, &self.lists.x_ref, kick_density, dt, &self.domain);
        if !finite {
            return Err(self.moment().first_non_finite(&self.particles));
        }
        // 5. The walls move; the list is stale once anything in it may
        //    have closed half the skin.
        let moved = self.move_walls(dt, moved);
        self.lists.drifted(moved);
        //    The open boundaries take in and let out particles.
        if let Some(b) = self.stages.buffers.as_mut()
            && b.exchange(&mut self.particles, self.time + dt)
        {
            self.lists.stale = true;
        }
        lap(&mut self.phases.integration, &mut t0);
        // 6.–12. List, contact, density, forces, the closing kick and the
        //    walls' loads.
        self.evaluate_with(terms, 0.5 * dt)?;
        self.time += dt;
        self.steps += 1;
        // 13. The watchdog.
        let scan = Scan {
            particles: &self.particles,
            walls: self.walls.surfaces(),
            domain: &self.domain,
            dx: self.derived.dx,
            rho0: self.eos.rho0(),
            sound_speed: self.scene.material.sound_speed,
            wall_particles: self.model.has_wall_particles(),
            outside,
        };
        self.watchdog.check(scan, &self.extremes, self.moment())?;
        Ok(dt)
    }

    /// Neighbours, density, pressure, accelerations and the walls' loads
    /// at the current positions and `v_eval`; `half` is the half step (0
    /// at the start).
    fn evaluate_with<K: Kernel, V: PairViscosity, R: PairViscosity>(
        &mut self,
        terms: &Resolved<K, V, R>,
        half: f64,
    ) -> Result<(), StepError> {
        let (kernel, visc) = (&terms.kernel, &terms.force);
        let mut t0 = Instant::now();
        // 6. The neighbour list (in cell order every `reorder_every` steps).
        self.refresh_list()?;
        lap(&mut self.phases.neighbors, &mut t0);
        // 7. The penalty contact, then the wall model prepares (model 2's
        //    frames of the particles the contact marked near a wall).
        if !self.walls.is_empty() {
            self.touch_walls(2.0 * half);
            lap(&mut self.phases.contact, &mut t0);
        }
        // 8. Density and the equation of state.
        let inputs = PairInputs {
            kernel,
            viscosity: visc,
            model: &self.model,
            setting: setting!(self),
        };
        let scheme = self.stages.density;
        let mut dm = passes::density(inputs, scheme, &mut self.particles, half);
        lap(&mut self.phases.density, &mut t0);
        if !dm.finite {
            return Err(self.moment().first_non_finite(&self.particles));
        }
        //    The open boundaries' bands take their prescribed or
        //    extrapolated states.
        if let Some(b) = self.stages.buffers.as_mut() {
            let t = self.time + 2.0 * half;
            b.impose(kernel, &mut self.particles, &self.eos, &self.domain, t);
            // The maxima over the bands' states as imposed (a band's far
            // rows have half a support, and their sums are not their
            // density).
            (dm.c_max, dm.density_dev) = b.maxima(&self.particles, &self.eos);
        }
        // 9. The wall model's work between the passes (model 3's
        //    extrapolation of pressure and velocity).
        if !self.walls.is_empty() {
            (self.model).after_density(kernel, setting!(self), &self.particles);
            lap(&mut self.phases.contact, &mut t0);
        }
        // 10. Forces (13) with the body force and the contact, and the
        //     closing kick; first, where the laminar term is normalised
        //     particle by particle, each particle's tensor.
        self.measure_tensors(kernel);
        let inputs = PairInputs {
            kernel,
            viscosity: visc,
            model: &self.model,
            setting: setting!(self),
        };
        let touch = self.contact.accelerations();
        // The wall term's share of each acceleration, for the walls'
        // loads, where the force pass carries the scene's whole viscous
        // term (not under an implicit solve).
        let capture = !self.walls.is_empty() && self.stages.implicit.is_none();
        let wall_out = capture.then(|| self.loads.wall_accels(self.particles.len()));
        let (fm, density_dev) = passes::forces(
            inputs,
            scheme,
            (&mut self.particles, self.stages.tensors()),
            (touch, wall_out),
            (half, dm.density_dev),
        );
        lap(&mut self.phases.forces, &mut t0);
        if !fm.finite {
            return Err(self.moment().first_non_finite(&self.particles));
        }
        // 11. The implicit viscous solve, if the scheme is implicit.
        if let Some(stage) = self.stages.implicit.as_mut() {
            let builds = self.lists.builds;
            let s = setting!(self);
            let tensors = self.stages.tensors.as_ref();
            stage.close(
                (kernel, visc),
                &mut self.model,
                s,
                (&mut self.particles, tensors),
                2.0 * half,
                builds,
            )?;
            if !self.particles.v.iter().all(|v| v.is_finite()) {
                return Err(self.moment().first_non_finite(&self.particles));
            }
            lap(&mut self.phases.forces, &mut t0);
        }
        if let Some(b) = self.stages.buffers.as_ref() {
            b.settle(&mut self.particles);
        }
        self.extremes = Extremes {
            v_max: fm.v_max,
            a_max: fm.a_max,
            c_max: dm.c_max,
            density_dev,
            viscous_gain: self.model.viscous_gain(),
        };
        self.watchdog.saw_density(density_dev);
        // 12. The walls' loads, integrated over the step as its kicks
        //     applied them.
        if !self.walls.is_empty() {
            self.record_loads(kernel, &terms.scene, 2.0 * half, capture);
            lap(&mut self.phases.wall_loads, &mut t0);
        }
        Ok(())
    }
}

impl Simulation {
    /// Where the run is, for a diagnosis.
    fn moment(&self) -> Moment {
        Moment {
            step: self.steps,
            time: self.time,
            limits: self.limits,
        }
    }

    /// The step from the time-step rule (`sph_core::timestep`) at the last
    /// evaluation's maxima, cut so as not to pass `t_max`; the viscous
    /// limit is divided by one plus the wall model's viscous gain, and an
    /// implicit viscous term sets none.
    fn time_step(&mut self, t_max: f64) -> Result<f64, StepError> {
        let e = self.extremes;
        let nu_limit = if self.stages.implicit.is_some() {
            0.0
        } else {
            self.derived.nu
        };
        self.limits = self.scene.timestep.limits(
            self.derived.h,
            e.c_max,
            e.v_max,
            nu_limit * (1.0 + e.viscous_gain),
            e.a_max,
            self.stages.contact_period,
        );
        let mut dt = self.limits.dt();
        if t_max > self.time {
            dt = dt.min(t_max - self.time);
        }
        if !(dt > 0.0 && dt.is_finite()) {
            let p = &self.particles;
            let i = (0..p.len())
                .max_by(|&a, &b| p.a[a].length().total_cmp(&p.a[b].length()))
                .unwrap_or(0);
            return Err(self.moment().diagnosis(
                p,
                i,
                "time step (s)".into(),
                dt,
                0.0,
                "the time step collapsed: the fastest or most accelerated particle (this one has the largest acceleration) outran the step rule; the body force or a contact may be too strong for this resolution",
            ));
        }
        Ok(dt)
    }

    /// Particle shifting over the step `dt` with the wall model's
    /// stand-ins.
    fn shift<K: Kernel>(&mut self, kernel: &K, dt: f64) {
        let Some(stage) = self.stages.shift.as_mut() else {
            return;
        };
        let s = ShiftSetting {
            list: &self.lists.list,
            domain: &self.domain,
            walls: self.walls.surfaces(),
        };
        let p = &self.particles;
        let ws = setting!(self);
        let filled = with_wall_term!(&self.model, ws, kernel, &NoViscosity, &p.x, &p.m, |t| {
            stage.measure(kernel, t, s, p)
        });
        let held = self
            .stages
            .buffers
            .is_some()
            .then(|| self.particles.x.clone());
        stage.apply(kernel, s, &mut self.particles, dt, filled);
        // The bands keep their arrangement, and the liquid within a support
        // of an open side is not shifted (`BufferStage::unshifted`).
        if let (Some(x), Some(b)) = (held, self.stages.buffers.as_ref()) {
            let p = &mut self.particles;
            for (i, &xi) in x.iter().enumerate() {
                if b.unshifted(p.zone[i], xi) {
                    p.x[i] = xi;
                }
            }
        }
    }

    /// Each particle's normalisation tensor of the laminar operator, at the
    /// evaluation's positions and densities, with the wall model's
    /// stand-ins (where the scene normalises the term so).
    fn measure_tensors<K: Kernel>(&mut self, kernel: &K) {
        let Some(tensors) = self.stages.tensors.as_mut() else {
            return;
        };
        let p = &self.particles;
        let (list, domain) = (&self.lists.list, &self.domain);
        let ws = setting!(self);
        with_wall_term!(&self.model, ws, kernel, &NoViscosity, &p.x, &p.m, |t| {
            tensors.measure(kernel, (list, domain), (&p.x, &p.m, &p.rho_eval), t)
        });
    }

    /// The walls move over the step `dt` and the wall model is told; the
    /// drift's displacements `moved` are joined by those of the wall
    /// particles that move in the list.
    fn move_walls(&mut self, dt: f64, moved: Displacement) -> Displacement {
        if self.walls.at_rest() {
            return moved;
        }
        self.walls.advance(self.time, dt);
        (self.model).walls_moved(self.walls.surfaces(), &self.domain);
        if !self.model.moves_in_list() {
            return moved;
        }
        let support = self.derived.support;
        (self.walls.carried_shifts(support, &self.domain)).fold(moved, |m, shift| {
            Displacement::merge(m, Displacement::of(DVec2::new(shift, 0.0)))
        })
    }

    /// Puts the particles in cell order when it is due (cells of the kernel
    /// support, not the list radius, so that the order does not depend on
    /// the skin either) and rebuilds the list when it is stale.
    fn refresh_list(&mut self) -> Result<(), StepError> {
        if self.lists.reorder_due(self.steps) {
            let support = self.derived.support;
            let mut order = cell_order(&self.particles.x, &self.domain, support);
            self.particles.permute(&mut order);
            self.lists.stale = true;
        }
        if self.lists.stale {
            self.lists.widen_for(self.steps, &self.domain);
            self.rebuild()?;
            self.lists.count_build(self.steps);
        }
        Ok(())
    }

    /// The contact pass of a step `dt`, then the wall model's preparation.
    fn touch_walls(&mut self, dt: f64) {
        let s = ContactSetting {
            domain: &self.domain,
            dx: self.derived.dx,
            support: self.derived.support,
            moved: self.lists.moved_abs,
        };
        let deepest = (self.contact).run(&self.walls, &self.particles, &mut self.model, s, dt);
        self.watchdog.saw_penetration(deepest);
        let candidates = self.contact.pass.candidates();
        let (x, support) = (&self.particles.x, self.derived.support);
        let setting = setting!(self);
        (self.model).prepare(self.walls.surfaces(), x, support, candidates, setting);
    }
}
