//! Every built-in Butcher tableau is consistent and satisfies its order conditions; inconsistent user
//! tableaux are rejected with a message that says what is wrong.

use stepwise_ode::schemes::{NAMES, splitting::Splitting};
use stepwise_ode::solver::SplittingSolver;
use stepwise_ode::{ButcherTableau, Error, Scheme};

fn builtin_tableaux() -> Vec<ButcherTableau> {
    NAMES
        .iter()
        .filter_map(|n| match Scheme::by_name(n).unwrap() {
            Scheme::ExplicitRk(t) => Some(t),
            _ => None,
        })
        .collect()
}

#[test]
fn there_are_seven_builtin_tableaux() {
    let names: Vec<String> = builtin_tableaux()
        .iter()
        .map(|t| t.name.to_string())
        .collect();
    assert_eq!(
        names,
        ["euler", "midpoint", "heun", "ralston", "rk3", "rk4", "rk38"]
    );
}

#[test]
fn rows_sum_to_nodes_and_weights_sum_to_one() {
    for t in builtin_tableaux() {
        let s = t.stages;
        assert_eq!(t.a.len(), s * s, "{}", t.name);
        assert_eq!(t.b.len(), s, "{}", t.name);
        assert_eq!(t.c.len(), s, "{}", t.name);
        for i in 0..s {
            let row: f64 = (0..s).map(|j| t.a(i, j)).sum();
            assert!(
                (row - t.c[i]).abs() <= 1e-15,
                "{}: row {i} sums to {row}, c = {}",
                t.name,
                t.c[i]
            );
        }
        let sb: f64 = t.b.iter().sum();
        assert!((sb - 1.0).abs() <= 1e-15, "{}: Σ b = {sb}", t.name);
        assert!(t.is_explicit(), "{} should be explicit", t.name);
        assert_eq!(t.check(), Ok(()), "{}", t.name);
    }
}

#[test]
fn order_conditions_hold_up_to_the_claimed_order() {
    // Number of order conditions (rooted trees) of orders 1..=p: 1, 2, 4, 8.
    let expected_count = [0, 1, 2, 4, 8];
    for t in builtin_tableaux() {
        let r = t.order_condition_residuals();
        assert_eq!(
            r.len(),
            expected_count[t.order as usize],
            "{}: conditions {r:?}",
            t.name
        );
        for (cond, res) in &r {
            assert!(
                res.abs() <= 1e-15,
                "{}: order condition {cond} has residual {res:e}",
                t.name
            );
        }
    }
}

/// The order is not overstated by accident either: each method violates some condition of order p + 1
/// (checked on a copy claiming one order more, up to the fourth-order conditions the library knows).
#[test]
fn order_is_not_higher_than_claimed() {
    for t in builtin_tableaux().into_iter().filter(|t| t.order < 4) {
        let mut higher = t.clone();
        higher.order += 1;
        let worst = higher
            .order_condition_residuals()
            .iter()
            .map(|r| r.1.abs())
            .fold(0.0, f64::max);
        assert!(
            worst > 1e-3,
            "{} satisfies the order-{} conditions too (worst residual {worst:e})",
            t.name,
            higher.order
        );
    }
}

fn rk4_parts() -> (Vec<Vec<f64>>, Vec<f64>, Vec<f64>) {
    let Scheme::ExplicitRk(t) = Scheme::by_name("rk4").unwrap() else {
        unreachable!()
    };
    let a = (0..4)
        .map(|i| (0..4).map(|j| t.a(i, j)).collect())
        .collect();
    (a, t.b.to_vec(), t.c.to_vec())
}

#[track_caller]
fn assert_invalid(r: Result<ButcherTableau, Error>, needle: &str) {
    match r {
        Err(Error::InvalidInput { what, .. }) => {
            assert!(
                what.contains(needle),
                "message {what:?} should mention {needle:?}"
            )
        }
        other => panic!("expected InvalidInput mentioning {needle:?}, got {other:?}"),
    }
}

#[test]
fn a_user_copy_of_rk4_is_accepted() {
    let (a, b, c) = rk4_parts();
    let t = ButcherTableau::new("my-rk4", 4, a, b, c).unwrap();
    assert!(
        t.order_condition_residuals()
            .iter()
            .all(|r| r.1.abs() < 1e-15)
    );
}

#[test]
fn perturbed_tableaux_are_rejected() {
    // A row of A that no longer sums to its node.
    let (mut a, b, c) = rk4_parts();
    a[2][1] += 1e-6;
    assert_invalid(ButcherTableau::new("bad-row", 4, a, b, c), "row 2");
    // Weights that do not sum to 1.
    let (a, mut b, c) = rk4_parts();
    b[3] += 1e-6;
    assert_invalid(ButcherTableau::new("bad-b", 4, a, b, c), "sum");
    // A node moved without its row.
    let (a, b, mut c) = rk4_parts();
    c[3] = 0.9;
    assert_invalid(ButcherTableau::new("bad-c", 4, a, b, c), "c[3]");
    // Non-finite coefficient.
    let (mut a, b, c) = rk4_parts();
    a[1][0] = f64::NAN;
    assert_invalid(ButcherTableau::new("nan", 4, a, b, c), "not finite");
    // Sizes that disagree.
    let (a, b, mut c) = rk4_parts();
    c.pop();
    assert_invalid(ButcherTableau::new("short-c", 4, a, b, c), "sizes");
    assert_invalid(
        ButcherTableau::new("empty", 1, vec![], vec![], vec![]),
        "at least one stage",
    );
}

#[test]
fn an_implicit_tableau_is_refused_by_the_explicit_loop() {
    // The implicit midpoint rule: a₁₁ = 1/2 on the diagonal.
    let t = ButcherTableau::new(
        "implicit-midpoint",
        2,
        vec![vec![0.5]],
        vec![1.0],
        vec![0.5],
    )
    .unwrap();
    assert!(!t.is_explicit());
    match stepwise_ode::solver::ExplicitRk::new(t, 1) {
        Err(Error::InvalidInput { what, .. }) => assert!(what.contains("implicit"), "{what}"),
        other => panic!("expected InvalidInput, got {other:?}"),
    }
}

#[test]
fn splitting_coefficients_are_consistent() {
    for name in ["leapfrog", "symplectic-euler", "yoshida4"] {
        let Scheme::Splitting(m) = Scheme::by_name(name).unwrap() else {
            panic!("{name}")
        };
        let sk: f64 = m.kicks.iter().sum();
        let sd: f64 = m.drifts.iter().sum();
        assert!(
            (sk - 1.0).abs() < 1e-15 && (sd - 1.0).abs() < 1e-15,
            "{name}: Σ kicks {sk}, Σ drifts {sd}"
        );
        // Symmetric methods (leapfrog, Yoshida) read the same backwards: that makes them time-reversible.
        if name != "symplectic-euler" {
            let rk: Vec<f64> = m.kicks.iter().rev().copied().collect();
            let rd: Vec<f64> = m.drifts.iter().rev().copied().collect();
            assert_eq!(rk, m.kicks, "{name} kicks");
            assert_eq!(rd, m.drifts, "{name} drifts");
        }
        assert!(SplittingSolver::new(m, 1).is_ok());
    }
    let bad = Splitting {
        name: "bad",
        order: 2,
        kicks: &[0.5, 0.4],
        drifts: &[1.0],
    };
    match SplittingSolver::new(bad, 1) {
        Err(Error::InvalidInput { what, .. }) => assert!(what.contains("sum"), "{what}"),
        other => panic!("expected InvalidInput, got {other:?}"),
    }
}
