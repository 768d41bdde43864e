//! The 1-D Brusselator with diffusion, N = 500 (`brusselator`).

use super::{Reference, ZooEntry, ZooInfo};
use crate::problem::{Problem, Scalar, ScalarRhs};

/// The `brusselator` row of the zoo registry.
pub(super) const INFO: ZooInfo = ZooInfo {
    name: "brusselator",
    summary: "1-D Brusselator with diffusion (alpha = 1/50), N = 500 grid points (dimension 1000, banded Jacobian), from u = 1 + sin(2 pi x), v = 3 to t = 10 (computed reference; use Rosenbrock::new_sparse with Brusselator::pattern)",
    build: entry,
};

fn entry() -> ZooEntry {
    ZooEntry {
        name: INFO.name,
        summary: INFO.summary,
        problem: Box::new(Brusselator::STANDARD),
        t0: 0.0,
        y0: Brusselator::STANDARD.initial_state(),
        t_end: 10.0,
        reference: Reference::Values {
            y: brusselator_reference(),
            source: BRUSSELATOR_SOURCE,
        },
        components: brusselator_components(),
        h_max: 0.1,
    }
}

/// The 1-D Brusselator with diffusion (Hairer, Nørsett and Wanner I, §I.16; Hairer and Wanner II, §IV.1,
/// (1.6)): on N interior grid points xᵢ = i/(N + 1),
///
/// uᵢ′ = 1 + uᵢ²vᵢ − 4uᵢ + α(N + 1)²(uᵢ₋₁ − 2uᵢ + uᵢ₊₁),  vᵢ′ = 3uᵢ − uᵢ²vᵢ + α(N + 1)²(vᵢ₋₁ − 2vᵢ + vᵢ₊₁),
///
/// with u = 1, v = 3 on the boundary, α = 1/50, and uᵢ(0) = 1 + sin(2πxᵢ), vᵢ(0) = 3. The state is
/// interleaved, (u₁, v₁, u₂, v₂, …), so the Jacobian is banded with half-bandwidth 2: stiff (its largest
/// eigenvalues grow like −4α(N + 1)²) and sparse (at most 4 non-zeros per row in 2N columns).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Brusselator {
    /// Number of interior grid points N (the dimension is 2N).
    pub n: usize,
    /// Diffusion coefficient α.
    pub alpha: f64,
}

impl Brusselator {
    /// The initial state uᵢ = 1 + sin(2πxᵢ), vᵢ = 3 (interleaved).
    pub fn initial_state(&self) -> Vec<f64> {
        let h = 1.0 / (self.n + 1) as f64;
        (0..self.n)
            .flat_map(|i| {
                let x = (i + 1) as f64 * h;
                [1.0 + (std::f64::consts::TAU * x).sin(), 3.0]
            })
            .collect()
    }

    /// The sparsity pattern of the Jacobian (declared, so no detection is needed).
    pub fn pattern(&self) -> crate::sparsity::Pattern {
        let m = 2 * self.n;
        let mut e = Vec::with_capacity(4 * m);
        for i in 0..self.n {
            let (u, v) = (2 * i, 2 * i + 1);
            e.extend([(u, u), (u, v), (v, u), (v, v)]);
            if i > 0 {
                e.extend([(u, u - 2), (v, v - 2)]);
            }
            if i + 1 < self.n {
                e.extend([(u, u + 2), (v, v + 2)]);
            }
        }
        crate::sparsity::Pattern::from_entries(m, &e).expect("indices are in range by construction")
    }
}

impl Brusselator {
    /// The `brusselator` zoo entry's system: N = 500, α = 1/50 (Hairer and Wanner II, §IV.10, BRUSS).
    pub const STANDARD: Brusselator = Brusselator {
        n: 500,
        alpha: 0.02,
    };
}

/// The `brusselator` entry's state at t = 10, one value per line (interleaved u₁, v₁, …), written by the
/// ignored test `brusselator_reference_recomputed` in `tests/tests/it/rosenbrock.rs`.
const BRUSSELATOR_REFERENCE_TEXT: &str = include_str!("brusselator_500.txt");

/// Where the `brusselator` reference comes from.
pub const BRUSSELATOR_SOURCE: &str = "Computed here: RODAS4 with the sparse path (declared pattern, 4-colour \
    compressed finite-difference Jacobian, sparse LU), rtol = atol = 1e-12, 3858 steps (64 rejected). It \
    agrees with the same at rtol = atol = 1e-11 to 1.5e-11 (max abs.) and with SciPy 1.17.1 solve_ivp Radau \
    (rtol = atol = 1e-12, analytic sparse Jacobian) to 1.3e-11; the components lie in [0.43, 3.69]";

/// u1, v1, …, u500, v500 (built once: component names are `&'static str`).
fn brusselator_components() -> Vec<&'static str> {
    static NAMES: std::sync::OnceLock<Vec<String>> = std::sync::OnceLock::new();
    NAMES
        .get_or_init(|| {
            (1..=Brusselator::STANDARD.n)
                .flat_map(|i| [format!("u{i}"), format!("v{i}")])
                .collect()
        })
        .iter()
        .map(String::as_str)
        .collect()
}

fn brusselator_reference() -> Vec<f64> {
    BRUSSELATOR_REFERENCE_TEXT
        .lines()
        .map(|l| {
            l.trim()
                .parse::<f64>()
                .expect("the embedded reference file holds one number per line")
        })
        .collect()
}

impl ScalarRhs for Brusselator {
    fn rhs_generic<S: Scalar>(&self, _t: S, y: &[S], d: &mut [S]) {
        let n = self.n;
        let c = self.alpha * ((n + 1) as f64).powi(2);
        for i in 0..n {
            let (u, v) = (y[2 * i], y[2 * i + 1]);
            let (ul, vl) = if i > 0 {
                (y[2 * i - 2], y[2 * i - 1])
            } else {
                (S::cst(1.0), S::cst(3.0))
            };
            let (ur, vr) = if i + 1 < n {
                (y[2 * i + 2], y[2 * i + 3])
            } else {
                (S::cst(1.0), S::cst(3.0))
            };
            let uuv = u * u * v;
            d[2 * i] = uuv + 1.0 - u * 4.0 + (ul - u * 2.0 + ur) * c;
            d[2 * i + 1] = u * 3.0 - uuv + (vl - v * 2.0 + vr) * c;
        }
    }
}

impl Problem for Brusselator {
    fn dim(&self) -> usize {
        2 * self.n
    }
    scalar_rhs!();
    fn jacobian(&self, _t: f64, y: &[f64], j: &mut [f64]) -> bool {
        let m = 2 * self.n;
        let c = self.alpha * ((self.n + 1) as f64).powi(2);
        j.fill(0.0);
        for i in 0..self.n {
            let (iu, iv) = (2 * i, 2 * i + 1);
            let (u, v) = (y[iu], y[iv]);
            // Column-major: j[row + m * col].
            j[iu + m * iu] = 2.0 * u * v - 4.0 - 2.0 * c;
            j[iu + m * iv] = u * u;
            j[iv + m * iu] = 3.0 - 2.0 * u * v;
            j[iv + m * iv] = -u * u - 2.0 * c;
            if i > 0 {
                j[iu + m * (iu - 2)] = c;
                j[iv + m * (iv - 2)] = c;
            }
            if i + 1 < self.n {
                j[iu + m * (iu + 2)] = c;
                j[iv + m * (iv + 2)] = c;
            }
        }
        true
    }
}
