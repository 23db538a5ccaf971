//! stride's integration tests, in one test binary.
//!
//! Each module is one area; the published-value checks name their table or equation. One
//! binary instead of one per file: every test binary links the whole crate with arrow and
//! parquet, and linking them was most of a fresh `cargo test`. Run one area with
//! `cargo test --test suite bipedal_rigid::`, or one test by its name.

mod architecture;
mod bipedal_common;
mod linear_support;

mod bipedal_ab4;
mod bipedal_crowd;
mod bipedal_rigid;
mod bipedal_surface;
mod calibration;
mod calibration_chain;
mod calibration_keep;
mod cli_errors;
mod correlation;
mod direction;
mod expressions;
mod fast_coupling;
mod fast_crowd;
mod fast_defaults;
mod fast_lanes;
mod fast_manifest;
mod fuzz;
mod gait_records;
mod guideline_core;
mod guideline_expect;
mod guideline_study;
mod hostile_inputs;
mod integrity;
mod interop;
mod linear_crossings;
mod linear_crowd;
mod linear_exact;
mod linear_smd_laws;
mod linear_solver;
mod report;
mod run_stages;
mod runner;
mod schema;
mod series;
mod shipped;
mod slurm;
mod standalone;
mod study_keys;
mod variation;
