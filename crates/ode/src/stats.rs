//! Work counters every solver keeps.

/// How much work a solver has done. Counters only grow until the solver is reset.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Stats {
    /// Accepted steps.
    pub steps: u64,
    /// Rejected step attempts (always 0 for fixed-step schemes).
    pub rejected: u64,
    /// Evaluations of the right-hand side f(t, y) (or of the acceleration a(t, p) for second-order schemes).
    pub rhs_evals: u64,
    /// Evaluations of the Jacobian.
    pub jac_evals: u64,
    /// LU factorizations.
    pub lu_factorizations: u64,
    /// Newton iterations.
    pub newton_iterations: u64,
    /// Linear solves with a factorized matrix.
    pub linear_solves: u64,
}
