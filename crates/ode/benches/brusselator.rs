//! Dense against sparse linear algebra for an implicit solve: adaptive RODAS4 on the 1-D Brusselator with
//! N = 500 grid points (dimension 1000) over [0, 2] at rtol = atol = 1e-6.
//!
//! - dense: the analytic Jacobian (the cheapest dense one) and faer's dense LU of I − γhJ every step;
//! - sparse: the declared pattern, compressed finite differences (one RHS evaluation per colour) and
//!   faer's sparse LU with the symbolic analysis done once.
//!
//! The two variants run interleaved, one after the other in each round, and the report is the median of
//! each and of the per-round ratio. Run: `cargo bench -p stepwise-ode --bench brusselator`.

use std::time::Instant;
use stepwise_ode::controller::Tolerance;
use stepwise_ode::jacobian::JacobianMethod;
use stepwise_ode::schemes::rodas4;
use stepwise_ode::solver::{Method, Rosenbrock};
use stepwise_ode::zoo::Brusselator;
use stepwise_ode::{AdaptiveOptions, Stats, integrate_adaptive};

const B: Brusselator = Brusselator {
    n: 500,
    alpha: 0.02,
};

fn solve(mut s: Rosenbrock, opts: &AdaptiveOptions) -> (f64, Stats, Vec<f64>) {
    let y0 = B.initial_state();
    let start = Instant::now();
    Method::<Brusselator>::reset(&mut s, &B, 0.0, &y0).unwrap();
    let out = integrate_adaptive(&B, &mut s, 2.0, opts, |_| {}).unwrap();
    let secs = start.elapsed().as_secs_f64();
    (secs, out.stats, Method::<Brusselator>::y(&s).to_vec())
}

fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    let m = v.len() / 2;
    if v.len() % 2 == 1 {
        v[m]
    } else {
        0.5 * (v[m - 1] + v[m])
    }
}

fn main() {
    let opts = AdaptiveOptions {
        rtol: Tolerance::Scalar(1e-6),
        atol: Tolerance::Scalar(1e-6),
        ..AdaptiveOptions::default()
    };
    let dense = || Rosenbrock::new(rodas4::TABLEAU, 2 * B.n, JacobianMethod::Analytic).unwrap();
    let sparse = || Rosenbrock::new_sparse(rodas4::TABLEAU, B.pattern()).unwrap();
    let rounds = 7;
    let (mut td, mut ts, mut ratio) = (Vec::new(), Vec::new(), Vec::new());
    let mut last = None;
    for round in 0..=rounds {
        // Construction (allocation, symbolic analysis) is outside the timed region of `solve`.
        let (a, sd, yd) = solve(dense(), &opts);
        let (b, ss, ys) = solve(sparse(), &opts);
        if round == 0 {
            continue; // warm-up
        }
        td.push(a);
        ts.push(b);
        ratio.push(a / b);
        last = Some((sd, ss, yd, ys));
    }
    let (sd, ss, yd, ys) = last.unwrap();
    let diff = yd
        .iter()
        .zip(&ys)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    println!(
        "brusselator N = 500 (dim 1000), RODAS4, rtol = atol = 1e-6, t in [0, 2]; {rounds} interleaved rounds"
    );
    println!(
        "  dense  (analytic J, dense LU):  median {:.4} s  min {:.4} s  steps {} rejected {} rhs {} (+{} for J) LU {}",
        median(&mut td.clone()),
        td.iter().cloned().fold(f64::INFINITY, f64::min),
        sd.steps,
        sd.rejected,
        sd.rhs_evals,
        sd.jac_rhs_evals,
        sd.lu_factorizations
    );
    println!(
        "  sparse (coloured FD, sparse LU): median {:.4} s  min {:.4} s  steps {} rejected {} rhs {} (+{} for J) LU {}",
        median(&mut ts.clone()),
        ts.iter().cloned().fold(f64::INFINITY, f64::min),
        ss.steps,
        ss.rejected,
        ss.rhs_evals,
        ss.jac_rhs_evals,
        ss.lu_factorizations
    );
    println!(
        "  dense / sparse time: median {:.1}   max |y_dense − y_sparse| = {diff:.2e}",
        median(&mut ratio)
    );
}
