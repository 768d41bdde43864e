//! Property tests where the mathematics gives an oracle: linear systems against the matrix exponential, the
//! local-error rate of one step against two half steps, time reversibility of the symmetric Verlet-family
//! schemes, and the energy behaviour of velocity Verlet and explicit Euler on the harmonic oscillator.

use proptest::prelude::*;
use stepwise_ode::problem::{SecondOrder, second_order_rhs};
use stepwise_ode::schemes::{Family, NAMES};
use stepwise_ode::{FnProblem, Problem, Scheme, zoo};
use stepwise_tests::strategies::{kepler_state, linear_system, pendulum_state};
use stepwise_tests::{Pendulum, max_abs, max_diff, n_steps, one_step};

/// Failures are saved in the workspace's one regressions folder (`tests/proptest-regressions/`, committed)
/// and replayed first on every run.
fn config(cases: u32) -> ProptestConfig {
    stepwise_tests::proptest_config(cases, "properties.txt")
}

type M3 = [[f64; 3]; 3];

fn mat_mul(a: &M3, b: &M3) -> M3 {
    let mut r = [[0.0; 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            r[i][j] = (0..3).map(|k| a[i][k] * b[k][j]).sum();
        }
    }
    r
}

fn mat_vec(a: &M3, x: &[f64]) -> Vec<f64> {
    (0..3)
        .map(|i| (0..3).map(|k| a[i][k] * x[k]).sum())
        .collect()
}

/// R(hA) = I + hA + (hA)²/2 + (hA)³/6 + (hA)⁴/24: RK4's one-step map on y' = Ay.
fn rk4_matrix(a: &M3, h: f64) -> M3 {
    let mut r = [[0.0; 3]; 3];
    let mut term = [[0.0; 3]; 3];
    for i in 0..3 {
        r[i][i] = 1.0;
        term[i][i] = 1.0;
    }
    let ha = a.map(|row| row.map(|x| h * x));
    for k in 1..=4 {
        term = mat_mul(&term, &ha).map(|row| row.map(|x| x / k as f64));
        for i in 0..3 {
            for j in 0..3 {
                r[i][j] += term[i][j];
            }
        }
    }
    r
}

/// |e^z − R(z)| for RK4's R(z) = Σ_{k≤4} zᵏ/k!, bounded by the Taylor remainder |z|⁵/5! · e^{max(Re z, 0)}.
fn rk4_local_bound(z_abs: f64, re: f64) -> f64 {
    z_abs.powi(5) / 120.0 * re.max(0.0).exp()
}

proptest! {
    #![proptest_config(config(128))]

    /// A = Q B Q is normal with eigenvalues α ± iβ and γ, so both e^{hA} and R(hA) act on each eigenvalue
    /// separately and ‖e^{NhA} − R(hA)^N‖₂ ≤ N · max_λ |e^{hλ} − R(hλ)| · M^{N−1}, M = max_λ max(|e^{hλ}|,
    /// |R(hλ)|). RK4's result must (1) be R(hA)^N y₀ up to rounding, and (2) lie within that bound of the
    /// exact solution.
    #[test]
    fn rk4_on_linear_systems_matches_the_matrix_exponential(
        (alpha, beta, gamma, v, y0, t_end) in linear_system(),
    ) {
        let p = zoo::Linear::new(alpha, beta, gamma, v).unwrap();
        let n = 300usize;
        let h = t_end / n as f64;
        let rk4 = Scheme::by_name("rk4").unwrap();
        let y = n_steps(&p, &rk4, 0.0, &y0, h, n);

        // (1) The discrete oracle: R(hA)^N y0.
        let r = rk4_matrix(&p.matrix(), h);
        let mut yr = y0.to_vec();
        for _ in 0..n {
            yr = mat_vec(&r, &yr);
        }
        let scale = max_abs(&yr).max(max_abs(&y0));
        prop_assert!(max_diff(&y, &yr) <= 1e-12 * scale, "RK4 vs R(hA)^N y0: {:e}", max_diff(&y, &yr));

        // (2) The continuous oracle: exp(At) y0, within the bound derived from h.
        let mut exact = [0.0; 3];
        prop_assert!(p.exact(0.0, &y0, t_end, &mut exact));
        let eig = [(alpha, beta), (alpha, -beta), (gamma, 0.0)];
        let mut local = 0.0f64;
        let mut m = 0.0f64;
        for &(re, im) in &eig {
            let z = num_complex::Complex64::new(h * re, h * im);
            let rz = 1.0 + z + z * z / 2.0 + z * z * z / 6.0 + z * z * z * z / 24.0;
            local = local.max(rk4_local_bound(z.norm(), z.re));
            m = m.max(z.exp().norm()).max(rz.norm());
        }
        let y0_norm = y0.iter().map(|x| x * x).sum::<f64>().sqrt();
        let bound = n as f64 * local * m.powi(n as i32 - 1) * y0_norm + 1e-13 * scale;
        let err = max_diff(&y, &exact);
        prop_assert!(err <= bound, "error {err:e} above the derived bound {bound:e} (h = {h})");
    }
}

/// D(h) = ‖Φ_h(y) − Φ_{h/2}(Φ_{h/2}(y))‖∞ for a scheme Φ of order p. With local error Φ_h(y) − φ_h(y) =
/// C(y) h^{p+1} + O(h^{p+2}), two half steps err by 2·C(y)(h/2)^{p+1} + O(h^{p+2}), so
/// D(h) = |C(y)| (1 − 2^{−p}) h^{p+1} + O(h^{p+2}) and D(h)/D(h/2) = 2^{p+1} (1 + O(h)).
fn step_doubling_difference(problem: &dyn Problem, scheme: &Scheme, y: &[f64], h: f64) -> f64 {
    let big = one_step(problem, scheme, 0.0, y, h);
    let halves = n_steps(problem, scheme, 0.0, y, 0.5 * h, 2);
    max_diff(&big, &halves)
}

fn core(family_verlet: bool) -> Vec<Scheme> {
    NAMES
        .iter()
        .map(|n| Scheme::by_name(n).unwrap())
        .filter(|s| {
            matches!(
                s,
                Scheme::ExplicitRk(_)
                    | Scheme::Verlet
                    | Scheme::VelocityVerlet
                    | Scheme::Splitting(_)
            ) && (s.family() == Family::Verlet) == family_verlet
        })
        .collect()
}

/// y' = y²: every elementary differential of order k is a positive multiple of y^{k+1}, so the principal
/// local error is C(y) = K·y^{p+2} with one constant K per scheme, and D(h)/D(h/2) depends on y and h only
/// through the dimensionless s = h·y: log₂ of the ratio is p + 1 + κs + O(s²). Sampling s ∈ [0.01, 0.02]
/// (large enough that D(h/2) stays far above rounding for the fourth-order methods) the deviation is at most
/// 0.12 (the 3/8 rule at s = 0.02; RK4 0.06, the others ≤ 0.03), hence the tolerance 0.15. A scheme of the
/// wrong order is off by 1.
const RATE_TOL_RK: f64 = 0.15;

/// q'' = −1/q², started at rest: invariant under q → λq, t → λ^{3/2}t, so the ratio depends only on
/// s = h·q₀^{−3/2}. For s ∈ [0.02, 0.06] the deviation is at most 0.012 (Yoshida, s = 0.06; Verlet 0.004).
const RATE_TOL_VERLET: f64 = 0.05;

/// q'' = −1/q², the radial fall in an inverse-square field.
struct InverseSquare;

impl SecondOrder for InverseSquare {
    fn positions(&self) -> usize {
        1
    }
    fn acceleration(&self, _t: f64, p: &[f64], _v: &[f64], a: &mut [f64]) {
        a[0] = -1.0 / (p[0] * p[0]);
    }
}

impl Problem for InverseSquare {
    fn dim(&self) -> usize {
        2
    }
    fn rhs(&self, t: f64, y: &[f64], dydt: &mut [f64]) {
        second_order_rhs(self, t, y, dydt)
    }
    fn second_order(&self) -> Option<&dyn SecondOrder> {
        Some(self)
    }
}

proptest! {
    #![proptest_config(config(64))]

    #[test]
    fn step_doubling_rate_runge_kutta(y0 in 0.5..2.0f64, s in 0.01..0.02f64) {
        let p = FnProblem::new(1, |_t, y: &[f64], d: &mut [f64]| d[0] = y[0] * y[0]);
        let h = s / y0;
        for sc in core(false) {
            let d1 = step_doubling_difference(&p, &sc, &[y0], h);
            let d2 = step_doubling_difference(&p, &sc, &[y0], 0.5 * h);
            let rate = (d1 / d2).log2();
            let expected = sc.order() as f64 + 1.0;
            prop_assert!((rate - expected).abs() <= RATE_TOL_RK,
                "{}: log2 D(h)/D(h/2) = {rate:.4}, expected {expected} (D = {d1:e}, {d2:e}, h = {h})", sc.name());
        }
    }

    #[test]
    fn step_doubling_rate_verlet_family(q0 in 0.5..2.0f64, s in 0.02..0.06f64) {
        let h = s * q0.powf(1.5);
        for sc in core(true) {
            let d1 = step_doubling_difference(&InverseSquare, &sc, &[q0, 0.0], h);
            let d2 = step_doubling_difference(&InverseSquare, &sc, &[q0, 0.0], 0.5 * h);
            let rate = (d1 / d2).log2();
            let expected = sc.order() as f64 + 1.0;
            prop_assert!((rate - expected).abs() <= RATE_TOL_VERLET,
                "{}: log2 D(h)/D(h/2) = {rate:.4}, expected {expected} (D = {d1:e}, {d2:e}, h = {h})", sc.name());
        }
    }
}

/// Runs `steps` steps of `h`, negates the velocities, runs `steps` more with a fresh solver (the schemes are
/// symmetric: Φ_{−h} = Φ_h⁻¹, and Φ_h∘N = N∘Φ_{−h} with N negating velocities), negates back.
fn forward_back(
    problem: &dyn Problem,
    scheme: &Scheme,
    y0: &[f64],
    h: f64,
    steps: usize,
) -> Vec<f64> {
    let half = y0.len() / 2;
    let mut y = n_steps(problem, scheme, 0.0, y0, h, steps);
    y[half..].iter_mut().for_each(|v| *v = -*v);
    let mut back = n_steps(problem, scheme, 0.0, &y, h, steps);
    back[half..].iter_mut().for_each(|v| *v = -*v);
    back
}

const REVERSIBLE: &[&str] = &["verlet", "velocity-verlet", "leapfrog", "yoshida4"];

proptest! {
    #![proptest_config(config(32))]

    /// 10⁴ steps forward and back return the start within 1e-12 relative (rounding only).
    #[test]
    fn verlet_forward_then_back_returns_the_start_kepler(y0 in kepler_state(), h in 2e-4..5e-4f64) {
        let p = zoo::Kepler { e: 0.0 };
        for name in REVERSIBLE {
            let back = forward_back(&p, &Scheme::by_name(name).unwrap(), &y0, h, 10_000);
            let rel = max_diff(&back, &y0) / max_abs(&y0);
            prop_assert!(rel <= 1e-12, "{name}: relative distance {rel:e} after 10^4 steps there and back");
        }
    }

    #[test]
    fn verlet_forward_then_back_returns_the_start_pendulum(y0 in pendulum_state(), h in 1e-3..5e-3f64) {
        let p = Pendulum { omega2: 1.0 };
        for name in REVERSIBLE {
            let back = forward_back(&p, &Scheme::by_name(name).unwrap(), &y0, h, 10_000);
            let rel = max_diff(&back, &y0) / max_abs(&y0).max(1e-3);
            prop_assert!(rel <= 1e-12, "{name}: relative distance {rel:e} after 10^4 steps there and back");
        }
    }
}

/// Non-symmetric schemes are not reversible: the same round trip with symplectic Euler or RK4 misses the
/// start by far more than rounding (so the property above is not trivially true).
#[test]
fn non_symmetric_schemes_do_not_return() {
    let p = Pendulum { omega2: 1.0 };
    let y0 = [1.0, 0.3];
    for name in ["symplectic-euler", "rk4"] {
        let back = forward_back(&p, &Scheme::by_name(name).unwrap(), &y0, 0.05, 10_000);
        assert!(
            max_diff(&back, &y0) > 1e-9,
            "{name}: {:e}",
            max_diff(&back, &y0)
        );
    }
}

/// Velocity Verlet on q'' = −ω²q is the linear map M = [[1 − x/2, h], [−ω²h(1 − x/4), 1 − x/2]], x = h²ω²,
/// and MᵀQM = Q for Q = diag(ω²(1 − x/4), 1): the modified energy Ẽ = v²/2 + ω²(1 − x/4) q²/2 is conserved
/// exactly. The true energy E = Ẽ + x ω² q²/8 then lies in [Ẽ, Ẽ/(1 − x/4)]: a band of relative width
/// x/4 = O(h²), 0.0025 at hω = 0.1; an orbit sweeps all phases, so both edges are reached.
#[test]
fn velocity_verlet_energy_stays_in_the_modified_energy_band() {
    for (omega, q0, v0) in [(1.0f64, 1.0, 0.0), (2.5, 0.3, -1.1), (0.4, -2.0, 0.5)] {
        let h = 0.1 / omega;
        let x: f64 = (h * omega).powi(2);
        let p = zoo::Harmonic { omega };
        let energy = |y: &[f64]| 0.5 * y[1] * y[1] + 0.5 * omega * omega * y[0] * y[0];
        let modified =
            |y: &[f64]| 0.5 * y[1] * y[1] + 0.5 * omega * omega * (1.0 - x / 4.0) * y[0] * y[0];
        let y0 = [q0, v0];
        let e_mod = modified(&y0);
        let (lo, hi) = (e_mod, e_mod / (1.0 - x / 4.0));
        let mut s = Scheme::by_name("velocity-verlet")
            .unwrap()
            .solver(&p, 0.0, &y0)
            .unwrap();
        let (mut e_min, mut e_max, mut drift) = (f64::INFINITY, 0.0f64, 0.0f64);
        for _ in 0..1_000_000 {
            s.step(&p, h).unwrap();
            let e = energy(s.y());
            e_min = e_min.min(e);
            e_max = e_max.max(e);
            drift = drift.max((modified(s.y()) - e_mod).abs());
        }
        // Rounding over 10⁶ steps: a random walk of ~ε per step, far below 1e-11 relative.
        let slack = 1e-11 * e_mod;
        assert!(
            drift <= slack,
            "ω = {omega}: modified energy drifted by {drift:e}"
        );
        assert!(
            e_min >= lo - slack && e_max <= hi + slack,
            "ω = {omega}: E in [{e_min}, {e_max}], band [{lo}, {hi}]"
        );
        // The band is attained, not merely respected: it is the right band.
        assert!(
            e_min - lo <= 1e-6 * e_mod && hi - e_max <= 1e-6 * e_mod,
            "ω = {omega}: [{e_min}, {e_max}] vs [{lo}, {hi}]"
        );
        println!(
            "ω = {omega}: E/Ẽ ∈ [{}, {}], predicted [1, {}]",
            e_min / e_mod,
            e_max / e_mod,
            1.0 / (1.0 - x / 4.0)
        );
    }
}

/// Explicit Euler: (q, v) ↦ (q + hv, v − hω²q) multiplies E = v²/2 + ω²q²/2 by exactly 1 + h²ω² (the cross
/// terms cancel). At hω = 0.01 over 10⁶ steps E grows by (1 + 10⁻⁴)^{10⁶} ≈ e^{100}; each step adds a
/// relative rounding error below ε, so the computed E stays within n·ε of the formula (measured: 0.01·n·ε).
#[test]
fn explicit_euler_energy_grows_as_one_plus_h2_omega2_to_the_n() {
    for omega in [1.0, 3.0] {
        let h = 0.01 / omega;
        let p = zoo::Harmonic { omega };
        let energy = |y: &[f64]| 0.5 * y[1] * y[1] + 0.5 * omega * omega * y[0] * y[0];
        let y0 = [0.7, -0.2];
        let e0 = energy(&y0);
        let growth = ((h * omega) * (h * omega)).ln_1p();
        let mut s = Scheme::by_name("euler")
            .unwrap()
            .solver(&p, 0.0, &y0)
            .unwrap();
        let mut worst = 0.0f64;
        for n in 1..=1_000_000u64 {
            s.step(&p, h).unwrap();
            if n % 1000 == 0 {
                let expected = e0 * (n as f64 * growth).exp();
                let rel = (energy(s.y()) / expected - 1.0).abs();
                worst = worst.max(rel / n as f64);
                assert!(
                    rel <= 10.0 * n as f64 * f64::EPSILON,
                    "ω = {omega}, step {n}: relative deviation {rel:e}"
                );
            }
        }
        let e_end = energy(s.y());
        assert!(
            e_end / e0 > 1e43,
            "after 10^6 steps E/E0 = {:e}",
            e_end / e0
        );
        println!(
            "ω = {omega}: worst relative deviation per step {:.2} ε",
            worst / f64::EPSILON
        );
    }
}
