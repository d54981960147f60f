//! The user errors of the `slosh` command, which exit with code 2.

/// A bad command line or results folder: a user error (exit code 2).
#[derive(Debug, thiserror::Error)]
#[error("{0}")]
pub struct UsageError(pub String);
