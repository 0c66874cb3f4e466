// Shared by the FMU libraries' build scripts (included): on Linux, a version script keeps the
// dynamic symbol table to `fmi2*` / `fmi3*`.
{
    let map = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../build/exports.map");
    println!("cargo:rerun-if-changed={}", map.display());
    if std::env::var("CARGO_CFG_TARGET_OS").as_deref() == Ok("linux") {
        println!("cargo:rustc-cdylib-link-arg=-Wl,--version-script={}", map.display());
    }
}
