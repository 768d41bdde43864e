//! A public zoo of reference problems with exact solutions or cited reference values, shared by tests,
//! benchmarks and studies. Each has a stable kebab-case name ([`NAMES`]).

use crate::dual::Dual;
use crate::problem::{Problem, Scalar, ScalarRhs, SecondOrder};
use crate::{Error, Result};

/// Forwards `rhs` and `rhs_dual` to the problem's [`ScalarRhs`] implementation.
macro_rules! scalar_rhs {
    () => {
        fn rhs(&self, t: f64, y: &[f64], dydt: &mut [f64]) {
            self.rhs_generic(t, y, dydt)
        }
        fn rhs_dual(&self, t: Dual, y: &[Dual], dydt: &mut [Dual]) -> bool {
            self.rhs_generic(t, y, dydt);
            true
        }
    };
}

/// Where a zoo entry's solution at t_end comes from.
#[derive(Debug, Clone, PartialEq)]
pub enum Reference {
    /// The problem's [`Problem::exact`] solution.
    Exact,
    /// Reference values at t_end, with their source.
    Values {
        /// The solution at t_end.
        y: Vec<f64>,
        /// How the values were obtained.
        source: &'static str,
    },
}

/// A named initial value problem: the right-hand side, the initial state, the span and the reference.
pub struct ZooEntry {
    /// Stable kebab-case name.
    pub name: &'static str,
    /// One line for `stepwise list`.
    pub summary: &'static str,
    /// The right-hand side.
    pub problem: Box<dyn Problem + Send + Sync>,
    /// Start time.
    pub t0: f64,
    /// Initial state.
    pub y0: Vec<f64>,
    /// End time of the standard run.
    pub t_end: f64,
    /// Where the solution at t_end comes from.
    pub reference: Reference,
    /// Component names, for tables.
    pub components: Vec<&'static str>,
    /// Largest step of the standard convergence study (chosen so Euler is stable on it).
    pub h_max: f64,
}

impl ZooEntry {
    /// The solution at t_end (allocates).
    pub fn solution_at_end(&self) -> Vec<f64> {
        match &self.reference {
            Reference::Values { y, .. } => y.clone(),
            Reference::Exact => {
                let mut out = vec![0.0; self.y0.len()];
                let ok = self.problem.exact(self.t0, &self.y0, self.t_end, &mut out);
                debug_assert!(ok, "zoo entry {} claims an exact solution", self.name);
                out
            }
        }
    }

    /// `true` when the problem is second-order with a velocity-independent force (Verlet family applies).
    pub fn accepts_verlet(&self) -> bool {
        self.problem
            .second_order()
            .is_some_and(|s| !s.velocity_dependent())
    }
}

/// Every zoo name.
pub const NAMES: &[&str] = &[
    "logistic",
    "decay",
    "riccati",
    "sine",
    "harmonic",
    "damped",
    "kepler",
    "arenstorf",
    "lorenz",
    "linear",
    "robertson",
    "van-der-pol",
    "stiff-linear",
    "hires",
    "brusselator",
];

/// A zoo entry by name; `InvalidInput` listing the names otherwise.
pub fn get(name: &str) -> Result<ZooEntry> {
    let e = match name {
        "logistic" => ZooEntry {
            name: "logistic",
            summary: "the seed's worked example dy/dt = 6y - 0.007y^2, y0 = 10 (exact)",
            problem: Box::new(Logistic::SEED),
            t0: 0.0,
            y0: vec![10.0],
            t_end: 2.0,
            reference: Reference::Exact,
            components: vec!["y"],
            h_max: 0.05,
        },
        "decay" => ZooEntry {
            name: "decay",
            summary: "the seed's p' = -10p, p0 = 1 (exact, linear)",
            problem: Box::new(Decay { lambda: -10.0 }),
            t0: 0.0,
            y0: vec![1.0],
            t_end: 1.0,
            reference: Reference::Exact,
            components: vec!["p"],
            h_max: 0.05,
        },
        "riccati" => ZooEntry {
            name: "riccati",
            summary: "the seed's p' = t^2 p - 3p^2 + 7, p(0) = 1, to t = 2 (high-accuracy reference)",
            problem: Box::new(Riccati),
            t0: 0.0,
            y0: vec![1.0],
            t_end: 2.0,
            reference: Reference::Values {
                y: vec![2.243_430_042_927_730_7],
                source: "Taylor-series integration at 40 digits (mpmath.odefun), 2.24343004292773065882872797339",
            },
            components: vec!["p"],
            h_max: 0.1,
        },
        "sine" => ZooEntry {
            name: "sine",
            summary: "u' = sin u, u0 = 1, u = 2 acot(e^-t cot(u0/2)) (exact, nonlinear)",
            problem: Box::new(Sine),
            t0: 0.0,
            y0: vec![1.0],
            t_end: 2.0,
            reference: Reference::Exact,
            components: vec!["u"],
            h_max: 0.2,
        },
        "harmonic" => ZooEntry {
            name: "harmonic",
            summary: "harmonic oscillator q'' = -q, (q, v) = (1, 0) (exact, linear)",
            problem: Box::new(Harmonic { omega: 1.0 }),
            t0: 0.0,
            y0: vec![1.0, 0.0],
            t_end: 10.0,
            reference: Reference::Exact,
            components: vec!["q", "v"],
            h_max: 0.1,
        },
        "damped" => ZooEntry {
            name: "damped",
            summary: "damped oscillator q'' = -q - 0.2 q' (zeta = 0.1), (1, 0) (exact, linear)",
            problem: Box::new(Damped {
                omega: 1.0,
                zeta: 0.1,
            }),
            t0: 0.0,
            y0: vec![1.0, 0.0],
            t_end: 10.0,
            reference: Reference::Exact,
            components: vec!["q", "v"],
            h_max: 0.1,
        },
        "kepler" => {
            let k = Kepler { e: 0.5 };
            ZooEntry {
                name: "kepler",
                summary: "Kepler two-body orbit, eccentricity 0.5, from pericentre (exact via Kepler's equation)",
                y0: k.state_at(0.0).to_vec(),
                problem: Box::new(k),
                t0: 0.0,
                t_end: 5.0,
                reference: Reference::Exact,
                components: vec!["x", "y", "vx", "vy"],
                h_max: 0.05,
            }
        }
        "arenstorf" => ZooEntry {
            name: "arenstorf",
            summary: "Arenstorf's periodic orbit of the restricted three-body problem, one period",
            problem: Box::new(Arenstorf::HAIRER),
            t0: 0.0,
            y0: Arenstorf::Y0.to_vec(),
            t_end: Arenstorf::PERIOD,
            reference: Reference::Values {
                y: Arenstorf::Y0.to_vec(),
                source: "periodic: y(T) = y(0), T = 17.0652165601579625588917206249 (Hairer, Nørsett & Wanner, Solving ODEs I, §II.0)",
            },
            components: vec!["y1", "y2", "y1'", "y2'"],
            h_max: 1e-3,
        },
        "lorenz" => ZooEntry {
            name: "lorenz",
            summary: "Lorenz system (10, 28, 8/3) from (1, 1, 1) to t = 2 (high-accuracy reference)",
            problem: Box::new(Lorenz::CLASSIC),
            t0: 0.0,
            y0: vec![1.0, 1.0, 1.0],
            t_end: 2.0,
            reference: Reference::Values {
                y: vec![
                    -8.173_499_932_242_25,
                    -9.562_023_686_798_8,
                    24.620_702_049_679_666,
                ],
                source: "Taylor-series integration at 40 digits (mpmath.odefun): -8.17349993224224961295, -9.56202368679879946236, 24.6207020496796656574",
            },
            components: vec!["x", "y", "z"],
            h_max: 0.01,
        },
        "linear" => ZooEntry {
            name: "linear",
            summary: "y' = A y with a full 3x3 A = Q B Q (rotation-decay block and a decay, Householder Q): exact via exp(At)",
            problem: Box::new(Linear::standard()),
            t0: 0.0,
            y0: vec![1.0, 0.0, 1.0],
            t_end: 3.0,
            reference: Reference::Exact,
            components: vec!["y1", "y2", "y3"],
            h_max: 0.1,
        },
        "robertson" => ZooEntry {
            name: "robertson",
            summary: "Robertson's stiff chemical kinetics (k = 0.04, 3e7, 1e4) from (1, 0, 0) to t = 40 (high-accuracy reference)",
            problem: Box::new(Robertson::STANDARD),
            t0: 0.0,
            y0: vec![1.0, 0.0, 0.0],
            t_end: 40.0,
            reference: Reference::Values {
                y: vec![
                    0.715_827_068_719_406_9,
                    9.185_534_764_557_768e-6,
                    0.284_163_745_745_831,
                ],
                source: ROBERTSON_SOURCE,
            },
            components: vec!["y1", "y2", "y3"],
            h_max: 0.1,
        },
        "van-der-pol" => ZooEntry {
            name: "van-der-pol",
            summary: "van der Pol oscillator, unscaled mu = 1000, from (2, 0) to t = 500 along the slow manifold (stiff; high-accuracy reference)",
            problem: Box::new(VanDerPol::STIFF),
            t0: 0.0,
            y0: vec![2.0, 0.0],
            t_end: 500.0,
            reference: Reference::Values {
                y: vec![1.596_768_951_052_660_4, -1.030_391_187_839_358_7e-3],
                source: VAN_DER_POL_SOURCE,
            },
            components: vec!["y1", "y2"],
            h_max: 10.0,
        },
        "hires" => ZooEntry {
            name: "hires",
            summary: "HIRES, plant physiology (Schäfer 1975): 8 species, stiff, from the Test Set's y0 to t = 321.8122 (Test Set reference)",
            problem: Box::new(Hires),
            t0: 0.0,
            y0: vec![1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0057],
            t_end: 321.8122,
            reference: Reference::Values {
                y: HIRES_REFERENCE.to_vec(),
                source: HIRES_SOURCE,
            },
            components: vec!["y1", "y2", "y3", "y4", "y5", "y6", "y7", "y8"],
            h_max: 10.0,
        },
        "stiff-linear" => ZooEntry {
            name: "stiff-linear",
            summary: "y' = A y, A = Q diag(-1, -10, ..., -1e6) Q with a Householder Q (7x7, full, exact via exp(At))",
            problem: Box::new(StiffLinear::standard()),
            t0: 0.0,
            y0: vec![1.0; StiffLinear::STANDARD_DIM],
            t_end: 1.0,
            reference: Reference::Exact,
            components: vec!["y1", "y2", "y3", "y4", "y5", "y6", "y7"],
            h_max: 1e-6,
        },
        "brusselator" => ZooEntry {
            name: "brusselator",
            summary: "1-D Brusselator with diffusion (alpha = 1/50), N = 500 grid points (dimension 1000, banded Jacobian), from u = 1 + sin(2 pi x), v = 3 to t = 10 (computed reference; use Rosenbrock::new_sparse with Brusselator::pattern)",
            problem: Box::new(Brusselator::STANDARD),
            t0: 0.0,
            y0: Brusselator::STANDARD.initial_state(),
            t_end: 10.0,
            reference: Reference::Values {
                y: brusselator_reference(),
                source: BRUSSELATOR_SOURCE,
            },
            components: brusselator_components(),
            h_max: 0.1,
        },
        _ => {
            return Err(Error::invalid(format!(
                "unknown problem '{name}'; known problems: {}",
                NAMES.join(", ")
            )));
        }
    };
    Ok(e)
}

/// Every zoo entry.
pub fn all() -> Vec<ZooEntry> {
    NAMES.iter().map(|n| get(n).expect("listed")).collect()
}

/// Logistic growth y' = r y − a y², the seed's worked example with r = 6, a = 0.007.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Logistic {
    /// Growth rate r.
    pub r: f64,
    /// Crowding coefficient a (carrying capacity K = r/a).
    pub a: f64,
}

impl Logistic {
    /// The seed's coefficients.
    pub const SEED: Logistic = Logistic { r: 6.0, a: 0.007 };
    /// Carrying capacity K = r/a (the stable steady state).
    pub fn capacity(&self) -> f64 {
        self.r / self.a
    }
    /// Exact solution y(t) = K y₀ e^{rτ} / (K + y₀(e^{rτ} − 1)), τ = t − t₀.
    pub fn solution(&self, t0: f64, y0: f64, t: f64) -> f64 {
        let k = self.capacity();
        let e = (self.r * (t - t0)).exp();
        if e.is_infinite() {
            return k;
        }
        k * y0 * e / (k + y0 * (e - 1.0))
    }
}

impl ScalarRhs for Logistic {
    fn rhs_generic<S: Scalar>(&self, _t: S, y: &[S], d: &mut [S]) {
        d[0] = y[0] * self.r - y[0] * y[0] * self.a;
    }
}

impl Problem for Logistic {
    fn dim(&self) -> usize {
        1
    }
    scalar_rhs!();
    fn jacobian(&self, _t: f64, y: &[f64], j: &mut [f64]) -> bool {
        j[0] = self.r - 2.0 * self.a * y[0];
        true
    }
    fn exact(&self, t0: f64, y0: &[f64], t: f64, out: &mut [f64]) -> bool {
        out[0] = self.solution(t0, y0[0], t);
        true
    }
}

/// Linear decay p' = λp (the seed's λ = −10).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Decay {
    /// The rate λ.
    pub lambda: f64,
}

impl ScalarRhs for Decay {
    fn rhs_generic<S: Scalar>(&self, _t: S, y: &[S], d: &mut [S]) {
        d[0] = y[0] * self.lambda;
    }
}

impl Problem for Decay {
    fn dim(&self) -> usize {
        1
    }
    scalar_rhs!();
    fn jacobian(&self, _t: f64, _y: &[f64], j: &mut [f64]) -> bool {
        j[0] = self.lambda;
        true
    }
    fn exact(&self, t0: f64, y0: &[f64], t: f64, out: &mut [f64]) -> bool {
        out[0] = y0[0] * (self.lambda * (t - t0)).exp();
        true
    }
}

/// The seed's Riccati equation p' = t²p − 3p² + 7 (no closed form; see the zoo reference).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Riccati;

impl ScalarRhs for Riccati {
    fn rhs_generic<S: Scalar>(&self, t: S, y: &[S], d: &mut [S]) {
        d[0] = t * t * y[0] - y[0] * y[0] * 3.0 + 7.0;
    }
}

impl Problem for Riccati {
    fn dim(&self) -> usize {
        1
    }
    scalar_rhs!();
    fn jacobian(&self, t: f64, y: &[f64], j: &mut [f64]) -> bool {
        j[0] = t * t - 6.0 * y[0];
        true
    }
}

/// u' = sin u, with u(t) = 2·atan(e^{t−t₀} tan(u₀/2)) = 2·acot(e^{−(t−t₀)} cot(u₀/2)) for |u₀| < π.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sine;

impl ScalarRhs for Sine {
    fn rhs_generic<S: Scalar>(&self, _t: S, y: &[S], d: &mut [S]) {
        d[0] = y[0].sin();
    }
}

impl Problem for Sine {
    fn dim(&self) -> usize {
        1
    }
    scalar_rhs!();
    fn jacobian(&self, _t: f64, y: &[f64], j: &mut [f64]) -> bool {
        j[0] = y[0].cos();
        true
    }
    fn exact(&self, t0: f64, y0: &[f64], t: f64, out: &mut [f64]) -> bool {
        if y0[0].abs() >= std::f64::consts::PI {
            return false;
        }
        out[0] = 2.0 * ((t - t0).exp() * (0.5 * y0[0]).tan()).atan();
        true
    }
}

/// Harmonic oscillator q'' = −ω²q, state (q, v).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Harmonic {
    /// Angular frequency ω.
    pub omega: f64,
}

impl ScalarRhs for Harmonic {
    fn rhs_generic<S: Scalar>(&self, _t: S, y: &[S], d: &mut [S]) {
        d[0] = y[1];
        d[1] = -(y[0] * (self.omega * self.omega));
    }
}

impl SecondOrder for Harmonic {
    fn positions(&self) -> usize {
        1
    }
    fn acceleration(&self, _t: f64, p: &[f64], _v: &[f64], a: &mut [f64]) {
        a[0] = -self.omega * self.omega * p[0];
    }
}

impl Problem for Harmonic {
    fn dim(&self) -> usize {
        2
    }
    scalar_rhs!();
    fn jacobian(&self, _t: f64, _y: &[f64], j: &mut [f64]) -> bool {
        // Column-major [[0, 1], [−ω², 0]].
        j.copy_from_slice(&[0.0, -self.omega * self.omega, 1.0, 0.0]);
        true
    }
    fn exact(&self, t0: f64, y0: &[f64], t: f64, out: &mut [f64]) -> bool {
        let w = self.omega;
        let (s, c) = (w * (t - t0)).sin_cos();
        out[0] = y0[0] * c + y0[1] / w * s;
        out[1] = -y0[0] * w * s + y0[1] * c;
        true
    }
    fn second_order(&self) -> Option<&dyn SecondOrder> {
        Some(self)
    }
}

/// Underdamped oscillator q'' = −ω²q − 2ζω q' (0 < ζ < 1), state (q, v).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Damped {
    /// Natural frequency ω.
    pub omega: f64,
    /// Damping ratio ζ ∈ (0, 1).
    pub zeta: f64,
}

impl ScalarRhs for Damped {
    fn rhs_generic<S: Scalar>(&self, _t: S, y: &[S], d: &mut [S]) {
        d[0] = y[1];
        d[1] = -(y[0] * (self.omega * self.omega)) - y[1] * (2.0 * self.zeta * self.omega);
    }
}

impl SecondOrder for Damped {
    fn positions(&self) -> usize {
        1
    }
    fn acceleration(&self, _t: f64, p: &[f64], v: &[f64], a: &mut [f64]) {
        a[0] = -self.omega * self.omega * p[0] - 2.0 * self.zeta * self.omega * v[0];
    }
    fn velocity_dependent(&self) -> bool {
        true
    }
}

impl Problem for Damped {
    fn dim(&self) -> usize {
        2
    }
    scalar_rhs!();
    fn jacobian(&self, _t: f64, _y: &[f64], j: &mut [f64]) -> bool {
        let w = self.omega;
        j.copy_from_slice(&[0.0, -w * w, 1.0, -2.0 * self.zeta * w]);
        true
    }
    fn exact(&self, t0: f64, y0: &[f64], t: f64, out: &mut [f64]) -> bool {
        if !(self.zeta > 0.0 && self.zeta < 1.0) {
            return false;
        }
        let (w, z) = (self.omega, self.zeta);
        let wd = w * (1.0 - z * z).sqrt();
        let tau = t - t0;
        let a = y0[0];
        let b = (y0[1] + z * w * a) / wd;
        let e = (-z * w * tau).exp();
        let (s, c) = (wd * tau).sin_cos();
        out[0] = e * (a * c + b * s);
        out[1] = e * ((-z * w * a + wd * b) * c + (-z * w * b - wd * a) * s);
        true
    }
    fn second_order(&self) -> Option<&dyn SecondOrder> {
        Some(self)
    }
}

/// Kepler's two-body problem q'' = −q/|q|³ (GM = 1, semi-major axis 1, period 2π), started at pericentre
/// q = (1 − e, 0), v = (0, √((1+e)/(1−e))).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Kepler {
    /// Eccentricity e ∈ [0, 1).
    pub e: f64,
}

impl Kepler {
    /// The exact state at time t from pericentre at t = 0: solve E − e sin E = t by Newton's method, then
    /// q = (cos E − e, √(1−e²) sin E), v = (−sin E, √(1−e²) cos E)/(1 − e cos E).
    pub fn state_at(&self, t: f64) -> [f64; 4] {
        let e = self.e;
        let m = t.rem_euclid(2.0 * std::f64::consts::PI);
        let mut big_e = if e < 0.8 { m } else { std::f64::consts::PI };
        for _ in 0..100 {
            let f = big_e - e * big_e.sin() - m;
            let d = f / (1.0 - e * big_e.cos());
            big_e -= d;
            if d.abs() < 1e-16 {
                break;
            }
        }
        let (s, c) = big_e.sin_cos();
        let r = (1.0 - e * e).sqrt();
        let den = 1.0 - e * c;
        [c - e, r * s, -s / den, r * c / den]
    }

    /// Energy −1/(2a) = −1/2 for every orbit of this family; the Hamiltonian |v|²/2 − 1/|q|.
    pub fn energy(y: &[f64]) -> f64 {
        0.5 * (y[2] * y[2] + y[3] * y[3]) - 1.0 / (y[0] * y[0] + y[1] * y[1]).sqrt()
    }
}

impl ScalarRhs for Kepler {
    fn rhs_generic<S: Scalar>(&self, _t: S, y: &[S], d: &mut [S]) {
        let r2 = y[0] * y[0] + y[1] * y[1];
        let r3 = r2 * r2.sqrt();
        d[0] = y[2];
        d[1] = y[3];
        d[2] = -(y[0] / r3);
        d[3] = -(y[1] / r3);
    }
}

impl SecondOrder for Kepler {
    fn positions(&self) -> usize {
        2
    }
    fn acceleration(&self, _t: f64, p: &[f64], _v: &[f64], a: &mut [f64]) {
        let r2 = p[0] * p[0] + p[1] * p[1];
        let r3 = r2 * r2.sqrt();
        a[0] = -p[0] / r3;
        a[1] = -p[1] / r3;
    }
}

impl Problem for Kepler {
    fn dim(&self) -> usize {
        4
    }
    scalar_rhs!();
    fn exact(&self, t0: f64, y0: &[f64], t: f64, out: &mut [f64]) -> bool {
        // Known in closed form only along this orbit: check that (t0, y0) lies on it.
        let s0 = self.state_at(t0);
        if s0.iter().zip(y0).any(|(a, b)| (a - b).abs() > 1e-12) {
            return false;
        }
        out.copy_from_slice(&self.state_at(t));
        true
    }
    fn second_order(&self) -> Option<&dyn SecondOrder> {
        Some(self)
    }
}

/// Arenstorf orbit of the restricted three-body problem (Hairer, Nørsett & Wanner, Solving ODEs I, eq.
/// (0.1)), state (y₁, y₂, y₁′, y₂′) in the rotating frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Arenstorf {
    /// Mass ratio μ.
    pub mu: f64,
}

impl Arenstorf {
    /// Hairer's μ = 0.012277471.
    pub const HAIRER: Arenstorf = Arenstorf { mu: 0.012_277_471 };
    /// Initial state of the periodic orbit.
    pub const Y0: [f64; 4] = [0.994, 0.0, 0.0, -2.001_585_106_379_082_5];
    /// Period T = 17.0652165601579625588917206249.
    pub const PERIOD: f64 = 17.065_216_560_157_963;
}

impl ScalarRhs for Arenstorf {
    fn rhs_generic<S: Scalar>(&self, _t: S, y: &[S], d: &mut [S]) {
        let mu = self.mu;
        let mup = 1.0 - mu;
        let a = y[0] + mu;
        let b = y[0] - mup;
        let r1 = a * a + y[1] * y[1];
        let r2 = b * b + y[1] * y[1];
        let d1 = r1 * r1.sqrt();
        let d2 = r2 * r2.sqrt();
        d[0] = y[2];
        d[1] = y[3];
        d[2] = y[0] + y[3] * 2.0 - a * mup / d1 - b * mu / d2;
        d[3] = y[1] - y[2] * 2.0 - y[1] * mup / d1 - y[1] * mu / d2;
    }
}

impl SecondOrder for Arenstorf {
    fn positions(&self) -> usize {
        2
    }
    fn acceleration(&self, t: f64, p: &[f64], v: &[f64], acc: &mut [f64]) {
        let y = [p[0], p[1], v[0], v[1]];
        let mut d = [0.0; 4];
        self.rhs_generic(t, &y, &mut d);
        acc.copy_from_slice(&d[2..]);
    }
    fn velocity_dependent(&self) -> bool {
        true
    }
}

impl Problem for Arenstorf {
    fn dim(&self) -> usize {
        4
    }
    scalar_rhs!();
    fn second_order(&self) -> Option<&dyn SecondOrder> {
        Some(self)
    }
}

/// The Lorenz system x' = σ(y − x), y' = x(ρ − z) − y, z' = xy − βz.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Lorenz {
    /// σ.
    pub sigma: f64,
    /// ρ.
    pub rho: f64,
    /// β.
    pub beta: f64,
}

impl Lorenz {
    /// σ = 10, ρ = 28, β = 8/3.
    pub const CLASSIC: Lorenz = Lorenz {
        sigma: 10.0,
        rho: 28.0,
        beta: 8.0 / 3.0,
    };
}

impl ScalarRhs for Lorenz {
    fn rhs_generic<S: Scalar>(&self, _t: S, y: &[S], d: &mut [S]) {
        d[0] = (y[1] - y[0]) * self.sigma;
        d[1] = y[0] * (-y[2] + self.rho) - y[1];
        d[2] = y[0] * y[1] - y[2] * self.beta;
    }
}

impl Problem for Lorenz {
    fn dim(&self) -> usize {
        3
    }
    scalar_rhs!();
    fn jacobian(&self, _t: f64, y: &[f64], j: &mut [f64]) -> bool {
        let (s, r, b) = (self.sigma, self.rho, self.beta);
        // Column-major: column 0 = ∂f/∂x, 1 = ∂f/∂y, 2 = ∂f/∂z.
        j.copy_from_slice(&[-s, r - y[2], y[1], s, -1.0, y[0], 0.0, -y[0], -b]);
        true
    }
}

/// The 1-D Brusselator with diffusion (Hairer, Nørsett and Wanner I, §I.16; Hairer and Wanner II, §IV.1,
/// (1.6)): on N interior grid points xᵢ = i/(N + 1),
///
/// uᵢ′ = 1 + uᵢ²vᵢ − 4uᵢ + α(N + 1)²(uᵢ₋₁ − 2uᵢ + uᵢ₊₁),  vᵢ′ = 3uᵢ − uᵢ²vᵢ + α(N + 1)²(vᵢ₋₁ − 2vᵢ + vᵢ₊₁),
///
/// with u = 1, v = 3 on the boundary, α = 1/50, and uᵢ(0) = 1 + sin(2πxᵢ), vᵢ(0) = 3. The state is
/// interleaved, (u₁, v₁, u₂, v₂, …), so the Jacobian is banded with half-bandwidth 2: stiff (its largest
/// eigenvalues grow like −4α(N + 1)²) and sparse (at most 4 non-zeros per row in 2N columns).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Brusselator {
    /// Number of interior grid points N (the dimension is 2N).
    pub n: usize,
    /// Diffusion coefficient α.
    pub alpha: f64,
}

impl Brusselator {
    /// The initial state uᵢ = 1 + sin(2πxᵢ), vᵢ = 3 (interleaved).
    pub fn initial_state(&self) -> Vec<f64> {
        let h = 1.0 / (self.n + 1) as f64;
        (0..self.n)
            .flat_map(|i| {
                let x = (i + 1) as f64 * h;
                [1.0 + (std::f64::consts::TAU * x).sin(), 3.0]
            })
            .collect()
    }

    /// The sparsity pattern of the Jacobian (declared, so no detection is needed).
    pub fn pattern(&self) -> crate::sparsity::Pattern {
        let m = 2 * self.n;
        let mut e = Vec::with_capacity(4 * m);
        for i in 0..self.n {
            let (u, v) = (2 * i, 2 * i + 1);
            e.extend([(u, u), (u, v), (v, u), (v, v)]);
            if i > 0 {
                e.extend([(u, u - 2), (v, v - 2)]);
            }
            if i + 1 < self.n {
                e.extend([(u, u + 2), (v, v + 2)]);
            }
        }
        crate::sparsity::Pattern::from_entries(m, &e).expect("indices are in range by construction")
    }
}

impl Brusselator {
    /// The `brusselator` zoo entry's system: N = 500, α = 1/50 (Hairer and Wanner II, §IV.10, BRUSS).
    pub const STANDARD: Brusselator = Brusselator {
        n: 500,
        alpha: 0.02,
    };
}

/// The `brusselator` entry's state at t = 10, one value per line (interleaved u₁, v₁, …), written by the
/// ignored test `brusselator_reference_recomputed` in `tests/tests/rosenbrock.rs`.
const BRUSSELATOR_REFERENCE_TEXT: &str = include_str!("brusselator_500.txt");

/// Where the `brusselator` reference comes from.
pub const BRUSSELATOR_SOURCE: &str = "Computed here: RODAS4 with the sparse path (declared pattern, 4-colour \
    compressed finite-difference Jacobian, sparse LU), rtol = atol = 1e-12, 3858 steps (64 rejected). It \
    agrees with the same at rtol = atol = 1e-11 to 1.5e-11 (max abs.) and with SciPy 1.17.1 solve_ivp Radau \
    (rtol = atol = 1e-12, analytic sparse Jacobian) to 1.3e-11; the components lie in [0.43, 3.69]";

/// u1, v1, …, u500, v500 (built once: component names are `&'static str`).
fn brusselator_components() -> Vec<&'static str> {
    static NAMES: std::sync::OnceLock<Vec<String>> = std::sync::OnceLock::new();
    NAMES
        .get_or_init(|| {
            (1..=Brusselator::STANDARD.n)
                .flat_map(|i| [format!("u{i}"), format!("v{i}")])
                .collect()
        })
        .iter()
        .map(String::as_str)
        .collect()
}

fn brusselator_reference() -> Vec<f64> {
    BRUSSELATOR_REFERENCE_TEXT
        .lines()
        .map(|l| {
            l.trim()
                .parse::<f64>()
                .expect("the embedded reference file holds one number per line")
        })
        .collect()
}

impl ScalarRhs for Brusselator {
    fn rhs_generic<S: Scalar>(&self, _t: S, y: &[S], d: &mut [S]) {
        let n = self.n;
        let c = self.alpha * ((n + 1) as f64).powi(2);
        for i in 0..n {
            let (u, v) = (y[2 * i], y[2 * i + 1]);
            let (ul, vl) = if i > 0 {
                (y[2 * i - 2], y[2 * i - 1])
            } else {
                (S::cst(1.0), S::cst(3.0))
            };
            let (ur, vr) = if i + 1 < n {
                (y[2 * i + 2], y[2 * i + 3])
            } else {
                (S::cst(1.0), S::cst(3.0))
            };
            let uuv = u * u * v;
            d[2 * i] = uuv + 1.0 - u * 4.0 + (ul - u * 2.0 + ur) * c;
            d[2 * i + 1] = u * 3.0 - uuv + (vl - v * 2.0 + vr) * c;
        }
    }
}

impl Problem for Brusselator {
    fn dim(&self) -> usize {
        2 * self.n
    }
    scalar_rhs!();
    fn jacobian(&self, _t: f64, y: &[f64], j: &mut [f64]) -> bool {
        let m = 2 * self.n;
        let c = self.alpha * ((self.n + 1) as f64).powi(2);
        j.fill(0.0);
        for i in 0..self.n {
            let (iu, iv) = (2 * i, 2 * i + 1);
            let (u, v) = (y[iu], y[iv]);
            // Column-major: j[row + m * col].
            j[iu + m * iu] = 2.0 * u * v - 4.0 - 2.0 * c;
            j[iu + m * iv] = u * u;
            j[iv + m * iu] = 3.0 - 2.0 * u * v;
            j[iv + m * iv] = -u * u - 2.0 * c;
            if i > 0 {
                j[iu + m * (iu - 2)] = c;
                j[iv + m * (iv - 2)] = c;
            }
            if i + 1 < self.n {
                j[iu + m * (iu + 2)] = c;
                j[iv + m * (iv + 2)] = c;
            }
        }
        true
    }
}

/// Lorenz-96 x'ᵢ = (xᵢ₊₁ − xᵢ₋₂) xᵢ₋₁ − xᵢ + F on a ring of n ≥ 4 (the benchmark's large system; no
/// reference solution, so not in [`NAMES`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Lorenz96 {
    /// Ring size.
    pub n: usize,
    /// Forcing F (8 is chaotic).
    pub forcing: f64,
}

impl ScalarRhs for Lorenz96 {
    fn rhs_generic<S: Scalar>(&self, _t: S, x: &[S], d: &mut [S]) {
        let n = self.n;
        for i in 0..n {
            let ip1 = if i + 1 == n { 0 } else { i + 1 };
            let im1 = if i == 0 { n - 1 } else { i - 1 };
            let im2 = if i >= 2 { i - 2 } else { i + n - 2 };
            d[i] = (x[ip1] - x[im2]) * x[im1] - x[i] + self.forcing;
        }
    }
}

impl Problem for Lorenz96 {
    fn dim(&self) -> usize {
        self.n
    }
    scalar_rhs!();
}

/// y' = A y with A = Q B Q, B = [[α, β, 0], [−β, α, 0], [0, 0, γ]] and Q = I − 2vvᵀ a Householder
/// reflection (so A is full but exp(At) = Q exp(Bt) Q is known in closed form).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Linear {
    alpha: f64,
    beta: f64,
    gamma: f64,
    q: [[f64; 3]; 3],
    a: [[f64; 3]; 3],
}

impl Linear {
    /// The zoo's standard system: α = −0.5, β = 2, γ = −1, v = (1, 2, 2)/3.
    pub fn standard() -> Self {
        Self::new(-0.5, 2.0, -1.0, [1.0, 2.0, 2.0]).expect("valid")
    }

    /// A system with eigenvalues α ± iβ and γ, rotated by the reflection through the plane normal to `v`.
    pub fn new(alpha: f64, beta: f64, gamma: f64, v: [f64; 3]) -> Result<Self> {
        let nv = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
        if !(nv.is_finite() && nv > 0.0 && [alpha, beta, gamma].iter().all(|x| x.is_finite())) {
            return Err(Error::invalid(
                "Linear::new needs finite coefficients and a non-zero vector v",
            ));
        }
        let u = [v[0] / nv, v[1] / nv, v[2] / nv];
        let mut q = [[0.0; 3]; 3];
        for i in 0..3 {
            for j in 0..3 {
                q[i][j] = if i == j { 1.0 } else { 0.0 } - 2.0 * u[i] * u[j];
            }
        }
        let b = [[alpha, beta, 0.0], [-beta, alpha, 0.0], [0.0, 0.0, gamma]];
        let a = mat_mul(&mat_mul(&q, &b), &q);
        Ok(Self {
            alpha,
            beta,
            gamma,
            q,
            a,
        })
    }

    /// The matrix A.
    pub fn matrix(&self) -> [[f64; 3]; 3] {
        self.a
    }

    /// exp(A t) in closed form.
    pub fn exp(&self, t: f64) -> [[f64; 3]; 3] {
        let e = (self.alpha * t).exp();
        let (s, c) = (self.beta * t).sin_cos();
        let eb = [
            [e * c, e * s, 0.0],
            [-e * s, e * c, 0.0],
            [0.0, 0.0, (self.gamma * t).exp()],
        ];
        mat_mul(&mat_mul(&self.q, &eb), &self.q)
    }
}

fn mat_mul(x: &[[f64; 3]; 3], y: &[[f64; 3]; 3]) -> [[f64; 3]; 3] {
    let mut r = [[0.0; 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            r[i][j] = (0..3).map(|k| x[i][k] * y[k][j]).sum();
        }
    }
    r
}

impl ScalarRhs for Linear {
    fn rhs_generic<S: Scalar>(&self, _t: S, y: &[S], d: &mut [S]) {
        for i in 0..3 {
            d[i] = y[0] * self.a[i][0] + y[1] * self.a[i][1] + y[2] * self.a[i][2];
        }
    }
}

impl Problem for Linear {
    fn dim(&self) -> usize {
        3
    }
    scalar_rhs!();
    fn jacobian(&self, _t: f64, _y: &[f64], j: &mut [f64]) -> bool {
        for c in 0..3 {
            for r in 0..3 {
                j[r + 3 * c] = self.a[r][c];
            }
        }
        true
    }
    fn exact(&self, t0: f64, y0: &[f64], t: f64, out: &mut [f64]) -> bool {
        let m = self.exp(t - t0);
        for i in 0..3 {
            out[i] = (0..3).map(|k| m[i][k] * y0[k]).sum();
        }
        true
    }
}

/// Source of the `robertson` reference values.
pub const ROBERTSON_SOURCE: &str = "SciPy 1.17.1 solve_ivp, Radau IIA (order 5), rtol = 1e-13, atol = 1e-22, \
    analytic Jacobian; BDF at the same tolerances agrees to 7e-13. The same computation to t = 1e11 gives \
    (2.08334014970049e-8, 8.33336077033149e-14, 0.999999979166526), the Test Set for IVP Solvers' reference \
    (Mazzia & Magherini, problem ROBER: 0.2083340149701255e-7, 0.8333360770334713e-13, 0.9999999791665050) \
    to 12 digits";

/// Source of the `van-der-pol` reference values.
pub const VAN_DER_POL_SOURCE: &str = "SciPy 1.17.1 solve_ivp, Radau IIA (order 5), rtol = 1e-13 and 1e-12 \
    (agreeing to 2e-15), atol = 1e-16, analytic Jacobian. The Test Set's VDPOL is the scaled form \
    (epsilon = 1e-6, t in [0, 2]), so its values do not apply to the unscaled mu = 1000 used here";

/// HIRES ("High Irradiance RESponse"), a plant-physiology model of Schäfer (1975) in the Test Set for IVP
/// Solvers (Mazzia and Magherini, release 2.4, problem HIRES): eight linear-plus-one-bilinear reactions,
/// stiff (Jacobian eigenvalues down to about −2e2 plus the fast bilinear term 280·y₆y₈).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Hires;

/// The Test Set's reference at t = 321.8122 (computed there with RADAU5 in quadruple precision,
/// rtol = atol = 1.1e-18).
pub const HIRES_REFERENCE: [f64; 8] = [
    0.737_131_257_332_566_8e-3,
    0.144_248_572_631_618_5e-3,
    0.588_872_974_096_757_5e-4,
    0.117_565_134_328_314_9e-2,
    0.238_635_619_883_133_1e-2,
    0.623_896_825_274_279_6e-2,
    0.284_999_839_518_576_9e-2,
    0.285_000_160_481_423_1e-2,
];

/// Where [`HIRES_REFERENCE`] comes from.
pub const HIRES_SOURCE: &str = "Test Set for IVP Solvers (Mazzia, Magherini; Bari), problem HIRES, \
    reference solution at t = 321.8122 (RADAU5 in extended precision, rtol = atol = 1.1e-18)";

impl ScalarRhs for Hires {
    fn rhs_generic<S: Scalar>(&self, _t: S, y: &[S], d: &mut [S]) {
        let r = y[5] * y[7] * 280.0;
        d[0] = y[0] * -1.71 + y[1] * 0.43 + y[2] * 8.32 + 0.0007;
        d[1] = y[0] * 1.71 - y[1] * 8.75;
        d[2] = y[2] * -10.03 + y[3] * 0.43 + y[4] * 0.035;
        d[3] = y[1] * 8.32 + y[2] * 1.71 - y[3] * 1.12;
        d[4] = y[4] * -1.745 + (y[5] + y[6]) * 0.43;
        d[5] = -r + y[3] * 0.69 + y[4] * 1.71 - y[5] * 0.43 + y[6] * 0.69;
        d[6] = r - y[6] * 1.81;
        d[7] = -d[6];
    }
}

impl Problem for Hires {
    fn dim(&self) -> usize {
        8
    }
    scalar_rhs!();
    fn jacobian(&self, _t: f64, y: &[f64], j: &mut [f64]) -> bool {
        j.fill(0.0);
        // Column-major: j[i + 8 * k] = ∂fᵢ/∂yₖ.
        let mut set = |i: usize, k: usize, v: f64| j[i + 8 * k] = v;
        set(0, 0, -1.71);
        set(0, 1, 0.43);
        set(0, 2, 8.32);
        set(1, 0, 1.71);
        set(1, 1, -8.75);
        set(2, 2, -10.03);
        set(2, 3, 0.43);
        set(2, 4, 0.035);
        set(3, 1, 8.32);
        set(3, 2, 1.71);
        set(3, 3, -1.12);
        set(4, 4, -1.745);
        set(4, 5, 0.43);
        set(4, 6, 0.43);
        set(5, 3, 0.69);
        set(5, 4, 1.71);
        set(5, 5, -0.43 - 280.0 * y[7]);
        set(5, 6, 0.69);
        set(5, 7, -280.0 * y[5]);
        set(6, 5, 280.0 * y[7]);
        set(6, 6, -1.81);
        set(6, 7, 280.0 * y[5]);
        set(7, 5, -280.0 * y[7]);
        set(7, 6, 1.81);
        set(7, 7, -280.0 * y[5]);
        true
    }
}

/// Robertson's chemical kinetics (H. H. Robertson, 1966), the classic stiff test (Hairer & Wanner, Solving
/// ODEs II, §IV.1, eq. (1.4); Test Set for IVP Solvers, problem ROBER):
///
/// y₁′ = −k₁y₁ + k₃y₂y₃, y₂′ = k₁y₁ − k₃y₂y₃ − k₂y₂², y₃′ = k₂y₂².
///
/// The sum y₁ + y₂ + y₃ is conserved (every linear one-step method conserves it too). The fast reaction
/// k₂ = 3e7 makes the Jacobian's eigenvalues reach about −1e4 while the solution varies on scales of 1 to 1e11.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Robertson {
    /// Rate k₁ of y₁ → y₂.
    pub k1: f64,
    /// Rate k₂ of 2y₂ → y₂ + y₃.
    pub k2: f64,
    /// Rate k₃ of y₂ + y₃ → y₁ + y₃.
    pub k3: f64,
}

impl Robertson {
    /// k₁ = 0.04, k₂ = 3e7, k₃ = 1e4.
    pub const STANDARD: Robertson = Robertson {
        k1: 0.04,
        k2: 3e7,
        k3: 1e4,
    };
}

impl ScalarRhs for Robertson {
    fn rhs_generic<S: Scalar>(&self, _t: S, y: &[S], d: &mut [S]) {
        let fast = y[1] * y[1] * self.k2;
        let back = y[1] * y[2] * self.k3;
        d[0] = back - y[0] * self.k1;
        d[1] = y[0] * self.k1 - back - fast;
        d[2] = fast;
    }
}

impl Problem for Robertson {
    fn dim(&self) -> usize {
        3
    }
    scalar_rhs!();
    fn jacobian(&self, _t: f64, y: &[f64], j: &mut [f64]) -> bool {
        let (k1, k2, k3) = (self.k1, self.k2, self.k3);
        // Column-major: column 0 = ∂f/∂y₁, 1 = ∂f/∂y₂, 2 = ∂f/∂y₃.
        j.copy_from_slice(&[
            -k1,
            k1,
            0.0,
            k3 * y[2],
            -k3 * y[2] - 2.0 * k2 * y[1],
            2.0 * k2 * y[1],
            k3 * y[1],
            -k3 * y[1],
            0.0,
        ]);
        true
    }
}

/// The van der Pol oscillator in its unscaled form q″ = μ(1 − q²)q′ − q, state (q, q′). For large μ it is a
/// relaxation oscillation: slow drifts along q′ ≈ q/(μ(1 − q²)) with Jacobian eigenvalue ≈ −μ(q² − 1),
/// separated by jumps lasting O(1/μ); from (2, 0) the first jump comes at t ≈ μ(3/2 − ln 2) ≈ 807 for μ = 1000.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VanDerPol {
    /// The damping parameter μ (> 0 stiff for large values).
    pub mu: f64,
}

impl VanDerPol {
    /// μ = 1000.
    pub const STIFF: VanDerPol = VanDerPol { mu: 1e3 };
}

impl ScalarRhs for VanDerPol {
    fn rhs_generic<S: Scalar>(&self, _t: S, y: &[S], d: &mut [S]) {
        d[0] = y[1];
        d[1] = (-(y[0] * y[0]) + 1.0) * y[1] * self.mu - y[0];
    }
}

impl SecondOrder for VanDerPol {
    fn positions(&self) -> usize {
        1
    }
    fn acceleration(&self, _t: f64, p: &[f64], v: &[f64], a: &mut [f64]) {
        a[0] = self.mu * (1.0 - p[0] * p[0]) * v[0] - p[0];
    }
    fn velocity_dependent(&self) -> bool {
        true
    }
}

impl Problem for VanDerPol {
    fn dim(&self) -> usize {
        2
    }
    scalar_rhs!();
    fn jacobian(&self, _t: f64, y: &[f64], j: &mut [f64]) -> bool {
        let mu = self.mu;
        j.copy_from_slice(&[
            0.0,
            -2.0 * mu * y[0] * y[1] - 1.0,
            1.0,
            mu * (1.0 - y[0] * y[0]),
        ]);
        true
    }
    fn second_order(&self) -> Option<&dyn SecondOrder> {
        Some(self)
    }
}

/// A stiff linear system y′ = A y with A = Q D Q, D = diag(λ₁, …, λₙ) and Q = I − 2vvᵀ a Householder
/// reflection (symmetric and orthogonal, so A is full and symmetric and exp(At) = Q exp(Dt) Q exactly).
/// The standard system has n = 7 and λₖ = −10^k, k = 0, …, 6: a stiffness ratio of 1e6.
#[derive(Debug, Clone, PartialEq)]
pub struct StiffLinear {
    lambda: Vec<f64>,
    q: Vec<f64>,
    a: Vec<f64>,
}

impl StiffLinear {
    /// Dimension of [`StiffLinear::standard`].
    pub const STANDARD_DIM: usize = 7;

    /// Eigenvalues −1, −10, …, −1e6 and v ∝ (1, 2, …, 7).
    pub fn standard() -> Self {
        let lambda = (0..Self::STANDARD_DIM)
            .map(|k| -(10f64.powi(k as i32)))
            .collect();
        let v = (1..=Self::STANDARD_DIM).map(|k| k as f64).collect();
        Self::new(lambda, v).expect("valid")
    }

    /// A system with eigenvalues `lambda` and the reflection through the plane normal to `v` (same length,
    /// finite, v ≠ 0; the eigenvalues may be any finite reals).
    pub fn new(lambda: Vec<f64>, v: Vec<f64>) -> Result<Self> {
        let n = lambda.len();
        let nv = v.iter().map(|x| x * x).sum::<f64>().sqrt();
        if n == 0
            || v.len() != n
            || !(nv.is_finite() && nv > 0.0)
            || lambda.iter().any(|l| !l.is_finite())
        {
            return Err(Error::invalid(format!(
                "StiffLinear::new needs n >= 1 finite eigenvalues and a non-zero finite vector v of the same \
                 length (got {} eigenvalues, {} entries of v)",
                n,
                v.len()
            )));
        }
        let u: Vec<f64> = v.iter().map(|x| x / nv).collect();
        // Row-major n×n.
        let mut q = vec![0.0; n * n];
        for i in 0..n {
            for j in 0..n {
                q[i * n + j] = if i == j { 1.0 } else { 0.0 } - 2.0 * u[i] * u[j];
            }
        }
        let mut a = vec![0.0; n * n];
        for i in 0..n {
            for j in 0..n {
                a[i * n + j] = (0..n)
                    .map(|k| q[i * n + k] * lambda[k] * q[k * n + j])
                    .sum();
            }
        }
        Ok(Self { lambda, q, a })
    }

    /// The eigenvalues λₖ.
    pub fn eigenvalues(&self) -> &[f64] {
        &self.lambda
    }

    /// Coordinates of y in the eigenbasis, Q y (Q is its own inverse); each evolves as e^{λₖt}.
    pub fn modal_into(&self, y: &[f64], out: &mut [f64]) {
        let n = self.lambda.len();
        for i in 0..n {
            out[i] = (0..n).map(|k| self.q[i * n + k] * y[k]).sum();
        }
    }

    /// Entry (i, j) of A.
    pub fn a(&self, i: usize, j: usize) -> f64 {
        self.a[i * self.lambda.len() + j]
    }
}

impl ScalarRhs for StiffLinear {
    fn rhs_generic<S: Scalar>(&self, _t: S, y: &[S], d: &mut [S]) {
        let n = self.lambda.len();
        for i in 0..n {
            let row = &self.a[i * n..(i + 1) * n];
            let mut acc = y[0] * row[0];
            for j in 1..n {
                acc += y[j] * row[j];
            }
            d[i] = acc;
        }
    }
}

impl Problem for StiffLinear {
    fn dim(&self) -> usize {
        self.lambda.len()
    }
    scalar_rhs!();
    fn jacobian(&self, _t: f64, _y: &[f64], j: &mut [f64]) -> bool {
        let n = self.lambda.len();
        for c in 0..n {
            for r in 0..n {
                j[r + n * c] = self.a[r * n + c];
            }
        }
        true
    }
    fn exact(&self, t0: f64, y0: &[f64], t: f64, out: &mut [f64]) -> bool {
        let n = self.lambda.len();
        let tau = t - t0;
        // out = Q exp(D τ) Q y0, summed in the eigenbasis so that the fast modes underflow cleanly to 0.
        for i in 0..n {
            out[i] = 0.0;
        }
        for k in 0..n {
            let mk: f64 = (0..n).map(|j| self.q[k * n + j] * y0[j]).sum();
            let c = mk * (self.lambda[k] * tau).exp();
            for i in 0..n {
                out[i] += self.q[i * n + k] * c;
            }
        }
        true
    }
}
