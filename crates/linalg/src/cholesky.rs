//! Sparse Cholesky, in double or single precision, with its symbolic analysis done once ([`SparseCholesky`]).

use faer::dyn_stack::{MemBuffer, MemStack, StackReq};
use faer::{MatMut, Par};

use super::NotPositiveDefinite;

/// A sparse symmetric positive definite n×n Cholesky factorization A = L Lᵀ (faer's simplicial or
/// supernodal LLᵀ, chosen by faer from the fill) on a fixed pattern.
///
/// Only the **lower triangle** (row ≥ column) of the pattern given to `new` is kept: values are written
/// for it through [`values_mut`](SparseCholesky::values_mut), in the order of
/// [`pattern`](SparseCholesky::pattern). The symbolic analysis (approximate minimum degree ordering,
/// elimination tree, supernodes) is done once in `new`, and the factor's storage is allocated there:
/// [`factor_in_place`](SparseCholesky::factor_in_place) and [`solve_in_place`](SparseCholesky::solve_in_place)
/// never allocate. Half the flops and memory of [`SparseLu`](super::SparseLu) and no pivoting, but only for SPD matrices.
pub struct SparseCholesky {
    pattern: crate::Pattern,
    values: Vec<f64>,
    symbolic: faer::sparse::linalg::cholesky::SymbolicCholesky<usize>,
    l_values: Vec<f64>,
    /// The lower triangle of P A Pᵀ (P the AMD ordering) that faer factors, with no ordering of its own,
    /// so that faer does not re-permute A on every factorization; `scatter[k]` is where `values[k]` goes
    /// in it, `perm[i]` the row of A that is row i of P A Pᵀ.
    permuted: crate::Pattern,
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
    pattern: &crate::Pattern,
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
    pub fn new(pattern: &crate::Pattern) -> crate::Result<Self> {
        use faer::sparse::SymbolicSparseColMatRef;
        use faer::sparse::linalg::cholesky::{SymmetricOrdering, factorize_symbolic_cholesky};
        let n = pattern.n();
        let mut entries = Vec::with_capacity(pattern.nnz());
        for j in 0..n {
            entries.extend(pattern.col(j).iter().filter(|&&i| i >= j).map(|&i| (i, j)));
        }
        if let Some(j) = (0..n).find(|&j| !pattern.col(j).contains(&j)) {
            return Err(crate::InvalidInput::new(format!(
                "sparse Cholesky: the pattern has no diagonal entry in column {j}"
            )));
        }
        let lower = crate::Pattern::from_entries(n, &entries)?;
        let sym =
            SymbolicSparseColMatRef::new_checked(n, n, lower.col_ptr(), None, lower.row_idx());
        // AMD: on the 64×64 cloth a geometric nested dissection (straight two-row separators, tried)
        // needed 1.7× the flops of AMD's ordering (3.6e8 against 2.2e8 multiply-adds).
        let failed = |e: faer::sparse::FaerError| {
            crate::InvalidInput::new(format!(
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
        let permuted = crate::Pattern::from_entries(n, &moved)?;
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
        let upper = crate::Pattern::from_entries(n, &upper_entries)?;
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
    /// of an iterative solver in f64 ([`BlockJacobiCg::solve_preconditioned`](super::BlockJacobiCg::solve_preconditioned)), which then converges in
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
    #[inline]
    pub fn is_single_precision(&self) -> bool {
        self.single.is_some()
    }

    /// Dimension n.
    #[inline]
    pub fn dim(&self) -> usize {
        self.pattern.n()
    }

    /// The lower-triangle pattern whose values [`values_mut`](SparseCholesky::values_mut) holds.
    #[inline]
    pub fn pattern(&self) -> &crate::Pattern {
        &self.pattern
    }

    /// Number of stored entries of the factor L (the fill).
    #[inline]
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
    #[inline]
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
