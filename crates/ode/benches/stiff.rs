//! Time to solution of the stiff solvers (RODAS4 and radau5) on Robertson (to 1e11), Van der Pol (μ = 1000, to 2000) and HIRES
//! (to 321.8122) at rtol = 1e-6 and 1e-10, with the analytic Jacobians; error = max relative error against
//! the Test Set reference. Median of 5 runs after a warm-up. `docs/scripts/stiff_scipy.py` runs SciPy's
//! Radau, BDF and LSODA on the same problems and tolerances; the figures are in `docs/performance.md`.
//! Run: `cargo bench -p stepwise-ode --bench stiff`.

use std::time::Instant;
use stepwise_ode::controller::Tolerance;
use stepwise_ode::jacobian::JacobianMethod;
use stepwise_ode::schemes::rodas4;
use stepwise_ode::solver::{AdaptiveStepper, Radau5, Rosenbrock};
use stepwise_ode::{AdaptiveOptions, Problem, Stats, integrate_adaptive, zoo};

struct Case {
    name: &'static str,
    problem: Box<dyn Problem>,
    y0: Vec<f64>,
    t_end: f64,
    reference: Vec<f64>,
    atol: fn(f64) -> Tolerance,
}

fn cases() -> Vec<Case> {
    let rob = zoo::get("robertson").unwrap();
    let vdp = zoo::get("van-der-pol").unwrap();
    let hires = zoo::get("hires").unwrap();
    vec![
        Case {
            name: "robertson",
            problem: rob.problem,
            y0: rob.y0,
            t_end: 1e11,
            reference: vec![
                0.2083340149701255e-7,
                0.8333360770334713e-13,
                0.999_999_979_166_505,
            ],
            atol: |tol| Tolerance::PerComponent(vec![1e-6 * tol, 1e-12 * tol, 1e-6 * tol]),
        },
        Case {
            name: "van-der-pol",
            problem: vdp.problem,
            y0: vdp.y0,
            t_end: 2000.0,
            reference: vec![1.706167732170469, -0.8928097010248125e-3],
            atol: Tolerance::Scalar,
        },
        Case {
            name: "hires",
            problem: hires.problem,
            y0: hires.y0,
            t_end: hires.t_end,
            reference: zoo::HIRES_REFERENCE.to_vec(),
            atol: |tol| Tolerance::Scalar(1e-4 * tol),
        },
    ]
}

fn run(c: &Case, tol: f64, method: &str) -> (f64, f64, Stats) {
    let p = c.problem.as_ref();
    let opts = AdaptiveOptions {
        rtol: Tolerance::Scalar(tol),
        atol: (c.atol)(tol),
        max_steps: 10_000_000,
        ..AdaptiveOptions::default()
    };
    let start = Instant::now();
    let mut s: Box<dyn AdaptiveStepper<dyn Problem>> = if method == "radau5" {
        Box::new(Radau5::new(c.y0.len(), JacobianMethod::Analytic).unwrap())
    } else {
        Box::new(Rosenbrock::new(rodas4::TABLEAU, c.y0.len(), JacobianMethod::Analytic).unwrap())
    };
    s.reset(p, 0.0, &c.y0).unwrap();
    let out = integrate_adaptive(p, s.as_mut(), c.t_end, &opts, |_| {}).unwrap();
    let secs = start.elapsed().as_secs_f64();
    let y = s.y();
    let err = y
        .iter()
        .zip(&c.reference)
        .map(|(a, b)| ((a - b) / b).abs())
        .fold(0.0, f64::max);
    (secs, err, out.stats)
}

fn main() {
    println!("problem      rtol   method  median_s  min_s     nfev   njev  nlu   max_rel_err");
    for c in cases() {
        for (tol, method) in [1e-6, 1e-10]
            .into_iter()
            .flat_map(|t| [(t, "rodas4"), (t, "radau5")])
        {
            let _ = run(&c, tol, method); // warm-up
            let mut times = Vec::new();
            let mut last = None;
            for _ in 0..5 {
                let (t, e, s) = run(&c, tol, method);
                times.push(t);
                last = Some((e, s));
            }
            let (err, st) = last.unwrap();
            times.sort_by(f64::total_cmp);
            println!(
                "{:12} {tol:.0e} {method} {:9.4} {:8.4} {:8} {:6} {:5}   {err:.2e}",
                c.name, times[2], times[0], st.rhs_evals, st.jac_evals, st.lu_factorizations
            );
        }
    }
}
