//! Hairer's initial step guess (HINIT), the one the embedded pairs, the Rosenbrock methods and Radau IIA
//! use when the caller gives no first step.

use super::RmsNorm;
use crate::Problem;
use crate::control::Tolerances;

/// Hairer's HINIT (dopri5.f / dop853.f), forward in time, from (t, y) with f0 = f(t, y) already known: one evaluation of f at an explicit Euler step of the first
/// guess (into `f1`, with `ytmp` as scratch; the caller counts it). `iord` is the order whose step the
/// second guess (0.01/max(‖f′‖, ‖f‖))^(1/iord) models. Sums of squares, not RMS, as in Hairer's code.
pub(crate) fn hairer_initial_step<P: Problem + ?Sized>(
    problem: &P,
    tol: &Tolerances,
    h_max: f64,
    iord: f64,
    (t, y, f0): (f64, &[f64], &[f64]),
    ytmp: &mut [f64],
    f1: &mut [f64],
) -> f64 {
    let n = y.len();
    let (mut dnf, mut dny) = (RmsNorm::new(), RmsNorm::new());
    for i in 0..n {
        let sk = tol.atol.get(i) + tol.rtol.get(i) * y[i].abs();
        dnf.add(f0[i], sk);
        dny.add(y[i], sk);
    }
    let (dnf, dny) = (dnf.sum(), dny.sum());
    let mut h = if dnf <= 1e-10 || dny <= 1e-10 {
        1e-6
    } else {
        (dny / dnf).sqrt() * 0.01
    };
    h = h.min(h_max);
    for i in 0..n {
        ytmp[i] = y[i] + h * f0[i];
    }
    problem.rhs(t + h, ytmp, f1);
    let mut der2 = RmsNorm::new();
    for i in 0..n {
        let sk = tol.atol.get(i) + tol.rtol.get(i) * y[i].abs();
        der2.add(f1[i] - f0[i], sk);
    }
    let der2 = der2.sum().sqrt() / h;
    let der12 = der2.abs().max(dnf.sqrt());
    let h1 = if der12 <= 1e-15 {
        (h.abs() * 1e-3).max(1e-6)
    } else {
        (0.01 / der12).powf(1.0 / iord)
    };
    let h = (100.0 * h.abs()).min(h1).min(h_max);
    if h.is_finite() && h > 0.0 { h } else { 1e-6 }
}
