//! Running a solver over a span: the one vocabulary of every run (what an observer sees, how a run ended,
//! what is stored) and the loops that produce it.
//!
//! - [`solve`]: the one entry (as SciPy's `solve_ivp`): a scheme, a span and [`SolveOptions`] (fixed or
//!   adaptive steps, `t_eval`, dense output), events; the `solve_*` and `integrate_*` functions are thin
//!   wrappers over the same two loops.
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
mod solve;

pub use adaptive::{
    AdaptiveOptions, DEFAULT_MAX_STEPS, DEFAULT_STIFFNESS_CHECK, UROUND, adaptive_solver,
    adaptive_stepper, integrate_adaptive, integrate_adaptive_in, integrate_adaptive_with_events,
    solve_adaptive, solve_adaptive_with_events,
};
pub use events::{DEFAULT_SAMPLES, Direction, Event, EventAction, EventWorkspace};
pub use fixed::{
    DEFAULT_MAX_FIXED_STEPS, FixedOptions, integrate_fixed, integrate_fixed_with_events,
    integrate_fixed_with_events_in, solve_fixed, solve_fixed_with_events,
};
pub use solve::{SolveOptions, Stepping, solve};

use crate::dense::DenseOutput;
use crate::kernel::const_dispatch;
use crate::{Error, Result, Stats};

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
    /// The interpolant of the step just taken, over [`t_start`](DenseOutput::t_start) …
    /// [`t_end`](DenseOutput::t_end) of `dense`; sent before the step's other samples, and only when every
    /// step's interpolant was asked for ([`SolveOptions::dense_output`]).
    Interpolant {
        /// The step's dense output.
        dense: &'a DenseOutput,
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
    /// The solution at any time of the run, when asked for ([`SolveOptions::dense_output`]).
    pub dense: Option<DenseSolution>,
}

impl Solution {
    /// The final stored state.
    pub fn last(&self) -> &[f64] {
        self.trajectory.last()
    }
}

/// Collects samples into a [`Solution`]: steps (or `t_eval` outputs), event points and restarts, and the
/// step interpolants when asked for.
pub(crate) struct Collector {
    tr: Trajectory,
    events: Vec<EventRecord>,
    dense_only: bool,
    dense: Option<DenseSolution>,
}

impl Collector {
    /// Storage for a run of dimension `dim`: only the `t_eval` outputs when `dense_only`, every step's
    /// interpolant too when `interpolants`.
    pub(crate) fn new(dim: usize, dense_only: bool, interpolants: bool) -> Self {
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
            dense: interpolants.then(|| DenseSolution {
                t_final: f64::NAN,
                y_final: vec![0.0; dim],
                steps: Vec::new(),
            }),
        }
    }

    pub(crate) fn push(&mut self, s: Sample<'_>) {
        if let Some(d) = &mut self.dense {
            d.push(s);
        }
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

    /// The solution of a run that ended with `out`.
    pub(crate) fn finish(mut self, out: Outcome) -> Solution {
        self.tr.stats = out.stats;
        Solution {
            trajectory: self.tr,
            events: self.events,
            status: out.status,
            dense: self.dense,
        }
    }
}

/// The continuous solution of a run ([`SolveOptions::dense_output`]): the interpolant of every step, so the
/// solution can be evaluated at any time of the run after it ended (as SciPy's `OdeSolution`).
///
/// Each step's interpolant is the one `t_eval` outputs and events use: the pair's continuous extension
/// (DOPRI5, DOP853, …), the collocation polynomial (Radau IIA), the Rosenbrock method's own or the cubic
/// Hermite interpolant (fixed steps). At a time where a step ends the next step's start is used, which is
/// the exact state there; at an event whose handler changed the state, that is the changed state.
#[derive(Debug, Clone, PartialEq)]
pub struct DenseSolution {
    t_final: f64,
    y_final: Vec<f64>,
    steps: Vec<DenseOutput>,
}

impl DenseSolution {
    fn push(&mut self, s: Sample<'_>) {
        match s {
            Sample::Interpolant { dense } => self.steps.push(dense.clone()),
            Sample::Start { t, y }
            | Sample::Step { t, y }
            | Sample::Event { t, y, .. }
            | Sample::Restart { t, y } => {
                self.t_final = t;
                self.y_final.copy_from_slice(y);
            }
            _ => {}
        }
    }

    /// Start of the run.
    pub fn t_start(&self) -> f64 {
        self.steps.first().map_or(self.t_final, |d| d.t_start())
    }

    /// End of the run (t_end, or the time of the event that stopped it).
    pub fn t_end(&self) -> f64 {
        self.t_final
    }

    /// The interpolants, one per step, in time order.
    pub fn steps(&self) -> &[DenseOutput] {
        &self.steps
    }

    /// Writes the solution at `t` into `out` (the problem's dimension); `InvalidInput` if t is outside
    /// [`t_start`](Self::t_start) … [`t_end`](Self::t_end).
    pub fn eval_into(&self, t: f64, out: &mut [f64]) -> Result<()> {
        let (t0, t1) = (self.t_start(), self.t_final);
        if !(t >= t0 && t <= t1) {
            return Err(Error::invalid(format!(
                "the dense solution covers [{t0}, {t1}], so it cannot be evaluated at t = {t}"
            ))
            .with_param(crate::Param::TEval));
        }
        if out.len() != self.y_final.len() {
            return Err(Error::invalid(format!(
                "the output has {} components, the solution {}",
                out.len(),
                self.y_final.len()
            )));
        }
        if t == t1 {
            out.copy_from_slice(&self.y_final);
            return Ok(());
        }
        // The last step starting at or before t.
        let i = self.steps.partition_point(|d| d.t_start() <= t);
        self.steps[i.saturating_sub(1)].eval_into(t, out);
        Ok(())
    }

    /// The solution at `t` (allocates); see [`eval_into`](Self::eval_into).
    pub fn eval(&self, t: f64) -> Result<Vec<f64>> {
        let mut out = vec![0.0; self.y_final.len()];
        self.eval_into(t, &mut out)?;
        Ok(out)
    }
}

/// `v.extend_from_slice(y)`, with a fixed-size copy (inline moves, no call to `memcpy`) for states of up
/// to 8 components: a small system stores every step, and the call was a third of the cost of storing it.
#[inline]
fn extend_small(v: &mut Vec<f64>, y: &[f64]) {
    const_dispatch!(
        y.len(),
        dims,
        |N| {
            let a: &[f64; N] = y.try_into().expect("length checked");
            v.extend_from_slice(a);
        },
        _ => v.extend_from_slice(y)
    )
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

/// Field-wise sum (a stepper's counters restart at every reset; a run reports the total). Every field is
/// named, so a new counter cannot be left out of the total.
pub(crate) fn add_stats(a: &Stats, b: &Stats) -> Stats {
    let Stats {
        steps,
        rejected,
        rhs_evals,
        jac_evals,
        lu_factorizations,
        newton_iterations,
        linear_solves,
        jac_rhs_evals,
        newton_failures,
        jac_reuses,
        lu_reuses,
        step_halvings,
        rejected_newton,
        event_evals,
    } = *b;
    let mut s = *a;
    s.steps += steps;
    s.rejected += rejected;
    s.rhs_evals += rhs_evals;
    s.jac_evals += jac_evals;
    s.lu_factorizations += lu_factorizations;
    s.newton_iterations += newton_iterations;
    s.linear_solves += linear_solves;
    s.jac_rhs_evals += jac_rhs_evals;
    s.newton_failures += newton_failures;
    s.jac_reuses += jac_reuses;
    s.lu_reuses += lu_reuses;
    s.step_halvings += step_halvings;
    s.rejected_newton += rejected_newton;
    s.event_evals += event_evals;
    s
}
