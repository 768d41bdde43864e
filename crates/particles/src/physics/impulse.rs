//! Impulse-based collision response: Newton's impact law with restitution and Coulomb friction.
//!
//! For bodies 1 and 2 with relative velocity u = u₁ − u₂ at the contact and normal n (from 2 toward 1),
//! equal and opposite impulses ±j n change u by (M₁⁻¹ + M₂⁻¹) j n. Newton's law nᵀu⁺ = −e nᵀu⁻ gives
//! j = −(1 + e) nᵀu⁻ / nᵀ(M₁⁻¹ + M₂⁻¹)n, and Δu₁ = M₁⁻¹ j n, Δu₂ = −M₂⁻¹ j n (the slides' M₁⁻¹ − M₂⁻¹ and
//! u₁ += jn are corrected in docs/errata.md). An obstacle has infinite mass: M₂⁻¹ = 0.

use crate::Vec3;

/// Restitution and friction of a contact.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Material {
    /// Coefficient of restitution e ∈ [0, 1]: 0 plastic, 1 elastic.
    pub restitution: f64,
    /// Coulomb friction coefficient μ ≥ 0 on the tangential velocity.
    pub friction: f64,
}

impl Default for Material {
    fn default() -> Self {
        Self {
            restitution: 0.5,
            friction: 0.0,
        }
    }
}

/// The normal impulse magnitude j ≥ 0 for relative normal velocity `un` = nᵀu⁻ (< 0 when approaching) and
/// inverse masses `inv_m1`, `inv_m2` (0 for an obstacle). Returns 0 when the bodies separate.
pub fn normal_impulse(un: f64, restitution: f64, inv_m1: f64, inv_m2: f64) -> f64 {
    if un >= 0.0 {
        return 0.0;
    }
    -(1.0 + restitution) * un / (inv_m1 + inv_m2)
}

/// Velocity change of a particle of inverse mass `inv_m` hitting an obstacle (infinite mass) with normal
/// `n` at velocity `v` (the obstacle's own velocity is zero): the normal part is reversed and scaled by e,
/// and Coulomb friction removes at most μ·|Δvₙ| of the tangential speed (sticking when it would reverse).
pub fn obstacle_response(v: &Vec3, n: &Vec3, m: &Material, inv_m: f64) -> Vec3 {
    let un = n.dot(v);
    let j = normal_impulse(un, m.restitution, inv_m, 0.0);
    if j == 0.0 {
        return Vec3::zeros();
    }
    let dvn = inv_m * j;
    let mut dv = dvn * n;
    let vt = v - un * n;
    let vt_len = vt.norm();
    if m.friction > 0.0 && vt_len > 0.0 {
        let cut = (m.friction * dvn).min(vt_len);
        dv -= cut * vt / vt_len;
    }
    dv
}

/// Velocity changes of two particles colliding (normal n from particle 2 toward particle 1): conserves
/// momentum exactly, applies Newton's law to the normal relative velocity, and Coulomb friction on the
/// tangential relative velocity.
pub fn pair_response(
    v1: &Vec3,
    v2: &Vec3,
    n: &Vec3,
    m: &Material,
    inv_m1: f64,
    inv_m2: f64,
) -> (Vec3, Vec3) {
    let u = v1 - v2;
    let un = n.dot(&u);
    let j = normal_impulse(un, m.restitution, inv_m1, inv_m2);
    if j == 0.0 {
        return (Vec3::zeros(), Vec3::zeros());
    }
    let mut imp = j * n;
    let ut = u - un * n;
    let ut_len = ut.norm();
    if m.friction > 0.0 && ut_len > 0.0 {
        // The tangential impulse that would stop the sliding, capped by the friction cone.
        let stop = ut_len / (inv_m1 + inv_m2);
        imp -= (m.friction * j).min(stop) * ut / ut_len;
    }
    (inv_m1 * imp, -inv_m2 * imp)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn restitution_law_on_an_obstacle() {
        let n = Vec3::y();
        let v = Vec3::new(3.0, -4.0, 0.0);
        let mat = Material {
            restitution: 0.25,
            friction: 0.0,
        };
        let dv = obstacle_response(&v, &n, &mat, 0.5);
        let after = v + dv;
        assert!((after.y - 1.0).abs() < 1e-15);
        assert_eq!(after.x, 3.0);
        // Separating: nothing happens.
        assert_eq!(obstacle_response(&after, &n, &mat, 0.5), Vec3::zeros());
    }

    #[test]
    fn friction_is_capped_and_never_reverses() {
        let n = Vec3::y();
        let v = Vec3::new(1.0, -4.0, 0.0);
        let strong = Material {
            restitution: 0.0,
            friction: 10.0,
        };
        let after = v + obstacle_response(&v, &n, &strong, 1.0);
        assert!(after.x.abs() < 1e-15 && after.y.abs() < 1e-15);
        let weak = Material {
            restitution: 0.0,
            friction: 0.1,
        };
        let after = v + obstacle_response(&v, &n, &weak, 1.0);
        assert!((after.x - 0.6).abs() < 1e-15);
    }

    #[test]
    fn pairs_conserve_momentum() {
        let (m1, m2) = (2.0, 3.0);
        let (v1, v2) = (Vec3::new(1.0, 0.0, 0.0), Vec3::new(-1.0, 0.5, 0.0));
        let n = Vec3::new(-1.0, 0.0, 0.0);
        let mat = Material {
            restitution: 0.7,
            friction: 0.3,
        };
        let (d1, d2) = pair_response(&v1, &v2, &n, &mat, 1.0 / m1, 1.0 / m2);
        let before = m1 * v1 + m2 * v2;
        let after = m1 * (v1 + d1) + m2 * (v2 + d2);
        assert!((before - after).norm() < 1e-14);
        let un_before = n.dot(&(v1 - v2));
        let un_after = n.dot(&(v1 + d1 - v2 - d2));
        assert!((un_after + 0.7 * un_before).abs() < 1e-14);
    }
}
