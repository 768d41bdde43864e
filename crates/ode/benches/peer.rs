//! Our DOPRI5 and DOP853 against the `ode_solvers` crate's `Dopri5` and `Dop853` (sparse output: every
//! accepted step stored), on Arenstorf's orbit (one period) and Kepler (e = 0.5, to t = 5), over
//! rtol = atol = 1e-4 … 1e-12.
//!
//! Two parts. First an interleaved comparison: in each round every (solver, tolerance) run is timed once,
//! ours and the peer's back to back (order alternating between rounds), rounds repeat, and the medians (and
//! minima) are reported with the final error; then the time of each of
//! our solvers is interpolated in log–log to the error the peer reached at each tolerance, which gives the
//! ratio of times *at equal error* (below 1: we are faster). Second, criterion groups at rtol = 1e-8 for the
//! usual statistics. Both sides use Hairer's controller constants (their defaults), and both store every
//! accepted step (ours through `solve_adaptive`, which also builds the solver: the same work the peer's
//! `new` + `integrate` does). Run: `cargo bench -p stepwise-ode --bench peer`.

use criterion::{BenchmarkId, Criterion};
use ode_solvers::{Dop853, Dopri5, OutputType, System, Vector4};
use std::hint::black_box;
use std::time::Instant;
use stepwise_ode::driver_adaptive::adaptive_solver;
use stepwise_ode::{AdaptiveOptions, Problem, Scheme, solve_adaptive, zoo};

/// The peer's view of one of our problems (both are 4-dimensional here).
struct Peer<P>(P);

impl<P: Problem> System<f64, Vector4<f64>> for Peer<P> {
    fn system(&self, t: f64, y: &Vector4<f64>, dy: &mut Vector4<f64>) {
        self.0.rhs(t, y.as_slice(), dy.as_mut_slice());
    }
}

#[derive(Clone, Copy, Debug, PartialEq)]
enum Solver {
    OursDopri5,
    PeerDopri5,
    OursDop853,
    PeerDop853,
}

const SOLVERS: [Solver; 4] = [
    Solver::OursDopri5,
    Solver::PeerDopri5,
    Solver::OursDop853,
    Solver::PeerDop853,
];

impl Solver {
    fn label(self) -> &'static str {
        match self {
            Solver::OursDopri5 => "stepwise dopri5",
            Solver::PeerDopri5 => "ode_solvers Dopri5",
            Solver::OursDop853 => "stepwise dop853",
            Solver::PeerDop853 => "ode_solvers Dop853",
        }
    }
}

struct Case {
    name: &'static str,
    entry: zoo::ZooEntry,
    t_end: f64,
    reference: Vec<f64>,
}

fn cases() -> Vec<Case> {
    let a = zoo::get("arenstorf").unwrap();
    let ar = a.solution_at_end();
    let k = zoo::get("kepler").unwrap();
    let kr = k.solution_at_end();
    vec![
        Case {
            name: "arenstorf",
            t_end: a.t_end,
            reference: ar,
            entry: a,
        },
        Case {
            name: "kepler",
            t_end: k.t_end,
            reference: kr,
            entry: k,
        },
    ]
}

/// One run: the final state and (accepted steps, RHS evaluations). Dispatches once to a concrete problem
/// type, so both sides call a monomorphised right-hand side.
fn run(solver: Solver, case: &Case, tol: f64) -> ([f64; 4], u64, u64) {
    match case.name {
        "arenstorf" => run_with(zoo::Arenstorf::HAIRER, solver, case, tol),
        _ => run_with(zoo::Kepler { e: 0.5 }, solver, case, tol),
    }
}

fn run_with<P: Problem + Copy>(
    p: P,
    solver: Solver,
    case: &Case,
    tol: f64,
) -> ([f64; 4], u64, u64) {
    let e = &case.entry;
    let y0 = Vector4::from_column_slice(&e.y0);
    let peer_out = |y: &Vec<Vector4<f64>>| {
        let last = y.last().expect("at least the initial state");
        [last[0], last[1], last[2], last[3]]
    };
    match solver {
        Solver::OursDopri5 | Solver::OursDop853 => {
            let name = if solver == Solver::OursDopri5 {
                "dopri5"
            } else {
                "dop853"
            };
            let sch = Scheme::by_name(name).unwrap();
            let opts = AdaptiveOptions::new(tol, tol).unwrap();
            let sol = solve_adaptive(&p, &sch, e.t0, &e.y0, case.t_end, &opts).unwrap();
            let l = sol.last();
            let st = sol.trajectory.stats;
            ([l[0], l[1], l[2], l[3]], st.steps, st.rhs_evals)
        }
        Solver::PeerDopri5 => {
            let mut s = Dopri5::new(Peer(p), e.t0, case.t_end, 0.0, y0, tol, tol);
            s.set_output(OutputType::Sparse);
            let st = s.integrate().unwrap();
            (
                peer_out(s.y_out()),
                st.accepted_steps as u64,
                st.num_eval as u64,
            )
        }
        Solver::PeerDop853 => {
            let mut s = Dop853::new(Peer(p), e.t0, case.t_end, 0.0, y0, tol, tol);
            s.set_output(OutputType::Sparse);
            let st = s.integrate().unwrap();
            (
                peer_out(s.y_out()),
                st.accepted_steps as u64,
                st.num_eval as u64,
            )
        }
    }
}

fn err(y: &[f64; 4], r: &[f64]) -> f64 {
    y.iter()
        .zip(r)
        .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()))
}

fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

/// log–log interpolation of time at error `e` on the curve (error_i, time_i) (errors need not be monotone
/// everywhere: the first bracketing pair in tolerance order is used).
fn time_at_error(points: &[(f64, f64)], e: f64) -> Option<f64> {
    points.windows(2).find_map(|w| {
        let ((e0, t0), (e1, t1)) = (w[0], w[1]);
        let (lo, hi) = (e0.min(e1), e0.max(e1));
        if e < lo || e > hi || e0 == e1 {
            return None;
        }
        let s = (e.ln() - e0.ln()) / (e1.ln() - e0.ln());
        Some((t0.ln() + s * (t1.ln() - t0.ln())).exp())
    })
}

fn interleaved() {
    let tols: Vec<f64> = (4..=12).map(|k| 10f64.powi(-k)).collect();
    let rounds = 41;
    for case in cases() {
        // Warm-up, and the errors and counts (deterministic).
        let mut info = Vec::new();
        for &s in &SOLVERS {
            for &tol in &tols {
                let (y, steps, evals) = run(s, &case, tol);
                info.push((s, tol, err(&y, &case.reference), steps, evals));
            }
        }
        // Each round times, for every tolerance and pair, our run and the peer's back to back, the order
        // alternating between rounds: the two runs compared in a per-round ratio are then microseconds
        // apart, so a shared machine's drift (which moved whole-round ratios by 0.3) cancels.
        let mut times: Vec<Vec<f64>> = vec![Vec::new(); info.len()];
        let at = |s: Solver, tol: f64| {
            info.iter()
                .position(|x| x.0 == s && x.1 == tol)
                .expect("every (solver, tolerance) was run")
        };
        for round in 0..rounds {
            for &tol in &tols {
                for pair in [
                    [Solver::OursDopri5, Solver::PeerDopri5],
                    [Solver::OursDop853, Solver::PeerDop853],
                ] {
                    let order = if round % 2 == 0 {
                        pair
                    } else {
                        [pair[1], pair[0]]
                    };
                    for s in order {
                        let t = Instant::now();
                        black_box(run(s, &case, tol));
                        times[at(s, tol)].push(t.elapsed().as_secs_f64());
                    }
                }
            }
        }
        println!(
            "\n## {} (median and min of {rounds} interleaved rounds)\n",
            case.name
        );
        println!("| solver | tol | error | steps | RHS evals | median µs | min µs |");
        println!("|---|---|---|---|---|---|---|");
        let mut med = Vec::new();
        for (i, &(s, tol, e, steps, evals)) in info.iter().enumerate() {
            let mut v = times[i].clone();
            let min = v.iter().copied().fold(f64::INFINITY, f64::min);
            let m = median(&mut v);
            med.push(m);
            println!(
                "| {} | {tol:.0e} | {e:.2e} | {steps} | {evals} | {:.1} | {:.1} |",
                s.label(),
                m * 1e6,
                min * 1e6
            );
        }
        println!(
            "\nRatio of median times at equal error (ours / peer; < 1 means we are faster):\n"
        );
        println!(
            "| pair | peer's tol | peer's error | ratio at equal error | ratio at equal tol | \
             median of per-round ratios | ratio of minima |"
        );
        println!("|---|---|---|---|---|---|---|");
        // Per (solver, tol) index: the rounds' times, for ratios taken within each round.
        let index = |s: Solver, k: usize| {
            info.iter()
                .position(|x| x.0 == s && x.1 == tols[k])
                .expect("every (solver, tolerance) was run")
        };
        for (ours, peer) in [
            (Solver::OursDopri5, Solver::PeerDopri5),
            (Solver::OursDop853, Solver::PeerDop853),
        ] {
            let curve = |s: Solver| -> Vec<(f64, f64)> {
                info.iter()
                    .zip(&med)
                    .filter(|(x, _)| x.0 == s)
                    .map(|(x, &m)| (x.2, m))
                    .collect()
            };
            let (co, cp) = (curve(ours), curve(peer));
            for (k, &(ep, tp)) in cp.iter().enumerate() {
                let at_err = time_at_error(&co, ep)
                    .map_or("n/a (outside our range)".to_string(), |t| {
                        format!("{:.3}", t / tp)
                    });
                let (io, ip) = (index(ours, k), index(peer, k));
                let mut per_round: Vec<f64> = times[io]
                    .iter()
                    .zip(&times[ip])
                    .map(|(a, b)| a / b)
                    .collect();
                let min = |v: &[f64]| v.iter().copied().fold(f64::INFINITY, f64::min);
                println!(
                    "| {} / {} | {:.0e} | {ep:.2e} | {at_err} | {:.3} | {:.3} | {:.3} |",
                    ours.label(),
                    peer.label(),
                    tols[k],
                    co[k].1 / tp,
                    median(&mut per_round),
                    min(&times[io]) / min(&times[ip])
                );
            }
        }
    }
}

/// The fixed cost of a solve on our side: building the solver by name and starting it (one RHS evaluation),
/// then a run of a single accepted step with storage, as medians over many repetitions.
fn construction() {
    let k = zoo::get("kepler").unwrap();
    let p = zoo::Kepler { e: 0.5 };
    println!("\n## Fixed cost per solve (Kepler, medians of 2001 repetitions)\n");
    println!(
        "| solver | Scheme::by_name + adaptive_solver (ns) | solve_adaptive of one step, t_end = 1e-3 (ns) |"
    );
    println!("|---|---|---|");
    for name in ["dopri5", "dop853"] {
        let mut build = Vec::new();
        let mut one = Vec::new();
        let opts = AdaptiveOptions {
            h0: Some(1e-3),
            ..AdaptiveOptions::new(1e-8, 1e-8).unwrap()
        };
        for _ in 0..2001 {
            let t = Instant::now();
            let sch = Scheme::by_name(name).unwrap();
            black_box(adaptive_solver(&sch, &p, k.t0, &k.y0, None).unwrap());
            build.push(t.elapsed().as_secs_f64());
            let t = Instant::now();
            let sch = Scheme::by_name(name).unwrap();
            black_box(solve_adaptive(&p, &sch, k.t0, &k.y0, 1e-3, &opts).unwrap());
            one.push(t.elapsed().as_secs_f64());
        }
        println!(
            "| stepwise {name} | {:.0} | {:.0} |",
            median(&mut build) * 1e9,
            median(&mut one) * 1e9
        );
    }
}

fn criterion_groups(c: &mut Criterion) {
    for case in cases() {
        let mut g = c.benchmark_group(format!("peer/{}", case.name));
        for &s in &SOLVERS {
            g.bench_with_input(BenchmarkId::new(s.label(), "1e-8"), &s, |b, &s| {
                b.iter(|| black_box(run(s, &case, 1e-8)))
            });
        }
        g.finish();
    }
}

/// `PEER_PROFILE="<solver> <case> <tol>"` (solver one of ours-dopri5, peer-dopri5, ours-dop853,
/// peer-dop853): repeats that one run for about 3 s and exits, for `perf record`.
fn profile(spec: &str) {
    let w: Vec<&str> = spec.split_whitespace().collect();
    let solver = match w.first().copied() {
        Some("ours-dopri5") => Solver::OursDopri5,
        Some("peer-dopri5") => Solver::PeerDopri5,
        Some("ours-dop853") => Solver::OursDop853,
        Some("peer-dop853") => Solver::PeerDop853,
        other => panic!("PEER_PROFILE: unknown solver {other:?}"),
    };
    let case = cases()
        .into_iter()
        .find(|c| Some(c.name) == w.get(1).copied())
        .expect("PEER_PROFILE: case arenstorf or kepler");
    let tol: f64 = w
        .get(2)
        .and_then(|x| x.parse().ok())
        .expect("PEER_PROFILE: tolerance");
    let start = Instant::now();
    let mut runs = 0u64;
    while start.elapsed().as_secs_f64() < 3.0 {
        black_box(run(solver, &case, tol));
        runs += 1;
    }
    println!(
        "{spec}: {runs} runs, {:.2} µs each",
        start.elapsed().as_secs_f64() / runs as f64 * 1e6
    );
}

fn main() {
    if let Ok(spec) = std::env::var("PEER_PROFILE") {
        return profile(&spec);
    }
    if let Ok(info) = std::fs::read_to_string("/proc/cpuinfo") {
        if let Some(model) = info.lines().find(|l| l.starts_with("model name")) {
            println!("CPU: {}", model.split(':').nth(1).unwrap_or("").trim());
        }
    }
    interleaved();
    construction();
    let mut c = Criterion::default().configure_from_args();
    criterion_groups(&mut c);
    c.final_summary();
}
