//! `stepwise stiffness`: the JSON contract of issue 9, the written files, and argument errors.

use serde_json::Value;
use std::process::{Command, Output};

fn stepwise(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_stepwise"))
        .args(args)
        .output()
        .expect("the binary runs")
}

#[test]
fn quick_json_has_the_public_keys_and_writes_the_charts() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("stiff");
    let o = stepwise(&[
        "stiffness",
        "--quick",
        "--json",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(
        o.stderr.is_empty(),
        "no progress bar when stderr is not a terminal"
    );
    let d: Value = serde_json::from_slice(&o.stdout).expect("stdout is JSON");
    let systems = d["systems"].as_array().expect("systems");
    let names: Vec<&str> = systems
        .iter()
        .map(|s| s["system"].as_str().unwrap())
        .collect();
    assert_eq!(names, ["chain", "damped-chain", "cloth"]);
    for s in systems {
        let points = s["points"].as_array().expect("points");
        assert_eq!(points.len(), 2, "the quick size has two stiffnesses");
        for p in points {
            assert!(p["stiffness"].as_f64().unwrap() > 0.0);
            assert!(p["omega_max"].as_f64().unwrap() > 0.0);
            for r in p["schemes"].as_array().expect("schemes") {
                for key in ["scheme", "max_stable_h", "theory_h", "stable_up_to"] {
                    assert!(r.get(key).is_some(), "{} lacks {key}: {r}", s["system"]);
                }
                if r["scheme"] == "implicit-euler" {
                    // Stable at the cap: no measured limit, the cap as stable_up_to.
                    assert!(r["max_stable_h"].is_null() && r["theory_h"].is_null());
                    let cap = 100.0 * 2.0 / p["omega_max"].as_f64().unwrap();
                    let up = r["stable_up_to"].as_f64().unwrap();
                    assert!((up - cap).abs() <= 1e-12 * cap, "{up} vs {cap}");
                }
            }
        }
    }
    let file: Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("stiffness.json")).unwrap())
            .unwrap();
    assert_eq!(file, d, "the written JSON is what --json prints");
    for sys in names {
        let svg = std::fs::read_to_string(out.join(format!("stiffness-{sys}.svg"))).unwrap();
        roxmltree::Document::parse(&svg).expect("SVG parses");
        assert!(
            svg.contains("N/m") && svg.contains("step h (s)"),
            "axes with units"
        );
    }
}

#[test]
fn table_and_argument_errors() {
    let o = stepwise(&[
        "stiffness",
        "--quick",
        "--stiffnesses",
        "100",
        "--schemes",
        "velocity-verlet",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let t = String::from_utf8(o.stdout).unwrap();
    assert!(
        t.contains("velocity-verlet") && t.contains("bisected"),
        "{t}"
    );
    for (args, needle) in [
        (
            &["stiffness", "--quick", "--stiffnesses", "10,-1"][..],
            "--stiffnesses",
        ),
        (
            &["stiffness", "--quick", "--stiffnesses", "ten"][..],
            "--stiffnesses",
        ),
        (
            &["stiffness", "--quick", "--schemes", "nope"][..],
            "--schemes",
        ),
    ] {
        let o = stepwise(args);
        assert_eq!(o.status.code(), Some(1), "{args:?}");
        assert!(o.stdout.is_empty());
        let e = String::from_utf8_lossy(&o.stderr);
        assert!(e.contains(needle), "{args:?}: {e}");
    }
    let o = stepwise(&["stiffness", "--help"]);
    assert!(o.status.success() && String::from_utf8_lossy(&o.stdout).contains("Usage"));
}
