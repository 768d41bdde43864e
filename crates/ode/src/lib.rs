//! # stepwise-ode
//!
//! Generic ODE solvers for teaching and for trustworthy numerics, in four roles:
//!
//! - **Problem** ([`Problem`], [`SecondOrder`]): the mathematics, y' = f(t, y) written into a slice, with
//!   optional analytic Jacobian, dual-number right-hand side, exact solution and second-order form.
//! - **Scheme** ([`schemes`], [`Scheme`], [`ButcherTableau`]): coefficients with a citation, one file each.
//! - **Solver** ([`solver::Stepper`], [`solver::ExplicitRk`], [`solver::StormerVerlet`], …): owns the state,
//!   the stage buffers and the [`Stats`]; `new` allocates, `step` never does.
//! - **Driver** ([`integrate_fixed`], [`solve_fixed`]): steps over a span, calling an observer.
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

pub mod controller;
pub mod convergence;
pub mod dense;
pub mod driver;
pub mod driver_adaptive;
pub mod dual;
pub mod error;
pub mod events;
pub mod jacobian;
pub mod linalg;
pub mod order_conditions;
pub mod problem;
pub mod schemes;
pub mod solver;
pub mod sparsity;
pub mod stability;
pub mod stats;
pub mod tableau;
pub mod tableau_embedded;
pub mod zoo;

pub use convergence::{ConvergencePoint, ConvergenceStudy, convergence_study};
pub use driver::{FixedOptions, Trajectory, integrate_fixed, solve_fixed};
pub use driver_adaptive::{
    AdaptiveOptions, Outcome, Sample, Solution, Status, integrate_adaptive, integrate_adaptive_in,
    integrate_adaptive_with_events, solve_adaptive, solve_adaptive_with_events,
};
pub use dual::Dual;
pub use error::{Error, Param, Result};
pub use events::{
    Direction, Event, EventAction, EventRecord, EventWorkspace, integrate_fixed_with_events,
    integrate_fixed_with_events_in, solve_fixed_with_events,
};
pub use problem::{FnProblem, Problem, Scalar, ScalarRhs, SecondOrder};
pub use schemes::Scheme;
pub use stats::Stats;
pub use tableau::ButcherTableau;
pub use tableau_embedded::EmbeddedTableau;
