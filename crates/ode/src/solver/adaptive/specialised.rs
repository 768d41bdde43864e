//! The specialised step of a built-in pair on a small system: [`AdaptiveRk::const_step`] (the stages, y₁ and
//! the error norm with the pair's coefficients and the dimension as constants) and [`Specialised`], the
//! solver seen as a type of that pair and dimension, so that a driver compiled for it inlines the step.
//! The arithmetic, and its order, is the generic loop's: the test below compares the bits.

use super::*;

impl AdaptiveRk {
    /// [`stages`](Self::stages) and [`error_norm`](Self::error_norm) for pair C and dimension N, with every
    /// loop unrolled at compile time: each stage sum is a run of multiply–adds on arrays held in registers,
    /// with C's coefficients as constants and its zero terms left out, summed left to right from the first
    /// non-zero term exactly as [`combine`] and [`lincomb_into`] do.
    #[inline(always)]
    pub(super) fn const_step<P: Problem + ?Sized, C: ConstPair, const N: usize>(
        &mut self,
        problem: &P,
        h: f64,
        tol: &Tolerances,
    ) -> f64 {
        debug_assert!(C::S <= MAX_CONST_STAGES && self.n == N);
        if self.k0 == K0::Missing {
            self.ensure_k0(problem);
        }
        let (t, end, rot) = (self.t, self.data.end, self.rot);
        // The slots of y and y₁ (see `rot`), with N a constant.
        let slot = |role: u8| {
            let r = rot + role;
            (if r >= 3 { r - 3 } else { r }) as usize * N
        };
        let (oy, on) = (slot(0), slot(1));
        // States and ytmp before the stages, the stages after: cut once, with constant lengths, so the
        // accesses below need no bounds checks.
        let (head, k) = self.buf.split_at_mut(5 * N);
        if self.k0 == K0::AtEnd {
            // The FSAL (or end-stage) slope becomes stage 1: a copy of N values in registers.
            let k_end = *stage::<N>(k, end);
            k[..N].copy_from_slice(&k_end);
            self.k0 = K0::Valid;
        }
        let k = &mut k[..C::S * N];
        let y: [f64; N] = head[oy..oy + N].try_into().expect("dimension N");
        macro_rules! stages {
            ($($i:literal)*) => {
                $(if $i < C::S {
                    let z = Self::const_stage::<P, C, N, $i>(problem, t, h, &y, k);
                    if C::FSAL && $i == C::S - 1 {
                        head[on..on + N].copy_from_slice(&z);
                    }
                })*
            };
        }
        stages!(1 2 3 4 5 6 7 8 9 10 11);
        self.stats.rhs_evals += (C::S - 1) as u64;
        let k = &*k;
        let y_new: [f64; N] = if C::FSAL {
            head[on..on + N].try_into().expect("dimension N")
        } else {
            // As dop853.f: the weighted slope sum first, then y₁ = y + h·sum.
            let (bk, _) = const_sum::<N>(C::B, C::S, k);
            head[3 * N..4 * N].copy_from_slice(&bk);
            let mut y1 = [0.0; N];
            for l in 0..N {
                y1[l] = y[l] + h * bk[l];
            }
            head[on..on + N].copy_from_slice(&y1);
            y1
        };
        let (sum, _) = const_sum::<N>(C::E, C::S, k);
        let scalars = tol.scalars();
        let weight = |l: usize| match scalars {
            Some((rtol, atol)) => scale(rtol, atol, y[l], y_new[l]),
            None => tol.scale(l, y[l], y_new[l]),
        };
        if C::B_TILDE.is_empty() {
            let mut acc = RmsNorm::new();
            for l in 0..N {
                acc.add(sum[l] * h, weight(l));
            }
            acc.rms(N)
        } else {
            let bk = &head[3 * N..4 * N];
            let (mut err5, mut err3) = (RmsNorm::new(), RmsNorm::new());
            for l in 0..N {
                let sk = weight(l);
                // E₃ = Σ bᵢkᵢ − Σ b̃ᵢkᵢ, subtracted term by term as dop853.f does.
                let mut e3 = bk[l];
                macro_rules! tilde {
                    ($($j:literal)*) => {
                        $(if let Some(&a) = C::B_TILDE.get($j) {
                            if a != 0.0 {
                                e3 -= a * k[$j * N + l];
                            }
                        })*
                    };
                }
                tilde!(0 1 2 3 4 5 6 7 8 9 10 11);
                err3.add(e3, sk);
                err5.add(sum[l], sk);
            }
            RmsNorm::blended(err5, err3, h, N)
        }
    }

    /// Stage I of pair C on dimension N: its argument y + h Σⱼ aᵢⱼkⱼ (as [`combine`] forms it, returned:
    /// the FSAL stage's is y₁) and kᵢ = f(t + cᵢh, ·) into `k`.
    #[inline(always)]
    fn const_stage<P: Problem + ?Sized, C: ConstPair, const N: usize, const I: usize>(
        problem: &P,
        t: f64,
        h: f64,
        y: &[f64; N],
        k: &mut [f64],
    ) -> [f64; N] {
        let (done, rest) = k.split_at_mut(I * N);
        let row = &C::A[I * C::S..I * C::S + I];
        let (sum, terms) = const_sum::<N>(row, I, done);
        let mut z = *y;
        match terms {
            Terms::None => {}
            Terms::One(j, a) => {
                let (kj, ha) = (stage::<N>(done, j), h * a);
                for l in 0..N {
                    z[l] += ha * kj[l];
                }
            }
            Terms::Many => {
                for l in 0..N {
                    z[l] += h * sum[l];
                }
            }
        }
        let ti = t + C::C[I] * h;
        problem.rhs(ti, &z, &mut rest[..N]);
        z
    }

    /// Runs `r` on this solver seen as its specialised type when the pair and the dimension have one
    /// ([`Specialised`]: the driver's loop is then compiled for that pair and dimension, with the step
    /// inlined), else on the solver itself. Either way the arithmetic is the same.
    pub(crate) fn run_specialised<P: Problem + ?Sized, R: RunOn<P>>(&mut self, r: R) -> R::Output {
        with_fast!(self, |Pair, N| return r
            .run(&mut Specialised::<Pair, N>::new(self)));
        r.run(self)
    }
}

/// A computation generic over the concrete adaptive solver it runs on (a closure generic in its argument's
/// type), for [`AdaptiveRk::run_specialised`].
pub(crate) trait RunOn<P: Problem + ?Sized> {
    /// What the computation returns.
    type Output;
    /// Runs on `solver`.
    fn run<S: Adaptive<P>>(self, solver: &mut S) -> Self::Output;
}

/// An [`AdaptiveRk`] of built-in pair C on dimension N, as its own type: every method is the solver's, but
/// `attempt` calls the specialised step directly and is inlined, so a driver compiled for this type has no
/// dispatch per attempt and keeps the step's scalars in registers.
pub(crate) struct Specialised<'a, C, const N: usize> {
    rk: &'a mut AdaptiveRk,
    pair: std::marker::PhantomData<C>,
}

impl<'a, C: ConstPair, const N: usize> Specialised<'a, C, N> {
    fn new(rk: &'a mut AdaptiveRk) -> Self {
        debug_assert_eq!(rk.n, N);
        Self {
            rk,
            pair: std::marker::PhantomData,
        }
    }
}

impl<P: Problem + ?Sized, C: ConstPair, const N: usize> Method<P> for Specialised<'_, C, N> {
    fn name(&self) -> &str {
        self.rk.tableau.name()
    }

    fn order(&self) -> u32 {
        self.rk.tableau.method.order
    }

    fn reset(&mut self, problem: &P, t0: f64, y0: &[f64]) -> Result<()> {
        Method::reset(self.rk, problem, t0, y0)
    }

    fn t(&self) -> f64 {
        self.rk.t
    }

    fn y(&self) -> &[f64] {
        self.rk.y_now()
    }

    fn stats(&self) -> &Stats {
        &self.rk.stats
    }
}

impl<P: Problem + ?Sized, C: ConstPair, const N: usize> Adaptive<P> for Specialised<'_, C, N> {
    fn restart(&mut self, problem: &P, t: f64, y: &[f64]) -> Result<()> {
        Adaptive::restart(self.rk, problem, t, y)
    }

    fn initial_step(&mut self, problem: &P, tol: &Tolerances, h_max: f64) -> f64 {
        self.rk.initial_step(problem, tol, h_max)
    }

    #[inline(always)]
    fn attempt(&mut self, problem: &P, h: f64, tol: &Tolerances, h_max: f64) -> Result<Attempt> {
        if self.rk.n != N {
            // A reset to another dimension rebuilt the solver: back to the dispatching step.
            return Adaptive::attempt(self.rk, problem, h, tol, h_max);
        }
        self.rk
            .attempt_with(problem, h, tol, h_max, AdaptiveRk::const_step::<P, C, N>)
    }

    fn prepare_dense(&mut self, problem: &P) -> Result<()> {
        self.rk.prepare_dense(problem)
    }

    fn dense(&self) -> &DenseOutput {
        Adaptive::<P>::dense(self.rk)
    }

    fn last_step(&self) -> Option<f64> {
        self.rk.last_step
    }

    fn stiffness_bound(&self) -> Option<f64> {
        AdaptiveRk::stiffness_bound(self.rk)
    }

    fn h_lambda(&self) -> Option<f64> {
        AdaptiveRk::h_lambda(self.rk)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::control::Tolerance;
    use crate::schemes::{dop853, dopri5};
    use crate::zoo;

    /// Every attempt's error, every step's state and the counts, with and without the specialised step.
    fn run<P: Problem>(
        p: &P,
        tableau: &EmbeddedTableau,
        y0: &[f64],
        t_end: f64,
        tol: &Tolerances,
        specialised: bool,
    ) -> (Vec<u64>, Stats) {
        let mut s = AdaptiveRk::new(tableau.clone(), y0.len()).unwrap();
        assert!(s.specialised, "{} has a specialised step", tableau.name());
        s.specialised = specialised;
        Method::reset(&mut s, p, 0.0, y0).unwrap();
        let mut h = s.initial_step(p, tol, t_end);
        let mut bits = vec![h.to_bits()];
        while s.t < t_end {
            h = h.min(t_end - s.t);
            let (err, h_next) = match s.attempt(p, h, tol, t_end).unwrap() {
                Attempt::Accepted { err, h_next, .. } | Attempt::Rejected { err, h_next, .. } => {
                    (err, h_next)
                }
            };
            bits.push(err.to_bits());
            bits.extend(s.y_now().iter().map(|x| x.to_bits()));
            h = h_next;
        }
        (bits, s.stats)
    }

    #[test]
    fn specialised_step_is_bit_identical_to_the_generic_loop() {
        let scalar = |x: f64| Tolerances {
            rtol: Tolerance::Scalar(x),
            atol: Tolerance::Scalar(x),
        };
        let lorenz = zoo::Lorenz::CLASSIC;
        let a = zoo::Arenstorf::HAIRER;
        let k = zoo::Kepler { e: 0.5 };
        let ky0 = zoo::get("kepler").unwrap().y0;
        let logistic = zoo::Logistic::SEED;
        for tableau in [&dopri5::TABLEAU, &dop853::TABLEAU] {
            for tol in [scalar(1e-4), scalar(1e-9)] {
                let cases: [(Vec<u64>, Stats); 2] = [
                    run(&a, tableau, &zoo::Arenstorf::Y0, 17.0652, &tol, true),
                    run(&a, tableau, &zoo::Arenstorf::Y0, 17.0652, &tol, false),
                ];
                assert_eq!(cases[0], cases[1], "{} arenstorf", tableau.name());
                assert!(cases[0].1.steps > 30);
                assert_eq!(
                    run(&k, tableau, &ky0, 5.0, &tol, true),
                    run(&k, tableau, &ky0, 5.0, &tol, false)
                );
                let l0 = [1.0, 1.0, 1.0];
                assert_eq!(
                    run(&lorenz, tableau, &l0, 2.0, &tol, true),
                    run(&lorenz, tableau, &l0, 2.0, &tol, false)
                );
                assert_eq!(
                    run(&logistic, tableau, &[10.0], 2.0, &tol, true),
                    run(&logistic, tableau, &[10.0], 2.0, &tol, false)
                );
            }
            let per = Tolerances {
                rtol: Tolerance::PerComponent(vec![1e-6, 1e-7, 1e-5]),
                atol: Tolerance::PerComponent(vec![1e-9, 1e-6, 1e-8]),
            };
            let l0 = [1.0, 1.0, 1.0];
            assert_eq!(
                run(&lorenz, tableau, &l0, 2.0, &per, true),
                run(&lorenz, tableau, &l0, 2.0, &per, false)
            );
        }
    }
}
