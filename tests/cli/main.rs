//! End-to-end tests of the `slosh` command line: the real binary on small studies, each test
//! in a fresh temporary folder, grouped by what they guard. Hostile and careless input is
//! tested beside the feature it attacks: each such case must exit with code 2, name the key
//! or option at fault, and leave the folder it ran in exactly as it was.

#[path = "../common/mod.rs"]
mod common;
mod support;

mod analyses;
mod cluster;
mod commands;
mod figures;
mod fingerprints;
mod geometric;
mod liquids;
mod points;
mod rare_event;
mod response;
mod results_folders;
mod runs;
mod sensitivity;
mod study_files;
mod study_messages;
