//! A public zoo of reference problems with exact solutions or cited reference values, shared by tests,
//! benchmarks and studies. Each has a stable kebab-case name ([`NAMES`]).
//!
//! One file per problem: the problem's type (right-hand side, Jacobian, exact solution) and, for the
//! problems with a name, its row of the [`REGISTRY`] (name, summary, constructor of the [`ZooEntry`]).
//! [`get`], [`all`] and [`NAMES`] are derived from that one table.

use crate::problem::Problem;

/// Forwards `rhs` and `rhs_dual` to the problem's [`ScalarRhs`](crate::problem::ScalarRhs) implementation.
/// Defined before the `mod` items so that every problem file sees it.
macro_rules! scalar_rhs {
    () => {
        fn rhs(&self, t: f64, y: &[f64], dydt: &mut [f64]) {
            self.rhs_generic(t, y, dydt)
        }
        fn rhs_dual(
            &self,
            t: $crate::scalar::Dual,
            y: &[$crate::scalar::Dual],
            dydt: &mut [$crate::scalar::Dual],
        ) -> bool {
            self.rhs_generic(t, y, dydt);
            true
        }
    };
}

mod arenstorf;
mod brusselator;
mod damped;
mod decay;
mod harmonic;
mod hires;
mod kepler;
mod linear;
mod logistic;
mod lorenz;
mod lorenz96;
mod registry;
mod riccati;
mod robertson;
mod sine;
mod stiff_linear;
mod van_der_pol;

pub use arenstorf::Arenstorf;
pub use brusselator::{BRUSSELATOR_SOURCE, Brusselator};
pub use damped::Damped;
pub use decay::Decay;
pub use harmonic::Harmonic;
pub use hires::{HIRES_REFERENCE, HIRES_SOURCE, Hires};
pub use kepler::Kepler;
pub use linear::Linear;
pub use logistic::Logistic;
pub use lorenz::Lorenz;
pub use lorenz96::Lorenz96;
pub use registry::{NAMES, PARAMETERS, REGISTRY, ZooInfo, all, get, get_with};
pub use riccati::Riccati;
pub use robertson::{ROBERTSON_SOURCE, Robertson};
pub use sine::Sine;
pub use stiff_linear::StiffLinear;
pub use van_der_pol::{VAN_DER_POL_SOURCE, VanDerPol};

/// Where a zoo entry's solution at t_end comes from.
#[derive(Debug, Clone, PartialEq)]
pub enum Reference {
    /// The problem's [`Problem::exact`] solution.
    Exact,
    /// Reference values at t_end, with their source.
    Values {
        /// The solution at t_end.
        y: Vec<f64>,
        /// How the values were obtained.
        source: &'static str,
    },
}

/// A named constant of a zoo problem (van der Pol's μ), as `stepwise solve --param` sets it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ZooParam {
    /// The name on the command line.
    pub name: &'static str,
    /// The standard value (the one of the zoo entry and its reference).
    pub default: f64,
}

/// A zoo problem's named constants and how to build its right-hand side with other values.
#[derive(Debug, Clone, Copy)]
pub struct ZooParams {
    /// The problem's zoo name.
    pub problem: &'static str,
    /// Its constants, in the order `build` takes them.
    pub params: &'static [ZooParam],
    /// The right-hand side with these values (one per entry of `params`).
    pub build: fn(&[f64]) -> Box<dyn Problem + Send + Sync>,
}

/// A named initial value problem: the right-hand side, the initial state, the span and the reference.
pub struct ZooEntry {
    /// Stable kebab-case name.
    pub name: &'static str,
    /// One line for `stepwise list`.
    pub summary: &'static str,
    /// The right-hand side.
    pub problem: Box<dyn Problem + Send + Sync>,
    /// Start time.
    pub t0: f64,
    /// Initial state.
    pub y0: Vec<f64>,
    /// End time of the standard run.
    pub t_end: f64,
    /// Where the solution at t_end comes from.
    pub reference: Reference,
    /// Component names, for tables.
    pub components: Vec<&'static str>,
    /// Largest step of the standard convergence study (chosen so Euler is stable on it).
    pub h_max: f64,
}

impl ZooEntry {
    /// The solution at t_end (allocates).
    pub fn solution_at_end(&self) -> Vec<f64> {
        match &self.reference {
            Reference::Values { y, .. } => y.clone(),
            Reference::Exact => {
                let mut out = vec![0.0; self.y0.len()];
                let ok = self.problem.exact(self.t0, &self.y0, self.t_end, &mut out);
                debug_assert!(ok, "zoo entry {} claims an exact solution", self.name);
                out
            }
        }
    }

    /// `true` when the problem is second-order with a velocity-independent force (Verlet family applies).
    pub fn accepts_verlet(&self) -> bool {
        self.problem
            .second_order()
            .is_some_and(|s| !s.velocity_dependent())
    }
}
