//! Milliseconds per Baraff–Witkin step of a swinging cloth at dt = 1/60 s on one core: a 64×64 cloth
//! with sparse Cholesky, block-Jacobi CG and sparse LU, beside dense LU at 16×16 and 32×32 (extrapolated
//! as n³ to 64×64 in `docs/performance.md`). Before timing, prints CG's iterations per step and its
//! distance from the Cholesky answer after 1 s when `CLOTH_CG_ACCURACY` is set. Run: `cargo bench -p stepwise-particles --bench cloth`.

use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;
use stepwise_particles::Vec3;
use stepwise_particles::baraff_witkin::{BaraffWitkin, BwOptions, LinearSolver};
use stepwise_particles::cloth::{ClothParams, SpringSystem};

const DT: f64 = 1.0 / 60.0;

/// The default cloth (1 m × 1 m, 0.5 kg, k = 1000/300/50 N/m, two top corners pinned) at n × n, released
/// at 30° from the vertical so that it swings.
fn cloth(n: usize) -> SpringSystem {
    let (s, c) = (30f64.to_radians().sin(), 30f64.to_radians().cos());
    SpringSystem::cloth(&ClothParams {
        nx: n,
        ny: n,
        v_axis: Vec3::new(0.0, -c, s),
        ..ClothParams::default()
    })
    .expect("valid cloth")
    .with_gravity(Vec3::new(0.0, -9.81, 0.0))
    .with_drag(1e-4)
}

fn cg(rel_tol: f64) -> LinearSolver {
    LinearSolver::Cg {
        rel_tol,
        max_iter: 2000,
    }
}

/// A stepper after `warm` steps (so the cloth is moving and CG's warm start is realistic).
fn stepper(sys: &SpringSystem, solver: LinearSolver, warm: usize) -> BaraffWitkin {
    let mut bw = BaraffWitkin::new(
        sys,
        BwOptions {
            solver,
            ..BwOptions::default()
        },
    )
    .expect("valid options");
    for _ in 0..warm {
        bw.step(sys, DT).expect("step");
    }
    bw
}

fn report_cg_accuracy() {
    let sys = cloth(64);
    let reference = stepper(&sys, LinearSolver::Cholesky, 60);
    for tol in [1e-3, 1e-4, 1e-6, 1e-8] {
        let bw = stepper(&sys, cg(tol), 60);
        let d = bw
            .positions()
            .iter()
            .zip(reference.positions())
            .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
        println!(
            "64x64 CG rel_tol {tol:e}: {:.1} iterations/step over 60 steps, max |x - x_cholesky| after 1 s = {d:.2e} m",
            bw.stats().cg_iterations as f64 / 60.0
        );
    }
}

fn bench(c: &mut Criterion) {
    // The accuracy report costs five 64×64 runs of 60 steps: only when asked for.
    if std::env::var_os("CLOTH_CG_ACCURACY").is_some() {
        report_cg_accuracy();
    }
    let mut g = c.benchmark_group("cloth_step");
    g.sample_size(10);
    let cases: [(usize, &str, LinearSolver); 8] = [
        (64, "cholesky", LinearSolver::Cholesky),
        (64, "cg-1e-4", cg(1e-4)),
        (64, "cg-1e-6", cg(1e-6)),
        (64, "lu", LinearSolver::Lu),
        (16, "cholesky", LinearSolver::Cholesky),
        (32, "cholesky", LinearSolver::Cholesky),
        (16, "dense-lu", LinearSolver::DenseLu),
        (32, "dense-lu", LinearSolver::DenseLu),
    ];
    for (n, name, solver) in cases {
        g.bench_function(format!("{n}x{n}/{name}"), |b| {
            // Built here, so that a filtered-out case costs nothing.
            let sys = cloth(n);
            let mut bw = stepper(&sys, solver, 30);
            b.iter(|| {
                bw.step(&sys, DT).expect("step");
                black_box(bw.positions()[0])
            })
        });
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
