//! The weighted RMS error norm of Hairer's codes, √(Σᵢ (eᵢ/skᵢ)² / n), accumulated term by term.
//!
//! Every solver forms its error terms eᵢ and weights skᵢ its own way (an embedded pair's stage sums times h
//! against atol + rtol·max(|y|, |y₁|), a Rosenbrock method's y₁ − ŷ₁, Radau IIA's filtered estimate against
//! its transformed tolerances) and adds them in its own order; what is shared, and written only here, is the
//! arithmetic of a term, of the sum and of the root, so that every norm keeps the bits it had.

/// A running sum of (eᵢ/skᵢ)², from 0, in the order the terms are added.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct RmsNorm(f64);

impl RmsNorm {
    /// An empty sum.
    #[inline(always)]
    pub const fn new() -> Self {
        Self(0.0)
    }

    /// Adds (e/sk)².
    #[inline(always)]
    pub fn add(&mut self, e: f64, sk: f64) {
        self.0 += (e / sk) * (e / sk);
    }

    /// The sum of squares so far.
    #[inline(always)]
    pub fn sum(self) -> f64 {
        self.0
    }

    /// The norm √(sum / n) over `n` components (callers that allow n = 0 pass `n.max(1)`).
    #[inline(always)]
    pub fn rms(self, n: usize) -> f64 {
        (self.0 / n as f64).sqrt()
    }

    /// DOP853's blended norm of its 5th-order estimate E₅ (sum `err5`) and 3rd-order one E₃ (`err3`), as
    /// dop853.f forms it: |h|·err5 / √(n·(err5 + 0.01·err3)), with the denominator 1 when it is not positive.
    #[inline(always)]
    pub fn blended(err5: Self, err3: Self, h: f64, n: usize) -> f64 {
        let mut deno = err5.0 + 0.01 * err3.0;
        if deno <= 0.0 {
            deno = 1.0;
        }
        h.abs() * err5.0 * (1.0 / (n as f64 * deno)).sqrt()
    }
}
