//! The built particle systems: each a simulation on the flat or the fused path, read through
//! [`ParticleView`].

use crate::fused::FusedWorld;
use crate::pool::ParticleId;
use crate::visual::VisualMaterial;
use crate::world::{Collider, CollisionRecord, ParticleView, World, WorldStats};
use crate::{Error, Vec3};

/// A built particle system: its name, its simulation (pool, emitters, forces, the scene's colliders) on the
/// path it runs on, and its look.
pub struct System {
    /// Name (`"default"` for a scene without `systems`).
    pub name: String,
    /// The simulation, flat or fused; observers read it through [`ParticleView`].
    pub sim: Sim,
    /// Why the system runs on the flat path (`None` on the fused path).
    pub flat_reason: Option<String>,
    /// Colour and size over age.
    pub material: VisualMaterial,
}

impl System {
    /// The flat-path world, if the system runs on the flat path.
    pub fn world(&self) -> Option<&World> {
        self.sim.as_flat()
    }
}

/// The path a system runs on.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SimPath {
    /// [`World`]: one ODE over the flat state vector, for coupled systems too.
    Flat,
    /// [`FusedWorld`]: one pass per step over structure-of-arrays storage, local forces only.
    Fused,
}

impl SimPath {
    /// `"flat"` or `"fused"`.
    pub fn name(self) -> &'static str {
        match self {
            SimPath::Flat => "flat",
            SimPath::Fused => "fused",
        }
    }
}

/// A system's simulation on one of the two paths (both give the same trajectories for the same scheme).
pub enum Sim {
    /// The flat-vector path.
    Flat(Box<World>),
    /// The fused per-particle path.
    Fused(Box<FusedWorld>),
}

/// Evaluates `$e` with `$w` bound to the world (`&World` or `&FusedWorld`) inside the [`Sim`] `$sim`.
macro_rules! on_sim {
    ($sim:expr, $w:ident => $e:expr) => {
        match $sim {
            Sim::Flat(b) => {
                let $w: &World = b;
                $e
            }
            Sim::Fused(b) => {
                let $w: &FusedWorld = b;
                $e
            }
        }
    };
}

impl Sim {
    /// Which path this is.
    pub fn path(&self) -> SimPath {
        match self {
            Sim::Flat(_) => SimPath::Flat,
            Sim::Fused(_) => SimPath::Fused,
        }
    }

    /// One frame step of `h` ([`World::step`] or [`FusedWorld::step`]).
    pub fn step(&mut self, h: f64) -> Result<(), Error> {
        match self {
            Sim::Flat(w) => w.step(h),
            Sim::Fused(w) => w.step(h),
        }
    }

    /// Sets the clock (the scene driver lands each step on its frame time exactly).
    pub fn set_time(&mut self, t: f64) {
        match self {
            Sim::Flat(w) => w.t = t,
            Sim::Fused(w) => w.t = t,
        }
    }

    /// The frame step.
    pub fn dt(&self) -> f64 {
        on_sim!(self, w => w.dt())
    }

    /// The flat world, if on the flat path.
    pub fn as_flat(&self) -> Option<&World> {
        match self {
            Sim::Flat(w) => Some(w),
            Sim::Fused(_) => None,
        }
    }

    /// The fused world, if on the fused path.
    pub fn as_fused(&self) -> Option<&FusedWorld> {
        match self {
            Sim::Flat(_) => None,
            Sim::Fused(w) => Some(w),
        }
    }
}

impl ParticleView for Sim {
    fn time(&self) -> f64 {
        on_sim!(self, w => w.t)
    }
    fn slot_count(&self) -> usize {
        on_sim!(self, w => ParticleView::slot_count(w))
    }
    fn living(&self) -> usize {
        on_sim!(self, w => ParticleView::living(w))
    }
    fn is_alive(&self, slot: usize) -> bool {
        on_sim!(self, w => ParticleView::is_alive(w, slot))
    }
    fn id(&self, slot: usize) -> ParticleId {
        on_sim!(self, w => ParticleView::id(w, slot))
    }
    fn position(&self, slot: usize) -> Vec3 {
        on_sim!(self, w => ParticleView::position(w, slot))
    }
    fn velocity(&self, slot: usize) -> Vec3 {
        on_sim!(self, w => ParticleView::velocity(w, slot))
    }
    fn age(&self, slot: usize) -> f64 {
        on_sim!(self, w => ParticleView::age(w, slot))
    }
    fn radius(&self, slot: usize) -> f64 {
        on_sim!(self, w => ParticleView::radius(w, slot))
    }
    fn collisions(&self) -> &[CollisionRecord] {
        on_sim!(self, w => &w.collisions)
    }
    fn stats(&self) -> &WorldStats {
        on_sim!(self, w => &w.stats)
    }
    fn colliders(&self) -> &[Collider] {
        on_sim!(self, w => ParticleView::colliders(w))
    }
    fn state_hash(&self) -> u64 {
        on_sim!(self, w => ParticleView::state_hash(w))
    }
}
