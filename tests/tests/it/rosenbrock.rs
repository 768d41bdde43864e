//! The Rosenbrock method RODAS4 at fixed steps: observed orders of the solution (4) and of the embedded
//! solution (3) on nonlinear, non-autonomous and stiff problems; its stability function from the tableau
//! (transformed and untransformed forms agree, and agree with one step on y′ = λy); L-stability.

use num_complex::Complex64;
use stepwise_ode::controller::Tolerance;
use stepwise_ode::jacobian::JacobianMethod;
use stepwise_ode::schemes::rodas4;
use stepwise_ode::solver::{Method, Rosenbrock, Stepper};
use stepwise_ode::stability::rk_stability_function;
use stepwise_ode::{AdaptiveOptions, ButcherTableau, Problem, Status, integrate_adaptive, zoo};
use stepwise_tests::loglog_slope;

/// Runs `n` equal steps of RODAS4 over [t0, t_end] and returns (solution, embedded solution) at t_end.
fn run(p: &dyn Problem, t0: f64, y0: &[f64], t_end: f64, n: usize) -> (Vec<f64>, Vec<f64>) {
    let mut s = Rosenbrock::new(rodas4::TABLEAU, y0.len(), JacobianMethod::Auto).unwrap();
    Method::<dyn Problem>::reset(&mut s, p, t0, y0).unwrap();
    let h = (t_end - t0) / n as f64;
    for _ in 0..n {
        Stepper::<dyn Problem>::step(&mut s, p, h).unwrap();
    }
    let y = Method::<dyn Problem>::y(&s).to_vec();
    let emb: Vec<f64> = y
        .iter()
        .zip(s.error_estimate())
        .map(|(a, e)| a - e)
        .collect();
    (y, emb)
}

/// y′ = λy with its exact Jacobian (finite differences would perturb R by ~1e-8).
struct Scalar(f64);
impl Problem for Scalar {
    fn dim(&self) -> usize {
        1
    }
    fn rhs(&self, _t: f64, y: &[f64], d: &mut [f64]) {
        d[0] = self.0 * y[0];
    }
    fn jacobian(&self, _t: f64, _y: &[f64], j: &mut [f64]) -> bool {
        j[0] = self.0;
        true
    }
}

fn max_err(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}

#[test]
fn order_four_on_the_non_autonomous_riccati_equation() {
    // p′ = t²p − 3p² + 7: nonlinear and non-autonomous, so the ∂f/∂t terms (the dᵢ) are exercised.
    let e = zoo::get("riccati").unwrap();
    let reference = e.solution_at_end();
    let ns = [20, 40, 80, 160];
    let errs: Vec<f64> = ns
        .iter()
        .map(|&n| {
            max_err(
                &run(e.problem.as_ref(), e.t0, &e.y0, e.t_end, n).0,
                &reference,
            )
        })
        .collect();
    let hs: Vec<f64> = ns.iter().map(|&n| (e.t_end - e.t0) / n as f64).collect();
    let q = loglog_slope(&hs, &errs);
    eprintln!("riccati: errors {errs:?}, order {q:.3}");
    assert!(
        (q - 4.0).abs() < 0.15,
        "observed order {q}, errors {errs:?}"
    );
}

#[test]
fn local_error_of_the_embedded_solution_is_one_order_lower() {
    // One step from the start: the embedded solution's local error is O(h⁴) (global order 3), the
    // solution's O(h⁵). Measured against a fine RODAS4 run of the same step.
    // Start at t = 1 (on the solution), where no elementary differential happens to vanish as at t = 0.
    let e = zoo::get("riccati").unwrap();
    let t0 = 1.0;
    let y0 = run(e.problem.as_ref(), e.t0, &e.y0, t0, 400).0;
    // The solution's local error reaches rounding sooner, so each gets its own range of steps.
    let local_errors = |hs: &[f64], embedded: bool| -> Vec<f64> {
        hs.iter()
            .map(|&h| {
                let fine = run(e.problem.as_ref(), t0, &y0, t0 + h, 64).0;
                let (y, emb) = run(e.problem.as_ref(), t0, &y0, t0 + h, 1);
                max_err(if embedded { &emb } else { &y }, &fine)
            })
            .collect()
    };
    let hs = [0.1, 0.05, 0.025, 0.0125];
    let local = local_errors(&hs, false);
    let hs_emb = [0.025, 0.0125, 0.00625, 0.003125];
    let local_emb = local_errors(&hs_emb, true);
    let q = loglog_slope(&hs, &local);
    let q_emb = loglog_slope(&hs_emb, &local_emb);
    eprintln!("local orders: solution {q:.3} ({local:?}), embedded {q_emb:.3} ({local_emb:?})");
    assert!((q - 5.0).abs() < 0.3, "solution local order {q}");
    assert!((q_emb - 4.0).abs() < 0.3, "embedded local order {q_emb}");
}

#[test]
fn stiff_van_der_pol_is_accurate_at_steps_far_beyond_explicit_limits() {
    // μ = 1000 from (2, 0) to t = 1 on the slow manifold; the stiff eigenvalue is about −3000, so the
    // coarsest step has h|λ| ≈ 120 (explicit schemes need h|λ| < 3). Measured: errors 2.6e-10 … 1.8e-12
    // over h = 0.04 … 0.005, observed order ≈ 2.4 rising towards 4 — the order reduction of Rosenbrock
    // methods on stiff problems (Hairer & Wanner II, §VI.3), with the error far below any tolerance.
    let e = zoo::get("van-der-pol").unwrap();
    let t_end = 1.0;
    let fine = run(e.problem.as_ref(), 0.0, &e.y0, t_end, 8000).0;
    let ns = [25, 50, 100, 200];
    let errs: Vec<f64> = ns
        .iter()
        .map(|&n| max_err(&run(e.problem.as_ref(), 0.0, &e.y0, t_end, n).0, &fine))
        .collect();
    let hs: Vec<f64> = ns.iter().map(|&n| t_end / n as f64).collect();
    let q = loglog_slope(&hs, &errs);
    eprintln!("van der pol: errors {errs:?}, order {q:.3}");
    assert!(errs[0] < 1e-8, "{errs:?}");
    assert!(errs.windows(2).all(|w| w[1] < w[0] / 2.0), "{errs:?}");
    assert!(q > 2.0, "observed order {q}, errors {errs:?}");
}

#[test]
fn stability_function_matches_one_step_on_the_linear_test_equation() {
    for &(re, im) in &[
        (-0.5, 0.0),
        (-3.0, 0.0),
        (-1.0, 2.0),
        (0.3, 0.7),
        (-40.0, 5.0),
    ] {
        let z = Complex64::new(re, im);
        let r = rodas4::TABLEAU.stability(z).unwrap();
        // y′ = λy for real λ with h = 1: one step multiplies y by R(λ).
        if im == 0.0 {
            let (y, _) = run(&Scalar(re), 0.0, &[1.0], 1.0, 1);
            assert!(
                (y[0] - r.re).abs() < 1e-12,
                "z = {z}: step {} vs R {}",
                y[0],
                r
            );
        }
        // The untransformed form 1 + z bᵀ(I − z(α + Γ))⁻¹𝟙, through the generic RK stability function.
        let (g, alpha, b) = rodas4::TABLEAU.untransformed();
        let s = rodas4::TABLEAU.stages;
        let a: Vec<Vec<f64>> = (0..s)
            .map(|i| (0..s).map(|j| alpha[i * s + j] + g[i * s + j]).collect())
            .collect();
        let c: Vec<f64> = a.iter().map(|row| row.iter().sum()).collect();
        let tab = ButcherTableau::new("rodas4-untransformed", 4, a, b, c).unwrap();
        let r2 = rk_stability_function(&tab, z).unwrap();
        assert!(
            (r - r2).norm() < 1e-10 * (1.0 + r.norm()),
            "z = {z}: {r} vs {r2}"
        );
    }
}

#[test]
fn rodas4_is_l_stable() {
    let t = &rodas4::TABLEAU;
    // R(z) → 0 as z → −∞ (stiffly accurate), for the solution and the embedded method.
    for x in [1e4, 1e6, 1e8] {
        let r = t.stability(Complex64::new(-x, 0.0)).unwrap().norm();
        assert!(r < 10.0 / x, "|R(−{x})| = {r}");
    }
    // |R| ≤ 1 on the imaginary axis and on a grid of the left half-plane (A-stability).
    for k in 0..=2000 {
        let y = 0.05 * k as f64;
        let r = t.stability(Complex64::new(0.0, y)).unwrap().norm();
        assert!(r <= 1.0 + 1e-12, "|R({y}i)| = {r}");
    }
    for i in 0..60 {
        for k in 0..60 {
            let z = Complex64::new(-0.5 * i as f64, 0.5 * k as f64);
            let r = t.stability(z).unwrap().norm();
            assert!(r <= 1.0 + 1e-12, "|R({z})| = {r}");
        }
    }
}

#[test]
fn counts_one_jacobian_one_lu_and_s_solves_per_step() {
    let e = zoo::get("robertson").unwrap();
    let mut s = Rosenbrock::new(rodas4::TABLEAU, 3, JacobianMethod::Analytic).unwrap();
    let p = e.problem.as_ref();
    Method::<dyn Problem>::reset(&mut s, p, 0.0, &e.y0).unwrap();
    for _ in 0..10 {
        Stepper::<dyn Problem>::step(&mut s, p, 1e-3).unwrap();
    }
    let st = Method::<dyn Problem>::stats(&s);
    assert_eq!(st.steps, 10);
    assert_eq!(st.jac_evals, 10);
    assert_eq!(st.lu_factorizations, 10);
    assert_eq!(st.linear_solves, 60);
    assert_eq!(st.rhs_evals, 70);
    // Mass y₁ + y₂ + y₃ = 1 is a linear invariant every Runge–Kutta-type method keeps.
    let y = Method::<dyn Problem>::y(&s);
    assert!((y.iter().sum::<f64>() - 1.0).abs() < 1e-14);
}

/// Adaptive RODAS4 from (0, y0) to t_end; returns the final state and the stats.
fn adaptive(
    p: &dyn Problem,
    y0: &[f64],
    t_end: f64,
    rtol: f64,
    atol: Tolerance,
) -> (Vec<f64>, stepwise_ode::Stats) {
    let mut s = Rosenbrock::new(rodas4::TABLEAU, y0.len(), JacobianMethod::Analytic).unwrap();
    stepwise_ode::solver::Method::<dyn Problem>::reset(&mut s, p, 0.0, y0).unwrap();
    let opts = AdaptiveOptions {
        rtol: Tolerance::Scalar(rtol),
        atol,
        ..AdaptiveOptions::default()
    };
    let out = integrate_adaptive(p, &mut s, t_end, &opts, |_| {}).unwrap();
    assert_eq!(out.status, Status::Completed);
    (
        stepwise_ode::solver::Method::<dyn Problem>::y(&s).to_vec(),
        out.stats,
    )
}

#[test]
fn test_set_robertson_at_1e11() {
    // Test Set for IVP Solvers (Mazzia, Magherini), problem ROBER: reference at t = 1e11.
    let want = [
        0.2083340149701255e-7,
        0.8333360770334713e-13,
        0.999_999_979_166_505,
    ];
    let e = zoo::get("robertson").unwrap();
    let atol = Tolerance::PerComponent(vec![1e-14, 1e-20, 1e-14]);
    let (y, stats) = adaptive(e.problem.as_ref(), &e.y0, 1e11, 1e-8, atol);
    let rel: Vec<f64> = y
        .iter()
        .zip(&want)
        .map(|(a, b)| ((a - b) / b).abs())
        .collect();
    eprintln!("robertson: {y:?}, relative errors {rel:?}, {stats:?}");
    assert!(rel.iter().all(|&r| r < 1e-6), "{rel:?}");
}

#[test]
fn test_set_van_der_pol_mu_1000_at_2000() {
    // Test Set reference for the unscaled Van der Pol oscillator, μ = 1000, from (2, 0) to t = 2000.
    let want = [1.706167732170469, -0.8928097010248125e-3];
    let e = zoo::get("van-der-pol").unwrap();
    let (y, stats) = adaptive(
        e.problem.as_ref(),
        &e.y0,
        2000.0,
        1e-8,
        Tolerance::Scalar(1e-8),
    );
    let rel: Vec<f64> = y
        .iter()
        .zip(&want)
        .map(|(a, b)| ((a - b) / b).abs())
        .collect();
    eprintln!("van der pol: {y:?}, relative errors {rel:?}, {stats:?}");
    assert!(rel.iter().all(|&r| r < 1e-6), "{rel:?}");
}

#[test]
fn test_set_hires_at_321_8122() {
    let e = zoo::get("hires").unwrap();
    let want = zoo::HIRES_REFERENCE;
    let (y, stats) = adaptive(
        e.problem.as_ref(),
        &e.y0,
        e.t_end,
        1e-8,
        Tolerance::Scalar(1e-12),
    );
    let rel: Vec<f64> = y
        .iter()
        .zip(&want)
        .map(|(a, b)| ((a - b) / b).abs())
        .collect();
    eprintln!("hires: relative errors {rel:?}, {stats:?}");
    assert!(rel.iter().all(|&r| r < 1e-6), "{rel:?}");
}

#[test]
fn robertson_counts_are_pinned() {
    // Snapshot of the work of adaptive RODAS4 on Robertson to 1e11 (rtol 1e-8, atol 1e-14/1e-20/1e-14,
    // automatic initial step): a change to the controller or the Jacobian policy shows up here as a
    // reviewed diff. Per step: 7 RHS evaluations (6 stages less the reused f(t, y), plus ∂f/∂t) and 6
    // solves; 2 more RHS evaluations for the initial step.
    let e = zoo::get("robertson").unwrap();
    let atol = Tolerance::PerComponent(vec![1e-14, 1e-20, 1e-14]);
    let (_, st) = adaptive(e.problem.as_ref(), &e.y0, 1e11, 1e-8, atol);
    assert_eq!(
        (
            st.steps,
            st.rejected,
            st.rhs_evals,
            st.jac_evals,
            st.lu_factorizations,
            st.linear_solves
        ),
        (1531, 0, 10719, 1531, 1531, 9186),
        "{st:?}"
    );
}

mod sparse {
    use super::*;
    use proptest::prelude::*;
    use stepwise_ode::Stats;
    use stepwise_ode::jacobian::jacobian;
    use stepwise_ode::sparsity::{ColoredFd, Detect, Pattern};
    use stepwise_ode::zoo::Brusselator;

    const B: Brusselator = Brusselator { n: 40, alpha: 0.02 };

    #[test]
    fn declared_brusselator_pattern_is_the_detected_one_and_needs_few_colours() {
        let y = B.initial_state();
        let detected = Pattern::detect(&B, 0.0, &y, 2).unwrap();
        assert_eq!(detected, B.pattern());
        let cfd = ColoredFd::new(B.pattern(), 1.0).unwrap();
        // Half-bandwidth 2: at most 2·2 + 1 = 5 colours for 80 columns.
        assert!(
            cfd.coloring().count <= 5,
            "{} colours",
            cfd.coloring().count
        );
    }

    proptest! {
        #[test]
        fn coloured_sparse_jacobian_equals_the_dense_one(
            u in prop::collection::vec(-0.5f64..0.5, 80),
        ) {
            let y: Vec<f64> = B.initial_state().iter().zip(&u).map(|(a, b)| a + b).collect();
            let pat = B.pattern();
            let mut cfd = ColoredFd::new(pat.clone(), 1.0).unwrap();
            let mut f0 = vec![0.0; 80];
            B.rhs(0.0, &y, &mut f0);
            let mut vals = vec![0.0; pat.nnz()];
            let mut stats = Stats::default();
            cfd.jacobian_into(&B, 0.0, &y, &f0, &mut vals, &mut stats).unwrap();
            prop_assert_eq!(stats.jac_rhs_evals, cfd.coloring().count as u64);
            let dense_fd = jacobian(&B, JacobianMethod::FiniteDifference, 0.0, &y).unwrap();
            let exact = jacobian(&B, JacobianMethod::Analytic, 0.0, &y).unwrap();
            let scale = exact.iter().fold(0.0f64, |m, x| m.max(x.abs()));
            let mut k = 0;
            let mut sparse_dense = vec![0.0; 80 * 80];
            for j in 0..80 {
                for &i in pat.col(j) {
                    sparse_dense[i + 80 * j] = vals[k];
                    k += 1;
                }
            }
            for idx in 0..80 * 80 {
                // The same differences, column groups instead of single columns: equal to rounding.
                prop_assert!((sparse_dense[idx] - dense_fd[idx]).abs() <= 1e-12 * scale, "entry {}", idx);
                prop_assert!((sparse_dense[idx] - exact[idx]).abs() <= 1e-6 * scale, "entry {}", idx);
            }
        }
    }

    #[test]
    fn sparse_and_dense_rodas4_agree_on_the_brusselator() {
        let y0 = B.initial_state();
        let opts = AdaptiveOptions {
            rtol: Tolerance::Scalar(1e-6),
            atol: Tolerance::Scalar(1e-6),
            ..AdaptiveOptions::default()
        };
        let mut dense = Rosenbrock::new(rodas4::TABLEAU, 80, JacobianMethod::Analytic).unwrap();
        Method::<Brusselator>::reset(&mut dense, &B, 0.0, &y0).unwrap();
        let od = integrate_adaptive(&B, &mut dense, 2.0, &opts, |_| {}).unwrap();
        let mut sparse = Rosenbrock::new_sparse(rodas4::TABLEAU, B.pattern()).unwrap();
        Method::<Brusselator>::reset(&mut sparse, &B, 0.0, &y0).unwrap();
        let os = integrate_adaptive(&B, &mut sparse, 2.0, &opts, |_| {}).unwrap();
        let (yd, ys) = (
            Method::<Brusselator>::y(&dense),
            Method::<Brusselator>::y(&sparse),
        );
        let diff = max_err(yd, ys);
        eprintln!(
            "dense {:?}\nsparse {:?}\nmax difference {diff:e}",
            od.stats, os.stats
        );
        // Finite-difference and analytic Jacobians give slightly different W-matrices; both solutions
        // are within the tolerance of each other.
        assert!(diff < 1e-5, "{diff}");
        // The same steps; the sparse Jacobian costs one RHS evaluation per colour (4 here), counted apart.
        assert_eq!(os.stats.rhs_evals, od.stats.rhs_evals);
        assert_eq!(os.stats.jac_rhs_evals, 4 * os.stats.jac_evals);
    }
}

/// The `brusselator` zoo entry (N = 500, t = 10): its reference recomputed with sparse RODAS4 at
/// rtol = atol = 1e-12 (5 s at opt-level 3, hence ignored; `BRUSSELATOR_REFERENCE_OUT=path` also writes the
/// values, one per line, as stored in `crates/ode/src/zoo/brusselator_500.txt`).
#[test]
#[ignore = "recomputes the brusselator reference (slow)"]
fn brusselator_reference_recomputed() {
    use stepwise_ode::zoo::Brusselator;
    let b = Brusselator {
        n: 500,
        alpha: 0.02,
    };
    let y0 = b.initial_state();
    // `BRUSSELATOR_REFERENCE_RTOL` overrides rtol = atol (for the self-consistency check at 1e-11).
    let tol = std::env::var("BRUSSELATOR_REFERENCE_RTOL")
        .map(|v| v.parse::<f64>().unwrap())
        .unwrap_or(1e-12);
    let opts = AdaptiveOptions {
        rtol: Tolerance::Scalar(tol),
        atol: Tolerance::Scalar(tol),
        max_steps: 10_000_000,
        ..AdaptiveOptions::default()
    };
    let mut s = Rosenbrock::new_sparse(rodas4::TABLEAU, b.pattern()).unwrap();
    Method::<Brusselator>::reset(&mut s, &b, 0.0, &y0).unwrap();
    let out = integrate_adaptive(&b, &mut s, 10.0, &opts, |_| {}).unwrap();
    eprintln!("{:?}", out.stats);
    let y = Method::<Brusselator>::y(&s).to_vec();
    if let Ok(path) = std::env::var("BRUSSELATOR_REFERENCE_OUT") {
        let text: String = y.iter().map(|v| format!("{v:e}\n")).collect();
        std::fs::write(path, text).unwrap();
    }
}

#[test]
fn sparse_rodas4_matches_the_brusselator_reference() {
    use stepwise_ode::zoo::Brusselator;
    let e = zoo::get("brusselator").unwrap();
    let reference = e.solution_at_end();
    assert_eq!(reference.len(), e.problem.dim());
    assert_eq!(e.components.len(), e.problem.dim());
    let b = Brusselator::STANDARD;
    let opts = AdaptiveOptions {
        rtol: Tolerance::Scalar(1e-6),
        atol: Tolerance::Scalar(1e-6),
        ..AdaptiveOptions::default()
    };
    let mut s = Rosenbrock::new_sparse(rodas4::TABLEAU, b.pattern()).unwrap();
    Method::<Brusselator>::reset(&mut s, &b, e.t0, &e.y0).unwrap();
    let out = integrate_adaptive(&b, &mut s, e.t_end, &opts, |_| {}).unwrap();
    assert_eq!(out.status, Status::Completed);
    let err = max_err(Method::<Brusselator>::y(&s), &reference);
    eprintln!("rtol 1e-6: max error {err:e}, {:?}", out.stats);
    // Measured: 8.2e-7 in 122 steps (7 rejected), 0.7 s; the global error may exceed the local tolerance
    // a little, not by more than twice.
    assert!(err < 2e-6, "{err}");
}

/// RODAS4's own continuous output (rodas.f's D₂, D₃ rows): no extra evaluation of f, exact at both ends of
/// the step, and a local interpolation error O(h⁴) (order 3) over one step of the nonlinear pendulum from
/// its exact state (measured successive slopes 4.25, 4.02, 4.00, 4.00). Hermite (the fallback) costs one
/// evaluation; this one costs none.
#[test]
fn rodas4_continuous_output_is_free_and_third_order() {
    use stepwise_ode::controller::{Tolerance, Tolerances};
    use stepwise_ode::solver::{AdaptiveStepper, Attempt};
    use stepwise_tests::{Pendulum, max_diff};
    assert!(rodas4::TABLEAU.dense.is_some());
    let p = Pendulum { omega2: 1.0 };
    let exact = |t: f64| p.from_rest(0.0, 2.0, t).to_vec();
    // Loose tolerances: every trial step is accepted, so one step of exactly h is interpolated.
    let tol = Tolerances {
        rtol: Tolerance::Scalar(1.0),
        atol: Tolerance::Scalar(1.0),
    };
    let hs = [0.1, 0.05, 0.025, 0.0125, 0.00625];
    let mut errs = Vec::new();
    for h in hs {
        let mut s = Rosenbrock::new(rodas4::TABLEAU, 2, JacobianMethod::Auto).unwrap();
        Method::<dyn Problem>::reset(&mut s, &p, 0.0, &[2.0, 0.0]).unwrap();
        let a = AdaptiveStepper::<dyn Problem>::attempt(&mut s, &p, h, &tol, 1.0).unwrap();
        assert!(matches!(a, Attempt::Accepted { .. }), "h = {h}: {a:?}");
        let before = Method::<dyn Problem>::stats(&s).rhs_evals;
        AdaptiveStepper::<dyn Problem>::prepare_dense(&mut s, &p).unwrap();
        assert_eq!(Method::<dyn Problem>::stats(&s).rhs_evals, before);
        let d = AdaptiveStepper::<dyn Problem>::dense(&s);
        let y1 = Method::<dyn Problem>::y(&s).to_vec();
        let mut out = vec![0.0; 2];
        d.eval_into(0.0, &mut out);
        assert_eq!(out, vec![2.0, 0.0]);
        d.eval_into(h, &mut out);
        assert!(max_diff(&out, &y1) <= 1e-15, "θ = 1 gives y₁");
        let mut err = 0.0f64;
        for theta in [0.25, 0.5, 0.75] {
            d.eval_into(theta * h, &mut out);
            err = err.max(max_diff(&out, &exact(theta * h)));
        }
        errs.push(err);
    }
    let slope = loglog_slope(&hs, &errs);
    eprintln!("rodas4 continuous output: errors {errs:?}, slope {slope:.3}");
    assert!(
        (slope - 4.0).abs() <= 0.15,
        "interpolation error slope {slope:.3}, expected 4 (errors {errs:?})"
    );
}
