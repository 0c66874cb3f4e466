//! Hostile input against every FMU (both models, both FMI versions), through the exported C
//! functions:
//!
//! - every variable set to NaN, ±∞, ±1e308, ±5e-324, 0 and the Int32 extremes, in every mode
//!   in which a set is possible, then initialised, stepped and read: the set's status follows
//!   from the variable's causality, variability and declared range (derived here from the FMI
//!   rules, not from the export layer's tables); every refusal is logged naming the function
//!   and the variable; no call returns OK or Warning while an output is not finite; `reset`
//!   brings the instance back to bit-identical results;
//! - hostile communication step sizes (5e-324, 1e-12 … 1e9 s);
//! - hostile FMU states: every single-bit flip and every truncation of one state of each FMU,
//!   flips with a repaired checksum, states of the other model and of the other FMI version;
//! - the dependencies declared in ModelStructure against those observed by perturbing every
//!   input (and tunable parameter), without and with a `doStep`.

use std::collections::{BTreeMap, BTreeSet};
use std::time::Instant;

use crate::hostile_common::{Inst, Value, DISCARD, ERROR, OK, WARNING};
use prrr::fmi::registry::Prepared;
use prrr::fmi::variables::{Causality, VarType, Variability, Variable};
use prrr::fmi::FmiVersion;
use prrr::models::drive::MAX_INTERNAL_STEPS_PER_CALL;

const H: f64 = 1e-3;

fn drive() -> &'static Prepared {
    prrr::models::catalog().by_name("drive").unwrap()
}

fn manipulator() -> &'static Prepared {
    prrr::models::catalog().by_name("manipulator").unwrap()
}

fn var(p: &'static Prepared, name: &str) -> &'static Variable {
    p.variables.iter().find(|v| v.name == name).unwrap()
}

/// Values set by name.
type Settings = Vec<(&'static str, Value)>;

/// The base configurations every case starts from: parameters set while Instantiated.
fn configurations() -> Vec<(&'static Prepared, &'static str, Settings)> {
    use Value::*;
    vec![
        (drive(), "defaults", vec![]),
        (
            manipulator(),
            "trajectory mode, criterion none",
            vec![("criterion", I32(0))],
        ),
        (
            manipulator(),
            "follow mode, measured joints, nonlinear bound",
            vec![
                ("operating_mode", I32(1)),
                ("use_measured", Bool(1)),
                ("compute_nonlinear", Bool(1)),
            ],
        ),
    ]
}

/// Where in the life cycle a value is set.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
enum Stage {
    Instantiated,
    Initialization,
    Step,
}

/// Whether the FMI rules allow setting `v` at `stage` (FMI 2 §4.2.4 / FMI 3 §2.3 with the
/// variable tables): inputs always, parameters before initialisation ends, tunable parameters
/// also in step mode, nothing else ever.
fn may_set(v: &Variable, stage: Stage) -> bool {
    match v.causality {
        Causality::Input => true,
        Causality::Parameter => match v.variability {
            Variability::Tunable => true,
            Variability::Fixed => stage != Stage::Step,
            _ => false,
        },
        _ => false,
    }
}

/// Whether `x` lies in the declared range of `v` (and is finite).
fn in_range(v: &Variable, x: Value) -> bool {
    let x = match x {
        Value::F64(x) => x,
        Value::I32(i) => f64::from(i),
        Value::Bool(_) => return true,
    };
    x.is_finite() && v.min.is_none_or(|m| x >= m) && v.max.is_none_or(|m| x <= m)
}

/// The hostile values of a variable's type (FMI 2 Booleans also as C ints other than 0 and 1).
fn hostile_values(v: &Variable, version: FmiVersion) -> Vec<Value> {
    match v.ty {
        VarType::Float64 => [
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
            1e308,
            -1e308,
            5e-324,
            -5e-324,
            0.0,
        ]
        .map(Value::F64)
        .to_vec(),
        VarType::Int32 => [i32::MIN, i32::MAX, 0, -1].map(Value::I32).to_vec(),
        VarType::Boolean => match version {
            FmiVersion::Fmi2 => [0, 1, 2, -1].map(Value::Bool).to_vec(),
            FmiVersion::Fmi3 => [0, 1].map(Value::Bool).to_vec(),
        },
    }
}

fn set_function(inst: &Inst, ty: VarType) -> String {
    match ty {
        VarType::Float64 => inst.function("fmi2SetReal", "fmi3SetFloat64"),
        VarType::Int32 => inst.function("fmi2SetInteger", "fmi3SetInt32"),
        VarType::Boolean => inst.function("fmi2SetBoolean", "fmi3SetBoolean"),
    }
}

/// Every output of every type and every calculated parameter, read one by one.
fn read_all(inst: &Inst) -> Vec<(&'static str, u32, Value)> {
    inst.model
        .variables
        .iter()
        .filter(|v| {
            matches!(
                v.causality,
                Causality::Output | Causality::CalculatedParameter
            )
        })
        .map(|v| {
            let (s, x) = inst.get(v);
            (v.name, s, x)
        })
        .collect()
}

/// The invariant after a call that returned `status`: OK or Warning leave every output
/// readable with OK (or Warning) and finite; anything else was logged naming `function`.
fn check_after(inst: &mut Inst, what: &str, function: &str, status: u32) -> bool {
    match status {
        OK | WARNING => {
            for (name, s, x) in read_all(inst) {
                assert!(
                    matches!(s, OK | WARNING),
                    "{what}: {function} returned {status}, then reading `{name}` gave {s}: {:?}",
                    inst.news()
                );
                if let Value::F64(x) = x {
                    assert!(
                        x.is_finite(),
                        "{what}: {function} returned {status} with `{name}` = {x}"
                    );
                }
            }
            inst.news();
            true
        }
        _ => {
            let news = inst.news();
            assert!(
                news.iter().any(|m| m.contains(function)),
                "{what}: {function} returned {status} without a message naming it: {news:?}"
            );
            false
        }
    }
}

/// Reads every output after a call that computes nothing itself (a set, entering
/// initialisation): the read is where the model computes, so each read is OK (or Warning) with
/// a finite value, or Error with a message naming the getter.
fn read_after_set(inst: &mut Inst, what: &str) -> bool {
    let mut alive = true;
    for v in inst.model.variables.iter().filter(|v| {
        matches!(
            v.causality,
            Causality::Output | Causality::CalculatedParameter
        )
    }) {
        let (s, x) = inst.get(v);
        match s {
            OK | WARNING => {
                if let Value::F64(x) = x {
                    assert!(x.is_finite(), "{what}: read `{}` = {x} with OK", v.name);
                }
            }
            ERROR => {
                let getter = match v.ty {
                    VarType::Float64 => inst.function("fmi2GetReal", "fmi3GetFloat64"),
                    VarType::Int32 => inst.function("fmi2GetInteger", "fmi3GetInt32"),
                    VarType::Boolean => inst.function("fmi2GetBoolean", "fmi3GetBoolean"),
                };
                let news = inst.news();
                assert!(
                    news.iter().any(|m| m.contains(&getter)),
                    "{what}: reading `{}` failed without saying why: {news:?}",
                    v.name
                );
                alive = false;
            }
            s => panic!("{what}: reading `{}` gave status {s}", v.name),
        }
    }
    inst.news();
    alive
}

/// Brings a reset (or new) instance through its base configuration to `stage`; in step mode
/// after one step, whose outputs are returned.
fn prepare(
    inst: &mut Inst,
    base: &[(&'static str, Value)],
    stage: Stage,
) -> Option<Vec<(&'static str, u32, Value)>> {
    for (name, x) in base {
        assert_eq!(inst.set(var(inst.model, name).vr, *x), OK, "base {name}");
    }
    if stage >= Stage::Initialization {
        assert_eq!(inst.enter_init(None), OK, "{:?}", inst.news());
    }
    if stage == Stage::Step {
        assert!(
            matches!(inst.exit_init(), OK | WARNING),
            "{:?}",
            inst.news()
        );
        assert!(matches!(inst.step(0.0, H), OK | WARNING));
        let outputs = read_all(inst);
        inst.news();
        return Some(outputs);
    }
    inst.news();
    None
}

fn same_bits(a: &[(&str, u32, Value)], b: &[(&str, u32, Value)]) -> bool {
    let bits = |x: &Value| match x {
        Value::F64(x) => x.to_bits(),
        Value::I32(i) => *i as u64,
        Value::Bool(b) => *b as u64,
    };
    a.len() == b.len()
        && a.iter()
            .zip(b)
            .all(|(x, y)| x.0 == y.0 && x.1 == y.1 && bits(&x.2) == bits(&y.2))
}

#[test]
fn every_variable_survives_every_hostile_value_in_every_mode() {
    let started = Instant::now();
    let mut counts: BTreeMap<String, usize> = BTreeMap::new();
    for (model, config, base) in configurations() {
        for version in FmiVersion::BOTH {
            let mut inst = Inst::new(model, version);
            let reference = prepare(&mut inst, &base, Stage::Step).unwrap();
            for v in &model.variables {
                for x in hostile_values(v, version) {
                    for stage in [Stage::Instantiated, Stage::Initialization, Stage::Step] {
                        let what = format!(
                            "{} ({config}): `{}` = {x:?} in {stage:?}",
                            inst.label(),
                            v.name
                        );
                        assert_eq!(inst.reset(), OK, "{what}: reset {:?}", inst.news());
                        if let Some(outputs) = prepare(&mut inst, &base, stage) {
                            assert!(
                                same_bits(&outputs, &reference),
                                "{what}: after reset the instance does not repeat its first step"
                            );
                        }
                        let function = set_function(&inst, v.ty);
                        let status = inst.set(v.vr, x);
                        let news = inst.news();
                        let accepted = may_set(v, stage) && in_range(v, x);
                        if accepted {
                            assert_eq!(status, OK, "{what}: refused: {news:?}");
                        } else {
                            assert_eq!(status, ERROR, "{what}: accepted");
                            assert!(
                                news.iter()
                                    .any(|m| m.contains(&function) && m.contains(v.name)),
                                "{what}: refusal without a message naming {function} and the variable: {news:?}"
                            );
                        }
                        *counts
                            .entry(format!(
                                "set {}",
                                if accepted { "accepted" } else { "refused" }
                            ))
                            .or_default() += 1;
                        if !accepted {
                            continue;
                        }
                        // Go on with the hostile value in place: initialise, read, step, read.
                        let mut t = if stage == Stage::Step { H } else { 0.0 };
                        let mut alive = true;
                        if stage == Stage::Instantiated {
                            let s = inst.enter_init(None);
                            let f = inst.function(
                                "fmi2EnterInitializationMode",
                                "fmi3EnterInitializationMode",
                            );
                            alive = if matches!(s, OK | WARNING) {
                                read_after_set(&mut inst, &what)
                            } else {
                                check_after(&mut inst, &what, &f, s)
                            };
                        }
                        if stage == Stage::Initialization {
                            alive = read_after_set(&mut inst, &what);
                        }
                        if alive && stage <= Stage::Initialization {
                            let f = inst.function(
                                "fmi2ExitInitializationMode",
                                "fmi3ExitInitializationMode",
                            );
                            let s = inst.exit_init();
                            alive = check_after(&mut inst, &what, &f, s);
                        } else if alive {
                            alive = read_after_set(&mut inst, &what);
                        }
                        for _ in 0..3 {
                            if !alive {
                                break;
                            }
                            let s = inst.step(t, H);
                            t += H;
                            let f = inst.function("fmi2DoStep", "fmi3DoStep");
                            alive = check_after(&mut inst, &what, &f, s);
                        }
                        *counts
                            .entry(format!(
                                "ran on {}",
                                if alive { "to the end" } else { "to an error" }
                            ))
                            .or_default() += 1;
                    }
                }
            }
        }
    }
    println!("{counts:?} in {:.1} s", started.elapsed().as_secs_f64());
    assert!(counts["set refused"] > 1000 && counts["set accepted"] > 300);
}

/// The time of the instance (value reference 0).
fn time(inst: &Inst) -> f64 {
    let (s, t) = inst.get_f64s(&[0]);
    assert_eq!(s, OK);
    t[0]
}

#[test]
fn hostile_step_sizes_are_computed_refused_or_discarded_with_a_message() {
    let sizes = [5e-324, 1e-12, 1e-9, 1e-6, 1e-3, 1.0, 1e3, 1e6, 1e9];
    for (model, config, base) in configurations() {
        for version in FmiVersion::BOTH {
            let mut inst = Inst::new(model, version);
            prepare(&mut inst, &base, Stage::Step);
            let do_step = inst.function("fmi2DoStep", "fmi3DoStep");
            for h in sizes {
                let what = format!("{} ({config}): doStep of {h:e} s", inst.label());
                let t = time(&inst);
                let started = Instant::now();
                let status = inst.step(t, h);
                let took = started.elapsed();
                let after = time(&inst);
                match status {
                    OK | WARNING => {
                        assert_eq!(after, t + h, "{what}: time after the step");
                        check_after(&mut inst, &what, &do_step, status);
                    }
                    DISCARD => {
                        // Refused before any work: the time is unchanged, the message gives
                        // the limit, and a step within it goes on at once.
                        let news = inst.news();
                        assert!(
                            news.iter().any(|m| m.contains(&do_step)
                                && m.contains(&MAX_INTERNAL_STEPS_PER_CALL.to_string())
                                && m.contains("retry")),
                            "{what}: {news:?}"
                        );
                        assert_eq!(after, t, "{what}: a discarded step moved the time");
                        println!("{what}: Discard after {:.3} ms", took.as_secs_f64() * 1e3);
                        assert_eq!(inst.step(t, H), OK, "{what}: retry {:?}", inst.news());
                    }
                    _ => {
                        check_after(&mut inst, &what, &do_step, status);
                        assert_eq!(inst.reset(), OK);
                        prepare(&mut inst, &base, Stage::Step);
                    }
                }
            }
        }
    }
}

#[test]
fn the_drive_discards_a_step_beyond_its_limit_and_computes_one_at_it() {
    for version in FmiVersion::BOTH {
        let mut inst = Inst::new(drive(), version);
        prepare(&mut inst, &[], Stage::Step);
        // The integration step at the start values: sample_time / ceil(sample_time / internal_step).
        let dt = 2.5e-4 / 3.0;
        let t = time(&inst);
        // 1e6 s would be 1.2e10 internal steps: refused at once.
        let started = Instant::now();
        assert_eq!(inst.step(t, 1e6), DISCARD);
        println!(
            "{version:?}: doStep(t, 1e6) returned Discard in {:.3} ms",
            started.elapsed().as_secs_f64() * 1e3
        );
        let news = inst.news();
        assert!(
            news.iter()
                .any(|m| m.contains("1200000000") && m.contains(" internal steps of ")),
            "{news:?}"
        );
        // Exactly the limit is done (the grid point t + limit·dt), one internal step more is not.
        let limit = MAX_INTERNAL_STEPS_PER_CALL as f64 * dt;
        let next_grid = (t / dt).round() * dt;
        assert_eq!(inst.step(t, next_grid - t + limit + dt), DISCARD);
        assert_eq!(
            inst.step(t, next_grid - t + limit - 0.5 * dt),
            OK,
            "{:?}",
            inst.news()
        );
    }
}

/// An instance in a state worth saving: stepped a while with inputs away from their starts.
fn busy(model: &'static Prepared, version: FmiVersion) -> Inst {
    let mut inst = Inst::new(model, version);
    let base: Settings = if model.info().name == "drive" {
        vec![]
    } else {
        vec![
            ("operating_mode", Value::I32(1)),
            ("use_measured", Value::Bool(1)),
            ("compute_nonlinear", Value::Bool(1)),
        ]
    };
    prepare(&mut inst, &base, Stage::Step);
    let input = if model.info().name == "drive" {
        ("position_ref", 0.3)
    } else {
        ("x_ref", 0.38)
    };
    assert_eq!(inst.set(var(model, input.0).vr, Value::F64(input.1)), OK);
    for k in 1..20 {
        assert!(matches!(inst.step(k as f64 * H, H), OK | WARNING));
    }
    inst.news();
    inst
}

/// The outputs after `n` more steps from the instance's time.
fn continue_for(inst: &mut Inst, n: usize) -> Vec<(&'static str, u32, Value)> {
    let t = time(inst);
    for k in 0..n {
        let s = inst.step(t + k as f64 * H, H);
        assert!(matches!(s, OK | WARNING), "{:?}", inst.news());
    }
    read_all(inst)
}

#[test]
fn every_bit_flip_and_every_truncation_of_a_state_is_refused_and_the_instance_recovers() {
    for model in [drive(), manipulator()] {
        for version in FmiVersion::BOTH {
            let mut inst = busy(model, version);
            let state = inst.serialized_state().unwrap();
            let label = inst.label();
            let deserialize = inst.function("fmi2DeSerializeFMUstate", "fmi3DeserializeFMUState");
            let mut cases = 0usize;
            let mut refused = |inst: &mut Inst, bytes: &[u8], what: &str| {
                let before = inst.problem_count();
                let (s, function) = inst.restore(bytes);
                assert_eq!(s, ERROR, "{label}: {what} accepted by {function}");
                // The text of every FMI 3 refusal, and of every 64th FMI 2 one, is read (FMI 2
                // messages share one list per process; the others are counted).
                cases += 1;
                assert!(
                    inst.refusal_logged(before, &deserialize, cases % 64 == 0),
                    "{label}: {what} refused without a message naming {deserialize}"
                );
                // Usable: the good state restores.
                assert_eq!(inst.restore(&state).0, OK, "{label}: after {what}");
            };
            for bit in 0..state.len() * 8 {
                let mut b = state.clone();
                b[bit / 8] ^= 1 << (bit % 8);
                refused(&mut inst, &b, &format!("flip of bit {bit}"));
            }
            for n in 0..state.len() {
                refused(&mut inst, &state[..n], &format!("truncation to {n} bytes"));
            }
            let mut longer = state.clone();
            longer.extend_from_slice(&[0; 4]);
            refused(&mut inst, &longer, "4 bytes appended");
            // After all that, the instance continues exactly as one that saw none of it.
            let mut twin = busy(model, version);
            assert!(
                same_bits(&continue_for(&mut inst, 5), &continue_for(&mut twin, 5)),
                "{label}"
            );
            println!(
                "{label}: {} bit flips and {} truncations refused",
                state.len() * 8,
                state.len()
            );
        }
    }
}

/// CRC-32 of a state's body, recomputed after a deliberate change.
fn with_repaired_checksum(mut bytes: Vec<u8>) -> Vec<u8> {
    let n = bytes.len() - 4;
    let crc = crc32fast::hash(&bytes[..n]);
    bytes[n..].copy_from_slice(&crc.to_le_bytes());
    bytes
}

#[test]
fn flips_with_a_repaired_checksum_are_refused_or_never_give_a_non_finite_output() {
    for model in [drive(), manipulator()] {
        let version = FmiVersion::Fmi3;
        let mut inst = busy(model, version);
        let state = inst.serialized_state().unwrap();
        let (mut refused, mut accepted) = (0, 0);
        for bit in 0..(state.len() - 4) * 8 {
            let mut b = state.clone();
            b[bit / 8] ^= 1 << (bit % 8);
            let b = with_repaired_checksum(b);
            let what = format!("{}: bit {bit} flipped, checksum repaired", inst.label());
            let (s, function) = inst.restore(&b);
            if s != OK {
                assert!(
                    inst.news().iter().any(|m| m.contains(function)),
                    "{what}: refused silently"
                );
                refused += 1;
            } else {
                accepted += 1;
                // A state that passes every check: its outputs are finite or refused, and a
                // step either works with finite outputs or fails with a message.
                if read_after_set(&mut inst, &what) {
                    let t = time(&inst);
                    let s = inst.step(t, H);
                    let f = inst.function("fmi2DoStep", "fmi3DoStep");
                    check_after(&mut inst, &what, &f, s);
                }
            }
            assert_eq!(inst.restore(&state).0, OK);
        }
        println!("{}: {refused} refused, {accepted} accepted", inst.label());
    }
}

#[test]
fn states_cross_fmi_versions_but_not_models() {
    for model in [drive(), manipulator()] {
        let mut two = busy(model, FmiVersion::Fmi2);
        let mut three = busy(model, FmiVersion::Fmi3);
        let from_two = two.serialized_state().unwrap();
        let from_three = three.serialized_state().unwrap();
        // Accepted both ways, and the instance continues as the one that saved the state.
        let mut fresh3 = Inst::new(model, FmiVersion::Fmi3);
        assert_eq!(
            fresh3.restore(&from_two),
            (OK, "fmi3SetFMUState"),
            "{:?}",
            fresh3.news()
        );
        let mut fresh2 = Inst::new(model, FmiVersion::Fmi2);
        assert_eq!(
            fresh2.restore(&from_three),
            (OK, "fmi2SetFMUstate"),
            "{:?}",
            fresh2.news()
        );
        let reference = continue_for(&mut two, 7);
        assert!(
            same_bits(&continue_for(&mut fresh3, 7), &reference),
            "FMI 2 state in FMI 3"
        );
        assert!(
            same_bits(&continue_for(&mut fresh2, 7), &reference),
            "FMI 3 state in FMI 2"
        );
        assert!(same_bits(&continue_for(&mut three, 7), &reference));
        // The other model's state is refused, saying so.
        let other = if model.info().name == "drive" {
            manipulator()
        } else {
            drive()
        };
        for version in FmiVersion::BOTH {
            let mut foreign = Inst::new(other, version);
            let (s, _) = foreign.restore(&from_two);
            assert_eq!(s, ERROR);
            let news = foreign.news();
            assert!(news.iter().any(|m| m.contains("another model")), "{news:?}");
        }
    }
}

// ---- Dependencies: declared (ModelStructure) against observed ---------------------------------

/// Value reference → declared dependencies of every output, read from the rendered XML:
/// FMI 2 `<Outputs><Unknown index dependencies>` (1-based indices into ModelVariables) and
/// FMI 3 `<Output valueReference dependencies>`.
fn declared(p: &Prepared, version: FmiVersion) -> BTreeMap<u32, BTreeSet<u32>> {
    use quick_xml::events::Event;
    let xml = &p.rendered(version).xml;
    let mut reader = quick_xml::Reader::from_str(xml);
    let mut order: Vec<u32> = Vec::new(); // FMI 2: index - 1 → value reference
    let mut out = BTreeMap::new();
    // FMI 2: the ModelStructure list being read (Outputs, Derivatives, InitialUnknowns).
    let mut list = String::new();
    let attr = |e: &quick_xml::events::BytesStart, name: &str| -> Option<String> {
        e.attributes()
            .flatten()
            .find(|a| a.key.as_ref().as_bytes() == name.as_bytes())
            .map(|a| {
                a.normalized_value(quick_xml::XmlVersion::Implicit1_0)
                    .unwrap()
                    .into_owned()
            })
    };
    let numbers = |s: Option<String>| -> Vec<u32> {
        s.unwrap_or_default()
            .split_whitespace()
            .map(|n| n.parse().unwrap())
            .collect()
    };
    loop {
        match reader.read_event().unwrap() {
            Event::Start(e) | Event::Empty(e) => {
                let name = String::from_utf8_lossy(e.name().as_ref().as_bytes()).into_owned();
                match (version, name.as_str()) {
                    (FmiVersion::Fmi2, "ScalarVariable") => {
                        order.push(attr(&e, "valueReference").unwrap().parse().unwrap());
                    }
                    (FmiVersion::Fmi2, "Outputs" | "Derivatives" | "InitialUnknowns") => {
                        list = name.clone();
                    }
                    (FmiVersion::Fmi2, "Unknown") if list == "Outputs" => {
                        // InitialUnknowns declare no dependencies here (= every known, FMI 2
                        // §2.2.8); Model Exchange's Derivatives are not outputs.
                        if let Some(deps) = attr(&e, "dependencies") {
                            let index: usize = attr(&e, "index").unwrap().parse().unwrap();
                            let deps = numbers(Some(deps))
                                .iter()
                                .map(|i| order[*i as usize - 1])
                                .collect();
                            out.insert(order[index - 1], deps);
                        }
                    }
                    (FmiVersion::Fmi3, "Output") => {
                        let vr = attr(&e, "valueReference").unwrap().parse().unwrap();
                        out.insert(vr, numbers(attr(&e, "dependencies")).into_iter().collect());
                    }
                    _ => {}
                }
            }
            Event::Eof => break,
            _ => {}
        }
    }
    out
}

/// Whether two readings of one output differ beyond the last-bit noise of an iterative solver.
fn moved(a: Value, b: Value) -> bool {
    match (a, b) {
        (Value::F64(a), Value::F64(b)) => (a - b).abs() > 1e-12 * (1.0 + a.abs().max(b.abs())),
        (a, b) => a != b,
    }
}

/// Configurations in which every declared dependency can show (the union is compared).
fn dependency_configurations(p: &Prepared) -> Vec<Settings> {
    use Value::*;
    if p.info().name == "drive" {
        return vec![
            vec![],
            vec![("position_modulo", F64(std::f64::consts::TAU))],
        ];
    }
    let mut out = vec![vec![]];
    for source in 0..3 {
        for measured in [0, 1] {
            out.push(vec![
                ("operating_mode", I32(1)),
                ("delta_source", I32(source)),
                ("use_measured", Bool(measured)),
                ("use_true", Bool(measured)),
                ("compute_nonlinear", Bool(1)),
                // A wide δ range, so that delta_cmd can make the pose unreachable.
                ("delta_min", F64(-2.0)),
                ("delta_max", F64(2.0)),
                ("target_x", F64(0.3)),
                ("target_y", F64(0.6)),
                // E off B1, so that chain 1 turns with the platform (φ reaches θ1, ψ1).
                ("x_B1p", F64(0.02)),
            ]);
        }
    }
    // Chain 2 short: turning the platform makes the pose unreachable (φ reaches `reachable`).
    out.push(vec![
        ("operating_mode", I32(1)),
        ("l21", F64(0.35)),
        ("l22", F64(0.35)),
    ]);
    out
}

fn outputs_of(inst: &Inst) -> Vec<(u32, Value)> {
    inst.model
        .variables
        .iter()
        .filter(|v| v.causality == Causality::Output)
        .map(|v| {
            let (s, x) = inst.get(v);
            assert!(
                matches!(s, OK | WARNING),
                "{}: reading {}",
                inst.label(),
                v.name
            );
            (v.vr, x)
        })
        .collect()
}

#[test]
fn declared_dependencies_equal_the_observed_ones() {
    for model in [drive(), manipulator()] {
        let d2 = declared(model, FmiVersion::Fmi2);
        let d3 = declared(model, FmiVersion::Fmi3);
        assert_eq!(
            d2,
            d3,
            "{}: FMI 2 and FMI 3 declare different dependencies",
            model.info().name
        );
        let outputs: Vec<&Variable> = model
            .variables
            .iter()
            .filter(|v| v.causality == Causality::Output)
            .collect();
        assert_eq!(d3.len(), outputs.len());
        let knowns: Vec<&Variable> = model
            .variables
            .iter()
            .filter(|v| {
                v.causality == Causality::Input
                    || (v.causality == Causality::Parameter
                        && v.variability == Variability::Tunable)
            })
            .collect();
        for version in FmiVersion::BOTH {
            let mut direct: BTreeMap<u32, BTreeSet<u32>> = BTreeMap::new();
            for base in dependency_configurations(model) {
                let mut inst = Inst::new(model, version);
                // Observed right after initialisation (no doStep yet) and after doSteps.
                prepare(&mut inst, &base, Stage::Initialization);
                assert!(matches!(inst.exit_init(), OK | WARNING));
                let first = inst.serialized_state();
                let mut points =
                    vec![first.unwrap_or_else(|| panic!("{base:?}: {:?}", inst.news()))];
                assert!(matches!(inst.step(0.0, H), OK | WARNING));
                // Measured (and true) joints at the commanded ones, so that forward kinematics
                // converges.
                if model.info().name == "manipulator" {
                    for (meas, of) in [
                        ("theta1_meas", "theta1"),
                        ("theta2_meas", "theta2"),
                        ("theta3_meas", "theta3"),
                        ("delta_meas", "delta"),
                        ("theta1_true", "theta1"),
                        ("theta2_true", "theta2"),
                        ("theta3_true", "theta3"),
                        ("delta_true", "delta"),
                    ] {
                        let (_, x) = inst.get(var(model, of));
                        assert_eq!(inst.set(var(model, meas).vr, x), OK);
                    }
                    // A moving reference, so that the rates (θ̇ = B⁻¹(A ẋ − b δ̇)) are not 0.
                    for (name, x) in [
                        ("x_ref", 0.371),
                        ("y_ref", 0.551),
                        ("phi_ref", 0.01),
                        ("delta_cmd", 0.01),
                    ] {
                        assert_eq!(inst.set(var(model, name).vr, Value::F64(x)), OK);
                    }
                    assert!(matches!(inst.step(H, H), OK | WARNING));
                } else {
                    assert_eq!(inst.set(var(model, "position_ref").vr, Value::F64(0.2)), OK);
                    assert!(matches!(inst.step(H, H), OK | WARNING));
                }
                points.push(inst.serialized_state().unwrap());
                inst.news();
                for saved in &points {
                    assert_eq!(inst.restore(saved).0, OK);
                    let nominal = outputs_of(&inst);
                    for k in &knowns {
                        let (_, x0) = inst.get(k);
                        let perturbed: Vec<Value> = match x0 {
                            Value::F64(x) => [1e-4, -0.05, 0.3, -0.3, 1.0, -1.0, 3.0, -3.0, 10.0]
                                .iter()
                                .map(|d| Value::F64(x + d))
                                .filter(|x| in_range(k, *x))
                                .collect(),
                            Value::I32(i) => vec![Value::I32(i + 1)],
                            Value::Bool(b) => vec![Value::Bool(1 - b)],
                        };
                        for x in perturbed {
                            assert_eq!(inst.restore(saved).0, OK);
                            assert_eq!(inst.set(k.vr, x), OK, "{} = {x:?}", k.name);
                            for ((vr, a), (_, b)) in nominal.iter().zip(outputs_of(&inst)) {
                                if moved(*a, b) {
                                    direct.entry(*vr).or_default().insert(k.vr);
                                }
                            }
                        }
                    }
                }
                inst.news();
            }
            let name = |vr: &u32| model.variable(*vr).unwrap().name;
            let names = |s: &BTreeSet<u32>| s.iter().map(name).collect::<Vec<_>>();
            let empty = BTreeSet::new();
            let mut wrong = Vec::new();
            // Co-Simulation's knowns are the inputs: the continuous states that Model Exchange
            // outputs also declare are checked by perturbing the states in Model Exchange
            // (drive_model_exchange.rs).
            let known_vrs: BTreeSet<u32> = knowns.iter().map(|k| k.vr).collect();
            for out in &outputs {
                let want: BTreeSet<u32> = d3[&out.vr].intersection(&known_vrs).copied().collect();
                let want = &want;
                let got = direct.get(&out.vr).unwrap_or(&empty);
                // `singular` changes only on a set of measure zero (exactly at a singularity):
                // no perturbation reaches it, so only "observed ⊆ declared" is checked for it.
                let agree = if out.name == "singular" {
                    got.is_subset(want)
                } else {
                    got == want
                };
                if !agree {
                    wrong.push(format!(
                        "`{}`: observed direct dependencies {:?}, declared {:?}",
                        out.name,
                        names(got),
                        names(want)
                    ));
                }
            }
            assert!(
                wrong.is_empty(),
                "{} {version:?}:\n{}",
                model.info().name,
                wrong.join("\n")
            );
        }
    }
}

#[test]
fn the_model_description_states_the_drive_s_bound_on_one_do_step() {
    let limit = MAX_INTERNAL_STEPS_PER_CALL.to_string();
    for version in FmiVersion::BOTH {
        let xml = &drive().rendered(version).xml;
        let internal_step = xml
            .lines()
            .find(|l| l.contains("name=\"internal_step\""))
            .unwrap();
        assert!(
            internal_step.contains(&limit),
            "{version:?}: {internal_step}"
        );
    }
    assert!(drive().info().documentation.contains(&limit));
}
