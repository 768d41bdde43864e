//! The one `solve` entry, in the manner of SciPy's `solve_ivp`: a problem, a scheme, a span, options that
//! say how to step (fixed or with error control) and what to keep (the steps or `t_eval` outputs, every
//! step's interpolant), and events. It builds the solver through the one factory
//! ([`build_solver`](crate::solver::build_solver)) and runs the one fixed or the one adaptive loop.

use super::Solution;
use super::adaptive::{self, AdaptiveOptions};
use super::events::Event;
use super::fixed::{self, DEFAULT_MAX_FIXED_STEPS, FixedOptions};
use crate::schemes::Scheme;
use crate::solver::ImplicitOptions;
use crate::{Error, Problem, Result};
use std::borrow::Cow;

/// How [`solve`] steps.
#[derive(Debug, Clone, PartialEq)]
pub enum Stepping {
    /// Fixed steps of `h` on the grid t₀ + i·h, the last one shortened to land on t_end; a run that needs
    /// more than `max_steps` of them is refused.
    Fixed {
        /// Step size, > 0.
        h: f64,
        /// Largest number of steps.
        max_steps: u64,
    },
    /// Error control: tolerances, initial and largest step, step budget, controller and stiffness test.
    /// Output times may be given here ([`AdaptiveOptions::t_eval`]) or in [`SolveOptions::t_eval`], not in
    /// both.
    Adaptive(AdaptiveOptions),
}

/// Options of [`solve`]: how to step, what to keep, and the implicit schemes' solver options.
#[derive(Debug, Clone, PartialEq)]
pub struct SolveOptions {
    /// Fixed steps or error control.
    pub stepping: Stepping,
    /// Times at which to report the interpolated solution (non-decreasing, within [t0, t_end]); when
    /// non-empty the solution stores these instead of the steps. Steps are never shortened to hit them.
    pub t_eval: Vec<f64>,
    /// Keep every step's interpolant ([`Solution::dense`]), to evaluate the solution anywhere in the span
    /// afterwards. Fixed steps then cost one more evaluation of f each (the Hermite interpolant's end slope).
    pub dense_output: bool,
    /// The implicit and Rosenbrock schemes' options (Jacobian method, Newton settings), with fixed or
    /// adaptive steps; `None` for their defaults. A Jacobian method other than `Auto` for a scheme that uses
    /// no Jacobian is refused ([`Param::Jacobian`](crate::Param::Jacobian)).
    pub implicit: Option<ImplicitOptions>,
}

impl SolveOptions {
    /// Fixed steps of `h` (at most [`DEFAULT_MAX_FIXED_STEPS`]), storing every step.
    pub fn fixed(h: f64) -> Self {
        Self::with_stepping(Stepping::Fixed {
            h,
            max_steps: DEFAULT_MAX_FIXED_STEPS,
        })
    }

    /// Error control with `opts`, storing every step (or `opts.t_eval`'s outputs, moved to
    /// [`t_eval`](Self::t_eval)).
    pub fn adaptive(mut opts: AdaptiveOptions) -> Self {
        let t_eval = std::mem::take(&mut opts.t_eval);
        Self::with_stepping(Stepping::Adaptive(opts)).with_t_eval(t_eval)
    }

    /// Error control with scalar tolerances and every other setting default ([`AdaptiveOptions::new`]).
    pub fn tolerances(rtol: f64, atol: f64) -> Result<Self> {
        Ok(Self::adaptive(AdaptiveOptions::new(rtol, atol)?))
    }

    fn with_stepping(stepping: Stepping) -> Self {
        Self {
            stepping,
            t_eval: Vec::new(),
            dense_output: false,
            implicit: None,
        }
    }

    /// Reports the solution at `t_eval` instead of at every step (builder style).
    pub fn with_t_eval(mut self, t_eval: Vec<f64>) -> Self {
        self.t_eval = t_eval;
        self
    }

    /// Keeps every step's interpolant (builder style).
    pub fn with_dense_output(mut self) -> Self {
        self.dense_output = true;
        self
    }

    /// Uses `options` for the implicit and Rosenbrock schemes (builder style).
    pub fn with_implicit(mut self, options: ImplicitOptions) -> Self {
        self.implicit = Some(options);
        self
    }
}

/// Solves `problem` with `scheme` from (t0, y0) to `t_end` (or a terminal event) and stores the solution:
/// every step, or the `t_eval` outputs; the events; every step's interpolant when asked for.
///
/// Fixed steps run [`integrate_fixed_with_events_in`](crate::integrate_fixed_with_events_in)'s loop (events
/// and outputs on the cubic Hermite interpolant of each step); error control runs
/// [`integrate_adaptive_in`](crate::integrate_adaptive_in)'s, on the specialised step of a built-in pair
/// when the system is small. Allocates (the solver and the stored solution); for runs that allocate
/// nothing, build the solver once and call the `integrate_*_in` drivers.
///
/// ```
/// use stepwise_ode::{Scheme, SolveOptions, solve, zoo};
///
/// // DOPRI5 on the seed's logistic equation, with the solution kept for evaluation afterwards.
/// let p = zoo::Logistic::SEED;
/// let opts = SolveOptions::tolerances(1e-8, 1e-8)?.with_dense_output();
/// let sol = solve(&p, &Scheme::by_name("dopri5")?, 0.0, &[10.0], 1.0, &opts, &mut [])?;
/// let dense = sol.dense.as_ref().expect("asked for");
/// let mid = dense.eval(0.5)?;
/// assert!((mid[0] - p.solution(0.0, 10.0, 0.5)).abs() < 1e-5);
///
/// // Fixed RK4 steps of 0.5: the seed's worked example.
/// let rk4 = solve(&p, &Scheme::by_name("rk4")?, 0.0, &[10.0], 0.5, &SolveOptions::fixed(0.5), &mut [])?;
/// assert!((rk4.last()[0] - 141.630).abs() < 1e-3);
/// # Ok::<(), stepwise_ode::Error>(())
/// ```
pub fn solve<P: Problem + ?Sized>(
    problem: &P,
    scheme: &Scheme,
    t0: f64,
    y0: &[f64],
    t_end: f64,
    opts: &SolveOptions,
    events: &mut [Event<'_>],
) -> Result<Solution> {
    match &opts.stepping {
        &Stepping::Fixed { h, max_steps } => {
            let fixed = FixedOptions {
                h,
                t_end,
                max_steps,
            };
            fixed::solve_with(
                problem,
                scheme,
                opts.implicit.as_ref(),
                t0,
                y0,
                &fixed,
                &opts.t_eval,
                opts.dense_output,
                events,
            )
        }
        Stepping::Adaptive(control) => {
            let control = match (control.t_eval.is_empty(), opts.t_eval.is_empty()) {
                (_, true) => Cow::Borrowed(control),
                (true, false) => Cow::Owned(AdaptiveOptions {
                    t_eval: opts.t_eval.clone(),
                    ..control.clone()
                }),
                (false, false) => {
                    return Err(Error::invalid(
                        "t_eval is given twice, in the solve options and in their adaptive options",
                    )
                    .with_param(crate::Param::TEval));
                }
            };
            adaptive::solve_with(
                problem,
                scheme,
                t0,
                y0,
                t_end,
                &control,
                opts.implicit.as_ref(),
                opts.dense_output,
                events,
            )
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::integrate::{Direction, Sample, Status};
    use crate::zoo;

    fn bits(v: &[f64]) -> Vec<u64> {
        v.iter().map(|x| x.to_bits()).collect()
    }

    /// `solve` is the old entries, bit for bit: fixed, fixed with events, adaptive (specialised pair,
    /// generic pair, implicit).
    #[test]
    fn solve_is_the_old_entries() {
        let a = zoo::Arenstorf::HAIRER;
        let y0 = zoo::Arenstorf::Y0;
        let rk4 = Scheme::by_name("rk4").unwrap();
        let fixed = FixedOptions::new(1e-3, 2.0).unwrap();
        let old = crate::solve_fixed(&a, &rk4, 0.0, &y0, &fixed).unwrap();
        let new = solve(&a, &rk4, 0.0, &y0, 2.0, &SolveOptions::fixed(1e-3), &mut []).unwrap();
        assert_eq!(new.trajectory, old);
        assert_eq!(new.status, Status::Completed);
        let t_eval = vec![0.25, 0.5, 1.0, 1.999];
        let ev = || [Event::new(|_t, y: &[f64]| y[0] - 0.5).direction(Direction::Either)];
        let old =
            crate::solve_fixed_with_events(&a, &rk4, 0.0, &y0, &fixed, &t_eval, &mut ev()).unwrap();
        let opts = SolveOptions::fixed(1e-3).with_t_eval(t_eval.clone());
        let new = solve(&a, &rk4, 0.0, &y0, 2.0, &opts, &mut ev()).unwrap();
        assert_eq!(new, old);
        assert!(!new.events.is_empty());
        for name in ["dopri5", "dop853", "tsit5", "rodas4", "radau5"] {
            let sch = Scheme::by_name(name).unwrap();
            let ao = AdaptiveOptions::new(1e-7, 1e-7).unwrap();
            let old =
                crate::solve_adaptive_with_events(&a, &sch, 0.0, &y0, 6.0, &ao, &mut ev()).unwrap();
            let new = solve(
                &a,
                &sch,
                0.0,
                &y0,
                6.0,
                &SolveOptions::adaptive(ao.clone()),
                &mut ev(),
            )
            .unwrap();
            assert_eq!(new, old, "{name}");
            // t_eval given in either place.
            let ao = ao.with_t_eval(t_eval.clone());
            let old = crate::solve_adaptive(&a, &sch, 0.0, &y0, 6.0, &ao).unwrap();
            let mut opts = SolveOptions::adaptive(AdaptiveOptions::new(1e-7, 1e-7).unwrap());
            opts.t_eval = t_eval.clone();
            assert_eq!(solve(&a, &sch, 0.0, &y0, 6.0, &opts, &mut []).unwrap(), old);
            let both = SolveOptions {
                stepping: Stepping::Adaptive(ao),
                ..opts
            };
            assert!(solve(&a, &sch, 0.0, &y0, 6.0, &both, &mut []).is_err());
        }
    }

    /// The dense solution is the interpolant the `t_eval` outputs use (the same bits off the mesh), is
    /// exact on the mesh, and keeping it changes no step.
    #[test]
    fn dense_output_is_the_step_interpolants() {
        let a = zoo::Arenstorf::HAIRER;
        let y0 = zoo::Arenstorf::Y0;
        let t_eval: Vec<f64> = (1..40).map(|i| 0.15 * i as f64 + 1e-3).collect();
        let ao = AdaptiveOptions::new(1e-8, 1e-8).unwrap();
        let fixed = SolveOptions::fixed(2e-3);
        for (name, stepping) in [
            ("dopri5", Stepping::Adaptive(ao.clone())),
            ("dop853", Stepping::Adaptive(ao.clone())),
            ("radau5", Stepping::Adaptive(ao.clone())),
            ("rodas4", Stepping::Adaptive(ao.clone())),
            ("rk4", fixed.stepping.clone()),
            ("heun", fixed.stepping.clone()),
        ] {
            let sch = Scheme::by_name(name).unwrap();
            let plain = SolveOptions {
                stepping,
                t_eval: Vec::new(),
                dense_output: false,
                implicit: None,
            };
            let run = |o: &SolveOptions| solve(&a, &sch, 0.0, &y0, 6.0, o, &mut []).unwrap();
            let steps = run(&plain);
            let with_dense = run(&plain.clone().with_dense_output());
            let dense = with_dense.dense.as_ref().unwrap();
            assert_eq!(with_dense.trajectory.t, steps.trajectory.t, "{name}");
            assert_eq!(with_dense.trajectory.y, steps.trajectory.y, "{name}");
            assert!(steps.dense.is_none());
            assert_eq!(dense.steps().len() as u64, steps.trajectory.stats.steps);
            assert_eq!((dense.t_start(), dense.t_end()), (0.0, 6.0));
            for i in 0..steps.trajectory.len() {
                let t = steps.trajectory.t[i];
                let y = dense.eval(t).unwrap();
                assert_eq!(
                    bits(&y),
                    bits(steps.trajectory.state(i)),
                    "{name} at t = {t}"
                );
            }
            let outputs = run(&plain.clone().with_t_eval(t_eval.clone()));
            for (i, &t) in t_eval.iter().enumerate() {
                let y = dense.eval(t).unwrap();
                assert_eq!(
                    bits(&y),
                    bits(outputs.trajectory.state(i)),
                    "{name} at t = {t}"
                );
            }
            assert!(dense.eval(6.0 + 1e-9).is_err() && dense.eval(-1e-9).is_err());
        }
    }

    /// The dense solution across an event that changes the state, and one that stops the run.
    #[test]
    fn dense_output_across_events() {
        let a = zoo::Arenstorf::HAIRER;
        let y0 = zoo::Arenstorf::Y0;
        let opts = SolveOptions::tolerances(1e-8, 1e-8)
            .unwrap()
            .with_dense_output();
        let sch = Scheme::by_name("dopri5").unwrap();
        let mut kick = [Event::new(|_t, y: &[f64]| y[0] - 0.5).on_event(|_t, y| {
            y[3] *= 1.0 + 1e-6;
            crate::EventAction::Continue
        })];
        let sol = solve(&a, &sch, 0.0, &y0, 6.0, &opts, &mut kick).unwrap();
        let dense = sol.dense.as_ref().unwrap();
        let e = &sol.events[0];
        // At the event the changed state, just before it the old branch.
        let at = dense.eval(e.t).unwrap();
        let i = sol.trajectory.t.iter().rposition(|&t| t == e.t).unwrap();
        assert_eq!(bits(&at), bits(sol.trajectory.state(i)));
        assert_ne!(at[3], e.y[3]);
        let before = dense.eval(e.t - 1e-9).unwrap();
        assert!((before[3] - e.y[3]).abs() < 1e-6 * e.y[3].abs());
        let mut stop = [Event::new(|_t, y: &[f64]| y[0] - 0.5).terminal()];
        let sol = solve(&a, &sch, 0.0, &y0, 6.0, &opts, &mut stop).unwrap();
        let dense = sol.dense.as_ref().unwrap();
        let Status::Stopped { t, .. } = sol.status else {
            panic!("the event stops the run")
        };
        assert_eq!(dense.t_end(), t);
        assert_eq!(bits(&dense.eval(t).unwrap()), bits(sol.last()));
        // A run of no step: the initial state.
        let none = solve(&a, &sch, 0.0, &y0, 0.0, &opts, &mut []).unwrap();
        assert_eq!(none.dense.unwrap().eval(0.0).unwrap(), y0.to_vec());
    }

    /// A fixed-step run with events reports the stepper's Newton rejections (they were dropped from the
    /// total when the stepper was reset at an event, or in every run with events).
    #[test]
    fn fixed_runs_keep_every_counter() {
        let e = zoo::get("robertson").unwrap();
        let ie = Scheme::by_name("implicit-euler").unwrap();
        let p = e.problem.as_ref();
        let plain = solve(
            p,
            &ie,
            e.t0,
            &e.y0,
            e.t_end,
            &SolveOptions::fixed(0.1),
            &mut [],
        )
        .unwrap();
        let st = plain.trajectory.stats;
        assert!(st.rejected_newton > 0, "{st:?}");
        let opts = SolveOptions::fixed(0.1).with_t_eval(vec![e.t_end]);
        let with_outputs = solve(p, &ie, e.t0, &e.y0, e.t_end, &opts, &mut []).unwrap();
        assert_eq!(
            with_outputs.trajectory.stats.rejected_newton,
            st.rejected_newton
        );
        // The observer of the fixed loop sees the shared vocabulary.
        let mut starts = 0;
        let mut stepper = ie.solver(p, e.t0, &e.y0).unwrap();
        let fixed = FixedOptions::new(0.1, 1.0).unwrap();
        crate::integrate_fixed_with_events(p, stepper.as_mut(), &fixed, &[], &mut [], |s| {
            if let Sample::Start { .. } = s {
                starts += 1
            }
        })
        .unwrap();
        assert_eq!(starts, 1);
    }
}
