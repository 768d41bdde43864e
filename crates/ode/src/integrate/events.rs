//! Events g(t, y) = 0 for every scheme: sampled at interior points of each step, located by the Illinois
//! method on the step's dense output, optionally terminal or with a handler that changes the state.
//!
//! Conventions. A *falling* crossing is g going from > 0 to ≤ 0 between two samples, a *rising* one from
//! < 0 to ≥ 0; so a start exactly on g = 0 is not an event, and g touching zero counts once. The reported
//! time is the end of the final bracket on the crossed side (g has its new sign there), within a few ulps of
//! the root. After an event of function i at t_e, crossings of i within 100·ε·(|t_e| + |h|) of t_e are
//! ignored, so that a handler which reverses a velocity on g = 0 (a bounce) does not fire twice.
//!
//! Fixed-step and Verlet-family schemes get dense output by cubic Hermite interpolation between steps
//! ([`integrate_fixed_with_events`](crate::integrate_fixed_with_events)), costing one extra evaluation of f
//! per step.

use super::Sample;
use crate::Stats;
use crate::dense::DenseOutput;

/// Which sign changes of g count.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Direction {
    /// g goes from negative to non-negative.
    Rising,
    /// g goes from positive to non-positive.
    Falling,
    /// Either.
    Either,
}

/// What an event handler asks for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum EventAction {
    /// Go on (from the state as the handler left it).
    Continue,
    /// Stop the integration at the event.
    Stop,
}

type GFn<'a> = Box<dyn FnMut(f64, &[f64]) -> f64 + 'a>;
type HandlerFn<'a> = Box<dyn FnMut(f64, &mut [f64]) -> EventAction + 'a>;

/// An event function with its direction, stopping rule, sampling density and optional handler.
///
/// ```
/// use stepwise_ode::{Direction, Event};
/// // Height y[0] reaches 0 while falling: stop there.
/// let ev = Event::new(|_t, y: &[f64]| y[0]).direction(Direction::Falling).terminal();
/// assert_eq!(ev.count(), 0);
/// ```
pub struct Event<'a> {
    g: GFn<'a>,
    handler: Option<HandlerFn<'a>>,
    direction: Direction,
    stop_after: Option<u64>,
    samples: usize,
    count: u64,
    g_left: f64,
    g_end: f64,
    guard: f64,
}

/// Default number of interior sample points of g per step.
pub const DEFAULT_SAMPLES: usize = 4;

impl<'a> Event<'a> {
    /// An event on g(t, y) = 0, either direction, never stopping, sampled at 4 interior points per step.
    pub fn new(g: impl FnMut(f64, &[f64]) -> f64 + 'a) -> Self {
        Self {
            g: Box::new(g),
            handler: None,
            direction: Direction::Either,
            stop_after: None,
            samples: DEFAULT_SAMPLES,
            count: 0,
            g_left: 0.0,
            g_end: 0.0,
            guard: f64::NEG_INFINITY,
        }
    }

    /// Which crossings count.
    pub fn direction(mut self, d: Direction) -> Self {
        self.direction = d;
        self
    }

    /// Stop at the first occurrence.
    pub fn terminal(self) -> Self {
        self.stop_after(1)
    }

    /// Stop at the `n`-th occurrence (n ≥ 1; 0 is read as 1).
    pub fn stop_after(mut self, n: u64) -> Self {
        self.stop_after = Some(n.max(1));
        self
    }

    /// Interior sample points per step (at least 4 are used: fewer would miss two crossings in a step).
    pub fn samples(mut self, n: usize) -> Self {
        self.samples = n.max(DEFAULT_SAMPLES);
        self
    }

    /// A handler called at each occurrence with the event time and a mutable state: changing the state
    /// restarts the integration from it; returning [`EventAction::Stop`] ends the run.
    pub fn on_event(mut self, h: impl FnMut(f64, &mut [f64]) -> EventAction + 'a) -> Self {
        self.handler = Some(Box::new(h));
        self
    }

    /// Occurrences so far.
    pub fn count(&self) -> u64 {
        self.count
    }

    fn crossed(&self, ga: f64, gb: f64) -> bool {
        let rising = ga < 0.0 && gb >= 0.0;
        let falling = ga > 0.0 && gb <= 0.0;
        match self.direction {
            Direction::Rising => rising,
            Direction::Falling => falling,
            Direction::Either => rising || falling,
        }
    }
}

/// How the processing of one step ended.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum StepEnd {
    /// No state change: the step stands.
    Continue,
    /// A handler changed the state at t: restart from [`Watcher::state`].
    Restart { t: f64 },
    /// Stop at t with the state [`Watcher::state`].
    Stopped { index: usize, t: f64 },
}

/// Buffers of the dense-output and event machinery: allocated once by [`EventWorkspace::new`] and reused by
/// the `*_in` drivers ([`crate::integrate_adaptive_in`], [`crate::integrate_fixed_with_events_in`]), so that a run
/// allocates nothing after construction.
#[derive(Debug, Clone)]
pub struct EventWorkspace {
    pub(crate) watcher: Watcher,
    // Fixed-step runs: the Hermite interpolant and the state and slopes at both ends of the step.
    pub(crate) hermite: DenseOutput,
    pub(crate) y_prev: Vec<f64>,
    pub(crate) f_prev: Vec<f64>,
    pub(crate) f_new: Vec<f64>,
}

impl EventWorkspace {
    /// Buffers for a problem of dimension `n` (allocates).
    pub fn new(n: usize) -> Self {
        Self {
            watcher: Watcher {
                buf: vec![0.0; n],
                y_event: vec![0.0; n],
                y_mod: vec![0.0; n],
            },
            hermite: DenseOutput::new(n, 3),
            y_prev: vec![0.0; n],
            f_prev: vec![0.0; n],
            f_new: vec![0.0; n],
        }
    }

    /// The dimension the buffers were made for.
    pub fn dim(&self) -> usize {
        self.y_prev.len()
    }

    /// Resizes to dimension `n` if needed (allocates only then).
    pub(crate) fn fit(&mut self, n: usize) {
        if self.dim() != n {
            *self = Self::new(n);
        }
    }
}

/// The event part of the buffers.
#[derive(Debug, Clone)]
pub(crate) struct Watcher {
    buf: Vec<f64>,
    y_event: Vec<f64>,
    y_mod: Vec<f64>,
}

/// The state at t within the step: the exact end state at its end, the interpolant elsewhere.
fn state_at(dense: &DenseOutput, y_end: &[f64], t: f64, out: &mut [f64]) {
    if t == dense.t_end() {
        out.copy_from_slice(y_end);
    } else {
        dense.eval_into(t, out);
    }
}

impl Watcher {
    /// Starts a run at (t0, y0): g at the start, no guard.
    pub(crate) fn begin(
        &mut self,
        events: &mut [Event<'_>],
        t0: f64,
        y0: &[f64],
        stats: &mut Stats,
    ) {
        for ev in events.iter_mut() {
            ev.g_left = (ev.g)(t0, y0);
            ev.guard = f64::NEG_INFINITY;
            stats.event_evals += 1;
        }
    }

    /// The state left by the last event (after its handler).
    pub(crate) fn state(&self) -> &[f64] {
        &self.y_mod
    }

    /// Left values after a restart from (t, y).
    pub(crate) fn after_restart(
        &mut self,
        events: &mut [Event<'_>],
        t: f64,
        y: &[f64],
        stats: &mut Stats,
    ) {
        for ev in events.iter_mut() {
            ev.g_left = (ev.g)(t, y);
            stats.event_evals += 1;
        }
    }

    /// The earliest crossing in (cursor, t_end] of the step: (event, time, g there).
    fn earliest(
        &mut self,
        events: &mut [Event<'_>],
        dense: &DenseOutput,
        y_end: &[f64],
        cursor: f64,
        stats: &mut Stats,
    ) -> Option<(usize, f64, f64)> {
        let (t0, h, tb) = (dense.t_start(), dense.h(), dense.t_end());
        let mut best: Option<(usize, f64, f64)> = None;
        for (i, ev) in events.iter_mut().enumerate() {
            let start = cursor.max(ev.guard);
            if start >= tb {
                continue;
            }
            let mut ta = start;
            let mut ga = if start == cursor {
                ev.g_left
            } else {
                dense.eval_into(start, &mut self.buf);
                stats.event_evals += 1;
                (ev.g)(start, &self.buf)
            };
            let m = ev.samples;
            for j in 1..=m + 1 {
                let tj = if j == m + 1 {
                    tb
                } else {
                    t0 + h * (j as f64 / (m + 1) as f64)
                };
                if tj <= ta {
                    continue;
                }
                if let Some((_, tbest, _)) = best {
                    if ta >= tbest {
                        break;
                    }
                }
                let gb = if j == m + 1 {
                    ev.g_end
                } else {
                    dense.eval_into(tj, &mut self.buf);
                    stats.event_evals += 1;
                    (ev.g)(tj, &self.buf)
                };
                if ev.crossed(ga, gb) {
                    let (tr, gr) = illinois(ev, dense, y_end, ta, tj, ga, gb, &mut self.buf, stats);
                    if best.is_none_or(|(_, tbest, _)| tr < tbest) {
                        best = Some((i, tr, gr));
                    }
                    break;
                }
                ta = tj;
                ga = gb;
            }
        }
        best
    }

    /// Reports the `t_eval` outputs and the events of one accepted step [t_start, t_end] of `dense`, in time
    /// order, and calls the handlers.
    pub(crate) fn process_step(
        &mut self,
        events: &mut [Event<'_>],
        dense: &DenseOutput,
        y_end: &[f64],
        t_eval: &[f64],
        te_idx: &mut usize,
        observer: &mut impl FnMut(Sample<'_>),
        stats: &mut Stats,
    ) -> StepEnd {
        let tb = dense.t_end();
        for ev in events.iter_mut() {
            ev.g_end = (ev.g)(tb, y_end);
            stats.event_evals += 1;
        }
        let mut cursor = dense.t_start();
        loop {
            let found = self.earliest(events, dense, y_end, cursor, stats);
            let t_stop = found.map_or(tb, |(_, t, _)| t);
            while let Some(&te) = t_eval.get(*te_idx) {
                if te > t_stop {
                    break;
                }
                state_at(dense, y_end, te, &mut self.buf);
                observer(Sample::Dense {
                    t: te,
                    y: &self.buf,
                });
                *te_idx += 1;
            }
            let Some((i, te, g_at)) = found else {
                for ev in events.iter_mut() {
                    ev.g_left = ev.g_end;
                }
                return StepEnd::Continue;
            };
            state_at(dense, y_end, te, &mut self.y_event);
            observer(Sample::Event {
                index: i,
                t: te,
                y: &self.y_event,
            });
            let ev = &mut events[i];
            ev.count += 1;
            ev.guard = te + 100.0 * f64::EPSILON * (te.abs() + dense.h().abs());
            self.y_mod.copy_from_slice(&self.y_event);
            let action = match ev.handler.as_mut() {
                Some(hd) => hd(te, &mut self.y_mod),
                None => EventAction::Continue,
            };
            let stop = action == EventAction::Stop || ev.stop_after.is_some_and(|n| ev.count >= n);
            if stop {
                return StepEnd::Stopped { index: i, t: te };
            }
            let changed = self
                .y_mod
                .iter()
                .zip(&self.y_event)
                .any(|(a, b)| a.to_bits() != b.to_bits());
            if changed {
                return StepEnd::Restart { t: te };
            }
            for (j, ev) in events.iter_mut().enumerate() {
                ev.g_left = if j == i {
                    g_at
                } else {
                    stats.event_evals += 1;
                    (ev.g)(te, &self.y_event)
                };
            }
            cursor = te;
        }
    }
}

/// Illinois (modified regula falsi) on g(t, y(t)) over [a, b] with a sign change; returns the end of the
/// final bracket on b's side and g there.
fn illinois(
    ev: &mut Event<'_>,
    dense: &DenseOutput,
    y_end: &[f64],
    mut a: f64,
    mut b: f64,
    mut ga: f64,
    mut gb: f64,
    buf: &mut [f64],
    stats: &mut Stats,
) -> (f64, f64) {
    let sign_b = gb >= 0.0;
    let same_as_b = |g: f64| if sign_b { g >= 0.0 } else { g <= 0.0 };
    let mut g_b_true = gb;
    let mut side = 0i8;
    for _ in 0..200 {
        if gb == 0.0 || b - a <= 2.0 * f64::EPSILON * a.abs().max(b.abs()) {
            break;
        }
        let mut c = b - gb * (b - a) / (gb - ga);
        if !(c > a && c < b) {
            c = 0.5 * (a + b);
            if !(c > a && c < b) {
                break;
            }
        }
        state_at(dense, y_end, c, buf);
        let gc = (ev.g)(c, buf);
        stats.event_evals += 1;
        if same_as_b(gc) {
            b = c;
            gb = gc;
            g_b_true = gc;
            if side == -1 {
                ga *= 0.5;
            }
            side = -1;
        } else {
            a = c;
            ga = gc;
            if side == 1 {
                gb *= 0.5;
            }
            side = 1;
        }
    }
    (b, g_b_true)
}
