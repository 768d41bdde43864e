//! Milliseconds per Baraff–Witkin step of a swinging cloth at dt = 1/60 s on one core: a 64×64 cloth
//! with sparse Cholesky (double and mixed precision), block-Jacobi CG and sparse LU, beside dense LU at
//! 16×16 and 32×32 (extrapolated as n³ to 64×64 in `docs/performance.md`). After each case it prints
//! where a step's time went (assembly, factorization, solve, update and contacts; from the stepper's
//! own counters, over every step the case took). Before timing, prints the size of the 64×64 Cholesky
//! factor, and, when `CLOTH_CG_ACCURACY` is set, CG's and the mixed solver's iterations per step and
//! distance from the Cholesky answer after 1 s. Run: `cargo bench -p stepwise-particles --bench cloth`.

use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;
use stepwise_linalg::SparseCholesky;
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

fn mixed(rel_tol: f64) -> LinearSolver {
    LinearSolver::MixedCholesky {
        rel_tol,
        max_iter: 50,
    }
}

fn report_cg_accuracy() {
    let sys = cloth(64);
    let reference = stepper(&sys, LinearSolver::Cholesky, 60);
    let solvers = [1e-3, 1e-4, 1e-6, 1e-8]
        .map(|tol| (format!("CG rel_tol {tol:e}"), cg(tol)))
        .into_iter()
        .chain([1e-8, 1e-10].map(|tol| (format!("mixed Cholesky rel_tol {tol:e}"), mixed(tol))));
    for (name, solver) in solvers {
        let bw = stepper(&sys, solver, 60);
        let d = bw
            .positions()
            .iter()
            .zip(reference.positions())
            .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
        println!(
            "64x64 {name}: {:.1} iterations/step over 60 steps, max |x - x_cholesky| after 1 s = {d:.2e} m",
            bw.stats().cg_iterations as f64 / 60.0
        );
    }
}

fn bench(c: &mut Criterion) {
    // The accuracy report costs five 64×64 runs of 60 steps: only when asked for.
    if std::env::var_os("CLOTH_CG_ACCURACY").is_some() {
        report_cg_accuracy();
    }
    {
        let sys = cloth(64);
        let bw = stepper(&sys, LinearSolver::Cholesky, 0);
        let (pat, _) = bw.matrix().scalar_pattern(true);
        let chol = SparseCholesky::new(&pat).expect("SPD pattern");
        let (flops, supernodes) = chol.factor_flops();
        println!(
            "64x64 Cholesky: n = {}, nnz(A lower) = {}, nnz(L) = {}, {flops:.3e} multiply-adds per factorization, {supernodes} supernodes",
            pat.n(),
            pat.nnz(),
            chol.factor_nnz()
        );
    }
    let mut g = c.benchmark_group("cloth_step");
    g.sample_size(10);
    let cases: [(usize, &str, LinearSolver); 9] = [
        (64, "cholesky", LinearSolver::Cholesky),
        (64, "mixed-cholesky-1e-10", mixed(1e-10)),
        (64, "cg-1e-4", cg(1e-4)),
        (64, "cg-1e-6", cg(1e-6)),
        (64, "lu", LinearSolver::Lu),
        (16, "cholesky", LinearSolver::Cholesky),
        (32, "cholesky", LinearSolver::Cholesky),
        (16, "dense-lu", LinearSolver::DenseLu),
        (32, "dense-lu", LinearSolver::DenseLu),
    ];
    for (n, name, solver) in cases {
        // Built on first use, so that a filtered-out case costs nothing.
        let mut case: Option<(SpringSystem, BaraffWitkin, u64)> = None;
        g.bench_function(format!("{n}x{n}/{name}"), |b| {
            let (sys, bw, _) = case.get_or_insert_with(|| {
                let sys = cloth(n);
                let bw = stepper(&sys, solver, 30);
                let warm = bw.stats().steps;
                (sys, bw, warm)
            });
            b.iter(|| {
                bw.step(sys, DT).expect("step");
                black_box(bw.positions()[0])
            })
        });
        if let Some((_, bw, warm)) = case {
            let st = bw.stats();
            let steps = st.steps.max(1) as f64;
            let ms = |ns: u64| ns as f64 * 1e-6 / steps;
            println!(
                "{n}x{n}/{name}: per step over {} steps ({warm} warm-up): assembly {:.2} ms, factorization {:.2} ms, solve {:.2} ms, update+contacts {:.2} ms; {:.1} CG iterations/step",
                st.steps,
                ms(st.assemble_ns),
                ms(st.factor_ns),
                ms(st.solve_ns),
                ms(st.update_ns),
                st.cg_iterations as f64 / steps
            );
        }
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
