//! The ODE crate's general implicit schemes on a spring system with its sparse Jacobian: the analytic
//! sparse Jacobian against the dense one and finite differences, sparse against dense `implicit-euler`
//! (and the other diagonally implicit tableaux) and `linear-implicit-euler`, sparse `linear-implicit-euler`
//! against the Baraff–Witkin step, and the coloured-difference fallback for a problem without an analytic
//! sparse Jacobian. Every test is small (well under a second at opt-level 3).

use stepwise_ode::jacobian::JacobianMethod;
use stepwise_ode::schemes::{implicit_euler, implicit_midpoint, trapezoid};
use stepwise_ode::solver::{ImplicitOptions, ImplicitRk, LinearImplicitEuler, Method, Stepper};
use stepwise_ode::sparsity::{ColoredFd, Pattern};
use stepwise_ode::{ButcherTableau, Error, Problem, Stats};
use stepwise_particles::Vec3;
use stepwise_particles::baraff_witkin::{BaraffWitkin, BwOptions};
use stepwise_particles::cloth::{AnchorPath, ChainParams, ClothParams, SpringSystem};
use stepwise_particles::spring::Definiteness;

fn max_diff(a: &[f64], b: &[f64]) -> f64 {
    assert_eq!(a.len(), b.len());
    a.iter()
        .zip(b)
        .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()))
}

/// A damped chain pinned at both ends, sagging under gravity, perturbed in all three directions (so that
/// springs are stretched, compressed and bent).
fn chain(mode: Definiteness) -> (SpringSystem, Vec<f64>) {
    let sys = SpringSystem::chain(&ChainParams {
        n: 12,
        stiffness: 400.0,
        damping: 0.5,
        ..ChainParams::default()
    })
    .unwrap()
    .with_gravity(Vec3::new(0.0, -9.81, 0.0))
    .with_drag(0.02)
    .with_definiteness(mode);
    let mut y = sys.initial_state();
    for (k, v) in y.iter_mut().enumerate() {
        *v += 0.02 * ((k as f64) * 1.7).sin();
    }
    (sys, y)
}

/// A small damped cloth with its two top corners pinned (the default), gravity and drag, perturbed.
fn cloth(mode: Definiteness) -> (SpringSystem, Vec<f64>) {
    let sys = SpringSystem::cloth(&ClothParams {
        nx: 5,
        ny: 4,
        ..ClothParams::default()
    })
    .unwrap()
    .with_gravity(Vec3::new(0.0, -9.81, 0.0))
    .with_drag(0.01)
    .with_definiteness(mode);
    let mut y = sys.initial_state();
    for (k, v) in y.iter_mut().enumerate() {
        *v += 0.03 * ((k as f64) * 2.1).sin();
    }
    (sys, y)
}

/// Values on `p` read out of a dense column-major matrix.
fn gather(p: &Pattern, dense: &[f64]) -> Vec<f64> {
    let n = p.n();
    (0..n)
        .flat_map(|j| p.col(j).iter().map(move |&i| dense[i + j * n]))
        .collect()
}

#[test]
fn analytic_sparse_jacobian_equals_the_dense_one_and_finite_differences() {
    let (mut moving, y_moving) = cloth(Definiteness::Exact);
    moving
        .set_pin_path(
            0,
            AnchorPath::Sinusoid {
                center: Vec3::new(0.0, 1.0, 0.0),
                amplitude: Vec3::new(0.1, 0.0, 0.05),
                omega: 3.0,
                phase: 0.2,
            },
        )
        .unwrap();
    let systems = [
        ("chain exact", chain(Definiteness::Exact)),
        ("chain clamped", chain(Definiteness::ClampCompressed)),
        ("cloth exact", cloth(Definiteness::Exact)),
        ("cloth clamped", cloth(Definiteness::ClampCompressed)),
        ("cloth exact, moving pin", (moving, y_moving)),
    ];
    for (name, (sys, y)) in &systems {
        let n = sys.dim();
        let t = 0.37;
        let pat = sys.sparsity_pattern();
        let mut dense = vec![0.0; n * n];
        assert!(sys.jacobian(t, y, &mut dense));
        let mut sparse = vec![f64::NAN; pat.nnz()];
        assert!(sys.sparse_jacobian(t, y, &pat, &mut sparse), "{name}");
        // Entry by entry on the pattern (same sums in the same order: bit for bit) ...
        let want = gather(&pat, &dense);
        assert_eq!(sparse, want, "{name}: sparse vs dense values");
        // ... and nothing of the dense Jacobian lies outside the pattern.
        let inside: f64 = want.iter().map(|v| v.abs()).sum();
        let all: f64 = dense.iter().map(|v| v.abs()).sum();
        assert!(inside > 0.0 && inside == all, "{name}: {inside} of {all}");
        // Against coloured forward differences of the right-hand side (the exact Jacobian only: the
        // clamped one is not f's derivative on compressed springs).
        if name.contains("exact") {
            let mut cfd = ColoredFd::new(pat.clone(), 1.0).unwrap();
            let mut f0 = vec![0.0; n];
            sys.rhs(t, y, &mut f0);
            let mut fd = vec![0.0; pat.nnz()];
            let mut st = Stats::default();
            cfd.jacobian_into(sys, t, y, &f0, &mut fd, &mut st).unwrap();
            let scale = sparse.iter().fold(1.0f64, |m, v| m.max(v.abs()));
            let d = max_diff(&sparse, &fd);
            assert!(
                d < 1e-6 * scale,
                "{name}: |analytic − FD| = {d:e}, scale {scale:e}"
            );
        }
    }
    // A pattern without the system's entries is refused rather than half filled.
    let (sys, y) = chain(Definiteness::Exact);
    let diag = Pattern::from_entries(
        sys.dim(),
        &(0..sys.dim()).map(|i| (i, i)).collect::<Vec<_>>(),
    )
    .unwrap();
    let mut v = vec![0.0; diag.nnz()];
    assert!(!sys.sparse_jacobian(0.0, &y, &diag, &mut v));
}

const TABLEAUX: [ButcherTableau; 3] = [
    implicit_euler::TABLEAU,
    implicit_midpoint::TABLEAU,
    trapezoid::TABLEAU,
];

/// Runs `steps` steps of size h from y0 and returns the final state and the work counters.
fn run<P: Problem + ?Sized>(
    s: &mut dyn Stepper<P>,
    p: &P,
    y0: &[f64],
    h: f64,
    steps: usize,
) -> (Vec<f64>, Stats) {
    s.reset(p, 0.0, y0).unwrap();
    for _ in 0..steps {
        s.step(p, h).unwrap();
    }
    (s.y().to_vec(), *s.stats())
}

#[test]
fn sparse_implicit_schemes_equal_their_dense_versions_with_the_same_work() {
    for (name, (sys, y0)) in [
        ("chain", chain(Definiteness::ClampCompressed)),
        ("cloth", cloth(Definiteness::ClampCompressed)),
    ] {
        let n = sys.dim();
        let h = 1.0 / 120.0;
        let steps = 30;
        for tab in &TABLEAUX {
            let mut dense = ImplicitRk::new(tab.clone(), n).unwrap();
            let mut sparse = ImplicitRk::new_sparse(tab.clone(), sys.sparsity_pattern()).unwrap();
            let (yd, sd) = run(&mut dense, &sys, &y0, h, steps);
            let (ys, ss) = run(&mut sparse, &sys, &y0, h, steps);
            assert!(sparse.is_sparse() && !dense.is_sparse());
            assert_eq!(sparse.jacobian_method(), JacobianMethod::Analytic);
            let d = max_diff(&yd, &ys);
            eprintln!("{name} {}: max |dense − sparse| = {d:e}, {ss:?}", tab.name);
            assert!(d < 1e-10, "{name} {}: {d:e}", tab.name);
            // The same decisions (reuse, refactoring, iterations) on both paths.
            assert_eq!(sd, ss, "{name} {}: work counters", tab.name);
            assert!(ss.jac_evals >= 1 && ss.lu_factorizations >= 1 && ss.jac_rhs_evals == 0);
        }
        let mut dense = LinearImplicitEuler::new(n).unwrap();
        let mut sparse = LinearImplicitEuler::new_sparse(sys.sparsity_pattern()).unwrap();
        let (yd, sd) = run(&mut dense, &sys, &y0, h, steps);
        let (ys, ss) = run(&mut sparse, &sys, &y0, h, steps);
        let d = max_diff(&yd, &ys);
        eprintln!("{name} linear-implicit-euler: max |dense − sparse| = {d:e}");
        assert!(d < 1e-10, "{name} linear-implicit-euler: {d:e}");
        assert_eq!(sd, ss, "{name} linear-implicit-euler: work counters");
        let per_step = (
            ss.rhs_evals,
            ss.jac_evals,
            ss.lu_factorizations,
            ss.linear_solves,
        );
        let s = steps as u64;
        assert_eq!(per_step, (s, s, s, s), "one of each per step");
        // The solution moved: the comparison is not between two copies of y0.
        assert!(max_diff(&ys, &y0) > 1e-3);
    }
}

#[test]
fn sparse_linear_implicit_euler_is_the_baraff_witkin_step() {
    let (sys, y0) = cloth(Definiteness::ClampCompressed);
    let h = 1.0 / 60.0;
    let steps = 30;
    let mut bw = BaraffWitkin::new(&sys, BwOptions::default()).unwrap();
    bw.reset(0.0, &y0).unwrap();
    for _ in 0..steps {
        bw.step(&sys, h).unwrap();
    }
    let mut y_bw = vec![0.0; y0.len()];
    bw.state_into(&mut y_bw);
    let mut lie = LinearImplicitEuler::new_sparse(sys.sparsity_pattern()).unwrap();
    let (y_lie, _) = run(&mut lie, &sys, &y0, h, steps);
    let d = max_diff(&y_bw, &y_lie);
    eprintln!("sparse linear-implicit-euler vs Baraff–Witkin: {d:e}");
    assert!(
        d < 1e-10,
        "sparse linear-implicit-euler vs Baraff–Witkin: {d:e}"
    );
    assert!(max_diff(&y_lie, &y0) > 1e-2);
}

/// The spring system seen only through its right-hand side and dense Jacobian: no sparse Jacobian.
struct NoSparse<'a>(&'a SpringSystem);

impl Problem for NoSparse<'_> {
    fn dim(&self) -> usize {
        self.0.dim()
    }
    fn rhs(&self, t: f64, y: &[f64], dydt: &mut [f64]) {
        self.0.rhs(t, y, dydt)
    }
    fn jacobian(&self, t: f64, y: &[f64], jac: &mut [f64]) -> bool {
        self.0.jacobian(t, y, jac)
    }
}

#[test]
fn without_an_analytic_sparse_jacobian_the_sparse_path_uses_coloured_differences() {
    let (sys, y0) = cloth(Definiteness::Exact);
    let p = NoSparse(&sys);
    let n = p.dim();
    let pat = sys.sparsity_pattern();
    let colors = ColoredFd::new(pat.clone(), 1.0).unwrap().coloring().count as u64;
    // On this small cloth bending springs couple nearly every pair of rows: few columns share a colour.
    assert!(colors < n as u64, "{colors} colours for n = {n}");
    let fd = ImplicitOptions {
        jacobian: JacobianMethod::FiniteDifference,
        ..Default::default()
    };
    let (h, steps) = (1.0 / 120.0, 20);
    // Auto falls back to coloured differences, which agree with dense differences (structurally
    // orthogonal columns perturbed together give every row the same inputs as one column at a time).
    let mut sparse = ImplicitRk::new_sparse(implicit_euler::TABLEAU, pat.clone()).unwrap();
    let mut dense = ImplicitRk::with_options(implicit_euler::TABLEAU, n, fd).unwrap();
    let (ys, ss) = run(&mut sparse, &p, &y0, h, steps);
    let (yd, sd) = run(&mut dense, &p, &y0, h, steps);
    assert_eq!(sparse.jacobian_method(), JacobianMethod::FiniteDifference);
    let d = max_diff(&ys, &yd);
    eprintln!("implicit-euler, coloured vs dense differences: {d:e}; {ss:?}");
    assert!(d < 1e-10, "{d:e}");
    assert_eq!(ss.jac_rhs_evals, ss.jac_evals * (colors + 1));
    assert_eq!(sd.jac_rhs_evals, sd.jac_evals * (n as u64 + 1));
    assert_eq!(
        (ss.rhs_evals, ss.newton_iterations, ss.lu_factorizations),
        (sd.rhs_evals, sd.newton_iterations, sd.lu_factorizations)
    );
    // One linearised step: the same Jacobian (coloured and dense differences are bitwise equal at y0),
    // so the two agree to the rounding of the two LUs.
    let mut sparse = LinearImplicitEuler::new_sparse(pat.clone()).unwrap();
    let mut dense = LinearImplicitEuler::with_options(n, fd).unwrap();
    let (ys, _) = run(&mut sparse, &p, &y0, h, 1);
    let (yd, _) = run(&mut dense, &p, &y0, h, 1);
    let d1 = max_diff(&ys, &yd);
    // Over many steps a difference of rounding size in y changes a difference quotient by about
    // ε|f|/δ ≈ 1e-8 relative (δ = √ε·max(|y|, 1)); without Newton to absorb it, linear-implicit-euler
    // carries that noise into the solution: the two paths then agree to the differences' own accuracy.
    let (ys, ss) = run(&mut sparse, &p, &y0, h, steps);
    let (yd, _) = run(&mut dense, &p, &y0, h, steps);
    let d = max_diff(&ys, &yd);
    eprintln!(
        "linear-implicit-euler, coloured vs dense differences: {d1:e} after 1 step, {d:e} after {steps}"
    );
    assert!(d1 < 1e-11, "{d1:e}");
    assert!(d < 1e-7, "{d:e}");
    assert_eq!(ss.jac_rhs_evals, steps as u64 * (colors + 1));
    // Within the differences' own error of the analytic-Jacobian run.
    let mut exact = LinearImplicitEuler::new_sparse(pat.clone()).unwrap();
    let (ya, _) = run(&mut exact, &sys, &y0, h, steps);
    let d = max_diff(&ys, &ya);
    assert!(
        d > 0.0 && d < 1e-6,
        "coloured differences vs analytic: {d:e}"
    );
}

#[test]
fn sparse_solvers_reject_what_they_cannot_serve() {
    let (sys, y0) = chain(Definiteness::Exact);
    let pat = sys.sparsity_pattern();
    // Analytic requested from a problem without a sparse Jacobian.
    let analytic = ImplicitOptions {
        jacobian: JacobianMethod::Analytic,
        ..Default::default()
    };
    let mut s = LinearImplicitEuler::sparse_with_options(pat.clone(), analytic).unwrap();
    let e = Method::<NoSparse>::reset(&mut s, &NoSparse(&sys), 0.0, &y0).unwrap_err();
    assert!(
        matches!(&e, Error::InvalidInput { .. }) && e.to_string().contains("sparse Jacobian"),
        "{e}"
    );
    // Dual numbers have no sparse path.
    let dual = ImplicitOptions {
        jacobian: JacobianMethod::Dual,
        ..Default::default()
    };
    let e =
        ImplicitRk::sparse_with_options(implicit_euler::TABLEAU, pat.clone(), dual).unwrap_err();
    assert!(e.to_string().contains("dual"), "{e}");
    // A pattern of another dimension than the problem.
    let small = Pattern::dense(6);
    let mut s = ImplicitRk::new_sparse(implicit_euler::TABLEAU, small).unwrap();
    let e = Method::<SpringSystem>::reset(&mut s, &sys, 0.0, &y0).unwrap_err();
    assert!(e.to_string().contains("6×6"), "{e}");
}

#[test]
fn sparse_rodas4_uses_the_analytic_sparse_jacobian_when_the_problem_has_one() {
    use stepwise_ode::schemes::rodas4;
    use stepwise_ode::solver::Rosenbrock;
    let (sys, y0) = cloth(Definiteness::Exact);
    let (h, steps) = (1e-3, 20);
    let mut analytic = Rosenbrock::new_sparse(rodas4::TABLEAU, sys.sparsity_pattern()).unwrap();
    let (ya, sa) = run(&mut analytic, &sys, &y0, h, steps);
    let p = NoSparse(&sys);
    let mut coloured = Rosenbrock::new_sparse(rodas4::TABLEAU, sys.sparsity_pattern()).unwrap();
    let (yc, sc) = run(&mut coloured, &p, &y0, h, steps);
    let mut dense = Rosenbrock::new(rodas4::TABLEAU, sys.dim(), JacobianMethod::Analytic).unwrap();
    let (yd, _) = run(&mut dense, &sys, &y0, h, steps);
    // One Jacobian per step either way; only the differences cost evaluations of f.
    assert_eq!((sa.jac_evals, sa.jac_rhs_evals), (steps as u64, 0));
    assert_eq!(sc.jac_evals, steps as u64);
    assert!(sc.jac_rhs_evals >= steps as u64 * 2);
    // Analytic sparse = analytic dense up to the LUs' rounding; differences are O(√ε) away.
    let (d_dense, d_fd) = (max_diff(&ya, &yd), max_diff(&ya, &yc));
    eprintln!(
        "rodas4 sparse analytic vs dense analytic {d_dense:e}, vs coloured differences {d_fd:e}"
    );
    assert!(d_dense < 1e-10, "{d_dense:e}");
    assert!(d_fd < 1e-5, "{d_fd:e}");
}

#[test]
fn a_cloned_sparse_solver_continues_like_the_original() {
    let (sys, y0) = chain(Definiteness::ClampCompressed);
    let h = 1.0 / 120.0;
    // Keep J and the LU across steps (refresh only when Newton contracts slower than 0.9).
    let keep = ImplicitOptions {
        jacobian_refresh_rate: 0.9,
        ..Default::default()
    };
    let mut ie =
        ImplicitRk::sparse_with_options(implicit_euler::TABLEAU, sys.sparsity_pattern(), keep)
            .unwrap();
    let mut lie = LinearImplicitEuler::new_sparse(sys.sparsity_pattern()).unwrap();
    let (_, st) = run(&mut ie, &sys, &y0, h, 5);
    assert!(st.lu_reuses > 0, "{st:?}");
    let _ = run(&mut lie, &sys, &y0, h, 5);
    // The clone rebuilds faer's factorization from the pattern: it must refactor, not reuse a stale key.
    let (mut ie2, mut lie2) = (ie.clone(), lie.clone());
    for _ in 0..10 {
        ie.step(&sys, h).unwrap();
        ie2.step(&sys, h).unwrap();
        lie.step(&sys, h).unwrap();
        lie2.step(&sys, h).unwrap();
    }
    let (a, b) = (
        Method::<SpringSystem>::y(&ie),
        Method::<SpringSystem>::y(&ie2),
    );
    assert!(
        max_diff(a, b) < 1e-10,
        "implicit-euler: {:e}",
        max_diff(a, b)
    );
    let (a, b) = (
        Method::<SpringSystem>::y(&lie),
        Method::<SpringSystem>::y(&lie2),
    );
    assert!(
        max_diff(a, b) < 1e-12,
        "linear-implicit-euler: {:e}",
        max_diff(a, b)
    );
}
