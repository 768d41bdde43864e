//! Hairer's stiffness detection in the explicit pairs (dopri5.f / dop853.f): DOPRI5 and DOP853 stop on
//! the stiff Van der Pol oscillator with `Error::Stiff` right after the first test (accepted step 1000),
//! and never fire on the non-stiff Arenstorf orbit and Kepler problem even when testing every step; the
//! test never changes the steps.

use stepwise_ode::driver_adaptive::adaptive_stepper;
use stepwise_ode::solver::Attempt;
use stepwise_ode::{AdaptiveOptions, Error, Scheme, integrate_adaptive, zoo};

fn opts(tol: f64, check: Option<u64>) -> AdaptiveOptions {
    let mut o = AdaptiveOptions::new(tol, tol).unwrap();
    o.stiffness_check = check;
    o
}

/// DOPRI5 (boundary 3.25) and DOP853 (6.1) on Van der Pol μ = 1000 from (2, 0): the step is pinned to the
/// stability boundary (h·|λ| ≈ boundary) so the first test at step 1000 and the 14 following ones are
/// positive: the run ends at accepted step 1014, near t ≈ 0.9 instead of taking ~500 000 steps to t = 500.
#[test]
fn dopri5_and_dop853_stop_on_stiff_van_der_pol() {
    let e = zoo::get("van-der-pol").unwrap();
    for (name, bound) in [("dopri5", 3.25), ("dop853", 6.1)] {
        let scheme = Scheme::by_name(name).unwrap();
        let mut s = adaptive_stepper(&scheme, e.problem.as_ref(), e.t0, &e.y0, None).unwrap();
        let err = integrate_adaptive(
            e.problem.as_ref(),
            s.as_mut(),
            e.t_end,
            &AdaptiveOptions::new(1e-6, 1e-6).unwrap(),
            |_| {},
        )
        .unwrap_err();
        let Error::Stiff {
            t,
            h,
            h_lambda,
            bound: b,
            ref scheme,
            steps,
        } = err
        else {
            panic!("{name}: expected Error::Stiff, got {err}")
        };
        assert_eq!(scheme, name);
        assert_eq!(b, bound);
        assert!(
            h_lambda > bound && h_lambda < 2.0 * bound,
            "{name}: h*lambda = {h_lambda}"
        );
        assert_eq!(steps, 1014, "{name}: stopped after {steps} steps");
        assert_eq!(s.stats().steps, steps);
        assert!(t > 0.0 && t < 5.0 && h > 0.0, "{name}: t = {t}, h = {h}");
        let msg = err.to_string();
        assert!(msg.contains("stiff") && msg.contains("rodas4"), "{msg}");
    }
}

/// The estimate over a whole run, testing every accepted step: (largest h·|λ|, longest run of positive
/// tests) and the run's final statistics.
fn scan(name: &str, zoo_name: &str, tol: f64) -> (f64, u32, u64) {
    let e = zoo::get(zoo_name).unwrap();
    let p = e.problem.as_ref();
    let scheme = Scheme::by_name(name).unwrap();
    let mut s = adaptive_stepper(&scheme, p, e.t0, &e.y0, None).unwrap();
    let o = opts(tol, None);
    let tol = o.tolerances();
    let h_max = e.t_end - e.t0;
    let bound = s.stiffness_bound().unwrap();
    let mut h = s.initial_step(p, &tol, h_max);
    let (mut max_hl, mut run, mut longest) = (0.0f64, 0u32, 0u32);
    while s.t() < e.t_end {
        let t = s.t();
        let last = t + 1.01 * h >= e.t_end;
        if last {
            h = e.t_end - t;
        }
        match s.attempt(p, h, &tol, h_max).unwrap() {
            Attempt::Accepted { h_next, .. } => {
                let hl = s.h_lambda().unwrap();
                max_hl = max_hl.max(hl);
                run = if hl > bound { run + 1 } else { 0 };
                longest = longest.max(run);
                if last {
                    break;
                }
                h = h_next;
            }
            Attempt::Rejected { h_next, .. } => h = h_next,
        }
    }
    (max_hl, longest, s.stats().steps)
}

/// Arenstorf (one period) and Kepler (e = 0.5, t = 5) at tolerances 1e-4 … 1e-10: h·|λ| stays below the
/// boundary at every accepted step (measured maxima: DOPRI5 1.26 of 3.25, DOP853 2.57 of 6.1, both on
/// Arenstorf at 1e-4), and the driver testing every step completes with exactly the steps and the final
/// state of the run without the test.
#[test]
fn no_false_alarm_on_arenstorf_or_kepler() {
    for name in ["dopri5", "dop853"] {
        for zoo_name in ["arenstorf", "kepler"] {
            for tol in [1e-4, 1e-7, 1e-10] {
                let (max_hl, longest, steps) = scan(name, zoo_name, tol);
                eprintln!(
                    "{name} {zoo_name} tol {tol:e}: {steps} steps, max h*lambda {max_hl:.3}, \
                     longest positive run {longest}"
                );
                assert!(
                    longest < 15,
                    "{name} {zoo_name} {tol:e}: {longest} positives in a row"
                );
                let e = zoo::get(zoo_name).unwrap();
                let p = e.problem.as_ref();
                let scheme = Scheme::by_name(name).unwrap();
                let run = |check| {
                    let mut s = adaptive_stepper(&scheme, p, e.t0, &e.y0, None).unwrap();
                    let out = integrate_adaptive(p, s.as_mut(), e.t_end, &opts(tol, check), |_| {})
                        .unwrap_or_else(|err| panic!("{name} {zoo_name} {tol:e}: {err}"));
                    (out.stats, s.y().to_vec())
                };
                let (with, y_with) = run(Some(1));
                let (without, y_without) = run(None);
                assert_eq!(with, without);
                assert_eq!(y_with, y_without);
                assert_eq!(with.steps, steps);
            }
        }
    }
}

/// Pairs without a calibrated boundary have no test; `stiffness_check: Some(0)` is rejected.
#[test]
fn other_pairs_have_no_test_and_zero_interval_is_invalid() {
    let e = zoo::get("arenstorf").unwrap();
    let p = e.problem.as_ref();
    for name in ["bs3", "tsit5", "vern7"] {
        let s = adaptive_stepper(&Scheme::by_name(name).unwrap(), p, e.t0, &e.y0, None).unwrap();
        assert_eq!(s.stiffness_bound(), None, "{name}");
    }
    let mut s =
        adaptive_stepper(&Scheme::by_name("dopri5").unwrap(), p, e.t0, &e.y0, None).unwrap();
    let err = integrate_adaptive(p, s.as_mut(), e.t_end, &opts(1e-6, Some(0)), |_| {}).unwrap_err();
    assert!(
        matches!(err, Error::InvalidInput { ref what, .. } if what.contains("stiffness_check")),
        "{err}"
    );
}
