//! `doStep` through the harness (FMI 2 and 3), alone and with the set/get of a follow-mode
//! exchange (3 inputs in, 3 outputs out). On the C lag FMU until the project's FMUs exist; set
//! `PRRR_BENCH_FMU=path.fmu` to measure another FMU's bare doStep.

#[path = "../tests/it/harness_common/mod.rs"]
mod common;

use std::hint::black_box;

use criterion::{criterion_group, criterion_main, Criterion};
use prrr::harness::{Fmu, FmuInstance, Logging};

fn initialized(fmu: &Fmu) -> FmuInstance {
    let mut instance = fmu.instantiate("bench", Logging::Off).unwrap();
    instance.setup_experiment(0.0, None, None).unwrap();
    instance.enter_initialization_mode().unwrap();
    instance.exit_initialization_mode().unwrap();
    instance
}

fn bench(c: &mut Criterion) {
    let h = 1e-3;
    for version in ["fmi2", "fmi3"] {
        let fmu = Fmu::open(common::lag_fmu(version)).unwrap();
        let mut instance = initialized(&fmu);
        let mut t = 0.0;
        c.bench_function(&format!("lag {version} doStep"), |b| {
            b.iter(|| {
                instance.do_step(black_box(t), h).unwrap();
                t += h;
            })
        });

        let mut instance = initialized(&fmu);
        let vr = |name| fmu.variable(name).unwrap().value_reference;
        let inputs = [vr("u"), vr("u"), vr("u")];
        let outputs = [vr("y"), vr("u"), vr("y")];
        let mut values = [0.0; 3];
        let mut t = 0.0;
        c.bench_function(&format!("lag {version} set 3 + doStep + get 3"), |b| {
            b.iter(|| {
                instance.set_real(&inputs, &[1.0, 1.0, 1.0]).unwrap();
                instance.do_step(t, h).unwrap();
                instance.get_real(&outputs, &mut values).unwrap();
                black_box(&values);
                t += h;
            })
        });
    }

    if let Ok(path) = std::env::var("PRRR_BENCH_FMU") {
        let fmu = Fmu::open(&path).unwrap();
        let mut instance = initialized(&fmu);
        let mut t = 0.0;
        c.bench_function(&format!("{path} doStep"), |b| {
            b.iter(|| {
                instance.do_step(black_box(t), h).unwrap();
                t += h;
            })
        });
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
