//! Bad input gets a typed error naming what is wrong; blow-ups stop with `NonFinite` at the right step; the
//! fixed-step driver lands exactly on t_end with exact step counts.

use stepwise_ode::schemes::{Family, NAMES};
use stepwise_ode::{
    Error, FixedOptions, FnProblem, Problem, Scheme, integrate_fixed, solve_fixed, zoo,
};

#[track_caller]
fn assert_invalid<T>(r: Result<T, Error>, needles: &[&str]) -> String {
    match r {
        Err(Error::InvalidInput { what, .. }) => {
            for n in needles {
                assert!(what.contains(n), "message {what:?} should mention {n:?}");
            }
            what
        }
        Err(other) => panic!("expected InvalidInput mentioning {needles:?}, got {other:?}"),
        Ok(_) => panic!("expected InvalidInput mentioning {needles:?}, got Ok"),
    }
}

fn scheme(name: &str) -> Scheme {
    Scheme::by_name(name).unwrap()
}

#[test]
fn unknown_scheme_lists_the_known_ones() {
    assert_invalid(Scheme::by_name("rk5"), &["rk5", "rk4", "yoshida4"]);
}

#[test]
fn bad_step_sizes_are_invalid_input() {
    for h in [0.0, -0.1, f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        assert_invalid(FixedOptions::new(h, 1.0), &["step size", "positive finite"]);
    }
    assert_invalid(FixedOptions::new(0.1, f64::NAN), &["end time"]);
    // And through every solver's own step(), with the scheme's name.
    let harmonic = zoo::Harmonic { omega: 1.0 };
    for name in NAMES {
        let mut s = scheme(name).solver(&harmonic, 0.0, &[1.0, 0.0]).unwrap();
        for h in [0.0, -1.0, f64::NAN, f64::INFINITY] {
            assert_invalid(s.step(&harmonic, h), &[name, "step size"]);
        }
        assert_eq!(s.stats().steps, 0, "{name}: a refused step must not count");
        assert_eq!(
            s.y(),
            &[1.0, 0.0],
            "{name}: a refused step must not move the state"
        );
    }
}

#[test]
fn end_before_start_is_invalid_input() {
    let p = zoo::Decay { lambda: -1.0 };
    let opts = FixedOptions::new(0.1, 0.5).unwrap();
    assert_invalid(
        solve_fixed(&p, &scheme("rk4"), 1.0, &[1.0], &opts),
        &["t_end = 0.5", "t0 = 1"],
    );
}

#[test]
fn too_many_steps_is_invalid_input_not_a_hang() {
    let p = zoo::Decay { lambda: -1.0 };
    let opts = FixedOptions::new(1e-12, 1e6).unwrap();
    assert_invalid(
        solve_fixed(&p, &scheme("euler"), 0.0, &[1.0], &opts),
        &["steps", "limit"],
    );
}

#[test]
fn dimension_mismatch_is_invalid_input() {
    let lorenz = zoo::Lorenz::CLASSIC;
    let kepler = zoo::Kepler { e: 0.5 };
    for name in NAMES {
        let s = scheme(name);
        let (p, dim): (&dyn Problem, usize) = if s.family() == Family::Verlet {
            (&kepler, 4)
        } else {
            (&lorenz, 3)
        };
        let wrong = vec![0.5; dim - 1];
        assert_invalid(
            s.solver(p, 0.0, &wrong),
            &["components", &format!("dimension {dim}")],
        );
        let wrong = vec![0.5; dim + 1];
        assert_invalid(s.solver(p, 0.0, &wrong), &["components"]);
    }
}

#[test]
fn non_finite_initial_state_or_time_is_invalid_input() {
    let kepler = zoo::Kepler { e: 0.5 };
    for name in NAMES {
        let s = scheme(name);
        for bad in [f64::NAN, f64::INFINITY] {
            let y0 = [0.5, bad, 0.0, 1.0];
            assert_invalid(
                s.solver(&kepler, 0.0, &y0),
                &["component 1", "initial state"],
            );
        }
        assert_invalid(
            s.solver(&kepler, f64::NAN, &[0.5, 0.0, 0.0, 1.0]),
            &["start time"],
        );
    }
}

#[test]
fn velocity_dependent_forces_are_refused_by_the_verlet_family() {
    let damped = zoo::get("damped").unwrap();
    let arenstorf = zoo::get("arenstorf").unwrap();
    for name in NAMES
        .iter()
        .filter(|n| scheme(n).family() == Family::Verlet)
    {
        for e in [&damped, &arenstorf] {
            assert!(!e.accepts_verlet());
            let msg = assert_invalid(
                scheme(name).solver(e.problem.as_ref(), e.t0, &e.y0),
                &[&format!("scheme {name}"), "velocity"],
            );
            assert!(
                msg.contains("rk4"),
                "the message should suggest a scheme that works: {msg}"
            );
        }
    }
    // Runge–Kutta schemes take them.
    assert!(
        scheme("rk4")
            .solver(damped.problem.as_ref(), 0.0, &damped.y0)
            .is_ok()
    );
}

#[test]
fn first_order_problems_are_refused_by_the_verlet_family() {
    let lorenz = zoo::Lorenz::CLASSIC;
    // Even dimension, so that only the missing second-order form can be the reason.
    let f = FnProblem::new(2, |_t, y: &[f64], d: &mut [f64]| {
        d[0] = y[1];
        d[1] = -y[0];
    });
    for name in NAMES
        .iter()
        .filter(|n| scheme(n).family() == Family::Verlet)
    {
        assert_invalid(
            scheme(name).solver(&f, 0.0, &[1.0, 0.0]),
            &[&format!("scheme {name}"), "second-order"],
        );
        assert!(scheme(name).solver(&lorenz, 0.0, &[1.0, 1.0, 1.0]).is_err());
    }
}

/// Euler on y' = y², y(0) = 1 (blow-up at t = 1): with h = 0.25 the iterates yₙ₊₁ = yₙ + h yₙ² lag behind
/// the true solution but square roughly every step, and overflow to ∞ a few steps later; the first component
/// (y' = 0) stays finite, so the error names component 1.
#[test]
fn euler_blow_up_stops_with_non_finite_at_the_right_step() {
    let p = FnProblem::new(2, |_t, y: &[f64], d: &mut [f64]| {
        d[0] = 0.0;
        d[1] = y[1] * y[1];
    });
    // Find the step where the recurrence overflows, independently of the library.
    let mut y = 1.0f64;
    let mut expected_step = 0;
    for n in 1..100 {
        y += 0.25 * y * y;
        if !y.is_finite() {
            expected_step = n;
            break;
        }
    }
    assert_eq!(expected_step, 15);
    let opts = FixedOptions::new(0.25, 10.0).unwrap();
    let mut observed = 0;
    let r = integrate_fixed(
        &p,
        scheme("euler")
            .solver(&p, 0.0, &[1.0, 1.0])
            .unwrap()
            .as_mut(),
        &opts,
        |_, _| observed += 1,
    );
    assert_eq!(
        r,
        Err(Error::NonFinite {
            step: expected_step,
            t: 0.25 * expected_step as f64,
            component: 1
        })
    );
    // The observer saw the start and every finite step, not the non-finite one.
    assert_eq!(observed, expected_step);
}

/// Decay with a huge step: Euler's factor 1 − 1000·10 = −9999 overflows (9999ⁿ > f64::MAX for n ≥ 78).
#[test]
fn decay_with_a_huge_step_stops_with_non_finite() {
    let p = zoo::Decay { lambda: -1000.0 };
    let n_overflow = (f64::MAX.ln() / 9999f64.ln()).floor() as u64 + 1;
    let opts = FixedOptions::new(10.0, 10_000.0).unwrap();
    let r = solve_fixed(&p, &scheme("euler"), 0.0, &[1.0], &opts);
    assert_eq!(
        r,
        Err(Error::NonFinite {
            step: n_overflow,
            t: 10.0 * n_overflow as f64,
            component: 0
        })
    );
    // The message says where.
    let msg = r.unwrap_err().to_string();
    assert!(
        msg.contains(&format!("after step {n_overflow}")) && msg.contains("component 0"),
        "{msg}"
    );
}

/// A NaN produced by the right-hand side (sqrt of a negative number) is caught at the first step.
#[test]
fn nan_from_the_right_hand_side_is_non_finite() {
    let p = FnProblem::new(3, |t, y: &[f64], d: &mut [f64]| {
        d[0] = 1.0;
        d[1] = 0.0;
        d[2] = (1.0 - t).sqrt() + 0.0 * y[0];
    });
    for name in ["euler", "midpoint", "rk4"] {
        let opts = FixedOptions::new(0.3, 2.0).unwrap();
        let r = solve_fixed(&p, &scheme(name), 0.0, &[0.0, 0.0, 0.0], &opts);
        // Steps of 0.3: step 4 spans [0.9, 1.2]. Euler evaluates f only at 0.9 there, so its NaN comes in
        // step 5; midpoint and RK4 evaluate at 0.9 + 0.15 > 1 already in step 4.
        let expected = if name == "euler" { 5 } else { 4 };
        match r {
            Err(Error::NonFinite {
                step, component, ..
            }) => {
                assert_eq!((step, component), (expected, 2), "{name}");
            }
            other => panic!("{name}: expected NonFinite, got {other:?}"),
        }
    }
}

#[test]
fn the_last_step_lands_exactly_on_t_end_and_counts_are_exact() {
    let p = zoo::Sine;
    // (h, t0, t_end, steps): exact divisions, a shortened last step, and 1.0 / 0.1 whose quotient rounds.
    let cases = [
        (0.1, 0.0, 1.0, 10),
        (0.3, 0.0, 1.0, 4),
        (0.25, 0.5, 2.0, 6),
        (0.7, 1.0, 1.1, 1),
        (0.01, 0.0, 3.0, 300),
    ];
    for name in ["euler", "rk4", "rk38"] {
        let s = scheme(name);
        for &(h, t0, t_end, steps) in &cases {
            let tr =
                solve_fixed(&p, &s, t0, &[1.0], &FixedOptions::new(h, t_end).unwrap()).unwrap();
            assert_eq!(
                *tr.t.last().unwrap(),
                t_end,
                "{name} h = {h}: last time {:?}",
                tr.t.last()
            );
            assert_eq!(tr.stats.steps, steps, "{name} h = {h} from {t0} to {t_end}");
            assert_eq!(
                tr.len() as u64,
                steps + 1,
                "start plus every step are observed"
            );
            assert_eq!(tr.t[0], t0);
            assert_eq!(
                tr.stats.rhs_evals,
                steps * s.evals_per_step() as u64,
                "{name}"
            );
            // Interior grid points are t0 + i·h, not accumulated sums.
            for (i, &t) in tr.t.iter().enumerate().take(steps as usize) {
                assert_eq!(t, t0 + i as f64 * h, "{name}: grid point {i}");
            }
        }
    }
    // t_end = t0: no step, the start is observed once.
    let tr = solve_fixed(
        &p,
        &scheme("rk4"),
        1.0,
        &[1.0],
        &FixedOptions::new(0.1, 1.0).unwrap(),
    )
    .unwrap();
    assert_eq!((tr.stats.steps, tr.len()), (0, 1));
}

#[test]
fn verlet_family_counts_and_lands_on_t_end() {
    let k = zoo::get("kepler").unwrap();
    // Acceleration evaluations for n steps: Störmer and velocity Verlet evaluate once at reset and once per
    // step; leapfrog reuses its last kick's value, so n + 1; symplectic Euler's single kick follows a drift,
    // so n; Yoshida reuses the last kick for the first, so 3n + 1.
    let n = 34;
    let per_step = [
        ("verlet", n + 1),
        ("velocity-verlet", n + 1),
        ("leapfrog", n + 1),
        ("symplectic-euler", n),
        ("yoshida4", 3 * n + 1),
    ];
    for (name, evals) in per_step {
        let tr = solve_fixed(
            k.problem.as_ref(),
            &scheme(name),
            0.0,
            &k.y0,
            &FixedOptions::new(0.03, 1.0).unwrap(),
        )
        .unwrap();
        assert_eq!(*tr.t.last().unwrap(), 1.0, "{name}");
        assert_eq!(tr.stats.steps, n, "{name}");
        assert_eq!(
            tr.stats.rhs_evals, evals,
            "{name}: acceleration evaluations"
        );
    }
}
