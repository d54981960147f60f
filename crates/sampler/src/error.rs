//! The crate's error type: every message names the study key, the offending value and what
//! was expected, so that a user can fix the study file without reading the code.

/// Everything that can go wrong while validating a study description or generating a run.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum SamplerError {
    /// A value is out of range or of the wrong shape, e.g.
    /// `maneuver.radius = -5: expected a positive number of metres`.
    #[error("{key} = {value}: expected {expected}")]
    InvalidValue {
        /// Dotted key of the offending entry.
        key: String,
        /// The value as written (or as set by a design).
        value: String,
        /// What would have been accepted.
        expected: String,
    },
    /// A required key is absent.
    #[error("{key} is missing: expected {expected}")]
    Missing {
        /// Dotted key that should have been given.
        key: String,
        /// What it should contain.
        expected: String,
    },
    /// A key that is not known in this place (a factor key, a manoeuvre key of the other kind).
    #[error("{key} = {value}: unknown key{hint}")]
    UnknownKey {
        /// The unknown dotted key.
        key: String,
        /// The value that was attached to it.
        value: String,
        /// Extra explanation, starting with `; ` or empty.
        hint: String,
    },
    /// Two keys that cannot be given together.
    #[error("{key} = {value} conflicts with {other}")]
    Conflict {
        /// One of the keys.
        key: String,
        /// Its value.
        value: String,
        /// The other key (and why).
        other: String,
    },
    /// A recorded speed trace could not be used.
    #[error("speed trace {path}{}: {message}", line.map(|l| format!(", line {l}")).unwrap_or_default())]
    Trace {
        /// File the trace was read from.
        path: String,
        /// 1-based line of the file (header = line 1), where the problem sits on one line.
        line: Option<u64>,
        /// What is wrong.
        message: String,
    },
    /// A random speed profile kept dipping under `v_min`.
    #[error(
        "maneuver.speed_cov = {cov}: the random speed profile fell below v_min = {v_min} m/s in \
         {tries} draws in a row; expected a smaller COV, a longer correlation length or a lower \
         v_min_fraction"
    )]
    ProfileBelowMinimum {
        /// Requested coefficient of variation.
        cov: f64,
        /// The floor, m/s.
        v_min: f64,
        /// How many profiles were drawn.
        tries: u32,
    },
    /// Standard normals whose speed profile dips under the floor: outside the support of the
    /// run's random inputs (see `crate::normals`).
    #[error(
        "the speed profile of these standard normals falls to {min_speed} m/s, below v_min = \
         {v_min} m/s: they lie outside the support of the random profile"
    )]
    OutsideSupport {
        /// The floor, m/s.
        v_min: f64,
        /// The profile's smallest speed, m/s.
        min_speed: f64,
    },
}

impl SamplerError {
    /// Shorthand for [`SamplerError::InvalidValue`].
    pub fn invalid(
        key: impl Into<String>,
        value: impl std::fmt::Display,
        expected: impl Into<String>,
    ) -> Self {
        SamplerError::InvalidValue {
            key: key.into(),
            value: value.to_string(),
            expected: expected.into(),
        }
    }

    /// Shorthand for [`SamplerError::Missing`].
    pub fn missing(key: impl Into<String>, expected: impl Into<String>) -> Self {
        SamplerError::Missing {
            key: key.into(),
            expected: expected.into(),
        }
    }
}

/// Checks that `value` is finite and strictly positive. `key` is formatted only for the
/// error (random designs build roads and manoeuvres for every run).
pub(crate) fn positive(
    key: impl std::fmt::Display,
    value: f64,
    what: &str,
) -> Result<f64, SamplerError> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(SamplerError::invalid(
            key.to_string(),
            value,
            format!("a positive number of {what}"),
        ))
    }
}

/// Checks that `value` is finite and not negative (`key` formatted only for the error).
pub(crate) fn non_negative(
    key: impl std::fmt::Display,
    value: f64,
    what: &str,
) -> Result<f64, SamplerError> {
    if value.is_finite() && value >= 0.0 {
        Ok(value)
    } else {
        Err(SamplerError::invalid(
            key.to_string(),
            value,
            format!("a non-negative number of {what}"),
        ))
    }
}
