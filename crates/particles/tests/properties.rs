//! Property tests: nothing ends a step inside an obstacle, impacts obey −e exactly, the pool is bounded, runs
//! are deterministic.

use proptest::prelude::*;
use stepwise_ode::Scheme;
use stepwise_particles::{
    Collider, Force, Material, ParticleInit, Pool, Shape, Vec3, World, WorldOptions,
};

fn world(scheme: &str, e: f64, inits: &[ParticleInit]) -> World {
    let colliders = vec![
        Collider {
            shape: Shape::Plane {
                origin: Vec3::zeros(),
                normal: Vec3::y(),
            },
            material: Material {
                restitution: e,
                friction: 0.2,
            },
        },
        Collider {
            shape: Shape::Sphere {
                center: Vec3::new(0.0, 1.0, 0.0),
                radius: 0.7,
            },
            material: Material {
                restitution: e,
                friction: 0.0,
            },
        },
        Collider {
            shape: Shape::Capsule {
                c1: Vec3::new(-2.0, 0.5, 1.0),
                c2: Vec3::new(2.0, 0.5, 1.0),
                radius: 0.3,
            },
            material: Material {
                restitution: e,
                friction: 0.0,
            },
        },
        Collider {
            shape: Shape::Box {
                min: Vec3::new(1.0, 0.0, -2.0),
                max: Vec3::new(1.5, 2.0, 2.0),
            },
            material: Material {
                restitution: e,
                friction: 0.0,
            },
        },
    ];
    let mut w = World::new(
        Scheme::by_name(scheme).unwrap(),
        WorldOptions {
            dt: 1.0 / 30.0,
            ..WorldOptions::default()
        },
        inits.len(),
        vec![Force::Gravity {
            g: Vec3::new(0.0, -9.81, 0.0),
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
    #![proptest_config(ProptestConfig::with_cases(48))]

    #[test]
    fn no_particle_ends_a_step_inside_an_obstacle(inits in prop::collection::vec(free_start(), 1..6), e in 0.0..1.0f64) {
        let mut w = world("rk4", e, &inits);
        for _ in 0..60 {
            w.step(w.dt()).unwrap();
            for s in w.pool.alive_slots() {
                for (k, c) in w.colliders().iter().enumerate() {
                    let d = c.shape.contact(&w.pool.position[s]).distance - w.pool.radius[s];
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
    fn pool_is_bounded_and_reuses_slots(ops in prop::collection::vec((any::<bool>(), 0usize..8, 0.0..2.0f64), 1..200)) {
        let mut pool = Pool::with_capacity(8);
        let mut last_id = None;
        for (spawn, slot, life) in ops {
            if spawn {
                let free_before = pool.capacity() - pool.len();
                match pool.spawn(&ParticleInit { lifetime: life, ..Default::default() }) {
                    Some((s, id)) => {
                        prop_assert!(free_before > 0 && s < 8);
                        prop_assert!(last_id.is_none_or(|l| id > l), "ids are never reused");
                        last_id = Some(id);
                    }
                    None => prop_assert_eq!(free_before, 0),
                }
            } else {
                pool.kill(slot);
            }
            pool.age_by(0.1);
            prop_assert!(pool.len() <= pool.capacity());
            prop_assert_eq!(pool.alive_slots().count(), pool.len());
        }
    }
}
