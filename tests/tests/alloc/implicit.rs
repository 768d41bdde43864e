//! Implicit steps never allocate after construction: Jacobians by every method, LU factorizations through
//! faer (also its blocked kernels, n > 16), Newton iterations, retries with a fresh Jacobian, step halving
//! and the typed errors of failed steps. Counted per thread by this binary's own global allocator.

use stepwise_ode::jacobian::JacobianMethod;
use stepwise_ode::solver::ImplicitOptions;
use stepwise_ode::zoo::{self, StiffLinear};
use stepwise_ode::{FnProblem, Problem, Scheme};

use stepwise_tests::alloc_counter::allocations_in;

/// (name, problem, initial state, step).
type Case = (String, Box<dyn Problem>, Vec<f64>, f64);

const IMPLICIT: [&str; 4] = [
    "implicit-euler",
    "linear-implicit-euler",
    "implicit-midpoint",
    "trapezoid",
];

#[test]
fn implicit_steps_allocate_nothing_for_any_jacobian_method() {
    let big = StiffLinear::new(
        (0..40).map(|k| -(10f64.powf(f64::from(k) / 6.5))).collect(),
        (1..=40).map(f64::from).collect(),
    )
    .unwrap();
    let mut cases: Vec<Case> = Vec::new();
    for (name, h) in [
        ("robertson", 0.01),
        ("van-der-pol", 0.5),
        ("stiff-linear", 1e-3),
    ] {
        let e = zoo::get(name).unwrap();
        cases.push((name.to_string(), e.problem, e.y0, h));
    }
    cases.push((
        "stiff-linear n = 40".into(),
        Box::new(big),
        vec![1.0; 40],
        1e-3,
    ));
    // The counter works: constructing a solver allocates.
    let e = zoo::get("robertson").unwrap();
    let sch = Scheme::by_name("implicit-euler").unwrap();
    let built = allocations_in(|| {
        std::hint::black_box(sch.solver(e.problem.as_ref(), 0.0, &e.y0).unwrap());
    });
    assert!(built > 0, "the counting allocator saw nothing");
    let mut report = Vec::new();
    for scheme in IMPLICIT {
        let sch = Scheme::by_name(scheme).unwrap();
        for (pname, p, y0, h) in &cases {
            for m in [
                JacobianMethod::Analytic,
                JacobianMethod::FiniteDifference,
                JacobianMethod::Dual,
            ] {
                let o = ImplicitOptions {
                    jacobian: m,
                    ..Default::default()
                };
                let mut s = sch.solver_with_options(p.as_ref(), 0.0, y0, &o).unwrap();
                let n = allocations_in(|| {
                    for _ in 0..50 {
                        s.step(p.as_ref(), *h).unwrap();
                    }
                    // Same dimension: reset re-probes the Jacobian without allocating.
                    s.reset(p.as_ref(), 0.0, y0).unwrap();
                    s.step(p.as_ref(), *h).unwrap();
                });
                let st = s.stats();
                assert!(
                    st.steps == 1 && st.linear_solves >= 1,
                    "{scheme} on {pname}"
                );
                if n != 0 {
                    report.push(format!("{scheme} on {pname} with {}: {n}", m.name()));
                }
            }
        }
    }
    assert!(report.is_empty(), "allocations:\n{}", report.join("\n"));
}

#[test]
fn failing_and_halving_steps_allocate_nothing() {
    // y' = y²: Newton fails at h = 0.5 from y = 1 and the step is halved; y' = y at h = 1: I − hJ = 0.
    let square = FnProblem::new(1, |_t, y: &[f64], d: &mut [f64]| d[0] = y[0] * y[0]);
    let grow = FnProblem::new(1, |_t, y: &[f64], d: &mut [f64]| d[0] = y[0]);
    let none = ImplicitOptions {
        max_halvings: 0,
        ..Default::default()
    };
    for scheme in IMPLICIT {
        let sch = Scheme::by_name(scheme).unwrap();
        let mut halving = sch.solver(&square, 0.0, &[1.0]).unwrap();
        let mut failing = sch.solver_with_options(&grow, 0.0, &[1.0], &none).unwrap();
        let mut failing_sq = sch
            .solver_with_options(&square, 0.0, &[1.0], &none)
            .unwrap();
        let n = allocations_in(|| {
            halving.step(&square, 0.5).unwrap();
            // Both outcomes are typed errors without a message string: nothing to allocate.
            // γ = 1 for the Euler pair, 1/2 for the midpoint and trapezoid rules: h = 1/γ.
            let h_singular = if scheme.contains("euler") { 1.0 } else { 2.0 };
            let _ = failing.step(&grow, h_singular).unwrap_err();
            let _ = failing_sq.step(&square, 0.5);
        });
        assert!(
            scheme == "linear-implicit-euler" || halving.stats().step_halvings >= 1,
            "{scheme}: {:?}",
            halving.stats()
        );
        assert_eq!(n, 0, "{scheme}: {n} allocations");
    }
}
