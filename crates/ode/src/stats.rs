//! Work counters every solver keeps.

/// How much work a solver has done. Counters only grow until the solver is reset.
///
/// With the `serde` feature it serializes as an object of its counters, in this order (the keys of
/// `stepwise solve --json`'s `stats`).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct Stats {
    /// Accepted steps.
    pub steps: u64,
    /// Rejected step attempts (always 0 for fixed-step schemes).
    pub rejected: u64,
    /// Evaluations of the right-hand side f(t, y) (or of the acceleration a(t, p) for second-order schemes).
    pub rhs_evals: u64,
    /// Evaluations of the Jacobian.
    pub jac_evals: u64,
    /// Right-hand-side evaluations spent building Jacobians (n + 1 per finite-difference Jacobian, n
    /// dual-number evaluations per forward-mode one); not included in `rhs_evals`.
    pub jac_rhs_evals: u64,
    /// LU factorizations.
    pub lu_factorizations: u64,
    /// Newton iterations.
    pub newton_iterations: u64,
    /// Linear solves with a factorized matrix.
    pub linear_solves: u64,
    /// Newton solves that failed to converge (each is retried with a fresh Jacobian or a halved step).
    pub newton_failures: u64,
    /// Step halvings an implicit solver made because Newton failed at the full step.
    pub step_halvings: u64,
    /// Step attempts rejected because Newton failed or the iteration matrix was singular, not for the error
    /// test: an implicit solver's step halvings, and a Rosenbrock method's singular matrices (which are
    /// also counted in `rejected`; the error-test rejections are the rest of it).
    pub rejected_newton: u64,
    /// Steps whose Newton iteration used a Jacobian evaluated in an earlier step.
    pub jac_reuses: u64,
    /// Implicit stage solves that used an LU factorization made for an earlier step or stage.
    pub lu_reuses: u64,
    /// Evaluations of event functions g(t, y) (sampling and root finding).
    pub event_evals: u64,
}
