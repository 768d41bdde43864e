//! Events: located roots against analytic times (adaptive DOPRI5 and fixed-step velocity Verlet through
//! Hermite interpolation), two sign changes inside one step, terminal events, and state-changing handlers
//! (a bouncing ball) that restart without a spurious second event at the same time.

use stepwise_ode::problem::{SecondOrder, second_order_rhs};
use stepwise_ode::{
    AdaptiveOptions, Direction, Event, EventAction, FixedOptions, Problem, Scheme, Status,
    solve_adaptive_with_events, solve_fixed_with_events, zoo,
};
use stepwise_tests::check_close;

/// A ball under gravity: height p, velocity v, p'' = −g.
struct Ball {
    g: f64,
}

impl SecondOrder for Ball {
    fn positions(&self) -> usize {
        1
    }
    fn acceleration(&self, _t: f64, _p: &[f64], _v: &[f64], a: &mut [f64]) {
        a[0] = -self.g;
    }
}

impl Problem for Ball {
    fn dim(&self) -> usize {
        2
    }
    fn rhs(&self, t: f64, y: &[f64], dydt: &mut [f64]) {
        second_order_rhs(self, t, y, dydt)
    }
    fn second_order(&self) -> Option<&dyn SecondOrder> {
        Some(self)
    }
}

const G: f64 = 9.81;
const H0: f64 = 1.0;
const V0: f64 = 5.0;

/// First landing: H0 + V0 t − g t²/2 = 0, the positive root.
fn landing_time() -> f64 {
    (V0 + (V0 * V0 + 2.0 * G * H0).sqrt()) / G
}

fn falling_to_ground<'a>() -> Event<'a> {
    Event::new(|_t, y: &[f64]| y[0]).direction(Direction::Falling)
}

#[test]
fn thrown_ball_lands_at_the_analytic_time_with_dopri5() {
    let ball = Ball { g: G };
    let opts = AdaptiveOptions::new(1e-8, 1e-10).unwrap();
    let mut events = [falling_to_ground()];
    let sol = solve_adaptive_with_events(
        &ball,
        &Scheme::by_name("dopri5").unwrap(),
        0.0,
        &[H0, V0],
        3.0,
        &opts,
        &mut events,
    )
    .unwrap();
    // The ball passes height 0 only once (falling) in [0, 3]; the rising start at H0 > 0 is no event.
    assert_eq!(sol.events.len(), 1, "{:?}", sol.events);
    check_close(
        "landing time (dopri5)",
        sol.events[0].t,
        landing_time(),
        1e-10,
    );
    check_close("height at the event", sol.events[0].y[0], 0.0, 1e-10);
    assert_eq!(sol.status, Status::Completed);
}

#[test]
fn thrown_ball_lands_at_the_analytic_time_with_velocity_verlet() {
    let ball = Ball { g: G };
    let mut events = [falling_to_ground()];
    let sol = solve_fixed_with_events(
        &ball,
        &Scheme::by_name("velocity-verlet").unwrap(),
        0.0,
        &[H0, V0],
        &FixedOptions::new(0.01, 3.0).unwrap(),
        &[],
        &mut events,
    )
    .unwrap();
    assert_eq!(sol.events.len(), 1, "{:?}", sol.events);
    check_close(
        "landing time (velocity Verlet + Hermite)",
        sol.events[0].t,
        landing_time(),
        1e-10,
    );
}

/// g(t) = sin(3t − 1) has roots 1/3 and (1 + π)/3 ≈ 1.38 inside a single RK4 step from 0 to 2: the interior
/// samples see both sign changes and both roots are located.
#[test]
fn two_crossings_in_one_large_step_are_both_found() {
    let p = zoo::Decay { lambda: -1.0 };
    let mut events = [Event::new(|t, _y: &[f64]| (3.0 * t - 1.0).sin())];
    let sol = solve_fixed_with_events(
        &p,
        &Scheme::by_name("rk4").unwrap(),
        0.0,
        &[1.0],
        &FixedOptions::new(2.0, 2.0).unwrap(),
        &[],
        &mut events,
    )
    .unwrap();
    assert_eq!(sol.trajectory.stats.steps, 1, "a single step");
    let times: Vec<f64> = sol.events.iter().map(|e| e.t).collect();
    assert_eq!(times.len(), 2, "{times:?}");
    check_close("first root", times[0], 1.0 / 3.0, 1e-13);
    check_close(
        "second root",
        times[1],
        (1.0 + std::f64::consts::PI) / 3.0,
        1e-13,
    );
    // With only the step's end points (no interior samples) both roots would be invisible: g(0) and g(2)
    // have the same sign.
    assert!((-1.0f64).sin() < 0.0 && (5.0f64).sin() < 0.0);
}

#[test]
fn terminal_event_stops_at_the_root() {
    let ball = Ball { g: G };
    let opts = AdaptiveOptions::new(1e-8, 1e-10).unwrap();
    let mut events = [falling_to_ground().terminal()];
    let sol = solve_adaptive_with_events(
        &ball,
        &Scheme::by_name("dopri5").unwrap(),
        0.0,
        &[H0, V0],
        10.0,
        &opts,
        &mut events,
    )
    .unwrap();
    let Status::Stopped { event, t } = sol.status else {
        panic!("expected a stop, got {:?}", sol.status)
    };
    assert_eq!(event, 0);
    check_close("stop time", t, landing_time(), 1e-10);
    assert_eq!(events[0].count(), 1);
    // The stored trajectory ends at the root, not at the end of the step that contained it.
    check_close(
        "last stored time",
        *sol.trajectory.t.last().unwrap(),
        t,
        0.0,
    );
    check_close("last stored height", sol.last()[0], 0.0, 1e-10);
}

/// A bouncing ball: at each landing the handler reverses the velocity (restitution 0.8). Watching both
/// directions makes the restart point itself a candidate (the height there is zero to rounding and then
/// rises), so a missing guard would report a second event at the same time. Every landing matches the
/// analytic sequence t₁, t₁ + 2·0.8·v₁/g, … and consecutive events are a whole flight apart.
#[test]
fn state_change_restarts_without_a_spurious_event() {
    let ball = Ball { g: G };
    let v1 = (V0 * V0 + 2.0 * G * H0).sqrt();
    let mut expected = vec![landing_time()];
    let mut v = v1;
    for _ in 0..4 {
        v *= 0.8;
        expected.push(expected.last().unwrap() + 2.0 * v / G);
    }
    let t_end = expected[4] + 0.01;
    for dir in [Direction::Falling, Direction::Either] {
        let bounce = |_t: f64, y: &mut [f64]| {
            // Only the velocity changes: the height stays what the root finder left, zero or just below
            // it (the reported point is on the crossed side).
            y[1] *= -0.8;
            EventAction::Continue
        };
        for scheme in ["dopri5", "velocity-verlet"] {
            let mut events = [Event::new(|_t, y: &[f64]| y[0])
                .direction(dir)
                .on_event(bounce)];
            let sch = Scheme::by_name(scheme).unwrap();
            let sol = if sch.is_adaptive() {
                let opts = AdaptiveOptions::new(1e-9, 1e-12).unwrap();
                solve_adaptive_with_events(&ball, &sch, 0.0, &[H0, V0], t_end, &opts, &mut events)
            } else {
                let opts = FixedOptions::new(0.01, t_end).unwrap();
                solve_fixed_with_events(&ball, &sch, 0.0, &[H0, V0], &opts, &[], &mut events)
            }
            .unwrap();
            let times: Vec<f64> = sol.events.iter().map(|e| e.t).collect();
            assert_eq!(
                times.len(),
                expected.len(),
                "{scheme} {dir:?}: events at {times:?}, expected {expected:?}"
            );
            for (i, (t, te)) in times.iter().zip(&expected).enumerate() {
                check_close(&format!("{scheme} {dir:?}: bounce {i}"), *t, *te, 1e-9);
            }
            // After the last bounce the ball is in the air again, rising.
            assert!(sol.last()[0] > 0.0, "{scheme} {dir:?}: {:?}", sol.last());
        }
    }
}
