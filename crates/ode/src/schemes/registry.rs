//! The scheme registry: the one table of built-in schemes, in the order `stepwise list` shows them, and the
//! only place in the crate that matches on [`Scheme`] variants.
//!
//! Each scheme file states its own properties as a `pub const INFO:` [`SchemeInfo`] next to its
//! coefficients (order, family, stability bound, fast-path tag, a one-line summary); [`REGISTRY`] lists the
//! entries, and every name list ([`NAMES`](super::NAMES), [`ADAPTIVE_NAMES`](super::ADAPTIVE_NAMES),
//! [`EMBEDDED_NAMES`](super::EMBEDDED_NAMES)), [`Scheme::by_name`], [`Scheme::all`] and the command line's
//! help texts and `stepwise list` are derived from it.
//!
//! **Identity of a built-in.** A scheme value taken from the registry carries its entry into the solver:
//! the built-in tableaux are marked with it ([`crate::ButcherTableau`] keeps it privately), and the unit
//! variants are their own identity. Since the coefficient fields are public, a solver trusts the mark only
//! while the coefficient slices are still the scheme file's `static` storage (a pointer comparison, once at
//! construction): a clone whose coefficients were changed is an ordinary user tableau and runs the generic
//! loop, without the built-in's specialised step, shared data or stiffness bound. Nothing recognises a
//! built-in by its name or by comparing coefficient values.

use super::{
    Scheme, bs3, dop853, dopri5, euler, heun, implicit_euler, implicit_midpoint, leapfrog,
    linear_implicit_euler, midpoint, radau5, ralston, rk3, rk4, rk38, rodas4, symplectic_euler,
    trapezoid, tsit5, velocity_verlet, verlet, vern7, yoshida4,
};
use crate::tableau_embedded::{ContinuousExtension, DenseForm, EmbeddedTableau, ErrorEstimate};
use crate::{ButcherTableau, Error, Param, Result};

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

/// The built-in-specific code a solver may run for a scheme: the specialised step of an explicit tableau
/// (every coefficient a constant), or, for an embedded pair, the pair's derived data computed once per
/// process and shared (and, for DOPRI5 and DOP853, a specialised step as well).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum FastPath {
    Euler,
    Midpoint,
    Heun,
    Ralston,
    Rk3,
    Rk4,
    Rk38,
    Bs3,
    Dopri5,
    Tsit5,
    Dop853,
    Vern7,
}

/// A built-in scheme's properties, stated once in its scheme file (`INFO`).
#[derive(Debug, Clone, Copy)]
pub struct SchemeInfo {
    /// Kebab-case name, as the command line spells it.
    pub name: &'static str,
    /// The family (and so which problems it accepts).
    pub family: Family,
    /// Global order of convergence (of the propagated solution, for pairs).
    pub order: u32,
    /// `true` when it has an error estimate, so it can adapt its step.
    pub adaptive: bool,
    /// `true` when its step is a symplectic map.
    pub symplectic: bool,
    /// One line for help texts and listings.
    pub summary: &'static str,
    /// The boundary h·|λ| of Hairer's stiffness test, where the scheme has a calibrated one (DOPRI5 3.25,
    /// DOP853 6.1).
    pub stiffness_bound: Option<f64>,
    /// The built-in-specific code its solver may take.
    pub(crate) fast: Option<FastPath>,
    /// The scheme value itself.
    pub build: fn() -> Scheme,
}

impl SchemeInfo {
    /// `true` when its solver uses the Jacobian ∂f/∂y (the implicit and Rosenbrock families): the only
    /// schemes a Jacobian method other than `auto` may be given to. Derived from the family.
    pub const fn uses_jacobian(&self) -> bool {
        matches!(self.family, Family::ImplicitRungeKutta | Family::Rosenbrock)
    }

    /// The scheme value (its coefficients are the scheme file's own storage).
    pub fn scheme(&self) -> Scheme {
        (self.build)()
    }
}

/// Every built-in scheme, in the order `stepwise list` shows them.
pub const REGISTRY: &[SchemeInfo] = &[
    euler::INFO,
    midpoint::INFO,
    heun::INFO,
    ralston::INFO,
    rk3::INFO,
    rk4::INFO,
    rk38::INFO,
    verlet::INFO,
    velocity_verlet::INFO,
    leapfrog::INFO,
    symplectic_euler::INFO,
    yoshida4::INFO,
    implicit_euler::INFO,
    linear_implicit_euler::INFO,
    implicit_midpoint::INFO,
    trapezoid::INFO,
    bs3::INFO,
    dopri5::INFO,
    tsit5::INFO,
    dop853::INFO,
    vern7::INFO,
    rodas4::INFO,
    radau5::INFO,
];

/// Every built-in scheme's entry (the same table as [`REGISTRY`]).
pub fn registry() -> &'static [SchemeInfo] {
    REGISTRY
}

/// The entry named `name`, if there is one.
pub fn find(name: &str) -> Option<&'static SchemeInfo> {
    REGISTRY.iter().find(|i| i.name == name)
}

/// The entries with an error estimate, in registry order.
pub fn adaptive() -> impl Iterator<Item = &'static SchemeInfo> {
    REGISTRY.iter().filter(|i| i.adaptive)
}

/// The entries whose solvers use a Jacobian, in registry order.
pub fn using_jacobian() -> impl Iterator<Item = &'static SchemeInfo> {
    REGISTRY.iter().filter(|i| i.uses_jacobian())
}

/// Which names a derived list holds.
#[derive(Clone, Copy)]
enum Select {
    All,
    Adaptive,
    Embedded,
}

const fn selected(i: &SchemeInfo, s: Select) -> bool {
    match s {
        Select::All => true,
        Select::Adaptive => i.adaptive,
        Select::Embedded => i.adaptive && matches!(i.family, Family::ExplicitRungeKutta),
    }
}

const fn count(s: Select) -> usize {
    let (mut i, mut n) = (0, 0);
    while i < REGISTRY.len() {
        if selected(&REGISTRY[i], s) {
            n += 1;
        }
        i += 1;
    }
    n
}

const fn names<const N: usize>(s: Select) -> [&'static str; N] {
    let mut out = [""; N];
    let (mut i, mut n) = (0, 0);
    while i < REGISTRY.len() {
        if selected(&REGISTRY[i], s) {
            out[n] = REGISTRY[i].name;
            n += 1;
        }
        i += 1;
    }
    out
}

/// Every name, in registry order (behind [`NAMES`](super::NAMES)).
pub(super) const ALL_NAMES: [&str; count(Select::All)] = names(Select::All);
/// The adaptive schemes' names (behind [`ADAPTIVE_NAMES`](super::ADAPTIVE_NAMES)).
pub(super) const ADAPTIVE: [&str; count(Select::Adaptive)] = names(Select::Adaptive);
/// The embedded explicit pairs' names (behind [`EMBEDDED_NAMES`](super::EMBEDDED_NAMES)).
pub(super) const EMBEDDED: [&str; count(Select::Embedded)] = names(Select::Embedded);

/// Slices that are the same storage (or both empty: nothing to differ in).
fn same(x: &[f64], y: &[f64]) -> bool {
    std::ptr::eq(x, y) || (x.is_empty() && y.is_empty())
}

/// `t` still has the storage and shape of the built-in tableau `c`.
fn same_butcher(t: &ButcherTableau, c: &ButcherTableau) -> bool {
    t.stages == c.stages && same(&t.a, &c.a) && same(&t.b, &c.b) && same(&t.c, &c.c)
}

fn same_dense(x: &ContinuousExtension, y: &ContinuousExtension) -> bool {
    let form = match (x.form, y.form) {
        (DenseForm::Hairer { d: a }, DenseForm::Hairer { d: b }) => same(a, b),
        (DenseForm::Monomial { r: a, degree: p }, DenseForm::Monomial { r: b, degree: q }) => {
            p == q && same(a, b)
        }
        _ => false,
    };
    form && x.order == y.order && same(x.extra_c, y.extra_c) && same(x.extra_a, y.extra_a)
}

/// `e` still has the storage of the built-in pair `c` in everything its solver derives from (all but the
/// name, the claimed order and the controller constants).
fn same_pair(e: &EmbeddedTableau, c: &EmbeddedTableau) -> bool {
    let error = match (e.error, c.error) {
        (ErrorEstimate::Difference, ErrorEstimate::Difference) => true,
        (
            ErrorEstimate::Blended {
                b_tilde: a,
                order: p,
            },
            ErrorEstimate::Blended {
                b_tilde: b,
                order: q,
            },
        ) => p == q && same(a, b),
        _ => false,
    };
    same_butcher(&e.method, &c.method)
        && same(&e.b_hat, &c.b_hat)
        && e.embedded_order == c.embedded_order
        && e.fsal == c.fsal
        && error
        && same_dense(&e.dense, &c.dense)
}

/// The entry of the built-in Runge–Kutta tableau `t` was taken from (a scheme's `TABLEAU`, or a pair's
/// `method`), while its coefficients are still that built-in's storage; `None` for user tableaux and
/// changed clones.
pub(crate) fn tableau_origin(t: &ButcherTableau) -> Option<&'static SchemeInfo> {
    let info = t.origin?.downcast_ref::<SchemeInfo>()?;
    let same = match (info.build)() {
        Scheme::ExplicitRk(c) | Scheme::Implicit(c) => same_butcher(t, &c),
        Scheme::Embedded(c) => same_butcher(t, &c.method),
        _ => false,
    };
    same.then_some(info)
}

/// The entry of the built-in pair `e` was taken from, while everything its solver derives from is still
/// that pair's storage; `None` for user pairs and changed clones.
pub(crate) fn pair_origin(e: &EmbeddedTableau) -> Option<&'static SchemeInfo> {
    let info = e.method.origin?.downcast_ref::<SchemeInfo>()?;
    let Scheme::Embedded(c) = (info.build)() else {
        return None;
    };
    same_pair(e, &c).then_some(info)
}

/// The fast-path tag of the built-in Runge–Kutta tableau `t` (see [`tableau_origin`]).
pub(crate) fn tableau_fast_path(t: &ButcherTableau) -> Option<FastPath> {
    tableau_origin(t)?.fast
}

/// The coefficients of a scheme whose step is a fixed per-element map (see [`Scheme::step_coefficients`]):
/// what a caller that runs the arithmetic itself (the particle crate's fused kernel) needs, without
/// matching on [`Scheme`] variants.
#[derive(Debug, Clone, Copy)]
pub enum StepCoefficients<'a> {
    /// A kick–drift splitting: `v += bᵢ h a(p)` for each kick bᵢ, `p += aᵢ h v` for each drift aᵢ,
    /// interleaved kick first.
    Splitting {
        /// Kebab-case name.
        name: &'a str,
        /// Kick coefficients bᵢ.
        kicks: &'a [f64],
        /// Drift coefficients aᵢ.
        drifts: &'a [f64],
    },
    /// A Runge–Kutta tableau run at fixed steps (its a, b, c; it may still be implicit: check
    /// [`ButcherTableau::is_explicit`]).
    RungeKutta(&'a ButcherTableau),
}

impl Scheme {
    /// A built-in scheme by its kebab-case name; `InvalidInput` (naming [`Param::Scheme`]) listing the
    /// known names otherwise.
    pub fn by_name(name: &str) -> Result<Scheme> {
        match find(name) {
            Some(info) => Ok(info.scheme()),
            None => Err(Error::invalid_param(
                Param::Scheme,
                format!(
                    "unknown scheme '{name}'; known schemes: {}",
                    super::NAMES.join(", ")
                ),
            )),
        }
    }

    /// Every built-in scheme, in registry order.
    pub fn all() -> Vec<Scheme> {
        REGISTRY.iter().map(SchemeInfo::scheme).collect()
    }

    /// The registry entry this value was taken from, while it is unchanged (`None` for user schemes and
    /// for clones whose coefficients were changed).
    pub fn info(&self) -> Option<&'static SchemeInfo> {
        let unit = |i: &'static SchemeInfo| Some(i);
        match self {
            Scheme::ExplicitRk(t) => {
                tableau_origin(t).filter(|i| i.family == Family::ExplicitRungeKutta && !i.adaptive)
            }
            Scheme::Implicit(t) => {
                tableau_origin(t).filter(|i| i.family == Family::ImplicitRungeKutta)
            }
            Scheme::Embedded(e) => pair_origin(e),
            Scheme::Verlet => unit(&verlet::INFO),
            Scheme::VelocityVerlet => unit(&velocity_verlet::INFO),
            Scheme::LinearImplicitEuler => unit(&linear_implicit_euler::INFO),
            Scheme::Radau5 => unit(&radau5::INFO),
            // Splittings and Rosenbrock tableaux are plain `Copy` data without a mark: the entry whose value
            // has the same storage.
            Scheme::Splitting(s) => REGISTRY.iter().find(|i| match (i.build)() {
                Scheme::Splitting(c) => {
                    s.name == c.name
                        && s.order == c.order
                        && same(s.kicks, c.kicks)
                        && same(s.drifts, c.drifts)
                }
                _ => false,
            }),
            Scheme::Rosenbrock(r) => REGISTRY.iter().find(|i| match (i.build)() {
                Scheme::Rosenbrock(c) => {
                    r.name == c.name
                        && (r.order, r.embedded_order, r.stages)
                            == (c.order, c.embedded_order, c.stages)
                        && r.gamma.to_bits() == c.gamma.to_bits()
                        && same(r.a, c.a)
                        && same(r.c, c.c)
                        && same(r.nodes, c.nodes)
                        && same(r.d, c.d)
                        && same(r.m, c.m)
                        && same(r.m_hat, c.m_hat)
                        && match (r.dense, c.dense) {
                            (Some(x), Some(y)) => same(x, y),
                            (x, y) => x.is_none() && y.is_none(),
                        }
                }
                _ => false,
            }),
        }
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
            Scheme::Radau5 => radau5::INFO.name,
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
            Scheme::Radau5 => radau5::INFO.order,
        }
    }

    /// The family (and so which problems it accepts).
    pub fn family(&self) -> Family {
        match self {
            Scheme::ExplicitRk(_) | Scheme::Embedded(_) => Family::ExplicitRungeKutta,
            Scheme::Implicit(_) | Scheme::Radau5 => Family::ImplicitRungeKutta,
            Scheme::LinearImplicitEuler | Scheme::Rosenbrock(_) => Family::Rosenbrock,
            Scheme::Verlet | Scheme::VelocityVerlet | Scheme::Splitting(_) => Family::Verlet,
        }
    }

    /// `true` for implicit schemes (they solve linear systems with the Jacobian every step).
    pub fn is_implicit(&self) -> bool {
        matches!(
            self.family(),
            Family::ImplicitRungeKutta | Family::Rosenbrock
        )
    }

    /// `true` when the solver uses the Jacobian ∂f/∂y, so a Jacobian method may be chosen (the implicit
    /// and Rosenbrock schemes: [`is_implicit`](Scheme::is_implicit)).
    pub fn uses_jacobian(&self) -> bool {
        self.is_implicit()
    }

    /// `true` when the step is elementwise in the state, with no norm over all components (explicit
    /// Runge–Kutta at fixed steps and the Verlet family): padding the state with inert components then
    /// changes no bit of the others.
    pub fn is_elementwise(&self) -> bool {
        matches!(
            self,
            Scheme::ExplicitRk(_) | Scheme::Verlet | Scheme::VelocityVerlet | Scheme::Splitting(_)
        )
    }

    /// The coefficients of the scheme's step map, for the schemes whose step is one fixed map over each
    /// element of the state ([`is_elementwise`](Scheme::is_elementwise)) given by coefficients alone: the
    /// kick–drift splittings and the explicit Runge–Kutta tableaux. `None` for Störmer and velocity Verlet
    /// (their solvers carry an acceleration between steps) and every other family.
    pub fn step_coefficients(&self) -> Option<StepCoefficients<'_>> {
        match self {
            Scheme::Splitting(s) => Some(StepCoefficients::Splitting {
                name: s.name,
                kicks: s.kicks,
                drifts: s.drifts,
            }),
            Scheme::ExplicitRk(t) => Some(StepCoefficients::RungeKutta(t)),
            _ => None,
        }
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

    /// The embedded pair, for schemes with an error estimate (`None` otherwise).
    pub fn embedded(&self) -> Option<&EmbeddedTableau> {
        match self {
            Scheme::Embedded(t) => Some(t),
            _ => None,
        }
    }

    /// `true` when the scheme can adapt its step (it has an error estimate).
    pub fn is_adaptive(&self) -> bool {
        matches!(
            self,
            Scheme::Embedded(_) | Scheme::Rosenbrock(_) | Scheme::Radau5
        )
    }

    /// The Runge–Kutta tableau whose stability function R(z) is the scheme's, where the scheme has one
    /// as a scalar function of z = hλ: explicit and implicit Runge–Kutta tableaux, the linearly implicit
    /// Euler method (its step on y' = λy is backward Euler's), Rosenbrock methods (the tableau (α + Γ, b))
    /// and Radau IIA. `None` for the Verlet family and for embedded pairs (their main method is
    /// [`EmbeddedTableau::method`]).
    pub(crate) fn stability_tableau(&self) -> Option<ButcherTableau> {
        Some(match self {
            Scheme::ExplicitRk(t) | Scheme::Implicit(t) => t.clone(),
            // On y' = λy the single linear solve is exact: the step is backward Euler's.
            Scheme::LinearImplicitEuler => linear_implicit_euler::STABILITY_TABLEAU.clone(),
            // A Rosenbrock method's R(z) is that of the Runge–Kutta tableau (α + Γ, b).
            Scheme::Rosenbrock(r) => r.stability_tableau().ok()?,
            Scheme::Radau5 => radau5::tableau(),
            Scheme::Verlet
            | Scheme::VelocityVerlet
            | Scheme::Splitting(_)
            | Scheme::Embedded(_) => return None,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_name_round_trips_and_the_lists_follow_the_table() {
        assert_eq!(super::super::NAMES.len(), REGISTRY.len());
        for (info, &name) in REGISTRY.iter().zip(super::super::NAMES) {
            assert_eq!(info.name, name);
            let s = Scheme::by_name(name).unwrap();
            assert_eq!(s.name(), name);
            assert_eq!(
                s.info().map(|i| i.name),
                Some(name),
                "{name} knows its entry"
            );
            assert_eq!(s.order(), info.order, "{name}");
            assert_eq!(s.family(), info.family, "{name}");
            assert_eq!(s.is_adaptive(), info.adaptive, "{name}");
            assert_eq!(s.uses_jacobian(), info.uses_jacobian(), "{name}");
            assert_eq!(s.is_symplectic(), info.symplectic, "{name}");
            assert!(!info.summary.is_empty() && !info.summary.contains('\n'));
        }
        let adaptive: Vec<&str> = adaptive().map(|i| i.name).collect();
        assert_eq!(adaptive, super::super::ADAPTIVE_NAMES);
        let embedded: Vec<&str> = REGISTRY
            .iter()
            .filter(|i| Scheme::by_name(i.name).unwrap().embedded().is_some())
            .map(|i| i.name)
            .collect();
        assert_eq!(embedded, super::super::EMBEDDED_NAMES);
        let e = Scheme::by_name("rk5").unwrap_err();
        assert_eq!(e.param(), Some(Param::Scheme));
        assert!(
            e.to_string().contains(&super::super::NAMES.join(", ")),
            "{e}"
        );
    }

    #[test]
    fn a_changed_clone_is_no_longer_the_built_in() {
        let mut t = rk4::TABLEAU;
        assert_eq!(tableau_fast_path(&t), Some(FastPath::Rk4));
        t.name = "renamed".into();
        assert_eq!(
            tableau_fast_path(&t),
            Some(FastPath::Rk4),
            "a name is no coefficient"
        );
        t.b = vec![0.25; 4].into();
        assert_eq!(tableau_fast_path(&t), None);
        // Equal values in other storage are a user tableau too.
        let u = ButcherTableau::new(
            "rk4",
            4,
            rk4::TABLEAU.a.chunks(4).map(<[f64]>::to_vec).collect(),
            rk4::TABLEAU.b.to_vec(),
            rk4::TABLEAU.c.to_vec(),
        )
        .unwrap();
        assert_eq!(u, rk4::TABLEAU);
        assert_eq!(tableau_fast_path(&u), None);
        // A pair's method alone is not the pair; an embedded solution with b̂ as b is neither.
        assert!(tableau_origin(&dopri5::TABLEAU.method).is_some());
        assert!(Scheme::ExplicitRk(dopri5::TABLEAU.method).info().is_none());
        assert!(tableau_origin(&dopri5::TABLEAU.embedded_method()).is_none());
        let mut p = dop853::TABLEAU;
        assert_eq!(pair_origin(&p).map(|i| i.name), Some("dop853"));
        p.controller = crate::controller::ControllerParams::DOPRI5;
        assert!(
            pair_origin(&p).is_some(),
            "the controller is not part of the pair's data"
        );
        p.b_hat = dopri5::TABLEAU.b_hat.clone();
        assert!(pair_origin(&p).is_none());
        let mut p = dopri5::TABLEAU;
        p.fsal = false;
        assert!(pair_origin(&p).is_none());
        let mut y = yoshida4::YOSHIDA4;
        assert!(Scheme::Splitting(y).info().is_some());
        y.kicks = leapfrog::LEAPFROG.kicks;
        assert!(Scheme::Splitting(y).info().is_none());
    }

    /// Every state of 100 fixed steps of `t` on the Kepler problem, as bits.
    fn fixed_bits(t: &ButcherTableau) -> Vec<u64> {
        use crate::solver::{ExplicitRk, Method, Stepper};
        type P = crate::zoo::Kepler;
        let p = P { e: 0.5 };
        let y0 = [0.5, 0.0, 0.0, 3f64.sqrt()];
        let mut s = ExplicitRk::new(t.clone(), 4).unwrap();
        Method::<P>::reset(&mut s, &p, 0.0, &y0).unwrap();
        (0..100)
            .flat_map(|_| {
                s.step(&p, 0.01).unwrap();
                Method::<P>::y(&s)
                    .iter()
                    .map(|x| x.to_bits())
                    .collect::<Vec<_>>()
            })
            .collect()
    }

    /// A tableau with the values of `t`, built as a user would (own storage, no mark).
    fn user_copy(t: &ButcherTableau) -> ButcherTableau {
        let rows = t.a.chunks(t.stages).map(<[f64]>::to_vec).collect();
        ButcherTableau::new(
            t.name.to_string(),
            t.order,
            rows,
            t.b.to_vec(),
            t.c.to_vec(),
        )
        .unwrap()
    }

    #[test]
    fn a_changed_explicit_clone_runs_the_generic_step_with_its_own_coefficients() {
        // RK4 with the 3/8 rule's weights: a different (consistent) method. Were the specialised step for
        // RK4's constants taken, the states would be RK4's.
        let mut t = rk4::TABLEAU;
        t.b = vec![0.125, 0.375, 0.375, 0.125].into();
        assert_eq!(tableau_fast_path(&t), None);
        let changed = fixed_bits(&t);
        assert_ne!(changed, fixed_bits(&rk4::TABLEAU));
        assert_eq!(
            changed,
            fixed_bits(&user_copy(&t)),
            "the generic loop's result"
        );
        // The registry's RK4 and a user copy of it agree bit for bit (specialised and generic step).
        assert_eq!(
            fixed_bits(&rk4::TABLEAU),
            fixed_bits(&user_copy(&rk4::TABLEAU))
        );
    }

    /// Every accepted state and the counts of an adaptive DOP853-like run on Arenstorf's orbit.
    fn adaptive_bits(e: &EmbeddedTableau) -> (Vec<u64>, crate::Stats, Option<f64>) {
        use crate::controller::{Tolerance, Tolerances};
        use crate::solver::{AdaptiveRk, AdaptiveStepper, Attempt, Method};
        type P = crate::zoo::Arenstorf;
        let p = P::HAIRER;
        let tol = Tolerances {
            rtol: Tolerance::Scalar(1e-7),
            atol: Tolerance::Scalar(1e-7),
        };
        let t_end = crate::zoo::Arenstorf::PERIOD;
        let mut s = AdaptiveRk::new(e.clone(), 4).unwrap();
        Method::reset(&mut s, &p, 0.0, &crate::zoo::Arenstorf::Y0).unwrap();
        let mut h = s.initial_step(&p, &tol, t_end);
        let mut bits = Vec::new();
        while Method::<P>::t(&s) < t_end {
            h = h.min(t_end - Method::<P>::t(&s));
            h = match s.attempt(&p, h, &tol, t_end).unwrap() {
                Attempt::Accepted { h_next, .. } | Attempt::Rejected { h_next, .. } => h_next,
            };
            bits.extend(Method::<P>::y(&s).iter().map(|x| x.to_bits()));
        }
        (bits, *Method::<P>::stats(&s), s.stiffness_bound())
    }

    /// A pair with the values of `e`, built as a user would (own storage, no mark).
    fn user_pair(e: &EmbeddedTableau) -> EmbeddedTableau {
        EmbeddedTableau {
            method: user_copy(&e.method),
            b_hat: e.b_hat.to_vec().into(),
            ..e.clone()
        }
    }

    #[test]
    fn a_changed_pair_clone_runs_the_generic_loop_without_the_built_ins_data() {
        let original = adaptive_bits(&dop853::TABLEAU);
        assert_eq!(original.2, Some(6.1));
        // DOP853 with the 5th-order weights as b: a different (consistent, 5th-order) propagation.
        let mut e = dop853::TABLEAU;
        e.method.b = e.b_hat.clone();
        assert!(pair_origin(&e).is_none());
        let changed = adaptive_bits(&e);
        assert_ne!(changed.0, original.0);
        assert_eq!(
            changed.2, None,
            "no built-in stiffness bound for changed coefficients"
        );
        assert_eq!(
            changed,
            adaptive_bits(&user_pair(&e)),
            "the generic loop's result"
        );
        // Equal values in the user's own storage: the generic loop, bit for bit the specialised one.
        let copy = adaptive_bits(&user_pair(&dop853::TABLEAU));
        assert_eq!((&copy.0, copy.1), (&original.0, original.1));
        assert_eq!(copy.2, None);
    }
}
