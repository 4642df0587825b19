//! Range checks of config values: every value is checked against the range it may take, and a
//! bad one is refused naming the field, the value and that range (the caller adds the file).

use std::fmt::Display;

/// A config value outside its allowed range (or not a finite number).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("`{field}` is {value}, expected {expected}")]
pub struct RangeError {
    /// The field, dotted (`planner.turn_deg`).
    pub field: String,
    /// The value found.
    pub value: String,
    /// The allowed range.
    pub expected: String,
}

/// A finite `v` in `lo..=hi`.
pub fn check_f32(field: &str, v: f32, lo: f32, hi: f32) -> Result<(), RangeError> {
    check_finite_in(field, v, lo, hi)
}

/// A finite `v` in `lo..=hi`.
pub fn check_f64(field: &str, v: f64, lo: f64, hi: f64) -> Result<(), RangeError> {
    check_finite_in(field, v, lo, hi)
}

/// A finite `v` in `lo..=hi`, compared as `f64`, shown as given (an `f32` 0.1 stays "0.1").
fn check_finite_in<T: Into<f64> + Display + Copy>(
    field: &str,
    v: T,
    lo: T,
    hi: T,
) -> Result<(), RangeError> {
    let x = v.into();
    if x.is_finite() && x >= lo.into() && x <= hi.into() {
        return Ok(());
    }
    Err(RangeError {
        field: field.into(),
        value: v.to_string(),
        expected: format!("a finite number in {lo}..={hi}"),
    })
}

/// A finite `v` with `0 < v <= hi` (a positive scale, a learning rate), `f32` or `f64`.
pub fn check_positive<T: Into<f64> + Display + Copy>(
    field: &str,
    v: T,
    hi: T,
) -> Result<(), RangeError> {
    let (x, h) = (v.into(), hi.into());
    if x.is_finite() && x > 0.0 && x <= h {
        return Ok(());
    }
    Err(RangeError {
        field: field.into(),
        value: v.to_string(),
        expected: format!("a finite number in (0, {hi}]"),
    })
}

/// A count `v` in `lo..=hi`.
pub fn check_count<T: PartialOrd + Display + Copy>(
    field: &str,
    v: T,
    lo: T,
    hi: T,
) -> Result<(), RangeError> {
    if v >= lo && v <= hi {
        return Ok(());
    }
    Err(RangeError {
        field: field.into(),
        value: v.to_string(),
        expected: format!("{lo}..={hi}"),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nan_infinity_and_out_of_range_values_are_named() {
        assert!(check_f32("a", 0.5, 0.0, 1.0).is_ok());
        let e = check_f32("map.camera.tilt_deg", f32::NAN, -89.0, 89.0).unwrap_err();
        assert_eq!(
            e.to_string(),
            "`map.camera.tilt_deg` is NaN, expected a finite number in -89..=89"
        );
        assert!(check_f32("x", f32::INFINITY, 0.0, 1e9).is_err());
        let e = check_f32("r", 0.1, 0.5, 10.0).unwrap_err();
        assert_eq!(e.value, "0.1");
        assert!(check_positive("adam_eps", -1.0, 1.0).is_err());
        assert!(check_positive("adam_eps", 0.0f32, 1.0).is_err());
        assert_eq!(check_positive("e", f32::NAN, 1.0).unwrap_err().value, "NaN");
        let e = check_count("stuck_window", 0usize, 1, 10_000).unwrap_err();
        assert_eq!(e.to_string(), "`stuck_window` is 0, expected 1..=10000");
    }
}
