//! Step-size control as in Hairer's DOPRI5 and DOP853 codes: the Lund-stabilised PI controller.
//!
//! With err the weighted RMS norm of the error estimate (accept when err ≤ 1), the proposal after an accepted
//! step is h_new = h / fac with
//!
//! ```text
//! fac = clamp( err^α / err_old^β / safety , 1/ratio_max , 1/ratio_min )
//! ```
//!
//! and err_old = max(err, 1e-4) remembered for the next step (it starts at 1e-4). After a rejection the
//! proposal is h / min(1/ratio_min, err^α / safety) and the step after it may not grow
//! (h_new ≤ h). The arithmetic is dopri5.f's and dop853.f's (division by SAFE and by fac, FACC1 = 1/FAC1
//! and FACC2 = 1/FAC2 formed once) with one exception: the Lund factor is applied as fac11 · err_old^(−β),
//! with the power formed when err_old is set, where dopri5.f divides, FAC11/FACOLD**BETA, at the next step
//! (ode_solvers multiplies as we do). The two differ by at most a unit in the last place of fac, so DOPRI5's
//! step sizes can differ from dopri5.f's in their last bits (no count in the tests changes); DOP853
//! (β = 0) is unaffected. The reason is speed: a step's error reaches the next step's size through
//! err^α and then dependent divisions, and removing one of the three took 6 % off a DOPRI5 run of
//! Kepler's problem (`cargo bench -p stepwise-ode --bench peer`).
//!
//! | constant | DOPRI5 | DOP853 | Hairer's name |
//! |---|---|---|---|
//! | safety | 0.9 | 0.9 | SAFE, WORK(2) |
//! | β | 0.04 | 0 | BETA, WORK(5) |
//! | α | 0.2 − 0.75β = 0.17 | 1/8 | EXPO1 |
//! | ratio_min | 0.2 | 0.333 | FAC1, WORK(3) |
//! | ratio_max | 10 | 6 | FAC2, WORK(4) |
//! | err_old floor and start | 1e-4 | 1e-4 | FACOLD |

use crate::{Error, Result};

/// Constants of the PI controller (see the module docs). Plain data; [`ControllerParams::new`] validates.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ControllerParams {
    /// Safety factor (< 1).
    pub safety: f64,
    /// Exponent α of the current error.
    pub alpha: f64,
    /// Exponent β of the previous error (0 gives the classical I controller).
    pub beta: f64,
    /// Smallest allowed ratio h_new/h.
    pub ratio_min: f64,
    /// Largest allowed ratio h_new/h.
    pub ratio_max: f64,
    /// Floor of the remembered error and its value at the start.
    pub err_floor: f64,
}

impl ControllerParams {
    /// Hairer's DOPRI5 defaults: β = 0.04, α = 0.2 − 0.75β, safety 0.9, ratio in [0.2, 10].
    pub const DOPRI5: ControllerParams = ControllerParams::hairer(5, 0.04, 0.2, 10.0);

    /// Hairer's DOP853 defaults: β = 0, α = 1/8, safety 0.9, ratio in [0.333, 6] (dop853.f uses FAC1 = 0.333,
    /// not 1/3).
    pub const DOP853: ControllerParams = ControllerParams::hairer(8, 0.0, 0.333, 6.0);

    /// Hairer's recipe for an error estimate that behaves like O(h^q): α = 1/q − 0.75β, safety 0.9, error
    /// floor 1e-4.
    pub const fn hairer(q: u32, beta: f64, ratio_min: f64, ratio_max: f64) -> Self {
        ControllerParams {
            safety: 0.9,
            alpha: 1.0 / q as f64 - 0.75 * beta,
            beta,
            ratio_min,
            ratio_max,
            err_floor: 1e-4,
        }
    }

    /// Validated constants: 0 < safety ≤ 1, α > 0, 0 ≤ β < α, 0 < ratio_min < 1 < ratio_max, 0 < err_floor < 1.
    pub fn new(safety: f64, alpha: f64, beta: f64, ratio_min: f64, ratio_max: f64) -> Result<Self> {
        let p = ControllerParams {
            safety,
            alpha,
            beta,
            ratio_min,
            ratio_max,
            err_floor: 1e-4,
        };
        p.validate()?;
        Ok(p)
    }

    /// Checks the constants (see [`new`](Self::new)).
    pub fn validate(&self) -> Result<()> {
        let ok = |x: f64| x.is_finite();
        if !(ok(self.safety) && self.safety > 0.0 && self.safety <= 1.0) {
            return Err(Error::invalid(format!(
                "controller: safety must lie in (0, 1], got {}",
                self.safety
            ))
            .with_param(crate::Param::Controller));
        }
        if !(ok(self.alpha) && self.alpha > 0.0 && ok(self.beta) && self.beta >= 0.0) {
            return Err(Error::invalid(format!(
                "controller: need α > 0 and β ≥ 0, got α = {}, β = {}",
                self.alpha, self.beta
            ))
            .with_param(crate::Param::Controller));
        }
        if !(ok(self.ratio_min)
            && ok(self.ratio_max)
            && self.ratio_min > 0.0
            && self.ratio_min < 1.0
            && self.ratio_max > 1.0)
        {
            return Err(Error::invalid(format!(
                "controller: the step ratio bounds must satisfy 0 < ratio_min < 1 < ratio_max, got [{}, {}]",
                self.ratio_min, self.ratio_max
            )).with_param(crate::Param::Controller));
        }
        if !(ok(self.err_floor) && self.err_floor > 0.0 && self.err_floor < 1.0) {
            return Err(Error::invalid(format!(
                "controller: err_floor must lie in (0, 1), got {}",
                self.err_floor
            ))
            .with_param(crate::Param::Controller));
        }
        Ok(())
    }
}

/// The controller's state: its constants, the previous accepted error and whether the last attempt failed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Controller {
    params: ControllerParams,
    /// 1/ratio_min and 1/ratio_max, formed once as dopri5.f forms FACC1 and FACC2 before its loop (the same
    /// values a division at every step would give, without the divisions).
    facc1: f64,
    facc2: f64,
    err_old: f64,
    /// err_old^(−β), formed when err_old is set, so that the next step's Lund factor is one multiplication
    /// and the power is off the path from a step's error to the next step's size.
    err_old_pow: f64,
    after_reject: bool,
}

impl Controller {
    /// A fresh controller (err_old at its floor, no rejection yet).
    pub fn new(params: ControllerParams) -> Self {
        Self {
            params,
            facc1: 1.0 / params.ratio_min,
            facc2: 1.0 / params.ratio_max,
            err_old: params.err_floor,
            err_old_pow: params.err_floor.powf(-params.beta),
            after_reject: false,
        }
    }

    /// The constants.
    pub fn params(&self) -> &ControllerParams {
        &self.params
    }

    /// Forgets the history (start of a new integration).
    pub fn reset(&mut self) {
        self.err_old = self.params.err_floor;
        self.err_old_pow = self.err_old.powf(-self.params.beta);
        self.after_reject = false;
    }

    /// Forgets only the last rejection (after an event restart the next step may grow again).
    pub fn clear_rejection(&mut self) {
        self.after_reject = false;
    }

    /// Decides on a step of size `h` with error norm `err` and proposes the next step, at most `h_max` in
    /// magnitude after an accepted step. Returns `(accepted, h_new)`. A non-finite `err` (a NaN or overflow
    /// in the stages) is a rejection with the smallest allowed ratio.
    #[inline]
    pub fn decide(&mut self, h: f64, err: f64, h_max: f64) -> (bool, f64) {
        let p = &self.params;
        if !err.is_finite() {
            self.after_reject = true;
            return (false, h * p.ratio_min);
        }
        let fac11 = err.powf(p.alpha);
        if err <= 1.0 {
            // Lund stabilisation: fac11 · err_old^(−β) (dopri5.f divides by FACOLD**BETA; see the module
            // notes for why we multiply).
            let mut fac = if p.beta == 0.0 {
                fac11
            } else {
                fac11 * self.err_old_pow
            };
            fac = (fac / p.safety).min(self.facc1).max(self.facc2);
            let mut h_new = h / fac;
            self.err_old = err.max(p.err_floor);
            if p.beta != 0.0 {
                self.err_old_pow = self.err_old.powf(-p.beta);
            }
            if h_new.abs() > h_max {
                h_new = h_max.copysign(h);
            }
            if self.after_reject {
                h_new = h_new.abs().min(h.abs()).copysign(h);
            }
            self.after_reject = false;
            (true, h_new)
        } else {
            let h_new = h / self.facc1.min(fac11 / p.safety);
            self.after_reject = true;
            (false, h_new)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dopri5_constants_are_hairers() {
        let p = ControllerParams::DOPRI5;
        assert_eq!(p.alpha, 0.2 - 0.75 * 0.04);
        assert_eq!(
            (p.safety, p.beta, p.ratio_min, p.ratio_max),
            (0.9, 0.04, 0.2, 10.0)
        );
        assert_eq!(ControllerParams::DOP853.alpha, 0.125);
    }

    #[test]
    fn growth_and_shrink_are_bounded() {
        let mut c = Controller::new(ControllerParams::DOPRI5);
        // Tiny error: at most ×10.
        assert_eq!(c.decide(1.0, 1e-30, 100.0), (true, 10.0));
        // h_max caps an accepted proposal.
        assert_eq!(c.decide(1.0, 1e-30, 3.0), (true, 3.0));
        // Huge error: at least ×0.2, rejected.
        assert_eq!(c.decide(1.0, 1e30, 100.0), (false, 0.2));
        // After a rejection the accepted step may not grow.
        let (ok, h) = c.decide(0.2, 1e-10, 100.0);
        assert!(ok && h == 0.2);
        // NaN is a rejection.
        let (ok, h) = c.decide(1.0, f64::NAN, 100.0);
        assert!(!ok && h == 0.2);
    }

    #[test]
    fn accepted_proposal_follows_hairers_formula() {
        let mut c = Controller::new(ControllerParams::DOPRI5);
        let err: f64 = 0.5;
        let (ok, h) = c.decide(0.1, err, 1.0);
        let fac = (err.powf(0.17) * 1e-4f64.powf(-0.04) / 0.9).clamp(0.1, 5.0);
        assert!(ok);
        assert_eq!(h, 0.1 / fac);
        // dopri5.f's division, FAC11/FACOLD**BETA, gives the same step to within an ulp or two.
        let fac_hairer = (err.powf(0.17) / 1e-4f64.powf(0.04) / 0.9).clamp(0.1, 5.0);
        assert!((h - 0.1 / fac_hairer).abs() <= 4.0 * f64::EPSILON * h);
        // err_old is now 0.5.
        let (_, h2) = c.decide(0.1, err, 1.0);
        let fac2 = (err.powf(0.17) * 0.5f64.powf(-0.04) / 0.9).clamp(0.1, 5.0);
        assert_eq!(h2, 0.1 / fac2);
        // DOP853 (β = 0) is dop853.f's arithmetic exactly.
        let mut c = Controller::new(ControllerParams::DOP853);
        let (_, h3) = c.decide(0.1, err, 1.0);
        assert_eq!(
            h3,
            0.1 / (err.powf(0.125) / 0.9).clamp(1.0 / 6.0, 1.0 / 0.333)
        );
        assert!(ControllerParams::new(0.9, 0.17, 0.04, 0.2, 10.0).is_ok());
        assert!(ControllerParams::new(1.5, 0.17, 0.04, 0.2, 10.0).is_err());
        assert!(ControllerParams::new(0.9, 0.17, 0.04, 2.0, 10.0).is_err());
    }
}
