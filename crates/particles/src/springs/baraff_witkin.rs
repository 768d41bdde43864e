//! Baraff and Witkin's implicit step for spring systems ("Large steps in cloth simulation", SIGGRAPH 1998):
//! one linearised backward-Euler step per time step, on the sparse 3×3-block matrix of the free particles,
//! followed by contact with obstacles by projection and velocity filtering.
//!
//! Backward Euler for M ẍ = f(x, v) is Δx = h (v₀ + Δv), M Δv = h f(x₀ + Δx, v₀ + Δv). Linearising f
//! about (x₀, v₀) with K = ∂f/∂x and D = ∂f/∂v and substituting Δx gives one linear system,
//!
//! ```text
//! (M − h D − h² K) Δv = h (f₀ + h K v₀ + K_p Δx_p + D_p Δv_p),
//! ```
//!
//! where the last two terms carry the prescribed motion (Δx_p, Δv_p) of the pinned particles through the
//! springs that join them to free ones (K_p, D_p those springs' off-diagonal blocks): pinned particles are
//! not unknowns at all, so no penalty springs and no constraint filter are needed. This is the scheme
//! `linear-implicit-euler` of the ODE crate on this system, written for its block structure: it agrees
//! with `stepwise_ode`'s solver to rounding (see `tests/it/cloth.rs`).
//!
//! **Definiteness.** With [`Definiteness::ClampCompressed`] (the default) every spring's blocks are
//! symmetric positive semi-definite, so A = M − hD − h²K is symmetric positive definite for every h > 0 and
//! both [`LinearSolver::Cholesky`] and [`LinearSolver::Cg`] apply. With [`Definiteness::Exact`], A is
//! indefinite when compressed springs are stiff enough (h²k(L/l − 1) > m) and non-symmetric with damping:
//! use [`LinearSolver::Lu`].
//!
//! **Contacts.** After the solve, each free particle closer than `margin` to an obstacle is projected to
//! distance `margin` along the normal; the normal velocity into the obstacle is removed and the tangential
//! velocity reduced by μ times the removed normal speed (Coulomb friction as a velocity filter). The
//! projection is repeated a few sweeps so that overlapping obstacles are all satisfied.
//!
//! ```
//! use stepwise_particles::baraff_witkin::{BaraffWitkin, BwOptions};
//! use stepwise_particles::cloth::{ClothParams, SpringSystem};
//!
//! let cloth = SpringSystem::cloth(&ClothParams { nx: 8, ny: 8, ..ClothParams::default() })?
//!     .with_gravity([0.0, -9.81, 0.0].into());
//! let mut bw = BaraffWitkin::new(&cloth, BwOptions::default())?;
//! for _ in 0..60 {
//!     bw.step(&cloth, 1.0 / 60.0)?;
//! }
//! assert!((bw.time() - 1.0).abs() < 1e-12);
//! # Ok::<(), stepwise_particles::Error>(())
//! ```

use crate::springs::cloth::{End, SpringSystem};
use crate::springs::spring::Definiteness;
use crate::{Error, Shape, Vec3};
use std::time::Instant;
use stepwise_linalg::{BlockJacobiCg, BlockSparse3, DenseLu, SparseCholesky, SparseLu};

/// How the linear system of a step is solved.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum LinearSolver {
    /// Sparse Cholesky (faer's LLᵀ; symbolic analysis once): needs a symmetric positive definite matrix.
    Cholesky,
    /// Block-Jacobi preconditioned conjugate gradients, warm-started from the previous step's Δv, until
    /// ‖r‖ ≤ `rel_tol`·‖b‖: needs a symmetric positive definite matrix.
    Cg {
        /// Relative residual tolerance.
        rel_tol: f64,
        /// Iteration limit.
        max_iter: usize,
    },
    /// Sparse Cholesky in single precision (about twice as fast as [`Cholesky`](LinearSolver::Cholesky):
    /// twice the SIMD lanes, half the memory traffic), refined in double precision by conjugate
    /// gradients preconditioned with that factor until ‖r‖ ≤ `rel_tol`·‖b‖ — two to four iterations for
    /// 1e-8 to 1e-12 on a 64×64 cloth. Needs a symmetric positive definite matrix.
    MixedCholesky {
        /// Relative residual tolerance of the refinement.
        rel_tol: f64,
        /// Iteration limit of the refinement.
        max_iter: usize,
    },
    /// Sparse LU with partial pivoting: any non-singular matrix (the exact, indefinite Jacobian).
    Lu,
    /// Dense LU of the whole (3m)² matrix: O(m³) time and O(m²) memory, for small systems and as the
    /// baseline that shows what sparsity buys (`benches/cloth.rs`).
    DenseLu,
}

/// An obstacle for the cloth's contact filter.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ClothObstacle {
    /// Its geometry.
    pub shape: Shape,
    /// Coulomb friction coefficient μ ≥ 0 of the velocity filter.
    pub friction: f64,
}

/// Options of [`BaraffWitkin`].
#[derive(Debug, Clone, PartialEq)]
pub struct BwOptions {
    /// The linear solver (default: Cholesky — see `docs/cloth.md` for the measurement behind it).
    pub solver: LinearSolver,
    /// Obstacles the free particles stay outside of.
    pub obstacles: Vec<ClothObstacle>,
    /// Distance (m, ≥ 0) kept from every obstacle's surface (the cloth's thickness).
    pub margin: f64,
}

impl Default for BwOptions {
    fn default() -> Self {
        Self {
            solver: LinearSolver::Cholesky,
            obstacles: Vec::new(),
            margin: 0.0,
        }
    }
}

impl BwOptions {
    /// `InvalidInput` naming the option if one is out of range.
    pub fn validate(&self) -> Result<(), Error> {
        if let LinearSolver::Cg { rel_tol, max_iter }
        | LinearSolver::MixedCholesky { rel_tol, max_iter } = self.solver
        {
            if !(rel_tol.is_finite() && rel_tol > 0.0) || max_iter == 0 {
                let what = match self.solver {
                    LinearSolver::Cg { .. } => "solver.cg",
                    _ => "solver.mixed_cholesky",
                };
                return Err(Error::invalid(
                    what,
                    format!("rel_tol must be > 0 and max_iter ≥ 1, got {rel_tol} and {max_iter}"),
                ));
            }
        }
        if !(self.margin.is_finite() && self.margin >= 0.0) {
            return Err(Error::invalid(
                "margin",
                format!("must be finite and ≥ 0, got {}", self.margin),
            ));
        }
        for (k, o) in self.obstacles.iter().enumerate() {
            if !(o.friction.is_finite() && o.friction >= 0.0) {
                return Err(Error::invalid(
                    format!("obstacles[{k}].friction"),
                    format!("must be finite and ≥ 0, got {}", o.friction),
                ));
            }
        }
        Ok(())
    }
}

/// Work counters of a [`BaraffWitkin`] stepper.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct BwStats {
    /// Steps taken.
    pub steps: u64,
    /// Matrix factorizations (Cholesky or LU).
    pub factorizations: u64,
    /// Conjugate-gradient iterations (also the refinement of [`LinearSolver::MixedCholesky`]), summed
    /// over steps.
    pub cg_iterations: u64,
    /// Particle–obstacle contacts filtered, summed over steps.
    pub contacts: u64,
    /// Wall-clock nanoseconds spent, summed over steps, in assembling the matrix and right-hand side
    /// (forces, spring Jacobian blocks, pin terms) ...
    pub assemble_ns: u64,
    /// ... in the numeric factorization (with copying the values into the factor's matrix) ...
    pub factor_ns: u64,
    /// ... in the solve (triangular solves, conjugate-gradient iterations) ...
    pub solve_ns: u64,
    /// ... and in the position/velocity update and the contact filter: where a step's time goes.
    pub update_ns: u64,
}

/// Where a spring's blocks go in the matrix: slots of (a, a), (a, b), (b, a), (b, b), `NONE` when an end
/// is pinned.
const NONE: usize = usize::MAX;

/// The Baraff–Witkin stepper of one [`SpringSystem`]: owns the state of its free particles, the block
/// matrix and the solver's storage. `new` allocates (including the symbolic factorization); `step` never
/// does.
#[derive(Debug)]
pub struct BaraffWitkin {
    opts: BwOptions,
    t: f64,
    x: Vec<f64>,
    v: Vec<f64>,
    a: BlockSparse3,
    slots: Vec<[usize; 4]>,
    f0: Vec<f64>,
    rhs: Vec<f64>,
    dv: Vec<f64>,
    chol: Option<(SparseCholesky, Vec<usize>)>,
    lu: Option<(SparseLu, Vec<usize>)>,
    cg: Option<BlockJacobiCg>,
    dense: Option<DenseLu>,
    stats: BwStats,
}

impl BaraffWitkin {
    /// A stepper at the system's initial state and t = 0. `InvalidInput` for bad options, or for a
    /// Cholesky/CG solver with [`Definiteness::Exact`] on a damped system (its matrix is not symmetric).
    pub fn new(sys: &SpringSystem, opts: BwOptions) -> Result<Self, Error> {
        opts.validate()?;
        let symmetric_solver = !matches!(opts.solver, LinearSolver::Lu | LinearSolver::DenseLu);
        if symmetric_solver
            && sys.definiteness() == Definiteness::Exact
            && sys.springs().iter().any(|s| s.damping > 0.0)
        {
            return Err(Error::invalid(
                "solver",
                "the exact Jacobian of damped springs is not symmetric: use the LU solver or \
                 Definiteness::ClampCompressed",
            ));
        }
        let m = sys.n_free();
        let a = BlockSparse3::new(m, &sys.coupled_pairs())?;
        let slots = sys
            .spring_ends()
            .iter()
            .map(|e| match *e {
                [End::Free(p), End::Free(q)] => [
                    a.diag_slot(p),
                    a.slot(p, q).expect("coupled pair"),
                    a.slot(q, p).expect("coupled pair"),
                    a.diag_slot(q),
                ],
                [End::Free(p), End::Pinned(_)] => [a.diag_slot(p), NONE, NONE, NONE],
                [End::Pinned(_), End::Free(q)] => [NONE, NONE, NONE, a.diag_slot(q)],
                [End::Pinned(_), End::Pinned(_)] => [NONE; 4],
            })
            .collect();
        let (mut chol, mut lu, mut cg, mut dense) = (None, None, None, None);
        match opts.solver {
            LinearSolver::Cholesky => {
                let (pat, map) = a.scalar_pattern(true);
                chol = Some((SparseCholesky::new(&pat)?, map));
            }
            LinearSolver::MixedCholesky { .. } => {
                let (pat, map) = a.scalar_pattern(true);
                chol = Some((SparseCholesky::new(&pat)?.single_precision(), map));
                cg = Some(BlockJacobiCg::new(m));
            }
            LinearSolver::Lu => {
                let (pat, map) = a.scalar_pattern(false);
                lu = Some((SparseLu::new(&pat)?, map));
            }
            LinearSolver::Cg { .. } => cg = Some(BlockJacobiCg::new(m)),
            LinearSolver::DenseLu => dense = Some(DenseLu::new(3 * m)),
        }
        let y = sys.initial_state();
        Ok(Self {
            opts,
            t: 0.0,
            x: y[..3 * m].to_vec(),
            v: y[3 * m..].to_vec(),
            a,
            slots,
            f0: vec![0.0; 3 * m],
            rhs: vec![0.0; 3 * m],
            dv: vec![0.0; 3 * m],
            chol,
            lu,
            cg,
            dense,
            stats: BwStats::default(),
        })
    }

    /// Restarts from time `t0` and state `y0 = [p; v]` of the free particles (length 6m; finite).
    pub fn reset(&mut self, t0: f64, y0: &[f64]) -> Result<(), Error> {
        let m3 = self.x.len();
        if y0.len() != 2 * m3 || !t0.is_finite() || y0.iter().any(|v| !v.is_finite()) {
            return Err(Error::invalid(
                "state",
                format!(
                    "needs {} finite values and a finite t0, got {} values",
                    2 * m3,
                    y0.len()
                ),
            ));
        }
        self.t = t0;
        self.x.copy_from_slice(&y0[..m3]);
        self.v.copy_from_slice(&y0[m3..]);
        self.dv.fill(0.0);
        self.stats = BwStats::default();
        Ok(())
    }

    /// Current time.
    pub fn time(&self) -> f64 {
        self.t
    }

    /// Positions of the free particles (3m).
    pub fn positions(&self) -> &[f64] {
        &self.x
    }

    /// Velocities of the free particles (3m).
    pub fn velocities(&self) -> &[f64] {
        &self.v
    }

    /// Writes the state `[p; v]` (6m values).
    pub fn state_into(&self, y: &mut [f64]) {
        let m3 = self.x.len();
        y[..m3].copy_from_slice(&self.x);
        y[m3..].copy_from_slice(&self.v);
    }

    /// Work counters.
    pub fn stats(&self) -> BwStats {
        self.stats
    }

    /// The matrix A = M − hD − h²K of the last step (for inspection and tests).
    pub fn matrix(&self) -> &BlockSparse3 {
        &self.a
    }

    /// Assembles A and the right-hand side for a step of size h from the current state. Never allocates.
    fn assemble(&mut self, sys: &SpringSystem, h: f64) {
        let t = self.t;
        let (x, v) = (&self.x, &self.v);
        sys.forces_into(t, x, v, &mut self.f0);
        for (r, f) in self.rhs.iter_mut().zip(&self.f0) {
            *r = h * f;
        }
        self.a.clear();
        let drag = sys.drag();
        for k in 0..sys.n_free() {
            let d = self.a.diag_slot(k);
            let diag = sys.free_mass(k) + h * drag;
            let b = &mut self.a.blocks_mut()[d];
            b[0] = diag;
            b[4] = diag;
            b[8] = diag;
        }
        for (s, ends) in sys.spring_ends().iter().enumerate() {
            let jb = sys.jacobian_blocks(s, t, x, v);
            let c = h * jb.dv + (h * h) * jb.dx;
            let slots = self.slots[s];
            let blocks = self.a.blocks_mut();
            for (k, sign) in [(0, 1.0), (1, -1.0), (2, -1.0), (3, 1.0)] {
                if slots[k] != NONE {
                    let b = &mut blocks[slots[k]];
                    for r in 0..3 {
                        for col in 0..3 {
                            b[3 * r + col] += sign * c[(r, col)];
                        }
                    }
                }
            }
            // The parts of each end's increments known before the solve: h·v₀ of a free end's Δx, the
            // whole prescribed Δx and Δv of a pinned end.
            let known = |e: End| -> (Vec3, Vec3) {
                match e {
                    End::Free(k) => (h * end_vec(v, k), Vec3::zeros()),
                    End::Pinned(p) => {
                        let path = &sys.pins()[p].path;
                        (
                            path.position(t + h) - path.position(t),
                            path.velocity(t + h) - path.velocity(t),
                        )
                    }
                }
            };
            let (wi, ui) = known(ends[0]);
            let (wj, uj) = known(ends[1]);
            let g = h * (jb.dx * (wj - wi) + jb.dv * (uj - ui));
            if let End::Free(a) = ends[0] {
                for r in 0..3 {
                    self.rhs[3 * a + r] += g[r];
                }
            }
            if let End::Free(b) = ends[1] {
                for r in 0..3 {
                    self.rhs[3 * b + r] -= g[r];
                }
            }
        }
    }

    /// One step of size h: assemble, solve for Δv, v ← v + Δv, x ← x + h v, then the contact filter.
    /// Never allocates. On an error the state is unchanged.
    pub fn step(&mut self, sys: &SpringSystem, h: f64) -> Result<(), Error> {
        if !(h.is_finite() && h > 0.0) {
            return Err(Error::invalid(
                "dt",
                format!("the step must be finite and > 0, got {h}"),
            ));
        }
        if 3 * sys.n_free() != self.x.len() || sys.spring_ends().len() != self.slots.len() {
            return Err(Error::invalid(
                "system",
                "this stepper was built for another spring system",
            ));
        }
        let t_start = Instant::now();
        self.assemble(sys, h);
        let t_assembled = Instant::now();
        self.stats.assemble_ns += ns(t_assembled - t_start);
        let t = self.t;
        let fail = |solver: &'static str, reason: String| Error::LinearSolve {
            t,
            h,
            solver,
            reason,
        };
        // Set where the solve starts; the factorization's time is up to here.
        let mut t_factored = t_assembled;
        if let (LinearSolver::MixedCholesky { rel_tol, max_iter }, Some((chol, map)), Some(cg)) =
            (self.opts.solver, self.chol.as_mut(), self.cg.as_mut())
        {
            self.a.gather_into(map, chol.values_mut());
            chol.factor_in_place()
                .map_err(|e| fail("mixed-cholesky", e.to_string()))?;
            self.stats.factorizations += 1;
            t_factored = Instant::now();
            // From zero, not the previous Δv: the first iteration is then the single-precision solve,
            // a far better start than last step's answer.
            self.dv.fill(0.0);
            let mut precond = |r: &[f64], z: &mut [f64]| {
                z.copy_from_slice(r);
                chol.solve_in_place(z);
            };
            match cg.solve_preconditioned(
                &self.a,
                &self.rhs,
                &mut self.dv,
                rel_tol,
                max_iter,
                &mut precond,
            ) {
                Ok(rep) => self.stats.cg_iterations += rep.iterations as u64,
                Err(e) => {
                    self.dv.fill(0.0);
                    return Err(fail("mixed-cholesky", e.to_string()));
                }
            }
        } else if let Some((chol, map)) = self.chol.as_mut() {
            self.a.gather_into(map, chol.values_mut());
            chol.factor_in_place()
                .map_err(|e| fail("cholesky", e.to_string()))?;
            self.stats.factorizations += 1;
            t_factored = Instant::now();
            self.dv.copy_from_slice(&self.rhs);
            chol.solve_in_place(&mut self.dv);
        } else if let Some((lu, map)) = self.lu.as_mut() {
            self.a.gather_into(map, lu.values_mut());
            lu.factor_in_place()
                .map_err(|e| fail("lu", e.to_string()))?;
            self.stats.factorizations += 1;
            t_factored = Instant::now();
            self.dv.copy_from_slice(&self.rhs);
            lu.solve_in_place(&mut self.dv)
                .map_err(|e| fail("lu", e.to_string()))?;
        } else if let Some(dense) = self.dense.as_mut() {
            self.a.write_dense_into(dense.matrix_mut());
            dense
                .factor_in_place()
                .map_err(|e| fail("dense-lu", e.to_string()))?;
            self.stats.factorizations += 1;
            t_factored = Instant::now();
            self.dv.copy_from_slice(&self.rhs);
            dense.solve_in_place(&mut self.dv);
        } else if let (Some(cg), LinearSolver::Cg { rel_tol, max_iter }) =
            (self.cg.as_mut(), self.opts.solver)
        {
            // Warm start: the previous step's Δv (zero after a reset or a failure).
            match cg.solve(&self.a, &self.rhs, &mut self.dv, rel_tol, max_iter) {
                Ok(rep) => self.stats.cg_iterations += rep.iterations as u64,
                Err(e) => {
                    self.dv.fill(0.0);
                    return Err(fail("cg", e.to_string()));
                }
            }
        }
        if let Some(k) = self.dv.iter().position(|d| !d.is_finite()) {
            self.dv.fill(0.0);
            return Err(Error::Ode(stepwise_ode::Error::NonFinite {
                step: self.stats.steps + 1,
                t: t + h,
                component: self.x.len() + k,
            }));
        }
        let t_solved = Instant::now();
        self.stats.factor_ns += ns(t_factored - t_assembled);
        self.stats.solve_ns += ns(t_solved - t_factored);
        for k in 0..self.x.len() {
            self.v[k] += self.dv[k];
            self.x[k] += h * self.v[k];
        }
        self.filter_contacts();
        self.t = t + h;
        self.stats.steps += 1;
        self.stats.update_ns += ns(t_solved.elapsed());
        Ok(())
    }

    /// Projection out of the obstacles and velocity filtering (see the module documentation).
    fn filter_contacts(&mut self) {
        if self.opts.obstacles.is_empty() {
            return;
        }
        let margin = self.opts.margin;
        for k in 0..self.x.len() / 3 {
            for sweep in 0..4 {
                let mut touched = false;
                for o in &self.opts.obstacles {
                    let p = end_vec(&self.x, k);
                    let c = o.shape.contact(&p);
                    if c.distance >= margin {
                        continue;
                    }
                    touched = true;
                    if sweep == 0 {
                        self.stats.contacts += 1;
                    }
                    let n = c.normal;
                    let p = p + (margin - c.distance) * n;
                    let mut vk = end_vec(&self.v, k);
                    let vn = vk.dot(&n);
                    if vn < 0.0 {
                        vk -= vn * n;
                        let speed = vk.norm();
                        if speed > 0.0 {
                            vk *= (1.0 - o.friction * (-vn) / speed).max(0.0);
                        }
                    }
                    for r in 0..3 {
                        self.x[3 * k + r] = p[r];
                        self.v[3 * k + r] = vk[r];
                    }
                }
                if !touched {
                    break;
                }
            }
        }
    }
}

fn ns(d: std::time::Duration) -> u64 {
    u64::try_from(d.as_nanos()).unwrap_or(u64::MAX)
}

fn end_vec(v: &[f64], k: usize) -> Vec3 {
    Vec3::new(v[3 * k], v[3 * k + 1], v[3 * k + 2])
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::springs::cloth::ClothParams;

    fn swinging_cloth(n: usize) -> SpringSystem {
        SpringSystem::cloth(&ClothParams {
            nx: n,
            ny: n,
            v_axis: Vec3::new(0.0, -0.8, 0.6),
            ..ClothParams::default()
        })
        .unwrap()
        .with_gravity(Vec3::new(0.0, -9.81, 0.0))
    }

    fn run(sys: &SpringSystem, solver: LinearSolver, steps: usize) -> BaraffWitkin {
        let opts = BwOptions {
            solver,
            ..BwOptions::default()
        };
        let mut bw = BaraffWitkin::new(sys, opts).unwrap();
        for _ in 0..steps {
            bw.step(sys, 1.0 / 60.0).unwrap();
        }
        bw
    }

    #[test]
    fn mixed_precision_cholesky_follows_the_double_precision_one() {
        let sys = swinging_cloth(12);
        let exact = run(&sys, LinearSolver::Cholesky, 30);
        let mixed = run(
            &sys,
            LinearSolver::MixedCholesky {
                rel_tol: 1e-12,
                max_iter: 50,
            },
            30,
        );
        let d = exact
            .positions()
            .iter()
            .zip(mixed.positions())
            .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
        assert!(
            d < 1e-10,
            "max |x_mixed - x_cholesky| = {d:e} m after 0.5 s"
        );
        let st = mixed.stats();
        assert_eq!(st.factorizations, 30);
        // The f32 factor is a near-exact preconditioner: a handful of refinement iterations per step.
        assert!(
            st.cg_iterations >= 30 && st.cg_iterations <= 30 * 6,
            "{st:?}"
        );
        // Every phase was timed.
        assert!(st.assemble_ns > 0 && st.factor_ns > 0 && st.solve_ns > 0);
        let bad = BwOptions {
            solver: LinearSolver::MixedCholesky {
                rel_tol: 0.0,
                max_iter: 5,
            },
            ..BwOptions::default()
        };
        assert!(BaraffWitkin::new(&sys, bad).is_err());
    }
}
