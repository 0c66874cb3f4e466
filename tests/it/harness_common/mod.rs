//! Builds the hand-written C test FMU (`tests/fixtures/c/lag.c`) into FMI 2 and FMI 3 archives.
#![allow(dead_code)] // each test binary uses a different part

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::OnceLock;

use zip::write::SimpleFileOptions;

pub fn fixtures() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures")
}

/// A scratch directory of this test binary; its name has a space, as users' paths do.
pub fn scratch() -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("harness tests");
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// The compiled `lag.so`, built once per test binary with the system C compiler.
pub fn lag_library() -> &'static Path {
    static LIBRARY: OnceLock<PathBuf> = OnceLock::new();
    LIBRARY.get_or_init(|| {
        let out = scratch().join(format!("lag-{}.so", std::process::id()));
        let compiler = std::env::var("CC").unwrap_or_else(|_| "cc".into());
        let status = Command::new(compiler)
            .args(["-shared", "-fPIC", "-O2", "-Wall", "-o"])
            .arg(&out)
            .arg(fixtures().join("c/lag.c"))
            .arg("-lm")
            .status()
            .expect("a C compiler (cc) is needed to build the test FMU");
        assert!(status.success(), "compiling lag.c failed");
        out
    })
}

/// Writes a zip archive from (entry name, bytes) pairs.
pub fn write_zip(path: &Path, entries: &[(&str, Vec<u8>)]) {
    let mut zip = zip::ZipWriter::new(std::fs::File::create(path).unwrap());
    for (name, bytes) in entries {
        zip.start_file(*name, SimpleFileOptions::default()).unwrap();
        zip.write_all(bytes).unwrap();
    }
    zip.finish().unwrap();
}

/// The model description fixture of `version` ("fmi2" or "fmi3").
pub fn model_description(version: &str) -> String {
    std::fs::read_to_string(fixtures().join(version).join("modelDescription.xml")).unwrap()
}

fn binary_dir(version: &str) -> &'static str {
    match version {
        "fmi2" => "binaries/linux64",
        _ => "binaries/x86_64-linux",
    }
}

/// A lag FMU archive of `version`, named `name`, with `edit` applied to its model description.
pub fn lag_fmu_with(version: &str, name: &str, edit: impl Fn(String) -> String) -> PathBuf {
    let path = scratch().join(format!("{name}-{}.fmu", std::process::id()));
    let library = std::fs::read(lag_library()).unwrap();
    write_zip(
        &path,
        &[
            (
                "modelDescription.xml",
                edit(model_description(version)).into_bytes(),
            ),
            (&format!("{}/lag.so", binary_dir(version)), library),
            ("resources/readme.txt", b"resources of the lag".to_vec()),
        ],
    );
    path
}

/// The unmodified lag FMU of `version`, built once per test binary.
pub fn lag_fmu(version: &str) -> PathBuf {
    static FMI2: OnceLock<PathBuf> = OnceLock::new();
    static FMI3: OnceLock<PathBuf> = OnceLock::new();
    let cell = if version == "fmi2" { &FMI2 } else { &FMI3 };
    cell.get_or_init(|| lag_fmu_with(version, &format!("lag-{version}"), |md| md))
        .clone()
}

/// The folder with the project's shipped FMUs: what `scripts/package` wrote into `fmus/` (or
/// `$PRRR_FMU_DIR`), checked once per test binary to be present and to hold this source's model
/// descriptions. The tests run on exactly the archives that ship; they never package their own.
pub fn packaged() -> &'static Path {
    static DIR: OnceLock<PathBuf> = OnceLock::new();
    DIR.get_or_init(|| {
        let dir = shipped_fmu_dir();
        assert_shipped_fmus_are_current(&dir);
        dir
    })
}

/// `$PRRR_FMU_DIR`, or `fmus/` of the checkout.
pub fn shipped_fmu_dir() -> PathBuf {
    std::env::var_os("PRRR_FMU_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| Path::new(env!("CARGO_MANIFEST_DIR")).join("fmus"))
}

/// Panics with the command to run when an FMU of `dir` is missing or was packaged from other
/// sources (its model description is not the one this build renders).
pub fn assert_shipped_fmus_are_current(dir: &Path) {
    use prrr::fmi::description::FmiVersion;
    use prrr::package::fmu_file_name;
    for prepared in prrr::models::catalog().models() {
        for version in FmiVersion::BOTH {
            let path = dir.join(fmu_file_name(prepared, version));
            let archive = std::fs::File::open(&path)
                .ok()
                .and_then(|f| zip::ZipArchive::new(f).ok());
            let Some(mut archive) = archive else {
                panic!(
                    "{} is missing or unreadable: the tests run on the shipped FMUs; build them \
                     with `scripts/package` (scripts/test-all does)",
                    path.display()
                );
            };
            let mut xml = String::new();
            std::io::Read::read_to_string(
                &mut archive.by_name("modelDescription.xml").unwrap(),
                &mut xml,
            )
            .unwrap();
            assert!(
                xml == prepared.rendered(version).xml,
                "{} was packaged from other sources than these: rebuild it with `scripts/package`",
                path.display()
            );
        }
    }
}

/// The project's drive FMUs (FMI 2, FMI 3).
pub fn drive_fmus() -> (PathBuf, PathBuf) {
    let dir = packaged();
    (dir.join("drive-fmi2.fmu"), dir.join("drive-fmi3.fmu"))
}

/// The project's manipulator FMUs (FMI 2, FMI 3).
pub fn manipulator_fmus() -> (PathBuf, PathBuf) {
    let dir = packaged();
    (
        dir.join("manipulator-fmi2.fmu"),
        dir.join("manipulator-fmi3.fmu"),
    )
}

/// Runs the `prrr` executable of this build with `args`.
pub fn prrr(args: &[&str]) -> std::process::Output {
    std::process::Command::new(env!("CARGO_BIN_EXE_prrr"))
        .args(args)
        .output()
        .expect("the prrr binary runs")
}
