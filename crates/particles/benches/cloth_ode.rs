//! Milliseconds per step of the ODE crate's general implicit schemes on the swinging cloth of the `cloth`
//! bench at dt = 1/60 s, one core: `implicit-euler` (Newton) and `linear-implicit-euler` with a dense
//! Jacobian and LU (16×16 only: the dense LU of the 6m-dimensional system costs n³) beside the sparse path
//! (`new_sparse` on `SpringSystem::sparsity_pattern`, sparse LU) with the analytic sparse Jacobian and with
//! coloured finite differences, at 16×16 and 32×32, and the Baraff–Witkin step (sparse Cholesky) for
//! reference. Before timing it prints the work per step of each solver over its 30 warm-up steps.
//! Run: `cargo bench -p stepwise-particles --bench cloth_ode`.

use criterion::{Criterion, SamplingMode, criterion_group, criterion_main};
use std::hint::black_box;
use std::time::Duration;
use stepwise_ode::schemes::implicit_euler;
use stepwise_ode::solver::{ImplicitRk, LinearImplicitEuler, Stepper};
use stepwise_ode::sparsity::ColoredFd;
use stepwise_ode::{Problem, Stats};
use stepwise_particles::Vec3;
use stepwise_particles::baraff_witkin::{BaraffWitkin, BwOptions};
use stepwise_particles::cloth::{ClothParams, SpringSystem};

const DT: f64 = 1.0 / 60.0;
const WARM: usize = 30;

/// The `cloth` bench's cloth: 1 m × 1 m, 0.5 kg, two top corners pinned, released at 30° so it swings.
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

/// The spring system through its right-hand side only, so that the sparse solvers difference it.
struct RhsOnly<'a>(&'a SpringSystem);

impl Problem for RhsOnly<'_> {
    fn dim(&self) -> usize {
        self.0.dim()
    }
    fn rhs(&self, t: f64, y: &[f64], dydt: &mut [f64]) {
        self.0.rhs(t, y, dydt)
    }
}

#[derive(Clone, Copy)]
enum Kind {
    DenseIe,
    DenseLie,
    SparseIe,
    SparseLie,
}

fn solver(kind: Kind, sys: &SpringSystem) -> Box<dyn Stepper<dyn Problem + '_>> {
    let n = sys.dim();
    let pat = || sys.sparsity_pattern();
    match kind {
        Kind::DenseIe => Box::new(ImplicitRk::new(implicit_euler::TABLEAU, n).expect("solver")),
        Kind::DenseLie => Box::new(LinearImplicitEuler::new(n).expect("solver")),
        Kind::SparseIe => {
            Box::new(ImplicitRk::new_sparse(implicit_euler::TABLEAU, pat()).expect("solver"))
        }
        Kind::SparseLie => Box::new(LinearImplicitEuler::new_sparse(pat()).expect("solver")),
    }
}

fn per_step(st: &Stats, steps: usize) -> String {
    let k = steps as f64;
    format!(
        "per step: {:.2} Jacobians, {:.2} LUs, {:.2} Newton iterations, {:.1} RHS + {:.1} Jacobian RHS evals, {} halvings",
        st.jac_evals as f64 / k,
        st.lu_factorizations as f64 / k,
        st.newton_iterations as f64 / k,
        st.rhs_evals as f64 / k,
        st.jac_rhs_evals as f64 / k,
        st.step_halvings
    )
}

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("cloth_ode_step");
    g.sample_size(10)
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(4))
        // Flat: every sample runs the same number of steps (one, for the slow dense cases), so the slowest
        // case costs 10 steps rather than criterion's linear 1 + 2 + … + 10.
        .sampling_mode(SamplingMode::Flat);
    let cases: [(usize, &str, Kind, bool); 10] = [
        (16, "dense-implicit-euler", Kind::DenseIe, true),
        (16, "dense-linear-implicit-euler", Kind::DenseLie, true),
        (16, "sparse-implicit-euler", Kind::SparseIe, true),
        (16, "sparse-linear-implicit-euler", Kind::SparseLie, true),
        (16, "sparse-fd-implicit-euler", Kind::SparseIe, false),
        (
            16,
            "sparse-fd-linear-implicit-euler",
            Kind::SparseLie,
            false,
        ),
        (32, "sparse-implicit-euler", Kind::SparseIe, true),
        (32, "sparse-linear-implicit-euler", Kind::SparseLie, true),
        (32, "sparse-fd-implicit-euler", Kind::SparseIe, false),
        (
            32,
            "sparse-fd-linear-implicit-euler",
            Kind::SparseLie,
            false,
        ),
    ];
    for (n, name, kind, analytic) in cases {
        // Set up outside `bench_function`: criterion calls its closure once per sample.
        let sys = cloth(n);
        let rhs_only = RhsOnly(&sys);
        let p: &dyn Problem = if analytic { &sys } else { &rhs_only };
        let y0 = sys.initial_state();
        let mut s = solver(kind, &sys);
        s.reset(p, 0.0, &y0).expect("reset");
        for _ in 0..WARM {
            s.step(p, DT).expect("step");
        }
        let colours = ColoredFd::new(sys.sparsity_pattern(), 1.0)
            .expect("pattern")
            .coloring()
            .count;
        println!(
            "{n}x{n}/{name}: dim {}, {colours} colours; over {WARM} warm-up steps {}",
            sys.dim(),
            per_step(s.stats(), WARM)
        );
        g.bench_function(format!("{n}x{n}/{name}"), |b| {
            b.iter(|| {
                s.step(p, DT).expect("step");
                black_box(s.y()[0])
            })
        });
    }
    for n in [16, 32] {
        let sys = cloth(n);
        let mut bw = BaraffWitkin::new(&sys, BwOptions::default()).expect("options");
        for _ in 0..WARM {
            bw.step(&sys, DT).expect("step");
        }
        g.bench_function(format!("{n}x{n}/baraff-witkin-cholesky"), |b| {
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
