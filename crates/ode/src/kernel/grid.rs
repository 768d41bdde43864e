//! The fixed time grid t₀ + i·h, i = 1 … n, with the last point moved onto t_end: the fixed-step driver's,
//! and the particle scenes' frame times.

/// The grid from t₀ to t_end in steps of h: n = ⌈(t_end − t₀)/h⌉ points after t₀, not counting a last step
/// that rounding alone creates, the last one exactly t_end.
///
/// ```
/// use stepwise_ode::kernel::Grid;
/// let g = Grid::new(0.0, 0.1, 1.0);
/// assert_eq!(g.steps(), 10);
/// assert_eq!((g.time(3), g.time(10)), (0.30000000000000004, 1.0));
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Grid {
    t0: f64,
    h: f64,
    t_end: f64,
    n: u64,
}

impl Grid {
    /// The grid from `t0` to `t_end` in steps of `h` (h > 0 and finite, checked by the caller). No step
    /// when t_end ≤ t0.
    pub fn new(t0: f64, h: f64, t_end: f64) -> Self {
        Self {
            t0,
            h,
            t_end,
            n: steps(t0, h, t_end),
        }
    }

    /// Number of steps n.
    pub fn steps(&self) -> u64 {
        self.n
    }

    /// Point i (1 ≤ i ≤ n): t₀ + i·h, and t_end for i = n.
    #[inline]
    pub fn time(&self, i: u64) -> f64 {
        if i == self.n {
            self.t_end
        } else {
            self.t0 + i as f64 * self.h
        }
    }
}

/// The number of steps of h from t0 to t_end: ⌈(t_end − t0)/h⌉, not counting a last step that rounding
/// alone creates; 0 when t_end ≤ t0.
pub fn steps(t0: f64, h: f64, t_end: f64) -> u64 {
    let span = t_end - t0;
    if span <= 0.0 {
        return 0;
    }
    // A relative slack of 1e-10 keeps 1.0 / 0.1 from asking for an 11th step of length 1e-16.
    ((span / h) * (1.0 - 1e-10)).ceil().max(1.0) as u64
}
