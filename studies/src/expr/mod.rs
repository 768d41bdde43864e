//! The expression language of `stepwise solve` (`--rhs`, `--accel`, `--energy`): numbers in every usual
//! spelling, `t`, the state variables, `--param` parameters, constants and functions. Our own parser
//! ([`parse`]) reports every error at a byte offset with a caret and a hint, and its arena form makes
//! parsing, evaluation and differentiation linear in the length ([`eval`]). [`ExprProblem`] is a first-order
//! system y' = f(t, y) or a second-order one x'' = a(t, x, x_v) built from such expressions, with its exact
//! Jacobian by symbolic differentiation.

pub mod eval;
pub mod parse;
mod problem;

pub use eval::Expr;
pub use parse::{MAX_DEPTH, MAX_LEN, is_identifier, reserved};
pub use problem::{Equations, ExprProblem};

/// A complaint about an expression at a byte offset, with an optional hint.
#[derive(Debug, Clone, PartialEq)]
pub struct ExprError {
    /// Byte offset of the offending token (the length of the string for "ends too early").
    pub at: usize,
    /// What is wrong.
    pub what: String,
    /// What to do about it.
    pub hint: Option<String>,
}

impl ExprError {
    /// The message with the expression echoed and a caret under the offending character, then the hint.
    pub fn located(&self, src: &str) -> String {
        let at = self.at.min(src.len());
        let col: usize = src[..floor_char_boundary(src, at)].chars().count();
        let mut s = format!("{}\n    {src}\n    {}^", self.what, " ".repeat(col));
        if let Some(h) = &self.hint {
            s.push_str(&format!("\n  hint: {h}"));
        }
        s
    }
}

fn floor_char_boundary(s: &str, mut i: usize) -> usize {
    while !s.is_char_boundary(i) {
        i -= 1;
    }
    i
}

/// Checks the syntax of an expression and returns `Err((byte offset, message))` at the first offending
/// token: stray characters, missing operands, unbalanced parentheses, two operands in a row, unknown
/// functions, numbers beyond a double's range, size and nesting beyond the budget.
pub fn check_syntax(src: &str) -> std::result::Result<(), (usize, String)> {
    parse::parse(src).map(drop).map_err(|e| (e.at, e.what))
}

#[cfg(test)]
mod tests;
