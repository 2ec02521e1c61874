//! Wall models 2 and 3 on a lattice beside a flat wall: what they add must
//! make a wall-adjacent particle see exactly what it would see inside an
//! unbounded lattice continued through the wall.
#![allow(clippy::needless_range_loop)]

use glam::DVec2;
use sph_boundary::RigidMotion;
use sph_core::density::summation_at;
use sph_core::forces::{Fields, particle_accel};
use sph_core::shifting::{Concentration, Law, Volumes, concentration};
use sph_core::walls::{
    AdamiDummies, DummyParticles, Frame, ImageList, ImageSource, Liquid, MirrorGhosts, NoWall,
    StandIn, WallTerm,
};
use sph_core::{CubicSpline, Domain, Eos, EquationOfState, Kernel, Laminar, NeighborList, Tait};
use sph_neighbors::{NeighborSearch, UniformGrid};

const NX: usize = 20;
const DX: f64 = 0.05;
const RHO0: f64 = 1000.0;

/// Lattice rows `j0..j1` at `y = (j + 1/2) dx`, periodic in x over 1.
fn rows(j0: i32, j1: i32) -> Vec<DVec2> {
    let mut x = Vec::new();
    for j in j0..j1 {
        for i in 0..NX {
            x.push(DVec2::new((i as f64 + 0.5) * DX, (j as f64 + 0.5) * DX));
        }
    }
    x
}

struct Setup {
    kernel: CubicSpline,
    domain: Domain,
    eos: Eos,
    /// Fluid rows 0..12 above the wall y = 0.
    x: Vec<DVec2>,
    list: NeighborList,
    /// The same rows with 4 more rows below (the unbounded reference).
    x_full: Vec<DVec2>,
    list_full: NeighborList,
    /// Rows below the wall in `x_full` come first.
    below: usize,
}

fn setup() -> Setup {
    let kernel = CubicSpline::new(1.3 * DX);
    let domain = Domain::new(DVec2::new(0.0, -1.0), DVec2::new(1.0, 2.0), [true, false]);
    let x = rows(0, 12);
    let x_full = rows(-4, 12);
    let mut list = NeighborList::default();
    let mut list_full = NeighborList::default();
    UniformGrid::default()
        .build(&x, kernel.support(), &domain, &mut list)
        .unwrap();
    UniformGrid::default()
        .build(&x_full, kernel.support(), &domain, &mut list_full)
        .unwrap();
    Setup {
        kernel,
        domain,
        eos: Eos::Tait(Tait {
            rho0: RHO0,
            // Stiff enough that ρ0 g H changes the density by 6e-6 only.
            c0: 1000.0,
            gamma: 7.0,
            background: 0.0,
        }),
        x,
        list,
        x_full,
        list_full,
        below: 4 * NX,
    }
}

/// The images of the particles `source.near` marks near a wall.
fn image_list(source: ImageSource<'_>) -> ImageList {
    let near_list: Vec<u32> = (0..source.near.len() as u32)
        .filter(|&i| source.near[i as usize] != u32::MAX)
        .collect();
    let mut images = ImageList::default();
    images.rebuild(&source, &near_list);
    images
}

/// Frames of the fluid to the wall y = 0 (normal +y).
fn frames(s: &Setup) -> Vec<Frame> {
    s.x.iter()
        .map(|p| Frame::new(p.y, DVec2::Y, s.kernel.support()))
        .collect()
}

/// The fluid's fields at positions `x` with pressure `p(x)` (the density
/// from the equation of state) and velocity `v(x)`, lattice-cell masses.
struct State {
    x: Vec<DVec2>,
    v: Vec<DVec2>,
    rho: Vec<f64>,
    inv_rho: Vec<f64>,
    pr2: Vec<f64>,
    c: Vec<f64>,
    m: Vec<f64>,
}

impl State {
    fn new(eos: &Eos, x: &[DVec2], p: impl Fn(DVec2) -> f64, v: impl Fn(DVec2) -> DVec2) -> Self {
        let p: Vec<f64> = x.iter().map(|&q| p(q)).collect();
        let rho: Vec<f64> = p.iter().map(|&p| eos.density(p)).collect();
        let inv_rho: Vec<f64> = rho.iter().map(|r| 1.0 / r).collect();
        Self {
            x: x.to_vec(),
            v: x.iter().map(|&q| v(q)).collect(),
            c: rho.iter().map(|&r| eos.sound_speed(r)).collect(),
            pr2: p.iter().zip(&inv_rho).map(|(p, i)| p * i * i).collect(),
            m: vec![RHO0 * DX * DX; x.len()],
            rho,
            inv_rho,
        }
    }

    fn fields(&self) -> Fields<'_> {
        Fields {
            x: &self.x,
            v: &self.v,
            rho: &self.rho,
            inv_rho: &self.inv_rho,
            pr2: &self.pr2,
            c: &self.c,
            m: &self.m,
            lap: [&[], &[], &[]],
        }
    }
}

/// Dummy particles filling 3 rows below the wall (a support is 2.6 dx).
fn dummies(s: &Setup) -> DummyParticles {
    dummies_beside(s, &s.x)
}

/// The same wall particles, listed against the fluid positions `x`.
fn dummies_beside(s: &Setup, x: &[DVec2]) -> DummyParticles {
    let pts: Vec<(DVec2, usize)> = rows(-3, 0).into_iter().map(|p| (p, 0)).collect();
    let mut d = DummyParticles::new(&pts, DX * DX, &s.eos);
    let mut all = x.to_vec();
    all.extend_from_slice(&d.x);
    let mut whole = NeighborList::default();
    UniformGrid::default()
        .build(&all, s.kernel.support(), &s.domain, &mut whole)
        .unwrap();
    let mut ff = NeighborList::default();
    whole.split_into(x.len(), &mut ff, &mut d.fluid_to_wall, &mut d.wall_to_fluid);
    let mut fluid = NeighborList::default();
    UniformGrid::default()
        .build(x, s.kernel.support(), &s.domain, &mut fluid)
        .unwrap();
    assert_eq!(ff, fluid);
    d
}

#[test]
fn ghosts_and_dummies_complete_the_summation_density() {
    let s = setup();
    let m = vec![RHO0 * DX * DX; s.x.len()];
    let m_full = vec![RHO0 * DX * DX; s.x_full.len()];
    let fr = frames(&s);
    let near: Vec<u32> = (0..s.x.len() as u32).collect();
    let wv = [RigidMotion::default()];
    let images = image_list(ImageSource {
        list: &s.list,
        domain: &s.domain,
        x: &s.x,
        frames: &fr,
        near: &near,
        motions: &wv,
        body_force: DVec2::ZERO,
        support: s.kernel.support(),
        inv_nu: 0.0,
    });
    let mirror = MirrorGhosts {
        kernel: &s.kernel,
        viscosity: &Laminar::new(1e-6),
        m: &m,
        near: &near,
        images: &images,
        eos: &s.eos,
    };
    let d = dummies(&s);
    let dummy = AdamiDummies {
        kernel: &s.kernel,
        viscosity: &Laminar::new(1e-6),
        domain: &s.domain,
        x: &s.x,
        dummies: &d,
    };
    for i in 0..4 * NX {
        let want = summation_at(
            &s.kernel,
            &s.list_full,
            &s.domain,
            &s.x_full,
            &m_full,
            s.below + i,
        );
        let bare = summation_at(&s.kernel, &s.list, &s.domain, &s.x, &m, i);
        let ghost = bare + mirror.density(i);
        let wall = bare + dummy.density(i);
        assert!(
            (ghost - want).abs() < 1e-12 * want,
            "row {}: {ghost} vs {want}",
            i / NX
        );
        assert!(
            (wall - want).abs() < 1e-12 * want,
            "row {}: {wall} vs {want}",
            i / NX
        );
        if i < NX {
            // Model 1 leaves the first row short of its support.
            assert!(bare < 0.9 * want);
        }
    }
}

#[test]
fn mirror_ghosts_continue_a_hydrostatic_pressure_and_a_shear_flow() {
    // Pressure p = ρ0 g (H − y) under gravity, and the linear shear flow
    // u = A y of a Couette gap: the ghosts continue both (pressure by the
    // ρ_j g·(x' − x) correction, exact but for ρ_j ≠ ρ0 by 6e-6; velocity
    // by 2 v_w − v, exactly), so the first rows feel what the same rows
    // feel inside the unbounded lattice.
    let s = setup();
    let g = DVec2::new(0.0, -9.81);
    let (h_top, a_shear) = (0.6, 0.3);
    let state = |x: &[DVec2]| {
        State::new(
            &s.eos,
            x,
            |q| RHO0 * 9.81 * (h_top - q.y),
            |q| DVec2::new(a_shear * q.y, 0.0),
        )
    };
    let (bounded, full) = (state(&s.x), state(&s.x_full));
    let (f, f_full) = (bounded.fields(), full.fields());
    let m = &bounded.m;
    let visc = Laminar::new(1e-3);
    let fr = frames(&s);
    let near: Vec<u32> = (0..s.x.len() as u32).collect();
    let wv = [RigidMotion::default()];
    let images = image_list(ImageSource {
        list: &s.list,
        domain: &s.domain,
        x: &s.x,
        frames: &fr,
        near: &near,
        motions: &wv,
        body_force: g,
        support: s.kernel.support(),
        inv_nu: 0.0,
    });
    let mirror = MirrorGhosts {
        kernel: &s.kernel,
        viscosity: &visc,
        m,
        near: &near,
        images: &images,
        eos: &s.eos,
    };
    for i in 0..3 * NX {
        let want = particle_accel(
            &s.kernel,
            &visc,
            &s.list_full,
            &s.domain,
            &f_full,
            s.below + i,
        );
        let got =
            particle_accel(&s.kernel, &visc, &s.list, &s.domain, &f, i) + mirror.accel(i, &f, None);
        // Equal but for the ghosts' density (ρ_j instead of ρ0, 6e-6).
        assert!(
            (got - want).length() < 1e-4 * 9.81,
            "row {}: {got} vs {want}",
            i / NX
        );
        // And it holds the liquid up against gravity to the lattice's
        // accuracy (0.5% at h = 1.3 dx).
        assert!((got.y - 9.81).abs() < 0.05 * 9.81, "row {}: {got}", i / NX);
        assert_eq!(mirror.accel(i, &f, Some(1)), DVec2::ZERO);
    }
}

#[test]
fn mirror_ghosts_continue_a_poiseuille_parabola() {
    // The steady channel profile u = (g/2ν) y (H − y) under a body force g
    // along the wall: at the wall ν ∂²u/∂y² = −g, so the profile continues
    // behind it as −u(s) − (g/ν) s², which the images give with the wall
    // balance's curvature (and not without it). The first rows then feel
    // what the same rows feel inside the unbounded lattice carrying the
    // continued parabola, and the viscous force balances g.
    let s = setup();
    let (nu, g, h_top) = (1e-3, 1e-2, 0.6);
    let body = DVec2::new(g, 0.0);
    let visc = Laminar::new(nu);
    // At rest under no pressure: the density is ρ0 throughout.
    let state = |x: &[DVec2]| {
        State::new(
            &s.eos,
            x,
            |_| 0.0,
            |q| DVec2::new(g / (2.0 * nu) * q.y * (h_top - q.y), 0.0),
        )
    };
    let (bounded, full) = (state(&s.x), state(&s.x_full));
    let (f, f_full) = (bounded.fields(), full.fields());
    let m = &bounded.m;
    let fr = frames(&s);
    let near: Vec<u32> = (0..s.x.len() as u32).collect();
    let wv = [RigidMotion::default()];
    let accel_with = |inv_nu: f64, i: usize| {
        let images = image_list(ImageSource {
            list: &s.list,
            domain: &s.domain,
            x: &s.x,
            frames: &fr,
            near: &near,
            motions: &wv,
            body_force: body,
            support: s.kernel.support(),
            inv_nu,
        });
        let mirror = MirrorGhosts {
            kernel: &s.kernel,
            viscosity: &visc,
            m,
            near: &near,
            images: &images,
            eos: &s.eos,
        };
        particle_accel(&s.kernel, &visc, &s.list, &s.domain, &f, i) + mirror.accel(i, &f, None)
    };
    for i in 0..3 * NX {
        let want = particle_accel(
            &s.kernel,
            &visc,
            &s.list_full,
            &s.domain,
            &f_full,
            s.below + i,
        );
        let got = accel_with(1.0 / nu, i);
        assert!(
            (got - want).length() < 1e-12 * g,
            "row {}: {got} vs {want}",
            i / NX
        );
        // The lattice's Laplacian of a parabola is exact to its sum's
        // accuracy (0.5% at h = 1.3 dx): the viscous force balances g.
        assert!((got.x + g).abs() < 0.05 * g, "row {}: {got}", i / NX);
        if i < NX {
            // The odd reflection alone misses the parabola's curvature
            // behind the wall: the first row's force is off by more than
            // a tenth of g.
            let odd = accel_with(0.0, i);
            assert!((odd.x + g).abs() > 0.1 * g, "row 0: {odd}");
        }
    }
}

#[test]
fn dummy_extrapolation_gives_no_slip_and_the_hydrostatic_wall_pressure() {
    // Fluid at rest under gravity with p = ρ0 g (H − y): the wall particles
    // take the pressure the fluid's would continue to (Adami et al. eq. 27),
    // to the Shepard interpolation's accuracy; a fluid moving at speed U
    // along the wall gives them velocity −U (no slip at the wall).
    let s = setup();
    let mut d = dummies(&s);
    let g = DVec2::new(0.0, -9.81);
    let p: Vec<f64> = s.x.iter().map(|q| RHO0 * 9.81 * (0.6 - q.y)).collect();
    let rho = vec![RHO0; s.x.len()];
    let pr2: Vec<f64> = p.iter().map(|p| p / (RHO0 * RHO0)).collect();
    let v = vec![DVec2::new(0.2, 0.0); s.x.len()];
    sph_core::walls::extrapolate_dummies(
        &s.kernel,
        &mut d,
        &s.domain,
        (&s.x, &v, &rho, &pr2),
        g,
        &s.eos,
    );
    for (b, st) in d.state.iter().enumerate() {
        if d.wall_to_fluid.neighbors(b).is_empty() {
            continue;
        }
        let want = RHO0 * 9.81 * (0.6 - d.x[b].y);
        let got = st.pr2 * st.rho * st.rho;
        assert!(
            (got - want).abs() < 1e-9 * want,
            "wall particle {b}: {got} vs {want}"
        );
        assert!((st.v_ghost - DVec2::new(-0.2, 0.0)).length() < 1e-12);
    }
}

#[test]
fn corner_images_complete_the_density_in_a_right_angled_corner() {
    // The quadrant x, y > 0 beside the faces x = 0 and y = 0: single and
    // double reflections together give every particle, the corner ones
    // included, the density of the unbounded lattice.
    let kernel = CubicSpline::new(1.3 * DX);
    let domain = Domain::new(DVec2::splat(-1.0), DVec2::splat(1.0), [false, false]);
    let grid = |lo: i32| {
        let mut x = Vec::new();
        for j in lo..8 {
            for i in lo..8 {
                x.push(DVec2::new((i as f64 + 0.5) * DX, (j as f64 + 0.5) * DX));
            }
        }
        x
    };
    let x = grid(0);
    let x_full = grid(-4);
    let build = |x: &[DVec2]| {
        let mut l = NeighborList::default();
        UniformGrid::default()
            .build(x, kernel.support(), &domain, &mut l)
            .unwrap();
        l
    };
    let (list, list_full) = (build(&x), build(&x_full));
    let m = vec![RHO0 * DX * DX; x.len()];
    let m_full = vec![RHO0 * DX * DX; x_full.len()];
    let frames: Vec<Frame> = x
        .iter()
        .flat_map(|p| {
            [
                Frame::new(p.y, DVec2::Y, kernel.support()),
                Frame::new(p.x, DVec2::X, kernel.support()),
            ]
        })
        .collect();
    let near: Vec<u32> = (0..x.len() as u32).collect();
    let wv = [RigidMotion::default(); 2];
    let eos = Eos::Tait(Tait {
        rho0: RHO0,
        c0: 10.0,
        gamma: 7.0,
        background: 0.0,
    });
    let images = image_list(ImageSource {
        list: &list,
        domain: &domain,
        x: &x,
        frames: &frames,
        near: &near,
        motions: &wv,
        body_force: DVec2::ZERO,
        support: kernel.support(),
        inv_nu: 0.0,
    });
    let mirror = MirrorGhosts {
        kernel: &kernel,
        viscosity: &Laminar::new(1e-6),
        m: &m,
        near: &near,
        images: &images,
        eos: &eos,
    };
    let full_index = |i: usize| {
        let (a, b) = (i % 8, i / 8);
        (b + 4) * 12 + (a + 4)
    };
    for i in 0..x.len() {
        let want = summation_at(
            &kernel,
            &list_full,
            &domain,
            &x_full,
            &m_full,
            full_index(i),
        );
        let got = summation_at(&kernel, &list, &domain, &x, &m, i) + mirror.density(i);
        assert!(
            (got - want).abs() < 1e-12 * want,
            "particle {i} at {}: {got} vs {want}",
            x[i]
        );
    }
}

#[test]
fn dummy_ghosts_continue_a_shear_flow_behind_a_wall_off_the_lattice() {
    // The wall y = 0.15 dx sits between lattice rows, so the fluid's first
    // row is 0.35 dx above it and the wall particles' rows 0.65, 1.65 and
    // 2.65 dx below. A shear u = γ (y − y_w) then has its no-slip point on
    // the surface only if each ghost continues the line to its own depth:
    // v_b = −γ d_b, exactly (the Shepard mean of a linear field is its value
    // at the weighted centroid, whose height the lever divides by).
    use sph_boundary::{BoundarySurface, Contact, ContactSpec, HalfPlane, Shape};
    let s = setup();
    let mut d = dummies(&s);
    let y_w = 0.15 * DX;
    let wall = BoundarySurface::fixed(
        Shape::HalfPlane(HalfPlane::new(DVec2::new(0.0, y_w), DVec2::Y)),
        Contact::new(ContactSpec::Stiffness { k_s: 1.0, b_s: 0.0 }, 1.0),
    );
    d.place(std::slice::from_ref(&wall), &s.domain);
    let gamma = 3.0;
    let v: Vec<DVec2> =
        s.x.iter()
            .map(|q| DVec2::new(gamma * (q.y - y_w), 0.0))
            .collect();
    let rho = vec![RHO0; s.x.len()];
    let pr2 = vec![0.0; s.x.len()];
    sph_core::walls::extrapolate_dummies(
        &s.kernel,
        &mut d,
        &s.domain,
        (&s.x, &v, &rho, &pr2),
        DVec2::ZERO,
        &s.eos,
    );
    let mut checked = 0;
    for (b, st) in d.state.iter().enumerate() {
        if d.wall_to_fluid.neighbors(b).is_empty() {
            continue;
        }
        let want = gamma * (d.x[b].y - y_w);
        assert!(
            (st.v_ghost.x - want).abs() < 1e-12 * gamma * DX && st.v_ghost.y.abs() < 1e-12,
            "wall particle {b} at depth {}: {} vs {want}",
            y_w - d.x[b].y,
            st.v_ghost.x
        );
        checked += 1;
    }
    // Two rows of wall particles reach the fluid (a support is 2.6 dx).
    assert_eq!(checked, 2 * NX);
}

#[test]
fn dummy_ghosts_continue_a_poiseuille_parabola_behind_a_wall_off_the_lattice() {
    // The same wall off the lattice (y = 0.15 dx) under a body force g
    // along it: the channel's parabola u = (g/2ν) s (H − s), s = y − y_w,
    // continues behind the wall as itself, and the wall particles carry it
    // to their depths exactly once the extrapolation takes the wall
    // balance's curvature ∂²u/∂s² = −g/ν (the Shepard mean of a quadratic
    // is its value at the centroid plus the curvature times the heights'
    // second moment). The linear extrapolation alone misses it.
    use sph_boundary::{BoundarySurface, Contact, ContactSpec, HalfPlane, Shape};
    let s = setup();
    let (nu, g, h) = (1e-3, 1e-2, 0.6);
    let y_w = 0.15 * DX;
    let wall = BoundarySurface::fixed(
        Shape::HalfPlane(HalfPlane::new(DVec2::new(0.0, y_w), DVec2::Y)),
        Contact::new(ContactSpec::Stiffness { k_s: 1.0, b_s: 0.0 }, 1.0),
    );
    let u = |y: f64| g / (2.0 * nu) * (y - y_w) * (h - (y - y_w));
    let v: Vec<DVec2> = s.x.iter().map(|q| DVec2::new(u(q.y), 0.0)).collect();
    let rho = vec![RHO0; s.x.len()];
    let pr2 = vec![0.0; s.x.len()];
    let ghosts = |inv_nu: f64| {
        let mut d = dummies(&s);
        d.inv_nu = inv_nu;
        d.place(std::slice::from_ref(&wall), &s.domain);
        sph_core::walls::extrapolate_dummies(
            &s.kernel,
            &mut d,
            &s.domain,
            (&s.x, &v, &rho, &pr2),
            DVec2::new(g, 0.0),
            &s.eos,
        );
        d
    };
    let (d, linear) = (ghosts(1.0 / nu), ghosts(0.0));
    let scale = u(y_w + DX);
    let mut checked = 0;
    for (b, st) in d.state.iter().enumerate() {
        if d.wall_to_fluid.neighbors(b).is_empty() {
            continue;
        }
        let want = u(d.x[b].y);
        assert!(
            (st.v_ghost.x - want).abs() < 1e-10 * scale && st.v_ghost.y.abs() < 1e-12,
            "wall particle {b} at depth {}: {} vs {want}",
            y_w - d.x[b].y,
            st.v_ghost.x
        );
        // Without the curvature the ghost misses c d (d + ⟨s²⟩/h̄), more
        // than c d² (c = g/2ν).
        let depth = y_w - d.x[b].y;
        let missed = (linear.state[b].v_ghost.x - want).abs();
        assert!(
            missed > g / (2.0 * nu) * depth * depth,
            "wall particle {b}: {missed}"
        );
        checked += 1;
    }
    assert_eq!(checked, 2 * NX);
}

/// The background pressure's shift sums (`sph_core::shifting`) of the
/// fluid rows `x` beside the wall y = 0 at rest, moving with the shear
/// `v = (γ y, 0)`: with the mirror images and with the dummy particles as
/// the wall's stand-ins, and with none.
fn shift_sums(s: &Setup, x: &[DVec2], gamma: f64) -> [Vec<Concentration>; 3] {
    let mut list = NeighborList::default();
    UniformGrid::default()
        .build(x, s.kernel.support(), &s.domain, &mut list)
        .unwrap();
    let m = vec![RHO0 * DX * DX; x.len()];
    let rho = vec![RHO0; x.len()];
    let v: Vec<DVec2> = x.iter().map(|p| DVec2::new(gamma * p.y, 0.0)).collect();
    let fr: Vec<Frame> = x
        .iter()
        .map(|p| Frame::new(p.y, DVec2::Y, s.kernel.support()))
        .collect();
    let near: Vec<u32> = (0..x.len() as u32).collect();
    let wv = [RigidMotion::default()];
    let images = image_list(ImageSource {
        list: &list,
        domain: &s.domain,
        x,
        frames: &fr,
        near: &near,
        motions: &wv,
        body_force: DVec2::ZERO,
        support: s.kernel.support(),
        inv_nu: 0.0,
    });
    let mirror = MirrorGhosts {
        kernel: &s.kernel,
        viscosity: &Laminar::new(1e-6),
        m: &m,
        near: &near,
        images: &images,
        eos: &s.eos,
    };
    let mut d = dummies_beside(s, x);
    // The no-slip ghost velocity the extrapolation gives a linear shear
    // (`dummy_extrapolation_gives_no_slip_and_the_hydrostatic_wall_pressure`).
    for b in 0..d.len() {
        d.state[b].v_ghost = DVec2::new(gamma * d.x[b].y, 0.0);
    }
    let dummy = AdamiDummies {
        kernel: &s.kernel,
        viscosity: &Laminar::new(1e-6),
        domain: &s.domain,
        x,
        dummies: &d,
    };
    assert!(mirror.fills_walls() && dummy.fills_walls() && !NoWall.fills_walls());
    let vols = Volumes {
        x,
        m: &m,
        rho: &rho,
        v: Some(&v),
        density_gradient: true,
    };
    let sums = |wall: &dyn WallTerm| {
        let mut out = Vec::new();
        let law = Law::Background { pressure: 1.0 };
        concentration(
            &s.kernel,
            &list,
            &s.domain,
            vols,
            wall,
            (&law, DX),
            &mut out,
        );
        out
    };
    let dummy_sums = sums(&dummy);
    // The wall particles taken four at a time in their rows give the sums
    // of the same stand-ins handed over one by one, bit for bit.
    assert!(
        dummy
            .stand_in_rows(&Liquid {
                volume: &[],
                rho: &[],
                v: None
            })
            .is_some()
    );
    assert_eq!(dummy_sums, sums(&OneByOne(&dummy)));
    [sums(&mirror), dummy_sums, sums(&NoWall)]
}

/// A wall term that hands over its stand-ins one by one only (no rows of
/// them), to compare the two ways a pass can take them.
struct OneByOne<'a>(&'a dyn WallTerm);

impl WallTerm for OneByOne<'_> {
    fn density(&self, i: usize) -> f64 {
        self.0.density(i)
    }
    fn continuity(&self, i: usize, v: &[DVec2]) -> f64 {
        self.0.continuity(i, v)
    }
    fn accel(&self, i: usize, f: &Fields<'_>, only: Option<usize>) -> DVec2 {
        self.0.accel(i, f, only)
    }
    fn stand_ins(&self, i: usize, liquid: &Liquid<'_>, f: &mut dyn FnMut(StandIn)) {
        self.0.stand_ins(i, liquid, f)
    }
    fn fills_walls(&self) -> bool {
        self.0.fills_walls()
    }
}

#[test]
fn the_shift_sees_the_wall_through_its_stand_ins() {
    let s = setup();
    let gamma = 3.0;
    // The scale of one neighbour's weight, `2 V² |∇W|` at a spacing.
    let scale = 2.0 * DX.powi(4) * s.kernel.grad(DVec2::new(DX, 0.0), DX).length();
    // On the lattice the stand-ins complete the sum: no shift in any row,
    // where the fluid alone would push the first rows into the wall
    // (`δr ∝ −Σ`); and the shear's gradient is the unbounded lattice's.
    let [mirror, dummy, bare] = shift_sums(&s, &s.x, gamma);
    // The unbounded lattice, without stand-ins.
    let [.., full] = shift_sums(&s, &s.x_full, gamma);
    for i in 0..4 * NX {
        let want = full[s.below + i].grad_v[0];
        for got in [&mirror[i], &dummy[i]] {
            assert!(got.pair.length() < 1e-12 * scale, "{}", got.pair);
            assert!(
                (got.grad_v[0] - want).length() < 1e-9 * gamma,
                "{} vs {want}",
                got.grad_v[0]
            );
            assert!((got.c - full[s.below + i].c).abs() < 1e-12);
        }
    }
    assert!(bare[0].pair.y > 0.5 * scale);
    assert!((bare[0].grad_v[0].y - full[s.below].grad_v[0].y).abs() > 0.1 * gamma);
    // The first row lifted to 0.7 dx from the wall is pushed back towards
    // it, to the half spacing its lattice gives it, under both models.
    let mut x = s.x.clone();
    for p in x.iter_mut().take(NX) {
        p.y += 0.2 * DX;
    }
    let [mirror, dummy, _] = shift_sums(&s, &x, gamma);
    for i in 0..NX {
        for got in [mirror[i].pair, dummy[i].pair] {
            assert!(got.y > 0.05 * scale && got.x.abs() < 1e-12 * scale, "{got}");
        }
    }
}
