//! The shipped manipulator FMUs (fmus/) in Model Exchange through an independent importer,
//! rust-fmi: its strict schema reads the description with both interfaces, and an
//! event-driven loop (time events from the FMU, `setTime` on a 10 ms grid) gives the same
//! outputs as a Co-Simulation instance of the same FMU stepped to the same times.

use crate::harness_common;
use fmi::fmi2::import::Fmi2Import;
use fmi::fmi2::instance::{CoSimulation as _, Common as _, ModelExchange as _};
use fmi::fmi3::import::Fmi3Import;
use fmi::fmi3::{CoSimulation as _, Common as _, Fmi3Model as _, GetSet as _, ModelExchange as _};
use fmi::EventFlags;
use prrr::models::manipulator::variables::vr;

const OUTPUTS: [u32; 5] = [
    vr::X.vr(),
    vr::Y.vr(),
    vr::THETA[0].vr(),
    vr::DELTA.vr(),
    vr::ERR_XY.vr(),
];
const H: f64 = 0.01;
const STOP: f64 = 8.0;

#[test]
fn rust_fmi_runs_fmi2_model_exchange_like_co_simulation() {
    let import: Fmi2Import = fmi::import::from_path(harness_common::manipulator_fmus().0)
        .expect("rust-fmi imports FMI 2");
    let mut me = import
        .instantiate_me("me2", false, true)
        .expect("ME instance");
    let mut cs = import
        .instantiate_cs("cs2", false, true)
        .expect("CS instance");
    me.setup_experiment(None, 0.0, None).unwrap();
    me.enter_initialization_mode().unwrap();
    me.exit_initialization_mode().unwrap();
    cs.setup_experiment(None, 0.0, None).unwrap();
    cs.enter_initialization_mode().unwrap();
    cs.exit_initialization_mode().unwrap();
    let mut flags = EventFlags::default();
    me.new_discrete_states(&mut flags).unwrap();
    me.enter_continuous_time_mode().unwrap();
    let (mut events, mut worst) = (0, 0.0_f64);
    let (mut a, mut b) = ([0.0; 5], [0.0; 5]);
    for k in 1..=(STOP / H).round() as usize {
        let t = k as f64 * H;
        while let Some(te) = flags.next_event_time.filter(|&te| te <= t) {
            me.set_time(te).unwrap();
            me.completed_integrator_step(true, &mut false, &mut false)
                .unwrap();
            me.enter_event_mode().unwrap();
            flags.reset();
            me.new_discrete_states(&mut flags).unwrap();
            me.enter_continuous_time_mode().unwrap();
            events += 1;
        }
        me.set_time(t).unwrap();
        cs.do_step(t - H, H, true).unwrap();
        me.get_real(&OUTPUTS, &mut a).unwrap();
        cs.get_real(&OUTPUTS, &mut b).unwrap();
        worst = a
            .iter()
            .zip(&b)
            .map(|(x, y)| (x - y).abs())
            .fold(worst, f64::max);
    }
    assert!(events >= 2, "{events} time events");
    assert!(worst < 1e-12, "max |ME − CS| = {worst:e}");
}

#[test]
fn rust_fmi_runs_fmi3_model_exchange_like_co_simulation() {
    let import: Fmi3Import = fmi::import::from_path(harness_common::manipulator_fmus().1)
        .expect("rust-fmi imports FMI 3");
    let mut me = import
        .instantiate_me("me3", false, true)
        .expect("ME instance");
    let mut cs = import
        .instantiate_cs("cs3", false, true, false, false, &[])
        .expect("CS instance");
    me.enter_initialization_mode(None, 0.0, None).unwrap();
    me.exit_initialization_mode().unwrap();
    cs.enter_initialization_mode(None, 0.0, None).unwrap();
    cs.exit_initialization_mode().unwrap();
    let mut flags = EventFlags::default();
    me.update_discrete_states(&mut flags).unwrap();
    me.enter_continuous_time_mode().unwrap();
    let (mut events, mut worst) = (0, 0.0_f64);
    let (mut a, mut b) = ([0.0; 5], [0.0; 5]);
    for k in 1..=(STOP / H).round() as usize {
        let t = k as f64 * H;
        while let Some(te) = flags.next_event_time.filter(|&te| te <= t) {
            me.set_time(te).unwrap();
            me.completed_integrator_step(true, &mut false, &mut false)
                .unwrap();
            me.enter_event_mode().unwrap();
            flags.reset();
            me.update_discrete_states(&mut flags).unwrap();
            me.enter_continuous_time_mode().unwrap();
            events += 1;
        }
        me.set_time(t).unwrap();
        let (mut e, mut s, mut r, mut last) = (false, false, false, 0.0);
        cs.do_step(t - H, H, true, &mut e, &mut s, &mut r, &mut last)
            .unwrap();
        me.get_float64(&OUTPUTS, &mut a).unwrap();
        cs.get_float64(&OUTPUTS, &mut b).unwrap();
        worst = a
            .iter()
            .zip(&b)
            .map(|(x, y)| (x - y).abs())
            .fold(worst, f64::max);
    }
    assert!(events >= 2, "{events} time events");
    assert!(worst < 1e-12, "max |ME − CS| = {worst:e}");
}
