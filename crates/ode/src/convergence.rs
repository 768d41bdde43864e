//! The convergence harness: global errors over a halving sequence of steps and the fitted observed order.

use crate::integrate::{FixedOptions, integrate_fixed};
use crate::schemes::Scheme;
use crate::{Error, Problem, Result};

/// One level of a convergence study.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ConvergencePoint {
    /// Step size.
    pub h: f64,
    /// Steps taken.
    pub steps: u64,
    /// RHS (or acceleration) evaluations.
    pub rhs_evals: u64,
    /// Global error at t_end in the max norm, ‖y_h(t_end) − y(t_end)‖∞.
    pub error: f64,
    /// Whether this level lies in the asymptotic window and entered the fit.
    pub used: bool,
}

/// Result of [`convergence_study`]: the levels, the fit window and the observed order.
#[derive(Debug, Clone, PartialEq)]
pub struct ConvergenceStudy {
    /// Scheme name.
    pub scheme: String,
    /// The scheme's theoretical order.
    pub expected_order: u32,
    /// One entry per level, largest h first.
    pub points: Vec<ConvergencePoint>,
    /// Least-squares slope of log(error) against log(h) over the used levels; `None` if fewer than three
    /// levels lie in the window.
    pub observed_order: Option<f64>,
    /// Intercept of the fit (log₁₀ of the error constant), for drawing the fitted line.
    pub log10_constant: Option<f64>,
    /// Lower edge of the window: 1e3·ε·max|y| (below it rounding dominates).
    pub window_lo: f64,
    /// Upper edge of the window: 1e-3 (above it the error is not yet asymptotic).
    pub window_hi: f64,
}

/// Upper edge of the asymptotic window.
pub const WINDOW_HI: f64 = 1e-3;

/// Least-squares slope and intercept of y against x.
pub fn fit_line(x: &[f64], y: &[f64]) -> Option<(f64, f64)> {
    let n = x.len();
    if n < 2 || n != y.len() {
        return None;
    }
    let mx = x.iter().sum::<f64>() / n as f64;
    let my = y.iter().sum::<f64>() / n as f64;
    let sxx: f64 = x.iter().map(|a| (a - mx) * (a - mx)).sum();
    if sxx == 0.0 {
        return None;
    }
    let sxy: f64 = x.iter().zip(y).map(|(a, b)| (a - mx) * (b - my)).sum();
    let slope = sxy / sxx;
    Some((slope, my - slope * mx))
}

/// Integrates `problem` from (t0, y0) to t_end with `scheme` at h = h_max, h_max/2, …, `levels` times,
/// measures the error against `reference` (the solution at t_end) and fits the observed order over the
/// levels whose error lies in [1e3·ε·max|y|, 1e-3] (at least three are needed).
pub fn convergence_study<P: Problem + ?Sized>(
    problem: &P,
    scheme: &Scheme,
    t0: f64,
    y0: &[f64],
    t_end: f64,
    reference: &[f64],
    h_max: f64,
    levels: usize,
) -> Result<ConvergenceStudy> {
    if reference.len() != problem.dim() {
        return Err(Error::invalid(format!(
            "the reference solution has {} components but the problem has dimension {}",
            reference.len(),
            problem.dim()
        ))
        .with_param(crate::Param::Reference));
    }
    if levels == 0 || levels > 40 {
        return Err(
            Error::invalid(format!("levels must be between 1 and 40, got {levels}"))
                .with_param(crate::Param::Levels),
        );
    }
    let ymax = reference.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let window_lo = 1e3 * f64::EPSILON * ymax.max(f64::MIN_POSITIVE);
    let mut stepper = scheme.solver(problem, t0, y0)?;
    let mut points = Vec::with_capacity(levels);
    let mut h = h_max;
    for _ in 0..levels {
        let opts = FixedOptions::new(h, t_end)?;
        stepper.reset(problem, t0, y0)?;
        let stats = integrate_fixed(problem, stepper.as_mut(), &opts, |_, _| {})?;
        let error = stepper
            .y()
            .iter()
            .zip(reference)
            .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
        points.push(ConvergencePoint {
            h,
            steps: stats.steps,
            rhs_evals: stats.rhs_evals,
            error,
            used: error.is_finite() && error >= window_lo && error <= WINDOW_HI,
        });
        h *= 0.5;
    }
    let (lx, ly): (Vec<f64>, Vec<f64>) = points
        .iter()
        .filter(|p| p.used)
        .map(|p| (p.h.log10(), p.error.log10()))
        .unzip();
    let fit = if lx.len() >= 3 {
        fit_line(&lx, &ly)
    } else {
        None
    };
    Ok(ConvergenceStudy {
        scheme: scheme.name().to_string(),
        expected_order: scheme.order(),
        points,
        observed_order: fit.map(|f| f.0),
        log10_constant: fit.map(|f| f.1),
        window_lo,
        window_hi: WINDOW_HI,
    })
}
