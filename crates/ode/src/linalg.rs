//! Dense linear algebra for the implicit solvers: LU with partial pivoting, in place, with preallocated
//! scratch.
//!
//! This module is the only place in the workspace that names `faer`: its API moves between minor versions,
//! so everything else talks to [`DenseLu`]. Matrices are plain column-major `f64` slices
//! (`a[i + j * n]` is row i, column j), the layout of [`crate::Problem::jacobian`].
//!
//! ```
//! use stepwise_ode::linalg::DenseLu;
//!
//! // [[2, 1], [1, 3]] x = [3, 5]  →  x = [0.8, 1.4]
//! let mut lu = DenseLu::new(2);
//! lu.matrix_mut().copy_from_slice(&[2.0, 1.0, 1.0, 3.0]);
//! lu.factor_in_place()?;
//! let mut b = [3.0, 5.0];
//! lu.solve_in_place(&mut b);
//! assert!((b[0] - 0.8).abs() < 1e-15 && (b[1] - 1.4).abs() < 1e-15);
//! # Ok::<(), stepwise_ode::linalg::Singular>(())
//! ```

use faer::dyn_stack::{MemBuffer, MemStack, StackReq};
use faer::linalg::lu::partial_pivoting::{factor, solve};
use faer::perm::PermRef;
use faer::{MatMut, MatRef, Par};

/// The matrix was singular to working precision: a pivot of U was zero, non-finite, or below
/// n·ε·max|aᵢⱼ| (so a solve would amplify rounding by more than 1/(nε)).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Singular {
    /// Index of the first offending pivot (column of U).
    pub pivot: usize,
}

impl std::fmt::Display for Singular {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "matrix is singular to working precision at pivot {}",
            self.pivot
        )
    }
}

impl std::error::Error for Singular {}

/// A dense n×n LU factorization P A = L U with partial pivoting, stored in place.
///
/// `new` allocates the matrix, the permutation and faer's scratch once;
/// [`factor_in_place`](DenseLu::factor_in_place) and [`solve_in_place`](DenseLu::solve_in_place) never
/// allocate on the thread that called `new` (on another thread, faer's per-thread kernel scratch is
/// allocated once). Write the matrix through [`matrix_mut`](DenseLu::matrix_mut), factor, then solve as
/// often as needed.
pub struct DenseLu {
    n: usize,
    /// Column-major storage: A before factoring, L (unit lower, below the diagonal) and U after.
    a: Vec<f64>,
    perm: Vec<usize>,
    perm_inv: Vec<usize>,
    scratch: MemBuffer,
    factored: bool,
}

impl std::fmt::Debug for DenseLu {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("DenseLu")
            .field("n", &self.n)
            .field("factored", &self.factored)
            .finish_non_exhaustive()
    }
}

impl Clone for DenseLu {
    fn clone(&self) -> Self {
        let mut c = DenseLu::new(self.n);
        c.a.copy_from_slice(&self.a);
        c.perm.copy_from_slice(&self.perm);
        c.perm_inv.copy_from_slice(&self.perm_inv);
        c.factored = self.factored;
        c
    }
}

impl DenseLu {
    /// Storage for an n×n system (the zero matrix, not yet factored). Allocates.
    pub fn new(n: usize) -> Self {
        let req = StackReq::any_of(&[
            factor::lu_in_place_scratch::<usize, f64>(n, n, Par::Seq, Default::default()),
            solve::solve_in_place_scratch::<usize, f64>(n, 1, Par::Seq),
        ]);
        let mut lu = Self {
            n,
            a: vec![0.0; n * n],
            perm: (0..n).collect(),
            perm_inv: (0..n).collect(),
            scratch: MemBuffer::new(req),
            factored: false,
        };
        // faer's blocked kernels (n > 16) allocate a per-thread scratch slab on first use. One factor and
        // solve of a diagonally dominant matrix here makes that happen at construction, so that the
        // constructing thread's later factorizations and solves never allocate.
        if n > 0 {
            for (k, v) in lu.a.iter_mut().enumerate() {
                *v = if k % (n + 1) == 0 {
                    n as f64 + 1.0
                } else {
                    1.0
                };
            }
            let mut b = vec![1.0; n];
            if lu.factor_in_place().is_ok() {
                lu.solve_in_place(&mut b);
            }
            lu.a.fill(0.0);
            lu.factored = false;
        }
        lu
    }

    /// Dimension n.
    pub fn dim(&self) -> usize {
        self.n
    }

    /// The matrix to factor, column-major (`a[i + j * n]`). Writing to it invalidates the factorization.
    pub fn matrix_mut(&mut self) -> &mut [f64] {
        self.factored = false;
        &mut self.a
    }

    /// `true` after a successful [`factor_in_place`](DenseLu::factor_in_place) that no write has
    /// invalidated.
    pub fn is_factored(&self) -> bool {
        self.factored
    }

    /// Factors the stored matrix in place. Never allocates. On [`Singular`] the factorization is unusable
    /// until the matrix is written and factored again.
    pub fn factor_in_place(&mut self) -> Result<(), Singular> {
        let n = self.n;
        // The threshold is relative to the matrix's own scale, read before the factors overwrite it.
        let scale = self.a.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        if !scale.is_finite() {
            let pivot = self.a.iter().position(|x| !x.is_finite()).unwrap_or(0) / n.max(1);
            return Err(Singular { pivot });
        }
        let stack = MemStack::new(&mut self.scratch);
        let mat = MatMut::from_column_major_slice_mut(&mut self.a, n, n);
        factor::lu_in_place(
            mat,
            &mut self.perm,
            &mut self.perm_inv,
            Par::Seq,
            stack,
            Default::default(),
        );
        let tiny = n as f64 * f64::EPSILON * scale;
        if let Some(pivot) = (0..n).find(|&k| {
            let u = self.a[k + k * n];
            !u.is_finite() || u.abs() <= tiny
        }) {
            return Err(Singular { pivot });
        }
        self.factored = true;
        Ok(())
    }

    /// Overwrites `b` with A⁻¹b. Never allocates.
    ///
    /// # Panics
    /// If the matrix is not factored or `b` does not have n entries (both are programming errors inside a
    /// solver, not user input).
    pub fn solve_in_place(&mut self, b: &mut [f64]) {
        assert!(
            self.factored,
            "DenseLu::solve_in_place before a successful factorization"
        );
        let n = self.n;
        let lu = MatRef::from_column_major_slice(&self.a, n, n);
        let perm = PermRef::new_checked(&self.perm, &self.perm_inv, n);
        let rhs = MatMut::from_column_major_slice_mut(b, n, 1);
        let stack = MemStack::new(&mut self.scratch);
        solve::solve_in_place(lu, lu, perm, rhs, Par::Seq, stack);
    }
}

/// Solves A x = b for a column-major n×n `a` (allocating convenience wrapper over [`DenseLu`]).
pub fn solve(a: &[f64], b: &[f64]) -> Result<Vec<f64>, Singular> {
    let n = b.len();
    assert_eq!(
        a.len(),
        n * n,
        "linalg::solve: A must be n×n for n = b.len()"
    );
    let mut lu = DenseLu::new(n);
    lu.matrix_mut().copy_from_slice(a);
    lu.factor_in_place()?;
    let mut x = b.to_vec();
    lu.solve_in_place(&mut x);
    Ok(x)
}

/// A sparse n×n LU factorization with partial pivoting (faer's supernodal or simplicial LU, chosen by
/// faer from the fill), on a fixed [`Pattern`](crate::sparsity::Pattern).
///
/// The symbolic analysis (fill-reducing column ordering, elimination structure) is done once in `new`;
/// every [`factor_in_place`](SparseLu::factor_in_place) after writing new values through
/// [`values_mut`](SparseLu::values_mut) reuses it, which is what an implicit solver refactoring I − γhJ
/// with the same sparsity needs. The pattern must contain the diagonal (see
/// [`Pattern::with_diagonal`](crate::sparsity::Pattern::with_diagonal)).
pub struct SparseLu {
    n: usize,
    col_ptr: Vec<usize>,
    row_idx: Vec<usize>,
    values: Vec<f64>,
    symbolic: faer::sparse::linalg::lu::SymbolicLu<usize>,
    numeric: faer::sparse::linalg::lu::NumericLu<usize, f64>,
    scratch: MemBuffer,
    factored: bool,
}

impl std::fmt::Debug for SparseLu {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("SparseLu")
            .field("n", &self.n)
            .field("nnz", &self.values.len())
            .field("factored", &self.factored)
            .finish_non_exhaustive()
    }
}

impl SparseLu {
    /// The symbolic factorization of `pattern` and storage for its values (all zero). Allocates.
    pub fn new(pattern: &crate::sparsity::Pattern) -> crate::Result<Self> {
        use faer::sparse::SymbolicSparseColMatRef;
        use faer::sparse::linalg::lu::{NumericLu, factorize_symbolic_lu};
        let n = pattern.n();
        let sym =
            SymbolicSparseColMatRef::new_checked(n, n, pattern.col_ptr(), None, pattern.row_idx());
        let symbolic = factorize_symbolic_lu(sym, Default::default()).map_err(|e| {
            crate::Error::invalid(format!(
                "sparse LU: symbolic analysis of the {n}×{n} pattern failed: {e:?}"
            ))
        })?;
        let req = StackReq::any_of(&[
            symbolic.factorize_numeric_lu_scratch::<f64>(Par::Seq, Default::default()),
            symbolic.solve_in_place_scratch::<f64>(1, Par::Seq),
        ]);
        Ok(Self {
            n,
            col_ptr: pattern.col_ptr().to_vec(),
            row_idx: pattern.row_idx().to_vec(),
            values: vec![0.0; pattern.nnz()],
            symbolic,
            numeric: NumericLu::new(),
            scratch: MemBuffer::new(req),
            factored: false,
        })
    }

    /// Dimension n.
    pub fn dim(&self) -> usize {
        self.n
    }

    /// The values in the pattern's column-major (CSC) order; writing them invalidates the factorization.
    pub fn values_mut(&mut self) -> &mut [f64] {
        self.factored = false;
        &mut self.values
    }

    /// Factors the current values, reusing the symbolic analysis. A structurally or numerically singular
    /// matrix is [`Singular`] (the pivot index is faer's elimination step where no pivot was found).
    pub fn factor_in_place(&mut self) -> Result<(), Singular> {
        use faer::sparse::{SparseColMatRef, SymbolicSparseColMatRef};
        self.factored = false;
        if self.values.iter().any(|v| !v.is_finite()) {
            return Err(Singular { pivot: 0 });
        }
        let sym = SymbolicSparseColMatRef::new_checked(
            self.n,
            self.n,
            &self.col_ptr,
            None,
            &self.row_idx,
        );
        let a = SparseColMatRef::new(sym, &self.values);
        let stack = MemStack::new(&mut self.scratch);
        match self.symbolic.factorize_numeric_lu(
            &mut self.numeric,
            a,
            Par::Seq,
            stack,
            Default::default(),
        ) {
            Ok(_) => {
                self.factored = true;
                Ok(())
            }
            Err(faer::sparse::linalg::LuError::SymbolicSingular { index }) => {
                Err(Singular { pivot: index })
            }
            Err(_) => Err(Singular { pivot: 0 }),
        }
    }

    /// Overwrites `b` with A⁻¹b. A result that is not finite (a numerically zero pivot that partial
    /// pivoting could not avoid) is [`Singular`]. Panics if called before a successful factorization or
    /// with a `b` of the wrong length (both are programming errors of the caller).
    pub fn solve_in_place(&mut self, b: &mut [f64]) -> Result<(), Singular> {
        use faer::sparse::linalg::lu::LuRef;
        assert!(
            self.factored,
            "SparseLu::solve_in_place before factor_in_place"
        );
        assert_eq!(b.len(), self.n, "SparseLu::solve_in_place: wrong length");
        let lu = LuRef::new_unchecked(&self.symbolic, &self.numeric);
        let rhs = MatMut::from_column_major_slice_mut(b, self.n, 1);
        lu.solve_in_place_with_conj(
            faer::Conj::No,
            rhs,
            Par::Seq,
            MemStack::new(&mut self.scratch),
        );
        match b.iter().position(|x| !x.is_finite()) {
            Some(i) => Err(Singular { pivot: i }),
            None => Ok(()),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn solves_a_system_that_needs_pivoting() {
        // A zero in the (0, 0) position: LU without pivoting would divide by it.
        let a = [0.0, 2.0, 1.0, 1.0, 1.0, 0.0, 3.0, 1.0, 4.0]; // column-major
        let x_true = [1.0, -2.0, 0.5];
        let mut b = [0.0; 3];
        for i in 0..3 {
            for j in 0..3 {
                b[i] += a[i + 3 * j] * x_true[j];
            }
        }
        let x = solve(&a, &b).unwrap();
        for i in 0..3 {
            assert!((x[i] - x_true[i]).abs() < 1e-14, "{x:?}");
        }
    }

    #[test]
    fn reports_singular_matrices() {
        let a = [1.0, 2.0, 2.0, 4.0];
        assert_eq!(solve(&a, &[1.0, 1.0]), Err(Singular { pivot: 1 }));
        assert!(solve(&[f64::NAN, 0.0, 0.0, 1.0], &[1.0, 1.0]).is_err());
        assert!(solve(&[0.0; 4], &[1.0, 1.0]).is_err());
    }

    #[test]
    fn refactoring_reuses_storage() {
        let mut lu = DenseLu::new(2);
        for k in 1..4 {
            let d = k as f64;
            lu.matrix_mut().copy_from_slice(&[d, 0.0, 0.0, 2.0 * d]);
            lu.factor_in_place().unwrap();
            let mut b = [d, d];
            lu.solve_in_place(&mut b);
            assert_eq!(b, [1.0, 0.5]);
        }
    }

    #[test]
    fn sparse_lu_matches_dense_and_reuses_its_symbolic_analysis() {
        use crate::sparsity::Pattern;
        // A tridiagonal matrix plus a far corner entry (so the ordering has something to do).
        let n = 30;
        let mut entries = vec![(n - 1, 0), (0, n - 1)];
        for i in 0..n {
            entries.push((i, i));
            if i + 1 < n {
                entries.push((i + 1, i));
                entries.push((i, i + 1));
            }
        }
        let pat = Pattern::from_entries(n, &entries).unwrap();
        let mut sp = SparseLu::new(&pat).unwrap();
        for round in 0..2 {
            let scale = 1.0 + round as f64;
            let mut dense = DenseLu::new(n);
            {
                let v = sp.values_mut();
                for j in 0..n {
                    for (k, &i) in pat.col(j).iter().enumerate() {
                        let x = if i == j {
                            4.0 * scale
                        } else {
                            -1.0 - 0.1 * (i + 2 * j) as f64 / n as f64
                        };
                        v[pat.col_ptr()[j] + k] = x;
                        dense.matrix_mut()[i + j * n] = x;
                    }
                }
            }
            sp.factor_in_place().unwrap();
            dense.factor_in_place().unwrap();
            let b: Vec<f64> = (0..n).map(|i| (i as f64).sin()).collect();
            let (mut x1, mut x2) = (b.clone(), b.clone());
            sp.solve_in_place(&mut x1).unwrap();
            dense.solve_in_place(&mut x2);
            for i in 0..n {
                assert!(
                    (x1[i] - x2[i]).abs() < 1e-13,
                    "round {round}, {i}: {} vs {}",
                    x1[i],
                    x2[i]
                );
            }
        }
    }

    #[test]
    fn structurally_singular_sparse_matrix_is_an_error() {
        use crate::sparsity::Pattern;
        // Column 1 is empty: no pivot can be found for it.
        let pat = Pattern::from_entries(3, &[(0, 0), (2, 2), (1, 0)]).unwrap();
        let mut sp = SparseLu::new(&pat).unwrap();
        sp.values_mut().copy_from_slice(&[1.0, 2.0, 3.0]);
        assert!(sp.factor_in_place().is_err());
        // Structurally fine, numerically singular: [[1, 1], [1, 1]] fails at the factorization or the
        // solve, never with a silent non-finite answer.
        let mut sp = SparseLu::new(&Pattern::dense(2)).unwrap();
        sp.values_mut().copy_from_slice(&[1.0, 1.0, 1.0, 1.0]);
        let failed = match sp.factor_in_place() {
            Err(_) => true,
            Ok(()) => sp.solve_in_place(&mut [1.0, 2.0]).is_err(),
        };
        assert!(failed);
    }
}
