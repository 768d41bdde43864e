//! Implicit Euler and its family: observed orders on nonlinear problems, stability at steps far beyond the
//! explicit limit, reuse of the Jacobian and the LU, and the typed outcomes of Newton and LU failures.

use stepwise_ode::jacobian::JacobianMethod;
use stepwise_ode::solver::{ImplicitOptions, ImplicitRk, LinearImplicitEuler, Method};
use stepwise_ode::zoo::{self, StiffLinear};
use stepwise_ode::{
    ConvergenceStudy, Error, FixedOptions, FnProblem, Problem, Scheme, convergence_study,
    integrate_fixed, solve_fixed,
};

const IMPLICIT: [&str; 4] = [
    "implicit-euler",
    "linear-implicit-euler",
    "implicit-midpoint",
    "trapezoid",
];

fn table(s: &ConvergenceStudy) -> String {
    let mut out = format!(
        "{} (order {}): observed {:?}\n",
        s.scheme, s.expected_order, s.observed_order
    );
    for p in &s.points {
        out += &format!(
            "  h = {:.4e}  steps = {:>7}  error = {:.4e}{}\n",
            p.h,
            p.steps,
            p.error,
            if p.used { "  *" } else { "" }
        );
    }
    out
}

/// Convergence study on a zoo entry; asserts the fitted slope is within ±0.1 of the scheme's order.
fn order_of(
    problem: &str,
    scheme: &str,
    h_max: f64,
    levels: usize,
) -> Result<ConvergenceStudy, String> {
    let e = zoo::get(problem).unwrap();
    let sch = Scheme::by_name(scheme).unwrap();
    let s = convergence_study(
        e.problem.as_ref(),
        &sch,
        e.t0,
        &e.y0,
        e.t_end,
        &e.solution_at_end(),
        h_max,
        levels,
    )
    .map_err(|err| format!("{scheme} on {problem}: {err}"))?;
    let t = table(&s);
    eprintln!("{problem}: {t}");
    let used = s.points.iter().filter(|p| p.used).count();
    if used < 4 {
        return Err(format!("{problem}: only {used} levels in the window\n{t}"));
    }
    let q = s.observed_order.unwrap_or(f64::NAN);
    let want = f64::from(sch.order());
    if (q - want).abs() > 0.1 {
        return Err(format!(
            "{scheme} on {problem}: observed order {q:.3}, expected {want}\n{t}"
        ));
    }
    Ok(s)
}

#[track_caller]
fn check_orders(rows: &[(&str, &str, f64, usize)]) {
    let bad: Vec<String> = rows
        .iter()
        .filter_map(|&(p, s, h, l)| order_of(p, s, h, l).err())
        .collect();
    assert!(bad.is_empty(), "{}", bad.join("\n"));
}

#[test]
fn observed_orders_on_nonlinear_problems() {
    // (problem, scheme, h_max, levels): every used level lies in the asymptotic window.
    let rows: &[(&str, &str, f64, usize)] = &[
        ("sine", "implicit-euler", 0.05, 7),
        ("sine", "linear-implicit-euler", 0.05, 7),
        ("sine", "implicit-midpoint", 0.05, 7),
        ("sine", "trapezoid", 0.05, 7),
        ("riccati", "implicit-euler", 0.01, 6),
        ("riccati", "linear-implicit-euler", 1.25e-3, 6),
        ("riccati", "implicit-midpoint", 0.02, 6),
        ("riccati", "trapezoid", 0.02, 6),
        ("lorenz", "implicit-midpoint", 1e-3, 5),
        ("lorenz", "trapezoid", 1e-3, 5),
    ];
    check_orders(rows);
}

#[test]
fn observed_orders_on_stiff_nonlinear_problems() {
    // Van der Pol at mu = 1000 along its slow manifold: the steps are up to 20x beyond every explicit
    // scheme's limit (|lambda| is about 1500 to 3000) and the orders still hold.
    // The second-order rules are not asserted here: with h|λ| ≫ 1 their R(∞) = −1 leaves the stiff
    // component's error undamped and the error is not C·h² over any affordable range (see docs/implicit.md).
    check_orders(&[
        ("van-der-pol", "implicit-euler", 2.0, 6),
        ("van-der-pol", "linear-implicit-euler", 2.0, 6),
    ]);
    // What does hold for them: stable at every level and converging (measured: errors 2.7e-4 → 2.7e-10
    // for implicit midpoint and 5.2e-4 → 4.0e-11 for the trapezoid over h = 1 … 1/32, not monotonically).
    let e = zoo::get("van-der-pol").unwrap();
    for s in ["implicit-midpoint", "trapezoid"] {
        let study = convergence_study(
            e.problem.as_ref(),
            &Scheme::by_name(s).unwrap(),
            e.t0,
            &e.y0,
            e.t_end,
            &e.solution_at_end(),
            1.0,
            6,
        )
        .unwrap();
        let errs: Vec<f64> = study.points.iter().map(|p| p.error).collect();
        assert!(errs.iter().all(|&x| x < 1e-3), "{s}: {errs:?}");
        assert!(errs[5] < 1e-2 * errs[0], "{s}: {errs:?}");
    }
}

/// Runs a scheme with fixed steps and returns every state.
fn run(
    problem: &dyn Problem,
    scheme: &str,
    y0: &[f64],
    h: f64,
    t_end: f64,
) -> stepwise_ode::Result<Vec<Vec<f64>>> {
    let tr = solve_fixed(
        problem,
        &Scheme::by_name(scheme).unwrap(),
        0.0,
        y0,
        &FixedOptions::new(h, t_end).unwrap(),
    )?;
    Ok((0..tr.len()).map(|i| tr.state(i).to_vec()).collect())
}

#[test]
fn implicit_euler_is_stable_and_monotone_at_100x_the_explicit_limit_on_decay() {
    let e = zoo::get("decay").unwrap();
    let lambda: f64 = -10.0;
    let h = 100.0 * 2.0 / lambda.abs();
    let states = run(e.problem.as_ref(), "implicit-euler", &[1.0], h, 10.0 * h).unwrap();
    for (i, w) in states.windows(2).enumerate() {
        let (a, b) = (w[0][0], w[1][0]);
        assert!(
            b > 0.0 && b < a,
            "step {i}: {a} -> {b} is not a monotone decay"
        );
        // R(hλ) = 1/(1 − hλ), up to the Newton tolerance (the problem is linear: one iteration is exact up
        // to rounding of the O(|hλ| a) terms it cancels).
        assert!((b - a / (1.0 - h * lambda)).abs() <= 1e-12 * a, "step {i}");
    }
    // Explicit Euler at the same step multiplies by 1 + hλ = −199: it diverges.
    let exp = run(e.problem.as_ref(), "euler", &[1.0], h, 10.0 * h).unwrap();
    let last = exp.last().unwrap()[0];
    assert!(
        last.abs() > 1e20,
        "explicit Euler should blow up, got {last}"
    );
    for w in exp.windows(2) {
        assert!(w[1][0].abs() > w[0][0].abs() && w[1][0] * w[0][0] < 0.0);
    }
}

#[test]
fn implicit_euler_is_stable_and_monotone_at_100x_the_explicit_limit_on_stiff_linear() {
    let p = StiffLinear::standard();
    let y0 = vec![1.0; p.dim()];
    let lmax = p.eigenvalues().iter().fold(0.0f64, |m, l| m.max(l.abs()));
    let h = 100.0 * 2.0 / lmax;
    let t_end = 2000.0 * h;
    let states = run(&p, "implicit-euler", &y0, h, t_end).unwrap();
    let n = p.dim();
    let (mut ma, mut mb) = (vec![0.0; n], vec![0.0; n]);
    for (i, w) in states.windows(2).enumerate() {
        p.modal_into(&w[0], &mut ma);
        p.modal_into(&w[1], &mut mb);
        let norm = |v: &[f64]| v.iter().map(|x| x * x).sum::<f64>().sqrt();
        // Modes that have decayed below rounding of the whole state are noise, not dynamics.
        let floor = 1e-14 * norm(&w[0]);
        for k in 0..n {
            // Every mode decays without changing sign: 0 < R(hλₖ) < 1.
            assert!(
                ma[k].abs() <= floor
                    || (mb[k] * ma[k] >= 0.0 && mb[k].abs() <= ma[k].abs() + floor),
                "step {i}, mode {k} (lambda = {}): {} -> {}",
                p.eigenvalues()[k],
                ma[k],
                mb[k]
            );
        }
        assert!(norm(&w[1]) < norm(&w[0]), "step {i}: the 2-norm grew");
    }
    // The slow mode is still accurate to first order: error ≈ t h λ²/2 in the λ = −1 mode.
    let mut exact = vec![0.0; n];
    p.exact(0.0, &y0, t_end, &mut exact);
    let err = exact
        .iter()
        .zip(states.last().unwrap())
        .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
    assert!(err < t_end * h, "error {err} at t = {t_end}");
    // Explicit Euler at the same step diverges (the stiffest mode is multiplied by 1 − 200 per step).
    let e = run(&p, "euler", &y0, h, t_end);
    assert!(
        matches!(e, Err(Error::NonFinite { .. })),
        "explicit Euler should overflow, got {:?}",
        e.map(|s| s.last().cloned())
    );
}

#[test]
fn linear_problems_reuse_one_jacobian_and_one_lu() {
    let p = StiffLinear::standard();
    let y0 = vec![1.0; p.dim()];
    let opts = FixedOptions::new(1e-3, 1.0).unwrap();
    for name in ["implicit-euler", "implicit-midpoint", "trapezoid"] {
        let mut s = Scheme::by_name(name).unwrap().solver(&p, 0.0, &y0).unwrap();
        let st = integrate_fixed(&p, s.as_mut(), &opts, |_, _| {}).unwrap();
        eprintln!("{name}: {st:?}");
        assert_eq!(st.steps, 1000, "{name}");
        assert_eq!(
            st.jac_evals, 1,
            "{name}: the constant Jacobian is evaluated once"
        );
        assert!(st.lu_factorizations <= 2, "{name}: {st:?}");
        assert_eq!(st.jac_reuses, 999, "{name}");
        assert_eq!(
            st.lu_reuses + st.lu_factorizations,
            st.steps,
            "{name}: one LU use per step"
        );
        // Exact Jacobian on a linear problem: one iteration solves the stage; a second one is needed only
        // when the previous contraction estimate cannot vouch for the first.
        assert!(st.newton_iterations <= 2 * st.steps, "{name}: {st:?}");
        assert_eq!(st.newton_failures, 0);
        assert_eq!(st.linear_solves, st.newton_iterations);
    }
    // The seed's linearised form evaluates J and factors every step.
    let mut s = LinearImplicitEuler::new(p.dim()).unwrap();
    s.reset(&p, 0.0, &y0).unwrap();
    let st = integrate_fixed(&p, &mut s, &opts, |_, _| {}).unwrap();
    assert_eq!(
        (
            st.steps,
            st.rhs_evals,
            st.jac_evals,
            st.lu_factorizations,
            st.linear_solves
        ),
        (1000, 1000, 1000, 1000, 1000)
    );
}

#[test]
fn trapezoid_reuses_its_last_stage() {
    // First same as last: one new RHS evaluation per Newton iteration, and one at the very start.
    let e = zoo::get("sine").unwrap();
    let mut s = Scheme::by_name("trapezoid")
        .unwrap()
        .solver(e.problem.as_ref(), 0.0, &e.y0)
        .unwrap();
    let st = integrate_fixed(
        e.problem.as_ref(),
        s.as_mut(),
        &FixedOptions::new(0.01, 1.0).unwrap(),
        |_, _| {},
    )
    .unwrap();
    assert_eq!(st.rhs_evals, st.newton_iterations + 1, "{st:?}");
}

#[test]
fn linear_implicit_euler_is_the_seed_formula() {
    // Δp = h (I − hJ)⁻¹ F(p) with J and F at the start of the step, checked on the seed's logistic example.
    let p = zoo::Logistic::SEED;
    let (y0, h) = (10.0, 0.5);
    let j = p.r - 2.0 * p.a * y0;
    let f = p.r * y0 - p.a * y0 * y0;
    let want = y0 + h * f / (1.0 - h * j);
    let got = run(&p, "linear-implicit-euler", &[y0], h, h).unwrap();
    assert!(
        (got[1][0] - want).abs() <= 1e-14 * want.abs(),
        "{} vs {want}",
        got[1][0]
    );
    // Backward Euler solves y1 = y0 + h f(y1) instead: the root −4.957 of 0.0035y² − 2y − 10 = 0 that
    // Newton reaches from y0 (hr = 3 > 1 puts both in their unstable region for this growth, hence y1 < 0).
    let be = run(&p, "implicit-euler", &[y0], h, h).unwrap()[1][0];
    let residual = be - y0 - h * (p.r * be - p.a * be * be);
    assert!(residual.abs() < 1e-9, "residual {residual}");
    assert!(
        (be - want).abs() > 0.1,
        "one linearised step is not the implicit solution: {be} vs {want}"
    );
}

#[test]
fn newton_failure_halves_the_step_and_is_counted() {
    // y' = y²: backward Euler's y1 = y0 + h y1² has no real root when 4 h y0 > 1.
    let p = FnProblem::new(1, |_t, y: &[f64], d: &mut [f64]| d[0] = y[0] * y[0]);
    let sch = Scheme::by_name("implicit-euler").unwrap();
    let none = ImplicitOptions {
        max_halvings: 0,
        ..Default::default()
    };
    let mut s = sch.solver_with_options(&p, 0.0, &[1.0], &none).unwrap();
    let e = s.step(&p, 0.5).unwrap_err();
    assert!(
        matches!(e, Error::NewtonDidNotConverge { t, h, iterations } if t == 0.0 && h == 0.5 && iterations >= 1),
        "{e:?}"
    );
    assert_eq!(
        (s.t(), s.y()[0]),
        (0.0, 1.0),
        "a failed step leaves the state alone"
    );
    assert!(s.stats().newton_failures >= 1);

    let mut s = sch.solver(&p, 0.0, &[1.0]).unwrap();
    s.step(&p, 0.5).unwrap();
    let st = *s.stats();
    assert!(st.step_halvings >= 1 && st.newton_failures >= 1, "{st:?}");
    assert_eq!(st.steps, 1);
    assert!((s.t() - 0.5).abs() < 1e-15);
    // The first sub-step needs 4 h y₀ < 1, so h ≤ 1/8: at least two halvings. Backward Euler overestimates
    // this blow-up (exact y(0.5) = 2) by O(h).
    assert!(st.step_halvings >= 2, "{st:?}");
    assert!(s.y()[0] > 2.0 && s.y()[0] < 2.5, "{}", s.y()[0]);
}

#[test]
fn singular_iteration_matrix_is_a_typed_error() {
    // y' = y with h = 1: I − hJ = 0.
    let p = FnProblem::new(1, |_t, y: &[f64], d: &mut [f64]| d[0] = y[0]);
    for name in ["implicit-euler", "linear-implicit-euler"] {
        let sch = Scheme::by_name(name).unwrap();
        let none = ImplicitOptions {
            max_halvings: 0,
            ..Default::default()
        };
        let mut s = sch.solver_with_options(&p, 0.0, &[1.0], &none).unwrap();
        assert_eq!(
            s.step(&p, 1.0).unwrap_err(),
            Error::SingularIterationMatrix { t: 0.0, h: 1.0 },
            "{name}"
        );
        // With halving allowed, two steps of 1/2 give 1/(1 − 1/2)² = 4 (both schemes, the problem is linear).
        let mut s = sch.solver(&p, 0.0, &[1.0]).unwrap();
        s.step(&p, 1.0).unwrap();
        assert!((s.y()[0] - 4.0).abs() < 1e-9, "{name}: {}", s.y()[0]);
        assert_eq!(s.stats().step_halvings, 1, "{name}");
    }
}

#[test]
fn non_finite_jacobian_names_step_time_and_component() {
    // f = (−y0, −sqrt(y1)) has ∂f₁/∂y₁ = −1/(2√y₁), infinite at y₁ = 0.
    struct P;
    impl Problem for P {
        fn dim(&self) -> usize {
            2
        }
        fn rhs(&self, _t: f64, y: &[f64], d: &mut [f64]) {
            d[0] = -y[0];
            d[1] = -y[1].abs().sqrt();
        }
        fn jacobian(&self, _t: f64, y: &[f64], j: &mut [f64]) -> bool {
            j.copy_from_slice(&[-1.0, 0.0, 0.0, -0.5 / y[1].abs().sqrt()]);
            true
        }
    }
    for name in ["implicit-euler", "linear-implicit-euler", "trapezoid"] {
        let mut s = Scheme::by_name(name)
            .unwrap()
            .solver(&P, 0.25, &[1.0, 0.0])
            .unwrap();
        assert_eq!(
            s.step(&P, 0.1).unwrap_err(),
            Error::NonFinite {
                step: 1,
                t: 0.25,
                component: 1
            },
            "{name}"
        );
    }
}

#[test]
fn jacobian_methods_are_selectable_per_solve_and_agree() {
    let e = zoo::get("van-der-pol").unwrap();
    let sch = Scheme::by_name("implicit-euler").unwrap();
    let mut finals = Vec::new();
    for m in [
        JacobianMethod::Analytic,
        JacobianMethod::FiniteDifference,
        JacobianMethod::Dual,
    ] {
        let o = ImplicitOptions {
            jacobian: m,
            ..Default::default()
        };
        let mut s = sch
            .solver_with_options(e.problem.as_ref(), 0.0, &e.y0, &o)
            .unwrap();
        let st = integrate_fixed(
            e.problem.as_ref(),
            s.as_mut(),
            &FixedOptions::new(0.5, e.t_end).unwrap(),
            |_, _| {},
        )
        .unwrap();
        eprintln!("{}: {st:?}", m.name());
        if m == JacobianMethod::Analytic {
            assert_eq!(st.jac_rhs_evals, 0);
        } else {
            assert!(st.jac_rhs_evals >= 2 * st.jac_evals);
        }
        finals.push(s.y().to_vec());
    }
    // Newton converges to the same implicit solution whichever (accurate) Jacobian drives it.
    for f in &finals[1..] {
        for k in 0..2 {
            assert!(
                (f[k] - finals[0][k]).abs() < 1e-8 * (1.0 + finals[0][k].abs()),
                "{f:?} vs {:?}",
                finals[0]
            );
        }
    }
    // Asking for what the problem cannot give is InvalidInput at construction, not a panic mid-run.
    let p = FnProblem::new(1, |_t, y: &[f64], d: &mut [f64]| d[0] = -y[0]);
    for m in [JacobianMethod::Analytic, JacobianMethod::Dual] {
        let o = ImplicitOptions {
            jacobian: m,
            ..Default::default()
        };
        for name in IMPLICIT {
            let r = Scheme::by_name(name)
                .unwrap()
                .solver_with_options(&p, 0.0, &[1.0], &o);
            assert!(
                matches!(r, Err(Error::InvalidInput { .. })),
                "{name} with {m:?}"
            );
        }
    }
}

#[test]
fn bad_options_are_invalid_input() {
    let bad = [
        ImplicitOptions {
            newton_rtol: 0.0,
            ..Default::default()
        },
        ImplicitOptions {
            newton_atol: f64::NAN,
            ..Default::default()
        },
        ImplicitOptions {
            max_newton_iterations: 0,
            ..Default::default()
        },
        ImplicitOptions {
            jacobian_refresh_rate: 1.0,
            ..Default::default()
        },
        ImplicitOptions {
            typical_scale: -1.0,
            ..Default::default()
        },
        ImplicitOptions {
            lu_step_ratio: f64::INFINITY,
            ..Default::default()
        },
    ];
    for o in bad {
        let r = ImplicitRk::with_options(stepwise_ode::schemes::implicit_euler::TABLEAU, 1, o);
        assert!(matches!(r, Err(Error::InvalidInput { .. })), "{o:?}");
    }
    // Explicit tableaux belong to ExplicitRk.
    assert!(ImplicitRk::new(stepwise_ode::schemes::rk4::TABLEAU, 1).is_err());
}

#[test]
fn registry_knows_the_implicit_schemes() {
    for name in IMPLICIT {
        let s = Scheme::by_name(name).unwrap();
        assert!(s.is_implicit(), "{name}");
        assert_eq!(s.name(), name);
        assert!(stepwise_ode::schemes::NAMES.contains(&name));
    }
    assert!(
        Scheme::by_name("implicit-midpoint")
            .unwrap()
            .is_symplectic()
    );
    assert!(!Scheme::by_name("implicit-euler").unwrap().is_symplectic());
    assert!(!Scheme::by_name("trapezoid").unwrap().is_symplectic());
    assert!(!Scheme::by_name("rk4").unwrap().is_implicit());
}

#[test]
fn robertson_conserves_mass_and_matches_the_reference() {
    let e = zoo::get("robertson").unwrap();
    let reference = e.solution_at_end();
    for (name, h, tol) in [("implicit-euler", 0.01, 2e-4), ("trapezoid", 0.01, 1e-6)] {
        let states = run(e.problem.as_ref(), name, &e.y0, h, e.t_end).unwrap();
        for y in &states {
            let mass: f64 = y.iter().sum();
            assert!((mass - 1.0).abs() < 1e-12, "{name}: mass {mass}");
        }
        let last = states.last().unwrap();
        let err = last
            .iter()
            .zip(&reference)
            .map(|(a, b)| (a - b).abs() / b.abs())
            .fold(0.0f64, f64::max);
        eprintln!("robertson {name} h = {h}: max relative error {err:.3e}");
        assert!(err < tol, "{name}: {last:?} vs {reference:?}");
    }
}

#[test]
fn implicit_euler_over_damps_the_oscillator_where_verlet_and_midpoint_do_not() {
    // q'' = −q, hω = 0.1, 1000 steps (t = 100). Energy E = (q² + v²)/2, exactly 1/2 for all t.
    let e = zoo::get("harmonic").unwrap();
    let energy = |y: &[f64]| 0.5 * (y[0] * y[0] + y[1] * y[1]);
    let h = 0.1;
    let mut finals = Vec::new();
    for name in ["implicit-euler", "trapezoid", "implicit-midpoint", "verlet"] {
        let states = run(e.problem.as_ref(), name, &e.y0, h, 100.0).unwrap();
        let (lo, hi) = states
            .iter()
            .map(|y| energy(y))
            .fold((f64::MAX, f64::MIN), |(a, b), x| (a.min(x), b.max(x)));
        let last = energy(states.last().unwrap());
        eprintln!("{name}: final energy {last:.6e}, range [{lo:.6e}, {hi:.6e}]");
        finals.push((name, last, lo, hi));
    }
    // Implicit Euler: |R(ih)|² = 1/(1 + h²) per step, so E(t) = E₀ (1 + h²)^(−N).
    let want = 0.5 * (1.0 + h * h).powi(-1000);
    assert!(
        (finals[0].1 - want).abs() < 1e-9 * want,
        "{} vs {want}",
        finals[0].1
    );
    // Trapezoid and implicit midpoint: |R(ih)| = 1 and the energy is a quadratic invariant they keep
    // (up to the Newton tolerance; the problem is linear so one iteration is exact to rounding).
    for &(name, last, lo, hi) in &finals[1..3] {
        assert!(
            (last - 0.5).abs() < 1e-12 && hi - lo < 1e-12,
            "{name}: {lo} .. {hi}"
        );
    }
    // Verlet: the energy oscillates within O(h²) but does not drift.
    let (_, last, lo, hi) = finals[3];
    assert!(
        hi - lo < h * h && (last - 0.5).abs() < h * h,
        "verlet: {lo} .. {hi}"
    );
}

#[test]
fn robertson_reference_is_confirmed_by_richardson_extrapolation() {
    // Independent of SciPy: trapezoid at h and h/2, extrapolated (4 y_{h/2} − y_h)/3 to order ≥ 3.
    let e = zoo::get("robertson").unwrap();
    let reference = e.solution_at_end();
    // y₂ is about 1e-5: the Newton tolerance must be absolute-tight for it to carry ten digits.
    let o = ImplicitOptions {
        newton_atol: 1e-20,
        ..Default::default()
    };
    let sch = Scheme::by_name("trapezoid").unwrap();
    let at = |h: f64| {
        let mut s = sch
            .solver_with_options(e.problem.as_ref(), 0.0, &e.y0, &o)
            .unwrap();
        let opts = FixedOptions::new(h, e.t_end).unwrap();
        integrate_fixed(e.problem.as_ref(), s.as_mut(), &opts, |_, _| {}).unwrap();
        s.y().to_vec()
    };
    let (a, b) = (at(0.0025), at(0.00125));
    let mut worst = 0.0f64;
    for k in 0..3 {
        let x = (4.0 * b[k] - a[k]) / 3.0;
        let d = (x - reference[k]).abs() / reference[k].abs();
        eprintln!("component {k}: {d:.3e}");
        worst = worst.max(d);
    }
    eprintln!(
        "robertson: Richardson-extrapolated trapezoid vs reference, max relative difference {worst:.3e}"
    );
    assert!(worst < 1e-9, "{worst:e}");
}
