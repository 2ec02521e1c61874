//! The buffer bands of the open boundaries (`crate::open`): the particles
//! that cross each side change zone, inlets create particles and outlets
//! remove them, and the bands' states are prescribed or extrapolated.
//!
//! The band particles sit in the particle arrays beside the liquid, so
//! every pair pass sees them as neighbours and the liquid beside a side
//! has a full kernel support. After the density pass each band particle
//! takes its state ([`BufferStage::impose`]): an inlet's velocity is the
//! inflow, its pressure the liquid's at the particle's mirror image across
//! the side (Shepard's interpolation over the liquid) or the imposed one;
//! an outlet's pressure is the reference pressure (or, non-reflecting,
//! the outgoing sound wave's) and its velocity the normal component of the
//! liquid's at the mirror image (a zero normal gradient) or of the one it
//! crossed the side with. After the force pass the band particles drop
//! their accelerations ([`BufferStage::settle`]), so that they move at
//! that velocity. Everything here runs in storage order, on one thread:
//! the result does not depend on the thread count or the neighbour
//! strategy.

use crate::open::{Opening, OpeningKind};
use crate::scene::OutletVelocity;
use glam::DVec2;
use sph_core::{Domain, Eos, EquationOfState, Kernel, Particles, Zone};

/// The open boundaries' state.
#[derive(Debug, Clone)]
pub struct BufferStage {
    /// The openings.
    pub openings: Vec<Opening>,
    /// The identifier the next created particle gets.
    pub next_id: u32,
    /// Mass that has crossed each opening's side into the domain (an
    /// inlet's; kg per unit depth), or out of it (an outlet's), net.
    pub crossed: Vec<f64>,
    /// The ids of the band particles the run started with: under a held
    /// outlet velocity they have crossed no side, and take the
    /// extrapolated velocity.
    initial_band: std::ops::Range<u32>,
    /// The kernel support (m).
    support: f64,
    /// Each opening's running mean of its band's outward velocity (a
    /// non-reflecting outlet's; unused elsewhere).
    pub outflow: Vec<MeanOutflow>,
    /// Scratch: the liquid particles near each opening, by cell.
    near: NearCells,
    /// Scratch: each band particle, its opening and its density where
    /// known before the outlets' pressures.
    band: Vec<(u32, u32, f64)>,
}

/// A non-reflecting outlet's running mean of its band's outward velocity.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct MeanOutflow {
    /// The mean (m/s).
    pub mean: f64,
    /// The time of its last update (s); NaN before the first.
    pub at: f64,
}

impl BufferStage {
    /// The stage of `openings` whose bands hold the particles of ids
    /// `initial_band` at the start (the next identifier is its end).
    pub fn new(openings: Vec<Opening>, initial_band: std::ops::Range<u32>, support: f64) -> Self {
        let n = openings.len();
        Self {
            openings,
            next_id: initial_band.end,
            initial_band,
            crossed: vec![0.0; n],
            outflow: vec![
                MeanOutflow {
                    mean: 0.0,
                    at: f64::NAN,
                };
                n
            ],
            support,
            near: NearCells::default(),
            band: Vec::new(),
        }
    }

    /// The opening whose band holds a particle of zone `zone` at `x`: of
    /// the inlets for [`Zone::Inlet`], of the outlets otherwise, the one
    /// whose side is nearest `x`.
    fn opening_of(&self, zone: Zone, x: DVec2) -> Option<usize> {
        let inlet = zone == Zone::Inlet;
        let candidates = (self.openings.iter().enumerate()).filter(|(_, o)| o.is_inlet() == inlet);
        candidates
            .min_by(|a, b| a.1.depth(x).abs().total_cmp(&b.1.depth(x).abs()))
            .map(|(k, _)| k)
    }

    /// After the drift: inlet particles that crossed their side become
    /// liquid, each replaced by a new inlet particle one band behind;
    /// liquid that crossed an outlet's side joins its band, band particles
    /// that came back become liquid, and those past the band's far side
    /// are removed. Returns whether any particle was created or removed
    /// (the neighbour list must then be rebuilt: a step that creates as
    /// many as it removes keeps the count, not the slots).
    pub fn exchange(&mut self, p: &mut Particles, t: f64) -> bool {
        let n0 = p.len();
        let mut remove = false;
        let mut created = false;
        for i in 0..n0 {
            let x = p.x[i];
            match p.zone[i] {
                Zone::Inlet => {
                    let Some(k) = self.opening_of(Zone::Inlet, x) else {
                        continue;
                    };
                    let o = &self.openings[k];
                    if o.depth(x) >= 0.0 {
                        p.zone[i] = Zone::Fluid;
                        self.crossed[k] += p.m[i];
                        let behind = x - o.normal() * o.band;
                        let v = o.inflow(behind, t);
                        p.spawn_from(i, behind, v, self.next_id, Zone::Inlet);
                        created = true;
                        self.next_id = self.next_id.wrapping_add(1);
                    }
                }
                Zone::Fluid => {
                    let past = (self.openings.iter().enumerate())
                        .find(|(_, o)| !o.is_inlet() && o.depth(x) < 0.0);
                    if let Some((k, _)) = past {
                        p.zone[i] = Zone::Outlet;
                        self.crossed[k] += p.m[i];
                    }
                }
                Zone::Outlet => {
                    let Some(k) = self.opening_of(Zone::Outlet, x) else {
                        continue;
                    };
                    let o = &self.openings[k];
                    let d = o.depth(x);
                    if d >= 0.0 {
                        p.zone[i] = Zone::Fluid;
                        self.crossed[k] -= p.m[i];
                    } else if d < -o.band {
                        remove = true;
                    }
                }
            }
        }
        if remove {
            let openings = &self.openings;
            let gone: Vec<bool> = (0..p.len())
                .map(|i| {
                    p.zone[i] == Zone::Outlet
                        && (openings.iter()).any(|o| !o.is_inlet() && o.depth(p.x[i]) < -o.band)
                })
                .collect();
            p.retain(|i| !gone[i]);
        }
        created || remove
    }

    /// After the density pass, for the evaluation at time `t`: each band
    /// particle's density (with its equation-of-state fields) and
    /// evaluation velocity, prescribed or extrapolated from the liquid at
    /// its mirror image across its side. A non-reflecting outlet's pressure
    /// is `p_ref + ρ0 c0 (U − Ū)`: `U` the mean outward velocity its band
    /// takes now, `Ū` the running mean of `U`, relaxed toward it as
    /// `Ū += (1 − e^{−Δt/τ}) (U − Ū)` over the time `Δt` since its last
    /// update.
    pub fn impose<K: Kernel>(
        &mut self,
        kernel: &K,
        p: &mut Particles,
        eos: &Eos,
        domain: &Domain,
        t: f64,
    ) {
        if !p.zone.iter().any(|&z| z != Zone::Fluid) {
            return;
        }
        self.near.gather(&self.openings, p, self.support);
        // Velocities first, with each band's density where it does not
        // depend on the band's mean outflow (NaN where it does).
        let mut band = std::mem::take(&mut self.band);
        band.clear();
        let mut outward = vec![(0.0, 0usize); self.openings.len()];
        for i in 0..p.len() {
            let zone = p.zone[i];
            if zone == Zone::Fluid {
                continue;
            }
            let Some(k) = self.opening_of(zone, p.x[i]) else {
                continue;
            };
            let o = &self.openings[k];
            let mirror = o.mirror(p.x[i]);
            let (rho, v) = match &o.kind {
                OpeningKind::Inlet { pressure, .. } => {
                    let rho = match pressure {
                        Some(pb) => eos.density(*pb),
                        None => self.near.shepard((k, o), kernel, p, domain, mirror).0,
                    };
                    (rho, o.inflow(p.x[i], t))
                }
                OpeningKind::Outlet {
                    pressure,
                    velocity,
                    absorbing,
                } => {
                    let v = match velocity {
                        OutletVelocity::Extrapolated => {
                            self.near.shepard((k, o), kernel, p, domain, mirror).1
                        }
                        OutletVelocity::Held if !self.initial_band.contains(&p.id[i]) => p.v[i],
                        OutletVelocity::Held => {
                            self.near.shepard((k, o), kernel, p, domain, mirror).1
                        }
                    };
                    // Along the normal only: a band particle beside a wall
                    // feels no wall force (its acceleration is dropped), so
                    // a transverse velocity would carry it into the wall.
                    let n = o.normal();
                    let v = n * v.dot(n);
                    let rho = if absorbing.is_some() {
                        outward[k].0 -= v.dot(o.normal());
                        outward[k].1 += 1;
                        f64::NAN
                    } else {
                        eos.density(*pressure)
                    };
                    (rho, v)
                }
            };
            p.v_eval[i] = v;
            band.push((i as u32, k as u32, rho));
        }
        // Each non-reflecting outlet's pressure.
        let (_, c0) = eos.state(eos.rho0());
        let mut pressure = vec![f64::NAN; self.openings.len()];
        for (k, o) in self.openings.iter().enumerate() {
            let OpeningKind::Outlet {
                pressure: p_ref,
                absorbing: Some(tau),
                ..
            } = o.kind
            else {
                continue;
            };
            let (sum, count) = outward[k];
            let u = if count > 0 { sum / count as f64 } else { 0.0 };
            let m = &mut self.outflow[k];
            if !m.at.is_finite() {
                m.mean = u;
            } else if t > m.at {
                m.mean += (1.0 - (-(t - m.at) / tau).exp()) * (u - m.mean);
            }
            m.at = t;
            pressure[k] = p_ref + eos.rho0() * c0 * (u - m.mean);
        }
        for &(i, k, rho) in &band {
            let (i, k) = (i as usize, k as usize);
            let rho = if rho.is_nan() && pressure[k].is_finite() {
                eos.density(pressure[k])
            } else {
                rho
            };
            let rho = if rho.is_finite() && rho > 0.0 {
                rho
            } else {
                eos.rho0()
            };
            let (pp, c) = eos.state(rho);
            p.rho[i] = rho;
            p.rho_eval[i] = rho;
            p.c[i] = c;
            p.inv_rho[i] = 1.0 / rho;
            p.pr2[i] = pp / (rho * rho);
        }
        self.band = band;
    }

    /// The largest sound speed and density deviation over the liquid and
    /// the bands as imposed.
    pub fn maxima(&self, p: &Particles, eos: &Eos) -> (f64, f64) {
        let inv_rho0 = 1.0 / eos.rho0();
        let (mut c, mut dev) = (0.0f64, 0.0f64);
        for i in 0..p.len() {
            c = c.max(p.c[i]);
            dev = dev.max((p.rho_eval[i] * inv_rho0 - 1.0).abs());
        }
        (c, dev)
    }

    /// Whether a particle of zone `zone` at `x` keeps its place under
    /// particle shifting: every band particle, and the liquid within a
    /// kernel support of an open side, whose concentration gradient the
    /// band (moving at its own prescribed velocity, not shifted) would set.
    pub fn unshifted(&self, zone: Zone, x: DVec2) -> bool {
        zone != Zone::Fluid
            || (self.openings.iter()).any(|o| (0.0..self.support).contains(&o.depth(x)))
    }

    /// After the force pass: band particles move at the velocity
    /// [`Self::impose`] gave them, with no acceleration and no density
    /// rate.
    pub fn settle(&self, p: &mut Particles) {
        for i in 0..p.len() {
            if p.zone[i] != Zone::Fluid {
                p.v[i] = p.v_eval[i];
                p.a[i] = DVec2::ZERO;
                p.drho[i] = 0.0;
            }
        }
    }
}

/// The liquid particles within reach of each opening's mirror images,
/// binned in cells of one support along and across the side.
#[derive(Debug, Clone, Default)]
struct NearCells {
    /// For each opening: the cells' first entries (`cols · rows + 1`).
    start: Vec<Vec<u32>>,
    /// For each opening: particle indices by cell.
    items: Vec<Vec<u32>>,
    /// For each opening: cells along the side, cells across, cell size.
    shape: Vec<(usize, usize, f64)>,
}

impl NearCells {
    /// Bins the liquid within a band and a support of each side.
    fn gather(&mut self, openings: &[Opening], p: &Particles, support: f64) {
        let k_all = openings.len();
        self.start.resize(k_all, Vec::new());
        self.items.resize(k_all, Vec::new());
        self.shape.resize(k_all, (0, 0, support));
        for (k, o) in openings.iter().enumerate() {
            let reach = o.band + support;
            let cols = ((o.length() / support).floor() as usize).max(1);
            let rows = ((reach / support).ceil() as usize).max(1);
            let cell = |x: DVec2| -> Option<usize> {
                let d = o.depth(x);
                if !(0.0..reach).contains(&d) {
                    return None;
                }
                let c = ((o.along(x) / o.length() * cols as f64).floor() as isize)
                    .clamp(0, cols as isize - 1) as usize;
                let r = ((d / support).floor() as usize).min(rows - 1);
                Some(r * cols + c)
            };
            let start = &mut self.start[k];
            start.clear();
            start.resize(cols * rows + 1, 0);
            let fluid = (0..p.len()).filter(|&i| p.zone[i] == Zone::Fluid);
            for i in fluid.clone() {
                if let Some(c) = cell(p.x[i]) {
                    start[c + 1] += 1;
                }
            }
            for c in 0..cols * rows {
                start[c + 1] += start[c];
            }
            let items = &mut self.items[k];
            items.clear();
            items.resize(start[cols * rows] as usize, 0);
            let mut fill = start.clone();
            for i in fluid {
                if let Some(c) = cell(p.x[i]) {
                    items[fill[c] as usize] = i as u32;
                    fill[c] += 1;
                }
            }
            self.shape[k] = (cols, rows, o.length() / cols as f64);
        }
    }

    /// Shepard's interpolation of the liquid's density and velocity at
    /// `q` (the mirror image of a band particle across opening `o`, the
    /// `k`-th): `Σ f_j W V_j / Σ W V_j` with `V_j = m_j / ρ_j`; a density
    /// of NaN where no liquid is within reach.
    fn shepard<K: Kernel>(
        &self,
        (k, o): (usize, &Opening),
        kernel: &K,
        p: &Particles,
        domain: &Domain,
        q: DVec2,
    ) -> (f64, DVec2) {
        let (cols, rows, width) = self.shape[k];
        let (start, items) = (&self.start[k], &self.items[k]);
        let support = kernel.support();
        let periodic = domain.periodic[1 - o.axis];
        let c0 = (o.along(q) / width).floor() as isize;
        let (mut sw, mut srho, mut sv) = (0.0, 0.0, DVec2::ZERO);
        // The query's column of cells along the side and one each way
        // (wrapped along a periodic side), every row across.
        let mut seen = [usize::MAX; 3];
        for (slot, dc) in (-1..=1isize).enumerate() {
            let c = c0 + dc;
            let c = if periodic {
                c.rem_euclid(cols as isize) as usize
            } else if (0..cols as isize).contains(&c) {
                c as usize
            } else {
                continue;
            };
            if seen.contains(&c) {
                continue;
            }
            seen[slot] = c;
            for r in 0..rows {
                let cell = r * cols + c;
                for &j in &items[start[cell] as usize..start[cell + 1] as usize] {
                    let j = j as usize;
                    let d = domain.min_image(q - p.x[j]).length();
                    if d < support {
                        let w = kernel.w(d) * p.m[j] / p.rho[j];
                        sw += w;
                        srho += w * p.rho[j];
                        sv += w * p.v[j];
                    }
                }
            }
        }
        if sw > 0.0 {
            (srho / sw, sv / sw)
        } else {
            (f64::NAN, DVec2::ZERO)
        }
    }
}
