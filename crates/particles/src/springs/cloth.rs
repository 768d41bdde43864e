// Long file: one type, SpringSystem, whose builders, accessors, forces, dense Jacobian assembly and ODE impls
// share its private layout (free/pinned particle indexing); the sparse Jacobian is apart in cloth_ode.rs.
//! Spring systems — ropes, chains and cloth — as one ODE over their free particles, with the analytic force
//! Jacobian that implicit integration needs.
//!
//! # Building a system
//!
//! - [`SpringSystem::chain`] from [`ChainParams`]: n particles on a line joined by n − 1 equal springs,
//!   either end optionally pinned.
//! - [`SpringSystem::cloth`] from [`ClothParams`]: an nx × ny grid with structural (grid neighbours), shear
//!   (diagonals) and bending (every second neighbour) springs, each family with its own [`SpringKind`]
//!   stiffness and damping (stiffness 0 leaves the family out), pinned corners ([`Corner`]) and/or a whole
//!   [`Edge`].
//! - [`SpringSystem::taut_cloth`] from [`TautClothParams`]: a flat grid pinned on its whole boundary, its
//!   structural and shear springs pre-stretched (out-of-plane stiffness at rest; for stability analysis).
//! - [`SpringSystem::new`] from any particles, [`Spring`]s and [`Pin`]s.
//!
//! Every constructor validates its input and returns [`Error::InvalidInput`] naming the field. Then
//! [`with_gravity`](SpringSystem::with_gravity), [`with_drag`](SpringSystem::with_drag) (air drag −d·v on
//! every free particle) and [`with_definiteness`](SpringSystem::with_definiteness) (which Jacobian
//! [`Problem::jacobian`] and the implicit stepper use) adjust it.
//!
//! # The state
//!
//! Pinned particles are **removed from the unknowns** (no penalty springs): they follow their
//! [`AnchorPath`] exactly, and only the m free particles are integrated. The ODE state has dimension 6m and
//! is laid out as `[p; v]` (positions of the free particles in the order of
//! [`free_particles`](SpringSystem::free_particles), x, y, z each, then their velocities), the particle
//! crate's and the ODE crate's second-order convention. [`initial_state`](SpringSystem::initial_state)
//! gives the state the builder made; [`positions_at`](SpringSystem::positions_at) turns a state back into
//! every particle's position (pinned ones from their paths).
//!
//! # Forces and Jacobians
//!
//! With f(x, v) the force on the free particles (springs, gravity, drag; anchors at time t),
//! [`forces_into`](SpringSystem::forces_into) evaluates f, and
//! [`jacobian_blocks`](SpringSystem::jacobian_blocks) the per-spring 3×3 blocks of ∂f/∂x and ∂f/∂v
//! (see [`crate::springs::spring`] for the formulas); [`dense_jacobians`](SpringSystem::dense_jacobians) assembles
//! them into dense 3m×3m matrices (small systems, analysis), and
//! [`normal_modes`](SpringSystem::normal_modes) gives the angular frequencies ωᵢ and damping ratios ζᵢ of
//! the linearisation (for stability bounds such as 2/ω_max).
//!
//! # Integrating
//!
//! A `SpringSystem` is a [`Problem`] (with its analytic Jacobian, in the chosen [`Definiteness`]) and a
//! [`SecondOrder`] problem, so every scheme of `stepwise-ode` runs on it:
//!
//! ```
//! use stepwise_ode::{FixedOptions, Scheme, solve_fixed};
//! use stepwise_particles::cloth::{ChainParams, SpringSystem};
//!
//! // A 10-particle chain pinned at both ends, sagging under gravity.
//! let chain = SpringSystem::chain(&ChainParams {
//!     n: 10,
//!     stiffness: 500.0,
//!     ..ChainParams::default()
//! })?
//! .with_gravity([0.0, -9.81, 0.0].into());
//! let y0 = chain.initial_state();
//! let scheme = Scheme::by_name("velocity-verlet")?;
//! let sol = solve_fixed(&chain, &scheme, 0.0, &y0, &FixedOptions::new(1e-3, 0.1)?)?;
//! // Undamped and pinned at fixed points: the energy stays close to its start.
//! let (e0, e1) = (chain.energy(0.0, &y0), chain.energy(0.1, sol.last()));
//! assert!((e1 - e0).abs() < 1e-3 * e0.abs().max(1.0));
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! Baraff and Witkin's one-solve implicit step on the sparse block system, with obstacles, is
//! `crate::springs::baraff_witkin` (see `docs/cloth.md`).

use crate::springs::spring::{Definiteness, Spring, SpringJacobian};
pub use crate::springs::taut::TautClothParams;
use crate::{Error, Vec3};
use nalgebra::{DMatrix, Matrix3};
use stepwise_ode::Problem;
use stepwise_ode::problem::SecondOrder;
use stepwise_ode::sparsity::Pattern;

/// A prescribed path x(t) of a pinned particle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum AnchorPath {
    /// Fixed at a point.
    Fixed(Vec3),
    /// x(t) = start + velocity · t.
    Linear {
        /// Position at t = 0 (m).
        start: Vec3,
        /// Constant velocity (m/s).
        velocity: Vec3,
    },
    /// x(t) = center + amplitude · sin(ω t + phase).
    Sinusoid {
        /// Centre of the oscillation (m).
        center: Vec3,
        /// Amplitude vector (m).
        amplitude: Vec3,
        /// Angular frequency ω (rad/s).
        omega: f64,
        /// Phase (rad).
        phase: f64,
    },
}

impl AnchorPath {
    /// The position at time t.
    pub fn position(&self, t: f64) -> Vec3 {
        match *self {
            AnchorPath::Fixed(p) => p,
            AnchorPath::Linear { start, velocity } => start + velocity * t,
            AnchorPath::Sinusoid {
                center,
                amplitude,
                omega,
                phase,
            } => center + amplitude * (omega * t + phase).sin(),
        }
    }

    /// The velocity at time t.
    pub fn velocity(&self, t: f64) -> Vec3 {
        match *self {
            AnchorPath::Fixed(_) => Vec3::zeros(),
            AnchorPath::Linear { velocity, .. } => velocity,
            AnchorPath::Sinusoid {
                amplitude,
                omega,
                phase,
                ..
            } => amplitude * (omega * (omega * t + phase).cos()),
        }
    }

    /// `true` for a fixed point (the anchor then contributes no motion term).
    pub fn is_fixed(&self) -> bool {
        matches!(self, AnchorPath::Fixed(_))
    }

    fn check(&self, field: &str) -> Result<(), Error> {
        let finite = |v: &Vec3| v.iter().all(|x| x.is_finite());
        let ok = match self {
            AnchorPath::Fixed(p) => finite(p),
            AnchorPath::Linear { start, velocity } => finite(start) && finite(velocity),
            AnchorPath::Sinusoid {
                center,
                amplitude,
                omega,
                phase,
            } => finite(center) && finite(amplitude) && omega.is_finite() && phase.is_finite(),
        };
        if ok {
            Ok(())
        } else {
            Err(Error::invalid(field, "anchor path values must be finite"))
        }
    }
}

/// A pinned particle and the path it follows.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pin {
    /// Index of the particle.
    pub particle: usize,
    /// Its prescribed path.
    pub path: AnchorPath,
}

/// Where one end of a spring is: a free particle (its index among the unknowns) or a pin.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum End {
    /// The k-th free particle.
    Free(usize),
    /// The k-th pin of [`SpringSystem::pins`].
    Pinned(usize),
}

/// Stiffness and damping of one spring family.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpringKind {
    /// Stiffness k (N/m, ≥ 0; 0 leaves the family out).
    pub stiffness: f64,
    /// Damping c along the spring (N·s/m, ≥ 0).
    pub damping: f64,
}

impl SpringKind {
    /// A family of stiffness k and damping c.
    pub const fn new(stiffness: f64, damping: f64) -> Self {
        Self { stiffness, damping }
    }
}

/// A chain (rope) of `n` particles along `direction` from `start`, `spacing` apart, joined by springs of
/// rest length `rest_length`. With `spacing == rest_length` it starts unstretched.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ChainParams {
    /// Number of particles (≥ 2).
    pub n: usize,
    /// Mass of each particle (kg, > 0).
    pub mass: f64,
    /// Spring stiffness k (N/m, ≥ 0).
    pub stiffness: f64,
    /// Spring damping c (N·s/m, ≥ 0).
    pub damping: f64,
    /// Rest length L of each spring (m, ≥ 0).
    pub rest_length: f64,
    /// Initial distance between neighbours (m, ≥ 0).
    pub spacing: f64,
    /// Position of particle 0 (m).
    pub start: Vec3,
    /// Direction of the chain (normalised by the builder; must be non-zero).
    pub direction: Vec3,
    /// Pin particle 0 at its start position.
    pub pin_first: bool,
    /// Pin particle n − 1 at its start position.
    pub pin_last: bool,
}

impl Default for ChainParams {
    /// 10 particles of 0.1 kg, k = 100 N/m, no damping, 0.1 m apart at rest length, along +x from the origin,
    /// both ends pinned.
    fn default() -> Self {
        Self {
            n: 10,
            mass: 0.1,
            stiffness: 100.0,
            damping: 0.0,
            rest_length: 0.1,
            spacing: 0.1,
            start: Vec3::zeros(),
            direction: Vec3::x(),
            pin_first: true,
            pin_last: true,
        }
    }
}

/// A corner of a cloth grid. Row 0 (particles `origin + i·Δu·u_axis`) is the *top* row and column 0 the
/// *left* column; with `v_axis` pointing down the names match the picture.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Corner {
    /// Row 0, column 0 (the origin).
    TopLeft,
    /// Row 0, column nx − 1.
    TopRight,
    /// Row ny − 1, column 0.
    BottomLeft,
    /// Row ny − 1, column nx − 1.
    BottomRight,
}

/// An edge of a cloth grid (see [`Corner`] for the naming).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Edge {
    /// Row 0.
    Top,
    /// Row ny − 1.
    Bottom,
    /// Column 0.
    Left,
    /// Column nx − 1.
    Right,
}

/// A rectangular cloth: `nx × ny` particles spanning `width × height` from `origin` along the unit vectors
/// `u_axis` (width, columns i) and `v_axis` (height, rows j). Particle (i, j) has index `j * nx + i`
/// ([`ClothParams::index`]); rest lengths are the initial distances, so the cloth starts unstretched.
#[derive(Debug, Clone, PartialEq)]
pub struct ClothParams {
    /// Size along `u_axis` (m, > 0).
    pub width: f64,
    /// Size along `v_axis` (m, > 0).
    pub height: f64,
    /// Particles along the width (≥ 2).
    pub nx: usize,
    /// Particles along the height (≥ 2).
    pub ny: usize,
    /// Total mass (kg, > 0), shared equally by the particles.
    pub mass: f64,
    /// Springs between grid neighbours (i, j)–(i+1, j) and (i, j)–(i, j+1).
    pub structural: SpringKind,
    /// Springs along both diagonals of every grid cell.
    pub shear: SpringKind,
    /// Springs between every second neighbour, (i, j)–(i+2, j) and (i, j)–(i, j+2).
    pub bending: SpringKind,
    /// Position of particle (0, 0) (m).
    pub origin: Vec3,
    /// Direction of the width (normalised by the builder).
    pub u_axis: Vec3,
    /// Direction of the height (normalised by the builder; must not be parallel to `u_axis`).
    pub v_axis: Vec3,
    /// Corners pinned at their initial positions.
    pub pinned_corners: Vec<Corner>,
    /// An edge pinned at its initial positions, if any.
    pub pinned_edge: Option<Edge>,
}

impl Default for ClothParams {
    /// A 1 m × 1 m, 16 × 16 cloth of 0.5 kg hanging in the xy-plane from (0, 1, 0) (v pointing down −y),
    /// structural/shear/bending stiffness 1000/300/50 N/m with a little damping, its two top corners pinned.
    fn default() -> Self {
        Self {
            width: 1.0,
            height: 1.0,
            nx: 16,
            ny: 16,
            mass: 0.5,
            structural: SpringKind::new(1000.0, 0.5),
            shear: SpringKind::new(300.0, 0.2),
            bending: SpringKind::new(50.0, 0.05),
            origin: Vec3::new(0.0, 1.0, 0.0),
            u_axis: Vec3::x(),
            v_axis: -Vec3::y(),
            pinned_corners: vec![Corner::TopLeft, Corner::TopRight],
            pinned_edge: None,
        }
    }
}

impl ClothParams {
    /// The particle index of grid point (i, j) (column i, row j).
    pub fn index(&self, i: usize, j: usize) -> usize {
        j * self.nx + i
    }
}

/// One mode of the linearised system M ẍ = K x + D ẋ (K = ∂f/∂x, D = ∂f/∂v).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Mode {
    /// Angular frequency ω = √λ of the generalised eigenproblem −K φ = λ M φ (rad/s; 0 for a zero or
    /// negative λ, e.g. a slack transverse mode).
    pub omega: f64,
    /// Damping ratio ζ = −φᵀDφ / (2ω) of the mass-normalised mode φ (exact when D is a combination of M and
    /// K, as for a uniform chain at rest with c/k the same for every spring; infinite when ω = 0).
    pub zeta: f64,
}

/// Particles joined by [`Spring`]s, some pinned to [`AnchorPath`]s, under gravity and drag: see the
/// [module documentation](self).
#[derive(Debug, Clone)]
pub struct SpringSystem {
    /// Initial position of every particle.
    positions: Vec<Vec3>,
    /// Initial velocity of every particle.
    velocities: Vec<Vec3>,
    masses: Vec<f64>,
    springs: Vec<Spring>,
    /// Both ends of every spring, in the same order.
    ends: Vec<[End; 2]>,
    pins: Vec<Pin>,
    /// Particle index → its end (free index or pin index).
    role: Vec<End>,
    /// Free index → particle index.
    free: Vec<usize>,
    gravity: Vec3,
    drag: f64,
    definiteness: Definiteness,
}

fn finite3(v: &Vec3) -> bool {
    v.iter().all(|x| x.is_finite())
}

fn nonneg(x: f64, field: &str) -> Result<(), Error> {
    if x.is_finite() && x >= 0.0 {
        Ok(())
    } else {
        Err(Error::invalid(
            field,
            format!("must be finite and ≥ 0, got {x}"),
        ))
    }
}

fn positive(x: f64, field: &str) -> Result<(), Error> {
    if x.is_finite() && x > 0.0 {
        Ok(())
    } else {
        Err(Error::invalid(
            field,
            format!("must be finite and > 0, got {x}"),
        ))
    }
}

fn unit(v: Vec3, field: &str) -> Result<Vec3, Error> {
    let l = v.norm();
    if finite3(&v) && l > 0.0 {
        Ok(v / l)
    } else {
        Err(Error::invalid(
            field,
            format!("must be a finite non-zero vector, got {v:?}"),
        ))
    }
}

impl SpringSystem {
    /// A system from explicit particles (positions, velocities, masses), springs and pins. Validates:
    /// equal lengths, finite values, masses > 0, spring indices in range and distinct ends, stiffness,
    /// damping and rest length ≥ 0, at most one pin per particle. A pinned particle's initial position and
    /// velocity are taken from its path at t = 0. Allocates.
    pub fn new(
        positions: Vec<Vec3>,
        velocities: Vec<Vec3>,
        masses: Vec<f64>,
        springs: Vec<Spring>,
        pins: Vec<Pin>,
    ) -> Result<Self, Error> {
        let n = positions.len();
        if velocities.len() != n || masses.len() != n {
            return Err(Error::invalid(
                "particles",
                format!(
                    "{n} positions, {} velocities and {} masses: the lengths must agree",
                    velocities.len(),
                    masses.len()
                ),
            ));
        }
        for k in 0..n {
            if !finite3(&positions[k]) || !finite3(&velocities[k]) {
                return Err(Error::invalid(
                    format!("particles[{k}]"),
                    "position and velocity must be finite",
                ));
            }
            positive(masses[k], &format!("particles[{k}].mass"))?;
        }
        for (s, sp) in springs.iter().enumerate() {
            if sp.i >= n || sp.j >= n || sp.i == sp.j {
                return Err(Error::invalid(
                    format!("springs[{s}]"),
                    format!(
                        "ends ({}, {}) must be two distinct particles below {n}",
                        sp.i, sp.j
                    ),
                ));
            }
            nonneg(sp.stiffness, &format!("springs[{s}].stiffness"))?;
            nonneg(sp.damping, &format!("springs[{s}].damping"))?;
            nonneg(sp.rest_length, &format!("springs[{s}].rest_length"))?;
        }
        let mut role = vec![End::Free(usize::MAX); n];
        for (p, pin) in pins.iter().enumerate() {
            if pin.particle >= n {
                return Err(Error::invalid(
                    format!("pins[{p}].particle"),
                    format!("particle {} is out of range (n = {n})", pin.particle),
                ));
            }
            if matches!(role[pin.particle], End::Pinned(_)) {
                return Err(Error::invalid(
                    format!("pins[{p}].particle"),
                    format!("particle {} is pinned twice", pin.particle),
                ));
            }
            pin.path.check(&format!("pins[{p}].path"))?;
            role[pin.particle] = End::Pinned(p);
        }
        let mut free = Vec::with_capacity(n);
        for (k, r) in role.iter_mut().enumerate() {
            if let End::Free(_) = r {
                *r = End::Free(free.len());
                free.push(k);
            }
        }
        let ends = springs.iter().map(|s| [role[s.i], role[s.j]]).collect();
        let mut positions = positions;
        let mut velocities = velocities;
        for pin in &pins {
            positions[pin.particle] = pin.path.position(0.0);
            velocities[pin.particle] = pin.path.velocity(0.0);
        }
        Ok(Self {
            positions,
            velocities,
            masses,
            springs,
            ends,
            pins,
            role,
            free,
            gravity: Vec3::zeros(),
            drag: 0.0,
            definiteness: Definiteness::default(),
        })
    }

    /// A chain (rope): see [`ChainParams`]. Spring s joins particles s and s + 1.
    pub fn chain(p: &ChainParams) -> Result<Self, Error> {
        if p.n < 2 {
            return Err(Error::invalid(
                "chain.n",
                format!("a chain needs at least 2 particles, got {}", p.n),
            ));
        }
        positive(p.mass, "chain.mass")?;
        nonneg(p.stiffness, "chain.stiffness")?;
        nonneg(p.damping, "chain.damping")?;
        nonneg(p.rest_length, "chain.rest_length")?;
        nonneg(p.spacing, "chain.spacing")?;
        if !finite3(&p.start) {
            return Err(Error::invalid("chain.start", "must be finite"));
        }
        let dir = unit(p.direction, "chain.direction")?;
        let positions: Vec<Vec3> = (0..p.n)
            .map(|k| p.start + dir * (p.spacing * k as f64))
            .collect();
        let springs = (0..p.n - 1)
            .map(|k| Spring {
                i: k,
                j: k + 1,
                rest_length: p.rest_length,
                stiffness: p.stiffness,
                damping: p.damping,
            })
            .collect();
        let mut pins = Vec::new();
        if p.pin_first {
            pins.push(Pin {
                particle: 0,
                path: AnchorPath::Fixed(positions[0]),
            });
        }
        if p.pin_last {
            pins.push(Pin {
                particle: p.n - 1,
                path: AnchorPath::Fixed(positions[p.n - 1]),
            });
        }
        Self::new(
            positions,
            vec![Vec3::zeros(); p.n],
            vec![p.mass; p.n],
            springs,
            pins,
        )
    }

    /// A rectangular cloth: see [`ClothParams`]. Springs come in the order structural, shear, bending.
    pub fn cloth(p: &ClothParams) -> Result<Self, Error> {
        if p.nx < 2 || p.ny < 2 {
            return Err(Error::invalid(
                "cloth.resolution",
                format!("needs at least 2 × 2 particles, got {} × {}", p.nx, p.ny),
            ));
        }
        positive(p.width, "cloth.width")?;
        positive(p.height, "cloth.height")?;
        positive(p.mass, "cloth.mass")?;
        for (name, k) in [
            ("structural", p.structural),
            ("shear", p.shear),
            ("bending", p.bending),
        ] {
            nonneg(k.stiffness, &format!("cloth.{name}.stiffness"))?;
            nonneg(k.damping, &format!("cloth.{name}.damping"))?;
        }
        if !finite3(&p.origin) {
            return Err(Error::invalid("cloth.origin", "must be finite"));
        }
        let u = unit(p.u_axis, "cloth.u_axis")?;
        let v = unit(p.v_axis, "cloth.v_axis")?;
        if u.cross(&v).norm() < 1e-6 {
            return Err(Error::invalid(
                "cloth.v_axis",
                "must not be parallel to u_axis",
            ));
        }
        let (nx, ny) = (p.nx, p.ny);
        let (du, dv) = (p.width / (nx - 1) as f64, p.height / (ny - 1) as f64);
        let mut positions = Vec::with_capacity(nx * ny);
        for j in 0..ny {
            for i in 0..nx {
                positions.push(p.origin + u * (du * i as f64) + v * (dv * j as f64));
            }
        }
        let mut springs = Vec::new();
        let mut add = |a: usize, b: usize, kind: SpringKind, positions: &[Vec3]| {
            if kind.stiffness > 0.0 || kind.damping > 0.0 {
                springs.push(Spring {
                    i: a,
                    j: b,
                    rest_length: (positions[b] - positions[a]).norm(),
                    stiffness: kind.stiffness,
                    damping: kind.damping,
                });
            }
        };
        let idx = |i: usize, j: usize| j * nx + i;
        for j in 0..ny {
            for i in 0..nx {
                if i + 1 < nx {
                    add(idx(i, j), idx(i + 1, j), p.structural, &positions);
                }
                if j + 1 < ny {
                    add(idx(i, j), idx(i, j + 1), p.structural, &positions);
                }
            }
        }
        for j in 0..ny - 1 {
            for i in 0..nx - 1 {
                add(idx(i, j), idx(i + 1, j + 1), p.shear, &positions);
                add(idx(i + 1, j), idx(i, j + 1), p.shear, &positions);
            }
        }
        for j in 0..ny {
            for i in 0..nx {
                if i + 2 < nx {
                    add(idx(i, j), idx(i + 2, j), p.bending, &positions);
                }
                if j + 2 < ny {
                    add(idx(i, j), idx(i, j + 2), p.bending, &positions);
                }
            }
        }
        let mut pinned: Vec<usize> = p
            .pinned_corners
            .iter()
            .map(|c| match c {
                Corner::TopLeft => idx(0, 0),
                Corner::TopRight => idx(nx - 1, 0),
                Corner::BottomLeft => idx(0, ny - 1),
                Corner::BottomRight => idx(nx - 1, ny - 1),
            })
            .collect();
        match p.pinned_edge {
            Some(Edge::Top) => pinned.extend((0..nx).map(|i| idx(i, 0))),
            Some(Edge::Bottom) => pinned.extend((0..nx).map(|i| idx(i, ny - 1))),
            Some(Edge::Left) => pinned.extend((0..ny).map(|j| idx(0, j))),
            Some(Edge::Right) => pinned.extend((0..ny).map(|j| idx(nx - 1, j))),
            None => {}
        }
        pinned.sort_unstable();
        pinned.dedup();
        let pins = pinned
            .into_iter()
            .map(|k| Pin {
                particle: k,
                path: AnchorPath::Fixed(positions[k]),
            })
            .collect();
        let n = nx * ny;
        Self::new(
            positions,
            vec![Vec3::zeros(); n],
            vec![p.mass / n as f64; n],
            springs,
            pins,
        )
    }

    /// Uniform gravitational acceleration g (m/s²) on every free particle.
    pub fn with_gravity(mut self, g: Vec3) -> Self {
        self.gravity = g;
        self
    }

    /// Air drag −d·v on every free particle (d in N·s/m, ≥ 0; a negative or non-finite d is clamped to 0).
    pub fn with_drag(mut self, d: f64) -> Self {
        self.drag = if d.is_finite() { d.max(0.0) } else { 0.0 };
        self
    }

    /// Which spring Jacobian [`Problem::jacobian`], [`dense_jacobians`](Self::dense_jacobians) and the
    /// implicit stepper use (default [`Definiteness::ClampCompressed`]).
    pub fn with_definiteness(mut self, mode: Definiteness) -> Self {
        self.definiteness = mode;
        self
    }

    /// Replaces the path of pin `k` (e.g. to make a fixed corner move). The builder pins at fixed points.
    pub fn set_pin_path(&mut self, k: usize, path: AnchorPath) -> Result<(), Error> {
        path.check(&format!("pins[{k}].path"))?;
        let Some(pin) = self.pins.get_mut(k) else {
            return Err(Error::invalid(
                "pin",
                format!("pin {k} does not exist ({} pins)", self.pins.len()),
            ));
        };
        pin.path = path;
        self.positions[pin.particle] = path.position(0.0);
        self.velocities[pin.particle] = path.velocity(0.0);
        Ok(())
    }

    /// Sets the initial velocity of every free particle (e.g. a kick); pinned ones follow their paths.
    pub fn set_initial_velocity(&mut self, particle: usize, v: Vec3) -> Result<(), Error> {
        if particle >= self.masses.len() || !finite3(&v) {
            return Err(Error::invalid(
                "velocity",
                format!("particle {particle} out of range or velocity not finite"),
            ));
        }
        if let End::Free(_) = self.role[particle] {
            self.velocities[particle] = v;
        }
        Ok(())
    }

    /// Sets the initial position of a free particle (e.g. to start a chain displaced or compressed).
    pub fn set_initial_position(&mut self, particle: usize, x: Vec3) -> Result<(), Error> {
        if particle >= self.masses.len() || !finite3(&x) {
            return Err(Error::invalid(
                "position",
                format!("particle {particle} out of range or position not finite"),
            ));
        }
        if let End::Free(_) = self.role[particle] {
            self.positions[particle] = x;
        }
        Ok(())
    }

    /// Number of particles, pinned or free.
    pub fn n_particles(&self) -> usize {
        self.masses.len()
    }

    /// Number m of free particles (the unknowns).
    pub fn n_free(&self) -> usize {
        self.free.len()
    }

    /// The particle index of each free particle, in state order.
    pub fn free_particles(&self) -> &[usize] {
        &self.free
    }

    /// Whether particle k is a free unknown (with its free index) or pinned (with its pin index).
    pub fn role(&self, particle: usize) -> End {
        self.role[particle]
    }

    /// The springs.
    pub fn springs(&self) -> &[Spring] {
        &self.springs
    }

    /// The ends of every spring ([`End::Free`] or [`End::Pinned`]), in spring order.
    pub fn spring_ends(&self) -> &[[End; 2]] {
        &self.ends
    }

    /// The pins.
    pub fn pins(&self) -> &[Pin] {
        &self.pins
    }

    /// Every particle's mass.
    pub fn masses(&self) -> &[f64] {
        &self.masses
    }

    /// The mass of the k-th free particle.
    pub fn free_mass(&self, k: usize) -> f64 {
        self.masses[self.free[k]]
    }

    /// Gravity g.
    pub fn gravity(&self) -> Vec3 {
        self.gravity
    }

    /// Drag coefficient d.
    pub fn drag(&self) -> f64 {
        self.drag
    }

    /// The Jacobian mode in use.
    pub fn definiteness(&self) -> Definiteness {
        self.definiteness
    }

    /// Length 6m of the ODE state `[p; v]`.
    pub fn state_len(&self) -> usize {
        6 * self.free.len()
    }

    /// The initial state `[p; v]` of the free particles. Allocates.
    pub fn initial_state(&self) -> Vec<f64> {
        let m = self.free.len();
        let mut y = vec![0.0; 6 * m];
        for (k, &p) in self.free.iter().enumerate() {
            for c in 0..3 {
                y[3 * k + c] = self.positions[p][c];
                y[3 * m + 3 * k + c] = self.velocities[p][c];
            }
        }
        y
    }

    /// Every particle's position at time t for the free positions `x` (3m values, the first half of a
    /// state): free ones from `x`, pinned ones from their paths. `out` has one entry per particle.
    pub fn positions_at(&self, t: f64, x: &[f64], out: &mut [Vec3]) {
        for (k, r) in self.role.iter().enumerate() {
            out[k] = match *r {
                End::Free(f) => Vec3::new(x[3 * f], x[3 * f + 1], x[3 * f + 2]),
                End::Pinned(p) => self.pins[p].path.position(t),
            };
        }
    }

    /// Position and velocity of a spring end at time t (always inlined: the force loop's hot path).
    #[inline(always)]
    fn end_state(&self, e: End, t: f64, x: &[f64], v: &[f64]) -> (Vec3, Vec3) {
        match e {
            End::Free(f) => (
                Vec3::new(x[3 * f], x[3 * f + 1], x[3 * f + 2]),
                Vec3::new(v[3 * f], v[3 * f + 1], v[3 * f + 2]),
            ),
            End::Pinned(p) => {
                let path = &self.pins[p].path;
                (path.position(t), path.velocity(t))
            }
        }
    }

    /// Writes the force on every free particle (3m values) at time t, free positions `x` and velocities
    /// `v` (3m values each): springs, m·g and −d·v. Never allocates.
    pub fn forces_into(&self, t: f64, x: &[f64], v: &[f64], f: &mut [f64]) {
        for (k, &p) in self.free.iter().enumerate() {
            let m = self.masses[p];
            for c in 0..3 {
                f[3 * k + c] = m * self.gravity[c] - self.drag * v[3 * k + c];
            }
        }
        for (s, ends) in self.springs.iter().zip(&self.ends) {
            let (xi, vi) = self.end_state(ends[0], t, x, v);
            let (xj, vj) = self.end_state(ends[1], t, x, v);
            // An undamped spring skips the dashpot term (0·(wᵀu) = ±0 adds nothing for finite velocities,
            // so the forces are the same bit for bit), the common case of stiff cloth and chains.
            let fi = if s.damping == 0.0 {
                s.elastic_force(xi, xj)
            } else {
                s.force(xi, xj, vi, vj)
            };
            if let End::Free(a) = ends[0] {
                for c in 0..3 {
                    f[3 * a + c] += fi[c];
                }
            }
            if let End::Free(b) = ends[1] {
                for c in 0..3 {
                    f[3 * b + c] -= fi[c];
                }
            }
        }
    }

    /// The Jacobian blocks of spring `s` at time t and free state (x, v), in the system's
    /// [`Definiteness`] (see [`SpringJacobian`] for how its K and D enter the four blocks).
    pub fn jacobian_blocks(&self, s: usize, t: f64, x: &[f64], v: &[f64]) -> SpringJacobian {
        let ends = self.ends[s];
        let (xi, vi) = self.end_state(ends[0], t, x, v);
        let (xj, vj) = self.end_state(ends[1], t, x, v);
        self.springs[s].jacobian(xi, xj, vi, vj, self.definiteness)
    }

    /// Dense ∂f/∂x and ∂f/∂v on the free particles (3m × 3m each, column-major), in the system's
    /// [`Definiteness`]. Allocates; O(m²) memory — for small systems and analysis.
    pub fn dense_jacobians(&self, t: f64, x: &[f64], v: &[f64]) -> (Vec<f64>, Vec<f64>) {
        let n = 3 * self.free.len();
        let mut kx = vec![0.0; n * n];
        let mut dv = vec![0.0; n * n];
        self.add_dense_blocks(t, x, v, &mut kx, &mut dv, n, 0);
        for k in 0..n {
            dv[k + k * n] -= self.drag;
        }
        (kx, dv)
    }

    /// Adds the spring blocks of ∂f/∂x into `kx` and of ∂f/∂v into `dv` (leading dimension `ld`, rows and
    /// columns offset by `off`).
    fn add_dense_blocks(
        &self,
        t: f64,
        x: &[f64],
        v: &[f64],
        kx: &mut [f64],
        dv: &mut [f64],
        ld: usize,
        off: usize,
    ) {
        for s in 0..self.springs.len() {
            let jb = self.jacobian_blocks(s, t, x, v);
            let ends = self.ends[s];
            for (ra, rsign) in [(ends[0], -1.0), (ends[1], 1.0)] {
                let End::Free(r) = ra else { continue };
                for (ca, csign) in [(ends[0], -1.0), (ends[1], 1.0)] {
                    let End::Free(c) = ca else { continue };
                    // Blocks (−K, K; K, −K): sign −1 on the diagonal blocks, +1 off it.
                    let sign = -(rsign * csign);
                    add_block(kx, ld, off + 3 * r, 3 * c, sign, &jb.dx);
                    add_block(dv, ld, off + 3 * r, 3 * c, sign, &jb.dv);
                }
            }
        }
    }

    /// The modes of the linearisation at time t and free state (x, v) with the **exact** stiffness
    /// (whatever the system's [`Definiteness`]), sorted by ω. Dense symmetric eigen-decomposition of
    /// M^{-1/2}(−K)M^{-1/2}, symmetrised: O(m³), for small systems (a chain, a small cloth).
    pub fn normal_modes(&self, t: f64, x: &[f64], v: &[f64]) -> Vec<Mode> {
        let exact = self.clone().with_definiteness(Definiteness::Exact);
        // The damping part of the exact K is velocity dependent; modes are of the static linearisation.
        let zero_v = vec![0.0; v.len()];
        let (kx, dvm) = exact.dense_jacobians(t, x, &zero_v);
        let n = 3 * self.free.len();
        let s: Vec<f64> = (0..n)
            .map(|r| 1.0 / self.masses[self.free[r / 3]].sqrt())
            .collect();
        let a = DMatrix::from_fn(n, n, |i, j| {
            -0.5 * (kx[i + j * n] + kx[j + i * n]) * s[i] * s[j]
        });
        let dm = DMatrix::from_fn(n, n, |i, j| {
            -0.5 * (dvm[i + j * n] + dvm[j + i * n]) * s[i] * s[j]
        });
        let eig = a.symmetric_eigen();
        let mut modes: Vec<Mode> = (0..n)
            .map(|k| {
                let lambda = eig.eigenvalues[k];
                let omega = if lambda > 0.0 { lambda.sqrt() } else { 0.0 };
                let phi = eig.eigenvectors.column(k);
                let c = (phi.transpose() * &dm * phi)[(0, 0)];
                let zeta = if omega > 0.0 {
                    c / (2.0 * omega)
                } else {
                    f64::INFINITY
                };
                Mode { omega, zeta }
            })
            .collect();
        modes.sort_by(|a, b| a.omega.total_cmp(&b.omega));
        modes
    }

    /// The largest angular frequency ω_max of [`normal_modes`](Self::normal_modes) (rad/s).
    pub fn omega_max(&self, t: f64, x: &[f64], v: &[f64]) -> f64 {
        self.normal_modes(t, x, v).last().map_or(0.0, |m| m.omega)
    }

    /// Energy at time t of a state `[p; v]`: kinetic energy of the free particles, elastic energy of the
    /// springs and gravitational potential −m g·x of the free particles (J). Conserved without damping and
    /// drag when every pin is fixed.
    pub fn energy(&self, t: f64, y: &[f64]) -> f64 {
        let m = self.free.len();
        let (x, v) = y.split_at(3 * m);
        let mut e = 0.0;
        for (k, &p) in self.free.iter().enumerate() {
            let mass = self.masses[p];
            let vk = Vec3::new(v[3 * k], v[3 * k + 1], v[3 * k + 2]);
            let xk = Vec3::new(x[3 * k], x[3 * k + 1], x[3 * k + 2]);
            e += 0.5 * mass * vk.norm_squared() - mass * self.gravity.dot(&xk);
        }
        for (s, ends) in self.springs.iter().zip(&self.ends) {
            let (xi, _) = self.end_state(ends[0], t, x, v);
            let (xj, _) = self.end_state(ends[1], t, x, v);
            e += s.energy(xi, xj);
        }
        e
    }

    /// Total momentum Σ m v of the free particles of a state `[p; v]` (kg·m/s).
    pub fn momentum(&self, y: &[f64]) -> Vec3 {
        let m = self.free.len();
        let v = &y[3 * m..];
        let mut p = Vec3::zeros();
        for (k, &q) in self.free.iter().enumerate() {
            p += self.masses[q] * Vec3::new(v[3 * k], v[3 * k + 1], v[3 * k + 2]);
        }
        p
    }

    /// The free-particle pairs coupled by a spring (each unordered pair once, a < b), the off-diagonal
    /// blocks of the 3×3-block pattern of ∂f/∂x.
    pub fn coupled_pairs(&self) -> Vec<(usize, usize)> {
        let mut pairs: Vec<(usize, usize)> = self
            .ends
            .iter()
            .filter_map(|e| match *e {
                [End::Free(a), End::Free(b)] => Some((a.min(b), a.max(b))),
                _ => None,
            })
            .collect();
        pairs.sort_unstable();
        pairs.dedup();
        pairs
    }

    /// The sparsity pattern of the first-order Jacobian ∂[v; a]/∂[p; v] (6m × 6m, with its diagonal), for
    /// the ODE crate's sparse solvers (e.g. `Rosenbrock::new_sparse`).
    pub fn sparsity_pattern(&self) -> Pattern {
        let m = self.free.len();
        let mut entries = Vec::new();
        let block = |a: usize, b: usize, entries: &mut Vec<(usize, usize)>| {
            for r in 0..3 {
                for c in 0..3 {
                    // ∂a/∂p and ∂a/∂v of the coupled blocks.
                    entries.push((3 * m + 3 * a + r, 3 * b + c));
                    entries.push((3 * m + 3 * a + r, 3 * m + 3 * b + c));
                }
            }
        };
        for k in 0..m {
            block(k, k, &mut entries);
            for c in 0..3 {
                entries.push((3 * k + c, 3 * m + 3 * k + c)); // ∂p'/∂v = I
            }
        }
        for (a, b) in self.coupled_pairs() {
            block(a, b, &mut entries);
            block(b, a, &mut entries);
        }
        Pattern::from_entries(6 * m, &entries)
            .expect("indices are below 6m by construction")
            .with_diagonal()
    }
}

/// `a[r0.., c0..] += sign · b` for a 3×3 block in a column-major matrix of leading dimension `ld`.
fn add_block(a: &mut [f64], ld: usize, r0: usize, c0: usize, sign: f64, b: &Matrix3<f64>) {
    for c in 0..3 {
        for r in 0..3 {
            a[(r0 + r) + (c0 + c) * ld] += sign * b[(r, c)];
        }
    }
}

impl Problem for SpringSystem {
    fn dim(&self) -> usize {
        6 * self.free.len()
    }

    fn rhs(&self, t: f64, y: &[f64], dydt: &mut [f64]) {
        stepwise_ode::problem::second_order_rhs(self, t, y, dydt);
    }

    /// J = [[0, I], [M⁻¹∂f/∂x, M⁻¹∂f/∂v]] in the system's [`Definiteness`], dense (6m)². The dense form
    /// allocates nothing but costs O(m²) memory: use it for small systems; large ones go through
    /// `crate::springs::baraff_witkin` or a sparse solver with [`SpringSystem::sparsity_pattern`].
    fn jacobian(&self, t: f64, y: &[f64], jac: &mut [f64]) -> bool {
        let m = self.free.len();
        let n = 6 * m;
        let (x, v) = y.split_at(3 * m);
        jac.fill(0.0);
        for k in 0..3 * m {
            jac[k + (3 * m + k) * n] = 1.0;
        }
        // Assemble ∂f/∂x into the lower-left and ∂f/∂v into the lower-right quarter, then scale by 1/m.
        let (left, right) = jac.split_at_mut(3 * m * n);
        self.add_dense_blocks(t, x, v, left, right, n, 3 * m);
        for k in 0..3 * m {
            right[(3 * m + k) + k * n] -= self.drag;
        }
        for col in 0..n {
            for k in 0..3 * m {
                jac[3 * m + k + col * n] /= self.masses[self.free[k / 3]];
            }
        }
        true
    }

    /// The same J on a sparsity pattern, for the ODE crate's sparse solvers: see
    /// [`SpringSystem::sparse_jacobian_into`].
    fn sparse_jacobian(&self, t: f64, y: &[f64], pattern: &Pattern, values: &mut [f64]) -> bool {
        self.sparse_jacobian_into(t, y, pattern, values)
    }

    fn second_order(&self) -> Option<&dyn SecondOrder> {
        Some(self)
    }
}

impl SecondOrder for SpringSystem {
    fn positions(&self) -> usize {
        3 * self.free.len()
    }

    fn acceleration(&self, t: f64, p: &[f64], v: &[f64], acc: &mut [f64]) {
        self.forces_into(t, p, v, acc);
        for (k, a) in acc.iter_mut().enumerate() {
            *a /= self.masses[self.free[k / 3]];
        }
    }

    fn velocity_dependent(&self) -> bool {
        self.drag > 0.0 || self.springs.iter().any(|s| s.damping > 0.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A small cloth with a moving pin, stretched and compressed springs, and non-zero velocities.
    fn perturbed_cloth() -> (SpringSystem, Vec<f64>) {
        let mut sys = SpringSystem::cloth(&ClothParams {
            nx: 4,
            ny: 3,
            ..ClothParams::default()
        })
        .unwrap()
        .with_gravity(Vec3::new(0.0, -9.81, 0.0))
        .with_drag(0.01)
        .with_definiteness(Definiteness::Exact);
        sys.set_pin_path(
            0,
            AnchorPath::Sinusoid {
                center: Vec3::new(0.0, 1.0, 0.0),
                amplitude: Vec3::new(0.1, 0.0, 0.05),
                omega: 3.0,
                phase: 0.2,
            },
        )
        .unwrap();
        let mut y = sys.initial_state();
        for (k, v) in y.iter_mut().enumerate() {
            *v += 0.08 * ((k as f64) * 1.7).sin();
        }
        (sys, y)
    }

    #[test]
    fn first_order_jacobian_matches_central_differences() {
        let (sys, y) = perturbed_cloth();
        let n = sys.dim();
        let t = 0.3;
        let mut jac = vec![0.0; n * n];
        assert!(sys.jacobian(t, &y, &mut jac));
        let (mut fp, mut fm) = (vec![0.0; n], vec![0.0; n]);
        let mut yp = y.clone();
        let scale = jac.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        for j in 0..n {
            let d = 1e-6;
            yp[j] = y[j] + d;
            sys.rhs(t, &yp, &mut fp);
            yp[j] = y[j] - d;
            sys.rhs(t, &yp, &mut fm);
            yp[j] = y[j];
            for i in 0..n {
                let fd = (fp[i] - fm[i]) / (2.0 * d);
                assert!(
                    (fd - jac[i + j * n]).abs() < 1e-6 * scale,
                    "({i}, {j}): {fd} vs {}",
                    jac[i + j * n]
                );
            }
        }
        // The declared pattern covers every non-zero entry.
        let pat = sys.sparsity_pattern();
        for j in 0..n {
            for i in 0..n {
                if jac[i + j * n] != 0.0 {
                    assert!(
                        pat.col(j).contains(&i),
                        "({i}, {j}) missing from the pattern"
                    );
                }
            }
        }
    }

    #[test]
    fn builders_validate_and_pin() {
        let c = SpringSystem::cloth(&ClothParams {
            nx: 5,
            ny: 4,
            pinned_corners: vec![Corner::TopLeft, Corner::TopRight],
            pinned_edge: Some(Edge::Top),
            ..ClothParams::default()
        })
        .unwrap();
        // Top edge (5) with the two corners inside it: 5 pins, 15 free particles.
        assert_eq!((c.pins().len(), c.n_free()), (5, 15));
        // 5·3 + 4·4 structural, 2·4·3 shear, 3·4 + 2·5 bending.
        assert_eq!(c.springs().len(), 31 + 24 + 22);
        let bad = SpringSystem::chain(&ChainParams {
            mass: -1.0,
            ..ChainParams::default()
        });
        assert!(matches!(bad, Err(Error::InvalidInput { ref field, .. }) if field == "chain.mass"));
        let bad = SpringSystem::cloth(&ClothParams {
            v_axis: Vec3::x(),
            ..ClothParams::default()
        });
        assert!(
            matches!(bad, Err(Error::InvalidInput { ref field, .. }) if field == "cloth.v_axis")
        );
    }

    #[test]
    fn chain_modes_match_the_closed_form() {
        // Fixed–fixed chain of N interior masses at rest length: longitudinal ωₖ = 2√(k/m) sin(kπ/(2(N+1))).
        let p = ChainParams {
            n: 12,
            ..ChainParams::default()
        };
        let sys = SpringSystem::chain(&p).unwrap();
        let y = sys.initial_state();
        let (x, v) = y.split_at(sys.state_len() / 2);
        let w = sys.omega_max(0.0, x, v);
        let interior = (p.n - 2) as f64;
        let exact = 2.0
            * (p.stiffness / p.mass).sqrt()
            * (interior * std::f64::consts::PI / (2.0 * (interior + 1.0))).sin();
        assert!((w - exact).abs() < 1e-9 * exact, "{w} vs {exact}");
    }
}
