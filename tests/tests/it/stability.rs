//! Linear stability: R(z) of the tableaux, their real and imaginary stability intervals against values
//! derived here from the stability polynomials, and the Verlet family on q'' = −ω²q.

use num_complex::Complex64;
use stepwise_ode::schemes::yoshida4::{W0, W1};
use stepwise_ode::stability::{
    Interval, imaginary_interval, oscillator_amplification, oscillator_interval, real_interval,
    rk_stability_function,
};
use stepwise_ode::{Scheme, zoo};
use stepwise_tests::check_close;

fn tableau(name: &str) -> stepwise_ode::ButcherTableau {
    match Scheme::by_name(name).unwrap() {
        Scheme::ExplicitRk(t) => t,
        _ => panic!("{name} is not a Runge-Kutta scheme"),
    }
}

fn real(name: &str) -> Interval {
    let t = tableau(name);
    real_interval(|z| rk_stability_function(&t, z))
}

fn imag(name: &str) -> Interval {
    let t = tableau(name);
    imaginary_interval(|z| rk_stability_function(&t, z))
}

/// The real root of a polynomial (coefficients from the constant term up) near `x0`, by Newton's method.
fn newton_root(coef: &[f64], mut x: f64) -> f64 {
    for _ in 0..100 {
        let (mut p, mut dp) = (0.0, 0.0);
        for &c in coef.iter().rev() {
            dp = dp * x + p;
            p = p * x + c;
        }
        let dx = p / dp;
        x -= dx;
        if dx.abs() < 1e-16 * x.abs() {
            break;
        }
    }
    x
}

/// An explicit s-stage method of order p = s ≤ 4 has R(z) = Σ_{k≤s} z^k/k!, the Taylor polynomial of e^z.
#[test]
fn stability_functions_are_taylor_polynomials_of_exp() {
    for (name, deg) in [
        ("euler", 1),
        ("midpoint", 2),
        ("heun", 2),
        ("ralston", 2),
        ("rk3", 3),
        ("rk4", 4),
        ("rk38", 4),
    ] {
        let t = tableau(name);
        for &(re, im) in &[
            (-1.3, 0.4),
            (0.2, -2.0),
            (-2.7, 0.0),
            (0.0, 2.5),
            (0.7, 0.7),
        ] {
            let z = Complex64::new(re, im);
            let mut term = Complex64::new(1.0, 0.0);
            let mut sum = term;
            for k in 1..=deg {
                term = term * z / k as f64;
                sum += term;
            }
            let r = rk_stability_function(&t, z).unwrap();
            assert!(
                (r - sum).norm() < 1e-13,
                "{name} at {z}: R = {r}, Taylor = {sum}"
            );
        }
    }
}

#[test]
fn euler_real_interval_is_minus_two_to_zero() {
    let i = real("euler");
    check_close("euler lower end", i.lo.unwrap(), -2.0, 1e-9);
    assert_eq!(i.hi, Some(0.0), "only z ≤ 0 is stable for Euler");
}

#[test]
fn second_order_methods_share_the_interval_minus_two() {
    for name in ["midpoint", "heun", "ralston"] {
        let i = real(name);
        check_close(&format!("{name} lower end"), i.lo.unwrap(), -2.0, 1e-9);
        assert_eq!(i.hi, Some(0.0), "{name}");
    }
}

/// RK3: |1 + x + x²/2 + x³/6| = 1 at the lower end, i.e. x³ + 3x² + 6x + 12 = 0.
#[test]
fn rk3_real_interval() {
    let root = newton_root(&[12.0, 6.0, 3.0, 1.0], -2.5);
    check_close(
        "rk3 root of x³ + 3x² + 6x + 12",
        root,
        -2.512_745_326_618_328_6,
        1e-12,
    );
    let i = real("rk3");
    check_close("rk3 lower end", i.lo.unwrap(), root, 1e-9);
    assert_eq!(i.hi, Some(0.0));
}

/// RK4: R(x) = 1 at the lower end: x(1 + x/2 + x²/6 + x³/24) = 0, i.e. x³ + 4x² + 12x + 24 = 0.
#[test]
fn rk4_real_interval() {
    let root = newton_root(&[24.0, 12.0, 4.0, 1.0], -2.8);
    check_close(
        "root of x³ + 4x² + 12x + 24",
        root,
        -2.785_293_563_405_282,
        1e-12,
    );
    for name in ["rk4", "rk38"] {
        let i = real(name);
        check_close(
            &format!("{name} lower end"),
            i.lo.unwrap(),
            -2.785_293_563_405_282,
            1e-9,
        );
        assert_eq!(i.hi, Some(0.0), "{name}");
    }
}

/// On z = iy: |R|² = 1 + y²ᵏ⁺²·(…) with the sign of the first non-cancelling term deciding. Euler:
/// 1 + y². Midpoint: 1 + y⁴/4. RK3: 1 − y⁴/12 + y⁶/36 ≤ 1 ⇔ y² ≤ 3. RK4: 1 − y⁶/72 + y⁸/576 ≤ 1 ⇔ y² ≤ 8.
#[test]
fn imaginary_intervals() {
    for name in ["euler", "midpoint", "heun", "ralston"] {
        assert_eq!(
            imag(name),
            Interval {
                lo: Some(0.0),
                hi: Some(0.0)
            },
            "{name}: only the origin"
        );
    }
    let i = imag("rk3");
    check_close("rk3 imaginary upper", i.hi.unwrap(), 3f64.sqrt(), 1e-9);
    check_close("rk3 imaginary lower", i.lo.unwrap(), -(3f64.sqrt()), 1e-9);
    for name in ["rk4", "rk38"] {
        let i = imag(name);
        check_close(
            &format!("{name} imaginary upper"),
            i.hi.unwrap(),
            8f64.sqrt(),
            1e-9,
        );
        check_close(
            &format!("{name} imaginary lower"),
            i.lo.unwrap(),
            -(8f64.sqrt()),
            1e-9,
        );
    }
}

/// The interval is what a run shows: explicit Euler on the seed's p' = −10p decays for h = 0.19 (z = −1.9)
/// and blows up for h = 0.21 (z = −2.1).
#[test]
fn euler_stability_boundary_on_the_seed_decay() {
    let p = zoo::Decay { lambda: -10.0 };
    let euler = Scheme::by_name("euler").unwrap();
    let y = stepwise_tests::n_steps(&p, &euler, 0.0, &[1.0], 0.19, 200);
    assert!(y[0].abs() < 1e-4, "h = 0.19: {}", y[0]);
    let y = stepwise_tests::n_steps(&p, &euler, 0.0, &[1.0], 0.21, 200);
    assert!(y[0].abs() > 1e3, "h = 0.21: {}", y[0]);
}

fn spectral_radius(m: [[f64; 2]; 2]) -> f64 {
    let tr = m[0][0] + m[1][1];
    let det = m[0][0] * m[1][1] - m[0][1] * m[1][0];
    let disc = 0.25 * tr * tr - det;
    if disc >= 0.0 {
        (0.5 * tr.abs() + disc.sqrt()).max((0.5 * tr.abs() - disc.sqrt()).abs())
    } else {
        det.sqrt()
    }
}

/// The leapfrog (velocity Verlet) matrix of one step τ on q'' = −q, on (q, v): derived by hand from
/// kick τ/2, drift τ, kick τ/2.
fn leapfrog_matrix(tau: f64) -> [[f64; 2]; 2] {
    let x = tau * tau;
    [
        [1.0 - x / 2.0, tau],
        [-tau * (1.0 - x / 4.0), 1.0 - x / 2.0],
    ]
}

fn mul(a: [[f64; 2]; 2], b: [[f64; 2]; 2]) -> [[f64; 2]; 2] {
    let mut r = [[0.0; 2]; 2];
    for i in 0..2 {
        for j in 0..2 {
            r[i][j] = a[i][0] * b[0][j] + a[i][1] * b[1][j];
        }
    }
    r
}

#[test]
fn verlet_family_amplification_matches_the_hand_derived_matrix() {
    for name in ["velocity-verlet", "leapfrog", "verlet"] {
        let s = Scheme::by_name(name).unwrap();
        for &x in &[0.1, 0.9, 1.7] {
            let m = oscillator_amplification(&s, x).unwrap();
            let e = leapfrog_matrix(x);
            for i in 0..2 {
                for j in 0..2 {
                    assert!(
                        (m[i][j] - e[i][j]).abs() < 1e-14,
                        "{name} at hω = {x}: {m:?} vs {e:?}"
                    );
                }
            }
            // det = 1: the map preserves area (symplectic in one degree of freedom).
            let det = m[0][0] * m[1][1] - m[0][1] * m[1][0];
            assert!((det - 1.0).abs() < 1e-14, "{name}: det {det}");
        }
    }
}

/// tr M = 2 − h²ω², det M = 1: eigenvalues on the unit circle iff hω ≤ 2, a Jordan block at hω = 2, and a
/// real eigenvalue of modulus > 1 above.
#[test]
fn verlet_family_is_stable_below_h_omega_two() {
    for name in ["verlet", "velocity-verlet", "leapfrog"] {
        let s = Scheme::by_name(name).unwrap();
        let i = oscillator_interval(&s);
        check_close(&format!("{name} stability bound"), i.hi.unwrap(), 2.0, 1e-9);
        check_close(
            &format!("{name} stability bound"),
            i.lo.unwrap(),
            -2.0,
            1e-9,
        );
        for &x in &[0.5, 1.5, 1.99] {
            let r = spectral_radius(oscillator_amplification(&s, x).unwrap());
            assert!(r <= 1.0 + 1e-12, "{name} at hω = {x}: ρ = {r}");
        }
        for &x in &[2.01, 2.5, 3.0] {
            let r = spectral_radius(oscillator_amplification(&s, x).unwrap());
            // ρ = (h² − 2 + h√(h² − 4))/2 for h > 2.
            let expected = (x * x - 2.0 + x * (x * x - 4.0).sqrt()) / 2.0;
            check_close(&format!("{name} ρ at hω = {x}"), r, expected, 1e-12);
            assert!(r > 1.0);
        }
    }
}

/// Position Verlet's two-step recurrence p₊ = (2 − h²ω²) p − p₋ started by its Taylor step from (1, 0)
/// gives p₁ = 1 − h²/2 = cos θ with cos θ = 1 − h²/2, hence pₙ = cos(nθ) exactly: bounded by 1 at hω = 1.99.
/// At hω = 2.01 the growth factor is ρ = 1.2210…, so 200 steps grow by more than 10¹⁷.
#[test]
fn position_verlet_runs_bounded_below_two_and_blow_up_above() {
    let p = zoo::Harmonic { omega: 1.0 };
    let s = Scheme::by_name("verlet").unwrap();
    let h = 1.99;
    let theta = (1.0 - h * h / 2.0f64).acos();
    let mut solver = s.solver(&p, 0.0, &[1.0, 0.0]).unwrap();
    for n in 1..=10_000 {
        solver.step(&p, h).unwrap();
        let q = solver.y()[0];
        assert!(
            (q - (n as f64 * theta).cos()).abs() < 1e-8,
            "step {n}: q = {q}, cos(nθ) = {}",
            (n as f64 * theta).cos()
        );
    }
    let y = stepwise_tests::n_steps(&p, &s, 0.0, &[1.0, 0.0], 2.01, 200);
    assert!(y[0].abs() > 1e17, "hω = 2.01 after 200 steps: {}", y[0]);
}

/// Symplectic Euler on (q, v): kick v −= hq, then drift q += hv: M = [[1 − h², h], [−h, 1]], tr = 2 − h²,
/// det = 1, stable for hω < 2 (a Jordan block at 2).
#[test]
fn symplectic_euler_bound_is_two() {
    let s = Scheme::by_name("symplectic-euler").unwrap();
    let m = oscillator_amplification(&s, 0.7).unwrap();
    let e = [[1.0 - 0.49, 0.7], [-0.7, 1.0]];
    assert!(
        (0..2).all(|i| (0..2).all(|j| (m[i][j] - e[i][j]).abs() < 1e-15)),
        "{m:?}"
    );
    let i = oscillator_interval(&s);
    check_close("symplectic Euler bound", i.hi.unwrap(), 2.0, 1e-9);
}

/// Yoshida's method is three leapfrog steps w₁h, w₀h, w₁h: M(h) = L(w₁h) L(w₀h) L(w₁h). It is stable while
/// |tr M(h)| ≤ 2; the first h where |tr M| = 2 (found here by bisection on the hand-built product, with a
/// fine scan first so no earlier crossing is missed) is the bound, ≈ 1.5734.
#[test]
fn yoshida4_bound_derived_from_the_composition() {
    let tr = |h: f64| {
        let m = mul(
            mul(leapfrog_matrix(W1 * h), leapfrog_matrix(W0 * h)),
            leapfrog_matrix(W1 * h),
        );
        m[0][0] + m[1][1]
    };
    let mut h = 0.0;
    while tr(h + 1e-4).abs() <= 2.0 {
        h += 1e-4;
    }
    let (mut a, mut b) = (h, h + 1e-4);
    for _ in 0..100 {
        let m = 0.5 * (a + b);
        if tr(m).abs() <= 2.0 { a = m } else { b = m }
    }
    let bound = 0.5 * (a + b);
    assert!(
        (bound - 1.5734).abs() < 1e-4,
        "derived Yoshida bound {bound}"
    );
    // The eigenvalues leave the unit circle through +1 (tr M = +2), not through −1 as for leapfrog.
    check_close("tr M at the bound", tr(bound), 2.0, 1e-9);
    let i = oscillator_interval(&Scheme::by_name("yoshida4").unwrap());
    check_close("library's Yoshida bound", i.hi.unwrap(), bound, 1e-9);
    // Below it the eigenvalues stay on the unit circle, above they leave it.
    let s = Scheme::by_name("yoshida4").unwrap();
    assert!(spectral_radius(oscillator_amplification(&s, bound - 1e-3).unwrap()) <= 1.0 + 1e-12);
    assert!(spectral_radius(oscillator_amplification(&s, bound + 1e-3).unwrap()) > 1.0 + 1e-6);
}
