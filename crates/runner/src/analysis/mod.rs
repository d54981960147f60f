//! The analyses built on whole studies: their drivers and writers. The designs and
//! estimators themselves are pure functions in `slosh_sampler::analysis`; the modules here
//! run them on the simulator, write their runs to `runs/` like any study, save their
//! progress, and write their results and figures.
//!
//! * [`rare_event`]: `[design] method = "subset"`, the probability of a rare event by subset
//!   simulation, written to `DIR/rare_event.json` and `DIR/rare_event.png`.

pub mod rare_event;
