//! Compiles the importer's FMI 2 logger (a variadic C callback that stable Rust cannot define).

fn main() {
    println!("cargo:rerun-if-changed=src/fmi2_logger.c");
    cc::Build::new()
        .file("src/fmi2_logger.c")
        .warnings(true)
        .extra_warnings(true)
        .compile("prrr_harness_fmi2_logger");
}
