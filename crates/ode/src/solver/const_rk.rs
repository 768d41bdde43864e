//! Stage sums with constant coefficients, for the specialised steps of built-in tableaux (explicit
//! Runge–Kutta and embedded pairs): with the coefficients known at compile time every sum unrolls, zero
//! terms vanish and each coefficient is an immediate, while the order of the additions stays that of the
//! generic loops, so both give the same bits.

/// How many non-zero terms a constant stage sum has (decided at compile time in [`const_sum`]).
#[derive(Clone, Copy)]
pub(crate) enum Terms {
    /// No term.
    None,
    /// One term (j, aⱼ).
    One(usize, f64),
    /// Two or more.
    Many,
}

/// Stage j of dimension N.
#[inline(always)]
pub(crate) fn stage<const N: usize>(k: &[f64], j: usize) -> &[f64; N] {
    k[j * N..][..N].try_into().expect("length N")
}

/// Σⱼ coef[j]·kⱼ over j < len (at most 12) for constant `coef`: unrolled, zero terms left
/// out, summed left to right from the first non-zero term (the generic loops' order). Also says how many
/// terms there were, for the single-term form y + (h·a)·k.
#[inline(always)]
pub(crate) fn const_sum<const N: usize>(coef: &[f64], len: usize, k: &[f64]) -> ([f64; N], Terms) {
    let mut acc = [0.0; N];
    let mut terms = Terms::None;
    macro_rules! term {
        ($($j:literal)*) => {
            $(if $j < len {
                if let Some(&a) = coef.get($j) {
                    if a != 0.0 {
                        let kj = stage::<N>(k, $j);
                        match terms {
                            Terms::None => {
                                for l in 0..N {
                                    acc[l] = a * kj[l];
                                }
                                terms = Terms::One($j, a);
                            }
                            _ => {
                                for l in 0..N {
                                    acc[l] += a * kj[l];
                                }
                                terms = Terms::Many;
                            }
                        }
                    }
                }
            })*
        };
    }
    term!(0 1 2 3 4 5 6 7 8 9 10 11);
    (acc, terms)
}

/// The number of non-zero coefficients among the first `len` of `coef` (a constant once inlined).
#[inline(always)]
pub(crate) fn nonzero_count(coef: &[f64], len: usize) -> usize {
    coef.iter().take(len).filter(|&&a| a != 0.0).count()
}
