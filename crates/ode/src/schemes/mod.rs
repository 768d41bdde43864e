//! The schemes: one file each, coefficients as cited constants, and a registry by kebab-case name.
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

use crate::solver::{ExplicitRk, SplittingSolver, Stepper, StormerVerlet, VelocityVerlet};
use crate::solver::{ImplicitOptions, ImplicitRk, LinearImplicitEuler};
use crate::{ButcherTableau, Error, Problem, Result};
use splitting::Splitting;

/// Which family a scheme belongs to (which generic loop runs it).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Family {
    /// Explicit Runge–Kutta on any first-order problem.
    ExplicitRungeKutta,
    /// Verlet family: second-order problems p'' = a(t, p) only.
    Verlet,
    /// Diagonally implicit Runge–Kutta (simplified Newton on each implicit stage), any first-order problem.
    ImplicitRungeKutta,
    /// Linearly implicit (Rosenbrock) methods: linear solves with the Jacobian, no Newton iteration.
    Rosenbrock,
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
    /// A diagonally implicit Runge–Kutta tableau (implicit Euler, implicit midpoint, trapezoid).
    Implicit(ButcherTableau),
    /// The linearly implicit (Rosenbrock–) Euler method, the seed's implicit Euler.
    LinearImplicitEuler,
    /// An embedded explicit Runge–Kutta pair: adaptive with [`crate::solve_adaptive`], or its main method
    /// at fixed steps (FSAL reused).
    Embedded(crate::tableau_embedded::EmbeddedTableau),
    /// A Rosenbrock method with an embedded estimate (RODAS4): adaptive, or at fixed steps.
    Rosenbrock(crate::solver::RosenbrockTableau),
    /// Radau IIA of order 5 ([`crate::solver::Radau5`], Hairer's RADAU5): adaptive, or at fixed steps.
    Radau5,
}

/// The names of the built-in embedded explicit pairs.
pub const EMBEDDED_NAMES: &[&str] = &["bs3", "dopri5", "tsit5", "dop853", "vern7"];

/// The names of every built-in scheme with an error estimate (usable adaptively): the embedded pairs and the
/// implicit methods (the Rosenbrock method and radau5).
pub const ADAPTIVE_NAMES: &[&str] = &[
    "bs3", "dopri5", "tsit5", "dop853", "vern7", "rodas4", "radau5",
];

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
    "implicit-euler",
    "linear-implicit-euler",
    "implicit-midpoint",
    "trapezoid",
    "bs3",
    "dopri5",
    "tsit5",
    "dop853",
    "vern7",
    "rodas4",
    "radau5",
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
            "implicit-euler" => Scheme::Implicit(implicit_euler::TABLEAU),
            "linear-implicit-euler" => Scheme::LinearImplicitEuler,
            "implicit-midpoint" => Scheme::Implicit(implicit_midpoint::TABLEAU),
            "trapezoid" => Scheme::Implicit(trapezoid::TABLEAU),
            "bs3" => Scheme::Embedded(bs3::TABLEAU),
            "dopri5" => Scheme::Embedded(dopri5::TABLEAU),
            "tsit5" => Scheme::Embedded(tsit5::TABLEAU),
            "dop853" => Scheme::Embedded(dop853::TABLEAU),
            "vern7" => Scheme::Embedded(vern7::TABLEAU),
            "rodas4" => Scheme::Rosenbrock(rodas4::TABLEAU),
            "radau5" => Scheme::Radau5,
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
            Scheme::Implicit(t) => &t.name,
            Scheme::LinearImplicitEuler => linear_implicit_euler::NAME,
            Scheme::Embedded(t) => t.name(),
            Scheme::Rosenbrock(t) => t.name,
            Scheme::Radau5 => "radau5",
        }
    }

    /// Global order of convergence.
    pub fn order(&self) -> u32 {
        match self {
            Scheme::ExplicitRk(t) => t.order,
            Scheme::Verlet => verlet::ORDER,
            Scheme::VelocityVerlet => velocity_verlet::ORDER,
            Scheme::Splitting(s) => s.order,
            Scheme::Implicit(t) => t.order,
            Scheme::LinearImplicitEuler => linear_implicit_euler::ORDER,
            Scheme::Embedded(t) => t.method.order,
            Scheme::Rosenbrock(t) => t.order,
            Scheme::Radau5 => 5,
        }
    }

    /// The family (and so which problems it accepts).
    pub fn family(&self) -> Family {
        match self {
            Scheme::ExplicitRk(_) | Scheme::Embedded(_) => Family::ExplicitRungeKutta,
            Scheme::Implicit(_) | Scheme::Radau5 => Family::ImplicitRungeKutta,
            Scheme::LinearImplicitEuler | Scheme::Rosenbrock(_) => Family::Rosenbrock,
            _ => Family::Verlet,
        }
    }

    /// `true` for implicit schemes (they solve linear systems with the Jacobian every step).
    pub fn is_implicit(&self) -> bool {
        matches!(
            self.family(),
            Family::ImplicitRungeKutta | Family::Rosenbrock
        )
    }

    /// `true` when the scheme's step is a symplectic map (the Verlet family).
    pub fn is_symplectic(&self) -> bool {
        match self {
            // An RK method is symplectic iff bᵢaᵢⱼ + bⱼaⱼᵢ = bᵢbⱼ (Hairer, Lubich & Wanner, GNI, Thm VI.4.3):
            // true for the implicit midpoint rule, false for implicit Euler and the trapezoid.
            Scheme::Implicit(t) => {
                let s = t.stages;
                (0..s).all(|i| {
                    (0..s).all(|j| {
                        let r = t.b[i] * t.a(i, j) + t.b[j] * t.a(j, i) - t.b[i] * t.b[j];
                        r.abs() < 1e-14
                    })
                })
            }
            _ => self.family() == Family::Verlet,
        }
    }

    /// RHS (or acceleration) evaluations per step, for cost accounting; Verlet-family schemes reuse the
    /// last acceleration, so this is the steady-state count.
    pub fn evals_per_step(&self) -> usize {
        match self {
            Scheme::ExplicitRk(t) => t.stages,
            Scheme::Verlet | Scheme::VelocityVerlet => 1,
            Scheme::Splitting(s) => s.drifts.len(),
            // One Newton iteration per implicit stage: a lower bound, the actual count is in `Stats`.
            Scheme::Implicit(t) => t.stages,
            Scheme::LinearImplicitEuler => 1,
            // FSAL pairs reuse their last stage.
            Scheme::Embedded(t) => t.stages() - usize::from(t.fsal),
            // s − 1 stages after f(t, y), plus f(t, y) and one evaluation for ∂f/∂t.
            Scheme::Rosenbrock(t) => t.stages + 1,
            // One simplified Newton iteration evaluates the three stages: a lower bound, as above.
            Scheme::Radau5 => 3,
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
            Scheme::Implicit(t) => Box::new(ImplicitRk::new(t.clone(), n)?),
            Scheme::LinearImplicitEuler => Box::new(LinearImplicitEuler::new(n)?),
            Scheme::Embedded(t) => Box::new(crate::solver::AdaptiveRk::new(t.clone(), n)?),
            Scheme::Rosenbrock(t) => Box::new(crate::solver::Rosenbrock::new(
                *t,
                n,
                crate::jacobian::JacobianMethod::Auto,
            )?),
            Scheme::Radau5 => Box::new(crate::solver::Radau5::new(
                n,
                crate::jacobian::JacobianMethod::Auto,
            )?),
        };
        s.reset(problem, t0, y0)?;
        Ok(s)
    }

    /// The embedded pair, for schemes with an error estimate (`None` otherwise).
    pub fn embedded(&self) -> Option<&crate::tableau_embedded::EmbeddedTableau> {
        match self {
            Scheme::Embedded(t) => Some(t),
            _ => None,
        }
    }

    /// `true` when the scheme can adapt its step (it has an error estimate).
    pub fn is_adaptive(&self) -> bool {
        self.embedded().is_some() || matches!(self, Scheme::Rosenbrock(_) | Scheme::Radau5)
    }

    /// Like [`solver`](Scheme::solver), with the options of the implicit schemes (Jacobian method, Newton
    /// tolerances, reuse thresholds, halvings); explicit schemes ignore them.
    pub fn solver_with_options<P: Problem + ?Sized>(
        &self,
        problem: &P,
        t0: f64,
        y0: &[f64],
        options: &ImplicitOptions,
    ) -> Result<Box<dyn Stepper<P>>> {
        let n = problem.dim();
        let mut s: Box<dyn Stepper<P>> = match self {
            Scheme::Implicit(t) => Box::new(ImplicitRk::with_options(t.clone(), n, *options)?),
            Scheme::LinearImplicitEuler => {
                Box::new(LinearImplicitEuler::with_options(n, *options)?)
            }
            Scheme::Rosenbrock(t) => {
                Box::new(crate::solver::Rosenbrock::new(*t, n, options.jacobian)?)
            }
            Scheme::Radau5 => Box::new(crate::solver::Radau5::new(n, options.jacobian)?),
            _ => return self.solver(problem, t0, y0),
        };
        s.reset(problem, t0, y0)?;
        Ok(s)
    }
}
