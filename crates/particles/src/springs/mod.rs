//! Springs and cloth: the spring force law and its Jacobian ([`spring`]), ropes and cloths as one ODE over
//! their free particles ([`cloth`], with the sparse Jacobian in `cloth_ode.rs` and the boundary-pinned,
//! pre-stretched grid of [`SpringSystem::taut_cloth`](cloth::SpringSystem::taut_cloth) in `taut.rs`), the
//! exactly linear longitudinal chain ([`longitudinal`]), Baraff and Witkin's
//! linear-implicit step with obstacle contact ([`baraff_witkin`]), and the bodies a scene steps together
//! ([`SpringBodies`]). Nothing here reads a scene: `crate::scene` builds these from its `springs` key.

pub mod baraff_witkin;
mod bodies;
pub mod cloth;
mod cloth_ode;
pub mod longitudinal;
pub mod spring;
mod taut;

pub use bodies::{SpringBodies, SpringBody};
pub use taut::TautClothParams;
