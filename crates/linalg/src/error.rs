//! Why a factorization failed: [`Singular`] (the LU factorizations) and [`NotPositiveDefinite`] (Cholesky).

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
