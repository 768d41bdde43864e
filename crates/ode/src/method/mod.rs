//! The solver traits, one hierarchy: [`Method`] carries what every solver has (name, order, reset, its
//! state and its work counters); [`Stepper`] adds the fixed step, [`Adaptive`] the step attempt with error
//! control, the initial step guess and dense output. A solver that runs both ways (an embedded pair, a
//! Rosenbrock method, Radau IIA) implements [`Method`] once and both sub-traits, so its accessors and its
//! `reset` are the same whichever driver calls it.
//!
//! The solvers themselves live in [`crate::solver`] (one file per family). This module imports no driver:
//! [`crate::integrate`] is built on these traits, never the other way round.

use crate::control::Tolerances;
use crate::dense::DenseOutput;
use crate::{Problem, Result, Stats};

/// What every solver has: a name and an order, a state `(t, y)` it owns, a way to restart it, and the work
/// it has done.
///
/// Supertrait of [`Stepper`] and [`Adaptive`]; its methods are callable through `dyn Stepper<P>` and
/// `dyn Adaptive<P>`. For a solver that implements both (say [`crate::solver::AdaptiveRk`]) and a problem
/// type the call cannot infer, name the problem: `Method::<P>::y(&solver)`.
pub trait Method<P: Problem + ?Sized> {
    /// The scheme's kebab-case name.
    fn name(&self) -> &str;
    /// The scheme's global order of convergence (of the propagated solution, for a pair).
    fn order(&self) -> u32;
    /// Starts a new integration at `(t0, y0)`: checks `y0` against the problem, clears the statistics (and
    /// an adaptive solver's controller memory), allocates only if the dimension changes. Solvers that keep
    /// f(t0, y0) (an embedded pair's first stage, Radau IIA's) evaluate it here, and count it.
    fn reset(&mut self, problem: &P, t0: f64, y0: &[f64]) -> Result<()>;
    /// Current time.
    fn t(&self) -> f64;
    /// Current state.
    fn y(&self) -> &[f64];
    /// Work done since the last reset.
    fn stats(&self) -> &Stats;
}

/// A one-step solver advancing its own state `(t, y)` by steps of a given size.
///
/// Implemented by every scheme; the fixed-step driver ([`crate::integrate_fixed`]) calls it in a loop.
pub trait Stepper<P: Problem + ?Sized>: Method<P> {
    /// Advances the state by `h > 0`. Never allocates.
    fn step(&mut self, problem: &P, h: f64) -> Result<()>;
}

/// The outcome of one step attempt: data, not an error.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Attempt {
    /// The step was accepted; the solver's state is now at t + h.
    Accepted {
        /// The step just taken.
        h: f64,
        /// Its error norm (≤ 1).
        err: f64,
        /// The controller's proposal for the next step.
        h_next: f64,
    },
    /// The step was rejected; the state is unchanged.
    Rejected {
        /// The step that failed.
        h: f64,
        /// Its error norm (> 1, or not finite).
        err: f64,
        /// The smaller step to try next.
        h_next: f64,
    },
}

/// A solver with error control: the adaptive driver ([`crate::integrate_adaptive`]) calls it in a loop.
///
/// Owns its state, stages, controller, dense-output buffers and [`Stats`]; after construction no method
/// allocates.
pub trait Adaptive<P: Problem + ?Sized>: Method<P> {
    /// Continues from a state changed from outside (an event handler): discards the FSAL stage and the
    /// dense output, re-evaluates f(t, y); keeps the statistics and the controller's error memory.
    fn restart(&mut self, problem: &P, t: f64, y: &[f64]) -> Result<()>;
    /// Hairer's initial step guess (one extra evaluation of f), at most `h_max`, forward in time.
    fn initial_step(&mut self, problem: &P, tol: &Tolerances, h_max: f64) -> f64;
    /// Tries a step of size `h > 0`; on acceptance the state advances, and the next proposal is at most
    /// `h_max`.
    fn attempt(&mut self, problem: &P, h: f64, tol: &Tolerances, h_max: f64) -> Result<Attempt>;
    /// Makes [`dense`](Adaptive::dense) valid over the last accepted step (may evaluate extra stages:
    /// DOP853 needs three). Fails if no step has been accepted since the last (re)start.
    fn prepare_dense(&mut self, problem: &P) -> Result<()>;
    /// The interpolant of the last accepted step (after [`prepare_dense`](Adaptive::prepare_dense)).
    fn dense(&self) -> &DenseOutput;
    /// Size of the last accepted step, if any since the last reset.
    fn last_step(&self) -> Option<f64>;
    /// The boundary of the stability region on the negative real axis that Hairer's stiffness test
    /// compares h·|λ| with (DOPRI5 3.25, DOP853 6.1); `None` (the default) if the solver has no test.
    fn stiffness_bound(&self) -> Option<f64> {
        None
    }
    /// Hairer's estimate h·|λ| ≈ h‖f(t + h, y₁) − f(t + h, Y)‖ / ‖y₁ − Y‖ of the last accepted step, from
    /// two of its own stages at t + h (no extra evaluation); valid right after an accepted attempt, `None`
    /// if unavailable.
    fn h_lambda(&self) -> Option<f64> {
        None
    }
}

/// The adaptive solver trait's first name, kept for existing callers.
pub use Adaptive as AdaptiveStepper;
