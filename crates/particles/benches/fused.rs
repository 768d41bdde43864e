//! Particle-steps per second for 10⁶ particles under gravity + drag above a ground plane: the fused
//! per-particle path on one and on two threads, the flat-vector path beside it, and the memory-bandwidth
//! limit measured here by a streaming copy.
//!
//! The particles start 5 km up (x, z ∈ [−10, 10] m, speeds under 1 m/s), so none reaches the ground
//! during a run: every step runs the full contact search against the plane but resolves no impact (an
//! impact re-integrates the whole system, in both paths alike). The flat path refuses drag with
//! symplectic Euler (the Verlet family takes a(t, p) only), so the flat comparison is made twice at equal
//! work: symplectic Euler under gravity alone, and explicit Euler under gravity + drag.
//!
//! First, `ROUNDS` interleaved rounds (each variant once per round, the copy too) print medians and the
//! median per-round ratios, which is what survives a shared machine; then criterion measures each variant
//! on its own. Run: `cargo bench -p stepwise-particles --bench fused` (`-- --quick` for criterion's quick
//! mode; `FUSED_ROUNDS=0` skips the rounds).

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use std::hint::black_box;
use std::time::{Duration, Instant};
use stepwise_ode::Scheme;
use stepwise_particles::emit::SplitMix64;
use stepwise_particles::fused::{FusedOptions, FusedWorld};
use stepwise_particles::{
    Collider, Force, Material, ParticleInit, Shape, Vec3, World, WorldOptions,
};

const N: usize = 1_000_000;
const DT: f64 = 1.0 / 60.0;
/// Steps timed per variant and round (after one untimed step that packs the flat path's state).
const STEPS: usize = 5;

/// Bytes a fused step moves per particle-step here, counted like the copy's (bytes read + bytes written):
/// x, y, z, vx, vy, vz, mass and radius read (64) and the six components written (48), and the ageing the
/// pass does on the way, the age read and written (16). Not read in this bench, so not counted: the
/// lifetime and alive flag (9 B more when some living particle has a finite lifetime, for the death test),
/// and the resting counts (1 B, only when some particle rests). Not counted either: the write-allocate
/// reads of the target arrays (48 more), which a copy through memcpy avoids with non-temporal stores.
const FUSED_BYTES: f64 = 64.0 + 48.0 + 16.0;

fn forces(drag: bool) -> Vec<Force> {
    let mut f = vec![Force::Gravity {
        g: Vec3::new(0.0, -9.81, 0.0),
    }];
    if drag {
        f.push(Force::LinearDrag {
            k: 0.001,
            wind: Vec3::zeros(),
        });
    }
    f
}

fn ground() -> Vec<Collider> {
    vec![Collider {
        shape: Shape::Plane {
            origin: Vec3::zeros(),
            normal: Vec3::y(),
        },
        material: Material {
            restitution: 0.5,
            friction: 0.0,
        },
    }]
}

fn particles() -> impl Iterator<Item = ParticleInit> {
    let mut rng = SplitMix64::new(8);
    let mut u = move |a: f64, b: f64| a + (b - a) * rng.uniform();
    (0..N).map(move |_| ParticleInit {
        position: Vec3::new(u(-10.0, 10.0), u(5000.0, 5001.0), u(-10.0, 10.0)),
        velocity: Vec3::new(u(-0.5, 0.5), u(-0.5, 0.5), u(-0.5, 0.5)),
        mass: 0.01,
        radius: 0.01,
        lifetime: f64::INFINITY,
    })
}

fn options() -> WorldOptions {
    WorldOptions {
        dt: DT,
        ..Default::default()
    }
}

fn scheme(name: &str) -> Scheme {
    Scheme::by_name(name).expect("built-in scheme")
}

/// A world under test, stepped `steps` times per call.
enum Subject {
    Fused(Box<FusedWorld>),
    Flat(Box<World>),
}

impl Subject {
    fn fused(name: &str, drag: bool, threads: usize) -> Self {
        let fo = FusedOptions::with_threads(threads);
        let mut w = FusedWorld::new(scheme(name), options(), N, forces(drag), ground(), fo)
            .expect("fused world");
        for p in particles() {
            w.spawn(&p);
        }
        let mut s = Subject::Fused(Box::new(w));
        s.run(1);
        s
    }

    fn flat(name: &str, drag: bool) -> Self {
        let mut w = World::new(scheme(name), options(), N, forces(drag), ground()).expect("world");
        for p in particles() {
            w.spawn(&p);
        }
        let mut s = Subject::Flat(Box::new(w));
        s.run(1);
        s
    }

    fn run(&mut self, steps: usize) -> Duration {
        let start = Instant::now();
        for _ in 0..steps {
            match self {
                Subject::Fused(w) => w.step(DT).expect("fused step"),
                Subject::Flat(w) => w.step(DT).expect("flat step"),
            }
        }
        let el = start.elapsed();
        let collisions = match self {
            Subject::Fused(w) => w.collisions.len(),
            Subject::Flat(w) => w.collisions.len(),
        };
        assert_eq!(
            collisions, 0,
            "a particle reached the ground: the bench measures flight"
        );
        el
    }
}

/// A streaming copy of `2²⁴` f64 (128 MiB) each way; returns bytes read + written per second.
struct Copy {
    src: Vec<f64>,
    dst: Vec<f64>,
}

impl Copy {
    fn new() -> Self {
        let n = 1 << 24;
        Self {
            src: (0..n).map(|i| i as f64).collect(),
            dst: vec![0.0; n],
        }
    }
    fn bytes(&self) -> f64 {
        16.0 * self.src.len() as f64
    }
    fn run(&mut self) -> Duration {
        let start = Instant::now();
        self.dst.copy_from_slice(black_box(&self.src));
        black_box(&self.dst);
        start.elapsed()
    }
    /// The same copy in two halves on the two threads of `pool` (what two cores get from the memory
    /// system, which bounds what two threads of the fused pass can get).
    fn run2(&mut self, pool: &rayon::ThreadPool) -> Duration {
        let mid = self.src.len() / 2;
        let (s0, s1) = black_box(&self.src[..]).split_at(mid);
        let (d0, d1) = self.dst.split_at_mut(mid);
        let start = Instant::now();
        pool.install(|| {
            rayon::join(|| d0.copy_from_slice(s0), || d1.copy_from_slice(s1));
        });
        let el = start.elapsed();
        black_box(&self.dst);
        el
    }
}

/// A pool of two threads for the two-thread copy and access pattern.
fn pool2() -> rayon::ThreadPool {
    rayon::ThreadPoolBuilder::new()
        .num_threads(2)
        .build()
        .expect("thread pool")
}

/// The fused pass's memory traffic without its arithmetic, the same streams as the bench's pass (128 B per
/// element): read six state arrays, mass and radius, write six arrays, either into separate targets (as the
/// fused pass does, which keeps the step's start for a contact split) or in place, and age an array in
/// place. Shows what this access pattern gets from the memory system, beside the two-stream copy.
struct Pattern {
    cur: [Vec<f64>; 6],
    next: [Vec<f64>; 6],
    m: Vec<f64>,
    r: Vec<f64>,
    age: Vec<f64>,
}

impl Pattern {
    fn new() -> Self {
        let v = |c: f64| vec![c; N];
        Self {
            cur: std::array::from_fn(|c| v(c as f64)),
            next: std::array::from_fn(|_| v(0.0)),
            m: v(0.01),
            r: v(0.01),
            age: v(0.0),
        }
    }
    fn run(&mut self, in_place: bool) -> Duration {
        let start = Instant::now();
        if in_place {
            let (m, r) = (&self.m[..], &self.r[..]);
            for c in 0..6 {
                let dst = &mut self.cur[c][..N];
                for i in 0..N {
                    dst[i] += 1e-9 * (m[i] + r[i]);
                }
            }
            for a in &mut self.age {
                *a += DT;
            }
        } else {
            let cur = std::array::from_fn(|c| &self.cur[c][..]);
            let next = self.next.each_mut().map(|v| &mut v[..]);
            pattern_into(cur, next, &self.m, &self.r, &mut self.age);
        }
        black_box((&self.next, &self.cur));
        start.elapsed()
    }
    /// `run(false)` in two halves of the slots, on the two threads of `pool`.
    fn run2(&mut self, pool: &rayon::ThreadPool) -> Duration {
        let h = N / 2;
        let (m, r) = (&self.m[..], &self.r[..]);
        let cur: [&[f64]; 6] = std::array::from_fn(|c| &self.cur[c][..]);
        let [a, b, c, d, e, f] = self.next.each_mut().map(|v| v.split_at_mut(h));
        let (lo, hi) = (
            [a.0, b.0, c.0, d.0, e.0, f.0],
            [a.1, b.1, c.1, d.1, e.1, f.1],
        );
        let (age_lo, age_hi) = self.age.split_at_mut(h);
        let start = Instant::now();
        pool.install(|| {
            rayon::join(
                || pattern_into(cur.map(|s| &s[..h]), lo, &m[..h], &r[..h], age_lo),
                || pattern_into(cur.map(|s| &s[h..]), hi, &m[h..], &r[h..], age_hi),
            )
        });
        let el = start.elapsed();
        black_box(&self.next);
        el
    }
}

/// `Pattern::run(false)`'s loops over a range of slots: component by component, the best case for the
/// prefetchers (four streams at a time; the fused pass has fifteen open at once).
fn pattern_into(cur: [&[f64]; 6], next: [&mut [f64]; 6], m: &[f64], r: &[f64], age: &mut [f64]) {
    for (src, dst) in cur.into_iter().zip(next) {
        for i in 0..src.len() {
            dst[i] = src[i] + 1e-9 * (m[i] + r[i]);
        }
    }
    for a in age {
        *a += DT;
    }
}

const VARIANTS: [(&str, &str, bool, Option<usize>); 6] = [
    (
        "fused symplectic-euler g+drag 1 thread",
        "symplectic-euler",
        true,
        Some(1),
    ),
    (
        "fused symplectic-euler g+drag 2 threads",
        "symplectic-euler",
        true,
        Some(2),
    ),
    (
        "fused symplectic-euler g 1 thread",
        "symplectic-euler",
        false,
        Some(1),
    ),
    ("flat symplectic-euler g", "symplectic-euler", false, None),
    ("fused euler g+drag 1 thread", "euler", true, Some(1)),
    ("flat euler g+drag", "euler", true, None),
];

fn build(v: &(&str, &str, bool, Option<usize>)) -> Subject {
    match v.3 {
        Some(threads) => Subject::fused(v.1, v.2, threads),
        None => Subject::flat(v.1, v.2),
    }
}

fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    let m = v.len() / 2;
    if v.len() % 2 == 1 {
        v[m]
    } else {
        0.5 * (v[m - 1] + v[m])
    }
}

/// Interleaved rounds: per round, every variant runs `STEPS` steps and the copy runs three times (best of
/// three, the usual for a bandwidth figure).
fn rounds(n_rounds: usize) {
    let mut subjects: Vec<Subject> = VARIANTS.iter().map(build).collect();
    let mut copy = Copy::new();
    let mut rate = vec![Vec::new(); VARIANTS.len()];
    let mut bw = Vec::new();
    let mut r_threads = Vec::new();
    let mut r_limit = Vec::new();
    let mut r_flat_se = Vec::new();
    let mut r_flat_euler = Vec::new();
    let mut pattern = Pattern::new();
    let mut pat = [Vec::new(), Vec::new(), Vec::new()];
    let pool = pool2();
    let mut bw2 = Vec::new();
    let mut r_copy2 = Vec::new();
    let mut r_pat2 = Vec::new();
    let mut r_scaling = Vec::new();
    for _ in 0..n_rounds {
        for (k, in_place) in [false, true].into_iter().enumerate() {
            pat[k].push(N as f64 / pattern.run(in_place).as_secs_f64());
        }
        pat[2].push(N as f64 / pattern.run2(&pool).as_secs_f64());
        let b = (0..3)
            .map(|_| copy.bytes() / copy.run().as_secs_f64())
            .fold(0.0, f64::max);
        bw.push(b);
        let b2 = (0..3)
            .map(|_| copy.bytes() / copy.run2(&pool).as_secs_f64())
            .fold(0.0, f64::max);
        bw2.push(b2);
        r_copy2.push(b2 / b);
        let (p1, p2) = (pat[0].last().unwrap(), pat[2].last().unwrap());
        r_pat2.push(p2 / p1);
        let mut r = [0.0; VARIANTS.len()];
        for (i, s) in subjects.iter_mut().enumerate() {
            r[i] = (STEPS * N) as f64 / s.run(STEPS).as_secs_f64();
            rate[i].push(r[i]);
        }
        r_threads.push(r[1] / r[0]);
        r_scaling.push((r[1] / r[0]) / (b2 / b));
        r_limit.push(r[0] / (b / FUSED_BYTES));
        r_flat_se.push(r[2] / r[3]);
        r_flat_euler.push(r[4] / r[5]);
    }
    let bw = median(&mut bw);
    let bw2 = median(&mut bw2);
    println!(
        "{n_rounds} interleaved rounds of {STEPS} steps, N = {N} (medians)\n\
         streaming copy: {:.2} GB/s (read + written) -> limit {:.1} M particle-steps/s at {FUSED_BYTES} B\n\
         streaming copy on 2 threads: {:.2} GB/s -> {:.1} M particle-steps/s",
        bw / 1e9,
        bw / FUSED_BYTES / 1e6,
        bw2 / 1e9,
        bw2 / FUSED_BYTES / 1e6
    );
    println!(
        "access pattern only, component by component: into new arrays {:.1} M/s, in place {:.1} M/s, \
         into new arrays on 2 threads {:.1} M/s",
        median(&mut pat[0]) / 1e6,
        median(&mut pat[1]) / 1e6,
        median(&mut pat[2]) / 1e6
    );
    for (v, r) in VARIANTS.iter().zip(rate.iter_mut()) {
        println!("{:<42} {:8.2} M particle-steps/s", v.0, median(r) / 1e6);
    }
    println!(
        "ratios (median per round): 2 threads / 1 thread {:.2}; fused 1 thread / limit {:.2}; \
         fused / flat (symplectic-euler g) {:.1}; fused / flat (euler g+drag) {:.1}",
        median(&mut r_threads),
        median(&mut r_limit),
        median(&mut r_flat_se),
        median(&mut r_flat_euler)
    );
    println!(
        "two threads / one (median per round): copy {:.2}; access pattern {:.2}; fused {:.2}; \
         fused's scaling / the copy's {:.2}",
        median(&mut r_copy2),
        median(&mut r_pat2),
        median(&mut r_threads),
        median(&mut r_scaling)
    );
}

/// `FUSED_PROFILE=k[,steps]`: builds variant `k` of [`VARIANTS`] alone and steps it `steps` times (default
/// 100), for `perf record` to see one path without the others.
fn profile(spec: &str) {
    let mut it = spec.split(',');
    let k: usize = it
        .next()
        .and_then(|s| s.parse().ok())
        .expect("FUSED_PROFILE=k[,steps]");
    let steps: usize = it.next().and_then(|s| s.parse().ok()).unwrap_or(100);
    let v = &VARIANTS[k];
    let mut s = build(v);
    let cpu0 = cpu_seconds();
    let el = s.run(steps);
    let cpu = cpu_seconds().zip(cpu0).map(|(b, a)| b - a);
    let per_s = |t: f64| (steps * N) as f64 / t / 1e6;
    println!(
        "{}: {steps} steps, {:.2} M particle-steps/s wall, {} per CPU second",
        v.0,
        per_s(el.as_secs_f64()),
        cpu.map_or("?".into(), |c| format!("{:.2} M", per_s(c)))
    );
}

/// User + system CPU time of this process (Linux `/proc/self/stat`, at 100 ticks per second): on a machine
/// others are loading, the CPU-time rate of a one-thread variant is steadier than the wall-clock one.
fn cpu_seconds() -> Option<f64> {
    let stat = std::fs::read_to_string("/proc/self/stat").ok()?;
    let mut f = stat.rsplit_once(')')?.1.split_whitespace();
    // Fields 14 and 15 of stat(5), counted after the command name's closing parenthesis.
    let utime: f64 = f.nth(11)?.parse().ok()?;
    let stime: f64 = f.next()?.parse().ok()?;
    Some((utime + stime) / 100.0)
}

fn benches(c: &mut Criterion) {
    if let Ok(spec) = std::env::var("FUSED_PROFILE") {
        profile(&spec);
        return;
    }
    let n_rounds = std::env::var("FUSED_ROUNDS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(7);
    if n_rounds > 0 {
        rounds(n_rounds);
    }
    let mut g = c.benchmark_group("copy");
    let mut copy = Copy::new();
    g.throughput(Throughput::Bytes(copy.bytes() as u64));
    g.sample_size(20);
    g.bench_function("copy 128 MiB", |b| {
        b.iter_custom(|iters| (0..iters).map(|_| copy.run()).sum())
    });
    g.finish();
    let mut g = c.benchmark_group("particle-steps");
    g.throughput(Throughput::Elements(N as u64));
    g.sample_size(10);
    g.warm_up_time(Duration::from_secs(1));
    g.measurement_time(Duration::from_secs(8));
    for v in &VARIANTS {
        let mut s = build(v);
        g.bench_function(v.0, |b| b.iter_custom(|iters| s.run(iters as usize)));
    }
    g.finish();
}

criterion_group!(fused_benches, benches);
criterion_main!(fused_benches);
