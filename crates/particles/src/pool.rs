//! Structure-of-arrays particle storage with a fixed capacity: the seed's "array bag". A particle whose
//! lifetime runs out is dead; its slot is reused by the next particle born, which gets a fresh id. Both
//! stepping paths keep their particles here: the flat kernel packs the living ones into its ODE state, the
//! fused kernel runs its passes over the state arrays in place.

use crate::Vec3;
use std::cmp::Reverse;
use std::collections::BinaryHeap;

/// A particle's unique id: never reused, even when its slot is.
pub type ParticleId = u64;

/// The initial values of a particle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ParticleInit {
    /// Position p \[m\].
    pub position: Vec3,
    /// Velocity v \[m/s\].
    pub velocity: Vec3,
    /// Mass m > 0 \[kg\].
    pub mass: f64,
    /// Radius \[m\] (0: a point).
    pub radius: f64,
    /// Lifetime \[s\] (infinite by default).
    pub lifetime: f64,
}

impl Default for ParticleInit {
    fn default() -> Self {
        Self {
            position: Vec3::zeros(),
            velocity: Vec3::zeros(),
            mass: 1.0,
            radius: 0.0,
            lifetime: f64::INFINITY,
        }
    }
}

/// Particle storage, one array per property. Slots `0..capacity`; `alive[i]` says whether slot i is used.
#[derive(Debug, Clone, Default)]
pub struct Pool {
    /// The state by component: x, y, z, vx, vy, vz, each indexed by slot (dead slots hold stale values).
    /// [`position`](Pool::position) and [`velocity`](Pool::velocity) read a slot's vectors.
    pub state: [Vec<f64>; 6],
    /// Masses.
    pub mass: Vec<f64>,
    /// Radii.
    pub radius: Vec<f64>,
    /// Ages \[s\].
    pub age: Vec<f64>,
    /// Lifetimes \[s\].
    pub lifetime: Vec<f64>,
    /// Unique ids.
    pub id: Vec<ParticleId>,
    /// Whether a slot holds a living particle.
    pub alive: Vec<bool>,
    /// Free slots, lowest on top: reusing the lowest keeps the living particles packed at the front and
    /// makes slot order independent of the order of deaths. Preallocated, so push and pop never allocate.
    free: BinaryHeap<Reverse<usize>>,
    next_id: ParticleId,
    capacity: usize,
    /// One past the highest slot used since the last [`trim_end`](Pool::trim_end): slots are reused lowest
    /// first, so the living are packed at the front and a sweep covers `0..end`.
    end: usize,
}

impl Pool {
    /// An empty pool with room for `capacity` particles (allocates all arrays once).
    pub fn with_capacity(capacity: usize) -> Self {
        Self {
            state: std::array::from_fn(|_| vec![0.0; capacity]),
            mass: vec![1.0; capacity],
            radius: vec![0.0; capacity],
            age: vec![0.0; capacity],
            lifetime: vec![f64::INFINITY; capacity],
            id: vec![0; capacity],
            alive: vec![false; capacity],
            free: (0..capacity).map(Reverse).collect(),
            next_id: 0,
            capacity,
            end: 0,
        }
    }

    /// Position of slot `slot` \[m\] (meaningful while it is alive).
    pub fn position(&self, slot: usize) -> Vec3 {
        Vec3::new(
            self.state[0][slot],
            self.state[1][slot],
            self.state[2][slot],
        )
    }

    /// Velocity of slot `slot` \[m/s\].
    pub fn velocity(&self, slot: usize) -> Vec3 {
        Vec3::new(
            self.state[3][slot],
            self.state[4][slot],
            self.state[5][slot],
        )
    }

    /// Sets the position of slot `slot`.
    pub fn set_position(&mut self, slot: usize, p: &Vec3) {
        self.state[0][slot] = p.x;
        self.state[1][slot] = p.y;
        self.state[2][slot] = p.z;
    }

    /// Sets the velocity of slot `slot`.
    pub fn set_velocity(&mut self, slot: usize, v: &Vec3) {
        self.state[3][slot] = v.x;
        self.state[4][slot] = v.y;
        self.state[5][slot] = v.z;
    }

    /// One past the highest slot in use since the last [`trim_end`](Pool::trim_end): every living
    /// particle's slot is below it.
    pub fn end(&self) -> usize {
        self.end
    }

    /// Lowers [`end`](Pool::end) past the dead slots at the top (the fused kernel's passes cover
    /// `0..end`, and it trims only where its pass layout allows).
    pub fn trim_end(&mut self) {
        while self.end > 0 && !self.alive[self.end - 1] {
            self.end -= 1;
        }
    }

    /// Capacity (number of slots).
    pub fn capacity(&self) -> usize {
        self.capacity
    }

    /// Living particles.
    pub fn len(&self) -> usize {
        self.capacity - self.free.len()
    }

    /// `true` when no particle is alive.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Adds a particle in a free slot and returns (slot, id); `None` when the pool is full.
    pub fn spawn(&mut self, init: &ParticleInit) -> Option<(usize, ParticleId)> {
        let Reverse(slot) = self.free.pop()?;
        let id = self.next_id;
        self.next_id += 1;
        self.set_position(slot, &init.position);
        self.set_velocity(slot, &init.velocity);
        self.mass[slot] = init.mass;
        self.radius[slot] = init.radius;
        self.age[slot] = 0.0;
        self.lifetime[slot] = init.lifetime;
        self.id[slot] = id;
        self.alive[slot] = true;
        self.end = self.end.max(slot + 1);
        Some((slot, id))
    }

    /// Frees slot `slot` (no-op if it is already free).
    pub fn kill(&mut self, slot: usize) {
        if self.alive[slot] {
            self.alive[slot] = false;
            self.free.push(Reverse(slot));
        }
    }

    /// Ages every living particle by `dt` and kills those whose age exceeds their lifetime; returns how many
    /// died.
    pub fn age_by(&mut self, dt: f64) -> usize {
        let mut died = 0;
        for i in 0..self.end {
            if self.alive[i] {
                self.age[i] += dt;
                if self.age[i] > self.lifetime[i] {
                    self.kill(i);
                    died += 1;
                }
            }
        }
        died
    }

    /// Slots of the living particles, in slot order.
    pub fn alive_slots(&self) -> impl Iterator<Item = usize> + '_ {
        (0..self.end).filter(|&i| self.alive[i])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dead_slots_are_reused_ids_are_not() {
        let mut p = Pool::with_capacity(2);
        let short = ParticleInit {
            lifetime: 0.5,
            ..Default::default()
        };
        let (s0, i0) = p.spawn(&short).unwrap();
        let (s1, i1) = p.spawn(&ParticleInit::default()).unwrap();
        assert_eq!((s0, s1, i0, i1), (0, 1, 0, 1));
        assert!(p.spawn(&ParticleInit::default()).is_none());
        assert_eq!(p.age_by(0.6), 1);
        let (s2, i2) = p.spawn(&ParticleInit::default()).unwrap();
        assert_eq!((s2, i2), (0, 2));
        assert_eq!(p.len(), 2);
    }
}
