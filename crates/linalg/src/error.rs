//! Why a constructor refused its input ([`InvalidInput`]) and why a factorization failed: [`Singular`] (the
//! LU factorizations) and [`NotPositiveDefinite`] (Cholesky).

/// The caller passed something the linear algebra cannot take: an index outside the matrix, a pattern
/// without its diagonal where one is needed, a pattern the symbolic analysis rejects.
///
/// Displayed as `invalid input: {what}`, as `stepwise_ode::Error::InvalidInput` is, which it converts into
/// (naming its `pattern` parameter when [`in_pattern`](InvalidInput::in_pattern)).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct InvalidInput {
    /// What is wrong, in words a student understands.
    pub what: String,
    /// `true` when the invalid value is a sparsity pattern's own entries ([`Pattern::from_entries`]), so
    /// that a caller can name the argument that holds the pattern.
    ///
    /// [`Pattern::from_entries`]: crate::Pattern::from_entries
    pub in_pattern: bool,
}

impl InvalidInput {
    /// Invalid input described by `what`, not about a pattern's entries.
    pub fn new(what: impl Into<String>) -> Self {
        Self {
            what: what.into(),
            in_pattern: false,
        }
    }

    /// Invalid entries of a sparsity pattern, described by `what`.
    pub fn pattern(what: impl Into<String>) -> Self {
        Self {
            what: what.into(),
            in_pattern: true,
        }
    }
}

impl std::fmt::Display for InvalidInput {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "invalid input: {}", self.what)
    }
}

impl std::error::Error for InvalidInput {}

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
