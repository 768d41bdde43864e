//! The study's systems, built by the particle crate (which owns their forces and Jacobians): the chain is
//! its [`LongitudinalChain`](stepwise_particles::springs::longitudinal::LongitudinalChain), the cloth its
//! [`SpringSystem::taut_cloth`]. What stays here is the analysis the study needs beside them: the chain's
//! first-order eigenvalues in closed form and the cloth's modes from its assembled stiffness.

use num_complex::Complex64;
use stepwise_particles::cloth::{SpringKind, SpringSystem, TautClothParams};
use stepwise_particles::spring::{Definiteness, Spring};

/// The linear chain: the particle crate's longitudinal chain of N masses between pinned ends; state
/// [u; v] (the study's name for it).
pub use stepwise_particles::springs::longitudinal::LongitudinalChain as Chain;

/// Cloth spring stiffnesses relative to the structural k.
pub(super) const SHEAR_RATIO: f64 = 0.5;
pub(super) const BEND_RATIO: f64 = 0.2;
/// Rest length of structural and shear springs over their length in the flat grid (the pre-stretch that
/// gives the pinned cloth its out-of-plane stiffness). Bending springs stay at rest, so that the rows next
/// to the boundary, which lack one bending neighbour, are still balanced.
const PRESTRETCH: f64 = 0.9;

/// The 2N eigenvalues of the chain as a first-order system: roots of s² + (d/m + (c/k)μ) s + μ = 0 per
/// mode μ of M⁻¹K (Rayleigh damping shares the modes of K).
pub fn chain_eigenvalues(ch: &Chain) -> Vec<Complex64> {
    let mut out = Vec::with_capacity(2 * ch.n);
    for mu in ch.modes() {
        let b = ch.d / ch.m + ch.c / ch.k * mu;
        let disc = b * b - 4.0 * mu;
        if disc < 0.0 {
            let im = 0.5 * (-disc).sqrt();
            out.push(Complex64::new(-0.5 * b, im));
            out.push(Complex64::new(-0.5 * b, -im));
        } else {
            let r = disc.sqrt();
            out.push(Complex64::new(-0.5 * (b + r), 0.0));
            out.push(Complex64::new(-0.5 * (b - r), 0.0));
        }
    }
    out
}

/// A cloth: an n × n grid in the plane z = 0, boundary pinned, structural (k), shear (k/2) and bending
/// (k/5) springs, the first two pre-stretched; a [`SpringSystem`] with the exact Jacobian, state [p; v] of
/// the free particles.
#[derive(Debug, Clone)]
pub struct Cloth {
    system: SpringSystem,
    /// Particles per side.
    side: usize,
    /// Mass of each particle (kg).
    m: f64,
}

impl Cloth {
    /// The grid with spacing `a`, particle mass `m` and structural stiffness `k` (`SpringSystem::taut_cloth`,
    /// undamped). Panics unless side ≥ 3 and a, m, k are positive and finite (the study's config checks).
    pub fn new(side: usize, a: f64, m: f64, k: f64) -> Self {
        let system = SpringSystem::taut_cloth(&TautClothParams {
            nx: side,
            ny: side,
            spacing: a,
            mass: m,
            structural: SpringKind::new(k, 0.0),
            shear: SpringKind::new(SHEAR_RATIO * k, 0.0),
            bending: SpringKind::new(BEND_RATIO * k, 0.0),
            prestretch: PRESTRETCH,
        })
        .expect("a validated cloth config")
        .with_definiteness(Definiteness::Exact);
        Cloth { system, side, m }
    }

    /// The spring system (the ODE problem the trials integrate).
    pub fn system(&self) -> &SpringSystem {
        &self.system
    }

    /// The springs (undamped; indices into the row-major grid).
    pub fn springs(&self) -> &[Spring] {
        self.system.springs()
    }

    /// Particles per side and free (unpinned) particles.
    pub fn size(&self) -> (usize, usize) {
        (self.side, self.system.n_free())
    }

    /// Equilibrium positions of the free particles, as a state's position half.
    pub fn equilibrium(&self) -> Vec<f64> {
        let mut y = self.system.initial_state();
        y.truncate(y.len() / 2);
        y
    }

    /// The stiffness matrix K = −∂f/∂p at the equilibrium (3F × 3F, symmetric), from the springs' exact
    /// Jacobian blocks as the particle crate assembles them.
    pub fn stiffness_matrix(&self) -> nalgebra::DMatrix<f64> {
        let p = self.equilibrium();
        let (kx, _) = self.system.dense_jacobians(0.0, &p, &vec![0.0; p.len()]);
        let nf = p.len();
        // 0 − x rather than −x: no negative zeros, so the matrix (and its eigensolver's reflections) are
        // the same bit for bit as summing +K blocks from zero.
        nalgebra::DMatrix::from_column_slice(nf, nf, &kx).map(|x| 0.0 - x)
    }

    /// Every ω² (eigenvalues of M⁻¹K at the equilibrium) and the mode shape of the largest, by nalgebra's
    /// dense symmetric eigensolver.
    pub fn modes(&self) -> (Vec<f64>, Vec<f64>) {
        let e = (self.stiffness_matrix() / self.m).symmetric_eigen();
        let top = e.eigenvalues.imax();
        (
            e.eigenvalues.iter().copied().collect(),
            e.eigenvectors.column(top).iter().copied().collect(),
        )
    }
}
