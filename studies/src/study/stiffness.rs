//! Stiffness: the largest stable fixed step of each scheme against the spring stiffness, on a spring chain
//! and on a cloth, beside the theoretical bounds (see `docs/stiffness.md` for the derivations).
//!
//! **Systems.** `chain`: N masses in a line between two pinned ends, joined by N + 1 linear springs of
//! stiffness k (longitudinal motion, so the system is exactly linear). `damped-chain`: the same chain with
//! Rayleigh damping — a drag d = α m on every mass and a dashpot c = β k in every spring, β chosen so the
//! stiffest mode has the damping ratio ζ_top of the config. `cloth`: an n × n grid of particles in 3-D with
//! structural, shear and bending springs ([`stepwise_particles::spring::Spring`], nonlinear), its whole
//! boundary pinned and its structural and shear springs pre-stretched so the flat grid is an equilibrium
//! with out-of-plane stiffness.
//!
//! **ω_max** is the square root of the largest eigenvalue of M⁻¹K, K the stiffness matrix linearised at
//! the equilibrium: in closed form for the chain (2√(k/m) sin(Nπ/(2(N + 1)))), from a dense symmetric
//! eigensolver (nalgebra) on the assembled spring Jacobian for the cloth.
//!
//! **Stable** means: started at rest from a displacement of max-norm A — the stiffest mode's shape plus 1 %
//! seeded random noise that seeds every other mode — the max-norm of the displacement from equilibrium
//! (positions only) stays below `growth` × A at every step of a run of `periods` periods 2π/ω_max, and the
//! solver neither fails nor produces a non-finite state.
//!
//! **Search.** A bracket (stable lo, unstable hi) is found from the theoretical bound (±7 %, widened by
//! factors of 2), then bisected geometrically until hi/lo − 1 ≤ `rel_tol`; `max_stable_h` is lo, the largest
//! step found stable. Stability need not be monotone in h, so 0.99, 0.98, 0.97 and 0.5 of lo are also
//! run; any that fail are listed in `unstable_below` and `monotone` is false. The search stops at a cap of
//! `implicit_factor` × 2/ω_max (an implicit scheme stable there has `max_stable_h` null and `stable_up_to`
//! the cap) and at a floor of (2/ω_max)/64 (a scheme unstable at every step down to it has both null and
//! `unstable_at` the floor).

use super::{Figure, Size};
use crate::fmt;
use crate::render::plot::{Axis, Chart, Item, Stroke, color};
use num_complex::Complex64;
use serde::Serialize;
use stepwise_ode::problem::second_order_rhs;
use stepwise_ode::stability::{oscillator_interval, scheme_stability_function, stable_extent};
use stepwise_ode::{FixedOptions, Problem, Scheme, SecondOrder, integrate_fixed};
use stepwise_particles::Vec3;
use stepwise_particles::spring::{Definiteness, Spring};

/// The schemes of the study, in chart order.
pub const DEFAULT_SCHEMES: &[&str] = &[
    "symplectic-euler",
    "velocity-verlet",
    "rk4",
    "euler",
    "implicit-euler",
];

/// What to compute.
#[derive(Debug, Clone, PartialEq)]
pub struct StiffnessConfig {
    /// Scheme names (registry names).
    pub schemes: Vec<String>,
    /// Spring stiffnesses k (N/m), increasing.
    pub stiffnesses: Vec<f64>,
    /// Free masses of the chain.
    pub chain_masses: usize,
    /// Particles per side of the cloth grid (the boundary ones are pinned).
    pub cloth_side: usize,
    /// Mass of every particle (kg).
    pub mass: f64,
    /// Distance between neighbouring particles at equilibrium (m).
    pub spacing: f64,
    /// Damping ratio of the stiffest mode of the damped chain.
    pub zeta_top: f64,
    /// Mass-proportional damping rate α = d/m of the damped chain (1/s).
    pub drag_rate: f64,
    /// Max-norm of the initial displacement (m).
    pub amplitude: f64,
    /// Weight of the seeded random part of the initial displacement beside the stiffest mode (both of
    /// max-norm 1): the mode tests the bound, the random part seeds every other mode.
    pub random_part: f64,
    /// Periods 2π/ω_max of one stability run.
    pub periods: f64,
    /// A run is unstable once the displacement exceeds this multiple of its start.
    pub growth: f64,
    /// Bisection stops when hi/lo − 1 ≤ this.
    pub rel_tol: f64,
    /// Cap of the search in units of 2/ω_max (the explicit bound of the Verlet family).
    pub implicit_factor: f64,
    /// Seed of the initial displacements.
    pub seed: u64,
}

impl StiffnessConfig {
    /// The small size the tests use: two stiffnesses, an 8-mass chain, a 5 × 5 cloth.
    pub fn quick() -> Self {
        StiffnessConfig {
            stiffnesses: vec![1e1, 1e4],
            chain_masses: 8,
            cloth_side: 5,
            ..Self::full()
        }
    }

    /// The published size: stiffnesses 10 … 10⁵ N/m, one per decade, a 24-mass chain, an 8 × 8 cloth.
    pub fn full() -> Self {
        StiffnessConfig {
            schemes: DEFAULT_SCHEMES.iter().map(|s| s.to_string()).collect(),
            stiffnesses: (1..=5).map(|i| 10f64.powi(i)).collect(),
            chain_masses: 24,
            cloth_side: 8,
            mass: 0.01,
            spacing: 0.1,
            zeta_top: 0.1,
            drag_rate: 1.0,
            // 1e-4 of the spacing: the linear regime the bounds are about (at 1e-2 of it the cloth's
            // nonlinearity moves symplectic Euler's measured limit to 0.94 of its bound; docs/stiffness.md).
            amplitude: 1e-5,
            random_part: 0.01,
            periods: 1000.0,
            growth: 10.0,
            rel_tol: 0.005,
            implicit_factor: 100.0,
            seed: 9,
        }
    }

    /// [`quick`](Self::quick) or [`full`](Self::full).
    pub fn for_size(size: Size) -> Self {
        match size {
            Size::Quick => Self::quick(),
            Size::Full => Self::full(),
        }
    }

    fn validate(&self) -> crate::Result<()> {
        let bad = |arg: &str, what: String| Err(crate::Error::arg(arg, what));
        if self.schemes.is_empty() {
            return bad("--schemes", "name at least one scheme".into());
        }
        if self.stiffnesses.is_empty() {
            return bad("--stiffnesses", "give at least one stiffness".into());
        }
        if let Some(k) = self
            .stiffnesses
            .iter()
            .find(|k| !(k.is_finite() && **k > 0.0))
        {
            return bad(
                "--stiffnesses",
                format!("every stiffness must be positive and finite (N/m), got {k}"),
            );
        }
        for (what, v) in [
            ("mass", self.mass),
            ("spacing", self.spacing),
            ("amplitude", self.amplitude),
            ("periods", self.periods),
            ("rel_tol", self.rel_tol),
            ("zeta_top", self.zeta_top),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return bad(what, format!("must be positive and finite, got {v}"));
            }
        }
        if !(self.random_part.is_finite() && self.random_part >= 0.0) {
            return bad(
                "random_part",
                format!("must be ≥ 0 and finite, got {}", self.random_part),
            );
        }
        if !(self.drag_rate.is_finite() && self.drag_rate >= 0.0) {
            return bad(
                "drag_rate",
                format!("must be ≥ 0 and finite, got {}", self.drag_rate),
            );
        }
        if !(self.growth.is_finite() && self.growth > 1.0) {
            return bad("growth", format!("must exceed 1, got {}", self.growth));
        }
        if !(self.implicit_factor.is_finite() && self.implicit_factor > 1.0) {
            return bad(
                "implicit_factor",
                format!("must exceed 1, got {}", self.implicit_factor),
            );
        }
        if self.chain_masses < 1 {
            return bad("chain_masses", "the chain needs at least one mass".into());
        }
        if self.cloth_side < 3 {
            return bad(
                "cloth_side",
                format!(
                    "the cloth needs at least 3 particles per side (one free), got {}",
                    self.cloth_side
                ),
            );
        }
        Ok(())
    }
}

// ---------------------------------------------------------------------------------------------------------
// Systems

/// The linear chain: displacements uᵢ of N masses, u₋₁ = u_N = 0 (pinned ends); state [u; v].
#[derive(Debug, Clone, PartialEq)]
pub struct Chain {
    /// Free masses N.
    pub n: usize,
    /// Mass of each (kg).
    pub m: f64,
    /// Spring stiffness k (N/m).
    pub k: f64,
    /// Spring dashpot c (N·s/m).
    pub c: f64,
    /// Drag on each mass d (N·s/m).
    pub d: f64,
}

impl Chain {
    /// Eigenvalues μⱼ = (k/m)·4 sin²(jπ/(2(N + 1))) of M⁻¹K, j = 1 … N (the pinned chain's modes are
    /// sines, so K and the Rayleigh damping share them).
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

    /// ω_max in closed form.
    pub fn omega_max(&self) -> f64 {
        let s = (self.n as f64 * std::f64::consts::PI / (2.0 * (self.n as f64 + 1.0))).sin();
        2.0 * (self.k / self.m).sqrt() * s
    }

    /// The 2N eigenvalues of the first-order system: roots of s² + (d/m + (c/k)μ) s + μ = 0 per mode.
    pub fn eigenvalues(&self) -> Vec<Complex64> {
        let mut out = Vec::with_capacity(2 * self.n);
        for mu in self.modes() {
            let b = self.d / self.m + self.c / self.k * mu;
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

    fn damped(&self) -> bool {
        self.c > 0.0 || self.d > 0.0
    }
}

impl SecondOrder for Chain {
    fn positions(&self) -> usize {
        self.n
    }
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

impl Problem for Chain {
    fn dim(&self) -> usize {
        2 * self.n
    }
    fn rhs(&self, t: f64, y: &[f64], dydt: &mut [f64]) {
        second_order_rhs(self, t, y, dydt);
    }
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

/// Cloth spring stiffnesses relative to the structural k.
const SHEAR_RATIO: f64 = 0.5;
const BEND_RATIO: f64 = 0.2;
/// Rest length of structural and shear springs over their length in the flat grid (the pre-stretch that
/// gives the pinned cloth its out-of-plane stiffness). Bending springs stay at rest, so that the rows next
/// to the boundary, which lack one bending neighbour, are still balanced.
const PRESTRETCH: f64 = 0.9;

/// A cloth: an n × n grid in the plane z = 0, boundary pinned; state [p; v] of the free particles.
#[derive(Debug, Clone)]
pub struct Cloth {
    /// Particles per side.
    side: usize,
    /// Mass of each particle (kg).
    m: f64,
    /// The springs (indices into the whole grid, row-major), all undamped.
    springs: Vec<Spring>,
    /// Grid position of every particle (the equilibrium; the pinned ones stay there).
    rest: Vec<Vec3>,
    /// Index of each grid particle in the state, `None` if pinned.
    free_index: Vec<Option<usize>>,
    /// Free particles in state order (grid indices).
    free: Vec<usize>,
}

impl Cloth {
    /// The grid with structural (k), shear (k/2) and bending (k/5) springs, spacing `a`.
    pub fn new(side: usize, a: f64, m: f64, k: f64) -> Self {
        let id = |i: usize, j: usize| i * side + j;
        let mut rest = Vec::with_capacity(side * side);
        let mut free_index = Vec::with_capacity(side * side);
        let mut free = Vec::new();
        for i in 0..side {
            for j in 0..side {
                rest.push(Vec3::new(j as f64 * a, i as f64 * a, 0.0));
                let pinned = i == 0 || j == 0 || i == side - 1 || j == side - 1;
                free_index.push((!pinned).then(|| {
                    free.push(id(i, j));
                    free.len() - 1
                }));
            }
        }
        let mut springs = Vec::new();
        let mut add = |p: usize, q: usize, ratio: f64, stretch: f64| {
            if free_index[p].is_none() && free_index[q].is_none() {
                return; // both pinned: no force on the system
            }
            springs.push(Spring {
                i: p,
                j: q,
                rest_length: stretch * (rest[q] - rest[p]).norm(),
                stiffness: ratio * k,
                damping: 0.0,
            });
        };
        for i in 0..side {
            for j in 0..side {
                if j + 1 < side {
                    add(id(i, j), id(i, j + 1), 1.0, PRESTRETCH);
                }
                if i + 1 < side {
                    add(id(i, j), id(i + 1, j), 1.0, PRESTRETCH);
                }
                if i + 1 < side && j + 1 < side {
                    add(id(i, j), id(i + 1, j + 1), SHEAR_RATIO, PRESTRETCH);
                    add(id(i + 1, j), id(i, j + 1), SHEAR_RATIO, PRESTRETCH);
                }
                if j + 2 < side {
                    add(id(i, j), id(i, j + 2), BEND_RATIO, 1.0);
                }
                if i + 2 < side {
                    add(id(i, j), id(i + 2, j), BEND_RATIO, 1.0);
                }
            }
        }
        Cloth {
            side,
            m,
            springs,
            rest,
            free_index,
            free,
        }
    }

    /// The springs (undamped; indices into the row-major grid).
    pub fn springs(&self) -> &[Spring] {
        &self.springs
    }

    /// Particles per side and free (unpinned) particles.
    pub fn size(&self) -> (usize, usize) {
        (self.side, self.free.len())
    }

    #[inline]
    fn pos(&self, p: &[f64], node: usize) -> Vec3 {
        match self.free_index[node] {
            Some(f) => Vec3::new(p[3 * f], p[3 * f + 1], p[3 * f + 2]),
            None => self.rest[node],
        }
    }

    #[inline]
    fn vel(&self, v: &[f64], node: usize) -> Vec3 {
        match self.free_index[node] {
            Some(f) => Vec3::new(v[3 * f], v[3 * f + 1], v[3 * f + 2]),
            None => Vec3::zeros(),
        }
    }

    /// Equilibrium positions of the free particles, as a state's position half.
    pub fn equilibrium(&self) -> Vec<f64> {
        self.free
            .iter()
            .flat_map(|&g| self.rest[g].iter().copied().collect::<Vec<_>>())
            .collect()
    }

    /// The stiffness matrix K = −∂f/∂p at the equilibrium (3F × 3F, symmetric), from the springs' exact
    /// Jacobian blocks.
    pub fn stiffness_matrix(&self) -> nalgebra::DMatrix<f64> {
        let nf = 3 * self.free.len();
        let mut kmat = nalgebra::DMatrix::<f64>::zeros(nf, nf);
        let z = Vec3::zeros();
        for s in &self.springs {
            let jb = s.jacobian(self.rest[s.i], self.rest[s.j], z, z, Definiteness::Exact);
            let (fi, fj) = (self.free_index[s.i], self.free_index[s.j]);
            for (a, b, sign) in [(fi, fi, 1.0), (fj, fj, 1.0), (fi, fj, -1.0), (fj, fi, -1.0)] {
                if let (Some(a), Some(b)) = (a, b) {
                    for r in 0..3 {
                        for c in 0..3 {
                            kmat[(3 * a + r, 3 * b + c)] += sign * jb.dx[(r, c)];
                        }
                    }
                }
            }
        }
        kmat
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

impl SecondOrder for Cloth {
    fn positions(&self) -> usize {
        3 * self.free.len()
    }
    fn acceleration(&self, _t: f64, p: &[f64], v: &[f64], a: &mut [f64]) {
        a.fill(0.0);
        let inv_m = 1.0 / self.m;
        for s in &self.springs {
            // Spring::force's formula, written here so that it inlines (the hot loop of the study; a test
            // checks it against Spring::force).
            let d = self.pos(p, s.j) - self.pos(p, s.i);
            let l = d.norm();
            let u = if l > 0.0 { d / l } else { Vec3::y() };
            let mut scale = s.stiffness * (l - s.rest_length);
            if s.damping != 0.0 {
                scale += s.damping * (self.vel(v, s.j) - self.vel(v, s.i)).dot(&u);
            }
            let f = u * (scale * inv_m);
            if let Some(i) = self.free_index[s.i] {
                for r in 0..3 {
                    a[3 * i + r] += f[r];
                }
            }
            if let Some(j) = self.free_index[s.j] {
                for r in 0..3 {
                    a[3 * j + r] -= f[r];
                }
            }
        }
    }
    fn velocity_dependent(&self) -> bool {
        false // the study's cloth is undamped (`Cloth::new` sets no dashpots)
    }
}

impl Problem for Cloth {
    fn dim(&self) -> usize {
        6 * self.free.len()
    }
    fn rhs(&self, t: f64, y: &[f64], dydt: &mut [f64]) {
        second_order_rhs(self, t, y, dydt);
    }
    fn jacobian(&self, _t: f64, y: &[f64], jac: &mut [f64]) -> bool {
        let nf = 3 * self.free.len();
        let dim = 2 * nf;
        let (p, v) = y.split_at(nf);
        jac.fill(0.0);
        for r in 0..nf {
            jac[r + (nf + r) * dim] = 1.0;
        }
        let inv_m = 1.0 / self.m;
        for s in &self.springs {
            let (xi, xj) = (self.pos(p, s.i), self.pos(p, s.j));
            let (vi, vj) = (self.vel(v, s.i), self.vel(v, s.j));
            let jb = s.jacobian(xi, xj, vi, vj, Definiteness::Exact);
            let (fi, fj) = (self.free_index[s.i], self.free_index[s.j]);
            // ∂fᵢ/∂xᵢ = −K, ∂fᵢ/∂xⱼ = K, ∂fⱼ/∂xᵢ = K, ∂fⱼ/∂xⱼ = −K; the same pattern for D and v.
            for (a, b, sign) in [(fi, fi, -1.0), (fj, fj, -1.0), (fi, fj, 1.0), (fj, fi, 1.0)] {
                if let (Some(a), Some(b)) = (a, b) {
                    for r in 0..3 {
                        for c in 0..3 {
                            let row = nf + 3 * a + r;
                            jac[row + (3 * b + c) * dim] += sign * inv_m * jb.dx[(r, c)];
                            jac[row + (nf + 3 * b + c) * dim] += sign * inv_m * jb.dv[(r, c)];
                        }
                    }
                }
            }
        }
        true
    }
    fn second_order(&self) -> Option<&dyn SecondOrder> {
        Some(self)
    }
}

// ---------------------------------------------------------------------------------------------------------
// Stability trials and the search

/// SplitMix64 (Steele, Lea & Flood 2014): seeded, reproducible initial displacements.
fn splitmix(state: &mut u64) -> f64 {
    *state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
    let mut z = *state;
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^= z >> 31;
    (z >> 11) as f64 / (1u64 << 53) as f64
}

/// The stiffest mode shape plus `random_part` × a seeded uniform [−1, 1] vector (both of max-norm 1), scaled
/// to max-norm exactly `amplitude`.
fn displacement(top_mode: &[f64], random_part: f64, amplitude: f64, seed: u64) -> Vec<f64> {
    let mut s = seed;
    let inf = |v: &[f64]| v.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    let top = inf(top_mode);
    let mut d: Vec<f64> = top_mode
        .iter()
        .map(|x| x / top + random_part * (2.0 * splitmix(&mut s) - 1.0))
        .collect();
    let max = inf(&d);
    for x in &mut d {
        *x *= amplitude / max;
    }
    d
}

/// One system at one stiffness, ready for trials.
struct Trials<'a, P: Problem> {
    problem: &'a P,
    y0: Vec<f64>,
    equilibrium: Vec<f64>,
    t_end: f64,
    limit: f64,
    count: usize,
}

/// Steps per call of the fixed-step driver: a run stops at the end of the chunk in which the displacement
/// first exceeds the limit, so unstable trials cost little.
const CHUNK: u64 = 128;

impl<P: Problem> Trials<'_, P> {
    /// Whether `scheme` at step `h` keeps the displacement below the limit over the whole run.
    fn stable(&mut self, scheme: &Scheme, h: f64) -> crate::Result<bool> {
        use stepwise_ode::Error as E;
        self.count += 1;
        let mut s = scheme.solver(self.problem, 0.0, &self.y0)?;
        let total = (self.t_end / h).ceil() as u64;
        let np = self.equilibrium.len();
        let mut exceeded = false;
        let mut done = 0;
        while done < total && !exceeded {
            let m = CHUNK.min(total - done);
            let opts = FixedOptions::new(h, s.t() + m as f64 * h)?;
            let r = integrate_fixed(self.problem, s.as_mut(), &opts, |_, y| {
                let amp = y[..np]
                    .iter()
                    .zip(&self.equilibrium)
                    .fold(0.0f64, |a, (x, e)| a.max((x - e).abs()));
                exceeded |= amp >= self.limit || amp.is_nan();
            });
            match r {
                Ok(_) => {}
                // A blown-up state, or an implicit step that cannot be taken, is an unstable run.
                Err(
                    E::NonFinite { .. }
                    | E::NewtonDidNotConverge { .. }
                    | E::SingularIterationMatrix { .. }
                    | E::StepSizeTooSmall { .. },
                ) => return Ok(false),
                Err(e) => return Err(e.into()),
            }
            done += m;
        }
        Ok(!exceeded)
    }
}

/// Multiples of the bisected boundary checked after the search.
const PROBES: [f64; 4] = [0.99, 0.98, 0.97, 0.5];

/// How a search ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Outcome {
    /// Bracketed and bisected: `max_stable_h` is the boundary to `rel_tol`.
    Bisected,
    /// Stable at the cap: no instability found.
    StableAtCap,
    /// Unstable at every step tried down to the floor.
    UnstableAtFloor,
}

/// One scheme at one stiffness.
#[derive(Debug, Clone, Serialize)]
pub struct SchemeResult {
    /// Scheme name.
    pub scheme: String,
    /// Largest step found stable, within `rel_tol` of the smallest found unstable (s); `null` when no
    /// instability was found up to the cap, or no stable step down to the floor.
    pub max_stable_h: Option<f64>,
    /// Theoretical bound on the linearised system (s): 0 when only h → 0 is stable, `null` when unbounded.
    pub theory_h: Option<f64>,
    /// Largest step verified stable (s): `max_stable_h`, or the cap when stable there; `null` if none.
    pub stable_up_to: Option<f64>,
    /// Smallest step found unstable (s), `null` if none.
    pub unstable_at: Option<f64>,
    /// max_stable_h / theory_h where both are positive.
    pub ratio: Option<f64>,
    /// How the search ended.
    pub outcome: Outcome,
    /// Whether the probes below `max_stable_h` (0.99, 0.98, 0.97 and 0.5 of it) are all stable too
    /// (`null` when not bisected).
    pub monotone: Option<bool>,
    /// The probe steps that were unstable (s).
    pub unstable_below: Vec<f64>,
    /// Stability runs made.
    pub trials: usize,
}

/// One stiffness of one system.
#[derive(Debug, Clone, Serialize)]
pub struct PointData {
    /// Structural spring stiffness k (N/m).
    pub stiffness: f64,
    /// √(largest eigenvalue of M⁻¹K) (rad/s).
    pub omega_max: f64,
    /// Spring dashpot c (N·s/m; 0 undamped).
    pub spring_damping: f64,
    /// Drag on each mass d (N·s/m; 0 undamped).
    pub drag: f64,
    /// Length of each stability run, `periods` × 2π/ω_max (s).
    pub t_end: f64,
    /// The cap of the search, `implicit_factor` × 2/ω_max (s).
    pub cap_h: f64,
    /// The floor of the search, (2/ω_max)/64 (s).
    pub floor_h: f64,
    /// Per scheme.
    pub schemes: Vec<SchemeResult>,
}

/// A scheme left out of a system, and why.
#[derive(Debug, Clone, Serialize)]
pub struct Skipped {
    /// Scheme name.
    pub scheme: String,
    /// Why.
    pub reason: String,
}

/// One system over the stiffnesses.
#[derive(Debug, Clone, Serialize)]
pub struct SystemData {
    /// `chain`, `damped-chain` or `cloth`.
    pub system: &'static str,
    /// One line describing it.
    pub description: String,
    /// Free particles.
    pub free_particles: usize,
    /// State dimension.
    pub dim: usize,
    /// How ω_max is computed.
    pub omega_method: &'static str,
    /// Schemes that cannot run on this system.
    pub skipped: Vec<Skipped>,
    /// Per stiffness.
    pub points: Vec<PointData>,
}

/// Everything the study computes.
#[derive(Debug, Clone, Serialize)]
pub struct StiffnessData {
    /// The stability criterion in words.
    pub criterion: String,
    /// Periods 2π/ω_max per run.
    pub periods: f64,
    /// Growth factor that marks a run unstable.
    pub growth: f64,
    /// Relative bracket width at which bisection stops.
    pub rel_tol: f64,
    /// Cap of the search in units of 2/ω_max.
    pub implicit_factor: f64,
    /// The systems.
    pub systems: Vec<SystemData>,
}

/// Largest h with |R(hλ)| ≤ 1 along the ray through λ, from the origin; `Some(0)` if only h → 0 is
/// stable, `None` if unbounded.
fn ray_bound(r: &dyn Fn(Complex64) -> Option<Complex64>, lambda: Complex64) -> Option<f64> {
    let mag = lambda.norm();
    let dir = lambda / mag;
    stable_extent(|x| r(dir * x).is_some_and(|v| v.norm() <= 1.0)).map(|x| x / mag)
}

/// The theoretical stable-step bound of a scheme on a linear system with these eigenvalues (of the
/// first-order system): for a Runge–Kutta scheme the smallest ray bound over the eigenvalues; for the
/// Verlet family (undamped systems only) its stable hω on the oscillator over ω_max.
fn theory(scheme: &Scheme, eigenvalues: &[Complex64], omega_max: f64) -> Option<f64> {
    if let Some(r) = scheme_stability_function(scheme) {
        let mut best: Option<f64> = None;
        // Eigenvalues on one ray share a bound up to 1/|λ|: scan each distinct direction once.
        let mut seen: Vec<(Complex64, f64)> = Vec::new();
        for &l in eigenvalues {
            let dir = l / l.norm();
            let unit = match seen.iter().find(|(d, _)| (d - dir).norm() < 1e-12) {
                Some(&(_, u)) => Some(u),
                None => {
                    let u = ray_bound(&r, dir);
                    if let Some(u) = u {
                        seen.push((dir, u));
                    }
                    u
                }
            };
            if let Some(u) = unit {
                let h = u / l.norm();
                best = Some(best.map_or(h, |b: f64| b.min(h)));
            }
        }
        best
    } else {
        oscillator_interval(scheme).hi.map(|x| x / omega_max)
    }
}

/// Brackets and bisects the stable-step boundary of one scheme.
fn search<P: Problem>(
    tr: &mut Trials<'_, P>,
    scheme: &Scheme,
    guess: f64,
    floor: f64,
    cap: f64,
    rel_tol: f64,
) -> crate::Result<SchemeResult> {
    tr.count = 0;
    let result = |outcome, lo: Option<f64>, hi: Option<f64>, monotone, trials| SchemeResult {
        scheme: scheme.name().to_string(),
        max_stable_h: if outcome == Outcome::Bisected {
            lo
        } else {
            None
        },
        theory_h: None,
        stable_up_to: lo,
        unstable_at: hi,
        ratio: None,
        outcome,
        monotone,
        unstable_below: Vec::new(),
        trials,
    };
    // The bracket starts at ±7 % around the guess (the theoretical bound where one exists), so that the
    // bisection grid does not contain the bound itself: the measured value is never the theory echoed.
    let (mut lo, mut hi, descend);
    if guess >= cap {
        if tr.stable(scheme, cap)? {
            return Ok(result(
                Outcome::StableAtCap,
                Some(cap),
                None,
                None,
                tr.count,
            ));
        }
        (lo, hi, descend) = (0.5 * cap, cap, true);
    } else {
        lo = (guess * 0.93).max(floor);
        hi = (guess * 1.07).min(cap);
        if tr.stable(scheme, lo)? {
            while tr.stable(scheme, hi)? {
                if hi >= cap {
                    return Ok(result(
                        Outcome::StableAtCap,
                        Some(cap),
                        None,
                        None,
                        tr.count,
                    ));
                }
                lo = hi;
                hi = (hi * 2.0).min(cap);
            }
            descend = false;
        } else {
            hi = lo;
            lo = (lo * 0.5).max(floor);
            descend = true;
        }
    }
    // Descend until a stable step is found (hi stays the smallest unstable step seen).
    while descend && !tr.stable(scheme, lo)? {
        if lo <= floor {
            return Ok(result(
                Outcome::UnstableAtFloor,
                None,
                Some(floor),
                None,
                tr.count,
            ));
        }
        hi = lo;
        lo = (lo * 0.5).max(floor);
    }
    while hi / lo - 1.0 > rel_tol {
        let mid = (lo * hi).sqrt();
        if tr.stable(scheme, mid)? {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    // Probes just below the boundary and at half of it: where stability is not monotone in h (clustered
    // top frequencies, transient amplitude magnification near the bound) some of them fail.
    let mut unstable_below = Vec::new();
    for f in PROBES {
        if !tr.stable(scheme, f * lo)? {
            unstable_below.push(f * lo);
        }
    }
    let mut r = result(
        Outcome::Bisected,
        Some(lo),
        Some(hi),
        Some(unstable_below.is_empty()),
        tr.count,
    );
    r.unstable_below = unstable_below;
    Ok(r)
}

#[allow(clippy::too_many_arguments)]
fn measure<P: Problem>(
    cfg: &StiffnessConfig,
    problem: &P,
    equilibrium: Vec<f64>,
    top_mode: &[f64],
    eigenvalues: &[Complex64],
    omega_max: f64,
    k: f64,
    schemes: &[Scheme],
    (spring_damping, drag): (f64, f64),
) -> crate::Result<PointData> {
    let np = equilibrium.len();
    let mut y0 = vec![0.0; 2 * np];
    for (i, d) in displacement(top_mode, cfg.random_part, cfg.amplitude, cfg.seed)
        .into_iter()
        .enumerate()
    {
        y0[i] = equilibrium[i] + d;
    }
    let t_end = cfg.periods * 2.0 * std::f64::consts::PI / omega_max;
    let mut tr = Trials {
        problem,
        y0,
        equilibrium,
        t_end,
        limit: cfg.growth * cfg.amplitude,
        count: 0,
    };
    let verlet = 2.0 / omega_max;
    let (cap, floor) = (cfg.implicit_factor * verlet, verlet / 64.0);
    let mut out = Vec::new();
    for s in schemes {
        let th = theory(s, eigenvalues, omega_max);
        let guess = match th {
            Some(t) if t > 0.0 => t,
            Some(_) => verlet,
            None => cap,
        };
        let mut r = search(&mut tr, s, guess, floor, cap, cfg.rel_tol)?;
        r.theory_h = th;
        r.ratio = match (r.max_stable_h, th) {
            (Some(m), Some(t)) if t > 0.0 => Some(m / t),
            _ => None,
        };
        out.push(r);
    }
    Ok(PointData {
        stiffness: k,
        omega_max,
        spring_damping,
        drag,
        t_end,
        cap_h: cap,
        floor_h: floor,
        schemes: out,
    })
}

/// Splits the configured schemes into those that run on a system and the skipped ones.
fn applicable(
    cfg: &StiffnessConfig,
    velocity_dependent: bool,
) -> crate::Result<(Vec<Scheme>, Vec<Skipped>)> {
    let mut run = Vec::new();
    let mut skipped = Vec::new();
    for n in &cfg.schemes {
        let s = Scheme::by_name(n).map_err(|e| crate::Error::arg("--schemes", e.to_string()))?;
        if s.is_adaptive() {
            return Err(crate::Error::arg(
                "--schemes",
                format!("{n} adapts its step; this study measures fixed steps"),
            ));
        }
        if velocity_dependent && s.family() == stepwise_ode::schemes::Family::Verlet {
            skipped.push(Skipped {
                scheme: n.clone(),
                reason: "Verlet-family schemes refuse velocity-dependent (damping) forces".into(),
            });
        } else {
            run.push(s);
        }
    }
    Ok((run, skipped))
}

/// Runs the study (allocates); `progress(system, k)` is called after each stiffness.
pub fn run_with(
    cfg: &StiffnessConfig,
    mut progress: impl FnMut(&str, f64),
) -> crate::Result<StiffnessData> {
    cfg.validate()?;
    let mut systems = Vec::new();
    for (name, damped) in [("chain", false), ("damped-chain", true)] {
        let (schemes, skipped) = applicable(cfg, damped)?;
        let n = cfg.chain_masses;
        let mut points = Vec::new();
        for &k in &cfg.stiffnesses {
            let mut ch = Chain {
                n,
                m: cfg.mass,
                k,
                c: 0.0,
                d: 0.0,
            };
            if damped {
                // Rayleigh damping 2ζᵢωᵢ = α + βωᵢ², β chosen for ζ = ζ_top at ω_max.
                let w = ch.omega_max();
                let beta = ((2.0 * cfg.zeta_top * w - cfg.drag_rate) / (w * w)).max(0.0);
                ch.c = beta * k;
                ch.d = cfg.drag_rate * cfg.mass;
            }
            let w = ch.omega_max();
            let ev = ch.eigenvalues();
            points.push(measure(
                cfg,
                &ch,
                vec![0.0; n],
                &ch.top_mode(),
                &ev,
                w,
                k,
                &schemes,
                (ch.c, ch.d),
            )?);
            progress(name, k);
        }
        systems.push(SystemData {
            system: name,
            description: if damped {
                format!(
                    "{n} masses of {} kg between pinned ends, springs k, Rayleigh damping: drag {} kg/s per mass \
                     and a dashpot per spring giving ζ = {} in the stiffest mode",
                    cfg.mass,
                    cfg.drag_rate * cfg.mass,
                    cfg.zeta_top
                )
            } else {
                format!(
                    "{n} masses of {} kg between pinned ends, springs k, undamped",
                    cfg.mass
                )
            },
            free_particles: n,
            dim: 2 * n,
            omega_method: "closed form 2√(k/m)·sin(Nπ/(2(N+1)))",
            skipped,
            points,
        });
    }
    let (schemes, skipped) = applicable(cfg, false)?;
    let mut points = Vec::new();
    let mut free = 0;
    for &k in &cfg.stiffnesses {
        let cl = Cloth::new(cfg.cloth_side, cfg.spacing, cfg.mass, k);
        free = cl.free.len();
        let (w2, top) = cl.modes();
        let w = w2.iter().copied().fold(0.0f64, f64::max).sqrt();
        let ev: Vec<Complex64> = w2
            .iter()
            .filter(|x| **x > 0.0)
            .flat_map(|x| {
                let s = x.sqrt();
                [Complex64::new(0.0, s), Complex64::new(0.0, -s)]
            })
            .collect();
        points.push(measure(
            cfg,
            &cl,
            cl.equilibrium(),
            &top,
            &ev,
            w,
            k,
            &schemes,
            (0.0, 0.0),
        )?);
        progress("cloth", k);
    }
    let side = cfg.cloth_side;
    systems.push(SystemData {
        system: "cloth",
        description: format!(
            "{side}×{side} grid, spacing {} m, {} kg per particle, boundary pinned, structural k, shear k/2, \
             bending k/5 springs, undamped",
            cfg.spacing, cfg.mass
        ),
        free_particles: free,
        dim: 6 * free,
        omega_method: "dense symmetric eigensolver (nalgebra) on the assembled spring stiffness",
        skipped,
        points,
    });
    Ok(StiffnessData {
        criterion: format!(
            "max-norm of the position displacement from equilibrium stays below {}× its start (the stiffest \
             mode plus {} × seeded random noise, max-norm {} m, at rest) over {} periods 2π/ω_max",
            cfg.growth, cfg.random_part, cfg.amplitude, cfg.periods
        ),
        periods: cfg.periods,
        growth: cfg.growth,
        rel_tol: cfg.rel_tol,
        implicit_factor: cfg.implicit_factor,
        systems,
    })
}

/// Runs the study (allocates).
pub fn run(cfg: &StiffnessConfig) -> crate::Result<StiffnessData> {
    run_with(cfg, |_, _| {})
}

// ---------------------------------------------------------------------------------------------------------
// Table and charts (from the data only)

/// The table: one row per system, stiffness and scheme.
pub fn table(d: &StiffnessData) -> String {
    let head: Vec<String> = [
        "system",
        "k (N/m)",
        "omega_max (1/s)",
        "scheme",
        "max stable h (s)",
        "theory h (s)",
        "ratio",
        "outcome",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    let o = |v: Option<f64>| v.map_or("-".to_string(), |x| fmt::sig(x, 4));
    let mut rows = Vec::new();
    for s in &d.systems {
        for p in &s.points {
            for r in &p.schemes {
                rows.push(vec![
                    s.system.to_string(),
                    fmt::sig(p.stiffness, 4),
                    fmt::sig(p.omega_max, 4),
                    r.scheme.clone(),
                    o(r.max_stable_h),
                    o(r.theory_h),
                    o(r.ratio),
                    match r.outcome {
                        Outcome::Bisected => "bisected".into(),
                        Outcome::StableAtCap => format!("stable at cap {}", o(r.stable_up_to)),
                        Outcome::UnstableAtFloor => {
                            format!("unstable down to {}", o(r.unstable_at))
                        }
                    },
                ]);
            }
        }
    }
    let mut t = crate::output::aligned_table(&head, &rows);
    t.push_str(&format!("\nstable: {}\n", d.criterion));
    t
}

/// How the legend names a scheme's theoretical bound.
fn bound_name(system: &SystemData, scheme: &str) -> String {
    let damped = system.system == "damped-chain";
    match scheme {
        "symplectic-euler" | "velocity-verlet" => "2/ω_max".into(),
        "rk4" if !damped => "2√2/ω_max".into(),
        "euler" if damped => "minᵢ 2ζᵢ/ωᵢ".into(),
        _ => "|R(hλᵢ)| ≤ 1 on every mode".into(),
    }
}

/// The chart of one system: largest stable step against stiffness, log–log. Measured steps are markers
/// (symplectic Euler's larger, so that velocity Verlet's on the same bound stays visible inside them),
/// theoretical bounds dashed lines in the scheme's colour, one per distinct bound.
pub fn chart(d: &StiffnessData, s: &SystemData) -> Chart {
    let ks: Vec<f64> = s.points.iter().map(|p| p.stiffness).collect();
    let mut ys: Vec<f64> = Vec::new();
    for p in &s.points {
        for r in &p.schemes {
            ys.extend(r.stable_up_to);
            ys.extend(r.theory_h.filter(|t| *t > 0.0));
        }
    }
    let (klo, khi) = crate::render::plot::finite_range(ks.iter().copied()).unwrap_or((1.0, 10.0));
    let (ylo, yhi) = crate::render::plot::finite_range(ys.iter().copied()).unwrap_or((1e-4, 1.0));
    let mut c = Chart::new(
        format!("Largest stable step against stiffness: {}", s.system),
        Axis::log("spring stiffness k (N/m)", klo, khi),
        // Half a decade of room, so that no marker sits on the frame.
        Axis::log("largest stable step h (s)", ylo / 3.0, yhi * 3.0),
    );
    let frame = 1.0 / 60.0;
    if c.y.lo < frame && frame < c.y.hi {
        c.items.push(Item::Line {
            points: vec![(c.x.lo, frame), (c.x.hi, frame)],
            color: crate::render::plot::Color::LIGHT_GREY,
            width: 2,
            stroke: Stroke::Solid,
            marker: 0,
            label: Some("1/60 s (one frame at 60 Hz)".into()),
        });
    }
    let names: Vec<&str> = s
        .points
        .first()
        .map(|p| p.schemes.iter().map(|r| r.scheme.as_str()).collect())
        .unwrap_or_default();
    let mut drawn_bounds: Vec<Vec<(f64, f64)>> = Vec::new();
    let mut markers = Vec::new();
    for (i, name) in names.iter().enumerate() {
        // The same colour for a scheme in every system's chart.
        let col = color(DEFAULT_SCHEMES.iter().position(|n| n == name).unwrap_or(i));
        let of = |p: &PointData| p.schemes.iter().find(|r| r.scheme == *name).cloned();
        let pts = |f: &dyn Fn(&SchemeResult) -> Option<f64>| -> Vec<(f64, f64)> {
            s.points
                .iter()
                .filter_map(|p| of(p).and_then(|r| f(&r)).map(|h| (p.stiffness, h)))
                .collect()
        };
        let measured = pts(&|r| r.max_stable_h);
        let theory = pts(&|r| r.theory_h.filter(|t| *t > 0.0));
        let capped = pts(&|r| {
            (r.outcome == Outcome::StableAtCap)
                .then_some(r.stable_up_to)
                .flatten()
        });
        let floor = s.points.iter().any(|p| {
            of(p).is_some_and(|r| r.outcome == Outcome::UnstableAtFloor && r.theory_h == Some(0.0))
        });
        if !theory.is_empty() && !drawn_bounds.contains(&theory) {
            c.items.push(Item::Line {
                points: theory.clone(),
                color: col,
                width: 2,
                stroke: Stroke::Dashed,
                marker: 0,
                label: Some(format!("bound {}", bound_name(s, name))),
            });
            drawn_bounds.push(theory);
        }
        let dot = |points, r, label| Item::Line {
            points,
            color: col,
            width: 0,
            stroke: Stroke::None,
            marker: r,
            label: Some(label),
        };
        if !measured.is_empty() {
            let r = if *name == "symplectic-euler" { 9 } else { 5 };
            markers.push(dot(measured, r, format!("{name} (measured)")));
        }
        if !capped.is_empty() {
            markers.push(dot(
                capped,
                6,
                format!(
                    "{name}: stable at the cap {}×2/ω_max",
                    fmt::sig(d.implicit_factor, 3)
                ),
            ));
        }
        if floor {
            c.notes.push(format!(
                "{name}: unstable at every h ≥ (2/ω_max)/64 (theory 0)"
            ));
        }
    }
    // Markers on top of every line.
    c.items.extend(markers);
    for sk in &s.skipped {
        c.notes
            .push(format!("{}: not run (damping forces)", sk.scheme));
    }
    c
}

/// The study's figures, one per system.
pub fn figures(d: &StiffnessData) -> Vec<Figure> {
    d.systems
        .iter()
        .map(|s| Figure {
            stem: format!("stiffness-{}", s.system),
            title: format!("Largest stable step against stiffness: {}", s.system),
            caption: format!(
                "{}. For each stiffness, the largest step at which each scheme stays stable ({}), found by \
                 bisection to {} %; dashed lines are the theoretical bounds (2/ω_max for symplectic Euler and \
                 velocity Verlet, 2√2/ω_max for RK4 undamped, minᵢ 2ζᵢ/ωᵢ for Euler when damped).",
                s.description,
                d.criterion,
                fmt::sig(100.0 * d.rel_tol, 3)
            ),
            chart: chart(d, s),
        })
        .collect()
}

/// The study (see the module docs).
pub struct Stiffness;

impl super::Study for Stiffness {
    const NAME: &'static str = "stiffness";
    type Config = StiffnessConfig;
    type Data = StiffnessData;

    fn config(size: Size) -> crate::Result<StiffnessConfig> {
        Ok(StiffnessConfig::for_size(size))
    }

    /// One unit per system and stiffness.
    fn work(cfg: &StiffnessConfig) -> usize {
        3 * cfg.stiffnesses.len()
    }

    fn run(cfg: &StiffnessConfig, progress: &mut dyn FnMut(&str)) -> crate::Result<StiffnessData> {
        run_with(cfg, |sys, k| progress(&format!("{sys} k = {k}")))
    }

    fn figures(d: &StiffnessData, _: &str) -> Vec<Figure> {
        figures(d)
    }

    fn table(d: &StiffnessData) -> String {
        table(d)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::OnceLock;

    fn noise(n: usize, scale: f64, seed: u64) -> Vec<f64> {
        let mut s = seed;
        (0..n)
            .map(|_| scale * (2.0 * splitmix(&mut s) - 1.0))
            .collect()
    }

    /// One quick run shared by the tests (about a second at opt-level 3).
    fn quick() -> &'static StiffnessData {
        static D: OnceLock<StiffnessData> = OnceLock::new();
        D.get_or_init(|| run(&StiffnessConfig::quick()).expect("quick study runs"))
    }

    fn system(name: &str) -> &'static SystemData {
        quick()
            .systems
            .iter()
            .find(|s| s.system == name)
            .unwrap_or_else(|| panic!("system {name}"))
    }

    fn results<'a>(
        s: &'a SystemData,
        scheme: &'a str,
    ) -> impl Iterator<Item = (&'a PointData, &'a SchemeResult)> {
        s.points.iter().map(move |p| {
            let r = p
                .schemes
                .iter()
                .find(|r| r.scheme == scheme)
                .expect("scheme ran");
            (p, r)
        })
    }

    #[track_caller]
    fn within_5_percent(system_name: &str, scheme: &str) {
        for (p, r) in results(system(system_name), scheme) {
            let ratio = r.ratio.expect("bisected against a positive bound");
            assert!(
                (ratio - 1.0).abs() <= 0.05,
                "{system_name} {scheme} k = {}: measured {:?} vs theory {:?} (ratio {ratio})",
                p.stiffness,
                r.max_stable_h,
                r.theory_h
            );
            assert_eq!(r.outcome, Outcome::Bisected);
            let (lo, hi) = (r.max_stable_h.unwrap(), r.unstable_at.unwrap());
            assert!(lo < hi && hi / lo - 1.0 <= 0.005, "bracket [{lo}, {hi}]");
        }
    }

    #[test]
    fn undamped_chain_bounds_within_5_percent() {
        for s in ["symplectic-euler", "velocity-verlet", "rk4"] {
            within_5_percent("chain", s);
        }
    }

    #[test]
    fn euler_on_the_damped_chain_within_5_percent() {
        within_5_percent("damped-chain", "euler");
        within_5_percent("damped-chain", "rk4");
    }

    #[test]
    fn cloth_bounds_within_5_percent() {
        for s in ["symplectic-euler", "velocity-verlet", "rk4"] {
            within_5_percent("cloth", s);
        }
    }

    #[test]
    fn theory_matches_the_closed_forms() {
        for sys in ["chain", "cloth"] {
            for p in &system(sys).points {
                let w = p.omega_max;
                let th = |n: &str| p.schemes.iter().find(|r| r.scheme == n).unwrap().theory_h;
                for (n, want) in [
                    ("symplectic-euler", 2.0 / w),
                    ("velocity-verlet", 2.0 / w),
                    ("rk4", 2.0 * 2f64.sqrt() / w),
                    ("euler", 0.0),
                ] {
                    let got = th(n).expect("bounded");
                    assert!(
                        (got - want).abs() <= 1e-9 * want.max(1e-300),
                        "{sys} {n}: {got} vs {want}"
                    );
                }
                assert_eq!(th("implicit-euler"), None);
            }
        }
        // Damped chain: Euler's bound is minᵢ 2ζᵢ/ωᵢ = minᵢ (α + βωᵢ²)/ωᵢ², here from the modes directly.
        let cfg = StiffnessConfig::quick();
        for p in &system("damped-chain").points {
            let ch = Chain {
                n: cfg.chain_masses,
                m: cfg.mass,
                k: p.stiffness,
                c: p.spring_damping,
                d: p.drag,
            };
            let want = ch
                .modes()
                .into_iter()
                .map(|mu| {
                    let w = mu.sqrt();
                    let zeta = (ch.d / ch.m + ch.c / ch.k * mu) / (2.0 * w);
                    assert!(zeta < 1.0, "underdamped");
                    2.0 * zeta / w
                })
                .fold(f64::INFINITY, f64::min);
            let got = p
                .schemes
                .iter()
                .find(|r| r.scheme == "euler")
                .unwrap()
                .theory_h
                .unwrap();
            assert!((got - want).abs() <= 1e-9 * want, "{got} vs {want}");
            // ζ of the stiffest mode is the configured one.
            let w = ch.omega_max();
            let zeta_top = (ch.d / ch.m + ch.c / ch.k * w * w) / (2.0 * w);
            assert!((zeta_top - cfg.zeta_top).abs() < 1e-12);
        }
    }

    #[test]
    fn implicit_euler_stable_at_100_times_the_explicit_bound() {
        for s in &quick().systems {
            for (p, r) in results(s, "implicit-euler") {
                let cap = 100.0 * 2.0 / p.omega_max;
                assert_eq!(
                    r.outcome,
                    Outcome::StableAtCap,
                    "{} k = {}",
                    s.system,
                    p.stiffness
                );
                assert_eq!(r.max_stable_h, None);
                assert!((r.stable_up_to.unwrap() - cap).abs() <= 1e-12 * cap);
                assert!((p.cap_h - cap).abs() <= 1e-12 * cap);
            }
        }
    }

    #[test]
    fn explicit_euler_undamped_is_unstable_down_to_the_floor() {
        for sys in ["chain", "cloth"] {
            for (p, r) in results(system(sys), "euler") {
                assert_eq!(r.outcome, Outcome::UnstableAtFloor);
                assert_eq!((r.max_stable_h, r.stable_up_to), (None, None));
                assert_eq!(r.unstable_at, Some(p.floor_h));
            }
        }
    }

    #[test]
    fn verlet_family_is_skipped_on_the_damped_chain() {
        let names: Vec<&str> = system("damped-chain")
            .skipped
            .iter()
            .map(|s| s.scheme.as_str())
            .collect();
        assert_eq!(names, ["symplectic-euler", "velocity-verlet"]);
    }

    #[test]
    fn chain_closed_form_matches_a_dense_eigensolver() {
        let ch = Chain {
            n: 7,
            m: 0.02,
            k: 300.0,
            c: 0.0,
            d: 0.0,
        };
        let kmat = nalgebra::DMatrix::from_fn(7, 7, |i, j| match i.abs_diff(j) {
            0 => 2.0 * ch.k / ch.m,
            1 => -ch.k / ch.m,
            _ => 0.0,
        });
        let max = kmat.clone().symmetric_eigen().eigenvalues.max();
        assert!((max.sqrt() - ch.omega_max()).abs() < 1e-10 * ch.omega_max());
        // The top mode shape is its eigenvector: K φ = ω² φ.
        let phi = nalgebra::DVector::from_vec(ch.top_mode());
        let r = &kmat * &phi - &phi * ch.omega_max().powi(2);
        assert!(r.amax() < 1e-9 * max);
    }

    #[test]
    fn cloth_grid_is_an_equilibrium_and_its_derivatives_agree() {
        let cl = Cloth::new(5, 0.1, 0.01, 1000.0);
        let eq = cl.equilibrium();
        let n = eq.len();
        let mut a = vec![0.0; n];
        cl.acceleration(0.0, &eq, &vec![0.0; n], &mut a);
        assert!(a.iter().all(|x| x.abs() < 1e-9), "{a:?}");
        // The inlined force equals Spring::force, and the analytic Jacobian central differences.
        let mut y: Vec<f64> = eq.clone();
        y.extend(noise(n, 0.3, 5));
        for (i, d) in noise(n, 0.01, 4).into_iter().enumerate() {
            y[i] += d;
        }
        let (p, v) = y.split_at(n);
        cl.acceleration(0.0, p, v, &mut a);
        let mut want = vec![0.0; n];
        for s in cl.springs() {
            let f = s.force(
                cl.pos(p, s.i),
                cl.pos(p, s.j),
                cl.vel(v, s.i),
                cl.vel(v, s.j),
            ) / cl.m;
            for r in 0..3 {
                if let Some(i) = cl.free_index[s.i] {
                    want[3 * i + r] += f[r];
                }
                if let Some(j) = cl.free_index[s.j] {
                    want[3 * j + r] -= f[r];
                }
            }
        }
        let scale = want.iter().fold(0.0f64, |m, w| m.max(w.abs()));
        assert!(scale > 1.0);
        let diff = a
            .iter()
            .zip(&want)
            .fold(0.0f64, |m, (x, w)| m.max((x - w).abs()));
        assert!(diff <= 1e-12 * scale, "{diff} of {scale}");
        let dim = 2 * n;
        let mut jac = vec![0.0; dim * dim];
        assert!(cl.jacobian(0.0, &y, &mut jac));
        let (mut fp, mut fm) = (vec![0.0; dim], vec![0.0; dim]);
        for c in 0..dim {
            let e = 1e-7;
            let (mut yp, mut ym) = (y.clone(), y.clone());
            yp[c] += e;
            ym[c] -= e;
            cl.rhs(0.0, &yp, &mut fp);
            cl.rhs(0.0, &ym, &mut fm);
            for r in 0..dim {
                let fd = (fp[r] - fm[r]) / (2.0 * e);
                assert!(
                    (fd - jac[r + c * dim]).abs() < 1e-4 * (1.0 + fd.abs()),
                    "({r}, {c}): {fd} vs {}",
                    jac[r + c * dim]
                );
            }
        }
    }

    #[test]
    fn chain_jacobian_is_the_linear_map() {
        let ch = Chain {
            n: 4,
            m: 0.5,
            k: 20.0,
            c: 0.3,
            d: 0.1,
        };
        let mut jac = vec![0.0; 64];
        assert!(ch.jacobian(0.0, &[0.0; 8], &mut jac));
        let y = noise(8, 1.0, 2);
        let mut f = vec![0.0; 8];
        ch.rhs(0.0, &y, &mut f);
        for r in 0..8 {
            let jy: f64 = (0..8).map(|c| jac[r + c * 8] * y[c]).sum();
            assert!((jy - f[r]).abs() < 1e-12, "row {r}");
        }
    }

    #[test]
    fn bad_configs_name_the_field() {
        let bad = |cfg: StiffnessConfig, needle: &str| {
            let e = run(&cfg).expect_err("refused").to_string();
            assert!(e.contains(needle), "{e}");
        };
        bad(
            StiffnessConfig {
                stiffnesses: vec![10.0, -1.0],
                ..StiffnessConfig::quick()
            },
            "--stiffnesses",
        );
        bad(
            StiffnessConfig {
                stiffnesses: vec![],
                ..StiffnessConfig::quick()
            },
            "--stiffnesses",
        );
        bad(
            StiffnessConfig {
                schemes: vec!["nope".into()],
                ..StiffnessConfig::quick()
            },
            "--schemes",
        );
        bad(
            StiffnessConfig {
                schemes: vec!["dopri5".into()],
                ..StiffnessConfig::quick()
            },
            "adapts",
        );
        bad(
            StiffnessConfig {
                cloth_side: 2,
                ..StiffnessConfig::quick()
            },
            "cloth_side",
        );
        bad(
            StiffnessConfig {
                mass: f64::NAN,
                ..StiffnessConfig::quick()
            },
            "mass",
        );
    }

    #[test]
    fn figures_have_units_and_clean_labels() {
        let figs = figures(quick());
        assert_eq!(figs.len(), 3);
        for f in &figs {
            assert!(f.chart.x.label.contains("N/m") && f.chart.y.label.contains("(s)"));
            for l in f.chart.tick_labels() {
                let d = crate::fmt::significant_digits(&l).expect("numeric tick");
                assert!(d <= 4, "{}: {l}", f.stem);
            }
            crate::render::plot::render_svg(&f.chart, &f.stem).expect("renders");
        }
    }

    /// Cross-check of the study's hand-assembled cloth against the particle crate's `SpringSystem`. The
    /// same springs and boundary pins through `SpringSystem::new` give the same ω_max. `SpringSystem::cloth`
    /// is a different system, not a second construction of this one: its springs are at rest length (no
    /// pre-stretch) and it can pin only corners or one edge, so at rest its exact stiffness k·uuᵀ has no
    /// out-of-plane part: every z-mode has ω = 0, where the study's pre-stretched cloth has none. Its ω_max
    /// (an in-plane mode) is still close to the study's: measured 0.13 % below it at k = 10 and 10⁴ N/m on
    /// the 5 × 5 grid, the net of the two differences (the study's pre-stretch adds k(1 − L/l) = 0.1k
    /// across every structural and shear spring; its pins hold the whole boundary, not four corners).
    #[test]
    fn cloth_omega_max_agrees_with_the_particle_crates_spring_system() {
        use stepwise_particles::cloth::{
            AnchorPath, ClothParams, Corner, Pin, SpringKind, SpringSystem,
        };
        let cfg = StiffnessConfig::quick();
        let (side, a, m) = (cfg.cloth_side, cfg.spacing, cfg.mass);
        let n = side * side;
        for &k in &cfg.stiffnesses {
            let cl = Cloth::new(side, a, m, k);
            let (lambdas, _) = cl.modes();
            let w_study = lambdas.iter().fold(0.0f64, |w, &l| w.max(l)).sqrt();
            let w_min_study = lambdas.iter().fold(f64::INFINITY, |w, &l| w.min(l)).sqrt();
            let pins = (0..n)
                .filter(|&g| cl.free_index[g].is_none())
                .map(|g| Pin {
                    particle: g,
                    path: AnchorPath::Fixed(cl.rest[g]),
                })
                .collect();
            let sys = SpringSystem::new(
                cl.rest.clone(),
                vec![Vec3::zeros(); n],
                vec![m; n],
                cl.springs.clone(),
                pins,
            )
            .expect("the study's springs are a valid spring system");
            let y = sys.initial_state();
            let (x, v) = y.split_at(y.len() / 2);
            let w_sys = sys.omega_max(0.0, x, v);
            assert!(
                (w_sys / w_study - 1.0).abs() < 1e-10,
                "k = {k}: study ω_max {w_study} vs SpringSystem::new {w_sys}"
            );
            assert!(
                w_min_study > 0.0,
                "k = {k}: the study's cloth has a zero mode"
            );
            // SpringSystem::cloth on the same grid, stiffnesses and masses, undamped, all four corners pinned.
            let grid = ClothParams {
                width: a * (side - 1) as f64,
                height: a * (side - 1) as f64,
                nx: side,
                ny: side,
                mass: m * n as f64,
                structural: SpringKind::new(k, 0.0),
                shear: SpringKind::new(SHEAR_RATIO * k, 0.0),
                bending: SpringKind::new(BEND_RATIO * k, 0.0),
                origin: Vec3::zeros(),
                u_axis: Vec3::x(),
                v_axis: Vec3::y(),
                pinned_corners: vec![
                    Corner::TopLeft,
                    Corner::TopRight,
                    Corner::BottomLeft,
                    Corner::BottomRight,
                ],
                pinned_edge: None,
            };
            let sc = SpringSystem::cloth(&grid).expect("valid cloth");
            let y = sc.initial_state();
            let (x, v) = y.split_at(y.len() / 2);
            let modes = sc.normal_modes(0.0, x, v);
            let w_max = modes.last().map_or(0.0, |md| md.omega);
            let zero = modes.iter().filter(|md| md.omega < 1e-6 * w_max).count();
            eprintln!(
                "k = {k}: ω_max {w_study} (study), {w_sys} (SpringSystem::new); SpringSystem::cloth \
                 ω_max {w_max}, {zero} of {} modes zero",
                modes.len()
            );
            assert!(
                zero == n - 4,
                "k = {k}: {zero} zero modes, expected one per free particle ({})",
                n - 4
            );
            assert!(
                (w_max / w_study - 1.0).abs() < 0.01,
                "k = {k}: SpringSystem::cloth ω_max {w_max} vs the study's {w_study}"
            );
        }
    }
}
