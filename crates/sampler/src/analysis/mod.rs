//! Estimators that work on a study's runs rather than on one run: each method is one module,
//! pure (no I/O), driven by a caller that evaluates the runs.
//!
//! * [`subset`]: probabilities of rare events by subset simulation.

pub mod subset;
