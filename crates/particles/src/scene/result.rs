//! What a run produced: impacts, final particles, counters and hashes, system by system.

use super::system::{SimPath, System};
use crate::Vec3;
use crate::pool::ParticleId;
use crate::world::{CollisionRecord, ParticleView, WorldStats};

/// A particle's final state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ParticleState {
    /// Unique id (within its system).
    pub id: ParticleId,
    /// The system's index in the scene.
    pub system: usize,
    /// \[m\].
    pub position: Vec3,
    /// \[m/s\].
    pub velocity: Vec3,
    /// \[s\].
    pub age: f64,
}

/// One system's share of a run.
#[derive(Debug, Clone, PartialEq)]
pub struct SystemSummary {
    /// Name.
    pub name: String,
    /// The path it ran on.
    pub path: SimPath,
    /// Why it ran on the flat path (`None` on the fused path).
    pub flat_reason: Option<String>,
    /// Its world's counters.
    pub stats: WorldStats,
    /// Its world's [`World::state_hash`](crate::World::state_hash).
    pub hash: u64,
    /// Living particles at the end.
    pub living: usize,
}

/// What a scene run produced.
#[derive(Debug, Clone, PartialEq)]
pub struct SceneResult {
    /// The final time: exactly `duration` (the last step is shortened to land on it).
    pub t: f64,
    /// Frame steps.
    pub steps: u64,
    /// Every impact of every system, in time order (systems in scene order at equal times).
    pub collisions: Vec<CollisionRecord>,
    /// The system index of each entry of `collisions`.
    pub collision_systems: Vec<usize>,
    /// The living particles at the end, system by system.
    pub particles: Vec<ParticleState>,
    /// With one system its [`World::state_hash`](crate::World::state_hash); with several, FNV-1a over their hashes in order.
    pub hash: u64,
    /// The work and emission counters summed over the systems (`steps` is the common frame count).
    pub stats: WorldStats,
    /// Per system, in scene order.
    pub systems: Vec<SystemSummary>,
}

impl SceneResult {
    pub(super) fn of(systems: &[System]) -> Self {
        let mut tagged: Vec<(usize, CollisionRecord)> = systems
            .iter()
            .enumerate()
            .flat_map(|(k, s)| s.sim.collisions().iter().map(move |c| (k, *c)))
            .collect();
        // Stable: equal times keep system order.
        tagged.sort_by(|a, b| a.1.t.total_cmp(&b.1.t));
        let mut stats = WorldStats::default();
        for s in systems {
            let w = s.sim.stats();
            stats.steps = stats.steps.max(w.steps);
            stats.substeps += w.substeps;
            stats.collisions += w.collisions;
            stats.rhs_evals += w.rhs_evals;
            stats.pair_tests += w.pair_tests;
            stats.emitted += w.emitted;
            stats.dropped_inside += w.dropped_inside;
            stats.dropped_full += w.dropped_full;
            stats.replaced += w.replaced;
            stats.pair_collisions += w.pair_collisions;
        }
        let hash = match systems {
            [one] => one.sim.state_hash(),
            many => {
                let mut h: u64 = 0xcbf2_9ce4_8422_2325;
                for s in many {
                    for b in s.sim.state_hash().to_le_bytes() {
                        h ^= u64::from(b);
                        h = h.wrapping_mul(0x0100_0000_01b3);
                    }
                }
                h
            }
        };
        let w0 = &systems[0].sim;
        SceneResult {
            t: w0.time(),
            steps: w0.stats().steps,
            collisions: tagged.iter().map(|(_, c)| *c).collect(),
            collision_systems: tagged.iter().map(|(k, _)| *k).collect(),
            particles: systems
                .iter()
                .enumerate()
                .flat_map(|(k, s)| {
                    let w = &s.sim;
                    w.alive_slots().map(move |slot| ParticleState {
                        id: w.id(slot),
                        system: k,
                        position: w.position(slot),
                        velocity: w.velocity(slot),
                        age: w.age(slot),
                    })
                })
                .collect(),
            hash,
            stats,
            systems: systems
                .iter()
                .map(|s| SystemSummary {
                    name: s.name.clone(),
                    path: s.sim.path(),
                    flat_reason: s.flat_reason.clone(),
                    stats: *s.sim.stats(),
                    hash: s.sim.state_hash(),
                    living: s.sim.living(),
                })
                .collect(),
        }
    }
}
