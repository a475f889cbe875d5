//! Checks of scalar parameters, shared by every crate of the family.
//!
//! Settings structs (`DlsSettings`, `SimSettings`, …) validate their fields with these
//! functions, so that one rule has one wording everywhere. Each crate turns an
//! [`InvalidParameter`] into its own error type (`impl From<InvalidParameter>`), keeping the
//! parameter's name, its value and the rule it broke.
//!
//! ```
//! use cc_kinematics::param::{self, InvalidParameter};
//!
//! assert_eq!(param::positive("rate [Hz]", 100.0), Ok(100.0));
//! let e: InvalidParameter = param::positive("rate [Hz]", f64::NAN).unwrap_err();
//! assert_eq!(e.to_string(), "rate [Hz] = NaN: must be positive and finite");
//! ```

use crate::math::Real;

/// A number as messages show it: the shortest text that reads back as the same value, in
/// exponent form outside `[1e-4, 1e15)` (`1e308`, not 309 digits; `1e-9`, not `0.000000001`).
///
/// ```
/// use cc_kinematics::param::Shown;
///
/// assert_eq!(Shown(1e308).to_string(), "1e308");
/// assert_eq!(Shown(0.25).to_string(), "0.25");
/// assert_eq!(Shown(-3e-9).to_string(), "-3e-9");
/// assert_eq!(Shown(f64::NAN).to_string(), "NaN");
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Shown(pub Real);

impl std::fmt::Display for Shown {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let v = self.0;
        if v == 0.0 || !v.is_finite() || (1e-4..1e15).contains(&v.abs()) {
            write!(f, "{v}")
        } else {
            write!(f, "{v:e}")
        }
    }
}

/// A scalar parameter that broke its rule: which one, its value, and the rule.
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
#[error("{name} = {}: {rule}", Shown(*value))]
pub struct InvalidParameter {
    /// The parameter's name as the caller knows it (a field name, with its unit where useful).
    pub name: &'static str,
    /// The value given.
    pub value: Real,
    /// The rule it broke, e.g. `"must be positive and finite"`.
    pub rule: &'static str,
}

impl InvalidParameter {
    /// A parameter `name` whose `value` broke `rule`.
    pub const fn new(name: &'static str, value: Real, rule: &'static str) -> Self {
        Self { name, value, rule }
    }
}

/// `value` if it is finite.
///
/// # Errors
/// [`InvalidParameter`] with the rule `"must be finite"` for NaN and infinities.
pub fn finite(name: &'static str, value: Real) -> Result<Real, InvalidParameter> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(InvalidParameter::new(name, value, "must be finite"))
    }
}

/// `value` if it is finite and `> 0`.
///
/// # Errors
/// [`InvalidParameter`] with the rule `"must be positive and finite"`.
pub fn positive(name: &'static str, value: Real) -> Result<Real, InvalidParameter> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(InvalidParameter::new(
            name,
            value,
            "must be positive and finite",
        ))
    }
}

/// `value` if it is finite and `≥ 0`.
///
/// # Errors
/// [`InvalidParameter`] with the rule `"must be finite and not negative"`.
pub fn non_negative(name: &'static str, value: Real) -> Result<Real, InvalidParameter> {
    if value.is_finite() && value >= 0.0 {
        Ok(value)
    } else {
        Err(InvalidParameter::new(
            name,
            value,
            "must be finite and not negative",
        ))
    }
}

/// `value` if it lies in `[0, 1]`.
///
/// # Errors
/// [`InvalidParameter`] with the rule `"must lie in [0, 1]"` (NaN included).
pub fn fraction(name: &'static str, value: Real) -> Result<Real, InvalidParameter> {
    if (0.0..=1.0).contains(&value) {
        Ok(value)
    } else {
        Err(InvalidParameter::new(name, value, "must lie in [0, 1]"))
    }
}

/// `value` if it is finite and at most `max` (`value` may be negative: combine with
/// [`positive`] where it must not be).
///
/// # Errors
/// [`InvalidParameter`] with the caller's `rule` (say what the bound is and why, e.g.
/// `"must be at most 0.01 s (the motor's time constant is 29 ms)"`).
pub fn at_most(
    name: &'static str,
    value: Real,
    max: Real,
    rule: &'static str,
) -> Result<Real, InvalidParameter> {
    if value.is_finite() && value <= max {
        Ok(value)
    } else {
        Err(InvalidParameter::new(name, value, rule))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rules_hold_at_their_edges() {
        assert!(positive("x", 0.0).is_err());
        assert!(positive("x", Real::INFINITY).is_err());
        assert_eq!(positive("x", 1e-300), Ok(1e-300));
        assert_eq!(non_negative("x", 0.0), Ok(0.0));
        assert!(non_negative("x", -0.0).is_ok());
        assert!(non_negative("x", -1e-300).is_err());
        assert!(non_negative("x", Real::NAN).is_err());
        assert!(finite("x", Real::NEG_INFINITY).is_err());
        assert_eq!(fraction("x", 1.0), Ok(1.0));
        assert!(fraction("x", 1.0 + Real::EPSILON).is_err());
        assert!(fraction("x", Real::NAN).is_err());
        assert_eq!(at_most("dt", 0.01, 0.01, "too long"), Ok(0.01));
        let e = at_most("dt", 0.02, 0.01, "too long").unwrap_err();
        assert_eq!((e.name, e.value, e.rule), ("dt", 0.02, "too long"));
        assert!(at_most("dt", Real::NAN, 0.01, "too long").is_err());
    }
}
