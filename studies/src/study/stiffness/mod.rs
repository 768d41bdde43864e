//! Stiffness: the largest stable fixed step of each scheme against the spring stiffness, on a spring chain
//! and on a cloth, beside the theoretical bounds (see `docs/stiffness.md` for the derivations).
//!
//! **Systems**, built and integrated by the particle crate (the study has no force or Jacobian code of
//! its own). `chain`: N masses in a line between two pinned ends, joined by N + 1 linear springs of
//! stiffness k (longitudinal motion, so the system is exactly linear: the particle crate's
//! [`LongitudinalChain`](stepwise_particles::springs::longitudinal::LongitudinalChain)). `damped-chain`: the
//! same chain with Rayleigh damping — a drag d = α m on every mass and a dashpot c = β k in every spring, β
//! chosen so the stiffest mode has the damping ratio ζ_top of the config. `cloth`: an n × n grid of
//! particles in 3-D with structural, shear and bending springs ([`stepwise_particles::spring::Spring`],
//! nonlinear), its whole boundary pinned and its structural and shear springs pre-stretched so the flat
//! grid is an equilibrium with out-of-plane stiffness
//! ([`SpringSystem::taut_cloth`](stepwise_particles::cloth::SpringSystem::taut_cloth)).
//!
//! **Layout.** `systems.rs` builds the systems and their modes, `search.rs` the seeded start, the trials
//! and the search, `data.rs` the results, `chart.rs` the table and charts.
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
use num_complex::Complex64;

mod chart;
mod data;
mod search;
mod systems;
#[cfg(test)]
mod tests;

pub use chart::{chart, figures, table};
pub use data::{Outcome, PointData, SchemeResult, Skipped, StiffnessData, SystemData};
use search::{applicable, measure};
pub use systems::{Chain, Cloth, chain_eigenvalues};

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
            let ev = chain_eigenvalues(&ch);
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
        free = cl.size().1;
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
            cl.system(),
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
