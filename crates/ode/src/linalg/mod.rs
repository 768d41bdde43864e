//! Linear algebra for the implicit solvers: dense LU with partial pivoting, in place, with preallocated
//! scratch ([`DenseLu`]); sparse LU ([`SparseLu`]) and sparse Cholesky ([`SparseCholesky`]) with their
//! symbolic analysis done once; a 3×3-block sparse matrix ([`BlockSparse3`], the matrix of a spring
//! system's implicit step) and block-Jacobi preconditioned conjugate gradients on it ([`BlockJacobiCg`]).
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

/// The matrix was not (numerically) symmetric positive definite: the Cholesky factorization met a pivot
/// ≤ 0 at elimination step `pivot` (of faer's fill-reducing order), or a value was not finite.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct NotPositiveDefinite {
    /// The elimination step where the factorization failed.
    pub pivot: usize,
}

impl std::fmt::Display for NotPositiveDefinite {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "matrix is not positive definite (Cholesky pivot {} ≤ 0)",
            self.pivot
        )
    }
}

impl std::error::Error for NotPositiveDefinite {}

/// The iteration matrix I − γhJ of the sparse implicit and Rosenbrock solvers, on J's pattern with the
/// diagonal added, factored by [`SparseLu`] (symbolic analysis once, in `new`). J's values are given in
/// the order of its own pattern.
#[derive(Debug)]
pub struct SparseShiftedLu {
    /// For entry k of J's pattern, its index among the matrix's values.
    map: Vec<usize>,
    /// Index of (i, i) among the matrix's values.
    diag: Vec<usize>,
    lu: SparseLu,
}

impl SparseShiftedLu {
    /// The symbolic factorization of I − γhJ for J on `pattern`. Allocates.
    pub fn new(pattern: &crate::sparsity::Pattern) -> crate::Result<Self> {
        let full = pattern.with_diagonal();
        let index = |i: usize, j: usize| full.index(i, j).expect("J's pattern is inside I + J's");
        let map = (0..pattern.n())
            .flat_map(|j| pattern.col(j).iter().map(move |&i| (i, j)))
            .map(|(i, j)| index(i, j))
            .collect();
        let diag = (0..pattern.n()).map(|i| index(i, i)).collect();
        Ok(Self {
            map,
            diag,
            lu: SparseLu::new(&full)?,
        })
    }

    /// Writes I − gh·J (`jvals`: J's values in its pattern's order) and factors it. Allocates nothing
    /// once faer's storage has grown to the pattern's fill.
    pub fn factor(&mut self, gh: f64, jvals: &[f64]) -> Result<(), Singular> {
        assert_eq!(
            jvals.len(),
            self.map.len(),
            "SparseShiftedLu::factor: wrong length"
        );
        let vals = self.lu.values_mut();
        vals.fill(0.0);
        for &d in &self.diag {
            vals[d] = 1.0;
        }
        for (&k, &j) in self.map.iter().zip(jvals) {
            vals[k] -= gh * j;
        }
        self.lu.factor_in_place()
    }

    /// Overwrites `b` with (I − γhJ)⁻¹b, as [`SparseLu::solve_in_place`].
    pub fn solve_in_place(&mut self, b: &mut [f64]) -> Result<(), Singular> {
        self.lu.solve_in_place(b)
    }
}

/// A sparse symmetric positive definite n×n Cholesky factorization A = L Lᵀ (faer's simplicial or
/// supernodal LLᵀ, chosen by faer from the fill) on a fixed pattern.
///
/// Only the **lower triangle** (row ≥ column) of the pattern given to `new` is kept: values are written
/// for it through [`values_mut`](SparseCholesky::values_mut), in the order of
/// [`pattern`](SparseCholesky::pattern). The symbolic analysis (approximate minimum degree ordering,
/// elimination tree, supernodes) is done once in `new`, and the factor's storage is allocated there:
/// [`factor_in_place`](SparseCholesky::factor_in_place) and [`solve_in_place`](SparseCholesky::solve_in_place)
/// never allocate. Half the flops and memory of [`SparseLu`] and no pivoting, but only for SPD matrices.
pub struct SparseCholesky {
    pattern: crate::sparsity::Pattern,
    values: Vec<f64>,
    symbolic: faer::sparse::linalg::cholesky::SymbolicCholesky<usize>,
    l_values: Vec<f64>,
    /// The lower triangle of P A Pᵀ (P the AMD ordering) that faer factors, with no ordering of its own,
    /// so that faer does not re-permute A on every factorization; `scatter[k]` is where `values[k]` goes
    /// in it, `perm[i]` the row of A that is row i of P A Pᵀ.
    permuted: crate::sparsity::Pattern,
    scatter: Vec<usize>,
    perm: Vec<usize>,
    permuted_values: Vec<f64>,
    /// The right-hand side in the permuted order.
    work: Vec<f64>,
    /// The factor in single precision instead of `l_values` (see [`SparseCholesky::single_precision`]).
    single: Option<SingleFactor>,
    scratch: MemBuffer,
    factored: bool,
}

/// Storage of a single-precision factorization: the matrix, its factor and a right-hand side in f32.
struct SingleFactor {
    values: Vec<f32>,
    l_values: Vec<f32>,
    rhs: Vec<f32>,
}

/// LLᵀ of `values` (lower triangle on `pattern`) into `l_values`, in T = f64 or f32.
fn llt_numeric<T: faer::traits::RealField>(
    symbolic: &faer::sparse::linalg::cholesky::SymbolicCholesky<usize>,
    pattern: &crate::sparsity::Pattern,
    values: &[T],
    l_values: &mut [T],
    scratch: &mut MemBuffer,
) -> Result<(), NotPositiveDefinite> {
    use faer::sparse::{SparseColMatRef, SymbolicSparseColMatRef};
    let n = pattern.n();
    let sym =
        SymbolicSparseColMatRef::new_checked(n, n, pattern.col_ptr(), None, pattern.row_idx());
    let a = SparseColMatRef::new(sym, values);
    symbolic
        .factorize_numeric_llt(
            l_values,
            a,
            faer::Side::Lower,
            Default::default(),
            Par::Seq,
            MemStack::new(scratch),
            Default::default(),
        )
        .map(|_| ())
        .map_err(
            |faer::linalg::cholesky::llt::factor::LltError::NonPositivePivot { index }| {
                NotPositiveDefinite { pivot: index }
            },
        )
}

/// b ← (LLᵀ)⁻¹ b in T = f64 or f32.
fn llt_solve<T: faer::traits::RealField>(
    symbolic: &faer::sparse::linalg::cholesky::SymbolicCholesky<usize>,
    l_values: &[T],
    b: &mut [T],
    scratch: &mut MemBuffer,
) {
    use faer::sparse::linalg::cholesky::LltRef;
    let n = b.len();
    let llt = LltRef::new(symbolic, l_values);
    let rhs = MatMut::from_column_major_slice_mut(b, n, 1);
    llt.solve_in_place_with_conj(faer::Conj::No, rhs, Par::Seq, MemStack::new(scratch));
}

impl std::fmt::Debug for SparseCholesky {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("SparseCholesky")
            .field("n", &self.pattern.n())
            .field("nnz_lower", &self.values.len())
            .field("nnz_factor", &self.factor_nnz())
            .field("single_precision", &self.single.is_some())
            .field("factored", &self.factored)
            .finish_non_exhaustive()
    }
}

impl SparseCholesky {
    /// The symbolic factorization of the lower triangle of `pattern` (which must contain the diagonal)
    /// and storage for its values and factor. Allocates.
    pub fn new(pattern: &crate::sparsity::Pattern) -> crate::Result<Self> {
        use faer::sparse::SymbolicSparseColMatRef;
        use faer::sparse::linalg::cholesky::{SymmetricOrdering, factorize_symbolic_cholesky};
        let n = pattern.n();
        let mut entries = Vec::with_capacity(pattern.nnz());
        for j in 0..n {
            entries.extend(pattern.col(j).iter().filter(|&&i| i >= j).map(|&i| (i, j)));
        }
        if let Some(j) = (0..n).find(|&j| !pattern.col(j).contains(&j)) {
            return Err(crate::Error::invalid(format!(
                "sparse Cholesky: the pattern has no diagonal entry in column {j}"
            )));
        }
        let lower = crate::sparsity::Pattern::from_entries(n, &entries)?;
        let sym =
            SymbolicSparseColMatRef::new_checked(n, n, lower.col_ptr(), None, lower.row_idx());
        // AMD: on the 64×64 cloth a geometric nested dissection (straight two-row separators, tried)
        // needed 1.7× the flops of AMD's ordering (3.6e8 against 2.2e8 multiply-adds).
        let failed = |e: faer::sparse::FaerError| {
            crate::Error::invalid(format!(
                "sparse Cholesky: symbolic analysis of the {n}×{n} pattern failed: {e:?}"
            ))
        };
        let amd = factorize_symbolic_cholesky(
            sym,
            faer::Side::Lower,
            SymmetricOrdering::Amd,
            Default::default(),
        )
        .map_err(failed)?;
        // Permute once here; the symbolic analysis of P A Pᵀ in its own order is the same elimination
        // (faer re-permuted A in every numeric factorization: 4 % of a 64×64 cloth step).
        let perm: Vec<usize> = match amd.perm() {
            Some(p) => p.arrays().0.to_vec(),
            None => (0..n).collect(),
        };
        let mut inv = vec![0; n];
        for (new, &old) in perm.iter().enumerate() {
            inv[old] = new;
        }
        let moved: Vec<(usize, usize)> = entries
            .iter()
            .map(|&(i, j)| {
                let (a, b) = (inv[i], inv[j]);
                (a.max(b), a.min(b))
            })
            .collect();
        let permuted = crate::sparsity::Pattern::from_entries(n, &moved)?;
        let scatter = (0..n)
            .flat_map(|j| lower.col(j).iter().map(move |&i| (i, j)))
            .map(|(i, j)| {
                let (a, b) = (inv[i], inv[j]);
                permuted
                    .index(a.max(b), a.min(b))
                    .expect("every entry was moved into the pattern")
            })
            .collect();
        // faer reads a pattern given in its own order as the upper triangle; the numeric factorization
        // then takes the lower one (the supernodal kernel's side, so it does not transpose either).
        let upper_entries: Vec<(usize, usize)> = moved.iter().map(|&(r, c)| (c, r)).collect();
        let upper = crate::sparsity::Pattern::from_entries(n, &upper_entries)?;
        let psym =
            SymbolicSparseColMatRef::new_checked(n, n, upper.col_ptr(), None, upper.row_idx());
        let symbolic = factorize_symbolic_cholesky(
            psym,
            faer::Side::Upper,
            SymmetricOrdering::Identity,
            Default::default(),
        )
        .map_err(failed)?;
        let req = StackReq::any_of(&[
            symbolic.factorize_numeric_llt_scratch::<f64>(Par::Seq, Default::default()),
            symbolic.solve_in_place_scratch::<f64>(1, Par::Seq),
            symbolic.factorize_numeric_llt_scratch::<f32>(Par::Seq, Default::default()),
            symbolic.solve_in_place_scratch::<f32>(1, Par::Seq),
        ]);
        Ok(Self {
            values: vec![0.0; lower.nnz()],
            l_values: vec![0.0; symbolic.len_val()],
            permuted_values: vec![0.0; lower.nnz()],
            permuted,
            scatter,
            perm,
            work: vec![0.0; n],
            single: None,
            pattern: lower,
            symbolic,
            scratch: MemBuffer::new(req),
            factored: false,
        })
    }

    /// This factorization done in single precision: [`factor_in_place`](SparseCholesky::factor_in_place)
    /// rounds the values to f32 and factors them there, [`solve_in_place`](SparseCholesky::solve_in_place)
    /// solves there. About twice the speed (twice the SIMD lanes, half the memory traffic), but the
    /// answer is only as good as f32 rounding times the condition number: use it as the preconditioner
    /// of an iterative solver in f64 ([`BlockJacobiCg::solve_preconditioned`]), which then converges in
    /// a few iterations. Allocates.
    pub fn single_precision(mut self) -> Self {
        let n = self.pattern.n();
        self.single = Some(SingleFactor {
            values: vec![0.0; self.values.len()],
            l_values: vec![0.0; self.l_values.len()],
            rhs: vec![0.0; n],
        });
        self.l_values = Vec::new();
        self.factored = false;
        self
    }

    /// `true` if factor and solve are in single precision ([`single_precision`](SparseCholesky::single_precision)).
    pub fn is_single_precision(&self) -> bool {
        self.single.is_some()
    }

    /// Dimension n.
    pub fn dim(&self) -> usize {
        self.pattern.n()
    }

    /// The lower-triangle pattern whose values [`values_mut`](SparseCholesky::values_mut) holds.
    pub fn pattern(&self) -> &crate::sparsity::Pattern {
        &self.pattern
    }

    /// Number of stored entries of the factor L (the fill).
    pub fn factor_nnz(&self) -> usize {
        self.symbolic.len_val()
    }

    /// Multiply–add pairs of one numeric factorization, Σⱼ cⱼ(cⱼ + 1)/2 over the column counts cⱼ of L
    /// (what the ordering is chosen to minimise), and the number of supernodes (0 if faer chose the
    /// simplicial factorization).
    pub fn factor_flops(&self) -> (f64, usize) {
        use faer::sparse::linalg::cholesky::SymbolicCholeskyRaw;
        let tri = |c: usize| (c * (c + 1) / 2) as f64;
        match self.symbolic.raw() {
            SymbolicCholeskyRaw::Supernodal(s) => {
                let ns = s.n_supernodes();
                let mut f = 0.0;
                for k in 0..ns {
                    let w = s.supernode_end()[k] - s.supernode_begin()[k];
                    let below = s.supernode(k).pattern().len();
                    f += (0..w).map(|c| tri(w - c + below)).sum::<f64>();
                }
                (f, ns)
            }
            SymbolicCholeskyRaw::Simplicial(s) => {
                let cp = s.factor().col_ptr();
                (cp.windows(2).map(|w| tri(w[1] - w[0])).sum(), 0)
            }
        }
    }

    /// The lower-triangle values in [`pattern`](SparseCholesky::pattern)'s CSC order; writing them
    /// invalidates the factorization.
    pub fn values_mut(&mut self) -> &mut [f64] {
        self.factored = false;
        &mut self.values
    }

    /// Factors the current values, reusing the symbolic analysis. Never allocates.
    pub fn factor_in_place(&mut self) -> Result<(), NotPositiveDefinite> {
        self.factored = false;
        if let Some(k) = self.values.iter().position(|v| !v.is_finite()) {
            let col = self.pattern.col_ptr().partition_point(|&p| p <= k) - 1;
            return Err(NotPositiveDefinite { pivot: col });
        }
        match self.single.as_mut() {
            Some(sf) => {
                for (&k, &v) in self.scatter.iter().zip(&self.values) {
                    sf.values[k] = v as f32;
                }
                llt_numeric(
                    &self.symbolic,
                    &self.permuted,
                    &sf.values,
                    &mut sf.l_values,
                    &mut self.scratch,
                )?
            }
            None => {
                for (&k, &v) in self.scatter.iter().zip(&self.values) {
                    self.permuted_values[k] = v;
                }
                llt_numeric(
                    &self.symbolic,
                    &self.permuted,
                    &self.permuted_values,
                    &mut self.l_values,
                    &mut self.scratch,
                )?
            }
        }
        self.factored = true;
        Ok(())
    }

    /// Overwrites `b` with A⁻¹b (rounded through f32 if [`single_precision`](SparseCholesky::single_precision)).
    /// Never allocates. Panics if called before a successful factorization or with a `b` of the wrong
    /// length (programming errors of the caller).
    pub fn solve_in_place(&mut self, b: &mut [f64]) {
        assert!(
            self.factored,
            "SparseCholesky::solve_in_place before factor_in_place"
        );
        let n = self.pattern.n();
        assert_eq!(b.len(), n, "SparseCholesky::solve_in_place: wrong length");
        match self.single.as_mut() {
            Some(sf) => {
                for (s, &i) in sf.rhs.iter_mut().zip(&self.perm) {
                    *s = b[i] as f32;
                }
                llt_solve(&self.symbolic, &sf.l_values, &mut sf.rhs, &mut self.scratch);
                for (&s, &i) in sf.rhs.iter().zip(&self.perm) {
                    b[i] = f64::from(s);
                }
            }
            None => {
                for (w, &i) in self.work.iter_mut().zip(&self.perm) {
                    *w = b[i];
                }
                llt_solve(
                    &self.symbolic,
                    &self.l_values,
                    &mut self.work,
                    &mut self.scratch,
                );
                for (&w, &i) in self.work.iter().zip(&self.perm) {
                    b[i] = w;
                }
            }
        }
    }
}

/// A square matrix of 3×3 blocks on a fixed, structurally symmetric block pattern (block (i, j) is present
/// iff (j, i) is; every diagonal block is), stored by block rows (block CSR, columns sorted), each block
/// row-major. The matrix of a spring system's implicit step: one block per particle and per spring.
///
/// The values need not be symmetric (a non-symmetric Jacobian fits too); the conjugate-gradient solver and
/// [`SparseCholesky`] assume they are. Assembly is by slots: look up a block's slot once
/// ([`slot`](BlockSparse3::slot)), then add into [`blocks_mut`](BlockSparse3::blocks_mut)`[slot]` every
/// step. [`scalar_pattern`](BlockSparse3::scalar_pattern) gives the scalar CSC pattern and a gather map
/// for the sparse factorizations.
///
/// ```
/// use stepwise_ode::linalg::BlockSparse3;
/// // Two particles joined by one spring: blocks (0,0), (0,1), (1,0), (1,1).
/// let mut a = BlockSparse3::new(2, &[(0, 1)])?;
/// let s = a.slot(0, 1).unwrap();
/// a.blocks_mut()[s][0] = -1.0;
/// for i in 0..2 {
///     let d = a.diag_slot(i);
///     a.blocks_mut()[d] = [2.0, 0.0, 0.0, 0.0, 2.0, 0.0, 0.0, 0.0, 2.0];
/// }
/// let mut y = [0.0; 6];
/// a.mul_vec_into(&[1.0, 0.0, 0.0, 1.0, 0.0, 0.0], &mut y);
/// assert_eq!(y, [1.0, 0.0, 0.0, 2.0, 0.0, 0.0]); // the (1, 0) block is still zero
/// # Ok::<(), stepwise_ode::Error>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct BlockSparse3 {
    nb: usize,
    row_ptr: Vec<usize>,
    col_idx: Vec<usize>,
    diag: Vec<usize>,
    blocks: Vec<[f64; 9]>,
}

impl BlockSparse3 {
    /// The pattern with every diagonal block and the blocks (i, j) and (j, i) of each pair, all values
    /// zero. `InvalidInput` if an index is ≥ `nb`. Allocates.
    pub fn new(nb: usize, pairs: &[(usize, usize)]) -> crate::Result<Self> {
        if let Some(&(i, j)) = pairs.iter().find(|&&(i, j)| i >= nb || j >= nb) {
            return Err(crate::Error::invalid(format!(
                "block pattern pair ({i}, {j}) is outside the {nb}×{nb} block matrix"
            )));
        }
        let mut rows: Vec<Vec<usize>> = (0..nb).map(|i| vec![i]).collect();
        for &(i, j) in pairs {
            rows[i].push(j);
            rows[j].push(i);
        }
        let mut row_ptr = Vec::with_capacity(nb + 1);
        let mut col_idx = Vec::new();
        let mut diag = Vec::with_capacity(nb);
        row_ptr.push(0);
        for (i, mut r) in rows.into_iter().enumerate() {
            r.sort_unstable();
            r.dedup();
            let start = col_idx.len();
            diag.push(start + r.binary_search(&i).expect("the diagonal was added"));
            col_idx.extend(r);
            row_ptr.push(col_idx.len());
        }
        let nnzb = col_idx.len();
        Ok(Self {
            nb,
            row_ptr,
            col_idx,
            diag,
            blocks: vec![[0.0; 9]; nnzb],
        })
    }

    /// Number of block rows (the scalar dimension is 3·nb).
    pub fn block_dim(&self) -> usize {
        self.nb
    }

    /// Number of stored blocks.
    pub fn nnz_blocks(&self) -> usize {
        self.blocks.len()
    }

    /// The slot of block (i, j), if it is in the pattern (binary search in row i).
    pub fn slot(&self, i: usize, j: usize) -> Option<usize> {
        let (a, b) = (self.row_ptr[i], self.row_ptr[i + 1]);
        self.col_idx[a..b].binary_search(&j).ok().map(|k| a + k)
    }

    /// The slot of diagonal block (i, i).
    pub fn diag_slot(&self, i: usize) -> usize {
        self.diag[i]
    }

    /// The blocks, row-major 3×3 each (`b[3 r + c]`), in slot order.
    pub fn blocks(&self) -> &[[f64; 9]] {
        &self.blocks
    }

    /// Mutable blocks, for assembly by slot.
    pub fn blocks_mut(&mut self) -> &mut [[f64; 9]] {
        &mut self.blocks
    }

    /// Sets every block to zero (the pattern stays).
    pub fn clear(&mut self) {
        self.blocks.fill([0.0; 9]);
    }

    /// y = A x (both of length 3·nb). Never allocates.
    pub fn mul_vec_into(&self, x: &[f64], y: &mut [f64]) {
        assert!(
            x.len() == 3 * self.nb && y.len() == 3 * self.nb,
            "BlockSparse3::mul_vec_into: vectors must have 3·nb entries"
        );
        for i in 0..self.nb {
            let mut acc = [0.0; 3];
            for s in self.row_ptr[i]..self.row_ptr[i + 1] {
                let j = self.col_idx[s];
                let b = &self.blocks[s];
                let xj = &x[3 * j..3 * j + 3];
                for r in 0..3 {
                    acc[r] += b[3 * r] * xj[0] + b[3 * r + 1] * xj[1] + b[3 * r + 2] * xj[2];
                }
            }
            y[3 * i..3 * i + 3].copy_from_slice(&acc);
        }
    }

    /// The scalar (3nb × 3nb) CSC pattern of the stored blocks — the whole matrix, or its lower triangle
    /// (row ≥ column) when `lower` — and, for each of its entries in CSC order, the index into the
    /// flattened blocks (`slot * 9 + 3 r + c`) that [`gather_into`](BlockSparse3::gather_into) reads.
    /// Allocates.
    pub fn scalar_pattern(&self, lower: bool) -> (crate::sparsity::Pattern, Vec<usize>) {
        let n = 3 * self.nb;
        let mut entries = Vec::with_capacity(9 * self.blocks.len());
        for i in 0..self.nb {
            for s in self.row_ptr[i]..self.row_ptr[i + 1] {
                let j = self.col_idx[s];
                for r in 0..3 {
                    for c in 0..3 {
                        let (row, col) = (3 * i + r, 3 * j + c);
                        if !lower || row >= col {
                            entries.push((row, col));
                        }
                    }
                }
            }
        }
        let pat = crate::sparsity::Pattern::from_entries(n, &entries)
            .expect("indices are below 3·nb by construction");
        let mut map = Vec::with_capacity(pat.nnz());
        for col in 0..n {
            let (bj, c) = (col / 3, col % 3);
            for &row in pat.col(col) {
                let (bi, r) = (row / 3, row % 3);
                let s = self
                    .slot(bi, bj)
                    .expect("the entry came from a stored block");
                map.push(9 * s + 3 * r + c);
            }
        }
        (pat, map)
    }

    /// `out[k] = blocks_flat[map[k]]` for a map from [`scalar_pattern`](BlockSparse3::scalar_pattern):
    /// the values of a sparse factorization's matrix. Never allocates.
    pub fn gather_into(&self, map: &[usize], out: &mut [f64]) {
        for (o, &k) in out.iter_mut().zip(map) {
            *o = self.blocks[k / 9][k % 9];
        }
    }

    /// The dense column-major (3nb)² matrix, for tests and small checks. Allocates.
    pub fn to_dense(&self) -> Vec<f64> {
        let n = 3 * self.nb;
        let mut a = vec![0.0; n * n];
        self.write_dense_into(&mut a);
        a
    }

    /// Writes the dense column-major (3nb)² matrix into `a` (e.g. [`DenseLu::matrix_mut`]). Never
    /// allocates.
    pub fn write_dense_into(&self, a: &mut [f64]) {
        let n = 3 * self.nb;
        assert_eq!(a.len(), n * n, "BlockSparse3::write_dense_into: wrong size");
        a.fill(0.0);
        for i in 0..self.nb {
            for s in self.row_ptr[i]..self.row_ptr[i + 1] {
                let j = self.col_idx[s];
                for r in 0..3 {
                    for c in 0..3 {
                        a[(3 * i + r) + (3 * j + c) * n] = self.blocks[s][3 * r + c];
                    }
                }
            }
        }
    }
}

/// Why [`BlockJacobiCg::solve`] stopped without an answer.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum CgError {
    /// A search direction p had pᵀAp ≤ 0: A is not positive definite.
    NotPositiveDefinite {
        /// The iteration (from 0) where it happened.
        iteration: usize,
    },
    /// A diagonal block could not be inverted (singular or not finite).
    SingularPreconditioner {
        /// The block row.
        block: usize,
    },
    /// The residual did not fall below the tolerance within the iteration limit.
    DidNotConverge {
        /// Iterations done.
        iterations: usize,
        /// ‖r‖/‖b‖ reached.
        relative_residual: f64,
    },
}

impl std::fmt::Display for CgError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            CgError::NotPositiveDefinite { iteration } => write!(
                f,
                "conjugate gradients: matrix not positive definite (pᵀAp ≤ 0 at iteration {iteration})"
            ),
            CgError::SingularPreconditioner { block } => {
                write!(f, "conjugate gradients: diagonal block {block} is singular")
            }
            CgError::DidNotConverge {
                iterations,
                relative_residual,
            } => write!(
                f,
                "conjugate gradients: relative residual {relative_residual:e} after {iterations} iterations"
            ),
        }
    }
}

impl std::error::Error for CgError {}

/// A converged conjugate-gradient solve.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CgReport {
    /// Iterations done (matrix–vector products).
    pub iterations: usize,
    /// ‖b − Ax‖/‖b‖ of the recurrence residual at the end.
    pub relative_residual: f64,
}

/// Preconditioned conjugate gradients on a symmetric positive definite [`BlockSparse3`], with the
/// block-Jacobi preconditioner (the inverses of the 3×3 diagonal blocks, which capture each particle's
/// mass and its own springs' stiffness in all three directions). Owns its work vectors: `new` allocates,
/// [`solve`](BlockJacobiCg::solve) never does.
#[derive(Debug, Clone)]
pub struct BlockJacobiCg {
    r: Vec<f64>,
    z: Vec<f64>,
    p: Vec<f64>,
    q: Vec<f64>,
    inv_diag: Vec<[f64; 9]>,
}

/// The inverse of a row-major 3×3 matrix by cofactors, or `None` if it is singular or not finite.
fn inverse3(m: &[f64; 9]) -> Option<[f64; 9]> {
    let c = [
        m[4] * m[8] - m[5] * m[7],
        m[5] * m[6] - m[3] * m[8],
        m[3] * m[7] - m[4] * m[6],
    ];
    let det = m[0] * c[0] + m[1] * c[1] + m[2] * c[2];
    let scale = m.iter().fold(0.0f64, |a, x| a.max(x.abs()));
    if !det.is_finite() || det.abs() <= 1e-14 * scale * scale * scale {
        return None;
    }
    let d = 1.0 / det;
    Some([
        c[0] * d,
        (m[2] * m[7] - m[1] * m[8]) * d,
        (m[1] * m[5] - m[2] * m[4]) * d,
        c[1] * d,
        (m[0] * m[8] - m[2] * m[6]) * d,
        (m[2] * m[3] - m[0] * m[5]) * d,
        c[2] * d,
        (m[1] * m[6] - m[0] * m[7]) * d,
        (m[0] * m[4] - m[1] * m[3]) * d,
    ])
}

impl BlockJacobiCg {
    /// Work vectors for systems of `nb` blocks (dimension 3·nb). Allocates.
    pub fn new(nb: usize) -> Self {
        let n = 3 * nb;
        Self {
            r: vec![0.0; n],
            z: vec![0.0; n],
            p: vec![0.0; n],
            q: vec![0.0; n],
            inv_diag: vec![[0.0; 9]; nb],
        }
    }

    fn precondition(inv: &[[f64; 9]], r: &[f64], z: &mut [f64]) {
        for (i, m) in inv.iter().enumerate() {
            let ri = &r[3 * i..3 * i + 3];
            for row in 0..3 {
                z[3 * i + row] =
                    m[3 * row] * ri[0] + m[3 * row + 1] * ri[1] + m[3 * row + 2] * ri[2];
            }
        }
    }

    /// Solves A x = b starting from the `x` given (a warm start: the previous step's answer), until
    /// ‖b − Ax‖ ≤ `rel_tol`·‖b‖ or `max_iter` iterations. Never allocates.
    ///
    /// # Panics
    /// If the dimensions do not match the `nb` of `new` (a programming error).
    pub fn solve(
        &mut self,
        a: &BlockSparse3,
        b: &[f64],
        x: &mut [f64],
        rel_tol: f64,
        max_iter: usize,
    ) -> Result<CgReport, CgError> {
        let nb = a.block_dim();
        assert!(
            self.inv_diag.len() == nb,
            "BlockJacobiCg::solve: dimensions do not match"
        );
        for i in 0..nb {
            self.inv_diag[i] = inverse3(&a.blocks[a.diag[i]])
                .ok_or(CgError::SingularPreconditioner { block: i })?;
        }
        let inv = std::mem::take(&mut self.inv_diag);
        let result = self.solve_preconditioned(a, b, x, rel_tol, max_iter, &mut |r, z| {
            Self::precondition(&inv, r, z)
        });
        self.inv_diag = inv;
        result
    }

    /// As [`solve`](BlockJacobiCg::solve), with the caller's preconditioner: `precond(r, z)` writes
    /// z ≈ A⁻¹r, and must be symmetric positive definite (e.g. [`SparseCholesky::solve_in_place`] with
    /// the factor of a nearby matrix: a few iterations then correct the factor's staleness). Never
    /// allocates (if `precond` does not).
    ///
    /// # Panics
    /// If the dimensions do not match the `nb` of `new` (a programming error).
    pub fn solve_preconditioned(
        &mut self,
        a: &BlockSparse3,
        b: &[f64],
        x: &mut [f64],
        rel_tol: f64,
        max_iter: usize,
        precond: &mut dyn FnMut(&[f64], &mut [f64]),
    ) -> Result<CgReport, CgError> {
        let nb = a.block_dim();
        assert!(
            self.r.len() == 3 * nb && b.len() == 3 * nb && x.len() == 3 * nb,
            "BlockJacobiCg::solve: dimensions do not match"
        );
        let dot = |u: &[f64], v: &[f64]| u.iter().zip(v).map(|(a, b)| a * b).sum::<f64>();
        let bnorm = dot(b, b).sqrt();
        if bnorm == 0.0 {
            x.fill(0.0);
            return Ok(CgReport {
                iterations: 0,
                relative_residual: 0.0,
            });
        }
        a.mul_vec_into(x, &mut self.q);
        for k in 0..b.len() {
            self.r[k] = b[k] - self.q[k];
        }
        let mut rel = dot(&self.r, &self.r).sqrt() / bnorm;
        if rel <= rel_tol {
            return Ok(CgReport {
                iterations: 0,
                relative_residual: rel,
            });
        }
        precond(&self.r, &mut self.z);
        self.p.copy_from_slice(&self.z);
        let mut rz = dot(&self.r, &self.z);
        for it in 0..max_iter {
            if rel <= rel_tol {
                return Ok(CgReport {
                    iterations: it,
                    relative_residual: rel,
                });
            }
            a.mul_vec_into(&self.p, &mut self.q);
            let pq = dot(&self.p, &self.q);
            if pq.is_nan() || pq <= 0.0 {
                return Err(CgError::NotPositiveDefinite { iteration: it });
            }
            let alpha = rz / pq;
            for k in 0..b.len() {
                x[k] += alpha * self.p[k];
                self.r[k] -= alpha * self.q[k];
            }
            rel = dot(&self.r, &self.r).sqrt() / bnorm;
            if rel <= rel_tol {
                return Ok(CgReport {
                    iterations: it + 1,
                    relative_residual: rel,
                });
            }
            precond(&self.r, &mut self.z);
            let rz_new = dot(&self.r, &self.z);
            let beta = rz_new / rz;
            rz = rz_new;
            for k in 0..b.len() {
                self.p[k] = self.z[k] + beta * self.p[k];
            }
        }
        Err(CgError::DidNotConverge {
            iterations: max_iter,
            relative_residual: rel,
        })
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

    /// A random-ish SPD block matrix on a chain-plus-skip pattern: M + Σ springs' Laplacian blocks.
    fn spd_blocks(nb: usize) -> BlockSparse3 {
        let pairs: Vec<(usize, usize)> = (0..nb - 1)
            .map(|i| (i, i + 1))
            .chain((0..nb - 3).map(|i| (i, i + 3)))
            .collect();
        let mut a = BlockSparse3::new(nb, &pairs).unwrap();
        for (k, &(i, j)) in pairs.iter().enumerate() {
            // k uuᵀ for a unit u varying with k: PSD, so the sum plus the diagonal is SPD.
            let t = k as f64 * 0.7;
            let u = [t.cos() * 0.6, t.sin() * 0.6, 0.8];
            let kk = 50.0 + 10.0 * (k % 5) as f64;
            let mut m = [0.0; 9];
            for r in 0..3 {
                for c in 0..3 {
                    m[3 * r + c] = kk * u[r] * u[c];
                }
            }
            let (sii, sjj) = (a.diag_slot(i), a.diag_slot(j));
            let (sij, sji) = (a.slot(i, j).unwrap(), a.slot(j, i).unwrap());
            for e in 0..9 {
                a.blocks_mut()[sii][e] += m[e];
                a.blocks_mut()[sjj][e] += m[e];
                a.blocks_mut()[sij][e] -= m[e];
                a.blocks_mut()[sji][e] -= m[e];
            }
        }
        for i in 0..nb {
            let d = a.diag_slot(i);
            for r in 0..3 {
                a.blocks_mut()[d][4 * r] += 1.0;
            }
        }
        a
    }

    #[test]
    fn cholesky_cg_and_dense_lu_agree_on_a_block_spd_system() {
        let nb = 40;
        let a = spd_blocks(nb);
        let n = 3 * nb;
        let b: Vec<f64> = (0..n).map(|i| ((i * 7) as f64).sin()).collect();
        let x_dense = solve(&a.to_dense(), &b).unwrap();
        // y = A x agrees with the dense product.
        let mut y = vec![0.0; n];
        a.mul_vec_into(&x_dense, &mut y);
        for i in 0..n {
            assert!((y[i] - b[i]).abs() < 1e-10, "{i}");
        }
        let (pat, map) = a.scalar_pattern(true);
        let mut chol = SparseCholesky::new(&pat).unwrap();
        a.gather_into(&map, chol.values_mut());
        chol.factor_in_place().unwrap();
        let mut x = b.clone();
        chol.solve_in_place(&mut x);
        let mut cg = BlockJacobiCg::new(nb);
        let mut x_cg = vec![0.0; n];
        let rep = cg.solve(&a, &b, &mut x_cg, 1e-12, 1000).unwrap();
        assert!(rep.iterations > 0 && rep.relative_residual <= 1e-12);
        let (fpat, fmap) = a.scalar_pattern(false);
        let mut lu = SparseLu::new(&fpat).unwrap();
        a.gather_into(&fmap, lu.values_mut());
        lu.factor_in_place().unwrap();
        let mut x_lu = b.clone();
        lu.solve_in_place(&mut x_lu).unwrap();
        let scale = x_dense.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        for i in 0..n {
            assert!((x[i] - x_dense[i]).abs() < 1e-10 * scale, "cholesky {i}");
            assert!((x_lu[i] - x_dense[i]).abs() < 1e-10 * scale, "lu {i}");
            assert!((x_cg[i] - x_dense[i]).abs() < 1e-8 * scale, "cg {i}");
        }
    }

    #[test]
    fn single_precision_cholesky_preconditions_cg_to_double_precision() {
        let nb = 40;
        let a = spd_blocks(nb);
        let n = 3 * nb;
        let b: Vec<f64> = (0..n).map(|i| ((i * 7) as f64).sin()).collect();
        let x_dense = solve(&a.to_dense(), &b).unwrap();
        let (pat, map) = a.scalar_pattern(true);
        let mut single = SparseCholesky::new(&pat).unwrap().single_precision();
        assert!(single.is_single_precision());
        a.gather_into(&map, single.values_mut());
        single.factor_in_place().unwrap();
        // On its own the f32 factor is accurate only to about f32 rounding times the condition number …
        let mut x32 = b.clone();
        single.solve_in_place(&mut x32);
        let scale = x_dense.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let err32 = x32
            .iter()
            .zip(&x_dense)
            .fold(0.0f64, |m, (p, q)| m.max((p - q).abs()));
        assert!(err32 > 1e-12 * scale && err32 < 1e-3 * scale, "{err32}");
        // … as CG's preconditioner it gives the double-precision answer in a few iterations.
        let mut cg = BlockJacobiCg::new(nb);
        let mut x = vec![0.0; n];
        let rep = cg
            .solve_preconditioned(&a, &b, &mut x, 1e-13, 10, &mut |r, z| {
                z.copy_from_slice(r);
                single.solve_in_place(z);
            })
            .unwrap();
        assert!(rep.iterations <= 5, "{rep:?}");
        for i in 0..n {
            assert!((x[i] - x_dense[i]).abs() < 1e-11 * scale, "{i}");
        }
    }

    #[test]
    fn indefinite_matrices_are_reported_by_cholesky_and_cg() {
        let nb = 10;
        let mut a = spd_blocks(nb);
        // Flip one diagonal entry far negative: an indefinite symmetric matrix.
        let d = a.diag_slot(4);
        a.blocks_mut()[d][0] = -1e4;
        let (pat, map) = a.scalar_pattern(true);
        let mut chol = SparseCholesky::new(&pat).unwrap();
        a.gather_into(&map, chol.values_mut());
        assert!(chol.factor_in_place().is_err());
        let mut cg = BlockJacobiCg::new(nb);
        let b = vec![1.0; 3 * nb];
        let mut x = vec![0.0; 3 * nb];
        assert!(matches!(
            cg.solve(&a, &b, &mut x, 1e-10, 500),
            Err(CgError::NotPositiveDefinite { .. })
        ));
        assert!(BlockSparse3::new(3, &[(0, 3)]).is_err());
    }
}
