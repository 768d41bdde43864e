//! What a scene's validation produces: its [`Plan`] (the validated parts every world is built from), kept
//! in the loaded [`Scene`] as [`Prebuilt`] until its first run builds from it.

use super::super::schema::Scene;
use crate::Error;
use crate::emit::{Emitter, SplitMix64};
use crate::force::Force;
use crate::fused::{FusedOptions, FusedWorld};
use crate::impulse::Material;
use crate::pool::ParticleInit;
use crate::springs::SpringBodies;
use crate::visual::VisualMaterial;
use crate::world::{Collider, WhenFull, World, WorldOptions};
use stepwise_ode::Scheme;

/// What loading validated, kept for the scene's first run so that a scene is validated once and built once.
#[derive(Default)]
pub(crate) struct Prebuilt(std::sync::Mutex<Option<Box<Built>>>);

/// A scene as loaded and its plan.
pub(in crate::scene) struct Built {
    /// The scene the plan was made from: a scene changed since is planned again.
    pub(in crate::scene) source: Box<Scene>,
    pub(in crate::scene) plan: Plan,
}

impl Prebuilt {
    pub(in crate::scene) fn lock(&self) -> std::sync::MutexGuard<'_, Option<Box<Built>>> {
        // A panic elsewhere while holding the lock leaves nothing half-written: the value is replaced whole.
        self.0.lock().unwrap_or_else(|e| e.into_inner())
    }
}

impl Clone for Prebuilt {
    /// A copy of a scene plans again at its first run (spring bodies cannot be copied).
    fn clone(&self) -> Self {
        Prebuilt::default()
    }
}

impl PartialEq for Prebuilt {
    /// Scenes are equal when their files say the same.
    fn eq(&self, _: &Self) -> bool {
        true
    }
}

impl std::fmt::Debug for Prebuilt {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("Prebuilt")
    }
}

/// A validated scene: the parts every world is built from, on either path, and the built spring bodies.
pub(in crate::scene) struct Plan {
    pub(in crate::scene) scheme: Scheme,
    pub(in crate::scene) options: WorldOptions,
    pub(in crate::scene) colliders: Vec<Collider>,
    pub(in crate::scene) systems: Vec<SystemPlan>,
    pub(in crate::scene) springs: SpringBodies,
}

/// One system's validated parts.
pub(in crate::scene) struct SystemPlan {
    /// JSON path prefix of its fields: `""` or `"systems[i]."`.
    pub(in crate::scene) prefix: String,
    pub(in crate::scene) name: String,
    pub(in crate::scene) seed: u64,
    pub(in crate::scene) particles: Vec<ParticleInit>,
    /// The scene's forces, then its own.
    pub(in crate::scene) forces: Vec<Force>,
    pub(in crate::scene) emitters: Vec<Emitter>,
    pub(in crate::scene) capacity: usize,
    pub(in crate::scene) when_full: WhenFull,
    /// The material between its particles if they collide.
    pub(in crate::scene) pair: Option<Material>,
    pub(in crate::scene) look: VisualMaterial,
}

impl Plan {
    /// Why the fused path cannot take system `s`, if it cannot.
    pub(in crate::scene) fn fused_refusal(&self, s: &SystemPlan) -> Result<(), String> {
        if s.pair.is_some() {
            return Err(format!(
                "{}particle_collisions is on, which couples its particles (only the flat path integrates \
                 particle-particle impacts)",
                s.prefix
            ));
        }
        FusedWorld::check(&self.scheme, &self.options, &s.forces, &self.colliders).map_err(|e| {
            match e {
                // The caller says what to use instead.
                Error::InvalidInput { field, what } => {
                    format!("{field}: {}", what.trim_end_matches("; use the flat path"))
                }
                other => other.to_string(),
            }
        })
    }

    /// System `s`'s flat world at t = 0 with its particles and emitters (allocates).
    pub(in crate::scene) fn flat(&self, s: &SystemPlan) -> Result<World, Error> {
        let mut world = World::new(
            self.scheme.clone(),
            self.options,
            s.capacity,
            s.forces.clone(),
            self.colliders.clone(),
        )?;
        for p in &s.particles {
            world.spawn(p);
        }
        world.set_emitters(s.emitters.clone(), s.seed, s.when_full);
        world.set_particle_collisions(s.pair);
        Ok(world)
    }

    /// System `s`'s fused world at t = 0 with its particles and emitters, built directly (allocates); the
    /// same slots, ids and random stream as its flat world.
    pub(in crate::scene) fn fused(&self, s: &SystemPlan) -> Result<FusedWorld, Error> {
        let mut world = FusedWorld::new(
            self.scheme.clone(),
            self.options,
            s.capacity,
            s.forces.clone(),
            self.colliders.clone(),
            fused_options(s.capacity),
        )?;
        for p in &s.particles {
            world.spawn(p);
        }
        world.set_emitters(s.emitters.clone(), SplitMix64::new(s.seed), s.when_full);
        Ok(world)
    }
}

/// The error of a fused `integrator.path` that cannot run system `s`, saying `why`.
pub(in crate::scene) fn fused_error(named: bool, s: &SystemPlan, why: &str) -> Error {
    let who = if named {
        format!("system '{}' ({})", s.name, s.prefix.trim_end_matches('.'))
    } else {
        "this scene".to_string()
    };
    Error::invalid(
        "integrator.path",
        format!(
            "\"fused\" cannot run {who}: {why}; use \"auto\" (fused where it can, flat elsewhere) or \"flat\""
        ),
    )
}

/// Threads of a fused world with `capacity` slots: one below the size where a pass forks (a pool of idle
/// threads would cost without helping), else the machine's.
fn fused_options(capacity: usize) -> FusedOptions {
    let o = FusedOptions::default();
    if capacity < o.parallel_threshold {
        FusedOptions::serial()
    } else {
        o
    }
}
