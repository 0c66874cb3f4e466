//! The planning modules of `tests/it` (`planning`, `pattern_brute_force`, `paper_tables`,
//! `table3_reference`) built against this crate and the kinematics alone, for mutation testing
//! (`scripts/mutants planning`): a planning mutant then rebuilds two small crates and this test
//! binary, not the workspace. The modules name the libraries `prrr::planning` and
//! `prrr::kinematics`, as they do in `tests/it`: here `prrr` is this test crate, which
//! re-exports them under those names. Not run by a plain `cargo test` (`test = false` in
//! Cargo.toml): `tests/it` runs the same tests.

extern crate self as prrr;

pub use prrr_kinematics as kinematics;
pub use prrr_planning as planning;

#[path = "../../../tests/it/paper_tables.rs"]
mod paper_tables;
#[path = "../../../tests/it/pattern_brute_force.rs"]
mod pattern_brute_force;
#[path = "../../../tests/it/planning.rs"]
mod planning_tests;
#[path = "../../../tests/it/table3_reference.rs"]
mod table3_reference;
