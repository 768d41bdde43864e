//! JSON scenes (SI units): particles, forces, colliders and the integrator, parsed with errors that name the
//! JSON path, the line and the column. See `docs/scenes.md` for the schema with every default.

use crate::collider::Shape;
use crate::emit::{Burst, Emitter, EmitterShape, Sample, Schedule};
use crate::force::{Falloff, Force, MagnetSource};
use crate::fused::{FusedOptions, FusedWorld};
use crate::impulse::Material;
use crate::pool::{ParticleId, ParticleInit};
use crate::visual::{Rgb, VisualKey, VisualMaterial};
use crate::world::{
    Collider, CollisionRecord, ParticleView, WhenFull, World, WorldOptions, WorldStats,
};
use crate::{Error, Vec3};
use serde::Deserialize;
use stepwise_ode::Scheme;

/// The scene format version this crate reads.
pub const FORMAT_VERSION: u32 = 1;

/// A scene as written in JSON.
#[derive(Debug, Clone, Deserialize)]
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
    /// Ropes and cloths integrated by Baraff–Witkin's implicit step (`crate::cloth_scene`, `docs/cloth.md`).
    #[serde(default)]
    pub springs: Vec<crate::cloth_scene::SpringBodySpec>,
}

/// One entry of `systems`: a named set of similar particles sharing the scene's integrator, forces and
/// colliders.
#[derive(Debug, Clone, Deserialize)]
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
#[derive(Debug, Clone, Default, Deserialize)]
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
#[derive(Debug, Clone, Deserialize)]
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
#[derive(Debug, Clone, Default, Deserialize)]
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

/// The validated `view`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct View {
    /// Number of frames ≥ 1.
    pub frames: usize,
    /// Trail length \[s\].
    pub trail: f64,
    /// Index of the vertical axis (0 x, 1 y, 2 z).
    pub up: usize,
    /// The box shown, if the scene fixes it.
    pub bounds: Option<(Vec3, Vec3)>,
}

/// Colours of systems without a `material`, in system order (Okabe–Ito, colour-blind safe).
pub const SYSTEM_COLORS: [Rgb; 6] = [
    Rgb(0, 114, 178),
    Rgb(213, 94, 0),
    Rgb(0, 158, 115),
    Rgb(204, 121, 167),
    Rgb(230, 159, 0),
    Rgb(86, 180, 233),
];

/// A built particle system: its name, its simulation (pool, emitters, forces, the scene's colliders) on the
/// path it runs on, and its look.
pub struct System {
    /// Name (`"default"` for a scene without `systems`).
    pub name: String,
    /// The simulation, flat or fused; observers read it through [`ParticleView`].
    pub sim: Sim,
    /// Why the system runs on the flat path (`None` on the fused path).
    pub flat_reason: Option<String>,
    /// Colour and size over age.
    pub material: VisualMaterial,
}

impl System {
    /// The flat-path world, if the system runs on the flat path.
    pub fn world(&self) -> Option<&World> {
        self.sim.as_flat()
    }
}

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

/// The path a system runs on.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SimPath {
    /// [`World`]: one ODE over the flat state vector, for coupled systems too.
    Flat,
    /// [`FusedWorld`]: one pass per step over structure-of-arrays storage, local forces only.
    Fused,
}

impl SimPath {
    /// `"flat"` or `"fused"`.
    pub fn name(self) -> &'static str {
        match self {
            SimPath::Flat => "flat",
            SimPath::Fused => "fused",
        }
    }
}

/// A system's simulation on one of the two paths (both give the same trajectories for the same scheme).
pub enum Sim {
    /// The flat-vector path.
    Flat(Box<World>),
    /// The fused per-particle path.
    Fused(Box<FusedWorld>),
}

/// Evaluates `$e` with `$w` bound to the world (`&World` or `&FusedWorld`) inside the [`Sim`] `$sim`.
macro_rules! on_sim {
    ($sim:expr, $w:ident => $e:expr) => {
        match $sim {
            Sim::Flat(b) => {
                let $w: &World = b;
                $e
            }
            Sim::Fused(b) => {
                let $w: &FusedWorld = b;
                $e
            }
        }
    };
}

impl Sim {
    /// Which path this is.
    pub fn path(&self) -> SimPath {
        match self {
            Sim::Flat(_) => SimPath::Flat,
            Sim::Fused(_) => SimPath::Fused,
        }
    }

    /// One frame step of `h` ([`World::step`] or [`FusedWorld::step`]).
    pub fn step(&mut self, h: f64) -> Result<(), Error> {
        match self {
            Sim::Flat(w) => w.step(h),
            Sim::Fused(w) => w.step(h),
        }
    }

    /// Sets the clock (the scene driver lands each step on its frame time exactly).
    pub fn set_time(&mut self, t: f64) {
        match self {
            Sim::Flat(w) => w.t = t,
            Sim::Fused(w) => w.t = t,
        }
    }

    /// The frame step.
    pub fn dt(&self) -> f64 {
        on_sim!(self, w => w.dt())
    }

    /// The flat world, if on the flat path.
    pub fn as_flat(&self) -> Option<&World> {
        match self {
            Sim::Flat(w) => Some(w),
            Sim::Fused(_) => None,
        }
    }

    /// The fused world, if on the fused path.
    pub fn as_fused(&self) -> Option<&FusedWorld> {
        match self {
            Sim::Flat(_) => None,
            Sim::Fused(w) => Some(w),
        }
    }
}

impl ParticleView for Sim {
    fn time(&self) -> f64 {
        on_sim!(self, w => w.t)
    }
    fn slot_count(&self) -> usize {
        on_sim!(self, w => ParticleView::slot_count(w))
    }
    fn living(&self) -> usize {
        on_sim!(self, w => ParticleView::living(w))
    }
    fn is_alive(&self, slot: usize) -> bool {
        on_sim!(self, w => ParticleView::is_alive(w, slot))
    }
    fn id(&self, slot: usize) -> ParticleId {
        on_sim!(self, w => ParticleView::id(w, slot))
    }
    fn position(&self, slot: usize) -> Vec3 {
        on_sim!(self, w => ParticleView::position(w, slot))
    }
    fn velocity(&self, slot: usize) -> Vec3 {
        on_sim!(self, w => ParticleView::velocity(w, slot))
    }
    fn age(&self, slot: usize) -> f64 {
        on_sim!(self, w => ParticleView::age(w, slot))
    }
    fn radius(&self, slot: usize) -> f64 {
        on_sim!(self, w => ParticleView::radius(w, slot))
    }
    fn collisions(&self) -> &[CollisionRecord] {
        on_sim!(self, w => &w.collisions)
    }
    fn stats(&self) -> &WorldStats {
        on_sim!(self, w => &w.stats)
    }
    fn colliders(&self) -> &[Collider] {
        on_sim!(self, w => ParticleView::colliders(w))
    }
    fn state_hash(&self) -> u64 {
        on_sim!(self, w => ParticleView::state_hash(w))
    }
}

/// One system's view of the scene's top-level keys or of a `systems` entry.
struct SystemRef<'a> {
    /// JSON path prefix of its fields: `""` or `"systems[i]."`.
    prefix: String,
    name: &'a str,
    seed: u64,
    particles: &'a [ParticleSpec],
    forces: &'a [ForceSpec],
    emitters: &'a [EmitterSpec],
    pool: &'a PoolSpec,
    particle_collisions: bool,
    particle_material: Option<MaterialSpec>,
    material: Option<&'a VisualSpec>,
}

/// Pool capacity used when a scene with emitters gives none.
pub const DEFAULT_CAPACITY: usize = 10_000;

/// `pool`: `{capacity, when_full}`.
#[derive(Debug, Clone, Default, Deserialize)]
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
#[derive(Debug, Clone, Copy, Deserialize)]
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
#[derive(Debug, Clone, Deserialize)]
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
#[derive(Debug, Clone, Deserialize)]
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

impl EmitterSpec {
    /// The validated emitter; `path` is its JSON path.
    fn build(&self, path: &str) -> Result<Emitter, Error> {
        let shape = match self.shape {
            EmitterShapeSpec::Point { at } => EmitterShape::Point { at: vec(at) },
            EmitterShapeSpec::Sphere {
                center,
                radius,
                surface,
            } => EmitterShape::Sphere {
                center: vec(center),
                radius,
                surface,
            },
            EmitterShapeSpec::Box { min, max } => EmitterShape::Box {
                min: vec(min),
                max: vec(max),
            },
            EmitterShapeSpec::Cone {
                apex,
                axis,
                half_angle,
            } => EmitterShape::Cone {
                apex: vec(apex),
                axis: vec(axis),
                half_angle,
            },
            EmitterShapeSpec::Disc {
                center,
                normal,
                radius,
            } => EmitterShape::Disc {
                center: vec(center),
                normal: vec(normal),
                radius,
            },
        };
        Emitter {
            shape,
            direction: vec(self.direction),
            spread: self.spread,
            speed: self.speed,
            mass: self.mass,
            radius: self.radius,
            lifetime: self.lifetime,
            schedule: Schedule::new(self.rate, self.bursts.clone(), path)?,
            max_tries: self.max_tries,
        }
        .validated(path)
    }
}

fn default_rest_speed() -> f64 {
    WorldOptions::default().rest_speed
}

/// `integrator`: `{scheme, dt, output_dt}`.
#[derive(Debug, Clone, Deserialize)]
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
#[derive(Debug, Clone, Deserialize)]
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
#[derive(Debug, Clone, Deserialize)]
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
#[derive(Debug, Clone, Deserialize)]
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

fn vec(a: [f64; 3]) -> Vec3 {
    Vec3::new(a[0], a[1], a[2])
}

fn finite3(field: &str, a: [f64; 3]) -> Result<Vec3, Error> {
    if a.iter().all(|x| x.is_finite()) {
        Ok(vec(a))
    } else {
        Err(Error::invalid(
            field,
            format!("must be three finite numbers, got {a:?}"),
        ))
    }
}

fn positive(field: &str, x: f64, unit: &str) -> Result<f64, Error> {
    if x.is_finite() && x > 0.0 {
        Ok(x)
    } else {
        Err(Error::invalid(
            field,
            format!("must be a positive number of {unit}, got {x}"),
        ))
    }
}

fn non_negative(field: &str, x: f64) -> Result<f64, Error> {
    if x.is_finite() && x >= 0.0 {
        Ok(x)
    } else {
        Err(Error::invalid(
            field,
            format!("must be a finite number ≥ 0, got {x}"),
        ))
    }
}

fn unit(field: &str, a: [f64; 3]) -> Result<Vec3, Error> {
    let v = finite3(field, a)?;
    let n = v.norm();
    if n > 0.0 {
        Ok(v / n)
    } else {
        Err(Error::invalid(field, "must be a non-zero vector"))
    }
}

fn material(path: &str, restitution: f64, friction: f64) -> Result<Material, Error> {
    if !(0.0..=1.0).contains(&restitution) {
        return Err(Error::invalid(
            format!("{path}.restitution"),
            format!("must lie in [0, 1] (0 plastic, 1 elastic), got {restitution}"),
        ));
    }
    Ok(Material {
        restitution,
        friction: non_negative(&format!("{path}.friction"), friction)?,
    })
}

impl Scene {
    /// Parses a scene; `file` names the source in errors.
    pub fn from_json(text: &str, file: &str) -> Result<Scene, Error> {
        Scene::from_json_with_path(text, file, None)
    }

    /// Parses a scene whose `integrator.path` is replaced by `path` when it is `Some` (a command line's
    /// `--path`), before validation: the file's own setting is then neither used nor checked, so a file
    /// that asks for `"fused"` where a system cannot take it still loads with `Some(PathSpec::Flat)`. The
    /// replacement itself is checked when the systems are built ([`Scene::build_systems`]), where the
    /// caller can say that it came from its override rather than from the file.
    pub fn from_json_with_path(
        text: &str,
        file: &str,
        path: Option<PathSpec>,
    ) -> Result<Scene, Error> {
        let de = &mut serde_json::Deserializer::from_str(text);
        let mut scene: Scene = serde_path_to_error::deserialize(de).map_err(|e| {
            let path = match e.path().to_string() {
                // serde_path_to_error's "?" is a value it never reached (the text ended or broke first).
                p if p == "?" || p == "." => "(top level)".to_string(),
                p => p,
            };
            let inner = e.into_inner();
            // serde_json ends its message with the position, which the error already carries.
            let full = inner.to_string();
            let suffix = format!(" at line {} column {}", inner.line(), inner.column());
            let what = full.strip_suffix(&suffix).unwrap_or(&full).to_string();
            Error::Parse {
                file: file.to_string(),
                line: inner.line().max(1),
                // serde_json reports column 0 right after a newline (at the end of a truncated file).
                column: inner.column().max(1),
                path,
                what,
            }
        })?;
        if path.is_some() {
            scene.integrator.path = path;
        }
        scene.validate(path.is_none()).map_err(|e| match e {
            // Point a value error at the value itself, as a parse error would be.
            Error::InvalidInput { field, what } => {
                let (line, column) = locate(text, &field);
                Error::Parse {
                    file: file.to_string(),
                    line,
                    column,
                    path: field,
                    what,
                }
            }
            other => other,
        })?;
        Ok(scene)
    }

    /// Reads and parses a scene file.
    pub fn from_file(path: &std::path::Path) -> Result<Scene, Error> {
        Scene::from_file_with_path(path, None)
    }

    /// Reads and parses a scene file, replacing its `integrator.path` by `stepping` when it is `Some`
    /// (see [`Scene::from_json_with_path`]).
    pub fn from_file_with_path(
        path: &std::path::Path,
        stepping: Option<PathSpec>,
    ) -> Result<Scene, Error> {
        let text = std::fs::read_to_string(path).map_err(|e| {
            Error::invalid(
                path.display().to_string(),
                format!("cannot read the scene: {e}"),
            )
        })?;
        Scene::from_json_with_path(&text, &path.display().to_string(), stepping)
    }

    /// Validates every field; with `check_path`, a `"fused"` `integrator.path` must be one every system can
    /// take (off when the path came from an override instead of the file: see
    /// [`Scene::from_json_with_path`]).
    fn validate(&self, check_path: bool) -> Result<(), Error> {
        if self.format_version != FORMAT_VERSION {
            return Err(Error::invalid(
                "format_version",
                format!(
                    "this version reads format {FORMAT_VERSION}, got {}",
                    self.format_version
                ),
            ));
        }
        non_negative("duration", self.duration)?;
        self.view()?;
        let (scheme, _, forces, colliders) = self.common_parts()?;
        crate::cloth_scene::validate(self)?;
        for r in self.system_refs()? {
            self.system_parts(&r, &scheme, &forces, &colliders)?;
        }
        if check_path && self.path() == PathSpec::Fused {
            // A scene that asks for the fused path must be able to take it (this builds every system).
            self.build_systems_on(PathSpec::Fused)?;
        }
        Ok(())
    }

    /// The validated `view` settings.
    pub fn view(&self) -> Result<View, Error> {
        let v = &self.view;
        let frames = match v.frames {
            Some(0) => return Err(Error::invalid("view.frames", "must be at least 1")),
            Some(n) => n,
            None => DEFAULT_FRAMES,
        };
        let trail = match v.trail {
            Some(t) => non_negative("view.trail", t)?,
            None => DEFAULT_TRAIL,
        };
        let up = match v.up {
            Some(AxisSpec::X) => 0,
            Some(AxisSpec::Y) => 1,
            Some(AxisSpec::Z) => 2,
            // Up is against the strongest gravity component.
            None => self
                .forces
                .iter()
                .find_map(|f| match f {
                    ForceSpec::Gravity { g } => (0..3)
                        .filter(|&k| g[k] != 0.0)
                        .max_by(|&a, &b| g[a].abs().total_cmp(&g[b].abs())),
                    _ => None,
                })
                .unwrap_or(1),
        };
        let bounds = match (v.min, v.max) {
            (None, None) => None,
            (Some(lo), Some(hi)) => {
                let (lo, hi) = (finite3("view.min", lo)?, finite3("view.max", hi)?);
                if (0..3).any(|k| hi[k] <= lo[k]) {
                    return Err(Error::invalid(
                        "view.max",
                        "must exceed view.min in every coordinate",
                    ));
                }
                Some((lo, hi))
            }
            (Some(_), None) => {
                return Err(Error::invalid("view", "`min` needs `max`"));
            }
            (None, Some(_)) => {
                return Err(Error::invalid("view", "`max` needs `min`"));
            }
        };
        Ok(View {
            frames,
            trail,
            up,
            bounds,
        })
    }

    /// The systems as written: the `systems` entries, or the top-level keys as one system `"default"`.
    fn system_refs(&self) -> Result<Vec<SystemRef<'_>>, Error> {
        if self.systems.is_empty() {
            return Ok(vec![SystemRef {
                prefix: String::new(),
                name: "default",
                seed: self.seed,
                particles: &self.particles,
                forces: &[],
                emitters: &self.emitters,
                pool: &self.pool,
                particle_collisions: self.particle_collisions,
                particle_material: self.particle_material,
                material: self.material.as_ref(),
            }]);
        }
        let stray = [
            ("particles", !self.particles.is_empty()),
            ("emitters", !self.emitters.is_empty()),
            (
                "pool",
                self.pool.capacity.is_some() || self.pool.when_full != WhenFullSpec::default(),
            ),
            ("particle_collisions", self.particle_collisions),
            ("particle_material", self.particle_material.is_some()),
            ("material", self.material.is_some()),
        ];
        if let Some((key, _)) = stray.iter().find(|(_, present)| *present) {
            return Err(Error::invalid(
                *key,
                format!(
                    "a scene with `systems` takes `{key}` inside each system, not at the top level"
                ),
            ));
        }
        let mut refs = Vec::with_capacity(self.systems.len());
        for (i, sys) in self.systems.iter().enumerate() {
            let path = format!("systems[{i}].name");
            if sys.name.trim().is_empty() {
                return Err(Error::invalid(path, "must be a non-empty name"));
            }
            if let Some(j) = self.systems[..i].iter().position(|o| o.name == sys.name) {
                return Err(Error::invalid(
                    path,
                    format!("'{}' is already the name of systems[{j}]", sys.name),
                ));
            }
            refs.push(SystemRef {
                prefix: format!("systems[{i}]."),
                name: &sys.name,
                seed: sys.seed.unwrap_or(self.seed.wrapping_add(i as u64)),
                particles: &sys.particles,
                forces: &sys.forces,
                emitters: &sys.emitters,
                pool: &sys.pool,
                particle_collisions: sys.particle_collisions,
                particle_material: sys.particle_material,
                material: sys.material.as_ref(),
            });
        }
        Ok(refs)
    }

    /// The validated parts of one system: particles, its forces (the scene's then its own), emitters,
    /// capacity, policy, particle material (if its particles collide) and look.
    #[allow(clippy::type_complexity)]
    fn system_parts(
        &self,
        r: &SystemRef<'_>,
        scheme: &Scheme,
        scene_forces: &[Force],
        colliders: &[Collider],
    ) -> Result<
        (
            Vec<ParticleInit>,
            Vec<Force>,
            Vec<Emitter>,
            usize,
            WhenFull,
            Option<Material>,
            VisualMaterial,
        ),
        Error,
    > {
        let pre = &r.prefix;
        let mut particles = Vec::with_capacity(r.particles.len());
        for (i, p) in r.particles.iter().enumerate() {
            let at = |f: &str| format!("{pre}particles[{i}].{f}");
            particles.push(ParticleInit {
                position: finite3(&at("position"), p.position)?,
                velocity: finite3(&at("velocity"), p.velocity)?,
                mass: positive(&at("mass"), p.mass, "kilograms")?,
                radius: non_negative(&at("radius"), p.radius)?,
                lifetime: match p.lifetime {
                    Some(l) => positive(&at("lifetime"), l, "seconds")?,
                    None => f64::INFINITY,
                },
            });
        }
        for (i, p) in particles.iter().enumerate() {
            for (k, c) in colliders.iter().enumerate() {
                let d = c.shape.contact(&p.position).distance - p.radius;
                // Touching is fine (a ball set down on the floor); starting inside cannot be resolved by an
                // impact, because no approach was ever seen.
                if d < -1e-9 * (1.0 + p.position.norm()) {
                    return Err(Error::invalid(
                        format!("{pre}particles[{i}].position"),
                        format!(
                            "starts inside colliders[{k}] (signed distance {d:e} m, radius included)"
                        ),
                    ));
                }
            }
        }
        let own = build_forces(r.forces, pre, colliders.len())?;
        if scheme.family() == stepwise_ode::schemes::Family::Verlet {
            let bad = scene_forces
                .iter()
                .position(Force::velocity_dependent)
                .map(|i| format!("forces[{i}]"))
                .or_else(|| {
                    own.iter()
                        .position(Force::velocity_dependent)
                        .map(|i| format!("{pre}forces[{i}]"))
                });
            if let Some(path) = bad {
                return Err(Error::invalid(
                    path,
                    format!(
                        "depends on velocity, which integrator.scheme {} cannot integrate (the Verlet family needs \
                         a(t, p)); use a Runge-Kutta scheme such as rk4",
                        scheme.name()
                    ),
                ));
            }
        }
        let mut forces = scene_forces.to_vec();
        forces.extend(own);
        let emitters = r
            .emitters
            .iter()
            .enumerate()
            .map(|(i, e)| e.build(&format!("{pre}emitters[{i}]")))
            .collect::<Result<Vec<_>, _>>()?;
        let capacity = match r.pool.capacity {
            Some(c) if c < r.particles.len() => {
                return Err(Error::invalid(
                    format!("{pre}pool.capacity"),
                    format!(
                        "must hold the {} initial particles, got {c}",
                        r.particles.len()
                    ),
                ));
            }
            Some(c) => c,
            None if emitters.is_empty() => r.particles.len(),
            None => r.particles.len() + DEFAULT_CAPACITY,
        };
        let when_full = match r.pool.when_full {
            WhenFullSpec::DropNewest => WhenFull::DropNewest,
            WhenFullSpec::ReplaceOldest => WhenFull::ReplaceOldest,
        };
        let m = r.particle_material.unwrap_or(MaterialSpec {
            restitution: 0.5,
            friction: 0.0,
        });
        let pair = material(
            &format!("{pre}particle_material"),
            m.restitution,
            m.friction,
        )?;
        let index = self
            .systems
            .iter()
            .position(|s| s.name == r.name)
            .unwrap_or(0);
        let look = visual(r.material, &format!("{pre}material"), index)?;
        Ok((
            particles,
            forces,
            emitters,
            capacity,
            when_full,
            r.particle_collisions.then_some(pair),
            look,
        ))
    }

    /// The scheme, options, the scene's forces and the colliders, validated.
    fn common_parts(&self) -> Result<(Scheme, WorldOptions, Vec<Force>, Vec<Collider>), Error> {
        let scheme = Scheme::by_name(&self.integrator.scheme).map_err(|e| match e {
            stepwise_ode::Error::InvalidInput { what, .. } => {
                Error::invalid("integrator.scheme", what)
            }
            other => Error::Ode(other),
        })?;
        let dt = positive("integrator.dt", self.integrator.dt, "seconds")?;
        if let Some(o) = self.integrator.output_dt {
            positive("integrator.output_dt", o, "seconds")?;
        }
        let options = WorldOptions {
            dt,
            rest_speed: non_negative("rest_speed", self.rest_speed)?,
            ..WorldOptions::default()
        };
        let mut colliders = Vec::with_capacity(self.colliders.len());
        for (i, c) in self.colliders.iter().enumerate() {
            let path = format!("colliders[{i}]");
            let at = |f: &str| format!("{path}.{f}");
            colliders.push(match *c {
                ColliderSpec::Plane {
                    origin,
                    normal,
                    restitution,
                    friction,
                } => Collider {
                    shape: Shape::Plane {
                        origin: finite3(&at("origin"), origin)?,
                        normal: unit(&at("normal"), normal)?,
                    },
                    material: material(&path, restitution, friction)?,
                },
                ColliderSpec::Sphere {
                    center,
                    radius,
                    inside,
                    restitution,
                    friction,
                } => {
                    let center = finite3(&at("center"), center)?;
                    let radius = positive(&at("radius"), radius, "metres")?;
                    Collider {
                        shape: if inside {
                            Shape::SphereInside { center, radius }
                        } else {
                            Shape::Sphere { center, radius }
                        },
                        material: material(&path, restitution, friction)?,
                    }
                }
                ColliderSpec::Capsule {
                    c1,
                    c2,
                    radius,
                    restitution,
                    friction,
                } => Collider {
                    shape: Shape::Capsule {
                        c1: finite3(&at("c1"), c1)?,
                        c2: finite3(&at("c2"), c2)?,
                        radius: positive(&at("radius"), radius, "metres")?,
                    },
                    material: material(&path, restitution, friction)?,
                },
                ColliderSpec::Box {
                    min,
                    max,
                    restitution,
                    friction,
                } => {
                    let (lo, hi) = (finite3(&at("min"), min)?, finite3(&at("max"), max)?);
                    if (0..3).any(|k| hi[k] <= lo[k]) {
                        return Err(Error::invalid(
                            at("max"),
                            format!(
                                "must exceed min in every coordinate, got min {min:?}, max {max:?}"
                            ),
                        ));
                    }
                    Collider {
                        shape: Shape::Box { min: lo, max: hi },
                        material: material(&path, restitution, friction)?,
                    }
                }
            });
        }
        let forces = build_forces(&self.forces, "", colliders.len())?;
        Ok((scheme, options, forces, colliders))
    }

    /// Every system's flat world at t = 0 with its particles and emitters, its JSON path prefix, name and
    /// look (allocates).
    fn flat_systems(&self) -> Result<Vec<(String, String, World, VisualMaterial)>, Error> {
        let (scheme, options, forces, colliders) = self.common_parts()?;
        let mut systems = Vec::new();
        for r in self.system_refs()? {
            let (particles, forces, emitters, capacity, when_full, pair, look) =
                self.system_parts(&r, &scheme, &forces, &colliders)?;
            let mut world =
                World::new(scheme.clone(), options, capacity, forces, colliders.clone())?;
            for p in &particles {
                world.spawn(p);
            }
            world.set_emitters(emitters, r.seed, when_full);
            world.set_particle_collisions(pair);
            systems.push((r.prefix, r.name.to_string(), world, look));
        }
        Ok(systems)
    }

    /// The path `integrator.path` asks for (default auto).
    pub fn path(&self) -> PathSpec {
        self.integrator.path.unwrap_or_default()
    }

    /// Builds every system at t = 0 with its particles and emitters, on the path `integrator.path` asks for
    /// (allocates).
    pub fn build_systems(&self) -> Result<Vec<System>, Error> {
        self.build_systems_on(self.path())
    }

    /// Builds every system at t = 0 on `path`: with auto, each system whose world the fused path takes (no
    /// particle collisions, a kick–drift splitting or explicit Runge–Kutta scheme, at most
    /// [`crate::fused::MAX_COLLIDERS`] colliders) runs fused and the others flat; with fused, a system it
    /// cannot take is an error at `integrator.path` saying why.
    pub fn build_systems_on(&self, path: PathSpec) -> Result<Vec<System>, Error> {
        let flat = self.flat_systems()?;
        let named = !self.systems.is_empty();
        let mut systems = Vec::with_capacity(flat.len());
        for (prefix, name, world, look) in flat {
            let (sim, flat_reason) = match path {
                PathSpec::Flat => (
                    Sim::Flat(Box::new(world)),
                    Some("the flat path was asked for".into()),
                ),
                PathSpec::Auto | PathSpec::Fused => match fused_of(&world, &prefix) {
                    Ok(f) => (Sim::Fused(Box::new(f)), None),
                    Err(why) if path == PathSpec::Auto => (Sim::Flat(Box::new(world)), Some(why)),
                    Err(why) => {
                        let who = if named {
                            format!("system '{name}' ({})", prefix.trim_end_matches('.'))
                        } else {
                            "this scene".to_string()
                        };
                        return Err(Error::invalid(
                            "integrator.path",
                            format!(
                                "\"fused\" cannot run {who}: {why}; use \"auto\" (fused where it can, flat \
                                 elsewhere) or \"flat\""
                            ),
                        ));
                    }
                },
            };
            systems.push(System {
                name,
                sim,
                flat_reason,
                material: look,
            });
        }
        Ok(systems)
    }

    /// Builds the flat world of the first system at t = 0 (all of a scene without `systems`) (allocates).
    pub fn build(&self) -> Result<World, Error> {
        let mut systems = self.flat_systems()?;
        Ok(systems.swap_remove(0).2)
    }

    /// Runs the scene on the flat path to `duration` (the last step shortened to land on it), calling
    /// `sample(world)` at t = 0 and at every output instant, once per system in scene order. The results
    /// are those of [`Scene::run_systems`] on either path (to the bit for fused pools below 16 384 slots,
    /// whose passes are not split into tasks; to rounding above).
    pub fn run(&self, mut sample: impl FnMut(&World)) -> Result<SceneResult, Error> {
        self.run_systems_on(PathSpec::Flat, |systems, output| {
            if output {
                for w in systems.iter().filter_map(System::world) {
                    sample(w);
                }
            }
        })
    }

    /// Runs the scene to `duration` on the path `integrator.path` asks for, every system in step, calling
    /// `observe(systems, output)` at t = 0 and after every frame step; `output` says whether this is an
    /// output instant (`integrator.output_dt`).
    pub fn run_systems(&self, observe: impl FnMut(&[System], bool)) -> Result<SceneResult, Error> {
        self.run_systems_on(self.path(), observe)
    }

    /// [`Scene::run_systems`] on `path` (see [`Scene::build_systems_on`]).
    pub fn run_systems_on(
        &self,
        path: PathSpec,
        mut observe: impl FnMut(&[System], bool),
    ) -> Result<SceneResult, Error> {
        let mut systems = self.build_systems_on(path)?;
        let dt = systems[0].sim.dt();
        let out_dt = self.integrator.output_dt.unwrap_or(dt);
        let grid = stepwise_ode::FixedOptions::new(dt, self.duration)
            .map_err(Error::Ode)?
            .grid(0.0);
        let n = grid.steps();
        observe(&systems, true);
        let mut next_out = out_dt;
        for i in 1..=n {
            let t_next = grid.time(i);
            for s in &mut systems {
                s.sim.step(t_next - s.sim.time())?;
                s.sim.set_time(t_next);
            }
            // Output at the first frame at or after each output instant (to rounding).
            let output = t_next >= next_out * (1.0 - 1e-9) || i == n;
            if output {
                while next_out <= t_next * (1.0 + 1e-9) {
                    next_out += out_dt;
                }
            }
            observe(&systems, output);
        }
        Ok(SceneResult::of(&systems))
    }
}

/// Threads of a fused world with `capacity` slots: one below the size where a pass forks (a pool of idle
/// threads would cost without helping), else the machine's.
fn fused_options(capacity: usize) -> FusedOptions {
    let o = FusedOptions::default();
    if capacity < o.parallel_threshold {
        FusedOptions::serial()
    } else {
        o
    }
}

/// `world` (before its first step) on the fused path, or why it must stay flat; `prefix` is its JSON path
/// prefix (`""` or `"systems[i]."`).
fn fused_of(world: &World, prefix: &str) -> Result<FusedWorld, String> {
    if world.particle_material().is_some() {
        return Err(format!(
            "{prefix}particle_collisions is on, which couples its particles (only the flat path integrates \
             particle-particle impacts)"
        ));
    }
    world
        .to_fused(fused_options(world.pool.capacity()))
        .map_err(|e| match e {
            // The caller says what to use instead.
            Error::InvalidInput { field, what } => {
                format!("{field}: {}", what.trim_end_matches("; use the flat path"))
            }
            other => other.to_string(),
        })
}

/// The forces of `specs`, validated; `prefix` is their JSON path prefix (`""` or `"systems[i]."`).
fn build_forces(
    specs: &[ForceSpec],
    prefix: &str,
    n_colliders: usize,
) -> Result<Vec<Force>, Error> {
    let mut forces = Vec::with_capacity(specs.len());
    for (i, f) in specs.iter().enumerate() {
        let at = |x: &str| format!("{prefix}forces[{i}].{x}");
        forces.push(match *f {
            ForceSpec::Gravity { g } => Force::Gravity {
                g: finite3(&at("g"), g)?,
            },
            ForceSpec::Drag { k, wind } => Force::LinearDrag {
                k: non_negative(&at("k"), k)?,
                wind: finite3(&at("wind"), wind)?,
            },
            ForceSpec::UserDrag {
                point,
                stiffness,
                damping,
            } => Force::UserDrag {
                point: finite3(&at("point"), point)?,
                stiffness: non_negative(&at("stiffness"), stiffness)?,
                damping: non_negative(&at("damping"), damping)?,
            },
            ForceSpec::Vortex {
                center,
                axis,
                omega,
                radius,
                k,
            } => Force::Vortex {
                center: finite3(&at("center"), center)?,
                axis: unit(&at("axis"), axis)?,
                omega: if omega.is_finite() {
                    omega
                } else {
                    return Err(Error::invalid(at("omega"), "must be finite"));
                },
                radius: positive(&at("radius"), radius, "metres")?,
                k: non_negative(&at("k"), k)?,
            },
            ForceSpec::Magnet {
                center,
                collider,
                strength,
                falloff,
                range,
                softening,
            } => {
                let source = match (center, collider) {
                    (Some(c), None) => MagnetSource::Point(finite3(&at("center"), c)?),
                    (None, Some(k)) if k < n_colliders => MagnetSource::Collider(k),
                    (None, Some(k)) => {
                        return Err(Error::invalid(
                            at("collider"),
                            format!("no collider with index {k} (the scene has {n_colliders})"),
                        ));
                    }
                    _ => {
                        return Err(Error::invalid(
                            format!("{prefix}forces[{i}]"),
                            "a magnet needs exactly one of `center` and `collider`",
                        ));
                    }
                };
                let falloff = match falloff {
                    FalloffSpec::Inverse => Falloff::Inverse,
                    FalloffSpec::InverseSquare => Falloff::InverseSquare,
                    FalloffSpec::Linear => Falloff::Linear {
                        range: positive(&at("range"), range.unwrap_or(f64::NAN), "metres")?,
                    },
                };
                if !strength.is_finite() {
                    return Err(Error::invalid(at("strength"), "must be finite"));
                }
                Force::Magnet {
                    source,
                    strength,
                    falloff,
                    softening: non_negative(&at("softening"), softening)?,
                }
            }
        });
    }
    Ok(forces)
}

/// A system's look from its `material` (at `path`), or the palette colour of system `index` at the
/// particles' own radius.
fn visual(spec: Option<&VisualSpec>, path: &str, index: usize) -> Result<VisualMaterial, Error> {
    let Some(v) = spec else {
        return Ok(VisualMaterial::constant(
            SYSTEM_COLORS[index % SYSTEM_COLORS.len()],
            None,
        ));
    };
    let color = |field: String, c: &str| {
        Rgb::parse(c).ok_or_else(|| {
            Error::invalid(field, format!("must be a colour \"#rrggbb\", got \"{c}\""))
        })
    };
    match (&v.keys, &v.color) {
        (Some(_), _) if v.color.is_some() || v.size.is_some() => Err(Error::invalid(
            path,
            "give either `keys` or `color` and `size`, not both",
        )),
        (Some(keys), _) => {
            let keys = keys
                .iter()
                .enumerate()
                .map(|(i, k)| {
                    Ok(VisualKey {
                        age: k.age,
                        color: color(format!("{path}.keys[{i}].color"), &k.color)?,
                        size: k.size,
                    })
                })
                .collect::<Result<Vec<_>, Error>>()?;
            VisualMaterial::new(keys, &format!("{path}.keys"))
        }
        (None, Some(c)) => {
            let c = color(format!("{path}.color"), c)?;
            VisualMaterial::new(
                vec![VisualKey {
                    age: 0.0,
                    color: c,
                    size: v.size,
                }],
                path,
            )
            .map_err(|e| match e {
                // A constant look has one key: name its own field.
                Error::InvalidInput { what, .. } => Error::invalid(format!("{path}.size"), what),
                other => other,
            })
        }
        (None, None) => Err(Error::invalid(
            path,
            "needs `color` (and optionally `size`) or `keys`",
        )),
    }
}

/// A particle's final state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ParticleState {
    /// Unique id (within its system).
    pub id: ParticleId,
    /// The system's index in the scene.
    pub system: usize,
    /// \[m\].
    pub position: Vec3,
    /// \[m/s\].
    pub velocity: Vec3,
    /// \[s\].
    pub age: f64,
}

/// One system's share of a run.
#[derive(Debug, Clone, PartialEq)]
pub struct SystemSummary {
    /// Name.
    pub name: String,
    /// The path it ran on.
    pub path: SimPath,
    /// Why it ran on the flat path (`None` on the fused path).
    pub flat_reason: Option<String>,
    /// Its world's counters.
    pub stats: WorldStats,
    /// Its world's [`World::state_hash`].
    pub hash: u64,
    /// Living particles at the end.
    pub living: usize,
}

/// What a scene run produced.
#[derive(Debug, Clone, PartialEq)]
pub struct SceneResult {
    /// The final time: exactly `duration` (the last step is shortened to land on it).
    pub t: f64,
    /// Frame steps.
    pub steps: u64,
    /// Every impact of every system, in time order (systems in scene order at equal times).
    pub collisions: Vec<CollisionRecord>,
    /// The system index of each entry of `collisions`.
    pub collision_systems: Vec<usize>,
    /// The living particles at the end, system by system.
    pub particles: Vec<ParticleState>,
    /// With one system its [`World::state_hash`]; with several, FNV-1a over their hashes in order.
    pub hash: u64,
    /// The work and emission counters summed over the systems (`steps` is the common frame count).
    pub stats: WorldStats,
    /// Per system, in scene order.
    pub systems: Vec<SystemSummary>,
}

impl SceneResult {
    fn of(systems: &[System]) -> Self {
        let mut tagged: Vec<(usize, CollisionRecord)> = systems
            .iter()
            .enumerate()
            .flat_map(|(k, s)| s.sim.collisions().iter().map(move |c| (k, *c)))
            .collect();
        // Stable: equal times keep system order.
        tagged.sort_by(|a, b| a.1.t.total_cmp(&b.1.t));
        let mut stats = WorldStats::default();
        for s in systems {
            let w = s.sim.stats();
            stats.steps = stats.steps.max(w.steps);
            stats.substeps += w.substeps;
            stats.collisions += w.collisions;
            stats.rhs_evals += w.rhs_evals;
            stats.pair_tests += w.pair_tests;
            stats.emitted += w.emitted;
            stats.dropped_inside += w.dropped_inside;
            stats.dropped_full += w.dropped_full;
            stats.replaced += w.replaced;
            stats.pair_collisions += w.pair_collisions;
        }
        let hash = match systems {
            [one] => one.sim.state_hash(),
            many => {
                let mut h: u64 = 0xcbf2_9ce4_8422_2325;
                for s in many {
                    for b in s.sim.state_hash().to_le_bytes() {
                        h ^= u64::from(b);
                        h = h.wrapping_mul(0x0100_0000_01b3);
                    }
                }
                h
            }
        };
        let w0 = &systems[0].sim;
        SceneResult {
            t: w0.time(),
            steps: w0.stats().steps,
            collisions: tagged.iter().map(|(_, c)| *c).collect(),
            collision_systems: tagged.iter().map(|(k, _)| *k).collect(),
            particles: systems
                .iter()
                .enumerate()
                .flat_map(|(k, s)| {
                    let w = &s.sim;
                    w.alive_slots().map(move |slot| ParticleState {
                        id: w.id(slot),
                        system: k,
                        position: w.position(slot),
                        velocity: w.velocity(slot),
                        age: w.age(slot),
                    })
                })
                .collect(),
            hash,
            stats,
            systems: systems
                .iter()
                .map(|s| SystemSummary {
                    name: s.name.clone(),
                    path: s.sim.path(),
                    flat_reason: s.flat_reason.clone(),
                    stats: *s.sim.stats(),
                    hash: s.sim.state_hash(),
                    living: s.sim.living(),
                })
                .collect(),
        }
    }
}

/// The 1-based (line, column) of the value at the JSON path `path` (`a.b[2].c`) in the valid JSON `text`, or
/// of the deepest enclosing value that exists (a missing field points at its object).
pub fn locate(text: &str, path: &str) -> (usize, usize) {
    let bytes = text.as_bytes();
    let mut pos = skip_ws(bytes, 0);
    for part in path_parts(path) {
        match descend(bytes, pos, &part) {
            Some(p) => pos = p,
            None => break,
        }
    }
    line_column(text, pos)
}

enum Part<'a> {
    Key(&'a str),
    Index(usize),
}

fn path_parts(path: &str) -> Vec<Part<'_>> {
    let mut parts = Vec::new();
    for seg in path.split('.') {
        let (key, rest) = seg.split_at(seg.find('[').unwrap_or(seg.len()));
        if !key.is_empty() {
            parts.push(Part::Key(key));
        }
        for idx in rest.split('[').filter(|x| !x.is_empty()) {
            match idx.trim_end_matches(']').parse() {
                Ok(i) => parts.push(Part::Index(i)),
                Err(_) => return parts,
            }
        }
    }
    parts
}

fn line_column(text: &str, pos: usize) -> (usize, usize) {
    let before = &text[..pos.min(text.len())];
    let line = before.matches('\n').count() + 1;
    let start = before.rfind('\n').map_or(0, |i| i + 1);
    (line, before[start..].chars().count() + 1)
}

fn skip_ws(b: &[u8], mut i: usize) -> usize {
    while i < b.len() && b[i].is_ascii_whitespace() {
        i += 1;
    }
    i
}

/// The end of the string starting at the quote `b[i]`.
fn skip_string(b: &[u8], mut i: usize) -> usize {
    i += 1;
    while i < b.len() {
        match b[i] {
            b'\\' => i += 2,
            b'"' => return i + 1,
            _ => i += 1,
        }
    }
    b.len()
}

/// The end of the value starting at `b[i]`.
fn skip_value(b: &[u8], i: usize) -> usize {
    match b.get(i) {
        Some(b'"') => skip_string(b, i),
        Some(b'{') | Some(b'[') => {
            let mut depth = 0usize;
            let mut j = i;
            while j < b.len() {
                match b[j] {
                    b'"' => {
                        j = skip_string(b, j);
                        continue;
                    }
                    b'{' | b'[' => depth += 1,
                    b'}' | b']' => {
                        depth -= 1;
                        if depth == 0 {
                            return j + 1;
                        }
                    }
                    _ => {}
                }
                j += 1;
            }
            b.len()
        }
        _ => {
            let mut j = i;
            while j < b.len() && !matches!(b[j], b',' | b'}' | b']') && !b[j].is_ascii_whitespace()
            {
                j += 1;
            }
            j
        }
    }
}

/// The start of the member or element `part` of the value at `b[i]`, if it has one.
fn descend(b: &[u8], i: usize, part: &Part<'_>) -> Option<usize> {
    match (b.get(i)?, part) {
        (b'{', Part::Key(key)) => {
            let mut j = skip_ws(b, i + 1);
            while b.get(j) == Some(&b'"') {
                let end = skip_string(b, j);
                let name = std::str::from_utf8(&b[j + 1..end.saturating_sub(1).max(j + 1)]).ok()?;
                j = skip_ws(b, end);
                if b.get(j) != Some(&b':') {
                    return None;
                }
                let value = skip_ws(b, j + 1);
                if name == *key {
                    return Some(value);
                }
                j = skip_ws(b, skip_value(b, value));
                if b.get(j) == Some(&b',') {
                    j = skip_ws(b, j + 1);
                }
            }
            None
        }
        (b'[', Part::Index(n)) => {
            let mut j = skip_ws(b, i + 1);
            for _ in 0..*n {
                if matches!(b.get(j), None | Some(b']')) {
                    return None;
                }
                j = skip_ws(b, skip_value(b, j));
                if b.get(j) != Some(&b',') {
                    return None;
                }
                j = skip_ws(b, j + 1);
            }
            if matches!(b.get(j), None | Some(b']')) {
                None
            } else {
                Some(j)
            }
        }
        _ => None,
    }
}

#[cfg(test)]
mod tests {
    use super::{PathSpec, Scene, SimPath, locate};
    use crate::Error;

    /// Two systems over a ground and a ball: `free` (local forces only) and `grains` (particle collisions
    /// when `coupled`).
    fn two_systems(coupled: bool) -> Scene {
        let json = format!(
            r#"{{"format_version": 1, "seed": 9, "duration": 0.6,
            "integrator": {{"scheme": "rk4", "dt": 0.01}},
            "forces": [{{"type": "gravity", "g": [0, -9.81, 0]}}, {{"type": "drag", "k": 0.01}}],
            "colliders": [{{"type": "plane", "origin": [0, 0, 0], "normal": [0, 1, 0], "restitution": 0.6}},
                          {{"type": "sphere", "center": [0.2, 0.4, 0], "radius": 0.2}}],
            "systems": [
              {{"name": "free", "emitters": [{{"shape": {{"type": "cone", "apex": [0, 0.05, 0],
                "axis": [0, 1, 0], "half_angle": 0.4}}, "speed": {{"min": 2, "max": 3}}, "radius": 0.01,
                "lifetime": 0.4, "rate": 200}}], "pool": {{"capacity": 60, "when_full": "replace-oldest"}}}},
              {{"name": "grains", "particle_collisions": {coupled},
                "emitters": [{{"shape": {{"type": "box", "min": [-0.3, 0.6, -0.1], "max": [0.3, 0.9, 0.1]}},
                "radius": 0.02, "rate": 100}}]}}]}}"#
        );
        Scene::from_json(&json, "two_systems").unwrap()
    }

    /// Auto runs the local systems fused and the coupled one flat, with the flat path's results to the bit;
    /// forced fused on the coupled one is an error at `integrator.path`.
    #[test]
    fn auto_dispatches_per_system_and_matches_the_flat_path() {
        for coupled in [false, true] {
            let sc = two_systems(coupled);
            let auto = sc.run_systems(|_, _| {}).unwrap();
            let flat = sc.run(|_| {}).unwrap();
            let want = if coupled {
                [SimPath::Fused, SimPath::Flat]
            } else {
                [SimPath::Fused, SimPath::Fused]
            };
            assert_eq!(
                auto.systems.iter().map(|s| s.path).collect::<Vec<_>>(),
                want
            );
            assert!(flat.systems.iter().all(|s| s.path == SimPath::Flat));
            assert_eq!(auto.hash, flat.hash);
            assert_eq!(auto.particles, flat.particles);
            assert_eq!(auto.collisions, flat.collisions);
            // `pair_tests` counts the exact path searches, which the fused path's hull bound mostly skips.
            let work = |mut s: crate::WorldStats| {
                s.pair_tests = 0;
                s
            };
            assert_eq!(work(auto.stats), work(flat.stats));
            // Births, impacts and replacements all happened, so the comparison saw them.
            assert!(
                auto.stats.replaced > 0 && auto.collisions.len() > 20,
                "{:?}",
                auto.stats
            );
            let fused = sc.run_systems_on(PathSpec::Fused, |_, _| {});
            match (coupled, fused) {
                (false, Ok(r)) => assert_eq!(r.hash, flat.hash),
                (true, Err(Error::InvalidInput { field, what })) => {
                    assert_eq!(field, "integrator.path");
                    assert!(what.contains("systems[1].particle_collisions"), "{what}");
                }
                (_, other) => panic!("coupled {coupled}: {:?}", other.map(|r| r.hash)),
            }
        }
    }

    /// A file asking for `"fused"` where a system cannot take it is refused at load, unless an override
    /// replaces its `integrator.path` first; the override is then what the systems are built on.
    #[test]
    fn a_path_override_replaces_the_files_fused_before_it_is_checked() {
        let text = r#"{"format_version": 1, "duration": 0.1,
            "integrator": {"scheme": "rk4", "dt": 0.01, "path": "fused"},
            "forces": [{"type": "gravity", "g": [0, -9.81, 0]}],
            "systems": [{"name": "a", "particles": [{"position": [0, 1, 0]}]},
                        {"name": "b", "particle_collisions": true,
                         "particles": [{"position": [0, 1, 0], "radius": 0.1}]}]}"#;
        match Scene::from_json(text, "forced.json") {
            Err(Error::Parse {
                line, path, what, ..
            }) => {
                assert_eq!((line, path.as_str()), (2, "integrator.path"));
                assert!(
                    what.contains("'b'") && what.contains("particle_collisions"),
                    "{what}"
                );
            }
            other => panic!("{:?}", other.map(|s| s.path())),
        }
        for (over, want) in [
            (PathSpec::Flat, [SimPath::Flat, SimPath::Flat]),
            (PathSpec::Auto, [SimPath::Fused, SimPath::Flat]),
        ] {
            let s = Scene::from_json_with_path(text, "forced.json", Some(over)).unwrap();
            assert_eq!(s.path(), over);
            let r = s.run_systems(|_, _| {}).unwrap();
            assert_eq!(r.systems.iter().map(|s| s.path).collect::<Vec<_>>(), want);
            assert_eq!(r.steps, 10);
        }
        // A fused override is not checked at load but where the systems are built.
        let s = Scene::from_json_with_path(text, "forced.json", Some(PathSpec::Fused)).unwrap();
        assert!(matches!(
            s.build_systems(),
            Err(Error::InvalidInput { field, .. }) if field == "integrator.path"
        ));
        // No override is the plain loader.
        assert!(Scene::from_json_with_path(text, "forced.json", None).is_err());
    }

    #[test]
    fn locate_finds_values_and_falls_back_to_the_parent() {
        let text = "{\"a\": {\"b\": [1, {\"c\": \"x,]}\"}, 3]},\n  \"d\":  [0, [5, 6]]}";
        assert_eq!(locate(text, "a.b[1].c"), (1, 23));
        assert_eq!(locate(text, "a.b[2]"), (1, 32));
        assert_eq!(locate(text, "d[1][1]"), (2, 17));
        // Missing: the deepest value that exists.
        assert_eq!(locate(text, "a.b[1].missing"), (1, 17));
        assert_eq!(locate(text, "nothing"), (1, 1));
    }
}
