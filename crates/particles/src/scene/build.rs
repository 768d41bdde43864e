//! Validation and building, in one place: every rule a scene must satisfy is checked here, by building its
//! parts (errors name the JSON path), and the same builders make the worlds a run steps.

use super::schema::*;
use super::system::{Sim, System};
use crate::collider::Shape;
use crate::emit::Schedule;
use crate::emit::{Emitter, EmitterShape};
use crate::force::{Falloff, Force, MagnetSource};
use crate::impulse::Material;
use crate::pool::ParticleInit;
use crate::springs::SpringBodies;
use crate::visual::{Rgb, VisualKey, VisualMaterial};
use crate::world::{Collider, WhenFull, World, WorldOptions};
use crate::{Error, Vec3};
use stepwise_ode::Scheme;

mod plan;
mod springs;

pub(crate) use plan::Prebuilt;
use plan::{Built, Plan, SystemPlan, fused_error};

pub use springs::SPRINGS_ONLY;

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
    /// Validates every field; with `check_path`, a `"fused"` `integrator.path` must be one every system can
    /// take (off when the path came from an override instead of the file: see
    /// [`Scene::from_json_with_path`]).
    pub(super) fn validate(&self, check_path: bool) -> Result<(), Error> {
        let plan = self.plan(check_path)?;
        let source = Box::new(self.clone());
        *self.prebuilt.lock() = Some(Box::new(Built { source, plan }));
        Ok(())
    }

    /// Every rule, checked once: the scene's validated parts (see [`Scene::validate`]).
    fn plan(&self, check_path: bool) -> Result<Plan, Error> {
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
        let (scheme, options, forces, colliders) = self.common_parts()?;
        let springs = self.validate_springs()?;
        let mut systems = Vec::new();
        for r in self.system_refs()? {
            let s = self.system_parts(&r, &scheme, &forces, &colliders)?;
            World::check(&scheme, &options, &s.forces, &colliders)?;
            systems.push(s);
        }
        self.springs_apart(check_path)?;
        let plan = Plan {
            scheme,
            options,
            colliders,
            systems,
            springs,
        };
        if check_path && self.path() == PathSpec::Fused {
            // A scene that asks for the fused path must be able to take it.
            let named = !self.systems.is_empty();
            for s in &plan.systems {
                plan.fused_refusal(s)
                    .map_err(|why| fused_error(named, s, &why))?;
            }
        }
        Ok(plan)
    }

    /// The scene's plan: the one its loading validated (taken, so the first run builds from it), or, if
    /// the scene was changed since (any field but `duration`, which only the run reads) or has run
    /// before, a new one validated now.
    fn take_plan(&self) -> Result<Plan, Error> {
        if let Some(mut built) = self.prebuilt.lock().take() {
            built.source.duration = self.duration;
            if *built.source == *self {
                return Ok(built.plan);
            }
        }
        self.plan(false)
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
    fn system_parts(
        &self,
        r: &SystemRef<'_>,
        scheme: &Scheme,
        scene_forces: &[Force],
        colliders: &[Collider],
    ) -> Result<SystemPlan, Error> {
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
        Ok(SystemPlan {
            prefix: r.prefix.clone(),
            name: r.name.to_string(),
            seed: r.seed,
            particles,
            forces,
            emitters,
            capacity,
            when_full,
            pair: r.particle_collisions.then_some(pair),
            look,
        })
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
    /// cannot take is an error at `integrator.path` saying why. The first build after loading builds
    /// from the parts loading validated; a scene with `springs` is refused at `springs` (its bodies run with
    /// [`Scene::run_springs`]).
    pub fn build_systems_on(&self, path: PathSpec) -> Result<Vec<System>, Error> {
        self.no_springs()?;
        let plan = self.take_plan()?;
        let named = !self.systems.is_empty();
        let mut systems = Vec::with_capacity(plan.systems.len());
        for s in &plan.systems {
            let refusal = match path {
                PathSpec::Flat => Some("the flat path was asked for".to_string()),
                PathSpec::Auto | PathSpec::Fused => plan.fused_refusal(s).err(),
            };
            let sim = match refusal {
                None => Sim::Fused(Box::new(plan.fused(s)?)),
                Some(why) if path == PathSpec::Fused => return Err(fused_error(named, s, &why)),
                Some(_) => Sim::Flat(Box::new(plan.flat(s)?)),
            };
            systems.push(System {
                name: s.name.clone(),
                sim,
                flat_reason: refusal,
                material: s.look.clone(),
            });
        }
        Ok(systems)
    }

    /// Builds the flat world of the first system at t = 0 (all of a scene without `systems`) (allocates).
    pub fn build(&self) -> Result<World, Error> {
        self.no_springs()?;
        let plan = self.take_plan()?;
        plan.flat(&plan.systems[0])
    }

    /// A scene with `springs` has no particle systems: its bodies run with [`Scene::run_springs`].
    fn no_springs(&self) -> Result<(), Error> {
        if self.springs.is_empty() {
            return Ok(());
        }
        Err(Error::invalid(
            "springs",
            "a scene with spring bodies runs them with Scene::run_springs (Baraff–Witkin's implicit step), \
             not with the particle systems' run",
        ))
    }

    /// The scene's spring bodies at t = 0 (none for a scene without `springs`): the ones loading built to
    /// validate them, the first time (allocates).
    pub(super) fn build_springs(&self) -> Result<SpringBodies, Error> {
        Ok(self.take_plan()?.springs)
    }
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

// A loaded scene (with what it built) can be sent to and shared between threads.
const _: fn() = || {
    fn send_sync<T: Send + Sync>() {}
    send_sync::<Scene>();
};
