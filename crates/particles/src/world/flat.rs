//! The flat kernel: particles, forces and colliders integrated as one second-order ODE through
//! `stepwise-ode`'s steppers (any scheme of the ODE crate, user forces, particle–particle collisions), under
//! the frame step of [`crate::world`]. The living particles are packed into one state vector `[p; v]`,
//! padded with inert particles for the elementwise schemes (see `World::pack`).

use super::{
    Collider, CollisionRecord, ParticleView, Spawn, StepKernel, UserForce, WhenFull, WorldOptions,
    WorldStats, check_world_inputs, emit_into, frame_step,
};
use crate::emit::{Emitter, SplitMix64};
use crate::physics::collider::Shape;
use crate::physics::contact::{
    self, Bodies, HermitePath, Resting, clamp_inward, resting_friction, update_resting,
};
use crate::physics::force::Force;
use crate::physics::impulse::{Material, pair_response};
use crate::pool::{ParticleId, ParticleInit, Pool};
use crate::{Error, Vec3};
use stepwise_ode::problem::second_order_rhs;
use stepwise_ode::solver::Stepper;
use stepwise_ode::{Problem, Scheme, SecondOrder};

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
    /// Whether a user force is installed.
    pub(crate) fn has_user_force(&self) -> bool {
        self.user.is_some()
    }

    /// The scene's force fields.
    pub(crate) fn forces(&self) -> &[Force] {
        &self.forces
    }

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
    pub(super) problem: SystemProblem,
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
    /// Every check of [`World::new`], without allocating a world (a scene checks its systems with it at
    /// load and builds them at the run).
    pub(crate) fn check(
        scheme: &Scheme,
        options: &WorldOptions,
        forces: &[Force],
        colliders: &[Collider],
    ) -> Result<(), Error> {
        check_world_inputs(options, forces, colliders)?;
        if scheme.family() == stepwise_ode::schemes::Family::Verlet
            && let Some(i) = forces.iter().position(Force::velocity_dependent)
        {
            return Err(Error::invalid(
                format!("forces[{i}]"),
                format!(
                    "depends on velocity, which scheme {} cannot integrate; use a Runge-Kutta scheme such as rk4",
                    scheme.name()
                ),
            ));
        }
        Ok(())
    }

    /// A world with room for `capacity` particles. Fails if the scheme cannot integrate the forces (a
    /// velocity-dependent force with a Verlet-family scheme) or an option is out of range.
    pub fn new(
        scheme: Scheme,
        options: WorldOptions,
        capacity: usize,
        forces: Vec<Force>,
        colliders: Vec<Collider>,
    ) -> Result<Self, Error> {
        Self::check(&scheme, &options, &forces, &colliders)?;
        let velocity_dependent = forces.iter().any(Force::velocity_dependent);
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
        let (p, v) = (self.pool.position(slot), self.pool.velocity(slot));
        Ok(Some(
            self.pool.mass[slot] * self.problem.acceleration_of(i, self.t, &p, &v),
        ))
    }

    /// The colliders.
    pub fn colliders(&self) -> &[Collider] {
        &self.colliders
    }

    /// The scheme.
    pub(crate) fn scheme(&self) -> &Scheme {
        &self.scheme
    }

    /// The options.
    pub(crate) fn options(&self) -> &WorldOptions {
        &self.options
    }

    /// The emitters, their generator and the full-pool policy.
    pub(crate) fn emission(&self) -> (&[Emitter], &SplitMix64, WhenFull) {
        (&self.emitters, &self.rng, self.when_full)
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
            set3(p, i, &self.pool.position(s));
            set3(v, i, &self.pool.velocity(s));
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
            self.pool.set_position(s, &v3(p, i));
            self.pool.set_velocity(s, &v3(v, i));
        }
    }

    /// Advances by one frame step of `h` (≤ dt; the caller shortens the last one), resolving every impact
    /// inside it in time order, then ages the particles.
    pub fn step(&mut self, h: f64) -> Result<(), Error> {
        frame_step(self, h)
    }

    /// The particles as the contact rules see them: in the packed ODE state `y_work` during a step
    /// (`in_state`), else in the pool.
    fn bodies(&mut self, in_state: bool) -> FlatBodies<'_> {
        FlatBodies {
            colliders: &self.colliders,
            problem: &mut self.problem,
            slots: &self.slots,
            pool: &mut self.pool,
            resting_by_slot: &mut self.resting_by_slot,
            rest_since: &mut self.rest_since,
            state: in_state.then_some((&mut self.y_work[..], self.packed)),
            dirty: &mut self.dirty,
        }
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
                self.cells.push((key(cell_of(&pool.position(s))), s));
            }
        }
        self.cells.sort_unstable();
        let mut hits = 0;
        for ia in 0..self.cells.len() {
            let a = self.cells[ia].1;
            let ca = cell_of(&pool.position(a));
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
                    let d = pool.position(a) - pool.position(b);
                    let dist = d.norm();
                    let reach = pool.radius[a] + pool.radius[b];
                    if dist >= reach || dist == 0.0 {
                        continue;
                    }
                    let n = d / dist;
                    let (wa, wb) = (1.0 / pool.mass[a], 1.0 / pool.mass[b]);
                    let push = (reach - dist) / (wa + wb);
                    pool.set_position(a, &(pool.position(a) + wa * push * n));
                    pool.set_position(b, &(pool.position(b) - wb * push * n));
                    let (dva, dvb) =
                        pair_response(&pool.velocity(a), &pool.velocity(b), &n, &mat, wa, wb);
                    if dva != Vec3::zeros() {
                        pool.set_velocity(a, &(pool.velocity(a) + dva));
                        pool.set_velocity(b, &(pool.velocity(b) + dvb));
                        hits += 1;
                    }
                    self.dirty = true;
                }
            }
        }
        self.stats.pair_collisions += hits;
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
            for c in 0..6 {
                eat(self.pool.state[c][s].to_bits());
            }
        }
        h
    }
}

/// Smallest padded size of the flat path's ODE state (see `World::pack`): below it the padding is cheaper
/// than reallocating the stepper as a few particles come and go.
pub(crate) const MIN_PACKED: usize = 64;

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
        self.pool.position(slot)
    }
    fn velocity(&self, slot: usize) -> Vec3 {
        self.pool.velocity(slot)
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

/// The flat world's particles as the contact rules see them ([`Bodies`]), by packed index i (pool slot
/// `slots[i]`): positions and velocities in the packed ODE state while a step is under way (`state`: the
/// impulse), else in the pool, where every change marks the packed state stale.
struct FlatBodies<'a> {
    colliders: &'a [Collider],
    problem: &'a mut SystemProblem,
    slots: &'a [usize],
    pool: &'a mut Pool,
    resting_by_slot: &'a mut [Resting],
    rest_since: &'a mut [f64],
    /// The packed state `y_work` and its particle count.
    state: Option<(&'a mut [f64], usize)>,
    dirty: &'a mut bool,
}

impl Bodies for FlatBodies<'_> {
    fn colliders(&self) -> &[Collider] {
        self.colliders
    }
    fn shapes(&self) -> &[Shape] {
        &self.problem.shapes
    }
    fn position(&self, i: usize) -> Vec3 {
        match &self.state {
            Some((y, _)) => v3(y, i),
            None => self.pool.position(self.slots[i]),
        }
    }
    fn velocity(&self, i: usize) -> Vec3 {
        match &self.state {
            Some((y, packed)) => v3(y, packed + i),
            None => self.pool.velocity(self.slots[i]),
        }
    }
    fn set_position(&mut self, i: usize, p: &Vec3) {
        match &mut self.state {
            Some((y, _)) => set3(y, i, p),
            None => {
                self.pool.set_position(self.slots[i], p);
                *self.dirty = true;
            }
        }
    }
    fn set_velocity(&mut self, i: usize, v: &Vec3) {
        match &mut self.state {
            Some((y, packed)) => set3(y, *packed + i, v),
            None => {
                self.pool.set_velocity(self.slots[i], v);
                *self.dirty = true;
            }
        }
    }
    fn radius(&self, i: usize) -> f64 {
        self.pool.radius[self.slots[i]]
    }
    fn mass(&self, i: usize) -> f64 {
        self.pool.mass[self.slots[i]]
    }
    fn id(&self, i: usize) -> ParticleId {
        self.pool.id[self.slots[i]]
    }
    fn resting_len(&self, i: usize) -> usize {
        self.problem.resting[i].len
    }
    fn resting(&self, i: usize) -> Resting {
        self.problem.resting[i]
    }
    fn set_resting(&mut self, i: usize, rest: Resting) {
        self.problem.resting[i] = rest;
        self.resting_by_slot[self.slots[i]] = rest;
        if self.state.is_none() {
            *self.dirty = true;
        }
    }
    fn rest_since(&self, i: usize) -> f64 {
        self.rest_since[i]
    }
    fn set_rest_since(&mut self, i: usize, t: f64) {
        self.rest_since[i] = t;
    }
    fn is_live(&self, _: usize) -> bool {
        // Only living particles are packed.
        true
    }
    fn free_acceleration(&self, i: usize, t: f64, p: &Vec3, v: &Vec3) -> Vec3 {
        self.problem.free_acceleration(i, t, p, v)
    }
}

impl StepKernel for World {
    fn options(&self) -> &WorldOptions {
        &self.options
    }
    fn set_time(&mut self, t: f64) {
        self.t = t;
    }
    fn emit_due(&mut self) -> Result<(), Error> {
        if !self.emitters.is_empty() {
            self.emit()?;
        }
        Ok(())
    }
    fn begin_step(&mut self, h: f64) -> Result<bool, Error> {
        if self.dirty {
            self.pack()?;
        }
        let (t_start, n) = (self.t, self.slots.len());
        if resting_friction(&mut self.bodies(false), n, t_start, |_| 0.5 * h) {
            self.pack()?;
        }
        self.rest_since.iter_mut().for_each(|t| *t = t_start);
        Ok(n > 0)
    }
    fn trial(&mut self, hh: f64) -> Result<Option<(f64, usize, usize)>, Error> {
        let st = self.stepper.as_mut().expect("packed");
        self.y_prev.copy_from_slice(st.y());
        let before = st.stats().rhs_evals;
        st.step(&self.problem, hh)?;
        self.stats.rhs_evals += st.stats().rhs_evals - before;
        self.stats.substeps += 1;
        let (hit, tests) = self.earliest_contact(hh);
        self.stats.pair_tests += tests;
        Ok(hit)
    }
    fn accept(&mut self) {
        // The stepper holds the step's end.
    }
    fn advance(&mut self, hc: f64) -> Result<(), Error> {
        // Re-integrate from the trial's start.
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
        Ok(())
    }
    fn impact(&mut self, i: usize, k: usize, t_end: f64) -> CollisionRecord {
        let (t, rest_speed) = (self.t, self.options.rest_speed);
        contact::resolve_impact(&mut self.bodies(true), i, k, t, t_end, rest_speed)
    }
    fn after_impact(&mut self) -> Result<(), Error> {
        self.restart_from_work()
    }
    fn record(&mut self, record: CollisionRecord) {
        self.collisions.push(record);
    }
    fn end_step(&mut self, h: f64, t_end: f64) {
        self.unpack();
        let (t, n, rest_speed) = (self.t, self.slots.len(), self.options.rest_speed);
        update_resting(&mut self.bodies(false), n, t, rest_speed);
        if resting_friction(&mut self.bodies(false), n, t, |since| 0.5 * (t_end - since)) {
            self.dirty = true;
        }
        self.collide_particles();
        if self.pool.age_by(h) > 0 {
            self.dirty = true;
        }
    }
}
