//! prrr's integration tests, one binary: each module is one former test file; the modules
//! with a folder of their own (`common`: the C ABI, `harness_common`: packaged FMUs through the
//! harness, ...) are shared helpers. One binary links the crate once instead of once per file.
//! Run one module with `cargo test --release --test it MODULE::`.

/// Both models' FMI 2 / FMI 3 ABI, in-process: the functions a shipped FMU library exports
/// (`prrr_fmi_export::export_fmu!`), here callable from Rust, with a catalog of both models so
/// that instantiate picks one by its token. The shipped libraries themselves are tested through
/// `harness_common` and `shipped_binaries`.
mod abi {
    prrr::fmi::export_fmu!(in_process: prrr::models::MODELS);
}

mod common;
mod harness_common;
mod hostile_common;
mod manipulator_common;

mod access_table;
mod cli_kinematics;
mod descriptions;
mod drive_fmu;
mod drive_model_exchange;
mod drive_physics;
mod drive_sizing;
mod dynamics;
mod dynamics_reference;
mod fmi2_abi;
mod fmi3_abi;
mod fuzz;
mod harness_errors;
mod harness_lag;
mod harness_model_exchange;
mod hostile;
mod importers;
mod kinematics;
mod manipulator_abi;
mod manipulator_fmu;
mod manipulator_importers;
mod master_reference;
mod model_description;
mod model_exchange;
mod model_exchange_importers;
mod model_exchange_states;
mod nonlinear_reference;
mod one_model_per_binary;
mod output_derivatives;
mod paper_tables;
mod pattern_brute_force;
mod planning;
mod plots;
mod shipped_binaries;
mod simulate;
mod system;
mod system_errors;
mod table3_reference;
mod tiny_model;
mod tolerance;
