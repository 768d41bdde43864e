//! Observed orders of convergence of every built-in scheme, on nonlinear problems (linear ones let
//! high-order methods superconverge), and the local (one-step) orders the seed's O(h²), O(h³) refer to.
//!
//! Each row of a table is (problem, scheme, h_max, levels). The h ranges were chosen so that every level
//! lies in the harness's asymptotic window [1e3·ε·max|y|, 1e-3]: run with `--nocapture` to see the tables.

use stepwise_ode::schemes::{Family, NAMES};
use stepwise_ode::{ButcherTableau, Problem, Scheme, zoo};
use stepwise_tests::{
    Case, Pendulum, check_order, check_order_of, format_study, loglog_slope, max_diff, one_step,
};

/// (zoo problem, scheme, h_max, levels).
const ZOO_ROWS: &[(&str, &str, f64, usize)] = &[
    // u' = sin u, u0 = 1, to t = 2.
    ("sine", "euler", 6.25e-3, 4),
    ("sine", "midpoint", 0.05, 5),
    ("sine", "heun", 0.05, 5),
    ("sine", "ralston", 0.05, 5),
    ("sine", "rk3", 0.05, 5),
    ("sine", "rk4", 0.1, 5),
    ("sine", "rk38", 0.1, 5),
    // The seed's Riccati equation p' = t²p − 3p² + 7, to t = 2.
    ("riccati", "euler", 0.0125, 4),
    ("riccati", "midpoint", 0.0125, 5),
    ("riccati", "heun", 0.0125, 5),
    ("riccati", "ralston", 0.0125, 5),
    ("riccati", "rk3", 0.0125, 5),
    ("riccati", "rk4", 0.0125, 4),
    ("riccati", "rk38", 0.0125, 4),
    // The seed's logistic equation: |y| grows to 857, so Euler needs small steps to enter the window.
    ("logistic", "euler", 0.05 / 256.0, 4),
    ("logistic", "midpoint", 3.125e-3, 5),
    ("logistic", "heun", 3.125e-3, 5),
    ("logistic", "ralston", 3.125e-3, 5),
    ("logistic", "rk3", 6.25e-3, 5),
    ("logistic", "rk4", 0.0125, 4),
    ("logistic", "rk38", 0.0125, 4),
    // Lorenz to t = 2: chaotic, so Euler's error constant is large (6.6M steps at the finest level).
    ("lorenz", "euler", 0.01 / 8192.0, 3),
    ("lorenz", "midpoint", 6.25e-4, 5),
    ("lorenz", "heun", 6.25e-4, 5),
    ("lorenz", "ralston", 6.25e-4, 5),
    ("lorenz", "rk3", 1.25e-3, 5),
    ("lorenz", "rk4", 2.5e-3, 4),
    ("lorenz", "rk38", 2.5e-3, 4),
    // Kepler, e = 0.5, to t = 5: the Verlet family (and RK schemes on its first-order form).
    ("kepler", "verlet", 6.25e-3, 5),
    ("kepler", "velocity-verlet", 6.25e-3, 5),
    ("kepler", "leapfrog", 6.25e-3, 5),
    ("kepler", "symplectic-euler", 0.05 / 128.0, 3),
    ("kepler", "yoshida4", 0.025, 6),
    ("kepler", "midpoint", 6.25e-3, 5),
    ("kepler", "rk3", 6.25e-3, 5),
    ("kepler", "rk4", 0.025, 5),
];

/// The pendulum q'' = −sin q released from rest at q = 2 (a large, strongly nonlinear swing), to t = 10,
/// against its exact Jacobi-elliptic solution: (scheme, h_max, levels).
const PENDULUM_ROWS: &[(&str, f64, usize)] = &[
    ("verlet", 0.025, 5),
    ("velocity-verlet", 0.025, 5),
    ("leapfrog", 0.025, 5),
    ("symplectic-euler", 0.05 / 64.0, 3),
    ("yoshida4", 0.1, 5),
    ("rk4", 0.0125, 3),
];

fn run_rows(problem: &str) {
    let e = zoo::get(problem).unwrap();
    for &(p, scheme, h_max, levels) in ZOO_ROWS.iter().filter(|r| r.0 == problem) {
        let study = check_order(&e, scheme, h_max, levels);
        println!("{p}: {}", format_study(&study));
        assert!(
            study.points.iter().all(|pt| pt.used),
            "{p}/{scheme}: every level should be in the window"
        );
    }
}

#[test]
fn sine() {
    run_rows("sine");
}

#[test]
fn riccati() {
    run_rows("riccati");
}

#[test]
fn logistic() {
    run_rows("logistic");
}

#[test]
fn lorenz() {
    run_rows("lorenz");
}

#[test]
fn kepler() {
    run_rows("kepler");
}

#[test]
fn pendulum() {
    let p = Pendulum { omega2: 1.0 };
    let y0 = [2.0, 0.0];
    let mut reference = [0.0; 2];
    assert!(p.exact(0.0, &y0, 10.0, &mut reference));
    for &(scheme, h_max, levels) in PENDULUM_ROWS {
        let study = check_order(
            (&p, 0.0, &y0[..], 10.0, &reference[..]),
            scheme,
            h_max,
            levels,
        );
        println!("pendulum: {}", format_study(&study));
        assert!(
            study.points.iter().all(|pt| pt.used),
            "pendulum/{scheme}: every level should be in the window"
        );
    }
}

/// The exact pendulum solution used as the reference is itself checked: it conserves the energy and it
/// agrees with a fine RK4 solution (whose own order the tests above pin).
#[test]
fn pendulum_reference_is_exact() {
    let p = Pendulum { omega2: 1.0 };
    let y0 = [2.0, 0.0];
    let e0 = p.energy(&y0);
    for i in 0..=40 {
        let t = 0.25 * i as f64;
        let y = p.from_rest(0.0, 2.0, t);
        assert!(
            (p.energy(&y) - e0).abs() < 1e-13,
            "energy at t = {t}: {}",
            p.energy(&y) - e0
        );
    }
    let fine =
        stepwise_tests::n_steps(&p, &Scheme::by_name("rk4").unwrap(), 0.0, &y0, 1e-3, 10_000);
    let exact = p.from_rest(0.0, 2.0, 10.0);
    assert!(
        max_diff(&fine, &exact) < 1e-11,
        "RK4 h = 1e-3 vs exact: {}",
        max_diff(&fine, &exact)
    );
}

/// The fixed-step explicit core: every registered scheme run by the generic explicit RK loop over a plain
/// tableau or by the Verlet-family loops. (Implicit schemes and the embedded pairs have their own order
/// tests beside their solvers' tests.)
fn core_schemes() -> Vec<&'static str> {
    NAMES
        .iter()
        .copied()
        .filter(|n| {
            matches!(
                Scheme::by_name(n).unwrap(),
                Scheme::ExplicitRk(_)
                    | Scheme::Verlet
                    | Scheme::VelocityVerlet
                    | Scheme::Splitting(_)
            )
        })
        .collect()
}

/// Every core scheme has at least one row on a nonlinear problem, so adding an explicit tableau or a
/// splitting to the registry without pinning its order fails here.
#[test]
fn every_scheme_is_covered() {
    let core = core_schemes();
    for name in [
        "euler",
        "midpoint",
        "heun",
        "ralston",
        "rk3",
        "rk4",
        "rk38",
        "verlet",
        "velocity-verlet",
        "leapfrog",
        "symplectic-euler",
        "yoshida4",
    ] {
        assert!(
            core.contains(&name),
            "{name} is missing from the registry's explicit core"
        );
    }
    for name in &core {
        let covered =
            ZOO_ROWS.iter().any(|r| r.1 == *name) || PENDULUM_ROWS.iter().any(|r| r.0 == *name);
        assert!(covered, "scheme {name} has no convergence-order row");
    }
}

/// The test can fail: a tableau with one coefficient broken (kept row-consistent so `ButcherTableau::new`
/// accepts it) no longer shows its order on the same problem and step range.
#[test]
fn broken_coefficients_are_detected() {
    let e = zoo::get("sine").unwrap();
    let case = Case::from(&e);
    for name in core_schemes() {
        let Scheme::ExplicitRk(t) = Scheme::by_name(name).unwrap() else {
            continue;
        };
        let (h_max, levels) = ZOO_ROWS
            .iter()
            .find(|r| r.0 == "sine" && r.1 == name)
            .map(|r| (r.2, r.3))
            .unwrap();
        let s = t.stages;
        // Break the weights: move 0.01 of weight from the last stage to the first (Σ b stays 1). Euler has
        // one stage, and Σ b = 1 forces its only consistent tableau to be itself.
        if s == 1 {
            continue;
        }
        let a: Vec<Vec<f64>> = (0..s)
            .map(|i| (0..s).map(|j| t.a(i, j)).collect())
            .collect();
        let mut b = t.b.to_vec();
        b[0] += 0.01;
        b[s - 1] -= 0.01;
        let broken =
            ButcherTableau::new(format!("{name}-broken"), t.order, a, b, t.c.to_vec()).unwrap();
        let study = stepwise_ode::convergence_study(
            case.problem,
            &Scheme::ExplicitRk(broken),
            case.t0,
            &case.y0,
            case.t_end,
            &case.reference,
            h_max,
            levels,
        )
        .unwrap();
        let ok = study
            .observed_order
            .is_some_and(|p| (p - t.order as f64).abs() <= 0.1);
        assert!(
            !ok,
            "{name} with broken weights still looks like order {}:\n{}",
            t.order,
            format_study(&study)
        );
    }
}

/// A tableau perturbed in a stage coefficient (a₂₁ and c₂ together) also loses its order: the helper
/// accepts the method only at the order it actually has.
#[test]
fn broken_stage_coefficient_is_detected() {
    let e = zoo::get("sine").unwrap();
    let case = Case::from(&e);
    let Scheme::ExplicitRk(t) = Scheme::by_name("rk4").unwrap() else {
        unreachable!()
    };
    let s = t.stages;
    let mut a: Vec<Vec<f64>> = (0..s)
        .map(|i| (0..s).map(|j| t.a(i, j)).collect())
        .collect();
    let mut c = t.c.to_vec();
    a[1][0] += 0.01;
    c[1] += 0.01;
    let broken =
        Scheme::ExplicitRk(ButcherTableau::new("rk4-broken", 4, a, t.b.to_vec(), c).unwrap());
    // Σ b c = 1/2 + 0.01/3 ≠ 1/2: the method is first order.
    check_order_of(&case, &broken, 1.0, 6.25e-3, 4);
}

/// The seed's "Euler O(h²)" and "midpoint O(h³)" are one-step (local) errors: measured here, every scheme's
/// one-step error has order p + 1, while its global error (the tables above) has order p.
#[test]
fn local_errors_have_order_p_plus_one() {
    let sine = zoo::Sine;
    let kepler_entry = zoo::get("kepler").unwrap();
    let kepler = kepler_entry.problem.as_ref();
    for name in core_schemes() {
        let scheme = Scheme::by_name(name).unwrap();
        let p = scheme.order() as f64;
        // Start-points away from special points of the error functions; steps in the asymptotic range.
        let (problem, t0, y0): (&dyn Problem, f64, Vec<f64>) = if scheme.family() == Family::Verlet
        {
            (kepler, 1.0, kepler_entry_state(1.0))
        } else {
            (&sine, 0.0, vec![1.0])
        };
        // Fourth-order one-step errors reach rounding (1e-16) near h = 0.005: start them higher.
        let (h0, count) = if p >= 4.0 { (0.1, 4) } else { (0.02, 5) };
        let hs: Vec<f64> = (0..count).map(|k| h0 / 2f64.powi(k)).collect();
        let errs: Vec<f64> = hs
            .iter()
            .map(|&h| {
                let mut exact = vec![0.0; y0.len()];
                assert!(problem.exact(t0, &y0, t0 + h, &mut exact));
                max_diff(&one_step(problem, &scheme, t0, &y0, h), &exact)
            })
            .collect();
        let slope = loglog_slope(&hs, &errs);
        println!("{name}: local order {slope:.3} (global {p}); errors {errs:?}");
        assert!(
            (slope - (p + 1.0)).abs() <= 0.1,
            "{name}: local (one-step) error order {slope:.3}, expected {} for a global order {p}\nh = {hs:?}\nerrors = {errs:?}",
            p + 1.0
        );
    }
}

fn kepler_entry_state(t: f64) -> Vec<f64> {
    zoo::Kepler { e: 0.5 }.state_at(t).to_vec()
}
