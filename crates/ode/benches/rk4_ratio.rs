//! Interleaved timing of one RK4 step, for ratios that survive a noisy, shared machine.
//!
//! Criterion (`benches/rk4.rs`) measures each variant in its own time window, so a load change between
//! windows shows up as a false ratio. Here every round times a batch of steps of each variant in turn
//! (generic tableau loop, run-time registry, hand-written RK4, four RHS evaluations alone), and the
//! ratios are taken within a round; the report is the median over rounds of each time and each ratio.
//! Run: `cargo bench -p stepwise-ode --bench rk4_ratio` (figures in `docs/performance.md`).

use std::hint::black_box;
use std::time::Instant;
use stepwise_ode::schemes::rk4;
use stepwise_ode::solver::{ExplicitRk, Method, Stepper};
use stepwise_ode::{Problem, Scheme, zoo};

#[path = "common/hand_rk4.rs"]
mod hand_rk4;
use hand_rk4::HandRk4;

fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    let m = v.len() / 2;
    if v.len() % 2 == 1 {
        v[m]
    } else {
        0.5 * (v[m - 1] + v[m])
    }
}

/// Nanoseconds per call of `f`, over a batch of `reps` calls.
fn time_batch(reps: usize, mut f: impl FnMut()) -> f64 {
    let start = Instant::now();
    for _ in 0..reps {
        f();
    }
    start.elapsed().as_secs_f64() * 1e9 / reps as f64
}

fn run<P: Problem>(label: &str, p: &P, y0: &[f64], h: f64, reps: usize, rounds: usize) {
    let mut warm = HandRk4::new(y0);
    for _ in 0..2000 {
        warm.step(p, h);
    }
    let y0 = warm.y.clone();
    let n = y0.len();
    let mut generic = ExplicitRk::new(rk4::TABLEAU, n).unwrap();
    Method::<P>::reset(&mut generic, p, 0.0, &y0).unwrap();
    let mut boxed = Scheme::by_name("rk4").unwrap().solver(p, 0.0, &y0).unwrap();
    let mut hand = HandRk4::new(&y0);
    let ys: Vec<Vec<f64>> = (0..4)
        .map(|i| y0.iter().map(|v| v + 1e-3 * i as f64).collect())
        .collect();
    let mut ks = vec![vec![0.0; n]; 4];

    let names = ["generic", "registry-dyn", "hand-written", "4-rhs"];
    let mut times: Vec<Vec<f64>> = vec![Vec::new(); 4];
    let mut ratio_hand = Vec::new();
    let mut ratio_rhs = Vec::new();
    for round in 0..rounds + 1 {
        let t = [
            time_batch(reps, || {
                Stepper::<P>::step(&mut generic, black_box(p), black_box(h)).unwrap()
            }),
            time_batch(reps, || boxed.step(black_box(p), black_box(h)).unwrap()),
            time_batch(reps, || hand.step(black_box(p), black_box(h))),
            time_batch(reps, || {
                for (yi, ki) in ys.iter().zip(ks.iter_mut()) {
                    p.rhs(black_box(0.0), black_box(yi), ki);
                }
                black_box(&ks);
            }),
        ];
        if round == 0 {
            continue; // warm-up round
        }
        for (v, x) in times.iter_mut().zip(t) {
            v.push(x);
        }
        ratio_hand.push(t[0] / t[2]);
        ratio_rhs.push(t[0] / t[3]);
    }
    println!("{label} (n = {n}, {rounds} interleaved rounds of {reps} steps)");
    for (name, v) in names.iter().zip(times.iter_mut()) {
        let min = v.iter().cloned().fold(f64::INFINITY, f64::min);
        println!(
            "  {name:<13} median {:>10.1} ns/step  min {min:>10.1}",
            median(v)
        );
    }
    println!(
        "  generic / hand-written: median {:.3}   generic / 4-rhs: median {:.3}",
        median(&mut ratio_hand),
        median(&mut ratio_rhs)
    );
}

fn main() {
    // `cargo bench` passes `--bench`; nothing else is taken from the command line.
    let l96 = zoo::Lorenz96 {
        n: 1000,
        forcing: 8.0,
    };
    let y0: Vec<f64> = (0..1000)
        .map(|i| 8.0 + if i == 0 { 0.01 } else { 0.0 })
        .collect();
    run("lorenz96-1000", &l96, &y0, 0.01, 2_000, 41);
    run(
        "lorenz3",
        &zoo::Lorenz::CLASSIC,
        &[1.0, 1.0, 1.0],
        0.001,
        200_000,
        41,
    );
}
