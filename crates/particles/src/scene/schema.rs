//! The scene file's serde types: what a JSON scene may say, with every default (`docs/scenes.md`). Nothing
//! here checks a value; `build.rs` validates and builds.

use crate::emit::{Burst, Sample};
use crate::world::WorldOptions;
use serde::Deserialize;

/// The scene format version this crate reads.
pub const FORMAT_VERSION: u32 = 1;

/// A scene as written in JSON.
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Scene {
    /// Must be 1.
    pub format_version: u32,
    /// Seed of the scene's random numbers (emitters; unused by deterministic scenes).
    #[serde(default)]
    pub seed: u64,
    /// Simulated time \[s\].
    pub duration: f64,
    /// Scheme and steps.
    pub integrator: IntegratorSpec,
    /// Initial particles.
    #[serde(default)]
    pub particles: Vec<ParticleSpec>,
    /// Force fields.
    #[serde(default)]
    pub forces: Vec<ForceSpec>,
    /// Obstacles.
    #[serde(default)]
    pub colliders: Vec<ColliderSpec>,
    /// Resting-contact threshold \[m/s\] (default 1e-3).
    #[serde(default = "default_rest_speed")]
    pub rest_speed: f64,
    /// Particle sources.
    #[serde(default)]
    pub emitters: Vec<EmitterSpec>,
    /// Pool capacity and policy when full.
    #[serde(default)]
    pub pool: PoolSpec,
    /// Collisions between particles with radius > 0 (default off).
    #[serde(default)]
    pub particle_collisions: bool,
    /// Restitution and friction between particles (default e = 0.5, μ = 0).
    #[serde(default)]
    pub particle_material: Option<MaterialSpec>,
    /// The look (colour and size over age) of the top-level system.
    #[serde(default)]
    pub material: Option<VisualSpec>,
    /// Named particle systems, each with its own particles, emitters, pool and look; a scene with
    /// `systems` keeps none of those at the top level. Without it the top-level keys are one system,
    /// `"default"`.
    #[serde(default)]
    pub systems: Vec<SystemSpec>,
    /// How views show the scene (frames, trails, up axis, bounds).
    #[serde(default)]
    pub view: ViewSpec,
    /// Ropes and cloths integrated by Baraff–Witkin's implicit step (`crate::springs`, `docs/cloth.md`).
    #[serde(default)]
    pub springs: Vec<SpringBodySpec>,
    /// What loading validated, for the first run (`scene/build.rs`); compares equal always.
    #[serde(skip)]
    pub(crate) prebuilt: super::build::Prebuilt,
}

/// One entry of `systems`: a named set of similar particles sharing the scene's integrator, forces and
/// colliders.
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct SystemSpec {
    /// Unique, non-empty name.
    pub name: String,
    /// Seed of this system's generator (default: the scene's `seed` plus the system's index).
    #[serde(default)]
    pub seed: Option<u64>,
    /// Initial particles.
    #[serde(default)]
    pub particles: Vec<ParticleSpec>,
    /// Force fields felt by this system only, added to the scene's.
    #[serde(default)]
    pub forces: Vec<ForceSpec>,
    /// Particle sources.
    #[serde(default)]
    pub emitters: Vec<EmitterSpec>,
    /// Pool capacity and policy when full.
    #[serde(default)]
    pub pool: PoolSpec,
    /// Collisions between this system's particles with radius > 0 (default off).
    #[serde(default)]
    pub particle_collisions: bool,
    /// Restitution and friction between its particles.
    #[serde(default)]
    pub particle_material: Option<MaterialSpec>,
    /// Colour and size over age.
    #[serde(default)]
    pub material: Option<VisualSpec>,
}

/// `material`: a constant `{"color", "size"}` or keyframes `{"keys": [{"age", "color", "size"}, …]}`.
#[derive(Debug, Clone, Default, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct VisualSpec {
    /// `#rrggbb` (constant form).
    #[serde(default)]
    pub color: Option<String>,
    /// Drawn radius \[m\] (default: the particle's radius).
    #[serde(default)]
    pub size: Option<f64>,
    /// Keyframes over age, interpolated linearly.
    #[serde(default)]
    pub keys: Option<Vec<VisualKeySpec>>,
}

/// One keyframe of `material.keys`.
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct VisualKeySpec {
    /// Age \[s\] ≥ 0, increasing from key to key.
    pub age: f64,
    /// `#rrggbb`.
    pub color: String,
    /// Drawn radius \[m\] (in every key or in none: the particle's radius).
    #[serde(default)]
    pub size: Option<f64>,
}

/// `view`: how `stepwise scene run --out` draws the scene.
#[derive(Debug, Clone, Default, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ViewSpec {
    /// Frames, spread evenly over [0, duration] (default [`DEFAULT_FRAMES`]).
    #[serde(default)]
    pub frames: Option<usize>,
    /// Trail length \[s\] ≥ 0 (default [`DEFAULT_TRAIL`]).
    #[serde(default)]
    pub trail: Option<f64>,
    /// The vertical axis, `"x"`, `"y"` or `"z"` (default: the axis gravity acts along, else y).
    #[serde(default)]
    pub up: Option<AxisSpec>,
    /// Lower corner of the box shown \[m\] (with `max`; default: what the particles and obstacles span).
    #[serde(default)]
    pub min: Option<[f64; 3]>,
    /// Upper corner of the box shown \[m\].
    #[serde(default)]
    pub max: Option<[f64; 3]>,
}

/// A coordinate axis as written.
#[derive(Debug, Clone, Copy, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum AxisSpec {
    /// x.
    X,
    /// y.
    Y,
    /// z.
    Z,
}

/// Frames a view shows when neither the scene nor the command line says.
pub const DEFAULT_FRAMES: usize = 40;
/// Trail length \[s\] when the scene gives none.
pub const DEFAULT_TRAIL: f64 = 0.15;

/// `integrator.path`: which stepping path the systems take — `"auto"` (the default: the fused per-particle
/// path for every system it can run, the flat-vector path for the others), `"fused"` (every system on the
/// fused path, an error naming the reason if one cannot be) or `"flat"` (every system on the flat path).
#[derive(Debug, Clone, Copy, Default, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum PathSpec {
    /// Fused where eligible, flat elsewhere.
    #[default]
    Auto,
    /// Fused for every system, or an error.
    Fused,
    /// Flat for every system.
    Flat,
}

impl PathSpec {
    /// The name as written in JSON.
    pub fn name(self) -> &'static str {
        match self {
            PathSpec::Auto => "auto",
            PathSpec::Fused => "fused",
            PathSpec::Flat => "flat",
        }
    }
}

/// Pool capacity used when a scene with emitters gives none.
pub const DEFAULT_CAPACITY: usize = 10_000;

/// `pool`: `{capacity, when_full}`.
#[derive(Debug, Clone, Default, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct PoolSpec {
    /// Slots (default: the initial particles, plus [`DEFAULT_CAPACITY`] if the scene has emitters).
    #[serde(default)]
    pub capacity: Option<usize>,
    /// Policy when full (default drop-newest).
    #[serde(default)]
    pub when_full: WhenFullSpec,
}

/// `pool.when_full`: `"drop-newest"` or `"replace-oldest"`.
#[derive(Debug, Clone, Copy, Default, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "kebab-case")]
pub enum WhenFullSpec {
    /// The newborn is dropped.
    #[default]
    DropNewest,
    /// The oldest living particle makes room.
    ReplaceOldest,
}

/// `particle_material`: `{restitution, friction}`.
#[derive(Debug, Clone, Copy, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct MaterialSpec {
    /// e ∈ [0, 1] (default 0.5).
    #[serde(default = "half")]
    pub restitution: f64,
    /// μ ≥ 0 (default 0).
    #[serde(default)]
    pub friction: f64,
}

/// An emitter's `shape`, tagged by `type`.
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(tag = "type", rename_all = "kebab-case", deny_unknown_fields)]
pub enum EmitterShapeSpec {
    /// `{"type":"point","at":[..]}`.
    Point {
        /// \[m\].
        at: [f64; 3],
    },
    /// `{"type":"sphere","center":[..],"radius":r,"surface":false}`.
    Sphere {
        /// \[m\].
        center: [f64; 3],
        /// \[m\] > 0.
        radius: f64,
        /// On the surface only (default false: the volume).
        #[serde(default)]
        surface: bool,
    },
    /// `{"type":"box","min":[..],"max":[..]}`.
    Box {
        /// \[m\].
        min: [f64; 3],
        /// \[m\] ≥ min.
        max: [f64; 3],
    },
    /// `{"type":"cone","apex":[..],"axis":[..],"half_angle":a}`.
    Cone {
        /// \[m\].
        apex: [f64; 3],
        /// Direction (normalised on load).
        axis: [f64; 3],
        /// \[rad\] in [0, π].
        half_angle: f64,
    },
    /// `{"type":"disc","center":[..],"normal":[..],"radius":r}`.
    Disc {
        /// \[m\].
        center: [f64; 3],
        /// Normal (normalised on load).
        normal: [f64; 3],
        /// \[m\] > 0.
        radius: f64,
    },
}

/// One entry of `emitters`.
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct EmitterSpec {
    /// Where particles are born.
    pub shape: EmitterShapeSpec,
    /// Mean initial direction (default \[0, 1, 0\]; a cone uses its axis).
    #[serde(default = "up")]
    pub direction: [f64; 3],
    /// Half-angle of the direction spread \[rad\] (default 0).
    #[serde(default)]
    pub spread: f64,
    /// \[m/s\] (default 0).
    #[serde(default = "zero_sample")]
    pub speed: Sample,
    /// \[kg\] (default 1).
    #[serde(default = "one_sample")]
    pub mass: Sample,
    /// \[m\] (default 0).
    #[serde(default = "zero_sample")]
    pub radius: Sample,
    /// \[s\] (default: infinite).
    #[serde(default = "infinite_sample")]
    pub lifetime: Sample,
    /// Particles per second (default 0).
    #[serde(default)]
    pub rate: f64,
    /// Bursts.
    #[serde(default)]
    pub bursts: Vec<Burst>,
    /// Positions tried before a particle born inside an obstacle is dropped (default 16).
    #[serde(default = "default_max_tries")]
    pub max_tries: u32,
}

fn up() -> [f64; 3] {
    [0.0, 1.0, 0.0]
}

fn zero_sample() -> Sample {
    Sample::Const(0.0)
}

fn one_sample() -> Sample {
    Sample::Const(1.0)
}

fn infinite_sample() -> Sample {
    Sample::Const(f64::INFINITY)
}

fn default_max_tries() -> u32 {
    16
}

fn default_rest_speed() -> f64 {
    WorldOptions::default().rest_speed
}

/// `integrator`: `{scheme, dt, output_dt}`.
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct IntegratorSpec {
    /// Scheme name, as `stepwise list` shows it.
    pub scheme: String,
    /// Frame step \[s\].
    pub dt: f64,
    /// Trajectory output interval \[s\] (default: dt).
    #[serde(default)]
    pub output_dt: Option<f64>,
    /// Stepping path (default `"auto"`); see [`PathSpec`].
    #[serde(default)]
    pub path: Option<PathSpec>,
}

/// One entry of `particles`.
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ParticleSpec {
    /// \[m\].
    pub position: [f64; 3],
    /// \[m/s\] (default 0).
    #[serde(default)]
    pub velocity: [f64; 3],
    /// \[kg\] (default 1).
    #[serde(default = "one")]
    pub mass: f64,
    /// \[m\] (default 0).
    #[serde(default)]
    pub radius: f64,
    /// \[s\] (default: infinite).
    #[serde(default)]
    pub lifetime: Option<f64>,
}

fn one() -> f64 {
    1.0
}

/// Magnet falloff as written: `"inverse"`, `"inverse-square"` or `"linear"` (with `range`).
#[derive(Debug, Clone, Copy, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "kebab-case")]
pub enum FalloffSpec {
    /// 1/d.
    Inverse,
    /// 1/d².
    InverseSquare,
    /// 1 − d/range.
    Linear,
}

/// One entry of `forces`, tagged by `type`.
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(tag = "type", rename_all = "kebab-case", deny_unknown_fields)]
pub enum ForceSpec {
    /// `{"type":"gravity","g":[0,-9.81,0]}`.
    Gravity {
        /// \[m/s²\].
        g: [f64; 3],
    },
    /// `{"type":"drag","k":0.1,"wind":[1,0,0]}`.
    Drag {
        /// \[kg/s\].
        k: f64,
        /// \[m/s\] (default 0).
        #[serde(default)]
        wind: [f64; 3],
    },
    /// `{"type":"user-drag","point":[..],"stiffness":..,"damping":..}`.
    UserDrag {
        /// \[m\].
        point: [f64; 3],
        /// \[N/m\].
        stiffness: f64,
        /// \[kg/s\] (default 0).
        #[serde(default)]
        damping: f64,
    },
    /// `{"type":"vortex","center":[..],"axis":[..],"omega":..,"radius":..,"k":..}`.
    Vortex {
        /// \[m\].
        center: [f64; 3],
        /// Direction (normalised on load).
        axis: [f64; 3],
        /// \[rad/s\].
        omega: f64,
        /// Falloff radius \[m\].
        radius: f64,
        /// \[kg/s\].
        k: f64,
    },
    /// `{"type":"magnet","center":[..]|"collider":i,"strength":..,"falloff":"inverse-square","softening":..}`.
    Magnet {
        /// Point source \[m\] (exactly one of `center` and `collider`).
        #[serde(default)]
        center: Option<[f64; 3]>,
        /// Collider index.
        #[serde(default)]
        collider: Option<usize>,
        /// > 0 attracts, < 0 repels.
        strength: f64,
        /// Falloff law (default inverse-square).
        #[serde(default = "default_falloff")]
        falloff: FalloffSpec,
        /// Range of the linear falloff \[m\].
        #[serde(default)]
        range: Option<f64>,
        /// Softening \[m\] (default 0.01).
        #[serde(default = "default_softening")]
        softening: f64,
    },
}

fn default_falloff() -> FalloffSpec {
    FalloffSpec::InverseSquare
}

fn default_softening() -> f64 {
    0.01
}

/// One entry of `colliders`, tagged by `type`; every collider takes `restitution` (default 0.5) and
/// `friction` (default 0).
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(tag = "type", rename_all = "kebab-case", deny_unknown_fields)]
pub enum ColliderSpec {
    /// Plane through `origin` with `normal` (normalised on load).
    Plane {
        /// \[m\].
        origin: [f64; 3],
        /// Non-zero.
        normal: [f64; 3],
        /// e ∈ [0, 1].
        #[serde(default = "half")]
        restitution: f64,
        /// μ ≥ 0.
        #[serde(default)]
        friction: f64,
    },
    /// Solid sphere (or a container with `"inside": true`).
    Sphere {
        /// \[m\].
        center: [f64; 3],
        /// \[m\] > 0.
        radius: f64,
        /// Particles inside (a container).
        #[serde(default)]
        inside: bool,
        /// e ∈ [0, 1].
        #[serde(default = "half")]
        restitution: f64,
        /// μ ≥ 0.
        #[serde(default)]
        friction: f64,
    },
    /// Capsule around the segment c1–c2.
    Capsule {
        /// \[m\].
        c1: [f64; 3],
        /// \[m\].
        c2: [f64; 3],
        /// \[m\] > 0.
        radius: f64,
        /// e ∈ [0, 1].
        #[serde(default = "half")]
        restitution: f64,
        /// μ ≥ 0.
        #[serde(default)]
        friction: f64,
    },
    /// Axis-aligned box.
    Box {
        /// Lower corner \[m\].
        min: [f64; 3],
        /// Upper corner \[m\], each coordinate > min's.
        max: [f64; 3],
        /// e ∈ [0, 1].
        #[serde(default = "half")]
        restitution: f64,
        /// μ ≥ 0.
        #[serde(default)]
        friction: f64,
    },
}

fn half() -> f64 {
    0.5
}

// Spring bodies (`springs`, schema in `docs/cloth.md`).

/// One entry of `springs`, tagged by `type`.
#[derive(Debug, Clone, Deserialize, PartialEq)]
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
#[derive(Debug, Clone, Deserialize, PartialEq)]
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
#[derive(Debug, Clone, Copy, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct PinMotionSpec {
    /// \[m\].
    pub amplitude: [f64; 3],
    /// \[Hz\] > 0.
    pub frequency: f64,
}

/// Stiffness and damping of a spring family as written.
#[derive(Debug, Clone, Copy, Default, Deserialize, PartialEq)]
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
    /// with that factor to a relative residual of [`MIXED_CHOLESKY_REL_TOL`](crate::scene::MIXED_CHOLESKY_REL_TOL).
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
