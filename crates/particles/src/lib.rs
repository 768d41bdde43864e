//! # stepwise-particles
//!
//! Particle dynamics on `stepwise-ode`: the second half of the lecture. A particle's equation of
//! unconstrained motion is d(p, v)/dt = (v, F/m); a whole system is one second-order ODE, so every scheme of
//! the ODE crate applies, and collisions with obstacles are located in time inside each step.
//!
//! - [`Pool`]: structure-of-arrays storage with lifetimes and slot reuse, shared by both stepping paths; ids
//!   are never reused.
//! - [`physics`]: forces, colliders, impulses and contact (impact location, resolution, resting, friction,
//!   written once for both paths); [`world`]: the frame step over its two kernels, flat and fused.
//! - [`Force`]: gravity, linear drag with wind, user drag, vortex drag, distance magnets.
//! - [`Shape`]: plane, sphere (or spherical container), capsule, box, each with the seed's contact information
//!   (signed distance, negative when penetrating; normal out of the obstacle).
//! - [`impulse`]: Newton's impact law with restitution and Coulomb friction.
//! - [`World`]: the simulation. Each frame step integrates the whole system with the chosen scheme, then
//!   searches every (particle, collider) pair along the step's path for the first contact, splits the step
//!   there and applies the impulse; slow impacts become resting contacts. [`UserForce`] is the per-particle
//!   force hook of the Rust API. [`World::set_emitters`] adds [`emit`] sources (born at the start of each
//!   frame step from absolute time, one seeded generator); [`World::set_particle_collisions`] switches on
//!   particle–particle impulses found through a uniform grid and resolved at step end.
//! - [`fused::FusedWorld`] ([`FusedWorld::new`](fused::FusedWorld::new), or [`World::to_fused`]): the same
//!   world stepped by one pass per step over
//!   structure-of-arrays storage, chunked and split across threads, for worlds whose forces are all local; on
//!   one thread it reproduces [`World::step`] bit for bit.
//! - [`Scene`]: JSON scenes (schema and errors in `docs/scenes.md`), validated with errors that name the file,
//!   line, column and JSON path; [`scene`] holds the schema, the one validating build and the frame loop.
//! - [`springs`]: ropes and cloth (spring systems, Baraff–Witkin's implicit step), which scenes hold under
//!   `springs` and run with [`Scene::run_springs`].
//!
//! ```
//! use stepwise_particles::Scene;
//! let scene = Scene::from_json(r#"{"format_version":1,"seed":7,"duration":1.0,
//!   "integrator":{"scheme":"velocity-verlet","dt":0.0166667},
//!   "particles":[{"position":[0,1,0],"velocity":[0,0,0],"mass":1.0}],
//!   "forces":[{"type":"gravity","g":[0,-9.81,0]}],
//!   "colliders":[{"type":"plane","origin":[0,0,0],"normal":[0,1,0],"restitution":0.5}]}"#, "doc")?;
//! let run = scene.run(|_| {})?;
//! // Dropped from 1 m, the ball lands at t = √(2/9.81) s.
//! assert!((run.collisions[0].t - (2.0f64 / 9.81).sqrt()).abs() < 1e-12);
//! # Ok::<(), stepwise_particles::Error>(())
//! ```
#![deny(missing_docs)]

pub mod emit;
pub mod error;
pub mod frames;
pub mod physics;
pub mod pool;
pub mod scene;
pub mod springs;
pub mod visual;
pub mod world;

// The earlier paths of the modules that moved under `physics/` and `world/`.
pub use physics::{collider, force, impulse};
pub use world::fused;

pub use collider::{Contact, Shape};
pub use error::Error;
pub use force::{Falloff, Force, MagnetSource};
pub use impulse::Material;
pub use pool::{ParticleId, ParticleInit, Pool};
pub use scene::{Scene, SceneResult};
pub use springs::{baraff_witkin, cloth, spring};
pub use world::{Collider, CollisionRecord, UserForce, WhenFull, World, WorldOptions, WorldStats};

/// Spring bodies in JSON scenes: the old home of the `springs` schema (now in [`scene`]) and of the
/// bodies (now in [`springs`]). Prefer those paths.
pub mod cloth_scene {
    pub use crate::scene::{
        CommonSpec, CornerSpec, EdgeSpec, KindSpec, MIXED_CHOLESKY_REL_TOL, PinMotionSpec, RopePin,
        SolverSpec, SpringBodySpec,
    };
    pub use crate::springs::{SpringBodies, SpringBody};

    /// Checks a scene's `springs` rules and builds its bodies. Prefer [`crate::Scene::from_json`], which
    /// checks every rule of the scene.
    pub fn validate(scene: &crate::Scene) -> Result<(), crate::Error> {
        scene.validate_springs().map(|_| ())
    }
}

/// The 3-vector of positions, velocities and forces.
pub type Vec3 = nalgebra::Vector3<f64>;

/// Momentum L = m v (the seed's "L = mv").
pub fn momentum(mass: f64, v: Vec3) -> Vec3 {
    mass * v
}
