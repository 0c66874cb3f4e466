//! `doStep` of the manipulator FMU (FMI 2 and 3, packaged from this build) through the harness:
//! in follow mode alone and with the exchange of a co-simulation step (x_ref, y_ref, phi_ref in;
//! θ1..3, δ, err_xy, gamma out), and in trajectory mode alone. Target: ≤ 1 µs per step.
//!
//! The drive FMU as the system run calls it (set position_ref and velocity_ff, doStep, get
//! position_meas), and each of those calls alone: what one FMI call costs besides its work.
//!
//! `cargo bench --bench manipulator_step` (packages the FMUs from the library built for it).

use std::hint::black_box;
use std::path::PathBuf;

use criterion::{criterion_group, criterion_main, Criterion};
use prrr::harness::{Fmu, FmuInstance, Logging};
use prrr::models::drive::vr as drive_vr;
use prrr::models::manipulator::variables::vr;
use prrr::system::robot::DRIVE_INTERNAL_STEP;

/// A shipped FMU: in `fmus/` as `scripts/package` wrote it (or `$PRRR_FMU_DIR`).
fn shipped(name: &str) -> PathBuf {
    let dir = std::env::var_os("PRRR_FMU_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("fmus"));
    let path = dir.join(name);
    assert!(
        path.is_file(),
        "{}: run scripts/package first",
        path.display()
    );
    path
}

/// One drive's part of a system step, and its calls alone.
fn bench_drive(c: &mut Criterion, version: &str, fmu: &Fmu) {
    let h = 1e-3;
    let inputs = [drive_vr::POSITION_REF.vr(), drive_vr::VELOCITY_FF.vr()];
    let output = [drive_vr::POSITION_MEAS.vr()];
    let mut measured = [0.0];
    let mut d = initialized_drive(fmu);
    let (mut t, mut k) = (0.0, 0u32);
    c.bench_function(&format!("drive {version} set 2 + doStep + get 1"), |b| {
        b.iter(|| {
            // A slow ramp: the axis moves every step.
            let r = f64::from(k % 1000) * 1e-4;
            d.set_real(&inputs, &[r, 0.1]).unwrap();
            d.do_step(t, h).unwrap();
            d.get_real(&output, &mut measured).unwrap();
            black_box(&measured);
            t += h;
            k += 1;
        })
    });
    let mut d = initialized_drive(fmu);
    let mut t = 0.0;
    c.bench_function(&format!("drive {version} doStep"), |b| {
        b.iter(|| {
            d.do_step(black_box(t), h).unwrap();
            t += h;
        })
    });
    c.bench_function(&format!("drive {version} set 2"), |b| {
        b.iter(|| d.set_real(&inputs, black_box(&[0.1, 0.0])).unwrap())
    });
    c.bench_function(&format!("drive {version} get 1"), |b| {
        b.iter(|| {
            d.get_real(&output, &mut measured).unwrap();
            black_box(&measured);
        })
    });
}

/// A drive with the system run's internal step.
fn initialized_drive(fmu: &Fmu) -> FmuInstance {
    let mut d = fmu.instantiate("bench", Logging::Off).unwrap();
    d.set_real(&[drive_vr::INTERNAL_STEP.vr()], &[DRIVE_INTERNAL_STEP])
        .unwrap();
    d.setup_experiment(0.0, None, None).unwrap();
    d.enter_initialization_mode().unwrap();
    d.exit_initialization_mode().unwrap();
    d
}

fn initialized(fmu: &Fmu, operating_mode: i32) -> FmuInstance {
    let mut m = fmu.instantiate("bench", Logging::Off).unwrap();
    m.set_integer(&[vr::OPERATING_MODE.vr()], &[operating_mode])
        .unwrap();
    m.setup_experiment(0.0, None, None).unwrap();
    m.enter_initialization_mode().unwrap();
    m.exit_initialization_mode().unwrap();
    m
}

fn bench(c: &mut Criterion) {
    let h = 1e-3;
    for version in ["fmi2", "fmi3"] {
        let path = shipped(&format!("manipulator-{version}.fmu"));
        let drive = Fmu::open(shipped(&format!("drive-{version}.fmu"))).unwrap();
        bench_drive(c, version, &drive);
        let fmu = Fmu::open(path).unwrap();

        let mut m = initialized(&fmu, 1);
        let mut t = 0.0;
        c.bench_function(&format!("manipulator {version} follow doStep"), |b| {
            b.iter(|| {
                m.do_step(black_box(t), h).unwrap();
                t += h;
            })
        });

        let mut m = initialized(&fmu, 1);
        let inputs = [vr::X_REF.vr(), vr::Y_REF.vr(), vr::PHI_REF.vr()];
        let outputs = [
            vr::THETA[0].vr(),
            vr::THETA[1].vr(),
            vr::THETA[2].vr(),
            vr::DELTA.vr(),
            vr::ERR_XY.vr(),
            vr::GAMMA.vr(),
        ];
        let mut values = [0.0; 6];
        let mut t = 0.0;
        let mut k = 0u32;
        c.bench_function(
            &format!("manipulator {version} follow set 3 + doStep + get 6"),
            |b| {
                b.iter(|| {
                    // A slowly moving pose: every step evaluates a new configuration.
                    let s = f64::from(k % 1000) * 1e-4;
                    m.set_real(&inputs, &[0.4 + s, 0.55 + s, 0.1 - s]).unwrap();
                    m.do_step(t, h).unwrap();
                    m.get_real(&outputs, &mut values).unwrap();
                    black_box(&values);
                    t += h;
                    k += 1;
                })
            },
        );

        let mut m = initialized(&fmu, 0);
        let mut t = 0.0;
        c.bench_function(&format!("manipulator {version} trajectory doStep"), |b| {
            b.iter(|| {
                m.do_step(black_box(t), h).unwrap();
                t += h;
            })
        });
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
