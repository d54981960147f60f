//! Error types of the plant and the steppers.

use thiserror::Error;

/// A parameter that is out of range or not finite.
///
/// The message names the parameter, the value and what is expected, so that a study file's
/// author can find and fix it.
#[derive(Debug, Clone, PartialEq, Error)]
#[error("{field} = {}: expected {expected}", shown(*value))]
pub struct ParamError {
    /// The parameter's name as a user writes it (e.g. `tank.fill`).
    pub field: String,
    /// The offending value.
    pub value: f64,
    /// What would have been accepted.
    pub expected: String,
}

/// A value as a person reads it: as written for ordinary magnitudes, in scientific notation
/// for huge or tiny ones (`1e308`, not 309 digits).
pub fn shown(value: f64) -> String {
    let a = value.abs();
    if a != 0.0 && a.is_finite() && !(1e-6..1e15).contains(&a) {
        format!("{value:e}")
    } else {
        format!("{value}")
    }
}

impl ParamError {
    pub(crate) fn new(field: impl Into<String>, value: f64, expected: impl Into<String>) -> Self {
        Self {
            field: field.into(),
            value,
            expected: expected.into(),
        }
    }
}

/// Checks shared by every parameter constructor.
pub(crate) fn positive(field: &str, value: f64) -> Result<f64, ParamError> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(ParamError::new(field, value, "a finite number > 0"))
    }
}

/// Largest magnitude of a physical parameter: products of a few of them (moments,
/// stiffness sums) must stay finite, and no tanker comes near it in any SI unit used here.
pub const MAX_PARAMETER_MAGNITUDE: f64 = 1e12;

/// Checks that `|value| <= MAX_PARAMETER_MAGNITUDE` (the parameter's own range is checked
/// separately).
pub(crate) fn at_most_magnitude(field: &str, value: f64) -> Result<f64, ParamError> {
    if value.abs() <= MAX_PARAMETER_MAGNITUDE {
        Ok(value)
    } else {
        Err(ParamError::new(
            field,
            value,
            "a magnitude of at most 1e12 (larger values overflow the model's products)",
        ))
    }
}

/// Smallest magnitude of a physical parameter other than 0: products of several of them
/// (a liquid's mass from its fill, density and size, then its inertia) must stay normal
/// numbers, and no tanker comes near it in any SI unit used here.
pub const MIN_PARAMETER_MAGNITUDE: f64 = 1e-12;

/// Checks that `value` is 0 or `|value| >= MIN_PARAMETER_MAGNITUDE` (the parameter's own
/// range is checked separately).
pub(crate) fn zero_or_at_least_magnitude(field: &str, value: f64) -> Result<f64, ParamError> {
    if value == 0.0 || !value.is_finite() || value.abs() >= MIN_PARAMETER_MAGNITUDE {
        Ok(value)
    } else {
        Err(ParamError::new(
            field,
            value,
            "a magnitude of at least 1e-12, if not 0 (smaller values underflow the model's products)",
        ))
    }
}

/// Both magnitude bounds: [`at_most_magnitude`] and [`zero_or_at_least_magnitude`].
pub(crate) fn in_magnitude(field: &str, value: f64) -> Result<f64, ParamError> {
    at_most_magnitude(field, value)?;
    zero_or_at_least_magnitude(field, value)
}

pub(crate) fn non_negative(field: &str, value: f64) -> Result<f64, ParamError> {
    if value.is_finite() && value >= 0.0 {
        Ok(value)
    } else {
        Err(ParamError::new(field, value, "a finite number >= 0"))
    }
}

pub(crate) fn in_closed_unit(field: &str, value: f64) -> Result<f64, ParamError> {
    if value.is_finite() && (0.0..=1.0).contains(&value) {
        Ok(value)
    } else {
        Err(ParamError::new(field, value, "a number in [0, 1]"))
    }
}

pub(crate) fn in_open_unit(field: &str, value: f64) -> Result<f64, ParamError> {
    if value.is_finite() && value > 0.0 && value < 1.0 {
        Ok(value)
    } else {
        Err(ParamError::new(
            field,
            value,
            "a number strictly between 0 and 1",
        ))
    }
}

/// Which plane of the model.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Plane {
    /// The roll (lateral) plane.
    Roll,
    /// The pitch (longitudinal) plane.
    Pitch,
}

impl Plane {
    /// `"roll"` or `"pitch"`.
    pub fn as_str(self) -> &'static str {
        match self {
            Plane::Roll => "roll",
            Plane::Pitch => "pitch",
        }
    }
}

impl std::fmt::Display for Plane {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

/// Why a simulation stopped before its end.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum SimError {
    /// The state grew without bound (an unstable scheme) or became non-finite.
    #[error(
        "the {plane} plane diverged at t = {time:.3} s under the {scheme} scheme \
         (|state| beyond physical bounds){hint}"
    )]
    Diverged {
        /// Simulated time at which divergence was detected, s.
        time: f64,
        /// The plane that diverged.
        plane: Plane,
        /// The scheme's name.
        scheme: &'static str,
        /// Extra advice (empty or starting with "; ").
        hint: String,
    },
    /// The input history is inconsistent (lengths differ, non-finite samples, ...).
    #[error("invalid input history: {0}")]
    InvalidInput(String),
}

/// Any error of this crate.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum CoreError {
    /// A parameter is out of range.
    #[error(transparent)]
    Param(#[from] ParamError),
    /// A simulation failed.
    #[error(transparent)]
    Sim(#[from] SimError),
}
