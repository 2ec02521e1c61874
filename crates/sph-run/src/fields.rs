//! A scene value refused: the field's path and what is wrong with it, and
//! the checks of single values that every part of a scene shares.

/// A scene value refused: the path of its field (as `--set` names it) and
/// what is wrong with it.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("field `{field}`: {message}")]
pub struct FieldError {
    /// The field's path, e.g. `walls[1].motion.velocity`.
    pub field: String,
    /// What is wrong, with the value found.
    pub message: String,
}

impl FieldError {
    /// The error for `field`.
    pub fn new(field: impl Into<String>, message: impl Into<String>) -> Self {
        Self {
            field: field.into(),
            message: message.into(),
        }
    }
}

/// The result of a check.
pub type Check = Result<(), FieldError>;

/// Refuses `field` with `message`.
pub fn fail(field: impl Into<String>, message: impl Into<String>) -> Check {
    Err(FieldError::new(field.into(), message))
}

/// `field`'s value `v` must be a finite number.
pub fn finite(field: &str, v: f64) -> Check {
    if v.is_finite() {
        Ok(())
    } else {
        fail(field, format!("must be a finite number, got {v}"))
    }
}

/// `field`'s value `v` must be finite and positive.
pub fn positive(field: &str, v: f64) -> Check {
    finite(field, v)?;
    if v > 0.0 {
        Ok(())
    } else {
        fail(field, format!("must be positive, got {v}"))
    }
}

/// `field`'s value `v` must be finite and not negative.
pub fn non_negative(field: &str, v: f64) -> Check {
    finite(field, v)?;
    if v >= 0.0 {
        Ok(())
    } else {
        fail(field, format!("must not be negative, got {v}"))
    }
}
