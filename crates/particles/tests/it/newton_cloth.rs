//! Newton-based `implicit-euler` on the swinging cloth of the `cloth_ode` bench at dt = 1/60 s. Its
//! simplified Newton contracts at θ ≈ 0.04–0.5 per iteration with a Jacobian fresh at the step's start
//! (the springs turn within a step), so reaching the default 1e-12 tolerance takes 9–20 iterations and
//! Hairer's early-stop test halves the step when the 10 allowed will not do. Since the single-ratio rate
//! alternates on this problem (0.05, 0.4, 0.06, …), θ is the geometric mean of the last two ratios, as in
//! RADAU5; this pins the resulting work. Small (6×6) and short (12 steps): well under a second.

use stepwise_ode::Stats;
use stepwise_ode::schemes::implicit_euler;
use stepwise_ode::solver::{ImplicitRk, Method, Stepper};
use stepwise_particles::Vec3;
use stepwise_particles::cloth::{ClothParams, SpringSystem};

/// The bench's cloth at 6×6: 1 m × 1 m, 0.5 kg, two top corners pinned, released at 30° so it swings.
fn cloth() -> SpringSystem {
    let (s, c) = (30f64.to_radians().sin(), 30f64.to_radians().cos());
    SpringSystem::cloth(&ClothParams {
        nx: 6,
        ny: 6,
        v_axis: Vec3::new(0.0, -c, s),
        ..ClothParams::default()
    })
    .expect("valid cloth")
    .with_gravity(Vec3::new(0.0, -9.81, 0.0))
    .with_drag(1e-4)
}

#[test]
fn swinging_cloth_newton_work_per_step_is_bounded() {
    let sys = cloth();
    let mut s = ImplicitRk::new_sparse(implicit_euler::TABLEAU, sys.sparsity_pattern()).unwrap();
    s.reset(&sys, 0.0, &sys.initial_state()).unwrap();
    for _ in 0..12 {
        s.step(&sys, 1.0 / 60.0).unwrap();
    }
    let st: Stats = *Method::<SpringSystem>::stats(&s);
    eprintln!("6×6 cloth, 12 steps of 1/60 s: {st:?}");
    assert_eq!(st.steps, 12);
    // Measured 16 halvings and 44 LU factorizations; with the single-ratio θ it was 18 and 49.
    assert!(
        st.step_halvings <= 16 && st.lu_factorizations <= 44,
        "{st:?}"
    );
}
