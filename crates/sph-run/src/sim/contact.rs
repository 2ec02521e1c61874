//! The paper's penalty contact as a stage of the step (eqs. 25–28,
//! `sph_core::walls::ContactPass`), with the walls' contact loads as the
//! last pass applied them.

use super::loads::WallLoad;
use super::walls::Walls;
use glam::DVec2;
use sph_boundary::Surface;
use sph_core::Domain;
use sph_core::Particles;
use sph_core::walls::{AnyWallModel, ContactInputs, ContactPass};

/// The contact pass and the loads it puts on the walls.
#[derive(Debug, Clone, Default)]
pub struct ContactStage {
    /// The pass and its near-wall candidates.
    pub(crate) pass: ContactPass,
    /// The step the last pass was taken for (its friction cap).
    dt: f64,
}

/// The geometry a contact pass reads besides the particles and walls.
#[derive(Debug, Clone, Copy)]
pub(crate) struct ContactSetting<'a> {
    /// Domain and periodic axes.
    pub(crate) domain: &'a Domain,
    /// Lattice spacing (penetrations are reported in it, m).
    pub(crate) dx: f64,
    /// Kernel support radius (m).
    pub(crate) support: f64,
    /// How far the particles have moved since the last list build (m).
    pub(crate) moved: f64,
}

impl ContactStage {
    /// Each particle's contact acceleration of the last pass.
    pub(crate) fn accelerations(&self) -> &[DVec2] {
        self.pass.accelerations()
    }

    /// The contact accelerations `f_c / m` (25)–(28) for a step `dt`,
    /// with the mirror model's marks of the particles near a wall. Returns
    /// the deepest penetration in `dx`.
    pub(crate) fn run(
        &mut self,
        walls: &Walls,
        p: &Particles,
        model: &mut AnyWallModel,
        s: ContactSetting<'_>,
        dt: f64,
    ) -> f64 {
        self.dt = dt;
        let inputs = ContactInputs {
            walls: walls.surfaces(),
            x: &p.x,
            v: &p.v_eval,
            m: &p.m,
            dt,
            dx: s.dx,
            support: s.support,
            domain: s.domain,
            moved: s.moved + walls.max_shift(s.support, s.domain),
        };
        let marks = model.near_marks(p.len());
        self.pass.run(inputs, marks)
    }

    /// Each wall's contact load as the last pass applied it: only the
    /// near-wall candidates, where the pass keeps them, can touch a wall.
    pub(crate) fn loads(&self, walls: &Walls, p: &Particles) -> Vec<WallLoad> {
        (0..walls.len())
            .map(|w| match self.pass.candidates() {
                Some(c) => self.load(walls, w, p, c.iter().map(|&i| i as usize)),
                None => self.load(walls, w, p, 0..p.len()),
            })
            .collect()
    }

    /// Wall `w`'s contact load from the particles `indices` (ascending),
    /// as the last pass applied it (with its step's friction cap).
    fn load(
        &self,
        walls: &Walls,
        w: usize,
        p: &Particles,
        indices: impl Iterator<Item = usize>,
    ) -> WallLoad {
        let wall = &walls.surfaces()[w];
        let centre = walls.torque_centre(w);
        let touched = self.pass.accelerations();
        let (mut force, mut torque) = (DVec2::ZERO, 0.0);
        // A particle no wall touched has an acceleration of exactly zero
        // (so has one whose walls' forces cancel exactly, leaving each of
        // them out: their sum is zero all the same).
        for i in indices.filter(|&i| touched[i] != DVec2::ZERO) {
            let proj = wall.project(p.x[i]);
            if proj.distance < wall.contact.radius {
                let f = -wall.contact.force_stepped(
                    &proj,
                    p.v_eval[i] - wall.velocity_at(proj.point),
                    p.m[i],
                    self.dt,
                );
                force += f;
                torque += (proj.point - centre).perp_dot(f);
            }
        }
        WallLoad {
            force: [force.x, force.y],
            torque,
        }
    }

    /// Bytes held.
    pub(crate) fn memory_bytes(&self) -> usize {
        self.pass.memory_bytes()
    }
}

#[cfg(test)]
mod tests {
    use crate::scene::Scene;

    /// The near-wall contact pass gives the results of projecting every
    /// particle at every step, bit for bit: the tube (penalty walls, a
    /// flow drifting along them) and the Poiseuille scene (model 2, mirror
    /// frames), through list builds and a reordering.
    #[test]
    fn the_near_wall_pass_changes_no_result() {
        let run = |case: &str, over: &[&str], every: bool| {
            let text = crate::cases::get(case).expect("built-in case");
            let mut o: Vec<String> = over.iter().map(|s| s.to_string()).collect();
            o.push("reorder_every=50".into());
            let mut sim =
                crate::Simulation::new(&Scene::load(text, case, &o).expect("valid scene"))
                    .expect("builds");
            sim.contact.pass.every_particle = every;
            for _ in 0..300 {
                sim.step(f64::INFINITY).expect("steps");
            }
            (
                sim.state_digest(),
                sim.contact.pass.candidate_passes,
                sim.list_builds(),
            )
        };
        for (case, over) in [
            ("tube", vec!["resolution.particles=300"]),
            ("poiseuille", vec!["resolution.particles=300"]),
        ] {
            let (d_all, n_all, _) = run(case, &over, true);
            let (d_near, n_near, builds) = run(case, &over, false);
            assert_eq!(n_all, 0);
            assert!(n_near > 100, "{case}: {n_near} near-wall passes of 300");
            assert!(builds > 3, "{case}: {builds} list builds");
            assert_eq!(d_all, d_near, "{case}");
        }
    }
}
