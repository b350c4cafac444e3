//! The integration tests, one binary: each file of this folder is a module, so the crate is
//! linked once and the test harness spreads every test over the cores (a file a binary ran them
//! one file after the other, a core idle behind each file's longest test). Run one file's
//! tests with `cargo test --test suite NAME::` (for example `validation::`).

mod common;

mod bad_scenes;
mod bodies;
mod cli;
mod conservation;
mod corpus;
mod determinism;
mod fuzz_scenes;
mod gui;
mod jump;
mod kernel;
mod multi_step;
mod neighbors;
mod open;
mod pair_once;
mod params;
mod precision;
mod refinement;
mod rerun;
mod shaders;
mod shifting;
mod solver_only;
mod stability;
mod sweep;
mod validation;
mod walls;
