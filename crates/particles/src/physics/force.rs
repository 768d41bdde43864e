//! Forces and attractors. Each is optional and composable; a scene pays only for the ones it declares.

use crate::Vec3;
use crate::physics::collider::Shape;

/// How a magnet's pull falls off with distance d (ε softens the centre so the force stays finite).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Falloff {
    /// s / √(d² + ε²).
    Inverse,
    /// s / (d² + ε²).
    InverseSquare,
    /// s · max(0, 1 − d/range): fades linearly to zero at `range`.
    Linear {
        /// Distance at which the pull vanishes \[m\].
        range: f64,
    },
}

impl Falloff {
    fn magnitude(&self, strength: f64, d: f64, softening: f64) -> f64 {
        match *self {
            Falloff::Inverse => strength / (d * d + softening * softening).sqrt(),
            Falloff::InverseSquare => strength / (d * d + softening * softening),
            Falloff::Linear { range } => strength * (1.0 - d / range).max(0.0),
        }
    }
}

/// What a magnet pulls toward.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum MagnetSource {
    /// A point.
    Point(Vec3),
    /// A collider (by index in the scene's list): the pull is along −n by the signed distance d, the seed's
    /// "obstacles act like magnets".
    Collider(usize),
}

/// A force field acting on every particle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Force {
    /// Uniform gravity: F = m g.
    Gravity {
        /// Acceleration g \[m/s²\].
        g: Vec3,
    },
    /// Linear drag toward a wind velocity: F = −k (v − w).
    LinearDrag {
        /// Drag coefficient k \[kg/s\].
        k: f64,
        /// Wind velocity w \[m/s\].
        wind: Vec3,
    },
    /// User drag: a damped spring pulling toward a point, F = −κ (p − q) − c v.
    UserDrag {
        /// Anchor q \[m\].
        point: Vec3,
        /// Spring stiffness κ \[N/m\].
        stiffness: f64,
        /// Damping c \[kg/s\].
        damping: f64,
    },
    /// Vortex drag: drag toward the rotational field u(p) = ω a × (p − c) / (1 + (r/R)²), where r is the
    /// distance from the axis, so the swirl speed peaks at r = R and fades like 1/r: F = −k (v − u(p)).
    Vortex {
        /// A point on the axis c \[m\].
        center: Vec3,
        /// Unit axis a.
        axis: Vec3,
        /// Angular speed ω \[rad/s\] (right-handed about the axis).
        omega: f64,
        /// Falloff radius R \[m\].
        radius: f64,
        /// Drag coefficient k \[kg/s\].
        k: f64,
    },
    /// A distance magnet: attracts (strength > 0) or repels (< 0) with the given falloff.
    Magnet {
        /// What it pulls toward.
        source: MagnetSource,
        /// Strength s \[N at unit distance for the inverse laws\].
        strength: f64,
        /// Falloff law.
        falloff: Falloff,
        /// Softening ε \[m\].
        softening: f64,
    },
}

impl Force {
    /// `true` when the force depends on velocity (the Verlet family refuses such forces).
    pub fn velocity_dependent(&self) -> bool {
        match self {
            Force::Gravity { .. } | Force::Magnet { .. } => false,
            Force::LinearDrag { .. } | Force::Vortex { .. } => true,
            Force::UserDrag { damping, .. } => *damping != 0.0,
        }
    }

    /// The force on a particle of mass `m` at (p, v).
    pub fn force(&self, p: &Vec3, v: &Vec3, m: f64, colliders: &[Shape]) -> Vec3 {
        match *self {
            Force::Gravity { g } => m * g,
            Force::LinearDrag { k, wind } => -k * (v - wind),
            Force::UserDrag {
                point,
                stiffness,
                damping,
            } => -stiffness * (p - point) - damping * v,
            Force::Vortex {
                center,
                axis,
                omega,
                radius,
                k,
            } => {
                let rel = p - center;
                let radial = rel - axis.dot(&rel) * axis;
                let r2 = radial.norm_squared();
                let u = omega * axis.cross(&rel) / (1.0 + r2 / (radius * radius));
                -k * (v - u)
            }
            Force::Magnet {
                source,
                strength,
                falloff,
                softening,
            } => match source {
                MagnetSource::Point(c) => {
                    let r = c - p;
                    let d = r.norm();
                    if d == 0.0 {
                        return Vec3::zeros();
                    }
                    falloff.magnitude(strength, d, softening) * r / d
                }
                MagnetSource::Collider(i) => {
                    let c = colliders[i].contact(p);
                    falloff.magnitude(strength, c.distance.max(0.0), softening) * -c.normal
                }
            },
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn velocity_dependence() {
        assert!(!Force::Gravity { g: Vec3::zeros() }.velocity_dependent());
        assert!(
            Force::LinearDrag {
                k: 1.0,
                wind: Vec3::zeros()
            }
            .velocity_dependent()
        );
        let spring = |damping| Force::UserDrag {
            point: Vec3::zeros(),
            stiffness: 1.0,
            damping,
        };
        assert!(spring(0.5).velocity_dependent());
        assert!(!spring(0.0).velocity_dependent());
    }

    #[test]
    fn vortex_swirls_about_its_axis() {
        let f = Force::Vortex {
            center: Vec3::zeros(),
            axis: Vec3::z(),
            omega: 2.0,
            radius: 1.0,
            k: 1.0,
        };
        // At r = 1 on +x, u = ω z × x / 2 = (0, 1, 0); a particle at rest is dragged along +y.
        let force = f.force(&Vec3::x(), &Vec3::zeros(), 1.0, &[]);
        assert!((force - Vec3::new(0.0, 1.0, 0.0)).norm() < 1e-15);
    }

    #[test]
    fn magnets_attract_and_repel() {
        let m = |s| Force::Magnet {
            source: MagnetSource::Point(Vec3::zeros()),
            strength: s,
            falloff: Falloff::InverseSquare,
            softening: 0.0,
        };
        let p = Vec3::new(2.0, 0.0, 0.0);
        assert!(
            (m(4.0).force(&p, &Vec3::zeros(), 1.0, &[]) - Vec3::new(-1.0, 0.0, 0.0)).norm() < 1e-15
        );
        assert!(
            (m(-4.0).force(&p, &Vec3::zeros(), 1.0, &[]) - Vec3::new(1.0, 0.0, 0.0)).norm() < 1e-15
        );
        let plane = [Shape::Plane {
            origin: Vec3::zeros(),
            normal: Vec3::y(),
        }];
        let f = Force::Magnet {
            source: MagnetSource::Collider(0),
            strength: 3.0,
            falloff: Falloff::Linear { range: 2.0 },
            softening: 0.0,
        };
        let got = f.force(&Vec3::new(5.0, 1.0, 0.0), &Vec3::zeros(), 1.0, &plane);
        assert!((got - Vec3::new(0.0, -1.5, 0.0)).norm() < 1e-15);
    }
}
