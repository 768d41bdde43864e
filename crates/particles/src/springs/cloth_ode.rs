//! A spring system's first-order Jacobian on a sparsity pattern, for the ODE crate's sparse implicit
//! solvers (`ImplicitRk::new_sparse`, `LinearImplicitEuler::new_sparse`, `Rosenbrock::new_sparse`).
//!
//! Kept apart from `cloth.rs` (which owns the dense assembly): this file only reads the system through its
//! public accessors and the per-spring blocks of [`SpringSystem::jacobian_blocks`].

use crate::springs::cloth::{End, SpringSystem};
use nalgebra::Matrix3;
use stepwise_ode::sparsity::Pattern;

impl SpringSystem {
    /// Writes J = [[0, I], [M⁻¹∂f/∂x, M⁻¹∂f/∂v]] at time t and state `y = [p; v]` on `pattern` (6m × 6m,
    /// e.g. [`sparsity_pattern`](SpringSystem::sparsity_pattern)) into `values`, in the pattern's CSC order,
    /// and returns `true`: the same entries, added in the same order, as the dense [`Problem::jacobian`]
    /// (so equal to it bit for bit), in the system's [`Definiteness`](crate::springs::spring::Definiteness).
    /// Returns `false` when the dimensions do not match or the pattern lacks a non-zero block (an undamped
    /// spring's ∂f/∂v block is zero and may be left out). Never allocates: O(nnz) plus one binary search
    /// per column of each 3×3 block.
    ///
    /// [`Problem::jacobian`]: stepwise_ode::Problem::jacobian
    pub fn sparse_jacobian_into(
        &self,
        t: f64,
        y: &[f64],
        pattern: &Pattern,
        values: &mut [f64],
    ) -> bool {
        let m3 = 3 * self.n_free();
        if pattern.n() != 2 * m3 || values.len() != pattern.nnz() || y.len() != 2 * m3 {
            return false;
        }
        values.fill(0.0);
        let (x, v) = y.split_at(m3);
        for k in 0..m3 {
            let Some(e) = pattern.index(k, m3 + k) else {
                return false;
            };
            values[e] = 1.0;
        }
        // Blocks (−K, K; K, −K) of each spring into the lower half, as `SpringSystem::jacobian` does.
        for (s, ends) in self.spring_ends().iter().enumerate() {
            let jb = self.jacobian_blocks(s, t, x, v);
            let damped = jb.dv != Matrix3::zeros();
            for (ra, rsign) in [(ends[0], -1.0), (ends[1], 1.0)] {
                let End::Free(r) = ra else { continue };
                for (ca, csign) in [(ends[0], -1.0), (ends[1], 1.0)] {
                    let End::Free(c) = ca else { continue };
                    let sign = -(rsign * csign);
                    let row = m3 + 3 * r;
                    if !add_block(pattern, values, row, 3 * c, sign, &jb.dx)
                        || (damped && !add_block(pattern, values, row, m3 + 3 * c, sign, &jb.dv))
                    {
                        return false;
                    }
                }
            }
        }
        let drag = self.drag();
        if drag != 0.0 {
            for k in 0..m3 {
                let Some(e) = pattern.index(m3 + k, m3 + k) else {
                    return false;
                };
                values[e] -= drag;
            }
        }
        // Rows of the lower half divided by their particle's mass (division, as the dense form, not a
        // multiplication by 1/m: the two agree bit for bit).
        let rows = pattern.row_idx();
        for (val, &i) in values.iter_mut().zip(rows) {
            if i >= m3 {
                *val /= self.free_mass((i - m3) / 3);
            }
        }
        true
    }
}

/// `values[(r0.., c0..)] += sign · b` for a 3×3 block on a CSC pattern; `false` if an entry is missing.
/// The three rows of a block are adjacent in a column when the pattern holds the whole block, so one
/// binary search per column finds them.
fn add_block(
    pattern: &Pattern,
    values: &mut [f64],
    r0: usize,
    c0: usize,
    sign: f64,
    b: &Matrix3<f64>,
) -> bool {
    let rows = pattern.row_idx();
    for c in 0..3 {
        let Some(e) = pattern.index(r0, c0 + c) else {
            return false;
        };
        let end = pattern.col_ptr()[c0 + c + 1];
        for r in 0..3 {
            let k = if e + r < end && rows[e + r] == r0 + r {
                e + r
            } else {
                match pattern.index(r0 + r, c0 + c) {
                    Some(k) => k,
                    None => return false,
                }
            };
            values[k] += sign * b[(r, c)];
        }
    }
    true
}
