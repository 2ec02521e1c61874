//! The implicit viscous solve as a stage of the step
//! (`sph_core::implicit`): backward Euler or Crank–Nicolson on the laminar
//! operator, its pattern kept from one list build to the next.

use super::report::ImplicitCounts;
use glam::DVec2;
use sph_core::forces::Fields;
use sph_core::implicit::{ImplicitError, ImplicitViscosity};
use sph_core::laminar_tensors::LaminarTensors;
use sph_core::walls::{AnyWallModel, ImplicitStep, Setting, TermInputs, WallModel as _};
use sph_core::{Kernel, PairViscosity, Particles, with_wall_model};

/// An implicit viscous scheme's solver and what it keeps between steps.
pub(crate) struct ImplicitStage {
    /// `θ` (1: backward Euler, ½: Crank–Nicolson).
    theta: f64,
    /// The operator's coefficient `ν/K` (m²/s).
    nu: f64,
    /// The laminar operator, its pattern and factor.
    solver: ImplicitViscosity,
    /// The list build the solver's pattern was taken from.
    pattern_of_build: u64,
    /// Scratch: `L v + c` (Crank–Nicolson).
    a_visc: Vec<DVec2>,
    /// Solves so far (the wall particles' model iterates several per
    /// step).
    solves: u64,
}

impl ImplicitStage {
    /// The solver of scheme `theta` for the laminar operator of
    /// coefficient `nu`.
    pub(crate) fn new(theta: f64, nu: f64) -> Self {
        Self {
            theta,
            nu,
            solver: ImplicitViscosity::default(),
            pattern_of_build: 0,
            a_visc: Vec::new(),
            solves: 0,
        }
    }

    /// What the solver did so far.
    pub(crate) fn counts(&self) -> ImplicitCounts {
        ImplicitCounts {
            symbolic_factorisations: self.solver.symbolic_factorisations,
            numeric_factorisations: self.solver.numeric_factorisations,
            solves: self.solves,
        }
    }

    /// The implicit closing kick: assembles the laminar operator at the
    /// end-of-step state and solves `(I − θ dt L) v = v + θ dt c` (the
    /// force pass has already added the other accelerations' half kick to
    /// `v`). With `dt = 0` (the first evaluation) it only assembles. Under
    /// Crank–Nicolson the explicit half of the next step's viscous term,
    /// `L v + c`, is added to `a`, which the next first kick applies.
    /// `build` counts the list builds, so that the pattern is taken anew
    /// after each.
    pub(crate) fn close<K: Kernel, V: PairViscosity>(
        &mut self,
        (kernel, visc): (&K, &V),
        model: &mut AnyWallModel,
        setting: Setting<'_>,
        (p, tensors): (&mut Particles, Option<&LaminarTensors>),
        dt: f64,
        build: u64,
    ) -> Result<(), ImplicitError> {
        let (theta, nu) = (self.theta, self.nu);
        let solver = &mut self.solver;
        let list = setting.list;
        if self.pattern_of_build != build || solver.len() != p.len() {
            solver.set_pattern(list)?;
            self.pattern_of_build = build;
        }
        {
            let mut f = Fields::of(p, &p.v);
            if let Some(t) = tensors {
                f = f.with_tensors(t.slices());
            }
            with_wall_model!(&*model, |wm| {
                let term = &wm.term(TermInputs {
                    kernel,
                    viscosity: visc,
                    list,
                    domain: setting.domain,
                    x: &p.x,
                    m: &p.m,
                    body_force: setting.body_force,
                    eos: setting.eos,
                });
                solver.assemble(kernel, term, (list, setting.domain), &f, nu)
            });
        }
        if dt > 0.0 {
            solver.factor(theta, dt, &p.m)?;
            let step = ImplicitStep { theta, dt, nu };
            self.solves += with_wall_model!(model, |wm| {
                wm.close_implicit(kernel, visc, setting, solver, step, p)
            })?;
        }
        if theta < 1.0 {
            let a_visc = &mut self.a_visc;
            a_visc.resize(p.len(), DVec2::ZERO);
            solver.apply(&p.v, a_visc);
            for (a, av) in p.a.iter_mut().zip(a_visc.iter()) {
                *a += *av;
            }
        }
        Ok(())
    }
}
