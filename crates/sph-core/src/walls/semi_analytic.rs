//! Model 4: walls computed from their analytic surfaces, with no wall
//! particle and no ghost: the semi-analytic wall condition in the family
//! of Kulasegaram et al. (2004) and Ferrand et al. (2013), with every
//! kernel integral over the wall's solid taken from the geometry itself.
//!
//! A particle `i` beside a wall is missing the share `γ_s,i = ∫_S W` of its
//! kernel support that lies in the wall's solid `S`; the liquid fills
//! `γ_i = 1 − Σ_w γ_s,w`. [`crate::walls::solid_fraction`] gives `γ_s` and
//! `∇γ_s` in closed form for half-planes and polygons and from an exact
//! table for discs, recomputed from the walls' pose at every evaluation
//! (no `γ` equation is integrated in time). A box (the liquid inside) is
//! taken as the four half-planes behind its sides, whose union is its
//! solid: each side is a plane below, and its loads are the box's.
//!
//! A plane's solid is also given as the rows of stand-ins the liquid's
//! lattice would put behind it, spread along the plane ([`RowTable`]:
//! `γ̃_s`, which the fluid's kernel sum completes to the full lattice's at
//! every row, where the exact `γ_s` leaves the first row 2.4% dense). A
//! particle whose walls are all planes takes its summation density, its
//! continuity's completion and its uniform pressure from the rows, as
//! beside wall particles: `Σ_j m_j W_ij / γ̃_i`, `(ρ_i/d) Σ_w Q̃_w
//! n_w·(v_i − v_w)` (the rows' second moment [`RowTable::moment`] under
//! the no-slip continuation below) and `−(2 p_i/ρ_i) Σ_w ∇γ̃_s,w`; where
//! two planes cross, half of each one's rows inside the other's solid is
//! taken out. Beside other walls:
//!
//! - **Density.** Summation: `ρ_i = Σ_j m_j W_ij / γ_i`. Continuity: the
//!   fluid's sum completed as stand-ins behind the wall would complete it
//!   under the no-slip continuation of the velocity, `v(ζ) = v_w − (ζ/d)
//!   (v_i − v_w)` at depth `ζ`: `dρ_i/dt = Σ_j m_j v_ij·∇W_ij − (1/d)
//!   (n·D n) n·(v_i − v_w)`, `D = ρ_i K I + Σ_j m_j F_ij r_ji ⊗ r_ji` the
//!   fluid's second-moment deficit (its tangential part too where a free
//!   surface also cuts the support). A particle approaching the wall
//!   compresses, as beside wall particles. (The exact `ρ_i (v_i −
//!   v_w)·∇γ_s,i / γ_i` in its place differs from the lattice sum by 5% at
//!   the first row, so that an approaching particle grew lighter and was
//!   drawn further in; with `D`'s tangential part everywhere, the flow
//!   along the wall pumps the first row's density through the sliding
//!   rows' disorder.)
//! - **Pressure.** The fluid's own sums beside a wall differ from the
//!   exact integrals over the liquid's side by several per cent on a
//!   coarse lattice, so the wall completes them rather than adding the
//!   exact solid integral: for a uniform pressure it returns what (13)
//!   lacks, `p_i Σ_j m_j (1/ρ_i² + 1/ρ_j²) ∇_i W_ij`, and for the
//!   linear continuation `p(y) = p_i + ρ_i G·(y − x_i)`
//!   `−G·(K I + Σ_j V_j F_ij r_ji ⊗ r_ji)`, the first-moment deficit
//!   against the bulk lattice's `K I` (only the normal parts beside walls
//!   of one direction, with the solid's own `K γ_s` along the wall). `G`
//!   is `g − a_w` along the normal (the hydrostatic balance) and the
//!   liquid's measured `∇p/ρ` along a wall of one direction (a channel
//!   driven along its axis has a uniform pressure along its walls), `g −
//!   a_w` at a corner. Each wall takes the share of its `|∇γ_s|`.
//! - **Viscosity.** The laminar pair term (Morris et al. 1997) completed
//!   the same way: the velocity continues through each face as the
//!   parabola through the wall's velocity and the particle's, with the
//!   curvature the momentum balance fixes on a no-slip wall, `κ = −(g −
//!   a_w − ∇p/ρ)_t / ν`, and the fluid's missing first and second moments
//!   along the face's normal turn it into the wall's share of the
//!   operator ([`WallShare`]). The continuation is exact for the Couette
//!   and Poiseuille profiles on any arrangement. Under the artificial
//!   viscosity the same term carries its effective `ν`.
//!
//! [`HalfPlaneTable`] gives a plane's `γ_s` and the face weights.
//!
//! The paper's penalty contact stays as a backstop at a quarter of a
//! spacing from the surface, inside the band where the liquid rests.

use super::solid_fraction::{DiscTable, SolidIntegrals, hermite, integrate};
use super::{WallModel, WallSetup, WallTerm};
use crate::forces::Fields;
use crate::viscosity::PairViscosity;
use crate::{Kernel, par};
use glam::DVec2;
use sph_boundary::{BoundarySurface, Shape, Surface};
use sph_neighbors::{Domain, NeighborList};

/// The share of the liquid below which `γ_i` is held (a particle pushed
/// past a corner): the renormalised sums stay finite while the contact
/// pushes it back.
pub const GAMMA_FLOOR: f64 = 0.1;

/// The kernel's integrals over the solid half-plane behind a straight
/// face at distance `d` from the particle, tabulated once per kernel on
/// `0 ≤ d ≤ R` and read by cubic Hermite interpolation (the derivatives
/// are known exactly: each column is the integral of the one before).
///
/// With `F(r) = W'(r)/r`, `L_F(z) = ∫ F(√(z² + t²)) dt` and `L_W(z)` the
/// same of `W`, the columns are `G = ∫_d^R L_W` (the half-plane's `γ_s`),
/// `A = ∫_d^R L_F`, `B = ∫_d^R (z − d) L_F`, `C = ∫_d^R (z − d)² L_F`:
/// the model reads `G` and its slope, and `A(0)` for the bulk operator's
/// diagonal; `A, B, C` are the solid's exact shear integrals, kept for
/// measuring the lattice's mismatch against them.
#[derive(Debug, Clone)]
pub struct HalfPlaneTable {
    support: f64,
    step: f64,
    /// Per node: `(G, L_W, A, L_F, B, C)`.
    nodes: Vec<[f64; 6]>,
}

/// What [`HalfPlaneTable::at`] reads at one distance.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct HalfPlaneMoments {
    /// `γ_s` of the half-plane.
    pub gamma: f64,
    /// `|∇γ_s| = L_W(d)`.
    pub slope: f64,
    /// `∫_S F`.
    pub a: f64,
    /// `∫_S F s` (`s` the depth behind the face).
    pub b: f64,
    /// `∫_S F s²`.
    pub c: f64,
}

impl HalfPlaneTable {
    /// The table of kernel `k` with `nodes` intervals (a multiple of 6
    /// puts a node on every break of the kernels here).
    pub fn new<K: Kernel>(k: &K, nodes: usize) -> Self {
        let support = k.support();
        let breaks: Vec<f64> = k.radial_polynomial().breaks;
        let step = support / nodes as f64;
        let line = |z: f64| line_integrals(k, &breaks, z);
        // Cumulative moments from the support inward: ∫_d^R z^k L dz.
        let mut nodes_out = vec![[0.0; 6]; nodes + 1];
        let (mut g0, mut f0, mut f1, mut f2) = (0.0, 0.0, 0.0, 0.0);
        for n in (0..=nodes).rev() {
            let d = n as f64 * step;
            if n < nodes {
                let hi = d + step;
                g0 += integrate(d, hi, 1, |z| line(z).0);
                f0 += integrate(d, hi, 1, |z| line(z).1);
                f1 += integrate(d, hi, 1, |z| z * line(z).1);
                f2 += integrate(d, hi, 1, |z| z * z * line(z).1);
            }
            let (lw, lf) = line(d);
            let a = f0;
            let b = f1 - d * f0;
            let c = f2 - 2.0 * d * f1 + d * d * f0;
            nodes_out[n] = [g0, lw, a, lf, b, c];
        }
        Self {
            support,
            step,
            nodes: nodes_out,
        }
    }

    /// The moments at distance `d` (taken as `0` for a particle past the
    /// face; all zero from the support on).
    pub fn at(&self, d: f64) -> HalfPlaneMoments {
        let d = d.max(0.0);
        if d >= self.support {
            return HalfPlaneMoments::default();
        }
        let n = self.nodes.len() - 1;
        let k = ((d / self.step) as usize).min(n - 1);
        let h = self.step;
        let t = (d - k as f64 * h) / h;
        let (t2, t3) = (t * t, t * t * t);
        let (h00, h10, h01, h11) = (
            2.0 * t3 - 3.0 * t2 + 1.0,
            t3 - 2.0 * t2 + t,
            -2.0 * t3 + 3.0 * t2,
            t3 - t2,
        );
        let (p, q) = (&self.nodes[k], &self.nodes[k + 1]);
        // Value and derivative of each column: G' = −L_W, A' = −L_F,
        // B' = −A, C' = −2B.
        let herm =
            |v0: f64, s0: f64, v1: f64, s1: f64| h00 * v0 + h10 * h * s0 + h01 * v1 + h11 * h * s1;
        let slope_of_g = {
            let (d00, d10, d01, d11) = (
                (6.0 * t2 - 6.0 * t) / h,
                3.0 * t2 - 4.0 * t + 1.0,
                (-6.0 * t2 + 6.0 * t) / h,
                3.0 * t2 - 2.0 * t,
            );
            d00 * p[0] - d10 * p[1] + d01 * q[0] - d11 * q[1]
        };
        HalfPlaneMoments {
            gamma: herm(p[0], -p[1], q[0], -q[1]),
            slope: -slope_of_g,
            a: herm(p[2], -p[3], q[2], -q[3]),
            b: herm(p[4], -p[2], q[4], -q[2]),
            c: herm(p[5], -2.0 * p[4], q[5], -2.0 * q[4]),
        }
    }

    /// `∫ F` over the whole plane, `−2π W(0)`: the laminar operator's
    /// diagonal in the bulk, per `2ν`.
    pub fn full_plane(&self) -> f64 {
        2.0 * self.nodes[0][2]
    }
}

/// The kernel's line integrals across a straight line at distance `z`
/// from the particle, `L_W(z) = ∫ W(√(z² + t²)) dt` and `L_F(z) = ∫
/// F(√(z² + t²)) dt` (`F = W'/r`), split where `r` crosses a break of the
/// kernel's pieces.
fn line_integrals<K: Kernel>(k: &K, breaks: &[f64], z: f64) -> (f64, f64) {
    let z = z.abs();
    let mut cuts = vec![0.0];
    for &b in &breaks[1..] {
        if b > z {
            cuts.push((b * b - z * z).sqrt());
        }
    }
    let (mut lw, mut lf) = (0.0, 0.0);
    for p in cuts.windows(2) {
        lw += integrate(p[0], p[1], 2, |t| k.w((z * z + t * t).sqrt()));
        lf += integrate(p[0], p[1], 2, |t| {
            let r = (z * z + t * t).sqrt();
            if r > 0.0 {
                k.dw_dr(r) / r
            } else {
                let e = 1e-6 * k.h();
                k.dw_dr(e) / e
            }
        });
    }
    (2.0 * lw, 2.0 * lf)
}

/// The solid behind a straight face as the liquid's lattice sees it:
/// rows of stand-ins at depths `(k + ½) Δ` behind the face (`Δ` the
/// lattice spacing), each row's stand-ins `Δ` apart and in register with
/// the particle's own column, so that they follow the particle along the
/// face. A row at distance `z` adds `Δ S_W(z)` to the share, with
/// `S_W(z) = Δ Σ_i W(√((iΔ)² + z²))`: a particle `d` from the face is
/// missing `γ̃_s(d) = Δ Σ_k S_W(z_k)`, `z_k = d + (k + ½) Δ`, with slope
/// `Δ Σ_k z_k S_F(z_k)` (`S_F` the same sum of `F = W'/r`), and the
/// second moments `Q̃(d) = Δ Σ_k z_k² S_F(z_k)` of the rows along the
/// normal and `T̃(d) = Δ Σ_k S_{Ft²}(z_k)` along the face (`Σ V F z²` and
/// `Σ V F t²` over the stand-ins, both negative; `S_{Ft²}` the row's sum
/// of `F (iΔ)²`), which the continuity's and the shear's completions take.
///
/// On a lattice filled half a spacing from the face, the fluid's kernel
/// sum and these rows add up to the full lattice's at every row, and so do
/// their gradients, where the exact `γ_s` leaves the first row's sum 2.4%
/// above it (cubic spline, `h = 1.3 Δ`): a particle that approaches the
/// face meets rows that grow as fast as its own row's neighbours recede,
/// as beside wall particles, and a uniform pressure, however large, pushes
/// a row at rest neither in nor out. Tabulated once on `−Δ/2 ≤ d ≤ R`.
#[derive(Debug, Clone)]
pub struct RowTable {
    spacing: f64,
    low: f64,
    support: f64,
    step: f64,
    /// Per node: `(γ̃_s, dγ̃_s/dd, Q̃, T̃)`.
    nodes: Vec<[f64; 4]>,
}

impl RowTable {
    /// The table of kernel `k` for rows `spacing` apart, with `nodes`
    /// intervals.
    pub fn new<K: Kernel>(k: &K, spacing: f64, nodes: usize) -> Self {
        let support = k.support();
        let low = -0.5 * spacing;
        let step = (support - low) / nodes as f64;
        let reach = (support / spacing).ceil() as i64;
        // A row's stand-ins in register with the particle's own column,
        // `spacing` apart along it.
        let row_sums = |z: f64| -> (f64, f64, f64) {
            let (mut lw, mut lf, mut lt) = (0.0, 0.0, 0.0);
            for i in -reach..=reach {
                let t = i as f64 * spacing;
                let r = (t * t + z * z).sqrt();
                if r >= support {
                    continue;
                }
                lw += k.w(r);
                let f = if r > 0.0 {
                    k.dw_dr(r) / r
                } else {
                    let e = 1e-6 * k.h();
                    k.dw_dr(e) / e
                };
                lf += f;
                lt += f * t * t;
            }
            (spacing * lw, spacing * lf, spacing * lt)
        };
        let nodes = (0..=nodes)
            .map(|n| {
                let d = low + n as f64 * step;
                let (mut g, mut s, mut q, mut tt) = (0.0, 0.0, 0.0, 0.0);
                let mut row = 0;
                loop {
                    let z = d + (row as f64 + 0.5) * spacing;
                    if z >= support {
                        break;
                    }
                    let (lw, lf, lt) = row_sums(z);
                    g += spacing * lw;
                    s += spacing * z * lf;
                    q += spacing * z * z * lf;
                    tt += spacing * lt;
                    row += 1;
                }
                [g, s, q, tt]
            })
            .collect();
        Self {
            spacing,
            low,
            support,
            step,
            nodes,
        }
    }

    /// The two nodes about distance `d` and the place `t ∈ [0, 1]`
    /// between them (held at the first node half a spacing behind the
    /// face); `None` from the support on.
    fn around(&self, d: f64) -> Option<(&[f64; 4], &[f64; 4], f64)> {
        if d >= self.support {
            return None;
        }
        let u = ((d - self.low) / self.step).max(0.0);
        let n = self.nodes.len() - 1;
        let k = (u as usize).min(n - 1);
        let t = (u - k as f64).min(1.0);
        Some((&self.nodes[k], &self.nodes[k + 1], t))
    }

    /// `(γ̃_s, dγ̃_s/dd)` at distance `d` in front of the face (held at
    /// its value half a spacing behind it; zero from the support on).
    pub fn at(&self, d: f64) -> (f64, f64) {
        self.around(d).map_or((0.0, 0.0), |(p, q, t)| {
            hermite(p[0], p[1], q[0], q[1], t, self.step)
        })
    }

    /// `(Q̃, T̃)`, the rows' second moments along the normal and along the
    /// face, at distance `d` in front of the face (held as [`Self::at`]
    /// holds the share), interpolated linearly between the nodes.
    pub fn moments(&self, d: f64) -> (f64, f64) {
        self.around(d).map_or((0.0, 0.0), |(p, q, t)| {
            ((1.0 - t) * p[2] + t * q[2], (1.0 - t) * p[3] + t * q[3])
        })
    }
}

/// A wall's solid in the shape's own frame.
#[derive(Debug, Clone)]
enum Solid {
    /// Behind the line through `point`; `normal` points out of the solid.
    HalfPlane { point: DVec2, normal: DVec2 },
    /// The disc of table `table` about `centre`, or its outside.
    Disc {
        centre: DVec2,
        table: usize,
        outside: bool,
    },
    /// The polygon (counter-clockwise), or its outside.
    Polygon { vertices: Vec<DVec2>, outside: bool },
}

/// One wall as the model integrates it.
#[derive(Debug, Clone)]
struct Wall {
    solid: Solid,
    /// Its smooth pieces (each integrated as its tangent half-plane by the
    /// viscous and hydrostatic terms).
    faces: Vec<Shape>,
    /// The point (in the shape's frame) a particle's position is taken to
    /// the minimum image of, across periodic edges; `None` for a plane.
    anchor: Option<DVec2>,
    /// The solid as rows of stand-ins (a plane's).
    rows: Option<RowTable>,
    /// The scene's wall this one is part of: a box is integrated as its
    /// four sides' half-planes, whose union is the box's outside.
    source: usize,
    /// Whether the wall is one side of a box, whose distance and nearest
    /// point are the side's line's rather than the box's.
    side: bool,
}

/// Wall `w`'s share of the sums of a particle beside it.
///
/// The wall's shear is a completion of the laminar operator's moments
/// (module docs): with the fluid's first and second moments `S1 = Σ_j
/// c_ij r_ji`, `S2 = Σ_j c_ij r_ji ⊗ r_ji` (`c_ij` the Morris weights),
/// each face `f` at distance `d_f` and normal `n_f` owes the deficits
/// `D1_f = −w_f S1·n_f` and `D2_f = w_f (−K − n_f·S2·n_f)` of a full
/// lattice (beside a corner of planes, `S1` and `S2` less the moments of
/// the other planes' rows, so that each face owes its own solid's deficit
/// and not its neighbour's), and the quadratic continuation of the velocity through it
/// turns them into `−(2ν/K)(D1_f/d_f)(v_i − v_w,f) + (1/K)(g − a_w,f)_t
/// (d_f D1_f + D2_f)`. The face sums below are the coefficients of that
/// expression in `S1` and `S2`.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct WallShare {
    /// `γ_s`, the share of the support in the wall's solid.
    pub solid: f64,
    /// `∇γ_s` (pointing into the solid).
    pub grad: DVec2,
    /// The wall's velocity at the point nearest the particle.
    pub velocity: DVec2,
    /// `g − a_w` at the point nearest the particle: what the pressure's
    /// hydrostatic continuation through the wall balances.
    pub forcing: DVec2,
    /// `Σ_f (w_f/d_f) n_f`.
    pub lever: DVec2,
    /// `Σ_f (w_f/d_f) n_f,x v_w,f` and the same with `n_f,y`.
    pub moving: [DVec2; 2],
    /// `Σ_f w_f d_f n_f,x t_f` and with `n_f,y` (`t_f = (g − a_w,f)_t`).
    pub bend1: [DVec2; 2],
    /// `Σ_f w_f t_f`.
    pub bend0: DVec2,
    /// `Σ_f w_f t_f` times `n_x²`, `2 n_x n_y`, `n_y²`.
    pub bend2: [DVec2; 3],
    /// Whether faces of two directions are within reach (a corner).
    pub corner: bool,
    /// `γ̃_s`, the share the solid's rows of stand-ins fill ([`RowTable`]).
    pub rows: f64,
    /// `∇γ̃_s` (pointing into the solid).
    pub rows_grad: DVec2,
    /// The rows' second moment `Σ V F r ⊗ r` (`xx, xy, yy`; `r` from the
    /// particle to a stand-in).
    pub rows_moment: [f64; 3],
    /// The plane's unit normal into the liquid (zero for other walls).
    pub normal: DVec2,
    /// Whether the wall's solid is given as rows (a plane).
    pub rows_ok: bool,
    /// The distance from the particle to the wall.
    pub distance: f64,
}

/// Model 4's state: the kernel's integrals, the walls' solids, and each
/// evaluation's shares of the particles within a support of a wall.
#[derive(Debug, Clone)]
pub struct SemiAnalyticModel {
    integrals: SolidIntegrals,
    /// The kernel's pieces, for the rows' integrals.
    radial: crate::radial::RadialPolynomial,
    plane: HalfPlaneTable,
    discs: Vec<DiscTable>,
    walls: Vec<Wall>,
    /// Pairs of walls whose solids are half-planes that cross: their
    /// overlap (a wedge) is counted once.
    crossings: Vec<(usize, usize)>,
    /// `ν` of the wall's shear (`None`: no shear).
    nu: Option<f64>,
    support: f64,
    /// The smallest distance the viscous continuation divides by.
    lever_floor: f64,
    /// Per particle: its row in `shares`, or `u32::MAX` far from walls.
    slot: Vec<u32>,
    /// Particles within a support of some wall.
    near: Vec<u32>,
    /// `near.len() × walls.len()` shares.
    shares: Vec<WallShare>,
    /// `γ_i` of each near particle.
    gamma: Vec<f64>,
    /// `γ̃_i = 1 − Σ_w γ̃_s,w` of each near particle whose walls are all
    /// given as rows, `γ_i` otherwise: what the summation divides by.
    filled: Vec<f64>,
    /// The laminar operator's lattice sum `K`.
    lattice_sum: f64,
    /// The walls where they were at the last preparation.
    surfaces: Vec<BoundarySurface>,
    /// Each near particle's fluid moments `(S1x, S1y, S2xx, S2xy, S2yy)`.
    moments: Vec<[f64; 5]>,
    /// Each near particle's pressure completion: the share of `Q` and of
    /// `K I + Σ_j V_j F_ij r_ji ⊗ r_ji` (`xx, xy, yy`) the walls owe.
    pressure: Vec<Completion>,
    gain: f64,
}

/// Nodes of the half-plane table and of each disc's.
const TABLE_NODES: usize = 384;

impl SemiAnalyticModel {
    /// The model of the walls `s.walls`; `nu` the kinematic viscosity of
    /// the wall's shear (`None` for an inviscid liquid). A polyline (an
    /// open wall with no solid behind it) is not served: the scene check
    /// refuses it first.
    pub fn build(s: &WallSetup<'_>, nu: Option<f64>) -> Self {
        crate::with_kernel!(s.kernel, s.h, |k| Self::of_kernel(&k, s, nu))
    }

    fn of_kernel<K: Kernel>(k: &K, s: &WallSetup<'_>, nu: Option<f64>) -> Self {
        let integrals = SolidIntegrals::new(k);
        let plane = HalfPlaneTable::new(k, TABLE_NODES);
        let mut discs = Vec::new();
        let rows_of = |n: DVec2| {
            let spacing =
                1.0 / ((n.x / s.lattice.1.x).powi(2) + (n.y / s.lattice.1.y).powi(2)).sqrt();
            RowTable::new(k, spacing, TABLE_NODES)
        };
        let mut walls = Vec::new();
        for (source, w) in s.walls.iter().enumerate() {
            if let Shape::Box(b) = &w.shape {
                // The liquid inside a box: its solid is the union of the
                // four half-planes behind its sides, each integrated as a
                // plane (rows included), the corners' wedges counted once.
                for face in w.shape.faces() {
                    let Shape::HalfPlane(p) = &face else {
                        unreachable!("a box's faces are half-planes")
                    };
                    walls.push(Wall {
                        solid: Solid::HalfPlane {
                            point: p.point,
                            normal: p.normal,
                        },
                        rows: Some(rows_of(p.normal)),
                        faces: vec![face.clone()],
                        anchor: Some(0.5 * (b.min + b.max)),
                        source,
                        side: true,
                    });
                }
                continue;
            }
            walls.push({
                let (solid, anchor) = match &w.shape {
                    Shape::HalfPlane(p) => (
                        Solid::HalfPlane {
                            point: p.point,
                            normal: p.normal,
                        },
                        None,
                    ),
                    Shape::Circle(c) => {
                        discs.push(DiscTable::new(&integrals, c.radius, TABLE_NODES));
                        (
                            Solid::Disc {
                                centre: c.center,
                                table: discs.len() - 1,
                                outside: c.fluid_inside,
                            },
                            Some(c.center),
                        )
                    }
                    Shape::Box(_) => unreachable!("boxes are taken as their sides"),
                    Shape::Polygon(p) => {
                        let v = p.vertices().to_vec();
                        let c = v.iter().copied().sum::<DVec2>() / v.len() as f64;
                        (
                            Solid::Polygon {
                                vertices: v,
                                outside: p.fluid_inside,
                            },
                            Some(c),
                        )
                    }
                    // No solid: contributes nothing (refused by the scene
                    // check before a run is built).
                    Shape::Polyline(_) => (
                        Solid::Polygon {
                            vertices: Vec::new(),
                            outside: false,
                        },
                        None,
                    ),
                };
                let faces = match &w.shape {
                    Shape::Polyline(_) => Vec::new(),
                    shape => shape.faces(),
                };
                let rows = match &w.shape {
                    Shape::HalfPlane(p) => Some(rows_of(p.normal)),
                    _ => None,
                };
                Wall {
                    solid,
                    faces,
                    anchor,
                    rows,
                    source,
                    side: false,
                }
            });
        }
        let spacing = s.lattice.1.x.min(s.lattice.1.y);
        let planes: Vec<(usize, DVec2)> = (walls.iter().enumerate())
            .filter_map(|(k, w)| match &w.solid {
                Solid::HalfPlane { normal, .. } => Some((k, *normal)),
                _ => None,
            })
            .collect();
        let mut crossings = Vec::new();
        for (a, &(ka, na)) in planes.iter().enumerate() {
            for &(kb, nb) in &planes[a + 1..] {
                if na.perp_dot(nb).abs() >= 1e-12 {
                    crossings.push((ka, kb));
                }
            }
        }
        Self {
            crossings,
            radial: k.radial_polynomial(),
            integrals,
            plane,
            discs,
            walls,
            nu,
            support: s.support,
            lever_floor: 0.5 * spacing,
            slot: Vec::new(),
            near: Vec::new(),
            shares: Vec::new(),
            gamma: Vec::new(),
            filled: Vec::new(),
            lattice_sum: s.laminar_sum,
            surfaces: Vec::new(),
            moments: Vec::new(),
            pressure: Vec::new(),
            gain: 0.0,
        }
    }

    /// `(γ_s, ∇γ_s)` of wall `w` at `q`, in the shape's own frame.
    fn solid_at(&self, w: &Wall, q: DVec2) -> (f64, DVec2) {
        match &w.solid {
            Solid::HalfPlane { point, normal } => {
                // The half-plane's closed form, tabulated (within 1e-10 of
                // it in γ, 1e-6 in the slope): the γ of a particle past
                // the surface is one less that of its mirror point.
                let d = (q - *point).dot(*normal);
                let m = self.plane.at(d.abs());
                let gamma = if d >= 0.0 { m.gamma } else { 1.0 - m.gamma };
                (gamma, -*normal * m.slope)
            }
            Solid::Disc {
                centre,
                table,
                outside,
            } => {
                let (g, d) = self.discs[*table].at(q, *centre);
                if *outside { (1.0 - g, -d) } else { (g, d) }
            }
            Solid::Polygon { vertices, outside } => {
                if vertices.is_empty() {
                    return (0.0, DVec2::ZERO);
                }
                let (g, d) = self.integrals.polygon(q, vertices);
                if *outside { (1.0 - g, -d) } else { (g, d) }
            }
        }
    }

    /// Wall `k`'s share of a particle at `x`, `g` the body force; `None`
    /// when the particle is a support or more from it.
    fn share(
        &self,
        k: usize,
        surface: &BoundarySurface,
        x: DVec2,
        domain: &Domain,
        g: DVec2,
    ) -> Option<WallShare> {
        let wall = &self.walls[k];
        let x = self.image_of(wall, surface, x, domain);
        let (q, turn) = local(surface, x);
        let (foot, distance) = match (&wall.solid, wall.side) {
            (Solid::HalfPlane { point, normal }, true) => {
                let d = (q - *point).dot(*normal);
                (surface.to_world(q - d * *normal), d.abs())
            }
            _ => {
                let nearest = surface.project(x);
                (nearest.point, nearest.distance)
            }
        };
        if distance >= self.support {
            return None;
        }
        let (solid, grad) = self.solid_at(wall, q);
        let (rows, rows_grad, rows_moment, normal) = match (&wall.rows, &wall.solid) {
            (Some(t), Solid::HalfPlane { point, normal }) => {
                let d = (q - *point).dot(*normal);
                let (g, slope) = t.at(d);
                let (along, across) = t.moments(d);
                let n = turn.rotate(*normal);
                let f = n.perp();
                let m = [
                    along * n.x * n.x + across * f.x * f.x,
                    along * n.x * n.y + across * f.x * f.y,
                    along * n.y * n.y + across * f.y * f.y,
                ];
                (g, *normal * slope, m, *normal)
            }
            _ => (solid, grad, [0.0; 3], DVec2::ZERO),
        };
        let motion = surface.motion();
        Some(WallShare {
            solid,
            grad: turn.rotate(grad),
            rows,
            rows_grad: turn.rotate(rows_grad),
            rows_moment,
            normal: turn.rotate(normal),
            rows_ok: wall.rows.is_some(),
            velocity: motion.velocity_at(foot),
            forcing: g - motion.acceleration_at(foot),
            distance,
            ..WallShare::default()
        })
    }

    /// The particle's position as wall `wall` sees it: the minimum image
    /// about the wall's anchor across periodic edges.
    fn image_of(&self, wall: &Wall, surface: &BoundarySurface, x: DVec2, domain: &Domain) -> DVec2 {
        match wall.anchor {
            Some(a) => {
                let a = surface.to_world(a);
                a + domain.min_image(x - a)
            }
            None => x,
        }
    }

    /// The face sums of wall `k`'s shear on a particle at `x` ([`WallShare`]),
    /// into `out`: each face within reach as its tangent half-plane, with
    /// the wall-tangential forcing `(g − a_w − ∇p/ρ)_t` that the profile's
    /// curvature balances (`g − ∇p/ρ` given as `drive`). The shares
    /// `γ_hp,f` weight the faces: two faces with one normal share a
    /// deficit; two at right angles each owe their own.
    fn shear_faces(
        &self,
        k: usize,
        surface: &BoundarySurface,
        x: DVec2,
        domain: &Domain,
        drive: DVec2,
        out: &mut WallShare,
    ) {
        let wall = &self.walls[k];
        let x = self.image_of(wall, surface, x, domain);
        let motion = surface.motion();
        // The faces within reach: on the stack for up to eight.
        let mut near = [(0.0, DVec2::ZERO, DVec2::ZERO, 0.0); 8];
        let mut more: Vec<(f64, DVec2, DVec2, f64)> = Vec::new();
        let mut count = 0;
        for face in &wall.faces {
            let proj = surface.project_face(face, x);
            if proj.distance < self.support {
                let share = self.plane.at(proj.distance).gamma;
                let rec = (proj.distance, proj.normal, proj.point, share);
                if count < near.len() {
                    near[count] = rec;
                } else {
                    if more.is_empty() {
                        more.extend_from_slice(&near);
                    }
                    more.push(rec);
                }
                count += 1;
            }
        }
        let faces: &[(f64, DVec2, DVec2, f64)] = if more.is_empty() {
            &near[..count]
        } else {
            &more
        };
        if faces.is_empty() {
            return;
        }
        out.corner = faces
            .iter()
            .any(|&(_, a, _, _)| faces.iter().any(|&(_, b, _, _)| a.perp_dot(b).abs() > 0.1));
        for &(d, n, foot, share) in faces {
            let overlap: f64 = (faces.iter())
                .map(|&(_, m, _, g)| g * n.dot(m).powi(2))
                .sum();
            let w = if overlap > 0.0 { share / overlap } else { 0.0 };
            let forcing = drive - motion.acceleration_at(foot);
            let lever = d.max(self.lever_floor);
            let vw = motion.velocity_at(foot);
            out.lever += (w / lever) * n;
            out.moving[0] += (w / lever * n.x) * vw;
            out.moving[1] += (w / lever * n.y) * vw;
            let t = forcing - forcing.dot(n) * n;
            out.bend1[0] += (w * lever * n.x) * t;
            out.bend1[1] += (w * lever * n.y) * t;
            out.bend0 += w * t;
            out.bend2[0] += (w * n.x * n.x) * t;
            out.bend2[1] += (2.0 * w * n.x * n.y) * t;
            out.bend2[2] += (w * n.y * n.y) * t;
        }
    }

    /// Takes the overlap of each pair of crossing half-planes out of the
    /// shares `row` of a particle at `x` (half from each wall's share),
    /// so that a corner's wedge is counted once.
    fn count_overlaps_once(&self, walls: &[BoundarySurface], x: DVec2, row: &mut [WallShare]) {
        for &(a, b) in &self.crossings {
            if row[a].solid == 0.0 || row[b].solid == 0.0 {
                continue;
            }
            let line = |k: usize| match &self.walls[k].solid {
                Solid::HalfPlane { point, normal } => {
                    let w = &walls[self.walls[k].source];
                    (w.to_world(*point), rotation(w).rotate(*normal))
                }
                _ => unreachable!("crossings pair half-planes"),
            };
            let (la, lb) = (line(a), line(b));
            let Some((gamma, grad)) = self.integrals.wedge(x, la, lb) else {
                continue;
            };
            for k in [a, b] {
                row[k].solid -= 0.5 * gamma;
                row[k].grad -= 0.5 * grad;
            }
            // Each plane's rows run on through the other's solid: half of
            // each plane's rows there is taken out of its share, so the
            // wedge holds the mean of the two planes' rows, once.
            for (k, own, other) in [(a, la, lb), (b, lb, la)] {
                let Some(t) = &self.walls[k].rows else {
                    continue;
                };
                let (g, d, q) = self.rows_within(x, own, t.spacing, other);
                row[k].rows -= 0.5 * g;
                row[k].rows_grad -= 0.5 * d;
                for (m, q) in row[k].rows_moment.iter_mut().zip(q) {
                    *m -= 0.5 * q;
                }
            }
        }
    }

    /// The share, its gradient and its second moment `Σ V F r ⊗ r` (`xx,
    /// xy, yy`) that the rows of stand-ins behind the plane `own` (`(point,
    /// normal)`, rows `spacing` apart) fill within the solid of the plane
    /// `other`, seen from `x`. Along each row, `y(s) = o + s t` at `r = −z
    /// n + s t` from `x`, the share is `Δ ∫ W(√(z² + s²)) ds` over the part
    /// inside the other solid, its gradient `Δ (z n ∫ F ds − t [W])` (`F =
    /// W'/r`, the bracket the kernel at the part's two ends) and its moment
    /// `Δ ∫ F r ⊗ r ds`.
    fn rows_within(
        &self,
        x: DVec2,
        own: (DVec2, DVec2),
        spacing: f64,
        other: (DVec2, DVec2),
    ) -> (f64, DVec2, [f64; 3]) {
        let kernel = &self.radial;
        let breaks = &kernel.breaks;
        let support = self.support;
        let (p, n) = own;
        let t = n.perp();
        let c1 = t.dot(other.1);
        if c1.abs() < 1e-12 {
            return (0.0, DVec2::ZERO, [0.0; 3]);
        }
        let d = (x - p).dot(n);
        let (mut share, mut grad, mut moment) = (0.0, DVec2::ZERO, [0.0; 3]);
        let mut k = 0;
        loop {
            let z = d + (k as f64 + 0.5) * spacing;
            k += 1;
            if z >= support {
                break;
            }
            if z <= -support {
                continue;
            }
            let reach = (support * support - z * z).sqrt();
            let foot = x - z * n;
            // The row is in the other solid where (y(s) − p_o)·n_o < 0.
            let cut = -(foot - other.0).dot(other.1) / c1;
            let (lo, hi) = if c1 > 0.0 {
                (-reach, cut.min(reach))
            } else {
                (cut.max(-reach), reach)
            };
            if hi <= lo {
                continue;
            }
            let mut cuts = vec![lo];
            for &b in &breaks[1..] {
                if b > z.abs() {
                    let q = (b * b - z * z).sqrt();
                    for e in [-q, q] {
                        if e > lo && e < hi {
                            cuts.push(e);
                        }
                    }
                }
            }
            cuts.push(hi);
            cuts.sort_by(f64::total_cmp);
            let (mut lw, mut lf, mut l1, mut l2) = (0.0, 0.0, 0.0, 0.0);
            for w in cuts.windows(2) {
                let f = |s: f64| kernel.slope_over_r((z * z + s * s).sqrt());
                lw += integrate(w[0], w[1], 1, |s| kernel.eval((z * z + s * s).sqrt()));
                lf += integrate(w[0], w[1], 1, f);
                l1 += integrate(w[0], w[1], 1, |s| f(s) * s);
                l2 += integrate(w[0], w[1], 1, |s| f(s) * s * s);
            }
            let ends =
                kernel.eval((z * z + hi * hi).sqrt()) - kernel.eval((z * z + lo * lo).sqrt());
            share += spacing * lw;
            grad += spacing * (z * lf * n - ends * t);
            // r ⊗ r = z² n ⊗ n − z s (n ⊗ t + t ⊗ n) + s² t ⊗ t.
            let (zz, zs, ss) = (z * z * lf, z * l1, l2);
            moment[0] += spacing * (zz * n.x * n.x - 2.0 * zs * n.x * t.x + ss * t.x * t.x);
            moment[1] += spacing * (zz * n.x * n.y - zs * (n.x * t.y + t.x * n.y) + ss * t.x * t.y);
            moment[2] += spacing * (zz * n.y * n.y - 2.0 * zs * n.y * t.y + ss * t.y * t.y);
        }
        (share, grad, moment)
    }

    /// `γ_i` of particle `i` (1 far from every wall).
    #[inline]
    fn gamma_of(&self, i: usize) -> f64 {
        match self.slot.get(i) {
            Some(&s) if s != u32::MAX => self.gamma[s as usize],
            _ => 1.0,
        }
    }

    /// `γ̃_i` of particle `i` (1 far from every wall).
    #[inline]
    fn filled_of(&self, i: usize) -> f64 {
        match self.slot.get(i) {
            Some(&s) if s != u32::MAX => self.filled[s as usize],
            _ => 1.0,
        }
    }

    /// The shares of particle `i` (empty far from every wall).
    #[inline]
    fn shares_of(&self, i: usize) -> &[WallShare] {
        match self.slot.get(i) {
            Some(&s) if s != u32::MAX => {
                let n = self.walls.len();
                &self.shares[s as usize * n..(s as usize + 1) * n]
            }
            _ => &[],
        }
    }

    /// The shares of the particle `i` as last prepared (for tests and
    /// diagnostics): `γ_i` and each wall's share.
    pub fn shares(&self, i: usize) -> (f64, &[WallShare]) {
        (self.gamma_of(i), self.shares_of(i))
    }
}

/// A near particle's pressure completion.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
struct Completion {
    /// The walls' share of the uniform part's deficit `Q`.
    uniform: DVec2,
    /// The walls' share of the first-moment tensor's deficit (`xx, xy,
    /// yy`).
    tensor: [f64; 3],
    /// The walls' one normal (into the liquid); `None` at a corner.
    normal: Option<DVec2>,
    /// `∇p/ρ` at the particle from the fluid alone, renormalised by its
    /// moment: the pressure's gradient along a wall of one direction.
    gradient: DVec2,
}

impl Completion {
    /// The gradient `∇p/ρ` the pressure's continuation through the walls
    /// carries, `forcing = g − a_w` the wall's: along the normal the
    /// hydrostatic balance with the forcing, along a wall of one direction
    /// the liquid's own measured gradient (in a channel driven along its
    /// axis the pressure is uniform along the wall, however strong the
    /// force), at a corner the forcing's.
    fn continued(&self, forcing: DVec2) -> DVec2 {
        match self.normal {
            Some(n) => forcing.dot(n) * n + (self.gradient - self.gradient.dot(n) * n),
            None => forcing,
        }
    }
}

/// The part of the pressure sums' deficits that the walls owe a particle
/// with shares `row`: the uniform part `Q = Σ_j m_j (1/ρ_i² + 1/ρ_j²)
/// ∇_i W_ij` and the hydrostatic tensor `K I + Σ_j V_j F_ij r_ji ⊗ r_ji`
/// (`xx, xy, yy`), which a full lattice would cancel. Beside walls of one
/// direction `n` only their normal parts are the walls' (a void along the
/// wall, such as a free surface, is not completed); the tangential part of
/// the tensor is then the solid's own, `K γ_s`, times `shallow` (below one
/// where the continuation would reach the liquid's free surface). Beside
/// walls of two directions (a corner) the whole deficit is.
fn complete_pressure(row: &[WallShare], q: DVec2, t: [f64; 3], k: f64, shallow: f64) -> Completion {
    let mut normal: Option<DVec2> = None;
    let mut corner = row.iter().any(|s| s.corner && s.solid > 0.0);
    let mut solid = 0.0;
    for s in row {
        let len = s.grad.length();
        if len == 0.0 {
            continue;
        }
        solid += s.solid;
        let n = s.grad / len;
        match normal {
            None => normal = Some(n),
            Some(m) if m.perp_dot(n).abs() > 0.1 => corner = true,
            Some(_) => {}
        }
    }
    match normal {
        None => Completion::default(),
        Some(_) if corner => Completion {
            uniform: q,
            tensor: t,
            ..Completion::default()
        },
        Some(n) => {
            let tn = DVec2::new(t[0] * n.x + t[1] * n.y, t[1] * n.x + t[2] * n.y);
            let nn = n.dot(tn);
            let tt = k * solid.max(0.0) * shallow;
            let u = n.perp();
            Completion {
                uniform: q.dot(n) * n,
                tensor: [
                    nn * n.x * n.x + tt * u.x * u.x,
                    nn * n.x * n.y + tt * u.x * u.y,
                    nn * n.y * n.y + tt * u.y * u.y,
                ],
                // `∇γ_s` points into the solid.
                normal: Some(-n),
                gradient: DVec2::ZERO,
            }
        }
    }
}

/// Whether every wall in reach of a particle with shares `row` gives its
/// solid as rows of stand-ins.
#[inline]
fn by_rows(row: &[WallShare]) -> bool {
    row.iter().all(|s| s.rows_ok || s.solid == 0.0)
}

/// `n·M n` of the symmetric tensor `m` (`xx, xy, yy`).
#[inline]
fn along(m: &[f64; 3], n: DVec2) -> f64 {
    m[0] * n.x * n.x + 2.0 * m[1] * n.x * n.y + m[2] * n.y * n.y
}

/// The rows of the planes that cross plane `a` in `row` (planes at an
/// angle to it within reach): the sums of their gradients `∇γ̃_s` (the
/// first moments `−Σ V F r` of their stand-ins) and of their second
/// moments `Σ V F r ⊗ r`, the parts of the fluid's deficits beside a
/// corner that are theirs and not `a`'s.
#[inline]
fn crossing_rows(row: &[WallShare], a: usize) -> (DVec2, [f64; 3]) {
    let own = &row[a];
    let (mut g, mut m) = (DVec2::ZERO, [0.0; 3]);
    if !own.rows_ok || own.normal == DVec2::ZERO {
        return (g, m);
    }
    for (b, s) in row.iter().enumerate() {
        if b == a || !s.rows_ok || s.solid == 0.0 || own.normal.perp_dot(s.normal).abs() < 0.1 {
            continue;
        }
        g += s.rows_grad;
        for (m, q) in m.iter_mut().zip(s.rows_moment) {
            *m += q;
        }
    }
    (g, m)
}

/// The turn that takes a surface's own frame to the world's.
fn rotation(s: &BoundarySurface) -> DVec2 {
    if s.angle == 0.0 || s.turn_is_invisible() {
        DVec2::X
    } else {
        DVec2::from_angle(s.angle)
    }
}

/// The particle's position in the shape's own frame, and the turn that
/// takes the frame's directions to the world's.
fn local(s: &BoundarySurface, p: DVec2) -> (DVec2, DVec2) {
    if s.angle == 0.0 || s.turn_is_invisible() {
        return (p - s.offset, DVec2::X);
    }
    let back = DVec2::from_angle(-s.angle);
    (
        back.rotate(p - s.offset - s.centre) + s.centre,
        DVec2::from_angle(s.angle),
    )
}

impl WallModel for SemiAnalyticModel {
    type Term<'a, K: Kernel + 'a, V: PairViscosity + 'a> = SemiAnalytic<'a, K>;

    fn prepare(
        &mut self,
        walls: &[BoundarySurface],
        x: &[DVec2],
        _support: f64,
        candidates: Option<&[u32]>,
        setting: super::Setting<'_>,
    ) {
        let n = x.len();
        let domain = setting.domain;
        let g = setting.body_force;
        let nw = self.walls.len();
        // Which particles are near a wall.
        let pool: Vec<u32> = match candidates {
            Some(c) => c.to_vec(),
            None => (0..n as u32).collect(),
        };
        let mut flags = vec![false; pool.len()];
        {
            let this = &*self;
            par::for_each_mut(&mut flags, |k, f| {
                let xi = x[pool[k] as usize];
                *f = (0..nw).any(|w| {
                    let wall = &this.walls[w];
                    let surface = &walls[wall.source];
                    let xe = match wall.anchor {
                        Some(a) => {
                            let a = surface.to_world(a);
                            a + domain.min_image(xi - a)
                        }
                        None => xi,
                    };
                    surface.project(xe).distance < this.support
                });
            });
        }
        self.near.clear();
        self.near.extend(
            pool.iter()
                .zip(&flags)
                .filter(|(_, f)| **f)
                .map(|(i, _)| *i),
        );
        self.slot.clear();
        self.slot.resize(n, u32::MAX);
        for (k, &i) in self.near.iter().enumerate() {
            self.slot[i as usize] = k as u32;
        }
        let mut shares = std::mem::take(&mut self.shares);
        shares.clear();
        shares.resize(self.near.len() * nw, WallShare::default());
        let mut gamma = std::mem::take(&mut self.gamma);
        gamma.clear();
        if nw > 0 {
            let this = &*self;
            let mut rows: Vec<&mut [WallShare]> = shares.chunks_mut(nw).collect();
            par::for_each_mut(&mut rows, |k, row| {
                let i = this.near[k] as usize;
                for (w, out) in row.iter_mut().enumerate() {
                    let surface = &walls[this.walls[w].source];
                    *out = (this.share(w, surface, x[i], domain, g)).unwrap_or_default();
                }
                this.count_overlaps_once(walls, x[i], row);
            });
            gamma.extend(
                shares
                    .chunks(nw)
                    .map(|row| (1.0 - row.iter().map(|s| s.solid).sum::<f64>()).max(GAMMA_FLOOR)),
            );
        }
        let mut filled = std::mem::take(&mut self.filled);
        filled.clear();
        if nw > 0 {
            filled.extend(shares.chunks(nw).zip(&gamma).map(|(row, &g)| {
                if by_rows(row) {
                    (1.0 - row.iter().map(|s| s.rows).sum::<f64>()).max(GAMMA_FLOOR)
                } else {
                    g
                }
            }));
        }
        self.shares = shares;
        self.gamma = gamma;
        self.filled = filled;
        self.surfaces.clear();
        self.surfaces.extend(walls.iter().cloned());
    }

    /// The fluid's moments of the laminar weights about each near
    /// particle, at the densities just computed; and the gain of the
    /// wall's shear on the stiffest one.
    fn after_density<K: Kernel>(
        &mut self,
        kernel: &K,
        setting: super::Setting<'_>,
        p: &crate::Particles,
    ) {
        let nw = self.walls.len();
        let mut shares = std::mem::take(&mut self.shares);
        let surfaces = std::mem::take(&mut self.surfaces);
        let mut rows: Vec<(&mut [WallShare], [f64; 5], Completion)> = if nw > 0 {
            (shares.chunks_mut(nw))
                .map(|c| (c, [0.0; 5], Completion::default()))
                .collect()
        } else {
            Vec::new()
        };
        let (list, domain) = (setting.list, setting.domain);
        let k_lattice = self.lattice_sum;
        let g = setting.body_force;
        let this = &*self;
        par::for_each_mut(&mut rows, |k, (row, m_out, p_out)| {
            let i = this.near[k] as usize;
            let xi = p.x[i];
            let inv_i = p.inv_rho[i];
            let p_i = p.pr2[i] * p.rho_eval[i] * p.rho_eval[i];
            let (mut m, mut q, mut t, mut gp) = ([0.0; 5], DVec2::ZERO, [0.0; 3], DVec2::ZERO);
            for &j in list.neighbors(i) {
                let j = j as usize;
                let r = domain.min_image(p.x[j] - xi);
                let len = r.length();
                if len >= kernel.support() || len == 0.0 {
                    continue;
                }
                let f = kernel.dw_dr(len) / len;
                let inv_j = p.inv_rho[j];
                let c = 0.5 * p.m[j] * (inv_i + inv_j) * f;
                m[0] += c * r.x;
                m[1] += c * r.y;
                m[2] += c * r.x * r.x;
                m[3] += c * r.x * r.y;
                m[4] += c * r.y * r.y;
                // ∇_i W_ij = −F r_ji.
                q -= (p.m[j] * (inv_i * inv_i + inv_j * inv_j) * f) * r;
                let v = p.m[j] * inv_j * f;
                t[0] += v * r.x * r.x;
                t[1] += v * r.x * r.y;
                t[2] += v * r.y * r.y;
                let p_j = p.pr2[j] / (inv_j * inv_j);
                gp -= (v * (p_j - p_i)) * r;
            }
            // The pressure gradient from the fluid alone, renormalised by
            // its own moment (exact for a linear field): G = −t·∇p.
            let det = t[0] * t[2] - t[1] * t[1];
            let grad_p = if det > 0.0 {
                DVec2::new(t[2] * gp.x - t[1] * gp.y, t[0] * gp.y - t[1] * gp.x) / -det
            } else {
                DVec2::ZERO
            };
            let drive = g - grad_p * inv_i;
            for (w, share) in row.iter_mut().enumerate() {
                this.shear_faces(w, &surfaces[this.walls[w].source], xi, domain, drive, share);
            }
            let deficit = [k_lattice + t[0], t[1], k_lattice + t[2]];
            // The hydrostatic continuation along a wall stops at the free
            // surface: clipped at zero pressure, the half of it above the
            // particle is gone when the particle is at the surface, none
            // of it a support or more below.
            let head = p.rho_eval[i] * g.length() * kernel.support();
            let shallow = if head > 0.0 {
                0.5 + 0.5 * (p_i / head).clamp(0.0, 1.0)
            } else {
                1.0
            };
            *m_out = m;
            *p_out = Completion {
                gradient: grad_p * inv_i,
                ..complete_pressure(row, q, deficit, k_lattice, shallow)
            };
        });
        self.moments.clear();
        self.pressure.clear();
        for (_, m, pr) in rows {
            self.moments.push(m);
            self.pressure.push(pr);
        }
        self.shares = shares;
        self.surfaces = surfaces;
        // The bulk diagonal of the operator per 2ν/K, −Σ c_ij ≈ 2π W(0).
        let bulk = self.plane.full_plane().abs() * self.lattice_sum;
        self.gain = (0..self.near.len())
            .map(|k| {
                let s1 = DVec2::new(self.moments[k][0], self.moments[k][1]);
                let row = &self.shares[k * nw..(k + 1) * nw];
                row.iter().map(|s| s1.dot(s.lever).abs()).sum::<f64>() / bulk
            })
            .fold(0.0, f64::max);
    }

    fn viscous_gain(&self) -> f64 {
        if self.nu.is_some() { self.gain } else { 0.0 }
    }

    fn term<'a, K: Kernel, V: PairViscosity>(
        &'a self,
        inputs: super::TermInputs<'a, K, V>,
    ) -> SemiAnalytic<'a, K> {
        SemiAnalytic {
            model: self,
            nu: if V::ACTS { self.nu } else { None },
            kernel: inputs.kernel,
            list: inputs.list,
            domain: inputs.domain,
            x: inputs.x,
            m: inputs.m,
        }
    }

    fn memory_bytes(&self) -> usize {
        self.slot.capacity() * 4
            + self.near.capacity() * 4
            + self.gamma.capacity() * 8
            + self.shares.capacity() * size_of::<WallShare>()
            + self.plane.nodes.capacity() * 48
    }
}

/// Model 4's term: the renormalised density and the wall's pressure and
/// shear from the prepared shares.
#[derive(Debug)]
pub struct SemiAnalytic<'a, K> {
    model: &'a SemiAnalyticModel,
    /// `ν` of the explicit wall shear (`None` when the force pass carries
    /// no viscosity: an implicit scheme's solve holds it).
    nu: Option<f64>,
    kernel: &'a K,
    list: &'a NeighborList,
    domain: &'a Domain,
    /// The fluid's positions and masses.
    x: &'a [DVec2],
    m: &'a [f64],
}

impl<K> Clone for SemiAnalytic<'_, K> {
    fn clone(&self) -> Self {
        *self
    }
}
impl<K> Copy for SemiAnalytic<'_, K> {}

impl<K: Kernel> SemiAnalytic<'_, K> {
    /// The fluid's `Σ_j m_j F_ij r_ji ⊗ r_ji` (`xx, xy, yy`) and its
    /// kernel sum `Σ_j m_j W_ij` (the particle's own term included).
    fn mass_moments(&self, i: usize) -> ([f64; 3], f64) {
        let xi = self.x[i];
        let (mut t, mut sum) = ([0.0; 3], self.m[i] * self.kernel.w(0.0));
        for &j in self.list.neighbors(i) {
            let j = j as usize;
            let r = self.domain.min_image(self.x[j] - xi);
            let len = r.length();
            if len >= self.kernel.support() || len == 0.0 {
                continue;
            }
            let c = self.m[j] * self.kernel.dw_dr(len) / len;
            t[0] += c * r.x * r.x;
            t[1] += c * r.x * r.y;
            t[2] += c * r.y * r.y;
            sum += self.m[j] * self.kernel.w(len);
        }
        (t, sum)
    }
}

impl<K> SemiAnalytic<'_, K> {
    /// The wall shear of `s` on a particle moving at `v` whose fluid
    /// moments are `m` (the completion in [`WallShare`]'s docs), as the
    /// diagonal coefficient of `v` and the constant.
    #[inline]
    fn shear_row(&self, row: &[WallShare], a: usize, m: &[f64; 5], nu: f64) -> (f64, DVec2) {
        let s = &row[a];
        // Beside a corner of planes, the fluid's moments less what the
        // other planes' rows account for: each face's deficit its own.
        let (g, t) = crossing_rows(row, a);
        let m = &[
            m[0] - g.x,
            m[1] - g.y,
            m[2] + t[0],
            m[3] + t[1],
            m[4] + t[2],
        ];
        let k = self.model.lattice_sum;
        let s1 = DVec2::new(m[0], m[1]);
        let two_nu_k = 2.0 * nu / k;
        let diag = two_nu_k * s1.dot(s.lever);
        let moving = s.moving[0] * s1.x + s.moving[1] * s1.y;
        let bend = -(s.bend1[0] * s1.x + s.bend1[1] * s1.y)
            - k * s.bend0
            - (s.bend2[0] * m[2] + s.bend2[1] * m[3] + s.bend2[2] * m[4]);
        (diag, -two_nu_k * moving + bend / k)
    }

    /// The near particle's row of moments.
    #[inline]
    fn moments_of(&self, i: usize) -> Option<&[f64; 5]> {
        self.slot_of(i).and_then(|k| self.model.moments.get(k))
    }

    /// The near particle's row among the prepared ones.
    #[inline]
    fn slot_of(&self, i: usize) -> Option<usize> {
        match self.model.slot.get(i) {
            Some(&s) if s != u32::MAX && (s as usize) < self.model.moments.len() => {
                Some(s as usize)
            }
            _ => None,
        }
    }
}

impl<K: Kernel> WallTerm for SemiAnalytic<'_, K> {
    #[inline]
    fn density(&self, _: usize) -> f64 {
        0.0
    }

    /// The solids' shares as the density takes them: the rows beside
    /// planes only, the exact shares elsewhere.
    fn side_share(&self, i: usize, v_i: DVec2) -> Option<super::SideShare> {
        let shares = self.model.shares_of(i);
        if shares.is_empty() {
            return None;
        }
        let rows = by_rows(shares);
        let mut side = super::SideShare::default();
        for s in shares {
            let (share, grad) = if rows {
                (s.rows, s.rows_grad)
            } else {
                (s.solid, s.grad)
            };
            let dv = 2.0 * (s.velocity - v_i);
            side.share += share;
            side.grad += grad;
            side.grad_v[0] += dv.x * grad;
            side.grad_v[1] += dv.y * grad;
        }
        Some(side)
    }

    fn shares_walls(&self) -> bool {
        true
    }

    #[inline]
    fn summation(&self, i: usize, fluid: f64) -> f64 {
        fluid / self.model.filled_of(i)
    }

    #[inline]
    fn continuity(&self, _: usize, _: &[DVec2]) -> f64 {
        0.0
    }

    #[inline]
    fn continuity_rate(&self, i: usize, fluid: f64, v: &[DVec2], rho_i: f64) -> f64 {
        let shares = self.model.shares_of(i);
        if shares.is_empty() {
            return fluid;
        }
        // The walls complete the fluid's sum as stand-ins behind them would
        // with the no-slip continuation of the velocity, `v(ζ) = v_w − (ζ/d)
        // (v_i − v_w)` at depth `ζ` behind a wall `d` from the particle:
        // their sum `Σ m (v_i − v(ζ))·∇_i W` is `−(1/d) (D n)·(v_i − v_w)`,
        // `D = ρ_i K I + Σ_j m_j F_ij r_ji ⊗ r_ji` the fluid's deficit of
        // the second moment against a full lattice and `n` the wall's
        // normal into the liquid. Only `D`'s normal part is the walls' (its
        // tangential part couples the flow along a wall to the density
        // through the sliding rows' disorder); where a void also cuts the
        // support (a free surface beside the wall: the kernel sum more
        // than 5% below `γ_i`) the tangential part returns with the void.
        if by_rows(shares) {
            // Beside planes, the stand-ins are the rows themselves: their
            // sum is `(ρ_i / d) Q̃ n·(v_i − v_w)` per plane, `Q̃ = Σ V F z²`
            // over its rows (half of those inside a crossing plane's
            // solid taken out), which is `n·D n` of a lattice filled half
            // a spacing from each face, the corner's wedge counted once.
            let mut wall = 0.0;
            for s in shares {
                let lever = s.distance.max(self.model.lever_floor);
                let q = along(&s.rows_moment, s.normal);
                wall += rho_i * q / lever * s.normal.dot(v[i] - s.velocity);
            }
            return fluid + wall;
        }
        let (t, sum) = self.mass_moments(i);
        let k = self.model.lattice_sum * rho_i;
        let d = [k + t[0], t[1], k + t[2]];
        let void = self.model.gamma_of(i) - sum / rho_i;
        let blend = ((void - 0.05) / 0.1).clamp(0.0, 1.0);
        let unit = |s: &WallShare| {
            let len = s.grad.length();
            (len > 0.0).then(|| -s.grad / len)
        };
        let mut wall = 0.0;
        for s in shares {
            let Some(n) = unit(s) else {
                continue;
            };
            // Walls that share a normal (the two sides of a narrow gap)
            // share the deficit in proportion to their solids.
            let overlap: f64 = (shares.iter())
                .filter_map(|m| unit(m).map(|u| m.solid * n.dot(u).powi(2)))
                .sum();
            if overlap <= 0.0 {
                continue;
            }
            let lever = s.distance.max(self.model.lever_floor);
            let dn = DVec2::new(d[0] * n.x + d[1] * n.y, d[1] * n.x + d[2] * n.y);
            let normal = dn.dot(n) * n;
            let owed = normal + blend * (dn - normal);
            wall -= (s.solid / overlap) / lever * owed.dot(v[i] - s.velocity);
        }
        fluid + wall
    }

    #[inline]
    fn accel(&self, i: usize, f: &Fields<'_>, only: Option<usize>) -> DVec2 {
        let shares = self.model.shares_of(i);
        if shares.is_empty() {
            return DVec2::ZERO;
        }
        let Some(k) = self.slot_of(i) else {
            return DVec2::ZERO;
        };
        // p_i = P_i ρ_i².
        let p_i = f.pr2[i] * f.rho[i] * f.rho[i];
        let c = &self.model.pressure[k];
        let (q, t) = (c.uniform, c.tensor);
        let total: f64 = shares.iter().map(|s| s.grad.length()).sum();
        let vi = f.v[i];
        let moments = self.nu.map(|nu| (nu, &self.model.moments[k]));
        let mut a = DVec2::ZERO;
        let rows = by_rows(shares);
        for (w, s) in shares.iter().enumerate() {
            if only.is_some_and(|o| o != self.model.walls[w].source) {
                continue;
            }
            if total > 0.0 {
                let g = c.continued(s.forcing);
                let hydro = DVec2::new(g.x * t[0] + g.y * t[1], g.x * t[1] + g.y * t[2]);
                let uniform = if rows {
                    -2.0 * p_i / f.rho[i] * s.rows_grad
                } else {
                    (s.grad.length() / total) * p_i * q
                };
                a += uniform - (s.grad.length() / total) * hydro;
            }
            if let Some((nu, m)) = moments {
                let (diag, c) = self.shear_row(shares, w, m, nu);
                a += diag * vi + c;
            }
        }
        a
    }

    /// The shear is linear in `v_i`: its diagonal and constant.
    fn laminar_row(
        &self,
        i: usize,
        _f: &Fields<'_>,
        _nu: f64,
        _off: &mut dyn FnMut(usize, f64),
    ) -> (f64, DVec2) {
        let (Some(nu), Some(m)) = (self.model.nu, self.moments_of(i)) else {
            return (0.0, DVec2::ZERO);
        };
        let (mut diag, mut c) = (0.0, DVec2::ZERO);
        let shares = self.model.shares_of(i);
        for w in 0..shares.len() {
            let (d, k) = self.shear_row(shares, w, m, nu);
            diag += d;
            c += k;
        }
        (diag, c)
    }
}

#[cfg(test)]
mod tests {
    use super::HalfPlaneTable;
    use crate::{CubicSpline, Kernel, KernelKind, QuinticSpline, WendlandC2};
    use glam::DVec2;

    /// `∫ f` over the half-plane `y < −d` by polar quadrature about the
    /// particle: brute force for the table.
    fn brute<K: Kernel>(k: &K, d: f64, f: impl Fn(f64, f64) -> f64) -> f64 {
        let r_max = k.support();
        let (nr, nt) = (2000, 2000);
        let mut sum = 0.0;
        for a in 0..nr {
            let r = (a as f64 + 0.5) / nr as f64 * r_max;
            for b in 0..nt {
                let t = (b as f64 + 0.5) / nt as f64 * std::f64::consts::TAU;
                let y = r * t.sin();
                if y < -d {
                    sum += f(r, -y - d) * r;
                }
            }
        }
        sum * (r_max / nr as f64) * (std::f64::consts::TAU / nt as f64)
    }

    fn check<K: Kernel>(k: &K) {
        let t = HalfPlaneTable::new(k, 384);
        let full = -std::f64::consts::TAU * k.w0();
        assert!((t.full_plane() - full).abs() < 1e-9 * full.abs());
        for &q in &[0.0, 0.13, 0.5, 0.77, 1.0, 1.41, 2.2] {
            let d = q * k.h();
            if d >= k.support() {
                continue;
            }
            let m = t.at(d);
            let f = |r: f64| k.dw_dr(r.max(1e-12)) / r.max(1e-12);
            let g = brute(k, d, |r, _| k.w(r));
            let a = brute(k, d, |r, _| f(r));
            let b = brute(k, d, |r, s| f(r) * s);
            let c = brute(k, d, |r, s| f(r) * s * s);
            let scale = full.abs();
            assert!((m.gamma - g).abs() < 2e-5, "γ at {q}: {} vs {g}", m.gamma);
            assert!((m.a - a).abs() < 2e-5 * scale, "A at {q}: {} vs {a}", m.a);
            let h = k.h();
            assert!(
                (m.b - b).abs() < 2e-5 * scale * h,
                "B at {q}: {} vs {b}",
                m.b
            );
            assert!((m.c - c).abs() < 2e-5 * scale * h * h, "C at {q}");
            // γ and its slope against the closed form.
            let exact = crate::walls::solid_fraction::SolidIntegrals::new(k).half_plane(
                DVec2::new(0.0, d),
                DVec2::ZERO,
                DVec2::Y,
            );
            assert!((m.gamma - exact.0).abs() < 1e-10, "γ at {q}");
            // The slope is the interpolant's derivative, O(step³).
            let slope = exact.1.length();
            assert!(
                (m.slope - slope).abs() < 1e-6 * slope.max(1.0 / h),
                "|∇γ| at {q}"
            );
        }
    }

    #[test]
    fn the_half_plane_table_matches_quadrature_for_every_kernel() {
        for kind in KernelKind::ALL {
            match kind {
                KernelKind::CubicSpline => check(&CubicSpline::new(0.013)),
                KernelKind::WendlandC2 => check(&WendlandC2::new(1.7)),
                KernelKind::QuinticSpline => check(&QuinticSpline::new(0.4)),
            }
        }
    }

    /// The lattice's `Σ F (y − y_0)²` and `Σ F x²` at a row `y_0 = (m +
    /// ½) Δ` from a plane over the rows behind it: the second moments along
    /// the normal and along the plane that the liquid in front misses.
    fn lattice_moments_behind<K: Kernel>(k: &K, m: usize) -> (f64, f64) {
        let reach = k.support().ceil() as i64 + 1;
        let y0 = m as f64 + 0.5;
        let (mut along, mut across) = (0.0, 0.0);
        for j in 0..reach {
            let y = -(j as f64 + 0.5);
            for i in -reach..=reach {
                let r = ((i * i) as f64 + (y - y0) * (y - y0)).sqrt();
                if r < k.support() {
                    along += k.dw_dr(r) / r * (y - y0) * (y - y0);
                    across += k.dw_dr(r) / r * (i * i) as f64;
                }
            }
        }
        (along, across)
    }

    /// The lattice's kernel sum at a row `(m + ½) Δ` from a plane, over
    /// the rows in front of it (`front`) or over the whole lattice.
    fn lattice_sum<K: Kernel>(k: &K, m: usize, front: bool) -> f64 {
        let reach = k.support().ceil() as i64 + 1;
        let y0 = m as f64 + 0.5;
        let mut sum = 0.0;
        for j in -reach..=reach {
            let y = y0 + j as f64;
            if front && y < 0.0 {
                continue;
            }
            for i in -reach..=reach {
                sum += k.w(((i * i) as f64 + (y - y0) * (y - y0)).sqrt());
            }
        }
        sum
    }

    /// On a lattice of unit spacing filled half a spacing from a plane, the
    /// fluid's kernel sum and the rows' share `γ̃_s` add up to the full
    /// lattice's at every row, where the exact `γ_s` does not: the first
    /// row's summation density would read 2.4% high under the cubic spline.
    #[test]
    fn the_rows_complete_the_lattice_s_sum_beside_a_plane() {
        fn check<K: Kernel>(k: &K, exact_off: bool) {
            let rows = super::RowTable::new(k, 1.0, 384);
            let exact = HalfPlaneTable::new(k, 384);
            for m in 0..4 {
                let d = m as f64 + 0.5;
                let (fluid, full) = (lattice_sum(k, m, true), lattice_sum(k, m, false));
                let filled = fluid + rows.at(d).0;
                // The rows' stand-ins sit where the lattice's would: what
                // is left is the table's Hermite interpolation, far below
                // the 2.4% the rows are there to remove.
                assert!(
                    (filled - full).abs() < 1e-7,
                    "row {m}: fluid {fluid} + rows = {filled}, full {full}"
                );
                if m == 0 && exact_off {
                    let off = fluid + exact.at(d).gamma - full;
                    assert!(off.abs() > 1e-2, "the exact share is off by {off}");
                }
                // The rows' second moment is the lattice's behind the
                // plane, to the linear interpolation's `step²/8 |Q̃''|`
                // (step 1/124 of a spacing, `|Q̃''|` of order ten).
                let (q, t) = rows.moments(d);
                let lattice = lattice_moments_behind(k, m);
                assert!(
                    (q - lattice.0).abs() < 1e-4 && (t - lattice.1).abs() < 1e-4,
                    "row {m}: rows' moments {q}, {t}, lattice's {lattice:?}"
                );
            }
            // The slope is the value's derivative.
            for &d in &[0.1, 0.5, 0.9, 1.7, 2.3] {
                let e = 1e-6;
                let fd = (rows.at(d + e).0 - rows.at(d - e).0) / (2.0 * e);
                let slope = rows.at(d).1;
                assert!((fd - slope).abs() < 1e-6, "slope at {d}: {slope} vs {fd}");
            }
        }
        check(&CubicSpline::new(1.3), true);
        check(&WendlandC2::new(1.5), false);
        check(&QuinticSpline::new(1.0), false);
    }

    /// The rows of one plane inside the solid of another that crosses it
    /// (a corner's wedge) against a brute-force sum along each row, and
    /// the gradient against the share's finite differences.
    #[test]
    fn a_plane_s_rows_within_a_crossing_solid_match_quadrature() {
        use crate::eos::Linear;
        use crate::walls::WallSetup;
        use crate::{Eos, KernelKind};
        use sph_boundary::{BoundarySurface, Contact, ContactSpec, HalfPlane, Shape};
        use sph_neighbors::Domain;
        let h = 1.3;
        let k = CubicSpline::new(h);
        let contact = Contact::new(ContactSpec::Stiffness { k_s: 1.0, b_s: 0.0 }, 1.0);
        let walls = [BoundarySurface::fixed(
            Shape::HalfPlane(HalfPlane::new(DVec2::ZERO, DVec2::Y)),
            contact,
        )];
        let domain = Domain::new(DVec2::splat(-10.0), DVec2::splat(10.0), [false, false]);
        let eos = Eos::Linear(Linear {
            rho0: 1.0,
            c0: 1.0,
            background: 0.0,
        });
        let behind = [false];
        let setup = WallSetup {
            walls: &walls,
            behind: &behind,
            follow: false,
            carry_turns: false,
            kernel: KernelKind::CubicSpline,
            h,
            lattice: (DVec2::ZERO, DVec2::ONE),
            domain: &domain,
            support: 2.0 * h,
            eos: &eos,
            laminar_nu: None,
            wall_nu: None,
            laminar_sum: 1.0,
        };
        let model = super::SemiAnalyticModel::build(&setup, None);
        // The solid y < 0 (normal +y) and a second solid behind a tilted
        // line through (0.3, 0) with normal (cos 0.3, sin 0.3).
        let own = (DVec2::ZERO, DVec2::Y);
        let tilt = DVec2::from_angle(0.3);
        let other = (DVec2::new(0.3, 0.0), tilt);
        // The share and the moment `Σ V F r ⊗ r` (`r` from `x` to the
        // stand-in) by a midpoint sum along each row.
        let brute = |x: DVec2| -> (f64, [f64; 3]) {
            let (mut sum, mut moment) = (0.0, [0.0; 3]);
            for row in 0..4 {
                let y = -(row as f64 + 0.5);
                // The row leaves the other solid where it crosses the line
                // (`other.1.x > 0`): a midpoint sum up to there.
                let cut = other.0.x - (y - other.0.y) * other.1.y / other.1.x;
                let n = 200_000;
                let (lo, hi) = (x.x - 2.0 * h, (x.x + 2.0 * h).min(cut));
                if hi <= lo {
                    continue;
                }
                let ds = (hi - lo) / n as f64;
                for a in 0..n {
                    let p = DVec2::new(lo + (a as f64 + 0.5) * ds, y);
                    let d = p - x;
                    let r = d.length();
                    sum += k.w(r) * ds;
                    if r > 0.0 {
                        let f = k.dw_dr(r) / r * ds;
                        moment[0] += f * d.x * d.x;
                        moment[1] += f * d.x * d.y;
                        moment[2] += f * d.y * d.y;
                    }
                }
            }
            (sum, moment)
        };
        for x in [
            DVec2::new(0.5, 0.5),
            DVec2::new(1.2, 0.4),
            DVec2::new(-0.4, 1.1),
            DVec2::new(0.9, 1.7),
        ] {
            let (g, grad, q) = model.rows_within(x, own, 1.0, other);
            let (b, bq) = brute(x);
            assert!((g - b).abs() < 1e-6, "share at {x}: {g} vs {b}");
            for c in 0..3 {
                assert!(
                    (q[c] - bq[c]).abs() < 1e-6,
                    "moment at {x}: {q:?} vs {bq:?}"
                );
            }
            let e = 1e-5;
            for dir in [DVec2::X, DVec2::Y] {
                let fd = (model.rows_within(x + e * dir, own, 1.0, other).0
                    - model.rows_within(x - e * dir, own, 1.0, other).0)
                    / (2.0 * e);
                assert!(
                    (fd - grad.dot(dir)).abs() < 1e-6,
                    "gradient at {x} along {dir}: {} vs {fd}",
                    grad.dot(dir)
                );
            }
        }
    }

    /// At a corner of two planes on a lattice filled half a spacing from
    /// each, the fluid's first and second moments and both planes' rows
    /// (the wedge's halves included) add up to the full lattice's: the
    /// fluid's deficit along each plane's normal, less the other plane's
    /// rows, is the plane's own. Without the other plane's rows taken out
    /// the deficit along a normal is off by the other plane's moments.
    #[test]
    fn a_corner_s_deficits_split_between_its_planes() {
        use crate::eos::Linear;
        use crate::walls::{Setting, WallModel, WallSetup};
        use crate::{Eos, KernelKind};
        use sph_boundary::{BoundarySurface, Contact, ContactSpec, HalfPlane, Shape};
        use sph_neighbors::{Domain, NeighborList};
        let contact = Contact::new(ContactSpec::Stiffness { k_s: 1.0, b_s: 0.0 }, 1.0);
        let h = 1.3;
        let k = CubicSpline::new(h);
        let walls: Vec<BoundarySurface> = [(DVec2::ZERO, DVec2::X), (DVec2::ZERO, DVec2::Y)]
            .into_iter()
            .map(|(p, n)| BoundarySurface::fixed(Shape::HalfPlane(HalfPlane::new(p, n)), contact))
            .collect();
        let domain = Domain::new(DVec2::splat(-5.0), DVec2::splat(10.0), [false, false]);
        let eos = Eos::Linear(Linear {
            rho0: 1.0,
            c0: 1.0,
            background: 0.0,
        });
        let behind = vec![false; walls.len()];
        let setup = WallSetup {
            walls: &walls,
            behind: &behind,
            follow: false,
            carry_turns: false,
            kernel: KernelKind::CubicSpline,
            h,
            lattice: (DVec2::ZERO, DVec2::ONE),
            domain: &domain,
            support: k.support(),
            eos: &eos,
            laminar_nu: None,
            wall_nu: None,
            laminar_sum: 1.0,
        };
        // The lattice's `Σ F r ⊗ r` about `x` over the sites kept by `keep`
        // and its `Σ F r` (the particle's own site left out).
        let moments = |x: DVec2, keep: &dyn Fn(DVec2) -> bool| {
            let (mut s1, mut s2) = (DVec2::ZERO, [0.0; 3]);
            for i in -8..12 {
                for j in -8..12 {
                    let y = DVec2::new(i as f64 + 0.5, j as f64 + 0.5);
                    let r = y - x;
                    let len = r.length();
                    if !keep(y) || len == 0.0 || len >= k.support() {
                        continue;
                    }
                    let f = k.dw_dr(len) / len;
                    s1 += f * r;
                    s2[0] += f * r.x * r.x;
                    s2[1] += f * r.x * r.y;
                    s2[2] += f * r.y * r.y;
                }
            }
            (s1, s2)
        };
        let x: Vec<DVec2> = [(0.5, 0.5), (1.5, 0.5), (0.5, 1.5), (1.5, 1.5), (2.5, 0.5)]
            .into_iter()
            .map(|(a, b)| DVec2::new(a, b))
            .collect();
        let list = NeighborList::default();
        let mut model = super::SemiAnalyticModel::build(&setup, None);
        let setting = Setting {
            domain: &domain,
            list: &list,
            body_force: DVec2::ZERO,
            eos: &eos,
        };
        model.prepare(&walls, &x, k.support(), None, setting);
        for (i, &xi) in x.iter().enumerate() {
            let (s1, s2) = moments(xi, &|y| y.x > 0.0 && y.y > 0.0);
            let (_, full) = moments(xi, &|_| true);
            let shares = model.shares(i).1;
            for (a, own) in shares.iter().enumerate() {
                let n = own.normal;
                let (g, m) = super::crossing_rows(shares, a);
                // The fluid's deficits along `n`, less the other plane's
                // rows, against the plane's own rows.
                let first = (s1 - g).dot(n);
                let second = super::along(&[s2[0] + m[0], s2[1] + m[1], s2[2] + m[2]], n);
                let own_first = own.rows_grad.dot(n);
                let own_second = super::along(&full, n) - super::along(&own.rows_moment, n);
                // The wedge's rows are taken as spread evenly along
                // themselves where the lattice's are discrete: 3.5e-3 at
                // most on these sites, against the other plane's second
                // moment along `n` of up to 0.22.
                assert!(
                    (first - own_first).abs() < 5e-3 && (second - own_second).abs() < 5e-3,
                    "{xi} plane {a}: first {first} vs {own_first}, second {second} vs {own_second}"
                );
                if i == 1 && a == 0 {
                    let other = super::along(&m, n).abs();
                    assert!(other > 0.15, "the other plane's moment {other}");
                }
            }
        }
    }

    /// The model takes a box as its four sides' crossing planes (each
    /// corner's overlap counted once): its `γ` equals that beside the four
    /// planes given as walls and the kernel's integral over the box's
    /// polygon in closed form, and a box corner's liquid share is the
    /// quadrant's.
    #[test]
    fn a_box_and_its_four_planes_give_one_share() {
        use crate::eos::Linear;
        use crate::walls::{Setting, WallModel, WallSetup};
        use crate::{Eos, KernelKind};
        use sph_boundary::{BoundarySurface, BoxInterior, Contact, ContactSpec, HalfPlane, Shape};
        use sph_neighbors::{Domain, NeighborList};
        let contact = Contact::new(ContactSpec::Stiffness { k_s: 1.0, b_s: 0.0 }, 1.0);
        let (lo, hi) = (DVec2::ZERO, DVec2::new(1.0, 0.6));
        let boxed = [BoundarySurface::fixed(
            Shape::Box(BoxInterior { min: lo, max: hi }),
            contact,
        )];
        let planes: Vec<BoundarySurface> = [
            (lo, DVec2::Y),
            (hi, -DVec2::Y),
            (lo, DVec2::X),
            (hi, -DVec2::X),
        ]
        .into_iter()
        .map(|(p, n)| BoundarySurface::fixed(Shape::HalfPlane(HalfPlane::new(p, n)), contact))
        .collect();
        let domain = Domain::new(DVec2::splat(-0.5), DVec2::splat(1.5), [false, false]);
        let eos = Eos::Linear(Linear {
            rho0: 1.0,
            c0: 1.0,
            background: 0.0,
        });
        let h = 0.05;
        let x: Vec<DVec2> = [
            (0.02, 0.03),
            (0.5 * h, 0.5 * h),
            (0.97, 0.58),
            (0.5, 0.01),
            (0.99, 0.3),
            (0.5, 0.3),
        ]
        .into_iter()
        .map(|(a, b)| DVec2::new(a, b))
        .collect();
        let list = NeighborList::default();
        let gamma_of = |walls: &[BoundarySurface]| -> Vec<f64> {
            let behind = vec![false; walls.len()];
            let setup = WallSetup {
                walls,
                behind: &behind,
                follow: false,
                carry_turns: false,
                kernel: KernelKind::CubicSpline,
                h,
                lattice: (DVec2::ZERO, DVec2::splat(h / 1.3)),
                domain: &domain,
                support: 2.0 * h,
                eos: &eos,
                laminar_nu: None,
                wall_nu: None,
                laminar_sum: 1.0,
            };
            let mut m = super::SemiAnalyticModel::build(&setup, None);
            let setting = Setting {
                domain: &domain,
                list: &list,
                body_force: DVec2::ZERO,
                eos: &eos,
            };
            m.prepare(walls, &x, 2.0 * h, None, setting);
            (0..x.len()).map(|i| m.shares(i).0).collect()
        };
        let (a, b) = (gamma_of(&boxed), gamma_of(&planes));
        for (k, (ga, gb)) in a.iter().zip(&b).enumerate() {
            // One integration: the box is its four planes.
            assert!(
                (ga - gb).abs() < 1e-10,
                "particle {k}: box {ga}, planes {gb}"
            );
        }
        assert_eq!(a[5], 1.0, "far from every wall");
        // At (h/2, h/2) from a corner: the quadrant's share, the product of
        // the two half-planes' one-dimensional shares only for a kernel that
        // separates, so compare with the polygon of the quadrant directly.
        let s = crate::walls::solid_fraction::SolidIntegrals::new(&crate::CubicSpline::new(h));
        let quadrant = [
            DVec2::ZERO,
            DVec2::new(5.0, 0.0),
            DVec2::splat(5.0),
            DVec2::new(0.0, 5.0),
        ];
        let expected = s.polygon(x[1], &quadrant).0;
        // The half-plane table's 1e-10 in each side's share, and the
        // wedges' quadrature.
        assert!((a[1] - expected).abs() < 1e-10, "{} vs {expected}", a[1]);
        let outline = [lo, DVec2::new(hi.x, lo.y), hi, DVec2::new(lo.x, hi.y)];
        for (k, (&ga, &xk)) in a.iter().zip(&x).enumerate() {
            let exact = s.polygon(xk, &outline).0;
            assert!(
                (ga - exact).abs() < 1e-10,
                "particle {k}: planes {ga}, the box's polygon {exact}"
            );
        }
    }
}
