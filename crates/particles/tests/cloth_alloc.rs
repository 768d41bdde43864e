//! `BaraffWitkin::step` never allocates after construction, with every linear solver and with contacts.
//! Counted per thread by this binary's own global allocator.
#![allow(unsafe_code)]

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use stepwise_particles::baraff_witkin::{BaraffWitkin, BwOptions, ClothObstacle, LinearSolver};
use stepwise_particles::cloth::{ClothParams, SpringSystem};
use stepwise_particles::{Shape, Vec3};

thread_local! {
    static ALLOCATIONS: Cell<u64> = const { Cell::new(0) };
}

struct Counting;

// SAFETY: forwards every call unchanged to the system allocator; the only addition is a thread-local counter
// increment, which neither allocates nor unwinds.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        let _ = ALLOCATIONS.try_with(|c| c.set(c.get() + 1));
        // SAFETY: same contract as the caller's.
        unsafe { System.alloc(layout) }
    }
    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        let _ = ALLOCATIONS.try_with(|c| c.set(c.get() + 1));
        // SAFETY: same contract as the caller's.
        unsafe { System.alloc_zeroed(layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        let _ = ALLOCATIONS.try_with(|c| c.set(c.get() + 1));
        // SAFETY: same contract as the caller's.
        unsafe { System.realloc(ptr, layout, new_size) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: same contract as the caller's.
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

fn allocations_in(f: impl FnOnce()) -> u64 {
    let before = ALLOCATIONS.with(Cell::get);
    f();
    ALLOCATIONS.with(Cell::get) - before
}

#[test]
fn baraff_witkin_steps_allocate_nothing() {
    let sys = SpringSystem::cloth(&ClothParams {
        nx: 6,
        ny: 6,
        ..ClothParams::default()
    })
    .unwrap()
    .with_gravity(Vec3::new(0.0, -9.81, 0.0))
    .with_drag(1e-3);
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
