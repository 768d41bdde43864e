//! The three Jacobians agree: for every zoo problem with an analytic Jacobian, finite differences match it
//! to about √ε relative and dual numbers match it to rounding, at random states and times.

use proptest::prelude::*;
use stepwise_ode::jacobian::{JacobianMethod, jacobian};
use stepwise_ode::zoo;

/// Largest zoo dimension (stiff-linear has 7).
const MAX_DIM: usize = 8;

fn max_abs(v: &[f64]) -> f64 {
    v.iter().fold(0.0f64, |m, x| m.max(x.abs()))
}

/// Worst error of `approx` against `exact`, in units of `unit · (1 + ‖J‖max)`.
fn worst(exact: &[f64], approx: &[f64], unit: f64) -> f64 {
    let scale = unit * (1.0 + max_abs(exact));
    exact
        .iter()
        .zip(approx)
        .map(|(a, b)| (a - b).abs() / scale)
        .fold(0.0f64, f64::max)
}

/// Worst finite-difference error against the theory: entry (i, j) may be off by the truncation term
/// δⱼ/2·|∂²fᵢ/∂yⱼ²| (δⱼ = √ε·max(|yⱼ|, 1), the solver's increment) plus rounding of order √ε(1 + ‖J‖).
/// The curvature comes from central differences of the exact dual-number Jacobian (exact for the
/// polynomial right-hand sides, O(η²) otherwise). Returns the largest error/allowance ratio.
fn fd_excess(p: &dyn stepwise_ode::Problem, t: f64, y: &[f64], exact: &[f64], fd: &[f64]) -> f64 {
    let n = y.len();
    let sq = f64::EPSILON.sqrt();
    let floor = 20.0 * sq * (1.0 + max_abs(exact));
    let mut ratio = 0.0f64;
    for j in 0..n {
        let eta = 1e-4 * y[j].abs().max(1.0);
        let (mut yp, mut ym) = (y.to_vec(), y.to_vec());
        yp[j] += eta;
        ym[j] -= eta;
        let jp = jacobian(p, JacobianMethod::Dual, t, &yp).unwrap();
        let jm = jacobian(p, JacobianMethod::Dual, t, &ym).unwrap();
        let delta = sq * y[j].abs().max(1.0);
        for i in 0..n {
            let k = i + j * n;
            let d2 = (jp[k] - jm[k]) / (2.0 * eta);
            let allowed = 0.6 * delta * d2.abs() + floor;
            ratio = ratio.max((fd[k] - exact[k]).abs() / allowed);
        }
    }
    ratio
}

proptest! {
    #![proptest_config(stepwise_tests::proptest_config(256, "jacobian.txt"))]

    #[test]
    fn analytic_jacobians_agree_with_differences_and_dual_numbers(
        u in prop::collection::vec(-1.0f64..1.0, MAX_DIM),
        tf in 0.0f64..1.0,
    ) {
        let mut checked = 0;
        for name in zoo::NAMES {
            let e = zoo::get(name).unwrap();
            let p = e.problem.as_ref();
            // A random state around the initial one, on the scale of its components (at least 1).
            let y: Vec<f64> = e.y0.iter().zip(&u).map(|(y0, u)| y0 + 0.5 * y0.abs().max(1.0) * u).collect();
            let t = e.t0 + tf * (e.t_end - e.t0);
            let Ok(exact) = jacobian(p, JacobianMethod::Analytic, t, &y) else {
                continue; // No analytic Jacobian (kepler, arenstorf): nothing to compare against.
            };
            checked += 1;
            let fd = jacobian(p, JacobianMethod::FiniteDifference, t, &y).unwrap();
            let ad = jacobian(p, JacobianMethod::Dual, t, &y).unwrap();
            // Finite differences: truncation δ|f''|/2 plus rounding ε|f|/δ with δ = √ε·max(|yⱼ|, 1), i.e.
            // about √ε relative to the Jacobian's scale where the curvature is moderate.
            let wfd = fd_excess(p, t, &y, &exact, &fd);
            prop_assert!(wfd <= 1.0, "{}: finite differences off by {:.2} times the allowance at t = {}, y = {:?}\nexact {:?}\nfd    {:?}", name, wfd, t, y, exact, fd);
            // Dual numbers carry exact derivatives: only rounding separates them from the formula.
            let wad = worst(&exact, &ad, f64::EPSILON);
            prop_assert!(wad <= 16.0, "{}: dual numbers off by {:.1} ε·(1 + ‖J‖) at t = {}, y = {:?}\nexact {:?}\ndual  {:?}", name, wad, t, y, exact, ad);
        }
        prop_assert!(checked >= 10, "only {} zoo problems have an analytic Jacobian", checked);
    }
}

/// The measured worst agreement over a fixed sample, printed for the docs (`--nocapture`), and a check that
/// the finite-difference error is really of order √ε, not much better (which would mean the comparison is
/// vacuous, e.g. comparing a method with itself).
#[test]
fn finite_difference_error_is_of_order_sqrt_eps() {
    let mut worst_fd = 0.0f64;
    let mut worst_ad = 0.0f64;
    let mut worst_excess = 0.0f64;
    for name in [
        "robertson",
        "van-der-pol",
        "lorenz",
        "sine",
        "riccati",
        "logistic",
    ] {
        let e = zoo::get(name).unwrap();
        let p = e.problem.as_ref();
        for k in 0..20 {
            let s = f64::from(k) / 20.0;
            let y: Vec<f64> =
                e.y0.iter()
                    .enumerate()
                    .map(|(i, y0)| y0 + 0.3 * (s * 7.0 + i as f64).sin())
                    .collect();
            let t = e.t0 + s * (e.t_end - e.t0);
            let exact = jacobian(p, JacobianMethod::Analytic, t, &y).unwrap();
            let fd = jacobian(p, JacobianMethod::FiniteDifference, t, &y).unwrap();
            let ad = jacobian(p, JacobianMethod::Dual, t, &y).unwrap();
            worst_fd = worst_fd.max(worst(&exact, &fd, f64::EPSILON.sqrt()));
            worst_excess = worst_excess.max(fd_excess(p, t, &y, &exact, &fd));
            worst_ad = worst_ad.max(worst(&exact, &ad, f64::EPSILON));
        }
    }
    eprintln!(
        "worst finite-difference error: {worst_fd:.3} sqrt(eps)(1 + |J|), {worst_excess:.3} of the \
         truncation + rounding allowance; worst dual error: {worst_ad:.3} eps(1 + |J|)"
    );
    assert!(worst_fd > 1e-3, "{worst_fd}");
    assert!(worst_excess <= 1.0, "{worst_excess}");
    assert!(worst_ad < 16.0, "{worst_ad}");
}
