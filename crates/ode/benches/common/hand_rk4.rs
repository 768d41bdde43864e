//! The textbook RK4 written out for one problem type: what the generic loop is measured against in
//! `benches/rk4.rs` and `benches/rk4_ratio.rs`.

use stepwise_ode::Problem;

/// A non-generic RK4 with its coefficients written into the code.
pub struct HandRk4 {
    /// Time.
    pub t: f64,
    /// State.
    pub y: Vec<f64>,
    k: [Vec<f64>; 4],
    tmp: Vec<f64>,
}

impl HandRk4 {
    /// Buffers for `y0`'s dimension, started at t = 0.
    pub fn new(y0: &[f64]) -> Self {
        let n = y0.len();
        Self {
            t: 0.0,
            y: y0.to_vec(),
            k: std::array::from_fn(|_| vec![0.0; n]),
            tmp: vec![0.0; n],
        }
    }

    /// One step of size h.
    #[inline(never)]
    pub fn step<P: Problem>(&mut self, p: &P, h: f64) {
        let n = self.y.len();
        let (y, tmp) = (&mut self.y, &mut self.tmp);
        let [k1, k2, k3, k4] = &mut self.k;
        let h2 = 0.5 * h;
        p.rhs(self.t, y, k1);
        for i in 0..n {
            tmp[i] = y[i] + h2 * k1[i];
        }
        p.rhs(self.t + h2, tmp, k2);
        for i in 0..n {
            tmp[i] = y[i] + h2 * k2[i];
        }
        p.rhs(self.t + h2, tmp, k3);
        for i in 0..n {
            tmp[i] = y[i] + h * k3[i];
        }
        p.rhs(self.t + h, tmp, k4);
        let h6 = h / 6.0;
        for i in 0..n {
            y[i] += h6 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
        }
        self.t += h;
    }
}
