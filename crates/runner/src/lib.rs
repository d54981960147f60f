//! # slosh-runner
//!
//! The `slosh` command, layered so that every module depends only on the ones listed before
//! it:
//!
//! * [`error`], [`input`], [`atomic`], [`shard`], [`stats`]: the user errors (exit code 2),
//!   bounded reads of the files a user gives, the one atomic writer of every file slosh
//!   writes, a study's split across processes, and the confidence intervals of summary
//!   statistics;
//! * [`metrics`], [`results`]: a run's metrics and the one table of their columns, and the
//!   Parquet parts of every run;
//! * [`study`] with [`budget`]: study files, resolved and validated once, with their resource
//!   estimates and step checks;
//! * [`summary`]: the per-cell summary built from the parts in bounded memory;
//! * [`manifest`], [`lock`]: what a results directory holds, and its one writer (per shard);
//! * [`exec`]: parallel, resumable, sharded execution of a study;
//! * [`plot`], [`show`], [`slurm`]: figures, the summary as a table, and Slurm job arrays;
//! * [`paper`]: the reproduction of the source paper, one file per part of its report;
//! * [`analysis`]: the drivers and writers of the analyses built on whole studies
//!   (sensitivity indices, rare-event probabilities by subset simulation);
//! * [`cli`]: the command line.
//!
//! The analyses built on whole studies (sensitivity indices, rare-event probabilities) keep
//! their designs and estimators in `slosh_sampler::analysis`, as pure functions of the runs;
//! their drivers and writers are in [`analysis`], beside [`paper`].
//!
//! ```no_run
//! use slosh_runner::study::Study;
//! let study = Study::load(std::path::Path::new("studies/example.toml")).unwrap();
//! println!("{} runs", study.design.n_runs());
//! ```
#![deny(missing_docs)]

pub mod analysis;
pub mod atomic;
pub mod budget;
pub mod cli;
pub mod error;
pub mod exec;
pub mod input;
pub mod liquids;
pub mod lock;
pub mod manifest;
pub mod metrics;
pub mod paper;
pub mod plot;
pub mod response;
pub mod results;
pub mod shard;
pub mod show;
pub mod slurm;
pub mod stats;
pub mod study;
pub mod summary;
pub mod vehicle_reading;
