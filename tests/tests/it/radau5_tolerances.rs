//! RADAU5 on Robertson's problem over the whole tolerance range rtol = 1e-2 … 1e-10, with atol = rtol,
//! 1e-3·rtol and 1e-6·rtol (the last is the ATOL = 1e-6·RTOL of Hairer's own ROBER driver): every run
//! completes, its error at t = 40 against the zoo's reference stays within a band of the tolerance, and
//! its work is of the order measured. Before the zero-start retry after a diverged Newton iteration
//! (`ZERO_START_STEPS` in solver/radau5.rs), rtol = atol = 1e-2, 1e-3 and 1e-4 ended with
//! `StepSizeTooSmall` at t = 0.004, 0.071 and 0.034 (y₂ driven negative, then the blow-up of the exact
//! flow). A second check pins the trajectory of Hairer's radau5.f on a run where Newton never diverges.

use stepwise_ode::controller::Tolerance;
use stepwise_ode::jacobian::JacobianMethod;
use stepwise_ode::solver::{Method, Radau5};
use stepwise_ode::{AdaptiveOptions, Problem, Result, Stats, Status, integrate_adaptive, zoo};

/// Adaptive radau5 (first step 1e-6, analytic Jacobian) on Robertson from t = 0 to `t_end`.
fn robertson(t_end: f64, rtol: f64, atol: f64) -> Result<(Vec<f64>, Stats)> {
    let e = zoo::get("robertson").unwrap();
    let p: &dyn Problem = e.problem.as_ref();
    let mut s = Radau5::new(3, JacobianMethod::Analytic).unwrap();
    Method::<dyn Problem>::reset(&mut s, p, e.t0, &e.y0).unwrap();
    let opts = AdaptiveOptions {
        rtol: Tolerance::Scalar(rtol),
        atol: Tolerance::Scalar(atol),
        ..AdaptiveOptions::default()
    };
    let out = integrate_adaptive(p, &mut s, t_end, &opts, |_| {})?;
    assert_eq!(out.status, Status::Completed);
    Ok((Method::<dyn Problem>::y(&s).to_vec(), out.stats))
}

#[test]
fn robertson_completes_at_every_tolerance_with_an_error_of_the_tolerance() {
    let e = zoo::get("robertson").unwrap();
    let want = e.solution_at_end();
    // Accepted steps measured at rtol = 1e-2 … 1e-10 for atol = rtol, 1e-3·rtol, 1e-6·rtol (this code,
    // 17:10 UTC run); the test allows a factor 2 either way so that a controller change that doubles the
    // work, or a Newton change that skips the hard part, shows up.
    let steps: [[u64; 3]; 9] = [
        [15, 17, 23],
        [15, 20, 27],
        [17, 26, 34],
        [20, 31, 45],
        [25, 41, 60],
        [31, 55, 83],
        [40, 76, 118],
        [53, 108, 168],
        [73, 155, 242],
    ];
    let mut failures = Vec::new();
    for (k, row) in steps.iter().enumerate() {
        let rtol = 10f64.powi(-(k as i32) - 2);
        for (j, &measured) in row.iter().enumerate() {
            let atol = rtol * 10f64.powi(-3 * j as i32);
            let (y, st) = match robertson(e.t_end, rtol, atol) {
                Ok(r) => r,
                Err(err) => {
                    failures.push(format!("rtol {rtol:e} atol {atol:e}: {err}"));
                    continue;
                }
            };
            // Error in units of the requested tolerance, worst component.
            let ratio = y
                .iter()
                .zip(&want)
                .map(|(a, b)| (a - b).abs() / (atol + rtol * b.abs()))
                .fold(0.0, f64::max);
            eprintln!(
                "rtol {rtol:.0e} atol {atol:.0e}: steps {} rejected {} newton failures {} rhs {} err/tol {ratio:.2e}",
                st.steps, st.rejected, st.newton_failures, st.rhs_evals
            );
            // Measured 1.0e-3 … 1.19 over the grid (the global error of a tolerance-proportional local
            // control lands within a few tolerances; far below 1e-4 would mean the control ignores it).
            if !(1e-4..=10.0).contains(&ratio) {
                failures.push(format!("rtol {rtol:e} atol {atol:e}: error/tol {ratio:e}"));
            }
            if st.steps * 2 < measured || st.steps > 2 * measured {
                failures.push(format!(
                    "rtol {rtol:e} atol {atol:e}: {} steps, measured {measured}",
                    st.steps
                ));
            }
        }
    }
    assert!(failures.is_empty(), "{failures:#?}");
}

#[test]
fn robertson_follows_hairers_radau5_where_newton_never_diverges() {
    // radau5.f (Hairer's 2002 version, run by D. Pedroso for the Rust crate russell: its
    // russell_ode/data/logs/fortran_radau5_robertson.txt) on ROBER to x = 0.3 with RTOL = 1e-2,
    // ATOL = 1e-8, H = 1e-6: 15 accepted steps, 17 computed, 1 error rejection, 88 evaluations of f,
    // 8 Jacobians, and y(0.3) = (0.9886740138499884, 3.447720471782070e-5, 1.129150894529390e-2). The
    // one unexpected rejection there is a slowly converging Newton iteration (step ×0.55), which keeps
    // extrapolated starting values, so this run is radau5.f's to the last digits.
    let (y, st) = robertson(0.3, 1e-2, 1e-8).unwrap();
    let fortran = [
        0.988_674_013_849_988_4,
        3.447_720_471_782_07e-5,
        1.129_150_894_529_39e-2,
    ];
    for (a, b) in y.iter().zip(&fortran) {
        assert!(
            (a - b).abs() <= 1e-13 * b.abs(),
            "{y:?} vs radau5.f {fortran:?}"
        );
    }
    assert_eq!(
        (
            st.steps,
            st.steps + st.rejected + st.rejected_newton,
            st.rejected,
            st.rhs_evals,
            st.jac_evals
        ),
        (15, 17, 1, 88, 8),
        "{st:?}"
    );
}
