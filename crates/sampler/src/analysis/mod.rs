//! Analyses of a finished study's runs: pure estimators beside the designs they need.
//!
//! * [`sensitivity`]: the Saltelli design and Sobol' indices (S1, ST, S2) with bootstrap and
//!   scramble intervals;
//! * [`morris`]: the Morris trajectory design and elementary-effects screening;
//! * [`metric`]: the metrics analysed, run columns and indicator expressions.

pub mod metric;
pub mod morris;
pub mod sensitivity;
