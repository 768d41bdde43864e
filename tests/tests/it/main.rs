//! The integration tests of `stepwise-ode` (and its layering), in one binary so that the suite links once:
//! one module per subject. The allocation tests, which need their own global allocator, are the `alloc`
//! binary.

mod adaptive;
mod architecture;
mod code_map;
mod errors;
mod events;
mod implicit;
mod implicit_stability;
mod jacobian;
mod orders;
mod properties;
mod radau5_tolerances;
mod rosenbrock;
mod sparse_implicit;
mod stability;
mod stiffness;
mod tableaux;
