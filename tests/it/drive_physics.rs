//! Physics of the drive model, through the version-neutral instance API: step response, encoder
//! quantisation, saturation and anti-windup, backlash, the linear axis, communication-step
//! independence and parameter checks.

use prrr::fmi::instance::Instance;
use prrr::fmi::logger::{Logger, Sink};
use prrr::fmi::model::ModelContext;
use prrr::fmi::Status;
use prrr::models::drive::vr;

fn drive(params: &[(u32, f64)], ints: &[(u32, i32)]) -> Instance {
    let prepared = prrr::models::catalog().by_name("drive").unwrap();
    let ctx = ModelContext {
        instance_name: "physics".into(),
        resource_dir: None,
    };
    let mut d = Instance::new(prepared, ctx, Logger::new(Sink::None, false))
        .unwrap_or_else(|e| panic!("{}", e.0));
    assert_eq!(d.setup_experiment(0.0, None), Status::Ok);
    assert_eq!(d.enter_initialization(), Status::Ok);
    for (v, x) in params {
        assert_eq!(d.set_f64("test", &[*v], &[*x]), Status::Ok);
    }
    for (v, x) in ints {
        assert_eq!(d.set_i32("test", &[*v], &[*x]), Status::Ok);
    }
    assert_eq!(d.exit_initialization(), Status::Ok);
    d
}

fn get(d: &mut Instance, v: u32) -> f64 {
    let mut x = [f64::NAN];
    assert_eq!(d.get_f64("test", &[v], &mut x), Status::Ok);
    x[0]
}

fn set(d: &mut Instance, v: u32, x: f64) {
    assert_eq!(d.set_f64("test", &[v], &[x]), Status::Ok);
}

/// Steps from the current time with step `h` for `n` steps, calling `each` after every step.
fn run(d: &mut Instance, h: f64, n: usize, mut each: impl FnMut(&mut Instance)) {
    for _ in 0..n {
        let t = d.values().time();
        assert_eq!(d.do_step("test", t, h), Status::Ok);
        each(d);
    }
}

#[test]
fn step_response_settles_within_one_encoder_quantum() {
    let mut d = drive(&[], &[]);
    let q = get(&mut d, vr::JOINT_QUANTUM.vr());
    assert_eq!(
        q,
        2.0 * std::f64::consts::PI / (50.0 * 131_072.0),
        "2^17 counts per motor turn behind a 50:1 gear"
    );
    assert_eq!(get(&mut d, vr::ENCODER_QUANTUM.vr()), q);
    assert_eq!(get(&mut d, vr::TOTAL_INERTIA.vr()), 0.005 + 2500.0 * 4e-6);
    set(&mut d, vr::POSITION_REF.vr(), 1.0);
    let mut peak: f64 = 0.0;
    run(&mut d, 1e-3, 500, |d| {
        peak = peak.max(get(d, vr::POSITION.vr()))
    });
    assert!(
        peak < 1.05,
        "overshoot below 5 % (anti-windup): peak {peak}"
    );
    run(&mut d, 1e-3, 500, |d| {
        assert!(
            (get(d, vr::POSITION.vr()) - 1.0).abs() < q,
            "settled within one quantum"
        );
        assert!(get(d, vr::VELOCITY.vr()).abs() < 0.05);
    });
}

#[test]
fn encoder_quantises_to_its_resolution() {
    // The motor encoder behind the gear: 2 pi / (gear * counts).
    let d = drive(
        &[(vr::GEAR_RATIO.vr(), 4.0)],
        &[(vr::ENCODER_COUNTS.vr(), 90)],
    );
    let mut d = d;
    assert_eq!(
        get(&mut d, vr::JOINT_QUANTUM.vr()),
        2.0 * std::f64::consts::PI / 360.0
    );
    // encoder_counts = 0: the former joint-side encoder of counts_per_rev, whatever the gear.
    let mut d = drive(
        &[(vr::GEAR_RATIO.vr(), 7.0)],
        &[(vr::COUNTS_PER_REV.vr(), 360), (vr::ENCODER_COUNTS.vr(), 0)],
    );
    let q = std::f64::consts::PI / 180.0;
    assert!((get(&mut d, vr::ENCODER_QUANTUM.vr()) - q).abs() < 1e-15);
    assert_eq!(
        get(&mut d, vr::JOINT_QUANTUM.vr()),
        get(&mut d, vr::ENCODER_QUANTUM.vr())
    );
    set(&mut d, vr::POSITION_REF.vr(), 0.3);
    let mut distinct = std::collections::BTreeSet::new();
    run(&mut d, 1e-4, 3000, |d| {
        let meas = get(d, vr::POSITION_MEAS.vr());
        let motor = get(d, vr::MOTOR_POSITION.vr());
        let mut count = [0];
        assert_eq!(
            d.get_i32("test", &[vr::ENCODER_COUNT.vr()], &mut count),
            Status::Ok
        );
        assert_eq!(meas, f64::from(count[0]) * q, "measured = count * quantum");
        assert!(
            motor - meas >= 0.0 && motor - meas < q * (1.0 + 1e-12),
            "floor quantisation"
        );
        distinct.insert(count[0]);
    });
    assert!(
        distinct.len() > 10,
        "the encoder counted through the motion"
    );
    assert!((get(&mut d, vr::POSITION.vr()) - 0.3).abs() < q);
}

#[test]
fn saturation_limits_the_effort() {
    let limit = 5.0;
    let mut d = drive(&[(vr::EFFORT_LIMIT.vr(), limit)], &[]);
    set(&mut d, vr::POSITION_REF.vr(), 2.0);
    let (mut peak, mut saturated_steps) = (0.0f64, 0);
    run(&mut d, 1e-3, 1500, |d| {
        peak = peak.max(get(d, vr::TORQUE.vr()).abs());
        let mut s = [false];
        assert_eq!(
            d.get_bool("test", &[vr::SATURATED.vr()], &mut s),
            Status::Ok
        );
        saturated_steps += usize::from(s[0]);
    });
    assert_eq!(peak, limit);
    assert!(
        saturated_steps > 50,
        "a 2 rad step saturates a 5 N.m drive for a while"
    );
    let q = get(&mut d, vr::ENCODER_QUANTUM.vr());
    assert!(
        (get(&mut d, vr::POSITION.vr()) - 2.0).abs() < 2.0 * q,
        "and still arrives"
    );
}

#[test]
fn backlash_separates_joint_from_motor() {
    let gap = 0.01;
    let mut d = drive(&[(vr::BACKLASH.vr(), gap)], &[]);
    set(&mut d, vr::POSITION_REF.vr(), 0.5);
    let within_play = |d: &mut Instance| {
        let slack = get(d, vr::MOTOR_POSITION.vr()) - get(d, vr::POSITION.vr());
        assert!(
            slack.abs() <= gap / 2.0 + 1e-12,
            "slack {slack} beyond the play"
        );
        slack
    };
    run(&mut d, 1e-3, 500, |d| {
        within_play(d);
    });
    let slack = within_play(&mut d);
    assert!(
        slack > 0.4 * gap,
        "moving forward, the motor leads the joint: {slack}"
    );
    set(&mut d, vr::POSITION_REF.vr(), 0.2);
    run(&mut d, 1e-3, 800, |d| {
        within_play(d);
    });
    let slack = within_play(&mut d);
    assert!(
        slack < -0.4 * gap,
        "after reversal the joint rests on the other flank: {slack}"
    );
    // The encoder on the motor cannot see the play: the motor settles within a count of its
    // setpoint, the joint stays about half the play away (less what the motor came back within
    // the gap after overshooting).
    let q = get(&mut d, vr::JOINT_QUANTUM.vr());
    let motor_error = (get(&mut d, vr::MOTOR_POSITION.vr()) - 0.2).abs();
    let joint_error = (get(&mut d, vr::POSITION.vr()) - 0.2).abs();
    assert!(motor_error <= q, "{motor_error}");
    assert!(
        joint_error > 0.45 * gap && joint_error <= gap / 2.0 + q,
        "joint error {joint_error}, motor error {motor_error}"
    );
}

/// The prismatic axis's parameters (`LINEAR_AXIS`) as (value reference, value).
fn linear_axis() -> Vec<(u32, f64)> {
    prrr::models::drive::LINEAR_AXIS
        .iter()
        .map(|&(name, x)| {
            let v = prrr::models::drive::VARIABLES
                .iter()
                .find(|v| v.name == name);
            (v.expect(name).vr, x)
        })
        .collect()
}

#[test]
fn linear_axis_uses_metres_per_count() {
    let linear = linear_axis();
    let mut d = drive(&linear, &[(vr::AXIS_KIND.vr(), 1)]);
    // A 10 mm lead: 2 pi / 0.01 motor rad per metre, 2^17 counts per motor turn.
    let q = get(&mut d, vr::JOINT_QUANTUM.vr());
    assert!((q - 0.01 / 131_072.0).abs() < 1e-22, "{q}");
    let mut legacy = drive(
        &linear,
        &[(vr::AXIS_KIND.vr(), 1), (vr::ENCODER_COUNTS.vr(), 0)],
    );
    assert_eq!(
        get(&mut legacy, vr::JOINT_QUANTUM.vr()),
        1e-5,
        "counts_per_metre"
    );
    set(&mut d, vr::POSITION_REF.vr(), 0.05);
    run(&mut d, 1e-3, 1000, |_| {});
    assert!(
        (get(&mut d, vr::POSITION.vr()) - 0.05).abs() <= 2.0 * q,
        "within two counts: {}",
        get(&mut d, vr::POSITION.vr()) - 0.05
    );
}

#[test]
fn a_modulo_axis_follows_a_wrapping_angle_the_short_way() {
    use std::f64::consts::{PI, TAU};
    // An angle just below +pi that then reads just above -pi: the same direction, 0.02 rad on.
    let start = PI - 0.01;
    let wrapped = -PI + 0.01;
    let settle = |modulo: f64| {
        let mut d = drive(
            &[
                (vr::INITIAL_POSITION.vr(), start),
                (vr::POSITION_MODULO.vr(), modulo),
            ],
            &[],
        );
        set(&mut d, vr::POSITION_REF.vr(), start);
        run(&mut d, 1e-3, 200, |_| {});
        set(&mut d, vr::POSITION_REF.vr(), wrapped);
        let mut travel: f64 = 0.0;
        run(&mut d, 1e-3, 1000, |d| {
            travel = travel.max((get(d, vr::POSITION.vr()) - start).abs());
        });
        (
            get(&mut d, vr::POSITION.vr()),
            get(&mut d, vr::FOLLOWING_ERROR.vr()),
            travel,
        )
    };
    let q = TAU / (50.0 * 131_072.0);
    let (position, following_error, travel) = settle(TAU);
    assert!(
        (position - (wrapped + TAU)).abs() <= 2.0 * q,
        "settles one turn on, at {position}"
    );
    assert!(following_error.abs() <= 2.0 * q, "{following_error}");
    assert!(travel < 0.03, "never turns back: {travel}");
    // Without the modulo the axis unwinds almost a whole turn to the literal value.
    let (position, _, travel) = settle(0.0);
    assert!((position - wrapped).abs() <= 2.0 * q, "{position}");
    assert!(travel > 6.0, "{travel}");
}

#[test]
fn results_do_not_depend_on_the_communication_step() {
    // Runs the steps with a held 0.8 rad reference; returns (time, outputs) after every step.
    let simulate = |steps: &[f64]| -> Vec<(f64, [u64; 4])> {
        let mut d = drive(&[], &[]);
        set(&mut d, vr::POSITION_REF.vr(), 0.8);
        steps
            .iter()
            .map(|&h| {
                let t = d.values().time();
                assert_eq!(d.do_step("test", t, h), Status::Ok);
                let outputs = [
                    vr::POSITION.vr(),
                    vr::VELOCITY.vr(),
                    vr::TORQUE.vr(),
                    vr::POSITION_MEAS.vr(),
                ]
                .map(|v| get(&mut d, v).to_bits());
                (d.values().time(), outputs)
            })
            .collect()
    };
    let regular = simulate(&[1e-3; 600]);
    // Irregular steps, multiples of the 0.25 ms sample time, some landing on whole milliseconds.
    let pattern = [0.25e-3, 1.75e-3, 1e-3, 2.5e-3, 0.5e-3, 2e-3];
    let irregular_steps: Vec<f64> = (0..240).map(|i| pattern[i % pattern.len()]).collect();
    let irregular = simulate(&irregular_steps);
    let mut compared = 0;
    for (t, outputs) in &irregular {
        let ms = (t * 1e3).round();
        if (t * 1e3 - ms).abs() < 1e-9 && (1.0..=600.0).contains(&ms) {
            let (t_regular, expected) = regular[ms as usize - 1];
            assert!((t_regular - t).abs() < 1e-12);
            assert_eq!(outputs, &expected, "outputs at {ms} ms differ");
            compared += 1;
        }
    }
    assert!(compared > 100, "compared {compared} common points");
    let one_big_step = simulate(&[0.6]);
    assert_eq!(
        one_big_step[0].1, regular[599].1,
        "one 0.6 s step equals 600 steps of 1 ms"
    );
}

#[test]
fn unstable_parameter_combinations_are_refused_at_initialization() {
    let prepared = prrr::models::catalog().by_name("drive").unwrap();
    let ctx = ModelContext {
        instance_name: "bad".into(),
        resource_dir: None,
    };
    let mut d = Instance::new(prepared, ctx, Logger::new(Sink::None, false))
        .unwrap_or_else(|e| panic!("{}", e.0));
    d.setup_experiment(0.0, None);
    d.enter_initialization();
    assert_eq!(
        // 5 ms * 500 rad/s = 2.5 > 0.5: the velocity loop is not resolved by the sample time.
        d.set_f64("test", &[vr::SAMPLE_TIME.vr()], &[5e-3]),
        Status::Ok
    );
    assert_eq!(d.exit_initialization(), Status::Error);
}

/// A tunable gain set between steps takes effect at the next step (the drive keeps its checked
/// parameters between steps), and a combination the internal step cannot resolve is refused at
/// that step with Error.
#[test]
fn a_tunable_gain_changed_between_steps_takes_effect_and_is_checked() {
    let mut reference = drive(&[], &[]);
    let mut tuned = drive(&[], &[]);
    for d in [&mut reference, &mut tuned] {
        set(d, vr::POSITION_REF.vr(), 0.2);
        run(d, 1e-3, 20, |_| {});
    }
    set(&mut tuned, vr::POSITION_GAIN.vr(), 250.0);
    run(&mut reference, 1e-3, 1, |_| {});
    run(&mut tuned, 1e-3, 1, |_| {});
    let (slow, fast) = (
        get(&mut reference, vr::VELOCITY.vr()),
        get(&mut tuned, vr::VELOCITY.vr()),
    );
    assert!(fast > slow, "doubled k_p accelerates: {fast} vs {slow}");

    // 2.5e-4 s sample time * 2000 /s = 0.5 > 0.1.
    set(&mut tuned, vr::POSITION_GAIN.vr(), 2000.0);
    let t = tuned.values().time();
    assert_eq!(tuned.do_step("test", t, 1e-3), Status::Error);
}

fn in_position(d: &mut Instance) -> bool {
    let mut x = [false];
    assert_eq!(
        d.get_bool("test", &[vr::IN_POSITION.vr()], &mut x),
        Status::Ok
    );
    x[0]
}

/// in_position: the error within the window (default one joint-error quantum of the paper,
/// 0.1° rotary, 10 µm linear) and the estimated velocity below position_gain · window. The
/// linear axis is the prismatic one (`LINEAR_AXIS`, a 76 nm quantum): with the rotary gear and
/// encoder a count (0.96 µm) moves the velocity estimate by more than the 1.25 mm/s bound, so
/// an axis hunting by a count at rest would drop out of position at every count change.
#[test]
fn in_position_holds_within_the_paper_s_joint_error_once_settled() {
    let linear = linear_axis();
    for (params, ints, window) in [
        (&[][..], &[][..], std::f64::consts::PI / 1800.0),
        (&linear[..], &[(vr::AXIS_KIND.vr(), 1)][..], 1e-5),
    ] {
        let mut d = drive(params, ints);
        assert!(in_position(&mut d), "at rest on the setpoint");
        set(&mut d, vr::POSITION_REF.vr(), 3.0 * window);
        assert!(!in_position(&mut d), "3 windows away");
        let (mut seen_moving_inside, mut last_out) = (false, 0);
        let mut k = 0;
        run(&mut d, 1e-3, 300, |d| {
            let error = get(d, vr::FOLLOWING_ERROR.vr()).abs();
            let speed = get(d, vr::VELOCITY_ESTIMATE.vr()).abs();
            let inside = error <= window && speed <= 125.0 * window;
            assert_eq!(in_position(d), inside, "error {error:e}, speed {speed:e}");
            seen_moving_inside |= error <= window && !inside;
            k += 1;
            if !inside {
                last_out = k;
            }
        });
        assert!(last_out < 200, "settled: in position over the last 100 ms");
        assert!(
            seen_moving_inside,
            "passing the window too fast is not in position"
        );
    }
    // An explicit window replaces the default.
    let mut d = drive(&[(vr::IN_POSITION_WINDOW.vr(), 1e-3)], &[]);
    set(&mut d, vr::POSITION_REF.vr(), 1.2e-3);
    assert!(!in_position(&mut d));
    set(&mut d, vr::POSITION_REF.vr(), 0.8e-3);
    assert!(in_position(&mut d), "within 1 mrad at rest");
}
