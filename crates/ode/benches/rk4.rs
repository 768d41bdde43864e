//! Nanoseconds per classical RK4 step: the generic tableau loop (`ExplicitRk` over `rk4::TABLEAU`), the
//! same through the run-time `Scheme` registry (a boxed `dyn Stepper`), four right-hand-side evaluations
//! alone (the floor any RK4 must pay), and a hand-written, non-generic RK4 on the same right-hand side.
//!
//! Problems: Lorenz-96 with n = 1000 (memory-streaming dominated) and the 3-dimensional Lorenz system
//! (overhead dominated). Run: `cargo bench -p stepwise-ode --bench rk4`; the figures and their ratios are
//! in `docs/performance.md`.

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use std::hint::black_box;
use stepwise_ode::schemes::rk4;
use stepwise_ode::solver::{ExplicitRk, Method, Stepper};
use stepwise_ode::{Problem, Scheme, zoo};

#[path = "common/hand_rk4.rs"]
mod hand_rk4;
use hand_rk4::HandRk4;

/// A state on (or near) the attractor, so that timing does not depend on a transient.
fn warm_state<P: Problem>(p: &P, y0: &[f64], h: f64, steps: usize) -> Vec<f64> {
    let mut s = HandRk4::new(y0);
    for _ in 0..steps {
        s.step(p, h);
    }
    s.y
}

fn bench_problem<P: Problem>(c: &mut Criterion, label: &str, p: &P, y0: &[f64], h: f64) {
    let mut g = c.benchmark_group(format!("rk4-step/{label}"));
    let y0 = warm_state(p, y0, h, 2000);
    let n = y0.len();

    let mut generic = ExplicitRk::new(rk4::TABLEAU, n).unwrap();
    Method::<P>::reset(&mut generic, p, 0.0, &y0).unwrap();
    g.bench_function(BenchmarkId::from_parameter("generic"), |b| {
        b.iter(|| Stepper::<P>::step(&mut generic, black_box(p), black_box(h)).unwrap())
    });

    let mut boxed = Scheme::by_name("rk4").unwrap().solver(p, 0.0, &y0).unwrap();
    g.bench_function(BenchmarkId::from_parameter("registry-dyn"), |b| {
        b.iter(|| boxed.step(black_box(p), black_box(h)).unwrap())
    });

    let mut hand = HandRk4::new(&y0);
    g.bench_function(BenchmarkId::from_parameter("hand-written"), |b| {
        b.iter(|| hand.step(black_box(p), black_box(h)))
    });

    // Four evaluations into four buffers, from four distinct inputs as an RK4 step has (so no evaluation
    // can be hoisted or merged), with no combination work.
    let ys: Vec<Vec<f64>> = (0..4)
        .map(|i| y0.iter().map(|v| v + 1e-3 * i as f64).collect())
        .collect();
    let mut ks = vec![vec![0.0; n]; 4];
    g.bench_function(BenchmarkId::from_parameter("4-rhs"), |b| {
        b.iter(|| {
            for (yi, ki) in ys.iter().zip(ks.iter_mut()) {
                p.rhs(black_box(0.0), black_box(yi), ki);
            }
            black_box(&ks);
        })
    });
    g.finish();
}

fn benches(c: &mut Criterion) {
    let l96 = zoo::Lorenz96 {
        n: 1000,
        forcing: 8.0,
    };
    let y0: Vec<f64> = (0..1000)
        .map(|i| 8.0 + if i == 0 { 0.01 } else { 0.0 })
        .collect();
    bench_problem(c, "lorenz96-1000", &l96, &y0, 0.01);
    bench_problem(c, "lorenz3", &zoo::Lorenz::CLASSIC, &[1.0, 1.0, 1.0], 0.001);
}

criterion_group!(rk4_benches, benches);
criterion_main!(rk4_benches);
