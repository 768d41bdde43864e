//! The physics of particles and obstacles, independent of how a world steps: force laws ([`force`]),
//! obstacle geometry ([`collider`]), impact laws ([`impulse`]) and contact ([`contact`]: impact location,
//! resolution, resting, friction, written once over the particle store for both stepping paths).

pub mod collider;
pub mod contact;
pub mod force;
pub mod impulse;
