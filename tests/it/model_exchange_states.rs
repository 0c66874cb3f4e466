//! A Model Exchange model with a continuous state and an event indicator, declared here in the
//! tests only (as the drive's port will be): the lag `τ·ẏ = u − y` whose `y` is the state, with
//! `z = y − level` as event indicator and a discrete `crossings` counter updated in Event Mode.
//! Its descriptions carry the derivative, the indicator and their model structure; an importer
//! integrating it by forward Euler through the C ABI reaches the exact solution and finds the
//! crossing at `t = τ ln(1/(1 − level/u))`.

use std::ffi::c_void;
use std::sync::Mutex;

use prrr::fmi::model::{
    ContinuousState, DefaultExperiment, EventUpdate, ModelContext, ModelEntry, ModelError,
    ModelExchange, ModelInfo, StateDependency,
};
use prrr::fmi::state::{self, Reader, StateError, Writer};
use prrr::fmi::variables::{Causality, Decl};
use prrr::fmi::{Logger, Model, Values};

use crate::common::{cstring, fmi2_callbacks, log3, Log3, ERROR, OK};

prrr::fmi::variables! {
    /// The lag's variables (value references 1 to 7, in this order).
    const VARIABLES;
    mod vr;
    U: f64 = Decl::float64("u", Causality::Input, "Input").start(0.0);
    TAU: f64 = Decl::float64("tau", Causality::Parameter, "Time constant").start(1.0).range(1e-6, 1e6);
    LEVEL: f64 = Decl::float64("level", Causality::Parameter, "Level whose crossings are counted").start(0.5);
    Y: f64 = Decl::float64("y", Causality::Output, "Output, lagging u (the continuous state)");
    DER_Y: f64 = Decl::float64("der(y)", Causality::Local, "dy/dt = (u - y)/tau");
    Z: f64 = Decl::float64("z", Causality::Local, "Event indicator y - level");
    CROSSINGS: i32 = Decl::int32("crossings", Causality::Output, "Crossings of level so far");
}

const Y_DEPENDS_ON: &[u32] = &[vr::Y.vr(), vr::U.vr()];

const LAG: ModelEntry = ModelEntry {
    info: ModelInfo {
        name: "lag_me",
        model_identifier: "lag_me",
        model_name: "first-order lag with a state (test model)",
        description: "tau dy/dt = u - y with a level-crossing counter",
        variables: VARIABLES,
        default_experiment: DefaultExperiment {
            start_time: 0.0,
            stop_time: 1.0,
            step_size: 0.01,
        },
        resources: &[],
        documentation: "A first-order lag for the Model Exchange tests.",
        model_exchange: Some(ModelExchange {
            continuous_states: &[ContinuousState {
                state: vr::Y.vr(),
                derivative: vr::DER_Y.vr(),
                nominal: 0.5,
                depends_on: Some(Y_DEPENDS_ON),
            }],
            event_indicators: &[vr::Z.vr()],
            output_dependencies: &[StateDependency {
                output: vr::Y.vr(),
                states: &[vr::Y.vr()],
            }],
            needs_completed_integrator_step: false,
        }),
    },
    create: |_: &ModelContext| Ok(Box::new(Lag::default())),
};

/// The lag's own state: which side of the level it was on at the last event, and the count.
#[derive(Default)]
struct Lag {
    above: bool,
    crossings: i32,
}

prrr::fmi::persistent!(Lag { above, crossings });

impl Lag {
    /// Derivative and indicator from the state variable `y` (which Model Exchange sets).
    fn publish(&self, v: &mut Values) {
        let (u, tau, y) = (v.get(vr::U), v.get(vr::TAU), v.get(vr::Y));
        v.set(vr::DER_Y, (u - y) / tau);
        v.set(vr::Z, y - v.get(vr::LEVEL));
        v.set(vr::CROSSINGS, self.crossings);
    }

    fn count_crossing(&mut self, v: &Values) {
        let above = v.get(vr::Z) > 0.0;
        if above != self.above {
            self.above = above;
            self.crossings += 1;
        }
    }
}

impl Model for Lag {
    fn initialize(&mut self, v: &mut Values, _: &Logger) -> Result<(), ModelError> {
        v.set(vr::Y, 0.0);
        *self = Lag::default();
        self.publish(v);
        self.above = v.get(vr::Z) > 0.0;
        Ok(())
    }

    fn evaluate(&mut self, v: &mut Values) {
        self.publish(v);
    }

    /// Co-Simulation: the exact solution for `u` held over the step.
    fn step(&mut self, v: &mut Values, _t: f64, h: f64, _: &Logger) -> Result<(), ModelError> {
        let (u, tau, y) = (v.get(vr::U), v.get(vr::TAU), v.get(vr::Y));
        v.set(vr::Y, u + (y - u) * (-h / tau).exp());
        self.publish(v);
        self.count_crossing(v);
        self.publish(v);
        Ok(())
    }

    fn partial_derivative(&self, _: &Values, _: u32, _: u32) -> Option<f64> {
        None
    }

    fn save_state(&self, w: &mut Writer) {
        state::save_versioned(1, self, w);
    }

    fn load_state(&mut self, r: &mut Reader<'_>) -> Result<(), StateError> {
        *self = state::load_versioned("lag_me", 1, r)?;
        Ok(())
    }

    fn update_discrete_states(
        &mut self,
        v: &mut Values,
        _: &Logger,
    ) -> Result<EventUpdate, ModelError> {
        self.publish(v);
        self.count_crossing(v);
        self.publish(v);
        Ok(EventUpdate::default())
    }
}

mod lag_abi {
    prrr::fmi::export_fmu!(in_process: &[super::LAG]);
}

use lag_abi::fmi2::*;
use lag_abi::fmi3::*;

fn lag() -> &'static prrr::fmi::registry::Prepared {
    lag_abi::CATALOG.by_name("lag_me").unwrap()
}

#[test]
fn descriptions_carry_the_state_its_derivative_and_the_indicator() {
    let (fmi2, fmi3) = (&lag().fmi2.xml, &lag().fmi3.xml);
    // FMI 2: 1-based indices, time first: u 2, tau 3, level 4, y 5, der(y) 6, z 7.
    assert!(fmi2.contains("numberOfEventIndicators=\"1\""), "{fmi2}");
    assert!(fmi2.contains("<ModelExchange ") && fmi2.contains("<CoSimulation "));
    assert!(fmi2.contains("completedIntegratorStepNotNeeded=\"true\""));
    assert!(fmi2.contains("<Real nominal=\"0.5\"/>"), "{fmi2}");
    assert!(fmi2.contains("<Real derivative=\"5\"/>"), "{fmi2}");
    assert!(
        fmi2.contains("<Derivatives>\n      <Unknown index=\"6\" dependencies=\"5 2\"/>"),
        "{fmi2}"
    );
    // The output y is the state: it depends on it (and on no input).
    assert!(
        fmi2.contains("<Outputs>\n      <Unknown index=\"5\" dependencies=\"5\"/>"),
        "{fmi2}"
    );
    let initial = &fmi2[fmi2.find("<InitialUnknowns>").unwrap()..];
    assert!(
        initial.contains("<Unknown index=\"5\"/>") && initial.contains("<Unknown index=\"6\"/>")
    );
    // FMI 3: value references.
    assert!(fmi3.contains("derivative=\"4\""), "{fmi3}");
    assert!(fmi3.contains("<ContinuousStateDerivative valueReference=\"5\" dependencies=\"4 1\"/>"));
    assert!(fmi3.contains("<Output valueReference=\"4\" dependencies=\"4\"/>"));
    assert!(fmi3.contains("<InitialUnknown valueReference=\"5\"/>"));
    assert!(fmi3.contains("<EventIndicator valueReference=\"6\"/>"));
    assert!(fmi3.contains("needsCompletedIntegratorStep=\"false\""));
}

/// Forward Euler through the FMI 3 C functions, with the event indicator watched for a sign
/// change as an importer does: y(1) within Euler's error of the exact solution, one crossing
/// counted in Event Mode, at τ ln 2 for u = 1, level 0.5.
#[test]
fn forward_euler_through_the_abi_finds_the_crossing() {
    let log: Box<Log3> = Box::new(Mutex::new(Vec::new()));
    let (name, token) = (cstring("lag_me3"), cstring(&lag().fmi3.token));
    let inst: *mut c_void = unsafe {
        fmi3InstantiateModelExchange(
            name.as_ptr(),
            token.as_ptr(),
            std::ptr::null(),
            false,
            false,
            &*log as *const Log3 as *mut c_void,
            Some(log3),
        )
    };
    assert!(!inst.is_null(), "{:?}", log.lock().unwrap());
    let (u, tau, h) = (1.0, 0.25, 1e-4);
    let (mut nx, mut nz) = (0, 0);
    let (mut x, mut dx, mut z, mut nominal) = ([0.0], [0.0], [0.0], [0.0]);
    let mut crossed_at = None;
    unsafe {
        assert_eq!(fmi3GetNumberOfContinuousStates(inst, &mut nx), OK);
        assert_eq!(fmi3GetNumberOfEventIndicators(inst, &mut nz), OK);
        assert_eq!((nx, nz), (1, 1));
        assert_eq!(fmi3SetFloat64(inst, &vr::TAU.vr(), 1, &tau, 1), OK);
        assert_eq!(
            fmi3EnterInitializationMode(inst, false, 0.0, 0.0, false, 0.0),
            OK
        );
        assert_eq!(fmi3ExitInitializationMode(inst), OK);
        assert_eq!(fmi3SetFloat64(inst, &vr::U.vr(), 1, &u, 1), OK);
        let mut flags = [false; 5];
        let mut next = 0.0;
        let [a, b, c, d, e] = &mut flags;
        assert_eq!(fmi3UpdateDiscreteStates(inst, a, b, c, d, e, &mut next), OK);
        assert!(!flags[4], "no time event");
        assert_eq!(fmi3EnterContinuousTimeMode(inst), OK);
        assert_eq!(
            fmi3GetNominalsOfContinuousStates(inst, nominal.as_mut_ptr(), 1),
            OK
        );
        assert_eq!(nominal, [0.5]);
        assert_eq!(fmi3GetEventIndicators(inst, z.as_mut_ptr(), 1), OK);
        let mut z_before = z[0];
        let steps = (1.0 / h) as usize;
        for k in 1..=steps {
            assert_eq!(fmi3GetContinuousStates(inst, x.as_mut_ptr(), 1), OK);
            assert_eq!(
                fmi3GetContinuousStateDerivatives(inst, dx.as_mut_ptr(), 1),
                OK
            );
            assert_eq!(dx[0], (u - x[0]) / tau, "ẋ from the state just set");
            let t = k as f64 * h;
            assert_eq!(fmi3SetTime(inst, t), OK);
            let next_x = [x[0] + h * dx[0]];
            assert_eq!(fmi3SetContinuousStates(inst, next_x.as_ptr(), 1), OK);
            assert_eq!(
                fmi3CompletedIntegratorStep(inst, true, &mut false, &mut false),
                OK
            );
            assert_eq!(fmi3GetEventIndicators(inst, z.as_mut_ptr(), 1), OK);
            if (z[0] > 0.0) != (z_before > 0.0) {
                assert_eq!(fmi3EnterEventMode(inst), OK);
                let [a, b, c, d, e] = &mut flags;
                assert_eq!(fmi3UpdateDiscreteStates(inst, a, b, c, d, e, &mut next), OK);
                assert_eq!(fmi3EnterContinuousTimeMode(inst), OK);
                crossed_at.get_or_insert(t);
            }
            z_before = z[0];
        }
        assert_eq!(fmi3GetContinuousStates(inst, x.as_mut_ptr(), 1), OK);
        let mut crossings = 0;
        assert_eq!(
            fmi3GetInt32(inst, &vr::CROSSINGS.vr(), 1, &mut crossings, 1),
            OK
        );
        assert_eq!(crossings, 1);
        // A state vector of the wrong length is refused, naming both lengths.
        let two = [0.0, 0.0];
        assert_eq!(fmi3SetContinuousStates(inst, two.as_ptr(), 2), ERROR);
        fmi3FreeInstance(inst);
    }
    let exact = u * (1.0 - (-1.0 / tau).exp());
    // Forward Euler's global error ≈ h/2 · t · max|ÿ| ≤ h·u/(2τ) here.
    assert!(
        (x[0] - exact).abs() < h * u / tau,
        "y(1) = {}, exact {exact}",
        x[0]
    );
    let t_cross = tau * 2f64.ln();
    let found = crossed_at.expect("the indicator changes sign once");
    assert!(
        (found - t_cross).abs() < 2.0 * h,
        "crossing at {found}, exact {t_cross}"
    );
    assert!(log
        .lock()
        .unwrap()
        .iter()
        .any(|m| m.2.contains("2 states passed, the model has 1")));
}

/// FMI 2: the derivative of any state the importer sets, in Continuous-Time Mode.
#[test]
fn fmi2_derivatives_follow_the_states_set() {
    let callbacks = Box::new(fmi2_callbacks());
    let (name, guid) = (cstring("lag_me2"), cstring(&lag().fmi2.token));
    unsafe {
        let c = fmi2Instantiate(
            name.as_ptr(),
            fmi_sys::fmi2::fmi2Type_fmi2ModelExchange,
            guid.as_ptr(),
            std::ptr::null(),
            &*callbacks,
            0,
            0,
        );
        assert!(!c.is_null());
        assert_eq!(fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0), OK);
        assert_eq!(fmi2EnterInitializationMode(c), OK);
        assert_eq!(fmi2ExitInitializationMode(c), OK);
        let mut info = std::mem::zeroed();
        assert_eq!(fmi2NewDiscreteStates(c, &mut info), OK);
        assert_eq!(fmi2EnterContinuousTimeMode(c), OK);
        assert_eq!(fmi2SetReal(c, &vr::U.vr(), 1, &3.0), OK);
        for y in [-1.0, 0.0, 0.7, 4.0] {
            let mut dx = [f64::NAN];
            assert_eq!(fmi2SetContinuousStates(c, &y, 1), OK);
            assert_eq!(fmi2GetDerivatives(c, dx.as_mut_ptr(), 1), OK);
            assert_eq!(dx[0], 3.0 - y, "τ = 1");
            let mut z = [f64::NAN];
            assert_eq!(fmi2GetEventIndicators(c, z.as_mut_ptr(), 1), OK);
            assert_eq!(z[0], y - 0.5);
        }
        // Discrete inputs wait for Event Mode; the state cannot be set there.
        assert_eq!(fmi2EnterEventMode(c), OK);
        assert_eq!(fmi2SetContinuousStates(c, &1.0, 1), ERROR);
        fmi2FreeInstance(c);
    }
}
