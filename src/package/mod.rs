//! Writing `.fmu` archives (zip): `modelDescription.xml`, the shared library named after the
//! `modelIdentifier` in the platform folder of the FMI version, `resources/` and
//! `documentation/index.html`. Archives are reproducible (fixed timestamps, sorted entries).
//! One archive may carry libraries for several platforms, each checked first ([`binaries`]).

mod binaries;

pub use binaries::{check_binary, exported_names, required_functions, BinaryError};

use std::fs;
use std::io::{self, Write};
use std::path::{Path, PathBuf};

use zip::write::SimpleFileOptions;
use zip::{CompressionMethod, DateTime, ZipWriter};

use prrr_fmi_export::description::FmiVersion;
use prrr_fmi_export::registry::Prepared;

use crate::models::catalog;
use prrr_fmi_export::variables::{start_as_f64, Variable};

/// A platform FMU binaries are built for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Target {
    X86_64Linux,
    Aarch64Linux,
    X86_64Windows,
    X86_64Darwin,
    Aarch64Darwin,
}

impl Target {
    pub const ALL: [Target; 5] = [
        Target::X86_64Linux,
        Target::Aarch64Linux,
        Target::X86_64Windows,
        Target::X86_64Darwin,
        Target::Aarch64Darwin,
    ];

    /// The platform this program was compiled for, if FMI knows it.
    pub fn host() -> Option<Target> {
        match (std::env::consts::ARCH, std::env::consts::OS) {
            ("x86_64", "linux") => Some(Target::X86_64Linux),
            ("aarch64", "linux") => Some(Target::Aarch64Linux),
            ("x86_64", "windows") => Some(Target::X86_64Windows),
            ("x86_64", "macos") => Some(Target::X86_64Darwin),
            ("aarch64", "macos") => Some(Target::Aarch64Darwin),
            _ => None,
        }
    }

    /// The FMI 3 platform tuple, also accepted as the CLI name.
    pub fn fmi3_folder(self) -> &'static str {
        match self {
            Target::X86_64Linux => "x86_64-linux",
            Target::Aarch64Linux => "aarch64-linux",
            Target::X86_64Windows => "x86_64-windows",
            Target::X86_64Darwin => "x86_64-darwin",
            Target::Aarch64Darwin => "aarch64-darwin",
        }
    }

    /// The FMI 2 folder. FMI 2.0 names only `linux64`, `win64`, `darwin64` (and 32-bit ones);
    /// importers (fmpy, rust-fmi) look in `darwin64` on Apple silicon and in `linux64` on 64-bit
    /// ARM Linux, so those are used. `None` is kept for platforms FMI 2 cannot express.
    pub fn fmi2_folder(self) -> Option<&'static str> {
        match self {
            Target::X86_64Linux | Target::Aarch64Linux => Some("linux64"),
            Target::X86_64Windows => Some("win64"),
            Target::X86_64Darwin | Target::Aarch64Darwin => Some("darwin64"),
        }
    }

    /// The binaries folder for `version`.
    pub fn folder(self, version: FmiVersion) -> Result<&'static str, PackageError> {
        match version {
            FmiVersion::Fmi2 => self.fmi2_folder().ok_or(PackageError::NoFmi2Platform(self)),
            FmiVersion::Fmi3 => Ok(self.fmi3_folder()),
        }
    }

    /// The shared-library file name of `model_identifier` on this platform.
    pub fn library_name(self, model_identifier: &str) -> String {
        let ext = match self {
            Target::X86_64Linux | Target::Aarch64Linux => "so",
            Target::X86_64Windows => "dll",
            Target::X86_64Darwin | Target::Aarch64Darwin => "dylib",
        };
        format!("{model_identifier}.{ext}")
    }

    /// The file name cargo gives the FMU library of `model_identifier` built for this platform
    /// (`lib<id>.so`, `lib<id>.dylib`, `<id>.dll`).
    pub fn cargo_library_name(self, model_identifier: &str) -> String {
        match self {
            Target::X86_64Windows => self.library_name(model_identifier),
            _ => format!("lib{}", self.library_name(model_identifier)),
        }
    }

    /// Parses an FMI 3 platform tuple (`x86_64-linux`, …).
    pub fn from_name(name: &str) -> Option<Target> {
        Target::ALL.into_iter().find(|t| t.fmi3_folder() == name)
    }
}

/// Why packaging failed.
#[derive(Debug, thiserror::Error)]
pub enum PackageError {
    #[error(
        "shared library {0} not found: run scripts/package (or `cargo build --release --workspace`) \
         first, or pass --library-dir DIR"
    )]
    MissingLibrary(PathBuf),
    #[error(
        "{path}: cannot tell which FMU this library is for: its file name must be \
         <modelIdentifier>.dll, lib<modelIdentifier>.so or lib<modelIdentifier>.dylib, with one \
         of {known}"
    )]
    UnknownModel { path: PathBuf, known: String },
    #[error("FMI 2.0 defines no binaries folder for {0:?}")]
    NoFmi2Platform(Target),
    #[error("this platform is not one FMI defines a binaries folder for")]
    UnknownHost,
    #[error("{path} cannot be the {platform} library of {fmu}: {source}")]
    Binary {
        path: PathBuf,
        platform: &'static str,
        fmu: String,
        source: BinaryError,
    },
    #[error("two libraries given for {platform} of {model}")]
    DuplicatePlatform {
        platform: &'static str,
        model: &'static str,
    },
    #[error("{path}: {source}")]
    Io { path: PathBuf, source: io::Error },
    #[error("{path}: zip: {source}")]
    Zip {
        path: PathBuf,
        source: zip::result::ZipError,
    },
}

fn io_err(path: &Path) -> impl FnOnce(io::Error) -> PackageError + '_ {
    move |source| PackageError::Io {
        path: path.to_path_buf(),
        source,
    }
}

/// The default folder of the FMU libraries: the running executable's (`target/ship/` for
/// `target/ship/prrr`, where scripts/package leaves the stripped libraries).
pub fn default_library_dir() -> io::Result<PathBuf> {
    let exe = std::env::current_exe()?;
    Ok(exe.parent().unwrap_or(Path::new(".")).to_path_buf())
}

/// The libraries of every model for `target` in `dir`, under cargo's file names.
pub fn libraries_in(dir: &Path, target: Target) -> Result<Vec<ModelBinaries>, PackageError> {
    catalog()
        .models()
        .iter()
        .map(|prepared| {
            let path = dir.join(target.cargo_library_name(prepared.info().model_identifier));
            Ok(ModelBinaries {
                prepared,
                binaries: vec![Binary::read(target, &path)?],
            })
        })
        .collect()
}

/// The model a library of another platform is for, from its file name (`lib` prefix and
/// extension removed, the rest a `modelIdentifier`).
pub fn model_of_library(path: &Path) -> Result<&'static Prepared, PackageError> {
    let stem = path.file_stem().and_then(|s| s.to_str()).unwrap_or("");
    let stem = stem.strip_prefix("lib").unwrap_or(stem);
    catalog()
        .models()
        .iter()
        .find(|p| p.info().model_identifier == stem)
        .ok_or_else(|| PackageError::UnknownModel {
            path: path.to_path_buf(),
            known: catalog()
                .models()
                .iter()
                .map(|p| p.info().model_identifier)
                .collect::<Vec<_>>()
                .join(", "),
        })
}

/// `<name>-fmi2.fmu` / `<name>-fmi3.fmu`.
pub fn fmu_file_name(prepared: &Prepared, version: FmiVersion) -> String {
    format!("{}-{}.fmu", prepared.info().name, version.tag())
}

/// `<name>-fmi2.xml` / `<name>-fmi3.xml` (the checked-in copies under `modelDescription/`).
pub fn description_file_name(prepared: &Prepared, version: FmiVersion) -> String {
    format!("{}-{}.xml", prepared.info().name, version.tag())
}

/// One model and its libraries, one per platform.
#[derive(Clone, Debug)]
pub struct ModelBinaries {
    pub prepared: &'static Prepared,
    pub binaries: Vec<Binary>,
}

/// A library to package: the platform it is for, where it came from (for messages) and its bytes.
#[derive(Clone, Debug)]
pub struct Binary {
    pub target: Target,
    pub path: PathBuf,
    pub bytes: Vec<u8>,
}

impl Binary {
    /// Reads the library at `path` for `target`.
    pub fn read(target: Target, path: &Path) -> Result<Binary, PackageError> {
        Ok(Binary {
            target,
            path: path.to_path_buf(),
            bytes: read_library(path)?,
        })
    }
}

/// The platform folders of `version` that `binaries` fill, with the library of each. FMI 2.0
/// has one folder per OS (`linux64`, `darwin64`): when two architectures of one OS are given,
/// the folder gets the x86-64 one and the other is left to the FMI 3 archive.
pub fn platform_folders(binaries: &[Binary], version: FmiVersion) -> Vec<(&'static str, &Binary)> {
    let mut folders: Vec<(&'static str, &Binary)> = Vec::new();
    for b in binaries {
        let Ok(folder) = b.target.folder(version) else {
            continue;
        };
        match folders.iter_mut().find(|(f, _)| *f == folder) {
            Some(slot) if b.target.binary_kind().1 == object::Architecture::X86_64 => slot.1 = b,
            Some(_) => {}
            None => folders.push((folder, b)),
        }
    }
    folders.sort_by_key(|(f, _)| *f);
    folders
}

/// Writes one FMU archive to `out` holding a library built for `target` only.
pub fn write_fmu(
    prepared: &Prepared,
    version: FmiVersion,
    library: &[u8],
    target: Target,
    out: &Path,
) -> Result<(), PackageError> {
    let binary = Binary {
        target,
        path: PathBuf::from("<library>"),
        bytes: library.to_vec(),
    };
    write_fmu_for(prepared, version, &[binary], out)
}

/// Writes one FMU archive to `out` with a platform folder for each of `binaries` (see
/// [`platform_folders`]). Each library is checked against its platform and the functions the
/// model description promises first.
pub fn write_fmu_for(
    prepared: &Prepared,
    version: FmiVersion,
    binaries: &[Binary],
    out: &Path,
) -> Result<(), PackageError> {
    let info = prepared.info();
    let xml = &prepared.rendered(version).xml;
    let required = required_functions(xml, version);
    let folders = platform_folders(binaries, version);
    for (_, b) in &folders {
        check_binary(b.target, &b.bytes, &required).map_err(|source| PackageError::Binary {
            path: b.path.clone(),
            platform: b.target.fmi3_folder(),
            fmu: fmu_file_name(prepared, version),
            source,
        })?;
    }
    let zip_err = |source| PackageError::Zip {
        path: out.to_path_buf(),
        source,
    };
    let text = SimpleFileOptions::default()
        .compression_method(CompressionMethod::Deflated)
        .compression_level(Some(9))
        .last_modified_time(DateTime::default())
        .unix_permissions(0o644);
    let executable = text.unix_permissions(0o755);
    let platforms: Vec<&str> = folders.iter().map(|(f, _)| *f).collect();
    let mut entries: Vec<(String, Vec<u8>, SimpleFileOptions)> = vec![
        (
            "modelDescription.xml".into(),
            xml.clone().into_bytes(),
            text,
        ),
        (
            "documentation/index.html".into(),
            documentation_html(prepared, version, &platforms).into_bytes(),
            text,
        ),
    ];
    for (folder, b) in &folders {
        entries.push((
            format!(
                "binaries/{folder}/{}",
                b.target.library_name(info.model_identifier)
            ),
            b.bytes.clone(),
            executable,
        ));
    }
    for r in info.resources {
        entries.push((
            format!("resources/{}", r.file),
            r.contents.as_bytes().to_vec(),
            text,
        ));
    }
    entries.sort_by(|a, b| a.0.cmp(&b.0));
    let file = fs::File::create(out).map_err(io_err(out))?;
    let mut zip = ZipWriter::new(file);
    for (name, bytes, options) in entries {
        zip.start_file(name, options).map_err(zip_err)?;
        zip.write_all(&bytes).map_err(io_err(out))?;
    }
    zip.finish().map_err(zip_err)?;
    Ok(())
}

/// Packages every model for both FMI versions into `out_dir` from the libraries for `target`
/// in `lib_dir` (see [`libraries_in`]); returns the files.
pub fn package_all(
    out_dir: &Path,
    lib_dir: &Path,
    target: Target,
) -> Result<Vec<PathBuf>, PackageError> {
    package_platforms(out_dir, &libraries_in(lib_dir, target)?)
}

/// Packages each model of `models` for both FMI versions into `out_dir`, each archive with a
/// platform folder per library of the model (at most one per platform); returns the files.
pub fn package_platforms(
    out_dir: &Path,
    models: &[ModelBinaries],
) -> Result<Vec<PathBuf>, PackageError> {
    for m in models {
        for (i, b) in m.binaries.iter().enumerate() {
            if m.binaries[..i].iter().any(|o| o.target == b.target) {
                return Err(PackageError::DuplicatePlatform {
                    platform: b.target.fmi3_folder(),
                    model: m.prepared.info().model_identifier,
                });
            }
        }
    }
    fs::create_dir_all(out_dir).map_err(io_err(out_dir))?;
    let mut written = Vec::new();
    for m in models {
        for version in FmiVersion::BOTH {
            let out = out_dir.join(fmu_file_name(m.prepared, version));
            write_fmu_for(m.prepared, version, &m.binaries, &out)?;
            written.push(out);
        }
    }
    Ok(written)
}

fn read_library(library: &Path) -> Result<Vec<u8>, PackageError> {
    match fs::read(library) {
        Ok(b) => Ok(b),
        Err(e) if e.kind() == io::ErrorKind::NotFound => {
            Err(PackageError::MissingLibrary(library.to_path_buf()))
        }
        Err(e) => Err(io_err(library)(e)),
    }
}

/// Whether the archive at `path` is what [`write_fmu`] would write now for `library` (given as
/// its bytes' CRC-32 and length): the same model description and the same library. Any read
/// error (missing file, not a zip, missing entry) counts as not current.
pub fn is_current(
    path: &Path,
    prepared: &Prepared,
    version: FmiVersion,
    library: (u32, u64),
    target: Target,
) -> bool {
    let check = || -> Option<bool> {
        let mut zip = zip::ZipArchive::new(fs::File::open(path).ok()?).ok()?;
        let binary = format!(
            "binaries/{}/{}",
            target.folder(version).ok()?,
            target.library_name(prepared.info().model_identifier)
        );
        let entry = zip.by_name(&binary).ok()?;
        if (entry.crc32(), entry.size()) != library {
            return Some(false);
        }
        drop(entry);
        let mut description = String::new();
        io::Read::read_to_string(
            &mut zip.by_name("modelDescription.xml").ok()?,
            &mut description,
        )
        .ok()?;
        Some(description == prepared.rendered(version).xml)
    };
    check().unwrap_or(false)
}

/// Packages every model into `out_dir` from the libraries for `target` in `lib_dir`, unless
/// all archives are already current (see [`is_current`]); returns the files written (empty when
/// nothing was stale).
pub fn package_if_stale(
    out_dir: &Path,
    lib_dir: &Path,
    target: Target,
) -> Result<Vec<PathBuf>, PackageError> {
    let models = libraries_in(lib_dir, target)?;
    let current = models.iter().all(|m| {
        let bytes = &m.binaries[0].bytes;
        let fingerprint = (crc32fast::hash(bytes), bytes.len() as u64);
        FmiVersion::BOTH.into_iter().all(|version| {
            let path = out_dir.join(fmu_file_name(m.prepared, version));
            is_current(&path, m.prepared, version, fingerprint, target)
        })
    });
    if current {
        Ok(Vec::new())
    } else {
        package_platforms(out_dir, &models)
    }
}

/// Writes every model description into `dir` (the checked-in `modelDescription/` folder).
pub fn write_descriptions(dir: &Path) -> Result<Vec<PathBuf>, PackageError> {
    fs::create_dir_all(dir).map_err(io_err(dir))?;
    let mut written = Vec::new();
    for prepared in catalog().models() {
        for version in FmiVersion::BOTH {
            let path = dir.join(description_file_name(prepared, version));
            fs::write(&path, &prepared.rendered(version).xml).map_err(io_err(&path))?;
            written.push(path);
        }
    }
    Ok(written)
}

/// The library file name in the platform folder `folder` (FMI 2 or FMI 3 name).
fn platform_library(folder: &str, model_identifier: &str) -> String {
    Target::ALL
        .into_iter()
        .find(|t| t.fmi3_folder() == folder || t.fmi2_folder() == Some(folder))
        .map_or_else(String::new, |t| t.library_name(model_identifier))
}

fn escape(s: &str) -> String {
    quick_xml::escape::escape(s).into_owned()
}

fn cell(v: &Variable, x: Option<f64>) -> String {
    x.map_or_else(String::new, |x| match v.ty {
        prrr_fmi_export::variables::VarType::Float64 => format!("{x:?}"),
        _ => format!("{x}"),
    })
}

/// A short HTML page generated from the variable table, naming the platform folders the archive
/// holds a library for.
pub fn documentation_html(prepared: &Prepared, version: FmiVersion, platforms: &[&str]) -> String {
    let info = prepared.info();
    let mut html = String::new();
    html.push_str("<!DOCTYPE html>\n<html lang=\"en\">\n<head><meta charset=\"utf-8\">");
    html.push_str(&format!("<title>{}</title>\n", escape(info.model_name)));
    html.push_str("<style>body{font-family:sans-serif;max-width:60em}td,th{padding:2px 8px;text-align:left;border-bottom:1px solid #ddd}</style></head>\n<body>\n");
    html.push_str(&format!("<h1>{}</h1>\n", escape(info.model_name)));
    html.push_str(&format!(
        "<p>{} (FMI {}, Co-Simulation, modelIdentifier <code>{}</code>, generated by {}).</p>\n",
        escape(info.description),
        if version == FmiVersion::Fmi2 {
            "2.0"
        } else {
            "3.0"
        },
        escape(info.model_identifier),
        escape(prrr_fmi_export::description::GENERATION_TOOL),
    ));
    for paragraph in info.documentation.split("\n\n") {
        html.push_str(&format!("<p>{}</p>\n", escape(paragraph.trim())));
    }
    html.push_str("<h2>Platforms</h2>\n<p>This FMU holds a library for:</p>\n<ul>\n");
    for p in platforms {
        html.push_str(&format!(
            "<li><code>binaries/{}/{}</code></li>\n",
            escape(p),
            escape(&platform_library(p, info.model_identifier)),
        ));
    }
    html.push_str("</ul>\n<p>Linux libraries need glibc 2.17 or later. Other platforms can be added with <code>prrr package --binary PLATFORM=PATH</code>.</p>\n");
    html.push_str("<h2>Variables</h2>\n<table>\n<tr><th>name</th><th>vr</th><th>causality</th><th>variability</th><th>type</th><th>start</th><th>min</th><th>max</th><th>unit</th><th>description</th></tr>\n");
    for v in &prepared.variables {
        html.push_str(&format!(
            "<tr><td><code>{}</code></td><td>{}</td><td>{:?}</td><td>{:?}</td><td>{:?}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>\n",
            escape(v.name),
            v.vr,
            v.causality,
            v.variability,
            v.ty,
            cell(v, start_as_f64(v.start)),
            cell(v, v.min),
            cell(v, v.max),
            v.unit.map_or("", |u| u.name),
            escape(v.description),
        ));
    }
    html.push_str("</table>\n</body>\n</html>\n");
    html
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn platform_folders_and_library_names() {
        let t = Target::X86_64Linux;
        assert_eq!(t.folder(FmiVersion::Fmi2).unwrap(), "linux64");
        assert_eq!(t.folder(FmiVersion::Fmi3).unwrap(), "x86_64-linux");
        assert_eq!(t.library_name("prrr_drive"), "prrr_drive.so");
        let w = Target::X86_64Windows;
        assert_eq!(w.folder(FmiVersion::Fmi2).unwrap(), "win64");
        assert_eq!(w.folder(FmiVersion::Fmi3).unwrap(), "x86_64-windows");
        assert_eq!(w.library_name("prrr_drive"), "prrr_drive.dll");
        let m = Target::Aarch64Darwin;
        assert_eq!(m.folder(FmiVersion::Fmi2).unwrap(), "darwin64");
        assert_eq!(m.folder(FmiVersion::Fmi3).unwrap(), "aarch64-darwin");
        assert_eq!(m.library_name("x"), "x.dylib");
        assert_eq!(
            Target::from_name("aarch64-linux"),
            Some(Target::Aarch64Linux)
        );
        assert_eq!(Target::from_name("linux64"), None);
    }

    #[test]
    fn fmi2_keeps_the_x86_64_library_where_two_architectures_share_a_folder() {
        let binary = |target| Binary {
            target,
            path: PathBuf::from(format!("{target:?}")),
            bytes: Vec::new(),
        };
        let given = [
            binary(Target::Aarch64Linux),
            binary(Target::X86_64Linux),
            binary(Target::X86_64Windows),
            binary(Target::Aarch64Darwin),
        ];
        let fmi2: Vec<(&str, Target)> = platform_folders(&given, FmiVersion::Fmi2)
            .into_iter()
            .map(|(f, b)| (f, b.target))
            .collect();
        assert_eq!(
            fmi2,
            [
                ("darwin64", Target::Aarch64Darwin),
                ("linux64", Target::X86_64Linux),
                ("win64", Target::X86_64Windows)
            ]
        );
        assert_eq!(platform_folders(&given, FmiVersion::Fmi3).len(), 4);
    }

    #[test]
    fn missing_library_says_how_to_build_it() {
        let dir = tempfile::tempdir().unwrap();
        let err =
            package_all(dir.path(), &dir.path().join("nope.so"), Target::X86_64Linux).unwrap_err();
        assert!(err.to_string().contains("cargo build --release"), "{err}");
    }
}
