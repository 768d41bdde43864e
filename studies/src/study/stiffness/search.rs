//! Stability trials and the search: the seeded start, one run at a step, the bracket-and-bisect search of
//! the stable-step boundary and the theoretical bounds it starts from.

use super::StiffnessConfig;
use super::data::{Outcome, PointData, SchemeResult, Skipped};
use num_complex::Complex64;
use stepwise_ode::stability::{oscillator_interval, scheme_stability_function, stable_extent};
use stepwise_ode::{FixedOptions, Problem, Scheme, integrate_fixed};
use stepwise_particles::emit::SplitMix64;

/// The stiffest mode shape plus `random_part` × a seeded uniform [−1, 1] vector (both of max-norm 1), scaled
/// to max-norm exactly `amplitude`. The random part is SplitMix64's stream (the particle crate's), one draw
/// per position.
pub(super) fn displacement(
    top_mode: &[f64],
    random_part: f64,
    amplitude: f64,
    seed: u64,
) -> Vec<f64> {
    let mut rng = SplitMix64::new(seed);
    let inf = |v: &[f64]| v.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    let top = inf(top_mode);
    let mut d: Vec<f64> = top_mode
        .iter()
        .map(|x| x / top + random_part * (2.0 * rng.uniform() - 1.0))
        .collect();
    let max = inf(&d);
    for x in &mut d {
        *x *= amplitude / max;
    }
    d
}

/// One system at one stiffness, ready for trials.
struct Trials<'a, P: Problem> {
    problem: &'a P,
    y0: Vec<f64>,
    equilibrium: Vec<f64>,
    t_end: f64,
    limit: f64,
    count: usize,
}

/// Steps per call of the fixed-step driver: a run stops at the end of the chunk in which the displacement
/// first exceeds the limit, so unstable trials cost little.
const CHUNK: u64 = 128;

impl<P: Problem> Trials<'_, P> {
    /// Whether `scheme` at step `h` keeps the displacement below the limit over the whole run.
    fn stable(&mut self, scheme: &Scheme, h: f64) -> crate::Result<bool> {
        use stepwise_ode::Error as E;
        self.count += 1;
        let mut s = scheme.solver(self.problem, 0.0, &self.y0)?;
        let total = (self.t_end / h).ceil() as u64;
        let np = self.equilibrium.len();
        let mut exceeded = false;
        let mut done = 0;
        while done < total && !exceeded {
            let m = CHUNK.min(total - done);
            let opts = FixedOptions::new(h, s.t() + m as f64 * h)?;
            let r = integrate_fixed(self.problem, s.as_mut(), &opts, |_, y| {
                let amp = y[..np]
                    .iter()
                    .zip(&self.equilibrium)
                    .fold(0.0f64, |a, (x, e)| a.max((x - e).abs()));
                exceeded |= amp >= self.limit || amp.is_nan();
            });
            match r {
                Ok(_) => {}
                // A blown-up state, or an implicit step that cannot be taken, is an unstable run.
                Err(
                    E::NonFinite { .. }
                    | E::NewtonDidNotConverge { .. }
                    | E::SingularIterationMatrix { .. }
                    | E::StepSizeTooSmall { .. },
                ) => return Ok(false),
                Err(e) => return Err(e.into()),
            }
            done += m;
        }
        Ok(!exceeded)
    }
}

/// Multiples of the bisected boundary checked after the search.
const PROBES: [f64; 4] = [0.99, 0.98, 0.97, 0.5];

/// Largest h with |R(hλ)| ≤ 1 along the ray through λ, from the origin; `Some(0)` if only h → 0 is
/// stable, `None` if unbounded.
fn ray_bound(r: &dyn Fn(Complex64) -> Option<Complex64>, lambda: Complex64) -> Option<f64> {
    let mag = lambda.norm();
    let dir = lambda / mag;
    stable_extent(|x| r(dir * x).is_some_and(|v| v.norm() <= 1.0)).map(|x| x / mag)
}

/// The theoretical stable-step bound of a scheme on a linear system with these eigenvalues (of the
/// first-order system): for a Runge–Kutta scheme the smallest ray bound over the eigenvalues; for the
/// Verlet family (undamped systems only) its stable hω on the oscillator over ω_max.
fn theory(scheme: &Scheme, eigenvalues: &[Complex64], omega_max: f64) -> Option<f64> {
    if let Some(r) = scheme_stability_function(scheme) {
        let mut best: Option<f64> = None;
        // Eigenvalues on one ray share a bound up to 1/|λ|: scan each distinct direction once.
        let mut seen: Vec<(Complex64, f64)> = Vec::new();
        for &l in eigenvalues {
            let dir = l / l.norm();
            let unit = match seen.iter().find(|(d, _)| (d - dir).norm() < 1e-12) {
                Some(&(_, u)) => Some(u),
                None => {
                    let u = ray_bound(&r, dir);
                    if let Some(u) = u {
                        seen.push((dir, u));
                    }
                    u
                }
            };
            if let Some(u) = unit {
                let h = u / l.norm();
                best = Some(best.map_or(h, |b: f64| b.min(h)));
            }
        }
        best
    } else {
        oscillator_interval(scheme).hi.map(|x| x / omega_max)
    }
}

/// Brackets and bisects the stable-step boundary of one scheme.
fn search<P: Problem>(
    tr: &mut Trials<'_, P>,
    scheme: &Scheme,
    guess: f64,
    floor: f64,
    cap: f64,
    rel_tol: f64,
) -> crate::Result<SchemeResult> {
    tr.count = 0;
    let result = |outcome, lo: Option<f64>, hi: Option<f64>, monotone, trials| SchemeResult {
        scheme: scheme.name().to_string(),
        max_stable_h: if outcome == Outcome::Bisected {
            lo
        } else {
            None
        },
        theory_h: None,
        stable_up_to: lo,
        unstable_at: hi,
        ratio: None,
        outcome,
        monotone,
        unstable_below: Vec::new(),
        trials,
    };
    // The bracket starts at ±7 % around the guess (the theoretical bound where one exists), so that the
    // bisection grid does not contain the bound itself: the measured value is never the theory echoed.
    let (mut lo, mut hi, descend);
    if guess >= cap {
        if tr.stable(scheme, cap)? {
            return Ok(result(
                Outcome::StableAtCap,
                Some(cap),
                None,
                None,
                tr.count,
            ));
        }
        (lo, hi, descend) = (0.5 * cap, cap, true);
    } else {
        lo = (guess * 0.93).max(floor);
        hi = (guess * 1.07).min(cap);
        if tr.stable(scheme, lo)? {
            while tr.stable(scheme, hi)? {
                if hi >= cap {
                    return Ok(result(
                        Outcome::StableAtCap,
                        Some(cap),
                        None,
                        None,
                        tr.count,
                    ));
                }
                lo = hi;
                hi = (hi * 2.0).min(cap);
            }
            descend = false;
        } else {
            hi = lo;
            lo = (lo * 0.5).max(floor);
            descend = true;
        }
    }
    // Descend until a stable step is found (hi stays the smallest unstable step seen).
    while descend && !tr.stable(scheme, lo)? {
        if lo <= floor {
            return Ok(result(
                Outcome::UnstableAtFloor,
                None,
                Some(floor),
                None,
                tr.count,
            ));
        }
        hi = lo;
        lo = (lo * 0.5).max(floor);
    }
    while hi / lo - 1.0 > rel_tol {
        let mid = (lo * hi).sqrt();
        if tr.stable(scheme, mid)? {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    // Probes just below the boundary and at half of it: where stability is not monotone in h (clustered
    // top frequencies, transient amplitude magnification near the bound) some of them fail.
    let mut unstable_below = Vec::new();
    for f in PROBES {
        if !tr.stable(scheme, f * lo)? {
            unstable_below.push(f * lo);
        }
    }
    let mut r = result(
        Outcome::Bisected,
        Some(lo),
        Some(hi),
        Some(unstable_below.is_empty()),
        tr.count,
    );
    r.unstable_below = unstable_below;
    Ok(r)
}

#[allow(clippy::too_many_arguments)]
pub(super) fn measure<P: Problem>(
    cfg: &StiffnessConfig,
    problem: &P,
    equilibrium: Vec<f64>,
    top_mode: &[f64],
    eigenvalues: &[Complex64],
    omega_max: f64,
    k: f64,
    schemes: &[Scheme],
    (spring_damping, drag): (f64, f64),
) -> crate::Result<PointData> {
    let np = equilibrium.len();
    let mut y0 = vec![0.0; 2 * np];
    for (i, d) in displacement(top_mode, cfg.random_part, cfg.amplitude, cfg.seed)
        .into_iter()
        .enumerate()
    {
        y0[i] = equilibrium[i] + d;
    }
    let t_end = cfg.periods * 2.0 * std::f64::consts::PI / omega_max;
    let mut tr = Trials {
        problem,
        y0,
        equilibrium,
        t_end,
        limit: cfg.growth * cfg.amplitude,
        count: 0,
    };
    let verlet = 2.0 / omega_max;
    let (cap, floor) = (cfg.implicit_factor * verlet, verlet / 64.0);
    let mut out = Vec::new();
    for s in schemes {
        let th = theory(s, eigenvalues, omega_max);
        let guess = match th {
            Some(t) if t > 0.0 => t,
            Some(_) => verlet,
            None => cap,
        };
        let mut r = search(&mut tr, s, guess, floor, cap, cfg.rel_tol)?;
        r.theory_h = th;
        r.ratio = match (r.max_stable_h, th) {
            (Some(m), Some(t)) if t > 0.0 => Some(m / t),
            _ => None,
        };
        out.push(r);
    }
    Ok(PointData {
        stiffness: k,
        omega_max,
        spring_damping,
        drag,
        t_end,
        cap_h: cap,
        floor_h: floor,
        schemes: out,
    })
}

/// Splits the configured schemes into those that run on a system and the skipped ones.
pub(super) fn applicable(
    cfg: &StiffnessConfig,
    velocity_dependent: bool,
) -> crate::Result<(Vec<Scheme>, Vec<Skipped>)> {
    let mut run = Vec::new();
    let mut skipped = Vec::new();
    for n in &cfg.schemes {
        let s = Scheme::by_name(n).map_err(|e| crate::Error::arg("--schemes", e.to_string()))?;
        if s.is_adaptive() {
            return Err(crate::Error::arg(
                "--schemes",
                format!("{n} adapts its step; this study measures fixed steps"),
            ));
        }
        if velocity_dependent && s.family() == stepwise_ode::schemes::Family::Verlet {
            skipped.push(Skipped {
                scheme: n.clone(),
                reason: "Verlet-family schemes refuse velocity-dependent (damping) forces".into(),
            });
        } else {
            run.push(s);
        }
    }
    Ok((run, skipped))
}
