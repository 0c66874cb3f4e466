//! The co-simulated system (manipulator + four drives, the FMUs packaged from this build) through
//! the harness's master: physically sensible results, the coupling algorithms, the drives'
//! internal step, the manipulator's feedthrough re-evaluation, the SSP archive and the FMU
//! staleness check.

use crate::harness_common;
use std::collections::{BTreeMap, HashMap};
use std::path::{Path, PathBuf};
use std::sync::{Mutex, OnceLock};

use prrr::fmi::description::FmiVersion;
use prrr::harness::master::{simulate_system, Coupling, FmuCache, MasterOptions};
use prrr::harness::simulation::SimulationResult;
use prrr::harness::ssp::{read_model_description, write_ssp, SSD_NAME};
use prrr::harness::system::{Connection, Port};
use prrr::harness::{Causality, Logging, Value};
use prrr::planning::method::Method;
use prrr::system::fmus::{ensure_fmus_from, FmuSet};
use prrr::system::robot::{recorded, robot_system, RobotOptions, DRIVE_INTERNAL_STEP, JOINTS};
use quick_xml::events::Event;
use quick_xml::Reader;

/// One encoder count of the rotary joints (3600/rev) and of the linear axis (10 µm).
const Q_ROTARY: f64 = std::f64::consts::TAU / 3600.0;
const Q_LINEAR: f64 = 1e-5;
const H: f64 = 1e-3;

fn scratch() -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("system tests");
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// The shipped FMI 2 FMUs (fmus/, written by `scripts/package`).
fn fmus() -> &'static FmuSet {
    static FMUS: OnceLock<FmuSet> = OnceLock::new();
    FMUS.get_or_init(|| FmuSet::in_dir(harness_common::packaged(), FmiVersion::Fmi2))
}

type Key = (Method, Coupling, u64);

/// One cycle of `method` with `coupling` and the drives at `drive_step`, run once per binary.
fn run(method: Method, coupling: Coupling, drive_step: f64) -> SimulationResult {
    static RUNS: OnceLock<Mutex<(FmuCache, HashMap<Key, SimulationResult>)>> = OnceLock::new();
    let runs = RUNS.get_or_init(|| Mutex::new((FmuCache::new(), HashMap::new())));
    let mut guard = runs.lock().unwrap_or_else(|e| e.into_inner());
    let (cache, done) = &mut *guard;
    let key = (method, coupling, drive_step.to_bits());
    if let Some(r) = done.get(&key) {
        return r.clone();
    }
    let options = RobotOptions {
        drive_step,
        ..RobotOptions::new(method)
    };
    let system = robot_system(fmus(), cache, &options).unwrap();
    let master = MasterOptions {
        coupling,
        record: recorded(),
        ..MasterOptions::default()
    };
    let result = simulate_system(&system, cache, &master, |_, _| {}).unwrap();
    done.insert(key, result.clone());
    result
}

fn column(r: &SimulationResult, name: &str) -> Vec<f64> {
    r.column(name).unwrap_or_else(|| panic!("no column {name}"))
}

fn max_abs(v: &[f64]) -> f64 {
    v.iter().fold(0.0, |m: f64, x| m.max(x.abs()))
}

fn mean(v: &[f64]) -> f64 {
    v.iter().sum::<f64>() / v.len() as f64
}

/// The largest change of a recorded setpoint over one communication step (max |ṙ|·h).
fn max_step_change(r: &SimulationResult, setpoint: &str) -> f64 {
    let v = column(r, &format!("manipulator.{setpoint}"));
    v.windows(2)
        .map(|w| {
            let d = w[1] - w[0];
            // θ is reported in (−π, π]: a wrap is no motion.
            (d - std::f64::consts::TAU * (d / std::f64::consts::TAU).round()).abs()
        })
        .fold(0.0, f64::max)
}

#[test]
fn the_drives_follow_their_setpoints_within_a_count_plus_the_sample_hold_lag() {
    for method in [Method::NonRedundant, Method::Gain] {
        let r = run(method, Coupling::Jacobi, DRIVE_INTERNAL_STEP);
        assert!((r.times.last().unwrap() - r.times[0]) > 10.0, "one cycle");
        for joint in &JOINTS {
            // Jacobi holds r(t_k) over the step and the error is taken against r(t_k+1): the
            // servo (with velocity feed-forward) lags by at most that step of the reference
            // plus the quantisation of its encoder.
            let q = if joint.linear { Q_LINEAR } else { Q_ROTARY };
            let lag = max_step_change(&r, joint.setpoint);
            let error = max_abs(&column(&r, &format!("{}.following_error", joint.drive)));
            assert!(
                error <= q + lag,
                "{method} {}: following error {error:e} > count {q:e} + lag {lag:e}",
                joint.drive
            );
            let saturated = column(&r, &format!("{}.saturated", joint.drive));
            assert!(
                saturated.iter().all(|&s| s == 0.0),
                "{method} {}",
                joint.drive
            );
        }
        if method == Method::NonRedundant {
            // The 3RRR has no prismatic actuator: δ stays exactly 0.
            assert_eq!(max_abs(&column(&r, "drive_delta.position_meas")), 0.0);
        }
    }
}

#[test]
fn the_actual_pose_error_is_the_encoders_error_inside_the_worst_case() {
    let mut worst_actual = BTreeMap::new();
    for method in [Method::NonRedundant, Method::Gain] {
        let r = run(method, Coupling::Jacobi, DRIVE_INTERNAL_STEP);
        let dev_xy = column(&r, "manipulator.dev_xy");
        let dev_phi = column(&r, "manipulator.dev_phi");
        let nl_xy = column(&r, "manipulator.nl_err_xy");
        let nl_phi = column(&r, "manipulator.nl_err_phi");
        let errors: Vec<Vec<f64>> = JOINTS
            .iter()
            .map(|j| column(&r, &format!("{}.following_error", j.drive)))
            .collect();
        // Where every measured joint is within one count of its setpoint (the paper's Δθ, Δδ),
        // the measured pose lies in the image of the joint-error box, whose worst corner is the
        // nonlinear worst case (1 % for the curvature between the corners).
        let mut inside = 0;
        for k in 0..r.times.len() {
            let in_box = JOINTS.iter().zip(&errors).all(|(j, e)| {
                e[k].abs() <= if j.linear { Q_LINEAR } else { Q_ROTARY } * (1.0 + 1e-9)
            });
            if in_box {
                inside += 1;
                assert!(
                    dev_xy[k] <= 1.01 * nl_xy[k] && dev_phi[k].abs() <= 1.01 * nl_phi[k],
                    "{method} t = {}: dev {} mm / {} deg outside worst case {} mm / {} deg",
                    r.times[k],
                    dev_xy[k] * 1e3,
                    dev_phi[k].to_degrees(),
                    nl_xy[k] * 1e3,
                    nl_phi[k].to_degrees()
                );
            }
        }
        // The 3RRR's joints never leave the box; the γ pattern's δ lags by a few counts while
        // it switches (the pose is held then), which is about 40 % of its cycle.
        let share = inside as f64 / r.times.len() as f64;
        let expected = if method == Method::NonRedundant {
            0.99
        } else {
            0.5
        };
        assert!(share >= expected, "{method}: {share}");
        // The drives' motor encoders (2^17 counts per motor turn behind the gear, a joint quantum
        // of 1/1800 Δθ and 1/130 Δδ, docs/drives.md) no longer make the error of the order of
        // the bound by construction: the encoder view stays well inside it, and is not zero.
        let (actual, bound) = (max_abs(&dev_xy), max_abs(&column(&r, "manipulator.err_xy")));
        assert!(
            actual > 0.0 && actual <= 0.25 * bound && actual <= max_abs(&nl_xy),
            "{method}: actual {actual} vs bound {bound}"
        );
        worst_actual.insert(method, actual);
    }
    assert!(
        worst_actual[&Method::Gain] < worst_actual[&Method::NonRedundant],
        "the gamma pattern is more accurate: {worst_actual:?}"
    );
}

#[test]
fn gauss_seidel_differs_from_jacobi_by_the_one_step_lead_of_the_reference() {
    // Without the in-position handshake: its waits end at other steps in the two couplings,
    // which shifts the rest of the schedule by whole steps.
    let without_handshake = |coupling| {
        let mut cache = FmuCache::new();
        let mut system =
            robot_system(fmus(), &mut cache, &RobotOptions::new(Method::Gain)).unwrap();
        system.components[0]
            .parameters
            .push(("wait_in_position".into(), Value::Boolean(false)));
        let master = MasterOptions {
            coupling,
            record: recorded(),
            ..MasterOptions::default()
        };
        simulate_system(&system, &mut cache, &master, |_, _| {}).unwrap()
    };
    let jacobi = without_handshake(Coupling::Jacobi);
    let gauss_seidel = without_handshake(Coupling::GaussSeidel);
    assert_eq!(jacobi.times, gauss_seidel.times);
    for joint in &JOINTS {
        // Gauss–Seidel (manipulator first) hands each drive r(t_k+1) instead of r(t_k): the
        // reference is shifted by one step, and a servo (time-invariant, on an internal grid
        // that divides the step) answers with its motion shifted by one step. So the true joint
        // positions differ by the joint's own motion over a step, θ(t_k+1) − θ(t_k) (20 % for
        // the encoder's quantisation, which makes the response not exactly shift-invariant).
        let name = format!("{}.position", joint.drive);
        let (a, b) = (column(&jacobi, &name), column(&gauss_seidel, &name));
        let difference = a
            .iter()
            .zip(&b)
            .map(|(x, y)| (x - y).abs())
            .fold(0.0, f64::max);
        let lead = a
            .windows(2)
            .map(|w| (w[1] - w[0]).abs())
            .fold(0.0, f64::max);
        assert!(
            difference <= 1.2 * lead + 1e-12,
            "{name}: {difference:e} vs {lead:e}"
        );
        assert!(difference > 0.0, "{name}: the couplings must really differ");
    }
    // The mean pose error (now mostly the drives' following error, not their quantisation)
    // moves by less than the platform moves in one step: 0.1 m/s (the path speed) times 1 ms.
    let (a, b) = (
        mean(&column(&jacobi, "manipulator.dev_xy")),
        mean(&column(&gauss_seidel, "manipulator.dev_xy")),
    );
    assert!((a - b).abs() <= 0.1 * 1e-3, "{a} vs {b}");
}

#[test]
fn the_drives_internal_step_does_not_change_the_pose_error() {
    let coarse = run(Method::Gain, Coupling::Jacobi, DRIVE_INTERNAL_STEP);
    let fine = run(Method::Gain, Coupling::Jacobi, 1e-4);
    let (a, b) = (
        mean(&column(&coarse, "manipulator.dev_xy")),
        mean(&column(&fine, "manipulator.dev_xy")),
    );
    assert!((a - b).abs() <= 0.02 * b, "{a} vs {b}");
    for joint in JOINTS.iter().filter(|j| !j.linear) {
        let name = format!("{}.following_error", joint.drive);
        let (a, b) = (
            max_abs(&column(&coarse, &name)),
            max_abs(&column(&fine, &name)),
        );
        assert!((a - b).abs() <= 0.2 * b + 1e-12, "{name}: {a} vs {b}");
    }
    // δ's largest error is its lag while it switches, a transient inside one communication
    // step that the internal step resolves differently (38 vs 53 µm); both stay within one
    // count plus the sample-and-hold lag.
    let lag = max_step_change(&fine, "delta");
    for r in [&coarse, &fine] {
        assert!(max_abs(&column(r, "drive_delta.following_error")) <= Q_LINEAR + lag);
    }
}

#[test]
fn the_manipulator_redoes_the_actual_pose_when_only_the_measurements_change() {
    let mut cache = FmuCache::new();
    let fmu = cache.open(&fmus().manipulator).unwrap();
    let measured = ["theta1_meas", "theta2_meas", "theta3_meas", "delta_meas"];
    let instance = |initial: [f64; 4]| {
        let mut m = fmu.instantiate("m", Logging::Off).unwrap();
        m.set("use_measured", &Value::Boolean(true)).unwrap();
        m.setup_experiment(0.0, None, None).unwrap();
        m.enter_initialization_mode().unwrap();
        for (name, value) in measured.iter().zip(initial) {
            m.set_real_by_name(name, value).unwrap();
        }
        m.exit_initialization_mode().unwrap();
        m
    };
    let mut probe = instance([0.0; 4]);
    let setpoints: Vec<f64> = ["theta1", "theta2", "theta3", "delta"]
        .iter()
        .map(|n| probe.get_real_by_name(n).unwrap())
        .collect();
    let at_start: [f64; 4] = std::array::from_fn(|i| setpoints[i]);
    let moved: [f64; 4] = std::array::from_fn(|i| setpoints[i] + 2e-3);
    // A steps with the start joints, then gets new measurements (as after a master's transfer);
    // B has the new measurements before its step. Both must report the same at t = 0.5.
    let mut a = instance(at_start);
    a.do_step(0.0, 0.5).unwrap();
    let mut b = instance(at_start);
    for (name, value) in measured.iter().zip(moved) {
        a.set_real_by_name(name, value).unwrap();
        b.set_real_by_name(name, value).unwrap();
    }
    b.do_step(0.0, 0.5).unwrap();
    let outputs: Vec<_> = fmu
        .model_description()
        .output_variables()
        .filter(|v| v.value_type == prrr::harness::ValueType::Float64)
        .map(|v| v.name.clone())
        .collect();
    let fk = [
        "x_act", "y_act", "phi_act", "dev_x", "dev_y", "dev_phi", "dev_xy",
    ];
    for name in &outputs {
        let (x, y) = (
            a.get_real_by_name(name).unwrap(),
            b.get_real_by_name(name).unwrap(),
        );
        if fk.contains(&name.as_str()) {
            // Newton from different last solutions, both converged below 1e-13.
            assert!((x - y).abs() <= 1e-12, "{name}: {x} vs {y}");
        } else {
            assert_eq!(x.to_bits(), y.to_bits(), "{name}: {x} vs {y}");
        }
    }
    assert!(
        a.get_real_by_name("dev_xy").unwrap() > 1e-4,
        "the joints moved"
    );
}

/// Elements of an XML text: (parent path, name, attributes).
fn elements(xml: &str) -> Vec<(String, String, BTreeMap<String, String>)> {
    let mut reader = Reader::from_str(xml);
    let mut stack: Vec<String> = Vec::new();
    let mut out = Vec::new();
    loop {
        let event = reader.read_event().expect("well-formed XML");
        let (start, empty) = match &event {
            Event::Start(e) => (Some(e.clone()), false),
            Event::Empty(e) => (Some(e.clone()), true),
            Event::End(_) => {
                stack.pop();
                (None, false)
            }
            Event::Eof => break,
            _ => (None, false),
        };
        if let Some(e) = start {
            let name = String::from_utf8_lossy(e.name().as_ref().as_bytes()).into_owned();
            let attrs = e
                .attributes()
                .map(|a| {
                    let a = a.unwrap();
                    (
                        String::from_utf8_lossy(a.key.as_ref().as_bytes()).into_owned(),
                        a.normalized_value(quick_xml::XmlVersion::Implicit1_0)
                            .unwrap()
                            .into_owned(),
                    )
                })
                .collect();
            out.push((stack.join("/"), name.clone(), attrs));
            if !empty {
                stack.push(name);
            }
        }
    }
    out
}

#[test]
fn the_ssp_archive_is_well_formed_and_every_connection_meets_real_connectors() {
    let mut cache = FmuCache::new();
    let system = robot_system(fmus(), &mut cache, &RobotOptions::new(Method::Gain)).unwrap();
    let path = scratch().join(format!("system {}.ssp", std::process::id()));
    write_ssp(&system, &path).unwrap();
    let mut zip = zip::ZipArchive::new(std::fs::File::open(&path).unwrap()).unwrap();
    let read = |zip: &mut zip::ZipArchive<std::fs::File>, name: &str| {
        let mut text = String::new();
        std::io::Read::read_to_string(&mut zip.by_name(name).unwrap(), &mut text).unwrap();
        text
    };
    let ssd = read(&mut zip, SSD_NAME);
    let all = elements(&ssd);
    let root = &all[0];
    assert_eq!(root.1, "ssd:SystemStructureDescription");
    assert_eq!(root.2["version"], "1.0");
    assert_eq!(
        root.2["xmlns:ssd"],
        "http://ssp-standard.org/SSP1/SystemStructureDescription"
    );

    // Components: source in the archive, connectors that are real variables of that FMU.
    let mut connectors: HashMap<(String, String), String> = HashMap::new();
    let mut component = String::new();
    let mut components = Vec::new();
    for (parent, name, attrs) in &all {
        match name.as_str() {
            "ssd:Component" => {
                component = attrs["name"].clone();
                let source = &attrs["source"];
                assert_eq!(attrs["type"], "application/x-fmu-sharedlibrary");
                let fmu = scratch().join(format!("{component} {}.fmu", std::process::id()));
                std::io::copy(
                    &mut zip.by_name(source).unwrap(),
                    &mut std::fs::File::create(&fmu).unwrap(),
                )
                .unwrap();
                components.push((component.clone(), read_model_description(&fmu).unwrap()));
            }
            "ssd:Connector" => {
                assert!(parent.ends_with("ssd:Component/ssd:Connectors"), "{parent}");
                let description = &components.last().unwrap().1;
                let variable = description
                    .variable(&attrs["name"])
                    .unwrap_or_else(|| panic!("{component}.{} is no variable", attrs["name"]));
                let kind = match variable.causality {
                    Causality::Input => "input",
                    Causality::Output => "output",
                    other => panic!("{component}.{}: {other:?}", attrs["name"]),
                };
                assert_eq!(attrs["kind"], kind, "{component}.{}", attrs["name"]);
                connectors.insert(
                    (component.clone(), attrs["name"].clone()),
                    attrs["kind"].clone(),
                );
            }
            "ssd:ParameterBinding" => {
                let ssv = read(&mut zip, &attrs["source"]);
                let description = &components.last().unwrap().1;
                let parameters: Vec<_> = elements(&ssv)
                    .into_iter()
                    .filter(|e| e.1 == "ssv:Parameter")
                    .collect();
                assert!(!parameters.is_empty());
                for (_, _, p) in parameters {
                    let v = description.variable(&p["name"]).unwrap();
                    assert!(
                        matches!(v.causality, Causality::Parameter | Causality::Input),
                        "{}",
                        p["name"]
                    );
                }
            }
            _ => {}
        }
    }
    assert_eq!(components.len(), 5);
    let connections: Vec<_> = all
        .iter()
        .filter(|e| e.1 == "ssd:Connection")
        .map(|e| &e.2)
        .collect();
    assert_eq!(connections.len(), system.connections.len());
    for c in connections {
        let start = (c["startElement"].clone(), c["startConnector"].clone());
        let end = (c["endElement"].clone(), c["endConnector"].clone());
        assert_eq!(
            connectors.get(&start).map(String::as_str),
            Some("output"),
            "{start:?}"
        );
        assert_eq!(
            connectors.get(&end).map(String::as_str),
            Some("input"),
            "{end:?}"
        );
    }
    let experiment = all.iter().find(|e| e.1 == "ssd:DefaultExperiment").unwrap();
    assert_eq!(
        experiment.2["stopTime"].parse::<f64>().unwrap(),
        system.experiment.stop
    );
    let step = all
        .iter()
        .find(|e| e.1 == "osp:FixedStepAlgorithm")
        .unwrap();
    assert_eq!(step.2["baseStepSize"].parse::<f64>().unwrap(), H);
}

#[test]
fn a_connection_to_a_variable_that_does_not_exist_is_refused_by_name() {
    let mut cache = FmuCache::new();
    let mut system =
        robot_system(fmus(), &mut cache, &RobotOptions::new(Method::NonRedundant)).unwrap();
    system.connections.push(Connection {
        from: Port::new("manipulator", "theta1"),
        to: Port::new("drive2", "torque_ref"),
    });
    let Err(error) = simulate_system(&system, &mut cache, &MasterOptions::default(), |_, _| {})
    else {
        panic!("a connection to a missing variable must be refused");
    };
    assert!(error.to_string().contains("torque_ref"), "{error}");
}

#[test]
fn fmus_are_packaged_only_when_missing_or_stale() {
    let dir = scratch().join(format!("staleness {}", std::process::id()));
    // The shipped libraries, out of the shipped FMUs, under cargo's file names.
    let lib_dir = scratch().join(format!("staleness libraries {}", std::process::id()));
    std::fs::create_dir_all(&lib_dir).unwrap();
    let target = prrr::package::Target::host().unwrap();
    for prepared in prrr::models::catalog().models() {
        let id = prepared.info().model_identifier;
        let fmu = harness_common::packaged()
            .join(prrr::package::fmu_file_name(prepared, FmiVersion::Fmi3));
        let mut zip = zip::ZipArchive::new(std::fs::File::open(fmu).unwrap()).unwrap();
        let mut entry = zip
            .by_name(&format!(
                "binaries/x86_64-linux/{}",
                target.library_name(id)
            ))
            .unwrap();
        let mut out = std::fs::File::create(lib_dir.join(target.cargo_library_name(id))).unwrap();
        std::io::copy(&mut entry, &mut out).unwrap();
    }
    let ensure_fmus = |dir: &std::path::Path, version| ensure_fmus_from(dir, &lib_dir, version);
    let (set, written) = ensure_fmus(&dir, FmiVersion::Fmi2).unwrap();
    assert_eq!(written.len(), 4, "missing: all packaged");
    assert!(set.manipulator.is_file() && set.drive.is_file());
    assert!(ensure_fmus(&dir, FmiVersion::Fmi2).unwrap().1.is_empty());
    // An archive that is not what this build writes (here: another library) is stale.
    let mut zip = zip::ZipWriter::new(std::fs::File::create(&set.drive).unwrap());
    zip.start_file(
        "binaries/linux64/prrr_drive.so",
        zip::write::SimpleFileOptions::default(),
    )
    .unwrap();
    std::io::Write::write_all(&mut zip, b"not this build").unwrap();
    zip.finish().unwrap();
    assert_eq!(ensure_fmus(&dir, FmiVersion::Fmi2).unwrap().1.len(), 4);
    assert!(ensure_fmus(&dir, FmiVersion::Fmi2).unwrap().1.is_empty());
}

/// Recording is reading: every 10th point of a run equals the same point of the run that
/// records every step (bit for bit, on-demand outputs included), and the end is recorded.
#[test]
fn recording_every_tenth_point_keeps_those_points_exactly() {
    let full = run(Method::Gain, Coupling::Jacobi, DRIVE_INTERNAL_STEP);
    let mut cache = FmuCache::new();
    let system = robot_system(fmus(), &mut cache, &RobotOptions::new(Method::Gain)).unwrap();
    let master = MasterOptions {
        record: recorded(),
        record_every: 10,
        ..MasterOptions::default()
    };
    let sparse = simulate_system(&system, &mut cache, &master, |_, _| {}).unwrap();
    assert_every_nth_row(&sparse, &full, 10, "recorded every 10th step");
}

/// `sub` holds every `every`-th row of `full` and its last one, bit for bit.
fn assert_every_nth_row(sub: &SimulationResult, full: &SimulationResult, every: u64, what: &str) {
    let columns = full.names.len();
    let last = full.times.len() - 1;
    let expected: Vec<usize> = (0..=last)
        .filter(|i| *i as u64 % every == 0 || *i == last)
        .collect();
    assert_eq!(sub.times.len(), expected.len(), "{what}");
    for (row, &i) in expected.iter().enumerate() {
        assert_eq!(
            sub.times[row].to_bits(),
            full.times[i].to_bits(),
            "{what}: row {row}"
        );
        let got = &sub.values[row * columns..(row + 1) * columns];
        let want = &full.values[i * columns..(i + 1) * columns];
        for (k, (g, w)) in got.iter().zip(want).enumerate() {
            assert_eq!(
                g.to_bits(),
                w.to_bits(),
                "{what}: t = {}: {}",
                full.times[i],
                full.names[k]
            );
        }
    }
}

/// The parallel master makes the same calls with the same arguments on every instance as the
/// serial one: any thread count gives the serial run bit for bit, at every recorded point and
/// with a recording interval that does not divide the run.
#[test]
fn jacobi_on_several_threads_equals_the_serial_run_bit_for_bit() {
    let full = run(Method::Gain, Coupling::Jacobi, DRIVE_INTERNAL_STEP);
    let mut cache = FmuCache::new();
    let system = robot_system(fmus(), &mut cache, &RobotOptions::new(Method::Gain)).unwrap();
    for (threads, every) in [(2, 1), (3, 7), (5, 1), (8, 13)] {
        let master = MasterOptions {
            record: recorded(),
            record_every: every,
            threads,
            ..MasterOptions::default()
        };
        let mut reported = Vec::new();
        let parallel =
            simulate_system(&system, &mut cache, &master, |done, _| reported.push(done)).unwrap();
        let last = full.times.len() as u64 - 1;
        assert_eq!(reported.last(), Some(&last), "progress reaches the end");
        assert_every_nth_row(
            &parallel,
            &full,
            every,
            &format!("{threads} threads, every {every}"),
        );
        assert!(parallel.terminated_at.is_none());
    }
}
