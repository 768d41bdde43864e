//! Unit tests of the expression language: positions of syntax errors, numbers, Jacobians.

use super::parse::number_len;
use super::*;
use stepwise_ode::Problem;

#[test]
fn syntax_errors_point_at_the_character() {
    assert_eq!(check_syntax("6*y - 0.007*y^2"), Ok(()));
    assert_eq!(check_syntax("-x + sin(t)"), Ok(()));
    assert_eq!(check_syntax("6*y $ 2").unwrap_err().0, 4);
    assert_eq!(check_syntax("6**y").unwrap_err().0, 2);
    assert_eq!(check_syntax("(y+1").unwrap_err().0, 0);
    assert_eq!(check_syntax("y+1)").unwrap_err().0, 3);
    assert_eq!(check_syntax("6y").unwrap_err().0, 1);
    assert_eq!(check_syntax("y*").unwrap_err().0, 2);
    let (at, what) = check_syntax("2*foo(y)").unwrap_err();
    assert_eq!(at, 2);
    assert!(
        what.contains("unknown function 'foo'") && what.contains("sin"),
        "{what}"
    );
}

/// Every usual spelling of a number parses to the value Rust's own parser gives it, in the syntax check
/// and in the expression; an exponent needs digits.
#[test]
fn numbers_in_every_usual_spelling() {
    for (text, value) in [
        ("2", 2.0f64),
        ("2.", 2.0),
        (".5", 0.5),
        ("1e6", 1e6),
        ("1.5e-3", 1.5e-3),
        ("3E+7", 3e7),
        ("2.5E3", 2.5e3),
        ("1e-6", 1e-6),
    ] {
        assert_eq!(check_syntax(text), Ok(()), "{text}");
        let p = ExprProblem::new(&[format!("{text}*y")], &["y".into()]).unwrap();
        let mut d = [0.0];
        p.rhs(0.0, &[1.0], &mut d);
        assert_eq!(d[0].to_bits(), value.to_bits(), "{text}");
    }
    assert_eq!(number_len(b"1e"), Some(1));
    assert_eq!(number_len(b"1e+"), Some(1));
    assert_eq!(number_len(b"1.5e-3*y"), Some(6));
    assert_eq!(number_len(b"."), None);
    assert_eq!(number_len(b"e5"), None);
    // "2e" is 2 and the constant e: two operands in a row, refused with a position.
    assert_eq!(check_syntax("2e").unwrap_err().0, 1);
    let (at, what) = check_syntax("1e400*y").unwrap_err();
    assert!(at == 0 && what.contains("range"), "{at} {what}");
}

/// `-1e6*y` and `-1000000*y` are the same problem, bit for bit, with the same symbolic Jacobian.
#[test]
fn scientific_notation_is_the_same_number() {
    let a = ExprProblem::new(&["-1e6*y + 3E-2*t".into()], &["y".into()]).unwrap();
    let b = ExprProblem::new(&["-1000000*y + 0.03*t".into()], &["y".into()]).unwrap();
    for (t, y) in [(0.3, 1.7), (2.0, -0.25)] {
        let (mut da, mut db) = ([0.0], [0.0]);
        a.rhs(t, &[y], &mut da);
        b.rhs(t, &[y], &mut db);
        assert_eq!(da[0].to_bits(), db[0].to_bits());
        let (mut ja, mut jb) = ([0.0], [0.0]);
        assert!(a.jacobian(t, &[y], &mut ja) && b.jacobian(t, &[y], &mut jb));
        assert_eq!((ja[0], jb[0]), (-1e6, -1e6));
    }
}

#[test]
fn symbolic_jacobian_is_exact() {
    let p = ExprProblem::new(
        &["v".into(), "-x*sin(t) - 0.5*v^2".into()],
        &["x".into(), "v".into()],
    )
    .unwrap();
    assert!(p.has_symbolic_jacobian());
    let (t, x, v) = (0.7f64, 1.3, -0.4);
    let mut j = [f64::NAN; 4];
    assert!(p.jacobian(t, &[x, v], &mut j));
    // Column-major: j[i + k n] = ∂fᵢ/∂y_k.
    let want = [0.0, -t.sin(), 1.0, -v];
    for (a, b) in j.iter().zip(want) {
        assert!((a - b).abs() <= 1e-15, "{j:?} vs {want:?}");
    }
}

#[test]
fn expression_problem_evaluates() {
    let p = ExprProblem::new(&["v".into(), "-x + t".into()], &["x".into(), "v".into()]).unwrap();
    let mut d = [0.0; 2];
    p.rhs(2.0, &[1.0, 3.0], &mut d);
    assert_eq!(d, [3.0, 1.0]);
    let e = ExprProblem::new(&["z*y".into()], &["y".into()])
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("'z'") && e.contains("known variables are t, y"),
        "{e}"
    );
}
