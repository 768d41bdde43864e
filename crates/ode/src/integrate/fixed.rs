//! The fixed-step driver: a grid from t0 to t_end with the last step shortened to land on t_end.

use super::Trajectory;
use crate::method::Stepper;
use crate::schemes::Scheme;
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
        let span = self.t_end - t0;
        if span <= 0.0 {
            return 0;
        }
        // A relative slack of 1e-10 keeps 1.0 / 0.1 from asking for an 11th step of length 1e-16.
        ((span / self.h) * (1.0 - 1e-10)).ceil().max(1.0) as u64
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
    let t0 = stepper.t();
    opts.validate(t0)?;
    let n = opts.steps_from(t0);
    observer(t0, stepper.y());
    for i in 1..=n {
        let t_next = if i == n {
            opts.t_end
        } else {
            t0 + i as f64 * opts.h
        };
        stepper.step(problem, t_next - stepper.t())?;
        let y = stepper.y();
        if let Some(component) = y.iter().position(|x| !x.is_finite()) {
            return Err(Error::NonFinite {
                step: i,
                t: stepper.t(),
                component,
            });
        }
        observer(stepper.t(), y);
    }
    Ok(*stepper.stats())
}

/// Convenience wrapper (allocates): solves with a named scheme from (t0, y0) and stores every step.
pub fn solve_fixed<P: Problem + ?Sized>(
    problem: &P,
    scheme: &Scheme,
    t0: f64,
    y0: &[f64],
    opts: &FixedOptions,
) -> Result<Trajectory> {
    let mut stepper = scheme.solver(problem, t0, y0)?;
    let mut tr = Trajectory {
        t: Vec::new(),
        y: Vec::new(),
        dim: y0.len(),
        stats: Stats::default(),
    };
    tr.stats = integrate_fixed(problem, stepper.as_mut(), opts, |t, y| {
        tr.t.push(t);
        tr.y.extend_from_slice(y);
    })?;
    Ok(tr)
}
