//! Physics oracles: closed-form bounces, impact times, drag, and no tunnelling at any speed.

use stepwise_ode::Scheme;
use stepwise_particles::{
    Collider, Force, Material, ParticleInit, Scene, Shape, Vec3, World, WorldOptions,
};

const G: f64 = 9.81;

fn plane_y0(restitution: f64) -> Collider {
    Collider {
        shape: Shape::Plane {
            origin: Vec3::zeros(),
            normal: Vec3::y(),
        },
        material: Material {
            restitution,
            friction: 0.0,
        },
    }
}

fn drop_world(scheme: &str, dt: f64, e: f64, h0: f64) -> World {
    let mut w = World::new(
        Scheme::by_name(scheme).unwrap(),
        WorldOptions {
            dt,
            ..WorldOptions::default()
        },
        1,
        vec![Force::Gravity {
            g: Vec3::new(0.0, -G, 0.0),
        }],
        vec![plane_y0(e)],
    )
    .unwrap();
    w.spawn(&ParticleInit {
        position: Vec3::new(0.0, h0, 0.0),
        ..Default::default()
    });
    w
}

/// Runs frames of `dt` until `t_end` (last frame shortened), calling `f` after each.
fn run_until(w: &mut World, t_end: f64, mut f: impl FnMut(&World)) {
    let (dt, t0) = (w.dt(), w.t);
    let n = ((t_end - t0) / dt * (1.0 - 1e-12)).ceil() as usize;
    for i in 1..=n {
        let t_next = if i == n { t_end } else { t0 + i as f64 * dt };
        let h = t_next - w.t;
        w.step(h).unwrap();
        f(w);
    }
}

#[test]
fn dropped_ball_apex_heights_and_impact_times() {
    let h0 = 1.0;
    let t0 = (2.0 * h0 / G).sqrt();
    for scheme in ["velocity-verlet", "rk4", "leapfrog", "verlet"] {
        for dt in [1e-3, 1.0 / 60.0, 0.1] {
            for e in [0.5, 0.8] {
                let mut w = drop_world(scheme, dt, e, h0);
                // Apex of the ballistic flight after bounce k, from any state in it: y + v²/2g.
                let mut apex: Vec<Option<f64>> = vec![None; 12];
                let t_tenth = t0 * (1.0 + 2.0 * e * (1.0 - e.powi(10)) / (1.0 - e));
                run_until(&mut w, t_tenth, |w| {
                    let k = w.collisions.len();
                    let s = w.pool.alive_slots().next().unwrap();
                    let (y, vy) = (w.pool.position(s).y, w.pool.velocity(s).y);
                    if k < apex.len() && y > 0.0 && apex[k].is_none() {
                        apex[k] = Some(y + vy * vy / (2.0 * G));
                    }
                });
                assert!(
                    w.collisions.len() >= 10,
                    "{scheme} dt={dt} e={e}: {} impacts",
                    w.collisions.len()
                );
                for (i, c) in w.collisions.iter().take(10).enumerate() {
                    let k = i as i32 + 1;
                    let expect = t0 * (1.0 + 2.0 * e * (1.0 - e.powi(k - 1)) / (1.0 - e));
                    let rel = (c.t - expect).abs() / expect;
                    assert!(
                        rel < 1e-9,
                        "{scheme} dt={dt} e={e}: impact {k} at {} expected {expect} (rel {rel:e})",
                        c.t
                    );
                    assert!((c.rebound_speed - e * c.normal_speed).abs() <= 1e-12 * c.normal_speed);
                }
                for (k, a) in apex.iter().enumerate().take(10).skip(1) {
                    // A flight shorter than a frame may not be sampled; the ones that are must be exact.
                    if let Some(a) = a {
                        let expect = e.powi(2 * k as i32) * h0;
                        let rel = (a - expect).abs() / expect;
                        assert!(
                            rel < 1e-9,
                            "{scheme} dt={dt} e={e}: apex {k} {a} expected {expect} (rel {rel:e})"
                        );
                    }
                }
            }
        }
    }
}

#[test]
fn inelastic_ball_comes_to_rest_and_stays() {
    // Not explicit Euler: its position lags its velocity, so the flight between impacts is not the parabola
    // the impulses assume and the hops do not die out on schedule (measured: still 9e-6 m up at t = 3 with
    // dt = 1e-3).
    for (scheme, dt) in ["velocity-verlet", "rk4", "leapfrog", "verlet", "midpoint"]
        .into_iter()
        .flat_map(|s| [1e-3, 1.0 / 60.0, 0.1].map(|dt| (s, dt)))
    {
        let mut w = drop_world(scheme, dt, 0.5, 1.0);
        run_until(&mut w, 3.0, |_| {});
        let n_at_rest = w.collisions.len();
        let s = w.pool.alive_slots().next().unwrap();
        assert!(
            w.pool.position(s).y.abs() < 1e-12,
            "{scheme} dt={dt}: y = {}",
            w.pool.position(s).y
        );
        assert_eq!(w.pool.velocity(s).y, 0.0, "{scheme} dt={dt}");
        run_until(&mut w, 10.0, |w| {
            let s = w.pool.alive_slots().next().unwrap();
            assert!(w.pool.position(s).y.abs() < 1e-12 && w.pool.velocity(s).y == 0.0);
        });
        assert_eq!(
            w.collisions.len(),
            n_at_rest,
            "{scheme} dt={dt}: no impact once at rest"
        );
    }
}

#[test]
fn elastic_bounces_conserve_energy() {
    for dt in [1e-3, 1.0 / 60.0, 0.1] {
        let mut w = drop_world("velocity-verlet", dt, 1.0, 1.0);
        let mut energies = Vec::new();
        let mut seen = 0;
        run_until(&mut w, 10.0, |w| {
            if w.collisions.len() > seen {
                seen = w.collisions.len();
                let s = w.pool.alive_slots().next().unwrap();
                let (p, v) = (w.pool.position(s), w.pool.velocity(s));
                energies.push(G * p.y + 0.5 * v.norm_squared());
            }
        });
        assert!(energies.len() >= 10, "dt={dt}: {} bounces", energies.len());
        let e0 = G * 1.0;
        for (k, e) in energies.iter().enumerate() {
            let drift = (e - e0).abs() / e0;
            assert!(
                drift < 1e-6 * (k + 1) as f64,
                "dt={dt}: bounce {k} energy drift {drift:e}"
            );
        }
    }
}

fn bullet(shape: Shape, contact_x: f64) {
    for dt in [1.0 / 60.0, 0.1] {
        let mut w = World::new(
            Scheme::by_name("velocity-verlet").unwrap(),
            WorldOptions {
                dt,
                ..WorldOptions::default()
            },
            1,
            vec![],
            vec![Collider {
                shape,
                material: Material {
                    restitution: 1.0,
                    friction: 0.0,
                },
            }],
        )
        .unwrap();
        w.spawn(&ParticleInit {
            position: Vec3::new(-10.0, 0.0, 0.0),
            velocity: Vec3::new(1000.0, 0.0, 0.0),
            ..Default::default()
        });
        run_until(&mut w, 1.0, |_| {});
        assert_eq!(
            w.collisions.len(),
            1,
            "{shape:?} dt={dt}: {:?}",
            w.collisions
        );
        let expect = (contact_x + 10.0) / 1000.0;
        assert!(
            (w.collisions[0].t - expect).abs() < 1e-12,
            "{shape:?}: t = {} expected {expect}",
            w.collisions[0].t
        );
        let s = w.pool.alive_slots().next().unwrap();
        assert!(w.pool.velocity(s).x < 0.0 && w.pool.position(s).x < contact_x);
    }
}

#[test]
fn fast_particles_do_not_tunnel() {
    bullet(
        Shape::Plane {
            origin: Vec3::zeros(),
            normal: Vec3::new(-1.0, 0.0, 0.0),
        },
        0.0,
    );
    bullet(
        Shape::Box {
            min: Vec3::new(0.0, -1.0, -1.0),
            max: Vec3::new(1e-3, 1.0, 1.0),
        },
        0.0,
    );
    bullet(
        Shape::Capsule {
            c1: Vec3::new(0.0, -1.0, 0.0),
            c2: Vec3::new(0.0, 1.0, 0.0),
            radius: 0.01,
        },
        -0.01,
    );
    bullet(
        Shape::Sphere {
            center: Vec3::new(0.5, 0.0, 0.0),
            radius: 0.5,
        },
        0.0,
    );
}

#[test]
fn capsule_regions_by_drop() {
    // A horizontal capsule along x from -1 to 1, radius 0.25, axis at y = 0; drops from y = 2.
    let cap = Shape::Capsule {
        c1: Vec3::new(-1.0, 0.0, 0.0),
        c2: Vec3::new(1.0, 0.0, 0.0),
        radius: 0.25,
    };
    for (x, top) in [
        (0.3, 0.25),
        (-1.1, (0.25f64 * 0.25 - 0.01).sqrt()),
        (1.2, (0.25f64 * 0.25 - 0.04).sqrt()),
    ] {
        let mut w = World::new(
            Scheme::by_name("rk4").unwrap(),
            WorldOptions {
                dt: 1.0 / 60.0,
                ..WorldOptions::default()
            },
            1,
            vec![Force::Gravity {
                g: Vec3::new(0.0, -G, 0.0),
            }],
            vec![Collider {
                shape: cap,
                material: Material {
                    restitution: 0.5,
                    friction: 0.0,
                },
            }],
        )
        .unwrap();
        w.spawn(&ParticleInit {
            position: Vec3::new(x, 2.0, 0.0),
            ..Default::default()
        });
        run_until(&mut w, 1.0, |_| {});
        let expect = (2.0 * (2.0 - top) / G).sqrt();
        let c = w.collisions.first().expect("hits the capsule");
        assert!((c.t - expect).abs() < 1e-10, "x={x}: {} vs {expect}", c.t);
    }
}

#[test]
fn linear_drag_with_wind_matches_closed_form() {
    let (k, m) = (0.5, 2.0);
    let wind = Vec3::new(3.0, 0.0, -1.0);
    let g = Vec3::new(0.0, -G, 0.0);
    let (p0, v0) = (Vec3::new(0.0, 100.0, 0.0), Vec3::new(1.0, 5.0, 2.0));
    let mut w = World::new(
        Scheme::by_name("rk4").unwrap(),
        WorldOptions {
            dt: 1.0 / 60.0,
            ..WorldOptions::default()
        },
        1,
        vec![Force::Gravity { g }, Force::LinearDrag { k, wind }],
        vec![],
    )
    .unwrap();
    w.spawn(&ParticleInit {
        position: p0,
        velocity: v0,
        mass: m,
        ..Default::default()
    });
    let t = 3.0;
    run_until(&mut w, t, |_| {});
    // v' = g − (k/m)(v − w): v∞ = w + g m/k.
    let vinf = wind + g * (m / k);
    let decay = (-k / m * t).exp();
    let v = vinf + (v0 - vinf) * decay;
    let p = p0 + vinf * t + (v0 - vinf) * (m / k) * (1.0 - decay);
    let s = w.pool.alive_slots().next().unwrap();
    assert!(
        (w.pool.position(s) - p).norm() / p.norm() < 1e-8,
        "{} vs {p}",
        w.pool.position(s)
    );
    assert!((w.pool.velocity(s) - v).norm() / v.norm() < 1e-8);
}

#[test]
fn vortex_drag_matches_a_fine_reference() {
    use stepwise_ode::{FixedOptions, FnProblem, solve_fixed};
    let (center, axis, omega, radius, k, m) = (Vec3::zeros(), Vec3::z(), 3.0, 1.5, 0.8, 1.0);
    let vortex = Force::Vortex {
        center,
        axis,
        omega,
        radius,
        k,
    };
    let p0 = Vec3::new(2.0, 0.0, 0.5);
    let mut w = World::new(
        Scheme::by_name("rk4").unwrap(),
        WorldOptions {
            dt: 1.0 / 60.0,
            ..WorldOptions::default()
        },
        1,
        vec![vortex],
        vec![],
    )
    .unwrap();
    w.spawn(&ParticleInit {
        position: p0,
        mass: m,
        ..Default::default()
    });
    run_until(&mut w, 2.0, |_| {});
    // The same ODE written out by hand, at a 64× finer step.
    let ode = FnProblem::new(6, |_t, y: &[f64], d: &mut [f64]| {
        let (p, v) = (Vec3::new(y[0], y[1], y[2]), Vec3::new(y[3], y[4], y[5]));
        let r2 = p.x * p.x + p.y * p.y;
        let u = omega * Vec3::new(-p.y, p.x, 0.0) / (1.0 + r2 / (radius * radius));
        let a = -k * (v - u) / m;
        d[..3].copy_from_slice(v.as_slice());
        d[3..].copy_from_slice(a.as_slice());
    });
    let reference = solve_fixed(
        &ode,
        &Scheme::by_name("rk4").unwrap(),
        0.0,
        &[2.0, 0.0, 0.5, 0.0, 0.0, 0.0],
        &FixedOptions::new(1.0 / 3840.0, 2.0).unwrap(),
    )
    .unwrap();
    let r = reference.last();
    let s = w.pool.alive_slots().next().unwrap();
    let err = (w.pool.position(s) - Vec3::new(r[0], r[1], r[2])).norm();
    assert!(err < 1e-8, "vortex position error {err:e}");
}

#[test]
fn minimal_scene_from_the_issue_runs_as_written() {
    let text = r#"{"format_version":1,"seed":7,"duration":3.0,"integrator":{"scheme":"velocity-verlet",
   "dt":0.0166667},"particles":[{"position":[0,1,0],"velocity":[0,0,0],"mass":1.0}],
   "forces":[{"type":"gravity","g":[0,-9.81,0]}],
   "colliders":[{"type":"plane","origin":[0,0,0],"normal":[0,1,0],"restitution":0.5}]}"#;
    let scene = Scene::from_json(text, "minimal.json").unwrap();
    let mut frames = 0;
    let run = scene.run(|_| frames += 1).unwrap();
    assert_eq!(run.steps, 180);
    assert_eq!(frames, 181);
    let t0 = (2.0f64 / 9.81).sqrt();
    assert!((run.collisions[0].t - t0).abs() < 1e-12);
    assert!(
        (run.collisions[1].t - 2.0 * t0).abs() < 1e-9,
        "second impact at t0(1 + 2e) = 2 t0"
    );
    assert!(
        run.particles[0].position.y.abs() < 1e-12,
        "at rest on the floor by t = 3"
    );
}

#[test]
fn bad_scenes_name_the_field() {
    let base = r#"{"format_version":1,"duration":1.0,"integrator":{"scheme":"rk4","dt":0.01},
      "particles":[{"position":[0,1,0],"mass":MASS}],"forces":[FORCE],
      "colliders":[{"type":"plane","origin":[0,0,0],"normal":NORMAL}]}"#;
    let scene = |mass: &str, force: &str, normal: &str| {
        base.replace("MASS", mass)
            .replace("FORCE", force)
            .replace("NORMAL", normal)
    };
    let grav = r#"{"type":"gravity","g":[0,-9.81,0]}"#;
    let err = |t: &str| Scene::from_json(t, "s.json").unwrap_err().to_string();
    assert!(err(&scene("-1", grav, "[0,1,0]")).contains("particles[0].mass"));
    assert!(err(&scene("1", grav, "[0,0,0]")).contains("colliders[0].normal"));
    let e = err(&scene(
        "1",
        r#"{"type":"gravity","g":[0,-9.81,0],"gee":1}"#,
        "[0,1,0]",
    ));
    assert!(e.contains("forces[0]") && e.contains("line"), "{e}");
    let e = err(&scene("\"heavy\"", grav, "[0,1,0]"));
    assert!(
        e.contains("particles[0].mass") && e.contains("line 2"),
        "{e}"
    );
    assert!(err(&scene("1", grav, "[0,1,0]").replace("rk4", "rk5")).contains("integrator.scheme"));
    assert!(err(&scene("1", grav, "[0,1,0]").replace("0.01", "0")).contains("integrator.dt"));
    let e =
        err(&scene("1", r#"{"type":"drag","k":0.1}"#, "[0,1,0]").replace("rk4", "velocity-verlet"));
    assert!(
        e.contains("forces[0]") && e.contains("velocity-verlet"),
        "{e}"
    );
    let truncated = &scene("1", grav, "[0,1,0]")[..60];
    assert!(err(truncated).contains("s.json"));
}

/// A world with gravity and one collider, with particles set down touching it at rest.
fn resting_world(shape: Shape, starts: &[Vec3], dt: f64) -> World {
    let mut w = World::new(
        Scheme::by_name("velocity-verlet").unwrap(),
        WorldOptions {
            dt,
            ..WorldOptions::default()
        },
        starts.len(),
        vec![Force::Gravity {
            g: Vec3::new(0.0, -G, 0.0),
        }],
        vec![Collider {
            shape,
            material: Material {
                restitution: 0.5,
                friction: 0.0,
            },
        }],
    )
    .unwrap();
    for &p in starts {
        w.spawn(&ParticleInit {
            position: p,
            ..Default::default()
        });
    }
    w
}

#[test]
fn particles_set_down_at_rest_stay_at_rest() {
    let cases = [
        (
            Shape::Plane {
                origin: Vec3::zeros(),
                normal: Vec3::y(),
            },
            Vec3::new(0.3, 0.0, -0.2),
        ),
        (
            Shape::Sphere {
                center: Vec3::zeros(),
                radius: 1.0,
            },
            Vec3::new(0.0, 1.0, 0.0),
        ),
        (
            Shape::Box {
                min: Vec3::new(-1.0, -1.0, -1.0),
                max: Vec3::new(1.0, 0.5, 1.0),
            },
            Vec3::new(0.2, 0.5, 0.0),
        ),
        (
            Shape::SphereInside {
                center: Vec3::zeros(),
                radius: 2.0,
            },
            Vec3::new(0.0, -2.0, 0.0),
        ),
        (
            Shape::Capsule {
                c1: Vec3::new(-1.0, 0.0, 0.0),
                c2: Vec3::new(1.0, 0.0, 0.0),
                radius: 0.5,
            },
            Vec3::new(0.4, 0.5, 0.0),
        ),
    ];
    for dt in [1e-3, 1.0 / 60.0, 0.1] {
        for (shape, start) in cases {
            let mut w = resting_world(shape, &[start], dt);
            run_until(&mut w, 2.0, |w| {
                let s = w.pool.alive_slots().next().unwrap();
                let (p, v) = (w.pool.position(s), w.pool.velocity(s));
                assert!(
                    (p - start).norm() < 1e-9,
                    "{shape:?} dt={dt}: moved to {p} at t = {}",
                    w.t
                );
                assert!(v.norm() < 1e-9, "{shape:?} dt={dt}: v = {v}");
            });
            // Setting down is one zero-speed contact, and nothing after it.
            assert!(
                w.collisions.len() <= 1,
                "{shape:?} dt={dt}: {:?}",
                w.collisions
            );
            assert!(w.collisions.iter().all(|c| c.normal_speed.abs() < 1e-9));
            // The contact force balances gravity.
            let slot = w.pool.alive_slots().next().unwrap();
            let f = w.net_force(slot).unwrap().unwrap();
            assert!(f.norm() < 1e-12, "{shape:?}: net force {f}");
        }
    }
}

#[test]
fn resting_in_a_bowl_stays_inside_and_settles() {
    // A ball rolling in a spherical container: resting contact on a concave surface must not leak out.
    let bowl = Shape::SphereInside {
        center: Vec3::zeros(),
        radius: 1.0,
    };
    let mut w = World::new(
        Scheme::by_name("rk4").unwrap(),
        WorldOptions::default(),
        1,
        vec![Force::Gravity {
            g: Vec3::new(0.0, -G, 0.0),
        }],
        vec![Collider {
            shape: bowl,
            material: Material {
                restitution: 0.3,
                friction: 0.0,
            },
        }],
    )
    .unwrap();
    w.spawn(&ParticleInit {
        position: Vec3::new(0.5, 0.0, 0.0),
        velocity: Vec3::new(0.0, 0.0, 0.5),
        radius: 0.05,
        ..Default::default()
    });
    run_until(&mut w, 20.0, |w| {
        let s = w.pool.alive_slots().next().unwrap();
        let d = bowl.contact(&w.pool.position(s)).distance - 0.05;
        assert!(d > -1e-9, "outside the bowl by {d} at t = {}", w.t);
    });
    let mut seen = std::collections::HashSet::new();
    for c in &w.collisions {
        assert!(seen.insert(c.t.to_bits()), "two events at t = {}", c.t);
    }
}

#[test]
fn user_force_hook_acts_per_particle() {
    use stepwise_particles::{ParticleId, UserForce};
    /// A thrust of (id + 1) N along x: each particle gets its own force.
    struct Thrust;
    impl UserForce for Thrust {
        fn force(&self, id: ParticleId, _t: f64, _p: &Vec3, _v: &Vec3, _m: f64) -> Vec3 {
            Vec3::new(id as f64 + 1.0, 0.0, 0.0)
        }
        fn velocity_dependent(&self) -> bool {
            false
        }
    }
    let mut w = World::new(
        Scheme::by_name("velocity-verlet").unwrap(),
        WorldOptions::default(),
        2,
        vec![],
        vec![],
    )
    .unwrap();
    w.spawn(&ParticleInit {
        mass: 2.0,
        ..Default::default()
    });
    w.spawn(&ParticleInit {
        mass: 2.0,
        ..Default::default()
    });
    w.set_user_force(Box::new(Thrust)).unwrap();
    run_until(&mut w, 1.5, |_| {});
    // x = (F/m) t²/2, integrated exactly by velocity Verlet.
    for s in w.pool.alive_slots() {
        let a = (w.pool.id[s] as f64 + 1.0) / 2.0;
        assert!((w.pool.position(s).x - 0.5 * a * 1.5 * 1.5).abs() < 1e-12);
        assert!((w.pool.velocity(s).x - a * 1.5).abs() < 1e-12);
    }
    // A damping hook reads v: refused by the Verlet family, accepted by RK4 and matched to its closed form.
    struct Damper;
    impl UserForce for Damper {
        fn force(&self, _id: ParticleId, _t: f64, _p: &Vec3, v: &Vec3, _m: f64) -> Vec3 {
            -0.5 * v
        }
    }
    let err = w.set_user_force(Box::new(Damper)).unwrap_err().to_string();
    assert!(
        err.contains("user_force") && err.contains("velocity-verlet"),
        "{err}"
    );
    let mut w = World::new(
        Scheme::by_name("rk4").unwrap(),
        WorldOptions::default(),
        1,
        vec![],
        vec![],
    )
    .unwrap();
    w.spawn(&ParticleInit {
        velocity: Vec3::new(2.0, 0.0, 0.0),
        ..Default::default()
    });
    w.set_user_force(Box::new(Damper)).unwrap();
    run_until(&mut w, 2.0, |_| {});
    let s = w.pool.alive_slots().next().unwrap();
    let expect = 2.0 / 0.5 * (1.0 - (-0.5f64 * 2.0).exp());
    assert!(
        (w.pool.position(s).x - expect).abs() / expect < 1e-8,
        "{} vs {expect}",
        w.pool.position(s).x
    );
}

#[test]
fn collider_magnet_pulls_along_the_contact_normal() {
    use stepwise_particles::{Falloff, MagnetSource};
    // No gravity; a plane y = 0 with a linear-falloff magnet of strength s and range R. Below R the gap d obeys
    // m d'' = −s (1 − d/R), so with ω² = s/(mR) and d(0) = d₀ at rest, d = R + (d₀ − R) cosh ωt and the
    // particle lands when cosh ωt = R/(R − d₀).
    let (s, r, m, d0) = (3.0, 2.0, 1.5, 1.0);
    let plane = Shape::Plane {
        origin: Vec3::zeros(),
        normal: Vec3::y(),
    };
    let mut w = World::new(
        Scheme::by_name("rk4").unwrap(),
        WorldOptions {
            dt: 1.0 / 240.0,
            ..WorldOptions::default()
        },
        1,
        vec![Force::Magnet {
            source: MagnetSource::Collider(0),
            strength: s,
            falloff: Falloff::Linear { range: r },
            softening: 0.0,
        }],
        vec![Collider {
            shape: plane,
            material: Material {
                restitution: 0.5,
                friction: 0.0,
            },
        }],
    )
    .unwrap();
    w.spawn(&ParticleInit {
        position: Vec3::new(0.7, d0, -0.3),
        mass: m,
        ..Default::default()
    });
    run_until(&mut w, 2.0, |_| {});
    let omega = (s / (m * r)).sqrt();
    let expect = (r / (r - d0)).acosh() / omega;
    let c = w
        .collisions
        .first()
        .expect("the magnet pulls the particle onto the plane");
    assert!(
        (c.t - expect).abs() / expect < 1e-8,
        "landed at {} expected {expect}",
        c.t
    );
    // The pull is along −n only: x and z never change.
    let sl = w.pool.alive_slots().next().unwrap();
    assert_eq!((w.pool.position(sl).x, w.pool.position(sl).z), (0.7, -0.3));
}

#[test]
fn last_step_lands_exactly_on_duration() {
    let text = r#"{"format_version":1,"duration":1.0,"integrator":{"scheme":"rk4","dt":0.3},
      "particles":[{"position":[0,5,0]}],"forces":[{"type":"gravity","g":[0,-9.81,0]}]}"#;
    let scene = Scene::from_json(text, "s.json").unwrap();
    let mut times = Vec::new();
    let run = scene.run(|w| times.push(w.t)).unwrap();
    assert_eq!(run.steps, 4);
    assert_eq!(run.t, 1.0);
    assert_eq!(times.last(), Some(&1.0));
    // Gravity alone is integrated exactly by RK4, even over the shortened 0.1 s step.
    assert!((run.particles[0].position.y - (5.0 - 0.5 * G)).abs() < 1e-12);
    assert!((run.particles[0].age - 1.0).abs() < 1e-15);
}

#[test]
fn only_what_the_scene_declares_is_computed() {
    let base = |colliders: &str| {
        format!(
            r#"{{"format_version":1,"duration":1.0,"integrator":{{"scheme":"rk4","dt":0.01}},
            "particles":[{{"position":[0,5,0]}},{{"position":[1,5,0]}}],"colliders":[{colliders}]}}"#
        )
    };
    let build = |c: &str| {
        let mut w = Scene::from_json(&base(c), "s.json")
            .unwrap()
            .build()
            .unwrap();
        for _ in 0..100 {
            w.step(0.01).unwrap();
        }
        w.stats
    };
    let none = build("");
    assert_eq!(none.pair_tests, 0, "no collider, no collision search");
    // RK4: 4 evaluations per step, nothing else.
    assert_eq!(none.rhs_evals, 400);
    let one = build(r#"{"type":"plane","origin":[0,0,0],"normal":[0,1,0]}"#);
    assert_eq!(one.pair_tests, 2 * 100, "one search per particle per step");
    assert_eq!(one.rhs_evals, 400);
}

#[test]
fn every_kind_of_scheme_runs_a_scene() {
    // The system is one ODE, so every registered scheme applies (Verlet family: no velocity-dependent
    // force here). The parabola is exact for schemes of order ≥ 2; Euler and symplectic Euler are off by O(dt).
    let t0 = (2.0f64 / G).sqrt();
    for name in stepwise_ode::schemes::NAMES {
        let text = format!(
            r#"{{"format_version":1,"duration":1.0,"integrator":{{"scheme":"{name}","dt":0.001}},
            "particles":[{{"position":[0,1,0]}}],"forces":[{{"type":"gravity","g":[0,-9.81,0]}}],
            "colliders":[{{"type":"plane","origin":[0,0,0],"normal":[0,1,0],"restitution":0.5}}]}}"#
        );
        let run = Scene::from_json(&text, "s.json")
            .unwrap()
            .run(|_| {})
            .unwrap();
        let c = run
            .collisions
            .first()
            .unwrap_or_else(|| panic!("{name}: no impact"));
        assert!((c.t - t0).abs() < 2e-3, "{name}: impact at {} vs {t0}", c.t);
    }
}

#[test]
fn a_magnet_on_a_missing_collider_is_an_error_not_a_panic() {
    use stepwise_particles::{Falloff, MagnetSource};
    let magnet = Force::Magnet {
        source: MagnetSource::Collider(2),
        strength: 1.0,
        falloff: Falloff::Inverse,
        softening: 0.1,
    };
    let err = World::new(
        Scheme::by_name("rk4").unwrap(),
        WorldOptions::default(),
        1,
        vec![magnet],
        vec![plane_y0(0.5)],
    )
    .err()
    .expect("index 2 of one collider");
    assert!(err.to_string().contains("forces[0].collider"), "{err}");
}

#[test]
fn friction_stops_a_resting_slide_after_v0_squared_over_2_mu_g() {
    // A particle set down on the floor sliding at v₀ decelerates at μg: it stops after v₀²/(2μg) and stays.
    let (v0, mu) = (2.0, 0.5);
    for dt in [1e-3, 1.0 / 60.0] {
        let mut w = World::new(
            Scheme::by_name("velocity-verlet").unwrap(),
            WorldOptions {
                dt,
                ..WorldOptions::default()
            },
            1,
            vec![Force::Gravity {
                g: Vec3::new(0.0, -G, 0.0),
            }],
            vec![Collider {
                shape: Shape::Plane {
                    origin: Vec3::zeros(),
                    normal: Vec3::y(),
                },
                material: Material {
                    restitution: 0.5,
                    friction: mu,
                },
            }],
        )
        .unwrap();
        w.spawn(&ParticleInit {
            velocity: Vec3::new(v0, 0.0, 0.0),
            ..Default::default()
        });
        run_until(&mut w, 2.0, |_| {});
        let s = w.pool.alive_slots().next().unwrap();
        let expect = v0 * v0 / (2.0 * mu * G);
        let x = w.pool.position(s).x;
        // Half a kick before and after each step is exact for the constant deceleration; only the step in
        // which the sliding stops is off, by at most the distance μg·dt² it would cover.
        assert!(
            (x - expect).abs() < mu * G * dt * dt,
            "dt={dt}: slid {x} m, expected {expect}"
        );
        assert_eq!(w.pool.velocity(s), Vec3::zeros(), "dt={dt}: stopped");
        assert_eq!(w.pool.position(s).y, 0.0);
    }
}

#[test]
fn time_passes_in_an_empty_world_and_dead_particles_leave() {
    let mut w = World::new(
        Scheme::by_name("rk4").unwrap(),
        WorldOptions::default(),
        2,
        vec![],
        vec![],
    )
    .unwrap();
    w.step(0.25).unwrap();
    assert_eq!(w.t, 0.25);
    let short = w
        .spawn(&ParticleInit {
            lifetime: 0.3,
            ..Default::default()
        })
        .unwrap();
    let long = w
        .spawn(&ParticleInit {
            velocity: Vec3::x(),
            ..Default::default()
        })
        .unwrap();
    for _ in 0..4 {
        w.step(0.1).unwrap();
    }
    let alive: Vec<u64> = w.pool.alive_slots().map(|s| w.pool.id[s]).collect();
    assert_eq!(alive, [long], "particle {short} outlived its 0.3 s");
    // The survivor kept integrating through the re-packing that the death caused.
    let s = w.pool.alive_slots().next().unwrap();
    assert!((w.pool.position(s).x - 0.4).abs() < 1e-12);
    // Its slot is reused by the next birth, with a fresh id.
    let again = w.spawn(&ParticleInit::default()).unwrap();
    assert_eq!(again, 2);
    assert_eq!(w.pool.id[0], 2);
}
