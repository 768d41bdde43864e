//! `stepwise solve`: an ODE typed on the command line (through exmex) or taken from the zoo, solved with a
//! named scheme, with an optional trace of every Runge–Kutta stage.

use crate::{Error, Result, fmt};
use exmex::prelude::*;
use serde::Serialize;
use std::cell::RefCell;
use stepwise_ode::solver::{ExplicitRk, Stepper};
use stepwise_ode::{FixedOptions, Problem, Scheme, Stats, integrate_fixed, zoo};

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
    exprs: Vec<FlatEx<f64>>,
    /// For each expression, where each of its variables comes from: 0 is t, k + 1 is y[k].
    slots: Vec<Vec<usize>>,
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
            let e = exmex::parse::<f64>(src)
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
        Ok(ExprProblem {
            names: names.to_vec(),
            exprs,
            slots,
            scratch: RefCell::new(vec![0.0; width]),
        })
    }

    /// The state variables' names.
    pub fn names(&self) -> &[String] {
        &self.names
    }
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
}

/// One stage of a traced step.
#[derive(Debug, Clone, Serialize)]
pub struct StageTrace {
    /// Stage number, from 1.
    pub stage: usize,
    /// Stage time t + cᵢh.
    pub t: f64,
    /// Stage state y + h Σⱼ aᵢⱼkⱼ.
    pub y: Vec<f64>,
    /// Stage slope kᵢ = f(tᵢ, Yᵢ).
    pub slope: Vec<f64>,
}

/// One traced step.
#[derive(Debug, Clone, Serialize)]
pub struct StepTrace {
    /// Step number, from 1.
    pub step: u64,
    /// Time at the start of the step.
    pub t: f64,
    /// Step size.
    pub h: f64,
    /// The stages.
    pub stages: Vec<StageTrace>,
    /// State at the end of the step.
    pub y: Vec<f64>,
}

/// A Runge–Kutta solver that records every stage of every step (the CLI's tracer: recording allocates,
/// the wrapped solver's step does not).
struct Tracer {
    rk: ExplicitRk,
    steps: Vec<StepTrace>,
}

impl<P: Problem + ?Sized> Stepper<P> for Tracer {
    fn name(&self) -> &str {
        Stepper::<P>::name(&self.rk)
    }
    fn order(&self) -> u32 {
        Stepper::<P>::order(&self.rk)
    }
    fn reset(&mut self, problem: &P, t0: f64, y0: &[f64]) -> stepwise_ode::Result<()> {
        self.steps.clear();
        self.rk.reset(problem, t0, y0)
    }
    fn step(&mut self, problem: &P, h: f64) -> stepwise_ode::Result<()> {
        let t = Stepper::<P>::t(&self.rk);
        self.rk.step(problem, h)?;
        let tab = self.rk.tableau();
        let stages = (0..tab.stages)
            .map(|i| StageTrace {
                stage: i + 1,
                t: t + tab.c[i] * h,
                y: self
                    .rk
                    .stage_state(i)
                    .map(<[f64]>::to_vec)
                    .unwrap_or_default(),
                slope: self.rk.stage_slope(i).to_vec(),
            })
            .collect();
        self.steps.push(StepTrace {
            step: self.steps.len() as u64 + 1,
            t,
            h,
            stages,
            y: Stepper::<P>::y(&self.rk).to_vec(),
        });
        Ok(())
    }
    fn t(&self) -> f64 {
        Stepper::<P>::t(&self.rk)
    }
    fn y(&self) -> &[f64] {
        Stepper::<P>::y(&self.rk)
    }
    fn stats(&self) -> &Stats {
        Stepper::<P>::stats(&self.rk)
    }
}

/// What `stepwise solve` was asked.
#[derive(Debug, Clone, Default)]
pub struct SolveSpec {
    /// A zoo problem, or `None` for `--rhs`.
    pub problem: Option<String>,
    /// Right-hand sides.
    pub rhs: Vec<String>,
    /// State variable names.
    pub vars: Option<Vec<String>>,
    /// Initial state.
    pub y0: Option<Vec<f64>>,
    /// Start time.
    pub t0: Option<f64>,
    /// End time.
    pub t_end: Option<f64>,
    /// Step size.
    pub h: Option<f64>,
    /// Scheme name.
    pub scheme: String,
    /// Record every stage.
    pub trace: bool,
}

/// Work counters in the output.
#[derive(Debug, Clone, Serialize)]
pub struct StatsOut {
    /// Accepted steps.
    pub steps: u64,
    /// Rejected step attempts.
    pub rejected: u64,
    /// Right-hand-side evaluations.
    pub rhs_evals: u64,
}

/// One stored state.
#[derive(Debug, Clone, Serialize)]
pub struct TrajectoryPoint {
    /// Time.
    pub t: f64,
    /// State.
    pub y: Vec<f64>,
}

/// The result of a solve.
#[derive(Debug, Clone, Serialize)]
pub struct SolveOutput {
    /// Zoo name, or `"rhs"` for typed right-hand sides.
    pub problem: String,
    /// The right-hand sides as typed (empty for zoo problems).
    pub rhs: Vec<String>,
    /// Component names.
    pub components: Vec<String>,
    /// Scheme name.
    pub scheme: String,
    /// Step size.
    pub h: f64,
    /// Start time.
    pub t0: f64,
    /// Final time.
    pub t: f64,
    /// Final state.
    pub y: Vec<f64>,
    /// Work counters.
    pub stats: StatsOut,
    /// Every step.
    pub trajectory: Vec<TrajectoryPoint>,
    /// Every stage of every step, with `--trace`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub trace: Option<Vec<StepTrace>>,
}

fn run_on<P: Problem + ?Sized>(
    p: &P,
    scheme: &Scheme,
    t0: f64,
    y0: &[f64],
    opts: &FixedOptions,
    trace: bool,
) -> Result<(Vec<TrajectoryPoint>, Stats, Option<Vec<StepTrace>>)> {
    let mut traj = Vec::new();
    let obs = |t: f64, y: &[f64]| traj.push(TrajectoryPoint { t, y: y.to_vec() });
    if trace {
        let Scheme::ExplicitRk(tab) = scheme else {
            return Err(Error::arg(
                "--trace",
                format!(
                    "--trace prints Runge-Kutta stages; scheme {} is a Verlet-family scheme without stages (use \
                     rk4, midpoint, euler, ...)",
                    scheme.name()
                ),
            ));
        };
        let mut tr = Tracer {
            rk: ExplicitRk::new(tab.clone(), p.dim())?.with_trace(),
            steps: Vec::with_capacity(opts.steps_from(t0).min(1 << 20) as usize),
        };
        tr.reset(p, t0, y0)?;
        let stats = integrate_fixed(p, &mut tr, opts, obs)?;
        Ok((traj, stats, Some(tr.steps)))
    } else {
        let mut s = scheme.solver(p, t0, y0)?;
        let stats = integrate_fixed(p, s.as_mut(), opts, obs)?;
        Ok((traj, stats, None))
    }
}

fn parse_name_list(s: &str) -> Vec<String> {
    s.split(',').map(|x| x.trim().to_string()).collect()
}

/// Solves what `spec` asks.
pub fn solve(spec: &SolveSpec) -> Result<SolveOutput> {
    let scheme =
        Scheme::by_name(&spec.scheme).map_err(|e| Error::arg("--scheme", e.to_string()))?;
    let check_finite = |flag: &str, v: f64| {
        if v.is_finite() {
            Ok(v)
        } else {
            Err(Error::arg(
                flag,
                format!("must be a finite number, got {v}"),
            ))
        }
    };
    match (&spec.problem, spec.rhs.is_empty()) {
        (Some(_), false) => Err(Error::arg(
            "--problem",
            "give either --problem or --rhs, not both",
        )),
        (None, true) => Err(Error::arg(
            "--rhs",
            "give a right-hand side with --rhs, or a zoo problem with --problem",
        )),
        (Some(name), true) => {
            let e = zoo::get(name).map_err(|e| Error::arg("--problem", e.to_string()))?;
            let t0 = check_finite("--t0", spec.t0.unwrap_or(e.t0))?;
            let y0 = spec.y0.clone().unwrap_or_else(|| e.y0.clone());
            if y0.len() != e.y0.len() {
                return Err(Error::arg(
                    "--y0",
                    format!(
                        "{} value(s) given but {} has {} components ({})",
                        y0.len(),
                        e.name,
                        e.y0.len(),
                        e.components.join(", ")
                    ),
                ));
            }
            let t_end = check_finite("--t-end", spec.t_end.unwrap_or(e.t_end))?;
            let h = spec.h.unwrap_or(e.h_max);
            let opts = FixedOptions::new(h, t_end).map_err(|x| Error::arg("--h", x.to_string()))?;
            opts.validate(t0)
                .map_err(|x| Error::arg("--t-end", x.to_string()))?;
            let (traj, stats, trace) =
                run_on(e.problem.as_ref(), &scheme, t0, &y0, &opts, spec.trace)?;
            Ok(finish(
                e.name.into(),
                vec![],
                e.components.iter().map(|s| s.to_string()).collect(),
                &scheme,
                h,
                t0,
                traj,
                stats,
                trace,
            ))
        }
        (None, false) => {
            let names = match &spec.vars {
                Some(v) => v.clone(),
                None if spec.rhs.len() == 1 => vec!["y".into()],
                None => (1..=spec.rhs.len()).map(|i| format!("y{i}")).collect(),
            };
            let p = ExprProblem::new(&spec.rhs, &names)?;
            let y0 = spec
                .y0
                .clone()
                .ok_or_else(|| Error::arg("--y0", "the initial state is required with --rhs"))?;
            if y0.len() != names.len() {
                return Err(Error::arg(
                    "--y0",
                    format!(
                        "{} value(s) given but there are {} variable(s) ({})",
                        y0.len(),
                        names.len(),
                        names.join(", ")
                    ),
                ));
            }
            let t0 = check_finite("--t0", spec.t0.unwrap_or(0.0))?;
            let t_end = check_finite(
                "--t-end",
                spec.t_end
                    .ok_or_else(|| Error::arg("--t-end", "the end time is required with --rhs"))?,
            )?;
            let h = spec
                .h
                .ok_or_else(|| Error::arg("--h", "the step size is required with --rhs"))?;
            let opts = FixedOptions::new(h, t_end).map_err(|x| Error::arg("--h", x.to_string()))?;
            opts.validate(t0)
                .map_err(|x| Error::arg("--t-end", x.to_string()))?;
            let (traj, stats, trace) = run_on(&p, &scheme, t0, &y0, &opts, spec.trace)?;
            Ok(finish(
                "rhs".into(),
                spec.rhs.clone(),
                names,
                &scheme,
                h,
                t0,
                traj,
                stats,
                trace,
            ))
        }
    }
}

fn finish(
    problem: String,
    rhs: Vec<String>,
    components: Vec<String>,
    scheme: &Scheme,
    h: f64,
    t0: f64,
    trajectory: Vec<TrajectoryPoint>,
    stats: Stats,
    trace: Option<Vec<StepTrace>>,
) -> SolveOutput {
    let last = trajectory.last().expect("the driver observes the start");
    SolveOutput {
        problem,
        rhs,
        components,
        scheme: scheme.name().to_string(),
        h,
        t0,
        t: last.t,
        y: last.y.clone(),
        stats: StatsOut {
            steps: stats.steps,
            rejected: stats.rejected,
            rhs_evals: stats.rhs_evals,
        },
        trajectory,
        trace,
    }
}

/// Parses a comma-separated list of numbers for `flag`.
pub fn parse_vector(flag: &str, s: &str) -> Result<Vec<f64>> {
    s.split(',')
        .enumerate()
        .map(|(i, x)| {
            let x = x.trim();
            x.parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| {
                    Error::arg(
                        flag,
                        format!("value {} of '{s}' is '{x}', not a finite number", i + 1),
                    )
                })
        })
        .collect()
}

/// Parses `--var x,v`.
pub fn parse_vars(s: &str) -> Vec<String> {
    parse_name_list(s)
}

fn vec_text(v: &[f64]) -> String {
    if v.len() == 1 {
        fmt::sig(v[0], 8)
    } else {
        format!(
            "({})",
            v.iter()
                .map(|x| fmt::sig(*x, 8))
                .collect::<Vec<_>>()
                .join(", ")
        )
    }
}

/// The aligned table of the trajectory (and the trace, if any).
pub fn table(o: &SolveOutput) -> String {
    let mut s = String::new();
    if let Some(tr) = &o.trace {
        for st in tr {
            s.push_str(&format!(
                "step {}: t = {}, h = {}\n",
                st.step,
                fmt::sig(st.t, 10),
                fmt::sig(st.h, 10)
            ));
            let rows: Vec<Vec<String>> = st
                .stages
                .iter()
                .map(|g| {
                    vec![
                        format!("  stage {}", g.stage),
                        format!("t = {}", fmt::sig(g.t, 10)),
                        format!("state = {}", vec_text(&g.y)),
                        format!("slope k{} = {}", g.stage, vec_text(&g.slope)),
                    ]
                })
                .collect();
            let header = vec![String::new(); 4];
            let t = crate::output::aligned_table(&header, &rows);
            // Drop the empty header line of the aligned layout.
            s.push_str(t.split_once('\n').map_or("", |x| x.1));
            s.push_str(&format!(
                "  -> y({}) = {}\n",
                fmt::sig(st.t + st.h, 10),
                vec_text(&st.y)
            ));
        }
        s.push('\n');
    }
    let mut header = vec!["t".to_string()];
    header.extend(o.components.iter().cloned());
    let rows: Vec<Vec<String>> = o
        .trajectory
        .iter()
        .map(|p| {
            let mut r = vec![fmt::sig(p.t, 10)];
            r.extend(p.y.iter().map(|v| fmt::sig(*v, 10)));
            r
        })
        .collect();
    s.push_str(&crate::output::aligned_table(&header, &rows));
    s.push_str(&format!(
        "\n{} on {}: {} steps, {} rhs evaluations\n",
        o.scheme, o.problem, o.stats.steps, o.stats.rhs_evals
    ));
    s
}

/// The trajectory as CSV (full precision).
pub fn csv(o: &SolveOutput) -> String {
    let mut header = vec!["t".to_string()];
    header.extend(o.components.iter().cloned());
    let mut c = crate::output::Csv::new(&header);
    for p in &o.trajectory {
        let mut r = vec![crate::output::num(p.t)];
        r.extend(p.y.iter().map(|v| crate::output::num(*v)));
        c.row(&r);
    }
    c.as_str().to_string()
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
