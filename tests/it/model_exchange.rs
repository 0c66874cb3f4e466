//! Model Exchange through the in-process C ABI: the call order of both standards'
//! state machines, NULL / zero-length arrays, `setTime` invalidating the outputs, time events
//! counted against the instants where Co-Simulation's discrete outputs change, the
//! manipulator's ME outputs against its CS outputs at the same times, a switch request in
//! event mode, and wrong-mode calls refused with a message naming the rule.

use std::ffi::c_void;

use crate::abi::fmi2::*;
use crate::abi::fmi3::*;
use crate::common::{
    cstring, drive, fmi2_callbacks, fmi2_messages, log3, manipulator, Fmu2, Fmu3, Log3, ERROR, OK,
};
use fmi_sys::fmi2 as sys2;
use prrr::fmi::registry::Prepared;
use prrr::fmi::variables::VarType;
use prrr::fmi::Causality;
use prrr::models::manipulator::variables::vr;

/// An FMI 2 Model Exchange instance, freed on drop.
struct Me2 {
    c: *mut c_void,
    name: String,
    _callbacks: Box<sys2::fmi2CallbackFunctions>,
}

impl Me2 {
    fn new(model: &Prepared, name: &str) -> Option<Self> {
        let callbacks = Box::new(fmi2_callbacks());
        let (n, guid) = (cstring(name), cstring(&model.fmi2.token));
        let c = unsafe {
            fmi2Instantiate(
                n.as_ptr(),
                sys2::fmi2Type_fmi2ModelExchange,
                guid.as_ptr(),
                std::ptr::null(),
                &*callbacks,
                0,
                1,
            )
        };
        (!c.is_null()).then(|| Me2 {
            c,
            name: name.into(),
            _callbacks: callbacks,
        })
    }

    fn messages(&self) -> Vec<String> {
        fmi2_messages(&self.name)
            .into_iter()
            .map(|(_, m)| m)
            .collect()
    }

    fn has_message(&self, part: &str) -> bool {
        self.messages().iter().any(|m| m.contains(part))
    }

    /// Instantiated → Event Mode.
    fn init(&self) {
        unsafe {
            assert_eq!(fmi2SetupExperiment(self.c, 0, 0.0, 0.0, 0, 0.0), OK);
            assert_eq!(fmi2EnterInitializationMode(self.c), OK);
            assert_eq!(
                fmi2ExitInitializationMode(self.c),
                OK,
                "{:?}",
                self.messages()
            );
        }
    }

    fn event_iteration(&self) -> sys2::fmi2EventInfo {
        let mut info = sys2::fmi2EventInfo {
            newDiscreteStatesNeeded: 1,
            terminateSimulation: 1,
            nominalsOfContinuousStatesChanged: 1,
            valuesOfContinuousStatesChanged: 1,
            nextEventTimeDefined: 0,
            nextEventTime: 0.0,
        };
        assert_eq!(
            unsafe { fmi2NewDiscreteStates(self.c, &mut info) },
            OK,
            "{:?}",
            self.messages()
        );
        assert_eq!(
            (info.newDiscreteStatesNeeded, info.terminateSimulation),
            (0, 0)
        );
        assert_eq!(
            (
                info.nominalsOfContinuousStatesChanged,
                info.valuesOfContinuousStatesChanged
            ),
            (0, 0)
        );
        info
    }

    fn real(&self, vr: u32) -> f64 {
        let mut x = f64::NAN;
        assert_eq!(
            unsafe { fmi2GetReal(self.c, &vr, 1, &mut x) },
            OK,
            "{:?}",
            self.messages()
        );
        x
    }

    fn int(&self, vr: u32) -> i32 {
        let mut x = -7;
        assert_eq!(unsafe { fmi2GetInteger(self.c, &vr, 1, &mut x) }, OK);
        x
    }

    fn boolean(&self, vr: u32) -> bool {
        let mut x = -7;
        assert_eq!(unsafe { fmi2GetBoolean(self.c, &vr, 1, &mut x) }, OK);
        x != 0
    }
}

impl Drop for Me2 {
    fn drop(&mut self) {
        unsafe { fmi2FreeInstance(self.c) };
    }
}

/// An FMI 3 Model Exchange instance, freed on drop.
struct Me3 {
    inst: *mut c_void,
    log: Box<Log3>,
}

impl Me3 {
    fn new(model: &Prepared) -> Option<Self> {
        let log: Box<Log3> = Box::default();
        let (name, token) = (cstring("me3"), cstring(&model.fmi3.token));
        let inst = unsafe {
            fmi3InstantiateModelExchange(
                name.as_ptr(),
                token.as_ptr(),
                std::ptr::null(),
                false,
                true,
                &*log as *const Log3 as *mut c_void,
                Some(log3),
            )
        };
        (!inst.is_null()).then(|| Me3 { inst, log })
    }

    fn messages(&self) -> Vec<String> {
        self.log
            .lock()
            .unwrap()
            .iter()
            .map(|m| m.2.clone())
            .collect()
    }

    fn has_message(&self, part: &str) -> bool {
        self.messages().iter().any(|m| m.contains(part))
    }

    fn init(&self) {
        unsafe {
            assert_eq!(
                fmi3EnterInitializationMode(self.inst, false, 0.0, 0.0, false, 0.0),
                OK
            );
            assert_eq!(
                fmi3ExitInitializationMode(self.inst),
                OK,
                "{:?}",
                self.messages()
            );
        }
    }

    /// One event iteration; the next event time, if announced.
    fn event_iteration(&self) -> Option<f64> {
        let (mut again, mut stop, mut nominals, mut values, mut defined, mut next) =
            (true, true, true, true, false, f64::NAN);
        let status = unsafe {
            fmi3UpdateDiscreteStates(
                self.inst,
                &mut again,
                &mut stop,
                &mut nominals,
                &mut values,
                &mut defined,
                &mut next,
            )
        };
        assert_eq!(status, OK, "{:?}", self.messages());
        assert_eq!(
            (again, stop, nominals, values),
            (false, false, false, false)
        );
        defined.then_some(next)
    }

    fn get(&self, vrs: &[u32]) -> Vec<f64> {
        let mut x = vec![f64::NAN; vrs.len()];
        let status =
            unsafe { fmi3GetFloat64(self.inst, vrs.as_ptr(), vrs.len(), x.as_mut_ptr(), x.len()) };
        assert_eq!(status, OK, "{:?}", self.messages());
        x
    }

    fn discrete(&self) -> (i32, bool) {
        let (mut segment, mut switching) = (-7, false);
        unsafe {
            assert_eq!(
                fmi3GetInt32(self.inst, &vr::SEGMENT.vr(), 1, &mut segment, 1),
                OK
            );
            assert_eq!(
                fmi3GetBoolean(self.inst, &vr::SWITCHING.vr(), 1, &mut switching, 1),
                OK
            );
        }
        (segment, switching)
    }
}

impl Drop for Me3 {
    fn drop(&mut self) {
        unsafe { fmi3FreeInstance(self.inst) };
    }
}

/// Every Float64 output of the manipulator.
fn float_outputs() -> Vec<u32> {
    manipulator()
        .variables
        .iter()
        .filter(|v| v.causality == Causality::Output && v.ty == VarType::Float64)
        .map(|v| v.vr)
        .collect()
}

fn cs_discrete(cs: &Fmu3) -> (i32, bool) {
    let (mut segment, mut switching) = (-7, false);
    unsafe {
        assert_eq!(
            fmi3GetInt32(cs.inst, &vr::SEGMENT.vr(), 1, &mut segment, 1),
            OK
        );
        assert_eq!(
            fmi3GetBoolean(cs.inst, &vr::SWITCHING.vr(), 1, &mut switching, 1),
            OK
        );
    }
    (segment, switching)
}

/// Both models declare both interfaces in one description and instantiate for Model
/// Exchange through both ABIs (the drive's ME port: tests/it/drive_model_exchange.rs).
#[test]
fn both_models_offer_model_exchange_beside_co_simulation() {
    for model in [manipulator(), drive()] {
        assert!(model.info().model_exchange.is_some());
        assert!(Me2::new(model, "me2_both").is_some());
        assert!(Me3::new(model).is_some());
        for xml in [&model.fmi2.xml, &model.fmi3.xml] {
            assert!(xml.contains("<ModelExchange") && xml.contains("<CoSimulation"));
        }
    }
}

/// A call on an FMI 2 instance, returning its status.
type Call2 = fn(&Me2) -> u32;

/// FMI 2: the whole call sequence of §3.2.3 with zero-length arrays (NULL pointers), and each
/// wrong-mode call refused with the rule it broke.
#[test]
fn fmi2_call_order_and_zero_length_arrays() {
    let me = Me2::new(manipulator(), "me2_order").expect("the manipulator offers ME");
    let null = std::ptr::null_mut::<f64>();
    unsafe {
        // Nominals are available from Instantiated on; no state means n = 0 with NULL.
        assert_eq!(fmi2GetNominalsOfContinuousStates(me.c, null, 0), OK);
        me.init();
        // Event Mode after initialization: states, derivatives, indicators (none) readable.
        assert_eq!(fmi2GetContinuousStates(me.c, null, 0), OK);
        assert_eq!(fmi2GetDerivatives(me.c, null, 0), OK);
        assert_eq!(fmi2GetEventIndicators(me.c, null, 0), OK);
        let info = me.event_iteration();
        assert_eq!(info.nextEventTimeDefined, 1);
        assert!(info.nextEventTime > 0.0);
        // The first side, travelled (the trajectory starts moving at once).
        assert_eq!(
            (me.int(vr::SEGMENT.vr()), me.boolean(vr::SWITCHING.vr())),
            (1, false)
        );
        assert_eq!(fmi2EnterContinuousTimeMode(me.c), OK);
        assert_eq!(fmi2SetContinuousStates(me.c, std::ptr::null(), 0), OK);
        assert_eq!(fmi2GetDerivatives(me.c, null, 0), OK);
        // setTime invalidates the outputs: x moves along the first side.
        let x0 = me.real(vr::X.vr());
        assert_eq!(fmi2SetTime(me.c, 0.5 * info.nextEventTime), OK);
        let x1 = me.real(vr::X.vr());
        assert_ne!(x0, x1);
        let (mut enter, mut terminate) = (1, 1);
        assert_eq!(
            fmi2CompletedIntegratorStep(me.c, 1, &mut enter, &mut terminate),
            OK
        );
        assert_eq!((enter, terminate), (0, 0));
        assert_eq!(fmi2SetTime(me.c, info.nextEventTime), OK);
        assert_eq!(fmi2EnterEventMode(me.c), OK);
        let second = me.event_iteration();
        assert!(second.nextEventTime > info.nextEventTime);
        assert_eq!(fmi2EnterContinuousTimeMode(me.c), OK);
        // A length that is not the declared one (0 states).
        let mut one = 0.0;
        assert_eq!(fmi2GetDerivatives(me.c, &mut one, 1), ERROR);
        assert!(me.has_message("fmi2GetDerivatives: 1 derivatives passed, the model has 0"));
    }
    // Wrong modes, one fresh instance per refusal (an Error terminates the instance).
    let refusals: [(&str, Call2, &str); 5] = [
        (
            "me2_time",
            |m| unsafe { fmi2SetTime(m.c, 0.0) },
            "fmi2SetTime is not allowed in Instantiated",
        ),
        (
            "me2_step",
            |m| {
                m.init();
                unsafe { fmi2DoStep(m.c, 0.0, 1e-3, 1) }
            },
            "fmi2DoStep is not allowed in Event Mode",
        ),
        (
            "me2_ct",
            |m| {
                m.init();
                unsafe { fmi2CompletedIntegratorStep(m.c, 1, &mut 0, &mut 0) }
            },
            "fmi2CompletedIntegratorStep is not allowed in Event Mode",
        ),
        (
            "me2_new",
            |m| {
                m.init();
                m.event_iteration();
                unsafe {
                    fmi2EnterContinuousTimeMode(m.c);
                    fmi2NewDiscreteStates(m.c, &mut std::mem::zeroed())
                }
            },
            "fmi2NewDiscreteStates is not allowed in Continuous-Time Mode",
        ),
        (
            "me2_int",
            |m| {
                m.init();
                m.event_iteration();
                unsafe {
                    fmi2EnterContinuousTimeMode(m.c);
                    fmi2SetInteger(m.c, &vr::SWITCH_REQUEST.vr(), 1, &1)
                }
            },
            "only continuous inputs can be set in Continuous-Time Mode",
        ),
    ];
    for (name, call, why) in refusals {
        let m = Me2::new(manipulator(), name).unwrap();
        assert_eq!(call(&m), ERROR, "{name}");
        assert!(m.has_message(why), "{name}: {:?}", m.messages());
    }
    // A Co-Simulation instance refuses the ME functions by naming its interface.
    let cs = Fmu2::of(manipulator(), "me2_cs", None);
    cs.init(0.0, None);
    assert_eq!(
        unsafe { fmi2GetDerivatives(cs.c, std::ptr::null_mut(), 0) },
        ERROR
    );
    assert!(cs
        .errors()
        .iter()
        .any(|m| m.contains("instantiated for Co-Simulation")));
}

/// FMI 3: the counts, NULL / zero-length arrays and wrong-mode calls.
#[test]
fn fmi3_counts_zero_length_arrays_and_modes() {
    let me = Me3::new(manipulator()).expect("the manipulator offers ME");
    let null = std::ptr::null_mut::<f64>();
    let (mut nx, mut nz) = (9, 9);
    unsafe {
        assert_eq!(fmi3GetNumberOfContinuousStates(me.inst, &mut nx), OK);
        assert_eq!(fmi3GetNumberOfEventIndicators(me.inst, &mut nz), OK);
        assert_eq!((nx, nz), (0, 0));
        assert_eq!(fmi3SetTime(me.inst, 0.0), ERROR);
        assert!(me.has_message("fmi3SetTime is not allowed in Instantiated"));
    }
    let me = Me3::new(manipulator()).unwrap();
    me.init();
    unsafe {
        assert_eq!(fmi3GetContinuousStates(me.inst, null, 0), OK);
        assert_eq!(fmi3GetContinuousStateDerivatives(me.inst, null, 0), OK);
        assert_eq!(fmi3GetEventIndicators(me.inst, null, 0), OK);
        assert_eq!(fmi3GetNominalsOfContinuousStates(me.inst, null, 0), OK);
        assert!(me.event_iteration().is_some());
        assert_eq!(fmi3EnterContinuousTimeMode(me.inst), OK);
        assert_eq!(fmi3SetContinuousStates(me.inst, std::ptr::null(), 0), OK);
        let (mut enter, mut terminate) = (true, true);
        assert_eq!(
            fmi3CompletedIntegratorStep(me.inst, true, &mut enter, &mut terminate),
            OK
        );
        assert_eq!((enter, terminate), (false, false));
        assert_eq!(
            fmi3UpdateDiscreteStates(
                me.inst, &mut false, &mut false, &mut false, &mut false, &mut false, &mut 0.0
            ),
            ERROR
        );
        assert!(me.has_message("fmi3UpdateDiscreteStates is not allowed in Continuous-Time Mode"));
    }
}

/// Trajectory mode over the default experiment, stepped like an event-driven master with a
/// grid of 1 ms: at every grid time every Float64 output equals Co-Simulation's at that time,
/// the discrete outputs too (between events), and the time events are exactly the instants
/// where Co-Simulation's `segment` / `switching` change (counted on the same grid).
#[test]
fn trajectory_mode_equals_co_simulation_and_announces_every_change() {
    let stop = manipulator().info().default_experiment.stop_time;
    let h = 1e-3;
    let outputs = float_outputs();
    let me = Me3::new(manipulator()).unwrap();
    me.init();
    let cs = Fmu3::of(manipulator(), None);
    cs.init(0.0, None);
    let mut next = me.event_iteration();
    unsafe { assert_eq!(fmi3EnterContinuousTimeMode(me.inst), OK) };
    let mut events = Vec::new();
    let (mut cs_changes, mut last_cs) = (0, cs_discrete(&cs));
    let mut diffs = vec![0.0_f64; outputs.len()];
    let mut ranges = vec![(f64::INFINITY, f64::NEG_INFINITY); outputs.len()];
    let n = (stop / h).round() as usize;
    for k in 1..=n {
        let t = k as f64 * h;
        // Events up to t first (an event exactly at t is handled before t's values).
        while let Some(te) = next.filter(|&te| te <= t) {
            unsafe {
                assert_eq!(fmi3SetTime(me.inst, te), OK);
                assert_eq!(
                    fmi3CompletedIntegratorStep(me.inst, true, &mut false, &mut false),
                    OK
                );
                assert_eq!(fmi3EnterEventMode(me.inst), OK);
            }
            next = me.event_iteration();
            events.push(te);
            unsafe { assert_eq!(fmi3EnterContinuousTimeMode(me.inst), OK) };
        }
        unsafe { assert_eq!(fmi3SetTime(me.inst, t), OK) };
        assert_eq!(cs.step(t - h, h), OK);
        let (a, b) = (
            me.get(&outputs),
            outputs.iter().map(|&v| cs.get(v)).collect::<Vec<_>>(),
        );
        for (i, (x, y)) in a.iter().zip(&b).enumerate() {
            diffs[i] = diffs[i].max((x - y).abs());
            ranges[i] = (ranges[i].0.min(*y), ranges[i].1.max(*y));
        }
        let now = cs_discrete(&cs);
        if now != last_cs {
            cs_changes += 1;
            last_cs = now;
        }
        // Grid times within rounding of an event may see either side in CS; elsewhere equal.
        if next.is_none_or(|te| (te - t).abs() > 1e-9)
            && events.last().is_none_or(|te| (te - t).abs() > 1e-9)
        {
            assert_eq!(me.discrete(), now, "discrete outputs at t = {t}");
        }
    }
    // The same closed form at the same times (CS's time is t − h + h, which may differ from
    // t in the last bit).
    for (i, d) in diffs.iter().enumerate() {
        let range = (ranges[i].1 - ranges[i].0).max(f64::MIN_POSITIVE);
        assert!(
            *d <= 1e-9 * range || *d == 0.0,
            "output vr {}: ME − CS = {d:e} over a range of {range:e}",
            outputs[i]
        );
    }
    let worst = diffs
        .iter()
        .zip(&ranges)
        .map(|(d, r)| if *d == 0.0 { 0.0 } else { d / (r.1 - r.0) })
        .fold(0.0, f64::max);
    eprintln!(
        "ME vs CS, trajectory mode, 1 ms grid: max |diff| / range = {worst:e}; {} time events",
        events.len()
    );
    // Each change CS shows on the grid is one event (no event falls in the same 1 ms as another).
    let cs_visible = events.iter().filter(|&&te| te < stop - h).count();
    assert!(cs_changes >= 1);
    assert_eq!(cs_visible, cs_changes, "events {events:?}");
}

/// Follow mode with `delta_source = 2`: a `switch_request` set in Event Mode starts a switch at
/// that time; `switching` holds (latched) until the announced end of the switch, and `segment`
/// counts the switch.
#[test]
fn a_switch_request_is_handled_in_event_mode() {
    let me = Me3::new(manipulator()).unwrap();
    unsafe {
        assert_eq!(
            fmi3SetInt32(me.inst, &vr::OPERATING_MODE.vr(), 1, &1, 1),
            OK
        );
        assert_eq!(fmi3SetInt32(me.inst, &vr::DELTA_SOURCE.vr(), 1, &2, 1), OK);
    }
    me.init();
    assert_eq!(
        me.event_iteration(),
        None,
        "follow mode without a switch has no time event"
    );
    let (segment0, switching0) = me.discrete();
    assert!(!switching0);
    unsafe {
        assert_eq!(fmi3EnterContinuousTimeMode(me.inst), OK);
        assert_eq!(fmi3SetTime(me.inst, 0.25), OK);
        assert_eq!(fmi3EnterEventMode(me.inst), OK);
        assert_eq!(
            fmi3SetInt32(me.inst, &vr::SWITCH_REQUEST.vr(), 1, &1, 1),
            OK
        );
    }
    let end = me
        .event_iteration()
        .expect("the switch's end is a time event");
    assert!(end > 0.25);
    assert_eq!(me.discrete(), (segment0 + 1, true));
    unsafe {
        assert_eq!(fmi3EnterContinuousTimeMode(me.inst), OK);
        // Past the end but before the event is handled: still latched.
        assert_eq!(fmi3SetTime(me.inst, end + 1e-3), OK);
    }
    assert_eq!(me.discrete(), (segment0 + 1, true));
    // An FMU state saved now keeps the latch and Continuous-Time Mode.
    let mut saved = std::ptr::null_mut();
    unsafe { assert_eq!(fmi3GetFMUState(me.inst, &mut saved), OK) };
    let delta_dot = me.get(&[vr::DELTA_DOT.vr()])[0];
    assert_eq!(delta_dot, 0.0, "the switch's δ motion has ended");
    unsafe {
        assert_eq!(fmi3SetTime(me.inst, end), OK);
        assert_eq!(fmi3EnterEventMode(me.inst), OK);
    }
    assert_eq!(me.event_iteration(), None);
    assert_eq!(me.discrete(), (segment0 + 1, false));
    unsafe {
        assert_eq!(fmi3SetFMUState(me.inst, saved), OK);
        // Restored in Continuous-Time Mode, past the switch's end: still latched.
        assert_eq!(fmi3SetTime(me.inst, end + 1e-3), OK);
        assert_eq!(me.discrete(), (segment0 + 1, true));
        assert_eq!(fmi3FreeFMUState(me.inst, &mut saved), OK);
    }
    // A Co-Simulation instance refuses the ME instance's state (saved in Continuous-Time Mode).
    let cs = Fmu3::of(manipulator(), None);
    let mut ct_state = std::ptr::null_mut();
    let mut size = 0;
    let mut bytes = Vec::new();
    unsafe {
        assert_eq!(fmi3GetFMUState(me.inst, &mut ct_state), OK);
        assert_eq!(fmi3SerializedFMUStateSize(me.inst, ct_state, &mut size), OK);
        bytes.resize(size, 0u8);
        assert_eq!(
            fmi3SerializeFMUState(me.inst, ct_state, bytes.as_mut_ptr(), size),
            OK
        );
        let mut into = std::ptr::null_mut();
        assert_eq!(
            fmi3DeserializeFMUState(cs.inst, bytes.as_ptr(), size, &mut into),
            ERROR
        );
    }
    assert!(cs
        .messages()
        .iter()
        .any(|m| m.contains("by an instance of the other interface")));
}

fn set_bool3(inst: *mut c_void, vr: u32, x: bool) {
    assert_eq!(unsafe { fmi3SetBoolean(inst, &vr, 1, &x, 1) }, OK);
}

fn set_f64(inst: *mut c_void, vr: u32, x: f64) {
    assert_eq!(unsafe { fmi3SetFloat64(inst, &vr, 1, &x, 1) }, OK);
}

/// The in-position handshake in Model Exchange. The importer's joints are off by 2 Δθ / 2 Δδ
/// except once the trajectory has waited `SETTLE` at a switch end: the FMU holds the schedule
/// at each switch end (a time event), re-checks every `in_position_poll` by time events and
/// releases at the first check at least `SETTLE` after the hold began, so every wait is
/// ⌈SETTLE/poll⌉ polls. While held the pose stands; outside holds the pose is the free
/// trajectory's (a Co-Simulation run without handshake) at t − wait_time.
#[test]
fn the_in_position_handshake_holds_at_switch_ends_in_event_mode() {
    const POLL: f64 = 1e-3;
    const SETTLE: f64 = 0.0125;
    let expected_wait = (SETTLE / POLL).ceil() * POLL;
    let stop = manipulator().info().default_experiment.stop_time;
    let me = Me3::new(manipulator()).unwrap();
    set_bool3(me.inst, vr::USE_MEASURED.vr(), true);
    set_f64(me.inst, vr::IN_POSITION_POLL.vr(), POLL);
    me.init();
    let free = Fmu3::of(manipulator(), None);
    free.init(0.0, None);
    let joints = [
        vr::THETA[0].vr(),
        vr::THETA[1].vr(),
        vr::THETA[2].vr(),
        vr::DELTA.vr(),
    ];
    let measured = [
        vr::THETA_MEAS[0].vr(),
        vr::THETA_MEAS[1].vr(),
        vr::THETA_MEAS[2].vr(),
        vr::DELTA_MEAS.vr(),
    ];
    let off = [
        2.0 * 0.1f64.to_radians(),
        2.0 * 0.1f64.to_radians(),
        2.0 * 0.1f64.to_radians(),
        2e-5,
    ];
    let pose = [vr::X.vr(), vr::Y.vr(), vr::PHI.vr(), vr::DELTA.vr()];
    let waiting = |me: &Me3| {
        let mut w = false;
        assert_eq!(
            unsafe { fmi3GetBoolean(me.inst, &vr::WAITING.vr(), 1, &mut w, 1) },
            OK
        );
        w
    };
    // The joints the importer reports at t: the setpoints, off unless settled.
    let report = |me: &Me3, settled: bool| {
        let q = me.get(&joints);
        for i in 0..4 {
            set_f64(
                me.inst,
                measured[i],
                q[i] + if settled { 0.0 } else { off[i] },
            );
        }
    };
    report(&me, false);
    let mut next = me.event_iteration();
    unsafe { assert_eq!(fmi3EnterContinuousTimeMode(me.inst), OK) };
    let (mut hold_start, mut held_pose): (Option<f64>, Vec<f64>) = (None, Vec::new());
    let (mut waits, mut last_total, mut free_time, mut compared) = (Vec::new(), 0.0, 0.0, 0);
    let h = 1e-4;
    let mut t = 0.0;
    while t < stop {
        t = (t + h).min(stop);
        while let Some(te) = next.filter(|&te| te <= t) {
            unsafe { assert_eq!(fmi3SetTime(me.inst, te), OK) };
            report(&me, hold_start.is_some_and(|s| te - s >= SETTLE - 1e-12));
            unsafe { assert_eq!(fmi3EnterEventMode(me.inst), OK) };
            next = me.event_iteration();
            unsafe { assert_eq!(fmi3EnterContinuousTimeMode(me.inst), OK) };
            let total = me.get(&[vr::WAIT_TIME.vr()])[0];
            match (hold_start, waiting(&me)) {
                (None, true) => {
                    hold_start = Some(te);
                    held_pose = me.get(&pose);
                    assert!(next.is_some_and(|n| (n - te - POLL).abs() < 1e-12), "polls");
                }
                (Some(_), false) => {
                    waits.push(total - last_total);
                    last_total = total;
                    hold_start = None;
                }
                _ => {}
            }
        }
        unsafe { assert_eq!(fmi3SetTime(me.inst, t), OK) };
        let now = me.get(&pose);
        if hold_start.is_some() {
            assert_eq!(now, held_pose, "the pose stands while held, t = {t}");
            continue;
        }
        // The free trajectory at the schedule's time t − wait_time.
        let schedule = t - me.get(&[vr::WAIT_TIME.vr()])[0];
        if schedule > free_time {
            assert_eq!(free.step(free_time, schedule - free_time), OK);
            free_time = schedule;
        }
        for (i, &vr) in pose.iter().enumerate() {
            let d = (now[i] - free.get(vr)).abs();
            assert!(
                d < 1e-9,
                "vr {vr} at t = {t}: ME {} vs free {}",
                now[i],
                free.get(vr)
            );
        }
        compared += 1;
    }
    eprintln!("ME handshake: waits {waits:?} (expected {expected_wait} each), {compared} samples");
    assert!(waits.len() >= 2, "{waits:?}");
    for w in &waits {
        assert!((w - expected_wait).abs() < 1e-9, "{waits:?}");
    }
    assert!(compared > 1000);
}
