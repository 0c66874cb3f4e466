//! The shipped binaries, as `scripts/package` wrote them: every ELF library inside every FMU of
//! fmus/ and the `prrr` executable of the same build (target/ship/prrr) must
//! - need no glibc symbol version above 2.17 (the versions `objdump -T` shows, read from the
//!   version-needs of the dynamic section);
//! - hold no `.debug_*` section (the debug info is in target/ship/*.debug);
//! - hold no absolute path of the build machine: this checkout, the home folder, the cargo and
//!   rustup homes, /tmp;
//! - (the libraries) export the FMI functions and nothing else;
//! - and each .fmu is at most 1 MiB.

use crate::harness_common;
use std::io::Read;
use std::path::{Path, PathBuf};

use object::read::elf::{ElfFile64, FileHeader as _};
use object::{Object as _, ObjectSection as _};
use prrr::package::exported_names;

const MIB: u64 = 1 << 20;

/// (where it came from, bytes) of every ELF library in the shipped FMUs.
fn shipped_libraries() -> Vec<(String, Vec<u8>)> {
    let dir = harness_common::packaged();
    let mut libraries = Vec::new();
    let mut fmus: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "fmu"))
        .collect();
    fmus.sort();
    assert_eq!(fmus.len(), 4, "four FMUs in {}", dir.display());
    for fmu in fmus {
        let mut zip = zip::ZipArchive::new(std::fs::File::open(&fmu).unwrap()).unwrap();
        for i in 0..zip.len() {
            let mut entry = zip.by_index(i).unwrap();
            let entry_name = entry.name().unwrap().to_string();
            if !entry_name.starts_with("binaries/") {
                continue;
            }
            let name = format!("{}:{entry_name}", fmu.display());
            let mut bytes = Vec::new();
            entry.read_to_end(&mut bytes).unwrap();
            if bytes.starts_with(b"\x7fELF") {
                libraries.push((name, bytes));
            }
        }
    }
    assert!(libraries.len() >= 4, "every FMU holds a Linux library");
    libraries
}

/// target/ship/prrr, the executable built with the shipped library.
fn shipped_executable() -> (String, Vec<u8>) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("target/ship/prrr");
    let bytes = std::fs::read(&path)
        .unwrap_or_else(|e| panic!("{}: {e}: build it with `scripts/package`", path.display()));
    (path.display().to_string(), bytes)
}

/// The glibc versions an ELF file needs (`GLIBC_2.14` → (2, 14, 0)).
fn glibc_versions(bytes: &[u8]) -> Vec<(String, [u32; 3])> {
    let elf = ElfFile64::<object::Endianness>::parse(bytes).unwrap();
    let endian = elf.endian();
    let sections = elf.elf_header().sections(endian, bytes).unwrap();
    let mut versions = Vec::new();
    if let Some((mut needs, link)) = sections.gnu_verneed(endian, bytes).unwrap() {
        let strings = sections.strings(endian, bytes, link).unwrap();
        while let Some((need, mut aux)) = needs.next().unwrap() {
            let _ = need;
            while let Some(a) = aux.next().unwrap() {
                let name = String::from_utf8_lossy(a.name(endian, strings).unwrap()).into_owned();
                if let Some(number) = name.strip_prefix("GLIBC_") {
                    let mut v = [0u32; 3];
                    for (slot, part) in v.iter_mut().zip(number.split('.')) {
                        *slot = part.parse().unwrap_or(u32::MAX);
                    }
                    versions.push((name, v));
                }
            }
        }
    }
    versions
}

fn folder_of(var: &str, fallback: impl FnOnce() -> Option<PathBuf>) -> Option<String> {
    std::env::var_os(var)
        .map(PathBuf::from)
        .or_else(fallback)
        .map(|p| p.display().to_string())
}

/// Absolute folders of this machine that no shipped binary may name.
fn build_machine_paths() -> Vec<String> {
    let home = std::env::var_os("HOME").map(PathBuf::from);
    let mut paths = vec![env!("CARGO_MANIFEST_DIR").to_string(), "/tmp/".to_string()];
    paths.extend(home.as_ref().map(|h| format!("{}/", h.display())));
    paths.extend(folder_of("CARGO_HOME", || {
        home.as_ref().map(|h| h.join(".cargo"))
    }));
    paths.extend(folder_of("RUSTUP_HOME", || {
        home.as_ref().map(|h| h.join(".rustup"))
    }));
    paths.push("/home/".to_string());
    paths.push("/.cargo/registry".to_string());
    paths
}

fn check_elf(name: &str, bytes: &[u8]) {
    let versions = glibc_versions(bytes);
    assert!(
        !versions.is_empty(),
        "{name}: no glibc version needed? (not a glibc binary)"
    );
    for (version, v) in &versions {
        assert!(
            *v <= [2, 17, 0],
            "{name} needs {version}, above the glibc floor 2.17"
        );
    }
    let file = object::File::parse(bytes).unwrap();
    for section in file.sections() {
        let section_name = section.name().unwrap_or("");
        assert!(
            !section_name.starts_with(".debug"),
            "{name} holds the debug section {section_name}"
        );
    }
    for path in build_machine_paths() {
        let found = bytes.windows(path.len()).position(|w| w == path.as_bytes());
        if let Some(at) = found {
            let end = (at + 120).min(bytes.len());
            panic!(
                "{name} holds the build path {path}: {:?}",
                String::from_utf8_lossy(&bytes[at..end])
            );
        }
    }
}

#[test]
fn shipped_libraries_need_glibc_2_17_hold_no_debug_info_nor_build_paths() {
    for (name, bytes) in shipped_libraries() {
        check_elf(&name, &bytes);
    }
}

#[test]
fn the_shipped_executable_needs_glibc_2_17_and_holds_no_build_paths() {
    let (name, bytes) = shipped_executable();
    check_elf(&name, &bytes);
}

#[test]
fn shipped_libraries_export_the_fmi_functions_and_nothing_else() {
    for (name, bytes) in shipped_libraries() {
        let exported = exported_names(&bytes).unwrap();
        let foreign: Vec<&String> = exported
            .iter()
            .filter(|e| !e.starts_with("fmi2") && !e.starts_with("fmi3"))
            .collect();
        assert!(foreign.is_empty(), "{name} exports {foreign:?}");
        for f in prrr::fmi::fmi2::FUNCTIONS
            .iter()
            .chain(prrr::fmi::fmi3::FUNCTIONS)
        {
            assert!(
                exported.iter().any(|e| e == f),
                "{name} does not export {f}"
            );
        }
    }
}

#[test]
fn every_shipped_fmu_is_at_most_one_mebibyte() {
    let dir = harness_common::packaged();
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|e| e == "fmu") {
            let size = std::fs::metadata(&path).unwrap().len();
            assert!(
                size <= MIB,
                "{} is {size} bytes, above 1 MiB",
                path.display()
            );
        }
    }
}
