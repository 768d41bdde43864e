//! `World::step` (the flat path) never allocates once warmed up: with force fields, sphere, plane and capsule
//! colliders, an emitter whose particles die (births and deaths every frame, so the number of living
//! particles changes), impacts, resting contact with friction, and particle–particle collisions. Counted per
//! thread by the alloc binary's global allocator.

use stepwise_ode::Scheme;
use stepwise_particles::emit::{Emitter, EmitterShape, Sample, Schedule};
use stepwise_particles::{
    Collider, Force, Material, ParticleInit, Shape, Vec3, WhenFull, World, WorldOptions,
};

use stepwise_tests::alloc_counter::allocations_in;

const DT: f64 = 1.0 / 60.0;
const CAPACITY: usize = 120;

fn colliders() -> Vec<Collider> {
    let material = Material {
        restitution: 0.4,
        friction: 0.3,
    };
    [
        Shape::Plane {
            origin: Vec3::zeros(),
            normal: Vec3::y(),
        },
        Shape::Sphere {
            center: Vec3::new(0.0, 0.6, 0.0),
            radius: 0.3,
        },
        Shape::Capsule {
            c1: Vec3::new(-1.0, 0.2, 0.4),
            c2: Vec3::new(1.0, 0.2, 0.4),
            radius: 0.15,
        },
    ]
    .into_iter()
    .map(|shape| Collider { shape, material })
    .collect()
}

/// A fountain over the obstacles: 150 particles/s living 0.4–0.9 s, so after the first second births and
/// deaths happen every frame and the living count changes from frame to frame.
fn fountain() -> Emitter {
    Emitter {
        shape: EmitterShape::Disc {
            center: Vec3::new(0.0, 1.5, 0.0),
            normal: Vec3::y(),
            radius: 0.6,
        },
        direction: Vec3::y(),
        spread: 0.6,
        speed: Sample::Range(stepwise_particles::emit::Range { min: 0.5, max: 2.0 }),
        mass: Sample::Const(0.01),
        radius: Sample::Const(0.03),
        lifetime: Sample::Range(stepwise_particles::emit::Range { min: 0.4, max: 0.9 }),
        schedule: Schedule::new(150.0, vec![], "emitters[0]").unwrap(),
        max_tries: 4,
    }
    .validated("emitters[0]")
    .unwrap()
}

fn world(scheme: &str, drag: bool, pairs: bool) -> World {
    let mut forces = vec![Force::Gravity {
        g: Vec3::new(0.0, -9.81, 0.0),
    }];
    if drag {
        forces.push(Force::LinearDrag {
            k: 1e-3,
            wind: Vec3::new(0.2, 0.0, 0.0),
        });
    }
    let options = WorldOptions {
        dt: DT,
        ..WorldOptions::default()
    };
    let mut w = World::new(
        Scheme::by_name(scheme).unwrap(),
        options,
        CAPACITY,
        forces,
        colliders(),
    )
    .unwrap();
    // Long-lived particles dropped onto the floor beside the obstacles: they come to rest and slide with
    // friction, so resting contact and its friction kicks run every step.
    for i in 0..6 {
        w.spawn(&ParticleInit {
            position: Vec3::new(-1.5 + 0.1 * i as f64, 0.05 + 0.02 * i as f64, -0.8),
            velocity: Vec3::new(0.3, 0.0, 0.1),
            mass: 0.01,
            radius: 0.03,
            lifetime: f64::INFINITY,
        })
        .unwrap();
    }
    w.set_emitters(vec![fountain()], 7, WhenFull::ReplaceOldest);
    if pairs {
        w.set_particle_collisions(Some(Material {
            restitution: 0.6,
            friction: 0.0,
        }));
    }
    w
}

/// Warms `w` up for 1.5 s, then counts the allocations of the next 120 steps, checking that they saw births,
/// impacts and (if `pairs`) particle–particle impacts. The impact log is the caller's record and grows with
/// every impact, so it gets room first (its growth is the log's, not the step's).
fn allocations_per_step(mut w: World, pairs: bool) -> u64 {
    for _ in 0..90 {
        w.step(DT).unwrap();
    }
    w.collisions.reserve(100_000);
    let before = w.stats;
    let allocs = allocations_in(|| {
        for _ in 0..120 {
            w.step(DT).unwrap();
        }
    });
    let after = w.stats;
    // The counted steps must exercise what they claim to.
    assert!(after.emitted > before.emitted, "no births while counting");
    assert!(after.steps - before.steps == 120);
    assert!(
        after.collisions > before.collisions,
        "no impacts while counting"
    );
    if pairs {
        assert!(
            after.pair_collisions > before.pair_collisions,
            "no particle-particle impacts while counting"
        );
    }
    allocs
}

/// Allocations in 120 warm steps of each scheme's world; asserts none, listing every offender.
fn check(schemes: &[&str], pairs: bool) {
    let counts: Vec<(&str, u64)> = schemes
        .iter()
        .map(|&scheme| {
            // The Verlet family takes a(t, p) only: no drag there.
            let drag = !matches!(scheme, "symplectic-euler" | "velocity-verlet" | "verlet");
            (
                scheme,
                allocations_per_step(world(scheme, drag, pairs), pairs),
            )
        })
        .collect();
    assert!(
        counts.iter().all(|&(_, n)| n == 0),
        "allocations in 120 warm steps (scheme, count): {counts:?}"
    );
}

#[test]
fn flat_steps_with_emitters_and_colliders_allocate_nothing() {
    check(
        &[
            "euler",
            "rk4",
            "symplectic-euler",
            "velocity-verlet",
            "verlet",
        ],
        false,
    );
}

#[test]
fn flat_steps_with_particle_collisions_allocate_nothing() {
    check(&["rk4", "symplectic-euler"], true);
}

/// The fused bench's flat variants in miniature: a fixed set of particles in flight above the floor (no
/// births, deaths or impacts).
#[test]
fn flat_steps_in_flight_allocate_nothing() {
    for (scheme, drag) in [("symplectic-euler", false), ("euler", true)] {
        let mut forces = vec![Force::Gravity {
            g: Vec3::new(0.0, -9.81, 0.0),
        }];
        if drag {
            forces.push(Force::LinearDrag {
                k: 1e-3,
                wind: Vec3::zeros(),
            });
        }
        let mut w = World::new(
            Scheme::by_name(scheme).unwrap(),
            WorldOptions::default(),
            1000,
            forces,
            colliders(),
        )
        .unwrap();
        for i in 0..1000 {
            let x = i as f64 * 1e-3;
            w.spawn(&ParticleInit {
                position: Vec3::new(x, 5000.0 + x, -x),
                velocity: Vec3::new(0.1, 0.0, -0.1),
                mass: 0.01,
                radius: 0.01,
                lifetime: f64::INFINITY,
            })
            .unwrap();
        }
        w.step(DT).unwrap();
        let allocs = allocations_in(|| {
            for _ in 0..20 {
                w.step(DT).unwrap();
            }
        });
        assert_eq!(w.stats.collisions, 0);
        assert_eq!(allocs, 0, "{scheme}: allocations in 20 steps in flight");
    }
}
