//! A particle world: the frame step, written once over a crate-private step kernel trait, and its two kernels — [`flat`]
//! (the whole system as one ODE through `stepwise-ode`'s steppers, for everything coupled) and [`fused`]
//! (one chunked structure-of-arrays pass per step, for worlds whose forces are all local).
//!
//! Each frame step births the emitters' due particles, integrates the whole system with the scene's
//! scheme, and searches every (particle, collider) pair for a first contact along the particle's path
//! during the step — the cubic Hermite curve through the step's end positions and velocities (exact for the
//! parabola of a constant force) — by conservative advancement: the signed distance is 1-Lipschitz, so the
//! path cannot reach the surface before it has travelled that distance, and a rigorous bound on the path's
//! speed turns distance into a safe advance in time. Nothing tunnels, at any speed. The earliest contact
//! splits the step: the system is re-integrated to the contact time, the impulse is applied with the
//! pre-impact velocity ([`crate::physics::contact`]), and the rest of the step is integrated (and searched)
//! again. The kernels only integrate, search and store; the one frame step owns the split.

pub mod flat;
pub mod fused;

use crate::emit::{Draw, Emitter, SplitMix64};
use crate::physics::force::Force;
use crate::pool::{ParticleId, ParticleInit};
use crate::{Error, Vec3};

pub use crate::physics::collider::Collider;
pub use crate::physics::contact::{
    CollisionRecord, HermitePath, MAX_ADVANCES, MAX_RESTING, MIN_ADVANCE,
};
pub use flat::{SystemProblem, World};
pub use fused::{FusedOptions, FusedWorld};

/// Work counters of a world.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct WorldStats {
    /// Frame steps completed.
    pub steps: u64,
    /// Integrator steps, including the re-integrations that split a step at a contact.
    pub substeps: u64,
    /// Impacts resolved.
    pub collisions: u64,
    /// Acceleration evaluations of the whole system.
    pub rhs_evals: u64,
    /// Swept-path searches of a (particle, collider) pair: zero in a scene without colliders.
    pub pair_tests: u64,
    /// Particles born from emitters.
    pub emitted: u64,
    /// Emitter particles dropped because every position tried was inside an obstacle.
    pub dropped_inside: u64,
    /// Emitter particles dropped because the pool was full (policy `DropNewest`).
    pub dropped_full: u64,
    /// Living particles killed to make room for a newborn (policy `ReplaceOldest`).
    pub replaced: u64,
    /// Particle–particle impacts resolved.
    pub pair_collisions: u64,
}

/// What an emitter does when the pool is full.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub enum WhenFull {
    /// The newborn is dropped (and counted in [`WorldStats::dropped_full`]).
    #[default]
    DropNewest,
    /// The oldest living particle (lowest id) is killed and its slot given to the newborn.
    ReplaceOldest,
}

/// Options of a world.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WorldOptions {
    /// Frame step \[s\].
    pub dt: f64,
    /// Below this outgoing normal speed \[m/s\] an impact turns into resting contact: the normal velocity is
    /// zeroed and the inward normal acceleration clamped until the net force pulls away. It stops the
    /// infinitely many ever-smaller bounces of an inelastic ball; the default is 1e-3 m/s (a bounce under
    /// 0.05 mm high on Earth).
    pub rest_speed: f64,
    /// Bound on impacts within one frame step (a guard against a scene that traps a particle).
    pub max_impacts_per_step: usize,
}

impl Default for WorldOptions {
    fn default() -> Self {
        Self {
            dt: 1.0 / 60.0,
            rest_speed: 1e-3,
            max_impacts_per_step: 10_000,
        }
    }
}

/// A per-particle force written in Rust, added to the scene's force fields for every living particle at
/// every acceleration evaluation (so every scheme sees it at its stage times).
///
/// ```
/// use stepwise_particles::{ParticleId, UserForce, Vec3};
/// /// A thrust that only particle 0 feels.
/// struct Thrust;
/// impl UserForce for Thrust {
///     fn force(&self, id: ParticleId, _t: f64, _p: &Vec3, _v: &Vec3, _mass: f64) -> Vec3 {
///         if id == 0 { Vec3::new(1.0, 0.0, 0.0) } else { Vec3::zeros() }
///     }
///     fn velocity_dependent(&self) -> bool {
///         false
///     }
/// }
/// ```
pub trait UserForce {
    /// The force \[N\] on particle `id` of mass `mass` at time `t`, position `p` and velocity `v`.
    /// Called from inside the integrator: it must not allocate if `World::step` is to stay allocation-free.
    fn force(&self, id: ParticleId, t: f64, p: &Vec3, v: &Vec3, mass: f64) -> Vec3;
    /// Whether the force reads `v` (the default, to be safe): the Verlet family refuses such forces.
    fn velocity_dependent(&self) -> bool {
        true
    }
}

/// The checks every world makes of its inputs, flat or fused: a positive finite dt, a non-negative rest
/// speed, and magnets that name an existing collider.
pub(crate) fn check_world_inputs(
    options: &WorldOptions,
    forces: &[Force],
    colliders: &[Collider],
) -> Result<(), Error> {
    if !(options.dt.is_finite() && options.dt > 0.0) {
        return Err(Error::invalid(
            "integrator.dt",
            format!("must be a positive number of seconds, got {}", options.dt),
        ));
    }
    if !(options.rest_speed.is_finite() && options.rest_speed >= 0.0) {
        return Err(Error::invalid(
            "rest_speed",
            format!("must be a non-negative speed, got {}", options.rest_speed),
        ));
    }
    for (i, f) in forces.iter().enumerate() {
        if let Force::Magnet {
            source: crate::force::MagnetSource::Collider(k),
            ..
        } = f
        {
            if *k >= colliders.len() {
                return Err(Error::invalid(
                    format!("forces[{i}].collider"),
                    format!(
                        "no collider with index {k} (the world has {})",
                        colliders.len()
                    ),
                ));
            }
        }
    }
    Ok(())
}

/// What the emission loop ([`emit_into`]) needs of a pool, flat or fused: one loop for both paths, so they
/// birth the same particles in the same slots.
pub(crate) trait Spawn {
    /// Current time \[s\].
    fn now(&self) -> f64;
    /// Whether a particle of radius `r` at `p` would start inside an obstacle.
    fn inside_obstacle(&self, p: &Vec3, r: f64) -> bool;
    /// Living particles and capacity.
    fn fill(&self) -> (usize, usize);
    /// The slot of the oldest living particle (the lowest id: ids grow with birth order).
    fn oldest(&self) -> Option<usize>;
    /// Frees `slot`.
    fn kill_slot(&mut self, slot: usize);
    /// Adds a particle; `None` when the pool is full.
    fn spawn_init(&mut self, init: &ParticleInit) -> Option<ParticleId>;
    /// The counters.
    fn counters(&mut self) -> &mut WorldStats;
}

/// Births every particle of `emitters` due by `s.now()`, drawing from `rng` in emitter order: a particle whose
/// every tried position is inside an obstacle (radius included) is dropped and counted, a full pool drops the
/// newborn or replaces the oldest by `when_full`.
pub(crate) fn emit_into<S: Spawn>(
    s: &mut S,
    emitters: &mut [Emitter],
    rng: &mut SplitMix64,
    when_full: WhenFull,
) -> Result<(), Error> {
    for e in emitters.iter_mut() {
        let due = e.schedule.advance_to(s.now())?;
        for _ in 0..due {
            let draw = e.draw(rng, |p, r| s.inside_obstacle(&p, r));
            let Draw::Born(b) = draw else {
                s.counters().dropped_inside += 1;
                continue;
            };
            let init = ParticleInit {
                position: b.position,
                velocity: b.velocity,
                mass: b.mass,
                radius: b.radius,
                lifetime: b.lifetime,
            };
            let (len, capacity) = s.fill();
            if len == capacity {
                match when_full {
                    WhenFull::DropNewest => {
                        s.counters().dropped_full += 1;
                        continue;
                    }
                    WhenFull::ReplaceOldest => {
                        let Some(oldest) = s.oldest() else {
                            // A pool of capacity 0 has nothing to replace.
                            s.counters().dropped_full += 1;
                            continue;
                        };
                        s.kill_slot(oldest);
                        s.counters().replaced += 1;
                    }
                }
            }
            if s.spawn_init(&init).is_some() {
                s.counters().emitted += 1;
            }
        }
    }
    Ok(())
}

/// One integrator under the frame step ([`frame_step`]): it integrates the whole system over a step and
/// finds the step's earliest contact, and stores the particles; the frame step splits the step there and
/// applies the impulse. [`World`] (flat) and [`FusedWorld`] (fused) implement it.
pub(crate) trait StepKernel: Spawn {
    /// The options.
    fn options(&self) -> &WorldOptions;
    /// Sets the current time.
    fn set_time(&mut self, t: f64);
    /// Births the emitters' due particles.
    fn emit_due(&mut self) -> Result<(), Error>;
    /// Prepares a frame step of `h` from the current time (the first half of the resting friction);
    /// whether there is anything to integrate.
    fn begin_step(&mut self, h: f64) -> Result<bool, Error>;
    /// Integrates the whole system over `h` from the current state, without keeping the result yet, and
    /// returns its earliest contact (fraction of `h`, particle index, collider).
    fn trial(&mut self, h: f64) -> Result<Option<(f64, usize, usize)>, Error>;
    /// Keeps the last trial's result as the state.
    fn accept(&mut self);
    /// Integrates the whole system over `h` (≥ 0) from the current state — the state the last trial
    /// started from — and keeps it.
    fn advance(&mut self, h: f64) -> Result<(), Error>;
    /// Applies the impulse of particle `i` (the kernel's index) on collider `k` at the current time, in a
    /// step ending at `t_end`, through [`crate::physics::contact::resolve_impact`].
    fn impact(&mut self, i: usize, k: usize, t_end: f64) -> CollisionRecord;
    /// Keeps the state after an impulse.
    fn after_impact(&mut self) -> Result<(), Error>;
    /// Appends an impact to the world's record.
    fn record(&mut self, record: CollisionRecord);
    /// Finishes a frame step of `h` ending at `t_end` (resting contacts, the second half of the friction,
    /// particle collisions, ageing).
    fn end_step(&mut self, h: f64, t_end: f64);
}

/// Advances `w` by one frame step of `h` (≤ dt; the caller shortens the last one), resolving every impact
/// inside it in time order, then ages the particles: `World::step` and `FusedWorld::step`, the same
/// semantics on both paths.
pub(crate) fn frame_step<K: StepKernel>(w: &mut K, h: f64) -> Result<(), Error> {
    if !(h.is_finite() && h > 0.0) {
        return Err(Error::invalid(
            "step",
            format!("the step must be positive and finite, got {h}"),
        ));
    }
    w.emit_due()?;
    let live = w.begin_step(h)?;
    let t_end = w.now() + h;
    let mut impacts = 0;
    while w.now() < t_end && live {
        let hh = t_end - w.now();
        let Some((s, i, k)) = w.trial(hh)? else {
            w.accept();
            break;
        };
        impacts += 1;
        if impacts > w.options().max_impacts_per_step {
            return Err(Error::TooManyImpacts {
                t: w.now(),
                count: impacts - 1,
            });
        }
        // The whole system to the contact time, then the impulse there.
        let hc = s * hh;
        w.advance(hc)?;
        w.set_time(w.now() + hc);
        let record = w.impact(i, k, t_end);
        w.record(record);
        w.counters().collisions += 1;
        w.after_impact()?;
    }
    // Time passes in an empty world too.
    w.set_time(t_end);
    w.end_step(h, t_end);
    w.counters().steps += 1;
    Ok(())
}

impl World {
    /// This world, before its first step, on the fused per-particle path ([`fused`]): the same
    /// particles in the same slots, forces, colliders, emitters and generator state. Fails, saying why, where
    /// the flat path must stay: a user force, particle collisions, a scheme that is not a per-particle map,
    /// or a world that has already stepped. [`FusedWorld::new`] builds a fused world directly.
    pub fn to_fused(&self, fused: FusedOptions) -> Result<FusedWorld, Error> {
        let why = if self.problem.has_user_force() {
            Some("user_force")
        } else if self.particle_material().is_some() {
            Some("particle_collisions")
        } else if self.stats.steps > 0 || self.t != 0.0 {
            Some("step")
        } else {
            None
        };
        if let Some(field) = why {
            return Err(Error::invalid(
                field,
                "the fused path takes worlds without user forces or particle collisions, before their first step",
            ));
        }
        let mut f = FusedWorld::new(
            self.scheme().clone(),
            *self.options(),
            self.pool.capacity(),
            self.problem.forces().to_vec(),
            self.colliders().to_vec(),
            fused,
        )?;
        // Before the first step no particle has died, so spawning in slot order reproduces slots and ids.
        for s in self.pool.alive_slots() {
            f.spawn(&ParticleInit {
                position: self.pool.position(s),
                velocity: self.pool.velocity(s),
                mass: self.pool.mass[s],
                radius: self.pool.radius[s],
                lifetime: self.pool.lifetime[s],
            });
        }
        let (emitters, rng, when_full) = self.emission();
        f.set_emitters(emitters.to_vec(), rng.clone(), when_full);
        Ok(f)
    }
}

/// What observers read of a simulation, on either path: [`World`] (flat) and
/// [`FusedWorld`] (fused) both implement it, so frames, trajectories and run
/// summaries are written the same way whichever path stepped the particles. Slots are pool slots: both paths
/// put the same particles in the same slots.
pub trait ParticleView {
    /// Current time \[s\].
    fn time(&self) -> f64;
    /// Number of slots.
    fn slot_count(&self) -> usize;
    /// Living particles.
    fn living(&self) -> usize;
    /// Whether slot `slot` holds a living particle.
    fn is_alive(&self, slot: usize) -> bool;
    /// Unique id of slot `slot`.
    fn id(&self, slot: usize) -> ParticleId;
    /// Position of slot `slot` \[m\].
    fn position(&self, slot: usize) -> Vec3;
    /// Velocity of slot `slot` \[m/s\].
    fn velocity(&self, slot: usize) -> Vec3;
    /// Age of slot `slot` \[s\].
    fn age(&self, slot: usize) -> f64;
    /// Radius of slot `slot` \[m\].
    fn radius(&self, slot: usize) -> f64;
    /// Every impact so far, in time order.
    fn collisions(&self) -> &[CollisionRecord];
    /// Work and emission counters.
    fn stats(&self) -> &WorldStats;
    /// The colliders.
    fn colliders(&self) -> &[Collider];
    /// The hash of the living particles' ids, positions and velocities ([`World::state_hash`]).
    fn state_hash(&self) -> u64;
    /// Slots of the living particles, in slot order.
    fn alive_slots(&self) -> impl Iterator<Item = usize> + '_
    where
        Self: Sized,
    {
        (0..self.slot_count()).filter(|&s| self.is_alive(s))
    }
}
