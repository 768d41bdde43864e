//! The Verlet family: schemes for p'' = a(t, p) on the state `[p; v]`.

use super::{check_start, check_step};
use crate::method::{Method, Stepper};
use crate::problem::SecondOrder;
use crate::schemes::splitting::Splitting;
use crate::schemes::{velocity_verlet, verlet};
use crate::{Error, Problem, Result, Stats};

/// The problem's second-order view, or `InvalidInput` naming the scheme and saying why it cannot run.
fn second_order_of<'p, P: Problem + ?Sized>(
    problem: &'p P,
    scheme: &str,
) -> Result<&'p dyn SecondOrder> {
    let so = problem.second_order().ok_or_else(|| {
        Error::invalid(format!(
            "scheme {scheme} integrates second-order problems p'' = a(t, p) only; this problem is not given in \
             that form (use a Runge-Kutta scheme such as rk4)"
        )).with_param(crate::Param::Scheme)
    })?;
    if so.velocity_dependent() {
        return Err(Error::invalid(format!(
            "scheme {scheme} needs an acceleration a(t, p) that does not depend on velocity, but this problem's \
             force does (drag, damping or Coriolis terms); use a Runge-Kutta scheme such as rk4"
        )).with_param(crate::Param::Scheme));
    }
    if 2 * so.positions() != problem.dim() {
        return Err(Error::invalid(format!(
            "scheme {scheme}: the problem has dimension {} but declares {} positions (expected half)",
            problem.dim(),
            so.positions()
        )).with_param(crate::Param::Problem));
    }
    Ok(so)
}

/// Position (Störmer) Verlet with its central-difference velocity; see [`crate::schemes::verlet`].
#[derive(Debug, Clone)]
pub struct StormerVerlet {
    n: usize,
    t: f64,
    /// `[p; v]` at t.
    y: Vec<f64>,
    /// The last increment p(t) − p(t − h′) once a step has been taken. Keeping the increment instead of
    /// p(t − h′) is the summed form of the recurrence (Hairer, Lubich & Wanner, GNI, §VIII.5): the same
    /// arithmetic in exact terms, but p + (p − p₋) recomputes the small increment from two large numbers
    /// every step, so its rounding errors pile up (10⁴ Kepler steps there and back missed the start by
    /// 6e-11 relative, against 1e-13 for velocity Verlet and for this form).
    dp: Vec<f64>,
    /// a(t, p(t)), reused by the next step.
    acc: Vec<f64>,
    /// The previous step h′; `None` before the first step (Taylor start-up).
    h_prev: Option<f64>,
    stats: Stats,
}

impl StormerVerlet {
    /// A solver for `positions` position components (state dimension 2·positions).
    pub fn new(positions: usize) -> Self {
        Self {
            n: positions,
            t: 0.0,
            y: vec![0.0; 2 * positions],
            dp: vec![0.0; positions],
            acc: vec![0.0; positions],
            h_prev: None,
            stats: Stats::default(),
        }
    }
}

impl<P: Problem + ?Sized> Method<P> for StormerVerlet {
    fn name(&self) -> &str {
        verlet::NAME
    }

    fn order(&self) -> u32 {
        verlet::ORDER
    }

    fn reset(&mut self, problem: &P, t0: f64, y0: &[f64]) -> Result<()> {
        check_start(problem, t0, y0)?;
        let so = second_order_of(problem, verlet::NAME)?;
        if so.positions() != self.n {
            *self = StormerVerlet::new(so.positions());
        }
        self.t = t0;
        self.y.copy_from_slice(y0);
        self.h_prev = None;
        self.stats = Stats::default();
        let (p, v) = self.y.split_at(self.n);
        so.acceleration(t0, p, v, &mut self.acc);
        self.stats.rhs_evals = 1;
        Ok(())
    }

    fn t(&self) -> f64 {
        self.t
    }

    fn y(&self) -> &[f64] {
        &self.y
    }

    fn stats(&self) -> &Stats {
        &self.stats
    }
}

impl<P: Problem + ?Sized> Stepper<P> for StormerVerlet {
    fn step(&mut self, problem: &P, h: f64) -> Result<()> {
        check_step(verlet::NAME, h)?;
        let so = second_order_of(problem, verlet::NAME)?;
        let n = self.n;
        let (p, v) = self.y.split_at_mut(n);
        match self.h_prev {
            None => {
                // Taylor start-up p₁ = p₀ + h v₀ + h²/2 a₀.
                for i in 0..n {
                    self.dp[i] = h * v[i] + 0.5 * h * h * self.acc[i];
                    p[i] += self.dp[i];
                }
            }
            Some(hp) => {
                let r = h / hp;
                let c = 0.5 * h * (h + hp);
                // p₊ − p = (h/h′)(p − p₋) + h(h + h′)/2 · a.
                for i in 0..n {
                    self.dp[i] = r * self.dp[i] + c * self.acc[i];
                    p[i] += self.dp[i];
                }
            }
        }
        self.t += h;
        so.acceleration(self.t, p, v, &mut self.acc);
        // Central-difference velocity, evaluated without look-ahead (see the scheme's docs).
        for i in 0..n {
            v[i] = self.dp[i] / h + 0.5 * h * self.acc[i];
        }
        self.h_prev = Some(h);
        self.stats.steps += 1;
        self.stats.rhs_evals += 1;
        Ok(())
    }
}

/// Velocity Verlet; see [`crate::schemes::velocity_verlet`].
#[derive(Debug, Clone)]
pub struct VelocityVerlet {
    n: usize,
    t: f64,
    y: Vec<f64>,
    acc: Vec<f64>,
    acc_new: Vec<f64>,
    stats: Stats,
}

impl VelocityVerlet {
    /// A solver for `positions` position components.
    pub fn new(positions: usize) -> Self {
        Self {
            n: positions,
            t: 0.0,
            y: vec![0.0; 2 * positions],
            acc: vec![0.0; positions],
            acc_new: vec![0.0; positions],
            stats: Stats::default(),
        }
    }
}

impl<P: Problem + ?Sized> Method<P> for VelocityVerlet {
    fn name(&self) -> &str {
        velocity_verlet::NAME
    }

    fn order(&self) -> u32 {
        velocity_verlet::ORDER
    }

    fn reset(&mut self, problem: &P, t0: f64, y0: &[f64]) -> Result<()> {
        check_start(problem, t0, y0)?;
        let so = second_order_of(problem, velocity_verlet::NAME)?;
        if so.positions() != self.n {
            *self = VelocityVerlet::new(so.positions());
        }
        self.t = t0;
        self.y.copy_from_slice(y0);
        self.stats = Stats::default();
        let (p, v) = self.y.split_at(self.n);
        so.acceleration(t0, p, v, &mut self.acc);
        self.stats.rhs_evals = 1;
        Ok(())
    }

    fn t(&self) -> f64 {
        self.t
    }

    fn y(&self) -> &[f64] {
        &self.y
    }

    fn stats(&self) -> &Stats {
        &self.stats
    }
}

impl<P: Problem + ?Sized> Stepper<P> for VelocityVerlet {
    fn step(&mut self, problem: &P, h: f64) -> Result<()> {
        check_step(velocity_verlet::NAME, h)?;
        let so = second_order_of(problem, velocity_verlet::NAME)?;
        let n = self.n;
        let (p, v) = self.y.split_at_mut(n);
        for i in 0..n {
            p[i] += h * v[i] + 0.5 * h * h * self.acc[i];
        }
        self.t += h;
        so.acceleration(self.t, p, v, &mut self.acc_new);
        for i in 0..n {
            v[i] += 0.5 * h * (self.acc[i] + self.acc_new[i]);
        }
        std::mem::swap(&mut self.acc, &mut self.acc_new);
        self.stats.steps += 1;
        self.stats.rhs_evals += 1;
        Ok(())
    }
}

/// The generic kick–drift loop for any [`Splitting`] (leapfrog, symplectic Euler, Yoshida, user methods).
#[derive(Debug, Clone)]
pub struct SplittingSolver {
    method: Splitting,
    n: usize,
    t: f64,
    y: Vec<f64>,
    acc: Vec<f64>,
    /// `acc` holds a(t, p) for the current p (so the next kick needs no evaluation).
    acc_valid: bool,
    stats: Stats,
}

impl SplittingSolver {
    /// A solver for `method` with `positions` position components; fails if the coefficients are
    /// inconsistent (Σ kicks ≠ 1, Σ drifts ≠ 1, or the kick and drift counts do not interleave).
    pub fn new(method: Splitting, positions: usize) -> Result<Self> {
        let m = method.drifts.len();
        if m == 0 || !(method.kicks.len() == m || method.kicks.len() == m + 1) {
            return Err(Error::invalid(format!(
                "splitting {}: needs m drifts and m or m + 1 kicks, got {} drifts and {} kicks",
                method.name,
                m,
                method.kicks.len()
            ))
            .with_param(crate::Param::Tableau));
        }
        let sk: f64 = method.kicks.iter().sum();
        let sd: f64 = method.drifts.iter().sum();
        if (sk - 1.0).abs() > 1e-14 || (sd - 1.0).abs() > 1e-14 {
            return Err(Error::invalid(format!(
                "splitting {}: kicks sum to {sk} and drifts to {sd}; both must be 1",
                method.name
            ))
            .with_param(crate::Param::Tableau));
        }
        Ok(Self {
            method,
            n: positions,
            t: 0.0,
            y: vec![0.0; 2 * positions],
            acc: vec![0.0; positions],
            acc_valid: false,
            stats: Stats::default(),
        })
    }

    /// The coefficients.
    pub fn method(&self) -> &Splitting {
        &self.method
    }

    fn kick(&mut self, so: &dyn SecondOrder, t: f64, b: f64, h: f64) {
        let n = self.n;
        let (p, v) = self.y.split_at_mut(n);
        if !self.acc_valid {
            so.acceleration(t, p, v, &mut self.acc);
            self.stats.rhs_evals += 1;
            self.acc_valid = true;
        }
        let bh = b * h;
        for i in 0..n {
            v[i] += bh * self.acc[i];
        }
    }
}

impl<P: Problem + ?Sized> Method<P> for SplittingSolver {
    fn name(&self) -> &str {
        self.method.name
    }

    fn order(&self) -> u32 {
        self.method.order
    }

    fn reset(&mut self, problem: &P, t0: f64, y0: &[f64]) -> Result<()> {
        check_start(problem, t0, y0)?;
        let so = second_order_of(problem, self.method.name)?;
        if so.positions() != self.n {
            *self = SplittingSolver::new(self.method, so.positions())?;
        }
        self.t = t0;
        self.y.copy_from_slice(y0);
        self.acc_valid = false;
        self.stats = Stats::default();
        Ok(())
    }

    fn t(&self) -> f64 {
        self.t
    }

    fn y(&self) -> &[f64] {
        &self.y
    }

    fn stats(&self) -> &Stats {
        &self.stats
    }
}

impl<P: Problem + ?Sized> Stepper<P> for SplittingSolver {
    fn step(&mut self, problem: &P, h: f64) -> Result<()> {
        check_step(self.method.name, h)?;
        let so = second_order_of(problem, self.method.name)?;
        let n = self.n;
        let m = self.method.drifts.len();
        let mut tau = self.t;
        for s in 0..m {
            let b = self.method.kicks[s];
            if b != 0.0 {
                self.kick(so, tau, b, h);
            }
            let ah = self.method.drifts[s] * h;
            let (p, v) = self.y.split_at_mut(n);
            for i in 0..n {
                p[i] += ah * v[i];
            }
            tau += ah;
            self.acc_valid = false;
        }
        // Land exactly on t + h, whatever rounding the partial sums of the drifts carry.
        self.t += h;
        if let Some(&b) = self.method.kicks.get(m) {
            self.kick(so, self.t, b, h);
        }
        self.stats.steps += 1;
        Ok(())
    }
}
