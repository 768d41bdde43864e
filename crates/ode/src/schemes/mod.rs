//! The schemes: one file each, coefficients as cited constants, and a registry by kebab-case name.
//!
//! | name | family | order | symplectic |
//! |---|---|---|---|
//! | `euler`, `midpoint`, `heun`, `ralston`, `rk3`, `rk4`, `rk38` | explicit Runge–Kutta | 1, 2, 2, 2, 3, 4, 4 | no |
//! | `verlet`, `velocity-verlet`, `leapfrog` | Verlet (second-order problems) | 2 | yes |
//! | `symplectic-euler` | Verlet | 1 | yes |
//! | `yoshida4` | Verlet (composition) | 4 | yes |

pub mod euler;
pub mod heun;
pub mod leapfrog;
pub mod midpoint;
pub mod ralston;
pub mod rk3;
pub mod rk38;
pub mod rk4;
pub mod splitting;
pub mod symplectic_euler;
pub mod velocity_verlet;
pub mod verlet;
pub mod yoshida4;

use crate::solver::{ExplicitRk, SplittingSolver, Stepper, StormerVerlet, VelocityVerlet};
use crate::{ButcherTableau, Error, Problem, Result};
use splitting::Splitting;

/// Which family a scheme belongs to (which generic loop runs it).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Family {
    /// Explicit Runge–Kutta on any first-order problem.
    ExplicitRungeKutta,
    /// Verlet family: second-order problems p'' = a(t, p) only.
    Verlet,
}

/// A scheme chosen at run time (by name on the command line, or as a value in tests).
#[derive(Debug, Clone, PartialEq)]
pub enum Scheme {
    /// Any explicit Runge–Kutta tableau (built-in or user-given).
    ExplicitRk(ButcherTableau),
    /// Position (Störmer) Verlet.
    Verlet,
    /// Velocity Verlet.
    VelocityVerlet,
    /// A kick–drift splitting (leapfrog, symplectic Euler, Yoshida 4, or user coefficients).
    Splitting(Splitting),
}

/// Every built-in fixed-step scheme's name, in the order `stepwise list` shows them.
pub const NAMES: &[&str] = &[
    "euler",
    "midpoint",
    "heun",
    "ralston",
    "rk3",
    "rk4",
    "rk38",
    "verlet",
    "velocity-verlet",
    "leapfrog",
    "symplectic-euler",
    "yoshida4",
];

impl Scheme {
    /// A built-in scheme by its kebab-case name; `InvalidInput` listing the known names otherwise.
    pub fn by_name(name: &str) -> Result<Scheme> {
        Ok(match name {
            "euler" => Scheme::ExplicitRk(euler::TABLEAU),
            "midpoint" => Scheme::ExplicitRk(midpoint::TABLEAU),
            "heun" => Scheme::ExplicitRk(heun::TABLEAU),
            "ralston" => Scheme::ExplicitRk(ralston::TABLEAU),
            "rk3" => Scheme::ExplicitRk(rk3::TABLEAU),
            "rk4" => Scheme::ExplicitRk(rk4::TABLEAU),
            "rk38" => Scheme::ExplicitRk(rk38::TABLEAU),
            "verlet" => Scheme::Verlet,
            "velocity-verlet" => Scheme::VelocityVerlet,
            "leapfrog" => Scheme::Splitting(leapfrog::LEAPFROG),
            "symplectic-euler" => Scheme::Splitting(symplectic_euler::SYMPLECTIC_EULER),
            "yoshida4" => Scheme::Splitting(yoshida4::YOSHIDA4),
            _ => {
                return Err(Error::invalid(format!(
                    "unknown scheme '{name}'; known schemes: {}",
                    NAMES.join(", ")
                )));
            }
        })
    }

    /// Every built-in scheme.
    pub fn all() -> Vec<Scheme> {
        NAMES
            .iter()
            .map(|n| Scheme::by_name(n).expect("every listed name is known"))
            .collect()
    }

    /// Kebab-case name.
    pub fn name(&self) -> &str {
        match self {
            Scheme::ExplicitRk(t) => &t.name,
            Scheme::Verlet => verlet::NAME,
            Scheme::VelocityVerlet => velocity_verlet::NAME,
            Scheme::Splitting(s) => s.name,
        }
    }

    /// Global order of convergence.
    pub fn order(&self) -> u32 {
        match self {
            Scheme::ExplicitRk(t) => t.order,
            Scheme::Verlet => verlet::ORDER,
            Scheme::VelocityVerlet => velocity_verlet::ORDER,
            Scheme::Splitting(s) => s.order,
        }
    }

    /// The family (and so which problems it accepts).
    pub fn family(&self) -> Family {
        match self {
            Scheme::ExplicitRk(_) => Family::ExplicitRungeKutta,
            _ => Family::Verlet,
        }
    }

    /// `true` for implicit schemes (none of the fixed-step explicit core).
    pub fn is_implicit(&self) -> bool {
        false
    }

    /// `true` when the scheme's step is a symplectic map (the Verlet family).
    pub fn is_symplectic(&self) -> bool {
        self.family() == Family::Verlet
    }

    /// RHS (or acceleration) evaluations per step, for cost accounting; Verlet-family schemes reuse the
    /// last acceleration, so this is the steady-state count.
    pub fn evals_per_step(&self) -> usize {
        match self {
            Scheme::ExplicitRk(t) => t.stages,
            Scheme::Verlet | Scheme::VelocityVerlet => 1,
            Scheme::Splitting(s) => s.drifts.len(),
        }
    }

    /// Builds a solver started at `(t0, y0)` on `problem` (allocates its buffers once).
    pub fn solver<P: Problem + ?Sized>(
        &self,
        problem: &P,
        t0: f64,
        y0: &[f64],
    ) -> Result<Box<dyn Stepper<P>>> {
        let n = problem.dim();
        let mut s: Box<dyn Stepper<P>> = match self {
            Scheme::ExplicitRk(t) => Box::new(ExplicitRk::new(t.clone(), n)?),
            Scheme::Verlet => Box::new(StormerVerlet::new(n / 2)),
            Scheme::VelocityVerlet => Box::new(VelocityVerlet::new(n / 2)),
            Scheme::Splitting(m) => Box::new(SplittingSolver::new(*m, n / 2)?),
        };
        s.reset(problem, t0, y0)?;
        Ok(s)
    }
}
