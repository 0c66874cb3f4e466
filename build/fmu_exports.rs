// Shared by the FMU libraries' build scripts (included). On Linux:
// - a version script keeps the dynamic symbol table to `fmi2*` / `fmi3*`;
// - `-z nodelete`: the library keeps its live instances in a registry (its own memory), so it
//   must stay loaded while they live. Some importers dlclose and dlopen an FMU's library around
//   each instantiation (ecos does, with one FMU instantiated several times); without the flag
//   the reload would start an empty registry and every earlier instance would be lost.
{
    let map = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../build/exports.map");
    println!("cargo:rerun-if-changed={}", map.display());
    if std::env::var("CARGO_CFG_TARGET_OS").as_deref() == Ok("linux") {
        println!("cargo:rustc-cdylib-link-arg=-Wl,--version-script={}", map.display());
        println!("cargo:rustc-cdylib-link-arg=-Wl,-z,nodelete");
    }
}
