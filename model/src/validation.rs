//! The one validation error of the model's inputs: which field, the value given and the
//! allowed range. Scenes, population specs, disc parameters, envelope inputs and the SPH
//! hand-off policy wrap it in their own error enums, which add only where the input came from.

use serde::{Deserialize, Serialize};
use std::fmt::Display;

/// An input value outside its allowed range.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error, Serialize, Deserialize)]
#[error("invalid `{field}` = {value} (allowed: {allowed})")]
pub struct Invalid {
    /// The field as written in the input (e.g. `nbody.dt`, `sph.gamma_min`).
    pub field: String,
    /// The value given, as text.
    pub value: String,
    /// The allowed range or set, human-readable.
    pub allowed: String,
}

impl Invalid {
    /// `value` of `field` is not in `allowed`.
    pub fn new(field: impl Into<String>, value: impl Display, allowed: impl Into<String>) -> Self {
        Invalid {
            field: field.into(),
            value: value.to_string(),
            allowed: allowed.into(),
        }
    }
}

/// `Ok` when `ok` holds and `value` is finite, else the [`Invalid`] naming `field`.
pub fn check(field: &str, value: f64, ok: bool, allowed: &str) -> Result<(), Invalid> {
    if ok && value.is_finite() {
        Ok(())
    } else {
        Err(Invalid::new(field, value, allowed))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_field_value_and_range() {
        let e = check("disc.alpha", -1.0, false, "> 0").unwrap_err();
        assert_eq!(e.to_string(), "invalid `disc.alpha` = -1 (allowed: > 0)");
        assert!(check("x", f64::NAN, true, "finite").is_err());
        assert!(check("x", 1.0, true, "finite").is_ok());
    }
}
