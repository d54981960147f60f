//! A factor of a study's design as its results record it (the manifest, the parts' columns).

/// One factor of the design: its key, and the names of its levels for a categorical factor
/// (whose design values are then the level indices 0, 1, ...).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Factor {
    /// Dotted key, e.g. `tank.fill`.
    pub key: String,
    /// Level names of a categorical factor.
    pub labels: Option<Vec<String>>,
    /// Whether the levels were given as `{ logspace = [a, b, n] }` (figures then draw the
    /// factor on a log axis). Absent from manifests written before it was recorded.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub log_spaced: bool,
}
