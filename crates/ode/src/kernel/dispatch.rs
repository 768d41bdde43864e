//! Dispatch from a run-time count (a system's dimension, a number of stage terms) to code compiled for that
//! count as a constant: loops over it unroll, arrays of that length live in registers, and a slice cut to
//! it needs no bounds checks.

/// Evaluates `$body` with `$c` bound to a `const usize` equal to `$value` when `$value` is one of the
/// listed literals, else `$otherwise` (where `$c` is not bound).
///
/// `dims` lists the dimensions with specialised kernels, 1 … 8 (the range every solver and driver uses),
/// so that it is written in one place:
///
/// ```text
/// const_dispatch!(n, dims, |N| lincomb_small::<N>(out, terms, k), _ => generic(out, terms, k, n))
/// const_dispatch!(terms.len(), [1 2 3 4], |T| lincomb_const::<T>(out, terms, k, n), _ => {})
/// ```
macro_rules! const_dispatch {
    ($value:expr, dims, |$c:ident| $body:expr, _ => $otherwise:expr) => {
        $crate::kernel::const_dispatch!($value, [1 2 3 4 5 6 7 8], |$c| $body, _ => $otherwise)
    };
    ($value:expr, [$($lit:literal)*], |$c:ident| $body:expr, _ => $otherwise:expr) => {
        match $value {
            $($lit => {
                const $c: usize = $lit;
                $body
            })*
            _ => $otherwise,
        }
    };
}
pub(crate) use const_dispatch;
