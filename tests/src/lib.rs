//! Shared helpers for the workspace tests: `#[track_caller] check_*` assertions whose failure messages
//! print everything needed to diagnose them, extra nonlinear test problems, and proptest strategies.
#![deny(missing_docs)]

use proptest::prelude::*;
use stepwise_ode::problem::{SecondOrder, second_order_rhs};
use stepwise_ode::zoo::ZooEntry;
use stepwise_ode::{ConvergenceStudy, Problem, Scheme, convergence_study};

/// One initial value problem with the solution at its end time: what a convergence study needs.
pub struct Case<'a> {
    /// Name used in failure messages.
    pub name: String,
    /// The right-hand side.
    pub problem: &'a dyn Problem,
    /// Start time.
    pub t0: f64,
    /// Initial state.
    pub y0: Vec<f64>,
    /// End time.
    pub t_end: f64,
    /// Solution at `t_end`.
    pub reference: Vec<f64>,
}

impl<'a> From<&'a ZooEntry> for Case<'a> {
    fn from(e: &'a ZooEntry) -> Self {
        Case {
            name: e.name.to_string(),
            problem: e.problem.as_ref(),
            t0: e.t0,
            y0: e.y0.clone(),
            t_end: e.t_end,
            reference: e.solution_at_end(),
        }
    }
}

impl<'a, P: Problem> From<(&'a P, f64, &[f64], f64, &[f64])> for Case<'a> {
    fn from((problem, t0, y0, t_end, reference): (&'a P, f64, &[f64], f64, &[f64])) -> Self {
        Case {
            name: std::any::type_name::<P>()
                .rsplit("::")
                .next()
                .unwrap_or("problem")
                .to_string(),
            problem,
            t0,
            y0: y0.to_vec(),
            t_end,
            reference: reference.to_vec(),
        }
    }
}

/// The whole table of a study, one line per level, for failure messages and `--nocapture` runs.
pub fn format_study(study: &ConvergenceStudy) -> String {
    let mut s = format!(
        "scheme {} (order {}), window [{:.3e}, {:.1e}], observed order {}\n{:>12} {:>10} {:>12} {:>5} {:>8}\n",
        study.scheme,
        study.expected_order,
        study.window_lo,
        study.window_hi,
        study.observed_order.map_or(
            "none (fewer than 3 levels in the window)".into(),
            |p| format!("{p:.4}")
        ),
        "h",
        "steps",
        "error",
        "used",
        "slope",
    );
    let mut prev: Option<(f64, f64)> = None;
    for p in &study.points {
        let slope = match prev {
            Some((h0, e0)) if p.error > 0.0 && e0 > 0.0 => {
                format!("{:8.3}", (e0 / p.error).log10() / (h0 / p.h).log10())
            }
            _ => format!("{:>8}", "-"),
        };
        s += &format!(
            "{:12.5e} {:10} {:12.4e} {:>5} {slope}\n",
            p.h,
            p.steps,
            p.error,
            if p.used { "yes" } else { "no" }
        );
        prev = Some((p.h, p.error));
    }
    s
}

/// Runs [`convergence_study`] for the named scheme on `case` with steps h_max, h_max/2, … (`levels` of them)
/// and asserts that the observed global order is within ±0.1 of the scheme's order. Panics with the whole
/// table (h, steps, error, used, local slope) otherwise. Returns the study for further checks.
#[track_caller]
pub fn check_order<'a>(
    case: impl Into<Case<'a>>,
    scheme: &str,
    h_max: f64,
    levels: usize,
) -> ConvergenceStudy {
    let case = case.into();
    let sch = Scheme::by_name(scheme).unwrap_or_else(|e| panic!("{e}"));
    check_order_of(&case, &sch, sch.order() as f64, h_max, levels)
}

/// [`check_order`] for any scheme value (a user tableau, a perturbed one) against an explicit expected
/// order.
#[track_caller]
pub fn check_order_of(
    case: &Case<'_>,
    scheme: &Scheme,
    expected: f64,
    h_max: f64,
    levels: usize,
) -> ConvergenceStudy {
    let study = convergence_study(
        case.problem,
        scheme,
        case.t0,
        &case.y0,
        case.t_end,
        &case.reference,
        h_max,
        levels,
    )
    .unwrap_or_else(|e| {
        panic!(
            "convergence study of {} on {} failed: {e}",
            scheme.name(),
            case.name
        )
    });
    let ok = study
        .observed_order
        .is_some_and(|p| (p - expected).abs() <= 0.1);
    assert!(
        ok,
        "{} on {}: observed order is not within ±0.1 of {expected}\n{}",
        scheme.name(),
        case.name,
        format_study(&study)
    );
    study
}

/// Max-norm distance.
pub fn max_diff(a: &[f64], b: &[f64]) -> f64 {
    assert_eq!(a.len(), b.len(), "max_diff of vectors of different lengths");
    a.iter()
        .zip(b)
        .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()))
}

/// Max norm.
pub fn max_abs(a: &[f64]) -> f64 {
    a.iter().fold(0.0f64, |m, x| m.max(x.abs()))
}

/// Asserts |actual − expected| ≤ tol with a message naming the quantity.
#[track_caller]
pub fn check_close(what: &str, actual: f64, expected: f64, tol: f64) {
    assert!(
        (actual - expected).abs() <= tol,
        "{what}: got {actual:.17e}, expected {expected:.17e} (difference {:.3e} > tolerance {tol:.1e})",
        (actual - expected).abs()
    );
}

/// The state after exactly one step of `h` of the named scheme from (t0, y0).
pub fn one_step(problem: &dyn Problem, scheme: &Scheme, t0: f64, y0: &[f64], h: f64) -> Vec<f64> {
    let mut s = scheme
        .solver(problem, t0, y0)
        .unwrap_or_else(|e| panic!("{e}"));
    s.step(problem, h).unwrap_or_else(|e| panic!("{e}"));
    s.y().to_vec()
}

/// The state after `n` steps of `h` of the named scheme from (t0, y0), stepping the solver directly.
pub fn n_steps(
    problem: &dyn Problem,
    scheme: &Scheme,
    t0: f64,
    y0: &[f64],
    h: f64,
    n: usize,
) -> Vec<f64> {
    let mut s = scheme
        .solver(problem, t0, y0)
        .unwrap_or_else(|e| panic!("{e}"));
    for _ in 0..n {
        s.step(problem, h).unwrap_or_else(|e| panic!("{e}"));
    }
    s.y().to_vec()
}

/// Least-squares slope of log(y) against log(x).
pub fn loglog_slope(x: &[f64], y: &[f64]) -> f64 {
    let lx: Vec<f64> = x.iter().map(|v| v.ln()).collect();
    let ly: Vec<f64> = y.iter().map(|v| v.ln()).collect();
    stepwise_ode::convergence::fit_line(&lx, &ly)
        .expect("at least two distinct points")
        .0
}

/// The pendulum q'' = −(g/L) sin q: a nonlinear second-order problem with a velocity-free force, for the
/// Verlet family. Energy E = v²/2 − (g/L) cos q.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pendulum {
    /// g/L.
    pub omega2: f64,
}

impl Pendulum {
    /// Energy v²/2 − ω² cos q.
    pub fn energy(&self, y: &[f64]) -> f64 {
        0.5 * y[1] * y[1] - self.omega2 * y[0].cos()
    }
}

/// Jacobi elliptic functions (sn, cn, dn)(u | m) for 0 ≤ m < 1 and the complete integral K(m), by the
/// arithmetic–geometric mean (Abramowitz & Stegun, Handbook, 16.4.1 and 17.6.1).
pub fn jacobi_sn_cn_dn(u: f64, m: f64) -> ([f64; 3], f64) {
    let (mut a, mut b) = (1.0f64, (1.0 - m).sqrt());
    let mut cs = [0.0f64; 32];
    let mut ans = [1.0f64; 32];
    let mut n = 0;
    while n < 31 {
        let c = 0.5 * (a - b);
        let an = 0.5 * (a + b);
        b = (a * b).sqrt();
        a = an;
        n += 1;
        cs[n] = c;
        ans[n] = a;
        if c.abs() < 1e-17 {
            break;
        }
    }
    let k = std::f64::consts::PI / (2.0 * a);
    let mut phi = (1u64 << n) as f64 * a * u;
    let mut prev = phi;
    for j in (1..=n).rev() {
        prev = phi;
        phi = 0.5 * (phi + (cs[j] / ans[j] * phi.sin()).asin());
    }
    let (s, c) = phi.sin_cos();
    ([s, c, c / (prev - phi).cos()], k)
}

impl Pendulum {
    /// Exact solution released from rest at angle θ₀ (|θ₀| < π) at time t₀: with k = sin(θ₀/2), m = k²,
    /// θ(t) = 2 asin(k sn(K(m) − ωτ | m)) and θ'(t) = −2kω cn(K(m) − ωτ | m), τ = t − t₀ (the Jacobi form
    /// of the pendulum, e.g. Lawden, Elliptic Functions and Applications, §5.2).
    pub fn from_rest(&self, t0: f64, theta0: f64, t: f64) -> [f64; 2] {
        let w = self.omega2.sqrt();
        let k = (0.5 * theta0).sin();
        let (_, big_k) = jacobi_sn_cn_dn(0.0, k * k);
        let ([sn, cn, _], _) = jacobi_sn_cn_dn(big_k - w * (t - t0), k * k);
        [2.0 * (k * sn).asin(), -2.0 * k * w * cn]
    }
}

impl SecondOrder for Pendulum {
    fn positions(&self) -> usize {
        1
    }
    fn acceleration(&self, _t: f64, p: &[f64], _v: &[f64], a: &mut [f64]) {
        a[0] = -self.omega2 * p[0].sin();
    }
}

impl Problem for Pendulum {
    fn dim(&self) -> usize {
        2
    }
    fn rhs(&self, t: f64, y: &[f64], dydt: &mut [f64]) {
        second_order_rhs(self, t, y, dydt)
    }
    fn exact(&self, t0: f64, y0: &[f64], t: f64, out: &mut [f64]) -> bool {
        if y0[1] != 0.0 || y0[0].abs() >= std::f64::consts::PI || self.omega2 <= 0.0 {
            return false;
        }
        out.copy_from_slice(&self.from_rest(t0, y0[0], t));
        true
    }
    fn second_order(&self) -> Option<&dyn SecondOrder> {
        Some(self)
    }
}

/// The quartic (anharmonic) oscillator q'' = −q − q³ in `n` independent copies, with energy
/// Σ v²/2 + q²/2 + q⁴/4.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Quartic {
    /// Number of independent oscillators.
    pub n: usize,
}

impl SecondOrder for Quartic {
    fn positions(&self) -> usize {
        self.n
    }
    fn acceleration(&self, _t: f64, p: &[f64], _v: &[f64], a: &mut [f64]) {
        for i in 0..self.n {
            a[i] = -p[i] - p[i] * p[i] * p[i];
        }
    }
}

impl Problem for Quartic {
    fn dim(&self) -> usize {
        2 * self.n
    }
    fn rhs(&self, t: f64, y: &[f64], dydt: &mut [f64]) {
        second_order_rhs(self, t, y, dydt)
    }
    fn second_order(&self) -> Option<&dyn SecondOrder> {
        Some(self)
    }
}

/// Strategies for property tests.
pub mod strategies {
    use super::*;

    /// Parameters of [`stepwise_ode::zoo::Linear::new`]: decay rates α, γ ∈ [−2, 0.5], rotation β ∈ [−3, 3],
    /// a reflection normal v with |v| ≥ 0.1, an initial state in [−2, 2]³ and an end time in [0.5, 3].
    pub fn linear_system() -> impl Strategy<Value = (f64, f64, f64, [f64; 3], [f64; 3], f64)> {
        (
            -2.0..0.5f64,
            -3.0..3.0f64,
            -2.0..0.5f64,
            prop::array::uniform3(-1.0..1.0f64).prop_filter("|v| >= 0.1", |v| {
                v.iter().map(|x| x * x).sum::<f64>() >= 0.01
            }),
            prop::array::uniform3(-2.0..2.0f64),
            0.5..3.0f64,
        )
    }

    /// A bound Kepler orbit: position at distance r ∈ [0.5, 1.5] at a random angle, speed a fraction
    /// f ∈ [0.8, 1.1] of the circular speed in a direction tilted at most 30° off the tangent, so the energy
    /// is negative and the orbit keeps clear of the singularity (eccentricity below about 0.55; close
    /// pericentre passages amplify rounding errors).
    pub fn kepler_state() -> impl Strategy<Value = [f64; 4]> {
        (
            0.5..1.5f64,
            0.0..std::f64::consts::TAU,
            0.8..1.1f64,
            -1.0..1.0f64,
        )
            .prop_map(|(r, th, f, tilt)| {
                let (s, c) = th.sin_cos();
                let speed = f / r.sqrt();
                let phi = tilt * std::f64::consts::FRAC_PI_6;
                // Tangent (−s, c) rotated by φ towards the radial direction (c, s).
                let (sp, cp) = phi.sin_cos();
                let dir = [-s * cp + c * sp, c * cp + s * sp];
                [r * c, r * s, speed * dir[0], speed * dir[1]]
            })
    }

    /// A librating pendulum state (ω² = 1), |q| ≤ 2, |v| ≤ 0.5: energy at most 0.125 − cos 2 ≈ 0.54, well
    /// below the separatrix (energy 1), near which the period's sensitivity to the energy amplifies
    /// rounding errors (a rotating state passing near the top missed the round trip by 6e-12).
    pub fn pendulum_state() -> impl Strategy<Value = [f64; 2]> {
        (-2.0..2.0f64, -0.5..0.5f64).prop_map(|(q, v)| [q, v])
    }
}

/// A counting global allocator for the allocation tests. Each test binary that checks "allocates nothing"
/// installs it with `#[global_allocator] static GLOBAL: Counting = Counting;` and measures with
/// [`allocations_in`](alloc_counter::allocations_in). Counting is per thread, so the test harness's other
/// threads do not interfere.
#[allow(unsafe_code)]
pub mod alloc_counter {
    use std::alloc::{GlobalAlloc, Layout, System};
    use std::cell::Cell;

    thread_local! {
        // A const-initialised Cell without destructor: reading it never allocates and never recurses.
        static ALLOCATIONS: Cell<u64> = const { Cell::new(0) };
    }

    /// Forwards to the system allocator and counts allocations of the current thread.
    pub struct Counting;

    fn count() {
        // `try_with` so an allocation during thread teardown does not panic inside the allocator.
        let _ = ALLOCATIONS.try_with(|c| c.set(c.get() + 1));
    }

    // SAFETY: forwards every call unchanged to the system allocator; the only addition is a thread-local
    // counter increment, which neither allocates nor unwinds.
    unsafe impl GlobalAlloc for Counting {
        unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
            count();
            // SAFETY: same contract as the caller's.
            unsafe { System.alloc(layout) }
        }
        unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
            count();
            // SAFETY: same contract as the caller's.
            unsafe { System.alloc_zeroed(layout) }
        }
        unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
            count();
            // SAFETY: same contract as the caller's.
            unsafe { System.realloc(ptr, layout, new_size) }
        }
        unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
            // SAFETY: same contract as the caller's.
            unsafe { System.dealloc(ptr, layout) }
        }
    }

    /// Allocations made by this thread while running `f` (0 unless [`Counting`] is the global allocator).
    pub fn allocations_in(f: impl FnOnce()) -> u64 {
        let before = ALLOCATIONS.with(Cell::get);
        f();
        ALLOCATIONS.with(Cell::get) - before
    }
}

/// The proptest configuration of every property test in the workspace: `cases` cases, with failures saved in
/// the workspace's one regressions folder, `tests/proptest-regressions/<file>` (committed), and replayed
/// first on every run, whichever package the test belongs to.
pub fn proptest_config(cases: u32, file: &str) -> proptest::test_runner::Config {
    let path = format!("{}/proptest-regressions/{file}", env!("CARGO_MANIFEST_DIR"));
    proptest::test_runner::Config {
        cases,
        // Proptest keeps the path for the whole run; one short string per test function.
        failure_persistence: Some(Box::new(
            proptest::test_runner::FileFailurePersistence::Direct(Box::leak(path.into_boxed_str())),
        )),
        ..proptest::test_runner::Config::default()
    }
}
