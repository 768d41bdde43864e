//! Step-size control: the controller ([`controller`]: Hairer's Lund-stabilised PI controller and its
//! constants), the tolerances ([`tolerance`]) and Hairer's stiffness test (the state the adaptive loop keeps
//! between steps). `crate::controller` is the old path of the same items.

pub mod controller;
pub(crate) mod stiffness;
pub mod tolerance;

pub use controller::{Controller, ControllerParams};
pub(crate) use stiffness::StiffnessTest;
pub use tolerance::{Tolerance, Tolerances};
