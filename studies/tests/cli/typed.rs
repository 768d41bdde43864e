//! Typed equations as the literature writes them (issue 18): parameters, errors in our own words,
//! second-order input with an energy, the solve chart and CSV files, and the expression language against a
//! reference evaluator (proptest).

use super::commands::{failure, ok_json, stepwise};
use proptest::prelude::*;
use serde_json::Value;
use stepwise_ode::Problem;
use stepwise_studies::expr::{Equations, ExprProblem};

fn f(v: &Value) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("{v} is not a number"))
}

#[test]
fn parameters_in_expressions_and_on_zoo_problems() {
    let a = ok_json(&[
        "solve", "--rhs", "-k*y + c", "--param", "k=2", "--param", "c=.5", "--y0", "1", "--t-end",
        "1", "--h", "0.1", "--json",
    ]);
    let b = ok_json(&[
        "solve",
        "--rhs",
        "-2*y + 0.5",
        "--y0",
        "1",
        "--t-end",
        "1",
        "--h",
        "0.1",
        "--json",
    ]);
    assert_eq!(a["y"], b["y"]);
    assert_eq!(a["params"]["k"], 2.0);
    assert_eq!(a["params"]["c"], 0.5);
    let c = ok_json(&[
        "solve",
        "--rhs",
        "-k*y + c",
        "--param",
        "k=2e0,c=5E-1",
        "--y0",
        "1",
        "--t-end",
        "1",
        "--h",
        "0.1",
        "--json",
    ]);
    assert_eq!(a["y"], c["y"]);
    // Undefined: named, with the hint.
    let e = failure(
        &[
            "solve", "--rhs", "-mu*y", "--y0", "1", "--t-end", "1", "--h", "0.1",
        ],
        1,
    );
    assert!(
        e.contains("--rhs") && e.contains("'mu'") && e.contains("declare it with --param mu=VALUE"),
        "{e}"
    );
    // Unused, clashing, malformed.
    let e = failure(
        &[
            "solve", "--rhs", "-y", "--param", "q=1", "--y0", "1", "--t-end", "1", "--h", "0.1",
        ],
        1,
    );
    assert!(e.contains("--param") && e.contains("'q'"), "{e}");
    for clash in ["y=1", "t=1", "pi=3", "sin=1", "e=2"] {
        let e = failure(
            &[
                "solve", "--rhs", "-y", "--param", clash, "--y0", "1", "--t-end", "1", "--h", "0.1",
            ],
            1,
        );
        assert!(e.contains("--param"), "{clash}: {e}");
    }
    let e = failure(
        &[
            "solve", "--rhs", "-k*y", "--param", "k", "--y0", "1", "--t-end", "1", "--h", "0.1",
        ],
        1,
    );
    assert!(e.contains("--param") && e.contains("NAME=VALUE"), "{e}");
    // Zoo: the constant is set, the JSON reports it; an unknown one lists those the zoo has.
    let v = ok_json(&[
        "solve",
        "--problem",
        "van-der-pol",
        "--param",
        "mu=100",
        "--scheme",
        "radau5",
        "--t-end",
        "1",
        "--json",
    ]);
    assert_eq!(v["params"]["mu"], 100.0);
    let d = ok_json(&[
        "solve",
        "--problem",
        "van-der-pol",
        "--scheme",
        "radau5",
        "--t-end",
        "1",
        "--json",
    ]);
    assert_eq!(d["params"]["mu"], 1000.0);
    assert_ne!(v["y"], d["y"]);
    let e = failure(&["solve", "--problem", "van-der-pol", "--param", "nu=1"], 1);
    let names: Vec<&str> = stepwise_ode::zoo::REGISTRY
        .iter()
        .find(|i| i.name == "van-der-pol")
        .unwrap()
        .params()
        .iter()
        .map(|p| p.name)
        .collect();
    assert!(e.contains("--param") && e.contains("'nu'"), "{e}");
    for n in names {
        assert!(e.contains(n), "{n} missing in {e}");
    }
    // Symbolic Jacobians with parameters: exact, no finite differences.
    let j = ok_json(&[
        "solve",
        "--rhs",
        "-k*(y - cos(t))",
        "--param",
        "k=1e3",
        "--y0",
        "0",
        "--t-end",
        "1",
        "--h",
        "0.01",
        "--scheme",
        "implicit-euler",
        "--json",
    ]);
    assert_eq!(j["jacobian"], "analytic");
    assert_eq!(j["stats"]["jac_rhs_evals"], 0);
}

#[test]
fn errors_name_the_flag_and_point_at_the_token() {
    let e = failure(
        &[
            "solve", "--var", "x,v", "--rhs", "v", "--rhs", "-x*(1+", "--y0", "1,0", "--t-end",
            "1", "--h", "0.1",
        ],
        1,
    );
    assert!(e.contains("--rhs (number 2, for v')"), "{e}");
    let lines: Vec<&str> = e.lines().collect();
    let src = lines.iter().position(|l| l.trim() == "-x*(1+").unwrap();
    assert_eq!(lines[src + 1].find('^'), Some(lines[src].len()));
    // Size and nesting are budgeted with a clear error.
    let deep = format!("{}y{}", "(".repeat(500), ")".repeat(500));
    let e = failure(
        &[
            "solve", "--rhs", &deep, "--y0", "1", "--t-end", "1", "--h", "0.1",
        ],
        1,
    );
    assert!(e.contains("nests deeper"), "{e}");
    let long = "y+".repeat(60_000) + "y";
    let e = failure(
        &[
            "solve", "--rhs", &long, "--y0", "1", "--t-end", "1", "--h", "0.1",
        ],
        1,
    );
    assert!(e.contains("at most"), "{e}");
}

/// A 10,000-character expression parses, differentiates and runs in well under a second (it took over
/// 20 s and overflowed the stack before the expression language had its own parser).
#[test]
fn long_expressions_are_linear() {
    let src = (0..1700)
        .map(|i| format!("{}*y", i % 7 + 1))
        .collect::<Vec<_>>()
        .join(" + ");
    assert!(src.len() > 10_000);
    let start = std::time::Instant::now();
    let p = ExprProblem::new(&[src], &["y".into()]).unwrap();
    let mut d = [0.0];
    p.rhs(0.0, &[1.0], &mut d);
    let mut j = [0.0];
    assert!(p.jacobian(0.0, &[1.0], &mut j));
    let want: f64 = (0..1700).map(|i| (i % 7 + 1) as f64).sum();
    assert_eq!((d[0], j[0]), (want, want));
    assert!(start.elapsed().as_secs_f64() < 2.0, "{:?}", start.elapsed());
}

/// Robertson typed with parameters in scientific notation against the Test Set for IVP Solvers'
/// reference at t = 1e11 (F. Mazzia and C. Magherini, Test Set for IVP Solvers, release 2.4, problem ROBER:
/// y = (0.2083340149701255e-7, 0.8333360770334713e-13, 0.9999999791665050)), and against the zoo's
/// `robertson` at t = 40.
#[test]
fn robertson_typed_matches_the_test_set() {
    let run = |scheme: &str, t_end: &str| {
        ok_json(&[
            "solve",
            "--var",
            "y1,y2,y3",
            "--rhs",
            "y2*y3*k3 - y1*k1",
            "--rhs",
            "y1*k1 - y2*y3*k3 - y2*y2*k2",
            "--rhs",
            "y2*y2*k2",
            "--param",
            "k1=4e-2,k2=3E+7,k3=1e4",
            "--y0",
            "1,0,0",
            "--t-end",
            t_end,
            "--scheme",
            scheme,
            "--rtol",
            "1e-8",
            "--atol",
            "1e-14",
            "--json",
        ])
    };
    let reference = [
        0.2083340149701255e-7,
        0.8333360770334713e-13,
        0.999_999_979_166_505,
    ];
    for scheme in ["radau5", "rodas4"] {
        let v = run(scheme, "1e11");
        for (k, r) in reference.iter().enumerate() {
            let y = f(&v["y"][k]);
            let rel = (y - r).abs() / r.abs();
            eprintln!("{scheme} y{} at 1e11: relative error {rel:.2e}", k + 1);
            assert!(rel < 1e-6, "{scheme} y{}: {y} vs {r} ({rel:e})", k + 1);
        }
        let typed = run(scheme, "40");
        let zoo = ok_json(&[
            "solve",
            "--problem",
            "robertson",
            "--scheme",
            scheme,
            "--rtol",
            "1e-8",
            "--atol",
            "1e-14",
            "--json",
        ]);
        for k in 0..3 {
            let (a, b) = (f(&typed["y"][k]), f(&zoo["y"][k]));
            eprintln!("{scheme} y{} at 40: typed - zoo = {:.2e}", k + 1, a - b);
            assert!(
                (a - b).abs() <= 1e-10 * b.abs().max(1e-300),
                "{scheme} y{}: {a} vs {b}",
                k + 1
            );
        }
    }
}

fn pendulum(scheme: &str, steps: u32) -> Value {
    let t_end = format!("{}", f64::from(steps) * 0.1);
    ok_json(&[
        "solve",
        "--var",
        "x",
        "--accel",
        "-sin(x)",
        "--x0",
        "1",
        "--v0",
        "0",
        "--energy",
        "0.5*x_v^2 - cos(x)",
        "--t-end",
        &t_end,
        "--h",
        "0.1",
        "--scheme",
        scheme,
        "--json",
    ])
}

/// The lecture's pendulum lesson from the command line: velocity Verlet keeps the energy within a bounded
/// band over 10⁴ steps; explicit Euler's energy grows.
#[test]
fn pendulum_energy_verlet_bounded_euler_grows() {
    let v = pendulum("velocity-verlet", 10_000);
    assert_eq!(v["components"], serde_json::json!(["x", "x_v"]));
    let drift = f(&v["energy_drift"]);
    let half = f(&pendulum("velocity-verlet", 5_000)["energy_drift"]);
    eprintln!("velocity-verlet drift {drift:.3e} (5000 steps: {half:.3e})");
    assert!(drift < 1e-2, "{drift}");
    // Bounded: doubling the run does not grow the drift.
    assert!(drift < 1.1 * half, "{drift} vs {half}");
    let e = pendulum("euler", 10_000);
    let ed = f(&e["energy_drift"]);
    let eh = f(&pendulum("euler", 5_000)["energy_drift"]);
    eprintln!("euler drift {ed:.3e} (5000 steps: {eh:.3e})");
    assert!(ed > 1.0 && ed > 1.5 * eh, "{ed} vs {eh}");
    let traj = e["trajectory"].as_array().unwrap();
    assert!(traj.iter().all(|p| p["energy"].is_number()));
    // Every scheme takes second-order input: the Verlet family natively, the others on (x, x_v).
    for scheme in [
        "verlet",
        "symplectic-euler",
        "yoshida4",
        "rk4",
        "dopri5",
        "radau5",
    ] {
        let v = pendulum(scheme, 100);
        assert!(
            f(&v["energy_drift"]) < 0.2,
            "{scheme}: {}",
            v["energy_drift"]
        );
    }
    // A velocity-dependent force is the Verlet family's clear error, and fine for Runge-Kutta.
    let e = failure(
        &[
            "solve",
            "--accel",
            "-x - 0.1*x_v",
            "--x0",
            "1",
            "--v0",
            "0",
            "--t-end",
            "1",
            "--h",
            "0.1",
            "--scheme",
            "velocity-verlet",
        ],
        1,
    );
    assert!(e.contains("--scheme") && e.contains("velocity"), "{e}");
    ok_json(&[
        "solve",
        "--accel",
        "-x - 0.1*x_v",
        "--x0",
        "1",
        "--v0",
        "0",
        "--t-end",
        "1",
        "--h",
        "0.1",
        "--json",
    ]);
}

#[test]
fn solve_writes_csv_and_svg_files() {
    let d = tempfile::tempdir().unwrap();
    let csv = d.path().join("p.csv");
    let svg = d.path().join("p.svg");
    let phase = d.path().join("phase.svg");
    let base = [
        "solve",
        "--accel",
        "-sin(x)",
        "--x0",
        "1",
        "--v0",
        "0",
        "--energy",
        "0.5*x_v^2 - cos(x)",
        "--t-end",
        "10",
        "--h",
        "0.1",
        "--scheme",
        "velocity-verlet",
    ];
    let mut a: Vec<&str> = base.to_vec();
    a.extend([
        "--csv",
        csv.to_str().unwrap(),
        "--svg",
        svg.to_str().unwrap(),
    ]);
    let o = stepwise(&a);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = std::fs::read_to_string(&csv).unwrap();
    assert_eq!(text.lines().next(), Some("t,x,x_v,energy"));
    assert_eq!(text.lines().count(), 102);
    let s = String::from_utf8(o.stdout).unwrap();
    assert!(s.contains("energy drift"), "{s}");
    let mut a: Vec<&str> = base.to_vec();
    a.extend(["--svg", phase.to_str().unwrap(), "--plot", "x,x_v", "--csv"]);
    let o = stepwise(&a);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(
        String::from_utf8(o.stdout)
            .unwrap()
            .starts_with("t,x,x_v,energy\n")
    );
    for p in [&svg, &phase] {
        roxmltree::Document::parse(&std::fs::read_to_string(p).unwrap()).expect("valid SVG");
    }
    let mut a: Vec<&str> = base.to_vec();
    a.extend(["--svg", phase.to_str().unwrap(), "--plot", "x,nope"]);
    let e = failure(&a, 1);
    assert!(e.contains("--plot") && e.contains("'nope'"), "{e}");
}

/// A random expression over x, y, t and the parameters a, b, with its value computed directly.
#[derive(Debug, Clone)]
enum E {
    Num(f64),
    Var(usize),
    Neg(Box<E>),
    Bin(char, Box<E>, Box<E>),
    Call(&'static str, Box<E>),
}

const NAMES: [&str; 5] = ["t", "x", "y", "a", "b"];

impl E {
    /// Fully parenthesised, numbers in a random one of their spellings.
    fn text(&self, style: usize) -> String {
        match self {
            E::Num(v) => match style % 3 {
                0 => format!("{v:?}"),
                1 => format!("{v:e}"),
                _ => format!("{}", v).to_uppercase(),
            },
            E::Var(k) => NAMES[*k].to_string(),
            E::Neg(a) => format!("(-{})", a.text(style + 1)),
            E::Bin(op, a, b) => format!("({} {op} {})", a.text(style + 1), b.text(style + 2)),
            E::Call(f, a) => format!("{f}({})", a.text(style + 1)),
        }
    }

    /// The reference evaluator: frame = [t, x, y, a, b].
    fn eval(&self, v: &[f64; 5]) -> f64 {
        match self {
            E::Num(x) => *x,
            E::Var(k) => v[*k],
            E::Neg(a) => -a.eval(v),
            E::Bin(op, a, b) => {
                let (a, b) = (a.eval(v), b.eval(v));
                match op {
                    '+' => a + b,
                    '-' => a - b,
                    '*' => a * b,
                    '/' => a / b,
                    _ => a.powf(b),
                }
            }
            E::Call(f, a) => {
                let a = a.eval(v);
                match *f {
                    "sin" => a.sin(),
                    "cos" => a.cos(),
                    "exp" => a.exp(),
                    "atan" => a.atan(),
                    _ => a.abs(),
                }
            }
        }
    }
}

fn expr() -> impl Strategy<Value = E> {
    let leaf = prop_oneof![
        (0.0f64..1e3).prop_map(E::Num),
        (1e-8f64..1e8).prop_map(E::Num),
        (0usize..5).prop_map(E::Var),
    ];
    leaf.prop_recursive(5, 40, 2, |inner| {
        prop_oneof![
            inner.clone().prop_map(|a| E::Neg(Box::new(a))),
            (
                prop::sample::select(vec!['+', '-', '*', '/', '^']),
                inner.clone(),
                inner.clone()
            )
                .prop_map(|(o, a, b)| E::Bin(o, Box::new(a), Box::new(b))),
            (
                prop::sample::select(vec!["sin", "cos", "exp", "atan", "abs"]),
                inner
            )
                .prop_map(|(f, a)| E::Call(f, Box::new(a))),
        ]
    })
}

proptest! {
    #![proptest_config(stepwise_tests::proptest_config(256, "studies-expr.txt"))]

    /// Well-formed expressions with parameters evaluate as the reference evaluator does, bit for bit.
    #[test]
    fn expressions_evaluate_like_the_reference(
        e in expr(),
        style in 0usize..3,
        v in prop::array::uniform5(-3.0f64..3.0),
    ) {
        let src = e.text(style);
        let params = vec![("a".to_string(), v[3]), ("b".to_string(), v[4])];
        // Add every name once so no parameter goes unused.
        let full = format!("({src}) + 0*(t + x + y + a + b)");
        let rhs = [full.clone(), "x".to_string()];
        let p = ExprProblem::from_equations(&Equations {
            rhs: &rhs,
            vars: &["x".into(), "y".into()],
            params: &params,
            ..Equations::default()
        })
        .map_err(|err| TestCaseError::fail(format!("{full}: {err}")))?;
        let mut d = [0.0; 2];
        p.rhs(v[0], &[v[1], v[2]], &mut d);
        let want = e.eval(&v) + 0.0 * (v[0] + v[1] + v[2] + v[3] + v[4]);
        prop_assert!(
            d[0].to_bits() == want.to_bits() || (d[0].is_nan() && want.is_nan()),
            "{full}: {} vs {want}", d[0]
        );
    }

    /// Malformed strings never panic, and their errors name the flag and a column inside the string.
    #[test]
    fn malformed_expressions_are_located(src in "[xy0-9.eE+*/^() ,$a-z-]{0,40}") {
        let rhs = [src.clone()];
        if let Err(err) = ExprProblem::new(&rhs, &["x".into()]) {
            let msg = err.to_string();
            prop_assert!(msg.contains("--rhs"), "{src:?}: {msg}");
            let lines: Vec<&str> = msg.lines().collect();
            let i = lines.iter().position(|l| *l == format!("    {src}"));
            prop_assert!(i.is_some(), "{src:?} not echoed: {msg}");
            let caret = lines[i.unwrap() + 1];
            prop_assert!(caret.trim_start() == "^", "{msg}");
            let col = caret.find('^').unwrap() - 4;
            prop_assert!(col <= src.chars().count(), "{src:?}: column {col}: {msg}");
        }
    }
}
