//! The simulation: particles, forces and colliders integrated as one ODE through `stepwise-ode`, with
//! collisions located in time inside each step.
//!
//! Each frame step integrates the whole system with the scene's scheme. Every (particle, collider) pair is
//! then searched for a first contact along the particle's path during the step — the cubic Hermite curve
//! through the step's end positions and velocities (exact for the parabola of a constant force) — by
//! conservative advancement: the signed distance is 1-Lipschitz, so the path cannot reach the surface
//! before it has travelled that distance, and a rigorous bound on the path's speed turns distance into a safe
//! advance in time. Nothing tunnels, at any speed. The earliest contact splits the step: the system is
//! re-integrated to the contact time, the impulse is applied with the pre-impact velocity, and the rest of
//! the step is integrated (and searched) again.

use crate::collider::Shape;
use crate::emit::{Draw, Emitter, SplitMix64};
use crate::force::Force;
use crate::impulse::{Material, obstacle_response, pair_response};
use crate::pool::{ParticleId, ParticleInit, Pool};
use crate::{Error, Vec3};
use stepwise_ode::problem::second_order_rhs;
use stepwise_ode::solver::Stepper;
use stepwise_ode::{Problem, Scheme, SecondOrder};

/// An obstacle with its contact material.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Collider {
    /// Geometry.
    pub shape: Shape,
    /// Restitution and friction.
    pub material: Material,
}

/// One located impact.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CollisionRecord {
    /// Contact time \[s\].
    pub t: f64,
    /// The particle's unique id.
    pub particle: ParticleId,
    /// Index of the collider in the scene's list.
    pub collider: usize,
    /// Pre-impact approach speed along the normal \[m/s\], positive.
    pub normal_speed: f64,
    /// Post-impact normal speed away from the obstacle \[m/s\] (e · normal_speed, or 0 once resting).
    pub rebound_speed: f64,
}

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

/// Most colliders one particle rests on at once: three walls make a corner.
pub const MAX_RESTING: usize = 3;

/// The colliders a particle rests on (a wedge or a corner needs more than one).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub(crate) struct Resting {
    k: [usize; MAX_RESTING],
    pub(crate) len: usize,
}

impl Resting {
    pub(crate) fn iter(self) -> impl Iterator<Item = usize> {
        self.k.into_iter().take(self.len)
    }
    pub(crate) fn contains(&self, k: usize) -> bool {
        self.iter().any(|j| j == k)
    }
    pub(crate) fn insert(&mut self, k: usize) {
        if self.contains(k) {
            return;
        }
        if self.len == MAX_RESTING {
            // A fourth simultaneous contact: forget the oldest (it fires again as an impact if still pressed).
            self.k.copy_within(1.., 0);
            self.len -= 1;
        }
        self.k[self.len] = k;
        self.len += 1;
    }
    pub(crate) fn remove(&mut self, k: usize) {
        if let Some(i) = self.iter().position(|j| j == k) {
            self.k.copy_within(i + 1..self.len, i);
            self.len -= 1;
        }
    }
}

/// The system seen as one second-order ODE: positions `[p₀, p₁, …]` then velocities, 3 per particle. The
/// first `live` particles are the living ones; any after them are inert padding (at rest at the origin, zero
/// acceleration) that keeps the state's dimension fixed while the living count changes (see `World::pack`).
pub struct SystemProblem {
    forces: Vec<Force>,
    shapes: Vec<Shape>,
    mass: Vec<f64>,
    ids: Vec<ParticleId>,
    resting: Vec<Resting>,
    /// Living particles, packed first; the rest of `mass` is padding.
    live: usize,
    user: Option<Box<dyn UserForce>>,
    velocity_dependent: bool,
}

impl SystemProblem {
    fn particles(&self) -> usize {
        self.mass.len()
    }

    /// The acceleration of packed particle `i` without contact constraints. Only the declared forces are
    /// visited: an absent force costs nothing.
    fn free_acceleration(&self, i: usize, t: f64, p: &Vec3, v: &Vec3) -> Vec3 {
        let m = self.mass[i];
        let mut f = Vec3::zeros();
        for force in &self.forces {
            f += force.force(p, v, m, &self.shapes);
        }
        if let Some(u) = &self.user {
            f += u.force(self.ids[i], t, p, v, m);
        }
        f / m
    }

    /// The acceleration with the resting-contact clamp: on each collider a particle rests on, the inward
    /// normal part is removed (the contact force), the outward part kept (it will lift off).
    fn acceleration_of(&self, i: usize, t: f64, p: &Vec3, v: &Vec3) -> Vec3 {
        let a = self.free_acceleration(i, t, p, v);
        clamp_inward(a, p, self.resting[i], &self.shapes)
    }
}

/// Removes the components of `x` that point into the colliders of `rest` at `p`. One pass is exact for one
/// contact and for orthogonal walls; a pass per contact brings oblique wedges close (the end-of-step
/// projection corrects the rest).
pub(crate) fn clamp_inward(mut x: Vec3, p: &Vec3, rest: Resting, shapes: &[Shape]) -> Vec3 {
    for _ in 0..rest.len {
        for k in rest.iter() {
            let n = shapes[k].contact(p).normal;
            let xn = x.dot(&n);
            if xn < 0.0 {
                x -= xn * n;
            }
        }
    }
    x
}

fn v3(s: &[f64], i: usize) -> Vec3 {
    Vec3::new(s[3 * i], s[3 * i + 1], s[3 * i + 2])
}

fn set3(s: &mut [f64], i: usize, x: &Vec3) {
    s[3 * i] = x.x;
    s[3 * i + 1] = x.y;
    s[3 * i + 2] = x.z;
}

impl SecondOrder for SystemProblem {
    fn positions(&self) -> usize {
        3 * self.particles()
    }
    fn acceleration(&self, t: f64, p: &[f64], v: &[f64], acc: &mut [f64]) {
        for i in 0..self.live {
            let a = self.acceleration_of(i, t, &v3(p, i), &v3(v, i));
            set3(acc, i, &a);
        }
        // Padding feels nothing (and the user force never sees it): it stays at rest where it is.
        acc[3 * self.live..].fill(0.0);
    }
    fn velocity_dependent(&self) -> bool {
        self.velocity_dependent
    }
}

impl Problem for SystemProblem {
    fn dim(&self) -> usize {
        6 * self.particles()
    }
    fn rhs(&self, t: f64, y: &[f64], dydt: &mut [f64]) {
        second_order_rhs(self, t, y, dydt);
    }
    fn second_order(&self) -> Option<&dyn SecondOrder> {
        Some(self)
    }
}

/// A particle world.
pub struct World {
    /// Current time \[s\].
    pub t: f64,
    /// The particles.
    pub pool: Pool,
    /// Every impact so far, in time order.
    pub collisions: Vec<CollisionRecord>,
    /// Work counters.
    pub stats: WorldStats,
    colliders: Vec<Collider>,
    options: WorldOptions,
    scheme: Scheme,
    problem: SystemProblem,
    stepper: Option<Box<dyn Stepper<SystemProblem>>>,
    /// Pool slot of each packed particle.
    slots: Vec<usize>,
    /// Particles in the ODE state: the living ones, then inert padding (see `pack`).
    packed: usize,
    /// Whether the scheme's step acts component by component, so that padding leaves the living particles'
    /// bits unchanged.
    pad: bool,
    y_prev: Vec<f64>,
    /// Since when, within the current step, each packed particle has rested (the step's start for those
    /// resting when it began): the friction kick after the step covers only that time.
    rest_since: Vec<f64>,
    y_work: Vec<f64>,
    /// The collider each pool slot rests on, if any (kept by slot so that re-packing preserves it).
    resting_by_slot: Vec<Resting>,
    /// The packed state no longer matches the stepper's (births, deaths, impulses).
    dirty: bool,
    emitters: Vec<Emitter>,
    rng: SplitMix64,
    when_full: WhenFull,
    /// Restitution and friction between particles; `None`: particles pass through each other.
    particle_material: Option<Material>,
    /// Broad-phase workspace: (cell key, pool slot), sorted by key.
    cells: Vec<(u64, usize)>,
}

impl World {
    /// A world with room for `capacity` particles. Fails if the scheme cannot integrate the forces (a
    /// velocity-dependent force with a Verlet-family scheme) or an option is out of range.
    pub fn new(
        scheme: Scheme,
        options: WorldOptions,
        capacity: usize,
        forces: Vec<Force>,
        colliders: Vec<Collider>,
    ) -> Result<Self, Error> {
        check_world_inputs(&options, &forces, &colliders)?;
        let velocity_dependent = forces.iter().any(Force::velocity_dependent);
        if velocity_dependent && scheme.family() == stepwise_ode::schemes::Family::Verlet {
            let i = forces
                .iter()
                .position(Force::velocity_dependent)
                .unwrap_or(0);
            return Err(Error::invalid(
                format!("forces[{i}]"),
                format!(
                    "depends on velocity, which scheme {} cannot integrate; use a Runge-Kutta scheme such as rk4",
                    scheme.name()
                ),
            ));
        }
        let shapes = colliders.iter().map(|c| c.shape).collect();
        // Explicit Runge-Kutta, Verlet and splitting steps are elementwise in the state (no norms): inert
        // padding changes no bit of the living particles. Implicit, Rosenbrock and embedded schemes take
        // norms over the whole state, so they keep the exact dimension.
        let pad = scheme.is_elementwise();
        Ok(Self {
            t: 0.0,
            pool: Pool::with_capacity(capacity),
            collisions: Vec::new(),
            stats: WorldStats::default(),
            colliders,
            options,
            scheme,
            problem: SystemProblem {
                forces,
                shapes,
                mass: Vec::new(),
                ids: Vec::new(),
                resting: Vec::new(),
                live: 0,
                user: None,
                velocity_dependent,
            },
            stepper: None,
            slots: Vec::new(),
            packed: 0,
            pad,
            y_prev: Vec::new(),
            rest_since: Vec::new(),
            y_work: Vec::new(),
            resting_by_slot: vec![Resting::default(); capacity],
            dirty: true,
            emitters: Vec::new(),
            rng: SplitMix64::new(0),
            when_full: WhenFull::default(),
            particle_material: None,
            cells: Vec::with_capacity(capacity),
        })
    }

    /// Installs emitters (replacing any previous ones) drawing from one SplitMix64 seeded with `seed`, and
    /// the policy when the pool is full. Their schedules count from absolute time, starting at 0.
    pub fn set_emitters(&mut self, emitters: Vec<Emitter>, seed: u64, when_full: WhenFull) {
        self.emitters = emitters;
        self.rng = SplitMix64::new(seed);
        self.when_full = when_full;
    }

    /// Switches particle–particle collisions on (with this material between particles) or off (`None`).
    pub fn set_particle_collisions(&mut self, material: Option<Material>) {
        self.particle_material = material;
    }

    /// The material between particles if particle–particle collisions are on.
    pub fn particle_material(&self) -> Option<Material> {
        self.particle_material
    }

    /// Births every emitter particle due by the current time `t` (idempotent at a fixed time; `step` calls it
    /// at the start of each frame step). Emitters draw in their order from the one generator; a particle
    /// whose every tried position is inside an obstacle (radius included) is dropped and counted.
    pub fn emit(&mut self) -> Result<(), Error> {
        let mut emitters = std::mem::take(&mut self.emitters);
        let mut rng = std::mem::replace(&mut self.rng, SplitMix64::new(0));
        let when_full = self.when_full;
        let result = emit_into(self, &mut emitters, &mut rng, when_full);
        self.emitters = emitters;
        self.rng = rng;
        result
    }

    /// Adds a particle; `None` when the pool is full.
    pub fn spawn(&mut self, init: &ParticleInit) -> Option<ParticleId> {
        self.dirty = true;
        let (slot, id) = self.pool.spawn(init)?;
        self.resting_by_slot[slot] = Resting::default();
        Some(id)
    }

    /// Installs the per-particle user force hook (replacing any previous one). Fails, leaving the world
    /// unchanged, if the hook depends on velocity and the scheme is of the Verlet family.
    pub fn set_user_force(&mut self, force: Box<dyn UserForce>) -> Result<(), Error> {
        if force.velocity_dependent()
            && self.scheme.family() == stepwise_ode::schemes::Family::Verlet
        {
            return Err(Error::invalid(
                "user_force",
                format!(
                    "depends on velocity, which scheme {} cannot integrate; use a Runge-Kutta scheme such as rk4 \
                     or declare UserForce::velocity_dependent false",
                    self.scheme.name()
                ),
            ));
        }
        self.problem.velocity_dependent =
            self.problem.forces.iter().any(Force::velocity_dependent) || force.velocity_dependent();
        self.problem.user = Some(force);
        // The stepper caches nothing of the forces, but restart it so a multistep-like scheme (Störmer)
        // does not mix two force laws in one difference.
        self.dirty = true;
        Ok(())
    }

    /// The net force \[N\] on the particle in pool slot `slot` (forces, user hook and resting-contact clamp),
    /// as the integrator sees it at the current state; `None` for a free slot.
    pub fn net_force(&mut self, slot: usize) -> Result<Option<Vec3>, Error> {
        if slot >= self.pool.capacity() || !self.pool.alive[slot] {
            return Ok(None);
        }
        if self.dirty {
            self.pack()?;
        }
        let Some(i) = self.slots.iter().position(|&s| s == slot) else {
            return Ok(None);
        };
        let (p, v) = (self.pool.position[slot], self.pool.velocity[slot]);
        Ok(Some(
            self.pool.mass[slot] * self.problem.acceleration_of(i, self.t, &p, &v),
        ))
    }

    /// The colliders.
    pub fn colliders(&self) -> &[Collider] {
        &self.colliders
    }

    /// This world, before its first step, on the fused per-particle path ([`crate::fused`]): the same
    /// particles in the same slots, forces, colliders, emitters and generator state. Fails, saying why, where
    /// the flat path must stay: a user force, particle collisions, a scheme that is not a per-particle map,
    /// or a world that has already stepped.
    pub fn to_fused(
        &self,
        fused: crate::fused::FusedOptions,
    ) -> Result<crate::fused::FusedWorld, Error> {
        let why = if self.problem.user.is_some() {
            Some("user_force")
        } else if self.particle_material.is_some() {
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
        let mut f = crate::fused::FusedWorld::new(
            self.scheme.clone(),
            self.options,
            self.pool.capacity(),
            self.problem.forces.clone(),
            self.colliders.clone(),
            fused,
        )?;
        // Before the first step no particle has died, so spawning in slot order reproduces slots and ids.
        for s in self.pool.alive_slots() {
            f.spawn(&ParticleInit {
                position: self.pool.position[s],
                velocity: self.pool.velocity[s],
                mass: self.pool.mass[s],
                radius: self.pool.radius[s],
                lifetime: self.pool.lifetime[s],
            });
        }
        f.set_emitters(self.emitters.clone(), self.rng.clone(), self.when_full);
        Ok(f)
    }

    /// The frame step.
    pub fn dt(&self) -> f64 {
        self.options.dt
    }

    /// How many particles the ODE state holds for `n` living ones. A stepper reallocates all its buffers
    /// when the dimension changes, and births and deaths change the living count nearly every frame, so for
    /// the elementwise schemes the state is padded with inert particles to a power of two (at least
    /// [`MIN_PACKED`], at most the pool's capacity) that only changes when `n` outgrows it or falls to a
    /// quarter of it: each reallocation, O(size), follows at least size/4 births or deaths (amortised, like
    /// a vector's doubling), and the padding costs at most 3 elementwise updates per living particle.
    fn packed_len(&self, n: usize) -> usize {
        if !self.pad {
            return n;
        }
        if n <= self.packed && 4 * n > self.packed {
            return self.packed;
        }
        n.next_power_of_two()
            .max(MIN_PACKED)
            .min(self.pool.capacity())
            .max(n)
    }

    /// Packs the living particles into the flat state (padded, see `packed_len`) and restarts the stepper
    /// there. Allocates only when the packed size grows past every earlier one.
    fn pack(&mut self) -> Result<(), Error> {
        self.slots.clear();
        self.slots.extend(self.pool.alive_slots());
        let n = self.slots.len();
        let packed = self.packed_len(n);
        self.packed = packed;
        self.problem.live = n;
        self.problem.mass.clear();
        self.problem
            .mass
            .extend(self.slots.iter().map(|&s| self.pool.mass[s]));
        self.problem.mass.resize(packed, 1.0);
        self.problem.ids.clear();
        self.problem
            .ids
            .extend(self.slots.iter().map(|&s| self.pool.id[s]));
        self.problem.ids.resize(packed, ParticleId::MAX);
        self.problem.resting.clear();
        self.problem
            .resting
            .extend(self.slots.iter().map(|&s| self.resting_by_slot[s]));
        self.problem.resting.resize(packed, Resting::default());
        // Padding starts (and stays) at rest at the origin.
        self.y_work.clear();
        self.y_work.resize(6 * packed, 0.0);
        self.y_prev.resize(6 * packed, 0.0);
        self.rest_since.resize(n, 0.0);
        let (p, v) = self.y_work.split_at_mut(3 * packed);
        for (i, &s) in self.slots.iter().enumerate() {
            set3(p, i, &self.pool.position[s]);
            set3(v, i, &self.pool.velocity[s]);
        }
        self.restart_from_work()?;
        self.dirty = false;
        Ok(())
    }

    fn restart_from_work(&mut self) -> Result<(), Error> {
        match self.stepper.as_mut() {
            Some(s) => s.reset(&self.problem, self.t, &self.y_work)?,
            None => self.stepper = Some(self.scheme.solver(&self.problem, self.t, &self.y_work)?),
        }
        Ok(())
    }

    /// Copies the stepper's state back into the pool.
    fn unpack(&mut self) {
        let Some(st) = self.stepper.as_ref() else {
            return;
        };
        let y = st.y();
        let (p, v) = y.split_at(3 * self.packed);
        for (i, &s) in self.slots.iter().enumerate() {
            self.pool.position[s] = v3(p, i);
            self.pool.velocity[s] = v3(v, i);
        }
    }

    /// Advances by one frame step of `h` (≤ dt; the caller shortens the last one), resolving every impact
    /// inside it in time order, then ages the particles.
    pub fn step(&mut self, h: f64) -> Result<(), Error> {
        if !(h.is_finite() && h > 0.0) {
            return Err(Error::invalid(
                "step",
                format!("the step must be positive and finite, got {h}"),
            ));
        }
        if !self.emitters.is_empty() {
            self.emit()?;
        }
        if self.dirty {
            self.pack()?;
        }
        let t_start = self.t;
        if self.resting_friction(|_| 0.5 * h) {
            self.pack()?;
        }
        self.rest_since.iter_mut().for_each(|t| *t = t_start);
        let t_end = self.t + h;
        let n = self.slots.len();
        let mut impacts = 0;
        while self.t < t_end && n > 0 {
            let hh = t_end - self.t;
            let st = self.stepper.as_mut().expect("packed");
            self.y_prev.copy_from_slice(st.y());
            let before = st.stats().rhs_evals;
            st.step(&self.problem, hh)?;
            self.stats.rhs_evals += st.stats().rhs_evals - before;
            self.stats.substeps += 1;
            let (hit, tests) = self.earliest_contact(hh);
            self.stats.pair_tests += tests;
            let Some((s, i, k)) = hit else {
                self.t = t_end;
                break;
            };
            impacts += 1;
            if impacts > self.options.max_impacts_per_step {
                return Err(Error::TooManyImpacts {
                    t: self.t,
                    count: impacts - 1,
                });
            }
            // Re-integrate the whole system to the contact time, then apply the impulse there.
            let hc = s * hh;
            self.y_work.copy_from_slice(&self.y_prev);
            self.restart_from_work()?;
            if hc > 0.0 {
                let st = self.stepper.as_mut().expect("packed");
                let before = st.stats().rhs_evals;
                st.step(&self.problem, hc)?;
                self.stats.rhs_evals += st.stats().rhs_evals - before;
                self.stats.substeps += 1;
                self.y_work.copy_from_slice(st.y());
            }
            self.t += hc;
            self.resolve_impact(i, k, t_end);
            self.restart_from_work()?;
        }
        // Time passes in an empty world too.
        self.t = t_end;
        self.unpack();
        self.update_resting();
        let since = std::mem::take(&mut self.rest_since);
        if self.resting_friction(|i| 0.5 * (t_end - since[i])) {
            self.dirty = true;
        }
        self.rest_since = since;
        self.collide_particles();
        self.stats.steps += 1;
        if self.pool.age_by(h) > 0 {
            self.dirty = true;
        }
        Ok(())
    }

    /// Particle–particle contacts at the end of the step (when switched on): a uniform grid of cells as wide
    /// as the largest diameter finds the candidate pairs (each particle meets only its own and the 26
    /// neighbouring cells); every overlapping pair is pushed apart along the line of centres (by inverse
    /// mass, so the centre of mass stays put) and, if approaching, gets the momentum-conserving impulse of
    /// [`pair_response`]. Pairs are resolved in a fixed order (by cell, then slot), so runs are reproducible.
    fn collide_particles(&mut self) {
        let Some(mat) = self.particle_material else {
            return;
        };
        let pool = &mut self.pool;
        let diameter = pool
            .alive_slots()
            .map(|s| 2.0 * pool.radius[s])
            .fold(0.0, f64::max);
        if !(diameter > 0.0 && diameter.is_finite()) {
            return;
        }
        let cell_of =
            |p: &Vec3| [p.x, p.y, p.z].map(|x| (x / diameter).floor().clamp(-1e15, 1e15) as i64);
        // 21 bits per axis: distinct for the 27 neighbours of any cell; far cells that alias only add
        // candidates that fail the overlap test.
        let key = |c: [i64; 3]| {
            c.iter()
                .fold(0u64, |k, &x| (k << 21) | (x as u64 & ((1 << 21) - 1)))
        };
        self.cells.clear();
        for s in 0..pool.capacity() {
            if pool.alive[s] && pool.radius[s] > 0.0 {
                self.cells.push((key(cell_of(&pool.position[s])), s));
            }
        }
        self.cells.sort_unstable();
        let mut hits = 0;
        for ia in 0..self.cells.len() {
            let a = self.cells[ia].1;
            let ca = cell_of(&pool.position[a]);
            for off in 0..27 {
                let c = [
                    ca[0] + off % 3 - 1,
                    ca[1] + off / 3 % 3 - 1,
                    ca[2] + off / 9 - 1,
                ];
                let k = key(c);
                let lo = self.cells.partition_point(|e| e.0 < k);
                for &(kb, b) in &self.cells[lo..] {
                    if kb != k {
                        break;
                    }
                    // Each unordered pair once.
                    if b <= a {
                        continue;
                    }
                    let d = pool.position[a] - pool.position[b];
                    let dist = d.norm();
                    let reach = pool.radius[a] + pool.radius[b];
                    if dist >= reach || dist == 0.0 {
                        continue;
                    }
                    let n = d / dist;
                    let (wa, wb) = (1.0 / pool.mass[a], 1.0 / pool.mass[b]);
                    let push = (reach - dist) / (wa + wb);
                    pool.position[a] += wa * push * n;
                    pool.position[b] -= wb * push * n;
                    let (dva, dvb) =
                        pair_response(&pool.velocity[a], &pool.velocity[b], &n, &mat, wa, wb);
                    if dva != Vec3::zeros() {
                        pool.velocity[a] += dva;
                        pool.velocity[b] += dvb;
                        hits += 1;
                    }
                    self.dirty = true;
                }
            }
        }
        self.stats.pair_collisions += hits;
    }

    /// Applies the impulse of particle `i` (packed index) on collider `k` to `y_work`.
    fn resolve_impact(&mut self, i: usize, k: usize, t_end: f64) {
        let slot = self.slots[i];
        let radius = self.pool.radius[slot];
        let (p, v) = self.y_work.split_at_mut(3 * self.packed);
        let mut pi = v3(p, i);
        let vi = v3(v, i);
        let c = self.colliders[k].shape.contact(&pi);
        let depth = c.distance - radius;
        if depth < 0.0 {
            // The re-integrated position may sit a rounding error inside: put it on the surface.
            pi -= depth * c.normal;
            set3(p, i, &pi);
        }
        let un = c.normal.dot(&vi);
        let dv = obstacle_response(
            &vi,
            &c.normal,
            &self.colliders[k].material,
            1.0 / self.pool.mass[slot],
        );
        let mut after = vi + dv;
        let mut out = c.normal.dot(&after);
        if out < self.options.rest_speed {
            after -= out * c.normal;
            out = 0.0;
            if self.problem.resting[i].len == 0 {
                // Resting from now on: the friction after the step covers only the rest of it.
                self.rest_since[i] = self.t;
            }
            self.problem.resting[i].insert(k);
            self.resting_by_slot[slot] = self.problem.resting[i];
            // The first half of this contact's friction kick for the rest of the step (see `resting_friction`).
            let an = self
                .problem
                .free_acceleration(i, self.t, &pi, &after)
                .dot(&c.normal);
            after -= friction_kick(
                &after,
                &c.normal,
                an,
                self.colliders[k].material.friction,
                0.5 * (t_end - self.t),
            );
        }
        // Whatever the impulse did, it must not drive the particle into a wall it already rests on.
        let after = clamp_inward(after, &pi, self.problem.resting[i], &self.problem.shapes);
        set3(v, i, &after);
        self.collisions.push(CollisionRecord {
            t: self.t,
            particle: self.pool.id[slot],
            collider: k,
            normal_speed: -un,
            rebound_speed: out,
        });
        self.stats.collisions += 1;
    }

    /// Keeps resting contacts on the surface and releases those whose net force pulls away or that have
    /// left it. On a curved surface the clamped path runs along the tangent, so a particle resting inside a
    /// concave obstacle (a spherical container) drifts into the wall: it is put back on the surface and its
    /// inward normal velocity removed, as the contact force would have done.
    fn update_resting(&mut self) {
        for i in 0..self.slots.len() {
            let rest = self.problem.resting[i];
            if rest.len == 0 {
                continue;
            }
            let s = self.slots[i];
            let r = self.pool.radius[s];
            // Alternating projections onto the walls of a wedge converge geometrically (by cos² of the angle
            // between their normals per pass); one pass is exact for a single wall.
            for _ in 0..if rest.len > 1 { 16 } else { 1 } {
                for k in rest.iter() {
                    let (mut p, mut v) = (self.pool.position[s], self.pool.velocity[s]);
                    let c = self.colliders[k].shape.contact(&p);
                    let gap = c.distance - r;
                    if gap < 0.0 {
                        p -= gap * c.normal;
                        let vn = c.normal.dot(&v);
                        if vn < 0.0 {
                            v -= vn * c.normal;
                        }
                        self.pool.position[s] = p;
                        self.pool.velocity[s] = v;
                        self.dirty = true;
                    }
                }
            }
            for k in rest.iter() {
                let (p, v) = (self.pool.position[s], self.pool.velocity[s]);
                let c = self.colliders[k].shape.contact(&p);
                let gap = c.distance - r;
                let a = self.problem.free_acceleration(i, self.t, &p, &v);
                let tol = 1e-9 * (1.0 + p.norm());
                if a.dot(&c.normal) > 0.0 || gap > tol || c.normal.dot(&v) > self.options.rest_speed
                {
                    self.problem.resting[i].remove(k);
                    self.resting_by_slot[s] = self.problem.resting[i];
                    self.dirty = true;
                }
            }
        }
    }

    /// Coulomb friction while resting, as a velocity kick over `dur(i)` (packed particle i) applied to the
    /// pool: the contact force m·|aₙ| allows a tangential deceleration of at most μ|aₙ|. `step` applies half a
    /// step's worth before the flow and half after (a particle that lands inside the step gets its first half
    /// at the impact, for the rest of the step) (Strang splitting: exact for a constant deceleration until the step where the
    /// sliding stops, for every scheme alike); the kick stops the sliding but never reverses it. Returns
    /// whether any velocity changed.
    fn resting_friction(&mut self, dur: impl Fn(usize) -> f64) -> bool {
        let mut changed = false;
        for i in 0..self.slots.len() {
            let rest = self.problem.resting[i];
            let s = self.slots[i];
            for k in rest.iter() {
                let mu = self.colliders[k].material.friction;
                if mu == 0.0 {
                    continue;
                }
                let (p, v) = (self.pool.position[s], self.pool.velocity[s]);
                let n = self.colliders[k].shape.contact(&p).normal;
                let an = self.problem.free_acceleration(i, self.t, &p, &v).dot(&n);
                let dv = friction_kick(&v, &n, an, mu, dur(i));
                if dv != Vec3::zeros() {
                    self.pool.velocity[s] = v - dv;
                    changed = true;
                }
            }
        }
        changed
    }

    /// The earliest contact during the last step of length `hh` from `y_prev` to the stepper's state, as
    /// (fraction of the step, packed particle, collider).
    fn earliest_contact(&self, hh: f64) -> (Option<(f64, usize, usize)>, u64) {
        let mut tests = 0;
        let Some(st) = self.stepper.as_ref() else {
            return (None, 0);
        };
        let y1 = st.y();
        let n = self.slots.len();
        let (p0s, v0s) = self.y_prev.split_at(3 * self.packed);
        let (p1s, v1s) = y1.split_at(3 * self.packed);
        let mut best: Option<(f64, usize, usize)> = None;
        for i in 0..n {
            let path = HermitePath::new(v3(p0s, i), hh * v3(v0s, i), v3(p1s, i), hh * v3(v1s, i));
            let radius = self.pool.radius[self.slots[i]];
            for (k, col) in self.colliders.iter().enumerate() {
                if self.problem.resting[i].contains(k) {
                    continue;
                }
                let limit = best.map_or(1.0, |b| b.0);
                tests += 1;
                if let Some(s) = path.first_contact(&col.shape, radius, limit) {
                    if best.is_none_or(|b| s < b.0) {
                        best = Some((s, i, k));
                    }
                }
            }
        }
        (best, tests)
    }

    /// A hash of the exact bits of every living particle's id, position and velocity (for determinism tests).
    pub fn state_hash(&self) -> u64 {
        let mut h: u64 = 0xcbf2_9ce4_8422_2325;
        let mut eat = |x: u64| {
            for b in x.to_le_bytes() {
                h ^= u64::from(b);
                h = h.wrapping_mul(0x0100_0000_01b3);
            }
        };
        for s in self.pool.alive_slots() {
            eat(self.pool.id[s]);
            for x in self.pool.position[s]
                .iter()
                .chain(self.pool.velocity[s].iter())
            {
                eat(x.to_bits());
            }
        }
        h
    }
}

/// The tangential velocity that Coulomb friction μ removes over `dur` from a particle at velocity `v` pressed
/// against a surface with normal `n` by the normal acceleration `an` (< 0 when pressing): at most μ|aₙ|·dur,
/// and never more than the sliding speed, so friction stops but never reverses.
pub(crate) fn friction_kick(v: &Vec3, n: &Vec3, an: f64, mu: f64, dur: f64) -> Vec3 {
    let vt = v - n.dot(v) * n;
    let vt_len = vt.norm();
    if mu == 0.0 || an >= 0.0 || vt_len == 0.0 || dur <= 0.0 {
        return Vec3::zeros();
    }
    (mu * -an * dur).min(vt_len) * vt / vt_len
}

/// The cubic Hermite path P(s), s ∈ [0, 1], through p₀, p₁ with end derivatives m₀ = h v₀, m₁ = h v₁.
#[derive(Debug, Clone, Copy)]
pub struct HermitePath {
    p0: Vec3,
    m0: Vec3,
    p1: Vec3,
    m1: Vec3,
    /// Coefficients of P'(s) = a + b s + c s².
    da: Vec3,
    db: Vec3,
    dc: Vec3,
}

impl HermitePath {
    /// The path of one step.
    pub fn new(p0: Vec3, m0: Vec3, p1: Vec3, m1: Vec3) -> Self {
        let d = p1 - p0;
        Self {
            p0,
            m0,
            p1,
            m1,
            da: m0,
            db: 6.0 * d - 4.0 * m0 - 2.0 * m1,
            dc: -6.0 * d + 3.0 * m0 + 3.0 * m1,
        }
    }

    /// P(s).
    pub fn at(&self, s: f64) -> Vec3 {
        let s2 = s * s;
        let s3 = s2 * s;
        (2.0 * s3 - 3.0 * s2 + 1.0) * self.p0
            + (s3 - 2.0 * s2 + s) * self.m0
            + (-2.0 * s3 + 3.0 * s2) * self.p1
            + (s3 - s2) * self.m1
    }

    /// P′(s) (per unit s; divide by h for a velocity).
    pub fn derivative(&self, s: f64) -> Vec3 {
        self.da + s * self.db + s * s * self.dc
    }

    /// First s ∈ [0, limit] at which the path, inflated by `radius`, touches `shape` while approaching it;
    /// `None` if it does not before `limit`. Starting in contact and separating is not a contact.
    pub fn first_contact(&self, shape: &Shape, radius: f64, limit: f64) -> Option<f64> {
        if let Shape::Plane { origin, normal } = *shape {
            return self.first_plane_contact(&origin, &normal, radius, limit);
        }
        // |P′(s)| ≤ |a| + |b| + |c| on [0, 1]: a rigorous speed bound for conservative advancement.
        let speed = self.da.norm() + self.db.norm() + self.dc.norm();
        if speed == 0.0 {
            return None;
        }
        let scale = 1.0 + self.p0.norm().max(self.p1.norm()) + radius;
        let tol = 1e-13 * scale;
        let gap = |s: f64| {
            let c = shape.contact(&self.at(s));
            (c.distance - radius, c.normal)
        };
        let mut s = 0.0;
        let (mut g, mut n) = gap(s);
        for _ in 0..MAX_ADVANCES {
            if g <= tol {
                let dg = n.dot(&self.derivative(s));
                if dg < 0.0 {
                    return Some(self.refine(shape, radius, s, limit));
                }
                // Set down touching at rest with the force pressing in: a contact now, not after a fall.
                if s == 0.0 && dg == 0.0 && n.dot(&self.db) < 0.0 {
                    return Some(0.0);
                }
            }
            // Near the surface and moving along it, a safe advance would be tiny: take at least
            // MIN_ADVANCE of the step and bisect back if that crossed the surface.
            let next = s + (g.max(0.0) / speed).max(MIN_ADVANCE);
            if next > limit {
                let (gl, _) = gap(limit);
                return if gl < 0.0 {
                    Some(self.bisect(&gap, s, limit))
                } else {
                    None
                };
            }
            let (gn, nn) = gap(next);
            if gn < 0.0 && g > 0.0 {
                return Some(self.bisect(&gap, s, next));
            }
            (s, g, n) = (next, gn, nn);
        }
        None
    }

    /// The crossing of the gap from ≥ 0 at `lo` to < 0 at `hi`, by bisection to rounding.
    fn bisect(&self, gap: &impl Fn(f64) -> (f64, Vec3), mut lo: f64, mut hi: f64) -> f64 {
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if mid <= lo || mid >= hi {
                break;
            }
            if gap(mid).0 < 0.0 { hi = mid } else { lo = mid }
        }
        lo
    }

    /// For a plane, the gap along the path is the cubic g(s) = mᵀ(P(s) − o) − r: split [0, limit] at the
    /// roots of g′ into monotone pieces and find the first downward crossing exactly.
    fn first_plane_contact(
        &self,
        origin: &Vec3,
        normal: &Vec3,
        radius: f64,
        limit: f64,
    ) -> Option<f64> {
        let g = |s: f64| normal.dot(&(self.at(s) - origin)) - radius;
        // g′(s) = α + β s + γ s².
        let (alpha, beta, gamma) = (
            normal.dot(&self.da),
            normal.dot(&self.db),
            normal.dot(&self.dc),
        );
        let mut cuts = [0.0, limit, limit, limit];
        let mut k = 1;
        let mut push = |r: f64| {
            if r > 0.0 && r < limit {
                cuts[k] = r;
                k += 1;
            }
        };
        if gamma != 0.0 {
            let disc = beta * beta - 4.0 * gamma * alpha;
            if disc >= 0.0 {
                let q = -0.5 * (beta + beta.signum() * disc.sqrt());
                if q != 0.0 {
                    push(q / gamma);
                    push(alpha / q);
                }
            }
        } else if beta != 0.0 {
            push(-alpha / beta);
        }
        let pieces = &mut cuts[..=k];
        pieces.sort_by(f64::total_cmp);
        let scale = 1.0 + self.p0.norm().max(self.p1.norm()) + radius;
        let tol = 1e-13 * scale;
        for w in pieces.windows(2) {
            let (a, b) = (w[0], w[1]);
            let (ga, gb) = (g(a), g(b));
            // Each piece is monotone. Within `tol` of the surface (or inside it) at the start of a piece and
            // moving in is a contact there: a particle set down on the floor at rest, or one whose tiny hop
            // ends before leaving the tolerance band. Starting in contact and leaving is not.
            if gb < ga && ga <= tol {
                return Some(a);
            }
            if ga > 0.0 && gb <= 0.0 {
                let gap = |s: f64| (g(s), *normal);
                let s = self.bisect(&gap, a, b);
                return Some(if gb == 0.0 && g(s) > 0.0 { b } else { s });
            }
        }
        None
    }

    /// Newton steps on the signed distance from a point within `tol` of the surface (quadratic convergence
    /// for the smooth shapes), kept inside [0, limit].
    fn refine(&self, shape: &Shape, radius: f64, mut s: f64, limit: f64) -> f64 {
        for _ in 0..4 {
            let c = shape.contact(&self.at(s));
            let dg = c.normal.dot(&self.derivative(s));
            if dg >= 0.0 {
                break;
            }
            let next = (s - (c.distance - radius) / dg).clamp(0.0, limit);
            if next == s {
                break;
            }
            s = next;
        }
        s
    }
}

/// Smallest padded size of the flat path's ODE state (see `World::pack`): below it the padding is cheaper
/// than reallocating the stepper as a few particles come and go.
pub(crate) const MIN_PACKED: usize = 64;

/// Bound on conservative-advancement iterations per pair and step (with [`MIN_ADVANCE`] it is never reached
/// before the end of the step; it guards against a NaN stalling the loop).
pub const MAX_ADVANCES: usize = 1_000_000;

/// Smallest advance of conservative advancement, as a fraction of the step. A path within
/// `MIN_ADVANCE · |path|` of a curved surface and moving along it is checked at this spacing (with bisection
/// back to the exact crossing); only a feature thinner than that, grazed tangentially, could be missed.
/// Planes are solved exactly instead.
pub const MIN_ADVANCE: f64 = 1e-5;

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

impl Spawn for World {
    fn now(&self) -> f64 {
        self.t
    }
    fn inside_obstacle(&self, p: &Vec3, r: f64) -> bool {
        self.problem
            .shapes
            .iter()
            .any(|s| s.contact(p).distance - r < 0.0)
    }
    fn fill(&self) -> (usize, usize) {
        (self.pool.len(), self.pool.capacity())
    }
    fn oldest(&self) -> Option<usize> {
        self.pool.alive_slots().min_by_key(|&s| self.pool.id[s])
    }
    fn kill_slot(&mut self, slot: usize) {
        self.pool.kill(slot);
    }
    fn spawn_init(&mut self, init: &ParticleInit) -> Option<ParticleId> {
        self.spawn(init)
    }
    fn counters(&mut self) -> &mut WorldStats {
        &mut self.stats
    }
}

/// What observers read of a simulation, on either path: [`World`] (flat) and
/// [`FusedWorld`](crate::fused::FusedWorld) (fused) both implement it, so frames, trajectories and run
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

impl ParticleView for World {
    fn time(&self) -> f64 {
        self.t
    }
    fn slot_count(&self) -> usize {
        self.pool.capacity()
    }
    fn living(&self) -> usize {
        self.pool.len()
    }
    fn is_alive(&self, slot: usize) -> bool {
        self.pool.alive.get(slot).copied().unwrap_or(false)
    }
    fn id(&self, slot: usize) -> ParticleId {
        self.pool.id[slot]
    }
    fn position(&self, slot: usize) -> Vec3 {
        self.pool.position[slot]
    }
    fn velocity(&self, slot: usize) -> Vec3 {
        self.pool.velocity[slot]
    }
    fn age(&self, slot: usize) -> f64 {
        self.pool.age[slot]
    }
    fn radius(&self, slot: usize) -> f64 {
        self.pool.radius[slot]
    }
    fn collisions(&self) -> &[CollisionRecord] {
        &self.collisions
    }
    fn stats(&self) -> &WorldStats {
        &self.stats
    }
    fn colliders(&self) -> &[Collider] {
        World::colliders(self)
    }
    fn state_hash(&self) -> u64 {
        World::state_hash(self)
    }
    fn alive_slots(&self) -> impl Iterator<Item = usize> + '_ {
        self.pool.alive_slots()
    }
}

impl ParticleView for crate::fused::FusedWorld {
    fn time(&self) -> f64 {
        self.t
    }
    fn slot_count(&self) -> usize {
        self.capacity()
    }
    fn living(&self) -> usize {
        self.len()
    }
    fn is_alive(&self, slot: usize) -> bool {
        crate::fused::FusedWorld::is_alive(self, slot)
    }
    fn id(&self, slot: usize) -> ParticleId {
        crate::fused::FusedWorld::id(self, slot)
    }
    fn position(&self, slot: usize) -> Vec3 {
        crate::fused::FusedWorld::position(self, slot)
    }
    fn velocity(&self, slot: usize) -> Vec3 {
        crate::fused::FusedWorld::velocity(self, slot)
    }
    fn age(&self, slot: usize) -> f64 {
        crate::fused::FusedWorld::age(self, slot)
    }
    fn radius(&self, slot: usize) -> f64 {
        crate::fused::FusedWorld::radius(self, slot)
    }
    fn collisions(&self) -> &[CollisionRecord] {
        &self.collisions
    }
    fn stats(&self) -> &WorldStats {
        &self.stats
    }
    fn colliders(&self) -> &[Collider] {
        crate::fused::FusedWorld::colliders(self)
    }
    fn state_hash(&self) -> u64 {
        crate::fused::FusedWorld::state_hash(self)
    }
    fn alive_slots(&self) -> impl Iterator<Item = usize> + '_ {
        crate::fused::FusedWorld::alive_slots(self)
    }
}
