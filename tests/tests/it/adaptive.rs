//! The embedded pairs: observed orders of their solutions and embedded solutions at fixed steps, tableau
//! consistency and order conditions, dense-output orders, tolerance proportionality, and Hairer's DOPRI5
//! and DOP853 step counts on the Arenstorf orbit (pinned, and compared with SciPy 1.17.1 run here).

use stepwise_ode::controller::{ControllerParams, Tolerances};
use stepwise_ode::driver_adaptive::adaptive_solver;
use stepwise_ode::order_conditions::satisfied_order;
use stepwise_ode::schemes::EMBEDDED_NAMES;
use stepwise_ode::solver::{AdaptiveRk, AdaptiveStepper, Attempt, Method, Stepper};
use stepwise_ode::tableau_embedded::{EmbeddedTableau, ErrorEstimate};
use stepwise_ode::{AdaptiveOptions, ButcherTableau, Problem, Scheme, integrate_adaptive, zoo};
use stepwise_tests::{Case, Pendulum, check_order_of, format_study, loglog_slope, max_diff};

fn pair(name: &str) -> EmbeddedTableau {
    Scheme::by_name(name).unwrap().embedded().unwrap().clone()
}

/// DOP853's 3rd-order solution b̃ as a tableau of its own.
fn dop853_third_order() -> ButcherTableau {
    let p = pair("dop853");
    let ErrorEstimate::Blended { b_tilde, order } = p.error else {
        panic!("dop853 has a blended estimate")
    };
    let mut t = p.method.clone();
    t.name = "dop853-third".into();
    t.order = order;
    t.b = b_tilde.to_vec().into();
    t
}

fn pendulum_case(p: &Pendulum) -> Case<'_> {
    let r = p.from_rest(0.0, 2.0, 10.0);
    Case::from((p, 0.0, &[2.0, 0.0][..], 10.0, &r[..]))
}

/// Global orders at fixed steps, each on a nonlinear problem and step range where the leading error term
/// dominates (found by scanning; run with `--nocapture` for the tables). DOPRI5's and Tsitouras' embedded
/// solutions have tiny leading constants, so the scalar u' = sin u shows them best.
#[test]
fn fixed_step_orders_of_solutions_and_embedded_solutions() {
    let sine = zoo::get("sine").unwrap();
    let lorenz = zoo::get("lorenz").unwrap();
    let pend = Pendulum { omega2: 1.0 };
    let kep = zoo::Kepler { e: 0.2 };
    let (k0, k1) = (kep.state_at(0.0), kep.state_at(20.0));
    let kepler = Case::from((&kep, 0.0, &k0[..], 20.0, &k1[..]));
    let third = dop853_third_order();
    let rows: Vec<(Case<'_>, Scheme, f64, f64, usize)> = vec![
        (
            Case::from(&sine),
            Scheme::Embedded(pair("bs3")),
            3.0,
            0.1,
            5,
        ),
        (
            Case::from(&sine),
            Scheme::ExplicitRk(pair("bs3").embedded_method()),
            2.0,
            0.1,
            5,
        ),
        (
            pendulum_case(&pend),
            Scheme::Embedded(pair("dopri5")),
            5.0,
            0.05,
            4,
        ),
        (
            Case::from(&sine),
            Scheme::ExplicitRk(pair("dopri5").embedded_method()),
            4.0,
            0.1,
            5,
        ),
        (
            Case::from(&lorenz),
            Scheme::Embedded(pair("tsit5")),
            5.0,
            0.05,
            5,
        ),
        (
            Case::from(&sine),
            Scheme::ExplicitRk(pair("tsit5").embedded_method()),
            4.0,
            0.1,
            5,
        ),
        (
            Case::from(&sine),
            Scheme::ExplicitRk(pair("dop853").embedded_method()),
            5.0,
            0.2,
            5,
        ),
        (Case::from(&sine), Scheme::ExplicitRk(third), 3.0, 0.1, 5),
    ];
    for (case, scheme, p, h, levels) in &rows {
        check_order_of(case, scheme, *p, *h, *levels);
    }
    // Verner's 7(6): the solution on Kepler (e = 0.2, observed 6.91), the embedded one on u' = sin u.
    check_order_of(&kepler, &Scheme::Embedded(pair("vern7")), 7.0, 0.4, 4);
    check_order_of(
        &Case::from(&sine),
        &Scheme::ExplicitRk(pair("vern7").embedded_method()),
        6.0,
        0.2,
        4,
    );
    // DOP853's 8th order. On a nonlinear problem its 9th-order term is large, and between it and the
    // round-off floor lies barely one halving, so no step range shows the slope within ±0.1: on Kepler
    // (e = 0.2, 20 time units) the fit is checked within [7.8, 8.9] (observed 8.74). On the damped
    // oscillator over 100 time units the leading term dominates from h = 1 to 1/8 (errors 2.8e-10 …
    // 1.7e-17, relative to a solution that decays), and the slope is held to ±0.1 (observed 7.99).
    let sch = Scheme::Embedded(pair("dop853"));
    let damped = zoo::get("damped").unwrap();
    let t_long = 10.0 * damped.t_end;
    let mut exact = vec![0.0; damped.y0.len()];
    assert!(
        damped
            .problem
            .exact(damped.t0, &damped.y0, t_long, &mut exact)
    );
    let s = stepwise_ode::convergence_study(
        damped.problem.as_ref(),
        &sch,
        damped.t0,
        &damped.y0,
        t_long,
        &exact,
        1.0,
        4,
    )
    .unwrap();
    let p = s.observed_order.unwrap_or(0.0);
    assert!(
        (7.9..=8.1).contains(&p) && s.points.iter().filter(|x| x.used).count() >= 3,
        "dop853 on the damped oscillator: {}",
        format_study(&s)
    );
    let s = stepwise_ode::convergence_study(
        kepler.problem,
        &sch,
        kepler.t0,
        &kepler.y0,
        kepler.t_end,
        &kepler.reference,
        0.4,
        4,
    )
    .unwrap();
    let p = s.observed_order.unwrap_or(0.0);
    assert!((7.8..=8.9).contains(&p), "dop853: {}", format_study(&s));
}

/// The order conditions (Butcher trees) give exactly the stated orders: solution, embedded solution, and
/// DOP853's third-order weights; every pair passes its own consistency check.
#[test]
fn tableau_consistency_and_order_conditions() {
    for name in EMBEDDED_NAMES {
        let p = pair(name);
        p.check().unwrap_or_else(|e| panic!("{name}: {e}"));
        let s = p.stages();
        let a: Vec<f64> = (0..s * s).map(|k| p.method.a(k / s, k % s)).collect();
        let got = satisfied_order(&a, &p.method.b, 1.0, 9, 1e-12);
        assert_eq!(got, p.method.order, "{name}: order conditions of b");
        let got = satisfied_order(&a, &p.b_hat, 1.0, 9, 1e-12);
        assert_eq!(got, p.embedded_order, "{name}: order conditions of b̂");
        let sum_diff: f64 = p
            .method
            .b
            .iter()
            .zip(p.b_hat.iter())
            .map(|(b, bh)| b - bh)
            .sum();
        assert!(sum_diff.abs() < 1e-14, "{name}: Σ(b − b̂) = {sum_diff}");
        if p.fsal {
            assert!(
                (0..s).all(|j| p.method.a(s - 1, j) == p.method.b[j]),
                "{name}: FSAL row"
            );
        }
    }
    let t = dop853_third_order();
    let s = t.stages;
    let a: Vec<f64> = (0..s * s).map(|k| t.a(k / s, k % s)).collect();
    assert_eq!(satisfied_order(&a, &t.b, 1.0, 6, 1e-12), 3);
    // The check can fail: a perturbed embedded weight is caught.
    let mut bad = pair("dopri5");
    let mut bh = bad.b_hat.to_vec();
    bh[0] += 1e-6;
    bad.b_hat = bh.into();
    assert!(bad.check().is_err());
}

/// One step of `h` from (0, y0) and the interpolant's largest error at θ = 1/4, 1/2, 3/4 against `exact`.
fn dense_error(
    p: &dyn Problem,
    tab: &EmbeddedTableau,
    y0: &[f64],
    h: f64,
    exact: &dyn Fn(f64) -> Vec<f64>,
) -> (f64, u64) {
    let mut s = AdaptiveRk::new(tab.clone(), y0.len()).unwrap();
    Method::<dyn Problem>::reset(&mut s, p, 0.0, y0).unwrap();
    Stepper::<dyn Problem>::step(&mut s, p, h).unwrap();
    let before = Method::<dyn Problem>::stats(&s).rhs_evals;
    AdaptiveStepper::<dyn Problem>::prepare_dense(&mut s, p).unwrap();
    let extra = Method::<dyn Problem>::stats(&s).rhs_evals - before;
    let mut out = vec![0.0; y0.len()];
    let mut err = 0.0f64;
    for theta in [0.25, 0.5, 0.75] {
        AdaptiveStepper::<dyn Problem>::dense(&s).eval_into(theta * h, &mut out);
        err = err.max(max_diff(&out, &exact(theta * h)));
    }
    (err, extra)
}

/// Dense output: the local interpolation error is O(h^(q+1)) with q = 4 (DOPRI5, Tsit5), 7 (DOP853), 3
/// (cubic Hermite for BS3), measured over one step of a nonlinear problem from its exact state. DOP853's
/// extension costs exactly 3 extra evaluations (plus f(t + h, y₁), which a fixed step leaves out and the
/// adaptive loop evaluates anyway); DOPRI5's and Tsit5's are free.
#[test]
fn dense_output_converges_at_its_stated_order() {
    let pend = Pendulum { omega2: 1.0 };
    let exact = |t: f64| pend.from_rest(0.0, 2.0, t).to_vec();
    for (name, q, hs, extra_evals) in [
        ("bs3", 3, [0.4, 0.2, 0.1, 0.05], 1),
        ("dopri5", 4, [0.4, 0.2, 0.1, 0.05], 0),
        ("tsit5", 4, [0.4, 0.2, 0.1, 0.05], 0),
        ("dop853", 7, [1.6, 0.8, 0.4, 0.2], 4),
        ("vern7", 3, [0.4, 0.2, 0.1, 0.05], 1),
    ] {
        let tab = pair(name);
        assert_eq!(tab.dense.order, q, "{name}");
        let mut errs = Vec::new();
        for h in hs {
            let (e, extra) = dense_error(&pend, &tab, &[2.0, 0.0], h, &exact);
            // Non-FSAL DOP853 at fixed steps also needs f(t + h, y₁); BS3's Hermite likewise is free in the
            // FSAL adaptive loop but here f at the end is already known: FSAL.
            let expect = if tab.fsal { 0 } else { extra_evals };
            assert_eq!(
                extra, expect,
                "{name}: extra RHS evaluations for dense output"
            );
            errs.push(e);
        }
        let slope = loglog_slope(&hs, &errs);
        assert!(
            (slope - (q as f64 + 1.0)).abs() <= 0.25,
            "{name}: dense output error slope {slope:.3}, expected {} (errors {errs:?})",
            q + 1
        );
    }
}

/// Adaptive DOP853 evaluates its 3 dense stages only when dense output is asked for (t_eval): 12 evaluations
/// per accepted step, 11 per rejected one, + 3 per step that contains an output time.
#[test]
fn dop853_dense_stages_only_when_asked() {
    let p = zoo::Arenstorf::HAIRER;
    let run = |t_eval: Vec<f64>| {
        let sch = Scheme::by_name("dop853").unwrap();
        let mut s = adaptive_solver(&sch, &p, 0.0, &zoo::Arenstorf::Y0, None).unwrap();
        let o = AdaptiveOptions::hairer(1e-7, Some(1e-4))
            .unwrap()
            .with_t_eval(t_eval);
        integrate_adaptive(&p, &mut s, zoo::Arenstorf::PERIOD, &o, |_| {})
            .unwrap()
            .stats
    };
    let plain = run(vec![]);
    assert_eq!(plain.rhs_evals, 1 + 12 * plain.steps + 11 * plain.rejected);
    // One output time: one step gets the 3 extra stages; the steps themselves do not change.
    let one = run(vec![1.0]);
    assert_eq!((one.steps, one.rejected), (plain.steps, plain.rejected));
    assert_eq!(one.rhs_evals, plain.rhs_evals + 3);
}

/// Final-time error of an adaptive run with rtol = atol = tol, to the entry's end or to `t_end` (Kepler,
/// whose exact solution is known at every time).
fn adaptive_error(name: &str, e: &zoo::ZooEntry, tol: f64, t_end: Option<f64>) -> f64 {
    let sch = Scheme::by_name(name).unwrap();
    let mut s = adaptive_solver(&sch, e.problem.as_ref(), e.t0, &e.y0, None).unwrap();
    let o = AdaptiveOptions::new(tol, tol).unwrap();
    let (t_end, exact) = match t_end {
        Some(t) => {
            assert_eq!(
                e.name, "kepler",
                "exact solution at any time only for the zoo's Kepler"
            );
            (t, zoo::Kepler { e: 0.5 }.state_at(t).to_vec())
        }
        None => (e.t_end, e.solution_at_end()),
    };
    integrate_adaptive(e.problem.as_ref(), &mut s, t_end, &o, |_| {}).unwrap();
    max_diff(Method::<dyn Problem>::y(&s), &exact)
}

/// Tolerance proportionality: over rtol = atol = 1e-4 … 1e-10 the final error falls like the tolerance
/// (slope of log error against log tolerance in [0.8, 1.2]) on Arenstorf and Kepler. The tolerances are
/// half decades (13 points) rather than decades (7): the end-point error of Arenstorf's orbit is a sum of
/// errors made at close approaches that partly cancel, so one point can move a 7-point fit by 0.06 (Tsit5:
/// 1.21 with decades, 1.15 with half decades). One case misses the band and is held to [0.7, 1.3]: DOP853
/// on Kepler (0.77), whose 7–24-step runs to t = 5 end before its I controller (exponent 1/8, as dop853.f
/// and OrdinaryDiffEq's DP8) has grown the step to the error target; dop853.f's own loop gives the same
/// points (`dop853_on_kepler_matches_scipys_translation`). Over four periods (34–140 steps) the same pair
/// meets the band, which the test also checks. Run with `--nocapture` for the points.
#[test]
fn tolerance_proportionality_on_arenstorf_and_kepler() {
    let tols: Vec<f64> = (8..=20).map(|k| 10f64.powf(-f64::from(k) / 2.0)).collect();
    let mut report = String::new();
    let mut bad = Vec::new();
    let four_periods = 4.0 * std::f64::consts::TAU;
    let cases = [
        ("arenstorf", None),
        ("kepler", None),
        ("kepler", Some(four_periods)),
    ];
    for (prob, t_end) in cases {
        let e = zoo::get(prob).unwrap();
        let names: &[&str] = if t_end.is_some() {
            &["dop853"]
        } else {
            EMBEDDED_NAMES
        };
        for name in names {
            let errs: Vec<f64> = tols
                .iter()
                .map(|&t| adaptive_error(name, &e, t, t_end))
                .collect();
            let slope = loglog_slope(&tols, &errs);
            let span = t_end.unwrap_or(e.t_end);
            report += &format!(
                "{prob} to t = {span:.2} {name}: slope {slope:.3}, errors {:?}\n",
                errs.iter().map(|x| format!("{x:.2e}")).collect::<Vec<_>>()
            );
            let band = match (prob, *name, t_end) {
                ("kepler", "dop853", None) => 0.7..=1.3,
                _ => 0.8..=1.2,
            };
            if !band.contains(&slope) {
                bad.push(format!("{prob} {name} {span:.2}"));
            }
        }
    }
    println!("{report}");
    assert!(
        bad.is_empty(),
        "slope outside its band for {bad:?}\n{report}"
    );
}

/// Hairer's loop (dopri5.f / dop853.f) driven by hand, with a chosen rule for the step after a rejection:
/// returns (attempts, accepted, rejected, RHS evaluations).
fn hairer_loop(
    tab: EmbeddedTableau,
    params: ControllerParams,
    h0: f64,
    after_reject: impl Fn(f64, f64) -> f64,
) -> (u64, u64, u64, u64) {
    let p = zoo::Arenstorf::HAIRER;
    let mut s = AdaptiveRk::with_controller(tab, 4, params).unwrap();
    Method::reset(&mut s, &p, 0.0, &zoo::Arenstorf::Y0).unwrap();
    let tol = Tolerances {
        rtol: 1e-7.into(),
        atol: 1e-7.into(),
    };
    let t_end = zoo::Arenstorf::PERIOD;
    let mut h = h0;
    let mut attempts = 0;
    loop {
        let t = Method::<zoo::Arenstorf>::t(&s);
        let mut last = false;
        if t + 1.01 * h - t_end > 0.0 {
            h = t_end - t;
            last = true;
        }
        attempts += 1;
        match s.attempt(&p, h, &tol, t_end).unwrap() {
            Attempt::Accepted { h_next, .. } => {
                if last {
                    break;
                }
                h = h_next;
            }
            Attempt::Rejected { h: hr, h_next, .. } => h = after_reject(hr, h_next),
        }
    }
    let st = Method::<zoo::Arenstorf>::stats(&s);
    (attempts, st.steps, st.rejected, st.rhs_evals)
}

/// Hairer's DOPRI5 on the Arenstorf orbit, one period, rtol = atol = 1e-7: with h0 = 1e-4, 238 steps of
/// which 217 accepted and 21 rejected, and 1429 evaluations of f (dopri5.f reports NFCN = 1430 because it
/// adds 2 for the start whether or not HINIT ran); with the automatic initial step 240 steps (216 accepted,
/// 24 rejected) and 1442 evaluations. SciPy 1.17.1's `ode(...).set_integrator('dopri5')`, run here, called f
/// 1429 and 1442 times and accepted 217 and 216 steps: the same. Pinned as a snapshot.
#[test]
fn hairer_dopri5_counts_on_arenstorf() {
    let p = zoo::Arenstorf::HAIRER;
    let counts = |h0: Option<f64>| {
        let sch = Scheme::by_name("dopri5").unwrap();
        let mut s = adaptive_solver(&sch, &p, 0.0, &zoo::Arenstorf::Y0, None).unwrap();
        let o = AdaptiveOptions::hairer(1e-7, h0).unwrap();
        let st = integrate_adaptive(&p, &mut s, zoo::Arenstorf::PERIOD, &o, |_| {})
            .unwrap()
            .stats;
        (st.steps + st.rejected, st.steps, st.rejected, st.rhs_evals)
    };
    assert_eq!(counts(Some(1e-4)), (238, 217, 21, 1429));
    assert_eq!(counts(None), (240, 216, 24, 1442));
    // The hand-driven loop (Hairer's rule after a rejection) agrees with the driver.
    let hand = hairer_loop(
        pair("dopri5"),
        ControllerParams::DOPRI5,
        1e-4,
        |_, h_next| h_next,
    );
    assert_eq!(hand, (238, 217, 21, 1429));
}

/// DOP853 on the same problem: our counts (dop853.f's rules) are pinned. SciPy 1.17.1's `dop853` gives other
/// counts (126 accepted, 1909 evaluations with h0 = 1e-4) because its C translation of dop853.f computes the
/// step after a rejection as h / min(1/FAC1, 1/FAC1/SAFE), i.e. always h·FAC1, instead of
/// h / min(1/FAC1, err^(1/8)/SAFE), and SciPy passes FAC1 = 0.3 (dfactor) instead of dop853.f's 0.333.
/// Reproducing those two differences in a hand-driven loop gives SciPy's counts exactly, which checks our
/// DOP853 stages and error estimate against an independent implementation.
#[test]
fn dop853_counts_on_arenstorf_and_scipys_translation() {
    let p = zoo::Arenstorf::HAIRER;
    let counts = |h0: Option<f64>| {
        let sch = Scheme::by_name("dop853").unwrap();
        let mut s = adaptive_solver(&sch, &p, 0.0, &zoo::Arenstorf::Y0, None).unwrap();
        let o = AdaptiveOptions::hairer(1e-7, h0).unwrap();
        let st = integrate_adaptive(&p, &mut s, zoo::Arenstorf::PERIOD, &o, |_| {})
            .unwrap()
            .stats;
        (st.steps + st.rejected, st.steps, st.rejected, st.rhs_evals)
    };
    assert_eq!(counts(Some(1e-4)), (115, 85, 30, 1351));
    assert_eq!(counts(None), (116, 83, 33, 1361));
    let scipy = ControllerParams {
        ratio_min: 0.3,
        ..ControllerParams::DOP853
    };
    let (attempts, accepted, _, evals) = hairer_loop(pair("dop853"), scipy, 1e-4, |h, _| 0.3 * h);
    assert_eq!((accepted, evals), (126, 1909), "attempts {attempts}");
}

/// DOP853 from HINIT's first step on (t0 = 0, y0) to t_end with a chosen rule for the step after a
/// rejection (dop853.f's loop otherwise): (accepted, RHS evaluations, final state).
fn dop853_from_hinit<P: Problem>(
    p: &P,
    y0: &[f64],
    t_end: f64,
    tol: f64,
    params: ControllerParams,
    after_reject: impl Fn(f64, f64) -> f64,
) -> (u64, u64, Vec<f64>) {
    let mut s = AdaptiveRk::with_controller(pair("dop853"), y0.len(), params).unwrap();
    Method::reset(&mut s, p, 0.0, y0).unwrap();
    let tol = Tolerances {
        rtol: tol.into(),
        atol: tol.into(),
    };
    let mut h = s.initial_step(p, &tol, t_end);
    loop {
        let t = Method::<P>::t(&s);
        let mut last = false;
        if t + 1.01 * h - t_end > 0.0 {
            h = t_end - t;
            last = true;
        }
        match s.attempt(p, h, &tol, t_end).unwrap() {
            Attempt::Accepted { h_next, .. } => {
                if last {
                    break;
                }
                h = h_next;
            }
            Attempt::Rejected { h: hr, h_next, .. } => h = after_reject(hr, h_next),
        }
    }
    let st = Method::<P>::stats(&s);
    (st.steps, st.rhs_evals, Method::<P>::y(&s).to_vec())
}

/// DOP853 on Kepler (e = 0.5, t = 5) against SciPy 1.17.1's `ode(f).set_integrator('dop853', rtol=tol,
/// atol=tol, first_step=0, dfactor=0.333)` (its C translation of dop853.f, run here over the 13
/// half-decade tolerances of the proportionality test; script in docs/adaptive.md). SciPy's translation
/// differs from dop853.f in one line: after a rejection it shrinks h by FAC1 instead of by
/// min(1/FAC1, err^(1/8)/0.9)⁻¹. Driven with that rule, ours takes SciPy's accepted steps and evaluations
/// at every tolerance and ends within 1 % of its error; with dop853.f's rule (ours) the points differ only
/// from the first rejection on (1e-6). So SciPy's slope (0.805 here) and ours (0.77) differ by the
/// rejection rule, not by the stages, the error estimate, HINIT or the last step.
#[test]
fn dop853_on_kepler_matches_scipys_translation() {
    let k = zoo::Kepler { e: 0.5 };
    let (y0, y5) = (k.state_at(0.0), k.state_at(5.0));
    let tols: Vec<f64> = (8..=20).map(|i| 10f64.powf(-f64::from(i) / 2.0)).collect();
    // SciPy: accepted steps, f calls and the max-norm error at t = 5.
    let scipy: [(u64, u64, f64); 13] = [
        (7, 86, 6.52e-5),
        (7, 86, 2.26e-5),
        (8, 98, 8.98e-6),
        (9, 110, 3.55e-6),
        (11, 145, 1.63e-6),
        (12, 157, 5.86e-7),
        (13, 169, 1.62e-7),
        (16, 216, 1.15e-7),
        (19, 263, 1.63e-8),
        (19, 252, 3.81e-8),
        (21, 276, 9.41e-9),
        (28, 393, 1.82e-9),
        (32, 452, 5.81e-10),
    ];
    let fac1 = ControllerParams::DOP853.ratio_min;
    let (mut ours, mut emulated) = (Vec::new(), Vec::new());
    for (&tol, &(acc, evals, err)) in tols.iter().zip(&scipy) {
        let (a, n, y) =
            dop853_from_hinit(&k, &y0, 5.0, tol, ControllerParams::DOP853, |h, _| fac1 * h);
        let e = max_diff(&y, &y5);
        assert_eq!((a, n), (acc, evals), "tol {tol:.0e}");
        assert!(
            (e / err - 1.0).abs() < 0.01,
            "tol {tol:.0e}: {e:.3e} vs SciPy's {err:.2e}"
        );
        emulated.push(e);
        let (_, _, y) = dop853_from_hinit(&k, &y0, 5.0, tol, ControllerParams::DOP853, |_, hn| hn);
        ours.push(max_diff(&y, &y5));
    }
    let (s_ours, s_scipy) = (loglog_slope(&tols, &ours), loglog_slope(&tols, &emulated));
    println!(
        "DOP853 Kepler t = 5: slope {s_ours:.3} (dop853.f's rejection rule), {s_scipy:.3} (SciPy's)"
    );
    assert!(
        (s_scipy - 0.805).abs() < 0.005,
        "SciPy-rule slope {s_scipy}"
    );
    assert!(
        (s_ours - 0.772).abs() < 0.005,
        "dop853.f-rule slope {s_ours}"
    );
}
