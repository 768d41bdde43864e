//! Emitters: where, how many and with what initial state particles are born (the seed's "practical design
//! of a particle system").
//!
//! - [`SplitMix64`]: the seeded, portable random-number generator (same seed, same numbers on every
//!   platform), so that a scene and its seed give bit-identical results.
//! - [`Sample`]: a constant or a uniform `{"min","max"}` range, for speed, mass, radius and lifetime.
//! - [`EmitterShape`]: point, sphere (volume or surface), axis-aligned box, cone, disc.
//! - [`Schedule`]: how many particles are due by time t: a continuous rate counted from accumulated time,
//!   emitted(t) = ⌊rate·t + 1e-9⌋, so irregular frame times neither lose nor gain particles, plus bursts.
//! - [`Emitter`]: a shape, a direction with a spread, the samples and a schedule; it draws [`Birth`]s,
//!   re-sampling a bounded number of times when the caller rejects a position (born inside an obstacle).
//!
//! The distributions are uniform in the stated sense: over the sphere's volume (radius R·u^(1/3)), over the
//! sphere's surface and the cone's solid angle (cos θ uniform), over the disc's area (radius R·√u).

use crate::{Error, Vec3};
use serde::Deserialize;

/// SplitMix64 (Steele, Lea and Flood, "Fast splittable pseudorandom number generators", OOPSLA 2014; the
/// reference C code by S. Vigna, prng.di.unimi.it/splitmix64.c). 64 bits of state, a fixed increment and a
/// mixing function: fast, statistically sound for simulation (passes BigCrush) and trivially portable.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SplitMix64 {
    state: u64,
}

impl SplitMix64 {
    /// A generator started from `seed`.
    pub fn new(seed: u64) -> Self {
        Self { state: seed }
    }

    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.state = self.state.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.state;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// A uniform number in [0, 1): the top 53 bits, so every value is an exact multiple of 2⁻⁵³.
    pub fn uniform(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }
}

/// A uniform range `{"min": a, "max": b}` (a ≤ b).
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Range {
    /// Lower end.
    pub min: f64,
    /// Upper end.
    pub max: f64,
}

/// A value that is either a constant or drawn uniformly from a [`Range`]; in JSON a number or
/// `{"min","max"}`.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(untagged)]
pub enum Sample {
    /// Always this value.
    Const(f64),
    /// Uniform in [min, max].
    Range(Range),
}

impl Sample {
    /// Checks finiteness, min ≤ max, and that every value lies in [`lo`, `hi`] (`field` names it in errors).
    pub fn validate(&self, field: &str, lo: f64, hi: f64) -> Result<(), Error> {
        let (a, b) = match *self {
            Sample::Const(x) => (x, x),
            Sample::Range(Range { min, max }) => (min, max),
        };
        // +∞ is allowed only where the upper bound is +∞ (an infinite lifetime); NaN never.
        let finite = |x: f64| x.is_finite() || (x == f64::INFINITY && hi == f64::INFINITY);
        if !finite(a) || !finite(b) {
            return Err(Error::invalid(
                field,
                format!("must be finite, got {a} .. {b}"),
            ));
        }
        if b < a {
            return Err(Error::invalid(
                field,
                format!("max ({b}) is less than min ({a})"),
            ));
        }
        if a < lo || b > hi {
            return Err(Error::invalid(
                field,
                format!("must lie in [{lo}, {hi}], got {a} .. {b}"),
            ));
        }
        Ok(())
    }

    /// A value; draws one random number for a range, none for a constant.
    pub fn draw(&self, rng: &mut SplitMix64) -> f64 {
        match *self {
            Sample::Const(x) => x,
            Sample::Range(Range { min, max }) => min + (max - min) * rng.uniform(),
        }
    }
}

/// Where particles are born.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum EmitterShape {
    /// At one point.
    Point {
        /// The point.
        at: Vec3,
    },
    /// In a ball (`surface == false`) or on its boundary sphere.
    Sphere {
        /// Centre.
        center: Vec3,
        /// Radius (> 0).
        radius: f64,
        /// Emit on the surface only.
        surface: bool,
    },
    /// In an axis-aligned box.
    Box {
        /// Minimum corner.
        min: Vec3,
        /// Maximum corner (componentwise ≥ `min`).
        max: Vec3,
    },
    /// At an apex, with directions spread uniformly over the solid angle of a cone.
    Cone {
        /// Apex (birth position).
        apex: Vec3,
        /// Cone axis (unit).
        axis: Vec3,
        /// Half-angle in radians, in [0, π].
        half_angle: f64,
    },
    /// On a flat disc.
    Disc {
        /// Centre.
        center: Vec3,
        /// Unit normal of the disc's plane.
        normal: Vec3,
        /// Radius (> 0).
        radius: f64,
    },
}

/// An orthonormal basis (e₁, e₂) of the plane ⟂ to the unit vector n, continuous in n except on a set of
/// measure zero and branch-light: Duff et al., "Building an Orthonormal Basis, Revisited", JCGT 6(1), 2017.
pub fn orthonormal_basis(n: Vec3) -> (Vec3, Vec3) {
    let sign = 1.0f64.copysign(n.z);
    let a = -1.0 / (sign + n.z);
    let b = n.x * n.y * a;
    (
        Vec3::new(1.0 + sign * n.x * n.x * a, sign * b, -sign * n.x),
        Vec3::new(b, sign + n.y * n.y * a, -n.y),
    )
}

/// A unit vector uniformly distributed over the cone of half-angle `half_angle` about the unit `axis`
/// (two random numbers): cos θ uniform in [cos α, 1] gives equal probability per solid angle.
pub fn direction_in_cone(rng: &mut SplitMix64, axis: Vec3, half_angle: f64) -> Vec3 {
    let cos_t = 1.0 - rng.uniform() * (1.0 - half_angle.cos());
    let sin_t = (1.0 - cos_t * cos_t).max(0.0).sqrt();
    let phi = std::f64::consts::TAU * rng.uniform();
    let (e1, e2) = orthonormal_basis(axis);
    sin_t * phi.cos() * e1 + sin_t * phi.sin() * e2 + cos_t * axis
}

fn validate_unit(field: &str, v: Vec3) -> Result<Vec3, Error> {
    let n = v.norm();
    if !n.is_finite() || n < 1e-12 {
        return Err(Error::invalid(
            field,
            format!("must be a non-zero finite vector, got {v:?}"),
        ));
    }
    Ok(v / n)
}

fn validate_point(field: &str, v: Vec3) -> Result<(), Error> {
    if v.iter().all(|x| x.is_finite()) {
        Ok(())
    } else {
        Err(Error::invalid(field, format!("must be finite, got {v:?}")))
    }
}

fn validate_radius(field: &str, r: f64) -> Result<(), Error> {
    if r.is_finite() && r > 0.0 {
        Ok(())
    } else {
        Err(Error::invalid(
            field,
            format!("must be a positive finite number, got {r}"),
        ))
    }
}

fn validate_angle(field: &str, a: f64) -> Result<(), Error> {
    if (0.0..=std::f64::consts::PI).contains(&a) {
        Ok(())
    } else {
        Err(Error::invalid(
            field,
            format!("must be an angle in [0, π] radians, got {a}"),
        ))
    }
}

impl EmitterShape {
    /// Checks the shape and normalises its directions; `field` is its JSON path (e.g.
    /// `systems[0].emitters[1].shape`).
    pub fn validated(self, field: &str) -> Result<Self, Error> {
        Ok(match self {
            EmitterShape::Point { at } => {
                validate_point(&format!("{field}.at"), at)?;
                self
            }
            EmitterShape::Sphere {
                center,
                radius,
                surface,
            } => {
                validate_point(&format!("{field}.center"), center)?;
                validate_radius(&format!("{field}.radius"), radius)?;
                EmitterShape::Sphere {
                    center,
                    radius,
                    surface,
                }
            }
            EmitterShape::Box { min, max } => {
                validate_point(&format!("{field}.min"), min)?;
                validate_point(&format!("{field}.max"), max)?;
                if (0..3).any(|i| max[i] < min[i]) {
                    return Err(Error::invalid(
                        format!("{field}.max"),
                        format!("every component must be ≥ min's, got min {min:?}, max {max:?}"),
                    ));
                }
                self
            }
            EmitterShape::Cone {
                apex,
                axis,
                half_angle,
            } => {
                validate_point(&format!("{field}.apex"), apex)?;
                validate_angle(&format!("{field}.half_angle"), half_angle)?;
                EmitterShape::Cone {
                    apex,
                    axis: validate_unit(&format!("{field}.axis"), axis)?,
                    half_angle,
                }
            }
            EmitterShape::Disc {
                center,
                normal,
                radius,
            } => {
                validate_point(&format!("{field}.center"), center)?;
                validate_radius(&format!("{field}.radius"), radius)?;
                EmitterShape::Disc {
                    center,
                    normal: validate_unit(&format!("{field}.normal"), normal)?,
                    radius,
                }
            }
        })
    }

    /// A birth position.
    pub fn position(&self, rng: &mut SplitMix64) -> Vec3 {
        match *self {
            EmitterShape::Point { at } => at,
            EmitterShape::Cone { apex, .. } => apex,
            EmitterShape::Sphere {
                center,
                radius,
                surface,
            } => {
                let dir = direction_in_cone(rng, Vec3::z(), std::f64::consts::PI);
                let r = if surface {
                    radius
                } else {
                    radius * rng.uniform().cbrt()
                };
                center + r * dir
            }
            EmitterShape::Box { min, max } => {
                let u = Vec3::new(rng.uniform(), rng.uniform(), rng.uniform());
                min + (max - min).component_mul(&u)
            }
            EmitterShape::Disc {
                center,
                normal,
                radius,
            } => {
                let r = radius * rng.uniform().sqrt();
                let phi = std::f64::consts::TAU * rng.uniform();
                let (e1, e2) = orthonormal_basis(normal);
                center + r * (phi.cos() * e1 + phi.sin() * e2)
            }
        }
    }
}

/// A burst: `count` particles at `time`, repeated `cycles` times every `interval` seconds.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Burst {
    /// Time of the first burst (s, ≥ 0).
    pub time: f64,
    /// Particles per burst.
    pub count: u64,
    /// Number of bursts (≥ 1).
    #[serde(default = "one")]
    pub cycles: u64,
    /// Seconds between bursts (> 0 when `cycles` > 1).
    #[serde(default)]
    pub interval: f64,
}

fn one() -> u64 {
    1
}

/// How many particles are due: a continuous rate and bursts, counted against absolute time so that the
/// total never depends on how the time was cut into frames.
#[derive(Debug, Clone, PartialEq)]
pub struct Schedule {
    rate: f64,
    bursts: Vec<Burst>,
    emitted_by_rate: u64,
    bursts_fired: Vec<u64>,
    t: f64,
}

/// Slack of the emission counts: ⌊rate·t + SLACK⌋ counts a particle due at exactly t despite rounding of
/// the accumulated time (the 1e-9).
pub const SLACK: f64 = 1e-9;

impl Schedule {
    /// A schedule with `rate` particles per second (≥ 0) and `bursts`; `field` names the emitter.
    pub fn new(rate: f64, bursts: Vec<Burst>, field: &str) -> Result<Self, Error> {
        if !rate.is_finite() || rate < 0.0 {
            return Err(Error::invalid(
                format!("{field}.rate"),
                format!("must be a finite number ≥ 0 (particles per second), got {rate}"),
            ));
        }
        for (i, b) in bursts.iter().enumerate() {
            let f = format!("{field}.bursts[{i}]");
            if !b.time.is_finite() || b.time < 0.0 {
                return Err(Error::invalid(
                    format!("{f}.time"),
                    format!("must be a finite time ≥ 0, got {}", b.time),
                ));
            }
            if b.cycles == 0 {
                return Err(Error::invalid(format!("{f}.cycles"), "must be at least 1"));
            }
            if b.cycles > 1 && !(b.interval.is_finite() && b.interval > 0.0) {
                return Err(Error::invalid(
                    format!("{f}.interval"),
                    format!(
                        "must be a positive finite number of seconds when cycles > 1, got {}",
                        b.interval
                    ),
                ));
            }
        }
        let n = bursts.len();
        Ok(Self {
            rate,
            bursts,
            emitted_by_rate: 0,
            bursts_fired: vec![0; n],
            t: 0.0,
        })
    }

    /// The number of particles that became due between the previous call and absolute time `t`
    /// (non-decreasing; an earlier `t` is an error naming it).
    pub fn advance_to(&mut self, t: f64) -> Result<u64, Error> {
        if !t.is_finite() || t < self.t {
            return Err(Error::invalid(
                "t",
                format!(
                    "emitter time must be finite and non-decreasing, got {t} after {}",
                    self.t
                ),
            ));
        }
        self.t = t;
        // Float-to-int `as` saturates, so a huge rate·t cannot wrap.
        let target = (self.rate * t + SLACK).floor() as u64;
        let mut due = target.saturating_sub(self.emitted_by_rate);
        self.emitted_by_rate = self.emitted_by_rate.max(target);
        for (b, fired) in self.bursts.iter().zip(self.bursts_fired.iter_mut()) {
            while *fired < b.cycles && b.time + *fired as f64 * b.interval <= t + SLACK {
                *fired += 1;
                due += b.count;
            }
        }
        Ok(due)
    }

    /// Particles due in total up to the last `advance_to` (rate plus bursts).
    pub fn total(&self) -> u64 {
        self.emitted_by_rate
            + self
                .bursts
                .iter()
                .zip(&self.bursts_fired)
                .map(|(b, f)| b.count * f)
                .sum::<u64>()
    }
}

/// The initial state of one particle drawn from an emitter.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Birth {
    /// Position (m).
    pub position: Vec3,
    /// Velocity (m/s).
    pub velocity: Vec3,
    /// Mass (kg).
    pub mass: f64,
    /// Radius (m).
    pub radius: f64,
    /// Lifetime (s; infinite allowed).
    pub lifetime: f64,
}

/// An emitter: shape, direction and its spread, initial-state samples, and a schedule.
#[derive(Debug, Clone, PartialEq)]
pub struct Emitter {
    /// Where particles are born (a cone also sets the direction distribution).
    pub shape: EmitterShape,
    /// Mean direction of the initial velocity (unit; ignored by a cone, which uses its axis).
    pub direction: Vec3,
    /// Half-angle of the direction spread about `direction`, radians in [0, π].
    pub spread: f64,
    /// Initial speed (m/s, ≥ 0).
    pub speed: Sample,
    /// Mass (kg, > 0).
    pub mass: Sample,
    /// Radius (m, ≥ 0).
    pub radius: Sample,
    /// Lifetime (s, > 0, may be infinite).
    pub lifetime: Sample,
    /// How many are due when.
    pub schedule: Schedule,
    /// Positions drawn at most this many times before a rejected particle is dropped.
    pub max_tries: u32,
}

/// The result of one draw: born, or dropped after `max_tries` rejected positions.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Draw {
    /// A particle to add.
    Born(Birth),
    /// Every position tried was rejected (e.g. inside an obstacle).
    Dropped,
}

impl Emitter {
    /// Checks every field (`field` is the emitter's JSON path) and normalises the direction.
    pub fn validated(mut self, field: &str) -> Result<Self, Error> {
        self.shape = self.shape.validated(&format!("{field}.shape"))?;
        self.direction = validate_unit(&format!("{field}.direction"), self.direction)?;
        validate_angle(&format!("{field}.spread"), self.spread)?;
        self.speed
            .validate(&format!("{field}.speed"), 0.0, f64::MAX)?;
        self.mass
            .validate(&format!("{field}.mass"), f64::MIN_POSITIVE, f64::MAX)?;
        self.radius
            .validate(&format!("{field}.radius"), 0.0, f64::MAX)?;
        self.lifetime.validate(
            &format!("{field}.lifetime"),
            f64::MIN_POSITIVE,
            f64::INFINITY,
        )?;
        if self.max_tries == 0 {
            return Err(Error::invalid(
                format!("{field}.max_tries"),
                "must be at least 1",
            ));
        }
        Ok(self)
    }

    /// Draws one particle. `rejected(position, radius)` says whether a position is unacceptable (inside an
    /// obstacle); it is re-drawn up to `max_tries` times. The number of random numbers used depends only on
    /// the emitter and the rejections, so a seed reproduces the run exactly.
    pub fn draw(&self, rng: &mut SplitMix64, mut rejected: impl FnMut(Vec3, f64) -> bool) -> Draw {
        let radius = self.radius.draw(rng);
        for _ in 0..self.max_tries {
            let position = self.shape.position(rng);
            if rejected(position, radius) {
                continue;
            }
            let dir = match self.shape {
                EmitterShape::Cone {
                    axis, half_angle, ..
                } => direction_in_cone(rng, axis, half_angle),
                _ if self.spread == 0.0 => self.direction,
                _ => direction_in_cone(rng, self.direction, self.spread),
            };
            return Draw::Born(Birth {
                position,
                velocity: self.speed.draw(rng) * dir,
                mass: self.mass.draw(rng),
                radius,
                lifetime: self.lifetime.draw(rng),
            });
        }
        Draw::Dropped
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn splitmix_matches_the_reference_sequence() {
        // First outputs from state 0x0123456789ABCDEF of the reference algorithm (checked independently
        // with a Python transcription of splitmix64.c).
        let mut r = SplitMix64::new(0x0123_4567_89AB_CDEF);
        assert_eq!(r.next_u64(), 0x157A_3807_A48F_AA9D);
        assert_eq!(r.next_u64(), 0xD573_529B_34A1_D093);
        assert_eq!(r.next_u64(), 0x2F90_B72E_996D_CCBE);
    }

    #[test]
    fn uniform_is_in_the_unit_interval_with_the_right_mean() {
        let mut r = SplitMix64::new(7);
        let n = 100_000;
        let mut sum = 0.0;
        for _ in 0..n {
            let u = r.uniform();
            assert!((0.0..1.0).contains(&u));
            sum += u;
        }
        // Standard error of the mean is 1/√(12 n) ≈ 9.1e-4; 5 of them.
        assert!((sum / n as f64 - 0.5).abs() < 5.0 * 9.2e-4);
    }

    #[test]
    fn basis_is_orthonormal_for_many_normals() {
        let mut r = SplitMix64::new(3);
        for _ in 0..1000 {
            let n = direction_in_cone(&mut r, Vec3::z(), std::f64::consts::PI);
            let (a, b) = orthonormal_basis(n);
            for (x, y, want) in [
                (a, a, 1.0),
                (b, b, 1.0),
                (a, b, 0.0),
                (a, n, 0.0),
                (b, n, 0.0),
            ] {
                assert!((x.dot(&y) - want).abs() < 1e-12, "{n:?}");
            }
        }
        // The poles, where a naive cross product degenerates.
        for n in [Vec3::z(), -Vec3::z()] {
            let (a, b) = orthonormal_basis(n);
            assert!(a.dot(&b).abs() < 1e-15 && (a.norm() - 1.0).abs() < 1e-15);
        }
    }

    #[test]
    fn cone_directions_stay_in_the_cone_and_fill_it_uniformly() {
        let mut r = SplitMix64::new(11);
        let axis = Vec3::new(1.0, 2.0, -0.5).normalize();
        let alpha: f64 = 0.4;
        let n = 50_000;
        let mut mean_cos = 0.0;
        for _ in 0..n {
            let d = direction_in_cone(&mut r, axis, alpha);
            assert!((d.norm() - 1.0).abs() < 1e-12);
            let c = d.dot(&axis);
            assert!(c >= alpha.cos() - 1e-12);
            mean_cos += c;
        }
        // Uniform over the solid angle: cos θ uniform on [cos α, 1], mean (1 + cos α)/2.
        let want = 0.5 * (1.0 + alpha.cos());
        let sd = (1.0 - alpha.cos()) / 12f64.sqrt() / (n as f64).sqrt();
        assert!((mean_cos / n as f64 - want).abs() < 5.0 * sd);
    }

    #[test]
    fn ball_volume_and_disc_area_are_uniform() {
        let mut r = SplitMix64::new(5);
        let ball = EmitterShape::Sphere {
            center: Vec3::new(1.0, 2.0, 3.0),
            radius: 2.0,
            surface: false,
        };
        let n = 40_000;
        // Fraction inside half the radius: (1/2)³ = 1/8 for a uniform ball.
        let inner = (0..n)
            .filter(|_| (ball.position(&mut r) - Vec3::new(1.0, 2.0, 3.0)).norm() < 1.0)
            .count() as f64
            / n as f64;
        let sd = (0.125f64 * 0.875 / n as f64).sqrt();
        assert!((inner - 0.125).abs() < 5.0 * sd, "{inner}");
        let disc = EmitterShape::Disc {
            center: Vec3::zeros(),
            normal: Vec3::new(0.0, 1.0, 0.0),
            radius: 1.0,
        };
        let mut inner = 0usize;
        for _ in 0..n {
            let p = disc.position(&mut r);
            assert!(p.y.abs() < 1e-15 && p.norm() <= 1.0 + 1e-15);
            inner += usize::from(p.norm() < 0.5);
        }
        // Fraction inside half the radius of a uniform disc: 1/4.
        let f = inner as f64 / n as f64;
        assert!(
            (f - 0.25).abs() < 5.0 * (0.25f64 * 0.75 / n as f64).sqrt(),
            "{f}"
        );
        let shell = EmitterShape::Sphere {
            center: Vec3::zeros(),
            radius: 2.0,
            surface: true,
        };
        for _ in 0..100 {
            assert!((shell.position(&mut r).norm() - 2.0).abs() < 1e-12);
        }
    }

    #[test]
    fn rate_counts_do_not_depend_on_how_time_is_cut() {
        // 0.1 s frames summed ten times is 0.9999999999999999, not 1: the slack counts the 30th particle.
        let mut s = Schedule::new(30.0, vec![], "e").unwrap();
        let mut t = 0.0;
        let mut total = 0;
        for _ in 0..10 {
            t += 0.1;
            total += s.advance_to(t).unwrap();
        }
        assert_eq!(total, 30);
        let mut s = Schedule::new(30.0, vec![], "e").unwrap();
        assert_eq!(s.advance_to(1.0).unwrap(), 30);
    }

    #[test]
    fn bursts_fire_on_schedule_and_only_once() {
        let b = Burst {
            time: 0.5,
            count: 10,
            cycles: 3,
            interval: 0.25,
        };
        let mut s = Schedule::new(0.0, vec![b], "e").unwrap();
        assert_eq!(s.advance_to(0.49).unwrap(), 0);
        assert_eq!(s.advance_to(0.5).unwrap(), 10);
        assert_eq!(s.advance_to(0.5).unwrap(), 0);
        assert_eq!(s.advance_to(2.0).unwrap(), 20);
        assert_eq!(s.advance_to(9.0).unwrap(), 0);
        assert_eq!(s.total(), 30);
        assert!(s.advance_to(1.0).is_err(), "time going back is an error");
    }

    #[test]
    fn bad_definitions_name_the_field() {
        let e = Schedule::new(-1.0, vec![], "systems[0].emitters[2]").unwrap_err();
        assert!(
            e.to_string().starts_with("systems[0].emitters[2].rate"),
            "{e}"
        );
        let bad = Sample::Range(Range { min: 2.0, max: 1.0 });
        let e = bad.validate("x.speed", 0.0, f64::MAX).unwrap_err();
        assert!(e.to_string().contains("x.speed") && e.to_string().contains("less than min"));
        let cone = EmitterShape::Cone {
            apex: Vec3::zeros(),
            axis: Vec3::y(),
            half_angle: 4.0,
        };
        let e = cone.validated("s").unwrap_err();
        assert!(e.to_string().starts_with("s.half_angle"), "{e}");
        let burst = Burst {
            time: 0.0,
            count: 1,
            cycles: 2,
            interval: 0.0,
        };
        let e = Schedule::new(1.0, vec![burst], "e").unwrap_err();
        assert!(e.to_string().starts_with("e.bursts[0].interval"), "{e}");
    }

    #[test]
    fn rejected_positions_are_redrawn_then_dropped() {
        let em = Emitter {
            shape: EmitterShape::Box {
                min: Vec3::zeros(),
                max: Vec3::new(1.0, 1.0, 1.0),
            },
            direction: Vec3::y(),
            spread: 0.0,
            speed: Sample::Const(2.0),
            mass: Sample::Range(Range { min: 1.0, max: 2.0 }),
            radius: Sample::Const(0.0),
            lifetime: Sample::Const(f64::INFINITY),
            schedule: Schedule::new(1.0, vec![], "e").unwrap(),
            max_tries: 8,
        }
        .validated("e")
        .unwrap();
        let mut r = SplitMix64::new(1);
        // Reject the lower half: every birth is in the upper half.
        for _ in 0..200 {
            match em.draw(&mut r, |p, _| p.y < 0.5) {
                Draw::Born(b) => {
                    assert!(b.position.y >= 0.5);
                    assert_eq!(b.velocity, Vec3::new(0.0, 2.0, 0.0));
                    assert!((1.0..=2.0).contains(&b.mass));
                }
                Draw::Dropped => {} // possible: (1/2)^8 per draw
            }
        }
        assert_eq!(em.draw(&mut r, |_, _| true), Draw::Dropped);
        // Same seed, same draws.
        let (mut a, mut b) = (SplitMix64::new(42), SplitMix64::new(42));
        for _ in 0..50 {
            assert_eq!(em.draw(&mut a, |_, _| false), em.draw(&mut b, |_, _| false));
        }
    }

    proptest::proptest! {
        #[test]
        fn rate_counts_equal_the_floor_formula_for_any_frame_times(
            rate in 0.0..2000.0f64,
            frames in proptest::collection::vec(1e-6..=0.1f64, 1..300),
        ) {
            let mut s = Schedule::new(rate, vec![], "e").unwrap();
            let (mut t, mut total) = (0.0, 0u64);
            for dt in frames {
                t += dt;
                total += s.advance_to(t).unwrap();
                proptest::prop_assert_eq!(total, (rate * t + SLACK).floor() as u64);
            }
        }

        #[test]
        fn burst_counts_follow_the_schedule_for_any_frame_times(
            time in 0.0..1.0f64,
            count in 0u64..50,
            cycles in 1u64..6,
            interval in 0.01..0.5f64,
            frames in proptest::collection::vec(1e-6..=0.1f64, 1..100),
        ) {
            let b = Burst { time, count, cycles, interval };
            let mut s = Schedule::new(0.0, vec![b], "e").unwrap();
            let (mut t, mut total) = (0.0, 0u64);
            for dt in frames {
                t += dt;
                total += s.advance_to(t).unwrap();
                let fired = (0..cycles).filter(|&k| time + k as f64 * interval <= t + SLACK).count();
                proptest::prop_assert_eq!(total, count * fired as u64);
            }
        }
    }
}
