//! The shipped FMUs (fmus/, written by `scripts/package`), loaded by an independent importer
//! (rust-fmi's `fmi` crate) from a copy in a folder whose name contains a space, and the
//! exported symbol set of the shipped library.

use crate::harness_common;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use fmi::fmi2::import::Fmi2Import;
use fmi::fmi2::instance::{CoSimulation as _, Common as _};
use fmi::fmi3::import::Fmi3Import;
use fmi::fmi3::{CoSimulation as _, Common as _, Fmi3Model as _, GetSet as _};
use prrr::models::drive::vr;

/// The shipped Linux library, taken out of the shipped FMI 3 drive FMU.
fn library() -> PathBuf {
    let path = packaged().join("libprrr from the FMU.so");
    let mut zip =
        zip::ZipArchive::new(std::fs::File::open(packaged().join("drive-fmi3.fmu")).unwrap())
            .unwrap();
    let mut bytes = Vec::new();
    std::io::Read::read_to_end(
        &mut zip.by_name("binaries/x86_64-linux/prrr_drive.so").unwrap(),
        &mut bytes,
    )
    .unwrap();
    std::fs::write(&path, bytes).unwrap();
    path
}

/// The shipped FMUs, copied once per test run into a folder whose name contains a space.
fn packaged() -> &'static Path {
    static DIR: OnceLock<PathBuf> = OnceLock::new();
    DIR.get_or_init(|| {
        let shipped = harness_common::packaged();
        let out = Path::new(env!("CARGO_TARGET_TMPDIR"))
            .join(format!("importers {}", std::process::id()))
            .join("fmus with space");
        std::fs::create_dir_all(&out).unwrap();
        for name in ["drive-fmi2.fmu", "drive-fmi3.fmu"] {
            std::fs::copy(shipped.join(name), out.join(name)).unwrap();
        }
        out
    })
}

#[test]
fn the_library_exports_every_function_of_both_standards() {
    // SAFETY (test): loading our own library runs no initialisers with preconditions.
    let lib = unsafe { libloading::Library::new(library()) }.expect("the shipped library loads");
    for name in prrr::fmi::fmi2::FUNCTIONS
        .iter()
        .chain(prrr::fmi::fmi3::FUNCTIONS)
    {
        // SAFETY (test): only the symbol's presence is checked; it is never called.
        let symbol = unsafe { lib.get::<*const ()>(name.as_bytes()) };
        assert!(symbol.is_ok(), "{name} is not exported");
    }
    assert_eq!(prrr::fmi::fmi2::FUNCTIONS.len(), 44);
    assert_eq!(prrr::fmi::fmi3::FUNCTIONS.len(), 75);
}

fn drive_fmi2(import: &Fmi2Import, target: f64) -> f64 {
    let mut inst = import
        .instantiate_cs("rust-fmi2", false, true)
        .expect("instantiate");
    inst.setup_experiment(None, 0.0, Some(1.0)).expect("setup");
    inst.enter_initialization_mode().expect("enter init");
    inst.exit_initialization_mode().expect("exit init");
    inst.set_real(&[vr::POSITION_REF.vr()], &[target])
        .expect("set");
    let h = 1e-3;
    for i in 0..1000 {
        inst.do_step(i as f64 * h, h, true).expect("step");
    }
    let mut x = [0.0];
    inst.get_real(&[vr::POSITION.vr()], &mut x).expect("get");
    let state = inst.get_fmu_state().expect("state");
    let bytes = inst.serialize_fmu_state(&state).expect("serialize");
    assert!(bytes.starts_with(b"PRRRFMUS"));
    inst.terminate().expect("terminate");
    x[0]
}

#[test]
fn rust_fmi_loads_and_steps_the_fmi2_fmu() {
    let out = packaged();
    let import: Fmi2Import = fmi::import::from_path(out.join("drive-fmi2.fmu")).expect("import");
    let q = 2.0 * std::f64::consts::PI / 3600.0;
    let x = drive_fmi2(&import, 0.5);
    assert!((x - 0.5).abs() < q, "position {x}");
}

#[test]
fn rust_fmi_loads_and_steps_the_fmi3_fmu() {
    let out = packaged();
    let import: Fmi3Import = fmi::import::from_path(out.join("drive-fmi3.fmu")).expect("import");
    let mut inst = import
        .instantiate_cs("rust-fmi3", false, true, false, false, &[])
        .expect("instantiate");
    inst.enter_initialization_mode(None, 0.0, Some(1.0))
        .expect("enter init");
    inst.exit_initialization_mode().expect("exit init");
    inst.set_float64(&[vr::POSITION_REF.vr()], &[-0.25])
        .expect("set");
    let h = 1e-3;
    let (mut e, mut t, mut r, mut last) = (false, false, false, 0.0);
    for i in 0..1000 {
        inst.do_step(i as f64 * h, h, true, &mut e, &mut t, &mut r, &mut last)
            .expect("step");
    }
    assert!((last - 1.0).abs() < 1e-12);
    let mut x = [0.0];
    inst.get_float64(&[vr::POSITION.vr()], &mut x).expect("get");
    let q = 2.0 * std::f64::consts::PI / 3600.0;
    assert!((x[0] + 0.25).abs() < q, "position {}", x[0]);
    inst.terminate().expect("terminate");
}
