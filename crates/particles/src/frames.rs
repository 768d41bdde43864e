//! Frame snapshots for views: the living particles of each system at chosen times, each with a short
//! trail of its recent positions. Recording only reads the worlds (through [`ParticleView`], so flat and
//! fused worlds alike); drawing is someone else's job.

use crate::Vec3;
use crate::pool::ParticleId;
use crate::world::ParticleView;

/// One particle in a frame.
#[derive(Debug, Clone, PartialEq)]
pub struct FrameParticle {
    /// Unique id (within its system).
    pub id: ParticleId,
    /// Position \[m\].
    pub position: Vec3,
    /// Age \[s\].
    pub age: f64,
    /// Radius \[m\].
    pub radius: f64,
    /// Earlier positions, most recent first, one per frame step back (at most the recorder's trail
    /// length, and never before the particle's birth).
    pub trail: Vec<Vec3>,
}

/// The particles of every system at one instant.
#[derive(Debug, Clone, PartialEq)]
pub struct Frame {
    /// Time \[s\].
    pub t: f64,
    /// Per system (in scene order), the living particles in slot order.
    pub systems: Vec<Vec<FrameParticle>>,
}

/// Most trail points kept per particle (a bound on memory and on the size of drawn frames).
pub const MAX_TRAIL_POINTS: usize = 32;

/// Every slot's (id, position) at one instant (id `None`: a free slot).
type Snapshot = Vec<(Option<ParticleId>, Vec3)>;

/// Records frames at given times from the worlds it is shown after every frame step.
#[derive(Debug, Clone)]
pub struct Recorder {
    times: Vec<f64>,
    next: usize,
    trail_steps: usize,
    /// Per system, a ring of the last `trail_steps` per-slot (id, position) snapshots (id `None`: free).
    history: Vec<Vec<Snapshot>>,
    /// Snapshots taken so far (the ring position is `taken % trail_steps`).
    taken: usize,
    frames: Vec<Frame>,
}

impl Recorder {
    /// A recorder of frames at `times` (ascending, \[s\]) with trails of about `trail` seconds at frame
    /// step `dt` (at most [`MAX_TRAIL_POINTS`] points; `trail` = 0: none).
    pub fn new(times: Vec<f64>, trail: f64, dt: f64) -> Self {
        let trail_steps = if trail > 0.0 && dt > 0.0 {
            ((trail / dt).ceil() as usize).clamp(1, MAX_TRAIL_POINTS)
        } else {
            0
        };
        Self {
            times,
            next: 0,
            trail_steps,
            history: Vec::new(),
            taken: 0,
            frames: Vec::new(),
        }
    }

    /// `n` frame times spread evenly over [0, duration], both ends included (`n` = 1: just t = 0).
    pub fn even_times(n: usize, duration: f64) -> Vec<f64> {
        match n {
            0 => Vec::new(),
            1 => vec![0.0],
            _ => (0..n)
                .map(|k| duration * k as f64 / (n - 1) as f64)
                .collect(),
        }
    }

    /// Shows the recorder the worlds (one per system, always in the same order) at their common time `t`:
    /// call it at the start and after every frame step. It records a frame at the first call at or after
    /// each frame time (to rounding) and remembers positions for the trails.
    pub fn observe<'a, W: ParticleView + 'a>(
        &mut self,
        t: f64,
        worlds: impl IntoIterator<Item = &'a W>,
    ) {
        let worlds: Vec<&W> = worlds.into_iter().collect();
        let due =
            self.next < self.times.len() && t >= self.times[self.next] - 1e-9 * (1.0 + t.abs());
        if due {
            let systems = worlds
                .iter()
                .enumerate()
                .map(|(k, w)| self.snapshot(k, *w))
                .collect();
            self.frames.push(Frame { t, systems });
            while self.next < self.times.len()
                && self.times[self.next] <= t + 1e-9 * (1.0 + t.abs())
            {
                self.next += 1;
            }
        }
        if self.trail_steps == 0 {
            return;
        }
        if self.history.len() < worlds.len() {
            self.history.resize(worlds.len(), Vec::new());
        }
        let ring = self.taken % self.trail_steps;
        for (k, w) in worlds.iter().enumerate() {
            let hist = &mut self.history[k];
            if hist.len() < self.trail_steps {
                hist.resize(self.trail_steps, Vec::new());
            }
            let snap = &mut hist[ring];
            snap.clear();
            snap.extend(
                (0..w.slot_count()).map(|s| (w.is_alive(s).then(|| w.id(s)), w.position(s))),
            );
        }
        self.taken += 1;
    }

    fn snapshot<W: ParticleView>(&self, k: usize, w: &W) -> Vec<FrameParticle> {
        w.alive_slots()
            .map(|s| {
                let id = w.id(s);
                let mut trail = Vec::new();
                if let Some(hist) = self.history.get(k) {
                    // Walk back from the latest snapshot while the slot still held this particle.
                    for j in 0..self.taken.min(self.trail_steps) {
                        let ring = (self.taken - 1 - j) % self.trail_steps;
                        match hist.get(ring).and_then(|snap| snap.get(s)) {
                            Some(&(Some(i), p)) if i == id => trail.push(p),
                            _ => break,
                        }
                    }
                }
                FrameParticle {
                    id,
                    position: w.position(s),
                    age: w.age(s),
                    radius: w.radius(s),
                    trail,
                }
            })
            .collect()
    }

    /// The frames recorded so far.
    pub fn frames(&self) -> &[Frame] {
        &self.frames
    }

    /// The recorded frames.
    pub fn into_frames(self) -> Vec<Frame> {
        self.frames
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    use crate::pool::ParticleInit;
    use crate::world::{World, WorldOptions};
    use stepwise_ode::Scheme;

    /// Trails hold the last positions of the same particle, never those of an earlier occupant of its slot.
    #[test]
    fn trails_follow_one_particle_and_stop_at_slot_reuse() {
        let options = WorldOptions {
            dt: 0.1,
            ..WorldOptions::default()
        };
        let mut w = World::new(
            Scheme::by_name("euler").unwrap(),
            options,
            1,
            vec![],
            vec![],
        )
        .unwrap();
        w.spawn(&ParticleInit {
            velocity: Vec3::new(1.0, 0.0, 0.0),
            lifetime: 0.55,
            ..Default::default()
        });
        let mut rec = Recorder::new(Recorder::even_times(11, 1.0), 0.3, 0.1);
        rec.observe(0.0, [&w]);
        for i in 1..=10 {
            w.step(0.1).unwrap();
            w.t = 0.1 * f64::from(i);
            if i == 6 {
                // The first particle died at 0.6; the second takes its slot.
                assert!(w.pool.is_empty());
                w.spawn(&ParticleInit::default());
            }
            rec.observe(w.t, [&w]);
        }
        let frames = rec.frames();
        assert_eq!(frames.len(), 11);
        let at = |k: usize| &frames[k].systems[0][0];
        // At t = 0.5: x = 0.5, trail 0.4, 0.3, 0.2 (three steps = 0.3 s).
        let xs: Vec<f64> = at(5).trail.iter().map(|p| p.x).collect();
        assert_eq!(xs.len(), 3);
        for (x, want) in xs.iter().zip([0.4, 0.3, 0.2]) {
            assert!((x - want).abs() < 1e-12, "{xs:?}");
        }
        // The newborn at t = 0.6 has no trail; at 0.8 only its own two earlier positions.
        assert_eq!(frames[6].systems[0][0].id, 1);
        assert!(at(6).trail.is_empty());
        assert_eq!(at(8).trail.len(), 2);
    }

    #[test]
    fn even_times_include_both_ends() {
        assert_eq!(Recorder::even_times(3, 2.0), vec![0.0, 1.0, 2.0]);
        assert_eq!(Recorder::even_times(1, 2.0), vec![0.0]);
        assert!(Recorder::even_times(0, 2.0).is_empty());
    }
}
