//! Sparse LU with its symbolic analysis done once ([`SparseLu`]).

use faer::dyn_stack::{MemBuffer, MemStack, StackReq};
use faer::{MatMut, Par};

use super::Singular;

/// A sparse n×n LU factorization with partial pivoting (faer's supernodal or simplicial LU, chosen by
/// faer from the fill), on a fixed [`Pattern`](crate::Pattern).
///
/// The symbolic analysis (fill-reducing column ordering, elimination structure) is done once in `new`;
/// every [`factor_in_place`](SparseLu::factor_in_place) after writing new values through
/// [`values_mut`](SparseLu::values_mut) reuses it, which is what an implicit solver refactoring I − γhJ
/// with the same sparsity needs. The pattern must contain the diagonal (see
/// [`Pattern::with_diagonal`](crate::Pattern::with_diagonal)).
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
    pub fn new(pattern: &crate::Pattern) -> crate::Result<Self> {
        use faer::sparse::SymbolicSparseColMatRef;
        use faer::sparse::linalg::lu::{NumericLu, factorize_symbolic_lu};
        let n = pattern.n();
        let sym =
            SymbolicSparseColMatRef::new_checked(n, n, pattern.col_ptr(), None, pattern.row_idx());
        let symbolic = factorize_symbolic_lu(sym, Default::default()).map_err(|e| {
            crate::InvalidInput::new(format!(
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
    #[inline]
    pub fn dim(&self) -> usize {
        self.n
    }

    /// The values in the pattern's column-major (CSC) order; writing them invalidates the factorization.
    #[inline]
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
    #[inline]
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
