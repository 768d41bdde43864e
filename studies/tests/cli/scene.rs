//! `stepwise scene run`: the issue's minimal scene as written, the example scenes in `scenes/`, the JSON and
//! trajectory outputs, and bad scenes that must exit 1 with a message naming the file, line and field.

use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// The minimal scene of issue 7, character for character.
const MINIMAL: &str = r#"{"format_version":1,"seed":7,"duration":3.0,"integrator":{"scheme":"velocity-verlet",
  "dt":0.0166667},"particles":[{"position":[0,1,0],"velocity":[0,0,0],"mass":1.0}],
  "forces":[{"type":"gravity","g":[0,-9.81,0]}],
  "colliders":[{"type":"plane","origin":[0,0,0],"normal":[0,1,0],"restitution":0.5}]}"#;

const G: f64 = 9.81;

fn stepwise(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_stepwise"))
        .args(args)
        .output()
        .expect("the binary runs")
}

fn scenes() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../scenes")
}

fn write(dir: &Path, name: &str, text: &str) -> String {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p.display().to_string()
}

fn run_json(args: &[&str]) -> Value {
    let o = stepwise(args);
    assert!(
        o.status.success(),
        "stepwise {args:?}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert!(
        o.stderr.is_empty(),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    serde_json::from_slice(&o.stdout).expect("stdout is JSON")
}

fn f(v: &Value) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("not a number: {v}"))
}

#[test]
fn minimal_scene_as_written() {
    let dir = tempfile::tempdir().unwrap();
    let file = write(dir.path(), "minimal.json", MINIMAL);
    let d = run_json(&["scene", "run", &file, "--json"]);
    // 3 / 0.0166667 = 179.9996…: 180 steps, the last one shortened to end at 3 s exactly.
    assert_eq!(d["steps"], 180);
    assert_eq!(f(&d["t"]), 3.0);
    let c = d["collisions"].as_array().unwrap();
    let t0 = (2.0 / G).sqrt();
    assert!((f(&c[0]["t"]) - t0).abs() < 1e-12, "{}", c[0]);
    assert_eq!(c[0]["particle"], 0);
    assert_eq!(c[0]["collider"], 0);
    assert!((f(&c[0]["normal_speed"]) - (2.0 * G).sqrt()).abs() < 1e-12);
    // Impact k at t0 (1 + 2e(1 − e^(k−1))/(1 − e)) with e = 1/2, approach speeds halving.
    for (i, ci) in c.iter().enumerate().take(8) {
        let k = i as i32 + 1;
        let expect = t0 * (1.0 + 2.0 * 0.5 * (1.0 - 0.5f64.powi(k - 1)) / 0.5);
        assert!(
            (f(&ci["t"]) - expect).abs() < 1e-9 * expect,
            "impact {k}: {ci}"
        );
        assert!(f(&ci["normal_speed"]) > 0.0);
    }
    let p = &d["particles"][0];
    assert_eq!(p["id"], 0);
    assert_eq!(f(&p["age"]), 3.0);
    assert!(
        f(&p["position"][1]).abs() < 1e-12,
        "at rest on the floor: {p}"
    );
    assert_eq!(f(&p["velocity"][1]), 0.0);
}

#[test]
fn bounce_example_is_the_minimal_scene() {
    let text = std::fs::read_to_string(scenes().join("bounce.json")).unwrap();
    let a: Value = serde_json::from_str(&text).unwrap();
    let b: Value = serde_json::from_str(MINIMAL).unwrap();
    assert_eq!(a, b);
    let d = run_json(&[
        "scene",
        "run",
        scenes().join("bounce.json").to_str().unwrap(),
        "--json",
    ]);
    assert_eq!(d["steps"], 180);
}

#[test]
fn bowl_example_with_capsule_container_and_fields() {
    let dir = tempfile::tempdir().unwrap();
    let csv_path = dir.path().join("bowl.csv");
    let scene = scenes().join("bowl.json");
    let d = run_json(&[
        "scene",
        "run",
        scene.to_str().unwrap(),
        "--json",
        "--trajectory",
        csv_path.to_str().unwrap(),
    ]);
    let spec: Value = serde_json::from_str(&std::fs::read_to_string(&scene).unwrap()).unwrap();
    assert_eq!(d["steps"], 800);
    // Every collider is hit, and every survivor ends inside the container (radius 2) and outside the capsule.
    let c = d["collisions"].as_array().unwrap();
    for k in 0..3 {
        assert!(
            c.iter().any(|x| x["collider"] == k),
            "collider {k} never hit"
        );
    }
    let mut last = 0.0;
    for x in c {
        assert!(f(&x["t"]) >= last);
        last = f(&x["t"]);
    }
    let parts = d["particles"].as_array().unwrap();
    // Particle 3 has a lifetime of 3 s in a 4 s scene.
    let ids: Vec<u64> = parts.iter().map(|p| p["id"].as_u64().unwrap()).collect();
    assert_eq!(ids, [0, 1, 2]);
    for p in parts {
        let id = p["id"].as_u64().unwrap() as usize;
        let r = spec["particles"][id]["radius"].as_f64().unwrap_or(0.0);
        let x: Vec<f64> = (0..3).map(|i| f(&p["position"][i])).collect();
        let from_centre = x.iter().map(|v| v * v).sum::<f64>().sqrt();
        assert!(
            from_centre + r <= 2.0 + 1e-9,
            "particle {id} outside the bowl: {p}"
        );
        let axis = (x[0].clamp(-1.0, 1.0) - x[0]).powi(2) + x[1] * x[1] + x[2] * x[2];
        assert!(
            axis.sqrt() - 0.3 - r >= -1e-9,
            "particle {id} inside the capsule: {p}"
        );
    }
    // Trajectory: header, then the living particles at t = 0 and every output_dt = 0.05 s (10 frames).
    let csv = std::fs::read_to_string(&csv_path).unwrap();
    let mut lines = csv.lines();
    assert_eq!(lines.next(), Some("t,id,x,y,z,vx,vy,vz"));
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|x| x.parse().unwrap()).collect())
        .collect();
    assert!(rows.iter().all(|r| r.len() == 8));
    let mut times: Vec<f64> = rows.iter().map(|r| r[0]).collect();
    times.dedup();
    assert_eq!(times.len(), 81, "t = 0, 0.05, …, 4");
    for (i, t) in times.iter().enumerate() {
        assert!((t - 0.05 * i as f64).abs() < 1e-9, "sample {i} at {t}");
    }
    assert_eq!(rows.iter().filter(|r| r[0] == 0.0).count(), 4);
    assert_eq!(rows.iter().filter(|r| r[0] == 4.0).count(), 3);
    // The last rows are the final state that --json reports.
    let end: Vec<&Vec<f64>> = rows.iter().filter(|r| r[0] == 4.0).collect();
    for (row, p) in end.iter().zip(parts) {
        assert_eq!(row[1], f(&p["id"]));
        // serde_json (without float_roundtrip) may parse the last bit differently from Rust's `parse`.
        let same = |a: f64, b: f64| (a - b).abs() <= 4.0 * f64::EPSILON * a.abs().max(b.abs());
        assert!(same(row[2], f(&p["position"][0])), "{row:?} vs {p}");
        assert!(same(row[7], f(&p["velocity"][2])), "{row:?} vs {p}");
    }
}

#[test]
fn bullet_example_hits_once_at_the_analytic_time() {
    let d = run_json(&[
        "scene",
        "run",
        scenes().join("bullet.json").to_str().unwrap(),
        "--json",
    ]);
    let c = d["collisions"].as_array().unwrap();
    assert_eq!(c.len(), 1, "{c:?}");
    // 10 m at 1000 m/s to the box face at x = 0.
    assert!((f(&c[0]["t"]) - 0.01).abs() < 1e-12);
    assert!((f(&c[0]["normal_speed"]) - 1000.0).abs() < 1e-9);
    assert!(f(&d["particles"][0]["velocity"][0]) < 0.0);
}

/// Example scenes run longer than a test should: a copy of each, cut to at most `max` seconds.
fn shortened(dir: &Path, path: &Path, max: f64) -> String {
    let mut v: Value = serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    let d = f(&v["duration"]).min(max);
    v["duration"] = d.into();
    let name = path.file_name().unwrap().to_str().unwrap();
    write(dir, name, &serde_json::to_string_pretty(&v).unwrap())
}

#[test]
fn every_example_scene_runs_and_repeats_bit_for_bit() {
    let dir = tempfile::tempdir().unwrap();
    let mut n = 0;
    for entry in std::fs::read_dir(scenes()).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|e| e == "json") {
            let p = shortened(dir.path(), &path, 0.6);
            let p = p.as_str();
            let a = stepwise(&["scene", "run", p, "--json"]);
            let b = stepwise(&["scene", "run", p, "--json"]);
            assert!(
                a.status.success(),
                "{p}: {}",
                String::from_utf8_lossy(&a.stderr)
            );
            assert_eq!(a.stdout, b.stdout, "{p}: two runs differ");
            let table = stepwise(&["scene", "run", p]);
            assert!(table.status.success());
            assert!(String::from_utf8_lossy(&table.stdout).contains("steps of"));
            n += 1;
        }
    }
    assert!(n >= 8, "only {n} example scenes");
}

/// Each bad scene must exit 1, print nothing on stdout, and name the file, line and field on stderr.
#[test]
fn bad_scenes_exit_1_naming_the_field() {
    let dir = tempfile::tempdir().unwrap();
    let cases: &[(&str, String, &[&str])] = &[
        (
            "unknown-field",
            MINIMAL.replace("\"seed\":7", "\"seed\":7,\"sede\":1"),
            &["line 1", "sede"],
        ),
        (
            "unknown-force-field",
            MINIMAL.replace("\"g\":[0,-9.81,0]", "\"g\":[0,-9.81,0],\"gee\":1"),
            &["line 3", "forces[0]", "gee"],
        ),
        (
            "wrong-type",
            MINIMAL.replace("\"mass\":1.0", "\"mass\":\"heavy\""),
            &["line 2", "particles[0].mass"],
        ),
        (
            "truncated",
            MINIMAL[..MINIMAL.len() - 40].to_string(),
            &["line 4", "EOF"],
        ),
        (
            "negative-mass",
            MINIMAL.replace("\"mass\":1.0", "\"mass\":-1.0"),
            &["line 2", "particles[0].mass", "positive"],
        ),
        (
            "zero-mass",
            MINIMAL.replace("\"mass\":1.0", "\"mass\":0"),
            &["line 2", "particles[0].mass"],
        ),
        (
            "zero-normal",
            MINIMAL.replace("\"normal\":[0,1,0]", "\"normal\":[0,0,0]"),
            &["line 4", "colliders[0].normal", "non-zero"],
        ),
        (
            "zero-dt",
            MINIMAL.replace("\"dt\":0.0166667", "\"dt\":0"),
            &["line 2", "integrator.dt"],
        ),
        (
            "negative-dt",
            MINIMAL.replace("\"dt\":0.0166667", "\"dt\":-0.01"),
            &["line 2", "integrator.dt"],
        ),
        (
            "unknown-scheme",
            MINIMAL.replace("velocity-verlet", "rk5"),
            &["line 1", "integrator.scheme", "rk5"],
        ),
        (
            "drag-with-verlet",
            MINIMAL.replace(
                "{\"type\":\"gravity\",\"g\":[0,-9.81,0]}",
                "{\"type\":\"gravity\",\"g\":[0,-9.81,0]},{\"type\":\"drag\",\"k\":0.1}",
            ),
            &["line 3", "forces[1]", "velocity-verlet", "velocity"],
        ),
        (
            "restitution-above-one",
            MINIMAL.replace("\"restitution\":0.5", "\"restitution\":1.5"),
            &["line 4", "colliders[0].restitution"],
        ),
        (
            "starts-inside",
            MINIMAL.replace("\"position\":[0,1,0]", "\"position\":[0,-1,0]"),
            &["line 2", "particles[0].position", "colliders[0]"],
        ),
        (
            "unknown-collider",
            MINIMAL.replace("\"type\":\"plane\"", "\"type\":\"cone\""),
            &["line 4", "colliders[0]", "cone"],
        ),
        ("not-json", "hello".to_string(), &["line 1"]),
    ];
    for (name, text, needles) in cases {
        let file = write(dir.path(), &format!("{name}.json"), text);
        let o = stepwise(&["scene", "run", &file, "--json"]);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(1), "{name}: {err}");
        assert!(o.stdout.is_empty(), "{name}: wrote to stdout");
        assert!(err.contains(&file), "{name}: the file is not named: {err}");
        assert!(err.contains("column"), "{name}: no column: {err}");
        for n in *needles {
            assert!(err.contains(n), "{name}: `{n}` missing from: {err}");
        }
        assert!(!err.contains("panicked"), "{name}: {err}");
    }
    // A missing file is an error of the run too.
    let o = stepwise(&["scene", "run", "/nonexistent/scene.json"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&o.stderr).contains("/nonexistent/scene.json"));
}

#[test]
fn fountain_example_emits_and_collides_with_the_ground() {
    let p = scenes().join("fountain.json");
    let d = run_json(&["scene", "run", p.to_str().unwrap(), "--json"]);
    assert_eq!(d["steps"], 150);
    let e = &d["emission"];
    // Births at the starts of frames 0..149: ⌊100 · 149 · dt + 1e-9⌋ + a burst of 20.
    assert_eq!(
        e["emitted"],
        (100.0f64 * 149.0 * 0.0166667 + 1e-9).floor() as u64 + 20
    );
    assert_eq!(e["dropped_full"], 0);
    let particles = d["particles"].as_array().unwrap();
    assert!(!particles.is_empty() && particles.len() <= 400);
    assert!(
        particles
            .iter()
            .all(|q| f(&q["position"][1]) >= 0.02 - 1e-9)
    );
    assert!(!d["collisions"].as_array().unwrap().is_empty());
}

#[test]
fn bad_emitters_exit_1_naming_the_field() {
    let dir = tempfile::tempdir().unwrap();
    let base = std::fs::read_to_string(scenes().join("fountain.json")).unwrap();
    let cases = [
        (
            "rate",
            base.replace("\"rate\": 100", "\"rate\": -100"),
            "emitters[0].rate",
        ),
        (
            "range",
            base.replace(
                "{\"min\": 4.0, \"max\": 5.0}",
                "{\"min\": 5.0, \"max\": 4.0}",
            ),
            "emitters[0].speed",
        ),
        (
            "angle",
            base.replace("\"half_angle\": 0.25", "\"half_angle\": 3.5"),
            "emitters[0].shape.half_angle",
        ),
        (
            "policy",
            base.replace("drop-newest", "drop-none"),
            "pool.when_full",
        ),
    ];
    for (name, text, field) in cases {
        assert_ne!(text, base, "{name}: the replacement did not apply");
        let file = write(dir.path(), &format!("{name}.json"), &text);
        let o = stepwise(&["scene", "run", &file, "--json"]);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(1), "{name}: {err}");
        assert!(err.contains(field) && err.contains("line"), "{name}: {err}");
        assert!(o.stdout.is_empty());
    }
}

#[test]
fn unwritable_trajectory_exits_1_and_leaves_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let file = write(dir.path(), "s.json", MINIMAL);
    let out = dir.path().join("missing-dir/t.csv");
    let o = stepwise(&["scene", "run", &file, "--trajectory", out.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&o.stderr).contains("t.csv"));
    assert!(!out.exists());
}

#[test]
fn malformed_command_lines_exit_2() {
    for args in [
        &["scene"][..],
        &["scene", "run"],
        &["scene", "run", "x.json", "--jsn"],
        &["scene", "walk", "x.json"],
    ] {
        let o = stepwise(args);
        assert_eq!(
            o.status.code(),
            Some(2),
            "{args:?}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
    }
}

#[test]
fn spring_example_returns_after_one_period() {
    // user-drag without damping is a harmonic spring: ω = √(κ/m) = 2 rad/s, period π s. Velocity Verlet's
    // phase error over one period is about ωT·(ωh)²/24 ≈ 1e-6 at h = 1e-3.
    let d = run_json(&[
        "scene",
        "run",
        scenes().join("spring.json").to_str().unwrap(),
        "--json",
    ]);
    assert_eq!(d["collisions"].as_array().unwrap().len(), 0);
    let starts = [
        ([1.0, 0.0, 0.0], [0.0, 0.0, 0.0]),
        ([0.0, 0.5, 0.0], [0.0, 0.0, 1.0]),
    ];
    for (p, (x0, v0)) in d["particles"].as_array().unwrap().iter().zip(starts) {
        for i in 0..3 {
            assert!((f(&p["position"][i]) - x0[i]).abs() < 1e-5, "{p}");
            assert!((f(&p["velocity"][i]) - v0[i]).abs() < 1e-5, "{p}");
        }
    }
}

/// The four rendered example scenes of issue 8, each cut to 0.4 s, written with `--out`: frames that parse
/// as SVG, a player that lists them, a `views` key, and the published JSON keys all still there.
#[test]
fn example_scenes_render_frames_and_a_player() {
    let dir = tempfile::tempdir().unwrap();
    for name in ["fountain", "waterfall", "vortex", "snow"] {
        let p = shortened(dir.path(), &scenes().join(format!("{name}.json")), 0.4);
        let out = dir.path().join(format!("out-{name}"));
        let d = run_json(&[
            "scene",
            "run",
            &p,
            "--json",
            "--out",
            out.to_str().unwrap(),
            "--frames",
            "3",
        ]);
        for key in [
            "file",
            "scheme",
            "dt",
            "duration",
            "t",
            "steps",
            "collisions",
            "particles",
            "state_hash",
            "emission",
        ] {
            assert!(d.get(key).is_some(), "{name}: key {key} is gone");
        }
        let v = &d["views"];
        assert_eq!(v["frames"], 3, "{name}");
        let html = std::fs::read_to_string(out.join(format!("{name}.html"))).unwrap();
        let mut on_disk = html.len() as u64;
        for k in 0..3 {
            let svg = format!("{name}-{k:03}.svg");
            assert!(
                html.contains(&format!("\"{svg}\"")),
                "{name}: player lacks {svg}"
            );
            let text = std::fs::read_to_string(out.join(&svg)).unwrap();
            roxmltree::Document::parse(&text).unwrap_or_else(|e| panic!("{svg}: {e}"));
            assert!(text.contains("side (") && text.contains("top ("));
            on_disk += text.len() as u64;
        }
        assert_eq!(f(&v["bytes"]) as u64, on_disk, "{name}");
        // The last frame shows every living particle once in each panel.
        let last = std::fs::read_to_string(out.join(format!("{name}-002.svg"))).unwrap();
        let living = d["particles"].as_array().unwrap().len();
        assert_eq!(last.matches("h0").count(), 2 * living, "{name}");
        // Systems: named, with their particles.
        let systems = d["systems"].as_array().unwrap();
        let total: u64 = systems
            .iter()
            .map(|s| s["particles"].as_u64().unwrap())
            .sum();
        assert_eq!(total as usize, living);
        assert!(
            d["particles"]
                .as_array()
                .unwrap()
                .iter()
                .all(|q| systems.iter().any(|s| s["name"] == q["system"]))
        );
    }
}

/// `--frames` beyond the cap writes at most 120 frames; without `--out` it is a command-line error.
#[test]
fn frame_count_is_capped() {
    let dir = tempfile::tempdir().unwrap();
    let file = write(dir.path(), "bounce.json", MINIMAL);
    let out = dir.path().join("v");
    let d = run_json(&[
        "scene",
        "run",
        &file,
        "--json",
        "--out",
        out.to_str().unwrap(),
        "--frames",
        "500",
    ]);
    // 181 distinct frame instants (one per step) are recorded; 120 are written.
    assert_eq!(d["views"]["frames"], 120);
    assert_eq!(d["views"]["dropped"], 61);
    let svgs = std::fs::read_dir(&out)
        .unwrap()
        .filter(|e| {
            e.as_ref()
                .unwrap()
                .path()
                .extension()
                .is_some_and(|x| x == "svg")
        })
        .count();
    assert_eq!(svgs, 120);
    assert!(f(&d["views"]["bytes"]) < 4e6);
    let o = stepwise(&["scene", "run", &file, "--frames", "5"]);
    assert_eq!(o.status.code(), Some(2));
    let o = stepwise(&[
        "scene",
        "run",
        &file,
        "--out",
        out.to_str().unwrap(),
        "--frames",
        "0",
    ]);
    assert_eq!(o.status.code(), Some(2));
}

const TWO_SYSTEMS: &str = r##"{"format_version": 1, "seed": 3, "duration": 0.5,
  "integrator": {"scheme": "symplectic-euler", "dt": 0.05},
  "forces": [{"type": "gravity", "g": [0, 0, -9.81]}],
  "colliders": [{"type": "plane", "origin": [0, 0, 0], "normal": [0, 0, 1]}],
  "systems": [
    {"name": "rain", "particles": [{"position": [0, 0, 1]}],
     "emitters": [{"shape": {"type": "point", "at": [0, 0, 2]}, "rate": 10}],
     "pool": {"capacity": 20},
     "material": {"keys": [{"age": 0, "color": "#0000ff", "size": 0.05}, {"age": 1, "color": "#ffffff", "size": 0.01}]}},
    {"name": "hail", "particles": [{"position": [1, 0, 1]}, {"position": [2, 0, 1]}],
     "material": {"color": "#404040"}}
  ],
  "view": {"frames": 4, "trail": 0.1}}"##;

/// Two named systems: their own pools and emitters, particles tagged by system in the JSON and the trajectory,
/// ids counted per system; z up from gravity gives an x–z side view and an x–y top view.
#[test]
fn named_systems_run_side_by_side() {
    let dir = tempfile::tempdir().unwrap();
    let file = write(dir.path(), "two.json", TWO_SYSTEMS);
    let csv = dir.path().join("t.csv");
    let out = dir.path().join("v");
    let d = run_json(&[
        "scene",
        "run",
        &file,
        "--json",
        "--trajectory",
        csv.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    let systems = d["systems"].as_array().unwrap();
    let names: Vec<&str> = systems
        .iter()
        .map(|s| s["name"].as_str().unwrap())
        .collect();
    assert_eq!(names, ["rain", "hail"]);
    // Births at the starts of frames 0..9: ⌊10 · 0.45 + 1e-9⌋ = 4 from rain's emitter, none from hail.
    assert_eq!(systems[0]["emission"]["emitted"], 4);
    assert_eq!(systems[1]["emission"]["emitted"], 0);
    assert_eq!(d["emission"]["emitted"], 4);
    assert_eq!(systems[0]["particles"], 5);
    assert_eq!(systems[1]["particles"], 2);
    let hail: Vec<u64> = d["particles"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|p| p["system"] == "hail")
        .map(|p| p["id"].as_u64().unwrap())
        .collect();
    assert_eq!(hail, [0, 1]);
    let text = std::fs::read_to_string(&csv).unwrap();
    assert_eq!(text.lines().next(), Some("t,id,x,y,z,vx,vy,vz,system"));
    assert!(
        text.lines()
            .skip(1)
            .all(|l| l.ends_with(",rain") || l.ends_with(",hail"))
    );
    assert_eq!(d["views"]["frames"], 4);
    let svg = std::fs::read_to_string(out.join("two-003.svg")).unwrap();
    assert!(
        svg.contains("side (x–z)") && svg.contains("top (x–y)"),
        "z is up"
    );
    assert!(
        svg.contains(">rain</text>") && svg.contains(">hail</text>"),
        "legend"
    );
    // Hail's constant colour #404040 (as 16-level hex).
    assert!(svg.contains("stroke=\"#444\""));
}

/// Bad systems and materials exit 1 naming the field, through the CLI.
#[test]
fn bad_systems_and_materials_exit_1_naming_the_field() {
    let dir = tempfile::tempdir().unwrap();
    let cases = [
        ("dup", TWO_SYSTEMS.replace("\"hail\"", "\"rain\""), "systems[1].name"),
        (
            "stray",
            TWO_SYSTEMS.replace("\"seed\": 3,", "\"seed\": 3, \"emitters\": [{\"shape\": {\"type\": \"point\", \"at\": [0, 0, 1]}}],"),
            "emitters: a scene with `systems`",
        ),
        ("rate", TWO_SYSTEMS.replace("\"rate\": 10", "\"rate\": -10"), "systems[0].emitters[0].rate"),
        ("colour", TWO_SYSTEMS.replace("#404040", "grey"), "systems[1].material.color"),
        (
            "key-order",
            TWO_SYSTEMS.replace("{\"age\": 1, \"color\": \"#ffffff\"", "{\"age\": 0, \"color\": \"#ffffff\""),
            "systems[0].material.keys[1].age",
        ),
        ("frames", TWO_SYSTEMS.replace("\"frames\": 4", "\"frames\": 0"), "view.frames"),
        ("up", TWO_SYSTEMS.replace("\"trail\": 0.1", "\"trail\": 0.1, \"up\": \"w\""), "view.up"),
        (
            "inside",
            TWO_SYSTEMS.replace("[{\"position\": [1, 0, 1]}", "[{\"position\": [1, 0, -1]}"),
            "systems[1].particles[0].position",
        ),
    ];
    for (name, text, field) in cases {
        assert_ne!(text, TWO_SYSTEMS, "{name}: the replacement did not apply");
        let file = write(dir.path(), &format!("{name}.json"), &text);
        let o = stepwise(&["scene", "run", &file, "--json"]);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(1), "{name}: {err}");
        assert!(err.contains(field) && err.contains("line"), "{name}: {err}");
        assert!(o.stdout.is_empty());
    }
}

/// A short rope pinned at its first particle, as `scenes/rope.json` but cheaper.
const ROPE: &str = r#"{"format_version":1,"duration":0.5,
  "integrator":{"scheme":"linear-implicit-euler","dt":0.01},
  "forces":[{"type":"gravity","g":[0,-9.81,0]}],
  "springs":[{"type":"rope","name":"rope","n":10,"length":1.0,"mass":0.1,"start":[0,2,0],
    "direction":[1,0,0],"stiffness":2000,"damping":0.1,"pin":"first"}]}"#;

/// `scene run` steps spring bodies (Baraff–Witkin) rather than ignoring them: the pinned end stays, the free
/// end falls, and `--out` draws the frames and the player.
#[test]
fn spring_scenes_run_and_render() {
    let dir = tempfile::tempdir().unwrap();
    let file = write(dir.path(), "rope.json", ROPE);
    let out = dir.path().join("views");
    let d = run_json(&[
        "scene",
        "run",
        &file,
        "--json",
        "--out",
        out.to_str().unwrap(),
        "--frames",
        "5",
    ]);
    assert_eq!(d["steps"], 50);
    assert_eq!(f(&d["t"]), 0.5);
    assert_eq!(d["scheme"], "linear-implicit-euler");
    let b = &d["bodies"][0];
    assert_eq!(b["name"], "rope");
    assert_eq!(b["particles"], 10);
    let pos = b["positions"].as_array().unwrap();
    assert_eq!(pos.len(), 10);
    let p = |k: usize, c: usize| f(&pos[k][c]);
    assert_eq!(
        (p(0, 0), p(0, 1), p(0, 2)),
        (0.0, 2.0, 0.0),
        "the pin stays"
    );
    assert!(p(9, 1) < 1.5, "the free end fell: y = {}", p(9, 1));
    assert_eq!(d["views"]["frames"], 5);
    assert!(out.join("rope.html").exists());
}

/// A spring scene names the integrator it ignores, and the outputs it cannot write.
#[test]
fn spring_scenes_refuse_other_schemes_and_trajectories() {
    let dir = tempfile::tempdir().unwrap();
    let file = write(
        dir.path(),
        "rope.json",
        &ROPE.replace("linear-implicit-euler", "rk4"),
    );
    let o = stepwise(&["scene", "run", &file]);
    assert_eq!(o.status.code(), Some(1));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("integrator.scheme") && err.contains("rk4"),
        "{err}"
    );
    let file = write(dir.path(), "rope2.json", ROPE);
    let csv = dir.path().join("t.csv");
    let o = stepwise(&["scene", "run", &file, "--trajectory", csv.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&o.stderr).contains("--trajectory"));
    assert!(!csv.exists());
}

/// A spring scene with particles, emitters or systems beside its bodies is refused by the library at load
/// (the CLI adds no rule of its own): exit 1, the key named with its line, the CLI's former words.
#[test]
fn spring_scenes_refuse_particles_beside_the_bodies() {
    let dir = tempfile::tempdir().unwrap();
    for (key, value) in [
        ("particles", r#"[{"position":[0,1,0]}]"#),
        (
            "emitters",
            r#"[{"shape":{"type":"point","at":[0,1,0]},"rate":10}]"#,
        ),
        (
            "systems",
            r#"[{"name":"a","particles":[{"position":[0,1,0]}]}]"#,
        ),
    ] {
        let text = ROPE.replacen(
            "\"springs\"",
            &format!("\"{key}\":{value},\n  \"springs\""),
            1,
        );
        let file = write(dir.path(), &format!("{key}.json"), &text);
        let o = stepwise(&["scene", "run", &file, "--json"]);
        assert_eq!(o.status.code(), Some(1), "{key}");
        let err = String::from_utf8_lossy(&o.stderr);
        let words = "a scene with `springs` runs its spring bodies only; move its particles, emitters or \
                     systems to a separate scene";
        assert!(
            err.contains("line 4, column ") && err.contains(&format!("{key}: {words}")),
            "{key}: {err}"
        );
        assert!(o.stdout.is_empty());
    }
}

/// `scene run --json` output without the keys that say which path ran (what must not depend on it).
fn without_path(mut d: Value) -> Value {
    for s in d["systems"].as_array_mut().unwrap() {
        let s = s.as_object_mut().unwrap();
        s.remove("path");
        s.remove("flat_reason");
    }
    d
}

fn paths(d: &Value) -> Vec<String> {
    d["systems"]
        .as_array()
        .unwrap()
        .iter()
        .map(|s| s["path"].as_str().unwrap().to_string())
        .collect()
}

/// `a` and `b` agree: equal strings, integers and structure, floats to 1e-12 relative (to at least 1); the
/// keys `skip` are not compared.
#[track_caller]
fn assert_close(a: &Value, b: &Value, at: &str, skip: &[&str]) {
    match (a, b) {
        (Value::Object(x), Value::Object(y)) => {
            let keys = |o: &serde_json::Map<String, Value>| {
                let mut k: Vec<String> = o
                    .keys()
                    .filter(|k| !skip.contains(&k.as_str()))
                    .cloned()
                    .collect();
                k.sort();
                k
            };
            assert_eq!(keys(x), keys(y), "{at}: keys differ");
            for k in keys(x) {
                assert_close(&x[&k], &y[&k], &format!("{at}.{k}"), skip);
            }
        }
        (Value::Array(x), Value::Array(y)) => {
            assert_eq!(x.len(), y.len(), "{at}: lengths differ");
            for (i, (u, v)) in x.iter().zip(y).enumerate() {
                assert_close(u, v, &format!("{at}[{i}]"), skip);
            }
        }
        (Value::Number(x), Value::Number(y)) if x.is_f64() || y.is_f64() => {
            let (u, v) = (x.as_f64().unwrap(), y.as_f64().unwrap());
            assert!(
                (u - v).abs() <= 1e-12 * u.abs().max(v.abs()).max(1.0),
                "{at}: {u} vs {v}"
            );
        }
        _ => assert_eq!(a, b, "{at}"),
    }
}

/// The four example scenes have local forces and fused-path schemes: auto runs every system fused, and the
/// JSON (impacts, final particles, counters), the trajectory CSV and the drawn frames are those of the flat
/// path — to 1e-12 relative, and when the results agree to the bit (equal hashes) the frames are
/// byte-identical too (serde_json writes the shortest round-trip form, so equal text is equal bits).
#[test]
fn example_scenes_run_fused_under_auto_with_the_flat_results() {
    let dir = tempfile::tempdir().unwrap();
    let (mut impacts, mut identical) = (0, 0);
    for name in ["fountain", "waterfall", "vortex", "snow"] {
        let p = shortened(dir.path(), &scenes().join(format!("{name}.json")), 1.0);
        let mut out = Vec::new();
        for path in ["auto", "flat"] {
            let csv = dir.path().join(format!("{name}-{path}.csv"));
            let views = dir.path().join(format!("{name}-{path}"));
            let d = run_json(&[
                "scene",
                "run",
                &p,
                "--json",
                "--path",
                path,
                "--trajectory",
                csv.to_str().unwrap(),
                "--out",
                views.to_str().unwrap(),
                "--frames",
                "3",
            ]);
            let svg = std::fs::read(views.join(format!("{name}-002.svg"))).unwrap();
            out.push((d, std::fs::read(&csv).unwrap(), svg));
        }
        let [(auto, auto_csv, auto_svg), (flat, flat_csv, flat_svg)] =
            <[_; 2]>::try_from(out).unwrap();
        assert!(
            paths(&auto).iter().all(|p| p == "fused"),
            "{name}: auto should pick fused: {}",
            auto["systems"]
        );
        assert!(paths(&flat).iter().all(|p| p == "flat"));
        assert!(auto["systems"][0].get("flat_reason").is_none());
        assert!(flat["systems"][0]["flat_reason"].is_string());
        impacts += auto["collisions"].as_array().unwrap().len();
        assert!(!auto["particles"].as_array().unwrap().is_empty(), "{name}");
        // The views' own record of where they went differs; the frames themselves must not.
        let skip = ["path", "flat_reason", "views", "state_hash"];
        assert_close(&auto, &flat, name, &skip);
        let rows = |csv: &[u8]| -> Vec<Value> {
            String::from_utf8_lossy(csv)
                .lines()
                .map(|l| {
                    l.split(',')
                        .map(|x| x.parse::<f64>().map_or(Value::from(x), Value::from))
                        .collect()
                })
                .collect()
        };
        assert_close(
            &Value::from(rows(&auto_csv)),
            &Value::from(rows(&flat_csv)),
            name,
            &[],
        );
        if auto["state_hash"] == flat["state_hash"] {
            assert!(
                auto_csv == flat_csv,
                "{name}: trajectories differ in the bits"
            );
            assert!(auto_svg == flat_svg, "{name}: frames differ");
            identical += 1;
        }
    }
    // Impacts were compared, not just empty lists.
    assert!(impacts > 100, "only {impacts} impacts");
    eprintln!("{identical} of 4 scenes bit-identical on both paths, {impacts} impacts compared");
}

/// Particle–particle collisions couple a system: auto keeps it flat (saying why) while a local system beside
/// it runs fused; forcing fused on it is exit 1 naming `integrator.path` and the reason, from the command
/// line and from the scene file (with its line), and `--path flat`/`auto` rescue such a file. A Verlet
/// scheme stays flat too.
#[test]
fn coupled_or_verlet_systems_stay_flat_and_refuse_fused() {
    let dir = tempfile::tempdir().unwrap();
    let scene = r#"{"format_version": 1, "seed": 3, "duration": 0.3,
  "integrator": {"scheme": "rk4", "dt": 0.01},
  "forces": [{"type": "gravity", "g": [0, -9.81, 0]}],
  "colliders": [{"type": "plane", "origin": [0, 0, 0], "normal": [0, 1, 0]}],
  "systems": [
    {"name": "free", "emitters": [{"shape": {"type": "point", "at": [0, 1, 0]}, "speed": 1.0,
      "spread": 0.5, "radius": 0.02, "rate": 100}]},
    {"name": "grains", "particle_collisions": true,
     "emitters": [{"shape": {"type": "box", "min": [-0.2, 0.5, -0.2], "max": [0.2, 0.9, 0.2]},
      "radius": 0.03, "rate": 200}]}
  ]}"#;
    let file = write(dir.path(), "mixed.json", scene);
    let auto = run_json(&["scene", "run", &file, "--json"]);
    assert_eq!(paths(&auto), ["fused", "flat"]);
    let why = auto["systems"][1]["flat_reason"].as_str().unwrap();
    assert!(why.contains("systems[1].particle_collisions"), "{why}");
    let flat = run_json(&["scene", "run", &file, "--json", "--path", "flat"]);
    assert_eq!(without_path(auto), without_path(flat.clone()));
    let table = stepwise(&["scene", "run", &file]);
    let text = String::from_utf8_lossy(&table.stdout);
    assert!(
        text.contains("system free:") && text.contains("path fused"),
        "{text}"
    );
    assert!(
        text.contains("path flat (systems[1].particle_collisions"),
        "{text}"
    );

    let forced = stepwise(&["scene", "run", &file, "--path", "fused"]);
    assert_eq!(forced.status.code(), Some(1));
    assert!(forced.stdout.is_empty());
    let err = String::from_utf8_lossy(&forced.stderr);
    for want in [
        "--path fused",
        "integrator.path",
        "'grains'",
        "particle_collisions",
    ] {
        assert!(err.contains(want), "missing {want:?} in: {err}");
    }
    let in_file = write(
        dir.path(),
        "mixed-fused.json",
        &scene.replace("\"dt\": 0.01}", "\"dt\": 0.01,\n  \"path\": \"fused\"}"),
    );
    let o = stepwise(&["scene", "run", &in_file]);
    assert_eq!(o.status.code(), Some(1));
    let err = String::from_utf8_lossy(&o.stderr);
    for want in ["line 3", "integrator.path", "particle_collisions"] {
        assert!(err.contains(want), "missing {want:?} in: {err}");
    }
    // `--path` replaces the file's "fused" before it is checked: such a file runs flat or auto from the
    // command line, with the results of the same scene without the key; `--path fused` is refused naming
    // the flag, as for a file without it.
    let results = |d: Value| {
        let mut d = without_path(d);
        d.as_object_mut().unwrap().remove("file");
        d
    };
    for (over, want) in [("flat", ["flat", "flat"]), ("auto", ["fused", "flat"])] {
        let rescued = run_json(&["scene", "run", &in_file, "--json", "--path", over]);
        assert_eq!(paths(&rescued), want, "--path {over}");
        assert_eq!(results(rescued), results(flat.clone()), "--path {over}");
    }
    let o = stepwise(&["scene", "run", &in_file, "--path", "fused"]);
    assert_eq!(o.status.code(), Some(1));
    let err = String::from_utf8_lossy(&o.stderr);
    for want in ["--path fused", "integrator.path", "'grains'"] {
        assert!(err.contains(want), "missing {want:?} in: {err}");
    }
    // The scene's own choice holds, and the command line overrides it.
    let flat_file = write(
        dir.path(),
        "mixed-flat.json",
        &scene.replace("\"dt\": 0.01}", "\"dt\": 0.01, \"path\": \"flat\"}"),
    );
    let d = run_json(&["scene", "run", &flat_file, "--json"]);
    assert_eq!(paths(&d), ["flat", "flat"]);
    let d = run_json(&["scene", "run", &flat_file, "--json", "--path", "auto"]);
    assert_eq!(paths(&d), ["fused", "flat"]);
    let bad = write(
        dir.path(),
        "bad-path.json",
        &scene.replace("\"dt\": 0.01}", "\"dt\": 0.01, \"path\": \"fast\"}"),
    );
    let o = stepwise(&["scene", "run", &bad]);
    assert_eq!(o.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&o.stderr).contains("integrator.path"));

    // velocity-verlet is not a per-particle map the fused path runs.
    let minimal = write(dir.path(), "minimal.json", MINIMAL);
    let d = run_json(&["scene", "run", &minimal, "--json"]);
    assert_eq!(paths(&d), ["flat"]);
    let why = d["systems"][0]["flat_reason"].as_str().unwrap();
    assert!(
        why.contains("integrator.scheme") && why.contains("velocity-verlet"),
        "{why}"
    );
    let o = stepwise(&["scene", "run", &minimal, "--path", "fused"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&o.stderr).contains("velocity-verlet"));
}

/// `"solver": "mixed-cholesky"` (f32 factor, f64 CG refinement) runs the swinging cloth of
/// `scenes/cloth-corners.json` and follows the default `"cholesky"` closely; a solver the schema does not
/// know is refused naming the key.
#[test]
fn cloth_scene_runs_with_the_mixed_cholesky_solver_and_follows_cholesky() {
    let dir = tempfile::tempdir().unwrap();
    let mut v: Value = serde_json::from_str(
        &std::fs::read_to_string(scenes().join("cloth-corners.json")).unwrap(),
    )
    .unwrap();
    // 30 steps of 1/60 s: the cloth is swinging down fast (pins at the top, free corners falling).
    v["duration"] = 0.5.into();
    let mut run = |solver: &str| -> Vec<[f64; 3]> {
        v["springs"][0]["solver"] = solver.into();
        let file = write(
            dir.path(),
            &format!("cloth-{solver}.json"),
            &serde_json::to_string_pretty(&v).unwrap(),
        );
        let d = run_json(&["scene", "run", &file, "--json"]);
        assert_eq!(d["steps"], 30, "{solver}");
        d["bodies"][0]["positions"]
            .as_array()
            .unwrap()
            .iter()
            .map(|p| [f(&p[0]), f(&p[1]), f(&p[2])])
            .collect()
    };
    let exact = run("cholesky");
    let mixed = run("mixed-cholesky");
    assert_eq!(exact.len(), 24 * 24);
    let (mut diff, mut moved) = (0.0f64, 0.0f64);
    let start_y = 1.6;
    for (a, b) in exact.iter().zip(&mixed) {
        for k in 0..3 {
            diff = diff.max((a[k] - b[k]).abs());
        }
        moved = moved.max((a[1] - start_y).abs());
    }
    eprintln!("max |x_mixed - x_cholesky| = {diff:e} m after 0.5 s (largest drop {moved} m)");
    // The comparison is of a cloth in motion, not of two resting ones.
    assert!(moved > 0.3, "largest drop {moved} m");
    // Measured 4.1e-11 m (rel_tol 1e-10 of the refinement); a looser refinement or a lost one fails this.
    assert!(diff < 2e-10, "max |x_mixed - x_cholesky| = {diff:e} m");
    // The f32 factor leaves its trace: equal bits would mean the key still selected plain Cholesky.
    assert!(diff > 0.0, "mixed-cholesky gave Cholesky's bits");

    v["springs"][0]["solver"] = "mixed".into();
    let bad = write(
        dir.path(),
        "cloth-bad-solver.json",
        &serde_json::to_string_pretty(&v).unwrap(),
    );
    let o = stepwise(&["scene", "run", &bad]);
    assert_eq!(o.status.code(), Some(1));
    let err = String::from_utf8_lossy(&o.stderr);
    for want in ["springs[0]", "mixed-cholesky"] {
        assert!(err.contains(want), "missing {want:?} in: {err}");
    }
}
