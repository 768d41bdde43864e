//! The fused per-particle path against the flat-vector path: the same particles in the same slots and the
//! same trajectories to rounding (fountain, spheres and drag, several schemes), threads that change nothing,
//! and the worlds that must stay on the flat path.

use stepwise_particles::fused::{FusedOptions, FusedWorld};
use stepwise_particles::{Error, Scene, World};

fn scene_path(name: &str) -> String {
    format!("{}/../../scenes/{name}", env!("CARGO_MANIFEST_DIR"))
}

/// The issue's bound: fused and flat agree "to rounding", max position difference under 1e-12 relative.
const REL: f64 = 1e-12;

/// What a comparison saw.
#[derive(Debug, Default)]
struct Agreement {
    /// max |p_fused − p_flat| / max(1 m, |p_flat|) over every living particle and step.
    max_rel: f64,
    /// Steps at which the state hashes (exact bits) agreed.
    identical_steps: usize,
    collisions: usize,
    max_alive: usize,
    resting_seen: bool,
    /// max |t_fused − t_flat| / max(1 s, t_flat) over the impacts both paths had, in order.
    max_impact_dt: f64,
    /// The first step after which the impact lists differ in length or in (particle, collider).
    impacts_differ_at: Option<usize>,
    /// Sub-steps (one per contact split, plus one a step) equal in both paths.
    substeps_equal: bool,
}

impl Agreement {
    /// Fused and flat agree to rounding: the issue's 1e-12 on positions, the same impacts (the same
    /// particles on the same colliders, at times within 1e-12) and the same contact splits.
    #[track_caller]
    fn assert_to_rounding(&self, what: &str) {
        assert!(
            self.impacts_differ_at.is_none() && self.substeps_equal,
            "{what}: impacts differ: {self:?}"
        );
        assert!(self.max_rel < REL, "{what}: positions: {self:?}");
        assert!(self.max_impact_dt <= REL, "{what}: impact times: {self:?}");
    }
}

/// Steps both paths `steps` frames and compares them after every frame: the same ids in the same slots
/// (so births, deaths and slot reuse agree; asserted), and records how far positions and impacts differ.
#[track_caller]
fn compare(flat: &mut World, fused: &mut FusedWorld, steps: usize) -> Agreement {
    let h = flat.dt();
    let mut out = Agreement::default();
    for step in 0..steps {
        flat.step(h).unwrap();
        fused.step(h).unwrap();
        let slots: Vec<usize> = flat.pool.alive_slots().collect();
        let fused_slots: Vec<usize> = fused.alive_slots().collect();
        assert_eq!(slots, fused_slots, "living slots differ after step {step}");
        for &s in &slots {
            assert_eq!(flat.pool.id[s], fused.id(s), "ids differ in slot {s}");
            assert_eq!(flat.pool.age[s], fused.age(s), "ages differ in slot {s}");
            let p = flat.pool.position(s);
            let d = (fused.position(s) - p).norm() / p.norm().max(1.0);
            out.max_rel = out.max_rel.max(d);
        }
        let same_impacts = flat.collisions.len() == fused.collisions.len()
            && flat
                .collisions
                .iter()
                .zip(&fused.collisions)
                .all(|(a, b)| (a.particle, a.collider) == (b.particle, b.collider));
        if !same_impacts && out.impacts_differ_at.is_none() {
            out.impacts_differ_at = Some(step);
        }
        out.max_alive = out.max_alive.max(slots.len());
        if flat.state_hash() == fused.state_hash() {
            out.identical_steps += 1;
        }
    }
    for (a, b) in flat.collisions.iter().zip(&fused.collisions) {
        out.max_impact_dt = out.max_impact_dt.max((a.t - b.t).abs() / a.t.max(1.0));
    }
    assert_eq!(flat.stats.emitted, fused.stats.emitted);
    out.substeps_equal = flat.stats.substeps == fused.stats.substeps;
    out.collisions = flat.collisions.len();
    out.resting_seen = flat.collisions.iter().any(|c| c.rebound_speed == 0.0);
    out
}

/// scenes/fountain.json at a third of its rate (and pool), so that 1000 steps of both paths take well
/// under a second (the flat path re-integrates the whole system at every one of thousands of impacts),
/// with its gravity scaled by `g_scale`.
fn fountain(g_scale: f64) -> Scene {
    let mut json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(scene_path("fountain.json")).unwrap())
            .unwrap();
    json["emitters"][0]["rate"] = 30.into();
    json["pool"]["capacity"] = 150.into();
    assert_eq!(json["forces"][0]["type"], "gravity");
    let gy = json["forces"][0]["g"][1].as_f64().unwrap();
    json["forces"][0]["g"][1] = (gy * g_scale).into();
    Scene::from_json(&json.to_string(), "fountain.json at rate 30").unwrap()
}

#[test]
fn fountain_fused_and_flat_agree_over_1000_steps() {
    let mut flat = fountain(1.0).build().unwrap();
    let mut fused = flat.to_fused(FusedOptions::serial()).unwrap();
    let a = compare(&mut flat, &mut fused, 1000);
    // A real fountain: births, bounces, rest on the ground, deaths and reused slots all happened.
    assert!(a.collisions > 1000, "{a:?}");
    assert!(a.max_alive > 30 && a.resting_seen, "{a:?}");
    assert!(flat.stats.emitted > 500, "{:?}", flat.stats);
    a.assert_to_rounding("fountain");
    eprintln!("fountain: {a:?}");
}

/// The comparison can fail: a fused world whose gravity is off by 1e-10 (relative) breaks the 1e-12 bound
/// within a few hundred steps, while everything that does not depend on gravity (births, slots, ids, ages)
/// still agrees.
#[test]
fn a_gravity_off_by_1e_10_breaks_the_agreement() {
    let mut flat = fountain(1.0).build().unwrap();
    let mut fused = fountain(1.0 + 1e-10)
        .build()
        .unwrap()
        .to_fused(FusedOptions::serial())
        .unwrap();
    let a = compare(&mut flat, &mut fused, 300);
    assert!(a.collisions > 100, "{a:?}");
    // Positions off by about 1e-10 of the fall, impacts by about 1e-10 of their times.
    assert!(a.max_rel > 100.0 * REL && a.max_rel < 1e-6, "{a:?}");
    assert!(
        a.max_impact_dt > REL || a.impacts_differ_at.is_some(),
        "{a:?}"
    );
    eprintln!("gravity × (1 + 1e-10): {a:?}");
}

/// A fountain over a ball with drag and wind (explicit Runge–Kutta schemes), and with gravity alone
/// (a splitting): spheres, planes, velocity-dependent forces, every stage combination of the tableaux.
fn ball_fountain(scheme: &str, drag: bool, rate: u32, capacity: usize) -> Scene {
    let drag = if drag {
        r#",{"type": "drag", "k": 0.002, "wind": [1.0, 0, 0.5]}"#
    } else {
        ""
    };
    let json = format!(
        r#"{{"format_version": 1, "seed": 11, "duration": 1.0,
        "integrator": {{"scheme": "{scheme}", "dt": 0.01}},
        "forces": [{{"type": "gravity", "g": [0, -9.81, 0]}}{drag}],
        "colliders": [
          {{"type": "plane", "origin": [0, 0, 0], "normal": [0, 1, 0], "restitution": 0.4, "friction": 0.3}},
          {{"type": "sphere", "center": [0.3, 1.2, 0], "radius": 0.35, "restitution": 0.8}}],
        "emitters": [{{
          "shape": {{"type": "cone", "apex": [0, 0.05, 0], "axis": [0, 1, 0], "half_angle": 0.3}},
          "speed": {{"min": 4.0, "max": 6.0}}, "mass": {{"min": 0.01, "max": 0.03}},
          "radius": 0.02, "lifetime": {{"min": 1.0, "max": 2.0}}, "rate": {rate},
          "bursts": [{{"time": 0, "count": 10}}]}}],
        "pool": {{"capacity": {capacity}, "when_full": "replace-oldest"}}}}"#
    );
    Scene::from_json(&json, "ball_fountain").unwrap()
}

#[test]
fn spheres_drag_and_schemes_agree() {
    for (scheme, drag) in [
        ("euler", true),
        ("rk4", true),
        ("heun", true),
        ("leapfrog", false),
        ("symplectic-euler", false),
    ] {
        let sc = ball_fountain(scheme, drag, 50, 60);
        let mut flat = sc.build().unwrap();
        let mut fused = flat.to_fused(FusedOptions::serial()).unwrap();
        let a = compare(&mut flat, &mut fused, 200);
        let sphere_hits = flat.collisions.iter().filter(|c| c.collider == 1).count();
        // The pool fills (replace-oldest) and particles hit the ball and the ground.
        assert!(sphere_hits > 10 && a.collisions > 100, "{scheme}: {a:?}");
        assert!(flat.stats.replaced > 0, "{scheme}: {:?}", flat.stats);
        a.assert_to_rounding(scheme);
        eprintln!("{scheme}: {sphere_hits} sphere hits, {a:?}");
    }
}

/// Two threads fork every pass (threshold 0, tasks of 256 slots); each task's contact search starts without
/// the earlier tasks' earliest contact, so the contact times can differ from the serial order's in the last
/// bit: trajectories agree to rounding, and the same split on one thread or on two gives the same bits.
#[test]
fn two_threads_agree_and_are_reproducible() {
    let sc = ball_fountain("rk4", true, 1200, 1200);
    let two = FusedOptions {
        threads: 2,
        parallel_threshold: 0,
        task_slots: 256,
    };
    let mut flat = sc.build().unwrap();
    let flat_start = sc.build().unwrap();
    let mut fused = flat.to_fused(two).unwrap();
    let mut again = flat.to_fused(two).unwrap();
    let a = compare(&mut flat, &mut fused, 100);
    // Over 256 living slots: the passes forked into at least two tasks.
    assert!(a.max_alive > 400 && a.collisions > 40, "{a:?}");
    a.assert_to_rounding("two threads");
    // Here the split does move contact times' last bits (else the check below would show nothing).
    assert!(a.identical_steps < 100, "{a:?}");
    // The same tasks run one after another on a single thread: the machine's core count does not move a bit.
    let mut one = flat_start
        .to_fused(FusedOptions { threads: 1, ..two })
        .unwrap();
    for _ in 0..100 {
        again.step(0.01).unwrap();
        one.step(0.01).unwrap();
    }
    assert_eq!(again.state_hash(), fused.state_hash());
    assert_eq!(one.state_hash(), fused.state_hash());
    eprintln!("two threads: {a:?}");
}

#[test]
fn coupled_worlds_and_other_schemes_stay_on_the_flat_path() {
    let field = |e: Error| match e {
        Error::InvalidInput { field, .. } => field,
        other => panic!("{other}"),
    };
    let mut w = ball_fountain("rk4", true, 50, 60).build().unwrap();
    w.set_particle_collisions(Some(Default::default()));
    assert_eq!(
        field(w.to_fused(FusedOptions::serial()).err().unwrap()),
        "particle_collisions"
    );
    let mut w = ball_fountain("rk4", true, 50, 60).build().unwrap();
    w.step(0.01).unwrap();
    assert_eq!(
        field(w.to_fused(FusedOptions::serial()).err().unwrap()),
        "step"
    );
    let w = ball_fountain("velocity-verlet", false, 50, 60)
        .build()
        .unwrap();
    assert_eq!(
        field(w.to_fused(FusedOptions::serial()).err().unwrap()),
        "integrator.scheme"
    );
    let w = ball_fountain("rk4", true, 50, 60).build().unwrap();
    assert_eq!(
        field(
            w.to_fused(FusedOptions {
                threads: 0,
                ..FusedOptions::default()
            })
            .err()
            .unwrap()
        ),
        "threads"
    );
}
