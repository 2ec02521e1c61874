//! Model 2 beside walls that images cannot complete: mirror images across
//! the planes and boxes that lie on the liquid's lattice, a layer of wall
//! particles behind the circles, polygons, polylines and other planes.
//!
//! A lattice reflected across a plane it is aligned with continues itself,
//! so beside a plane the mirror images complete the kernel support exactly.
//! Reflected across a circle's tangent, the same lattice does not: the
//! images crowd or thin out with the lattice's offset from the curve, and
//! the summation density beside a circle of four to eight spacings is off
//! by 3–15% (weighting each image by the reflection's area ratio does not
//! mend it; the discrete error dominates the smooth Jacobian). A polygon's
//! or polyline's edges end at its vertices: beside an obstacle's corner
//! the images across both edges fill the obstacle's quadrant twice, and
//! an edge not aligned with the lattice reflects it into a rotated copy
//! (the density beside a tilted square container or a square obstacle,
//! imaged edge by edge, was 35% and 430% off). Behind such a
//! wall this model therefore continues the liquid's own lattice as
//! wall particles (those of model 3, [`super::DummyModel`], with their
//! extrapolated pressure and linear no-slip ghost velocity), and takes
//! mirror images across planes and boxes only
//! ([`sph_boundary::Shape::mirrors_completely`]), and only where each face
//! is a lattice line midway between two rows of the liquid's sites (across
//! a plane at another offset or tilted against the lattice, the lattice
//! reflects into a shifted or rotated copy, 8–24% off beside the wall). The liquid's lattice and
//! the wall particles' then tile the plane beside the wall as the liquid's
//! and its images do beside a plane.
//!
//! The two parts' forces on a wall are kept apart: an imaged wall's are its
//! faces' ([`MirrorModel::parts_of`]), a layered wall's its particles'.

use super::{
    AnyWallModel, DummyModel, ImplicitStep, MirrorGhosts, MirrorModel, ModelMemory, Setting,
    TermInputs, ViscousSolve, WallModel, WallSetup, WallTerm, dummy_adami2012::ghost_fixed_point,
};
use crate::Kernel;
use crate::forces::Fields;
use crate::particles::Particles;
use crate::viscosity::PairViscosity;
use glam::DVec2;
use sph_boundary::BoundarySurface;
use sph_neighbors::{Domain, NeighborError, NeighborList, NeighborSearch};

/// Model 2's state when some wall is not a plane or a box: the mirror
/// faces of the planes and boxes and the wall particles of the others.
#[derive(Debug, Clone)]
pub struct MirrorWithWallLayer {
    mirror: MirrorModel,
    layer: DummyModel,
    /// Which walls the layer serves.
    layered: Vec<bool>,
}

impl MirrorWithWallLayer {
    /// `mirror` over the walls `k` without `layered[k]`, `layer` the wall
    /// particles behind those with it.
    pub fn new(mirror: MirrorModel, layer: DummyModel, layered: Vec<bool>) -> Self {
        Self {
            mirror,
            layer,
            layered,
        }
    }

    /// Model 2 of setup `s`: mirror images across every wall when none has
    /// wall particles behind it ([`WallSetup::behind`]), else images across
    /// the others and the wall particles behind those.
    pub fn build(s: &WallSetup<'_>) -> AnyWallModel {
        let mirror = |m: MirrorModel| match s.laminar_nu {
            Some(nu) => m.with_laminar_viscosity(nu),
            None => m,
        };
        if !s.behind.iter().any(|&b| b) {
            return AnyWallModel::Mirror(mirror(MirrorModel::new(s.walls)));
        }
        let flat: Vec<bool> = s.behind.iter().map(|b| !b).collect();
        AnyWallModel::MirrorLayered(Box::new(Self::new(
            mirror(MirrorModel::of_walls(s.walls, &flat)),
            DummyModel::build(s),
            s.behind.to_vec(),
        )))
    }
}

/// The term of [`MirrorWithWallLayer`]: the images' sums and the wall
/// particles' added. Parts `0..faces` are the mirror faces, part
/// `faces + w` the wall particles of wall `w`.
pub struct MirrorAndLayer<'a, K, V> {
    /// The images across the flat faces.
    pub mirror: MirrorGhosts<'a, K, V>,
    /// The wall particles behind the layered walls.
    pub layer: super::AdamiDummies<'a, K, V>,
    /// The number of mirror faces.
    pub faces: usize,
}

impl<K: Kernel, V: PairViscosity> WallTerm for MirrorAndLayer<'_, K, V> {
    fn stand_ins(&self, i: usize, liquid: &super::Liquid<'_>, f: &mut dyn FnMut(super::StandIn)) {
        self.mirror.stand_ins(i, liquid, f);
        self.layer.stand_ins(i, liquid, f);
    }

    fn fills_walls(&self) -> bool {
        true
    }

    #[inline]
    fn density(&self, i: usize) -> f64 {
        self.mirror.density(i) + self.layer.density(i)
    }

    #[inline]
    fn continuity(&self, i: usize, v: &[DVec2]) -> f64 {
        self.mirror.continuity(i, v) + self.layer.continuity(i, v)
    }

    #[inline]
    fn accel(&self, i: usize, f: &Fields<'_>, only: Option<usize>) -> DVec2 {
        match only {
            None => self.mirror.accel(i, f, None) + self.layer.accel(i, f, None),
            Some(k) if k < self.faces => self.mirror.accel(i, f, Some(k)),
            Some(k) => self.layer.accel(i, f, Some(k - self.faces)),
        }
    }

    fn laminar_row(
        &self,
        i: usize,
        f: &Fields<'_>,
        nu: f64,
        off: &mut dyn FnMut(usize, f64),
    ) -> (f64, DVec2) {
        let (d1, c1) = self.mirror.laminar_row(i, f, nu, off);
        let (d2, c2) = self.layer.laminar_row(i, f, nu, off);
        (d1 + d2, c1 + c2)
    }
}

impl WallModel for MirrorWithWallLayer {
    type Term<'a, K: Kernel + 'a, V: PairViscosity + 'a> = MirrorAndLayer<'a, K, V>;

    fn memory(&self) -> ModelMemory {
        self.layer.memory()
    }

    fn near_marks(&mut self, n: usize) -> Option<&mut [u32]> {
        self.mirror.near_marks(n)
    }

    fn has_wall_particles(&self) -> bool {
        true
    }

    fn restore(&mut self, memory: ModelMemory) -> Result<(), String> {
        self.layer.restore(memory)
    }

    fn build_list(
        &mut self,
        search: &mut dyn NeighborSearch,
        x: &[DVec2],
        radius: f64,
        domain: &Domain,
        list: &mut NeighborList,
    ) -> Result<(), NeighborError> {
        self.layer.build_list(search, x, radius, domain, list)
    }

    fn walls_moved(&mut self, walls: &[BoundarySurface], domain: &Domain) {
        self.mirror.walls_moved(walls, domain);
        self.layer.walls_moved(walls, domain);
    }

    fn walls_restored(&mut self, walls: &[BoundarySurface], domain: &Domain) {
        self.mirror.walls_restored(walls, domain);
        self.layer.walls_restored(walls, domain);
    }

    fn moves_in_list(&self) -> bool {
        self.layer.moves_in_list()
    }

    fn prepare(
        &mut self,
        walls: &[BoundarySurface],
        x: &[DVec2],
        support: f64,
        candidates: Option<&[u32]>,
        setting: Setting<'_>,
    ) {
        self.mirror.prepare(walls, x, support, candidates, setting);
    }

    fn after_density<K: Kernel>(&mut self, kernel: &K, setting: Setting<'_>, p: &Particles) {
        self.layer.after_density(kernel, setting, p);
    }

    fn viscous_gain(&self) -> f64 {
        self.layer.viscous_gain()
    }

    fn term<'a, K: Kernel, V: PairViscosity>(
        &'a self,
        t: TermInputs<'a, K, V>,
    ) -> MirrorAndLayer<'a, K, V> {
        MirrorAndLayer {
            mirror: self.mirror.term(t),
            layer: self.layer.term(t),
            faces: self.mirror.faces().len(),
        }
    }

    /// The layer's fixed point on its ghost velocities (as under model 3),
    /// with the walls' constant taken from both parts.
    fn close_implicit<K: Kernel, V: PairViscosity, S: ViscousSolve>(
        &mut self,
        kernel: &K,
        viscosity: &V,
        s: Setting<'_>,
        solver: &mut S,
        step: ImplicitStep,
        p: &mut Particles,
    ) -> Result<u64, S::Error> {
        let mirror = &self.mirror;
        let faces = mirror.faces().len();
        let particles = self.layer.particles_mut();
        ghost_fixed_point(kernel, particles, s, solver, step, p, |d, solver, p, v| {
            let inputs = TermInputs {
                kernel,
                viscosity,
                list: s.list,
                domain: s.domain,
                x: &p.x,
                m: &p.m,
                body_force: s.body_force,
                eos: s.eos,
            };
            let term = MirrorAndLayer {
                mirror: mirror.term(inputs),
                layer: super::AdamiDummies {
                    kernel,
                    viscosity,
                    domain: s.domain,
                    x: &p.x,
                    dummies: d,
                },
                faces,
            };
            solver.refresh_wall_constant(&term, &Fields::of(p, v), step.nu);
        })
    }

    fn parts_of(&self, wall: usize) -> Vec<usize> {
        let mut parts = self.mirror.parts_of(wall);
        if self.layered.get(wall).copied().unwrap_or(false) {
            parts.push(self.mirror.faces().len() + wall);
        }
        parts
    }

    fn memory_bytes(&self) -> usize {
        self.mirror.memory_bytes() + self.layer.memory_bytes()
    }
}
