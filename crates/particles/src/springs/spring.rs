//! Damped Hookean springs between two particles, with their analytic force Jacobians (3×3 blocks), the
//! building block of ropes and cloth integrated implicitly (Baraff and Witkin, "Large steps in cloth
//! simulation", SIGGRAPH 1998).
//!
//! With d = xⱼ − xᵢ, l = ‖d‖, u = d/l and w = vⱼ − vᵢ, the force on particle i is
//!
//! ```text
//! fᵢ = [k (l − L) + c (wᵀu)] u,    fⱼ = −fᵢ,
//! ```
//!
//! (k the stiffness, c the damping along the spring, L the rest length), the gradient of the energy
//! E = k (l − L)²/2 plus a dashpot on the rate of extension. Differentiating with ∂l/∂d = uᵀ and
//! ∂u/∂d = P/l, P = I − uuᵀ:
//!
//! ```text
//! K = ∂fᵢ/∂d = k [(1 − L/l) I + (L/l) uuᵀ] + (c/l) [u wᵀ P + (wᵀu) P],     D = ∂fᵢ/∂w = c uuᵀ,
//! ∂fᵢ/∂xᵢ = −K, ∂fᵢ/∂xⱼ = K, ∂fⱼ/∂xᵢ = K, ∂fⱼ/∂xⱼ = −K;   ∂fᵢ/∂vᵢ = −D, ∂fᵢ/∂vⱼ = D, and so on.
//! ```
//!
//! **Indefiniteness.** The elastic part of K has eigenvalue k along u and k (1 − L/l) across it: negative
//! when the spring is compressed (l < L), which makes M − h²∂f/∂x indefinite for large h. The remedy
//! offered here, [`Definiteness::ClampCompressed`], replaces 1 − L/l by max(0, 1 − L/l) — it drops the
//! transverse (buckling) stiffness of compressed springs only, keeping the Jacobian of stretched springs
//! exact — and leaves out the non-symmetric damping term of K, so the blocks are symmetric positive
//! semi-definite (a Newton step with them is a descent direction; the step stays first order).

use crate::Vec3;
use nalgebra::Matrix3;

/// A damped Hookean spring between two particles.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Spring {
    /// Index of the first particle.
    pub i: usize,
    /// Index of the second particle.
    pub j: usize,
    /// Rest length L (m, ≥ 0).
    pub rest_length: f64,
    /// Stiffness k (N/m, ≥ 0).
    pub stiffness: f64,
    /// Damping c along the spring (N·s/m, ≥ 0).
    pub damping: f64,
}

/// Which Jacobian [`Spring::jacobian`] returns.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Definiteness {
    /// The exact derivative (indefinite for compressed springs, non-symmetric with damping).
    Exact,
    /// Symmetric positive semi-definite: transverse stiffness of compressed springs and the non-symmetric
    /// damping term dropped (the default for implicit cloth).
    #[default]
    ClampCompressed,
}

/// The unit direction from i to j and the length; a zero-length spring gets the deterministic direction +y
/// (the particle crate's convention for degenerate normals).
#[inline(always)]
fn direction(d: Vec3) -> (Vec3, f64) {
    let l = d.norm();
    if l > 0.0 {
        (d / l, l)
    } else {
        (Vec3::y(), 0.0)
    }
}

/// The 3×3 blocks of a spring's Jacobian: with `dx` = ∂fᵢ/∂xⱼ = K and `dv` = ∂fᵢ/∂vⱼ = D, the four blocks
/// of each are (−K, K; K, −K) and (−D, D; D, −D).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpringJacobian {
    /// K = ∂fᵢ/∂xⱼ.
    pub dx: Matrix3<f64>,
    /// D = ∂fᵢ/∂vⱼ.
    pub dv: Matrix3<f64>,
}

impl Spring {
    /// The force on particle i (the force on j is its negative). Always inlined: it is the inner loop of
    /// every spring system's force evaluation.
    #[inline(always)]
    pub fn force(&self, xi: Vec3, xj: Vec3, vi: Vec3, vj: Vec3) -> Vec3 {
        let (u, l) = direction(xj - xi);
        (self.stiffness * (l - self.rest_length) + self.damping * (vj - vi).dot(&u)) * u
    }

    /// The elastic part k (l − L) u of [`force`](Self::force): the whole force of an undamped spring, equal
    /// to `force` bit for bit when `damping == 0` and the velocities are finite (the dashpot term is then
    /// ±0), without reading them.
    #[inline(always)]
    pub fn elastic_force(&self, xi: Vec3, xj: Vec3) -> Vec3 {
        let (u, l) = direction(xj - xi);
        (self.stiffness * (l - self.rest_length)) * u
    }

    /// The elastic energy k (l − L)²/2.
    pub fn energy(&self, xi: Vec3, xj: Vec3) -> f64 {
        let l = (xj - xi).norm();
        0.5 * self.stiffness * (l - self.rest_length).powi(2)
    }

    /// The Jacobian blocks at a state. At zero length the exact K is undefined (L/l → ∞); it is then
    /// taken as k uuᵀ with the clamped form's convention.
    pub fn jacobian(
        &self,
        xi: Vec3,
        xj: Vec3,
        vi: Vec3,
        vj: Vec3,
        mode: Definiteness,
    ) -> SpringJacobian {
        let (u, l) = direction(xj - xi);
        let uut = u * u.transpose();
        let dv = self.damping * uut;
        if l == 0.0 {
            return SpringJacobian {
                dx: self.stiffness * uut,
                dv,
            };
        }
        let p = Matrix3::identity() - uut;
        let ratio = self.rest_length / l;
        let transverse = match mode {
            Definiteness::Exact => 1.0 - ratio,
            Definiteness::ClampCompressed => (1.0 - ratio).max(0.0),
        };
        let mut dx = self.stiffness * (transverse * p + uut);
        if mode == Definiteness::Exact {
            let w = vj - vi;
            dx += (self.damping / l) * (u * (w.transpose() * p) + w.dot(&u) * p);
        }
        SpringJacobian { dx, dv }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const S: Spring = Spring {
        i: 0,
        j: 1,
        rest_length: 1.5,
        stiffness: 40.0,
        damping: 0.7,
    };

    /// Central differences of fᵢ with respect to xⱼ and vⱼ (error O(δ²)).
    fn fd(s: &Spring, xi: Vec3, xj: Vec3, vi: Vec3, vj: Vec3) -> (Matrix3<f64>, Matrix3<f64>) {
        let delta = 1e-6;
        let mut dx = Matrix3::zeros();
        let mut dv = Matrix3::zeros();
        for c in 0..3 {
            let mut e = Vec3::zeros();
            e[c] = delta;
            let col_x = (s.force(xi, xj + e, vi, vj) - s.force(xi, xj - e, vi, vj)) / (2.0 * delta);
            let col_v = (s.force(xi, xj, vi, vj + e) - s.force(xi, xj, vi, vj - e)) / (2.0 * delta);
            dx.set_column(c, &col_x);
            dv.set_column(c, &col_v);
        }
        (dx, dv)
    }

    #[test]
    fn exact_jacobian_matches_finite_differences_stretched_and_compressed() {
        let xi = Vec3::new(0.1, -0.2, 0.3);
        let (vi, vj) = (Vec3::new(0.3, 0.1, -0.4), Vec3::new(-0.5, 0.9, 0.2));
        for xj in [Vec3::new(1.9, 0.7, -0.4), Vec3::new(0.6, 0.1, 0.2)] {
            let j = S.jacobian(xi, xj, vi, vj, Definiteness::Exact);
            let (dx, dv) = fd(&S, xi, xj, vi, vj);
            assert!(
                (j.dx - dx).abs().max() < 1e-6 * (1.0 + dx.abs().max()),
                "{j:?} vs {dx}"
            );
            assert!((j.dv - dv).abs().max() < 1e-6 * (1.0 + dv.abs().max()));
            // Translation invariance: ∂fᵢ/∂xᵢ = −K, checked by moving both ends together.
            let e = Vec3::new(1e-6, 0.0, 0.0);
            let moved = S.force(xi + e, xj + e, vi, vj) - S.force(xi, xj, vi, vj);
            assert!(moved.norm() < 1e-9);
        }
    }

    #[test]
    fn forces_are_equal_and_opposite_and_derive_from_the_energy() {
        let (xi, xj) = (Vec3::new(0.0, 0.0, 0.0), Vec3::new(1.0, 2.0, 0.5));
        let undamped = Spring { damping: 0.0, ..S };
        let fi = undamped.force(xi, xj, Vec3::zeros(), Vec3::zeros());
        // fᵢ = −∂E/∂xᵢ, by central differences of the energy.
        for c in 0..3 {
            let mut e = Vec3::zeros();
            e[c] = 1e-6;
            let g = (undamped.energy(xi + e, xj) - undamped.energy(xi - e, xj)) / 2e-6;
            assert!(
                (fi[c] + g).abs() < 1e-6,
                "component {c}: {} vs {}",
                fi[c],
                -g
            );
        }
        // At rest length and with no relative velocity there is no force.
        let at_rest = Vec3::new(1.5, 0.0, 0.0);
        assert_eq!(
            S.force(Vec3::zeros(), at_rest, Vec3::zeros(), Vec3::zeros()),
            Vec3::zeros()
        );
    }

    #[test]
    fn clamped_jacobian_is_symmetric_positive_semidefinite_where_the_exact_one_is_not() {
        let (xi, xj) = (Vec3::zeros(), Vec3::new(0.5, 0.3, 0.0)); // l ≈ 0.58 < L = 1.5
        let (vi, vj) = (Vec3::zeros(), Vec3::zeros());
        let exact = S.jacobian(xi, xj, vi, vj, Definiteness::Exact).dx;
        let eig = exact.symmetric_eigen().eigenvalues;
        assert!(
            eig.min() < 0.0,
            "compressed: exact K has a negative eigenvalue {eig}"
        );
        let clamped = S.jacobian(xi, xj, vi, vj, Definiteness::ClampCompressed).dx;
        assert!((clamped - clamped.transpose()).abs().max() < 1e-12);
        let eig = clamped.symmetric_eigen().eigenvalues;
        assert!(eig.min() > -1e-12, "{eig}");
        // Stretched and at rest relative velocity: the clamp changes nothing.
        let xj = Vec3::new(2.0, 1.0, 0.0);
        let a = S.jacobian(xi, xj, vi, vj, Definiteness::Exact).dx;
        let b = S.jacobian(xi, xj, vi, vj, Definiteness::ClampCompressed).dx;
        assert!((a - b).abs().max() < 1e-12);
    }

    #[test]
    fn elastic_force_is_the_undamped_force_bit_for_bit() {
        let undamped = Spring { damping: 0.0, ..S };
        let (vi, vj) = (Vec3::new(0.3, 0.1, -0.4), Vec3::new(-0.5, 0.9, 0.2));
        for xj in [
            Vec3::new(1.9, 0.7, -0.4),
            Vec3::new(0.6, 0.1, 0.2),
            Vec3::zeros(),
        ] {
            let (a, b) = (
                undamped.elastic_force(Vec3::zeros(), xj),
                undamped.force(Vec3::zeros(), xj, vi, vj),
            );
            assert!(
                a.iter()
                    .zip(b.iter())
                    .all(|(x, y)| x.to_bits() == y.to_bits())
            );
        }
    }

    #[test]
    fn zero_length_spring_has_a_deterministic_direction() {
        let f = S.force(Vec3::zeros(), Vec3::zeros(), Vec3::zeros(), Vec3::zeros());
        assert_eq!(f, Vec3::new(0.0, -S.stiffness * S.rest_length, 0.0));
        let j = S.jacobian(
            Vec3::zeros(),
            Vec3::zeros(),
            Vec3::zeros(),
            Vec3::zeros(),
            Definiteness::Exact,
        );
        assert!(j.dx.iter().all(|x| x.is_finite()));
    }
}
