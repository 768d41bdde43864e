//! The sparse paths of `ImplicitRk` (every diagonally implicit tableau) and `LinearImplicitEuler` on a
//! problem of the ODE crate's zoo, the Brusselator (N = 40, dimension 80, banded): with coloured finite
//! differences (the zoo problem has no sparse Jacobian) against the dense finite-difference solvers, and
//! with an analytic sparse Jacobian (a wrapper gathering the zoo's dense one) against the dense analytic
//! solvers. The particle crate's tests run the same solvers on spring systems.

use stepwise_ode::jacobian::{JacobianMethod, jacobian};
use stepwise_ode::schemes::{implicit_euler, implicit_midpoint, trapezoid};
use stepwise_ode::solver::{ImplicitOptions, ImplicitRk, LinearImplicitEuler, Stepper};
use stepwise_ode::sparsity::{ColoredFd, Pattern};
use stepwise_ode::zoo::Brusselator;
use stepwise_ode::{ButcherTableau, Problem, Stats};

const B: Brusselator = Brusselator { n: 40, alpha: 0.02 };
const TABLEAUX: [ButcherTableau; 3] = [
    implicit_euler::TABLEAU,
    implicit_midpoint::TABLEAU,
    trapezoid::TABLEAU,
];

fn max_diff(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()))
}

fn run<P: Problem + ?Sized>(
    s: &mut dyn Stepper<P>,
    p: &P,
    h: f64,
    steps: usize,
) -> (Vec<f64>, Stats) {
    s.reset(p, 0.0, &B.initial_state()).unwrap();
    for _ in 0..steps {
        s.step(p, h).unwrap();
    }
    (s.y().to_vec(), *s.stats())
}

/// The Brusselator with an analytic sparse Jacobian: the zoo's dense analytic one read off on the pattern
/// (allocates; for correctness only).
struct WithSparse;

impl Problem for WithSparse {
    fn dim(&self) -> usize {
        B.dim()
    }
    fn rhs(&self, t: f64, y: &[f64], dydt: &mut [f64]) {
        B.rhs(t, y, dydt)
    }
    fn jacobian(&self, t: f64, y: &[f64], jac: &mut [f64]) -> bool {
        B.jacobian(t, y, jac)
    }
    fn sparse_jacobian(&self, t: f64, y: &[f64], pattern: &Pattern, values: &mut [f64]) -> bool {
        let n = self.dim();
        let dense = jacobian(&B, JacobianMethod::Analytic, t, y).unwrap();
        // Refuse a pattern that misses a non-zero, as the trait asks.
        let inside: usize = (0..n).map(|j| pattern.col(j).len()).sum();
        let nonzero = dense.iter().filter(|v| **v != 0.0).count();
        let mut k = 0;
        let mut covered = 0;
        for j in 0..n {
            for &i in pattern.col(j) {
                values[k] = dense[i + j * n];
                covered += usize::from(values[k] != 0.0);
                k += 1;
            }
        }
        debug_assert_eq!(k, inside);
        covered == nonzero
    }
}

#[test]
fn coloured_difference_fallback_equals_dense_differences() {
    let pat = B.pattern();
    let colours = ColoredFd::new(pat.clone(), 1.0).unwrap().coloring().count as u64;
    let fd = ImplicitOptions {
        jacobian: JacobianMethod::FiniteDifference,
        ..Default::default()
    };
    let (h, steps) = (0.05, 40);
    for tab in &TABLEAUX {
        let mut sparse = ImplicitRk::new_sparse(tab.clone(), pat.clone()).unwrap();
        let mut dense = ImplicitRk::with_options(tab.clone(), 80, fd).unwrap();
        let (ys, ss) = run(&mut sparse, &B, h, steps);
        let (yd, sd) = run(&mut dense, &B, h, steps);
        assert_eq!(sparse.jacobian_method(), JacobianMethod::FiniteDifference);
        let d = max_diff(&ys, &yd);
        eprintln!("{}: coloured vs dense differences {d:e}; {ss:?}", tab.name);
        assert!(d < 1e-10, "{}: {d:e}", tab.name);
        assert_eq!(
            ss.jac_rhs_evals,
            ss.jac_evals * (colours + 1),
            "{}",
            tab.name
        );
        assert_eq!(sd.jac_rhs_evals, sd.jac_evals * 81, "{}", tab.name);
        assert_eq!(ss.jac_evals, sd.jac_evals, "{}", tab.name);
    }
    let mut sparse = LinearImplicitEuler::new_sparse(pat).unwrap();
    let mut dense = LinearImplicitEuler::with_options(80, fd).unwrap();
    let (ys, ss) = run(&mut sparse, &B, h, 1);
    let (yd, _) = run(&mut dense, &B, h, 1);
    let d = max_diff(&ys, &yd);
    assert!(d < 1e-12, "linear-implicit-euler, one step: {d:e}");
    assert_eq!(ss.jac_rhs_evals, colours + 1);
}

#[test]
fn analytic_sparse_jacobian_path_equals_the_dense_analytic_solvers() {
    let (h, steps) = (0.05, 40);
    for tab in &TABLEAUX {
        let mut sparse = ImplicitRk::new_sparse(tab.clone(), B.pattern()).unwrap();
        let mut dense = ImplicitRk::new(tab.clone(), 80).unwrap();
        let (ys, ss) = run(&mut sparse, &WithSparse, h, steps);
        let (yd, sd) = run(&mut dense, &WithSparse, h, steps);
        assert_eq!(sparse.jacobian_method(), JacobianMethod::Analytic);
        let d = max_diff(&ys, &yd);
        assert!(d < 1e-10, "{}: {d:e}", tab.name);
        assert_eq!(ss, sd, "{}: work counters", tab.name);
        assert_eq!(ss.jac_rhs_evals, 0);
    }
    let mut sparse = LinearImplicitEuler::new_sparse(B.pattern()).unwrap();
    let mut dense = LinearImplicitEuler::new(80).unwrap();
    let (ys, ss) = run(&mut sparse, &WithSparse, h, steps);
    let (yd, sd) = run(&mut dense, &WithSparse, h, steps);
    let d = max_diff(&ys, &yd);
    assert!(d < 1e-10, "linear-implicit-euler: {d:e}");
    assert_eq!(ss, sd);
    assert!(max_diff(&ys, &B.initial_state()) > 1e-2, "the state moved");
    // A pattern that misses entries (only the diagonal): the problem refuses it and Auto falls back to
    // coloured differences, whose Jacobian then lacks the off-diagonal couplings: the step differs.
    let diag: Vec<(usize, usize)> = (0..80).map(|i| (i, i)).collect();
    let mut thin =
        LinearImplicitEuler::new_sparse(Pattern::from_entries(80, &diag).unwrap()).unwrap();
    let (yt, st) = run(&mut thin, &WithSparse, h, 1);
    assert_eq!(thin.jacobian_method(), JacobianMethod::FiniteDifference);
    assert_eq!(st.jac_rhs_evals, 2, "one colour plus f(t, y)");
    let (y1, _) = run(&mut sparse, &WithSparse, h, 1);
    assert!(max_diff(&yt, &y1) > 1e-8);
}
