//! Model 2: mirror ghosts across analytic surfaces, taken from the surface
//! projections each step rather than stored as particles.
//!
//! For a fluid particle `i` within a kernel support of a wall, each fluid
//! neighbour `j` (and `i` itself) near the same wall is reflected across the
//! wall's tangent line at `j`'s closest point: `x_j' = x_j − 2 d_j n_j`, with
//! `d_j` the signed distance and `n_j` the normal into the fluid. The ghost
//! carries `j`'s mass and density, the no-slip velocity `v_j' = 2 v_w − v_j`
//! (both components reversed relative to the wall, so the wall is
//! impermeable and sticky) in the viscous term, the free-slip velocity (only
//! the normal part reversed) in the continuity equation, and the pressure the
//! body force and the wall's acceleration imply at the ghost's place,
//! `p_j' = p_j + ρ_j (g − a_w)·(x_j' − x_j)` (the normal momentum balance at
//! a no-slip wall, where the liquid moves with the wall). `v_w` and `a_w`
//! are those of the wall's point at `j`'s foot `x_j − d_j n_j`: one value
//! for a wall in uniform translation, `v + ω × (x − c)` for a turning one.
//!
//! Under a laminar viscosity `ν` the no-slip image also carries the
//! curvature of the velocity profile that the tangential momentum balance
//! at the wall implies. Where the liquid moves with the wall,
//! `ν ∂²v_t/∂n² = (∇p/ρ − g + a_w)·t`, so the profile
//! `v_t(s) = v_w + a s + b s²` continues behind the wall as
//! `v_w − a s + b s²`, not as the odd reflection `v_w − a s − b s²`. The
//! image of `j` takes the difference, `v_j' = 2 v_w − v_j + d_j² ∂²v_t/∂n²`,
//! from the body force and the wall's acceleration:
//! `v_j' = 2 v_w − v_j − (d_j²/ν) (g − a_w)_t`. With it the images of a
//! body-force-driven channel continue its parabola exactly. The pressure's
//! tangential gradient is left out: estimated from the particles' pressures
//! it would carry their acoustic noise into the no-slip condition,
//! multiplied by `d²/ν` (a corrected gradient over the fluid neighbours
//! left the cavity's centrelines as they were).
//! On a curved wall the balance has further terms in the wall's curvature;
//! only planes and boxes are imaged, so none arise here.
//!
//! This is the
//! fictitious-particle idea of Libersky et al. (1993) and Morris, Fox & Zhu
//! (1997, whose boundary particles carry the velocity extrapolated so that
//! it vanishes on the wall), with the ghosts taken from the surface
//! projections rather than stored.
//!
//! For a flat wall the ghosts of an aligned lattice continue it exactly, so
//! the summation density beside the wall is that of the interior. Points on
//! the same side of a line are closer to each other than to their mirror
//! images, so every ghost within the support of `i` is the image of a
//! neighbour already in `i`'s list: the term needs no search of its own.
//! Surfaces are taken face by face (a box's four sides, a polygon's edges);
//! at a right-angled corner (two faces within one support with nearly
//! perpendicular normals) the images reflected across both faces fill the
//! quadrant that single reflections miss, with velocity `v_j + 2(v_b − v_a)`
//! (reflected twice). Other corners get single reflections only, which
//! is why the run images only planes and boxes whose faces lie on the
//! liquid's lattice and stands wall particles behind every other wall
//! (`super::MirrorWithWallLayer`).

use super::{Setting, TermInputs, WallModel, WallTerm};
use crate::eos::{Eos, EquationOfState};
use crate::forces::Fields;
use crate::forces::{OwnFields, PairGeometry, pair_momentum};
use crate::viscosity::{PairViscosity, Values, held_tensor_factor, morris_coefficient};
use crate::{Kernel, par};
use glam::DVec2;
use sph_boundary::{BoundarySurface, RigidMotion, Shape};
use sph_neighbors::{Domain, NeighborList};

/// Model 2's state: the mirror faces (a box's sides, a polygon's edges),
/// each with its wall and its rigid motion now, and the frames of the
/// particles within a support of a wall.
///
/// Each step the contact pass marks the particles near a wall
/// ([`MirrorModel::near_marks`]); [`WallModel::prepare`] then gives each
/// a slot and its frame to every face, and lists its images
/// ([`ImageList`]), which the term ([`MirrorGhosts`]) reads in every pass
/// of the evaluation.
#[derive(Debug, Clone, Default)]
pub struct MirrorModel {
    faces: Vec<(Shape, usize)>,
    motions: Vec<RigidMotion>,
    /// `frames[near[i] · faces + k]`: particle `i`'s frame to face `k`.
    frames: Vec<Frame>,
    /// Each particle's slot in `frames`, `u32::MAX` when it is farther
    /// than a support from every wall.
    near: Vec<u32>,
    /// The particles near a wall, by slot.
    near_list: Vec<u32>,
    /// Their images, listed once an evaluation for the passes to read.
    images: ImageList,
    /// `1/ν` of the laminar viscosity whose wall balance the no-slip
    /// images carry (zero: the odd reflection alone).
    inv_nu: f64,
}

impl MirrorModel {
    /// The faces of `walls`, in wall order, with their motions now.
    pub fn new(walls: &[BoundarySurface]) -> Self {
        Self::of_walls(walls, &vec![true; walls.len()])
    }

    /// The faces of the walls `k` with `serve[k]`, in wall order, with
    /// their motions now (the others are left to another model).
    pub fn of_walls(walls: &[BoundarySurface], serve: &[bool]) -> Self {
        let faces: Vec<(Shape, usize)> = walls
            .iter()
            .enumerate()
            .filter(|(k, _)| serve[*k])
            .flat_map(|(k, w)| w.shape.faces().into_iter().map(move |f| (f, k)))
            .collect();
        let motions = faces.iter().map(|f| walls[f.1].motion()).collect();
        Self {
            faces,
            motions,
            ..Self::default()
        }
    }

    /// The no-slip images carry the profile's curvature that the momentum
    /// balance at the wall implies for the laminar kinematic viscosity `nu`
    /// (m²/s): `v_j' = 2 v_w − v_j − (d_j²/ν) (g − a_w)_t`.
    pub fn with_laminar_viscosity(mut self, nu: f64) -> Self {
        self.inv_nu = 1.0 / nu;
        self
    }

    /// The faces, each with the index of its wall.
    pub fn faces(&self) -> &[(Shape, usize)] {
        &self.faces
    }
}

impl WallModel for MirrorModel {
    type Term<'a, K: Kernel + 'a, V: PairViscosity + 'a> = MirrorGhosts<'a, K, V>;

    fn near_marks(&mut self, n: usize) -> Option<&mut [u32]> {
        self.near.resize(n, u32::MAX);
        Some(&mut self.near)
    }

    fn walls_moved(&mut self, walls: &[BoundarySurface], _: &Domain) {
        for (m, f) in self.motions.iter_mut().zip(&self.faces) {
            *m = walls[f.1].motion();
        }
    }

    /// A slot for every particle marked near (among `candidates` only,
    /// ascending, when given: the rest are known to be far), its frame
    /// to every face, and its images.
    fn prepare(
        &mut self,
        walls: &[BoundarySurface],
        x: &[DVec2],
        support: f64,
        candidates: Option<&[u32]>,
        setting: Setting<'_>,
    ) {
        self.near_list.clear();
        match candidates {
            Some(c) => {
                for &i in c {
                    let slot = &mut self.near[i as usize];
                    if *slot != u32::MAX {
                        *slot = self.near_list.len() as u32;
                        self.near_list.push(i);
                    }
                }
            }
            None => {
                for (i, slot) in self.near.iter_mut().enumerate() {
                    if *slot != u32::MAX {
                        *slot = self.near_list.len() as u32;
                        self.near_list.push(i as u32);
                    }
                }
            }
        }
        let nf = self.faces.len();
        self.frames
            .resize(self.near_list.len() * nf, Frame::new(0.0, DVec2::ZERO, 0.0));
        let (near_list, faces) = (&self.near_list, &self.faces);
        par::for_each_mut(&mut self.frames, |s, fr| {
            let (i, (face, w)) = (near_list[s / nf] as usize, &faces[s % nf]);
            let proj = walls[*w].project_face(face, x[i]);
            *fr = Frame::new(proj.distance, proj.normal, support);
        });
        let source = ImageSource {
            list: setting.list,
            domain: setting.domain,
            x,
            frames: &self.frames,
            near: &self.near,
            motions: &self.motions,
            body_force: setting.body_force,
            support,
            inv_nu: self.inv_nu,
        };
        self.images.rebuild(&source, &self.near_list);
    }

    fn term<'a, K: Kernel, V: PairViscosity>(
        &'a self,
        t: TermInputs<'a, K, V>,
    ) -> MirrorGhosts<'a, K, V> {
        MirrorGhosts {
            kernel: t.kernel,
            viscosity: t.viscosity,
            m: t.m,
            near: &self.near,
            images: &self.images,
            eos: t.eos,
        }
    }

    /// A wall's force is the sum of its faces'.
    fn parts_of(&self, wall: usize) -> Vec<usize> {
        (0..self.faces.len())
            .filter(|&k| self.faces[k].1 == wall)
            .collect()
    }

    fn memory_bytes(&self) -> usize {
        use std::mem::size_of;
        self.frames.capacity() * size_of::<Frame>()
            + (self.near.capacity() + self.near_list.capacity()) * size_of::<u32>()
            + self.images.memory_bytes()
    }
}

/// One particle's distance and normal to one wall.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Frame {
    /// Signed distance `d` to the wall, clamped at 0 for a particle past it
    /// (its ghost then sits on the surface); [`Frame::FAR`] when the particle
    /// is a kernel support or more from the wall.
    pub d: f64,
    /// Unit normal into the fluid at the closest point.
    pub n: DVec2,
}

impl Frame {
    /// The distance marking a particle too far from the wall to matter.
    pub const FAR: f64 = f64::MAX;

    /// The frame of a particle at signed distance `distance` with normal
    /// `normal`, for a kernel of support radius `support`.
    #[inline]
    pub fn new(distance: f64, normal: DVec2, support: f64) -> Self {
        if distance < support {
            Self {
                d: distance.max(0.0),
                n: normal,
            }
        } else {
            Self {
                d: Self::FAR,
                n: DVec2::ZERO,
            }
        }
    }
}

/// Where the images come from: the fluid's neighbour list and positions,
/// the near particles' frames and the faces' motions, as
/// [`WallModel::prepare`] leaves them.
#[derive(Debug, Clone, Copy)]
pub struct ImageSource<'a> {
    /// Fluid neighbour list.
    pub list: &'a NeighborList,
    /// Domain (for minimum images).
    pub domain: &'a Domain,
    /// Fluid positions.
    pub x: &'a [DVec2],
    /// Frames to every face of the particles near a wall, by slot:
    /// `frames[near[i] · faces + w]`.
    pub frames: &'a [Frame],
    /// Each particle's slot in `frames`; `u32::MAX` for a particle farther
    /// than a support from every wall (its frames would all be far).
    pub near: &'a [u32],
    /// Each face's rigid motion (the length gives the face count).
    pub motions: &'a [RigidMotion],
    /// Body force per unit mass (for the ghosts' hydrostatic pressure).
    pub body_force: DVec2,
    /// The kernel's support radius.
    pub support: f64,
    /// `1/ν` for the no-slip images' curvature
    /// ([`MirrorModel::with_laminar_viscosity`]); zero for none.
    pub inv_nu: f64,
}

/// One image of a fluid particle `j` as particle `i` sees it.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Image {
    /// `r_ij' = x_i − x_j'`.
    r: DVec2,
    /// `(g − a_w)·(x_j' − x_j)`: the ghost's pressure is `p_j + ρ_j` times
    /// this.
    lift: f64,
    /// The image's velocity is `sign · v_j + offset`.
    sign: f64,
    /// See `sign`.
    offset: DVec2,
    /// The normals it is reflected across (the second zero for a single
    /// reflection), with their faces' velocities, for the free-slip
    /// velocity the continuity equation uses.
    normals: [(DVec2, DVec2); 2],
    /// The particle imaged.
    j: u32,
    /// The face it is attributed to (a corner's: its first face).
    face: u32,
}

impl Image {
    /// The image's velocity reflected free-slip: the normal part (relative
    /// to each face's motion) reversed, the tangential part kept.
    #[inline(always)]
    fn free_slip(&self, v: DVec2) -> DVec2 {
        let mut g = v;
        for (n, vw) in self.normals {
            g -= 2.0 * (g - vw).dot(n) * n;
        }
        g
    }

    /// The particle imaged.
    #[inline(always)]
    fn j(&self) -> usize {
        self.j as usize
    }
}

impl ImageSource<'_> {
    #[inline(always)]
    fn walls(&self) -> usize {
        self.motions.len()
    }

    /// Face `a`'s velocity at the foot of particle `j` (frame `fj`).
    #[inline(always)]
    fn velocity_at(&self, a: usize, j: usize, fj: Frame) -> DVec2 {
        let m = &self.motions[a];
        if m.angular_velocity == 0.0 {
            return m.velocity;
        }
        let foot = self.domain.min_image(self.x[j] - fj.d * fj.n - m.centre);
        m.velocity + m.angular_velocity * foot.perp()
    }

    /// `(g − a_w)·shift` for face `a`'s acceleration at `j`'s foot.
    #[inline(always)]
    fn lift(&self, a: usize, j: usize, fj: Frame, shift: DVec2) -> f64 {
        let m = &self.motions[a];
        if m.is_uniform() {
            return self.body_force.dot(shift);
        }
        let foot = self.domain.min_image(self.x[j] - fj.d * fj.n - m.centre);
        let acc = m.acceleration_at(m.centre + foot);
        (self.body_force - acc).dot(shift)
    }

    /// The curvature term of `j`'s no-slip image across face `a`,
    /// `−(d_j²/ν) (g − a_w)_t` at `j`'s foot (zero without a laminar
    /// viscosity).
    #[inline(always)]
    fn curvature(&self, a: usize, j: usize, fj: Frame) -> DVec2 {
        if self.inv_nu == 0.0 {
            return DVec2::ZERO;
        }
        let m = &self.motions[a];
        let mut forcing = self.body_force;
        if !m.is_uniform() {
            let foot = self.domain.min_image(self.x[j] - fj.d * fj.n - m.centre);
            forcing -= m.acceleration_at(m.centre + foot);
        }
        let tangential = forcing - forcing.dot(fj.n) * fj.n;
        -(fj.d * fj.d * self.inv_nu) * tangential
    }

    /// Particle `j`'s frame to face `a`.
    #[inline(always)]
    fn frame(&self, j: usize, a: usize) -> Frame {
        match self.near[j] {
            u32::MAX => Frame {
                d: Frame::FAR,
                n: DVec2::ZERO,
            },
            slot => self.frames[slot as usize * self.walls() + a],
        }
    }

    /// Calls `f` for each image within reach of `i` (its own included, as
    /// `j = i`): the reflection across each face near `i`, and across both
    /// faces of a right-angled corner near `i` (`|n_a · n_b| < 0.1`), which
    /// fills the quadrant two single reflections miss.
    fn images(&self, i: usize, mut f: impl FnMut(Image)) {
        let nw = self.walls();
        let slot = self.near[i];
        if slot == u32::MAX {
            return;
        }
        let fr = &self.frames[slot as usize * nw..(slot as usize + 1) * nw];
        let xi = self.x[i];
        for a in 0..nw {
            let fa = fr[a];
            if fa.d == Frame::FAR {
                continue;
            }
            let reach = self.support - fa.d;
            let one = |j: usize, rij: DVec2, fj: Frame| {
                let vw = self.velocity_at(a, j, fj);
                let shift = -2.0 * fj.d * fj.n;
                Image {
                    j: j as u32,
                    r: rij + 2.0 * fj.d * fj.n,
                    lift: self.lift(a, j, fj, shift),
                    sign: -1.0,
                    offset: 2.0 * vw + self.curvature(a, j, fj),
                    face: a as u32,
                    normals: [(fj.n, vw), (DVec2::ZERO, DVec2::ZERO)],
                }
            };
            f(one(i, DVec2::ZERO, fa));
            for &j in self.list.neighbors(i) {
                let j = j as usize;
                let fj = self.frame(j, a);
                if fj.d < reach {
                    f(one(j, self.domain.min_image(xi - self.x[j]), fj));
                }
            }
            for (b, &fb) in fr.iter().enumerate().skip(a + 1) {
                if fb.d == Frame::FAR || fa.n.dot(fb.n).abs() >= 0.1 {
                    continue;
                }
                let uniform = self.motions[a].is_uniform() && self.motions[b].is_uniform();
                let two = |j: usize, rij: DVec2, ja: Frame, jb: Frame| {
                    let (va, vb) = (self.velocity_at(a, j, ja), self.velocity_at(b, j, jb));
                    let shift = -2.0 * (ja.d * ja.n + jb.d * jb.n);
                    let lift = if uniform {
                        self.body_force.dot(shift)
                    } else {
                        self.lift(a, j, ja, -2.0 * ja.d * ja.n)
                            + self.lift(b, j, jb, -2.0 * jb.d * jb.n)
                    };
                    Image {
                        j: j as u32,
                        r: rij - shift,
                        lift,
                        sign: 1.0,
                        offset: 2.0 * (vb - va) + self.curvature(b, j, jb)
                            - self.curvature(a, j, ja),
                        face: a as u32,
                        normals: [(ja.n, va), (jb.n, vb)],
                    }
                };
                f(two(i, DVec2::ZERO, fa, fb));
                for &j in self.list.neighbors(i) {
                    let j = j as usize;
                    let (ja, jb) = (self.frame(j, a), self.frame(j, b));
                    if ja.d != Frame::FAR && jb.d != Frame::FAR {
                        f(two(j, self.domain.min_image(xi - self.x[j]), ja, jb));
                    }
                }
            }
        }
    }
}

/// Slots per piece of an [`ImageList`], the pieces listed in parallel.
const SLOTS_PER_PIECE: usize = 32;

/// The images of every particle near a wall, listed once an evaluation
/// (the positions do not change between its passes) and read by each
/// pass: the density or continuity sum, the momentum sum, an implicit
/// solve's rows, the walls' loads.
#[derive(Debug, Clone, Default)]
pub struct ImageList {
    /// Slots `p · SLOTS_PER_PIECE ..` of piece `p`.
    pieces: Vec<ImagePiece>,
}

/// The images of [`SLOTS_PER_PIECE`] consecutive slots, and where each
/// slot's begin.
#[derive(Debug, Clone, Default)]
struct ImagePiece {
    /// Slot `k`'s images are `images[starts[k]..starts[k + 1]]`.
    starts: Vec<u32>,
    images: Vec<Image>,
}

impl ImageList {
    /// Lists the images of the particles `near_list` (by slot, as
    /// `source.near` numbers them), each in the order
    /// [`ImageSource`] finds them.
    pub fn rebuild(&mut self, source: &ImageSource<'_>, near_list: &[u32]) {
        let pieces = near_list.len().div_ceil(SLOTS_PER_PIECE);
        self.pieces.resize_with(pieces, ImagePiece::default);
        par::for_each_piece_mut(&mut self.pieces, |p, piece| {
            piece.starts.clear();
            piece.images.clear();
            piece.starts.push(0);
            let slots =
                &near_list[p * SLOTS_PER_PIECE..near_list.len().min((p + 1) * SLOTS_PER_PIECE)];
            for &i in slots {
                source.images(i as usize, |g| piece.images.push(g));
                piece.starts.push(piece.images.len() as u32);
            }
        });
    }

    /// The images of the particle in slot `slot`.
    #[inline(always)]
    fn of_slot(&self, slot: u32) -> &[Image] {
        let (p, k) = (
            slot as usize / SLOTS_PER_PIECE,
            slot as usize % SLOTS_PER_PIECE,
        );
        let piece = &self.pieces[p];
        &piece.images[piece.starts[k] as usize..piece.starts[k + 1] as usize]
    }

    /// Bytes held.
    pub fn memory_bytes(&self) -> usize {
        use std::mem::size_of;
        self.pieces
            .iter()
            .map(|p| {
                p.starts.capacity() * size_of::<u32>() + p.images.capacity() * size_of::<Image>()
            })
            .sum::<usize>()
            + self.pieces.capacity() * size_of::<ImagePiece>()
    }
}

/// The mirror-ghost wall term: the pair terms of the images an
/// [`ImageList`] holds.
pub struct MirrorGhosts<'a, K, V> {
    /// Smoothing kernel.
    pub kernel: &'a K,
    /// The viscous pair term the fluid uses.
    pub viscosity: &'a V,
    /// Fluid masses.
    pub m: &'a [f64],
    /// Each particle's slot in `images`; `u32::MAX` for a particle farther
    /// than a support from every wall (it has no images).
    pub near: &'a [u32],
    /// The near particles' images, by slot.
    pub images: &'a ImageList,
    /// The equation of state (the ghost density at the corrected pressure).
    pub eos: &'a Eos,
}

impl<K: Kernel, V: PairViscosity> MirrorGhosts<'_, K, V> {
    /// Particle `i`'s images (none when it is far from every wall).
    #[inline(always)]
    fn images(&self, i: usize) -> &[Image] {
        match self.near[i] {
            u32::MAX => &[],
            slot => self.images.of_slot(slot),
        }
    }
}

impl<K: Kernel, V: PairViscosity> WallTerm for MirrorGhosts<'_, K, V> {
    fn stand_ins(&self, i: usize, liquid: &super::Liquid<'_>, f: &mut dyn FnMut(super::StandIn)) {
        for g in self.images(i) {
            let j = g.j();
            let rho = liquid.rho[j];
            // p_j' = p_j + ρ_j (g − a_w)·(x_j' − x_j), as in the momentum sum.
            let dp = rho * g.lift;
            f(super::StandIn {
                r: g.r,
                volume: liquid.volume[j],
                v: liquid.v.map_or(DVec2::ZERO, |v| g.sign * v[j] + g.offset),
                rho: if dp == 0.0 {
                    rho
                } else {
                    self.eos.density(self.eos.pressure(rho) + dp)
                },
            });
        }
    }

    fn fills_walls(&self) -> bool {
        true
    }

    #[inline]
    fn density(&self, i: usize) -> f64 {
        let mut s = 0.0;
        for g in self.images(i) {
            s += self.m[g.j()] * self.kernel.w(g.r.length());
        }
        s
    }

    #[inline]
    fn continuity(&self, i: usize, v: &[DVec2]) -> f64 {
        let mut s = 0.0;
        let vi = v[i];
        for g in self.images(i) {
            // The wall's motion, as in Adami et al. (2012): only the normal
            // velocity is mirrored, so tangential flow past a wall does not
            // feed the density (with the no-slip image it would, wherever
            // the neighbours are not symmetric along the wall).
            let ghost_v = g.free_slip(v[g.j()]);
            s += self.m[g.j()] * (vi - ghost_v).dot(self.kernel.grad(g.r, g.r.length()));
        }
        s
    }

    #[inline]
    fn accel(&self, i: usize, f: &Fields<'_>, only: Option<usize>) -> DVec2 {
        let vi = f.v[i];
        let pri = f.pr2[i];
        let own = OwnFields::of(f, i);
        let (mut ax, mut ay) = (0.0, 0.0);
        for g in self.images(i) {
            if only.is_some_and(|o| o != g.face as usize) {
                continue;
            }
            let j = g.j();
            // p_j' = p_j + ρ_j (g − a_w)·(x_j' − x_j).
            let dp = f.rho[j] * g.lift;
            let (rho_g, inv_rho_g, pr2_g, c_g) = if dp == 0.0 {
                (f.rho[j], f.inv_rho[j], f.pr2[j], f.c[j])
            } else {
                let p = f.pr2[j] * f.rho[j] * f.rho[j] + dp;
                let rho = self.eos.density(p);
                let inv = 1.0 / rho;
                (rho, inv, p * inv * inv, self.eos.sound_speed(rho))
            };
            let vij = vi - (g.sign * f.v[j] + g.offset);
            let (tx, ty) = pair_momentum(
                self.viscosity,
                &PairGeometry::new(self.kernel, g.r.x, g.r.y),
                (vij.x, vij.y),
                pri + pr2_g,
                f.m[j],
                &own,
                Values {
                    rho: rho_g,
                    inv_rho: inv_rho_g,
                    c: c_g,
                    lap: own.lap,
                },
            );
            ax += tx;
            ay += ty;
        }
        DVec2::new(ax, ay)
    }

    fn laminar_row(
        &self,
        i: usize,
        f: &Fields<'_>,
        nu: f64,
        off: &mut dyn FnMut(usize, f64),
    ) -> (f64, DVec2) {
        let (mut diag, mut c) = (0.0, DVec2::ZERO);
        for g in self.images(i) {
            let fij = PairGeometry::new(self.kernel, g.r.x, g.r.y).f;
            let dp = f.rho[g.j()] * g.lift;
            let inv_rho_g = if dp == 0.0 {
                f.inv_rho[g.j()]
            } else {
                let p = f.pr2[g.j()] * f.rho[g.j()] * f.rho[g.j()] + dp;
                1.0 / self.eos.density(p)
            };
            // K (v_i − (s v_j + o)), Morris's coefficient K.
            let k = morris_coefficient(f.m[g.j()], nu, f.inv_rho[i], inv_rho_g, fij)
                * held_tensor_factor(f.lap, i, None, g.r);
            diag += k;
            off(g.j(), -g.sign * k);
            c -= k * g.offset;
        }
        (diag, c)
    }
}
