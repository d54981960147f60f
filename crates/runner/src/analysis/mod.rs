//! The analyses built on whole studies: their drivers and writers. The designs and
//! estimators themselves are pure functions in `slosh_sampler::analysis`; the modules here
//! run them on the simulator or read the runs of a results directory, and write their
//! tables and figures beside the runs.
//!
//! * [`sensitivity`]: Sobol' indices of a Saltelli design and Morris statistics of a
//!   trajectory design (`sensitivity.parquet`, `sensitivity_s2.parquet`, `morris.parquet`,
//!   `sensitivity.png`), at the end of `slosh run` and by `slosh analyze`;
//! * [`rare_event`]: `[design] method = "subset"`, the probability of a rare event by subset
//!   simulation, written to `DIR/rare_event.json` and `DIR/rare_event.png`.

pub mod rare_event;
pub mod sensitivity;
