//! Spring bodies from a scene's `springs` (`docs/cloth.md`): built with errors naming the JSON path
//! (`springs[1].resolution`), and the rules a scene with springs obeys — Baraff–Witkin's scheme (asked of
//! the ODE crate's registry), only gravity and windless drag, no particles, emitters or systems beside the
//! bodies, not the fused path.

use crate::scene::schema::*;
use crate::springs::baraff_witkin::{BaraffWitkin, BwOptions, ClothObstacle, LinearSolver};
use crate::springs::cloth::{
    AnchorPath, ChainParams, ClothParams, Corner, Edge, SpringKind, SpringSystem,
};
use crate::springs::{SpringBodies, SpringBody};
use crate::{Error, Shape, Vec3};
use stepwise_ode::schemes::Family;

fn v3(a: [f64; 3]) -> Vec3 {
    Vec3::new(a[0], a[1], a[2])
}

/// The scene's gravity (sum of its `gravity` forces) and drag coefficient (sum of its `drag` forces' `k`);
/// other forces do not act on spring bodies and are refused when `springs` is present.
fn scene_forces(scene: &Scene) -> Result<(Vec3, f64), Error> {
    let (mut g, mut d) = (Vec3::zeros(), 0.0);
    for (i, f) in scene.forces.iter().enumerate() {
        match f {
            ForceSpec::Gravity { g: a } => g += v3(*a),
            ForceSpec::Drag { k, wind } if wind.iter().all(|w| *w == 0.0) => d += k,
            _ => {
                return Err(Error::invalid(
                    format!("forces[{i}]"),
                    "spring bodies take only gravity and drag without wind",
                ));
            }
        }
    }
    Ok((g, d))
}

/// The scene's colliders as obstacles (validated by the scene itself; normals normalised here).
fn scene_obstacles(scene: &Scene) -> Vec<ClothObstacle> {
    scene
        .colliders
        .iter()
        .map(|c| match *c {
            ColliderSpec::Plane {
                origin,
                normal,
                friction,
                ..
            } => ClothObstacle {
                shape: Shape::Plane {
                    origin: v3(origin),
                    normal: v3(normal).normalize(),
                },
                friction,
            },
            ColliderSpec::Sphere {
                center,
                radius,
                inside,
                friction,
                ..
            } => ClothObstacle {
                shape: if inside {
                    Shape::SphereInside {
                        center: v3(center),
                        radius,
                    }
                } else {
                    Shape::Sphere {
                        center: v3(center),
                        radius,
                    }
                },
                friction,
            },
            ColliderSpec::Capsule {
                c1,
                c2,
                radius,
                friction,
                ..
            } => ClothObstacle {
                shape: Shape::Capsule {
                    c1: v3(c1),
                    c2: v3(c2),
                    radius,
                },
                friction,
            },
            ColliderSpec::Box {
                min, max, friction, ..
            } => ClothObstacle {
                shape: Shape::Box {
                    min: v3(min),
                    max: v3(max),
                },
                friction,
            },
        })
        .collect()
}

/// Renames the field of an `InvalidInput` from the builder's (`chain.n`, `cloth.width`) to the scene's
/// JSON path.
fn at(path: &str, e: Error) -> Error {
    match e {
        Error::InvalidInput { field, what } => {
            let leaf = field.split_once('.').map_or(field.as_str(), |(_, l)| l);
            Error::invalid(format!("{path}.{leaf}"), what)
        }
        other => other,
    }
}

impl SpringBodies {
    /// Builds the scene's `springs` (empty when it has none). Errors name the JSON path.
    pub fn from_scene(scene: &Scene) -> Result<Self, Error> {
        if scene.springs.is_empty() {
            return Ok(Self { bodies: Vec::new() });
        }
        let (g, scene_drag) = scene_forces(scene)?;
        let obstacles = scene_obstacles(scene);
        let mut bodies = Vec::with_capacity(scene.springs.len());
        for (b, spec) in scene.springs.iter().enumerate() {
            let path = format!("springs[{b}]");
            let (name, mut system, segments, common) = match spec {
                SpringBodySpec::Rope {
                    name,
                    n,
                    length,
                    mass,
                    start,
                    direction,
                    stiffness,
                    damping,
                    pin,
                    common,
                } => {
                    if *n < 2 {
                        return Err(Error::invalid(
                            format!("{path}.n"),
                            format!("a rope needs at least 2 particles, got {n}"),
                        ));
                    }
                    if !(length.is_finite() && *length > 0.0 && mass.is_finite() && *mass > 0.0) {
                        return Err(Error::invalid(
                            format!("{path}.length"),
                            format!("length and mass must be > 0, got {length} and {mass}"),
                        ));
                    }
                    let seg = length / (*n - 1) as f64;
                    let sys = SpringSystem::chain(&ChainParams {
                        n: *n,
                        mass: mass / *n as f64,
                        stiffness: *stiffness,
                        damping: *damping,
                        rest_length: seg,
                        spacing: seg,
                        start: v3(*start),
                        direction: v3(*direction),
                        pin_first: matches!(pin, RopePin::First | RopePin::Both),
                        pin_last: matches!(pin, RopePin::Last | RopePin::Both),
                    })
                    .map_err(|e| at(&path, e))?;
                    let segs = (0..*n - 1).map(|k| (k, k + 1)).collect();
                    (name.clone().unwrap_or("rope".into()), sys, segs, common)
                }
                SpringBodySpec::Cloth {
                    name,
                    width,
                    height,
                    resolution,
                    mass,
                    origin,
                    u_axis,
                    v_axis,
                    structural,
                    shear,
                    bending,
                    pinned_corners,
                    pinned_edge,
                    common,
                } => {
                    let [nx, ny] = *resolution;
                    if nx < 2 || ny < 2 || nx * ny > 1 << 20 {
                        return Err(Error::invalid(
                            format!("{path}.resolution"),
                            format!("needs 2..1024 particles each way, got {nx} × {ny}"),
                        ));
                    }
                    let kind = |k: &KindSpec| SpringKind::new(k.stiffness, k.damping);
                    let params = ClothParams {
                        width: *width,
                        height: *height,
                        nx,
                        ny,
                        mass: *mass,
                        structural: kind(structural),
                        shear: kind(shear),
                        bending: kind(bending),
                        origin: v3(*origin),
                        u_axis: v3(*u_axis),
                        v_axis: v3(*v_axis),
                        pinned_corners: pinned_corners
                            .iter()
                            .map(|c| match c {
                                CornerSpec::TopLeft => Corner::TopLeft,
                                CornerSpec::TopRight => Corner::TopRight,
                                CornerSpec::BottomLeft => Corner::BottomLeft,
                                CornerSpec::BottomRight => Corner::BottomRight,
                            })
                            .collect(),
                        pinned_edge: pinned_edge.map(|e| match e {
                            EdgeSpec::Top => Edge::Top,
                            EdgeSpec::Bottom => Edge::Bottom,
                            EdgeSpec::Left => Edge::Left,
                            EdgeSpec::Right => Edge::Right,
                        }),
                    };
                    let sys = SpringSystem::cloth(&params).map_err(|e| at(&path, e))?;
                    let mut segs = Vec::new();
                    for j in 0..ny {
                        for i in 0..nx {
                            if i + 1 < nx {
                                segs.push((params.index(i, j), params.index(i + 1, j)));
                            }
                            if j + 1 < ny {
                                segs.push((params.index(i, j), params.index(i, j + 1)));
                            }
                        }
                    }
                    (name.clone().unwrap_or("cloth".into()), sys, segs, common)
                }
            };
            if !(common.margin.is_finite() && common.margin >= 0.0) {
                return Err(Error::invalid(
                    format!("{path}.margin"),
                    format!("must be finite and ≥ 0, got {}", common.margin),
                ));
            }
            if !(common.drag.is_finite() && common.drag >= 0.0) {
                return Err(Error::invalid(
                    format!("{path}.drag"),
                    format!("must be finite and ≥ 0, got {}", common.drag),
                ));
            }
            if let Some(m) = common.pin_motion {
                if !(m.frequency.is_finite() && m.frequency > 0.0)
                    || m.amplitude.iter().any(|a| !a.is_finite())
                {
                    return Err(Error::invalid(
                        format!("{path}.pin_motion"),
                        "amplitude must be finite and frequency > 0",
                    ));
                }
                for k in 0..system.pins().len() {
                    let center = system.pins()[k].path.position(0.0);
                    system.set_pin_path(
                        k,
                        AnchorPath::Sinusoid {
                            center,
                            amplitude: v3(m.amplitude),
                            omega: 2.0 * std::f64::consts::PI * m.frequency,
                            phase: 0.0,
                        },
                    )?;
                }
            }
            let system = system.with_gravity(g).with_drag(scene_drag + common.drag);
            let solver = match common.solver {
                SolverSpec::Cholesky => LinearSolver::Cholesky,
                SolverSpec::Cg => LinearSolver::Cg {
                    rel_tol: 1e-6,
                    max_iter: 2000,
                },
                SolverSpec::Lu => LinearSolver::Lu,
                SolverSpec::MixedCholesky => LinearSolver::MixedCholesky {
                    rel_tol: MIXED_CHOLESKY_REL_TOL,
                    // The f32 factor is a near-exact preconditioner; this many means it is not.
                    max_iter: 50,
                },
            };
            let stepper = BaraffWitkin::new(
                &system,
                BwOptions {
                    solver,
                    obstacles: obstacles.clone(),
                    margin: common.margin,
                },
            )
            .map_err(|e| at(&path, e))?;
            bodies.push(SpringBody {
                name,
                system,
                stepper,
                segments,
            });
        }
        Ok(Self { bodies })
    }
}

impl Scene {
    /// The scheme of a scene with `springs` is Baraff and Witkin's linear-implicit Euler (the registry's
    /// first-order, fixed-step Rosenbrock method); then its bodies are built, which validates them.
    pub(crate) fn validate_springs(&self) -> Result<SpringBodies, Error> {
        if self.springs.is_empty() {
            return Ok(SpringBodies { bodies: Vec::new() });
        }
        // Spring bodies have one integrator; another name would be silently ignored.
        let baraff_witkin = stepwise_ode::schemes::registry::find(&self.integrator.scheme)
            .is_some_and(|s| s.family == Family::Rosenbrock && s.order == 1 && !s.adaptive);
        if !baraff_witkin {
            return Err(Error::invalid(
                "integrator.scheme",
                format!(
                    "spring bodies are stepped by Baraff–Witkin's linear-implicit-euler, got '{}'",
                    self.integrator.scheme
                ),
            ));
        }
        SpringBodies::from_scene(self)
    }

    /// A scene with `springs` runs its bodies only: it holds no particles, emitters or systems, and (with
    /// `check_path`, the file's own `integrator.path`) does not ask for the fused particle path.
    pub(in crate::scene) fn springs_apart(&self, check_path: bool) -> Result<(), Error> {
        if self.springs.is_empty() {
            return Ok(());
        }
        if check_path {
            self.springs_path()?;
        }
        let others = [
            ("particles", !self.particles.is_empty()),
            ("emitters", !self.emitters.is_empty()),
            ("systems", !self.systems.is_empty()),
        ];
        match others.iter().find(|(_, present)| *present) {
            Some((key, _)) => Err(Error::invalid(*key, SPRINGS_ONLY)),
            None => Ok(()),
        }
    }

    /// A scene with `springs` cannot take the fused particle path (checked at load for the file's
    /// `integrator.path`, and where the bodies run for an override).
    pub(in crate::scene) fn springs_path(&self) -> Result<(), Error> {
        if !self.springs.is_empty() && self.path() == PathSpec::Fused {
            return Err(Error::invalid(
                "integrator.path",
                "spring bodies (`springs`) are integrated by Baraff–Witkin's implicit step, not the fused \
                 particle path",
            ));
        }
        Ok(())
    }
}

/// Why a scene with `springs` refuses particles, emitters and systems (the words the CLI used to print).
pub const SPRINGS_ONLY: &str = "a scene with `springs` runs its spring bodies only; move its particles, \
                                emitters or systems to a separate scene";
