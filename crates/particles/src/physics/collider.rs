//! Obstacles and their contact information: one convention everywhere — the signed distance d is negative
//! when the point penetrates, and the normal n points out of the obstacle (into the free space).

use crate::Vec3;
use crate::physics::impulse::Material;

/// An obstacle with its contact material.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Collider {
    /// Geometry.
    pub shape: Shape,
    /// Restitution and friction.
    pub material: Material,
}

/// The seed's contact information: penetration depth (as a signed distance) and contact normal.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Contact {
    /// Signed distance from the obstacle's surface: > 0 outside, 0 on it, < 0 penetrating.
    pub distance: f64,
    /// Unit normal pointing out of the obstacle; moving the point by −distance·n brings it to the surface.
    pub normal: Vec3,
}

/// The shape of an obstacle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Shape {
    /// Half-space below the plane through `origin` with unit `normal` (free space on the normal's side).
    Plane {
        /// A point on the plane (the seed's o).
        origin: Vec3,
        /// Unit normal (the seed's m).
        normal: Vec3,
    },
    /// A solid ball; particles stay outside.
    Sphere {
        /// Centre c.
        center: Vec3,
        /// Radius r > 0.
        radius: f64,
    },
    /// A spherical container; particles stay inside.
    SphereInside {
        /// Centre c.
        center: Vec3,
        /// Radius r > 0.
        radius: f64,
    },
    /// A solid capsule: the points within `radius` of the segment c₁c₂.
    Capsule {
        /// First end c₁.
        c1: Vec3,
        /// Second end c₂.
        c2: Vec3,
        /// Radius r > 0.
        radius: f64,
    },
    /// A solid axis-aligned box.
    Box {
        /// Lower corner.
        min: Vec3,
        /// Upper corner.
        max: Vec3,
    },
}

/// The normal used where the geometry gives none (a sphere's centre, a capsule's axis): +y, "up".
pub const DEGENERATE_NORMAL: Vec3 = Vec3::new(0.0, 1.0, 0.0);

impl Shape {
    /// Contact information of the point `p`.
    pub fn contact(&self, p: &Vec3) -> Contact {
        match *self {
            Shape::Plane { origin, normal } => Contact {
                distance: normal.dot(&(p - origin)),
                normal,
            },
            Shape::Sphere { center, radius } => point_contact(p, &center, radius),
            Shape::SphereInside { center, radius } => {
                let c = point_contact(p, &center, 0.0);
                Contact {
                    distance: radius - c.distance,
                    // Out of the solid shell means toward the centre. At the centre every wall is equally far;
                    // pick the normal of the bottom wall so the choice is deterministic.
                    normal: if c.distance > 0.0 {
                        -c.normal
                    } else {
                        DEGENERATE_NORMAL
                    },
                }
            }
            Shape::Capsule { c1, c2, radius } => capsule_contact(p, &c1, &c2, radius),
            Shape::Box { min, max } => box_contact(p, &min, &max),
        }
    }
}

/// Distance to a point minus a radius: the sphere's d = |p − c| − r, n = (p − c)/|p − c|.
fn point_contact(p: &Vec3, c: &Vec3, r: f64) -> Contact {
    let v = p - c;
    let len = v.norm();
    Contact {
        distance: len - r,
        normal: if len > 0.0 {
            v / len
        } else {
            DEGENERATE_NORMAL
        },
    }
}

/// The capsule's three Voronoi regions by f = (c₂ − c₁)ᵀ(p − c₁): cap c₁ for f ≤ 0, the axis for
/// 0 < f < ‖c₂ − c₁‖², cap c₂ beyond (see docs/errata.md for the slides' labels and sign).
fn capsule_contact(p: &Vec3, c1: &Vec3, c2: &Vec3, r: f64) -> Contact {
    let axis = c2 - c1;
    let len2 = axis.norm_squared();
    let v = p - c1;
    let f = axis.dot(&v);
    if f <= 0.0 || len2 == 0.0 {
        return point_contact(p, c1, r);
    }
    if f >= len2 {
        return point_contact(p, c2, r);
    }
    let u = axis / len2.sqrt();
    let e = u.dot(&v);
    let q = v - e * u;
    let g = q.norm();
    let normal = if g > 0.0 { q / g } else { perpendicular(&u) };
    Contact {
        distance: g - r,
        normal,
    }
}

/// A deterministic unit vector perpendicular to the unit vector `u`: u × (the coordinate axis least
/// aligned with u).
fn perpendicular(u: &Vec3) -> Vec3 {
    let a = u.abs();
    let e = if a.x <= a.y && a.x <= a.z {
        Vec3::x()
    } else if a.y <= a.z {
        Vec3::y()
    } else {
        Vec3::z()
    };
    u.cross(&e).normalize()
}

/// Exact signed distance to a solid axis-aligned box; inside, the nearest face (lowest axis on ties).
fn box_contact(p: &Vec3, min: &Vec3, max: &Vec3) -> Contact {
    let c = 0.5 * (min + max);
    let half = 0.5 * (max - min);
    let d = p - c;
    let q = d.abs() - half;
    let sign = |x: f64| if x < 0.0 { -1.0 } else { 1.0 };
    let outside = q.map(|x| x.max(0.0));
    let out_len = outside.norm();
    if out_len > 0.0 {
        let n = Vec3::new(
            sign(d.x) * outside.x,
            sign(d.y) * outside.y,
            sign(d.z) * outside.z,
        ) / out_len;
        return Contact {
            distance: out_len,
            normal: n,
        };
    }
    // Inside or on the surface: the least-deep face.
    let mut k = 0;
    for i in 1..3 {
        if q[i] > q[k] {
            k = i;
        }
    }
    let mut n = Vec3::zeros();
    n[k] = sign(d[k]);
    Contact {
        distance: q[k],
        normal: n,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn v(x: f64, y: f64, z: f64) -> Vec3 {
        Vec3::new(x, y, z)
    }

    #[test]
    fn plane_uses_its_origin() {
        let s = Shape::Plane {
            origin: v(0.0, 2.0, 0.0),
            normal: v(0.0, 1.0, 0.0),
        };
        let c = s.contact(&v(5.0, 1.5, -3.0));
        assert_eq!(c.distance, -0.5);
        assert_eq!(c.normal, v(0.0, 1.0, 0.0));
    }

    #[test]
    fn sphere_inside_and_outside() {
        let s = Shape::Sphere {
            center: v(1.0, 0.0, 0.0),
            radius: 1.0,
        };
        let c = s.contact(&v(3.0, 0.0, 0.0));
        assert_eq!((c.distance, c.normal), (1.0, v(1.0, 0.0, 0.0)));
        let c = s.contact(&v(1.0, 0.0, 0.0));
        assert_eq!((c.distance, c.normal), (-1.0, DEGENERATE_NORMAL));
        let inside = Shape::SphereInside {
            center: v(0.0, 0.0, 0.0),
            radius: 2.0,
        };
        let c = inside.contact(&v(0.0, -1.5, 0.0));
        assert_eq!((c.distance, c.normal), (0.5, v(0.0, 1.0, 0.0)));
        let c = inside.contact(&v(3.0, 0.0, 0.0));
        assert_eq!((c.distance, c.normal), (-1.0, v(-1.0, 0.0, 0.0)));
    }

    #[test]
    fn capsule_three_regions_and_axis() {
        let s = Shape::Capsule {
            c1: v(0.0, 0.0, 0.0),
            c2: v(2.0, 0.0, 0.0),
            radius: 0.5,
        };
        // Cap c1 (f < 0), at distance 1 from c1.
        let c = s.contact(&v(-1.0, 0.0, 0.0));
        assert_eq!((c.distance, c.normal), (0.5, v(-1.0, 0.0, 0.0)));
        // Boundary f = 0 belongs to cap c1, which agrees with the axis there.
        let c = s.contact(&v(0.0, 1.0, 0.0));
        assert_eq!((c.distance, c.normal), (0.5, v(0.0, 1.0, 0.0)));
        // Axis region.
        let c = s.contact(&v(1.0, 0.0, -0.25));
        assert_eq!((c.distance, c.normal), (-0.25, v(0.0, 0.0, -1.0)));
        // Cap c2 (f ≥ |c2 − c1|²).
        let c = s.contact(&v(3.0, 3.0, 0.0));
        assert!((c.distance - (10f64.sqrt() - 0.5)).abs() < 1e-15);
        // On the axis: deterministic normal perpendicular to it.
        let c = s.contact(&v(1.0, 0.0, 0.0));
        assert_eq!(c.distance, -0.5);
        assert!(
            c.normal.dot(&v(1.0, 0.0, 0.0)).abs() < 1e-15 && (c.normal.norm() - 1.0).abs() < 1e-15
        );
        assert_eq!(c.normal, s.contact(&v(1.0, 0.0, 0.0)).normal);
    }

    #[test]
    fn box_outside_edge_and_inside() {
        let s = Shape::Box {
            min: v(0.0, 0.0, 0.0),
            max: v(2.0, 1.0, 1.0),
        };
        let c = s.contact(&v(3.0, 0.5, 0.5));
        assert_eq!((c.distance, c.normal), (1.0, v(1.0, 0.0, 0.0)));
        let c = s.contact(&v(3.0, 2.0, 0.5));
        assert!((c.distance - 2f64.sqrt()).abs() < 1e-15);
        assert!((c.normal - v(1.0, 1.0, 0.0) / 2f64.sqrt()).norm() < 1e-15);
        let c = s.contact(&v(1.0, 0.9, 0.5));
        assert!((c.distance + 0.1).abs() < 1e-15);
        assert_eq!(c.normal, v(0.0, 1.0, 0.0));
    }
}
