//! The study's unit tests (one shared quick run).

use super::systems::{BEND_RATIO, SHEAR_RATIO};
use super::*;
use std::sync::OnceLock;
use stepwise_ode::SecondOrder;

/// One quick run shared by the tests (about a second at opt-level 3).
fn quick() -> &'static StiffnessData {
    static D: OnceLock<StiffnessData> = OnceLock::new();
    D.get_or_init(|| run(&StiffnessConfig::quick()).expect("quick study runs"))
}

fn system(name: &str) -> &'static SystemData {
    quick()
        .systems
        .iter()
        .find(|s| s.system == name)
        .unwrap_or_else(|| panic!("system {name}"))
}

fn results<'a>(
    s: &'a SystemData,
    scheme: &'a str,
) -> impl Iterator<Item = (&'a PointData, &'a SchemeResult)> {
    s.points.iter().map(move |p| {
        let r = p
            .schemes
            .iter()
            .find(|r| r.scheme == scheme)
            .expect("scheme ran");
        (p, r)
    })
}

#[track_caller]
fn within_5_percent(system_name: &str, scheme: &str) {
    for (p, r) in results(system(system_name), scheme) {
        let ratio = r.ratio.expect("bisected against a positive bound");
        assert!(
            (ratio - 1.0).abs() <= 0.05,
            "{system_name} {scheme} k = {}: measured {:?} vs theory {:?} (ratio {ratio})",
            p.stiffness,
            r.max_stable_h,
            r.theory_h
        );
        assert_eq!(r.outcome, Outcome::Bisected);
        let (lo, hi) = (r.max_stable_h.unwrap(), r.unstable_at.unwrap());
        assert!(lo < hi && hi / lo - 1.0 <= 0.005, "bracket [{lo}, {hi}]");
    }
}

#[test]
fn undamped_chain_bounds_within_5_percent() {
    for s in ["symplectic-euler", "velocity-verlet", "rk4"] {
        within_5_percent("chain", s);
    }
}

#[test]
fn euler_on_the_damped_chain_within_5_percent() {
    within_5_percent("damped-chain", "euler");
    within_5_percent("damped-chain", "rk4");
}

#[test]
fn cloth_bounds_within_5_percent() {
    for s in ["symplectic-euler", "velocity-verlet", "rk4"] {
        within_5_percent("cloth", s);
    }
}

#[test]
fn theory_matches_the_closed_forms() {
    for sys in ["chain", "cloth"] {
        for p in &system(sys).points {
            let w = p.omega_max;
            let th = |n: &str| p.schemes.iter().find(|r| r.scheme == n).unwrap().theory_h;
            for (n, want) in [
                ("symplectic-euler", 2.0 / w),
                ("velocity-verlet", 2.0 / w),
                ("rk4", 2.0 * 2f64.sqrt() / w),
                ("euler", 0.0),
            ] {
                let got = th(n).expect("bounded");
                assert!(
                    (got - want).abs() <= 1e-9 * want.max(1e-300),
                    "{sys} {n}: {got} vs {want}"
                );
            }
            assert_eq!(th("implicit-euler"), None);
        }
    }
    // Damped chain: Euler's bound is minᵢ 2ζᵢ/ωᵢ = minᵢ (α + βωᵢ²)/ωᵢ², here from the modes directly.
    let cfg = StiffnessConfig::quick();
    for p in &system("damped-chain").points {
        let ch = Chain {
            n: cfg.chain_masses,
            m: cfg.mass,
            k: p.stiffness,
            c: p.spring_damping,
            d: p.drag,
        };
        let want = ch
            .modes()
            .into_iter()
            .map(|mu| {
                let w = mu.sqrt();
                let zeta = (ch.d / ch.m + ch.c / ch.k * mu) / (2.0 * w);
                assert!(zeta < 1.0, "underdamped");
                2.0 * zeta / w
            })
            .fold(f64::INFINITY, f64::min);
        let got = p
            .schemes
            .iter()
            .find(|r| r.scheme == "euler")
            .unwrap()
            .theory_h
            .unwrap();
        assert!((got - want).abs() <= 1e-9 * want, "{got} vs {want}");
        // ζ of the stiffest mode is the configured one.
        let w = ch.omega_max();
        let zeta_top = (ch.d / ch.m + ch.c / ch.k * w * w) / (2.0 * w);
        assert!((zeta_top - cfg.zeta_top).abs() < 1e-12);
    }
}

#[test]
fn implicit_euler_stable_at_100_times_the_explicit_bound() {
    for s in &quick().systems {
        for (p, r) in results(s, "implicit-euler") {
            let cap = 100.0 * 2.0 / p.omega_max;
            assert_eq!(
                r.outcome,
                Outcome::StableAtCap,
                "{} k = {}",
                s.system,
                p.stiffness
            );
            assert_eq!(r.max_stable_h, None);
            assert!((r.stable_up_to.unwrap() - cap).abs() <= 1e-12 * cap);
            assert!((p.cap_h - cap).abs() <= 1e-12 * cap);
        }
    }
}

#[test]
fn explicit_euler_undamped_is_unstable_down_to_the_floor() {
    for sys in ["chain", "cloth"] {
        for (p, r) in results(system(sys), "euler") {
            assert_eq!(r.outcome, Outcome::UnstableAtFloor);
            assert_eq!((r.max_stable_h, r.stable_up_to), (None, None));
            assert_eq!(r.unstable_at, Some(p.floor_h));
        }
    }
}

#[test]
fn verlet_family_is_skipped_on_the_damped_chain() {
    let names: Vec<&str> = system("damped-chain")
        .skipped
        .iter()
        .map(|s| s.scheme.as_str())
        .collect();
    assert_eq!(names, ["symplectic-euler", "velocity-verlet"]);
}

/// The cloth is the particle crate's taut cloth: the flat grid is an equilibrium, every mode has ω > 0,
/// and its assembled stiffness is symmetric.
#[test]
fn cloth_grid_is_an_equilibrium_with_no_zero_mode() {
    let cl = Cloth::new(5, 0.1, 0.01, 1000.0);
    let eq = cl.equilibrium();
    let n = eq.len();
    assert_eq!((n, cl.size()), (27, (5, 9)));
    let mut a = vec![0.0; n];
    cl.system().acceleration(0.0, &eq, &vec![0.0; n], &mut a);
    assert!(a.iter().all(|x| x.abs() < 1e-9), "{a:?}");
    let k = cl.stiffness_matrix();
    assert!((&k - k.transpose()).amax() <= 1e-12 * k.amax());
    let (w2, _) = cl.modes();
    assert!(w2.iter().all(|&l| l > 0.0));
}

#[test]
fn bad_configs_name_the_field() {
    let bad = |cfg: StiffnessConfig, needle: &str| {
        let e = run(&cfg).expect_err("refused").to_string();
        assert!(e.contains(needle), "{e}");
    };
    bad(
        StiffnessConfig {
            stiffnesses: vec![10.0, -1.0],
            ..StiffnessConfig::quick()
        },
        "--stiffnesses",
    );
    bad(
        StiffnessConfig {
            stiffnesses: vec![],
            ..StiffnessConfig::quick()
        },
        "--stiffnesses",
    );
    bad(
        StiffnessConfig {
            schemes: vec!["nope".into()],
            ..StiffnessConfig::quick()
        },
        "--schemes",
    );
    bad(
        StiffnessConfig {
            schemes: vec!["dopri5".into()],
            ..StiffnessConfig::quick()
        },
        "adapts",
    );
    bad(
        StiffnessConfig {
            cloth_side: 2,
            ..StiffnessConfig::quick()
        },
        "cloth_side",
    );
    bad(
        StiffnessConfig {
            mass: f64::NAN,
            ..StiffnessConfig::quick()
        },
        "mass",
    );
}

#[test]
fn figures_have_units_and_clean_labels() {
    let figs = figures(quick());
    assert_eq!(figs.len(), 3);
    for f in &figs {
        assert!(f.chart.x.label.contains("N/m") && f.chart.y.label.contains("(s)"));
        for l in f.chart.tick_labels() {
            let d = crate::fmt::significant_digits(&l).expect("numeric tick");
            assert!(d <= 4, "{}: {l}", f.stem);
        }
        crate::render::plot::render_svg(&f.chart, &f.stem).expect("renders");
    }
}

/// Cross-checks of the study's cloth (the particle crate's `SpringSystem::taut_cloth`). Its modes from the
/// study's eigensolver agree with the spring system's own `omega_max`. `SpringSystem::cloth` is a different
/// system, not a second construction of this one: its springs are at rest length (no pre-stretch) and it
/// can pin only corners or one edge, so at rest its exact stiffness k·uuᵀ has no out-of-plane part: every
/// z-mode has ω = 0, where the taut cloth has none. Its ω_max (an in-plane mode) is still close to the
/// study's: measured 0.13 % below it at k = 10 and 10⁴ N/m on the 5 × 5 grid, the net of the two
/// differences (the pre-stretch adds k(1 − L/l) = 0.1k across every structural and shear spring; the taut
/// cloth's pins hold the whole boundary, not four corners).
#[test]
fn cloth_omega_max_agrees_with_the_particle_crates_spring_system() {
    use stepwise_particles::Vec3;
    use stepwise_particles::cloth::{ClothParams, Corner, SpringKind, SpringSystem};
    let cfg = StiffnessConfig::quick();
    let (side, a, m) = (cfg.cloth_side, cfg.spacing, cfg.mass);
    let n = side * side;
    for &k in &cfg.stiffnesses {
        let cl = Cloth::new(side, a, m, k);
        let (lambdas, _) = cl.modes();
        let w_study = lambdas.iter().fold(0.0f64, |w, &l| w.max(l)).sqrt();
        let w_min_study = lambdas.iter().fold(f64::INFINITY, |w, &l| w.min(l)).sqrt();
        let y = cl.system().initial_state();
        let (x, v) = y.split_at(y.len() / 2);
        let w_sys = cl.system().omega_max(0.0, x, v);
        assert!(
            (w_sys / w_study - 1.0).abs() < 1e-10,
            "k = {k}: study ω_max {w_study} vs SpringSystem::omega_max {w_sys}"
        );
        assert!(
            w_min_study > 0.0,
            "k = {k}: the study's cloth has a zero mode"
        );
        // SpringSystem::cloth on the same grid, stiffnesses and masses, undamped, all four corners pinned.
        let grid = ClothParams {
            width: a * (side - 1) as f64,
            height: a * (side - 1) as f64,
            nx: side,
            ny: side,
            mass: m * n as f64,
            structural: SpringKind::new(k, 0.0),
            shear: SpringKind::new(SHEAR_RATIO * k, 0.0),
            bending: SpringKind::new(BEND_RATIO * k, 0.0),
            origin: Vec3::zeros(),
            u_axis: Vec3::x(),
            v_axis: Vec3::y(),
            pinned_corners: vec![
                Corner::TopLeft,
                Corner::TopRight,
                Corner::BottomLeft,
                Corner::BottomRight,
            ],
            pinned_edge: None,
        };
        let sc = SpringSystem::cloth(&grid).expect("valid cloth");
        let y = sc.initial_state();
        let (x, v) = y.split_at(y.len() / 2);
        let modes = sc.normal_modes(0.0, x, v);
        let w_max = modes.last().map_or(0.0, |md| md.omega);
        let zero = modes.iter().filter(|md| md.omega < 1e-6 * w_max).count();
        eprintln!(
            "k = {k}: ω_max {w_study} (study), {w_sys} (SpringSystem::omega_max); SpringSystem::cloth \
             ω_max {w_max}, {zero} of {} modes zero",
            modes.len()
        );
        assert!(
            zero == n - 4,
            "k = {k}: {zero} zero modes, expected one per free particle ({})",
            n - 4
        );
        assert!(
            (w_max / w_study - 1.0).abs() < 0.01,
            "k = {k}: SpringSystem::cloth ω_max {w_max} vs the study's {w_study}"
        );
    }
}
