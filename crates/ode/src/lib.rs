//! # stepwise-ode
//!
//! Generic ODE solvers for teaching and for trustworthy numerics, in four roles:
//!
//! - **Problem** ([`Problem`], [`SecondOrder`]): the mathematics, y' = f(t, y) written into a slice, with
//!   optional analytic Jacobian, dual-number right-hand side, exact solution and second-order form.
//! - **Scheme** ([`schemes`], [`Scheme`], [`ButcherTableau`]): coefficients with a citation, one file each.
//! - **Solver** ([`solver::ExplicitRk`], [`solver::StormerVerlet`], …, behind the traits of [`method`]:
//!   [`Method`] with [`Stepper`] and [`Adaptive`] under it): owns the state, the stage buffers and the
//!   [`Stats`]; `new` allocates, `step` never does.
//! - **Driver** ([`solve`], over the loops of [`integrate`]): steps over a span, fixed or adaptive, with
//!   events and dense output, reporting [`Sample`]s to an observer.
//!
//! Around them: [`stability`] (R(z), stability intervals, Verlet amplification), [`convergence`] (observed
//! orders over halving steps), and the [`zoo`] of reference problems.
//!
//! ```
//! use stepwise_ode::{FixedOptions, Scheme, solve_fixed, zoo};
//!
//! // The seed's worked example: dy/dt = 6y − 0.007y², y0 = 10, one RK4 step of 0.5.
//! let p = zoo::Logistic::SEED;
//! let rk4 = Scheme::by_name("rk4")?;
//! let run = solve_fixed(&p, &rk4, 0.0, &[10.0], &FixedOptions::new(0.5, 0.5)?)?;
//! assert!((run.last()[0] - 141.630).abs() < 1e-3);
//! assert_eq!(run.stats.rhs_evals, 4);
//! # Ok::<(), stepwise_ode::Error>(())
//! ```
#![deny(missing_docs)]

pub mod control;
pub mod convergence;
pub mod dense;
/// Dual numbers' old path (now [`scalar`]), kept for existing callers.
pub mod dual {
    pub use crate::scalar::Dual;
}
pub mod error;
pub mod integrate;
pub mod jacobian;
pub mod kernel;
pub mod method;
pub mod order_conditions;
pub mod problem;
pub mod scalar;
pub mod schemes;
pub mod solver;
pub mod sparsity;
pub mod stability;
pub mod stats;
pub mod tableau;
pub mod tableau_embedded;
pub mod tableau_rosenbrock;
pub mod zoo;

/// The linear algebra of the implicit solvers (dense and sparse LU, sparse Cholesky, 3×3-block sparse
/// matrices, conjugate gradients): the [`stepwise_linalg`] crate, re-exported at its path from before it
/// became a crate.
pub use stepwise_linalg as linalg;

/// The sparsity pattern's old path (it lives in [`stepwise_linalg`]; [`sparsity`] re-exports it too).
pub mod pattern {
    pub use stepwise_linalg::Pattern;
}

/// Step-size control's old path (now [`control`]), kept for existing callers.
pub mod controller {
    pub use crate::control::controller::*;
    pub use crate::control::tolerance::{Tolerance, Tolerances};
}

/// The fixed-step driver's old path (now [`integrate::fixed`]), kept for existing callers.
pub mod driver {
    pub use crate::integrate::Trajectory;
    pub use crate::integrate::fixed::*;
}

/// The adaptive driver's old path (now [`integrate::adaptive`] and the shared types of [`integrate`]),
/// kept for existing callers.
pub mod driver_adaptive {
    pub use crate::integrate::adaptive::*;
    pub use crate::integrate::{Outcome, Sample, Solution, Status};
}

/// The events' old path (now [`integrate::events`], and the fixed-step event loop in [`integrate::fixed`]),
/// kept for existing callers.
pub mod events {
    pub use crate::integrate::EventRecord;
    pub use crate::integrate::events::*;
    pub use crate::integrate::fixed::{
        integrate_fixed_with_events, integrate_fixed_with_events_in, solve_fixed_with_events,
    };
}

pub use convergence::{ConvergencePoint, ConvergenceStudy, convergence_study};
pub use error::{Error, Param, Result};
pub use integrate::{
    AdaptiveOptions, DenseSolution, Direction, Event, EventAction, EventRecord, EventWorkspace,
    FixedOptions, Outcome, Sample, Solution, SolveOptions, Status, Stepping, Trajectory,
    integrate_adaptive, integrate_adaptive_in, integrate_adaptive_with_events, integrate_fixed,
    integrate_fixed_with_events, integrate_fixed_with_events_in, solve, solve_adaptive,
    solve_adaptive_with_events, solve_fixed, solve_fixed_with_events,
};
pub use method::{Adaptive, Method, Stepper};
pub use problem::{FnProblem, Problem, Scalar, ScalarRhs, SecondOrder};
pub use scalar::Dual;
pub use schemes::Scheme;
pub use stats::Stats;
pub use tableau::ButcherTableau;
pub use tableau_embedded::EmbeddedTableau;
