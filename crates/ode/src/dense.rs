//! Dense output: a polynomial in θ = (t − t₀)/h over the last step, y(t₀ + θh) = y₀ + Σ_{m≥1} θ^m q_m.
//!
//! Every interpolant of the crate is stored this way: the continuous extensions of DOPRI5, Tsit5 and
//! DOP853 (their weights bᵢ(θ) give q_m = h Σᵢ r_{i,m} kᵢ), and the cubic Hermite interpolant used for pairs
//! without one and for fixed-step and Verlet-family schemes. Building and evaluating never allocate.

/// The interpolant of one step. Buffers are allocated once by [`DenseOutput::new`].
#[derive(Debug, Clone, PartialEq)]
pub struct DenseOutput {
    n: usize,
    degree: usize,
    t0: f64,
    h: f64,
    /// y₀ (n values), then q_m for m = 1..=degree, each of length n, one after another: one allocation.
    buf: Vec<f64>,
    valid: bool,
}

impl DenseOutput {
    /// Buffers for dimension `n` and polynomials of degree up to `max_degree` (allocates).
    pub fn new(n: usize, max_degree: usize) -> Self {
        Self {
            n,
            degree: 0,
            t0: 0.0,
            h: 0.0,
            buf: vec![0.0; n * (1 + max_degree.max(3))],
            valid: false,
        }
    }

    /// `true` once an interpolant has been built for the current step.
    pub fn is_valid(&self) -> bool {
        self.valid
    }

    /// Marks the interpolant stale (a new step started, or the state was changed by an event).
    pub fn invalidate(&mut self) {
        self.valid = false;
    }

    /// Start of the step it interpolates.
    pub fn t_start(&self) -> f64 {
        self.t0
    }

    /// End of the step it interpolates.
    pub fn t_end(&self) -> f64 {
        self.t0 + self.h
    }

    /// Step size.
    pub fn h(&self) -> f64 {
        self.h
    }

    /// Polynomial degree.
    pub fn degree(&self) -> usize {
        self.degree
    }

    /// Writes y(t) into `out` by Horner's rule. Meant for t in [t_start, t_end]; outside it extrapolates.
    pub fn eval_into(&self, t: f64, out: &mut [f64]) {
        debug_assert!(self.valid, "dense output evaluated before it was built");
        let n = self.n;
        let theta = if self.h == 0.0 {
            0.0
        } else {
            (t - self.t0) / self.h
        };
        let d = self.degree;
        let (y0, q) = self.buf.split_at(n);
        match d {
            3 => {
                let (q1, q2, q3) = (&q[..n], &q[n..2 * n], &q[2 * n..3 * n]);
                for l in 0..n {
                    out[l] = y0[l] + theta * (q1[l] + theta * (q2[l] + theta * q3[l]));
                }
            }
            4 => {
                let (q1, q2, q3, q4) = (&q[..n], &q[n..2 * n], &q[2 * n..3 * n], &q[3 * n..4 * n]);
                for l in 0..n {
                    out[l] =
                        y0[l] + theta * (q1[l] + theta * (q2[l] + theta * (q3[l] + theta * q4[l])));
                }
            }
            _ => {
                for l in 0..n {
                    let mut acc = q[(d - 1) * n + l];
                    for m in (0..d - 1).rev() {
                        acc = q[m * n + l] + theta * acc;
                    }
                    out[l] = y0[l] + theta * acc;
                }
            }
        }
    }

    /// Starts a cubic over the step from (t₀, y₀): returns n and the three coefficient slices to fill.
    fn begin_cubic(&mut self, t0: f64, h: f64, y0: &[f64]) -> (usize, [&mut [f64]; 3]) {
        let n = self.n;
        self.t0 = t0;
        self.h = h;
        self.degree = 3;
        let (y_start, q) = self.buf.split_at_mut(n);
        y_start.copy_from_slice(y0);
        let (q1, rest) = q.split_at_mut(n);
        let (q2, rest) = rest.split_at_mut(n);
        (n, [q1, q2, &mut rest[..n]])
    }

    /// The cubic Hermite interpolant through (t₀, y₀, f₀) and (t₀ + h, y₁, f₁):
    /// q₁ = h f₀, q₂ = 3Δ − 2h f₀ − h f₁, q₃ = −2Δ + h f₀ + h f₁ with Δ = y₁ − y₀. Exact for cubics; error
    /// O(h⁴) for smooth solutions.
    pub fn set_hermite(&mut self, t0: f64, h: f64, y0: &[f64], y1: &[f64], f0: &[f64], f1: &[f64]) {
        let (n, [q1, q2, q3]) = self.begin_cubic(t0, h, y0);
        for l in 0..n {
            let d = y1[l] - y0[l];
            let (a, b) = (h * f0[l], h * f1[l]);
            q1[l] = a;
            q2[l] = 3.0 * d - 2.0 * a - b;
            q3[l] = -2.0 * d + a + b;
        }
        self.valid = true;
    }

    /// A Rosenbrock method's continuous output y(θ) = (1 − θ) y₀ + θ (y₁ + (1 − θ)(c₂ + θ c₃)) (Hairer's
    /// `rodas.f`), expanded in powers of θ: q₁ = y₁ − y₀ + c₂, q₂ = c₃ − c₂, q₃ = −c₃.
    pub fn set_rosenbrock(
        &mut self,
        t0: f64,
        h: f64,
        y0: &[f64],
        y1: &[f64],
        c2: &[f64],
        c3: &[f64],
    ) {
        let (n, [q1, q2, q3]) = self.begin_cubic(t0, h, y0);
        for l in 0..n {
            q1[l] = y1[l] - y0[l] + c2[l];
            q2[l] = c3[l] - c2[l];
            q3[l] = -c3[l];
        }
        self.valid = true;
    }

    /// Builds q_m = h Σᵢ r_{i,m} kᵢ from the stage slopes `k` (stage i at `k[i*n..]`) and the weights
    /// `terms[m]` = the non-zero (i, r_{i,m}).
    pub(crate) fn set_from_stages(
        &mut self,
        t0: f64,
        h: f64,
        y0: &[f64],
        k: &[f64],
        terms: &[Vec<(usize, f64)>],
    ) {
        let n = self.n;
        self.t0 = t0;
        self.h = h;
        self.degree = terms.len();
        let (y_start, q) = self.buf.split_at_mut(n);
        y_start.copy_from_slice(y0);
        for (m, tm) in terms.iter().enumerate() {
            let qm = &mut q[m * n..(m + 1) * n];
            qm.fill(0.0);
            for &(i, r) in tm {
                let hr = h * r;
                let ki = &k[i * n..(i + 1) * n];
                for l in 0..n {
                    qm[l] += hr * ki[l];
                }
            }
        }
        self.valid = true;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hermite_is_exact_for_cubics() {
        // y = t³ − 2t² + t + 1 on [0.5, 2].
        let y = |t: f64| t * t * t - 2.0 * t * t + t + 1.0;
        let f = |t: f64| 3.0 * t * t - 4.0 * t + 1.0;
        let mut d = DenseOutput::new(1, 3);
        d.set_hermite(0.5, 1.5, &[y(0.5)], &[y(2.0)], &[f(0.5)], &[f(2.0)]);
        let mut out = [0.0];
        for i in 0..=10 {
            let t = 0.5 + 0.15 * i as f64;
            d.eval_into(t, &mut out);
            assert!((out[0] - y(t)).abs() < 1e-14, "t = {t}");
        }
    }
}
