//! Particle state as a struct of arrays.

use glam::DVec2;

/// The fluid particles, one array per field (struct of arrays), all of the
/// same length.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Particles {
    /// Positions `x_i` (m).
    pub x: Vec<DVec2>,
    /// Velocities `v_i` (m/s).
    pub v: Vec<DVec2>,
    /// Velocities at which forces are evaluated (predicted to the end of the
    /// step by the integrator) (m/s).
    pub v_eval: Vec<DVec2>,
    /// Accelerations `dv_i/dt` (m/s²).
    pub a: Vec<DVec2>,
    /// Densities `ρ_i` (kg/m³, per unit depth in 2D: kg/m²·m⁻¹ by convention).
    pub rho: Vec<f64>,
    /// Density rates `dρ_i/dt` (continuity mode).
    pub drho: Vec<f64>,
    /// Densities at which the force pass is evaluated (kg/m³): under
    /// [`crate::integrate::Integrator::Heun`] predicted to the end of the
    /// step like [`Self::v_eval`] (`ρ_i + dt/2 dρ_i/dt` after the first
    /// half-kick); under Verlet and with summation density the end-of-step
    /// density itself, a copy of [`Self::rho`].
    pub rho_eval: Vec<f64>,
    /// Local sound speeds `c_i = sqrt(dp/dρ)` at the evaluation density
    /// (m/s).
    pub c: Vec<f64>,
    /// `1 / ρ_i` at the evaluation density, for the pair sums.
    pub inv_rho: Vec<f64>,
    /// `p_i / ρ_i²` at the evaluation density, for the pair sums. (The
    /// pressure itself is not stored: outputs take `p(ρ_i)` from the
    /// equation of state.)
    pub pr2: Vec<f64>,
    /// Masses `m_i` (kg per unit depth).
    pub m: Vec<f64>,
    /// Stable identifiers, kept through reorderings: the index at creation
    /// for the particles a run starts with, the next unused number for each
    /// particle an inlet creates.
    pub id: Vec<u32>,
    /// Which zone each particle belongs to: the liquid, or the buffer band
    /// of an inlet or an outlet (whose state the open boundary sets).
    pub zone: Vec<Zone>,
}

/// Where a particle belongs: the liquid whose equations are integrated, or
/// one of the buffer bands beyond an open boundary, whose particles lend
/// the liquid beside the boundary a full kernel support while their state
/// is prescribed or extrapolated.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Hash)]
#[repr(u8)]
pub enum Zone {
    /// A liquid particle.
    #[default]
    Fluid = 0,
    /// A particle of an inlet's band: it moves at the inflow velocity and
    /// becomes liquid once it crosses into the domain.
    Inlet = 1,
    /// A particle of an outlet's band: it has left the domain, carries an
    /// extrapolated or held state, and is removed at the band's far side.
    Outlet = 2,
}

impl Zone {
    /// The zone's code (its `repr(u8)`), for files.
    pub fn code(self) -> u8 {
        self as u8
    }

    /// The zone of a code written by [`Self::code`].
    pub fn from_code(c: u8) -> Option<Self> {
        match c {
            0 => Some(Zone::Fluid),
            1 => Some(Zone::Inlet),
            2 => Some(Zone::Outlet),
            _ => None,
        }
    }
}

/// One particle's fields, for [`Particles::permute`].
#[derive(Clone, Copy)]
struct Record {
    vectors: [DVec2; 4],
    scalars: [f64; 7],
    id: u32,
    zone: Zone,
}

impl Particles {
    /// Particles at `x`, at rest, each of mass `mass` and density `rho0`.
    pub fn at_rest(x: Vec<DVec2>, mass: f64, rho0: f64) -> Self {
        let n = x.len();
        Self {
            x,
            v: vec![DVec2::ZERO; n],
            v_eval: vec![DVec2::ZERO; n],
            a: vec![DVec2::ZERO; n],
            rho: vec![rho0; n],
            drho: vec![0.0; n],
            rho_eval: vec![rho0; n],
            c: vec![0.0; n],
            inv_rho: vec![1.0 / rho0; n],
            pr2: vec![0.0; n],
            m: vec![mass; n],
            id: (0..n as u32).collect(),
            zone: vec![Zone::Fluid; n],
        }
    }

    /// Reorders the particles so that particle `k` afterwards is particle
    /// `order[k]` before, every array alike (`id` keeps each particle's
    /// identity). Used to keep neighbours close in memory as the liquid
    /// mixes; the physics does not change, only the order of the sums (at
    /// round-off). In place, by following the permutation's cycles, so it
    /// needs no memory beyond `order`, which it uses up (every entry is
    /// overwritten). Panics unless `order` is a permutation of `0..len`.
    pub fn permute(&mut self, order: &mut [u32]) {
        let n = self.len();
        assert_eq!(order.len(), n, "one entry per particle");
        assert!(n < u32::MAX as usize, "too many particles to reorder");
        const DONE: u32 = u32::MAX;
        for s in 0..n {
            if order[s] == DONE {
                continue;
            }
            // Particle s is held aside while the cycle through s moves
            // each particle into the slot it is sent to.
            let held = self.get(s);
            let mut k = s;
            loop {
                let src = order[k] as usize;
                assert!(src < n, "order is not a permutation");
                order[k] = DONE;
                if src == s {
                    self.set(k, held);
                    break;
                }
                let moved = self.get(src);
                self.set(k, moved);
                k = src;
            }
        }
    }

    /// One of the particles' fields in ascending id order: what compares
    /// runs particle by particle, since reordering ([`Self::permute`])
    /// moves particles between slots. With the ids `0..len` (a run without
    /// inlets) `out[id] = field[i]`. Panics unless `field` has one entry
    /// per particle.
    pub fn in_id_order<T: Copy + Default>(&self, field: &[T]) -> Vec<T> {
        assert_eq!(field.len(), self.len(), "one entry per particle");
        let mut order: Vec<u32> = (0..self.len() as u32).collect();
        order.sort_unstable_by_key(|&i| self.id[i as usize]);
        order.iter().map(|&i| field[i as usize]).collect()
    }

    /// Every field of particle `i`.
    #[inline]
    fn get(&self, i: usize) -> Record {
        Record {
            vectors: [self.x[i], self.v[i], self.v_eval[i], self.a[i]],
            scalars: [
                self.rho[i],
                self.drho[i],
                self.rho_eval[i],
                self.c[i],
                self.inv_rho[i],
                self.pr2[i],
                self.m[i],
            ],
            id: self.id[i],
            zone: self.zone[i],
        }
    }

    /// Writes every field of particle `i`.
    #[inline]
    fn set(&mut self, i: usize, r: Record) {
        [self.x[i], self.v[i], self.v_eval[i], self.a[i]] = r.vectors;
        [
            self.rho[i],
            self.drho[i],
            self.rho_eval[i],
            self.c[i],
            self.inv_rho[i],
            self.pr2[i],
            self.m[i],
        ] = r.scalars;
        self.id[i] = r.id;
        self.zone[i] = r.zone;
    }

    /// Keeps the particles `keep` accepts (given each one's index), in
    /// their order; the others are removed from every array.
    pub fn retain(&mut self, mut keep: impl FnMut(usize) -> bool) {
        let mut k = 0;
        for i in 0..self.len() {
            if keep(i) {
                if k != i {
                    let r = self.get(i);
                    self.set(k, r);
                }
                k += 1;
            }
        }
        self.truncate(k);
    }

    /// Shortens every array to `n` particles.
    fn truncate(&mut self, n: usize) {
        self.x.truncate(n);
        self.v.truncate(n);
        self.v_eval.truncate(n);
        self.a.truncate(n);
        self.rho.truncate(n);
        self.drho.truncate(n);
        self.rho_eval.truncate(n);
        self.c.truncate(n);
        self.inv_rho.truncate(n);
        self.pr2.truncate(n);
        self.m.truncate(n);
        self.id.truncate(n);
        self.zone.truncate(n);
    }

    /// Appends a copy of particle `i` at `x` with velocity `v`, identifier
    /// `id` and zone `zone` (its density, mass and equation-of-state fields
    /// copied, its rates zero); returns its index.
    pub fn spawn_from(&mut self, i: usize, x: DVec2, v: DVec2, id: u32, zone: Zone) -> usize {
        let mut r = self.get(i);
        r.vectors = [x, v, v, DVec2::ZERO];
        r.scalars[1] = 0.0;
        r.id = id;
        r.zone = zone;
        self.x.push(x);
        self.v.push(v);
        self.v_eval.push(v);
        self.a.push(DVec2::ZERO);
        let [rho, drho, rho_eval, c, inv_rho, pr2, m] = r.scalars;
        self.rho.push(rho);
        self.drho.push(drho);
        self.rho_eval.push(rho_eval);
        self.c.push(c);
        self.inv_rho.push(inv_rho);
        self.pr2.push(pr2);
        self.m.push(m);
        self.id.push(id);
        self.zone.push(zone);
        self.len() - 1
    }

    /// Number of particles.
    pub fn len(&self) -> usize {
        self.x.len()
    }

    /// Whether there are none.
    pub fn is_empty(&self) -> bool {
        self.x.is_empty()
    }

    /// Total linear momentum `Σ m_i v_i`.
    pub fn momentum(&self) -> DVec2 {
        self.m.iter().zip(&self.v).map(|(m, v)| *m * *v).sum()
    }

    /// Total kinetic energy `Σ m_i |v_i|² / 2` (summed in index order, so it
    /// is the same on any thread count).
    pub fn kinetic_energy(&self) -> f64 {
        self.m
            .iter()
            .zip(&self.v)
            .map(|(m, v)| 0.5 * m * v.length_squared())
            .sum()
    }

    /// Bytes held by the arrays (capacity).
    pub fn memory_bytes(&self) -> usize {
        use std::mem::size_of;
        (self.x.capacity() + self.v.capacity() + self.v_eval.capacity() + self.a.capacity())
            * size_of::<DVec2>()
            + (self.rho.capacity()
                + self.drho.capacity()
                + self.rho_eval.capacity()
                + self.c.capacity()
                + self.pr2.capacity()
                + self.inv_rho.capacity()
                + self.m.capacity())
                * size_of::<f64>()
            + self.id.capacity() * size_of::<u32>()
            + self.zone.capacity()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn permute_moves_every_field_with_its_particle() {
        let x: Vec<DVec2> = (0..5).map(|k| DVec2::new(k as f64, -(k as f64))).collect();
        let mut p = Particles::at_rest(x, 1.0, 1000.0);
        for i in 0..5 {
            let f = i as f64;
            p.v[i] = DVec2::splat(f + 0.5);
            p.v_eval[i] = DVec2::splat(f + 0.25);
            p.a[i] = DVec2::splat(f + 0.125);
            p.rho[i] = 1000.0 + f;
            p.drho[i] = f;
            p.rho_eval[i] = 2000.0 + f;
            p.c[i] = 10.0 + f;
            p.inv_rho[i] = 1.0 / (1000.0 + f);
            p.pr2[i] = 3.0 * f;
            p.m[i] = 1.0 + f;
        }
        let before = p.clone();
        let order = [3u32, 0, 4, 1, 2];
        p.permute(&mut order.clone());
        for (k, &o) in order.iter().enumerate() {
            let o = o as usize;
            assert_eq!(p.id[k], before.id[o]);
            assert_eq!(p.x[k], before.x[o]);
            assert_eq!(p.v[k], before.v[o]);
            assert_eq!(p.v_eval[k], before.v_eval[o]);
            assert_eq!(p.a[k], before.a[o]);
            assert_eq!(p.rho[k], before.rho[o]);
            assert_eq!(p.drho[k], before.drho[o]);
            assert_eq!(p.rho_eval[k], before.rho_eval[o]);
            assert_eq!(p.c[k], before.c[o]);
            assert_eq!(p.inv_rho[k], before.inv_rho[o]);
            assert_eq!(p.pr2[k], before.pr2[o]);
            assert_eq!(p.m[k], before.m[o]);
        }
        assert_eq!(p.in_id_order(&p.x), before.x);
    }
}

/// The per-particle fields the momentum equation reads.
#[derive(Debug, Clone, Copy)]
pub struct Fields<'a> {
    /// Positions.
    pub x: &'a [DVec2],
    /// Velocities at which the viscous terms are evaluated.
    pub v: &'a [DVec2],
    /// Densities `ρ_i`.
    pub rho: &'a [f64],
    /// `1/ρ_i`.
    pub inv_rho: &'a [f64],
    /// `P_i = p_i / ρ_i²`.
    pub pr2: &'a [f64],
    /// Sound speeds.
    pub c: &'a [f64],
    /// Masses.
    pub m: &'a [f64],
    /// The laminar operator's normalisation tensors `B_i` (`[xx, xy, yy]`,
    /// `crate::laminar_tensors::LaminarTensors`), each of the fields' length
    /// where the term is normalised particle by particle; empty where the
    /// lattice constant normalises it.
    pub lap: [&'a [f64]; 3],
}

impl<'a> Fields<'a> {
    /// The fields of `p` at its evaluation state (densities
    /// [`Particles::rho_eval`] and the pressure fields kept for
    /// them), with `v` as the velocities the viscous terms see.
    pub fn of(p: &'a Particles, v: &'a [DVec2]) -> Self {
        Self {
            x: &p.x,
            v,
            rho: &p.rho_eval,
            inv_rho: &p.inv_rho,
            pr2: &p.pr2,
            c: &p.c,
            m: &p.m,
            lap: [&[], &[], &[]],
        }
    }

    /// These fields with the laminar operator's tensors `lap`
    /// (`crate::laminar_tensors::LaminarTensors::slices`).
    pub fn with_tensors(self, lap: [&'a [f64]; 3]) -> Self {
        Self { lap, ..self }
    }
}
