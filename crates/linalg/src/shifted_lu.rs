//! The sparse iteration matrix I − γhJ of the implicit and Rosenbrock solvers ([`SparseShiftedLu`]).

use super::{Singular, SparseLu};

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
    pub fn new(pattern: &crate::Pattern) -> crate::Result<Self> {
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
    #[inline]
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
    #[inline]
    pub fn solve_in_place(&mut self, b: &mut [f64]) -> Result<(), Singular> {
        self.lu.solve_in_place(b)
    }
}
