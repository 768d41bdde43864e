//! `stepwise solve`: an ODE typed on the command line (through [`crate::expr`]) or taken from the zoo, solved with a
//! named scheme, with an optional trace of every Runge–Kutta stage.

pub use crate::expr::{Equations, ExprProblem, check_syntax};
use crate::{Error, Result, fmt};
use serde::Serialize;
use stepwise_ode::jacobian::JacobianMethod;
use stepwise_ode::schemes::Family;
use stepwise_ode::solver::{
    Drive, ExplicitRk, Method, Solver, SolverOptions, Stepper, build_solver,
};
use stepwise_ode::{
    AdaptiveOptions, FixedOptions, Problem, Sample, Scheme, Stats, integrate_adaptive,
    integrate_fixed, zoo,
};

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

impl<P: Problem + ?Sized> Method<P> for Tracer {
    fn name(&self) -> &str {
        Method::<P>::name(&self.rk)
    }

    fn order(&self) -> u32 {
        Method::<P>::order(&self.rk)
    }

    fn reset(&mut self, problem: &P, t0: f64, y0: &[f64]) -> stepwise_ode::Result<()> {
        self.steps.clear();
        self.rk.reset(problem, t0, y0)
    }

    fn t(&self) -> f64 {
        Method::<P>::t(&self.rk)
    }

    fn y(&self) -> &[f64] {
        Method::<P>::y(&self.rk)
    }

    fn stats(&self) -> &Stats {
        Method::<P>::stats(&self.rk)
    }
}

impl<P: Problem + ?Sized> Stepper<P> for Tracer {
    fn step(&mut self, problem: &P, h: f64) -> stepwise_ode::Result<()> {
        let t = Method::<P>::t(&self.rk);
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
            y: Method::<P>::y(&self.rk).to_vec(),
        });
        Ok(())
    }
}

/// What `stepwise solve` is asked: the problem, the scheme and its settings, as the command line spells
/// them (its flags are this struct's fields; vectors and parameters are parsed by [`solve`], which reports
/// a malformed one at its flag).
#[derive(Debug, Clone, Default, clap::Args)]
pub struct SolveSpec {
    /// A zoo problem (see `stepwise list`), instead of --rhs.
    #[arg(long, conflicts_with_all = ["rhs", "var", "accel"])]
    pub problem: Option<String>,
    /// Right-hand side of one equation, e.g. "6*y - 0.007*y^2"; repeat for systems (one per --var name).
    #[arg(long, allow_hyphen_values = true)]
    pub rhs: Vec<String>,
    /// Acceleration of one position variable, x'' = a(t, x, x_v) (x_v is the velocity of x); repeat for
    /// systems, one per --var name. Instead of --rhs; the initial state is --x0 and --v0.
    #[arg(long, allow_hyphen_values = true, conflicts_with = "rhs")]
    pub accel: Vec<String>,
    /// Comma-separated state variable names (default y, or y1, y2, ... for systems); with --accel the
    /// position names (default x, or x1, x2, ...). t is the time.
    #[arg(long)]
    pub var: Option<String>,
    /// A parameter of the expressions, NAME=VALUE; repeat, or several comma-separated (a=1,b=2). With
    /// --problem: one of the zoo problem's constants (e.g. van-der-pol's mu).
    #[arg(long, value_name = "NAME=VALUE", allow_hyphen_values = true)]
    pub param: Vec<String>,
    /// Initial positions with --accel, comma-separated in --var order.
    #[arg(long, allow_hyphen_values = true)]
    pub x0: Option<String>,
    /// Initial velocities with --accel, comma-separated in --var order.
    #[arg(long, allow_hyphen_values = true)]
    pub v0: Option<String>,
    /// An energy E(t, variables, velocities, parameters): its value at every sample and its drift
    /// max |E - E0| are added to the table, JSON and CSV.
    #[arg(long, allow_hyphen_values = true)]
    pub energy: Option<String>,
    /// Initial state, comma-separated (e.g. 1,0).
    #[arg(long, allow_hyphen_values = true)]
    pub y0: Option<String>,
    /// Start time (default 0, or the zoo problem's).
    #[arg(long, allow_hyphen_values = true)]
    pub t0: Option<f64>,
    /// End time (required with --rhs).
    #[arg(long, allow_hyphen_values = true)]
    pub t_end: Option<f64>,
    /// Step size of fixed-step schemes (required with --rhs; default the zoo problem's h_max); the initial
    /// step of adaptive schemes (default: chosen automatically).
    #[arg(long, allow_hyphen_values = true)]
    pub h: Option<f64>,
    /// Scheme name.
    #[arg(long, default_value = "rk4", help = scheme_help(), long_help = scheme_long_help())]
    pub scheme: String,
    /// Relative tolerance of adaptive schemes (default 1e-6).
    #[arg(long, allow_hyphen_values = true)]
    pub rtol: Option<f64>,
    /// Absolute tolerance of adaptive schemes (default 1e-9).
    #[arg(long, allow_hyphen_values = true)]
    pub atol: Option<f64>,
    /// Comma-separated output times for adaptive schemes (dense output; steps are not shortened to hit
    /// them); the trajectory then holds only these times.
    #[arg(long, value_name = "T1,T2,...", allow_hyphen_values = true)]
    pub t_eval: Option<String>,
    /// How implicit schemes get the Jacobian (`auto`, `analytic`, `finite-difference`, `dual`).
    #[arg(long, help = jacobian_help(), long_help = jacobian_help())]
    pub jacobian: Option<String>,
    /// Print every stage of every step (stage time, stage state, slope), as the slides do for RK4.
    #[arg(long)]
    pub trace: bool,
}

/// The help of `solve --scheme`, from the scheme registry.
pub fn scheme_help() -> String {
    format!(
        "Scheme name (see `stepwise list`); {} adapt their step",
        stepwise_ode::schemes::ADAPTIVE_NAMES.join(", ")
    )
}

/// The long help of `solve --scheme`: every scheme of the registry with its summary.
pub fn scheme_long_help() -> String {
    let w = stepwise_ode::schemes::NAMES
        .iter()
        .map(|n| n.len())
        .max()
        .unwrap_or(0);
    let mut s = scheme_help();
    s.push_str(":\n");
    for i in stepwise_ode::schemes::REGISTRY {
        let step = if i.adaptive { "adaptive" } else { "fixed" };
        s.push_str(&format!("\n  {:<w$}  {step:<8}  {}", i.name, i.summary));
    }
    s
}

/// The help of `solve --jacobian`, from the scheme registry and the Jacobian methods.
pub fn jacobian_help() -> String {
    let users: Vec<&str> = stepwise_ode::schemes::registry::using_jacobian()
        .map(|i| i.name)
        .collect();
    format!(
        "How the schemes that use a Jacobian ({}) get it: {} (auto: the problem's own, exact for --rhs \
         through symbolic differentiation, else finite differences; accepted for every scheme)",
        users.join(", "),
        JacobianMethod::NAMES.join(", ")
    )
}

/// The work counters of the output: the ODE crate's own, serialized directly (prefer [`Stats`]).
pub type StatsOut = Stats;

/// One stored state.
#[derive(Debug, Clone, Serialize)]
pub struct TrajectoryPoint {
    /// Time.
    pub t: f64,
    /// State.
    pub y: Vec<f64>,
    /// The `--energy` expression's value at this sample.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub energy: Option<f64>,
}

/// The result of a solve.
#[derive(Debug, Clone, Serialize)]
pub struct SolveOutput {
    /// Zoo name, or `"rhs"` for typed right-hand sides.
    pub problem: String,
    /// The right-hand sides as typed (empty for zoo problems).
    pub rhs: Vec<String>,
    /// The accelerations as typed (`--accel`; only then present).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub accel: Vec<String>,
    /// The parameters: those given with `--param` for typed equations, every named constant of a zoo
    /// problem (given or default).
    pub params: std::collections::BTreeMap<String, f64>,
    /// Component names.
    pub components: Vec<String>,
    /// Scheme name.
    pub scheme: String,
    /// `true` when the step size was adapted to the tolerances.
    pub adaptive: bool,
    /// Step size of a fixed-step run; the initial step of an adaptive run (`null`: chosen automatically).
    pub h: Option<f64>,
    /// Relative tolerance of an adaptive run (`null` for fixed steps).
    pub rtol: Option<f64>,
    /// Absolute tolerance of an adaptive run (`null` for fixed steps).
    pub atol: Option<f64>,
    /// How an implicit scheme obtained the Jacobian: `analytic` (the zoo's, or the symbolic derivatives of the typed
    /// `--rhs`), `finite-difference` or `dual`; `null` for explicit schemes.
    pub jacobian: Option<String>,
    /// Start time.
    pub t0: f64,
    /// Final time.
    pub t: f64,
    /// Final state.
    pub y: Vec<f64>,
    /// Work counters.
    pub stats: Stats,
    /// Every step, or only the `--t-eval` times when given.
    pub trajectory: Vec<TrajectoryPoint>,
    /// Every stage of every step, with `--trace`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub trace: Option<Vec<StepTrace>>,
    /// max |E − E₀| over the trajectory, with `--energy`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub energy_drift: Option<f64>,
}

/// A run's stored states and work.
struct Run {
    /// How an implicit scheme got its Jacobian (`auto` resolved), `None` for explicit schemes.
    jacobian: Option<String>,
    trajectory: Vec<TrajectoryPoint>,
    /// The state at the end of the integration (with `--t-eval` the trajectory may stop earlier).
    t: f64,
    y: Vec<f64>,
    stats: Stats,
    trace: Option<Vec<StepTrace>>,
}

/// The problem-independent part of a resolved request.
struct Setup<'a> {
    scheme: &'a Scheme,
    t0: f64,
    y0: &'a [f64],
    t_end: f64,
    h: Option<f64>,
    /// The output times (`--t-eval`), parsed.
    t_eval: Option<&'a [f64]>,
    spec: &'a SolveSpec,
}

fn run_fixed<P: Problem + ?Sized>(p: &P, s: &Setup<'_>) -> Result<Run> {
    let h = s.h.ok_or_else(|| {
        Error::arg(
            "--h",
            format!(
                "the step size is required with --rhs for the fixed-step scheme {}",
                s.scheme.name()
            ),
        )
    })?;
    let opts = FixedOptions::new(h, s.t_end).map_err(|x| Error::from_ode(x, Some("--h")))?;
    opts.validate(s.t0)
        .map_err(|x| Error::from_ode(x, Some("--t-end")))?;
    let trace_error = || {
        Error::arg(
            "--trace",
            format!(
                "--trace prints the stages of explicit Runge-Kutta schemes; scheme {} has none to print \
                 (use rk4, midpoint, euler, ...)",
                s.scheme.name()
            ),
        )
    };
    if s.spec.trace && s.scheme.family() != Family::ExplicitRungeKutta {
        return Err(trace_error());
    }
    // Building the solver checks that the scheme fits the problem (Verlet needs a second-order one, dual
    // numbers need a scalar-generic right-hand side) and the Jacobian method fits the scheme; the error
    // names the parameter, and so the flag.
    let solver = build_solver(s.scheme, p, s.t0, s.y0, Drive::Fixed, &solver_options(s)?)
        .map_err(|e| Error::from_ode(e, Some("--scheme")))?;
    let jacobian = solver.jacobian_method().map(|m| m.name().to_string());
    let mut traj = Vec::new();
    let obs = |t: f64, y: &[f64]| {
        traj.push(TrajectoryPoint {
            t,
            y: y.to_vec(),
            energy: None,
        })
    };
    let (stats, trace) = if s.spec.trace {
        let Solver::ExplicitRk(rk) = solver else {
            return Err(trace_error());
        };
        let mut tr = Tracer {
            rk: rk.with_trace(),
            steps: Vec::with_capacity(opts.steps_from(s.t0).min(1 << 20) as usize),
        };
        tr.reset(p, s.t0, s.y0)?;
        let stats = integrate_fixed(p, &mut tr, &opts, obs)?;
        (stats, Some(tr.steps))
    } else {
        let mut solver = solver.into_stepper();
        let stats = integrate_fixed(p, solver.as_mut(), &opts, obs)?;
        (stats, None)
    };
    let last = traj.last().expect("the driver observes the start");
    Ok(Run {
        jacobian,
        t: last.t,
        y: last.y.clone(),
        trajectory: traj,
        stats,
        trace,
    })
}

/// The solver options from `--jacobian` (`auto` when not given; the solver builder refuses any other method
/// for a scheme that uses no Jacobian).
fn solver_options(s: &Setup<'_>) -> Result<SolverOptions> {
    let jacobian = match &s.spec.jacobian {
        Some(n) => {
            JacobianMethod::by_name(n).map_err(|e| Error::from_ode(e, Some("--jacobian")))?
        }
        None => JacobianMethod::Auto,
    };
    Ok(SolverOptions::default().with_jacobian(jacobian))
}

fn run_adaptive<P: Problem + ?Sized>(p: &P, s: &Setup<'_>) -> Result<Run> {
    if s.spec.trace {
        return Err(Error::arg(
            "--trace",
            format!(
                "--trace prints fixed steps of explicit Runge-Kutta schemes; {} adapts its steps (use rk4, \
                 midpoint, euler, ...)",
                s.scheme.name()
            ),
        ));
    }
    let d = AdaptiveOptions::default();
    let rtol = s.spec.rtol.unwrap_or(d.rtol.get(0));
    let atol = s.spec.atol.unwrap_or(d.atol.get(0));
    let mut opts =
        AdaptiveOptions::new(rtol, atol).map_err(|e| Error::from_ode(e, Some("--rtol")))?;
    opts.h0 = s.h;
    if let Some(te) = s.t_eval {
        opts.t_eval = te.to_vec();
    }
    opts.validate(p.dim(), s.t0, s.t_end)
        .map_err(|e| Error::from_ode(e, Some("--t-end")))?;
    let solver = build_solver(
        s.scheme,
        p,
        s.t0,
        s.y0,
        Drive::Adaptive,
        &solver_options(s)?,
    )
    .map_err(|e| Error::from_ode(e, None))?;
    let jacobian = solver.jacobian_method().map(|m| m.name().to_string());
    let mut solver = solver.into_adaptive()?;
    let mut traj = Vec::new();
    let dense_only = !opts.t_eval.is_empty();
    let out = integrate_adaptive(p, solver.as_mut(), s.t_end, &opts, |sample| match sample {
        Sample::Start { t, y } | Sample::Step { t, y } if !dense_only => {
            traj.push(TrajectoryPoint {
                t,
                y: y.to_vec(),
                energy: None,
            })
        }
        Sample::Dense { t, y } if dense_only => traj.push(TrajectoryPoint {
            t,
            y: y.to_vec(),
            energy: None,
        }),
        _ => {}
    })
    .map_err(|e| match e {
        // The scheme is the wrong choice, not the solver broken: say which problem and what to use.
        stepwise_ode::Error::Stiff { .. } => Error::arg(
            "--scheme",
            format!(
                "{}: {e} (--scheme radau5, rodas4 or implicit-euler)",
                s.spec.problem.as_deref().unwrap_or("the --rhs system")
            ),
        ),
        e => e.into(),
    })?;
    Ok(Run {
        jacobian,
        trajectory: traj,
        t: out.t,
        y: solver.y().to_vec(),
        stats: out.stats,
        trace: None,
    })
}

/// Solves what `spec` asks.
pub fn solve(spec: &SolveSpec) -> Result<SolveOutput> {
    let vector =
        |flag: &str, v: &Option<String>| v.as_deref().map(|s| parse_vector(flag, s)).transpose();
    let t_eval = vector("--t-eval", &spec.t_eval)?;
    let y0_given = vector("--y0", &spec.y0)?;
    let params_given = parse_params(&spec.param)?;
    let x0 = vector("--x0", &spec.x0)?;
    let v0 = vector("--v0", &spec.v0)?;
    let vars = spec.var.as_deref().map(parse_vars);
    let scheme =
        Scheme::by_name(&spec.scheme).map_err(|e| Error::arg("--scheme", e.to_string()))?;
    let adaptive = scheme.is_adaptive();
    if !adaptive {
        for (flag, given) in [
            ("--rtol", spec.rtol.is_some()),
            ("--atol", spec.atol.is_some()),
            ("--t-eval", t_eval.is_some()),
        ] {
            if given {
                return Err(Error::arg(
                    flag,
                    format!(
                        "{flag} applies to adaptive schemes ({}); scheme {} takes fixed steps of --h",
                        stepwise_ode::schemes::ADAPTIVE_NAMES.join(", "),
                        scheme.name()
                    ),
                ));
            }
        }
    }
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
    let run = |p: &dyn Problem, setup: &Setup<'_>| {
        if adaptive {
            run_adaptive(p, setup)
        } else {
            run_fixed(p, setup)
        }
    };
    let params: std::collections::BTreeMap<String, f64>;
    let mut energy_of: Option<ExprProblem> = None;
    let (problem, rhs, components, t0, h, mut r) = match (&spec.problem, spec.rhs.is_empty()) {
        (Some(_), false) => {
            return Err(Error::arg(
                "--problem",
                "give either --problem or --rhs, not both",
            ));
        }
        (None, true) if !spec.accel.is_empty() => {
            let names = match &vars {
                Some(v) => v.clone(),
                None if spec.accel.len() == 1 => vec!["x".into()],
                None => (1..=spec.accel.len()).map(|i| format!("x{i}")).collect(),
            };
            if y0_given.is_some() {
                return Err(Error::arg(
                    "--y0",
                    "with --accel give the initial positions with --x0 and velocities with --v0",
                ));
            }
            let p = ExprProblem::from_equations(&Equations {
                accel: &spec.accel,
                vars: &names,
                params: &params_given,
                energy: spec.energy.as_deref(),
                ..Equations::default()
            })?;
            let mut y0 = Vec::new();
            for (flag, v) in [("--x0", &x0), ("--v0", &v0)] {
                let v = v.as_ref().ok_or_else(|| {
                    Error::arg(
                        flag,
                        format!(
                            "{flag} is required with --accel (comma-separated, in --var order)"
                        ),
                    )
                })?;
                if v.len() != names.len() {
                    return Err(Error::arg(
                        flag,
                        format!(
                            "{} value(s) given but there are {} position(s) ({})",
                            v.len(),
                            names.len(),
                            names.join(", ")
                        ),
                    ));
                }
                y0.extend_from_slice(v);
            }
            let (t0, r) = run_typed(
                &p,
                &y0,
                t_eval.as_deref(),
                spec,
                &scheme,
                &run,
                &check_finite,
            )?;
            params = p.params().iter().cloned().collect();
            energy_of = Some(p);
            (
                "rhs".to_string(),
                vec![],
                energy_of.as_ref().expect("set").names().to_vec(),
                t0,
                spec.h,
                r,
            )
        }
        (None, true) => {
            return Err(Error::arg(
                "--rhs",
                "give a right-hand side with --rhs, or a zoo problem with --problem",
            ));
        }
        (Some(name), true) => {
            for (flag, given) in [
                ("--energy", spec.energy.is_some()),
                ("--x0", x0.is_some()),
                ("--v0", v0.is_some()),
            ] {
                if given {
                    return Err(Error::arg(
                        flag,
                        format!(
                            "{flag} applies to typed equations (--rhs, --accel), not to --problem"
                        ),
                    ));
                }
            }
            let pairs: Vec<(&str, f64)> =
                params_given.iter().map(|(n, v)| (n.as_str(), *v)).collect();
            let e = zoo::get_with(name, &pairs).map_err(|e| {
                // An unknown problem is the --problem flag's fault, an unknown parameter --param's.
                let flag = if zoo::NAMES.contains(&name.as_str()) {
                    "--param"
                } else {
                    "--problem"
                };
                Error::arg(flag, e.to_string())
            })?;
            for (p, v) in &params_given {
                if !v.is_finite() {
                    return Err(Error::arg(
                        "--param",
                        format!("'{p}' has the value {v}, not a finite number"),
                    ));
                }
            }
            let info = zoo::REGISTRY
                .iter()
                .find(|i| i.name == name)
                .expect("get succeeded");
            params = info
                .params()
                .iter()
                .map(|p| {
                    let v = params_given
                        .iter()
                        .find(|(n, _)| n == p.name)
                        .map_or(p.default, |x| x.1);
                    (p.name.to_string(), v)
                })
                .collect();
            let t0 = check_finite("--t0", spec.t0.unwrap_or(e.t0))?;
            let y0 = y0_given.clone().unwrap_or_else(|| e.y0.clone());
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
            // Fixed steps default to the zoo's h_max; adaptive runs choose their initial step.
            let h = spec.h.or((!adaptive).then_some(e.h_max));
            let setup = Setup {
                scheme: &scheme,
                t0,
                y0: &y0,
                t_end,
                h,
                t_eval: t_eval.as_deref(),
                spec,
            };
            let r = run(e.problem.as_ref(), &setup)?;
            (
                e.name.to_string(),
                vec![],
                e.components.iter().map(|s| s.to_string()).collect(),
                t0,
                h,
                r,
            )
        }
        (None, false) => {
            let names = match &vars {
                Some(v) => v.clone(),
                None if spec.rhs.len() == 1 => vec!["y".into()],
                None => (1..=spec.rhs.len()).map(|i| format!("y{i}")).collect(),
            };
            for (flag, given) in [("--x0", x0.is_some()), ("--v0", v0.is_some())] {
                if given {
                    return Err(Error::arg(
                        flag,
                        format!("{flag} gives the initial state of --accel; with --rhs use --y0"),
                    ));
                }
            }
            let p = ExprProblem::from_equations(&Equations {
                rhs: &spec.rhs,
                vars: &names,
                params: &params_given,
                energy: spec.energy.as_deref(),
                ..Equations::default()
            })?;
            let y0 = y0_given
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
            let (t0, r) = run_typed(
                &p,
                &y0,
                t_eval.as_deref(),
                spec,
                &scheme,
                &run,
                &check_finite,
            )?;
            params = p.params().iter().cloned().collect();
            energy_of = Some(p);
            ("rhs".to_string(), spec.rhs.clone(), names, t0, spec.h, r)
        }
    };
    // The energy is evaluated on the stored samples after the run: the solve itself is untouched by it.
    let mut energy_drift = None;
    if let Some(p) = energy_of.as_ref().filter(|p| p.has_energy()) {
        let mut e0 = None;
        let mut drift = 0.0f64;
        for pt in &mut r.trajectory {
            let e = p.energy(pt.t, &pt.y).unwrap_or(f64::NAN);
            pt.energy = Some(e);
            let e0 = *e0.get_or_insert(e);
            // NaN propagates (max would drop it): a non-finite energy is reported, not hidden.
            let d = (e - e0).abs();
            drift = if d.is_nan() || drift.is_nan() {
                f64::NAN
            } else {
                drift.max(d)
            };
        }
        if drift.is_nan() {
            return Err(Error::arg(
                "--energy",
                "the energy is not a finite number along the trajectory (a domain error such as ln of a negative number)",
            ));
        }
        energy_drift = Some(drift);
    }
    Ok(SolveOutput {
        problem,
        rhs,
        accel: spec.accel.clone(),
        params,
        energy_drift,
        components,
        scheme: scheme.name().to_string(),
        adaptive,
        h,
        rtol: adaptive.then(|| spec.rtol.unwrap_or(AdaptiveOptions::default().rtol.get(0))),
        atol: adaptive.then(|| spec.atol.unwrap_or(AdaptiveOptions::default().atol.get(0))),
        jacobian: r.jacobian,
        t0,
        t: r.t,
        y: r.y,
        stats: r.stats,
        trajectory: r.trajectory,
        trace: r.trace,
    })
}

/// Runs a typed problem: the start and end time from the spec (the end time is required), then the solve.
fn run_typed(
    p: &ExprProblem,
    y0: &[f64],
    t_eval: Option<&[f64]>,
    spec: &SolveSpec,
    scheme: &Scheme,
    run: &dyn Fn(&dyn Problem, &Setup<'_>) -> Result<Run>,
    check_finite: &dyn Fn(&str, f64) -> Result<f64>,
) -> Result<(f64, Run)> {
    let t0 = check_finite("--t0", spec.t0.unwrap_or(0.0))?;
    let t_end = check_finite(
        "--t-end",
        spec.t_end.ok_or_else(|| {
            Error::arg("--t-end", "the end time is required with --rhs and --accel")
        })?,
    )?;
    let setup = Setup {
        scheme,
        t0,
        y0,
        t_end,
        h: spec.h,
        t_eval,
        spec,
    };
    Ok((t0, run(p, &setup)?))
}

/// Parses `--param` values: `NAME=VALUE`, several comma-separated in one (`a=1,b=2`); a value in any
/// spelling of a number (`2`, `.5`, `1e-3`, `-3E+7`).
pub fn parse_params(values: &[String]) -> Result<Vec<(String, f64)>> {
    let mut out = Vec::new();
    for s in values {
        for item in s.split(',') {
            let item = item.trim();
            let Some((n, v)) = item.split_once('=') else {
                return Err(Error::arg(
                    "--param",
                    format!("'{item}' is not NAME=VALUE (e.g. --param mu=1e3, or --param a=1,b=2)"),
                ));
            };
            let (n, v) = (n.trim(), v.trim());
            let x = v
                .parse::<f64>()
                .ok()
                .filter(|x| x.is_finite())
                .ok_or_else(|| {
                    Error::arg(
                        "--param",
                        format!("the value of '{n}' is '{v}', not a finite number"),
                    )
                })?;
            out.push((n.to_string(), x));
        }
    }
    Ok(out)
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
    s.split(',').map(|x| x.trim().to_string()).collect()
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

/// The aligned table of the trajectory (and the trace, if any); with `stats`, every work counter after it.
pub fn table(o: &SolveOutput, stats: bool) -> String {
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
    if o.energy_drift.is_some() {
        header.push("energy".into());
    }
    let rows: Vec<Vec<String>> = o
        .trajectory
        .iter()
        .map(|p| {
            let mut r = vec![fmt::sig(p.t, 10)];
            r.extend(p.y.iter().map(|v| fmt::sig(*v, 10)));
            r.extend(p.energy.map(|e| fmt::sig(e, 10)));
            r
        })
        .collect();
    s.push_str(&crate::output::aligned_table(&header, &rows));
    let how = if o.adaptive {
        format!(
            "adaptive, rtol {}, atol {}",
            fmt::sig(o.rtol.unwrap_or(f64::NAN), 3),
            fmt::sig(o.atol.unwrap_or(f64::NAN), 3)
        )
    } else {
        format!("h = {}", o.h.map_or("?".into(), |h| fmt::sig(h, 10)))
    };
    s.push_str(&format!(
        "\n{} on {} ({how}): y({}) = {}; {} steps, {} rejected, {} rhs evaluations\n",
        o.scheme,
        o.problem,
        fmt::sig(o.t, 10),
        vec_text(&o.y),
        o.stats.steps,
        o.stats.rejected,
        o.stats.rhs_evals
    ));
    if let Some(d) = o.energy_drift {
        s.push_str(&format!("energy drift max |E - E0| = {}\n", fmt::sig(d, 4)));
    }
    if stats {
        let st = &o.stats;
        let rows: Vec<Vec<String>> = [
            ("steps (accepted)", st.steps),
            ("rejected steps", st.rejected),
            ("rhs evaluations", st.rhs_evals),
            ("jacobian evaluations", st.jac_evals),
            ("rhs evaluations in jacobians", st.jac_rhs_evals),
            ("LU factorizations", st.lu_factorizations),
            ("newton iterations", st.newton_iterations),
            ("linear solves", st.linear_solves),
            ("newton failures", st.newton_failures),
            ("step halvings", st.step_halvings),
            ("rejected for newton/singular", st.rejected_newton),
        ]
        .iter()
        .map(|(k, v)| vec![k.to_string(), v.to_string()])
        .collect();
        s.push_str("\nstatistics\n");
        s.push_str(&crate::output::aligned_table(
            &["counter".to_string(), "value".to_string()],
            &rows,
        ));
        if let Some(j) = &o.jacobian {
            s.push_str(&format!("jacobian: {j}\n"));
        }
    }
    s
}

/// The trajectory as CSV (full precision).
pub fn csv(o: &SolveOutput) -> String {
    let mut header = vec!["t".to_string()];
    header.extend(o.components.iter().cloned());
    if o.energy_drift.is_some() {
        header.push("energy".into());
    }
    let mut c = crate::output::Csv::new(&header);
    for p in &o.trajectory {
        let mut r = vec![crate::output::num(p.t)];
        r.extend(p.y.iter().map(|v| crate::output::num(*v)));
        r.extend(p.energy.map(crate::output::num));
        c.row(&r);
    }
    c.as_str().to_string()
}

/// An axis label for a component: a velocity of second-order input says whose.
fn axis_name(o: &SolveOutput, c: &str) -> String {
    match c.strip_suffix("_v") {
        Some(x) if !o.accel.is_empty() && o.components.iter().any(|n| n == x) => {
            format!("{c} (velocity of {x})")
        }
        _ => c.to_string(),
    }
}

/// The chart of a solve (from its data; no solver runs here): every component against t, or with `phase`
/// = `[a, b]` the phase portrait of component b against component a, with the start marked.
pub fn chart(o: &SolveOutput, phase: Option<&[String]>) -> Result<crate::render::plot::Chart> {
    use crate::render::plot::{Axis, Chart, Item, color};
    let what = if o.problem == "rhs" {
        "typed equations".to_string()
    } else {
        o.problem.clone()
    };
    let how = if o.adaptive {
        format!("rtol {}", fmt::sig(o.rtol.unwrap_or(f64::NAN), 3))
    } else {
        format!("h = {}", o.h.map_or("?".into(), |h| fmt::sig(h, 4)))
    };
    let index = |name: &str| {
        o.components.iter().position(|c| c == name).ok_or_else(|| {
            Error::arg(
                "--plot",
                format!(
                    "'{name}' is no component; the components are {}",
                    o.components.join(", ")
                ),
            )
        })
    };
    match phase {
        Some(ab) => {
            let [a, b] = ab else {
                return Err(Error::arg(
                    "--plot",
                    format!(
                        "give two components, e.g. --plot {}",
                        o.components.join(",")
                    ),
                ));
            };
            let (i, j) = (index(a)?, index(b)?);
            let pts: Vec<(f64, f64)> = o.trajectory.iter().map(|p| (p.y[i], p.y[j])).collect();
            let mut c = Chart::new(
                format!("Phase portrait, {} ({what}, {how})", o.scheme),
                Axis::fit(axis_name(o, a), pts.iter().map(|p| p.0)),
                Axis::fit(axis_name(o, b), pts.iter().map(|p| p.1)),
            );
            let start = pts[0];
            c.items.push(Item::line(
                pts,
                color(0),
                format!(
                    "({a}, {b}) from t = {} to {}",
                    fmt::sig(o.t0, 4),
                    fmt::sig(o.t, 4)
                ),
            ));
            c.items
                .push(Item::line(vec![start], color(1), "start").with_markers(5));
            Ok(c)
        }
        None => {
            let all = o.trajectory.iter().flat_map(|p| p.y.iter().copied());
            let mut c = Chart::new(
                format!("Solution, {} ({what}, {how})", o.scheme),
                Axis::fit("time t", o.trajectory.iter().map(|p| p.t)),
                Axis::fit(o.components.join(", "), all),
            );
            for (k, name) in o.components.iter().enumerate() {
                let pts = o.trajectory.iter().map(|p| (p.t, p.y[k])).collect();
                c.items.push(Item::line(pts, color(k), name.as_str()));
            }
            if let Some(d) = o.energy_drift {
                c.notes
                    .push(format!("energy drift max |E - E0| = {}", fmt::sig(d, 3)));
            }
            Ok(c)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Implicit Euler on Robertson at h = 0.1 halves 9 steps after Newton failures (measured); each halving
    /// is an attempt rejected for Newton, none for the error test (fixed steps have none).
    #[test]
    fn newton_rejections_are_counted_apart() {
        let spec = SolveSpec {
            problem: Some("robertson".into()),
            scheme: "implicit-euler".into(),
            ..SolveSpec::default()
        };
        let st = solve(&spec).unwrap().stats;
        assert_eq!(st.rejected_newton, 9);
        assert_eq!(st.rejected_newton, st.step_halvings);
        assert_eq!(st.rejected, 0);
        assert!(table(&solve(&spec).unwrap(), true).contains("rejected for newton/singular"));
    }

    #[test]
    fn stiff_problem_with_an_explicit_pair_is_a_clear_error() {
        let spec = SolveSpec {
            problem: Some("van-der-pol".into()),
            scheme: "dopri5".into(),
            ..SolveSpec::default()
        };
        let msg = solve(&spec).unwrap_err().to_string();
        for part in ["--scheme", "van-der-pol", "stiff", "dopri5", "rodas4"] {
            assert!(msg.contains(part), "{part} missing in: {msg}");
        }
    }
}
