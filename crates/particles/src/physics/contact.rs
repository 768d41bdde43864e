//! Contact with the obstacles, written once over the particle store and used by both stepping paths:
//! impact location (the swept [`HermitePath`] of a step and its first contact), impact resolution
//! (`resolve_impact`: Newton's impact law, the push back onto the surface, the switch to resting contact),
//! resting contact (`update_resting`, `clamp_inward`) and Coulomb friction while resting
//! (`resting_friction`, `friction_kick`). Only this module resolves impacts; the flat and fused worlds
//! reach their particles through the crate-private `Bodies` trait, so one body of arithmetic serves both and
//! their results agree to the bit.

use crate::Vec3;
use crate::physics::collider::{Collider, Shape};
use crate::physics::impulse::obstacle_response;
use crate::pool::ParticleId;

/// One located impact.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CollisionRecord {
    /// Contact time \[s\].
    pub t: f64,
    /// The particle's unique id.
    pub particle: ParticleId,
    /// Index of the collider in the scene's list.
    pub collider: usize,
    /// Pre-impact approach speed along the normal \[m/s\], positive.
    pub normal_speed: f64,
    /// Post-impact normal speed away from the obstacle \[m/s\] (e · normal_speed, or 0 once resting).
    pub rebound_speed: f64,
}

/// Most colliders one particle rests on at once: three walls make a corner.
pub const MAX_RESTING: usize = 3;

/// The colliders a particle rests on (a wedge or a corner needs more than one).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub(crate) struct Resting {
    k: [usize; MAX_RESTING],
    pub(crate) len: usize,
}

impl Resting {
    pub(crate) fn iter(self) -> impl Iterator<Item = usize> {
        self.k.into_iter().take(self.len)
    }
    pub(crate) fn contains(&self, k: usize) -> bool {
        self.iter().any(|j| j == k)
    }
    pub(crate) fn insert(&mut self, k: usize) {
        if self.contains(k) {
            return;
        }
        if self.len == MAX_RESTING {
            // A fourth simultaneous contact: forget the oldest (it fires again as an impact if still pressed).
            self.k.copy_within(1.., 0);
            self.len -= 1;
        }
        self.k[self.len] = k;
        self.len += 1;
    }
    pub(crate) fn remove(&mut self, k: usize) {
        if let Some(i) = self.iter().position(|j| j == k) {
            self.k.copy_within(i + 1..self.len, i);
            self.len -= 1;
        }
    }
}

/// Removes the components of `x` that point into the colliders of `rest` at `p`. One pass is exact for one
/// contact and for orthogonal walls; a pass per contact brings oblique wedges close (the end-of-step
/// projection corrects the rest).
pub(crate) fn clamp_inward(mut x: Vec3, p: &Vec3, rest: Resting, shapes: &[Shape]) -> Vec3 {
    for _ in 0..rest.len {
        for k in rest.iter() {
            let n = shapes[k].contact(p).normal;
            let xn = x.dot(&n);
            if xn < 0.0 {
                x -= xn * n;
            }
        }
    }
    x
}

/// The tangential velocity that Coulomb friction μ removes over `dur` from a particle at velocity `v` pressed
/// against a surface with normal `n` by the normal acceleration `an` (< 0 when pressing): at most μ|aₙ|·dur,
/// and never more than the sliding speed, so friction stops but never reverses.
pub(crate) fn friction_kick(v: &Vec3, n: &Vec3, an: f64, mu: f64, dur: f64) -> Vec3 {
    let vt = v - n.dot(v) * n;
    let vt_len = vt.norm();
    if mu == 0.0 || an >= 0.0 || vt_len == 0.0 || dur <= 0.0 {
        return Vec3::zeros();
    }
    (mu * -an * dur).min(vt_len) * vt / vt_len
}

/// The cubic Hermite path P(s), s ∈ [0, 1], through p₀, p₁ with end derivatives m₀ = h v₀, m₁ = h v₁.
#[derive(Debug, Clone, Copy)]
pub struct HermitePath {
    p0: Vec3,
    m0: Vec3,
    p1: Vec3,
    m1: Vec3,
    /// Coefficients of P'(s) = a + b s + c s².
    da: Vec3,
    db: Vec3,
    dc: Vec3,
}

impl HermitePath {
    /// The path of one step.
    pub fn new(p0: Vec3, m0: Vec3, p1: Vec3, m1: Vec3) -> Self {
        let d = p1 - p0;
        Self {
            p0,
            m0,
            p1,
            m1,
            da: m0,
            db: 6.0 * d - 4.0 * m0 - 2.0 * m1,
            dc: -6.0 * d + 3.0 * m0 + 3.0 * m1,
        }
    }

    /// P(s).
    pub fn at(&self, s: f64) -> Vec3 {
        let s2 = s * s;
        let s3 = s2 * s;
        (2.0 * s3 - 3.0 * s2 + 1.0) * self.p0
            + (s3 - 2.0 * s2 + s) * self.m0
            + (-2.0 * s3 + 3.0 * s2) * self.p1
            + (s3 - s2) * self.m1
    }

    /// P′(s) (per unit s; divide by h for a velocity).
    pub fn derivative(&self, s: f64) -> Vec3 {
        self.da + s * self.db + s * s * self.dc
    }

    /// First s ∈ [0, limit] at which the path, inflated by `radius`, touches `shape` while approaching it;
    /// `None` if it does not before `limit`. Starting in contact and separating is not a contact.
    pub fn first_contact(&self, shape: &Shape, radius: f64, limit: f64) -> Option<f64> {
        if let Shape::Plane { origin, normal } = *shape {
            return self.first_plane_contact(&origin, &normal, radius, limit);
        }
        // |P′(s)| ≤ |a| + |b| + |c| on [0, 1]: a rigorous speed bound for conservative advancement.
        let speed = self.da.norm() + self.db.norm() + self.dc.norm();
        if speed == 0.0 {
            return None;
        }
        let scale = 1.0 + self.p0.norm().max(self.p1.norm()) + radius;
        let tol = 1e-13 * scale;
        let gap = |s: f64| {
            let c = shape.contact(&self.at(s));
            (c.distance - radius, c.normal)
        };
        let mut s = 0.0;
        let (mut g, mut n) = gap(s);
        for _ in 0..MAX_ADVANCES {
            if g <= tol {
                let dg = n.dot(&self.derivative(s));
                if dg < 0.0 {
                    return Some(self.refine(shape, radius, s, limit));
                }
                // Set down touching at rest with the force pressing in: a contact now, not after a fall.
                if s == 0.0 && dg == 0.0 && n.dot(&self.db) < 0.0 {
                    return Some(0.0);
                }
            }
            // Near the surface and moving along it, a safe advance would be tiny: take at least
            // MIN_ADVANCE of the step and bisect back if that crossed the surface.
            let next = s + (g.max(0.0) / speed).max(MIN_ADVANCE);
            if next > limit {
                let (gl, _) = gap(limit);
                return if gl < 0.0 {
                    Some(self.bisect(&gap, s, limit))
                } else {
                    None
                };
            }
            let (gn, nn) = gap(next);
            if gn < 0.0 && g > 0.0 {
                return Some(self.bisect(&gap, s, next));
            }
            (s, g, n) = (next, gn, nn);
        }
        None
    }

    /// The crossing of the gap from ≥ 0 at `lo` to < 0 at `hi`, by bisection to rounding.
    fn bisect(&self, gap: &impl Fn(f64) -> (f64, Vec3), mut lo: f64, mut hi: f64) -> f64 {
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if mid <= lo || mid >= hi {
                break;
            }
            if gap(mid).0 < 0.0 { hi = mid } else { lo = mid }
        }
        lo
    }

    /// For a plane, the gap along the path is the cubic g(s) = mᵀ(P(s) − o) − r: split [0, limit] at the
    /// roots of g′ into monotone pieces and find the first downward crossing exactly.
    fn first_plane_contact(
        &self,
        origin: &Vec3,
        normal: &Vec3,
        radius: f64,
        limit: f64,
    ) -> Option<f64> {
        let g = |s: f64| normal.dot(&(self.at(s) - origin)) - radius;
        // g′(s) = α + β s + γ s².
        let (alpha, beta, gamma) = (
            normal.dot(&self.da),
            normal.dot(&self.db),
            normal.dot(&self.dc),
        );
        let mut cuts = [0.0, limit, limit, limit];
        let mut k = 1;
        let mut push = |r: f64| {
            if r > 0.0 && r < limit {
                cuts[k] = r;
                k += 1;
            }
        };
        if gamma != 0.0 {
            let disc = beta * beta - 4.0 * gamma * alpha;
            if disc >= 0.0 {
                let q = -0.5 * (beta + beta.signum() * disc.sqrt());
                if q != 0.0 {
                    push(q / gamma);
                    push(alpha / q);
                }
            }
        } else if beta != 0.0 {
            push(-alpha / beta);
        }
        let pieces = &mut cuts[..=k];
        pieces.sort_by(f64::total_cmp);
        let scale = 1.0 + self.p0.norm().max(self.p1.norm()) + radius;
        let tol = 1e-13 * scale;
        for w in pieces.windows(2) {
            let (a, b) = (w[0], w[1]);
            let (ga, gb) = (g(a), g(b));
            // Each piece is monotone. Within `tol` of the surface (or inside it) at the start of a piece and
            // moving in is a contact there: a particle set down on the floor at rest, or one whose tiny hop
            // ends before leaving the tolerance band. Starting in contact and leaving is not.
            if gb < ga && ga <= tol {
                return Some(a);
            }
            if ga > 0.0 && gb <= 0.0 {
                let gap = |s: f64| (g(s), *normal);
                let s = self.bisect(&gap, a, b);
                return Some(if gb == 0.0 && g(s) > 0.0 { b } else { s });
            }
        }
        None
    }

    /// Newton steps on the signed distance from a point within `tol` of the surface (quadratic convergence
    /// for the smooth shapes), kept inside [0, limit].
    fn refine(&self, shape: &Shape, radius: f64, mut s: f64, limit: f64) -> f64 {
        for _ in 0..4 {
            let c = shape.contact(&self.at(s));
            let dg = c.normal.dot(&self.derivative(s));
            if dg >= 0.0 {
                break;
            }
            let next = (s - (c.distance - radius) / dg).clamp(0.0, limit);
            if next == s {
                break;
            }
            s = next;
        }
        s
    }
}

/// Bound on conservative-advancement iterations per pair and step (with [`MIN_ADVANCE`] it is never reached
/// before the end of the step; it guards against a NaN stalling the loop).
pub const MAX_ADVANCES: usize = 1_000_000;

/// Smallest advance of conservative advancement, as a fraction of the step. A path within
/// `MIN_ADVANCE · |path|` of a curved surface and moving along it is checked at this spacing (with bisection
/// back to the exact crossing); only a feature thinner than that, grazed tangentially, could be missed.
/// Planes are solved exactly instead.
pub const MIN_ADVANCE: f64 = 1e-5;

/// What the contact rules read and write of a particle store, by the store's own particle index (the flat
/// path's packed index, the fused path's slot). Implementations only move values: every operation on them
/// is in this module, so both paths run the same arithmetic in the same order.
pub(crate) trait Bodies {
    /// The colliders, by index.
    fn colliders(&self) -> &[Collider];
    /// Their shapes (the same order).
    fn shapes(&self) -> &[Shape];
    /// Position of particle `i`.
    fn position(&self, i: usize) -> Vec3;
    /// Velocity of particle `i`.
    fn velocity(&self, i: usize) -> Vec3;
    /// Sets the position of particle `i`.
    fn set_position(&mut self, i: usize, p: &Vec3);
    /// Sets the velocity of particle `i`.
    fn set_velocity(&mut self, i: usize, v: &Vec3);
    /// Radius of particle `i`.
    fn radius(&self, i: usize) -> f64;
    /// Mass of particle `i`.
    fn mass(&self, i: usize) -> f64;
    /// Unique id of particle `i`.
    fn id(&self, i: usize) -> ParticleId;
    /// How many colliders particle `i` rests on, 0 for a dead slot's stale value as well as a free
    /// particle (a cheap read: the sweeps below skip most particles on it).
    fn resting_len(&self, i: usize) -> usize;
    /// The colliders particle `i` rests on.
    fn resting(&self, i: usize) -> Resting;
    /// Replaces them.
    fn set_resting(&mut self, i: usize, rest: Resting);
    /// Since when, within the current step, particle `i` has rested.
    fn rest_since(&self, i: usize) -> f64;
    /// Sets it.
    fn set_rest_since(&mut self, i: usize, t: f64);
    /// Whether `i` holds a living particle (the fused path sweeps dead slots too).
    fn is_live(&self, i: usize) -> bool;
    /// The acceleration of particle `i` at time `t` and state (p, v) without contact constraints.
    fn free_acceleration(&self, i: usize, t: f64, p: &Vec3, v: &Vec3) -> Vec3;
}

/// The impulse of particle `i` on collider `k` at the contact time `t` of a step ending at `t_end`: the
/// particle is put back on the surface if the re-integrated position sits a rounding error inside, its
/// velocity gets Newton's impact law with Coulomb friction, and an outgoing normal speed below
/// `rest_speed` turns the impact into resting contact (with the first half of its friction kick for the
/// rest of the step, see [`resting_friction`]). Returns the impact's record.
pub(crate) fn resolve_impact<B: Bodies>(
    b: &mut B,
    i: usize,
    k: usize,
    t: f64,
    t_end: f64,
    rest_speed: f64,
) -> CollisionRecord {
    let radius = b.radius(i);
    let mut pi = b.position(i);
    let vi = b.velocity(i);
    let collider = b.colliders()[k];
    let c = collider.shape.contact(&pi);
    let depth = c.distance - radius;
    if depth < 0.0 {
        // The re-integrated position may sit a rounding error inside: put it on the surface.
        pi -= depth * c.normal;
        b.set_position(i, &pi);
    }
    let un = c.normal.dot(&vi);
    let dv = obstacle_response(&vi, &c.normal, &collider.material, 1.0 / b.mass(i));
    let mut after = vi + dv;
    let mut out = c.normal.dot(&after);
    let mut rest = b.resting(i);
    if out < rest_speed {
        after -= out * c.normal;
        out = 0.0;
        if rest.len == 0 {
            // Resting from now on: the friction after the step covers only the rest of it.
            b.set_rest_since(i, t);
        }
        rest.insert(k);
        b.set_resting(i, rest);
        // The first half of this contact's friction kick for the rest of the step (see `resting_friction`).
        let an = b.free_acceleration(i, t, &pi, &after).dot(&c.normal);
        after -= friction_kick(
            &after,
            &c.normal,
            an,
            collider.material.friction,
            0.5 * (t_end - t),
        );
    }
    // Whatever the impulse did, it must not drive the particle into a wall it already rests on.
    let after = clamp_inward(after, &pi, rest, b.shapes());
    b.set_velocity(i, &after);
    CollisionRecord {
        t,
        particle: b.id(i),
        collider: k,
        normal_speed: -un,
        rebound_speed: out,
    }
}

/// Keeps the resting contacts of particles `0..n` on the surface and releases those whose net force (at
/// time `t`) pulls away or that have left it. On a curved surface the clamped path runs along the tangent,
/// so a particle resting inside a concave obstacle (a spherical container) drifts into the wall: it is put
/// back on the surface and its inward normal velocity removed, as the contact force would have done.
pub(crate) fn update_resting<B: Bodies>(b: &mut B, n: usize, t: f64, rest_speed: f64) {
    for i in 0..n {
        if b.resting_len(i) == 0 || !b.is_live(i) {
            continue;
        }
        let rest = b.resting(i);
        let r = b.radius(i);
        // Alternating projections onto the walls of a wedge converge geometrically (by cos² of the angle
        // between their normals per pass); one pass is exact for a single wall.
        for _ in 0..if rest.len > 1 { 16 } else { 1 } {
            for k in rest.iter() {
                let (mut p, mut v) = (b.position(i), b.velocity(i));
                let c = b.colliders()[k].shape.contact(&p);
                let gap = c.distance - r;
                if gap < 0.0 {
                    p -= gap * c.normal;
                    let vn = c.normal.dot(&v);
                    if vn < 0.0 {
                        v -= vn * c.normal;
                    }
                    b.set_position(i, &p);
                    b.set_velocity(i, &v);
                }
            }
        }
        for k in rest.iter() {
            let (p, v) = (b.position(i), b.velocity(i));
            let c = b.colliders()[k].shape.contact(&p);
            let gap = c.distance - r;
            let a = b.free_acceleration(i, t, &p, &v);
            let tol = 1e-9 * (1.0 + p.norm());
            if a.dot(&c.normal) > 0.0 || gap > tol || c.normal.dot(&v) > rest_speed {
                let mut now = b.resting(i);
                now.remove(k);
                b.set_resting(i, now);
            }
        }
    }
}

/// Coulomb friction while resting for particles `0..n`, as a velocity kick over `dur(rest_since)`: the
/// contact force m·|aₙ| allows a tangential deceleration of at most μ|aₙ|. A frame step applies half a
/// step's worth before the flow and half after (a particle that lands inside the step gets its first half
/// at the impact, for the rest of the step) (Strang splitting: exact for a constant deceleration until the
/// step where the sliding stops, for every scheme alike); the kick stops the sliding but never reverses it.
/// Returns whether any velocity changed.
pub(crate) fn resting_friction<B: Bodies>(
    b: &mut B,
    n: usize,
    t: f64,
    dur: impl Fn(f64) -> f64,
) -> bool {
    let mut changed = false;
    for i in 0..n {
        if b.resting_len(i) == 0 || !b.is_live(i) {
            continue;
        }
        for k in b.resting(i).iter() {
            let collider = b.colliders()[k];
            let mu = collider.material.friction;
            if mu == 0.0 {
                continue;
            }
            let (p, v) = (b.position(i), b.velocity(i));
            let normal = collider.shape.contact(&p).normal;
            let an = b.free_acceleration(i, t, &p, &v).dot(&normal);
            let dv = friction_kick(&v, &normal, an, mu, dur(b.rest_since(i)));
            if dv != Vec3::zeros() {
                b.set_velocity(i, &(v - dv));
                changed = true;
            }
        }
    }
    changed
}
