//! Dense LU with partial pivoting, in place, with preallocated scratch ([`DenseLu`], [`solve`]).

use faer::dyn_stack::{MemBuffer, MemStack, StackReq};
use faer::linalg::lu::partial_pivoting::{factor, solve};
use faer::perm::PermRef;
use faer::{MatMut, MatRef, Par};

use super::Singular;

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
    #[inline]
    pub fn dim(&self) -> usize {
        self.n
    }

    /// The matrix to factor, column-major (`a[i + j * n]`). Writing to it invalidates the factorization.
    #[inline]
    pub fn matrix_mut(&mut self) -> &mut [f64] {
        self.factored = false;
        &mut self.a
    }

    /// `true` after a successful [`factor_in_place`](DenseLu::factor_in_place) that no write has
    /// invalidated.
    #[inline]
    pub fn is_factored(&self) -> bool {
        self.factored
    }

    /// Factors the stored matrix in place. Never allocates. On [`Singular`] the factorization is unusable
    /// until the matrix is written and factored again.
    #[inline]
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
    #[inline]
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
