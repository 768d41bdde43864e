//! [`ExprProblem`]: the right-hand side of `stepwise solve` typed as expressions, first order
//! (`--rhs`, one per variable) or second order (`--accel`, one per position).
//!
//! Every expression reads one frame: `[t, state…, parameters…]`, where the state is the variables in
//! `--var` order for `--rhs`, and the positions then their velocities (`x…, x_v…`) for `--accel`.

use super::eval::Expr;
use super::parse::{self, Node};
use super::{ExprError, is_identifier, reserved};
use crate::{Error, Result};
use std::cell::RefCell;
use stepwise_ode::{Problem, SecondOrder};

/// What the user typed: the equations, the variable names, the parameters and the energy.
#[derive(Debug, Clone, Copy, Default)]
pub struct Equations<'a> {
    /// First-order right-hand sides, one per variable (`--rhs`).
    pub rhs: &'a [String],
    /// Accelerations, one per position variable (`--accel`); exclusive with `rhs`.
    pub accel: &'a [String],
    /// Variable names (`--var`): the state for `rhs`, the positions for `accel`.
    pub vars: &'a [String],
    /// Parameters (`--param`), in the order given.
    pub params: &'a [(String, f64)],
    /// An energy E(t, state, parameters) to report along the trajectory (`--energy`).
    pub energy: Option<&'a str>,
}

/// The right-hand side f(t, y) given as expressions, with its exact Jacobian.
pub struct ExprProblem {
    /// State component names (positions then `x_v` velocities for second-order input).
    names: Vec<String>,
    /// Position count of a second-order problem; `None` for first-order input.
    positions: Option<usize>,
    /// One expression per state component (first order), or per position (the accelerations).
    exprs: Vec<Expr>,
    /// ∂fᵢ/∂y_k of the first-order form as (i, k, derivative), the entries that are not identically zero
    /// (the identity block of a second-order problem's ∂x'/∂x_v included).
    jacobian: Vec<(usize, usize, Option<Expr>)>,
    energy: Option<Expr>,
    params: Vec<(String, f64)>,
    velocity_dependent: bool,
    /// The frame and the evaluation scratch.
    scratch: RefCell<(Vec<f64>, Vec<f64>)>,
}

impl std::fmt::Debug for ExprProblem {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ExprProblem")
            .field("names", &self.names)
            .field("positions", &self.positions)
            .finish()
    }
}

/// The flag of the k-th of `n` expressions of `flag`, as messages name it: `--rhs (number 2, for v')`.
fn which(flag: &str, k: usize, n: usize, target: &str) -> String {
    if n > 1 {
        format!("{flag} (number {}, for {target})", k + 1)
    } else {
        flag.to_string()
    }
}

impl ExprProblem {
    /// Parses one expression per state variable, without parameters. `names` are the state variables (t is
    /// the time).
    pub fn new(rhs: &[String], names: &[String]) -> Result<Self> {
        Self::from_equations(&Equations {
            rhs,
            vars: names,
            ..Equations::default()
        })
    }

    /// Builds the problem from what the user typed; every error names its flag, and an expression's error
    /// echoes it with a caret under the offending token.
    pub fn from_equations(eq: &Equations<'_>) -> Result<Self> {
        let second = !eq.accel.is_empty();
        if second && !eq.rhs.is_empty() {
            return Err(Error::arg(
                "--accel",
                "give either --rhs (first order) or --accel (second order), not both",
            ));
        }
        let (flag, typed) = if second {
            ("--accel", eq.accel)
        } else {
            ("--rhs", eq.rhs)
        };
        if typed.is_empty() {
            return Err(Error::arg("--rhs", "give at least one right-hand side"));
        }
        let vars = eq.vars;
        if vars.len() != typed.len() {
            let what = if second { "position" } else { "variable" };
            return Err(Error::arg(
                "--var",
                format!(
                    "{} {what} name(s) ({}) but {} {flag} expression(s): give one {flag} per {what}",
                    vars.len(),
                    vars.join(", "),
                    typed.len()
                ),
            ));
        }
        for (i, n) in vars.iter().enumerate() {
            if !is_identifier(n) {
                return Err(Error::arg(
                    "--var",
                    format!("'{n}' is not a valid variable name (letters, digits, _)"),
                ));
            }
            if reserved(n) {
                return Err(Error::arg(
                    "--var",
                    format!(
                        "'{n}' is reserved (the time t, a function or a constant); choose another name"
                    ),
                ));
            }
            if vars[..i].contains(n) {
                return Err(Error::arg("--var", format!("'{n}' is named twice")));
            }
        }
        let mut names: Vec<String> = vars.to_vec();
        if second {
            for v in vars {
                let vel = format!("{v}_v");
                if vars.contains(&vel) {
                    return Err(Error::arg(
                        "--var",
                        format!(
                            "'{vel}' is the velocity of '{v}' with --accel; choose another name"
                        ),
                    ));
                }
                names.push(vel);
            }
        }
        for (i, (p, v)) in eq.params.iter().enumerate() {
            let clash = if !is_identifier(p) {
                Some("is not a valid name (letters, digits, _)".to_string())
            } else if reserved(p) {
                Some("is reserved (the time t, a function or a constant)".to_string())
            } else if names.contains(p) {
                Some(if second && !vars.contains(p) {
                    "is a velocity (x_v is the velocity of x)".to_string()
                } else {
                    "is a variable (--var)".to_string()
                })
            } else if eq.params[..i].iter().any(|(q, _)| q == p) {
                Some("is given twice".to_string())
            } else if !v.is_finite() {
                Some(format!("has the value {v}, not a finite number"))
            } else {
                None
            };
            if let Some(c) = clash {
                return Err(Error::arg("--param", format!("'{p}' {c}")));
            }
        }
        // Frame slots: 0 is t, then the state, then the parameters.
        let n = names.len();
        let slot_of = |name: &str| -> Option<usize> {
            if name == "t" {
                return Some(0);
            }
            if let Some(k) = names.iter().position(|x| x == name) {
                return Some(k + 1);
            }
            eq.params
                .iter()
                .position(|(p, _)| p == name)
                .map(|k| k + 1 + n)
        };
        let known = || {
            let mut s = format!("t, {}", names.join(", "));
            if !eq.params.is_empty() {
                s.push_str(&format!(
                    "; parameters {}",
                    eq.params
                        .iter()
                        .map(|(p, _)| p.as_str())
                        .collect::<Vec<_>>()
                        .join(", ")
                ));
            }
            s
        };
        let compile = |label: String, src: &str| -> Result<Expr> {
            let located = |e: ExprError| Error::arg(label.clone(), e.located(src));
            let p = parse::parse(src).map_err(located)?;
            let mut slots = Vec::with_capacity(p.names.len());
            for (name, at) in &p.names {
                match slot_of(name) {
                    Some(s) => slots.push(s),
                    None => {
                        let hint = if second && name.ends_with("_v") {
                            format!(
                                "'{name}' reads as a velocity, but '{}' is no position (--var); or declare it with --param {name}=VALUE",
                                &name[..name.len() - 2]
                            )
                        } else {
                            format!("declare it with --param {name}=VALUE, or name it with --var")
                        };
                        return Err(located(ExprError {
                            at: *at,
                            what: format!(
                                "unknown variable '{name}'; the known variables are {}",
                                known()
                            ),
                            hint: Some(hint),
                        }));
                    }
                }
            }
            let nodes = p
                .nodes
                .into_iter()
                .map(|x| match x {
                    Node::Var(k) => Node::Var(slots[k]),
                    x => x,
                })
                .collect();
            Ok(Expr::new(nodes))
        };
        let exprs: Vec<Expr> = typed
            .iter()
            .enumerate()
            .map(|(k, src)| {
                let target = if second {
                    format!("{}''", vars[k])
                } else {
                    format!("{}'", vars[k])
                };
                compile(which(flag, k, typed.len(), &target), src)
            })
            .collect::<Result<_>>()?;
        let energy = eq
            .energy
            .map(|src| compile("--energy".into(), src))
            .transpose()?;
        for (k, (p, _)) in eq.params.iter().enumerate() {
            let slot = k + 1 + n;
            if !exprs.iter().chain(energy.as_ref()).any(|e| e.uses(slot)) {
                return Err(Error::arg(
                    "--param",
                    format!(
                        "parameter '{p}' is used by no expression ({flag}{}); remove it or use it",
                        if energy.is_some() { ", --energy" } else { "" }
                    ),
                ));
            }
        }
        // Parameters are constants when differentiating: only state slots are differentiated by.
        let mut jacobian = Vec::new();
        let m = vars.len();
        match second {
            false => {
                for (i, e) in exprs.iter().enumerate() {
                    for k in 0..n {
                        if let Some(d) = e.derivative(k + 1) {
                            jacobian.push((i, k, Some(d)));
                        }
                    }
                }
            }
            true => {
                // x' = x_v: the identity block, then ∂a/∂(x, x_v).
                for i in 0..m {
                    jacobian.push((i, m + i, None));
                }
                for (i, e) in exprs.iter().enumerate() {
                    for k in 0..n {
                        if let Some(d) = e.derivative(k + 1) {
                            jacobian.push((m + i, k, Some(d)));
                        }
                    }
                }
            }
        }
        let velocity_dependent = second && exprs.iter().any(|e| (m + 1..=n).any(|s| e.uses(s)));
        let mut frame = vec![0.0; 1 + n + eq.params.len()];
        for (k, (_, v)) in eq.params.iter().enumerate() {
            frame[1 + n + k] = *v;
        }
        Ok(ExprProblem {
            names,
            positions: second.then_some(m),
            exprs,
            jacobian,
            energy,
            params: eq.params.to_vec(),
            velocity_dependent,
            scratch: RefCell::new((frame, Vec::new())),
        })
    }

    /// `true`: every entry of the Jacobian is known symbolically (so implicit schemes get it exactly).
    pub fn has_symbolic_jacobian(&self) -> bool {
        true
    }

    /// The state components' names (positions, then velocities `x_v`, for second-order input).
    pub fn names(&self) -> &[String] {
        &self.names
    }

    /// The parameters, as given.
    pub fn params(&self) -> &[(String, f64)] {
        &self.params
    }

    /// `true` when `--energy` was given.
    pub fn has_energy(&self) -> bool {
        self.energy.is_some()
    }

    /// The energy at (t, y), if one was given.
    pub fn energy(&self, t: f64, y: &[f64]) -> Option<f64> {
        let e = self.energy.as_ref()?;
        let mut s = self.scratch.borrow_mut();
        let (frame, vals) = &mut *s;
        load(frame, t, y);
        Some(e.eval(frame, vals))
    }
}

fn load(frame: &mut [f64], t: f64, y: &[f64]) {
    frame[0] = t;
    frame[1..=y.len()].copy_from_slice(y);
}

impl Problem for ExprProblem {
    fn dim(&self) -> usize {
        self.names.len()
    }
    fn rhs(&self, t: f64, y: &[f64], dydt: &mut [f64]) {
        let mut s = self.scratch.borrow_mut();
        let (frame, vals) = &mut *s;
        load(frame, t, y);
        // A domain error (ln of a negative number) is NaN, which the driver reports as NonFinite.
        match self.positions {
            None => {
                for (i, e) in self.exprs.iter().enumerate() {
                    dydt[i] = e.eval(frame, vals);
                }
            }
            Some(m) => {
                dydt[..m].copy_from_slice(&y[m..]);
                for (i, e) in self.exprs.iter().enumerate() {
                    dydt[m + i] = e.eval(frame, vals);
                }
            }
        }
    }
    fn jacobian(&self, t: f64, y: &[f64], jac: &mut [f64]) -> bool {
        let n = self.names.len();
        jac.fill(0.0);
        let mut s = self.scratch.borrow_mut();
        let (frame, vals) = &mut *s;
        load(frame, t, y);
        for (i, k, d) in &self.jacobian {
            jac[i + k * n] = d.as_ref().map_or(1.0, |d| d.eval(frame, vals));
        }
        true
    }
    fn second_order(&self) -> Option<&dyn SecondOrder> {
        self.positions.map(|_| self as &dyn SecondOrder)
    }
}

impl SecondOrder for ExprProblem {
    fn positions(&self) -> usize {
        self.positions.unwrap_or(0)
    }
    fn acceleration(&self, t: f64, p: &[f64], v: &[f64], acc: &mut [f64]) {
        let mut s = self.scratch.borrow_mut();
        let (frame, vals) = &mut *s;
        frame[0] = t;
        frame[1..=p.len()].copy_from_slice(p);
        frame[1 + p.len()..=2 * p.len()].copy_from_slice(v);
        for (i, e) in self.exprs.iter().enumerate() {
            acc[i] = e.eval(frame, vals);
        }
    }
    fn velocity_dependent(&self) -> bool {
        self.velocity_dependent
    }
}
