//! The liquid's neighbour list with its Verlet skin: when it is rebuilt,
//! how wide the skin is, and the cache order of the particles.

use glam::DVec2;
use serde::{Deserialize, Serialize};
use sph_core::fused::Displacement;
use sph_core::walls::AnyWallModel;
use sph_core::{Domain, NeighborList};
use sph_neighbors::{NeighborError, NeighborSearch};

/// How a run's list is kept: the scene's choices.
#[derive(Debug, Clone, Copy)]
pub(crate) struct ListPolicy {
    /// Kernel support radius `R` (m).
    pub(crate) support: f64,
    /// The scene's skin, a fraction of `R` (the first list's, under the
    /// adaptive skin).
    pub(crate) skin: f64,
    /// Whether the skin adapts to how fast the particles move apart.
    pub(crate) adaptive: bool,
    /// A list build's cost in pair passes (`β` of [`NeighborLists::adapted_skin`]).
    pub(crate) build_cost: f64,
    /// Put the particles in cell order every this many steps (0: never).
    pub(crate) reorder_every: u64,
}

/// What of the list a checkpoint carries: the list is rebuilt on resume
/// from the positions of its last build, so that it holds the same rows.
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
pub(crate) struct ListMemory {
    /// Positions at the last list build.
    pub(crate) x_ref: Vec<DVec2>,
    /// The list's radius (the adaptive skin chooses it per build).
    pub(crate) radius: f64,
    /// Whether the next evaluation rebuilds the list.
    pub(crate) stale: bool,
    /// Step count at the last list build.
    pub(crate) steps_at_build: u64,
    /// Builds so far.
    pub(crate) builds: u64,
}

/// The neighbour list of a run and its Verlet-skin bookkeeping.
pub(crate) struct NeighborLists {
    /// The neighbour search the scene chose.
    search: Box<dyn NeighborSearch>,
    /// How the list is kept.
    policy: ListPolicy,
    /// The liquid's neighbour list.
    pub(crate) list: NeighborList,
    /// Positions at the last list build (for the Verlet skin).
    pub(crate) x_ref: Vec<DVec2>,
    /// Radius the list is built with: support plus skin.
    pub(crate) radius: f64,
    /// Whether the particles may have closed half the skin since the last
    /// build ([`Displacement::bound`]), or the list must be rebuilt for a
    /// reordering.
    pub(crate) stale: bool,
    /// Step count at the last list build.
    pub(crate) steps_at_build: u64,
    /// Builds so far (the first included).
    pub(crate) builds: u64,
    /// How far the particles had moved since the last build at the last
    /// step (the smaller of the two bounds of [`Displacement`], m).
    pub(crate) moved_last: f64,
    /// The largest distance a particle had moved since the last list
    /// build at the last step (m).
    pub(crate) moved_abs: f64,
}

impl NeighborLists {
    /// A list not yet built, by `search`, kept as `policy` says.
    pub(crate) fn new(search: Box<dyn NeighborSearch>, policy: ListPolicy) -> Self {
        Self {
            search,
            policy,
            list: NeighborList::default(),
            x_ref: Vec::new(),
            radius: policy.support * (1.0 + policy.skin),
            stale: true,
            steps_at_build: 0,
            builds: 0,
            moved_last: 0.0,
            moved_abs: 0.0,
        }
    }

    /// The drift of a step moved the particles (and the walls' particles
    /// that are in the list) by `moved` since the last build: the list is
    /// stale once they may have closed half the skin.
    pub(crate) fn drifted(&mut self, moved: Displacement) {
        let skin = self.radius - self.policy.support;
        self.stale = moved.exceeds_half(skin);
        self.moved_last = moved.bound();
        self.moved_abs = moved.max2.sqrt();
    }

    /// Whether the particles are put in cell order at step `steps`:
    /// scheduled by step, not by list build, so that the skin cannot change
    /// results (a rebuild by itself changes nothing).
    pub(crate) fn reorder_due(&self, steps: u64) -> bool {
        let every = self.policy.reorder_every;
        every > 0 && steps > 0 && steps.is_multiple_of(every)
    }

    /// Before a build at step `steps`: the radius of the new list, the
    /// skin adapted to the motion since the last build.
    pub(crate) fn widen_for(&mut self, steps: u64, domain: &Domain) {
        let p = self.policy;
        if p.adaptive && p.skin > 0.0 && steps > self.steps_at_build {
            self.radius = p.support * (1.0 + self.adapted_skin(steps, domain));
        }
    }

    /// The skin for the next list (a fraction of the support `R`), chosen
    /// to make the neighbour work per step least: a skin `s` costs pair
    /// passes in proportion to the pairs within `R (1 + s)`, `(1 + s)²`, and
    /// a build every `k = s R / (2 g)` steps, `g` being how fast the
    /// particles moved apart since the last build. With a build worth `β`
    /// pair passes' work (`β ≈ 4 / passes per step`: a build costs about
    /// two Verlet steps' pair passes), the minimum of `P [(1 + s)² + 2 β g / (s R)]` solves
    /// `s² (1 + s) = β g / R`. Only how often the list is built and how
    /// many zero terms it holds depend on this; explicit results do not
    /// (tested). Between 0.01 and 0.5 (or what the shortest periodic
    /// length allows), never above the scene's skin when nothing moves.
    pub(crate) fn adapted_skin(&self, steps: u64, domain: &Domain) -> f64 {
        let support = self.policy.support;
        let initial = self.policy.skin;
        let steps = (steps - self.steps_at_build) as f64;
        let target = self.policy.build_cost * self.moved_last / steps / support;
        let lengths = domain.lengths();
        let mut hi: f64 = 0.5;
        for axis in 0..2 {
            if domain.periodic[axis] {
                // A margin below half the period, which the search refuses
                // to reach (rounding of `support (1 + s)`).
                hi = hi.min(0.499 * lengths[axis] / support - 1.0);
            }
        }
        let lo = initial.min(0.01);
        let hi = hi.max(initial);
        if !(target.is_finite() && target > 0.0) {
            return lo;
        }
        // s² (1 + s) is increasing: bisection, deterministic.
        let (mut a, mut b) = (lo, hi);
        for _ in 0..50 {
            let m = 0.5 * (a + b);
            if m * m * (1.0 + m) < target {
                a = m;
            } else {
                b = m;
            }
        }
        0.5 * (a + b)
    }

    /// Builds the list of positions `x` (the wall model's own particles
    /// joining the build where it has them) and takes `x` as the positions
    /// the skin is measured from.
    pub(crate) fn build(
        &mut self,
        model: &mut AnyWallModel,
        x: &[DVec2],
        domain: &Domain,
    ) -> Result<(), NeighborError> {
        model.build_list(self.search.as_mut(), x, self.radius, domain, &mut self.list)?;
        self.x_ref.clear();
        self.x_ref.extend_from_slice(x);
        self.stale = false;
        self.moved_abs = 0.0;
        Ok(())
    }

    /// Counts a build made at step `steps`.
    pub(crate) fn count_build(&mut self, steps: u64) {
        self.builds += 1;
        self.steps_at_build = steps;
    }

    /// After a resume's rebuild: the largest displacement of the current
    /// positions `x` from those of the last build.
    pub(crate) fn measure_from_reference(&mut self, x: &[DVec2], domain: &Domain) {
        self.moved_abs = (x.iter().zip(&self.x_ref))
            .map(|(x, r)| domain.min_image(*x - *r).length())
            .fold(0.0, f64::max);
    }

    /// What a checkpoint carries.
    pub(crate) fn memory(&self) -> ListMemory {
        ListMemory {
            x_ref: self.x_ref.clone(),
            radius: self.radius,
            stale: self.stale,
            steps_at_build: self.steps_at_build,
            builds: self.builds,
        }
    }

    /// Takes back what a checkpoint carried (the list itself is rebuilt
    /// after).
    pub(crate) fn restore(&mut self, m: ListMemory) {
        self.x_ref = m.x_ref;
        self.radius = m.radius;
        self.stale = m.stale;
        self.steps_at_build = m.steps_at_build;
        self.builds = m.builds;
    }

    /// Bytes held by the list and the reference positions.
    pub(crate) fn memory_bytes(&self) -> usize {
        self.list.memory_bytes() + self.x_ref.capacity() * std::mem::size_of::<DVec2>()
    }
}

/// The particles in grid-cell order: cells of side `cell` (doubled while
/// there would be more than four cells per particle; the last cell
/// of a row or column takes the remainder), row after row from
/// `domain.min`, particles within a cell in their current order (a counting
/// sort: linear, and the same for every neighbour strategy). Particles
/// slightly outside an open side count in the nearest cell.
pub(crate) fn cell_order(x: &[DVec2], domain: &Domain, cell: f64) -> Vec<u32> {
    let len = domain.lengths();
    // Coarser cells where the domain is mostly empty, so that the cell
    // table stays within a few entries per particle.
    let mut cell = cell;
    let cells = |l: f64, cell: f64| ((l / cell).floor() as usize).max(1);
    while cells(len.x, cell) * cells(len.y, cell) > 4 * x.len() + 1024 {
        cell *= 2.0;
    }
    let (nx, ny) = (cells(len.x, cell), cells(len.y, cell));
    let index = |p: DVec2| {
        let c = |d: f64, n: usize| ((d / cell).floor().max(0.0) as usize).min(n - 1);
        c(p.y - domain.min.y, ny) * nx + c(p.x - domain.min.x, nx)
    };
    let mut start = vec![0u32; nx * ny + 1];
    for p in x {
        start[index(*p) + 1] += 1;
    }
    for k in 1..start.len() {
        start[k] += start[k - 1];
    }
    let mut order = vec![0u32; x.len()];
    for (i, p) in x.iter().enumerate() {
        let k = index(*p);
        order[start[k] as usize] = i as u32;
        start[k] += 1;
    }
    order
}

#[cfg(test)]
mod tests {
    use crate::scene::Scene;

    fn tube(overrides: &[&str]) -> crate::Simulation {
        let text = crate::cases::get("tube").expect("built-in case");
        let o: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
        crate::Simulation::new(&Scene::load(text, "tube", &o).expect("valid scene"))
            .expect("builds")
    }

    #[test]
    fn the_adaptive_skin_solves_its_cost_model_within_its_bounds() {
        let mut sim = tube(&["resolution.particles=300"]);
        let r = sim.derived.support;
        let lists = &mut sim.lists;
        lists.steps_at_build = 0;
        // Nothing moved: the smallest skin.
        lists.moved_last = 0.0;
        assert_eq!(lists.adapted_skin(10, &sim.domain), 0.01);
        // s² (1 + s) = β g / R, β = 2 for Verlet: pick g for s = 0.1.
        let want: f64 = 0.1;
        lists.moved_last = want * want * (1.0 + want) / 2.0 * r * 10.0;
        assert!((lists.adapted_skin(10, &sim.domain) - want).abs() < 1e-12);
        // Very fast: capped at 0.5 of the support.
        lists.moved_last = 100.0 * r;
        assert!((lists.adapted_skin(10, &sim.domain) - 0.5).abs() < 1e-12);
    }

    #[test]
    fn the_adaptive_skin_stays_short_of_half_a_short_period() {
        // Six lattice columns along the periodic axis: the list radius may
        // grow to just under half the period (the search refuses more).
        let mut sim = tube(&[
            "domain.max=(0.006, 0.01)",
            "fluid.0.max=(0.006, 0.01)",
            "resolution.spacing=0.001",
        ]);
        let r = sim.derived.support;
        sim.lists.steps_at_build = 0;
        sim.lists.moved_last = 100.0 * r;
        let s = sim.lists.adapted_skin(10, &sim.domain);
        assert!(s < 0.5, "capped by the period, not at 0.5: {s}");
        assert!(r * (1.0 + s) < 0.5 * 0.006);
        sim.lists.radius = r * (1.0 + s);
        sim.rebuild().expect("the search accepts the widest skin");
    }
}
