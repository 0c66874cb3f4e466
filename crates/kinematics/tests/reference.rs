//! The kinematics modules of `tests/it` (`kinematics`, `nonlinear_reference`,
//! `dynamics_reference`) built against this crate alone, for mutation testing
//! (`scripts/mutants kinematics`): a mutant of the kinematics then rebuilds this crate and this
//! test binary, not the whole workspace. The modules name the
//! library `prrr::kinematics`, as they do in `tests/it`: here `prrr` is this test crate, which
//! re-exports `prrr_kinematics` under that name. Not run by a plain `cargo test` (`test = false`
//! in Cargo.toml): `tests/it` runs the same tests.

extern crate self as prrr;

pub use prrr_kinematics as kinematics;

#[path = "../../../tests/it/dynamics_reference.rs"]
mod dynamics_reference;
#[path = "../../../tests/it/kinematics.rs"]
mod kinematics_tests;
#[path = "../../../tests/it/nonlinear_reference.rs"]
mod nonlinear_reference;
