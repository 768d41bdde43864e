//! A taut cloth: a flat grid pinned on its whole boundary with its structural and shear springs
//! pre-stretched (rest length a fraction of their length in the grid), so the flat grid is an equilibrium
//! with out-of-plane stiffness k (1 − L/l) across every stretched spring. [`SpringSystem::cloth`] builds its
//! springs at rest length and pins corners or one edge only, so at rest it has no out-of-plane stiffness
//! (every z-mode has ω = 0): this is the grid for stability analysis of the out-of-plane modes.

use crate::springs::cloth::{AnchorPath, Pin, SpringKind, SpringSystem};
use crate::springs::spring::Spring;
use crate::{Error, Vec3};

/// An `nx × ny` grid in the plane z = 0, `spacing` apart: particle (row i, column j) at
/// (j·spacing, i·spacing, 0), index `i * nx + j`; every boundary particle pinned where it is.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TautClothParams {
    /// Particles per row (≥ 3: one free column at least).
    pub nx: usize,
    /// Rows (≥ 3).
    pub ny: usize,
    /// Distance between grid neighbours (m, > 0).
    pub spacing: f64,
    /// Mass of every particle (kg, > 0).
    pub mass: f64,
    /// Springs between grid neighbours.
    pub structural: SpringKind,
    /// Springs along both diagonals of every cell.
    pub shear: SpringKind,
    /// Springs between every second neighbour, at rest length: the rows next to the boundary lack one
    /// bending neighbour, so a stretched bending spring there would not be balanced.
    pub bending: SpringKind,
    /// Rest length of structural and shear springs over their length in the grid (in (0, 1]; 1 is slack).
    pub prestretch: f64,
}

impl SpringSystem {
    /// A taut cloth: see [`TautClothParams`]. Springs come cell by cell in row-major order — for grid
    /// point (i, j): structural to (i, j+1) and (i+1, j), shear (i, j)–(i+1, j+1) and (i+1, j)–(i, j+1),
    /// bending to (i, j+2) and (i+2, j) — leaving out those whose two ends are pinned (they exert no force
    /// on the free particles). Families of stiffness and damping 0 are left out too.
    pub fn taut_cloth(p: &TautClothParams) -> Result<Self, Error> {
        if p.nx < 3 || p.ny < 3 {
            return Err(Error::invalid(
                "cloth.resolution",
                format!(
                    "a boundary-pinned grid needs at least 3 × 3 particles (one free), got {} × {}",
                    p.nx, p.ny
                ),
            ));
        }
        for (field, x) in [("cloth.spacing", p.spacing), ("cloth.mass", p.mass)] {
            if !(x.is_finite() && x > 0.0) {
                return Err(Error::invalid(
                    field,
                    format!("must be finite and > 0, got {x}"),
                ));
            }
        }
        if !(p.prestretch.is_finite() && p.prestretch > 0.0 && p.prestretch <= 1.0) {
            return Err(Error::invalid(
                "cloth.prestretch",
                format!("must be in (0, 1], got {}", p.prestretch),
            ));
        }
        let (nx, ny, a) = (p.nx, p.ny, p.spacing);
        let id = |i: usize, j: usize| i * nx + j;
        let pinned = |g: usize| {
            let (i, j) = (g / nx, g % nx);
            i == 0 || j == 0 || i == ny - 1 || j == nx - 1
        };
        let mut positions = Vec::with_capacity(nx * ny);
        for i in 0..ny {
            for j in 0..nx {
                positions.push(Vec3::new(j as f64 * a, i as f64 * a, 0.0));
            }
        }
        let mut springs = Vec::new();
        let mut add = |q: usize, r: usize, kind: SpringKind, stretch: f64| {
            if (pinned(q) && pinned(r)) || (kind.stiffness == 0.0 && kind.damping == 0.0) {
                return;
            }
            springs.push(Spring {
                i: q,
                j: r,
                rest_length: stretch * (positions[r] - positions[q]).norm(),
                stiffness: kind.stiffness,
                damping: kind.damping,
            });
        };
        let s = p.prestretch;
        for i in 0..ny {
            for j in 0..nx {
                if j + 1 < nx {
                    add(id(i, j), id(i, j + 1), p.structural, s);
                }
                if i + 1 < ny {
                    add(id(i, j), id(i + 1, j), p.structural, s);
                }
                if i + 1 < ny && j + 1 < nx {
                    add(id(i, j), id(i + 1, j + 1), p.shear, s);
                    add(id(i + 1, j), id(i, j + 1), p.shear, s);
                }
                if j + 2 < nx {
                    add(id(i, j), id(i, j + 2), p.bending, 1.0);
                }
                if i + 2 < ny {
                    add(id(i, j), id(i + 2, j), p.bending, 1.0);
                }
            }
        }
        let n = nx * ny;
        let pins = (0..n)
            .filter(|&g| pinned(g))
            .map(|g| Pin {
                particle: g,
                path: AnchorPath::Fixed(positions[g]),
            })
            .collect();
        SpringSystem::new(
            positions,
            vec![Vec3::zeros(); n],
            vec![p.mass; n],
            springs,
            pins,
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use stepwise_ode::problem::SecondOrder;

    fn params(k: f64) -> TautClothParams {
        TautClothParams {
            nx: 5,
            ny: 4,
            spacing: 0.1,
            mass: 0.01,
            structural: SpringKind::new(k, 0.0),
            shear: SpringKind::new(0.5 * k, 0.0),
            bending: SpringKind::new(0.2 * k, 0.0),
            prestretch: 0.9,
        }
    }

    #[test]
    fn the_flat_grid_is_an_equilibrium_with_out_of_plane_stiffness() {
        let sys = SpringSystem::taut_cloth(&params(1000.0)).unwrap();
        // 5 × 4: the 3 × 2 interior is free.
        assert_eq!((sys.n_free(), sys.pins().len()), (6, 14));
        let y = sys.initial_state();
        let (x, v) = y.split_at(y.len() / 2);
        let mut a = vec![0.0; x.len()];
        sys.acceleration(0.0, x, v, &mut a);
        assert!(a.iter().all(|x| x.abs() < 1e-9), "{a:?}");
        // Every mode, out-of-plane ones included, has ω > 0 (slack springs would leave z-modes at 0).
        let modes = sys.normal_modes(0.0, x, v);
        assert!(modes[0].omega > 0.0, "{:?}", modes[0]);
        // No spring joins two pinned particles.
        for s in sys.springs() {
            assert!(
                !(matches!(sys.role(s.i), crate::springs::cloth::End::Pinned(_))
                    && matches!(sys.role(s.j), crate::springs::cloth::End::Pinned(_)))
            );
        }
        for bad in [
            TautClothParams {
                nx: 2,
                ..params(1.0)
            },
            TautClothParams {
                prestretch: 1.5,
                ..params(1.0)
            },
            TautClothParams {
                mass: 0.0,
                ..params(1.0)
            },
        ] {
            assert!(SpringSystem::taut_cloth(&bad).is_err());
        }
    }
}
