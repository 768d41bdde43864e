//! Sparsity patterns of n×n matrices, compressed by columns: the shape a sparse Jacobian is declared or
//! detected on (`stepwise_ode::sparsity` detects one from a problem and colours its columns).

use crate::{InvalidInput, Result};

/// The positions of the structurally non-zero entries of an n×n matrix, compressed by columns (CSC), row
/// indices sorted and unique within a column. The fields are private so that every pattern keeps that
/// shape; the accessors are `#[inline]`, so a hot loop that reads [`col_ptr`](Pattern::col_ptr) and
/// [`row_idx`](Pattern::row_idx) once compiles as if it read the fields.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Pattern {
    n: usize,
    col_ptr: Vec<usize>,
    row_idx: Vec<usize>,
}

impl Pattern {
    /// A pattern from (row, column) pairs, in any order, duplicates allowed; every index must be < n.
    pub fn from_entries(n: usize, entries: &[(usize, usize)]) -> Result<Self> {
        if let Some(&(i, j)) = entries.iter().find(|&&(i, j)| i >= n || j >= n) {
            return Err(InvalidInput::pattern(format!(
                "sparsity pattern entry ({i}, {j}) is outside the {n}×{n} matrix"
            )));
        }
        let mut cols: Vec<Vec<usize>> = vec![Vec::new(); n];
        for &(i, j) in entries {
            cols[j].push(i);
        }
        let mut col_ptr = Vec::with_capacity(n + 1);
        let mut row_idx = Vec::with_capacity(entries.len());
        col_ptr.push(0);
        for mut c in cols {
            c.sort_unstable();
            c.dedup();
            row_idx.extend(c);
            col_ptr.push(row_idx.len());
        }
        Ok(Self {
            n,
            col_ptr,
            row_idx,
        })
    }

    /// The full n×n pattern.
    pub fn dense(n: usize) -> Self {
        let entries: Vec<(usize, usize)> =
            (0..n).flat_map(|j| (0..n).map(move |i| (i, j))).collect();
        Self::from_entries(n, &entries).expect("indices are in range by construction")
    }

    /// The union of this pattern and the diagonal (the pattern of I − γhJ when this is J's).
    pub fn with_diagonal(&self) -> Self {
        let mut entries: Vec<(usize, usize)> = (0..self.n)
            .flat_map(|j| self.col(j).iter().map(move |&i| (i, j)))
            .collect();
        entries.extend((0..self.n).map(|i| (i, i)));
        Self::from_entries(self.n, &entries).expect("indices are in range by construction")
    }

    /// Matrix order n.
    #[inline]
    pub fn n(&self) -> usize {
        self.n
    }

    /// Number of structural non-zeros.
    #[inline]
    pub fn nnz(&self) -> usize {
        self.row_idx.len()
    }

    /// Row indices of column j, sorted.
    #[inline]
    pub fn col(&self, j: usize) -> &[usize] {
        &self.row_idx[self.col_ptr[j]..self.col_ptr[j + 1]]
    }

    /// The position of entry (i, j) in the CSC order (its index into a values array), `None` when (i, j)
    /// is not in the pattern or out of range. A binary search in column j: O(log nnz(j)).
    #[inline]
    pub fn index(&self, i: usize, j: usize) -> Option<usize> {
        if j >= self.n {
            return None;
        }
        let lo = self.col_ptr[j];
        self.col(j).binary_search(&i).ok().map(|k| lo + k)
    }

    /// Column pointers (length n + 1): column j's entries are `col_ptr[j]..col_ptr[j + 1]`.
    #[inline]
    pub fn col_ptr(&self) -> &[usize] {
        &self.col_ptr
    }

    /// Row indices of all entries, column by column.
    #[inline]
    pub fn row_idx(&self) -> &[usize] {
        &self.row_idx
    }
}
