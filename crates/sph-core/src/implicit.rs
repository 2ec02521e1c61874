//! Implicit laminar viscosity: the viscous term of the closing kick solved
//! as a sparse linear system (faer's sparse Cholesky).
//!
//! The laminar term of Morris, Fox & Zhu (1997) is linear in the
//! velocities: `a_i = Σ_j K_ij (v_i − v_j) + (wall terms)`, with
//! `K_ij = m_j ν' (1/ρ_i + 1/ρ_j) F_ij` (`F_ij = (∂W/∂r)/r < 0`, `ν'` the
//! lattice-normalised coefficient of [`crate::Laminar::coefficient`]), i.e. `a = L v + c`, where the wall model adds to `L`
//! and `c` (see [`crate::walls::WallTerm::laminar_row`]). With the
//! θ-scheme in the kick-drift-kick step,
//!
//! - first kick: `v^{n+½} = v^n + dt/2 a_nv^n + (1 − θ) dt (L v^n + c)`,
//! - closing kick: `(I − θ dt L) v^{n+1} = v^{n+½} + dt/2 a_nv^{n+1} + θ dt c`,
//!
//! where `a_nv` is every other acceleration (pressure, body force, contact,
//! the walls' pressure terms). `θ = 1` is backward Euler (first order,
//! L-stable: particle-scale modes are damped at any step), `θ = ½` is
//! Crank–Nicolson (second order, A-stable). Both leave the steady state
//! exactly `L v + c + a_nv = 0`, whatever the step, and the time-step rule
//! drops the viscous limit `0.125 h²/ν`.
//!
//! `M L` is symmetric (`m_i K_ij = m_j K_ji`) and `−M L` positive
//! semidefinite (a weighted graph Laplacian, plus the mirror images' own
//! PSD blocks), so `M (I − θ dt L)` is symmetric positive definite and is
//! factorised by a sparse Cholesky `LLᵀ`. Its pattern is the neighbour
//! list's (pairs in the Verlet skin included with zero weight), so the
//! symbolic factorisation (ordering and elimination tree) is computed once
//! per list build and reused by every step until the next build.
//! Because the pattern includes the skin's zero entries, the elimination
//! order, and so the result at round-off, depends on the Verlet skin and
//! on when the list was built (not on the thread count or the neighbour
//! strategy, which give the same list). The lower triangle is the one read: for planar walls the matrix is
//! exactly symmetric; for curved walls, whose images are not exactly
//! reciprocal, this symmetrises it.

use crate::forces::Fields;
use crate::forces::PairGeometry;
use crate::viscosity::{held_tensor_factor, morris_coefficient};
use crate::walls::{ViscousSolve, WallTerm};
use crate::{Kernel, par};
use faer::Side;
use faer::prelude::Solve;
use faer::sparse::linalg::solvers::{Llt, SymbolicLlt};
use faer::sparse::{SparseColMatRef, SymbolicSparseColMatRef};
use glam::DVec2;
use serde::{Deserialize, Serialize};
use sph_neighbors::{Domain, NeighborList};

/// How the laminar viscous term is integrated in time.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum ViscousScheme {
    /// Explicit, inside the force pass, bound by `dt ≤ 0.125 h²/ν`.
    #[default]
    Explicit,
    /// Implicit backward Euler (`θ = 1`).
    BackwardEuler,
    /// Implicit Crank–Nicolson (`θ = ½`).
    CrankNicolson,
}

impl ViscousScheme {
    /// `θ` of the implicit scheme; `None` when explicit.
    pub fn theta(self) -> Option<f64> {
        match self {
            ViscousScheme::Explicit => None,
            ViscousScheme::BackwardEuler => Some(1.0),
            ViscousScheme::CrankNicolson => Some(0.5),
        }
    }

    /// The name scenes and tables use.
    pub fn name(self) -> &'static str {
        match self {
            ViscousScheme::Explicit => "explicit",
            ViscousScheme::BackwardEuler => "backward_euler",
            ViscousScheme::CrankNicolson => "crank_nicolson",
        }
    }
}

/// Why the implicit solve failed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ImplicitError {
    /// The symbolic analysis of the pattern failed (out of memory, or an
    /// index overflow).
    #[error("symbolic factorisation of the viscous operator failed: {0}")]
    Symbolic(String),
    /// The matrix is not numerically positive definite (a non-finite or
    /// non-positive density, mass or step).
    #[error("the implicit viscous operator is not positive definite: {0}")]
    Numeric(String),
}

/// The implicit viscous solver of a run: the matrix pattern of the current
/// neighbour list, its reusable symbolic factorisation, and scratch.
#[derive(Default)]
pub struct ImplicitViscosity {
    /// Column pointers of the pattern (symmetric, so rows too).
    col_ptr: Vec<u32>,
    /// Row indices, sorted per column, the diagonal included.
    row_idx: Vec<u32>,
    /// Where each column's diagonal entry sits in `row_idx`.
    diag: Vec<u32>,
    /// `L`'s entries on the pattern.
    l_vals: Vec<f64>,
    /// `M (I − θ dt L)` on the pattern.
    a_vals: Vec<f64>,
    /// The walls' constant term `c`.
    c: Vec<DVec2>,
    /// The laminar tensors `B` the operator was assembled with (empty under
    /// the lattice constant), for [`Self::refresh_wall_constant`].
    tensors: [Vec<f64>; 3],
    symbolic: Option<SymbolicLlt<u32>>,
    factor: Option<Llt<u32, f64>>,
    /// Symbolic factorisations computed so far (one per pattern).
    pub symbolic_factorisations: u64,
    /// Numeric factorisations (one per step).
    pub numeric_factorisations: u64,
}

impl ImplicitViscosity {
    /// Takes the pattern of `list` (plus the diagonal) and analyses it: the
    /// fill-reducing ordering and elimination tree that every numeric
    /// factorisation until the next call reuses.
    pub fn set_pattern(&mut self, list: &NeighborList) -> Result<(), ImplicitError> {
        let n = list.len();
        self.col_ptr.clear();
        self.row_idx.clear();
        self.diag.clear();
        self.col_ptr.push(0);
        for i in 0..n {
            let row = list.neighbors(i);
            let k = row.partition_point(|&j| (j as usize) < i);
            self.row_idx.extend_from_slice(&row[..k]);
            self.diag.push(self.row_idx.len() as u32);
            self.row_idx.push(i as u32);
            self.row_idx.extend_from_slice(&row[k..]);
            self.col_ptr.push(self.row_idx.len() as u32);
        }
        self.l_vals.resize(self.row_idx.len(), 0.0);
        self.a_vals.resize(self.row_idx.len(), 0.0);
        self.c.resize(n, DVec2::ZERO);
        let sym = SymbolicSparseColMatRef::new_checked(n, n, &self.col_ptr, None, &self.row_idx);
        self.symbolic = Some(
            SymbolicLlt::try_new(sym, Side::Lower)
                .map_err(|e| ImplicitError::Symbolic(format!("{e:?}")))?,
        );
        self.symbolic_factorisations += 1;
        Ok(())
    }

    /// Number of unknowns of the current pattern.
    pub fn len(&self) -> usize {
        self.diag.len()
    }

    /// Whether no pattern is set.
    pub fn is_empty(&self) -> bool {
        self.diag.is_empty()
    }

    /// Assembles `L` and `c` at the fields `f` (positions, densities and
    /// masses at the end of the step) for the laminar term's coefficient
    /// `nu` ([`crate::Laminar::coefficient`], `ν/K`), with the wall model's
    /// share. The list must be the one of the pattern.
    pub fn assemble<K: Kernel, W: WallTerm>(
        &mut self,
        kernel: &K,
        wall: &W,
        (list, domain): (&NeighborList, &Domain),
        f: &Fields<'_>,
        nu: f64,
    ) {
        for (held, b) in self.tensors.iter_mut().zip(f.lap) {
            held.clear();
            held.extend_from_slice(b);
        }
        let (col_ptr, row_idx, diag) = (&self.col_ptr, &self.row_idx, &self.diag);
        // Each row's slice of the values, written by that row alone.
        let mut rows: Vec<(&mut [f64], &mut DVec2)> = Vec::with_capacity(diag.len());
        let mut rest: &mut [f64] = &mut self.l_vals;
        for (i, c) in self.c.iter_mut().enumerate() {
            let len = (col_ptr[i + 1] - col_ptr[i]) as usize;
            let (head, tail) = rest.split_at_mut(len);
            rows.push((head, c));
            rest = tail;
        }
        par::for_each_mut(&mut rows, |i, (vals, c)| {
            let start = col_ptr[i] as usize;
            let pattern = &row_idx[start..col_ptr[i + 1] as usize];
            let d = (diag[i] as usize) - start;
            vals.fill(0.0);
            let xi = f.x[i];
            let mut sum = 0.0;
            for (k, &j) in list.neighbors(i).iter().enumerate() {
                let j = j as usize;
                let r = domain.min_image(xi - f.x[j]);
                let fij = PairGeometry::new(kernel, r.x, r.y).f;
                let kij = morris_coefficient(f.m[j], nu, f.inv_rho[i], f.inv_rho[j], fij)
                    * held_tensor_factor(f.lap, i, Some(j), r);
                sum += kij;
                // The pattern is the list with the diagonal slotted in.
                vals[if k < d { k } else { k + 1 }] -= kij;
            }
            let (wd, wc) = wall.laminar_row(i, f, nu, &mut |j, k| {
                let slot = pattern
                    .binary_search(&(j as u32))
                    .expect("a wall image of a neighbour lies in the pattern");
                vals[slot] += k;
            });
            vals[d] += sum + wd;
            **c = wc;
        });
    }

    /// Recomputes only the walls' constant term `c` (the matrix is left as
    /// assembled), for a wall model whose stand-ins' velocities changed
    /// while the operator did not.
    pub fn refresh_wall_constant<W: WallTerm>(&mut self, wall: &W, f: &Fields<'_>, nu: f64) {
        let [xx, xy, yy] = &self.tensors;
        let f = &f.with_tensors([xx, xy, yy]);
        par::for_each_mut(&mut self.c, |i, c| {
            *c = wall.laminar_row(i, f, nu, &mut |_, _| {}).1;
        });
    }

    /// `a_i = (L v + c)_i` on the assembled operator.
    pub fn apply(&self, v: &[DVec2], out: &mut [DVec2]) {
        let (col_ptr, row_idx, l_vals, c) = (&self.col_ptr, &self.row_idx, &self.l_vals, &self.c);
        par::for_each_mut(out, |i, o| {
            let (a, b) = (col_ptr[i] as usize, col_ptr[i + 1] as usize);
            let mut s = c[i];
            for k in a..b {
                s += l_vals[k] * v[row_idx[k] as usize];
            }
            *o = s;
        });
    }

    /// Factorises `M (I − θ dt L)` on the assembled `L` (numeric
    /// Cholesky on the reused symbolic analysis).
    pub fn factor(&mut self, theta: f64, dt: f64, m: &[f64]) -> Result<(), ImplicitError> {
        let n = self.len();
        let s = theta * dt;
        let (col_ptr, row_idx, diag) = (&self.col_ptr, &self.row_idx, &self.diag);
        for i in 0..n {
            let (a, b) = (col_ptr[i] as usize, col_ptr[i + 1] as usize);
            for k in a..b {
                self.a_vals[k] = -s * m[i] * self.l_vals[k];
            }
            self.a_vals[diag[i] as usize] += m[i];
        }
        let sym = SymbolicSparseColMatRef::new_checked(n, n, col_ptr, None, row_idx);
        let mat = SparseColMatRef::new(sym, &self.a_vals);
        let symbolic = self
            .symbolic
            .clone()
            .ok_or_else(|| ImplicitError::Symbolic("no pattern set".into()))?;
        self.factor = Some(
            Llt::try_new_with_symbolic(symbolic, mat, Side::Lower)
                .map_err(|e| ImplicitError::Numeric(format!("{e:?}")))?,
        );
        self.numeric_factorisations += 1;
        Ok(())
    }

    /// Solves `(I − θ dt L) v_new = v + θ dt c` in place (`v` holds the
    /// right-hand side's velocity part on entry) with the factor of the
    /// last [`ImplicitViscosity::factor`] call and the current `c`.
    pub fn solve(
        &self,
        theta: f64,
        dt: f64,
        m: &[f64],
        v: &mut [DVec2],
    ) -> Result<(), ImplicitError> {
        let n = self.len();
        let s = theta * dt;
        let llt = self
            .factor
            .as_ref()
            .ok_or_else(|| ImplicitError::Numeric("not factorised".into()))?;
        let mut rhs = faer::Mat::<f64>::zeros(n, 2);
        for i in 0..n {
            let b = m[i] * (v[i] + s * self.c[i]);
            rhs[(i, 0)] = b.x;
            rhs[(i, 1)] = b.y;
        }
        llt.solve_in_place(rhs.as_mut());
        for (i, vi) in v.iter_mut().enumerate() {
            *vi = DVec2::new(rhs[(i, 0)], rhs[(i, 1)]);
        }
        Ok(())
    }

    /// Bytes held by the pattern, values and scratch (not the factor).
    pub fn memory_bytes(&self) -> usize {
        (self.col_ptr.capacity() + self.row_idx.capacity() + self.diag.capacity()) * 4
            + (self.l_vals.capacity() + self.a_vals.capacity()) * 8
            + self.c.capacity() * 16
    }
}

impl ViscousSolve for ImplicitViscosity {
    type Error = ImplicitError;
    fn solve(&self, theta: f64, dt: f64, m: &[f64], v: &mut [DVec2]) -> Result<(), ImplicitError> {
        ImplicitViscosity::solve(self, theta, dt, m, v)
    }
    fn refresh_wall_constant<W: WallTerm>(&mut self, wall: &W, f: &Fields<'_>, nu: f64) {
        ImplicitViscosity::refresh_wall_constant(self, wall, f, nu);
    }
}
