//! Butcher tableaux: the coefficients that define a Runge–Kutta method.

use crate::{Error, Result};
use std::borrow::Cow;

/// A Runge–Kutta method's coefficients: `a` (s×s, row-major), weights `b`, nodes `c`, optionally an embedded
/// weight vector `b_hat` (for adaptive pairs, a later issue).
///
/// The built-in tableaux are `const` values with a citation (see [`crate::schemes`]); a user builds their own
/// with [`ButcherTableau::new`], which checks consistency.
///
/// A built-in tableau also carries, privately, the registry entry it was taken from: the solvers trust it
/// (to take the built-in's specialised step, shared data or stiffness bound) only while `a`, `b` and `c` are
/// still the scheme file's own static storage, so a clone whose coefficients were changed runs the generic
/// loop ([`crate::schemes::registry`]). Equality and `Debug` ignore it: they are about the coefficients.
#[derive(Clone)]
pub struct ButcherTableau {
    /// Kebab-case name, e.g. `"rk4"`.
    pub name: Cow<'static, str>,
    /// Classical order of the method.
    pub order: u32,
    /// Number of stages s.
    pub stages: usize,
    /// Stage coefficients aᵢⱼ, row-major, s×s.
    pub a: Cow<'static, [f64]>,
    /// Weights bᵢ.
    pub b: Cow<'static, [f64]>,
    /// Nodes cᵢ.
    pub c: Cow<'static, [f64]>,
    /// The registry entry of the built-in these coefficients were taken from (see the type's docs).
    /// Type-erased so that the coefficients layer does not import the registry that reads it
    /// (`schemes::registry` downcasts it to its `SchemeInfo`).
    pub(crate) origin: Option<&'static (dyn std::any::Any + Send + Sync)>,
}

impl PartialEq for ButcherTableau {
    fn eq(&self, other: &Self) -> bool {
        self.name == other.name
            && self.order == other.order
            && self.stages == other.stages
            && self.a == other.a
            && self.b == other.b
            && self.c == other.c
    }
}

impl std::fmt::Debug for ButcherTableau {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ButcherTableau")
            .field("name", &self.name)
            .field("order", &self.order)
            .field("stages", &self.stages)
            .field("a", &self.a)
            .field("b", &self.b)
            .field("c", &self.c)
            .finish()
    }
}

/// Tolerance of the consistency checks: the built-in coefficients are exact to rounding.
const CONSISTENCY_TOL: f64 = 1e-14;

impl ButcherTableau {
    /// A built-in tableau from static coefficient slices (used for the cited constants).
    pub const fn from_static(
        name: &'static str,
        order: u32,
        stages: usize,
        a: &'static [f64],
        b: &'static [f64],
        c: &'static [f64],
    ) -> Self {
        Self {
            name: Cow::Borrowed(name),
            order,
            stages,
            a: Cow::Borrowed(a),
            b: Cow::Borrowed(b),
            c: Cow::Borrowed(c),
            origin: None,
        }
    }

    /// The same tableau marked as the built-in `info` describes (the scheme files' `TABLEAU`s).
    pub(crate) const fn built_in(
        mut self,
        info: &'static (dyn std::any::Any + Send + Sync),
    ) -> Self {
        self.origin = Some(info);
        self
    }

    /// A user tableau; fails with [`Error::InvalidInput`] when the sizes disagree, a coefficient is not
    /// finite, or the tableau is inconsistent (cᵢ ≠ Σⱼ aᵢⱼ or Σ bᵢ ≠ 1).
    pub fn new(
        name: impl Into<String>,
        order: u32,
        a: Vec<Vec<f64>>,
        b: Vec<f64>,
        c: Vec<f64>,
    ) -> Result<Self> {
        let s = b.len();
        if s == 0 {
            return Err(Error::invalid("a Butcher tableau needs at least one stage")
                .with_param(crate::Param::Tableau));
        }
        if a.len() != s || a.iter().any(|row| row.len() != s) || c.len() != s {
            return Err(Error::invalid(format!(
                "Butcher tableau sizes disagree: b has {s} entries, so A must be {s}x{s} and c must have {s}"
            )).with_param(crate::Param::Tableau));
        }
        let t = Self {
            name: Cow::Owned(name.into()),
            order,
            stages: s,
            a: Cow::Owned(a.into_iter().flatten().collect()),
            b: Cow::Owned(b),
            c: Cow::Owned(c),
            origin: None,
        };
        t.check()?;
        Ok(t)
    }

    /// Coefficient aᵢⱼ.
    #[inline]
    pub fn a(&self, i: usize, j: usize) -> f64 {
        self.a[i * self.stages + j]
    }

    /// `true` when A is strictly lower triangular (each stage uses only earlier ones).
    pub fn is_explicit(&self) -> bool {
        (0..self.stages).all(|i| (i..self.stages).all(|j| self.a(i, j) == 0.0))
    }

    /// Checks the row-sum condition cᵢ = Σⱼ aᵢⱼ and Σ bᵢ = 1, and that every coefficient is finite.
    pub fn check(&self) -> Result<()> {
        let all = self.a.iter().chain(self.b.iter()).chain(self.c.iter());
        if all.into_iter().any(|x| !x.is_finite()) {
            return Err(Error::invalid(format!(
                "tableau {}: a coefficient is not finite",
                self.name
            ))
            .with_param(crate::Param::Tableau));
        }
        for i in 0..self.stages {
            let row: f64 = (0..self.stages).map(|j| self.a(i, j)).sum();
            if (row - self.c[i]).abs() > CONSISTENCY_TOL * (1.0 + self.c[i].abs()) {
                return Err(Error::invalid(format!(
                    "tableau {}: row {i} of A sums to {row} but c[{i}] = {}",
                    self.name, self.c[i]
                ))
                .with_param(crate::Param::Tableau));
            }
        }
        let sb: f64 = self.b.iter().sum();
        if (sb - 1.0).abs() > CONSISTENCY_TOL {
            return Err(Error::invalid(format!(
                "tableau {}: the weights b sum to {sb}, not 1",
                self.name
            ))
            .with_param(crate::Param::Tableau));
        }
        Ok(())
    }

    /// Residuals of the order conditions up to order 4 that the method claims, for tests: each entry is
    /// (condition, residual). Conditions above the claimed order are omitted.
    pub fn order_condition_residuals(&self) -> Vec<(&'static str, f64)> {
        let s = self.stages;
        let b = &self.b;
        let c = &self.c;
        let ac: Vec<f64> = (0..s)
            .map(|i| (0..s).map(|j| self.a(i, j) * c[j]).sum())
            .collect();
        let ac2: Vec<f64> = (0..s)
            .map(|i| (0..s).map(|j| self.a(i, j) * c[j] * c[j]).sum())
            .collect();
        let aac: Vec<f64> = (0..s)
            .map(|i| (0..s).map(|j| self.a(i, j) * ac[j]).sum())
            .collect();
        let dot = |u: &dyn Fn(usize) -> f64| (0..s).map(|i| b[i] * u(i)).sum::<f64>();
        let mut r = vec![("sum b = 1", dot(&|_| 1.0) - 1.0)];
        if self.order >= 2 {
            r.push(("sum b c = 1/2", dot(&|i| c[i]) - 0.5));
        }
        if self.order >= 3 {
            r.push(("sum b c^2 = 1/3", dot(&|i| c[i] * c[i]) - 1.0 / 3.0));
            r.push(("sum b A c = 1/6", dot(&|i| ac[i]) - 1.0 / 6.0));
        }
        if self.order >= 4 {
            r.push(("sum b c^3 = 1/4", dot(&|i| c[i].powi(3)) - 0.25));
            r.push(("sum b c A c = 1/8", dot(&|i| c[i] * ac[i]) - 0.125));
            r.push(("sum b A c^2 = 1/12", dot(&|i| ac2[i]) - 1.0 / 12.0));
            r.push(("sum b A A c = 1/24", dot(&|i| aac[i]) - 1.0 / 24.0));
        }
        r
    }
}

/// A built-in explicit tableau's coefficients as constants (implemented next to its `TABLEAU`, from the
/// same arrays), for [`ExplicitRk`](crate::solver::ExplicitRk)'s specialised step on small systems.
pub(crate) trait ConstTableau {
    /// Number of stages s.
    const S: usize;
    /// The stage matrix, s × s, row-major (strictly lower triangular).
    const A: &'static [f64];
    /// The weights.
    const B: &'static [f64];
    /// The nodes.
    const C: &'static [f64];
}

/// Implements [`ConstTableau`] for a unit struct `Coefficients` from the statics `A`, `B` and `C` of an
/// s-stage built-in tableau's module (copied into constants, so the specialised step sees immediates).
macro_rules! const_tableau {
    ($s:expr) => {
        /// The coefficients above as constants, for `ExplicitRk`'s specialised step on small systems.
        pub(crate) struct Coefficients;

        impl crate::tableau::ConstTableau for Coefficients {
            const S: usize = $s;
            const A: &'static [f64] = &{ A };
            const B: &'static [f64] = &{ B };
            const C: &'static [f64] = &{ C };
        }
    };
}
pub(crate) use const_tableau;
