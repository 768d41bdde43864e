//! `step()` never allocates: a counting global allocator (counting per thread, so the test harness's other
//! threads do not interfere) around every built-in scheme's solver, after construction.

use stepwise_ode::schemes::{Family, NAMES};
use stepwise_ode::{FixedOptions, Problem, Scheme, integrate_fixed, zoo};

use stepwise_tests::alloc_counter::allocations_in;

/// The counter works: a Vec allocates, arithmetic does not.
#[test]
fn the_counter_sees_allocations() {
    assert!(allocations_in(|| drop(std::hint::black_box(vec![1.0f64; 16]))) >= 1);
    assert_eq!(
        allocations_in(|| {
            std::hint::black_box(1.0f64 + 2.0);
        }),
        0
    );
}

/// (name, problem, initial state, step).
type Case = (&'static str, Box<dyn Problem>, Vec<f64>, f64);

fn problems_for(scheme: &Scheme) -> Vec<Case> {
    let mut v: Vec<Case> = vec![(
        "kepler",
        Box::new(zoo::Kepler { e: 0.5 }),
        zoo::Kepler { e: 0.5 }.state_at(0.0).to_vec(),
        0.01,
    )];
    if scheme.family() != Family::Verlet {
        v.push((
            "lorenz",
            Box::new(zoo::Lorenz::CLASSIC),
            vec![1.0, 1.0, 1.0],
            0.001,
        ));
        let l96 = zoo::Lorenz96 {
            n: 40,
            forcing: 8.0,
        };
        let y0 = (0..40)
            .map(|i| 8.0 + if i == 0 { 0.01 } else { 0.0 })
            .collect();
        v.push(("lorenz96", Box::new(l96), y0, 0.001));
    }
    v
}

#[test]
fn step_of_every_scheme_allocates_nothing() {
    let mut report = Vec::new();
    for name in NAMES {
        let scheme = Scheme::by_name(name).unwrap();
        for (pname, problem, y0, h) in problems_for(&scheme) {
            let mut solver = scheme.solver(problem.as_ref(), 0.0, &y0).unwrap();
            // The very first step too: start-up steps (Störmer's Taylor step) must not allocate either.
            let n = allocations_in(|| {
                for _ in 0..200 {
                    solver.step(problem.as_ref(), h).unwrap();
                }
            });
            assert!(
                solver.y().iter().all(|x| x.is_finite()),
                "{name} on {pname}"
            );
            assert_eq!(solver.stats().steps, 200, "{name} on {pname}");
            if n != 0 {
                report.push(format!("{name} on {pname}: {n} allocations in 200 steps"));
            }
            // After a reset (same dimension) stepping stays allocation-free.
            let n = allocations_in(|| {
                solver.reset(problem.as_ref(), 0.0, &y0).unwrap();
                solver.step(problem.as_ref(), h).unwrap();
            });
            if n != 0 {
                report.push(format!(
                    "{name} on {pname}: {n} allocations in reset + step"
                ));
            }
        }
    }
    assert!(
        report.is_empty(),
        "step() allocated:\n{}",
        report.join("\n")
    );
}

#[test]
fn integrate_fixed_with_a_non_allocating_observer_allocates_nothing() {
    let mut report = Vec::new();
    for name in NAMES {
        let scheme = Scheme::by_name(name).unwrap();
        for (pname, problem, y0, h) in problems_for(&scheme) {
            let mut solver = scheme.solver(problem.as_ref(), 0.0, &y0).unwrap();
            let opts = FixedOptions::new(h, 150.5 * h).unwrap();
            let mut seen = 0u64;
            let mut sum = 0.0;
            let n = allocations_in(|| {
                let stats = integrate_fixed(problem.as_ref(), solver.as_mut(), &opts, |_t, y| {
                    seen += 1;
                    sum += y[0];
                })
                .unwrap();
                assert_eq!(stats.steps, 151);
            });
            assert_eq!(seen, 152, "{name} on {pname}: the start and 151 steps");
            assert!(sum.is_finite());
            if n != 0 {
                report.push(format!("{name} on {pname}: {n} allocations"));
            }
        }
    }
    assert!(
        report.is_empty(),
        "integrate_fixed allocated:\n{}",
        report.join("\n")
    );
}
