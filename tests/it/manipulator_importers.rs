//! The manipulator FMUs through an independent importer, rust-fmi's `fmi` crate (FMI 2 and 3):
//! outputs equal the library's results, and (FMI 2, where rust-fmi has the state API) a
//! serialized state continues bit-identically in another instance.

use crate::harness_common;
use crate::manipulator_common::*;
use fmi::fmi2::import::Fmi2Import;
use fmi::fmi2::instance::{CoSimulation as _, Common as _, InstanceCS as Instance2};
use fmi::fmi3::import::Fmi3Import;
use fmi::fmi3::instance::InstanceCS as Instance3;
use fmi::fmi3::{CoSimulation as _, Common as _, Fmi3Model as _, GetSet as _};
use fmi::traits::FmiStatus as _;
use prrr::kinematics::Pose;
use prrr::models::manipulator::variables::vr;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

const H: f64 = 1e-3;

/// What the tests need of an instance, for both rust-fmi instance types.
trait Slave: Read {
    fn set_int(&mut self, vr: u32, x: i32);
    fn set_reals(&mut self, vrs: &[u32], x: &[f64]);
    fn reals(&mut self, vrs: &[u32], out: &mut [f64]);
    fn flag(&mut self, vr: u32) -> bool;
    /// Setup and initialization at t = 0 (parameters are set before).
    fn initialize(&mut self);
    fn step(&mut self, t: f64, h: f64);
}

impl Read for Instance2 {
    fn real(&mut self, vr: u32) -> f64 {
        let mut x = [0.0];
        self.get_real(&[vr], &mut x).unwrap();
        x[0]
    }
    fn int(&mut self, vr: u32) -> i32 {
        let mut x = [0];
        self.get_integer(&[vr], &mut x).unwrap();
        x[0]
    }
}

impl Slave for Instance2 {
    fn set_int(&mut self, vr: u32, x: i32) {
        self.set_integer(&[vr], &[x]).unwrap();
    }
    fn set_reals(&mut self, vrs: &[u32], x: &[f64]) {
        self.set_real(vrs, x).unwrap();
    }
    fn reals(&mut self, vrs: &[u32], out: &mut [f64]) {
        self.get_real(vrs, out).unwrap();
    }
    fn flag(&mut self, vr: u32) -> bool {
        let mut b = [0];
        self.get_boolean(&[vr], &mut b).unwrap();
        b[0] != 0
    }
    fn initialize(&mut self) {
        self.setup_experiment(None, 0.0, None).unwrap();
        self.enter_initialization_mode().unwrap();
        self.exit_initialization_mode().unwrap();
    }
    fn step(&mut self, t: f64, h: f64) {
        self.do_step(t, h, true).unwrap();
    }
}

impl Read for Instance3 {
    fn real(&mut self, vr: u32) -> f64 {
        let mut x = [0.0];
        self.get_float64(&[vr], &mut x).unwrap();
        x[0]
    }
    fn int(&mut self, vr: u32) -> i32 {
        let mut x = [0];
        self.get_int32(&[vr], &mut x).unwrap();
        x[0]
    }
}

impl Slave for Instance3 {
    fn set_int(&mut self, vr: u32, x: i32) {
        self.set_int32(&[vr], &[x]).unwrap();
    }
    fn set_reals(&mut self, vrs: &[u32], x: &[f64]) {
        self.set_float64(vrs, x).unwrap();
    }
    fn reals(&mut self, vrs: &[u32], out: &mut [f64]) {
        self.get_float64(vrs, out).unwrap();
    }
    fn flag(&mut self, vr: u32) -> bool {
        let mut b = [false];
        self.get_boolean(&[vr], &mut b).unwrap();
        b[0]
    }
    fn initialize(&mut self) {
        self.enter_initialization_mode(None, 0.0, None).unwrap();
        self.exit_initialization_mode().unwrap();
    }
    fn step(&mut self, t: f64, h: f64) {
        let (mut event, mut terminate, mut early, mut last) = (false, false, false, 0.0);
        self.do_step(
            t,
            h,
            true,
            &mut event,
            &mut terminate,
            &mut early,
            &mut last,
        )
        .unwrap();
        assert!(!terminate && !early && (last - (t + h)).abs() < 1e-12);
    }
}

fn fmi2_import() -> Fmi2Import {
    fmi::import::from_path(harness_common::manipulator_fmus().0).expect("rust-fmi imports FMI 2")
}

fn fmi3_import() -> Fmi3Import {
    fmi::import::from_path(harness_common::manipulator_fmus().1).expect("rust-fmi imports FMI 3")
}

fn fmi2_instance(import: &Fmi2Import, name: &str) -> Instance2 {
    import
        .instantiate_cs(name, false, true)
        .expect("instantiate")
}

fn fmi3_instance(import: &Fmi3Import, name: &str) -> Instance3 {
    import
        .instantiate_cs(name, false, true, false, false, &[])
        .expect("instantiate")
}

fn assert_follow_mode(m: &mut impl Slave, what: &str) {
    m.set_int(vr::OPERATING_MODE.vr(), 1);
    m.initialize();
    let reference = Reference::read(m);
    let mut rng = ChaCha8Rng::seed_from_u64(20);
    let mut out = [0.0; 18];
    for k in 0..500 {
        let (pose, delta) = reference.random_configuration(&mut rng);
        m.set_reals(
            &[
                vr::X_REF.vr(),
                vr::Y_REF.vr(),
                vr::PHI_REF.vr(),
                vr::DELTA_CMD.vr(),
            ],
            &[pose.x, pose.y, pose.phi, delta],
        );
        m.step(k as f64 * H, H);
        m.reals(&KINEMATIC_OUTPUTS, &mut out);
        let ev = reference.evaluate(&pose, delta);
        assert_outputs(&format!("{what} step {k}"), &out, &ev);
        assert!(m.flag(vr::REACHABLE.vr()));
        assert_eq!(m.flag(vr::SINGULAR.vr()), ev.singular());
    }
}

fn assert_trajectory_mode(m: &mut impl Slave, what: &str) {
    m.initialize();
    let reference = Reference::read(m);
    let pattern = reference.pattern();
    for (k, want) in pattern.iter().enumerate() {
        assert_close(what, m.real(vr::PATTERN_DELTA[k].vr()), *want);
    }
    let timeline = reference.timeline(&pattern);
    let mut out = [0.0; 18];
    // Every 7th millisecond of one cycle.
    let h = 7.0 * H;
    let steps = (timeline.period() / h).ceil() as usize;
    for k in 0..steps {
        let t = k as f64 * h;
        m.step(t, h);
        let sp = timeline.at(t + h);
        m.reals(&KINEMATIC_OUTPUTS, &mut out);
        let at = format!("{what} t = {}", t + h);
        assert_outputs(&at, &out, &reference.evaluate(&sp.pose, sp.delta));
        assert_eq!(m.int(vr::SEGMENT.vr()), sp.segment as i32, "{at}");
        assert_eq!(m.flag(vr::SWITCHING.vr()), sp.switching, "{at}");
    }
}

#[test]
fn fmi2_follow_mode_equals_the_library() {
    let import = fmi2_import();
    assert_follow_mode(&mut fmi2_instance(&import, "follow2"), "rust-fmi FMI 2");
}

#[test]
fn fmi3_follow_mode_equals_the_library() {
    let import = fmi3_import();
    assert_follow_mode(&mut fmi3_instance(&import, "follow3"), "rust-fmi FMI 3");
}

#[test]
fn fmi2_trajectory_mode_equals_the_library() {
    let import = fmi2_import();
    assert_trajectory_mode(&mut fmi2_instance(&import, "trajectory2"), "rust-fmi FMI 2");
}

#[test]
fn fmi3_trajectory_mode_equals_the_library() {
    let import = fmi3_import();
    assert_trajectory_mode(&mut fmi3_instance(&import, "trajectory3"), "rust-fmi FMI 3");
}

#[test]
fn fmi2_serialized_state_continues_in_another_instance() {
    let import = fmi2_import();
    let run = |m: &mut Instance2, from: usize, to: usize| -> Vec<u64> {
        let mut out = [0.0; 18];
        (from..to)
            .flat_map(|k| {
                let s = k as f64 * 1e-4;
                let pose = Pose::new(0.4 + s, 0.55, 0.05 - s);
                m.set_reals(
                    &[vr::X_REF.vr(), vr::Y_REF.vr(), vr::PHI_REF.vr()],
                    &[pose.x, pose.y, pose.phi],
                );
                m.step(k as f64 * H, H);
                m.reals(&KINEMATIC_OUTPUTS, &mut out);
                out.map(f64::to_bits)
            })
            .collect()
    };
    let mut a = fmi2_instance(&import, "a");
    a.set_int(vr::OPERATING_MODE.vr(), 1);
    a.initialize();
    run(&mut a, 0, 500);
    let state = a.get_fmu_state().unwrap();
    let bytes = a.serialize_fmu_state(&state).unwrap();
    let reference = run(&mut a, 500, 1000);

    let mut b = fmi2_instance(&import, "b");
    b.initialize();
    let restored = b.deserialize_fmu_state(&bytes).unwrap();
    b.set_fmu_state(&restored).ok().expect("set state");
    assert_eq!(run(&mut b, 500, 1000), reference);
}
