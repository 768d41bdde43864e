//! Number formatting for tables, tick labels and the slides' printed values.
//!
//! Tick labels carry at most four significant digits and never show rounding noise (1e-6, not
//! 9.999999e-7); log axes are labelled by powers of ten.

/// `v` with at most `digits` significant digits, trailing zeros removed: plain decimals when the rounded
/// value needs no padding zeros before the decimal point (1e-4 ≤ |v| < 10^digits), `1.5e-7` and `1.235e5`
/// style otherwise, so a label never suggests more digits than it carries.
pub fn sig(v: f64, digits: usize) -> String {
    if !v.is_finite() {
        return format!("{v}");
    }
    if v == 0.0 {
        return "0".into();
    }
    let digits = digits.max(1);
    let a = v.abs();
    // Round first, so that 9.99996 at four digits becomes 10 (and not 10.00).
    let s = format!("{:.*e}", digits - 1, v);
    let (mant, exp) = s.split_once('e').expect("exponent format");
    let exp: i32 = exp.parse().expect("exponent");
    // `a` is tested as well as `exp` because rounding can carry into the next decade (9.99996 → 1.000e1).
    if a >= 1e-4 && (-4..digits as i32).contains(&exp) {
        let decimals = (digits as i32 - 1 - exp).max(0) as usize;
        let rounded: f64 = s.parse().expect("number");
        trim_zeros(&format!("{rounded:.decimals$}"))
    } else {
        format!("{}e{exp}", trim_zeros(mant))
    }
}

fn trim_zeros(s: &str) -> String {
    if s.contains('.') {
        let t = s.trim_end_matches('0').trim_end_matches('.');
        if t == "-0" { "0".into() } else { t.into() }
    } else {
        s.into()
    }
}

/// Ticks of a linear axis over [lo, hi]: multiples of 1, 2 or 5 × 10ᵏ, about `target` of them.
pub fn linear_ticks(lo: f64, hi: f64, target: usize) -> Vec<f64> {
    if !(lo.is_finite() && hi.is_finite()) || hi <= lo {
        return vec![lo];
    }
    let raw = (hi - lo) / target.max(1) as f64;
    let mag = 10f64.powf(raw.log10().floor());
    // The 1-2-5 step whose tick count is closest to the target (ties to the coarser step).
    let count = |s: f64| ((hi / s).floor() - (lo / s).ceil() + 1.0).max(0.0);
    let step = [1.0, 2.0, 5.0, 10.0]
        .iter()
        .map(|m| m * mag)
        .min_by(|a, b| {
            let (da, db) = (
                (count(*a) - target as f64).abs(),
                (count(*b) - target as f64).abs(),
            );
            da.total_cmp(&db).then(b.total_cmp(a))
        })
        .unwrap_or(mag);
    let first = (lo / step - 1e-9).ceil() as i64;
    let last = (hi / step + 1e-9).floor() as i64;
    (first..=last)
        .map(|i| {
            let v = i as f64 * step;
            // Snap to the step's decimal grid so labels never show 0.30000000000000004.
            let dec = (-step.log10().floor()).max(0.0) as i32;
            let p = 10f64.powi(dec);
            (v * p).round() / p
        })
        .collect()
}

/// Label of a linear tick (at most four significant digits).
pub fn tick_label(v: f64) -> String {
    sig(v, 4)
}

/// Labels of powers of ten 10ᵏ for the exponents `ks`: decimals (0.01 … 1000) when every exponent allows,
/// `1e-6` style for all of them otherwise, so one axis never mixes the two.
pub fn pow10_labels(ks: &[i32]) -> Vec<String> {
    let plain = ks.iter().all(|k| (-2..=3).contains(k));
    ks.iter()
        .map(|&k| {
            if plain {
                // Written out, not formatted from the float, so 1000 stays "1000" at one digit.
                if k >= 0 {
                    format!("1{}", "0".repeat(k as usize))
                } else {
                    format!("0.{}1", "0".repeat((-k - 1) as usize))
                }
            } else {
                format!("1e{k}")
            }
        })
        .collect()
}

/// Label of the power of ten 10ᵏ, in the `1e-6` style.
pub fn pow10_label(k: i32) -> String {
    format!("1e{k}")
}

/// Number of decimals printed in a value as the slides print it ("24.82" → 2, "263.0" → 1).
pub fn printed_decimals(printed: &str) -> usize {
    printed.split_once('.').map_or(0, |(_, d)| d.len())
}

/// `true` when `computed` differs from the printed value by more than one unit in its last printed digit.
pub fn differs_from_printed(computed: f64, printed: &str) -> bool {
    let Ok(p) = printed.parse::<f64>() else {
        return true;
    };
    let unit = 10f64.powi(-(printed_decimals(printed) as i32));
    // A relative slack of 1e-9 keeps a difference of exactly one unit from being flagged by rounding.
    (computed - p).abs() > unit * (1.0 + 1e-9)
}

/// Number of significant digits in a numeric label (`"0.0125"` → 3, `"1e-6"` → 1, `"1200"` → 2).
/// `None` if the text is not a number.
pub fn significant_digits(label: &str) -> Option<usize> {
    let s = label.trim().replace('\u{2212}', "-");
    s.parse::<f64>().ok()?;
    let mant = s.split(['e', 'E']).next()?;
    let digits: String = mant.chars().filter(|c| c.is_ascii_digit()).collect();
    let t = digits.trim_start_matches('0');
    let t = if mant.contains('.') {
        t
    } else {
        t.trim_end_matches('0')
    };
    Some(t.len().max(1))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sig_rounds_and_trims() {
        assert_eq!(sig(9.999999e-7, 4), "1e-6");
        assert_eq!(sig(0.30000000000000004, 4), "0.3");
        assert_eq!(sig(141.63005, 6), "141.63");
        assert_eq!(sig(-2.5, 4), "-2.5");
        assert_eq!(sig(123456.0, 4), "1.235e5");
        assert_eq!(sig(0.0, 4), "0");
        assert_eq!(sig(9.99996, 4), "10");
    }

    #[test]
    fn ticks_are_clean() {
        assert_eq!(
            linear_ticks(0.0, 1.0, 5),
            vec![0.0, 0.2, 0.4, 0.6, 0.8, 1.0]
        );
        let t = linear_ticks(-5.0, 2.0, 7);
        assert!(t.contains(&-5.0) && t.contains(&2.0));
        for v in linear_ticks(0.0, 0.7, 7) {
            assert!(significant_digits(&tick_label(v)).unwrap() <= 4);
        }
    }

    #[test]
    fn printed_comparison() {
        assert!(differs_from_printed(262.039, "263.0"));
        assert!(!differs_from_printed(144.636, "144.63"));
        assert!(!differs_from_printed(24.825, "24.82"));
        assert!(!differs_from_printed(46.159, "46.2"));
    }

    #[test]
    fn digit_count() {
        assert_eq!(significant_digits("0.0125"), Some(3));
        assert_eq!(significant_digits("1e-6"), Some(1));
        assert_eq!(significant_digits("1200"), Some(2));
        assert_eq!(significant_digits("12.345"), Some(5));
        assert_eq!(significant_digits("Re"), None);
        assert_eq!(pow10_labels(&[-1, 0, 1]), vec!["0.1", "1", "10"]);
        assert_eq!(pow10_labels(&[-2, 3]), vec!["0.01", "1000"]);
        assert_eq!(pow10_labels(&[-6, 0]), vec!["1e-6", "1e0"]);
    }
}
