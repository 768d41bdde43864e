//! Stability functions of the implicit schemes, computed from their tableaux: implicit Euler is A- and
//! L-stable and damps every oscillation (|R(iy)| < 1), the trapezoid and implicit midpoint rules are
//! A-stable with |R(iy)| = 1 (no damping, like Verlet on the oscillator).

use num_complex::Complex64;
use stepwise_ode::Scheme;
use stepwise_ode::stability::{imaginary_interval, real_interval, scheme_stability_function};

fn r(name: &str, z: Complex64) -> Complex64 {
    let s = Scheme::by_name(name).unwrap();
    let f = scheme_stability_function(&s).expect("implicit schemes have a stability function");
    f(z).unwrap_or_else(|| panic!("{name}: pole at {z}"))
}

#[test]
fn implicit_euler_is_l_stable() {
    for name in ["implicit-euler", "linear-implicit-euler"] {
        let s = Scheme::by_name(name).unwrap();
        let f = scheme_stability_function(&s).unwrap();
        // R(z) = 1/(1 − z) at sample points, from the tableau by the general formula 1 + z bᵀ(I − zA)⁻¹𝟙,
        // which cancels to the small result and so loses about log₁₀|z| digits.
        for z in [
            Complex64::new(-3.0, 0.5),
            Complex64::new(0.3, -2.0),
            Complex64::new(-1e3, 1e2),
        ] {
            let want = 1.0 / (1.0 - z);
            let got = f(z).unwrap();
            assert!(
                (got - want).norm() <= 1e-15 * (1.0 + z.norm()) * want.norm(),
                "{name} at {z}: {got} vs {want}"
            );
        }
        let re = real_interval(&f);
        assert_eq!(
            re.lo, None,
            "{name}: the whole negative real axis is stable"
        );
        // Stable again for x ≥ 2 (|1/(1 − x)| ≤ 1), but the segment from the origin ends at once.
        assert_eq!(re.hi, Some(0.0), "{name}");
        let im = imaginary_interval(&f);
        assert_eq!(
            (im.lo, im.hi),
            (None, None),
            "{name}: A-stable on the imaginary axis"
        );
        // Strict damping of every oscillation: |R(iy)|² = 1/(1 + y²) < 1 for y ≠ 0.
        for y in [1e-3, 0.1, 1.0, 10.0, 1e4] {
            let v = f(Complex64::new(0.0, y)).unwrap().norm();
            assert!(v < 1.0, "{name}: |R({y}i)| = {v}");
            assert!((v * v - 1.0 / (1.0 + y * y)).abs() < 1e-15, "{name}");
        }
        // L-stability: R(∞) = 0, approached like −1/z.
        for x in [1e6, 1e10, 1e14] {
            let v = f(Complex64::new(-x, 0.0)).unwrap().norm();
            assert!(v <= 1.0 / x + 4.0 * f64::EPSILON, "{name}: |R(-{x})| = {v}");
        }
        // A-stability over a grid of the left half-plane.
        for i in 0..60 {
            for j in -30i32..30 {
                let z = Complex64::new(
                    -0.1 * f64::from(i) * f64::from(i),
                    0.37 * f64::from(j) * f64::from(j.abs()),
                );
                assert!(f(z).unwrap().norm() <= 1.0 + 1e-15, "{name} at {z}");
            }
        }
    }
}

#[test]
fn trapezoid_and_implicit_midpoint_preserve_the_imaginary_axis() {
    for name in ["trapezoid", "implicit-midpoint"] {
        for y in [1e-3, 0.5, 1.0, 3.0, 100.0, 1e5] {
            for s in [1.0, -1.0] {
                let v = r(name, Complex64::new(0.0, s * y)).norm();
                assert!((v - 1.0).abs() < 1e-14, "{name}: |R({}i)| = {v}", s * y);
            }
        }
        // Both are (1 + z/2)/(1 − z/2), the (1,1) Padé approximant of e^z.
        let z = Complex64::new(-0.7, 1.3);
        let want = (1.0 + z / 2.0) / (1.0 - z / 2.0);
        assert!((r(name, z) - want).norm() < 1e-15, "{name}");
        let sch = Scheme::by_name(name).unwrap();
        let f = scheme_stability_function(&sch).unwrap();
        let re = real_interval(&f);
        assert_eq!((re.lo, re.hi), (None, Some(0.0)), "{name}");
        // |R(iy)| = 1 exactly in exact arithmetic: `imaginary_interval`'s test |R| ≤ 1 is then decided by
        // rounding, so the axis is checked above with a tolerance instead.
        // Not L-stable: R(−∞) = −1, stiff modes flip sign instead of decaying.
        let v = r(name, Complex64::new(-1e6, 0.0));
        let want = (1.0 - 5e5) / (1.0 + 5e5);
        assert!(
            (v.re - want).abs() < 1e-9 && v.im == 0.0,
            "{name}: R(-1e6) = {v}"
        );
    }
}

#[test]
fn explicit_euler_has_the_finite_interval_that_implicit_euler_removes() {
    let euler = Scheme::by_name("euler").unwrap();
    let f = scheme_stability_function(&euler).unwrap();
    let re = real_interval(&f);
    assert!((re.lo.unwrap() + 2.0).abs() < 1e-9, "{re:?}");
    // On the decay problem p' = −10p the explicit limit is h = 2/10; at 100× it, z = −200.
    assert!(f(Complex64::new(-200.0, 0.0)).unwrap().norm() > 1.0);
    assert!(r("implicit-euler", Complex64::new(-200.0, 0.0)).norm() < 1.0);
}
