//! Spring bodies in JSON scenes: the top-level `"springs"` key, a list of ropes and cloths integrated by
//! Baraff and Witkin's implicit step ([`crate::baraff_witkin`]) at the scene's `integrator.dt`, under the
//! scene's gravity (and the `k` of its `drag` forces, without wind), in contact with the scene's colliders
//! (each collider's `friction` is the Coulomb coefficient of the velocity filter; restitution does not
//! apply: contact is inelastic). Schema and defaults in `docs/cloth.md`.
//!
//! ```json
//! "springs": [
//!   {"type": "rope", "n": 30, "length": 1.5, "mass": 0.3, "start": [0, 2, 0], "direction": [1, 0, 0],
//!    "stiffness": 2000, "damping": 0.5, "pin": "first"},
//!   {"type": "cloth", "width": 1, "height": 1, "resolution": [24, 24], "mass": 0.5,
//!    "origin": [0, 1.5, 0], "u_axis": [1, 0, 0], "v_axis": [0, -1, 0],
//!    "structural": {"stiffness": 1000, "damping": 0.5}, "pinned_corners": ["top-left", "top-right"]}
//! ]
//! ```
//!
//! [`SpringBodies::from_scene`] builds the bodies (validated with errors naming the JSON path, e.g.
//! `springs[1].resolution`); [`SpringBodies::step`] advances them all by one frame.

use crate::baraff_witkin::{BaraffWitkin, BwOptions, ClothObstacle, LinearSolver};
use crate::cloth::{AnchorPath, ChainParams, ClothParams, Corner, Edge, SpringKind, SpringSystem};
use crate::scene::{ColliderSpec, ForceSpec, Scene};
use crate::{Error, Shape, Vec3};
use serde::Deserialize;

/// One entry of `springs`, tagged by `type`.
#[derive(Debug, Clone, Deserialize)]
#[serde(tag = "type", rename_all = "kebab-case", deny_unknown_fields)]
pub enum SpringBodySpec {
    /// A rope: `n` particles over `length` metres from `start` along `direction`, unstretched.
    Rope {
        /// Name shown in outputs (default `rope`).
        #[serde(default)]
        name: Option<String>,
        /// Particles (≥ 2).
        n: usize,
        /// Length at rest \[m\].
        length: f64,
        /// Total mass \[kg\].
        mass: f64,
        /// Position of the first particle \[m\].
        start: [f64; 3],
        /// Direction along the rope (normalised).
        direction: [f64; 3],
        /// \[N/m\] per segment.
        stiffness: f64,
        /// \[N·s/m\] per segment (default 0).
        #[serde(default)]
        damping: f64,
        /// `"first"`, `"last"`, `"both"` or `"none"` (default `"first"`).
        #[serde(default = "first")]
        pin: RopePin,
        /// Shared options.
        #[serde(flatten)]
        common: CommonSpec,
    },
    /// A rectangular cloth.
    Cloth {
        /// Name shown in outputs (default `cloth`).
        #[serde(default)]
        name: Option<String>,
        /// \[m\].
        width: f64,
        /// \[m\].
        height: f64,
        /// Particles along the width and the height (each ≥ 2).
        resolution: [usize; 2],
        /// Total mass \[kg\].
        mass: f64,
        /// Corner (0, 0) \[m\].
        origin: [f64; 3],
        /// Direction of the width (default +x).
        #[serde(default = "x_axis")]
        u_axis: [f64; 3],
        /// Direction of the height (default −y: hanging).
        #[serde(default = "down")]
        v_axis: [f64; 3],
        /// Grid-neighbour springs.
        structural: KindSpec,
        /// Diagonal springs (default none).
        #[serde(default)]
        shear: KindSpec,
        /// Every-second-neighbour springs (default none).
        #[serde(default)]
        bending: KindSpec,
        /// Pinned corners: `"top-left"`, `"top-right"`, `"bottom-left"`, `"bottom-right"` (row 0 is the
        /// top).
        #[serde(default)]
        pinned_corners: Vec<CornerSpec>,
        /// A pinned edge: `"top"`, `"bottom"`, `"left"` or `"right"`.
        #[serde(default)]
        pinned_edge: Option<EdgeSpec>,
        /// Shared options.
        #[serde(flatten)]
        common: CommonSpec,
    },
}

/// Options every spring body takes.
#[derive(Debug, Clone, Deserialize)]
pub struct CommonSpec {
    /// `"cholesky"` (default), `"mixed-cholesky"`, `"cg"` or `"lu"`.
    #[serde(default)]
    pub solver: SolverSpec,
    /// Distance kept from the colliders \[m\] (default 0.005).
    #[serde(default = "default_margin")]
    pub margin: f64,
    /// Extra air drag per particle \[N·s/m\] (default 0), added to the scene's `drag` forces.
    #[serde(default)]
    pub drag: f64,
    /// Horizontal swing of the pins: x(t) = x₀ + amplitude·sin(2π·frequency·t) (default none).
    #[serde(default)]
    pub pin_motion: Option<PinMotionSpec>,
}

/// A sinusoidal motion applied to every pin of a body.
#[derive(Debug, Clone, Copy, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PinMotionSpec {
    /// \[m\].
    pub amplitude: [f64; 3],
    /// \[Hz\] > 0.
    pub frequency: f64,
}

/// Stiffness and damping of a spring family as written.
#[derive(Debug, Clone, Copy, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct KindSpec {
    /// \[N/m\] ≥ 0.
    #[serde(default)]
    pub stiffness: f64,
    /// \[N·s/m\] ≥ 0.
    #[serde(default)]
    pub damping: f64,
}

/// Which rope ends are pinned.
#[derive(Debug, Clone, Copy, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "kebab-case")]
pub enum RopePin {
    /// The first particle.
    First,
    /// The last particle.
    Last,
    /// Both ends.
    Both,
    /// Neither.
    None,
}

/// A corner as written.
#[derive(Debug, Clone, Copy, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "kebab-case")]
pub enum CornerSpec {
    /// Row 0, column 0.
    TopLeft,
    /// Row 0, last column.
    TopRight,
    /// Last row, column 0.
    BottomLeft,
    /// Last row, last column.
    BottomRight,
}

/// An edge as written.
#[derive(Debug, Clone, Copy, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "kebab-case")]
pub enum EdgeSpec {
    /// Row 0.
    Top,
    /// Last row.
    Bottom,
    /// Column 0.
    Left,
    /// Last column.
    Right,
}

/// The linear solver as written.
#[derive(Debug, Clone, Copy, Default, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "kebab-case")]
pub enum SolverSpec {
    /// Sparse Cholesky.
    #[default]
    Cholesky,
    /// Block-Jacobi CG to a relative residual of 1e-6.
    Cg,
    /// Sparse LU.
    Lu,
    /// Sparse Cholesky factored in single precision, refined in double precision by CG preconditioned
    /// with that factor to a relative residual of [`MIXED_CHOLESKY_REL_TOL`].
    MixedCholesky,
}

/// The refinement tolerance of `"solver": "mixed-cholesky"`, the one `docs/cloth.md` measures (about three
/// refinement iterations a step): `scenes/cloth-corners.json` then ends 4.1e-11 m from `"cholesky"` after
/// 0.5 s (`studies/tests/cli/scene.rs`), the 64×64 bench cloth 18 µm after 1 s.
pub const MIXED_CHOLESKY_REL_TOL: f64 = 1e-10;

fn first() -> RopePin {
    RopePin::First
}
fn x_axis() -> [f64; 3] {
    [1.0, 0.0, 0.0]
}
fn down() -> [f64; 3] {
    [0.0, -1.0, 0.0]
}
fn default_margin() -> f64 {
    0.005
}

fn v3(a: [f64; 3]) -> Vec3 {
    Vec3::new(a[0], a[1], a[2])
}

/// One built spring body: its system, its stepper and the springs to draw.
#[derive(Debug)]
pub struct SpringBody {
    /// Its name.
    pub name: String,
    /// The spring system.
    pub system: SpringSystem,
    /// Its Baraff–Witkin stepper (the state).
    pub stepper: BaraffWitkin,
    /// The particle pairs worth drawing (a rope's segments, a cloth's structural springs).
    pub segments: Vec<(usize, usize)>,
}

impl SpringBody {
    /// Every particle's position at the stepper's time.
    pub fn positions(&self) -> Vec<Vec3> {
        let mut out = vec![Vec3::zeros(); self.system.n_particles()];
        self.system
            .positions_at(self.stepper.time(), self.stepper.positions(), &mut out);
        out
    }
}

/// The spring bodies of a scene, stepped together.
#[derive(Debug)]
pub struct SpringBodies {
    /// In scene order.
    pub bodies: Vec<SpringBody>,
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

    /// Advances every body by h.
    pub fn step(&mut self, h: f64) -> Result<(), Error> {
        for b in &mut self.bodies {
            b.stepper.step(&b.system, h)?;
        }
        Ok(())
    }

    /// Runs the bodies of `scene` to its `duration` at its `integrator.dt` (the last step shortened to land
    /// on it), calling `observe(t, bodies)` at t = 0 and after every step.
    pub fn run(scene: &Scene, mut observe: impl FnMut(f64, &SpringBodies)) -> Result<Self, Error> {
        let mut bodies = Self::from_scene(scene)?;
        let dt = scene.integrator.dt;
        let grid = stepwise_ode::FixedOptions::new(dt, scene.duration)
            .map_err(Error::Ode)?
            .grid(0.0);
        observe(0.0, &bodies);
        let mut t = 0.0;
        for i in 1..=grid.steps() {
            let t_next = grid.time(i);
            bodies.step(t_next - t)?;
            t = t_next;
            observe(t, &bodies);
        }
        Ok(bodies)
    }
}

/// The scene hook: validates `springs` by building it (cheap next to a run).
pub fn validate(scene: &Scene) -> Result<(), Error> {
    // Spring bodies have one integrator; another name would be silently ignored.
    if !scene.springs.is_empty() && scene.integrator.scheme != "linear-implicit-euler" {
        return Err(Error::invalid(
            "integrator.scheme",
            format!(
                "spring bodies are stepped by Baraff–Witkin's linear-implicit-euler, got '{}'",
                scene.integrator.scheme
            ),
        ));
    }
    SpringBodies::from_scene(scene).map(|_| ())
}
