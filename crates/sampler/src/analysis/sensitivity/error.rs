//! Why the estimators refuse: missing, failed or repeated runs, and bad options.

/// Why the estimators refused.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum AnalysisError {
    /// Some runs have no usable output: missing from the table or not finite (failed).
    #[error(
        "cannot analyse: {}; the estimators need every run of the design, and dropping \
         some would bias the indices",
        describe_bad_runs(*.n_failed, failed, *.n_missing, missing)
    )]
    BadRuns {
        /// Runs whose output is not finite (the first 20).
        failed: Vec<u64>,
        /// How many runs have a non-finite output.
        n_failed: u64,
        /// Runs absent from the table (the first 20).
        missing: Vec<u64>,
        /// How many runs are absent.
        n_missing: u64,
    },
    /// The same run appears twice.
    #[error("cannot analyse: run {run} ({place}) appears more than once")]
    DuplicateRun {
        /// Run index.
        run: u64,
        /// Its place, as text.
        place: String,
    },
    /// A row's place is not part of the design.
    #[error("cannot analyse: a row at {place} is not part of the design ({expected})")]
    OutsideDesign {
        /// The place, as text.
        place: String,
        /// What the design contains.
        expected: String,
    },
    /// An option of the analysis is out of range.
    #[error("{key} = {value}: expected {expected}")]
    InvalidOption {
        /// Key of the option.
        key: String,
        /// Its value.
        value: String,
        /// What would have been accepted.
        expected: String,
    },
}

fn describe_bad_runs(n_failed: u64, failed: &[u64], n_missing: u64, missing: &[u64]) -> String {
    let list = |n: u64, runs: &[u64]| {
        let mut s: Vec<String> = runs.iter().map(|r| r.to_string()).collect();
        if n > runs.len() as u64 {
            s.push(format!("and {} more", n - runs.len() as u64));
        }
        s.join(", ")
    };
    let mut parts = Vec::new();
    if n_failed > 0 {
        parts.push(format!(
            "{n_failed} run(s) failed (no finite output): run {}",
            list(n_failed, failed)
        ));
    }
    if n_missing > 0 {
        parts.push(format!(
            "{n_missing} run(s) are missing: run {}",
            list(n_missing, missing)
        ));
    }
    parts.join("; ")
}

/// Runs named at most in an error.
pub(super) const LISTED_RUNS: usize = 20;
