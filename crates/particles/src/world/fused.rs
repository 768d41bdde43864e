//! The fused per-particle path: for worlds whose forces are all local (every [`Force`] is — gravity,
//! drag with wind, user drag, vortex, magnets), each particle's motion depends on its own state only, so a
//! frame step is one pass over structure-of-arrays storage (x, y, z, vx, vy, vz, mass, radius as separate
//! `Vec<f64>`) that integrates a chunk of particles in cache-resident buffers, evaluates the forces force by
//! force over the chunk (loops the compiler vectorises), and tests the chunk's swept paths against the
//! colliders, all before the chunk leaves the cache. Large pools are split across a rayon thread pool owned by
//! the world. The flat-vector path of [`World`](crate::World) (one ODE over `[p; v]` plus a contact loop)
//! streams the state several times per step; it stays for everything coupled.
//!
//! **Same trajectories as the flat path.** [`FusedWorld::step`] follows [`World::step`](crate::World::step)
//! operation for operation: the same scheme arithmetic (a kick–drift splitting's `v += (b h) a`, `p += (a h)
//! v`; an explicit Runge–Kutta tableau's stage combinations and weights, term by term), the same force sums
//! f = Σ Fⱼ then a = f / m, and the same contact semantics — the earliest contact of any (particle, collider)
//! pair along the step's cubic Hermite paths splits the step of the whole system there (the impulse, resting
//! contact, Coulomb friction kicks and release rules are those of the flat path). The only addition is a cheap
//! bound that skips the exact path search when it cannot find a contact: the Hermite path lies in the convex
//! hull of its Bernstein points p₀, p₀ + m₀/3, p₁ − m₁/3, p₁, hence within R = max |bᵢ − p₀| of p₀, and the
//! signed distance is 1-Lipschitz, so a pair with distance(p₀) − r − R above the search tolerance has none.
//! Emitters (the same schedules and generator draws), lifetimes, slot reuse and the pool policies behave as in
//! the flat path, so for the same scene and seed the two paths produce the same particles in the same slots.
//!
//! **What falls back to the flat path** ([`World::to_fused`](crate::World::to_fused) says why):
//! a [`UserForce`](crate::UserForce) (a trait object, not `Sync`), particle–particle collisions (coupled),
//! schemes that are not one-step per-particle maps (Störmer and velocity Verlet, implicit, Rosenbrock and
//! Radau methods, embedded pairs), tableaux with more than [`MAX_STAGES`] stages and more than
//! [`MAX_COLLIDERS`] colliders. One extension: symplectic
//! Euler accepts velocity-dependent forces (its kick uses a(p, v) at the velocity before the kick, the
//! semi-implicit Euler of particle systems), which the flat path refuses for the whole Verlet family; every
//! other splitting refuses them like the flat path.
//!
//! ```
//! use stepwise_particles::fused::{FusedOptions, FusedWorld};
//! use stepwise_particles::{Force, ParticleInit, Vec3, WorldOptions};
//! use stepwise_ode::Scheme;
//! let scheme = Scheme::by_name("symplectic-euler").unwrap();
//! let gravity = Force::Gravity { g: Vec3::new(0.0, -9.81, 0.0) };
//! let options = WorldOptions { dt: 0.01, ..Default::default() };
//! let mut w = FusedWorld::new(scheme, options, 8, vec![gravity], vec![], FusedOptions::serial())?;
//! w.spawn(&ParticleInit { position: Vec3::new(0.0, 1.0, 0.0), ..Default::default() });
//! w.step(0.01)?;
//! // Kick then drift: v = −g h, y = 1 − g h².
//! assert_eq!(w.position(0).y, 1.0 - 0.01 * (9.81 * 0.01));
//! # Ok::<(), stepwise_particles::Error>(())
//! ```

use super::{
    Collider, CollisionRecord, ParticleView, Spawn, StepKernel, WhenFull, WorldOptions, WorldStats,
    check_world_inputs, emit_into, frame_step,
};
use crate::emit::{Emitter, SplitMix64};
use crate::physics::collider::Shape;
use crate::physics::contact::{
    self, Bodies, HermitePath, Resting, clamp_inward, resting_friction, update_resting,
};
use crate::physics::force::Force;
use crate::pool::{ParticleId, ParticleInit, Pool};
use crate::{Error, Vec3};
use stepwise_ode::Scheme;
use stepwise_ode::schemes::registry::StepCoefficients;

/// Particles integrated together in cache-resident buffers (a multiple of every SIMD width).
const LANES: usize = 64;

/// Most stages of an explicit Runge–Kutta tableau the fused path runs (the stage buffers live on the stack).
pub const MAX_STAGES: usize = 16;

/// Most colliders the fused path takes (one bit each in a chunk's candidate masks).
pub const MAX_COLLIDERS: usize = 64;

/// How the fused path uses threads.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct FusedOptions {
    /// Worker threads of the world's own rayon pool; 1 runs every pass on the calling thread.
    pub threads: usize,
    /// Below this many pool slots a pass stays on one thread (forking costs more than it saves).
    pub parallel_threshold: usize,
    /// From `parallel_threshold` slots on, a pass is split into tasks of at most this many slots (rounded
    /// to whole chunks), the same split on any number of threads, one thread included. A task's contact
    /// search is bounded by the earliest contact found so far in that task, which moves a contact time's
    /// last bit; a split fixed by the pool alone keeps a scene's results independent of the machine's
    /// core count.
    pub task_slots: usize,
}

impl FusedOptions {
    /// One thread.
    pub fn serial() -> Self {
        Self {
            threads: 1,
            ..Self::default()
        }
    }

    /// `threads` threads, with the default threshold.
    pub fn with_threads(threads: usize) -> Self {
        Self {
            threads,
            ..Self::default()
        }
    }
}

impl Default for FusedOptions {
    /// As many threads as the machine has cores; parallel from 16 384 slots (below that a pass takes
    /// under ~100 µs and the fork–join overhead of a few µs per task is no longer small).
    fn default() -> Self {
        Self {
            threads: std::thread::available_parallelism().map_or(1, |n| n.get()),
            parallel_threshold: 16_384,
            task_slots: 4096,
        }
    }
}

/// The per-particle map of one step: a kick–drift splitting or an explicit Runge–Kutta tableau, with the
/// coefficients arranged as the flat-path solvers use them.
#[derive(Debug, Clone)]
enum Kernel {
    Splitting {
        kicks: Vec<f64>,
        drifts: Vec<f64>,
    },
    Rk {
        stages: usize,
        /// Non-zero (j, aᵢⱼ) of row i: `coefs[row_start[i]..row_start[i + 1]]`.
        coefs: Vec<(usize, f64)>,
        row_start: Vec<usize>,
        /// Non-zero (j, bⱼ).
        weights: Vec<(usize, f64)>,
    },
}

impl Kernel {
    /// The kernel of `scheme`, or why the fused path cannot run it.
    fn of(scheme: &Scheme, forces: &[Force]) -> Result<Self, Error> {
        let velocity_dependent = forces.iter().position(Force::velocity_dependent);
        // The registry says which schemes are coefficient-given per-element maps; nothing here names a
        // `Scheme` variant.
        match scheme.step_coefficients() {
            Some(StepCoefficients::Splitting {
                name,
                kicks,
                drifts,
            }) => {
                let m = drifts.len();
                let sk: f64 = kicks.iter().sum();
                let sd: f64 = drifts.iter().sum();
                if m == 0
                    || !(kicks.len() == m || kicks.len() == m + 1)
                    || (sk - 1.0).abs() > 1e-14
                    || (sd - 1.0).abs() > 1e-14
                {
                    return Err(Error::invalid(
                        "integrator.scheme",
                        format!("splitting {name} has inconsistent coefficients"),
                    ));
                }
                // Symplectic Euler's single kick reads v before it: explicit and well defined with drag.
                let one_kick = kicks == [1.0] && drifts == [1.0];
                if let (Some(i), false) = (velocity_dependent, one_kick) {
                    return Err(Error::invalid(
                        format!("forces[{i}]"),
                        format!(
                            "depends on velocity, which scheme {name} cannot integrate; use symplectic-euler or a \
                             Runge-Kutta scheme such as rk4"
                        ),
                    ));
                }
                Ok(Kernel::Splitting {
                    kicks: kicks.to_vec(),
                    drifts: drifts.to_vec(),
                })
            }
            Some(StepCoefficients::RungeKutta(tab)) => {
                tab.check()?;
                if !tab.is_explicit() || tab.stages > MAX_STAGES {
                    return Err(Error::invalid(
                        "integrator.scheme",
                        format!(
                            "tableau {} is implicit or has more than {MAX_STAGES} stages; the fused path runs \
                             explicit tableaux only",
                            tab.name
                        ),
                    ));
                }
                let s = tab.stages;
                let mut coefs = Vec::new();
                let mut row_start = vec![0];
                for i in 0..s {
                    coefs.extend(
                        (0..i)
                            .filter(|&j| tab.a(i, j) != 0.0)
                            .map(|j| (j, tab.a(i, j))),
                    );
                    row_start.push(coefs.len());
                }
                let weights = (0..s)
                    .filter(|&j| tab.b[j] != 0.0)
                    .map(|j| (j, tab.b[j]))
                    .collect();
                Ok(Kernel::Rk {
                    stages: s,
                    coefs,
                    row_start,
                    weights,
                })
            }
            None => Err(Error::invalid(
                "integrator.scheme",
                format!(
                    "scheme {} is not a one-step per-particle map (the fused path runs kick-drift splittings \
                     and explicit Runge-Kutta tableaux); use the flat path",
                    scheme.name()
                ),
            )),
        }
    }

    /// Acceleration evaluations of the whole system per pass.
    fn evals(&self) -> u64 {
        match self {
            Kernel::Splitting { kicks, .. } => kicks.iter().filter(|&&b| b != 0.0).count() as u64,
            Kernel::Rk { stages, .. } => *stages as u64,
        }
    }
}

/// One chunk's worth of a 3-vector field.
type Lanes3 = [[f64; LANES]; 3];

/// Per-task buffers (allocated on the stack once per task, not per chunk).
struct Scratch {
    /// Runge–Kutta stage states (a splitting works in the pass's targets directly).
    p: Lanes3,
    v: Lanes3,
    f: Lanes3,
    a: Lanes3,
    /// Runge–Kutta stage derivatives: `k[i][0..3]` velocity, `k[i][3..6]` acceleration.
    k: [[[f64; LANES]; 6]; MAX_STAGES],
    bound: Bound,
}

/// The contact bound's per-particle values (see `chunk_contacts`), overwritten by every chunk.
struct Bound {
    base: [f64; LANES],
    reach2: [f64; LANES],
    cand: [u64; LANES],
}

/// Zeroed buffers.
const SCRATCH: Scratch = Scratch {
    p: [[0.0; LANES]; 3],
    v: [[0.0; LANES]; 3],
    f: [[0.0; LANES]; 3],
    a: [[0.0; LANES]; 3],
    k: [[[0.0; LANES]; 6]; MAX_STAGES],
    bound: Bound {
        base: [0.0; LANES],
        reach2: [0.0; LANES],
        cand: [0; LANES],
    },
};

/// What a pass reads: the whole pool, indexed by slot.
#[derive(Clone, Copy)]
struct Ctx<'a> {
    kernel: &'a Kernel,
    forces: &'a [Force],
    shapes: &'a [Shape],
    resting: &'a [Resting],
    rest_len: &'a [u8],
    /// Some slot rests on a collider; when none does, the pass never reads `rest_len` (a stream saved).
    any_resting: bool,
    alive: &'a [bool],
    mass: &'a [f64],
    radius: &'a [f64],
    lifetime: &'a [f64],
    cur: [&'a [f64]; 6],
    h: f64,
    search: bool,
    /// `Some(h)`: the pass also ages every slot by the frame step h (done once per step, by its first pass,
    /// so the ages need no separate sweep); `lifetimes` says whether to look for deaths too.
    age_by: Option<f64>,
    /// Some living slot has a finite lifetime (else the death test, and its two streams, are skipped).
    lifetimes: bool,
}

/// What a pass found: the earliest contact (fraction of the step, slot, collider), the exact searches run,
/// and whether a living particle outlived its lifetime while ageing.
#[derive(Clone, Copy, Default)]
struct Hit {
    first: Option<(f64, usize, usize)>,
    tests: u64,
    died: bool,
}

fn earlier(a: Hit, b: Hit) -> Hit {
    let first = match (a.first, b.first) {
        (Some(x), Some(y)) => Some(if (y.0, y.1) < (x.0, x.1) { y } else { x }),
        (x, y) => x.or(y),
    };
    Hit {
        first,
        tests: a.tests + b.tests,
        died: a.died | b.died,
    }
}

/// The arrays a pass writes, over a range of slots: the six state components (into the target arrays) and
/// the ages (in place).
struct Out<'a> {
    state: [&'a mut [f64]; 6],
    age: &'a mut [f64],
}

impl<'a> Out<'a> {
    fn len(&self) -> usize {
        self.age.len()
    }

    /// Splits at `mid`.
    fn split(self, mid: usize) -> (Out<'a>, Out<'a>) {
        let [a, b, c, d, e, f] = self.state.map(|s| s.split_at_mut(mid));
        let (age_lo, age_hi) = self.age.split_at_mut(mid);
        (
            Out {
                state: [a.0, b.0, c.0, d.0, e.0, f.0],
                age: age_lo,
            },
            Out {
                state: [a.1, b.1, c.1, d.1, e.1, f.1],
                age: age_hi,
            },
        )
    }

    /// Takes the first `len` slots off the front.
    fn take_front(&mut self, len: usize) -> Out<'a> {
        let state = std::array::from_fn(|c| {
            let (head, tail) = std::mem::take(&mut self.state[c]).split_at_mut(len);
            self.state[c] = tail;
            head
        });
        let (head, tail) = std::mem::take(&mut self.age).split_at_mut(len);
        self.age = tail;
        Out { state, age: head }
    }
}

/// Runs a pass over slots `base..base + out.len()`, split in halves down to tasks of `grain` slots, on
/// rayon's threads when `par` (else one after the other: the same tasks, so the same results).
fn run(ctx: Ctx<'_>, base: usize, out: Out<'_>, grain: usize, par: bool) -> Hit {
    let n = out.len();
    if n <= grain {
        // On the worker's stack (50 kB of its 2 MB): a task allocates nothing.
        let mut scratch = SCRATCH;
        return run_serial(ctx, base, out, &mut scratch);
    }
    let mid = (n / 2).div_ceil(LANES) * LANES;
    let (lo, hi) = out.split(mid);
    let (a, b) = if par {
        rayon::join(
            || run(ctx, base, lo, grain, par),
            || run(ctx, base + mid, hi, grain, par),
        )
    } else {
        (
            run(ctx, base, lo, grain, par),
            run(ctx, base + mid, hi, grain, par),
        )
    };
    earlier(a, b)
}

fn run_serial(ctx: Ctx<'_>, base: usize, mut out: Out<'_>, sc: &mut Scratch) -> Hit {
    let n = out.len();
    let mut hit = Hit::default();
    let mut lo = 0;
    while lo < n {
        let len = LANES.min(n - lo);
        let chunk = out.take_front(len);
        let h = chunk_pass(ctx, base + lo, len, chunk, sc, hit.first);
        hit = earlier(hit, h);
        lo += len;
    }
    hit
}

/// Borrows three of a chunk's arrays.
fn view3<'b>(a: &'b [&mut [f64]]) -> [&'b [f64]; 3] {
    [&*a[0], &*a[1], &*a[2]]
}

/// The forces on particles `lo..lo + n` at states (p, v), as accelerations in `a` (`f` is the sum's
/// buffer): f = Σ Fⱼ force by force (each a vectorisable loop for the common laws), then a = f / m, then
/// the resting clamp for the few particles resting on a collider — the flat path's arithmetic, to the bit.
fn accelerations(
    ctx: &Ctx<'_>,
    lo: usize,
    n: usize,
    p: [&[f64]; 3],
    v: [&[f64]; 3],
    f: &mut Lanes3,
    a: &mut Lanes3,
) {
    let m = &ctx.mass[lo..lo + n];
    let [px, py, pz] = p.map(|s| &s[..n]);
    let [vx, vy, vz] = v.map(|s| &s[..n]);
    let [fx, fy, fz] = f;
    let (fx, fy, fz) = (&mut fx[..n], &mut fy[..n], &mut fz[..n]);
    let (p, v) = ([px, py, pz], [vx, vy, vz]);
    match ctx.forces {
        [] => {
            fx.fill(0.0);
            fy.fill(0.0);
            fz.fill(0.0);
        }
        [first, rest @ ..] => {
            add_force::<true>(first, ctx.shapes, m, p, v, [fx, fy, fz]);
            for force in rest {
                add_force::<false>(force, ctx.shapes, m, p, v, [fx, fy, fz]);
            }
        }
    }
    let [ax, ay, az] = a;
    let (ax, ay, az) = (&mut ax[..n], &mut ay[..n], &mut az[..n]);
    for i in 0..n {
        ax[i] = fx[i] / m[i];
        ay[i] = fy[i] / m[i];
        az[i] = fz[i] / m[i];
    }
    if !ctx.any_resting {
        return;
    }
    let rest_len = &ctx.rest_len[lo..lo + n];
    for i in 0..n {
        if rest_len[i] > 0 {
            let p = Vec3::new(px[i], py[i], pz[i]);
            let a = clamp_inward(
                Vec3::new(ax[i], ay[i], az[i]),
                &p,
                ctx.resting[lo + i],
                ctx.shapes,
            );
            (ax[i], ay[i], az[i]) = (a.x, a.y, a.z);
        }
    }
}

/// Adds one force to the sums `f` (`FIRST`: starts them, as 0 + F, which is the flat path's
/// `Vec3::zeros() + F` to the bit, signed zeros included, without zeroing the buffers first).
fn add_force<const FIRST: bool>(
    force: &Force,
    shapes: &[Shape],
    m: &[f64],
    [px, py, pz]: [&[f64]; 3],
    [vx, vy, vz]: [&[f64]; 3],
    [fx, fy, fz]: [&mut [f64]; 3],
) {
    let n = m.len();
    let put = |s: &mut f64, t: f64| {
        if FIRST {
            *s = 0.0 + t;
        } else {
            *s += t;
        }
    };
    match *force {
        Force::Gravity { g } => {
            for i in 0..n {
                put(&mut fx[i], m[i] * g.x);
                put(&mut fy[i], m[i] * g.y);
                put(&mut fz[i], m[i] * g.z);
            }
        }
        Force::LinearDrag { k, wind } => {
            let nk = -k;
            for i in 0..n {
                put(&mut fx[i], nk * (vx[i] - wind.x));
                put(&mut fy[i], nk * (vy[i] - wind.y));
                put(&mut fz[i], nk * (vz[i] - wind.z));
            }
        }
        ref other => {
            for i in 0..n {
                let f = other.force(
                    &Vec3::new(px[i], py[i], pz[i]),
                    &Vec3::new(vx[i], vy[i], vz[i]),
                    m[i],
                    shapes,
                );
                put(&mut fx[i], f.x);
                put(&mut fy[i], f.y);
                put(&mut fz[i], f.z);
            }
        }
    }
}

/// A kick–drift splitting over one chunk, straight from the step's start in `ctx.cur` into the targets
/// `po`, `vo`: the first kick and the first drift read the start and write the targets (v₀ + b h a is the
/// flat path's `v += b h a` to the bit), later ones update the targets in place.
fn chunk_splitting(
    ctx: &Ctx<'_>,
    lo: usize,
    n: usize,
    kicks: &[f64],
    drifts: &[f64],
    po: &mut [&mut [f64]],
    vo: &mut [&mut [f64]],
    sc: &mut Scratch,
) {
    let h = ctx.h;
    let p0: [&[f64]; 3] = std::array::from_fn(|c| &ctx.cur[c][lo..lo + n]);
    let v0: [&[f64]; 3] = std::array::from_fn(|c| &ctx.cur[3 + c][lo..lo + n]);
    // Whether p and v already live in the targets.
    let (mut p_out, mut v_out) = (false, false);
    let m = drifts.len();
    for s in 0..=m {
        let Some(&b) = kicks.get(s) else { break };
        if b != 0.0 {
            let p = if p_out { view3(po) } else { p0 };
            let v = if v_out { view3(vo) } else { v0 };
            accelerations(ctx, lo, n, p, v, &mut sc.f, &mut sc.a);
            let bh = b * h;
            for c in 0..3 {
                let (v, a) = (&mut vo[c][..n], &sc.a[c][..n]);
                if v_out {
                    for i in 0..n {
                        v[i] += bh * a[i];
                    }
                } else {
                    let v0 = &v0[c][..n];
                    for i in 0..n {
                        v[i] = v0[i] + bh * a[i];
                    }
                }
            }
            v_out = true;
        }
        if s < m {
            if !v_out {
                for c in 0..3 {
                    vo[c].copy_from_slice(v0[c]);
                }
                v_out = true;
            }
            let ah = drifts[s] * h;
            for c in 0..3 {
                let (p, v) = (&mut po[c][..n], &vo[c][..n]);
                if p_out {
                    for i in 0..n {
                        p[i] += ah * v[i];
                    }
                } else {
                    let p0 = &p0[c][..n];
                    for i in 0..n {
                        p[i] = p0[i] + ah * v[i];
                    }
                }
            }
            p_out = true;
        }
    }
    // A consistent splitting has a drift, so p and v are both in the targets by now.
    debug_assert!(p_out && v_out);
}

/// An explicit Runge–Kutta tableau over one chunk, stage states in the scratch buffers, the result into
/// the targets `out`, with the flat path's groupings (`explicit_rk::combine` and `accumulate`).
fn chunk_rk(
    ctx: &Ctx<'_>,
    lo: usize,
    n: usize,
    stages: usize,
    coefs: &[(usize, f64)],
    row_start: &[usize],
    weights: &[(usize, f64)],
    out: &mut [&mut [f64]; 6],
    sc: &mut Scratch,
) {
    let h = ctx.h;
    for st in 0..stages {
        let row = &coefs[row_start[st]..row_start[st + 1]];
        // Stage state Y = y + h Σ aᵢⱼ kⱼ.
        for c in 0..6 {
            let y = &ctx.cur[c][lo..lo + n];
            let k = &sc.k;
            let o = if c < 3 {
                &mut sc.p[c][..n]
            } else {
                &mut sc.v[c - 3][..n]
            };
            match *row {
                [] => o.copy_from_slice(y),
                [(j0, a0)] => {
                    let (k0, ha) = (&k[j0][c][..n], h * a0);
                    for i in 0..n {
                        o[i] = y[i] + ha * k0[i];
                    }
                }
                [(j0, a0), (j1, a1)] => {
                    let (k0, k1) = (&k[j0][c][..n], &k[j1][c][..n]);
                    for i in 0..n {
                        o[i] = y[i] + h * (a0 * k0[i] + a1 * k1[i]);
                    }
                }
                [(j0, a0), (j1, a1), (j2, a2)] => {
                    let (k0, k1, k2) = (&k[j0][c][..n], &k[j1][c][..n], &k[j2][c][..n]);
                    for i in 0..n {
                        o[i] = y[i] + h * (a0 * k0[i] + a1 * k1[i] + a2 * k2[i]);
                    }
                }
                [(j0, a0), (j1, a1), (j2, a2), (j3, a3)] => {
                    let (k0, k1) = (&k[j0][c][..n], &k[j1][c][..n]);
                    let (k2, k3) = (&k[j2][c][..n], &k[j3][c][..n]);
                    for i in 0..n {
                        o[i] = y[i] + h * (a0 * k0[i] + a1 * k1[i] + a2 * k2[i] + a3 * k3[i]);
                    }
                }
                _ => {
                    o.copy_from_slice(y);
                    for &(j, a) in row {
                        let (kj, ha) = (&k[j][c][..n], h * a);
                        for i in 0..n {
                            o[i] += ha * kj[i];
                        }
                    }
                }
            }
        }
        {
            let Scratch { p, v, f, a, .. } = &mut *sc;
            let p = [&p[0][..], &p[1][..], &p[2][..]];
            let v = [&v[0][..], &v[1][..], &v[2][..]];
            accelerations(ctx, lo, n, p, v, f, a);
        }
        for c in 0..3 {
            sc.k[st][c] = sc.v[c];
            sc.k[st][3 + c] = sc.a[c];
        }
    }
    // y += h Σ bⱼ kⱼ, straight into the targets.
    for c in 0..6 {
        let y = &mut out[c][..n];
        y.copy_from_slice(&ctx.cur[c][lo..lo + n]);
        let k = &sc.k;
        match *weights {
            [(j0, b0), (j1, b1), (j2, b2), (j3, b3)] => {
                let (k0, k1) = (&k[j0][c][..n], &k[j1][c][..n]);
                let (k2, k3) = (&k[j2][c][..n], &k[j3][c][..n]);
                for i in 0..n {
                    y[i] += h * (b0 * k0[i] + b1 * k1[i] + b2 * k2[i] + b3 * k3[i]);
                }
            }
            [(j0, b0), (j1, b1), (j2, b2)] => {
                let (k0, k1, k2) = (&k[j0][c][..n], &k[j1][c][..n], &k[j2][c][..n]);
                for i in 0..n {
                    y[i] += h * (b0 * k0[i] + b1 * k1[i] + b2 * k2[i]);
                }
            }
            [(j0, b0), (j1, b1)] => {
                let (k0, k1) = (&k[j0][c][..n], &k[j1][c][..n]);
                for i in 0..n {
                    y[i] += h * (b0 * k0[i] + b1 * k1[i]);
                }
            }
            _ => {
                for &(j, b) in weights {
                    let (kj, hb) = (&k[j][c][..n], h * b);
                    for i in 0..n {
                        y[i] += hb * kj[i];
                    }
                }
            }
        }
    }
}

/// Integrates particles `lo..lo + n` (n ≤ LANES) over `ctx.h` into `out`, finds their earliest contact
/// along the step if `ctx.search`, and ages them if `ctx.age_by` asks.
fn chunk_pass(
    ctx: Ctx<'_>,
    lo: usize,
    n: usize,
    out: Out<'_>,
    sc: &mut Scratch,
    before: Option<(f64, usize, usize)>,
) -> Hit {
    let Out { mut state, age } = out;
    match ctx.kernel {
        Kernel::Splitting { kicks, drifts } => {
            let (po, vo) = state.split_at_mut(3);
            chunk_splitting(&ctx, lo, n, kicks, drifts, po, vo, sc);
        }
        Kernel::Rk {
            stages,
            coefs,
            row_start,
            weights,
        } => chunk_rk(
            &ctx, lo, n, *stages, coefs, row_start, weights, &mut state, sc,
        ),
    }
    let mut hit = Hit::default();
    if ctx.search && !ctx.shapes.is_empty() {
        let [x, y, z, u, v, w] = &state;
        (hit.first, hit.tests) =
            chunk_contacts(&ctx, lo, n, [x, y, z], [u, v, w], before, &mut sc.bound);
    }
    if let Some(h) = ctx.age_by {
        // Dead slots age too (branch-free; `spawn` resets the age).
        for a in age.iter_mut() {
            *a += h;
        }
        if ctx.lifetimes {
            let (life, alive) = (&ctx.lifetime[lo..lo + n], &ctx.alive[lo..lo + n]);
            let mut died = false;
            for i in 0..n {
                died |= alive[i] & (age[i] > life[i]);
            }
            hit.died = died;
        }
    }
    hit
}

/// The earliest contact of particles `lo..lo + n` from `ctx.cur` to the integrated (p1, v1) (the flat
/// path's `earliest_contact`, behind the Bernstein-hull bound of the module docs), and the exact searches
/// run. The bound is computed for the whole chunk in straight-line loops, shape by shape, into a bit mask of
/// candidate colliders per particle; the exact searches then run in the flat path's order (particle, then
/// collider), with its running limit carried in from `before`, so the contact found is the flat path's to
/// the bit.
fn chunk_contacts(
    ctx: &Ctx<'_>,
    lo: usize,
    n: usize,
    p1: [&[f64]; 3],
    v1: [&[f64]; 3],
    before: Option<(f64, usize, usize)>,
    bound: &mut Bound,
) -> (Option<(f64, usize, usize)>, u64) {
    let h = ctx.h;
    let (h3, ninth) = (h / 3.0, 1.0 / 9.0);
    let c0 = |c: usize| &ctx.cur[c][lo..lo + n];
    let (x0, y0, z0) = (c0(0), c0(1), c0(2));
    let (u0, v0, w0) = (c0(3), c0(4), c0(5));
    let [x1, y1, z1] = p1.map(|s| &s[..n]);
    let [u1, v1, w1] = v1.map(|s| &s[..n]);
    let radius = &ctx.radius[lo..lo + n];
    // A pair can touch during the step only if d(p0) − base ≤ R, with base = r + margin and R the hull
    // radius of the module docs, tested as e ≤ 0 or e² ≤ R² (1 + 1e-12), which needs no square root. The
    // margin is ten times the exact search's tolerance 1e-13 (1 + max |p| + r), with 1-norms bounding the
    // 2-norms, and the factor on R² covers the rounding of R² itself (and of h / 3, 1 / 9 against the
    // divisions), so rounding in the bound cannot hide a contact.
    let Bound { base, reach2, cand } = bound;
    let (base, reach2, cand) = (&mut base[..n], &mut reach2[..n], &mut cand[..n]);
    for i in 0..n {
        let (dx, dy, dz) = (x1[i] - x0[i], y1[i] - y0[i], z1[i] - z0[i]);
        let (mx, my, mz) = (h * u0[i], h * v0[i], h * w0[i]);
        let (ex, ey, ez) = (dx - h3 * u1[i], dy - h3 * v1[i], dz - h3 * w1[i]);
        // Comparisons rather than f64::max (whose NaN rule costs three instructions a lane).
        let (q0, q1, q2) = (
            (mx * mx + my * my + mz * mz) * ninth,
            ex * ex + ey * ey + ez * ez,
            dx * dx + dy * dy + dz * dz,
        );
        let q = if q1 > q0 { q1 } else { q0 };
        reach2[i] = if q2 > q { q2 } else { q } * (1.0 + 1e-12);
        let scale = 1.0
            + x0[i].abs()
            + y0[i].abs()
            + z0[i].abs()
            + x1[i].abs()
            + y1[i].abs()
            + z1[i].abs()
            + radius[i];
        base[i] = radius[i] + 1e-12 * scale;
    }
    // `|`, not `||`: both tests in every lane, no branch, so the loops below vectorise.
    let near = |d: f64, i: usize| {
        let e = d - base[i];
        (e <= 0.0) | (e * e <= reach2[i])
    };
    for (k, shape) in ctx.shapes.iter().enumerate() {
        let bit = 1u64 << k;
        // The first collider overwrites the previous chunk's masks (no zeroing pass), the others add theirs.
        let keep = if k == 0 { 0 } else { !0u64 };
        match *shape {
            Shape::Plane { origin, normal } => {
                for i in 0..n {
                    let d = normal.x * (x0[i] - origin.x)
                        + normal.y * (y0[i] - origin.y)
                        + normal.z * (z0[i] - origin.z);
                    cand[i] = (cand[i] & keep) | if near(d, i) { bit } else { 0 };
                }
            }
            Shape::Sphere { center, radius: rs } | Shape::SphereInside { center, radius: rs } => {
                let inside = matches!(shape, Shape::SphereInside { .. });
                for i in 0..n {
                    let (dx, dy, dz) = (x0[i] - center.x, y0[i] - center.y, z0[i] - center.z);
                    let r = (dx * dx + dy * dy + dz * dz).sqrt();
                    let d = if inside { rs - r } else { r - rs };
                    cand[i] = (cand[i] & keep) | if near(d, i) { bit } else { 0 };
                }
            }
            _ => {
                for i in 0..n {
                    let d = shape.contact(&Vec3::new(x0[i], y0[i], z0[i])).distance;
                    cand[i] = (cand[i] & keep) | if near(d, i) { bit } else { 0 };
                }
            }
        }
    }
    let mut best = before;
    let mut tests = 0;
    // Far from every collider, the common case: one vectorised reduction instead of a scan with branches.
    if cand.iter().fold(0, |acc, &b| acc | b) == 0 {
        return (best, tests);
    }
    for i in 0..n {
        let slot = lo + i;
        let mut bits = cand[i];
        if bits == 0 || !ctx.alive[slot] {
            continue;
        }
        if ctx.rest_len[slot] > 0 {
            for k in ctx.resting[slot].iter() {
                bits &= !(1u64 << k);
            }
        }
        let p0 = Vec3::new(x0[i], y0[i], z0[i]);
        let p1 = Vec3::new(x1[i], y1[i], z1[i]);
        let m0 = h * Vec3::new(u0[i], v0[i], w0[i]);
        let m1 = h * Vec3::new(u1[i], v1[i], w1[i]);
        let path = HermitePath::new(p0, m0, p1, m1);
        while bits != 0 {
            let k = bits.trailing_zeros() as usize;
            bits &= bits - 1;
            tests += 1;
            let limit = best.map_or(1.0, |b| b.0);
            if let Some(s) = path.first_contact(&ctx.shapes[k], radius[i], limit) {
                if best.is_none_or(|b| s < b.0) {
                    best = Some((s, slot, k));
                }
            }
        }
    }
    (best, tests)
}

/// A particle world stepped by the fused per-particle path (see the module docs): the same contract as
/// [`World`](crate::World) for the worlds it accepts.
pub struct FusedWorld {
    /// Current time \[s\].
    pub t: f64,
    /// Every impact so far, in time order.
    pub collisions: Vec<CollisionRecord>,
    /// Work counters; `pair_tests` counts the exact path searches (pairs the hull bound could not clear).
    pub stats: WorldStats,
    kernel: Kernel,
    forces: Vec<Force>,
    colliders: Vec<Collider>,
    shapes: Vec<Shape>,
    options: WorldOptions,
    /// The particles: the pass reads `pool.state` (x, y, z, vx, vy, vz by slot) and writes `next`.
    pool: Pool,
    /// The pass's target; swapped with `pool.state` when a pass is kept.
    next: [Vec<f64>; 6],
    /// Number of colliders each slot rests on (the hot loop reads this byte, not the set); written only
    /// through `sync_rest_len`, which keeps `resting_count`.
    rest_len: Vec<u8>,
    /// Slots with `rest_len > 0`, living or not: at 0 the step skips its resting sweeps and the pass never
    /// reads `rest_len`.
    resting_count: usize,
    /// Living slots with a finite lifetime: at 0 the ageing needs no death test.
    finite_lives: usize,
    resting: Vec<Resting>,
    rest_since: Vec<f64>,
    emitters: Vec<Emitter>,
    rng: SplitMix64,
    when_full: WhenFull,
    threads: Option<rayon::ThreadPool>,
    parallel_threshold: usize,
    /// Slots per task of a split pass (whole chunks).
    task_slots: usize,
    /// The serial pass's buffers, allocated once.
    scratch: Box<Scratch>,
    /// The frame step still to age the particles by (the step's first pass does it).
    pending_age: Option<f64>,
    /// A particle outlived its lifetime during the current frame step.
    died: bool,
}

impl FusedWorld {
    /// Whether the fused path takes these inputs: every check of [`FusedWorld::new`] but the thread options,
    /// without allocating a world (a scene checks its systems with it at load and builds them at the run).
    pub(crate) fn check(
        scheme: &Scheme,
        options: &WorldOptions,
        forces: &[Force],
        colliders: &[Collider],
    ) -> Result<(), Error> {
        Self::kernel(scheme, options, forces, colliders).map(|_| ())
    }

    /// The checks of [`FusedWorld::check`], with the kernel that steps these inputs.
    fn kernel(
        scheme: &Scheme,
        options: &WorldOptions,
        forces: &[Force],
        colliders: &[Collider],
    ) -> Result<Kernel, Error> {
        check_world_inputs(options, forces, colliders)?;
        if colliders.len() > MAX_COLLIDERS {
            return Err(Error::invalid(
                "colliders",
                format!(
                    "the fused path takes at most {MAX_COLLIDERS} colliders, got {}; use the flat path",
                    colliders.len()
                ),
            ));
        }
        Kernel::of(scheme, forces)
    }

    /// A world with room for `capacity` particles. Fails, naming the field, if the scheme is not a
    /// per-particle map the fused path runs, a force needs what the scheme cannot give, an option is out of
    /// range, or the thread pool cannot be built.
    pub fn new(
        scheme: Scheme,
        options: WorldOptions,
        capacity: usize,
        forces: Vec<Force>,
        colliders: Vec<Collider>,
        fused: FusedOptions,
    ) -> Result<Self, Error> {
        if fused.threads == 0 {
            return Err(Error::invalid("threads", "must be at least 1"));
        }
        if fused.task_slots == 0 {
            return Err(Error::invalid("task_slots", "must be at least 1"));
        }
        let kernel = Self::kernel(&scheme, &options, &forces, &colliders)?;
        let threads = if fused.threads > 1 {
            Some(
                rayon::ThreadPoolBuilder::new()
                    .num_threads(fused.threads)
                    .build()
                    .map_err(|e| Error::invalid("threads", format!("no thread pool: {e}")))?,
            )
        } else {
            None
        };
        let shapes = colliders.iter().map(|c| c.shape).collect();
        let zeros = || vec![0.0; capacity];
        Ok(Self {
            t: 0.0,
            collisions: Vec::new(),
            stats: WorldStats::default(),
            kernel,
            forces,
            colliders,
            shapes,
            options,
            pool: Pool::with_capacity(capacity),
            next: std::array::from_fn(|_| zeros()),
            rest_len: vec![0; capacity],
            resting_count: 0,
            finite_lives: 0,
            resting: vec![Resting::default(); capacity],
            rest_since: zeros(),
            emitters: Vec::new(),
            rng: SplitMix64::new(0),
            when_full: WhenFull::default(),
            threads,
            parallel_threshold: fused.parallel_threshold,
            task_slots: fused.task_slots.div_ceil(LANES) * LANES,
            scratch: Box::new(SCRATCH),
            pending_age: None,
            died: false,
        })
    }

    /// Installs emitters (replacing any previous ones) drawing from `rng`, and the policy when the pool is
    /// full; as [`World::set_emitters`](crate::World::set_emitters) with `SplitMix64::new(seed)`.
    pub fn set_emitters(&mut self, emitters: Vec<Emitter>, rng: SplitMix64, when_full: WhenFull) {
        self.emitters = emitters;
        self.rng = rng;
        self.when_full = when_full;
    }

    /// Capacity (number of slots).
    pub fn capacity(&self) -> usize {
        self.pool.capacity()
    }

    /// Living particles.
    pub fn len(&self) -> usize {
        self.pool.len()
    }

    /// `true` when no particle is alive.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The frame step.
    pub fn dt(&self) -> f64 {
        self.options.dt
    }

    /// The colliders.
    pub fn colliders(&self) -> &[Collider] {
        &self.colliders
    }

    /// Slots of the living particles, in slot order.
    pub fn alive_slots(&self) -> impl Iterator<Item = usize> + '_ {
        (0..self.pool.end()).filter(|&i| self.pool.alive[i])
    }

    /// Position of slot `slot` (meaningful while it is alive).
    pub fn position(&self, slot: usize) -> Vec3 {
        Vec3::new(
            self.pool.state[0][slot],
            self.pool.state[1][slot],
            self.pool.state[2][slot],
        )
    }

    /// Velocity of slot `slot`.
    pub fn velocity(&self, slot: usize) -> Vec3 {
        Vec3::new(
            self.pool.state[3][slot],
            self.pool.state[4][slot],
            self.pool.state[5][slot],
        )
    }

    /// The arrays x, y, z, vx, vy, vz, indexed by slot (dead slots hold stale values).
    pub fn state(&self) -> [&[f64]; 6] {
        self.pool.state.each_ref().map(Vec::as_slice)
    }

    /// Unique id of slot `slot`.
    pub fn id(&self, slot: usize) -> ParticleId {
        self.pool.id[slot]
    }

    /// Age of slot `slot` \[s\].
    pub fn age(&self, slot: usize) -> f64 {
        self.pool.age[slot]
    }

    /// Radius of slot `slot` \[m\].
    pub fn radius(&self, slot: usize) -> f64 {
        self.pool.radius[slot]
    }

    /// Whether slot `slot` holds a living particle (`false` beyond the capacity).
    pub fn is_alive(&self, slot: usize) -> bool {
        self.pool.alive.get(slot).copied().unwrap_or(false)
    }

    /// Adds a particle in the lowest free slot; `None` when the pool is full.
    pub fn spawn(&mut self, init: &ParticleInit) -> Option<ParticleId> {
        let (slot, id) = self.pool.spawn(init)?;
        self.finite_lives += usize::from(init.lifetime < f64::INFINITY);
        self.resting[slot] = Resting::default();
        self.sync_rest_len(slot);
        Some(id)
    }

    fn kill(&mut self, slot: usize) {
        if self.pool.alive[slot] {
            self.finite_lives -= usize::from(self.pool.lifetime[slot] < f64::INFINITY);
            self.pool.kill(slot);
        }
    }

    /// Births every emitter particle due by the current time (as [`World::emit`](crate::World::emit), through
    /// the same loop).
    pub fn emit(&mut self) -> Result<(), Error> {
        let mut emitters = std::mem::take(&mut self.emitters);
        let mut rng = std::mem::replace(&mut self.rng, SplitMix64::new(0));
        let when_full = self.when_full;
        let result = emit_into(self, &mut emitters, &mut rng, when_full);
        self.emitters = emitters;
        self.rng = rng;
        result
    }

    /// `rest_len[slot]` from `resting[slot]`, keeping `resting_count`.
    fn sync_rest_len(&mut self, slot: usize) {
        let len = self.resting[slot].len as u8;
        let was = self.rest_len[slot];
        self.resting_count = self.resting_count + usize::from(len > 0) - usize::from(was > 0);
        self.rest_len[slot] = len;
    }

    /// One pass over slots `0..end` from `cur` into `next` over `h`, searching contacts if `search`, and
    /// ageing every slot by `age_by` if given.
    fn pass(&mut self, h: f64, search: bool, age_by: Option<f64>) -> Hit {
        let end = self.pool.end();
        let ctx = Ctx {
            kernel: &self.kernel,
            forces: &self.forces,
            shapes: &self.shapes,
            resting: &self.resting,
            rest_len: &self.rest_len,
            any_resting: self.resting_count > 0,
            alive: &self.pool.alive,
            mass: &self.pool.mass,
            radius: &self.pool.radius,
            lifetime: &self.pool.lifetime,
            cur: self.pool.state.each_ref().map(Vec::as_slice),
            h,
            search,
            age_by,
            lifetimes: self.finite_lives > 0,
        };
        let out = Out {
            state: self.next.each_mut().map(|v| &mut v[..end]),
            age: &mut self.pool.age[..end],
        };
        // Tasks of a fixed size, whatever the thread count: many per thread, so that a slow core (the
        // machine is shared) does not hold up the rest, and the same split on every machine.
        let grain = self.task_slots;
        let hit = if end < self.parallel_threshold {
            run_serial(ctx, 0, out, &mut self.scratch)
        } else if let Some(pool) = &self.threads {
            pool.install(|| run(ctx, 0, out, grain, true))
        } else {
            run(ctx, 0, out, grain, false)
        };
        self.stats.rhs_evals += self.kernel.evals();
        self.stats.substeps += 1;
        self.stats.pair_tests += hit.tests;
        hit
    }

    /// Keeps the last pass: its target becomes the state.
    fn keep(&mut self) {
        std::mem::swap(&mut self.pool.state, &mut self.next);
    }

    fn set_position(&mut self, slot: usize, p: &Vec3) {
        self.pool.state[0][slot] = p.x;
        self.pool.state[1][slot] = p.y;
        self.pool.state[2][slot] = p.z;
    }

    fn set_velocity(&mut self, slot: usize, v: &Vec3) {
        self.pool.state[3][slot] = v.x;
        self.pool.state[4][slot] = v.y;
        self.pool.state[5][slot] = v.z;
    }

    /// The unconstrained acceleration of slot `slot` at (p, v), summed as the hot loop sums it.
    fn free_acceleration_of(&self, slot: usize, p: &Vec3, v: &Vec3) -> Vec3 {
        let m = self.pool.mass[slot];
        let mut f = Vec3::zeros();
        for force in &self.forces {
            f += force.force(p, v, m, &self.shapes);
        }
        f / m
    }

    /// Advances by one frame step of `h` (≤ dt), resolving every impact inside it in time order, then ages
    /// the particles: [`World::step`](crate::World::step) on the fused path.
    pub fn step(&mut self, h: f64) -> Result<(), Error> {
        frame_step(self, h)
    }

    /// Ages every slot by `h` outside a pass; whether a living particle outlived its lifetime.
    fn age_by(&mut self, h: f64) -> bool {
        let mut died = false;
        let end = self.pool.end();
        let (age, life, alive) = (
            &mut self.pool.age[..end],
            &self.pool.lifetime[..end],
            &self.pool.alive[..end],
        );
        // Dead slots age too (branch-free; `spawn` resets the age).
        for i in 0..age.len() {
            age[i] += h;
            died |= alive[i] & (age[i] > life[i]);
        }
        died
    }

    /// Kills the particles that outlived their lifetimes.
    fn bury(&mut self) {
        for s in 0..self.pool.end() {
            if self.pool.alive[s] && self.pool.age[s] > self.pool.lifetime[s] {
                self.kill(s);
            }
        }
        self.pool.trim_end();
    }

    /// The hash of [`World::state_hash`](crate::World::state_hash): equal hashes mean bit-identical ids,
    /// positions and velocities of the living particles.
    pub fn state_hash(&self) -> u64 {
        let mut h: u64 = 0xcbf2_9ce4_8422_2325;
        let mut eat = |x: u64| {
            for b in x.to_le_bytes() {
                h ^= u64::from(b);
                h = h.wrapping_mul(0x0100_0000_01b3);
            }
        };
        for s in self.alive_slots() {
            eat(self.pool.id[s]);
            for c in 0..6 {
                eat(self.pool.state[c][s].to_bits());
            }
        }
        h
    }
}

impl Spawn for FusedWorld {
    fn now(&self) -> f64 {
        self.t
    }
    fn inside_obstacle(&self, p: &Vec3, r: f64) -> bool {
        self.shapes.iter().any(|s| s.contact(p).distance - r < 0.0)
    }
    fn fill(&self) -> (usize, usize) {
        (self.len(), self.capacity())
    }
    fn oldest(&self) -> Option<usize> {
        self.alive_slots().min_by_key(|&s| self.pool.id[s])
    }
    fn kill_slot(&mut self, slot: usize) {
        self.kill(slot);
    }
    fn spawn_init(&mut self, init: &ParticleInit) -> Option<ParticleId> {
        self.spawn(init)
    }
    fn counters(&mut self) -> &mut WorldStats {
        &mut self.stats
    }
}

impl ParticleView for FusedWorld {
    fn time(&self) -> f64 {
        self.t
    }
    fn slot_count(&self) -> usize {
        self.capacity()
    }
    fn living(&self) -> usize {
        self.len()
    }
    fn is_alive(&self, slot: usize) -> bool {
        FusedWorld::is_alive(self, slot)
    }
    fn id(&self, slot: usize) -> ParticleId {
        FusedWorld::id(self, slot)
    }
    fn position(&self, slot: usize) -> Vec3 {
        FusedWorld::position(self, slot)
    }
    fn velocity(&self, slot: usize) -> Vec3 {
        FusedWorld::velocity(self, slot)
    }
    fn age(&self, slot: usize) -> f64 {
        FusedWorld::age(self, slot)
    }
    fn radius(&self, slot: usize) -> f64 {
        FusedWorld::radius(self, slot)
    }
    fn collisions(&self) -> &[CollisionRecord] {
        &self.collisions
    }
    fn stats(&self) -> &WorldStats {
        &self.stats
    }
    fn colliders(&self) -> &[Collider] {
        FusedWorld::colliders(self)
    }
    fn state_hash(&self) -> u64 {
        FusedWorld::state_hash(self)
    }
    fn alive_slots(&self) -> impl Iterator<Item = usize> + '_ {
        FusedWorld::alive_slots(self)
    }
}

impl Bodies for FusedWorld {
    fn colliders(&self) -> &[Collider] {
        &self.colliders
    }
    fn shapes(&self) -> &[Shape] {
        &self.shapes
    }
    fn position(&self, slot: usize) -> Vec3 {
        FusedWorld::position(self, slot)
    }
    fn velocity(&self, slot: usize) -> Vec3 {
        FusedWorld::velocity(self, slot)
    }
    fn set_position(&mut self, slot: usize, p: &Vec3) {
        FusedWorld::set_position(self, slot, p);
    }
    fn set_velocity(&mut self, slot: usize, v: &Vec3) {
        FusedWorld::set_velocity(self, slot, v);
    }
    fn radius(&self, slot: usize) -> f64 {
        self.pool.radius[slot]
    }
    fn mass(&self, slot: usize) -> f64 {
        self.pool.mass[slot]
    }
    fn id(&self, slot: usize) -> ParticleId {
        self.pool.id[slot]
    }
    fn resting_len(&self, slot: usize) -> usize {
        usize::from(self.rest_len[slot])
    }
    fn resting(&self, slot: usize) -> Resting {
        self.resting[slot]
    }
    fn set_resting(&mut self, slot: usize, rest: Resting) {
        self.resting[slot] = rest;
        self.sync_rest_len(slot);
    }
    fn rest_since(&self, slot: usize) -> f64 {
        self.rest_since[slot]
    }
    fn set_rest_since(&mut self, slot: usize, t: f64) {
        self.rest_since[slot] = t;
    }
    fn is_live(&self, slot: usize) -> bool {
        self.pool.alive[slot]
    }
    fn free_acceleration(&self, slot: usize, _t: f64, p: &Vec3, v: &Vec3) -> Vec3 {
        self.free_acceleration_of(slot, p, v)
    }
}

impl StepKernel for FusedWorld {
    fn options(&self) -> &WorldOptions {
        &self.options
    }
    fn set_time(&mut self, t: f64) {
        self.t = t;
    }
    fn emit_due(&mut self) -> Result<(), Error> {
        if !self.emitters.is_empty() {
            self.emit()?;
        }
        Ok(())
    }
    fn begin_step(&mut self, h: f64) -> Result<bool, Error> {
        let t_start = self.t;
        if self.resting_count > 0 {
            let end = self.pool.end();
            resting_friction(self, end, t_start, |_| 0.5 * h);
            for s in 0..self.pool.end() {
                if self.rest_len[s] > 0 {
                    self.rest_since[s] = t_start;
                }
            }
        }
        // The first pass ages the particles (nothing in the step reads an age; deaths wait for its end).
        self.pending_age = Some(h);
        self.died = false;
        Ok(!self.is_empty())
    }
    fn trial(&mut self, hh: f64) -> Result<Option<(f64, usize, usize)>, Error> {
        let age_by = self.pending_age.take();
        let hit = self.pass(hh, true, age_by);
        self.died |= hit.died;
        Ok(hit.first)
    }
    fn accept(&mut self) {
        self.keep();
    }
    fn advance(&mut self, hc: f64) -> Result<(), Error> {
        if hc > 0.0 {
            self.pass(hc, false, None);
            self.keep();
        }
        Ok(())
    }
    fn impact(&mut self, slot: usize, k: usize, t_end: f64) -> CollisionRecord {
        let (t, rest_speed) = (self.t, self.options.rest_speed);
        contact::resolve_impact(self, slot, k, t, t_end, rest_speed)
    }
    fn after_impact(&mut self) -> Result<(), Error> {
        Ok(())
    }
    fn record(&mut self, record: CollisionRecord) {
        self.collisions.push(record);
    }
    fn end_step(&mut self, _h: f64, t_end: f64) {
        if self.resting_count > 0 {
            let (t, end, rest_speed) = (self.t, self.pool.end(), self.options.rest_speed);
            update_resting(self, end, t, rest_speed);
            resting_friction(self, end, t, |since| 0.5 * (t_end - since));
        }
        let mut died = self.died;
        if let Some(h) = self.pending_age.take() {
            // No pass ran (an empty pool, or a step below the time's resolution).
            died = self.age_by(h);
        }
        if died {
            self.bury();
        }
    }
}
