//! Running a solver over a span: the one vocabulary of every run (what an observer sees, how a run ended,
//! what is stored) and the loops that produce it.
//!
//! - [`fixed`]: fixed steps on the grid t₀ + i·h, the last step landing on t_end, with optional `t_eval`
//!   outputs and events on the cubic Hermite interpolant of each step.
//! - [`adaptive`]: Hairer's step loop with error control, dense output and events.
//! - [`events`]: event functions g(t, y) = 0, located on a step's dense output.
//!
//! The loops report to an observer through [`Sample`] and return an [`Outcome`]; the `solve_*` wrappers
//! store the samples in a [`Trajectory`] or [`Solution`]. The shared types live here and the children
//! import them from here (this module only re-exports the children's items), so there is no import circle.

pub mod adaptive;
pub mod events;
pub mod fixed;

pub use adaptive::{
    AdaptiveOptions, DEFAULT_MAX_STEPS, DEFAULT_STIFFNESS_CHECK, UROUND, adaptive_solver,
    adaptive_stepper, integrate_adaptive, integrate_adaptive_in, integrate_adaptive_with_events,
    solve_adaptive, solve_adaptive_with_events,
};
pub use events::{
    DEFAULT_SAMPLES, Direction, Event, EventAction, EventWorkspace, integrate_fixed_with_events,
    integrate_fixed_with_events_in, solve_fixed_with_events,
};
pub use fixed::{DEFAULT_MAX_FIXED_STEPS, FixedOptions, integrate_fixed, solve_fixed};

use crate::Stats;

/// What the observer of a run sees, in time order.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub enum Sample<'a> {
    /// The initial state.
    Start {
        /// Start time.
        t: f64,
        /// Initial state.
        y: &'a [f64],
    },
    /// The end of an accepted step (or of a fixed step).
    Step {
        /// Time reached.
        t: f64,
        /// State.
        y: &'a [f64],
    },
    /// The interpolated solution at a requested time (`t_eval`).
    Dense {
        /// The requested time.
        t: f64,
        /// Interpolated state.
        y: &'a [f64],
    },
    /// An event: g crossed zero at t (located to near machine precision); the state before any handler.
    Event {
        /// Index of the event function in the slice passed to the driver.
        index: usize,
        /// Event time.
        t: f64,
        /// State at the event.
        y: &'a [f64],
    },
    /// The integration continues from a state an event handler changed.
    Restart {
        /// Restart time (the event time).
        t: f64,
        /// The new state.
        y: &'a [f64],
    },
}

/// How a run ended.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Status {
    /// t_end was reached.
    Completed,
    /// A terminal event (or an event handler) stopped the run.
    Stopped {
        /// Index of the event.
        event: usize,
        /// Its time.
        t: f64,
    },
}

/// Result of a driver call: the status, the final time (the solver holds the final state) and the work.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Outcome {
    /// How the run ended.
    pub status: Status,
    /// Final time.
    pub t: f64,
    /// Work counters of the whole run (solver, interpolation and event functions).
    pub stats: Stats,
}

/// A stored trajectory: times, states (row i is the state at `t[i]`), and the solver's statistics.
#[derive(Debug, Clone, PartialEq)]
pub struct Trajectory {
    /// Output times.
    pub t: Vec<f64>,
    /// States, flattened row-major: state i is `y[i * dim..(i + 1) * dim]`.
    pub y: Vec<f64>,
    /// State dimension.
    pub dim: usize,
    /// Work counters.
    pub stats: Stats,
}

impl Trajectory {
    /// State number i.
    pub fn state(&self, i: usize) -> &[f64] {
        &self.y[i * self.dim..(i + 1) * self.dim]
    }
    /// The final state.
    pub fn last(&self) -> &[f64] {
        self.state(self.t.len() - 1)
    }
    /// Number of stored states.
    pub fn len(&self) -> usize {
        self.t.len()
    }
    /// `true` if nothing was stored.
    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }
}

/// A stored solution: the trajectory (every step, or only the `t_eval` times when given; event points and
/// restarts included), the events and the status.
#[derive(Debug, Clone, PartialEq)]
pub struct Solution {
    /// Times, states and statistics.
    pub trajectory: Trajectory,
    /// Every event, in time order.
    pub events: Vec<EventRecord>,
    /// How the run ended.
    pub status: Status,
}

impl Solution {
    /// The final stored state.
    pub fn last(&self) -> &[f64] {
        self.trajectory.last()
    }
}

/// Collects samples into a [`Solution`]: steps (or `t_eval` outputs), event points and restarts.
pub(crate) struct Collector {
    pub(crate) tr: Trajectory,
    pub(crate) events: Vec<EventRecord>,
    dense_only: bool,
}

impl Collector {
    pub(crate) fn new(dim: usize, dense_only: bool) -> Self {
        // Room for the first (up to 32) steps, at most 32 KB of states, up front: a short run on a small
        // system then stores its solution without regrowing.
        let first = (4096 / dim.max(1)).clamp(1, 32);
        Self {
            tr: Trajectory {
                t: Vec::with_capacity(first),
                y: Vec::with_capacity(first * dim),
                dim,
                stats: Stats::default(),
            },
            events: Vec::new(),
            dense_only,
        }
    }

    pub(crate) fn push(&mut self, s: Sample<'_>) {
        let (t, y) = match s {
            Sample::Start { t, y } | Sample::Step { t, y } if !self.dense_only => (t, y),
            Sample::Dense { t, y } if self.dense_only => (t, y),
            Sample::Event { index, t, y } => {
                self.events.push(EventRecord {
                    index,
                    t,
                    y: y.to_vec(),
                });
                if self.dense_only {
                    return;
                }
                (t, y)
            }
            Sample::Restart { t, y } if !self.dense_only => (t, y),
            _ => return,
        };
        self.tr.t.push(t);
        extend_small(&mut self.tr.y, y);
    }
}

/// `v.extend_from_slice(y)`, with a fixed-size copy (inline moves, no call to `memcpy`) for states of up
/// to 8 components: a small system stores every step, and the call was a third of the cost of storing it.
#[inline]
fn extend_small(v: &mut Vec<f64>, y: &[f64]) {
    macro_rules! small {
        ($($n:literal)*) => {
            match y.len() {
                $($n => {
                    let a: &[f64; $n] = y.try_into().expect("length checked");
                    v.extend_from_slice(a);
                })*
                _ => v.extend_from_slice(y),
            }
        };
    }
    small!(1 2 3 4 5 6 7 8)
}

/// One located event, as stored by the `solve_*` wrappers.
#[derive(Debug, Clone, PartialEq)]
pub struct EventRecord {
    /// Index of the event function.
    pub index: usize,
    /// Event time.
    pub t: f64,
    /// State at the event (before any handler).
    pub y: Vec<f64>,
}

/// Field-wise sum (a stepper's counters restart at every reset; a run reports the total).
pub(crate) fn add_stats(a: &Stats, b: &Stats) -> Stats {
    let mut s = *a;
    s.steps += b.steps;
    s.rejected += b.rejected;
    s.rhs_evals += b.rhs_evals;
    s.jac_evals += b.jac_evals;
    s.lu_factorizations += b.lu_factorizations;
    s.newton_iterations += b.newton_iterations;
    s.linear_solves += b.linear_solves;
    s.jac_rhs_evals += b.jac_rhs_evals;
    s.newton_failures += b.newton_failures;
    s.jac_reuses += b.jac_reuses;
    s.lu_reuses += b.lu_reuses;
    s.step_halvings += b.step_halvings;
    s.event_evals += b.event_evals;
    s
}
