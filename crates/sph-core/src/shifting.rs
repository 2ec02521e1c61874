//! Particle shifting: regularisation of the particle distribution, by one
//! of two laws ([`Law`]).
//!
//! Particles that follow a sheared or straining flow exactly gather along
//! its streamlines and open gaps elsewhere (the stagnation points of a
//! vortex, a lid's corners), and the SPH operators lose accuracy on the
//! disordered set. Shifting moves each particle, before its step's drift,
//! down the gradient of the particle concentration `C_i = Σ_j V_j W_ij`.
//!
//! - **Fickian** (Lind, Xu, Stansby & Rogers 2012, with the velocity-scaled
//!   diffusion coefficient of Skillen et al. 2013):
//!   `δr_i = −D_i ∇C_i`, `D_i = A h |v_i| dt`,
//!   `∇C_i = Σ_j V_j (1 + R (W_ij / W(Δx))^n) ∇_i W_ij`, `R = 0.2`, `n = 4`
//!   (the second term, after Monaghan's tensile correction, also pushes
//!   apart pairs that close up). Particles at rest are not shifted.
//! - **Background pressure** (the transport velocity of Adami, Hu & Adams
//!   2013, eq. 13–16, as a displacement): a uniform pressure `p_b` acting
//!   on the particles' positions only,
//!   `δr_i = −(dt²/2) (p_b/m_i) Σ_j (V_i² + V_j²) ∇_i W_ij`,
//!   which is zero on a uniform lattice and pushes each particle from
//!   crowds into gaps at every speed, in the corners of a cavity as
//!   between its streamlines. Where the run asks for it, the
//!   formulation's momentum correction is added as well
//!   ([`stress_correction`]): the divergence of its extra stress
//!   `A = ρ v ⊗ (ṽ − v)`, with `ṽ − v = δr/dt` the particle's velocity
//!   relative to the flow, the momentum the flow carries through the
//!   particles as they drift across it.
//!
//! The shift is at most a fraction of the spacing per
//! step. The sums take the walls' stand-ins (mirror images, wall
//! particles) as they take the fluid's neighbours, so that beside a wall
//! a particle is pushed to where its lattice would put it, half a spacing
//! from the wall. Where the wall model has no stand-ins (penalty walls)
//! the sum misses the wall's side, and the shift's component along the
//! wall's normal is removed: particles slide along the wall but are
//! neither pushed into it nor drawn away from it.
//! At a free surface (a concentration well below one away from any wall)
//! the particle is not shifted. The shifted particle keeps its velocity
//! and density, or, where the run asks for it, takes those of the field at
//! its new place to first order (Lind et al.'s Taylor correction,
//! [`Concentration::carried`]): `v_i += (δr_i·∇) v_i`, `ρ_i += δr_i·∇ρ_i`,
//! with the gradients `∇φ_i = Σ_j V_j (φ_j − φ_i) ∇_i W_ij` from the same
//! pass. The correction is first order in the shift: at large shifts (a
//! strong coefficient) its extrapolation adds energy where particles leave
//! a crowd at a stagnation point for the faster flow around it.

use crate::Kernel;
use crate::par;
use crate::walls::{Liquid, WallTerm};
use glam::DVec2;
use sph_neighbors::{Domain, NeighborList};

/// The tensile term's weight `R`.
pub const TENSILE_WEIGHT: f64 = 0.2;
/// The tensile term's exponent `n`.
pub const TENSILE_EXPONENT: i32 = 4;
/// Below this concentration a particle away from walls is taken to be at a
/// free surface and is not shifted.
pub const FREE_SURFACE_CONCENTRATION: f64 = 0.85;

/// The liquid's particles as the concentration sees them: positions,
/// masses and densities (so volumes `V_j = m_j/ρ_j`), and velocities.
#[derive(Debug, Clone, Copy)]
pub struct Volumes<'a> {
    /// Positions (m).
    pub x: &'a [DVec2],
    /// Masses.
    pub m: &'a [f64],
    /// Densities.
    pub rho: &'a [f64],
    /// Velocities (m/s), when the shift is to carry the field
    /// ([`Concentration::carried`]); without them the gradients of
    /// velocity and density are not gathered (left zero).
    pub v: Option<&'a [DVec2]>,
}

impl<'a> Volumes<'a> {
    /// The particles' positions, masses and densities, with the
    /// velocities `v` when given.
    pub fn of(p: &'a crate::particles::Particles, v: Option<&'a [DVec2]>) -> Self {
        Self {
            x: &p.x,
            m: &p.m,
            rho: &p.rho,
            v,
        }
    }
}

/// One particle's concentration and the gradients its shift needs.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Concentration {
    /// `C_i = Σ_j V_j W_ij`, self term included.
    pub c: f64,
    /// `∇C_i` with the tensile term (the Fickian law's; zero under the
    /// background pressure's).
    pub grad: DVec2,
    /// `Σ_j (V_i² + V_j²) ∇_i W_ij`, the background pressure's weights
    /// (zero under the Fickian law).
    pub pair: DVec2,
    /// `∇v_x` and `∇v_y` at the particle (zero unless the velocities were
    /// given).
    pub grad_v: [DVec2; 2],
    /// `∇ρ` at the particle (likewise).
    pub grad_rho: DVec2,
}

/// How far a particle moves down its concentration gradient in one step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Law {
    /// `δr = −A h |v| dt ∇C` (Lind et al. 2012; Skillen et al. 2013).
    Fickian {
        /// `A`.
        coefficient: f64,
    },
    /// `δr = −(dt²/2) (p_b/m) Σ_j (V_i² + V_j²) ∇W` (Adami et al. 2013).
    Background {
        /// `p_b` (Pa); `ρ0 c0²` in Adami et al.
        pressure: f64,
    },
}

/// A step's shift: its law, its cap, and what it does to the shifted
/// particle's fields.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Shifting {
    /// How far a particle moves.
    pub law: Law,
    /// The largest shift in a step, in lattice spacings.
    pub max_shift: f64,
    /// Whether a shifted particle takes the field's velocity and density
    /// at its new place ([`Concentration::carried`]).
    pub taylor: bool,
    /// Whether the transport-velocity formulation's momentum correction
    /// ([`stress_correction`]) is added to the velocities.
    pub stress: bool,
}

impl Law {
    /// The shift of a particle of velocity `v` and mass `m` over a step
    /// `dt` at smoothing length `h`, before any cap or wall's constraint.
    #[inline]
    pub fn displacement(&self, g: &Concentration, v: DVec2, m: f64, h: f64, dt: f64) -> DVec2 {
        match *self {
            Law::Fickian { coefficient } => -(coefficient * h * dt * v.length()) * g.grad,
            Law::Background { pressure } => -(0.5 * dt * dt * pressure / m) * g.pair,
        }
    }
}

impl Concentration {
    /// The velocity and density of the field a shift `d` away, to first
    /// order.
    #[inline]
    pub fn carried(&self, d: DVec2, v: DVec2, rho: f64) -> (DVec2, f64) {
        (
            v + DVec2::new(d.dot(self.grad_v[0]), d.dot(self.grad_v[1])),
            rho + d.dot(self.grad_rho),
        )
    }
}

/// Each particle's concentration `C_i` (self term included), its gradient
/// the sum the shift's `law` takes (`∇C_i` with the tensile term, or the
/// background pressure's weights `Σ_j (V_i² + V_j²) ∇_i W_ij`), and (given
/// the velocities) the gradients of velocity and density `Σ_j V_j (φ_j −
/// φ_i) ∇_i W_ij`; `dx` is the lattice spacing of the tensile term's
/// `W(Δx)`. The sums take the walls' stand-ins as well
/// ([`WallTerm::stand_ins`]: mirror images, wall particles, with the
/// no-slip velocity and the density the momentum sum gives them), so that
/// beside a wall that a model fills they are complete: a particle is
/// pushed to the place its lattice would give it against the wall, and
/// the field's gradients are those of the field continued through it.
pub fn concentration<K: Kernel, W: WallTerm + ?Sized>(
    kernel: &K,
    list: &NeighborList,
    domain: &Domain,
    p: Volumes<'_>,
    wall: &W,
    (law, dx): (&Law, f64),
    out: &mut Vec<Concentration>,
) {
    let Volumes { x, m, rho, v } = p;
    out.resize(x.len(), Concentration::default());
    let w_dx = kernel.w(dx);
    let image = domain.image();
    // Candidates this far apart are outside the support (`W = 0` there, a
    // margin above its square against the rounding of the root).
    let far2 = kernel.support() * kernel.support() * (1.0 + 1e-12);
    let volume: Vec<f64> = m.iter().zip(rho).map(|(m, rho)| m / rho).collect();
    let liquid = Liquid {
        volume: &volume,
        rho,
        v,
    };
    let fickian = matches!(law, Law::Fickian { .. });
    par::for_each_mut(out, |i, o| {
        let xi = x[i];
        let vi2 = volume[i] * volume[i];
        let mut c = kernel.w0() * m[i] / rho[i];
        let mut g = DVec2::ZERO;
        let mut pair = DVec2::ZERO;
        let (mut gu, mut gv, mut gr) = (DVec2::ZERO, DVec2::ZERO, DVec2::ZERO);
        // One neighbour or stand-in at `r_ij`: its volume, and its velocity
        // and density (read only when the field's gradients are wanted).
        let mut add = |rij: DVec2, vol: f64, vj: DVec2, rhoj: f64| {
            let r2 = rij.length_squared();
            if r2 >= far2 {
                return;
            }
            let r = r2.sqrt();
            let w = kernel.w(r);
            if w == 0.0 {
                return;
            }
            c += vol * w;
            let grad = kernel.grad(rij, r);
            let gw = vol * grad;
            if fickian {
                let f = 1.0 + TENSILE_WEIGHT * (w / w_dx).powi(TENSILE_EXPONENT);
                g += f * gw;
            } else {
                pair += (vi2 + vol * vol) * grad;
            }
            if let Some(v) = v {
                let dv = vj - v[i];
                gu += dv.x * gw;
                gv += dv.y * gw;
                gr += (rhoj - rho[i]) * gw;
            }
        };
        for &j in list.neighbors(i) {
            let j = j as usize;
            let vj = v.map_or(DVec2::ZERO, |v| v[j]);
            add(image.min_image(xi - x[j]), volume[j], vj, rho[j]);
        }
        wall.stand_ins(i, &liquid, &mut |b| add(b.r, b.volume, b.v, b.rho));
        *o = Concentration {
            c,
            grad: g,
            pair,
            grad_v: [gu, gv],
            grad_rho: gr,
        };
    });
}

/// The transport-velocity formulation's momentum correction (Adami, Hu &
/// Adams 2013): each particle's acceleration
/// `(1/m_i) Σ_j (V_i² + V_j²) ½ (A_i + A_j)·∇_i W_ij`, the SPH form of
/// `(1/ρ) ∇·A` with the extra stress `A = ρ v ⊗ u`, `u = ṽ − v` the
/// particle's velocity relative to the flow (its shift over the step).
/// `(A·∇W)_α = ρ v_α (u·∇W)`, with `u(i)` particle `i`'s relative
/// velocity. From fluid neighbours only: a wall's stand-ins move with the
/// wall and carry no such stress. `p.v` must hold the velocities.
pub fn stress_correction<K: Kernel>(
    kernel: &K,
    list: &NeighborList,
    domain: &Domain,
    p: Volumes<'_>,
    u: impl Fn(usize) -> DVec2 + Sync + Send,
    out: &mut Vec<DVec2>,
) {
    let Volumes { x, m, rho, v } = p;
    let v = v.expect("the stress correction needs the velocities");
    out.resize(x.len(), DVec2::ZERO);
    let image = domain.image();
    let far2 = kernel.support() * kernel.support() * (1.0 + 1e-12);
    par::for_each_mut(out, |i, o| {
        let xi = x[i];
        let vol_i = m[i] / rho[i];
        let (ai, ui) = (rho[i] * v[i], u(i));
        let mut s = DVec2::ZERO;
        for &j in list.neighbors(i) {
            let j = j as usize;
            let rij = image.min_image(xi - x[j]);
            let r2 = rij.length_squared();
            if r2 >= far2 {
                continue;
            }
            let grad = kernel.grad(rij, r2.sqrt());
            let vol_j = m[j] / rho[j];
            let half_sum = 0.5 * (ai * ui.dot(grad) + rho[j] * v[j] * u(j).dot(grad));
            s += (vol_i * vol_i + vol_j * vol_j) * half_sum;
        }
        *o = s / m[i];
    });
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::CubicSpline;
    use sph_neighbors::Strategy;

    /// A doubly periodic square lattice of `n × n` sites of spacing `dx`.
    fn lattice(n: usize, dx: f64) -> (Domain, Vec<DVec2>) {
        let domain = Domain::new(DVec2::ZERO, DVec2::splat(n as f64 * dx), [true, true]);
        let x = (0..n * n)
            .map(|k| DVec2::new((k % n) as f64 + 0.5, (k / n) as f64 + 0.5) * dx)
            .collect();
        (domain, x)
    }

    #[test]
    fn a_regular_lattice_has_unit_concentration_and_no_gradient() {
        let dx = 0.1;
        let n = 20;
        let (domain, x) = lattice(n, dx);
        let m = vec![1000.0 * dx * dx; x.len()];
        let rho = vec![1000.0; x.len()];
        let kernel = CubicSpline::new(1.3 * dx);
        // A uniform shear u = γ y, and a density rising along x.
        let gamma = 2.0;
        let v: Vec<DVec2> = x.iter().map(|p| DVec2::new(gamma * p.y, 0.0)).collect();
        let mut list = NeighborList::default();
        Strategy::Grid
            .make()
            .build(&x, kernel.support(), &domain, &mut list)
            .unwrap();
        let mut out = Vec::new();
        let fick = Law::Fickian { coefficient: 30.0 };
        let (pb, dt) = (1.0e4, 1.0e-4);
        let background = Law::Background { pressure: pb };
        let conc = |x: &[DVec2], law: &Law, out: &mut Vec<Concentration>| {
            let p = Volumes {
                x,
                m: &m,
                rho: &rho,
                v: Some(&v),
            };
            let walls = &crate::walls::NoWall;
            concentration(&kernel, &list, &domain, p, walls, (law, dx), out)
        };
        conc(&x, &fick, &mut out);
        for (k, o) in out.iter().enumerate() {
            assert!((o.c - 1.0).abs() < 0.01, "C = {}", o.c);
            assert!(o.grad.length() * dx < 1e-12, "∇C = {}", o.grad);
            // Away from the periodic seam along y (where the shear's
            // velocity jumps), the gradient of the linear field is `γ ŷ`
            // times the lattice's moment `M = −Σ_j V_j y_ij ∂W_ij/∂y`
            // (1.0105 for the cubic spline at h = 1.3 dx: the difference
            // form is exact for a linear field up to that normalisation).
            let row = k / n;
            if (3..n - 3).contains(&row) {
                let du = o.grad_v[0];
                let moment: f64 = list
                    .neighbors(k)
                    .iter()
                    .map(|&j| {
                        let r = domain.min_image(x[k] - x[j as usize]);
                        -(m[0] / rho[0]) * r.y * kernel.grad(r, r.length()).y
                    })
                    .sum();
                assert!((moment - 1.0).abs() < 0.02, "M = {moment}");
                assert!(
                    (du.y - gamma * moment).abs() < 1e-9 && du.x.abs() < 1e-9,
                    "∇u = {du}"
                );
                assert!(o.grad_v[1].length() < 1e-9 && o.grad_rho.length() < 1e-9);
                // A shift of a tenth of a spacing across the shear takes
                // the velocity of the new place.
                let d = DVec2::new(0.0, 0.1 * dx);
                let (vn, _) = o.carried(d, v[k], rho[k]);
                let exact = gamma * (x[k].y + d.y);
                assert!(
                    (vn.x - exact).abs() < 0.02 * gamma * d.y,
                    "{} vs {exact}",
                    vn.x
                );
            }
        }
        let mut weights = Vec::new();
        conc(&x, &background, &mut weights);
        for o in &weights {
            assert!(o.pair.length() * dx < 1e-12 * dx * dx, "Σ = {}", o.pair);
        }
        // Displace one particle: the gradient at it points back towards
        // the crowd it moved into, so −∇C moves it back.
        let mut y = x.clone();
        let k = 10 * n + 10;
        y[k].x += 0.2 * dx;
        conc(&y, &fick, &mut out);
        assert!(out[k].grad.x > 0.0, "∇C = {}", out[k].grad);
        // The background pressure's shift moves it back too, by the same
        // direction and, with the lattice's uniform volumes, by
        // `(dt²/2)(p_b/ρ) 2 Σ_j V_j ∇W`, which is `∇C` without the tensile
        // term.
        conc(&y, &background, &mut weights);
        let d = background.displacement(&weights[k], DVec2::ZERO, m[k], kernel.h(), dt);
        assert!(d.x < 0.0 && d.y.abs() < 1e-12 * dx, "δr = {d}");
        let plain: DVec2 = list
            .neighbors(k)
            .iter()
            .map(|&j| {
                let r = domain.min_image(y[k] - y[j as usize]);
                (m[0] / rho[0]) * kernel.grad(r, r.length())
            })
            .sum();
        let expect = -(dt * dt * pb / rho[k]) * plain;
        assert!(
            (d - expect).length() < 1e-12 * expect.length(),
            "{d} vs {expect}"
        );
        // The Fickian law does not move a particle at rest.
        assert_eq!(
            fick.displacement(&out[k], DVec2::ZERO, m[k], kernel.h(), dt),
            DVec2::ZERO
        );
    }

    #[test]
    fn the_stress_correction_is_the_divergence_of_a_linear_stress() {
        let dx = 0.1;
        let n = 20;
        let (domain, x) = lattice(n, dx);
        let (rho0, vol) = (1000.0, dx * dx);
        let m = vec![rho0 * vol; x.len()];
        let rho = vec![rho0; x.len()];
        let kernel = CubicSpline::new(1.3 * dx);
        let mut list = NeighborList::default();
        Strategy::Grid
            .make()
            .build(&x, kernel.support(), &domain, &mut list)
            .unwrap();
        // A uniform flow `U x̂` and a relative velocity `β y ŷ`: the stress
        // is `A_xy = ρ U β y`, whose divergence is `ρ U β x̂`.
        let (big_u, beta) = (0.5, 3.0);
        let v = vec![DVec2::new(big_u, 0.0); x.len()];
        let u: Vec<DVec2> = x.iter().map(|p| DVec2::new(0.0, beta * p.y)).collect();
        let vols = Volumes {
            x: &x,
            m: &m,
            rho: &rho,
            v: Some(&v),
        };
        let mut a = Vec::new();
        stress_correction(&kernel, &list, &domain, vols, |i| u[i], &mut a);
        for (k, ak) in a.iter().enumerate() {
            let row = k / n;
            if !(3..n - 3).contains(&row) {
                continue;
            }
            // The sum is exact for a linear stress up to the lattice's
            // moment `M = −Σ_j V_j y_ij ∂W_ij/∂y`, as for the gradients
            // above.
            let moment: f64 = list
                .neighbors(k)
                .iter()
                .map(|&j| {
                    let r = domain.min_image(x[k] - x[j as usize]);
                    -vol * r.y * kernel.grad(r, r.length()).y
                })
                .sum();
            let want = big_u * beta * moment;
            assert!(
                (ak.x - want).abs() < 1e-9 * want && ak.y.abs() < 1e-9 * want,
                "{ak} vs ({want}, 0)"
            );
        }
        // A uniform relative velocity has no divergence: no correction.
        let uniform = vec![DVec2::new(0.3, -0.2); x.len()];
        stress_correction(&kernel, &list, &domain, vols, |i| uniform[i], &mut a);
        assert!(a.iter().all(|ak| ak.length() < 1e-9 * big_u * 0.3 / dx));
    }
}
