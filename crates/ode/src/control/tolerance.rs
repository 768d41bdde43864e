//! Tolerances: relative and absolute, scalar or per component, and Hairer's weight of an error component.

use crate::{Error, Param, Result};

/// A tolerance: one value for every component, or one per component.
#[derive(Debug, Clone, PartialEq)]
pub enum Tolerance {
    /// The same value for every component.
    Scalar(f64),
    /// One value per component.
    PerComponent(Vec<f64>),
}

impl Tolerance {
    /// The value for component `i`.
    #[inline]
    pub fn get(&self, i: usize) -> f64 {
        match self {
            Tolerance::Scalar(x) => *x,
            Tolerance::PerComponent(v) => v[i],
        }
    }

    fn check(&self, param: Param, dim: usize) -> Result<()> {
        let what = param.name();
        let bad = |x: f64| !(x.is_finite() && x >= 0.0);
        match self {
            Tolerance::Scalar(x) if bad(*x) => Err(Error::invalid(format!(
                "{what} must be a finite number ≥ 0, got {x}"
            ))
            .with_param(param)),
            Tolerance::PerComponent(v) if v.len() != dim => Err(Error::invalid(format!(
                "{what} has {} components but the problem has dimension {dim}",
                v.len()
            ))
            .with_param(param)),
            Tolerance::PerComponent(v) => match v.iter().position(|&x| bad(x)) {
                Some(i) => Err(Error::invalid(format!(
                    "component {i} of {what} must be a finite number ≥ 0, got {}",
                    v[i]
                ))
                .with_param(param)),
                None => Ok(()),
            },
            Tolerance::Scalar(_) => Ok(()),
        }
    }
}

impl From<f64> for Tolerance {
    fn from(x: f64) -> Self {
        Tolerance::Scalar(x)
    }
}

impl From<Vec<f64>> for Tolerance {
    fn from(v: Vec<f64>) -> Self {
        Tolerance::PerComponent(v)
    }
}

/// Relative and absolute tolerances: component i of an error estimate e is measured against
/// skᵢ = atolᵢ + rtolᵢ · max(|yᵢ|, |y₁ᵢ|) (start and end of the step), and the step is accepted when the
/// weighted RMS norm √(Σ (eᵢ/skᵢ)² / n) is at most 1 (Hairer's norm, dopri5.f with ITOL = 0 or 1).
#[derive(Debug, Clone, PartialEq)]
pub struct Tolerances {
    /// Relative tolerance.
    pub rtol: Tolerance,
    /// Absolute tolerance.
    pub atol: Tolerance,
}

impl Tolerances {
    /// Checks that every tolerance is finite and ≥ 0, that per-component ones have `dim` entries, and that
    /// no component has both tolerances zero.
    pub fn validate(&self, dim: usize) -> Result<()> {
        self.rtol.check(Param::Rtol, dim)?;
        self.atol.check(Param::Atol, dim)?;
        if let Some(i) = (0..dim).find(|&i| self.rtol.get(i) == 0.0 && self.atol.get(i) == 0.0) {
            return Err(Error::invalid(format!(
                "rtol and atol are both 0 for component {i}: no error would ever be small enough"
            ))
            .with_param(Param::Atol));
        }
        Ok(())
    }

    /// (rtol, atol) when both are scalars: the solvers' fast path, without a per-component match.
    #[inline]
    pub fn scalars(&self) -> Option<(f64, f64)> {
        match (&self.rtol, &self.atol) {
            (Tolerance::Scalar(r), Tolerance::Scalar(a)) => Some((*r, *a)),
            _ => None,
        }
    }

    /// skᵢ for component i with start value `y` and end value `y1`.
    #[inline]
    pub fn scale(&self, i: usize, y: f64, y1: f64) -> f64 {
        scale(self.rtol.get(i), self.atol.get(i), y, y1)
    }
}

/// Hairer's weight atol + rtol·max(|y|, |y₁|) of one component (the solvers' scalar-tolerance fast path, and
/// [`Tolerances::scale`]).
#[inline(always)]
pub(crate) fn scale(rtol: f64, atol: f64, y: f64, y1: f64) -> f64 {
    atol + rtol * y.abs().max(y1.abs())
}
