//! Adaptive steps, dense output and event location allocate nothing after construction: a counting
//! global allocator (per thread) around the adaptive pairs' attempts, their dense output, and whole runs of
//! the `*_in` drivers with `t_eval` outputs and events, adaptive and fixed-step.

use stepwise_ode::controller::Tolerances;
use stepwise_ode::driver_adaptive::adaptive_solver;
use stepwise_ode::schemes::EMBEDDED_NAMES;
use stepwise_ode::solver::{AdaptiveStepper, Method};
use stepwise_ode::{
    AdaptiveOptions, Direction, Event, EventWorkspace, FixedOptions, Problem, Scheme, Status,
    integrate_adaptive_in, integrate_fixed_with_events_in, zoo,
};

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

/// Attempts (accepted and rejected), dense output built and evaluated: no allocation, for every pair.
#[test]
fn attempts_and_dense_output_allocate_nothing() {
    let p = zoo::Arenstorf::HAIRER;
    let tol = Tolerances {
        rtol: 1e-7.into(),
        atol: 1e-7.into(),
    };
    for name in EMBEDDED_NAMES {
        let sch = Scheme::by_name(name).unwrap();
        let mut s = adaptive_solver(&sch, &p, 0.0, &zoo::Arenstorf::Y0, None).unwrap();
        let mut out = [0.0; 4];
        let mut rejected = 0;
        let n = allocations_in(|| {
            // Hairer's initial step is exercised, then a far too large first step forces rejections.
            let _ = s.initial_step(&p, &tol, 17.0);
            let mut h = 1.0;
            for _ in 0..300 {
                match s.attempt(&p, h, &tol, 17.0).unwrap() {
                    stepwise_ode::solver::Attempt::Accepted { h_next, .. } => {
                        s.prepare_dense(&p).unwrap();
                        let d = AdaptiveStepper::<zoo::Arenstorf>::dense(&s);
                        d.eval_into(0.5 * (d.t_start() + d.t_end()), &mut out);
                        h = h_next;
                    }
                    stepwise_ode::solver::Attempt::Rejected { h_next, .. } => {
                        rejected += 1;
                        h = h_next;
                    }
                }
            }
        });
        assert!(
            rejected > 0,
            "{name}: the run should include rejected attempts"
        );
        assert!(out.iter().all(|x| x.is_finite()));
        assert_eq!(
            n, 0,
            "{name}: {n} allocations in 300 attempts with dense output"
        );
    }
}

/// Whole adaptive runs with t_eval outputs and a state-changing event (a bounce on y₂ = 0 of the Arenstorf
/// orbit, which crosses it repeatedly), through caller-owned buffers: no allocation.
#[test]
fn adaptive_runs_with_dense_output_and_events_allocate_nothing() {
    let p = zoo::Arenstorf::HAIRER;
    let t_eval: Vec<f64> = (0..50).map(|i| 0.3 * i as f64).collect();
    let opts = AdaptiveOptions::new(1e-8, 1e-8)
        .unwrap()
        .with_t_eval(t_eval);
    for name in EMBEDDED_NAMES {
        let sch = Scheme::by_name(name).unwrap();
        let mut s = adaptive_solver(&sch, &p, 0.0, &zoo::Arenstorf::Y0, None).unwrap();
        let mut ws = EventWorkspace::new(4);
        let mut crossings = [
            Event::new(|_t, y: &[f64]| y[1]).direction(Direction::Either),
            Event::new(|_t, y: &[f64]| y[0] - 0.5).on_event(|_t, y| {
                // A tiny kick: the state changes, so the solver restarts.
                y[3] *= 1.0 + 1e-9;
                stepwise_ode::EventAction::Continue
            }),
        ];
        let mut samples = 0u64;
        let n = allocations_in(|| {
            let out = integrate_adaptive_in(
                &p,
                &mut s,
                zoo::Arenstorf::PERIOD,
                &opts,
                &mut crossings,
                &mut ws,
                |_| samples += 1,
            )
            .unwrap();
            assert_eq!(out.status, Status::Completed);
        });
        assert!(
            crossings[0].count() >= 2 && crossings[1].count() >= 2,
            "{name}"
        );
        assert!(samples > 50, "{name}");
        assert_eq!(
            n, 0,
            "{name}: {n} allocations in a run with t_eval and events"
        );
    }
}

/// A fixed-step run with Hermite dense output and events (velocity Verlet on Kepler, an event on y = 0):
/// no allocation through caller-owned buffers.
#[test]
fn fixed_step_runs_with_events_allocate_nothing() {
    let k = zoo::Kepler { e: 0.5 };
    let y0 = k.state_at(0.0);
    for name in ["velocity-verlet", "rk4", "dopri5"] {
        let sch = Scheme::by_name(name).unwrap();
        let mut st = sch.solver(&k, 0.0, &y0).unwrap();
        let mut ws = EventWorkspace::new(k.dim());
        let opts = FixedOptions::new(0.01, 20.0).unwrap();
        let t_eval = [1.0, 2.0, 3.0];
        let mut ev = [Event::new(|_t, y: &[f64]| y[1])];
        let n = allocations_in(|| {
            integrate_fixed_with_events_in(
                &k,
                st.as_mut(),
                &opts,
                &t_eval,
                &mut ev,
                &mut ws,
                |_| {},
            )
            .unwrap();
        });
        assert!(ev[0].count() >= 5, "{name}: {} crossings", ev[0].count());
        assert_eq!(n, 0, "{name}: {n} allocations");
    }
}

/// The same for the adaptive Rosenbrock method (dense and sparse linear algebra) on stiff problems:
/// Jacobians, LU factorizations, attempts (accepted and rejected) and dense output allocate nothing.
#[test]
fn rosenbrock_attempts_allocate_nothing() {
    use stepwise_ode::jacobian::JacobianMethod;
    use stepwise_ode::schemes::rodas4;
    use stepwise_ode::solver::Rosenbrock;
    let tol = Tolerances {
        rtol: 1e-6.into(),
        atol: 1e-6.into(),
    };
    let vdp = zoo::get("van-der-pol").unwrap();
    let p = vdp.problem.as_ref();
    let b = zoo::Brusselator { n: 30, alpha: 0.02 };
    let solvers: Vec<(Rosenbrock, &dyn stepwise_ode::Problem, Vec<f64>)> = vec![
        (
            Rosenbrock::new(rodas4::TABLEAU, 2, JacobianMethod::Analytic).unwrap(),
            p,
            vdp.y0.clone(),
        ),
        (
            Rosenbrock::new_sparse(rodas4::TABLEAU, b.pattern()).unwrap(),
            &b,
            b.initial_state(),
        ),
    ];
    for (k, (mut s, p, y0)) in solvers.into_iter().enumerate() {
        Method::<dyn stepwise_ode::Problem>::reset(&mut s, p, 0.0, &y0).unwrap();
        let mut out = vec![0.0; y0.len()];
        let mut rejected = 0;
        let mut h = 0.5; // far too large at the start: rejections
        if k == 1 {
            // faer's numeric sparse LU keeps its factor storage and grows it to the largest fill that
            // partial pivoting has produced so far; a warm-up run lets it reach that size.
            let warm = allocations_in(|| {
                for _ in 0..100 {
                    let a = AdaptiveStepper::<dyn stepwise_ode::Problem>::attempt(
                        &mut s, p, h, &tol, 10.0,
                    );
                    h = match a.unwrap() {
                        stepwise_ode::solver::Attempt::Accepted { h_next, .. }
                        | stepwise_ode::solver::Attempt::Rejected { h_next, .. } => h_next,
                    };
                }
            });
            eprintln!("sparse warm-up: {warm} allocations in 100 attempts");
            Method::<dyn stepwise_ode::Problem>::reset(&mut s, p, 0.0, &y0).unwrap();
            h = 0.5;
        }
        let n = allocations_in(|| {
            for _ in 0..200 {
                match AdaptiveStepper::<dyn stepwise_ode::Problem>::attempt(
                    &mut s, p, h, &tol, 10.0,
                )
                .unwrap()
                {
                    stepwise_ode::solver::Attempt::Accepted { h_next, .. } => {
                        AdaptiveStepper::<dyn stepwise_ode::Problem>::prepare_dense(&mut s, p)
                            .unwrap();
                        let d = AdaptiveStepper::<dyn stepwise_ode::Problem>::dense(&s);
                        d.eval_into(0.5 * (d.t_start() + d.t_end()), &mut out);
                        h = h_next;
                    }
                    stepwise_ode::solver::Attempt::Rejected { h_next, .. } => {
                        rejected += 1;
                        h = h_next;
                    }
                }
            }
        });
        assert!(rejected > 0, "the run should include rejected attempts");
        assert!(out.iter().all(|x| x.is_finite()));
        assert_eq!(
            n,
            0,
            "{n} allocations in 200 Rosenbrock attempts (dim {})",
            y0.len()
        );
    }
}
