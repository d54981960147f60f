//! Analyses of a study's runs as a whole: each method is one module, its design (where it
//! needs one) beside its estimator, pure (no I/O), driven by a caller that evaluates the runs.
//!
//! * [`sensitivity`]: the Saltelli design and Sobol' indices (S1, ST, S2) with bootstrap and
//!   scramble intervals;
//! * [`morris`]: the Morris trajectory design and elementary-effects screening;
//! * [`metric`]: the metrics analysed, run columns and indicator expressions;
//! * [`subset`]: probabilities of rare events by subset simulation.

pub mod metric;
pub mod morris;
pub mod sensitivity;
pub mod subset;
