//! The longitudinal (1-D) chain: N equal masses in a line between two pinned ends, joined by N + 1 equal
//! springs, moving along the line only. It is the longitudinal reduction of [`SpringSystem::chain`] with
//! both ends pinned and the springs at rest length (a test checks the two agree): along the line a spring's
//! force k (l − L) + c (wᵀu) is exactly linear in the displacements, so this system is exactly linear, and
//! its modes are known in closed form (the pinned chain's modes are sines).
//!
//! The state is `[u; v]`: the displacements uᵢ of the N free masses from their rest positions, then their
//! velocities (the ODE crate's second-order convention), u₋₁ = u_N = 0 at the pinned ends. With Rayleigh
//! damping (a dashpot c per spring, a drag d per mass) K and the damping share the modes.
//!
//! [`SpringSystem::chain`]: crate::springs::cloth::SpringSystem::chain

use crate::Error;
use stepwise_ode::Problem;
use stepwise_ode::problem::{SecondOrder, second_order_rhs};

/// N masses between two pinned ends, N + 1 springs, longitudinal motion: see the [module
/// documentation](self).
#[derive(Debug, Clone, PartialEq)]
pub struct LongitudinalChain {
    /// Free masses N (≥ 1).
    pub n: usize,
    /// Mass of each (kg, > 0).
    pub m: f64,
    /// Spring stiffness k (N/m).
    pub k: f64,
    /// Spring dashpot c (N·s/m).
    pub c: f64,
    /// Drag on each mass d (N·s/m).
    pub d: f64,
}

impl LongitudinalChain {
    /// An undamped chain of `n` masses `m` and springs `k`.
    pub fn new(n: usize, m: f64, k: f64) -> Self {
        LongitudinalChain {
            n,
            m,
            k,
            c: 0.0,
            d: 0.0,
        }
    }

    /// Eigenvalues μⱼ = (k/m)·4 sin²(jπ/(2(N + 1))) of M⁻¹K, j = 1 … N, increasing.
    pub fn modes(&self) -> Vec<f64> {
        (1..=self.n)
            .map(|j| {
                let s = (j as f64 * std::f64::consts::PI / (2.0 * (self.n as f64 + 1.0))).sin();
                4.0 * self.k / self.m * s * s
            })
            .collect()
    }

    /// The stiffest mode's shape, sin(iNπ/(N + 1)) at mass i = 1 … N.
    pub fn top_mode(&self) -> Vec<f64> {
        let n = self.n as f64;
        (1..=self.n)
            .map(|i| (i as f64 * n * std::f64::consts::PI / (n + 1.0)).sin())
            .collect()
    }

    /// The largest angular frequency ω_max = 2√(k/m) sin(Nπ/(2(N + 1))) (rad/s).
    pub fn omega_max(&self) -> f64 {
        let s = (self.n as f64 * std::f64::consts::PI / (2.0 * (self.n as f64 + 1.0))).sin();
        2.0 * (self.k / self.m).sqrt() * s
    }

    /// Whether any force depends on the velocities (a dashpot or a drag).
    pub fn damped(&self) -> bool {
        self.c > 0.0 || self.d > 0.0
    }

    /// Checks N ≥ 1, m > 0 and k, c, d finite and ≥ 0, naming the field that is not.
    pub fn validate(&self) -> Result<(), Error> {
        if self.n < 1 {
            return Err(Error::invalid("chain.n", "needs at least one free mass"));
        }
        for (field, x, min_ok) in [
            ("chain.mass", self.m, false),
            ("chain.stiffness", self.k, true),
            ("chain.damping", self.c, true),
            ("chain.drag", self.d, true),
        ] {
            if !(x.is_finite() && (x > 0.0 || (min_ok && x == 0.0))) {
                let rule = if min_ok { "≥ 0" } else { "> 0" };
                return Err(Error::invalid(
                    field,
                    format!("must be finite and {rule}, got {x}"),
                ));
            }
        }
        Ok(())
    }
}

impl SecondOrder for LongitudinalChain {
    fn positions(&self) -> usize {
        self.n
    }

    /// aᵢ = (k Δuᵢ + c Δvᵢ − d vᵢ)/m with Δuᵢ = uᵢ₋₁ − 2uᵢ + uᵢ₊₁ (the discrete Laplacian, 0 beyond the
    /// pinned ends). Never allocates.
    fn acceleration(&self, _t: f64, p: &[f64], v: &[f64], a: &mut [f64]) {
        let n = self.n;
        let at = |x: &[f64], i: isize| {
            if i < 0 || i as usize >= n {
                0.0
            } else {
                x[i as usize]
            }
        };
        for (i, ai) in a.iter_mut().enumerate() {
            let j = i as isize;
            let lap_u = at(p, j - 1) - 2.0 * p[i] + at(p, j + 1);
            let lap_v = at(v, j - 1) - 2.0 * v[i] + at(v, j + 1);
            *ai = (self.k * lap_u + self.c * lap_v - self.d * v[i]) / self.m;
        }
    }

    fn velocity_dependent(&self) -> bool {
        self.damped()
    }
}

impl Problem for LongitudinalChain {
    fn dim(&self) -> usize {
        2 * self.n
    }

    fn rhs(&self, t: f64, y: &[f64], dydt: &mut [f64]) {
        second_order_rhs(self, t, y, dydt);
    }

    /// The constant J = [[0, I], [−M⁻¹K, −M⁻¹C]] (tridiagonal blocks), dense (2N)², column-major.
    fn jacobian(&self, _t: f64, _y: &[f64], jac: &mut [f64]) -> bool {
        let (n, dim) = (self.n, 2 * self.n);
        jac.fill(0.0);
        let (k, c) = (self.k / self.m, self.c / self.m);
        for i in 0..n {
            jac[i + (n + i) * dim] = 1.0;
            let row = n + i;
            jac[row + i * dim] = -2.0 * k;
            jac[row + (n + i) * dim] = -2.0 * c - self.d / self.m;
            for j in [i.wrapping_sub(1), i + 1] {
                if j < n {
                    jac[row + j * dim] = k;
                    jac[row + (n + j) * dim] = c;
                }
            }
        }
        true
    }

    fn second_order(&self) -> Option<&dyn SecondOrder> {
        Some(self)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::springs::cloth::{ChainParams, SpringSystem};

    /// Deterministic values in [−scale, scale].
    fn wave(n: usize, scale: f64, phase: f64) -> Vec<f64> {
        (0..n)
            .map(|i| scale * (1.7 * i as f64 + phase).sin())
            .collect()
    }

    #[test]
    fn it_is_the_longitudinal_part_of_the_pinned_spring_chain() {
        // The same chain as a 3-D spring system: N + 2 particles at rest length along x, both ends pinned.
        let ch = LongitudinalChain {
            n: 6,
            m: 0.02,
            k: 300.0,
            c: 0.4,
            d: 0.05,
        };
        let a = 0.1;
        let sys = SpringSystem::chain(&ChainParams {
            n: ch.n + 2,
            mass: ch.m,
            stiffness: ch.k,
            damping: ch.c,
            rest_length: a,
            spacing: a,
            ..ChainParams::default()
        })
        .unwrap()
        .with_drag(ch.d);
        let (u, v) = (wave(ch.n, 1e-3, 0.3), wave(ch.n, 0.2, 1.1));
        let mut x3 = sys.initial_state();
        let m3 = 3 * ch.n;
        for i in 0..ch.n {
            x3[3 * i] += u[i];
            x3[m3 + 3 * i] = v[i];
        }
        let (p3, v3) = x3.split_at(m3);
        let mut a3 = vec![0.0; m3];
        sys.acceleration(0.0, p3, v3, &mut a3);
        let mut a1 = vec![0.0; ch.n];
        ch.acceleration(0.0, &u, &v, &mut a1);
        let scale = a1.iter().fold(0.0f64, |s, x| s.max(x.abs()));
        for i in 0..ch.n {
            assert!((a3[3 * i] - a1[i]).abs() < 1e-9 * scale, "mass {i}");
            assert_eq!((a3[3 * i + 1], a3[3 * i + 2]), (0.0, 0.0));
        }
        // Its longitudinal ω_max is the spring system's (whose transverse modes are zero at rest length).
        let y = sys.initial_state();
        let (x, v) = y.split_at(m3);
        let w = sys.omega_max(0.0, x, v);
        assert!((w - ch.omega_max()).abs() < 1e-9 * w, "{w}");
    }

    #[test]
    fn closed_forms_match_a_dense_eigensolver_and_the_jacobian_is_the_linear_map() {
        let ch = LongitudinalChain::new(7, 0.02, 300.0);
        let kmat = nalgebra::DMatrix::from_fn(7, 7, |i, j| match i.abs_diff(j) {
            0 => 2.0 * ch.k / ch.m,
            1 => -ch.k / ch.m,
            _ => 0.0,
        });
        let max = kmat.clone().symmetric_eigen().eigenvalues.max();
        assert!((max.sqrt() - ch.omega_max()).abs() < 1e-10 * ch.omega_max());
        let top = ch.modes().into_iter().fold(0.0f64, f64::max);
        assert!((top - max).abs() < 1e-10 * max);
        // The top mode shape is its eigenvector: K φ = ω² φ.
        let phi = nalgebra::DVector::from_vec(ch.top_mode());
        let r = &kmat * &phi - &phi * ch.omega_max().powi(2);
        assert!(r.amax() < 1e-9 * max);

        let ch = LongitudinalChain {
            n: 4,
            m: 0.5,
            k: 20.0,
            c: 0.3,
            d: 0.1,
        };
        let mut jac = vec![0.0; 64];
        assert!(ch.jacobian(0.0, &[0.0; 8], &mut jac));
        let y = wave(8, 1.0, 0.7);
        let mut f = vec![0.0; 8];
        ch.rhs(0.0, &y, &mut f);
        for r in 0..8 {
            let jy: f64 = (0..8).map(|c| jac[r + c * 8] * y[c]).sum();
            assert!((jy - f[r]).abs() < 1e-12, "row {r}");
        }
        assert!(ch.validate().is_ok());
        assert!(LongitudinalChain { m: 0.0, ..ch }.validate().is_err());
    }
}
