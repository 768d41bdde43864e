//! Emitters in scenes and worlds (counts from absolute time, bounded pool, obstacle re-sampling, seeded
//! determinism, errors naming the field) and particle–particle collisions (momentum, energy, exchange).

use proptest::prelude::*;
use stepwise_ode::Scheme;
use stepwise_particles::emit::{Emitter, EmitterShape, Sample, Schedule};
use stepwise_particles::impulse::pair_response;
use stepwise_particles::{
    Collider, Error, Force, Material, ParticleInit, Scene, Shape, Vec3, WhenFull, World,
    WorldOptions,
};

fn fountain() -> Scene {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../scenes/fountain.json");
    Scene::from_file(std::path::Path::new(path)).expect("fountain parses")
}

#[test]
fn fountain_runs_emits_kills_and_reuses_slots() {
    let scene = fountain();
    let mut max_alive = 0;
    let r = scene
        .run(|w| max_alive = max_alive.max(w.pool.len()))
        .unwrap();
    // Births at the starts of the 150 frames, the last at t = 149·dt: ⌊100·t + 1e-9⌋ plus the burst of 20.
    let t_last = 149.0 * 0.0166667;
    let due = (100.0f64 * t_last + 1e-9).floor() as u64 + 20;
    assert_eq!(
        r.stats.emitted + r.stats.dropped_full + r.stats.dropped_inside,
        due
    );
    assert_eq!(r.stats.dropped_inside, 0);
    assert_eq!(r.stats.dropped_full, 0, "capacity 400 holds 1.8 s of 100/s");
    assert!(max_alive <= 400);
    // Lifetimes of at most 1.8 s: everything alive was born in the last 1.8 s (+ one frame).
    assert!(r.particles.iter().all(|p| p.age <= 1.8 + 0.0166667));
    assert!(
        r.particles.len() < r.stats.emitted as usize,
        "particles died"
    );
    // Ids are never reused: the largest exceeds the number of slots in use.
    assert!(r.particles.iter().map(|p| p.id).max().unwrap() + 1 == r.stats.emitted);
    // Every particle above the ground (radius 0.02), and the fountain rose and fell onto it.
    assert!(r.particles.iter().all(|p| p.position.y >= 0.02 - 1e-9));
    assert!(!r.collisions.is_empty());
}

#[test]
fn same_scene_and_seed_are_bit_identical_other_seeds_differ() {
    let scene = fountain();
    let a = scene.run(|_| {}).unwrap();
    let b = scene.run(|_| {}).unwrap();
    assert_eq!(a.hash, b.hash);
    assert_eq!(a.particles, b.particles);
    let mut other = scene.clone();
    other.seed += 1;
    assert_ne!(other.run(|_| {}).unwrap().hash, a.hash);
}

fn emitter(rate: f64, shape: EmitterShape, radius: f64) -> Emitter {
    Emitter {
        shape,
        direction: Vec3::y(),
        spread: 0.5,
        speed: Sample::Const(1.0),
        mass: Sample::Const(1.0),
        radius: Sample::Const(radius),
        lifetime: Sample::Const(f64::INFINITY),
        schedule: Schedule::new(rate, vec![], "e").unwrap(),
        max_tries: 4,
    }
    .validated("e")
    .unwrap()
}

fn world(capacity: usize, colliders: Vec<Collider>) -> World {
    World::new(
        Scheme::by_name("symplectic-euler").unwrap(),
        WorldOptions::default(),
        capacity,
        vec![Force::Gravity {
            g: Vec3::new(0.0, -9.81, 0.0),
        }],
        colliders,
    )
    .unwrap()
}

proptest! {
    #![proptest_config(stepwise_tests::proptest_config(64, "particles-emitters.txt"))]

    /// Through the World: after frames of any lengths in (0, 0.1], the births equal ⌊rate·t + 1e-9⌋, and a
    /// small pool never holds more than its capacity under either policy.
    #[test]
    fn world_emits_floor_rate_t_and_respects_capacity(
        rate in 0.0f64..500.0,
        frames in prop::collection::vec(1e-6f64..=0.1, 1..40),
        replace in any::<bool>(),
    ) {
        // rate < 500 /s over at most 39 frames of 0.1 s: at most 1950 births, so this pool never fills.
        let mut w = world(2048, vec![]);
        w.set_emitters(vec![emitter(rate, EmitterShape::Point { at: Vec3::zeros() }, 0.0)], 1, WhenFull::DropNewest);
        let mut small = world(7, vec![]);
        let policy = if replace { WhenFull::ReplaceOldest } else { WhenFull::DropNewest };
        small.set_emitters(vec![emitter(rate, EmitterShape::Point { at: Vec3::zeros() }, 0.0)], 1, policy);
        let mut t = 0.0f64;
        for h in frames {
            w.step(h).unwrap();
            small.step(h).unwrap();
            t += h;
            prop_assert_eq!(w.t, t);
            w.emit().unwrap();
            small.emit().unwrap();
            let due = (rate * t + 1e-9).floor() as u64;
            prop_assert_eq!(w.stats.emitted, due);
            prop_assert_eq!(w.pool.len() as u64, due);
            prop_assert!(small.pool.len() <= 7);
            let s = small.stats;
            if replace {
                prop_assert_eq!(s.emitted, due);
                prop_assert_eq!(s.replaced, due.saturating_sub(7));
            } else {
                prop_assert_eq!(s.emitted, due.min(7));
                prop_assert_eq!(s.dropped_full, due.saturating_sub(7));
            }
        }
    }

    /// Pair impulses conserve momentum for any masses, velocities, normal and restitution, and kinetic
    /// energy when e = 1 and there is no friction.
    #[test]
    fn pair_impulses_conserve_momentum_and_elastic_energy(
        m1 in 0.01f64..100.0, m2 in 0.01f64..100.0,
        v1 in prop::array::uniform3(-10.0f64..10.0), v2 in prop::array::uniform3(-10.0f64..10.0),
        n in prop::array::uniform3(-1.0f64..1.0),
        e in 0.0f64..=1.0, mu in 0.0f64..1.0, elastic in any::<bool>(),
    ) {
        let n = Vec3::from(n);
        prop_assume!(n.norm() > 1e-3);
        let n = n / n.norm();
        let (v1, v2) = (Vec3::from(v1), Vec3::from(v2));
        let mat = if elastic { Material { restitution: 1.0, friction: 0.0 } } else { Material { restitution: e, friction: mu } };
        let (d1, d2) = pair_response(&v1, &v2, &n, &mat, 1.0 / m1, 1.0 / m2);
        let (a1, a2) = (v1 + d1, v2 + d2);
        let p0 = m1 * v1 + m2 * v2;
        let scale = m1 * v1.norm() + m2 * v2.norm() + 1.0;
        prop_assert!((m1 * a1 + m2 * a2 - p0).norm() <= 1e-12 * scale);
        let ke = |a: Vec3, b: Vec3| 0.5 * m1 * a.norm_squared() + 0.5 * m2 * b.norm_squared();
        let (k0, k1) = (ke(v1, v2), ke(a1, a2));
        // Never gains energy; elastic keeps it.
        prop_assert!(k1 <= k0 * (1.0 + 1e-12) + 1e-12);
        if elastic {
            prop_assert!((k1 - k0).abs() <= 1e-12 * (k0 + 1.0));
        }
    }
}

#[test]
fn head_on_equal_elastic_spheres_exchange_velocities() {
    let mut w = World::new(
        Scheme::by_name("rk4").unwrap(),
        WorldOptions {
            dt: 0.01,
            ..WorldOptions::default()
        },
        2,
        vec![],
        vec![],
    )
    .unwrap();
    w.set_particle_collisions(Some(Material {
        restitution: 1.0,
        friction: 0.0,
    }));
    let ball = |x: f64, vx: f64| ParticleInit {
        position: Vec3::new(x, 0.0, 0.0),
        velocity: Vec3::new(vx, 0.0, 0.0),
        radius: 0.1,
        ..ParticleInit::default()
    };
    w.spawn(&ball(-0.5, 1.0));
    w.spawn(&ball(0.5, -1.0));
    for _ in 0..100 {
        w.step(0.01).unwrap();
    }
    assert_eq!(w.stats.pair_collisions, 1);
    // Slot 0 started on the left moving right; after the exchange it moves left at the same speed.
    assert!((w.pool.velocity(0) - Vec3::new(-1.0, 0.0, 0.0)).norm() < 1e-14);
    assert!((w.pool.velocity(1) - Vec3::new(1.0, 0.0, 0.0)).norm() < 1e-14);
    // Symmetric about the origin, never overlapping after the contact.
    assert!((w.pool.position(0).x + w.pool.position(1).x).abs() < 1e-12);
    assert!(w.pool.position(1).x - w.pool.position(0).x >= 0.2 - 1e-12);
}

#[test]
fn without_the_switch_particles_pass_through_each_other() {
    let mut w = world(2, vec![]);
    let ball = |x: f64, vx: f64| ParticleInit {
        position: Vec3::new(x, 1.0, 0.0),
        velocity: Vec3::new(vx, 0.0, 0.0),
        radius: 0.1,
        ..ParticleInit::default()
    };
    w.spawn(&ball(-0.5, 1.0));
    w.spawn(&ball(0.5, -1.0));
    for _ in 0..60 {
        w.step(1.0 / 60.0).unwrap();
    }
    assert_eq!(w.stats.pair_collisions, 0);
    assert!(w.pool.position(0).x > 0.4);
}

#[test]
fn particles_born_inside_an_obstacle_are_resampled_or_dropped() {
    // A box emitter whose lower half is inside a solid box collider.
    let solid = Collider {
        shape: Shape::Box {
            min: Vec3::new(-1.0, -1.0, -1.0),
            max: Vec3::new(1.0, 0.0, 1.0),
        },
        material: Material::default(),
    };
    let mut w = world(10_000, vec![solid]);
    let shape = EmitterShape::Box {
        min: Vec3::new(-0.5, -0.5, -0.5),
        max: Vec3::new(0.5, 0.5, 0.5),
    };
    w.set_emitters(vec![emitter(1000.0, shape, 0.0)], 9, WhenFull::DropNewest);
    w.step(1.0).unwrap();
    w.emit().unwrap();
    let s = w.stats;
    assert_eq!(s.emitted + s.dropped_inside, 1000);
    // Four tries at probability ½ each: about 1000/16 = 62 dropped (5 σ ≈ 38).
    assert!((25..=100).contains(&s.dropped_inside), "{s:?}");
    // None was born inside (checked at birth: a fresh world steps once more from its births).
    let mut w = world(10_000, vec![solid]);
    w.set_emitters(vec![emitter(1000.0, shape, 0.0)], 9, WhenFull::DropNewest);
    w.t = 1.0;
    w.emit().unwrap();
    assert!(w.pool.alive_slots().all(|i| w.pool.position(i).y >= 0.0));
}

fn error_path(json: &str) -> (String, String) {
    match Scene::from_json(json, "t.json") {
        Err(Error::Parse { path, what, .. }) => (path, what),
        other => panic!("expected a parse error, got {other:?}"),
    }
}

#[test]
fn bad_emitters_name_the_field() {
    let scene = |emitter: &str| {
        format!(
            r#"{{"format_version":1,"duration":1,"integrator":{{"scheme":"rk4","dt":0.01}},
            "emitters":[{{"shape":{{"type":"point","at":[0,0,0]}},"rate":10}}, {emitter}]}}"#
        )
    };
    let cases = [
        (
            r#"{"shape":{"type":"point","at":[0,0,0]},"rate":-1}"#,
            "emitters[1].rate",
        ),
        (
            r#"{"shape":{"type":"point","at":[0,0,0]},"speed":{"min":2,"max":1}}"#,
            "emitters[1].speed",
        ),
        (
            r#"{"shape":{"type":"cone","apex":[0,0,0],"axis":[0,1,0],"half_angle":4}}"#,
            "emitters[1].shape.half_angle",
        ),
        (
            r#"{"shape":{"type":"sphere","center":[0,0,0],"radius":0}}"#,
            "emitters[1].shape.radius",
        ),
        (
            r#"{"shape":{"type":"point","at":[0,0,0]},"bursts":[{"time":-1,"count":3}]}"#,
            "emitters[1].bursts[0].time",
        ),
    ];
    for (e, field) in cases {
        let (path, what) = error_path(&scene(e));
        assert_eq!(path, field, "{what}");
    }
    let (path, _) = error_path(
        r#"{"format_version":1,"duration":1,"integrator":{"scheme":"rk4","dt":0.01},
        "particles":[{"position":[0,0,0]},{"position":[1,0,0]}],"pool":{"capacity":1}}"#,
    );
    assert_eq!(path, "pool.capacity");
    let (path, _) = error_path(
        r#"{"format_version":1,"duration":1,"integrator":{"scheme":"rk4","dt":0.01},
        "pool":{"when_full":"drop-oldest"}}"#,
    );
    assert_eq!(path, "pool.when_full");
}

/// The fountain written with one named system (its top-level particle keys moved into `systems[0]`) runs
/// exactly as the legacy form, bit for bit: system 0 draws from the scene's seed. A second system beside it
/// leaves the first one's particles unchanged (systems do not interact) and has its own pool and ids.
#[test]
fn one_named_system_is_the_legacy_scene_and_systems_are_independent() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../scenes/fountain.json");
    let text = std::fs::read_to_string(path).unwrap();
    let mut v: serde_json::Value = serde_json::from_str(&text).unwrap();
    let mut sys = serde_json::Map::new();
    sys.insert("name".into(), "water".into());
    for key in ["emitters", "pool", "material"] {
        sys.insert(key.into(), v.as_object_mut().unwrap().remove(key).unwrap());
    }
    // Half a second keeps the test cheap.
    v["duration"] = 0.5.into();
    let mut legacy: serde_json::Value = serde_json::from_str(&text).unwrap();
    legacy["duration"] = 0.5.into();
    v["systems"] = serde_json::json!([serde_json::Value::Object(sys.clone())]);
    let run = |v: &serde_json::Value| {
        Scene::from_json(&v.to_string(), "s.json")
            .unwrap()
            .run(|_| {})
            .unwrap()
    };
    let a = run(&legacy);
    let b = run(&v);
    assert_eq!(a.hash, b.hash);
    assert_eq!(a.collisions, b.collisions);
    assert_eq!(b.systems[0].name, "water");
    assert_eq!(a.systems[0].name, "default");
    // Add a second system with the first one's own seed: identical particles, ids from 0 again.
    let mut other = sys.clone();
    other.insert("name".into(), "copy".into());
    other.insert("seed".into(), v["seed"].clone());
    v["systems"]
        .as_array_mut()
        .unwrap()
        .push(serde_json::Value::Object(other));
    let c = run(&v);
    assert_eq!(c.systems.len(), 2);
    assert_eq!(c.systems[0].hash, a.hash);
    assert_eq!(c.systems[1].hash, a.hash);
    assert_eq!(c.stats.emitted, 2 * a.stats.emitted);
    assert_eq!(c.collisions.len(), 2 * a.collisions.len());
    assert!(c.collisions.windows(2).all(|w| w[0].t <= w[1].t));
    let first: Vec<_> = c.particles.iter().filter(|p| p.system == 0).collect();
    let second: Vec<_> = c.particles.iter().filter(|p| p.system == 1).collect();
    assert_eq!(first.len(), second.len());
    assert!(
        first
            .iter()
            .zip(&second)
            .all(|(p, q)| p.id == q.id && p.position == q.position)
    );
}
