//! Property tests: nothing ends a step inside an obstacle, impacts obey −e exactly, no event fires twice, the
//! pool is bounded and reuses slots, runs are deterministic, and malformed scenes never panic.

use proptest::prelude::*;
use stepwise_ode::Scheme;
use stepwise_particles::{
    Collider, CollisionRecord, Error, Force, Material, ParticleInit, Pool, Scene, Shape, Vec3,
    World, WorldOptions,
};

const MINIMAL: &str = r#"{"format_version":1,"seed":7,"duration":3.0,"integrator":{"scheme":"velocity-verlet",
   "dt":0.0166667},"particles":[{"position":[0,1,0],"velocity":[0,0,0],"mass":1.0}],
   "forces":[{"type":"gravity","g":[0,-9.81,0]}],
   "colliders":[{"type":"plane","origin":[0,0,0],"normal":[0,1,0],"restitution":0.5}]}"#;

/// Pieces inserted into or substituted in a valid scene: structure, numbers of every sign and size, wrong
/// types, unknown names and fields.
const MUTATIONS: &[&str] = &[
    "{",
    "}",
    "[",
    "]",
    ",",
    ":",
    "\"",
    "0",
    "-1",
    "1e999",
    "-0.0",
    "1e-320",
    "null",
    "true",
    "\"x\"",
    "\"rk5\"",
    "\"drag\"",
    "\"k\":1,",
    "\"radius\":-1,",
    "\"mass\":0,",
    "\"dt\":-1,",
    "\"extra\":1,",
    "\u{e9}",
    " ",
];

fn floor_char(s: &str, mut i: usize) -> usize {
    while !s.is_char_boundary(i) {
        i -= 1;
    }
    i
}

/// No (particle, collider) event fires twice at the same t.
fn no_event_twice(c: &[CollisionRecord]) -> bool {
    let mut seen = std::collections::HashSet::new();
    c.iter()
        .all(|c| seen.insert((c.particle, c.collider, c.t.to_bits())))
}

fn collider(shape: Shape, restitution: f64, friction: f64) -> Collider {
    Collider {
        shape,
        material: Material {
            restitution,
            friction,
        },
    }
}

fn world(scheme: &str, e: f64, inits: &[ParticleInit]) -> World {
    let v = Vec3::new;
    let colliders = vec![
        collider(
            Shape::Plane {
                origin: Vec3::zeros(),
                normal: Vec3::y(),
            },
            e,
            0.2,
        ),
        collider(
            Shape::Sphere {
                center: v(0.0, 1.0, 0.0),
                radius: 0.7,
            },
            e,
            0.0,
        ),
        collider(
            Shape::Capsule {
                c1: v(-2.0, 0.5, 1.0),
                c2: v(2.0, 0.5, 1.0),
                radius: 0.3,
            },
            e,
            0.0,
        ),
        collider(
            Shape::Box {
                min: v(1.0, 0.0, -2.0),
                max: v(1.5, 2.0, 2.0),
            },
            e,
            0.0,
        ),
        // A container cut by the floor: particles come to rest in the wedge between the two.
        collider(
            Shape::SphereInside {
                center: v(0.0, 1.0, 0.0),
                radius: 6.0,
            },
            e,
            0.0,
        ),
    ];
    let mut w = World::new(
        Scheme::by_name(scheme).unwrap(),
        WorldOptions {
            dt: 1.0 / 30.0,
            ..WorldOptions::default()
        },
        inits.len(),
        vec![Force::Gravity {
            g: v(0.0, -9.81, 0.0),
        }],
        colliders,
    )
    .unwrap();
    for p in inits {
        w.spawn(p);
    }
    w
}

fn free_start() -> impl Strategy<Value = ParticleInit> {
    (
        -3.0..3.0f64,
        2.0..4.0f64,
        -3.0..3.0f64,
        -8.0..8.0f64,
        -8.0..8.0f64,
        -8.0..8.0f64,
        0.0..0.1f64,
    )
        .prop_map(|(x, y, z, vx, vy, vz, r)| ParticleInit {
            position: Vec3::new(x, y, z),
            velocity: Vec3::new(vx, vy, vz),
            radius: r,
            ..Default::default()
        })
}

proptest! {
    #![proptest_config(stepwise_tests::proptest_config(48, "particles-properties.txt"))]

    #[test]
    fn no_particle_ends_a_step_inside_an_obstacle(
        inits in prop::collection::vec(free_start(), 1..6),
        e in 0.0..1.0f64,
        scheme in prop::sample::select(&["rk4", "velocity-verlet", "midpoint"][..]),
    ) {
        let mut w = world(scheme, e, &inits);
        for _ in 0..90 {
            w.step(w.dt()).unwrap();
            prop_assert!(no_event_twice(&w.collisions), "{:?}", w.collisions);
            for s in w.pool.alive_slots() {
                for (k, c) in w.colliders().iter().enumerate() {
                    let d = c.shape.contact(&w.pool.position(s)).distance - w.pool.radius[s];
                    prop_assert!(d > -1e-9, "particle {s} inside collider {k} by {d} at t = {}", w.t);
                }
            }
        }
    }

    #[test]
    fn impacts_scale_the_normal_velocity_by_minus_e(inits in prop::collection::vec(free_start(), 1..4), e in 0.05..1.0f64) {
        let mut w = world("velocity-verlet", e, &inits);
        for _ in 0..60 {
            w.step(w.dt()).unwrap();
        }
        prop_assert!(no_event_twice(&w.collisions));
        for c in &w.collisions {
            // Either Newton's law exactly, or resting contact below the threshold.
            let newton = (c.rebound_speed - e * c.normal_speed).abs() <= 1e-12 * c.normal_speed.max(1.0);
            let resting = c.rebound_speed == 0.0 && e * c.normal_speed < WorldOptions::default().rest_speed;
            prop_assert!(newton || resting, "{c:?} with e = {e}");
        }
    }

    #[test]
    fn same_input_same_bits(inits in prop::collection::vec(free_start(), 1..6)) {
        let mut a = world("rk4", 0.6, &inits);
        let mut b = world("rk4", 0.6, &inits);
        for _ in 0..30 {
            a.step(a.dt()).unwrap();
            b.step(b.dt()).unwrap();
        }
        prop_assert_eq!(a.state_hash(), b.state_hash());
    }

    #[test]
    fn same_seed_same_scene_hash(seed in any::<u64>(), vy in -5.0..5.0f64, e in 0.0..1.0f64) {
        let text = format!(
            r#"{{"format_version":1,"seed":{seed},"duration":2.0,"integrator":{{"scheme":"rk4","dt":0.02}},
            "particles":[{{"position":[0,1,0],"velocity":[1,{vy},0.5],"radius":0.05}},{{"position":[0.5,2,0.2]}}],
            "forces":[{{"type":"gravity","g":[0,-9.81,0]}},{{"type":"drag","k":0.1,"wind":[1,0,0]}}],
            "colliders":[{{"type":"plane","origin":[0,0,0],"normal":[0,1,0],"restitution":{e}}},
                         {{"type":"sphere","center":[0,0,0],"radius":3,"inside":true}}]}}"#
        );
        let a = Scene::from_json(&text, "a.json").unwrap().run(|_| {}).unwrap();
        let b = Scene::from_json(&text, "b.json").unwrap().run(|_| {}).unwrap();
        prop_assert_eq!(a.hash, b.hash);
        prop_assert_eq!(a, b);
    }

    #[test]
    fn pool_is_bounded_and_reuses_slots(ops in prop::collection::vec((any::<bool>(), 0usize..8, 0.0..2.0f64), 1..200)) {
        let mut pool = Pool::with_capacity(8);
        let mut ids = std::collections::HashSet::new();
        for (spawn, slot, life) in ops {
            let alive_before = pool.alive.clone();
            if spawn {
                let free_before = pool.capacity() - pool.len();
                match pool.spawn(&ParticleInit { lifetime: life, ..Default::default() }) {
                    Some((s, id)) => {
                        prop_assert!(free_before > 0 && s < 8);
                        prop_assert!(!alive_before[s], "slot {s} was taken");
                        // Dead slots are reused, lowest first.
                        let lowest_free = (0..8).find(|&i| !alive_before[i]).unwrap();
                        prop_assert_eq!(s, lowest_free);
                        prop_assert!(ids.insert(id), "id {id} reused");
                        prop_assert_eq!(pool.id[s], id);
                    }
                    None => prop_assert_eq!(free_before, 0, "a free slot was refused"),
                }
            } else {
                pool.kill(slot);
                prop_assert!(!pool.alive[slot]);
            }
            pool.age_by(0.1);
            prop_assert!(pool.len() <= pool.capacity());
            prop_assert_eq!(pool.alive_slots().count(), pool.len());
            for s in pool.alive_slots() {
                prop_assert!(pool.age[s] <= pool.lifetime[s]);
            }
        }
    }

    #[test]
    fn pair_impulses_conserve_momentum_and_obey_minus_e(
        m1 in 0.1..10.0f64, m2 in 0.1..10.0f64, e in 0.0..=1.0f64, mu in 0.0..1.0f64,
        v1 in prop::array::uniform3(-5.0..5.0f64), v2 in prop::array::uniform3(-5.0..5.0f64),
        n in prop::array::uniform3(-1.0..1.0f64),
    ) {
        let n = Vec3::from(n);
        prop_assume!(n.norm() > 0.1);
        let n = n.normalize();
        let (v1, v2) = (Vec3::from(v1), Vec3::from(v2));
        let mat = Material { restitution: e, friction: mu };
        let (d1, d2) = stepwise_particles::impulse::pair_response(&v1, &v2, &n, &mat, 1.0 / m1, 1.0 / m2);
        let scale = m1 * v1.norm() + m2 * v2.norm() + 1.0;
        prop_assert!((m1 * d1 + m2 * d2).norm() <= 1e-13 * scale, "momentum changed by {}", m1 * d1 + m2 * d2);
        let (before, after) = (n.dot(&(v1 - v2)), n.dot(&(v1 + d1 - v2 - d2)));
        if before < 0.0 {
            prop_assert!((after + e * before).abs() <= 1e-13 * (1.0 + before.abs()), "{before} -> {after}");
        } else {
            prop_assert_eq!((d1, d2), (Vec3::zeros(), Vec3::zeros()));
        }
    }

}

proptest! {
    // Parsing is cheap: many more cases than the simulations above.
    #![proptest_config(stepwise_tests::proptest_config(2000, "particles-properties.txt"))]

    /// Whatever the bytes, parsing returns a scene or an error that names the file and a line; never a panic.
    #[test]
    fn malformed_scenes_never_panic(
        edits in prop::collection::vec((0usize..400, 0usize..3, prop::sample::select(MUTATIONS)), 0..4),
        cut in 0usize..420,
    ) {
        let mut text = MINIMAL.to_string();
        for (at, kind, piece) in edits {
            let at = floor_char(&text, at % (text.len() + 1));
            match kind {
                0 => text.insert_str(at, piece),
                1 => {
                    let end = floor_char(&text, (at + piece.len()).min(text.len()));
                    text.replace_range(at..end, "");
                }
                _ => {
                    let end = floor_char(&text, (at + 1).min(text.len()));
                    text.replace_range(at..end, piece);
                }
            }
        }
        // Truncate half of the cases (cut ≥ len keeps the text whole).
        let cut = floor_char(&text, cut.min(text.len()));
        if cut >= text.len() / 2 {
            text.truncate(cut);
        }
        match Scene::from_json(&text, "m.json") {
            Ok(scene) => {
                // Keep the run short: a mutated duration may ask for billions of steps.
                if scene.duration / scene.integrator.dt < 1e4 {
                    let _ = scene.run(|_| {});
                }
            }
            Err(e) => {
                let msg = e.to_string();
                prop_assert!(matches!(e, Error::Parse { line, column, .. } if line >= 1 && column >= 1), "{msg}");
                prop_assert!(msg.starts_with("m.json: line "), "{msg}");
            }
        }
    }
}
