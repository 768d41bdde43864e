//! The adaptive driver: Hairer's step loop (last step stretched by up to 1 %, step budget, smallest step),
//! dense output at requested times without shortening steps, and events.

use super::events::{Event, EventWorkspace, StepEnd};
use super::{Collector, Outcome, Sample, Solution, Status, add_stats};
use crate::control::{ControllerParams, StiffnessTest, Tolerance, Tolerances};
use crate::method::{Adaptive, Attempt};
use crate::schemes::Scheme;
use crate::solver::{AdaptiveRk, Drive, ImplicitOptions, Solver, SolverOptions, build_solver};
use crate::{Error, Problem, Result, Stats};

/// Hairer's default step budget (NMAX).
pub const DEFAULT_MAX_STEPS: u64 = 100_000;

/// Hairer's unit roundoff constant (UROUND = 2.3e-16): a step with 0.1·|h| ≤ |t|·UROUND cannot be taken.
pub const UROUND: f64 = 2.3e-16;

/// Options of an adaptive run. Plain data with public fields; [`AdaptiveOptions::new`] validates, and the
/// drivers validate again against the problem.
#[derive(Debug, Clone, PartialEq)]
pub struct AdaptiveOptions {
    /// Relative tolerance (scalar or per component).
    pub rtol: Tolerance,
    /// Absolute tolerance (scalar or per component).
    pub atol: Tolerance,
    /// Initial step; `None` for Hairer's automatic choice (one extra RHS evaluation).
    pub h0: Option<f64>,
    /// Largest step; `None` for the whole span t_end − t0 (Hairer's default).
    pub h_max: Option<f64>,
    /// Budget of step attempts, accepted and rejected (Hairer's NMAX).
    pub max_steps: u64,
    /// Controller constants; `None` for the scheme's own (DOPRI5's, DOP853's, …).
    pub controller: Option<ControllerParams>,
    /// Times at which to report the interpolated solution (non-decreasing, within [t0, t_end]); empty for
    /// none. Steps are never shortened to hit them.
    pub t_eval: Vec<f64>,
    /// Hairer's stiffness test (NSTIFF) for the explicit pairs that have one (DOPRI5, DOP853): h·|λ| is
    /// estimated after every `n`-th accepted step, and after every step while a test is positive; 15
    /// positive tests before 6 negative ones in a row end the run with [`Error::Stiff`]. `None` disables it.
    /// It costs no RHS evaluation and never changes the steps.
    pub stiffness_check: Option<u64>,
}

/// Hairer's default NSTIFF: the stiffness test runs every 1000 accepted steps.
pub const DEFAULT_STIFFNESS_CHECK: u64 = 1000;

impl Default for AdaptiveOptions {
    /// rtol = 1e-6, atol = 1e-9, automatic initial step, Hairer's budget and the scheme's controller.
    fn default() -> Self {
        Self {
            rtol: Tolerance::Scalar(1e-6),
            atol: Tolerance::Scalar(1e-9),
            h0: None,
            h_max: None,
            max_steps: DEFAULT_MAX_STEPS,
            controller: None,
            t_eval: Vec::new(),
            stiffness_check: Some(DEFAULT_STIFFNESS_CHECK),
        }
    }
}

impl AdaptiveOptions {
    /// Scalar tolerances, everything else default; `InvalidInput` if a tolerance is negative, not finite, or
    /// both are zero.
    pub fn new(rtol: f64, atol: f64) -> Result<Self> {
        let o = Self {
            rtol: Tolerance::Scalar(rtol),
            atol: Tolerance::Scalar(atol),
            ..Self::default()
        };
        o.tolerances().validate(1)?;
        Ok(o)
    }

    /// Hairer's setup for comparing step counts with dopri5.f / dop853.f: rtol = atol = `tol` (ITOL = 0),
    /// initial step `h0` (`None`: HINIT), h_max the whole span, NMAX = 100 000, the scheme's controller.
    pub fn hairer(tol: f64, h0: Option<f64>) -> Result<Self> {
        let mut o = Self::new(tol, tol)?;
        o.h0 = h0;
        Ok(o)
    }

    /// Requests output at `t_eval` (builder style).
    pub fn with_t_eval(mut self, t_eval: Vec<f64>) -> Self {
        self.t_eval = t_eval;
        self
    }

    /// The tolerances as one value.
    pub fn tolerances(&self) -> Tolerances {
        Tolerances {
            rtol: self.rtol.clone(),
            atol: self.atol.clone(),
        }
    }

    /// Checks the options against a problem of dimension `dim` integrated from `t0` to `t_end`.
    pub fn validate(&self, dim: usize, t0: f64, t_end: f64) -> Result<()> {
        self.tolerances().validate(dim)?;
        if !t_end.is_finite() {
            return Err(Error::invalid(format!(
                "the end time must be finite, got t_end = {t_end}"
            ))
            .with_param(crate::Param::TEnd));
        }
        if t_end < t0 {
            return Err(Error::invalid(format!(
                "the end time t_end = {t_end} is before the start time t0 = {t0}; integrate backward by \
                 negating the velocities and running forward"
            )).with_param(crate::Param::TEnd));
        }
        if let Some(h0) = self.h0 {
            if !(h0.is_finite() && h0 > 0.0) {
                return Err(Error::invalid(format!(
                    "the initial step h0 must be a positive finite number, got {h0}"
                ))
                .with_param(crate::Param::H0));
            }
        }
        if let Some(hm) = self.h_max {
            if !(hm.is_finite() && hm > 0.0) {
                return Err(Error::invalid(format!(
                    "the largest step h_max must be a positive finite number, got {hm}"
                ))
                .with_param(crate::Param::HMax));
            }
        }
        if self.max_steps == 0 {
            return Err(
                Error::invalid("max_steps must be at least 1").with_param(crate::Param::MaxSteps)
            );
        }
        if self.stiffness_check == Some(0) {
            return Err(Error::invalid(
                "stiffness_check must be at least 1 (steps between tests), or None to disable it",
            )
            .with_param(crate::Param::StiffnessCheck));
        }
        if let Some(c) = &self.controller {
            c.validate()?;
        }
        if let Some(i) = self.t_eval.iter().position(|t| !t.is_finite()) {
            return Err(Error::invalid(format!(
                "t_eval[{i}] = {} is not a finite time",
                self.t_eval[i]
            ))
            .with_param(crate::Param::TEval));
        }
        if let Some(i) = self.t_eval.windows(2).position(|w| w[1] < w[0]) {
            return Err(Error::invalid(format!(
                "t_eval must be non-decreasing, but t_eval[{}] = {} < t_eval[{i}] = {}",
                i + 1,
                self.t_eval[i + 1],
                self.t_eval[i]
            ))
            .with_param(crate::Param::TEval));
        }
        if let (Some(&first), Some(&last)) = (self.t_eval.first(), self.t_eval.last()) {
            if first < t0 || last > t_end {
                return Err(Error::invalid(format!(
                    "t_eval must lie within [t0, t_end] = [{t0}, {t_end}], got [{first}, {last}]"
                ))
                .with_param(crate::Param::TEval));
            }
        }
        Ok(())
    }
}

/// Integrates with an adaptive solver from its current state to `t_end`, calling `observer` with the start,
/// every accepted step and the `t_eval` outputs. See [`integrate_adaptive_with_events`].
pub fn integrate_adaptive<P, S>(
    problem: &P,
    solver: &mut S,
    t_end: f64,
    opts: &AdaptiveOptions,
    observer: impl FnMut(Sample<'_>),
) -> Result<Outcome>
where
    P: Problem + ?Sized,
    S: Adaptive<P> + ?Sized,
{
    integrate_adaptive_with_events(problem, solver, t_end, opts, &mut [], observer)
}

/// Integrates with an adaptive solver from its current state to `t_end` (or a terminal event).
///
/// The loop is Hairer's: the step is stretched to land on t_end when t + 1.01h passes it; the run fails with
/// [`Error::MaxStepsReached`] after `max_steps` attempts and with [`Error::StepSizeTooSmall`] when
/// 0.1|h| ≤ |t|·2.3e-16. Dense output is built only for steps that contain a `t_eval` time or when events are
/// watched. After an event whose handler changed the state, the solver restarts there (FSAL stage and dense
/// output discarded, f re-evaluated) with the size of the last accepted step. Setup allocates a few buffers;
/// the steps, the interpolation and the event location do not.
pub fn integrate_adaptive_with_events<P, S>(
    problem: &P,
    solver: &mut S,
    t_end: f64,
    opts: &AdaptiveOptions,
    events: &mut [Event<'_>],
    observer: impl FnMut(Sample<'_>),
) -> Result<Outcome>
where
    P: Problem + ?Sized,
    S: Adaptive<P> + ?Sized,
{
    let mut ws = workspace(solver.y().len(), opts, false, events);
    run(
        problem, solver, t_end, opts, false, events, &mut ws, observer,
    )
}

/// The event and output buffers a run needs: without events, `t_eval` or interpolants the workspace is never
/// touched, and dimension 0 allocates nothing.
fn workspace(
    n: usize,
    opts: &AdaptiveOptions,
    interpolants: bool,
    events: &[Event<'_>],
) -> EventWorkspace {
    let needs_ws = interpolants || !events.is_empty() || !opts.t_eval.is_empty();
    EventWorkspace::new(if needs_ws { n } else { 0 })
}

/// [`integrate_adaptive_with_events`] with caller-owned buffers: the steps, the dense output and the event
/// location allocate nothing when `ws` has the problem's dimension (per-component tolerances are cloned
/// once per call; scalar ones are not).
pub fn integrate_adaptive_in<P, S>(
    problem: &P,
    solver: &mut S,
    t_end: f64,
    opts: &AdaptiveOptions,
    events: &mut [Event<'_>],
    ws: &mut EventWorkspace,
    observer: impl FnMut(Sample<'_>),
) -> Result<Outcome>
where
    P: Problem + ?Sized,
    S: Adaptive<P> + ?Sized,
{
    run(problem, solver, t_end, opts, false, events, ws, observer)
}

/// The adaptive loop behind every adaptive entry ([`crate::solve`], the `integrate_adaptive*` and
/// `solve_adaptive*` functions): see [`integrate_adaptive_with_events`]. With `interpolants` every accepted
/// step's dense output is built and sent ([`Sample::Interpolant`]).
#[allow(clippy::too_many_arguments)]
pub(crate) fn run<P, S>(
    problem: &P,
    solver: &mut S,
    t_end: f64,
    opts: &AdaptiveOptions,
    interpolants: bool,
    events: &mut [Event<'_>],
    ws: &mut EventWorkspace,
    mut observer: impl FnMut(Sample<'_>),
) -> Result<Outcome>
where
    P: Problem + ?Sized,
    S: Adaptive<P> + ?Sized,
{
    let t0 = solver.t();
    let n = solver.y().len();
    opts.validate(n, t0, t_end)?;
    let tol = opts.tolerances();
    let h_max = opts.h_max.unwrap_or(t_end - t0);
    if interpolants || !events.is_empty() || !opts.t_eval.is_empty() {
        ws.fit(n);
    }
    let watcher = &mut ws.watcher;
    let mut extra = Stats::default();
    watcher.begin(events, t0, solver.y(), &mut extra);
    observer(Sample::Start {
        t: t0,
        y: solver.y(),
    });
    let mut te_idx = opts.t_eval.iter().take_while(|&&t| t <= t0).count();
    for &t in &opts.t_eval[..te_idx] {
        observer(Sample::Dense { t, y: solver.y() });
    }
    let done = |extra: &Stats, solver: &S, status| Outcome {
        status,
        t: solver.t(),
        stats: add_stats(solver.stats(), extra),
    };
    if t_end == t0 {
        return Ok(done(&extra, solver, Status::Completed));
    }
    let mut h = match opts.h0 {
        Some(h0) => h0,
        None => solver.initial_step(problem, &tol, h_max.max(f64::MIN_POSITIVE)),
    };
    let mut attempts: u64 = 0;
    let watch_dense = interpolants || !events.is_empty();
    let mut stiffness = opts
        .stiffness_check
        .filter(|_| solver.stiffness_bound().is_some())
        .map(StiffnessTest::new);
    loop {
        let t = solver.t();
        if attempts >= opts.max_steps {
            return Err(Error::MaxStepsReached {
                t,
                max_steps: opts.max_steps,
            });
        }
        if 0.1 * h.abs() <= t.abs() * UROUND || !h.is_finite() {
            return Err(Error::StepSizeTooSmall { t, h });
        }
        let mut last = false;
        if t + 1.01 * h - t_end > 0.0 {
            h = t_end - t;
            last = true;
        }
        attempts += 1;
        match solver.attempt(problem, h, &tol, h_max)? {
            Attempt::Rejected { h_next, .. } => {
                h = h_next;
            }
            Attempt::Accepted {
                h_next, h: h_done, ..
            } => {
                let t_new = solver.t();
                if let Some(test) = &mut stiffness {
                    if test.due(last) {
                        if let (Some(hl), Some(bound)) =
                            (solver.h_lambda(), solver.stiffness_bound())
                        {
                            if test.record(hl, bound) {
                                return Err(Error::Stiff {
                                    t: t_new,
                                    h: h_done,
                                    h_lambda: hl,
                                    bound,
                                    scheme: solver.name().to_string(),
                                    steps: solver.stats().steps,
                                });
                            }
                        }
                    }
                }
                let wants_dense =
                    watch_dense || opts.t_eval.get(te_idx).is_some_and(|&te| te <= t_new);
                let mut end = StepEnd::Continue;
                if wants_dense {
                    solver.prepare_dense(problem)?;
                    if interpolants {
                        observer(Sample::Interpolant {
                            dense: solver.dense(),
                        });
                    }
                    end = watcher.process_step(
                        events,
                        solver.dense(),
                        solver.y(),
                        &opts.t_eval,
                        &mut te_idx,
                        &mut observer,
                        &mut extra,
                    );
                }
                match end {
                    StepEnd::Continue => {
                        observer(Sample::Step {
                            t: t_new,
                            y: solver.y(),
                        });
                        if last {
                            return Ok(done(&extra, solver, Status::Completed));
                        }
                        h = h_next;
                    }
                    StepEnd::Restart { t: te } => {
                        let h_last = solver.last_step().unwrap_or(h);
                        solver.restart(problem, te, watcher.state())?;
                        observer(Sample::Restart {
                            t: te,
                            y: solver.y(),
                        });
                        watcher.after_restart(events, te, solver.y(), &mut extra);
                        if te >= t_end {
                            return Ok(done(&extra, solver, Status::Completed));
                        }
                        h = h_last.min(h_max);
                    }
                    StepEnd::Stopped { index, t: te } => {
                        solver.restart(problem, te, watcher.state())?;
                        return Ok(done(
                            &extra,
                            solver,
                            Status::Stopped {
                                event: index,
                                t: te,
                            },
                        ));
                    }
                }
            }
        }
    }
}

/// Convenience wrapper (allocates): builds the named scheme's adaptive solver at (t0, y0) and stores the
/// solution (every step, or the `t_eval` times). Prefer [`crate::solve`].
pub fn solve_adaptive<P: Problem + ?Sized>(
    problem: &P,
    scheme: &Scheme,
    t0: f64,
    y0: &[f64],
    t_end: f64,
    opts: &AdaptiveOptions,
) -> Result<Solution> {
    solve_with(problem, scheme, t0, y0, t_end, opts, None, false, &mut [])
}

/// [`solve_adaptive`] with events. Prefer [`crate::solve`].
pub fn solve_adaptive_with_events<P: Problem + ?Sized>(
    problem: &P,
    scheme: &Scheme,
    t0: f64,
    y0: &[f64],
    t_end: f64,
    opts: &AdaptiveOptions,
    events: &mut [Event<'_>],
) -> Result<Solution> {
    solve_with(problem, scheme, t0, y0, t_end, opts, None, false, events)
}

/// Builds the scheme's adaptive solver at (t0, y0) and stores its run: every step (or the `t_eval` times),
/// event points and restarts, and every step's interpolant when `interpolants`.
#[allow(clippy::too_many_arguments)]
pub(crate) fn solve_with<P: Problem + ?Sized>(
    problem: &P,
    scheme: &Scheme,
    t0: f64,
    y0: &[f64],
    t_end: f64,
    opts: &AdaptiveOptions,
    implicit: Option<&ImplicitOptions>,
    interpolants: bool,
    events: &mut [Event<'_>],
) -> Result<Solution> {
    let options = SolverOptions {
        implicit: implicit.copied().unwrap_or_default(),
        controller: opts.controller,
    };
    let solver = build_solver(scheme, problem, t0, y0, Drive::Adaptive, &options)?;
    // An embedded pair runs on its concrete solver type, so the step loop calls `attempt` directly
    // (inlined) instead of through the trait object the implicit solvers need.
    if let Solver::Pair(mut solver) = solver {
        // A built-in pair on a small system runs a loop compiled for that pair and dimension.
        return solver.run_specialised(Collect {
            problem,
            t_end,
            opts,
            interpolants,
            events,
        });
    }
    let mut solver = solver.into_adaptive()?;
    collect(problem, solver.as_mut(), t_end, opts, interpolants, events)
}

/// [`collect`] as a computation generic over the solver type ([`AdaptiveRk::run_specialised`]).
struct Collect<'a, 'e, P: ?Sized> {
    problem: &'a P,
    t_end: f64,
    opts: &'a AdaptiveOptions,
    interpolants: bool,
    events: &'a mut [Event<'e>],
}

impl<P: Problem + ?Sized> crate::solver::RunOn<P> for Collect<'_, '_, P> {
    type Output = Result<Solution>;
    fn run<S: Adaptive<P>>(self, solver: &mut S) -> Result<Solution> {
        collect(
            self.problem,
            solver,
            self.t_end,
            self.opts,
            self.interpolants,
            self.events,
        )
    }
}

/// Runs `solver` to `t_end` and stores the solution.
fn collect<P, S>(
    problem: &P,
    solver: &mut S,
    t_end: f64,
    opts: &AdaptiveOptions,
    interpolants: bool,
    events: &mut [Event<'_>],
) -> Result<Solution>
where
    P: Problem + ?Sized,
    S: Adaptive<P> + ?Sized,
{
    let n = solver.y().len();
    let mut c = Collector::new(n, !opts.t_eval.is_empty(), interpolants);
    let mut ws = workspace(n, opts, interpolants, events);
    let out = run(
        problem,
        solver,
        t_end,
        opts,
        interpolants,
        events,
        &mut ws,
        |s| c.push(s),
    )?;
    Ok(c.finish(out))
}

/// The adaptive solver of an embedded pair, started at (t0, y0), with its own controller or `controller`
/// (allocates); `InvalidInput` for schemes without an error estimate. Prefer
/// [`build_solver`], of which this is a wrapper.
pub fn adaptive_solver<P: Problem + ?Sized>(
    scheme: &Scheme,
    problem: &P,
    t0: f64,
    y0: &[f64],
    controller: Option<ControllerParams>,
) -> Result<AdaptiveRk> {
    adaptive_build(scheme, problem, t0, y0, controller)?.into_pair()
}

/// The adaptive solver of any scheme with an error estimate — an embedded pair or a Rosenbrock method —
/// started at (t0, y0), with its own controller or `controller` (allocates); `InvalidInput` for schemes
/// without an estimate. Rosenbrock methods use the problem's analytic Jacobian when it has one, else finite
/// differences. Prefer [`build_solver`], of which this is a wrapper.
pub fn adaptive_stepper<P: Problem + ?Sized>(
    scheme: &Scheme,
    problem: &P,
    t0: f64,
    y0: &[f64],
    controller: Option<ControllerParams>,
) -> Result<Box<dyn Adaptive<P>>> {
    adaptive_build(scheme, problem, t0, y0, controller)?.into_adaptive()
}

/// [`build_solver`](crate::solver::build_solver) for adaptive steps with default options but `controller`.
fn adaptive_build<P: Problem + ?Sized>(
    scheme: &Scheme,
    problem: &P,
    t0: f64,
    y0: &[f64],
    controller: Option<ControllerParams>,
) -> Result<crate::solver::Solver> {
    let options = SolverOptions {
        controller,
        ..Default::default()
    };
    build_solver(scheme, problem, t0, y0, Drive::Adaptive, &options)
}
