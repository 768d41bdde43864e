//! Hairer's stiffness test for the explicit pairs that have one (dopri5.f and dop853.f, NSTIFF): h·|λ| is
//! estimated after every `every`-th accepted step, and after every step while a test is positive; 15
//! positive tests before 6 negative ones in a row say the problem is stiff. The state is kept here; the
//! adaptive loop asks the solver for h·|λ| and the bound, and ends the run.

/// The test's counters over one run.
#[derive(Debug, Clone, Copy)]
pub(crate) struct StiffnessTest {
    every: u64,
    /// Accepted steps until the next periodic test (a countdown instead of a division per step).
    until_test: u64,
    /// dopri5.f's IASTI: positive tests so far, reset by NONSTI = 6 negative ones in a row.
    positive: u32,
    negative: u32,
}

impl StiffnessTest {
    /// A test every `every` (≥ 1) accepted steps.
    pub(crate) fn new(every: u64) -> Self {
        Self {
            every,
            until_test: every,
            positive: 0,
            negative: 0,
        }
    }

    /// Counts an accepted step: `true` if h·|λ| is to be tested after it, which is every `every`-th
    /// accepted step (dopri5.f's MOD(NACCPT, NSTIFF) = 0) and every step while a test is positive, but
    /// never after the last step.
    #[inline(always)]
    pub(crate) fn due(&mut self, last: bool) -> bool {
        self.until_test -= 1;
        let periodic = self.until_test == 0;
        if periodic {
            self.until_test = self.every;
        }
        (periodic || self.positive > 0) && !last
    }

    /// Records a test of `h_lambda` against `bound`: `true` at the 15th positive one, when the run is to
    /// end as stiff.
    #[inline(always)]
    pub(crate) fn record(&mut self, h_lambda: f64, bound: f64) -> bool {
        if h_lambda > bound {
            self.negative = 0;
            self.positive += 1;
            self.positive == 15
        } else {
            self.negative += 1;
            if self.negative == 6 {
                self.positive = 0;
            }
            false
        }
    }
}
