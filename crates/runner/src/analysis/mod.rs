//! Analyses of a study's runs as a whole, driven from a results directory: each reads the
//! run parts, calls the pure estimators of `slosh_sampler::analysis` and writes its tables
//! and figure beside the runs.
//!
//! * [`sensitivity`]: Sobol' indices of a Saltelli design and Morris statistics of a
//!   trajectory design (`sensitivity.parquet`, `sensitivity_s2.parquet`, `morris.parquet`,
//!   `sensitivity.png`), at the end of `slosh run` and by `slosh analyze`.

pub mod sensitivity;
