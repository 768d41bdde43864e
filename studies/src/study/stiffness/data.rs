//! What the study computes: the serialised results (the JSON keys are the public contract).

use serde::Serialize;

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
