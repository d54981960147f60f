//! # slosh-runner
//!
//! The `slosh` command: study files ([`study`]), parallel, resumable, sharded execution
//! ([`exec`]), Parquet results and summaries ([`results`]), the results directory's
//! manifest ([`manifest`]), figures ([`plot`]), Slurm job arrays ([`slurm`]) and the paper's reproduction
//! ([`report`]).
//!
//! ```no_run
//! use slosh_runner::study::Study;
//! let study = Study::load(std::path::Path::new("studies/example.toml")).unwrap();
//! println!("{} runs", study.design.n_runs());
//! ```
#![deny(missing_docs)]

pub mod cli;
pub mod exec;
pub mod manifest;
pub mod plot;
pub mod report;
pub mod results;
pub mod slurm;
pub mod study;
pub mod summary;
