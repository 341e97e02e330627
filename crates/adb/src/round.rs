//! Rounding a measured maximum to 0.1 lx before it is compared with a limit.
//!
//! The rounding is **decimal**: the value's shortest decimal representation (the one Rust prints,
//! which reads back to the same `f64`) is rounded at the first decimal, ties up. So 3.15 lx is
//! 3.2 lx (and fails a 3.1 lx limit) although the binary double nearest 3.15 is
//! 3.149 999 999 999 999 91, which exact binary rounding (Python's `round(x, 1)`) takes to
//! 3.1. Round-half-even gives the same result at the limits of the track
//! test (3.15 → 3.2, 18.95 → 19.0). `docs/adb.md` says which rule is cited for this and how sure
//! that is.

/// `x` (≥ 0, finite) rounded to tenths by decimal rounding, ties up, as a whole number of
/// tenths (3.15 → 32). None for a negative or non-finite value.
pub fn tenths_decimal(x: f64) -> Option<i64> {
    if !(x.is_finite() && x >= 0.0) {
        return None;
    }
    if x >= 1e15 {
        // Far past any limit; every digit after the point is already gone from the double.
        return Some((x * 10.0) as i64);
    }
    // Display of an f64 is its shortest round-trip decimal, never in exponent form.
    let text = format!("{x}");
    let (int_part, frac) = text.split_once('.').unwrap_or((&text, ""));
    let whole: i64 = int_part.parse().ok()?;
    let mut digits = frac.bytes().map(|b| i64::from(b - b'0'));
    let first = digits.next().unwrap_or(0);
    let second = digits.next().unwrap_or(0);
    Some(whole * 10 + first + i64::from(second >= 5))
}

/// [`tenths_decimal`] as lux (3.15 → 3.2), for printing.
pub fn lx_from_tenths(tenths: i64) -> f64 {
    tenths as f64 / 10.0
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn decimal_rounding_at_the_limits() {
        // The doubles nearest 3.15 and 18.95 lie just below them (their exact expansions begin
        // 3.149 999… and 18.949 999…); decimal rounding still goes up.
        assert_eq!(tenths_decimal(3.15), Some(32));
        assert_eq!(tenths_decimal(18.95), Some(190));
        assert_eq!(tenths_decimal(3.149_999), Some(31));
        assert_eq!(tenths_decimal(3.1), Some(31));
        assert_eq!(tenths_decimal(0.25), Some(3));
        assert_eq!(tenths_decimal(0.249_999_999_9), Some(2));
        assert_eq!(tenths_decimal(0.0), Some(0));
        assert_eq!(tenths_decimal(0.000_000_1), Some(0));
        assert_eq!(tenths_decimal(0.05), Some(1));
        assert_eq!(tenths_decimal(12345.96), Some(123_460));
        assert_eq!(tenths_decimal(f64::NAN), None);
        assert_eq!(tenths_decimal(-0.1), None);
        assert_eq!(lx_from_tenths(32), 3.2);
    }
}
