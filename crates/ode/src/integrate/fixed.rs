//! The fixed-step driver: a grid from t0 to t_end with the last step shortened to land on t_end, with
//! optional `t_eval` outputs, events and dense output on the cubic Hermite interpolant of each step.
//!
//! One loop (`run`) serves every fixed-step entry: [`crate::solve`] and the older `integrate_fixed*` and
//! `solve_fixed*` functions, which are thin wrappers over it.

use super::events::{Event, EventWorkspace, StepEnd};
use super::{Collector, Outcome, Sample, Solution, Status, Trajectory, add_stats};
use crate::kernel::grid::{self, Grid};
use crate::method::Stepper;
use crate::schemes::Scheme;
use crate::solver::ImplicitOptions;
use crate::{Error, Problem, Result, Stats};

/// Options of a fixed-step run. Build with [`FixedOptions::new`], which validates.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FixedOptions {
    /// Step size h > 0.
    pub h: f64,
    /// End time, ≥ the start time.
    pub t_end: f64,
    /// Refuse runs that need more steps than this (a typo in h should not hang a notebook).
    pub max_steps: u64,
}

/// Default bound on the number of fixed steps in one run.
pub const DEFAULT_MAX_FIXED_STEPS: u64 = 100_000_000;

impl FixedOptions {
    /// Options for steps of `h` up to `t_end`; `InvalidInput` if h is not positive and finite or t_end is
    /// not finite.
    pub fn new(h: f64, t_end: f64) -> Result<Self> {
        let o = Self {
            h,
            t_end,
            max_steps: DEFAULT_MAX_FIXED_STEPS,
        };
        o.validate_step()?;
        Ok(o)
    }

    /// Number of steps from `t0`: ⌈(t_end − t0)/h⌉, not counting a last step that rounding alone creates.
    pub fn steps_from(&self, t0: f64) -> u64 {
        grid::steps(t0, self.h, self.t_end)
    }

    /// The time grid from `t0`: t0 + i·h, the last point t_end.
    pub fn grid(&self, t0: f64) -> Grid {
        Grid::new(t0, self.h, self.t_end)
    }

    fn validate_step(&self) -> Result<()> {
        if !self.h.is_finite() || self.h <= 0.0 {
            return Err(Error::invalid(format!(
                "the step size must be a positive finite number, got h = {} (to integrate backward in time, \
                 negate the velocities and run forward)",
                self.h
            )).with_param(crate::Param::H));
        }
        if !self.t_end.is_finite() {
            return Err(Error::invalid(format!(
                "the end time must be finite, got t_end = {}",
                self.t_end
            ))
            .with_param(crate::Param::TEnd));
        }
        Ok(())
    }

    /// Checks the options against a start time t0.
    pub fn validate(&self, t0: f64) -> Result<()> {
        self.validate_step()?;
        if self.t_end < t0 {
            return Err(Error::invalid(format!(
                "the end time t_end = {} is before the start time t0 = {t0}; integrate backward by negating \
                 the velocities and running forward",
                self.t_end
            )).with_param(crate::Param::TEnd));
        }
        let n = self.steps_from(t0);
        if n > self.max_steps {
            return Err(Error::invalid(format!(
                "h = {} needs {n} steps to go from t0 = {t0} to t_end = {}, more than the limit of {}",
                self.h, self.t_end, self.max_steps
            )).with_param(crate::Param::MaxSteps));
        }
        Ok(())
    }
}

/// Runs `stepper` from its current state to `opts.t_end` with fixed steps, calling `observer(t, y)` at the
/// start and after every step. The grid is t₀ + i·h; the last step is shortened to end exactly at t_end.
/// Allocates nothing itself. Stops with [`Error::NonFinite`] at the first step whose state has a NaN or an
/// infinity.
///
/// The closure form of the observer; prefer [`integrate_fixed_with_events_in`] (whose observer sees
/// [`Sample`]s, as every other driver's does) or [`crate::solve`].
pub fn integrate_fixed<P, S>(
    problem: &P,
    stepper: &mut S,
    opts: &FixedOptions,
    mut observer: impl FnMut(f64, &[f64]),
) -> Result<Stats>
where
    P: Problem + ?Sized,
    S: Stepper<P> + ?Sized,
{
    // Dimension 0: without events or outputs the buffers are never touched, and this allocates nothing.
    let mut ws = EventWorkspace::new(0);
    let out = run(
        problem,
        stepper,
        opts,
        &[],
        false,
        &mut [],
        &mut ws,
        |s| match s {
            Sample::Start { t, y } | Sample::Step { t, y } => observer(t, y),
            _ => {}
        },
    )?;
    Ok(out.stats)
}

/// Fixed steps with dense output and events: [`integrate_fixed`] plus `t_eval` outputs and events located
/// on the cubic Hermite interpolant of each step (f is evaluated once more per step; counted in
/// `rhs_evals`). After an event whose handler changed the state, the stepper restarts there and the grid
/// restarts from the event time with the same h. Allocates the event buffers; see
/// [`integrate_fixed_with_events_in`] for caller-owned ones.
pub fn integrate_fixed_with_events<P, S>(
    problem: &P,
    stepper: &mut S,
    opts: &FixedOptions,
    t_eval: &[f64],
    events: &mut [Event<'_>],
    observer: impl FnMut(Sample<'_>),
) -> Result<Outcome>
where
    P: Problem + ?Sized,
    S: Stepper<P> + ?Sized,
{
    let mut ws = EventWorkspace::new(stepper.y().len());
    run(
        problem, stepper, opts, t_eval, false, events, &mut ws, observer,
    )
}

/// [`integrate_fixed_with_events`] with caller-owned buffers: allocates nothing when `ws` has the
/// problem's dimension.
pub fn integrate_fixed_with_events_in<P, S>(
    problem: &P,
    stepper: &mut S,
    opts: &FixedOptions,
    t_eval: &[f64],
    events: &mut [Event<'_>],
    ws: &mut EventWorkspace,
    observer: impl FnMut(Sample<'_>),
) -> Result<Outcome>
where
    P: Problem + ?Sized,
    S: Stepper<P> + ?Sized,
{
    run(problem, stepper, opts, t_eval, false, events, ws, observer)
}

/// The fixed-step loop. The grid is t₀ + i·h with the last step landing on t_end; after a restart (an
/// event handler changed the state) it starts again from the event time. The Hermite interpolant of a step
/// is built (one more evaluation of f) only when the step holds a `t_eval` time, events are watched or
/// `interpolants` asks for every step's ([`Sample::Interpolant`]); otherwise the loop is a step, a
/// finiteness check and the observer. Allocates nothing itself; `ws` is resized only if it has the wrong
/// dimension and outputs or events need it.
#[allow(clippy::too_many_arguments)]
pub(crate) fn run<P, S>(
    problem: &P,
    stepper: &mut S,
    opts: &FixedOptions,
    t_eval: &[f64],
    interpolants: bool,
    events: &mut [Event<'_>],
    ws: &mut EventWorkspace,
    mut observer: impl FnMut(Sample<'_>),
) -> Result<Outcome>
where
    P: Problem + ?Sized,
    S: Stepper<P> + ?Sized,
{
    let t0 = stepper.t();
    opts.validate(t0)?;
    let n = stepper.y().len();
    if let Some(i) = t_eval.windows(2).position(|w| w[1] < w[0]) {
        return Err(Error::invalid(format!(
            "t_eval must be non-decreasing, but t_eval[{}] < t_eval[{i}]",
            i + 1
        ))
        .with_param(crate::Param::TEval));
    }
    if let (Some(&first), Some(&last)) = (t_eval.first(), t_eval.last()) {
        if !(first >= t0 && last <= opts.t_end) {
            return Err(Error::invalid(format!(
                "t_eval must lie within [t0, t_end] = [{t0}, {}], got [{first}, {last}]",
                opts.t_end
            ))
            .with_param(crate::Param::TEval));
        }
    }
    let watch = !events.is_empty() || interpolants;
    if watch || !t_eval.is_empty() {
        ws.fit(n);
    }
    let EventWorkspace {
        watcher,
        hermite: dense,
        y_prev,
        f_prev,
        f_new,
    } = ws;
    let mut base = Stats::default();
    let mut extra = Stats::default();
    watcher.begin(events, t0, stepper.y(), &mut extra);
    observer(Sample::Start {
        t: t0,
        y: stepper.y(),
    });
    let mut te_idx = t_eval.iter().take_while(|&&t| t <= t0).count();
    for &t in &t_eval[..te_idx] {
        observer(Sample::Dense { t, y: stepper.y() });
    }
    let mut f_prev_valid = false;
    let mut grid_start = t0;
    let mut total_steps: u64 = 0;
    'outer: loop {
        let grid = opts.grid(grid_start);
        for i in 1..=grid.steps() {
            let t_next = grid.time(i);
            let t_a = stepper.t();
            let need = watch || t_eval.get(te_idx).is_some_and(|&te| te <= t_next);
            if need {
                if !f_prev_valid {
                    problem.rhs(t_a, stepper.y(), f_prev);
                    extra.rhs_evals += 1;
                }
                // The step's start, for its interpolant (a run without outputs or events keeps no copy).
                y_prev.copy_from_slice(stepper.y());
            }
            stepper.step(problem, t_next - t_a)?;
            total_steps += 1;
            let y = stepper.y();
            if let Some(component) = y.iter().position(|x| !x.is_finite()) {
                return Err(Error::NonFinite {
                    step: total_steps,
                    t: stepper.t(),
                    component,
                });
            }
            f_prev_valid = false;
            let mut end = StepEnd::Continue;
            if need {
                problem.rhs(stepper.t(), y, f_new);
                extra.rhs_evals += 1;
                dense.set_hermite(t_a, stepper.t() - t_a, y_prev, y, f_prev, f_new);
                if interpolants {
                    observer(Sample::Interpolant { dense: &*dense });
                }
                end = watcher.process_step(
                    events,
                    dense,
                    y,
                    t_eval,
                    &mut te_idx,
                    &mut observer,
                    &mut extra,
                );
                std::mem::swap(f_prev, f_new);
                f_prev_valid = true;
            }
            match end {
                StepEnd::Continue => observer(Sample::Step {
                    t: stepper.t(),
                    y: stepper.y(),
                }),
                StepEnd::Restart { t: te } => {
                    base = add_stats(&base, stepper.stats());
                    stepper.reset(problem, te, watcher.state())?;
                    observer(Sample::Restart {
                        t: te,
                        y: stepper.y(),
                    });
                    watcher.after_restart(events, te, stepper.y(), &mut extra);
                    f_prev_valid = false;
                    grid_start = te;
                    continue 'outer;
                }
                StepEnd::Stopped { index, t: te } => {
                    base = add_stats(&base, stepper.stats());
                    stepper.reset(problem, te, watcher.state())?;
                    let all = add_stats(&add_stats(&base, stepper.stats()), &extra);
                    return Ok(Outcome {
                        status: Status::Stopped {
                            event: index,
                            t: te,
                        },
                        t: te,
                        stats: all,
                    });
                }
            }
        }
        break;
    }
    Ok(Outcome {
        status: Status::Completed,
        t: stepper.t(),
        stats: add_stats(&add_stats(&base, stepper.stats()), &extra),
    })
}

/// Convenience wrapper (allocates): solves with a named scheme from (t0, y0) and stores every step. Prefer
/// [`crate::solve`].
pub fn solve_fixed<P: Problem + ?Sized>(
    problem: &P,
    scheme: &Scheme,
    t0: f64,
    y0: &[f64],
    opts: &FixedOptions,
) -> Result<Trajectory> {
    solve_with(problem, scheme, None, t0, y0, opts, &[], false, &mut []).map(|s| s.trajectory)
}

/// Convenience wrapper (allocates): a fixed-step solve with a named scheme, `t_eval` outputs (stored instead
/// of the steps when non-empty) and events. Prefer [`crate::solve`].
pub fn solve_fixed_with_events<P: Problem + ?Sized>(
    problem: &P,
    scheme: &Scheme,
    t0: f64,
    y0: &[f64],
    opts: &FixedOptions,
    t_eval: &[f64],
    events: &mut [Event<'_>],
) -> Result<Solution> {
    solve_with(problem, scheme, None, t0, y0, opts, t_eval, false, events)
}

/// Builds the scheme's solver at (t0, y0) (with the implicit schemes' `options` when given) and stores its
/// fixed-step run: every step, or the `t_eval` outputs; event points and restarts; every step's interpolant
/// when `interpolants`.
#[allow(clippy::too_many_arguments)]
pub(crate) fn solve_with<P: Problem + ?Sized>(
    problem: &P,
    scheme: &Scheme,
    options: Option<&ImplicitOptions>,
    t0: f64,
    y0: &[f64],
    opts: &FixedOptions,
    t_eval: &[f64],
    interpolants: bool,
    events: &mut [Event<'_>],
) -> Result<Solution> {
    let mut stepper = match options {
        Some(o) => scheme.solver_with_options(problem, t0, y0, o)?,
        None => scheme.solver(problem, t0, y0)?,
    };
    let needs_ws = interpolants || !events.is_empty() || !t_eval.is_empty();
    let mut ws = EventWorkspace::new(if needs_ws { y0.len() } else { 0 });
    let mut c = Collector::new(y0.len(), !t_eval.is_empty(), interpolants);
    let out = run(
        problem,
        stepper.as_mut(),
        opts,
        t_eval,
        interpolants,
        events,
        &mut ws,
        |s| c.push(s),
    )?;
    Ok(c.finish(out))
}
