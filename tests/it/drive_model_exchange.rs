//! The drive's Model Exchange interface, in-process: an importer's loop through the
//! FMI 3 C functions (explicit Euler, time events at the announced instants, state events where
//! an indicator changes sign) counts one time event per controller tick at `t_0 + k·T_s` and
//! follows the drive's own Co-Simulation run, with and without backlash; the derivatives the
//! ME interface reports match finite differences of the Co-Simulation integration at a tiny
//! `internal_step`.

use std::ffi::c_void;
use std::sync::Mutex;

use crate::abi::fmi3::*;
use crate::common::{cstring, drive, log3, Fmu3, Log3, OK};
use prrr::fmi::logger::Sink;
use prrr::fmi::model::ModelContext;
use prrr::fmi::state::{Reader, Writer};
use prrr::fmi::variables::Var;
use prrr::fmi::{Logger, Model, Values};
use prrr::models::drive::{vr, ENTRY};

/// An FMI 3 Model Exchange instance of the drive (freed by [`Fmu3`]'s drop).
fn me3() -> Fmu3 {
    let log: Box<Log3> = Box::new(Mutex::new(Vec::new()));
    let (name, token) = (cstring("drive-me3"), cstring(&drive().fmi3.token));
    let inst: *mut c_void = unsafe {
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
    assert!(!inst.is_null(), "{:?}", log.lock().unwrap());
    Fmu3 { inst, log }
}

/// The outputs compared between the interfaces.
const OUTPUTS: [(&str, u32); 8] = [
    ("position_meas", vr::POSITION_MEAS.vr()),
    ("position", vr::POSITION.vr()),
    ("motor_position", vr::MOTOR_POSITION.vr()),
    ("velocity", vr::VELOCITY.vr()),
    ("torque", vr::TORQUE.vr()),
    ("following_error", vr::FOLLOWING_ERROR.vr()),
    ("velocity_estimate", vr::VELOCITY_ESTIMATE.vr()),
    ("torque_command", vr::TORQUE_COMMAND.vr()),
];

fn sample(f: &Fmu3) -> [f64; 8] {
    OUTPUTS.map(|(_, vr)| f.get(vr))
}

fn ticks(f: &Fmu3) -> i32 {
    let mut n = -1;
    let r = vr::CONTROLLER_TICKS.vr();
    assert_eq!(unsafe { fmi3GetInt32(f.inst, &r, 1, &mut n, 1) }, OK);
    n
}

/// A run: the outputs every `output` seconds (before the event there, which is when the
/// Co-Simulation outputs at that time hold), the announced time events, the state events.
struct MeRun {
    samples: Vec<[f64; 8]>,
    time_events: Vec<f64>,
    state_events: usize,
    ticks: i32,
}

/// The importer's loop: explicit Euler of step `h` up to each announced time event (hit
/// exactly), `setpoint(t)` applied at every step boundary as a continuous input, a state event
/// at the end of a step where an indicator changed sign.
fn run_me(
    params: &[(u32, f64)],
    stop: f64,
    h: f64,
    output: f64,
    setpoint: impl Fn(f64) -> f64,
) -> MeRun {
    let f = me3();
    let (mut nx, mut nz) = (0, 0);
    let mut run = MeRun {
        samples: Vec::new(),
        time_events: Vec::new(),
        state_events: 0,
        ticks: 0,
    };
    unsafe {
        for &(vr, x) in params {
            assert_eq!(f.set(vr, x), OK);
        }
        assert_eq!(fmi3GetNumberOfContinuousStates(f.inst, &mut nx), OK);
        assert_eq!(fmi3GetNumberOfEventIndicators(f.inst, &mut nz), OK);
        assert_eq!((nx, nz), (3, 2));
        f.set(vr::POSITION_REF.vr(), setpoint(0.0));
        f.init(0.0, Some(stop));
        // At the start time before its event, as Co-Simulation after initialization.
        let mut before = Some(sample(&f));
        let mut next = f64::NAN;
        let event = |next: &mut f64| {
            let mut flags = [true; 5];
            let [a, b, c, d, e] = &mut flags;
            assert_eq!(
                fmi3UpdateDiscreteStates(f.inst, a, b, c, d, e, next),
                OK,
                "{:?}",
                f.messages()
            );
            assert!(
                !flags[0] && !flags[1] && !flags[2],
                "one iteration, no termination"
            );
            assert!(flags[4], "the next tick is always announced");
        };
        event(&mut next);
        run.time_events.push(0.0);
        run.samples.push(merge(before.take().unwrap(), sample(&f)));
        assert_eq!(fmi3EnterContinuousTimeMode(f.inst), OK);
        let (mut x, mut dx, mut z, mut z_new) = ([0.0; 3], [0.0; 3], [0.0; 2], [0.0; 2]);
        assert_eq!(fmi3GetEventIndicators(f.inst, z.as_mut_ptr(), 2), OK);
        let mut t = 0.0;
        let mut next_output = output;
        while t < stop {
            // (The output times are ticks here: hit exactly as time events; a step ending
            // within rounding of the event ends on it.)
            let t_new = if next - (t + h) < 1e-3 * h {
                next
            } else {
                t + h
            }
            .min(stop);
            assert_eq!(fmi3GetContinuousStates(f.inst, x.as_mut_ptr(), 3), OK);
            assert_eq!(
                fmi3GetContinuousStateDerivatives(f.inst, dx.as_mut_ptr(), 3),
                OK
            );
            for k in 0..3 {
                x[k] += (t_new - t) * dx[k];
            }
            assert_eq!(fmi3SetTime(f.inst, t_new), OK);
            assert_eq!(fmi3SetContinuousStates(f.inst, x.as_ptr(), 3), OK);
            let (mut enter, mut terminate) = (true, true);
            assert_eq!(
                fmi3CompletedIntegratorStep(f.inst, true, &mut enter, &mut terminate),
                OK
            );
            assert!(!enter && !terminate);
            assert_eq!(fmi3GetEventIndicators(f.inst, z_new.as_mut_ptr(), 2), OK);
            let state_event = (0..2).any(|k| (z_new[k] < 0.0) != (z[k] < 0.0));
            let time_event = t_new == next;
            t = t_new;
            if t >= next_output - 1e-12 {
                before = Some(sample(&f));
                next_output = output * (run.samples.len() + 1) as f64;
            }
            // The input for the interval from t on, before the event (whose tick reads it).
            f.set(vr::POSITION_REF.vr(), setpoint(t));
            if time_event || state_event {
                assert_eq!(fmi3EnterEventMode(f.inst), OK);
                let announced = next;
                event(&mut next);
                if time_event {
                    run.time_events.push(announced);
                } else {
                    run.state_events += 1;
                }
                assert_eq!(fmi3EnterContinuousTimeMode(f.inst), OK);
                assert_eq!(fmi3GetEventIndicators(f.inst, z_new.as_mut_ptr(), 2), OK);
            }
            if let Some(b) = before.take() {
                run.samples.push(merge(b, sample(&f)));
            }
            z = z_new;
        }
        run.ticks = ticks(&f);
    }
    run
}

/// An ME sample at an output time from the outputs before its event and after it:
/// Co-Simulation's outputs at a time are those before the tick there (its doStep from that time
/// starts with it), except the encoder's, which it reads at every grid point, and so
/// `position_meas` and `following_error` are ME's after the tick has read the encoder.
fn merge(before: [f64; 8], after: [f64; 8]) -> [f64; 8] {
    std::array::from_fn(|k| {
        if k == 0 || k == 5 {
            after[k]
        } else {
            before[k]
        }
    })
}

/// The drive's own Co-Simulation run, with communication steps of `output`.
fn run_cs(
    params: &[(u32, f64)],
    stop: f64,
    output: f64,
    setpoint: impl Fn(f64) -> f64,
) -> (Vec<[f64; 8]>, i32) {
    let f = Fmu3::new();
    for &(vr, x) in params {
        assert_eq!(f.set(vr, x), OK);
    }
    f.set(vr::POSITION_REF.vr(), setpoint(0.0));
    f.init(0.0, Some(stop));
    let n = (stop / output).round() as usize;
    let mut samples = Vec::new();
    for k in 0..=n {
        let t = k as f64 * output;
        // The outputs with the input of the step from t set (following_error reflects it).
        f.set(vr::POSITION_REF.vr(), setpoint(t));
        samples.push(sample(&f));
        if k < n {
            assert_eq!(f.step(t, output), OK, "{:?}", f.messages());
        }
    }
    (samples, ticks(&f))
}

/// max |ME − CS| / range(CS) per output.
fn deviations(me: &[[f64; 8]], cs: &[[f64; 8]]) -> [f64; 8] {
    assert_eq!(me.len(), cs.len());

    std::array::from_fn(|k| {
        let (lo, hi) = cs
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), s| {
                (lo.min(s[k]), hi.max(s[k]))
            });
        let worst = me
            .iter()
            .zip(cs)
            .map(|(a, b)| (a[k] - b[k]).abs())
            .fold(0.0, f64::max);
        worst / (hi - lo).max(f64::MIN_POSITIVE)
    })
}

fn report(what: &str, d: &[f64; 8]) {
    let parts: Vec<String> = OUTPUTS
        .iter()
        .zip(d)
        .map(|((n, _), x)| format!("{n} {:.2}%", 100.0 * x))
        .collect();
    println!("{what}: max |ME - CS| / range: {}", parts.join(", "));
}

/// One time event per controller tick, each at `t_0 + k·T_s` as computed from k (bit for bit),
/// and `controller_ticks` counting them; the ME run (Euler, 1 µs) follows the CS run.
#[test]
fn one_time_event_per_controller_tick_and_me_follows_cs() {
    let ts = 2.5e-4;
    let (stop, output) = (0.1, 1e-3);
    // A setpoint step and a load, on the CS grid of 1 µs as ME's steps.
    let params = [(vr::LOAD_TORQUE.vr(), 0.4), (vr::INTERNAL_STEP.vr(), 1e-6)];
    let setpoint = |t: f64| if t < 0.05 { 0.1 } else { -0.05 };
    let me = run_me(&params, stop, 1e-6, output, setpoint);
    let expected: Vec<f64> = (0..=400).map(|k| k as f64 * ts).collect();
    assert_eq!(
        me.time_events, expected,
        "ticks at t0 + k Ts, k = 0..=stop/Ts"
    );
    assert_eq!(me.ticks, 401);
    assert_eq!(me.state_events, 0, "no backlash, no state event");
    let (cs, cs_ticks) = run_cs(&params, stop, output, setpoint);
    // CS at the stop time has done the ticks before it; ME's event at the stop time did one more.
    assert_eq!(cs_ticks, 400);
    let d = deviations(&me.samples, &cs);
    report("no backlash, Euler 1 us", &d);
    for ((name, _), x) in OUTPUTS.iter().zip(d) {
        assert!(x < 5e-3, "{name}: {:.3}% of its range", 100.0 * x);
    }
}

/// With backlash: contact changes as state events; the joint behind the play follows the
/// Co-Simulation one.
#[test]
fn backlash_contact_changes_are_state_events() {
    let (stop, output) = (0.1, 1e-3);
    let params = [(vr::BACKLASH.vr(), 2e-3), (vr::INTERNAL_STEP.vr(), 1e-6)];
    let setpoint = |t: f64| if t < 0.05 { 0.1 } else { -0.05 };
    let me = run_me(&params, stop, 1e-6, output, setpoint);
    assert!(
        me.state_events >= 2,
        "the reversal opens the gap and closes it: {}",
        me.state_events
    );
    let (cs, _) = run_cs(&params, stop, output, setpoint);
    let d = deviations(&me.samples, &cs);
    report(
        &format!(
            "backlash 2 mrad, Euler 1 us, {} state events",
            me.state_events
        ),
        &d,
    );
    for ((name, _), x) in OUTPUTS.iter().zip(d) {
        assert!(x < 5e-3, "{name}: {:.3}% of its range", 100.0 * x);
    }
    // The play is visible: the joint lags the motor by up to half of it.
    let gap = me
        .samples
        .iter()
        .map(|s| (s[2] - s[1]).abs())
        .fold(0.0, f64::max);
    // (Euler's contact events come at the end of a step, up to |velocity|·h past the closing.)
    assert!(
        (1e-3..1e-3 + 2e-5).contains(&gap),
        "max |motor - joint| = {gap:e}"
    );
}

/// The Model's state at `t`: a Co-Simulation drive stepped there with the given parameters.
struct Point {
    model: Box<dyn Model>,
    values: Values,
}

fn stepped(params: &[(Var<f64>, f64)], t: f64, log: &Logger) -> Point {
    let ctx = ModelContext {
        instance_name: "fd".into(),
        resource_dir: None,
    };
    let mut model = (ENTRY.create)(&ctx).unwrap();
    let mut values = drive().start_values.clone();
    for &(r, x) in params {
        values.set(r, x);
    }
    model.initialize(&mut values, log).unwrap();
    model.step(&mut values, 0.0, t, log).unwrap();
    values.set_time(t);
    Point { model, values }
}

/// The ME derivatives at a Co-Simulation state: the state restored into a fresh instance
/// whose event iteration (no tick due) switches it to Model Exchange.
fn me_derivatives(p: &Point, log: &Logger) -> [f64; 3] {
    let mut w = Writer::default();
    p.model.save_state(&mut w);
    let mut me = (ENTRY.create)(&ModelContext {
        instance_name: "me".into(),
        resource_dir: None,
    })
    .unwrap();
    me.load_state(&mut Reader::new(&w.bytes)).unwrap();
    let mut v = p.values.clone();
    let update = me.update_discrete_states(&mut v, log).unwrap();
    assert!(!update.values_of_continuous_states_changed);
    let states = [vr::MOTOR_POSITION, vr::VELOCITY, vr::TORQUE].map(|s| v.get(s));
    assert_eq!(
        states,
        [vr::MOTOR_POSITION, vr::VELOCITY, vr::TORQUE].map(|s| p.values.get(s))
    );
    assert_eq!(
        v.get(vr::CONTROLLER_TICKS),
        p.values.get(vr::CONTROLLER_TICKS),
        "no tick between two"
    );
    me.evaluate(&mut v);
    [vr::DER_MOTOR_POSITION, vr::DER_VELOCITY, vr::DER_TORQUE].map(|d| v.get(d))
}

/// ẋ of Model Exchange against (x(t+δ) − x(t))/δ of Co-Simulation's integration at
/// internal_step 1e-7 (δ = 10 steps, within one sample), by the trapezoidal rule: the
/// difference quotient is the mean of ẋ at both ends to O(δ²).
#[test]
fn derivatives_match_finite_differences_of_the_cs_integration() {
    let log = Logger::new(Sink::None, false);
    let params = [
        (vr::POSITION_REF, 0.1),
        (vr::LOAD_TORQUE, 0.5),
        (vr::INTERNAL_STEP, 1e-7),
    ];
    let delta = 1e-6;
    let mut checked = 0;
    // Inside the sample from 5 ms (accelerating, saturated) and from 20 ms (settling).
    for t in [5.1e-3, 20.05e-3, 31.02e-3] {
        let mut p = stepped(&params, t, &log);
        let before = me_derivatives(&p, &log);
        let x0 = [vr::MOTOR_POSITION, vr::VELOCITY, vr::TORQUE].map(|s| p.values.get(s));
        p.model.step(&mut p.values, t, delta, &log).unwrap();
        p.values.set_time(t + delta);
        let after = me_derivatives(&p, &log);
        let x1 = [vr::MOTOR_POSITION, vr::VELOCITY, vr::TORQUE].map(|s| p.values.get(s));
        for k in 0..3 {
            let fd = (x1[k] - x0[k]) / delta;
            let mean = 0.5 * (before[k] + after[k]);
            let scale = before[k].abs().max(after[k].abs());
            assert!(scale > 1e-3, "state {k} moves at {t}: {scale:e}");
            assert!(
                (fd - mean).abs() <= 2e-3 * scale,
                "state {k} at {t}: difference quotient {fd:e}, ME {before:?} .. {after:?}"
            );
            checked += 1;
        }
    }
    assert_eq!(checked, 9);
}

/// Initialization at t = 0, the event iteration there, Continuous-Time Mode.
fn into_continuous_time(f: &Fmu3) {
    f.init(0.0, Some(1.0));
    let mut flags = [false; 5];
    let [a, b, c, d, e] = &mut flags;
    let mut next = 0.0;
    unsafe {
        assert_eq!(
            fmi3UpdateDiscreteStates(f.inst, a, b, c, d, e, &mut next),
            OK
        );
        assert_eq!(fmi3EnterContinuousTimeMode(f.inst), OK);
    }
}

/// The states an output depends on, as `fmi3GetVariableDependencies` reports them (the model
/// description's `dependencies`), against a perturbation: in Continuous-Time Mode each state
/// is moved by a small amount through `fmi3SetContinuousStates`, and the outputs that change
/// are exactly the ones declaring that state (no input moves).
#[test]
fn output_dependencies_on_states_match_perturbations() {
    const STATES: [u32; 3] = [vr::MOTOR_POSITION.vr(), vr::VELOCITY.vr(), vr::TORQUE.vr()];
    let f = me3();
    let declared = |output: u32| -> Vec<u32> {
        let mut n = 0usize;
        assert_eq!(
            unsafe { fmi3GetNumberOfVariableDependencies(f.inst, output, &mut n) },
            OK
        );
        let (mut e, mut deps, mut ei, mut k) = (vec![0; n], vec![0; n], vec![0; n], vec![0; n]);
        let status = unsafe {
            fmi3GetVariableDependencies(
                f.inst,
                output,
                e.as_mut_ptr(),
                deps.as_mut_ptr(),
                ei.as_mut_ptr(),
                k.as_mut_ptr(),
                n,
            )
        };
        assert_eq!(status, OK);
        deps.retain(|d| STATES.contains(d));
        deps
    };
    unsafe {
        f.set(vr::POSITION_REF.vr(), 0.5);
        f.set(vr::LOAD_TORQUE.vr(), 0.4);
        into_continuous_time(&f);
        let mut x = [0.0; 3];
        assert_eq!(fmi3GetContinuousStates(f.inst, x.as_mut_ptr(), 3), OK);
        let base = sample(&f);
        for (i, state) in STATES.iter().enumerate() {
            let mut moved = x;
            moved[i] += 1e-3;
            assert_eq!(fmi3SetContinuousStates(f.inst, moved.as_ptr(), 3), OK);
            let now = sample(&f);
            for (j, (name, output)) in OUTPUTS.iter().enumerate() {
                let changed = now[j] != base[j];
                let listed = declared(*output).contains(state);
                assert_eq!(changed, listed, "{name} and state vr {state}");
            }
            assert_eq!(fmi3SetContinuousStates(f.inst, x.as_ptr(), 3), OK);
        }
    }
}

/// `fmi3GetDirectionalDerivative` in Continuous-Time Mode, w.r.t. each state and load_torque,
/// of the state derivatives and the outputs: the analytic Jacobian against central differences
/// of `fmi3GetContinuousStateDerivatives` and the outputs, at a moving point (ω = 0.4 ω_s, where
/// the Coulomb friction's slope matters).
#[test]
fn directional_derivatives_wrt_states_match_central_differences() {
    const KNOWNS: [u32; 4] = [
        vr::MOTOR_POSITION.vr(),
        vr::VELOCITY.vr(),
        vr::TORQUE.vr(),
        vr::LOAD_TORQUE.vr(),
    ];
    let unknowns: Vec<u32> = [
        vr::DER_MOTOR_POSITION.vr(),
        vr::DER_VELOCITY.vr(),
        vr::DER_TORQUE.vr(),
    ]
    .into_iter()
    .chain(OUTPUTS.iter().map(|(_, vr)| *vr))
    .collect();
    let f = me3();
    // Evaluated at the point x with load `load`: the derivatives, then the outputs.
    let eval = |x: &[f64; 3], load: f64| -> Vec<f64> {
        let mut dx = [0.0; 3];
        unsafe {
            assert_eq!(f.set(vr::LOAD_TORQUE.vr(), load), OK);
            assert_eq!(fmi3SetContinuousStates(f.inst, x.as_ptr(), 3), OK);
            assert_eq!(
                fmi3GetContinuousStateDerivatives(f.inst, dx.as_mut_ptr(), 3),
                OK
            );
        }
        dx.into_iter().chain(sample(&f)).collect()
    };
    f.set(vr::CURRENT_TIME_CONSTANT.vr(), 2e-4);
    into_continuous_time(&f);
    let (x, load) = ([0.3, 0.4 * 0.01, 0.7], 0.2);
    for (j, &known) in KNOWNS.iter().enumerate() {
        let h = 1e-6 * if j == 1 { 0.01 } else { 1.0 };
        let (mut up, mut down) = ((x, load), (x, load));
        if j < 3 {
            up.0[j] += h;
            down.0[j] -= h;
        } else {
            up.1 += h;
            down.1 -= h;
        }
        let (hi, lo) = (eval(&up.0, up.1), eval(&down.0, down.1));
        eval(&x, load);
        let mut analytic = vec![f64::NAN; unknowns.len()];
        let status = unsafe {
            fmi3GetDirectionalDerivative(
                f.inst,
                unknowns.as_ptr(),
                unknowns.len(),
                &known,
                1,
                &1.0,
                1,
                analytic.as_mut_ptr(),
                unknowns.len(),
            )
        };
        assert_eq!(status, OK, "{:?}", f.messages());
        for (i, &u) in unknowns.iter().enumerate() {
            let numeric = (hi[i] - lo[i]) / (2.0 * h);
            let scale = 1.0 + numeric.abs();
            assert!(
                (analytic[i] - numeric).abs() <= 1e-6 * scale,
                "∂vr{u}/∂vr{known}: analytic {} vs central difference {numeric}",
                analytic[i]
            );
        }
    }
}
