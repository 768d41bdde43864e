//! The schemes: one file each, coefficients as cited constants and the scheme's properties (`INFO`), and the
//! [`registry`] of them by kebab-case name, from which every name list and [`Scheme::by_name`] derive.
//!
//! | name | family | order | symplectic |
//! |---|---|---|---|
//! | `euler`, `midpoint`, `heun`, `ralston`, `rk3`, `rk4`, `rk38` | explicit Runge–Kutta | 1, 2, 2, 2, 3, 4, 4 | no |
//! | `verlet`, `velocity-verlet`, `leapfrog` | Verlet (second-order problems) | 2 | yes |
//! | `symplectic-euler` | Verlet | 1 | yes |
//! | `yoshida4` | Verlet (composition) | 4 | yes |
//! | `implicit-euler`, `implicit-midpoint`, `trapezoid` | diagonally implicit Runge–Kutta | 1, 2, 2 | midpoint only |
//! | `linear-implicit-euler` | Rosenbrock (linearly implicit) | 1 | no |
//! | `rodas4` | Rosenbrock (linearly implicit), adaptive | 4(3) | no |
//! | `radau5` | Implicit Runge–Kutta (Radau IIA, 3 stages), adaptive | 5 | no |
//! | `bs3`, `dopri5`, `tsit5`, `dop853`, `vern7` | embedded explicit Runge–Kutta pairs (adaptive) | 3(2), 5(4), 5(4), 8(5,3), 7(6) | no |

pub mod bs3;
pub mod dop853;
pub mod dopri5;
pub mod euler;
pub mod heun;
pub mod implicit_euler;
pub mod implicit_midpoint;
pub mod leapfrog;
pub mod linear_implicit_euler;
pub mod midpoint;
pub mod radau5;
pub mod ralston;
pub mod rk3;
pub mod rk38;
pub mod rk4;
pub mod rodas4;
pub mod splitting;
pub mod symplectic_euler;
pub mod trapezoid;
pub mod tsit5;
pub mod velocity_verlet;
pub mod verlet;
pub mod vern7;
pub mod yoshida4;

pub mod registry;

pub use registry::{Family, REGISTRY, SchemeInfo};

/// A scheme chosen at run time (by name on the command line, or as a value in tests).
#[derive(Debug, Clone, PartialEq)]
pub enum Scheme {
    /// Any explicit Runge–Kutta tableau (built-in or user-given).
    ExplicitRk(crate::ButcherTableau),
    /// Position (Störmer) Verlet.
    Verlet,
    /// Velocity Verlet.
    VelocityVerlet,
    /// A kick–drift splitting (leapfrog, symplectic Euler, Yoshida 4, or user coefficients).
    Splitting(splitting::Splitting),
    /// A diagonally implicit Runge–Kutta tableau (implicit Euler, implicit midpoint, trapezoid).
    Implicit(crate::ButcherTableau),
    /// The linearly implicit (Rosenbrock–) Euler method, the seed's implicit Euler.
    LinearImplicitEuler,
    /// An embedded explicit Runge–Kutta pair: adaptive with [`crate::solve_adaptive`], or its main method
    /// at fixed steps (FSAL reused).
    Embedded(crate::tableau_embedded::EmbeddedTableau),
    /// A Rosenbrock method with an embedded estimate (RODAS4): adaptive, or at fixed steps.
    Rosenbrock(crate::tableau_rosenbrock::RosenbrockTableau),
    /// Radau IIA of order 5 ([`crate::solver::Radau5`], Hairer's RADAU5): adaptive, or at fixed steps.
    Radau5,
}

/// The names of the built-in embedded explicit pairs (derived from the [registry](registry::REGISTRY)).
pub const EMBEDDED_NAMES: &[&str] = &registry::EMBEDDED;

/// The names of every built-in scheme with an error estimate (usable adaptively): the embedded pairs and the
/// implicit methods (the Rosenbrock method and radau5); derived from the [registry](registry::REGISTRY).
pub const ADAPTIVE_NAMES: &[&str] = &registry::ADAPTIVE;

/// Every built-in scheme's name, in the order `stepwise list` shows them (the [registry](registry::REGISTRY)'s
/// order).
pub const NAMES: &[&str] = &registry::ALL_NAMES;
