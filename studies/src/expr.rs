//! The expression language of `stepwise solve --rhs`: a syntax check that points at the offending character
//! (what exmex reports without a position), and [`ExprProblem`], a right-hand side given as one expression
//! per state variable, with its Jacobian by exmex's symbolic differentiation.

use crate::{Error, Result};
use exmex::prelude::*;
use exmex::{FloatOpsFactory, MatchLiteral};
use std::cell::RefCell;
use stepwise_ode::Problem;

/// A parsed expression: exmex's flat expression over `f64`, with our own number syntax.
type Expr = FlatEx<f64, FloatOpsFactory<f64>, Number>;

/// Numeric literals as the literature writes them: `2`, `2.`, `.5`, `1e6`, `1.5e-3`, `3E+7` (exmex's own
/// matcher takes no exponent, so `1e6` would read as 1·e·6). An `e` not followed by digits (after an
/// optional sign) is not an exponent: `2e` stays the number 2 followed by the constant e, which the syntax
/// check refuses as two operands in a row.
#[derive(Clone, Debug)]
struct Number;

impl MatchLiteral for Number {
    fn is_literal(text: &str) -> Option<&str> {
        number_len(text.as_bytes()).map(|n| &text[..n])
    }
}

/// The length of the numeric literal at the start of `b`, if there is one (the grammar above; one dot at
/// most, so `1.2.3` is a literal `1.2` followed by `.3`, which the syntax check reports).
fn number_len(b: &[u8]) -> Option<usize> {
    let digits = |from: usize| b[from..].iter().take_while(|c| c.is_ascii_digit()).count();
    let mut i = digits(0);
    if b.get(i) == Some(&b'.') {
        i += 1 + digits(i + 1);
    }
    // A lone "." is no number.
    if i == 0 || (i == 1 && b[0] == b'.') {
        return None;
    }
    if matches!(b.get(i), Some(b'e' | b'E')) {
        let sign = usize::from(matches!(b.get(i + 1), Some(b'+' | b'-')));
        let exp = digits(i + 1 + sign);
        if exp > 0 {
            i += 1 + sign + exp;
        }
    }
    Some(i)
}

/// exmex's unary functions.
const FUNCTIONS: &[&str] = &[
    "abs", "acos", "acosh", "asin", "asinh", "atan", "atanh", "cbrt", "ceil", "cos", "cosh", "exp",
    "floor", "fract", "ln", "log", "log10", "log2", "round", "signum", "sin", "sinh", "sqrt",
    "tan", "tanh", "trunc",
];
/// exmex's binary operators written as words (`y atan2 x`).
const WORD_OPERATORS: &[&str] = &["atan2", "min", "max"];
/// exmex's constants.
const CONSTANTS: &[&str] = &["E", "e", "PI", "π", "TAU", "τ"];

/// A position-carrying complaint about an expression.
fn located(src: &str, at: usize, what: &str) -> String {
    let col: usize = src.chars().take(at).count();
    format!("{what}\n    {src}\n    {}^", " ".repeat(col))
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Tok {
    Num,
    Ident,
    Op(char),
    Open,
    Close,
}

/// Checks the syntax of an expression and returns `Err((byte offset, message))` at the first offending
/// character. Catches what exmex reports without a position: stray characters, missing operands,
/// unbalanced parentheses and two operands in a row.
pub fn check_syntax(src: &str) -> std::result::Result<(), (usize, String)> {
    let mut toks: Vec<(usize, Tok, &str)> = Vec::new();
    let b = src.as_bytes();
    let mut i = 0;
    while i < src.len() {
        let c = src[i..].chars().next().expect("in bounds");
        if c.is_whitespace() {
            i += c.len_utf8();
        } else if c.is_ascii_digit()
            || (c == '.' && b.get(i + 1).is_some_and(|d| d.is_ascii_digit()))
        {
            let s = i;
            while i < src.len() && (b[i].is_ascii_digit() || b[i] == b'.') {
                i += 1;
            }
            if i < src.len() && (b[i] == b'e' || b[i] == b'E') {
                let mut j = i + 1;
                if j < src.len() && (b[j] == b'+' || b[j] == b'-') {
                    j += 1;
                }
                if j < src.len() && b[j].is_ascii_digit() {
                    while j < src.len() && b[j].is_ascii_digit() {
                        j += 1;
                    }
                    i = j;
                }
            }
            if src[s..i].matches('.').count() > 1 {
                return Err((s, format!("malformed number '{}'", &src[s..i])));
            }
            if !src[s..i].parse::<f64>().is_ok_and(f64::is_finite) {
                return Err((
                    s,
                    format!(
                        "the number '{}' is outside the range of a double (about ±1.8e308)",
                        &src[s..i]
                    ),
                ));
            }
            toks.push((s, Tok::Num, &src[s..i]));
        } else if c.is_alphabetic() || c == '_' {
            let s = i;
            while let Some(d) = src[i..].chars().next() {
                if d.is_alphanumeric() || d == '_' {
                    i += d.len_utf8();
                } else {
                    break;
                }
            }
            toks.push((s, Tok::Ident, &src[s..i]));
        } else if "+-*/^".contains(c) {
            toks.push((i, Tok::Op(c), &src[i..i + 1]));
            i += 1;
        } else if c == '(' {
            toks.push((i, Tok::Open, "("));
            i += 1;
        } else if c == ')' {
            toks.push((i, Tok::Close, ")"));
            i += 1;
        } else {
            return Err((i, format!("unexpected character '{c}'")));
        }
    }
    if toks.is_empty() {
        return Err((0, "the expression is empty".into()));
    }
    let mut expect_operand = true;
    let mut open: Vec<usize> = Vec::new();
    for (k, &(pos, t, text)) in toks.iter().enumerate() {
        let is_fn = t == Tok::Ident && FUNCTIONS.contains(&text);
        let is_word_op = t == Tok::Ident && WORD_OPERATORS.contains(&text);
        if expect_operand {
            match t {
                Tok::Num | Tok::Ident if !is_fn && !is_word_op => expect_operand = false,
                Tok::Ident if is_fn => {
                    if !matches!(toks.get(k + 1), Some((_, Tok::Open, _))) {
                        return Err((
                            pos,
                            format!(
                                "function '{text}' needs its argument in parentheses, e.g. {text}(y)"
                            ),
                        ));
                    }
                }
                Tok::Open => open.push(pos),
                Tok::Op('-') | Tok::Op('+') => {}
                Tok::Close => {
                    return Err((pos, "missing operand before ')'".into()));
                }
                _ => return Err((pos, format!("missing operand before '{text}'"))),
            }
        } else {
            match t {
                Tok::Op(_) => expect_operand = true,
                Tok::Ident if is_word_op => expect_operand = true,
                Tok::Close => {
                    if open.pop().is_none() {
                        return Err((pos, "unmatched ')'".into()));
                    }
                }
                // A name followed by '(' is meant as a function call: point at the name, not at '('.
                Tok::Open if k > 0 && toks[k - 1].1 == Tok::Ident => {
                    let (p, _, name) = toks[k - 1];
                    return Err((
                        p,
                        format!(
                            "unknown function '{name}'; the functions are {}",
                            FUNCTIONS.join(", ")
                        ),
                    ));
                }
                _ => {
                    return Err((
                        pos,
                        format!("expected an operator before '{text}' (write 6*y, not 6y)"),
                    ));
                }
            }
        }
    }
    if expect_operand {
        let (pos, _, text) = toks.last().expect("non-empty");
        return Err((
            pos + text.len(),
            format!("the expression ends after '{text}' without an operand"),
        ));
    }
    if let Some(p) = open.pop() {
        return Err((p, "this '(' is never closed".into()));
    }
    Ok(())
}

/// The right-hand side f(t, y) given as one expression per component.
pub struct ExprProblem {
    names: Vec<String>,
    exprs: Vec<Expr>,
    /// For each expression, where each of its variables comes from: 0 is t, k + 1 is y[k].
    slots: Vec<Vec<usize>>,
    /// ∂fᵢ/∂y_k by exmex's symbolic differentiation, as (i, k, derivative) for every variable fᵢ names;
    /// `None` when an operator has no derivative in exmex (then solvers fall back to finite differences).
    jacobian: Option<Vec<(usize, usize, Expr)>>,
    scratch: RefCell<Vec<f64>>,
}

impl std::fmt::Debug for ExprProblem {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ExprProblem")
            .field("names", &self.names)
            .finish()
    }
}

impl ExprProblem {
    /// Parses one expression per state variable. `names` are the state variables (t is the time).
    pub fn new(rhs: &[String], names: &[String]) -> Result<Self> {
        if rhs.is_empty() {
            return Err(Error::arg("--rhs", "give at least one right-hand side"));
        }
        if names.len() != rhs.len() {
            return Err(Error::arg(
                "--var",
                format!(
                    "{} variable name(s) ({}) but {} --rhs expression(s): give one --rhs per variable",
                    names.len(),
                    names.join(", "),
                    rhs.len()
                ),
            ));
        }
        for (i, n) in names.iter().enumerate() {
            let valid = n
                .chars()
                .next()
                .is_some_and(|c| c.is_alphabetic() || c == '_')
                && n.chars().all(|c| c.is_alphanumeric() || c == '_');
            if !valid {
                return Err(Error::arg(
                    "--var",
                    format!("'{n}' is not a valid variable name (letters, digits, _)"),
                ));
            }
            if n == "t"
                || FUNCTIONS.contains(&n.as_str())
                || CONSTANTS.contains(&n.as_str())
                || WORD_OPERATORS.contains(&n.as_str())
            {
                return Err(Error::arg(
                    "--var",
                    format!(
                        "'{n}' is reserved (the time t, a function or a constant); choose another name"
                    ),
                ));
            }
            if names[..i].contains(n) {
                return Err(Error::arg("--var", format!("'{n}' is named twice")));
            }
        }
        let mut exprs = Vec::new();
        let mut slots = Vec::new();
        let mut width = 0;
        for (k, src) in rhs.iter().enumerate() {
            let which = if rhs.len() > 1 {
                format!("--rhs (number {}, for {}')", k + 1, names[k])
            } else {
                "--rhs".to_string()
            };
            if let Err((at, what)) = check_syntax(src) {
                return Err(Error::arg(which, located(src, at, &what)));
            }
            let e = Expr::parse(src)
                .map_err(|e| Error::arg(which.clone(), located(src, src.len(), e.msg())))?;
            let mut s = Vec::new();
            let mut unknown = Vec::new();
            for v in e.var_names() {
                if v == "t" {
                    s.push(0);
                } else if let Some(j) = names.iter().position(|n| n == v) {
                    s.push(j + 1);
                } else {
                    unknown.push(v.clone());
                }
            }
            if !unknown.is_empty() {
                let at = src.find(unknown[0].as_str()).unwrap_or(0);
                return Err(Error::arg(
                    which,
                    located(
                        src,
                        at,
                        &format!(
                            "unknown variable(s) {}; the known variables are t, {} (name them with --var)",
                            unknown
                                .iter()
                                .map(|u| format!("'{u}'"))
                                .collect::<Vec<_>>()
                                .join(", "),
                            names.join(", ")
                        ),
                    ),
                ));
            }
            width = width.max(s.len());
            slots.push(s);
            exprs.push(e);
        }
        let jacobian = symbolic_jacobian(&exprs, &slots);
        Ok(ExprProblem {
            names: names.to_vec(),
            exprs,
            slots,
            jacobian,
            scratch: RefCell::new(vec![0.0; width]),
        })
    }

    /// `true` when every entry of the Jacobian is known symbolically (so implicit schemes get it exactly).
    pub fn has_symbolic_jacobian(&self) -> bool {
        self.jacobian.is_some()
    }

    /// The state variables' names.
    pub fn names(&self) -> &[String] {
        &self.names
    }
}

/// The partial derivatives of every expression with respect to every state variable it names.
fn symbolic_jacobian(exprs: &[Expr], slots: &[Vec<usize>]) -> Option<Vec<(usize, usize, Expr)>> {
    let mut out = Vec::new();
    for (i, (e, s)) in exprs.iter().zip(slots).enumerate() {
        for (j, &slot) in s.iter().enumerate() {
            // Slot 0 is the time, which the Jacobian ∂f/∂y does not differentiate by.
            if slot > 0 {
                out.push((i, slot - 1, e.clone().partial(j).ok()?));
            }
        }
    }
    Some(out)
}

impl Problem for ExprProblem {
    fn dim(&self) -> usize {
        self.names.len()
    }
    fn rhs(&self, t: f64, y: &[f64], dydt: &mut [f64]) {
        let mut buf = self.scratch.borrow_mut();
        for (i, e) in self.exprs.iter().enumerate() {
            let s = &self.slots[i];
            for (j, &slot) in s.iter().enumerate() {
                buf[j] = if slot == 0 { t } else { y[slot - 1] };
            }
            // A domain error (ln of a negative number) becomes NaN, which the driver reports as NonFinite.
            dydt[i] = e.eval(&buf[..s.len()]).unwrap_or(f64::NAN);
        }
    }
    fn jacobian(&self, t: f64, y: &[f64], jac: &mut [f64]) -> bool {
        let Some(entries) = &self.jacobian else {
            return false;
        };
        let n = self.names.len();
        jac.fill(0.0);
        let mut buf = self.scratch.borrow_mut();
        let mut filled = usize::MAX;
        for (i, k, d) in entries {
            let s = &self.slots[*i];
            // Entries come grouped by expression: fill its variables once per row.
            if filled != *i {
                for (j, &slot) in s.iter().enumerate() {
                    buf[j] = if slot == 0 { t } else { y[slot - 1] };
                }
                filled = *i;
            }
            // The derivative takes the same variables as the expression it came from.
            jac[i + k * n] = d.eval(&buf[..s.len()]).unwrap_or(f64::NAN);
        }
        true
    }
}

#[cfg(test)]
mod tests {
    use super::*;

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
        let p =
            ExprProblem::new(&["v".into(), "-x + t".into()], &["x".into(), "v".into()]).unwrap();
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
}
