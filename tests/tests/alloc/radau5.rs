//! Radau IIA 5 (`radau5`, Hairer's RADAU5): Test Set for IVP Solvers references at rtol = 1e-8, the
//! observed order 5 at fixed steps, the work on Robertson pinned, allocation-free attempts, the dense
//! output, and A- and L-stability of the tableau's stability function.

use num_complex::Complex64;
use stepwise_ode::controller::{Tolerance, Tolerances};
use stepwise_ode::jacobian::JacobianMethod;
use stepwise_ode::schemes::radau5;
use stepwise_ode::solver::{AdaptiveStepper, Attempt, Method, Radau5, Stepper};
use stepwise_ode::stability::rk_stability_function;
use stepwise_ode::{AdaptiveOptions, Problem, Stats, Status, integrate_adaptive, zoo};
use stepwise_tests::alloc_counter::allocations_in;
use stepwise_tests::loglog_slope;

/// Adaptive radau5 from (0, y0) to t_end; returns the final state and the stats.
fn adaptive(
    p: &dyn Problem,
    y0: &[f64],
    t_end: f64,
    rtol: f64,
    atol: Tolerance,
) -> (Vec<f64>, Stats) {
    let mut s = Radau5::new(y0.len(), JacobianMethod::Analytic).unwrap();
    Method::<dyn Problem>::reset(&mut s, p, 0.0, y0).unwrap();
    let opts = AdaptiveOptions {
        rtol: Tolerance::Scalar(rtol),
        atol,
        ..AdaptiveOptions::default()
    };
    let out = integrate_adaptive(p, &mut s, t_end, &opts, |_| {}).unwrap();
    assert_eq!(out.status, Status::Completed);
    (Method::<dyn Problem>::y(&s).to_vec(), out.stats)
}

fn relative(y: &[f64], want: &[f64]) -> Vec<f64> {
    y.iter()
        .zip(want)
        .map(|(a, b)| ((a - b) / b).abs())
        .collect()
}

fn robertson() -> (Vec<f64>, Stats) {
    let e = zoo::get("robertson").unwrap();
    let atol = Tolerance::PerComponent(vec![1e-14, 1e-20, 1e-14]);
    adaptive(e.problem.as_ref(), &e.y0, 1e11, 1e-8, atol)
}

#[test]
fn test_set_robertson_at_1e11() {
    // Test Set for IVP Solvers (Mazzia, Magherini), problem ROBER: reference at t = 1e11.
    let want = [
        0.2083340149701255e-7,
        0.8333360770334713e-13,
        0.999_999_979_166_505,
    ];
    let (y, stats) = robertson();
    let rel = relative(&y, &want);
    eprintln!("robertson: {y:?}, relative errors {rel:?}, {stats:?}");
    assert!(rel.iter().all(|&r| r < 1e-6), "{rel:?}");
}

#[test]
fn test_set_van_der_pol_mu_1000_at_2000() {
    let want = [1.706167732170469, -0.8928097010248125e-3];
    let e = zoo::get("van-der-pol").unwrap();
    let (y, stats) = adaptive(
        e.problem.as_ref(),
        &e.y0,
        2000.0,
        1e-8,
        Tolerance::Scalar(1e-8),
    );
    let rel = relative(&y, &want);
    eprintln!("van der pol: {y:?}, relative errors {rel:?}, {stats:?}");
    assert!(rel.iter().all(|&r| r < 1e-6), "{rel:?}");
}

#[test]
fn test_set_hires_at_321_8122() {
    let e = zoo::get("hires").unwrap();
    let (y, stats) = adaptive(
        e.problem.as_ref(),
        &e.y0,
        e.t_end,
        1e-8,
        Tolerance::Scalar(1e-12),
    );
    let rel = relative(&y, &zoo::HIRES_REFERENCE);
    eprintln!("hires: relative errors {rel:?}, {stats:?}");
    assert!(rel.iter().all(|&r| r < 1e-6), "{rel:?}");
}

#[test]
fn order_five_at_fixed_steps_on_the_riccati_equation() {
    // p′ = t²p − 3p² + 7: smooth, nonlinear, non-autonomous and not stiff (no order reduction).
    let e = zoo::get("riccati").unwrap();
    let reference = e.solution_at_end();
    let p = e.problem.as_ref();
    let ns = [10, 20, 40, 80];
    let errs: Vec<f64> = ns
        .iter()
        .map(|&n| {
            let mut s = Radau5::new(e.y0.len(), JacobianMethod::Auto).unwrap();
            Method::<dyn Problem>::reset(&mut s, p, e.t0, &e.y0).unwrap();
            let h = (e.t_end - e.t0) / n as f64;
            for _ in 0..n {
                Stepper::<dyn Problem>::step(&mut s, p, h).unwrap();
            }
            let y = Method::<dyn Problem>::y(&s);
            (y[0] - reference[0]).abs()
        })
        .collect();
    let hs: Vec<f64> = ns.iter().map(|&n| (e.t_end - e.t0) / n as f64).collect();
    let q = loglog_slope(&hs, &errs);
    eprintln!("riccati: errors {errs:?}, order {q:.3}");
    assert!((q - 5.0).abs() < 0.3, "observed order {q}, errors {errs:?}");
}

#[test]
fn robertson_counts_are_pinned() {
    // Snapshot of the work of adaptive radau5 on Robertson to 1e11 (rtol 1e-8, atol 1e-14/1e-20/1e-14,
    // first step 1e-6): a change to the controller, the Newton iteration or the Jacobian policy shows up
    // here as a reviewed diff.
    let (_, st) = robertson();
    assert_eq!(
        (
            st.steps,
            st.rejected,
            st.newton_failures,
            st.rhs_evals,
            st.jac_evals,
            st.lu_factorizations,
            st.jac_reuses,
            st.linear_solves
        ),
        (583, 1, 0, 4391, 401, 842, 182, 3122),
        "{st:?}"
    );
}

#[test]
fn attempts_and_dense_output_do_not_allocate() {
    let e = zoo::get("van-der-pol").unwrap();
    let p = e.problem.as_ref();
    let tol = Tolerances {
        rtol: Tolerance::Scalar(1e-6),
        atol: Tolerance::Scalar(1e-6),
    };
    let mut s = Radau5::new(2, JacobianMethod::Analytic).unwrap();
    Method::<dyn Problem>::reset(&mut s, p, 0.0, &e.y0).unwrap();
    let mut out = [0.0; 2];
    let (mut h, mut rejected) = (0.5, 0);
    let n = allocations_in(|| {
        for _ in 0..200 {
            match AdaptiveStepper::<dyn Problem>::attempt(&mut s, p, h, &tol, 10.0).unwrap() {
                Attempt::Accepted { h_next, .. } => {
                    AdaptiveStepper::<dyn Problem>::prepare_dense(&mut s, p).unwrap();
                    let d = AdaptiveStepper::<dyn Problem>::dense(&s);
                    d.eval_into(0.5 * (d.t_start() + d.t_end()), &mut out);
                    h = h_next;
                }
                Attempt::Rejected { h_next, .. } => {
                    rejected += 1;
                    h = h_next;
                }
            }
        }
    });
    assert!(rejected > 0, "the run should include rejected attempts");
    assert!(out.iter().all(|x| x.is_finite()));
    assert_eq!(n, 0, "{n} allocations in 200 radau5 attempts");
}

#[test]
fn dense_output_is_the_collocation_polynomial() {
    // The collocation polynomial passes through y at both ends of the step and is accurate inside it.
    let e = zoo::get("sine").unwrap();
    let p = e.problem.as_ref();
    let tol = Tolerances {
        rtol: Tolerance::Scalar(1e-10),
        atol: Tolerance::Scalar(1e-10),
    };
    let mut s = Radau5::new(e.y0.len(), JacobianMethod::Auto).unwrap();
    Method::<dyn Problem>::reset(&mut s, p, e.t0, &e.y0).unwrap();
    let mut h = 1e-3;
    let (mut out, mut ex, mut worst) = (vec![0.0; e.y0.len()], vec![0.0; e.y0.len()], 0.0f64);
    let mut accepted = 0;
    while accepted < 30 {
        let y0 = Method::<dyn Problem>::y(&s).to_vec();
        match AdaptiveStepper::<dyn Problem>::attempt(&mut s, p, h, &tol, 1.0).unwrap() {
            Attempt::Accepted { h_next, .. } => {
                accepted += 1;
                AdaptiveStepper::<dyn Problem>::prepare_dense(&mut s, p).unwrap();
                let d = AdaptiveStepper::<dyn Problem>::dense(&s);
                d.eval_into(d.t_start(), &mut out);
                assert!((out[0] - y0[0]).abs() < 1e-14);
                d.eval_into(d.t_end(), &mut out);
                assert!((out[0] - Method::<dyn Problem>::y(&s)[0]).abs() < 1e-14);
                for k in 1..10 {
                    let t = d.t_start() + k as f64 / 10.0 * d.h();
                    d.eval_into(t, &mut out);
                    assert!(p.exact(e.t0, &e.y0, t, &mut ex));
                    worst = worst.max((out[0] - ex[0]).abs());
                }
                h = h_next;
            }
            Attempt::Rejected { h_next, .. } => h = h_next,
        }
    }
    eprintln!("sine: worst dense-output error {worst:e}");
    assert!(worst < 1e-7, "{worst}");
}

#[test]
fn stability_function_is_a_and_l_stable() {
    let tab = radau5::tableau();
    // A-stable: |R| ≤ 1 on the imaginary axis (the boundary of ℂ⁻; R has no poles there).
    for k in 0..=400 {
        let y = -1e3 + 5.0 * k as f64;
        let r = rk_stability_function(&tab, Complex64::new(0.0, y)).unwrap();
        assert!(r.norm() <= 1.0 + 1e-12, "|R({y}i)| = {}", r.norm());
    }
    // … and inside the left half-plane.
    for (x, y) in [(-0.1, 3.0), (-10.0, 0.0), (-2.0, 50.0), (-1e3, 1e3)] {
        let r = rk_stability_function(&tab, Complex64::new(x, y)).unwrap();
        assert!(r.norm() < 1.0, "|R({x}+{y}i)| = {}", r.norm());
    }
    // L-stable: R(z) → 0 as z → −∞ (like 1/z for a stiffly accurate 3-stage method: R = O(z⁻¹)).
    let r = rk_stability_function(&tab, Complex64::new(-1e8, 0.0)).unwrap();
    assert!(r.norm() < 1e-7, "|R(−1e8)| = {}", r.norm());
    // Order 5: R(z) − eᶻ = O(z⁶).
    let z = Complex64::new(1e-2, 0.0);
    let d = (rk_stability_function(&tab, z).unwrap() - z.exp()).norm();
    assert!(d < 1e-12 && d > 1e-16, "R(0.01) − e^0.01 = {d}");
}

/// f(y) = 1e300·(y₁ + y₂)(1, 1): J is rank one and so large that I − (h/γ)J is singular to rounding
/// for every step size the controller can try.
struct AlwaysSingular;
impl Problem for AlwaysSingular {
    fn dim(&self) -> usize {
        2
    }
    fn rhs(&self, _t: f64, y: &[f64], d: &mut [f64]) {
        let v = 1e300 * (y[0] + y[1]);
        d.fill(v);
    }
    fn jacobian(&self, _t: f64, _y: &[f64], j: &mut [f64]) -> bool {
        j.fill(1e300);
        true
    }
}

#[test]
fn repeatedly_singular_matrices_end_with_a_typed_error_after_six_attempts() {
    let p = AlwaysSingular;
    let mut s = Radau5::new(2, JacobianMethod::Analytic).unwrap();
    Method::<AlwaysSingular>::reset(&mut s, &p, 0.0, &[1.0, -1.0]).unwrap();
    let opts = AdaptiveOptions::default();
    let err = integrate_adaptive(&p, &mut s, 1.0, &opts, |_| {}).unwrap_err();
    // RADAU5's NSING: five singular matrices halve h, the sixth stops the integration.
    match err {
        stepwise_ode::Error::SingularIterationMatrix { t, h } => {
            assert_eq!(t, 0.0);
            assert_eq!(h, 1e-6 / 32.0, "the sixth attempt, after five halvings");
        }
        other => panic!("expected SingularIterationMatrix, got {other}"),
    }
    let st = Method::<AlwaysSingular>::stats(&s);
    assert_eq!((st.steps, st.rejected_newton), (0, 5), "{st:?}");
}

#[test]
fn hairer_initial_step_reaches_the_test_set_references_with_a_larger_first_step() {
    use stepwise_ode::solver::Radau5InitialStep;
    // The tolerances of the Test Set checks above, and their references.
    let vdp = [1.706167732170469, -0.8928097010248125e-3];
    let cases: [(&str, f64, Tolerance, &[f64]); 2] = [
        ("van-der-pol", 2000.0, Tolerance::Scalar(1e-8), &vdp),
        (
            "hires",
            321.8122,
            Tolerance::Scalar(1e-12),
            &zoo::HIRES_REFERENCE,
        ),
    ];
    for (name, t_end, atol, want) in cases {
        let e = zoo::get(name).unwrap();
        let p = e.problem.as_ref();
        let opts = AdaptiveOptions {
            rtol: Tolerance::Scalar(1e-8),
            atol,
            ..AdaptiveOptions::default()
        };
        let mut first = None;
        let mut s = Radau5::new(e.y0.len(), JacobianMethod::Analytic)
            .unwrap()
            .with_initial_step(Radau5InitialStep::Hairer);
        Method::<dyn Problem>::reset(&mut s, p, 0.0, &e.y0).unwrap();
        let out = integrate_adaptive(p, &mut s, t_end, &opts, |st| {
            if let stepwise_ode::driver_adaptive::Sample::Step { t, .. } = st {
                first.get_or_insert(t);
            }
        })
        .unwrap();
        let h0 = first.unwrap();
        let mut d = Radau5::new(e.y0.len(), JacobianMethod::Analytic).unwrap();
        Method::<dyn Problem>::reset(&mut d, p, 0.0, &e.y0).unwrap();
        let default = integrate_adaptive(p, &mut d, t_end, &opts, |_| {}).unwrap();
        eprintln!(
            "{name}: first accepted step ends at {h0:e}; HINIT {} steps {} rhs, default {} steps {} rhs",
            out.stats.steps, out.stats.rhs_evals, default.stats.steps, default.stats.rhs_evals
        );
        assert!(h0 > 1e-6, "{name}: first step {h0}");
        let rel = relative(Method::<dyn Problem>::y(&s), want);
        let rel_default = relative(Method::<dyn Problem>::y(&d), want);
        eprintln!("  relative errors: HINIT {rel:?}, default {rel_default:?}");
        // Measured on van der Pol: 1.2e-6 on y₂ with HINIT against 7e-8 by default, both within a few
        // transformed tolerances (rtol 1e-8 becomes 4.6e-7 in RADAU5); on HIRES both stay under 5e-8.
        assert!(rel.iter().all(|&r| r < 2e-6), "{name}: {rel:?}");
    }
}
