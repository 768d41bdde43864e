//! `BaraffWitkin::step` never allocates after construction, with every linear solver and with contacts; nor
//! do the sparse paths of `implicit-euler` (Newton) and `linear-implicit-euler` on a cloth once faer's sparse
//! LU has grown its factor storage, with the analytic sparse Jacobian and with coloured finite differences.
//! Counted per thread by this binary's own global allocator.

use stepwise_ode::Problem;
use stepwise_ode::schemes::implicit_euler;
use stepwise_ode::solver::{ImplicitOptions, ImplicitRk, LinearImplicitEuler, Method, Stepper};
use stepwise_particles::baraff_witkin::{BaraffWitkin, BwOptions, ClothObstacle, LinearSolver};
use stepwise_particles::cloth::{ClothParams, SpringSystem};
use stepwise_particles::{Shape, Vec3};

use stepwise_tests::alloc_counter::allocations_in;

/// The 6×6 cloth both tests step: gravity and a little drag.
fn cloth_6x6() -> SpringSystem {
    SpringSystem::cloth(&ClothParams {
        nx: 6,
        ny: 6,
        ..ClothParams::default()
    })
    .unwrap()
    .with_gravity(Vec3::new(0.0, -9.81, 0.0))
    .with_drag(1e-3)
}

#[test]
fn baraff_witkin_steps_allocate_nothing() {
    let sys = cloth_6x6();
    let floor = ClothObstacle {
        shape: Shape::Plane {
            origin: Vec3::new(0.0, 0.9, 0.0),
            normal: Vec3::y(),
        },
        friction: 0.3,
    };
    for solver in [
        LinearSolver::Cholesky,
        LinearSolver::Cg {
            rel_tol: 1e-8,
            max_iter: 500,
        },
        LinearSolver::MixedCholesky {
            rel_tol: 1e-10,
            max_iter: 50,
        },
        LinearSolver::Lu,
        LinearSolver::DenseLu,
    ] {
        let opts = BwOptions {
            solver,
            obstacles: vec![floor],
            margin: 1e-3,
        };
        let mut bw = BaraffWitkin::new(&sys, opts).unwrap();
        // faer's sparse LU grows its factor storage on the first factorization; later ones reuse it.
        bw.step(&sys, 1.0 / 60.0).unwrap();
        let n = allocations_in(|| {
            for _ in 0..20 {
                bw.step(&sys, 1.0 / 60.0).unwrap();
            }
        });
        assert_eq!(n, 0, "{solver:?}: {n} allocations in 20 steps");
        assert!(
            bw.stats().contacts > 0,
            "{solver:?}: the cloth should reach the floor"
        );
    }
}

/// The spring system without its sparse Jacobian, so that the solvers use coloured differences.
struct NoSparse<'a>(&'a SpringSystem);

impl Problem for NoSparse<'_> {
    fn dim(&self) -> usize {
        self.0.dim()
    }
    fn rhs(&self, t: f64, y: &[f64], dydt: &mut [f64]) {
        self.0.rhs(t, y, dydt)
    }
}

fn check<P: Problem + ?Sized>(name: &str, s: &mut dyn Stepper<P>, p: &P, y0: &[f64]) {
    let h = 1.0 / 60.0;
    s.reset(p, 0.0, y0).unwrap();
    // faer's numeric LU grows its storage to the fill partial pivoting has produced on the first
    // factorizations; later ones reuse it.
    for _ in 0..5 {
        s.step(p, h).unwrap();
    }
    let before = *s.stats();
    let n = allocations_in(|| {
        for _ in 0..20 {
            s.step(p, h).unwrap();
        }
    });
    let st = s.stats();
    assert_eq!(n, 0, "{name}: {n} allocations in 20 steps");
    // The counted steps did real work: Jacobians and factorizations.
    assert!(
        st.linear_solves >= before.linear_solves + 20 && st.lu_factorizations >= 1,
        "{name}: {st:?}"
    );
}

fn ie_jacobians(s: &ImplicitRk) -> u64 {
    Method::<dyn Problem>::stats(s).jac_evals
}

#[test]
fn sparse_implicit_steps_allocate_nothing() {
    let sys = cloth_6x6();
    let y0 = sys.initial_state();
    // The counter works: building a sparse solver allocates.
    let built = allocations_in(|| {
        std::hint::black_box(LinearImplicitEuler::new_sparse(sys.sparsity_pattern()).unwrap());
    });
    assert!(built > 0, "the counting allocator saw nothing");
    let pat = sys.sparsity_pattern();
    let no_sparse = NoSparse(&sys);
    let mut ie = ImplicitRk::new_sparse(implicit_euler::TABLEAU, pat.clone()).unwrap();
    check("implicit-euler, analytic", &mut ie, &sys, &y0);
    let mut ie = ImplicitRk::new_sparse(implicit_euler::TABLEAU, pat.clone()).unwrap();
    check("implicit-euler, coloured FD", &mut ie, &no_sparse, &y0);
    // A refresh rate this low makes every step evaluate J and refactor: the whole sparse cycle.
    let eager = ImplicitOptions {
        jacobian_refresh_rate: 1e-12,
        ..Default::default()
    };
    for (name, p) in [
        ("implicit-euler, analytic, fresh J", &sys as &dyn Problem),
        ("implicit-euler, coloured FD, fresh J", &no_sparse),
    ] {
        let mut ie =
            ImplicitRk::sparse_with_options(implicit_euler::TABLEAU, pat.clone(), eager).unwrap();
        check(name, &mut ie, p, &y0);
        assert!(
            ie_jacobians(&ie) >= 20,
            "{name}: {:?}",
            Method::<dyn Problem>::stats(&ie)
        );
    }
    let mut lie = LinearImplicitEuler::new_sparse(pat.clone()).unwrap();
    check("linear-implicit-euler, analytic", &mut lie, &sys, &y0);
    let mut lie = LinearImplicitEuler::new_sparse(pat).unwrap();
    check(
        "linear-implicit-euler, coloured FD",
        &mut lie,
        &no_sparse,
        &y0,
    );
}
