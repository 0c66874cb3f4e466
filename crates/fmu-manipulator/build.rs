//! Limits the library's exports to the FMI functions (`build/exports.map` of the workspace).

fn main() {
    include!("../../build/fmu_exports.rs");
}
