//! Linear stability: R(z) for Runge–Kutta tableaux, the amplification of the Verlet family on q'' = −ω²q,
//! and the stability intervals on the real and imaginary axes.

use crate::ButcherTableau;
use crate::problem::{Problem, SecondOrder};
use crate::schemes::Scheme;
use num_complex::Complex64;

/// R(z) = 1 + z bᵀ(I − zA)⁻¹𝟙 for any tableau (explicit or implicit), by Gaussian elimination with partial
/// pivoting on the s×s complex system. Returns `None` where I − zA is singular (a pole of R).
pub fn rk_stability_function(tableau: &ButcherTableau, z: Complex64) -> Option<Complex64> {
    let s = tableau.stages;
    // Small dense system, built per call: this is analysis code, not a solver's step.
    let mut m: Vec<Complex64> = (0..s * s)
        .map(|idx| {
            let (i, j) = (idx / s, idx % s);
            let id = if i == j { 1.0 } else { 0.0 };
            Complex64::new(id, 0.0) - z * tableau.a(i, j)
        })
        .collect();
    let mut x = vec![Complex64::new(1.0, 0.0); s];
    for col in 0..s {
        let piv =
            (col..s).max_by(|&a, &b| m[a * s + col].norm().total_cmp(&m[b * s + col].norm()))?;
        if m[piv * s + col].norm() == 0.0 {
            return None;
        }
        if piv != col {
            for j in 0..s {
                m.swap(piv * s + j, col * s + j);
            }
            x.swap(piv, col);
        }
        for r in col + 1..s {
            let f = m[r * s + col] / m[col * s + col];
            if f != Complex64::new(0.0, 0.0) {
                for j in col..s {
                    let v = m[col * s + j];
                    m[r * s + j] -= f * v;
                }
                let xc = x[col];
                x[r] -= f * xc;
            }
        }
    }
    for r in (0..s).rev() {
        let mut acc = x[r];
        for j in r + 1..s {
            acc -= m[r * s + j] * x[j];
        }
        x[r] = acc / m[r * s + r];
    }
    let btx: Complex64 = (0..s).map(|i| x[i] * tableau.b[i]).sum();
    Some(Complex64::new(1.0, 0.0) + z * btx)
}

/// A stability interval `[lo, hi]` on one axis; `None` marks an unbounded end.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Interval {
    /// Lower end (≤ 0), `None` if unbounded.
    pub lo: Option<f64>,
    /// Upper end (≥ 0), `None` if unbounded.
    pub hi: Option<f64>,
}

/// How far the scan looks for an unstable point before calling an end unbounded.
pub const UNBOUNDED_BEYOND: f64 = 1e6;

/// Extent of the stable segment [0, x*) of `stable(x)` starting at the origin, for x ≥ 0: a scan in steps
/// of 0.01 to 10, then geometric to [`UNBOUNDED_BEYOND`], finds the first unstable point, and bisection
/// pins the boundary to 1e-13. Returns `Some(0.0)` when the first scan point is already unstable (only the
/// origin is stable) and `None` when no unstable point is found (an unbounded end). Gaps narrower than the
/// scan spacing are not resolved.
pub fn stable_extent(stable: impl Fn(f64) -> bool) -> Option<f64> {
    let mut prev = 0.0;
    let mut x = 0.01;
    loop {
        if !stable(x) {
            if prev == 0.0 {
                return Some(0.0);
            }
            let (mut a, mut b) = (prev, x);
            while b - a > 1e-13 * (1.0 + a) {
                let m = 0.5 * (a + b);
                if stable(m) { a = m } else { b = m }
            }
            return Some(0.5 * (a + b));
        }
        if x >= UNBOUNDED_BEYOND {
            return None;
        }
        prev = x;
        x = if x < 10.0 {
            ((x * 100.0).round() + 1.0) / 100.0
        } else {
            (x * 1.1).min(UNBOUNDED_BEYOND)
        };
    }
}

/// −x, without producing −0.0 for an interval that is only the origin.
fn negate(x: f64) -> f64 {
    if x == 0.0 { 0.0 } else { -x }
}

/// Stability interval of |R(z)| ≤ 1 on the real axis.
pub fn real_interval(r: impl Fn(Complex64) -> Option<Complex64>) -> Interval {
    let st = |z: Complex64| r(z).is_some_and(|v| v.norm() <= 1.0);
    Interval {
        lo: stable_extent(|x| st(Complex64::new(-x, 0.0))).map(negate),
        hi: stable_extent(|x| st(Complex64::new(x, 0.0))),
    }
}

/// Stability interval of |R(z)| ≤ 1 on the imaginary axis (as values of Im z).
pub fn imaginary_interval(r: impl Fn(Complex64) -> Option<Complex64>) -> Interval {
    let st = |z: Complex64| r(z).is_some_and(|v| v.norm() <= 1.0);
    Interval {
        lo: stable_extent(|y| st(Complex64::new(0.0, -y))).map(negate),
        hi: stable_extent(|y| st(Complex64::new(0.0, y))),
    }
}

/// The harmonic oscillator q'' = −q (ω = 1) as a second-order problem, so that hω = h.
struct UnitOscillator;

impl SecondOrder for UnitOscillator {
    fn positions(&self) -> usize {
        1
    }
    fn acceleration(&self, _t: f64, p: &[f64], _v: &[f64], a: &mut [f64]) {
        a[0] = -p[0];
    }
}

impl Problem for UnitOscillator {
    fn dim(&self) -> usize {
        2
    }
    fn rhs(&self, t: f64, y: &[f64], dydt: &mut [f64]) {
        crate::problem::second_order_rhs(self, t, y, dydt);
    }
    fn second_order(&self) -> Option<&dyn SecondOrder> {
        Some(self)
    }
}

/// The one-step amplification matrix M(hω) of a scheme on q'' = −ω²q: (q, v/ω)ₙ₊₁ = M (q, v/ω)ₙ, found by
/// stepping the unit vectors. `None` if the scheme cannot run on the oscillator.
pub fn oscillator_amplification(scheme: &Scheme, h_omega: f64) -> Option<[[f64; 2]; 2]> {
    let mut m = [[0.0; 2]; 2];
    for (col, y0) in [[1.0, 0.0], [0.0, 1.0]].iter().enumerate() {
        let mut s = scheme.solver(&UnitOscillator, 0.0, y0).ok()?;
        s.step(&UnitOscillator, h_omega).ok()?;
        m[0][col] = s.y()[0];
        m[1][col] = s.y()[1];
    }
    Some(m)
}

/// Spectral radius of a 2×2 matrix, and whether it is a defective (Jordan) block with |λ| = 1, which
/// grows linearly and so counts as unstable.
fn spectral_radius_2x2(m: [[f64; 2]; 2]) -> (f64, bool) {
    let tr = m[0][0] + m[1][1];
    let det = m[0][0] * m[1][1] - m[0][1] * m[1][0];
    let disc = 0.25 * tr * tr - det;
    if disc >= 0.0 {
        let s = disc.sqrt();
        let rho = (0.5 * tr + s).abs().max((0.5 * tr - s).abs());
        let off = m[0][1].abs() + m[1][0].abs();
        (rho, disc == 0.0 && off > 0.0)
    } else {
        (det.abs().sqrt(), false)
    }
}

/// Stable hω range of a scheme on the oscillator (eigenvalues of M(hω) on or inside the unit circle, up to
/// 1e-12 for rounding), as the interval [−hω*, hω*] on the imaginary axis of hλ (λ = ±iω).
pub fn oscillator_interval(scheme: &Scheme) -> Interval {
    let st = |x: f64| {
        oscillator_amplification(scheme, x).is_some_and(|m| {
            let (rho, defective) = spectral_radius_2x2(m);
            rho <= 1.0 + 1e-12 && !defective
        })
    };
    let e = stable_extent(st);
    Interval {
        lo: e.map(negate),
        hi: e,
    }
}

/// Stability function of a named scheme on z = hλ, where one exists as a scalar function (Runge–Kutta).
pub fn scheme_stability_function(
    scheme: &Scheme,
) -> Option<impl Fn(Complex64) -> Option<Complex64> + '_> {
    let t: ButcherTableau = scheme.stability_tableau()?;
    Some(move |z| rk_stability_function(&t, z))
}
