//! How a subset simulation stops short of its estimate, and why it refuses.

/// The error type an evaluator returns.
pub type BoxError = Box<dyn std::error::Error + Send + Sync>;

/// Everything that stops a subset simulation.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum SubsetError {
    /// A setting is out of range.
    #[error("{key} = {value}: expected {expected}")]
    InvalidSetting {
        /// The setting's study key.
        key: &'static str,
        /// The value given.
        value: String,
        /// What would have been accepted.
        expected: &'static str,
    },
    /// A level's threshold cut off no sample: the metric does not get closer to the event.
    #[error(
        "the metric cannot be driven to the threshold {threshold}: level {level} stalled at \
         {reached} (P(Y >= {reached}) = {probability:.3e}), where at least {tied} of its \
         {samples} samples tie; the largest value seen is {largest}"
    )]
    Stalled {
        /// The level that stalled.
        level: u32,
        /// Its threshold `b_j` (the highest reached).
        reached: f64,
        /// Estimated `P(Y >= reached)`: that of the levels before the stalled one, all of
        /// whose samples are at or above `reached` (the last point of the tail curve).
        probability: f64,
        /// Samples of the level at or above `reached` (all of them).
        tied: usize,
        /// Samples per level.
        samples: usize,
        /// The largest value evaluated.
        largest: f64,
        /// The event's threshold `y*`.
        threshold: f64,
    },
    /// `max_levels` levels did not reach the threshold.
    #[error(
        "{levels} levels (design.max_levels) reached {reached} (P(Y >= {reached}) = \
         {probability:.3e}), not the threshold {threshold}: P(Y >= {threshold}) is below that, \
         or more levels are needed"
    )]
    LevelLimit {
        /// Levels completed.
        levels: usize,
        /// The last threshold `b_j`.
        reached: f64,
        /// Estimated `P(Y >= reached)` (the tail curve at `reached`), an estimated upper
        /// bound of the event's probability.
        probability: f64,
        /// The event's threshold `y*`.
        threshold: f64,
    },
    /// No `u` inside the support in [`MAX_SUPPORT_DRAWS`] draws of a level-0 sample.
    #[error(
        "sample {sample}: {draws} draws in a row fell outside the support of the random inputs \
         (e.g. a speed profile below v_min)"
    )]
    NoSupport {
        /// The level-0 sample.
        sample: u64,
        /// Draws made.
        draws: u32,
    },
    /// The evaluator failed.
    #[error("evaluating the limit state: {0}")]
    Evaluation(#[source] BoxError),
    /// The evaluator returned a batch of the wrong length.
    #[error("the evaluator returned {got} values for a batch of {expected}")]
    BatchLength {
        /// Candidates in the batch.
        expected: usize,
        /// Values returned.
        got: usize,
    },
    /// The evaluator returned NaN.
    #[error("sample {sample}: the limit state is NaN")]
    NotANumber {
        /// The sample.
        sample: u64,
    },
    /// A state saved by a study with other settings.
    #[error("the saved state belongs to a subset simulation with other settings ({what})")]
    StateMismatch {
        /// The setting that differs.
        what: &'static str,
    },
    /// [`SubsetSimulation::step`] on a state that has converged.
    #[error("the subset simulation has converged; nothing is left to run")]
    Finished,
}
