//! A sparse matrix of 3×3 blocks, the matrix of a spring system's implicit step ([`BlockSparse3`]).

/// A square matrix of 3×3 blocks on a fixed, structurally symmetric block pattern (block (i, j) is present
/// iff (j, i) is; every diagonal block is), stored by block rows (block CSR, columns sorted), each block
/// row-major. The matrix of a spring system's implicit step: one block per particle and per spring.
///
/// The values need not be symmetric (a non-symmetric Jacobian fits too); the conjugate-gradient solver and
/// [`SparseCholesky`](super::SparseCholesky) assume they are. Assembly is by slots: look up a block's slot once
/// ([`slot`](BlockSparse3::slot)), then add into [`blocks_mut`](BlockSparse3::blocks_mut)`[slot]` every
/// step. [`scalar_pattern`](BlockSparse3::scalar_pattern) gives the scalar CSC pattern and a gather map
/// for the sparse factorizations.
///
/// ```
/// use stepwise_linalg::BlockSparse3;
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
/// # Ok::<(), stepwise_linalg::InvalidInput>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct BlockSparse3 {
    nb: usize,
    row_ptr: Vec<usize>,
    col_idx: Vec<usize>,
    pub(super) diag: Vec<usize>,
    pub(super) blocks: Vec<[f64; 9]>,
}

impl BlockSparse3 {
    /// The pattern with every diagonal block and the blocks (i, j) and (j, i) of each pair, all values
    /// zero. `InvalidInput` if an index is ≥ `nb`. Allocates.
    pub fn new(nb: usize, pairs: &[(usize, usize)]) -> crate::Result<Self> {
        if let Some(&(i, j)) = pairs.iter().find(|&&(i, j)| i >= nb || j >= nb) {
            return Err(crate::InvalidInput::new(format!(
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
    #[inline]
    pub fn block_dim(&self) -> usize {
        self.nb
    }

    /// Number of stored blocks.
    #[inline]
    pub fn nnz_blocks(&self) -> usize {
        self.blocks.len()
    }

    /// The slot of block (i, j), if it is in the pattern (binary search in row i).
    #[inline]
    pub fn slot(&self, i: usize, j: usize) -> Option<usize> {
        let (a, b) = (self.row_ptr[i], self.row_ptr[i + 1]);
        self.col_idx[a..b].binary_search(&j).ok().map(|k| a + k)
    }

    /// The slot of diagonal block (i, i).
    #[inline]
    pub fn diag_slot(&self, i: usize) -> usize {
        self.diag[i]
    }

    /// The blocks, row-major 3×3 each (`b[3 r + c]`), in slot order.
    #[inline]
    pub fn blocks(&self) -> &[[f64; 9]] {
        &self.blocks
    }

    /// Mutable blocks, for assembly by slot.
    #[inline]
    pub fn blocks_mut(&mut self) -> &mut [[f64; 9]] {
        &mut self.blocks
    }

    /// Sets every block to zero (the pattern stays).
    #[inline]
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
    pub fn scalar_pattern(&self, lower: bool) -> (crate::Pattern, Vec<usize>) {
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
        let pat = crate::Pattern::from_entries(n, &entries)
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

    /// Writes the dense column-major (3nb)² matrix into `a` (e.g. [`DenseLu::matrix_mut`](super::DenseLu::matrix_mut)). Never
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
