//! The co-simulated system (manipulator + four drives, FMI 2, through the harness): one whole
//! cycle of trajectory I per iteration at a 1 ms communication step, recording what the demo
//! records. The FMUs are packaged from this build, opened once and reused, as `prrr demo` does.
//!
//! Throughput is counted in communication steps of 1 ms, so criterion's `Kelem/s` is the
//! real-time factor: 1 Melem/s = 1000× real time.
//!
//!     cargo bench --bench system

use std::time::Duration;

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use prrr::fmi::description::FmiVersion;
use prrr::harness::master::{simulate_system, Coupling, FmuCache, MasterOptions};
use prrr::planning::method::Method;
use prrr::system::fmus::ensure_fmus;
use prrr::system::robot::{recorded, robot_system, RobotOptions};

fn bench(c: &mut Criterion) {
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("bench fmus");
    let (fmus, _) = ensure_fmus(&dir, FmiVersion::Fmi2).expect("packaging the FMUs");
    let mut cache = FmuCache::new();
    let mut group = c.benchmark_group("system cycle, 1 ms step");
    group
        .sample_size(10)
        .measurement_time(Duration::from_secs(10));
    let cores = std::thread::available_parallelism().map_or(1, usize::from);
    // (method, coupling, nonlinear worst case computed, recorded every n-th step, threads)
    let cases = [
        (Method::Gain, Coupling::Jacobi, true, 1, 1),
        (Method::Gain, Coupling::Jacobi, true, 10, 1),
        (Method::Gain, Coupling::Jacobi, true, 1, cores),
        (Method::Gain, Coupling::Jacobi, true, 10, cores),
        (Method::Gain, Coupling::GaussSeidel, true, 1, 1),
        (Method::Gain, Coupling::Jacobi, false, 1, 1),
        (Method::NonRedundant, Coupling::Jacobi, true, 1, 1),
    ];
    for (method, coupling, compute_nonlinear, record_every, threads) in cases {
        let options = RobotOptions {
            compute_nonlinear,
            threads,
            ..RobotOptions::new(method)
        };
        let system = robot_system(&fmus, &mut cache, &options).expect("building the system");
        let master = MasterOptions {
            coupling,
            record: recorded(),
            record_every,
            threads,
            ..MasterOptions::default()
        };
        let steps = (system.experiment.stop / system.experiment.step).round() as u64;
        group.throughput(Throughput::Elements(steps));
        let name = format!(
            "{method} {coupling}{}, recorded every {}, {threads} thread{}",
            if compute_nonlinear {
                ""
            } else {
                ", no nonlinear worst case"
            },
            if record_every == 1 {
                "step".to_string()
            } else {
                format!("{record_every} steps")
            },
            if threads == 1 { "" } else { "s" },
        );
        group.bench_function(name, |b| {
            b.iter(|| simulate_system(&system, &mut cache, &master, |_, _| {}).unwrap())
        });
    }
    // What a run costs besides its steps: instantiating and initializing the five FMUs
    // (the manipulator optimises the pattern there) and one step.
    let system = robot_system(&fmus, &mut cache, &RobotOptions::new(Method::Gain))
        .expect("building the system");
    let master = MasterOptions {
        stop: Some(system.experiment.step),
        record: recorded(),
        ..MasterOptions::default()
    };
    group.throughput(Throughput::Elements(1));
    group.bench_function("set-up and one step", |b| {
        b.iter(|| simulate_system(&system, &mut cache, &master, |_, _| {}).unwrap())
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
