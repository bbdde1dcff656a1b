//! Validation of user-supplied parameters: every failure names the field and the fix.

use thiserror::Error;

/// A parameter or initial state that the models cannot accept.
#[derive(Debug, Clone, PartialEq, Error)]
#[error("{field}{}: {why}", self.value.map(|v| format!(" = {}", show(v))).unwrap_or_default())]
pub struct ParamError {
    pub field: &'static str,
    /// The offending number, if the field is a number.
    pub value: Option<f64>,
    pub why: String,
}

/// A number as a message shows it: plainly, or in scientific notation when very large or small
/// (1e308, not its 309 digits).
pub fn show(v: f64) -> String {
    if v != 0.0 && (v.abs() >= 1e6 || v.abs() < 1e-4) {
        format!("{v:e}")
    } else {
        format!("{v}")
    }
}

impl ParamError {
    pub fn new(field: &'static str, value: f64, why: impl Into<String>) -> Self {
        Self { field, value: Some(value), why: why.into() }
    }
    /// A non-numeric field (a name, a choice).
    pub fn choice(field: &'static str, why: impl Into<String>) -> Self {
        Self { field, value: None, why: why.into() }
    }
}

/// `value` must be a finite number.
pub fn finite(field: &'static str, value: f64) -> Result<f64, ParamError> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(ParamError::new(field, value, "must be a finite number"))
    }
}

/// `value` must be finite and > 0.
pub fn positive(field: &'static str, value: f64) -> Result<f64, ParamError> {
    finite(field, value)?;
    if value > 0.0 {
        Ok(value)
    } else {
        Err(ParamError::new(field, value, "must be greater than zero"))
    }
}

/// `value` must be finite and >= 0.
pub fn non_negative(field: &'static str, value: f64) -> Result<f64, ParamError> {
    finite(field, value)?;
    if value >= 0.0 {
        Ok(value)
    } else {
        Err(ParamError::new(field, value, "must not be negative"))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_the_field_and_the_rule() {
        let e = positive("k", -3.0).unwrap_err();
        assert_eq!(e.to_string(), "k = -3: must be greater than zero");
        assert!(finite("c", f64::NAN).unwrap_err().to_string().contains("finite"));
        assert!(non_negative("c", 0.0).is_ok());
    }
}
