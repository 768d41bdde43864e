//! Lorenz-96 on a ring, the benchmarks' large system (no zoo entry).

use crate::problem::{Problem, Scalar, ScalarRhs};

/// Lorenz-96 x'ᵢ = (xᵢ₊₁ − xᵢ₋₂) xᵢ₋₁ − xᵢ + F on a ring of n ≥ 4 (the benchmark's large system; no
/// reference solution, so not in [`NAMES`](super::NAMES)).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Lorenz96 {
    /// Ring size.
    pub n: usize,
    /// Forcing F (8 is chaotic).
    pub forcing: f64,
}

impl ScalarRhs for Lorenz96 {
    fn rhs_generic<S: Scalar>(&self, _t: S, x: &[S], d: &mut [S]) {
        let n = self.n;
        for i in 0..n {
            let ip1 = if i + 1 == n { 0 } else { i + 1 };
            let im1 = if i == 0 { n - 1 } else { i - 1 };
            let im2 = if i >= 2 { i - 2 } else { i + n - 2 };
            d[i] = (x[ip1] - x[im2]) * x[im1] - x[i] + self.forcing;
        }
    }
}

impl Problem for Lorenz96 {
    fn dim(&self) -> usize {
        self.n
    }
    scalar_rhs!();
}
