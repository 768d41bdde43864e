//! Spring systems and the Baraff–Witkin step: Jacobians against finite differences, energy and momentum
//! behaviour, agreement with the ODE crate's implicit solvers, the indefinite-matrix remedy, and cloth
//! contact with a sphere. Every test is small (well under a second at opt-level 3).

use proptest::prelude::*;
use stepwise_ode::solver::{Method, Rosenbrock, Stepper};
use stepwise_ode::{FixedOptions, Problem, Scheme, solve_fixed};
use stepwise_particles::baraff_witkin::{BaraffWitkin, BwOptions, ClothObstacle, LinearSolver};
use stepwise_particles::cloth::{ChainParams, ClothParams, Corner, SpringKind, SpringSystem};
use stepwise_particles::spring::{Definiteness, Spring};
use stepwise_particles::{Error, Shape, Vec3};

fn vec3() -> impl Strategy<Value = Vec3> {
    (-1.0..1.0f64, -1.0..1.0f64, -1.0..1.0f64).prop_map(|(a, b, c)| Vec3::new(a, b, c))
}

/// Central differences of a spring's fᵢ with respect to xⱼ and vⱼ.
fn spring_fd(s: &Spring, xi: Vec3, xj: Vec3, vi: Vec3, vj: Vec3) -> ([[f64; 3]; 3], [[f64; 3]; 3]) {
    let d = 1e-6;
    let (mut dx, mut dv) = ([[0.0; 3]; 3], [[0.0; 3]; 3]);
    for c in 0..3 {
        let mut e = Vec3::zeros();
        e[c] = d;
        let fx = (s.force(xi, xj + e, vi, vj) - s.force(xi, xj - e, vi, vj)) / (2.0 * d);
        let fv = (s.force(xi, xj, vi, vj + e) - s.force(xi, xj, vi, vj - e)) / (2.0 * d);
        for r in 0..3 {
            dx[r][c] = fx[r];
            dv[r][c] = fv[r];
        }
    }
    (dx, dv)
}

proptest! {
    #![proptest_config(stepwise_tests::proptest_config(200, "particles-cloth.txt"))]

    /// The exact spring blocks equal central differences at random states; `stretch` below 1 compresses
    /// the spring (down to a fifth of its rest length), above 1 stretches it.
    #[test]
    fn spring_jacobian_equals_finite_differences(
        xi in vec3(), dir in vec3(), vi in vec3(), vj in vec3(),
        stretch in 0.2..3.0f64, k in 1.0..1e3f64, c in 0.0..5.0f64,
    ) {
        prop_assume!(dir.norm() > 0.1);
        let rest = 0.7;
        let xj = xi + dir.normalize() * (rest * stretch);
        let s = Spring { i: 0, j: 1, rest_length: rest, stiffness: k, damping: c };
        let jb = s.jacobian(xi, xj, vi, vj, Definiteness::Exact);
        let (dx, dv) = spring_fd(&s, xi, xj, vi, vj);
        let scale = 1.0 + k / stretch + c;
        for r in 0..3 {
            for col in 0..3 {
                prop_assert!((jb.dx[(r, col)] - dx[r][col]).abs() < 1e-6 * scale,
                    "dx ({r},{col}): {} vs {}", jb.dx[(r, col)], dx[r][col]);
                prop_assert!((jb.dv[(r, col)] - dv[r][col]).abs() < 1e-6 * scale);
            }
        }
    }

    /// The assembled first-order Jacobian of a small 3-D chain (one end pinned, damping, drag, gravity)
    /// equals central differences of its right-hand side at random states, with springs compressed and
    /// stretched.
    #[test]
    fn assembled_system_jacobian_equals_finite_differences(
        offsets in prop::collection::vec(-0.06..0.06f64, 30), vels in prop::collection::vec(-1.0..1.0f64, 15),
    ) {
        let sys = SpringSystem::chain(&ChainParams {
            n: 6, stiffness: 200.0, damping: 0.3, pin_last: false, ..ChainParams::default()
        }).unwrap()
        .with_gravity(Vec3::new(0.0, -9.81, 0.0))
        .with_drag(0.02)
        .with_definiteness(Definiteness::Exact);
        let mut y = sys.initial_state();
        let n = y.len();
        for k in 0..n / 2 {
            y[k] += offsets[k];
            y[n / 2 + k] = vels[k];
        }
        let mut jac = vec![0.0; n * n];
        prop_assert!(sys.jacobian(0.0, &y, &mut jac));
        let (mut fp, mut fm, mut yp) = (vec![0.0; n], vec![0.0; n], y.clone());
        for j in 0..n {
            let d = 1e-6;
            yp[j] = y[j] + d;
            sys.rhs(0.0, &yp, &mut fp);
            yp[j] = y[j] - d;
            sys.rhs(0.0, &yp, &mut fm);
            yp[j] = y[j];
            for i in 0..n {
                let fd = (fp[i] - fm[i]) / (2.0 * d);
                prop_assert!((fd - jac[i + j * n]).abs() < 1e-5 * (1.0 + jac[i + j * n].abs()),
                    "({i}, {j}): {fd} vs {}", jac[i + j * n]);
            }
        }
    }
}

/// A chain along x, both ends fixed, displaced along its axis only: the forces are linear (every spring
/// stays along x with l > 0), so the dynamics is a linear oscillator.
fn linear_chain(damping: f64) -> (SpringSystem, Vec<f64>) {
    let sys = SpringSystem::chain(&ChainParams {
        n: 12,
        stiffness: 400.0,
        damping,
        ..ChainParams::default()
    })
    .unwrap();
    let mut y = sys.initial_state();
    let m = sys.n_free();
    for k in 0..m {
        y[3 * k] += 0.02 * ((k as f64) * 1.3).sin();
        y[3 * m + 3 * k] = 0.3 * ((k as f64) * 0.7).cos();
    }
    (sys, y)
}

#[test]
fn energy_never_increases_under_implicit_euler_on_a_linear_chain() {
    let (sys, y0) = linear_chain(0.0);
    let h = 0.01; // ω_max h ≈ 1.3: well past nothing, but the point is monotonicity at every step
    // Baraff–Witkin (one linear solve; exact for a linear force) and the ODE crate's Newton-iterated
    // implicit Euler.
    let mut bw = BaraffWitkin::new(&sys, BwOptions::default()).unwrap();
    bw.reset(0.0, &y0).unwrap();
    let mut y = vec![0.0; y0.len()];
    let mut e_prev = sys.energy(0.0, &y0);
    let e0 = e_prev;
    for _ in 0..500 {
        bw.step(&sys, h).unwrap();
        bw.state_into(&mut y);
        let e = sys.energy(bw.time(), &y);
        assert!(
            e <= e_prev * (1.0 + 1e-12),
            "energy rose from {e_prev} to {e}"
        );
        e_prev = e;
    }
    assert!(
        e_prev < 0.9 * e0,
        "implicit Euler should damp: {e_prev} vs {e0}"
    );
    let scheme = Scheme::by_name("implicit-euler").unwrap();
    let tr = solve_fixed(&sys, &scheme, 0.0, &y0, &FixedOptions::new(h, 2.0).unwrap()).unwrap();
    let mut e_prev = e0;
    for i in 1..tr.len() {
        let e = sys.energy(tr.t[i], tr.state(i));
        assert!(
            e <= e_prev * (1.0 + 1e-9),
            "implicit-euler step {i}: {e_prev} → {e}"
        );
        e_prev = e;
    }
}

#[test]
fn energy_stays_in_a_band_under_velocity_verlet_below_its_bound() {
    let (sys, y0) = linear_chain(0.0);
    let m3 = 3 * sys.n_free();
    let w = sys.omega_max(0.0, &y0[..m3], &y0[m3..]);
    let h = 0.8 * 2.0 / w;
    let periods = 200.0;
    let t_end = periods * 2.0 * std::f64::consts::PI / w;
    let scheme = Scheme::by_name("velocity-verlet").unwrap();
    let tr = solve_fixed(
        &sys,
        &scheme,
        0.0,
        &y0,
        &FixedOptions::new(h, t_end).unwrap(),
    )
    .unwrap();
    let e0 = sys.energy(0.0, &y0);
    let (mut lo, mut hi) = (e0, e0);
    for i in 0..tr.len() {
        let e = sys.energy(tr.t[i], tr.state(i));
        lo = lo.min(e);
        hi = hi.max(e);
    }
    // A symplectic scheme's energy error stays O((ωh)²) and bounded instead of drifting; at ωh = 1.6 the
    // modified energy differs from E by tens of percent, so the band is wide but fixed.
    assert!(
        hi < 2.0 * e0 && lo > 0.3 * e0,
        "band [{lo}, {hi}] around {e0}"
    );
    // Past the bound the same run blows up: the band is a property of h < 2/ω_max.
    let tr = solve_fixed(
        &sys,
        &scheme,
        0.0,
        &y0,
        &FixedOptions::new(1.05 * 2.0 / w, t_end).unwrap(),
    );
    let blown = match tr {
        Err(_) => true,
        Ok(tr) => sys.energy(t_end, tr.last()) > 100.0 * e0,
    };
    assert!(blown);
}

/// An unpinned 5×5 cloth tumbling in 3-D with no gravity or drag.
fn free_cloth(damping: f64) -> (SpringSystem, Vec<f64>) {
    let mut sys = SpringSystem::cloth(&ClothParams {
        nx: 5,
        ny: 5,
        structural: SpringKind::new(500.0, damping),
        shear: SpringKind::new(100.0, damping),
        bending: SpringKind::new(20.0, damping),
        pinned_corners: vec![],
        ..ClothParams::default()
    })
    .unwrap();
    for k in 0..sys.n_particles() {
        let f = k as f64;
        sys.set_initial_velocity(
            k,
            Vec3::new((f * 0.9).sin(), (f * 1.7).cos(), 0.5 * (f * 0.3).sin()),
        )
        .unwrap();
    }
    let y = sys.initial_state();
    (sys, y)
}

#[test]
fn unpinned_spring_system_conserves_momentum() {
    let (sys, y0) = free_cloth(0.0);
    let p0 = sys.momentum(&y0);
    let scheme = Scheme::by_name("velocity-verlet").unwrap();
    let tr = solve_fixed(
        &sys,
        &scheme,
        0.0,
        &y0,
        &FixedOptions::new(1e-3, 0.5).unwrap(),
    )
    .unwrap();
    let scale = 1.0; // |m v| ≲ 0.02 per particle; rounding of 25·500 terms stays near 1e-15
    for i in 0..tr.len() {
        let dp = (sys.momentum(tr.state(i)) - p0).norm();
        assert!(
            dp < 1e-13 * scale,
            "velocity-verlet step {i}: |ΔP| = {dp:e}"
        );
    }
    // Baraff–Witkin with damping: every spring block row-sums to zero, so Σ m Δv = h Σ f₀ = 0 up to the
    // solver's rounding.
    let (sys, y0) = free_cloth(0.5);
    let mut bw = BaraffWitkin::new(&sys, BwOptions::default()).unwrap();
    let mut y = vec![0.0; y0.len()];
    for _ in 0..60 {
        bw.step(&sys, 1.0 / 60.0).unwrap();
        bw.state_into(&mut y);
        let dp = (sys.momentum(&y) - p0).norm();
        assert!(dp < 1e-13, "baraff-witkin: |ΔP| = {dp:e}");
    }
}

/// A small damped cloth with fixed pins, gravity and drag, perturbed off its rest state.
fn hanging_cloth(mode: Definiteness) -> (SpringSystem, Vec<f64>) {
    let sys = SpringSystem::cloth(&ClothParams {
        nx: 5,
        ny: 4,
        ..ClothParams::default()
    })
    .unwrap()
    .with_gravity(Vec3::new(0.0, -9.81, 0.0))
    .with_drag(0.01)
    .with_definiteness(mode);
    let mut y = sys.initial_state();
    for (k, v) in y.iter_mut().enumerate() {
        *v += 0.03 * ((k as f64) * 2.1).sin();
    }
    (sys, y)
}

#[test]
fn baraff_witkin_is_the_ode_crates_linear_implicit_euler_and_close_to_implicit_euler() {
    let (sys, y0) = hanging_cloth(Definiteness::ClampCompressed);
    let h = 1.0 / 60.0;
    let steps = 30;
    let mut bw = BaraffWitkin::new(&sys, BwOptions::default()).unwrap();
    bw.reset(0.0, &y0).unwrap();
    for _ in 0..steps {
        bw.step(&sys, h).unwrap();
    }
    let mut y_bw = vec![0.0; y0.len()];
    bw.state_into(&mut y_bw);
    let t_end = steps as f64 * h;
    let opts = FixedOptions::new(h, t_end).unwrap();
    let lie = solve_fixed(
        &sys,
        &Scheme::by_name("linear-implicit-euler").unwrap(),
        0.0,
        &y0,
        &opts,
    )
    .unwrap();
    let max_diff = |a: &[f64], b: &[f64]| {
        a.iter()
            .zip(b)
            .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()))
    };
    // Same linearisation, same Jacobian (the system's clamped blocks): equal to rounding.
    let d = max_diff(&y_bw, lie.last());
    assert!(d < 1e-10, "linear-implicit-euler vs Baraff–Witkin: {d:e}");
    // Newton-converged backward Euler differs by the linearisation error, O(h²) per step: a few mm here.
    // Newton-converged backward Euler differs from the linearised step by O(h²) per step, so by O(h) over
    // a fixed span: measured at h and h/2 over 0.1 s, from a milder perturbation (so that Newton converges
    // without step halving), the difference halves with h.
    let (sys_ie, y_ie) = {
        let (s, mut y) = hanging_cloth(Definiteness::ClampCompressed);
        let y_rest = s.initial_state();
        for (a, b) in y.iter_mut().zip(&y_rest) {
            *a = b + 0.1 * (*a - b);
        }
        (s, y)
    };
    let m3 = y0.len() / 2;
    let mut diffs = Vec::new();
    let mut bw_1e3 = Vec::new();
    for hh in [2e-3, 1e-3] {
        let o = FixedOptions::new(hh, 0.1).unwrap();
        let ie = solve_fixed(
            &sys_ie,
            &Scheme::by_name("implicit-euler").unwrap(),
            0.0,
            &y_ie,
            &o,
        )
        .unwrap();
        let mut bw = BaraffWitkin::new(&sys_ie, BwOptions::default()).unwrap();
        bw.reset(0.0, &y_ie).unwrap();
        while bw.time() < 0.1 - 1e-12 {
            bw.step(&sys_ie, hh).unwrap();
        }
        diffs.push(max_diff(bw.positions(), &ie.last()[..m3]));
        bw_1e3 = bw.positions().to_vec();
        assert_eq!(ie.stats.step_halvings, 0);
    }
    eprintln!("implicit-euler vs Baraff–Witkin positions at h = 2e-3, 1e-3: {diffs:?}");
    let ratio = diffs[0] / diffs[1];
    assert!(diffs[1] < 1e-3 && (1.6..2.5).contains(&ratio), "{diffs:?}");
    // Rosenbrock (rodas4) through the ODE crate's sparse path (the system's sparsity pattern, coloured
    // finite differences, sparse LU) on the same mild problem: a fourth-order reference, from which
    // Baraff–Witkin at h = 1e-3 differs by its own first-order error (measured 7.7e-4 m after 0.1 s).
    let mut ros = Rosenbrock::new_sparse(
        stepwise_ode::schemes::rodas4::TABLEAU,
        sys_ie.sparsity_pattern(),
    )
    .unwrap();
    ros.reset(&sys_ie, 0.0, &y_ie).unwrap();
    for _ in 0..100 {
        ros.step(&sys_ie, 1e-3).unwrap();
    }
    let y_ros = Method::<SpringSystem>::y(&ros);
    let d = max_diff(&bw_1e3, &y_ros[..m3]);
    eprintln!("rodas4 (sparse) vs Baraff–Witkin positions at h = 1e-3: {d:e}");
    assert!(d < 2e-3, "{d:e}");
}

#[test]
fn clamped_jacobian_keeps_the_step_matrix_positive_definite_on_a_compressed_chain() {
    // A chain squeezed to half its rest length with a zig-zag: springs compressed, so the exact Jacobian's
    // transverse stiffness k(1 − L/l) = −k makes M − h²K indefinite once 2h²k > m.
    let build = |mode: Definiteness| {
        let mut sys = SpringSystem::chain(&ChainParams {
            n: 8,
            mass: 0.01,
            stiffness: 1e4,
            rest_length: 0.1,
            spacing: 0.05,
            ..ChainParams::default()
        })
        .unwrap()
        .with_definiteness(mode);
        for k in 1..7 {
            let x = Vec3::new(0.05 * k as f64, if k % 2 == 0 { 0.01 } else { -0.01 }, 0.0);
            sys.set_initial_position(k, x).unwrap();
        }
        sys
    };
    let h = 1.0 / 60.0;
    let exact = build(Definiteness::Exact);
    let mut chol = BaraffWitkin::new(&exact, BwOptions::default()).unwrap();
    assert!(matches!(
        chol.step(&exact, h),
        Err(Error::LinearSolve {
            solver: "cholesky",
            ..
        })
    ));
    let cg_opts = BwOptions {
        solver: LinearSolver::Cg {
            rel_tol: 1e-10,
            max_iter: 500,
        },
        ..BwOptions::default()
    };
    let mut cg = BaraffWitkin::new(&exact, cg_opts.clone()).unwrap();
    assert!(cg.step(&exact, h).is_err());
    // LU handles the indefinite matrix.
    let lu_opts = BwOptions {
        solver: LinearSolver::Lu,
        ..BwOptions::default()
    };
    let mut lu = BaraffWitkin::new(&exact, lu_opts).unwrap();
    lu.step(&exact, h).unwrap();
    // The clamped blocks: Cholesky succeeds, CG converges, and they agree.
    let clamped = build(Definiteness::ClampCompressed);
    let mut chol = BaraffWitkin::new(&clamped, BwOptions::default()).unwrap();
    let mut cg = BaraffWitkin::new(&clamped, cg_opts).unwrap();
    for _ in 0..10 {
        chol.step(&clamped, h).unwrap();
        cg.step(&clamped, h).unwrap();
    }
    assert!(cg.stats().cg_iterations > 0);
    for (a, b) in chol.positions().iter().zip(cg.positions()) {
        assert!((a - b).abs() < 1e-8, "{a} vs {b}");
    }
}

#[test]
fn cloth_over_a_sphere_never_ends_a_step_inside_it() {
    let center = Vec3::new(0.5, 0.0, 0.5);
    let radius = 0.3;
    let sys = SpringSystem::cloth(&ClothParams {
        nx: 10,
        ny: 10,
        u_axis: Vec3::x(),
        v_axis: Vec3::z(),
        origin: Vec3::new(0.0, 0.4, 0.0),
        pinned_corners: vec![],
        ..ClothParams::default()
    })
    .unwrap()
    .with_gravity(Vec3::new(0.0, -9.81, 0.0));
    let sphere = Shape::Sphere { center, radius };
    let opts = BwOptions {
        obstacles: vec![ClothObstacle {
            shape: sphere,
            friction: 0.5,
        }],
        ..BwOptions::default()
    };
    let mut bw = BaraffWitkin::new(&sys, opts).unwrap();
    for _ in 0..60 {
        bw.step(&sys, 1.0 / 60.0).unwrap();
        for p in bw.positions().chunks(3) {
            let d = (Vec3::new(p[0], p[1], p[2]) - center).norm();
            assert!(d >= radius - 1e-12, "particle at distance {d} < {radius}");
        }
    }
    assert!(
        bw.stats().contacts > 0,
        "the cloth should have reached the sphere"
    );
    // Draped: the centre particle rests on top of the sphere.
    let y = bw.positions();
    let mid = sys
        .free_particles()
        .iter()
        .position(|&p| p == 5 * 10 + 5)
        .unwrap();
    assert!((y[3 * mid + 1] - radius).abs() < 0.05, "{}", y[3 * mid + 1]);
}

#[test]
fn moving_anchor_drags_the_chain_along() {
    // The first particle follows x(t) = 0.5 t: after the chain settles, the whole chain moves with it.
    let mut sys = SpringSystem::chain(&ChainParams {
        n: 6,
        stiffness: 200.0,
        damping: 2.0,
        pin_last: false,
        ..ChainParams::default()
    })
    .unwrap();
    sys.set_pin_path(
        0,
        stepwise_particles::cloth::AnchorPath::Linear {
            start: Vec3::zeros(),
            velocity: Vec3::new(0.5, 0.0, 0.0),
        },
    )
    .unwrap();
    let mut bw = BaraffWitkin::new(&sys, BwOptions::default()).unwrap();
    for _ in 0..600 {
        bw.step(&sys, 0.01).unwrap();
    }
    for v in bw.velocities().chunks(3) {
        assert!((v[0] - 0.5).abs() < 1e-3 && v[1].abs() < 1e-6, "{v:?}");
    }
    assert_eq!(sys.pins()[0].particle, 0);
    let _ = Corner::TopLeft;
}

#[test]
fn example_spring_scenes_load_and_run() {
    use stepwise_particles::Scene;
    use stepwise_particles::cloth_scene::SpringBodies;
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes");
    for name in ["rope", "cloth-corners", "cloth-sphere"] {
        let mut scene = Scene::from_file(&dir.join(format!("{name}.json"))).unwrap();
        assert_eq!(scene.springs.len(), 1, "{name}");
        scene.duration = 0.1; // the first 6 frames
        let (mut first, mut last) = (f64::NAN, f64::NAN);
        let bodies = SpringBodies::run(&scene, |t, b| {
            let mut lowest = f64::INFINITY;
            for p in b.bodies[0].positions() {
                assert!(p.iter().all(|x| x.is_finite()));
                lowest = lowest.min(p.y);
                if name == "cloth-sphere" {
                    let d = (p - Vec3::new(0.8, 0.5, 0.8)).norm();
                    assert!(d >= 0.45 + 0.01 - 1e-9, "inside the sphere: {d}");
                }
            }
            if t == 0.0 {
                first = lowest;
            }
            last = lowest;
        })
        .unwrap();
        assert_eq!(bodies.bodies[0].stepper.stats().steps, 6, "{name}");
        // Gravity acts on every body: its lowest point has dropped.
        assert!(last < first - 1e-3, "{name}: lowest point {first} → {last}");
    }
    // A bad value names its JSON path.
    let text = std::fs::read_to_string(dir.join("rope.json"))
        .unwrap()
        .replace("\"n\": 40", "\"n\": 1");
    let err = Scene::from_json(&text, "rope.json")
        .unwrap_err()
        .to_string();
    assert!(err.contains("springs[0].n"), "{err}");
}
