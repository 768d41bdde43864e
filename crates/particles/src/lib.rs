//! # stepwise-particles
//!
//! Particle dynamics built on `stepwise-ode`. This crate is at its start: it holds the seed's particle
//! state convention so that later issues (forces, obstacles, collisions, emitters) grow from one place.
//!
//! A particle's equation of unconstrained motion is the first-order system d(p, v)/dt = (v, F/m): the
//! state of one particle is `[p; v]`, which is exactly the layout `stepwise_ode::SecondOrder` expects.
//!
//! ```
//! use stepwise_particles::momentum;
//! assert_eq!(momentum(2.0, [1.0, 0.0, -3.0]), [2.0, 0.0, -6.0]);
//! ```
#![deny(missing_docs)]

/// Momentum L = m v (the seed's "L = mv").
pub fn momentum(mass: f64, v: [f64; 3]) -> [f64; 3] {
    [mass * v[0], mass * v[1], mass * v[2]]
}
