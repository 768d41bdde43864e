//! Smoke tests of every subcommand at quick size, checking the data (not pixels), the worked example's
//! numbers, exit codes and error messages, and the reproduce gallery's integrity.

use serde_json::Value;
use std::path::Path;
use std::process::{Command, Output};

pub(crate) fn stepwise(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_stepwise"))
        .args(args)
        .output()
        .expect("the binary runs")
}

pub(crate) fn ok_json(args: &[&str]) -> Value {
    let o = stepwise(args);
    assert!(
        o.status.success(),
        "stepwise {args:?} failed: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert!(
        o.stderr.is_empty(),
        "stderr should be silent: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    serde_json::from_slice(&o.stdout).expect("stdout is JSON")
}

pub(crate) fn failure(args: &[&str], code: i32) -> String {
    let o = stepwise(args);
    assert_eq!(
        o.status.code(),
        Some(code),
        "stepwise {args:?}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert!(o.stdout.is_empty(), "nothing on stdout on failure");
    String::from_utf8_lossy(&o.stderr).into_owned()
}

#[track_caller]
fn close(v: &Value, want: f64, tol: f64) {
    let x = v.as_f64().unwrap_or_else(|| panic!("{v} is not a number"));
    assert!(
        (x - want).abs() <= tol,
        "{x} differs from {want} by more than {tol}"
    );
}

fn keys(v: &Value) -> Vec<&str> {
    v.as_object()
        .expect("object")
        .keys()
        .map(String::as_str)
        .collect()
}

#[test]
fn example_logistic_reproduces_the_worked_example() {
    let d = ok_json(&["example", "logistic", "--json"]);
    for k in ["h", "y0", "exact", "euler", "rk4"] {
        assert!(keys(&d).contains(&k), "missing key {k}");
    }
    for k in ["slope", "y"] {
        assert!(keys(&d["euler"]).contains(&k));
    }
    for k in ["k1", "k2", "k3", "k4", "y"] {
        assert!(keys(&d["rk4"]).contains(&k));
    }
    close(&d["h"], 0.5, 0.0);
    close(&d["y0"], 10.0, 0.0);
    close(&d["rk4"]["k1"], 59.3, 1e-12);
    close(&d["rk4"]["k2"], 144.636, 5e-4);
    close(&d["rk4"]["k3"], 262.039, 5e-4);
    close(&d["rk4"]["k4"], 706.912, 5e-4);
    close(&d["rk4"]["y"], 141.630, 5e-4);
    close(&d["euler"]["slope"], 59.3, 1e-12);
    close(&d["euler"]["y"], 39.65, 1e-12);
    close(&d["exact"], 164.2768, 5e-5);
    // Only k3 is off by more than one unit in the slides' last printed digit.
    let flagged: Vec<&str> = d["slides"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|s| s["differs"].as_bool().unwrap())
        .map(|s| s["name"].as_str().unwrap())
        .collect();
    assert_eq!(flagged, vec!["k3"]);
    assert_eq!(d["slides"].as_array().unwrap().len(), 7);
}

#[test]
fn example_table_flags_the_slides_k3() {
    let o = stepwise(&["example", "logistic"]);
    assert!(o.status.success());
    let s = String::from_utf8(o.stdout).unwrap();
    let k3 = s
        .lines()
        .find(|l| l.trim_start().starts_with("k3"))
        .expect("a k3 row");
    assert!(
        k3.contains("262.0") && k3.contains("263.0") && k3.contains("differs"),
        "{k3}"
    );
    let k2 = s
        .lines()
        .find(|l| l.trim_start().starts_with("k2"))
        .expect("a k2 row");
    assert!(!k2.contains("differs"), "{k2}");
    assert!(
        s.contains("hλ = -3") && s.contains("outside"),
        "the caption explains h = 0.5"
    );
}

#[test]
fn example_other_step_has_no_slide_comparison() {
    let d = ok_json(&["example", "logistic", "--h", "0.1", "--json"]);
    assert!(d["slides"].as_array().unwrap().is_empty());
    close(&d["euler"]["y"], 10.0 + 0.1 * 59.3, 1e-12);
}

#[test]
fn solve_rhs_json_and_trace() {
    let d = ok_json(&[
        "solve",
        "--rhs",
        "6*y - 0.007*y^2",
        "--y0",
        "10",
        "--t-end",
        "2",
        "--h",
        "0.5",
        "--scheme",
        "rk4",
        "--json",
        "--trace",
    ]);
    for k in ["t", "y", "stats", "trajectory"] {
        assert!(keys(&d).contains(&k), "missing {k}");
    }
    for k in ["steps", "rejected", "rhs_evals"] {
        assert!(keys(&d["stats"]).contains(&k), "missing stats.{k}");
    }
    assert_eq!(d["stats"]["steps"], 4);
    assert_eq!(d["stats"]["rhs_evals"], 16);
    close(&d["t"], 2.0, 0.0);
    let tr = d["trajectory"].as_array().unwrap();
    assert_eq!(tr.len(), 5);
    close(&tr[1]["y"][0], 141.630, 5e-4);
    assert!(keys(&tr[1]).contains(&"t"));
    let trace = d["trace"].as_array().unwrap();
    assert_eq!(trace.len(), 4);
    let st = trace[0]["stages"].as_array().unwrap();
    assert_eq!(st.len(), 4);
    close(&st[1]["y"][0], 24.825, 1e-9);
    close(&st[2]["slope"][0], 262.039, 5e-4);
    close(&st[3]["t"], 0.5, 0.0);
}

#[test]
fn solve_trace_table_shows_every_stage() {
    let o = stepwise(&[
        "solve",
        "--rhs",
        "6*y - 0.007*y^2",
        "--y0",
        "10",
        "--t-end",
        "0.5",
        "--h",
        "0.5",
        "--trace",
    ]);
    assert!(o.status.success());
    let s = String::from_utf8(o.stdout).unwrap();
    for needle in [
        "stage 1",
        "stage 4",
        "k3 = 262.039",
        "state = 24.825",
        "141.63",
    ] {
        assert!(s.contains(needle), "missing {needle} in\n{s}");
    }
}

/// Numbers in scientific notation: `-1e-6*y` gives the same output as `-0.000001*y` (all but the echoed
/// expression); a stiff problem typed with `1e4` runs under radau5 with its symbolic Jacobian.
#[test]
fn solve_reads_scientific_notation() {
    let run = |rhs: &str| {
        let o = stepwise(&[
            "solve", "--rhs", rhs, "--y0", "1", "--t-end", "1", "--h", "0.1", "--scheme", "rk4",
            "--json",
        ]);
        assert!(
            o.status.success(),
            "{rhs}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
        o.stdout
    };
    // Everything but the echoed expression is the same, to the last digit.
    let without_rhs = |bytes: Vec<u8>| {
        let mut v: Value = serde_json::from_slice(&bytes).unwrap();
        v.as_object_mut().unwrap().remove("rhs");
        v
    };
    let v = without_rhs(run("-1e-6*y"));
    assert_eq!(v, without_rhs(run("-0.000001*y")));
    let y = v["y"][0].as_f64().unwrap();
    assert!((y - (-1e-6f64).exp()).abs() < 1e-15, "{y}");
    let v = ok_json(&[
        "solve",
        "--rhs",
        "-1E4*(y - cos(t))",
        "--y0",
        "0",
        "--t-end",
        "2",
        "--scheme",
        "radau5",
        "--rtol",
        "1e-8",
        "--json",
    ]);
    // y follows cos(t) within about 1e-4 (the lag of a relaxation time of 1e-4).
    let y = v["y"][0].as_f64().unwrap();
    assert!((y - 2f64.cos()).abs() < 2e-4, "{y}");
    let msg = failure(
        &[
            "solve", "--rhs", "1e400*y", "--y0", "1", "--t-end", "1", "--h", "0.1",
        ],
        1,
    );
    assert!(msg.contains("--rhs") && msg.contains("range"), "{msg}");
}

#[test]
fn solve_system_with_named_variables_and_csv() {
    let o = stepwise(&[
        "solve", "--var", "x,v", "--rhs", "v", "--rhs", "-x", "--y0", "1,0", "--t-end", "1", "--h",
        "0.01", "--csv",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let s = String::from_utf8(o.stdout).unwrap();
    let mut lines = s.lines();
    assert_eq!(lines.next(), Some("t,x,v"));
    let last: Vec<f64> = s
        .lines()
        .last()
        .unwrap()
        .split(',')
        .map(|x| x.parse().unwrap())
        .collect();
    assert!((last[0] - 1.0).abs() < 1e-12);
    assert!((last[1] - 1f64.cos()).abs() < 1e-9 && (last[2] + 1f64.sin()).abs() < 1e-9);
}

#[test]
fn solve_zoo_problem() {
    let d = ok_json(&["solve", "--problem", "lorenz", "--h", "0.001", "--json"]);
    let y = d["y"].as_array().unwrap();
    close(&y[0], -8.173_499_932_242_25, 1e-6);
    assert_eq!(d["stats"]["steps"], 2000);
    let verlet = ok_json(&[
        "solve",
        "--problem",
        "kepler",
        "--scheme",
        "verlet",
        "--json",
    ]);
    assert_eq!(verlet["scheme"], "verlet");
}

#[test]
fn solve_adaptive_with_tolerances_dense_output_and_stats() {
    let exact = |t: f64| {
        let (r, a, y0) = (6.0f64, 0.007, 10.0);
        let k = r / a;
        k * y0 * (r * t).exp() / (k + y0 * ((r * t).exp() - 1.0))
    };
    for scheme in ["bs3", "dopri5", "tsit5", "dop853"] {
        let d = ok_json(&[
            "solve",
            "--rhs",
            "6*y - 0.007*y^2",
            "--y0",
            "10",
            "--t-end",
            "2",
            "--scheme",
            scheme,
            "--rtol",
            "1e-8",
            "--atol",
            "1e-8",
            "--json",
        ]);
        assert_eq!(d["adaptive"], true, "{scheme}");
        close(&d["rtol"], 1e-8, 0.0);
        close(&d["t"], 2.0, 1e-12);
        close(&d["y"][0], exact(2.0), 1e-4);
        let steps = d["stats"]["steps"].as_u64().unwrap();
        assert!(steps > 3, "{scheme} took {steps} steps");
        assert_eq!(d["trajectory"].as_array().unwrap().len() as u64, steps + 1);
    }
    // Dense output at the requested times only.
    let d = ok_json(&[
        "solve",
        "--rhs",
        "6*y - 0.007*y^2",
        "--y0",
        "10",
        "--t-end",
        "2",
        "--scheme",
        "dopri5",
        "--t-eval",
        "0.25,0.5,1,1.5",
        "--rtol",
        "1e-9",
        "--atol",
        "1e-9",
        "--json",
    ]);
    let tr = d["trajectory"].as_array().unwrap();
    let times: Vec<f64> = tr.iter().map(|p| p["t"].as_f64().unwrap()).collect();
    assert_eq!(times, [0.25, 0.5, 1.0, 1.5]);
    for p in tr {
        let t = p["t"].as_f64().unwrap();
        close(&p["y"][0], exact(t), 1e-5 * exact(t));
    }
    close(&d["t"], 2.0, 1e-12);
    close(&d["y"][0], exact(2.0), 1e-4);
    // Tighter tolerances cost more steps.
    let steps = |tol: &str| {
        ok_json(&[
            "solve",
            "--problem",
            "lorenz",
            "--scheme",
            "dopri5",
            "--rtol",
            tol,
            "--atol",
            tol,
            "--json",
        ])["stats"]["steps"]
            .as_u64()
            .unwrap()
    };
    assert!(steps("1e-9") > 2 * steps("1e-4"));
    // --stats in the table output.
    let o = stepwise(&[
        "solve",
        "--problem",
        "lorenz",
        "--scheme",
        "tsit5",
        "--rtol",
        "1e-6",
        "--stats",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let s = String::from_utf8(o.stdout).unwrap();
    for needle in [
        "statistics",
        "rejected steps",
        "rhs evaluations",
        "adaptive, rtol 1e-6",
    ] {
        assert!(s.contains(needle), "missing {needle} in the table output");
    }
}

#[test]
fn solve_implicit_schemes_with_symbolic_jacobian() {
    // y' = -1000 (y - cos t): stiff; explicit Euler at h = 0.01 multiplies errors by -9 a step and
    // overflows, the implicit schemes do not.
    let run = |scheme: &str, jac: Option<&str>| {
        let mut a = vec![
            "solve",
            "--rhs",
            "-1000*(y - cos(t))",
            "--y0",
            "0",
            "--t-end",
            "1",
            "--h",
            "0.01",
            "--scheme",
            scheme,
            "--json",
        ];
        if let Some(j) = jac {
            a.extend(["--jacobian", j]);
        }
        ok_json(&a)
    };
    for scheme in [
        "implicit-euler",
        "linear-implicit-euler",
        "implicit-midpoint",
        "trapezoid",
    ] {
        let d = run(scheme, None);
        assert_eq!(
            d["jacobian"], "analytic",
            "{scheme}: the expression front end differentiates --rhs"
        );
        assert_eq!(d["stats"]["steps"], 100);
        assert!(d["stats"]["jac_evals"].as_u64().unwrap() >= 1);
        assert_eq!(
            d["stats"]["jac_rhs_evals"], 0,
            "{scheme}: no finite differences"
        );
        // The slow manifold y ≈ (cos t + sin t/1000)/(1 + 1e-6) is reached after the transient. The linearly
        // implicit Euler evaluates f at the start of the step (no ∂f/∂t term), so it lags by about h·|y'|.
        let slow = (1f64.cos() + 1f64.sin() / 1000.0) / (1.0 + 1e-6);
        let tol = if scheme == "linear-implicit-euler" {
            1.5e-2
        } else {
            1e-4
        };
        close(&d["y"][0], slow, tol);
        let fd = run(scheme, Some("finite-difference"));
        assert_eq!(fd["jacobian"], "finite-difference");
        assert!(fd["stats"]["jac_rhs_evals"].as_u64().unwrap() > 0);
        close(&fd["y"][0], d["y"][0].as_f64().unwrap(), 1e-6);
    }
    let e = failure(
        &[
            "solve",
            "--rhs",
            "-1000*(y - cos(t))",
            "--y0",
            "0",
            "--t-end",
            "4",
            "--h",
            "0.01",
            "--scheme",
            "euler",
        ],
        1,
    );
    assert!(e.contains("non-finite"), "{e}");
    // A zoo problem with its analytic Jacobian.
    let d = ok_json(&[
        "solve",
        "--problem",
        "stiff-linear",
        "--scheme",
        "implicit-euler",
        "--h",
        "0.01",
        "--json",
    ]);
    assert_eq!(d["jacobian"], "analytic");
    assert!(
        d["y"]
            .as_array()
            .unwrap()
            .iter()
            .all(|v| v.as_f64().unwrap().is_finite())
    );
}

#[test]
fn solve_radau5_and_rodas4_honour_the_jacobian_flag() {
    // Van der Pol (μ = 1000) has the zoo's analytic Jacobian and a scalar-generic right-hand side.
    for scheme in ["radau5", "rodas4"] {
        for rtol in ["1e-6", "1e-8"] {
            let run = |jac: Option<&str>| {
                let mut a = vec![
                    "solve",
                    "--problem",
                    "van-der-pol",
                    "--t-end",
                    "2",
                    "--scheme",
                    scheme,
                    "--rtol",
                    rtol,
                    "--atol",
                    rtol,
                    "--json",
                ];
                if let Some(j) = jac {
                    a.extend(["--jacobian", j]);
                }
                ok_json(&a)
            };
            let auto = run(None);
            assert_eq!(auto["jacobian"], "analytic", "{scheme}: the zoo's Jacobian");
            assert_eq!(auto["stats"]["jac_rhs_evals"], 0, "{scheme}");
            assert_eq!(
                run(Some("auto"))["y"],
                auto["y"],
                "{scheme}: auto is the default"
            );
            assert_eq!(run(Some("analytic"))["y"], auto["y"], "{scheme}");
            for (flag, mode) in [("dual", "dual"), ("fd", "finite-difference")] {
                let d = run(Some(flag));
                assert_eq!(d["jacobian"], mode, "{scheme} --jacobian {flag}");
                assert!(
                    d["stats"]["jac_rhs_evals"].as_u64().unwrap() > 0,
                    "{scheme} --jacobian {flag} differentiates f"
                );
                let tol: f64 = rtol.parse().unwrap();
                for k in 0..2 {
                    let want = auto["y"][k].as_f64().unwrap();
                    close(&d["y"][k], want, tol * (1.0 + want.abs()));
                }
            }
        }
        // Typed expressions have no dual-number right-hand side: named as --jacobian, exit 1.
        let e = failure(
            &[
                "solve",
                "--rhs",
                "-y",
                "--y0",
                "1",
                "--t-end",
                "1",
                "--scheme",
                scheme,
                "--jacobian",
                "dual",
            ],
            1,
        );
        assert!(e.contains("--jacobian") && e.contains("dual"), "{e}");
    }
    // A scheme without a Jacobian accepts auto (and reports none), and refuses any other method.
    let rk4 = |jac: &'static str| {
        vec![
            "solve",
            "--rhs",
            "-y",
            "--y0",
            "1",
            "--t-end",
            "1",
            "--h",
            "0.1",
            "--scheme",
            "rk4",
            "--jacobian",
            jac,
        ]
    };
    let mut a = rk4("auto");
    a.push("--json");
    let d = ok_json(&a);
    assert!(d["jacobian"].is_null());
    close(&d["y"][0], (-1f64).exp(), 1e-5);
    for jac in ["fd", "dual", "analytic"] {
        let e = failure(&rk4(jac), 1);
        assert!(e.contains("--jacobian") && e.contains("rk4"), "{e}");
    }
    let d = ok_json(&[
        "solve",
        "--rhs",
        "-y",
        "--y0",
        "1",
        "--t-end",
        "1",
        "--scheme",
        "dopri5",
        "--jacobian",
        "auto",
        "--json",
    ]);
    assert!(d["jacobian"].is_null());
}

#[test]
fn adaptive_flags_on_fixed_step_schemes_are_errors() {
    for (flag, value) in [("--rtol", "1e-6"), ("--atol", "1e-9"), ("--t-eval", "0.5")] {
        let e = failure(
            &[
                "solve", "--rhs", "y", "--y0", "1", "--t-end", "1", "--h", "0.1", flag, value,
            ],
            1,
        );
        assert!(e.contains(flag) && e.contains("dopri5"), "{e}");
    }
    let e = failure(
        &[
            "solve", "--rhs", "y", "--y0", "1", "--t-end", "1", "--scheme", "dopri5", "--t-eval",
            "0.5,2",
        ],
        1,
    );
    assert!(e.contains("--t-eval"), "{e}");
    let e = failure(
        &[
            "solve", "--rhs", "y", "--y0", "1", "--t-end", "1", "--scheme", "dopri5", "--rtol",
            "-1",
        ],
        1,
    );
    assert!(e.contains("--rtol"), "{e}");
    let e = failure(
        &[
            "solve",
            "--rhs",
            "y",
            "--y0",
            "1",
            "--t-end",
            "1",
            "--h",
            "0.1",
            "--jacobian",
            "fd",
        ],
        1,
    );
    assert!(e.contains("--jacobian"), "{e}");
    let e = failure(
        &[
            "solve",
            "--rhs",
            "y",
            "--y0",
            "1",
            "--t-end",
            "1",
            "--h",
            "0.1",
            "--scheme",
            "implicit-euler",
            "--jacobian",
            "nope",
        ],
        1,
    );
    assert!(e.contains("--jacobian") && e.contains("nope"), "{e}");
    // Typed expressions have no dual-number right-hand side; Verlet needs a second-order problem.
    let e = failure(
        &[
            "solve",
            "--rhs",
            "y",
            "--y0",
            "1",
            "--t-end",
            "1",
            "--h",
            "0.1",
            "--scheme",
            "implicit-euler",
            "--jacobian",
            "dual",
        ],
        1,
    );
    assert!(e.contains("--jacobian") && e.contains("dual"), "{e}");
    let e = failure(
        &[
            "solve", "--var", "x,v", "--rhs", "v", "--rhs", "-x", "--y0", "1,0", "--t-end", "1",
            "--h", "0.1", "--scheme", "verlet",
        ],
        1,
    );
    assert!(e.contains("--scheme") && e.contains("second-order"), "{e}");
}

#[test]
fn stability_of_the_implicit_schemes() {
    let d = ok_json(&[
        "stability",
        "--schemes",
        "implicit-euler,linear-implicit-euler,implicit-midpoint,trapezoid,dopri5",
        "--quick",
        "--json",
    ]);
    let s = d["schemes"].as_array().unwrap();
    for r in &s[..4] {
        // A-stable: unbounded to the left on the real axis, and on the whole imaginary axis.
        assert!(r["real_interval"][0].is_null(), "{}", r["scheme"]);
        close(&r["real_interval"][1], 0.0, 0.0);
        assert!(r["imaginary_interval"][0].is_null(), "{}", r["scheme"]);
        assert!(r["imaginary_interval"][1].is_null(), "{}", r["scheme"]);
        assert!(!r["region"].as_array().unwrap().is_empty());
    }
    assert_eq!(s[0]["family"], "implicit-runge-kutta");
    assert_eq!(s[1]["family"], "rosenbrock");
    // DOPRI5's propagated fifth-order method: bounded, real interval about [-3.31, 0].
    close(&s[4]["real_interval"][0], -3.307, 2e-3);
}

#[test]
fn converge_quick_data() {
    let d = ok_json(&[
        "converge",
        "--problem",
        "riccati",
        "--schemes",
        "euler,midpoint,rk4",
        "--quick",
        "--json",
    ]);
    assert_eq!(d["problem"], "riccati");
    let s = d["schemes"].as_array().unwrap();
    assert_eq!(s.len(), 3);
    for (r, p) in s.iter().zip([1.0, 2.0, 4.0]) {
        for k in ["scheme", "expected_order", "observed_order", "points"] {
            assert!(keys(r).contains(&k), "missing {k}");
        }
        assert_eq!(r["expected_order"].as_f64().unwrap(), p);
        close(&r["observed_order"], p, 0.15);
        let pts = r["points"].as_array().unwrap();
        assert_eq!(pts.len(), 6);
        assert!(keys(&pts[0]).contains(&"h") && keys(&pts[0]).contains(&"error"));
    }
}

#[test]
fn converge_writes_a_chart() {
    let dir = tempfile::tempdir().unwrap();
    let svg = dir.path().join("c.svg");
    let o = stepwise(&[
        "converge",
        "--problem",
        "kepler",
        "--schemes",
        "verlet,yoshida4",
        "--quick",
        "--svg",
        svg.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = std::fs::read_to_string(&svg).unwrap();
    roxmltree::Document::parse(&text).expect("valid SVG");
    assert!(text.contains("yoshida4: order 4"));
}

#[test]
fn stability_quick_data() {
    let d = ok_json(&[
        "stability",
        "--schemes",
        "euler,rk4,verlet,leapfrog",
        "--quick",
        "--json",
    ]);
    let s = d["schemes"].as_array().unwrap();
    assert_eq!(s.len(), 4);
    for r in s {
        for k in ["scheme", "real_interval", "imaginary_interval"] {
            assert!(keys(r).contains(&k), "missing {k}");
        }
    }
    close(&s[0]["real_interval"][0], -2.0, 1e-9);
    close(&s[0]["real_interval"][1], 0.0, 0.0);
    close(&s[0]["imaginary_interval"][1], 0.0, 0.0);
    close(&s[1]["real_interval"][0], -2.785, 1e-3);
    close(&s[1]["imaginary_interval"][1], 2.828, 1e-3);
    assert!(s[2]["real_interval"].is_null());
    close(&s[2]["imaginary_interval"][0], -2.0, 1e-6);
    close(&s[3]["imaginary_interval"][1], 2.0, 1e-6);
    assert!(!s[1]["region"].as_array().unwrap().is_empty());
}

#[test]
fn list_is_generic_over_the_registries() {
    let d = ok_json(&["list", "--json"]);
    let names: Vec<&str> = d["schemes"]
        .as_array()
        .unwrap()
        .iter()
        .map(|s| s["name"].as_str().unwrap())
        .collect();
    assert_eq!(names, stepwise_ode::schemes::NAMES);
    let probs: Vec<&str> = d["problems"]
        .as_array()
        .unwrap()
        .iter()
        .map(|s| s["name"].as_str().unwrap())
        .collect();
    assert_eq!(probs, stepwise_ode::zoo::NAMES);
    let v = d["schemes"]
        .as_array()
        .unwrap()
        .iter()
        .find(|s| s["name"] == "yoshida4")
        .unwrap();
    assert_eq!(v["order"], 4);
    assert_eq!(v["symplectic"], true);
    assert_eq!(v["implicit"], false);
    let o = stepwise(&["list"]);
    assert!(
        String::from_utf8(o.stdout)
            .unwrap()
            .contains("velocity-verlet")
    );
}

#[test]
fn help_on_every_subcommand() {
    for sub in [
        &["example", "logistic"][..],
        &["solve"],
        &["converge"],
        &["stability"],
        &["reproduce"],
        &["list"],
    ] {
        let mut a = sub.to_vec();
        a.push("--help");
        let o = stepwise(&a);
        assert!(o.status.success(), "{a:?}");
        assert!(String::from_utf8(o.stdout).unwrap().contains("Usage"));
    }
}

#[test]
fn malformed_command_lines_exit_2() {
    let e = failure(&["solve", "--bogus"], 2);
    assert!(e.contains("--bogus"), "{e}");
    let e = failure(&["example", "logistic", "--h", "abc"], 2);
    assert!(e.contains("--h") && e.contains("abc"), "{e}");
    let e = failure(&["nonsense"], 2);
    assert!(e.contains("nonsense"), "{e}");
}

#[test]
fn run_failures_exit_1_naming_the_argument() {
    let e = failure(
        &[
            "solve", "--rhs", "6*y $ 2", "--y0", "1", "--t-end", "1", "--h", "0.1",
        ],
        1,
    );
    assert!(e.contains("--rhs") && e.contains("'$'"), "{e}");
    // The caret sits under the offending character.
    let lines: Vec<&str> = e.lines().collect();
    let src = lines
        .iter()
        .position(|l| l.trim() == "6*y $ 2")
        .expect("expression echoed");
    assert_eq!(lines[src + 1].find('^'), lines[src].find('$'));
    let e = failure(
        &[
            "solve", "--rhs", "6*z - y", "--y0", "1", "--t-end", "1", "--h", "0.1",
        ],
        1,
    );
    assert!(e.contains("'z'") && e.contains("t, y"), "{e}");
    let e = failure(
        &[
            "solve", "--rhs", "y", "--y0", "1", "--t-end", "1", "--h", "0.1", "--scheme", "rk5",
        ],
        1,
    );
    assert!(
        e.contains("--scheme") && e.contains("rk5") && e.contains("rk4"),
        "{e}"
    );
    let e = failure(
        &[
            "solve", "--rhs", "y", "--y0", "1", "--t-end", "1", "--h", "-0.1",
        ],
        1,
    );
    assert!(e.contains("--h") && e.contains("-0.1"), "{e}");
    let e = failure(
        &[
            "solve", "--rhs", "y", "--y0", "1,2", "--t-end", "1", "--h", "0.1",
        ],
        1,
    );
    assert!(e.contains("--y0"), "{e}");
    let e = failure(
        &[
            "solve", "--rhs", "y", "--y0", "x", "--t-end", "1", "--h", "0.1",
        ],
        1,
    );
    assert!(e.contains("--y0") && e.contains("'x'"), "{e}");
    let e = failure(
        &[
            "solve",
            "--problem",
            "harmonic",
            "--scheme",
            "verlet",
            "--trace",
        ],
        1,
    );
    assert!(e.contains("--trace"), "{e}");
    let e = failure(
        &[
            "converge",
            "--problem",
            "riccati",
            "--schemes",
            "verlet",
            "--quick",
        ],
        1,
    );
    assert!(e.contains("verlet") && e.contains("second-order"), "{e}");
    let e = failure(&["converge", "--problem", "nope", "--quick"], 1);
    assert!(e.contains("--problem") && e.contains("nope"), "{e}");
    let e = failure(&["stability", "--schemes", "euler,foo"], 1);
    assert!(e.contains("--schemes") && e.contains("foo"), "{e}");
    // A diverging run is an error naming the step, not a table of NaN.
    let e = failure(
        &[
            "solve", "--rhs", "y^2", "--y0", "1", "--t-end", "5", "--h", "0.1",
        ],
        1,
    );
    assert!(e.contains("non-finite"), "{e}");
}

#[test]
fn unwritable_out_is_a_clear_error() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("a-file");
    std::fs::write(&file, "keep me").unwrap();
    let bad = file.join("sub");
    let e = failure(&["reproduce", "--quick", "--out", bad.to_str().unwrap()], 1);
    assert!(e.contains("cannot write") && e.contains("a-file"), "{e}");
    // The cause is printed once, after the path.
    assert_eq!(e.lines().count(), 1, "{e}");
    assert!(e.matches("os error").count() <= 1, "{e}");
    assert_eq!(std::fs::read_to_string(&file).unwrap(), "keep me");
}

fn check_svg(path: &Path) {
    let text = std::fs::read_to_string(path).unwrap();
    let doc = roxmltree::Document::parse(&text)
        .unwrap_or_else(|e| panic!("{} is not XML: {e}", path.display()));
    let mut numbers = 0;
    for n in doc.descendants().filter(|n| n.has_tag_name("text")) {
        let t: String = n.text().unwrap_or("").trim().to_string();
        if let Some(d) = stepwise_studies::fmt::significant_digits(&t) {
            numbers += 1;
            assert!(
                d <= 4,
                "{}: tick label '{t}' has {d} significant digits",
                path.display()
            );
        }
    }
    assert!(numbers >= 4, "{} has tick labels", path.display());
}

#[test]
fn reproduce_quick_writes_a_consistent_gallery() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let keep = dir.path().join("out").join("notes.txt");
    std::fs::create_dir_all(&out).unwrap();
    std::fs::write(&keep, "mine").unwrap();
    let o = stepwise(&["reproduce", "--quick", "--out", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(
        o.stderr.is_empty(),
        "no progress bar when stderr is not a terminal"
    );
    assert_eq!(std::fs::read_to_string(&keep).unwrap(), "mine");
    let html = std::fs::read_to_string(out.join("index.html")).unwrap();
    let mut links = Vec::new();
    for attr in ["src=\"", "href=\""] {
        for part in html.split(attr).skip(1) {
            links.push(part.split('"').next().unwrap().to_string());
        }
    }
    assert!(links.len() >= 20);
    for l in &links {
        assert!(out.join(l).is_file(), "index.html links to missing {l}");
    }
    for stem in [
        "inaccuracy",
        "instability",
        "instability-factor",
        "construction-euler",
        "construction-midpoint",
        "logistic",
        "converge-rk",
        "converge-verlet",
        "converge-implicit",
        "stability",
        "stability-implicit",
        "instability-implicit",
    ] {
        assert!(
            html.contains(&format!("src=\"{stem}.svg\"")),
            "gallery shows {stem}"
        );
    }
    for entry in std::fs::read_dir(&out).unwrap() {
        let p = entry.unwrap().path();
        match p.extension().and_then(|e| e.to_str()) {
            Some("svg") => check_svg(&p),
            Some("json") => {
                serde_json::from_str::<Value>(&std::fs::read_to_string(&p).unwrap()).expect("JSON");
            }
            _ => {}
        }
    }
    let inacc: Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("inaccuracy.json")).unwrap())
            .unwrap();
    // Both Euler runs spiral out, the small step too.
    for s in inacc["euler"].as_array().unwrap() {
        assert!(s["final_radius"].as_f64().unwrap() > 1.0);
        close(
            &s["final_radius"],
            s["predicted_radius"].as_f64().unwrap(),
            1e-9,
        );
    }
    let inst: Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("instability.json")).unwrap())
            .unwrap();
    let beh: Vec<&str> = inst["runs"]
        .as_array()
        .unwrap()
        .iter()
        .map(|r| r["behaviour"].as_str().unwrap())
        .collect();
    assert_eq!(beh, ["converges", "oscillates", "diverges"]);
    // Implicit Euler at 100 times the explicit limit 2/|λ|: stable and monotone; explicit Euler diverges.
    let st = &inst["stiff"];
    close(&st["h"], 100.0 * 2.0 / 10.0, 1e-12);
    assert_eq!(st["implicit_monotone"], true);
    assert_eq!(st["explicit_diverges"], true);
    let imp: Vec<f64> = st["implicit"]["p"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_f64().unwrap())
        .collect();
    assert!(imp.len() >= 4 && imp.windows(2).all(|w| 0.0 < w[1] && w[1] < w[0]));
    close(&st["implicit"]["p"][1], 1.0 / 201.0, 1e-12);
    close(&st["explicit"]["p"][1], -199.0, 1e-9);
    // The implicit schemes' regions and orders are in the gallery's data.
    let stab: Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("stability.json")).unwrap())
            .unwrap();
    let ie = stab["schemes"]
        .as_array()
        .unwrap()
        .iter()
        .find(|s| s["scheme"] == "implicit-euler")
        .expect("implicit-euler in stability.json");
    assert!(ie["real_interval"][0].is_null() && ie["imaginary_interval"][1].is_null());
    let conv: Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("converge-implicit.json")).unwrap())
            .unwrap();
    for r in conv["schemes"].as_array().unwrap() {
        if let Some(o) = r["observed_order"].as_f64() {
            close(
                &r["observed_order"],
                r["expected_order"].as_f64().unwrap(),
                0.1,
            );
            assert!(o > 0.0);
        }
    }
}

#[test]
fn full_size_figures_have_clean_tick_labels() {
    // This studies at the published size, through the library: every tick label has at most four
    // significant digits and every SVG parses (the quick gallery above checks the files themselves).
    let ours = [
        "inaccuracy",
        "instability",
        "constructions",
        "logistic",
        "converge-rk",
        "converge-verlet",
        "converge-implicit",
        "stability",
    ];
    for study in stepwise_studies::study::REGISTRY {
        if !ours.contains(&study.name()) {
            continue;
        }
        let o = study
            .output(stepwise_studies::study::Size::Full)
            .expect("study runs");
        for f in &o.figures {
            let labels = f.chart.tick_labels();
            assert!(labels.len() >= 4, "{}: {labels:?}", f.stem);
            for l in &labels {
                let d = stepwise_studies::fmt::significant_digits(l)
                    .unwrap_or_else(|| panic!("{}: tick label '{l}' is not a number", f.stem));
                assert!(
                    d <= 4,
                    "{}: tick label '{l}' has {d} significant digits",
                    f.stem
                );
            }
            let svg = stepwise_studies::render::plot::render_svg(&f.chart, &f.stem).unwrap();
            roxmltree::Document::parse(&svg).unwrap_or_else(|e| panic!("{}: {e}", f.stem));
            assert!(!f.caption.is_empty() && !f.title.is_empty());
        }
    }
}

#[test]
fn precision_on_a_stiff_problem_records_the_explicit_pair_as_omitted() {
    let d = ok_json(&[
        "precision",
        "--problem",
        "van-der-pol",
        "--schemes",
        "radau5,dopri5",
        "--tolerances",
        "1e-4,1e-7",
        "--runs",
        "5",
        "--json",
    ]);
    assert_eq!(d["error_norm"], "max-relative");
    close(&d["atol_ratio"], 1e-6, 1e-20);
    let points = d["points"].as_array().unwrap();
    assert_eq!(points.len(), 2, "{points:?}");
    for p in points {
        assert_eq!(p["scheme"], "radau5");
        // Relative error at t = 500 within a few tolerances.
        let tol = p["tolerance"].as_f64().unwrap();
        assert!(p["error"].as_f64().unwrap() < 100.0 * tol, "{p}");
    }
    // DOPRI5 stops with the stiffness outcome at both tolerances: omitted, not a crash.
    let om = d["omitted"].as_array().unwrap();
    assert_eq!(om.len(), 2, "{om:?}");
    for o in om {
        assert_eq!(o["scheme"], "dopri5");
        assert_eq!(o["cause"], "stiff");
        assert!(o["message"].as_str().unwrap().contains("radau5"));
    }
}

/// Without `--schemes`, a stiff problem gets the stiff defaults (radau5, rodas4, implicit-euler, dopri5),
/// not the explicit pairs, which would all stop with the stiffness outcome.
#[test]
fn precision_defaults_to_the_stiff_schemes_on_a_stiff_problem() {
    let d = ok_json(&[
        "precision",
        "--problem",
        "van-der-pol",
        "--tolerances",
        "1e-4",
        "--runs",
        "5",
        "--json",
    ]);
    let mut measured: Vec<&str> = d["points"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| p["scheme"].as_str().unwrap())
        .collect();
    measured.sort_unstable();
    measured.dedup();
    assert_eq!(measured, ["implicit-euler", "radau5", "rodas4"], "{d}");
    let om = d["omitted"].as_array().unwrap();
    assert!(om.iter().all(|o| o["scheme"] == "dopri5"), "{om:?}");
}
