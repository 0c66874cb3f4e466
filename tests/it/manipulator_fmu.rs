//! The manipulator FMU (FMI 2 and 3, packaged from this build) through the project's harness,
//! against the library: `prrr::kinematics::evaluate`, `optimise_pattern`, `optimise_segment` and the
//! trajectory-mode [`Timeline`](prrr::models::manipulator::timeline::Timeline).

use crate::harness_common as common;
use crate::manipulator_common::*;

use prrr::fmi::variables::refs;
use prrr::harness::{Fmu, FmuInstance, HarnessError, Logging, Status, Value, ValueType};
use prrr::kinematics::{forward_kinematics, nonlinear_worst_case, Point, Pose};
use prrr::models::manipulator::variables::vr;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

const H: f64 = 1e-3;

impl Read for FmuInstance {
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

fn both() -> [Fmu; 2] {
    let (fmi2, fmi3) = common::manipulator_fmus();
    [Fmu::open(fmi2).unwrap(), Fmu::open(fmi3).unwrap()]
}

fn version(fmu: &Fmu) -> String {
    format!("{:?}", fmu.model_description().fmi_version)
}

/// An instance with `parameters` set before initialization, initialized at t = 0 (no stop time).
fn initialized(fmu: &Fmu, name: &str, parameters: &[(&str, Value)]) -> FmuInstance {
    let mut m = fmu.instantiate(name, Logging::Off).unwrap();
    for (variable, value) in parameters {
        m.set(variable, value).unwrap();
    }
    m.setup_experiment(0.0, None, None).unwrap();
    m.enter_initialization_mode().unwrap();
    m.exit_initialization_mode().unwrap();
    m
}

fn follow(fmu: &Fmu, name: &str, more: &[(&str, Value)]) -> FmuInstance {
    let mut parameters = vec![("operating_mode", Value::Integer(1))];
    parameters.extend(more.iter().cloned());
    initialized(fmu, name, &parameters)
}

fn outputs(m: &mut FmuInstance) -> [f64; 18] {
    let mut out = [0.0; 18];
    m.get_real(&KINEMATIC_OUTPUTS, &mut out).unwrap();
    out
}

fn flag(m: &mut FmuInstance, vr: u32) -> bool {
    let mut b = [false];
    m.get_boolean(&[vr], &mut b).unwrap();
    b[0]
}

fn command(m: &mut FmuInstance, pose: &Pose, delta: f64) {
    m.set_real(
        &[
            vr::X_REF.vr(),
            vr::Y_REF.vr(),
            vr::PHI_REF.vr(),
            vr::DELTA_CMD.vr(),
        ],
        &[pose.x, pose.y, pose.phi, delta],
    )
    .unwrap();
}

/// One output value; Float64 as bits, so that `==` means bit-identical.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Out {
    Real(u64),
    Int(i32),
    Bool(bool),
}

/// Every output of the model description.
fn all_outputs(fmu: &Fmu, m: &mut FmuInstance) -> Vec<Out> {
    fmu.model_description()
        .output_variables()
        .map(|v| match v.value_type {
            ValueType::Float64 => Out::Real(m.real(v.value_reference).to_bits()),
            ValueType::Int32 => Out::Int(m.int(v.value_reference)),
            ValueType::Boolean => Out::Bool(flag(m, v.value_reference)),
            other => panic!("unexpected output type {other:?}"),
        })
        .collect()
}

/// Messages with status Warning logged since the log held `mark` messages.
fn warnings_since(m: &FmuInstance, mark: usize) -> Vec<String> {
    m.log()
        .into_iter()
        .skip(mark)
        .filter(|l| l.status == Ok(Status::Warning))
        .map(|l| l.message)
        .collect()
}

#[test]
fn follow_mode_outputs_equal_the_library() {
    for fmu in both() {
        let mut m = follow(&fmu, "follow", &[]);
        let reference = Reference::read(&mut m);
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        for k in 0..1000 {
            let (pose, delta) = reference.random_configuration(&mut rng);
            command(&mut m, &pose, delta);
            m.do_step(k as f64 * H, H).unwrap();
            let ev = reference.evaluate(&pose, delta);
            let what = format!("{} step {k}", version(&fmu));
            assert_outputs(&what, &outputs(&mut m), &ev);
            assert!(flag(&mut m, vr::REACHABLE.vr()), "{what}");
            assert_eq!(flag(&mut m, vr::SINGULAR.vr()), ev.singular(), "{what}");
        }
    }
}

#[test]
fn trajectory_mode_pattern_and_outputs_equal_the_library() {
    for fmu in both() {
        for criterion in 0..=2 {
            let mut m = initialized(
                &fmu,
                "trajectory",
                &[("criterion", Value::Integer(criterion))],
            );
            let reference = Reference::read(&mut m);
            let pattern = reference.pattern();
            let what = format!("{} criterion {criterion}", version(&fmu));
            for (k, &pattern_vr) in refs(vr::PATTERN_DELTA).iter().enumerate() {
                let want = pattern.get(k).copied().unwrap_or(0.0);
                assert_close(
                    &format!("{what} pattern_delta{}", k + 1),
                    m.real(pattern_vr),
                    want,
                );
            }
            let timeline = reference.timeline(&pattern);
            assert_close(&what, m.real(vr::CYCLE_TIME.vr()), timeline.period());
            // One whole cycle at 1 ms, outputs at every communication point.
            let steps = (timeline.period() / H).ceil() as usize;
            let mut switches = 0;
            for k in 0..steps {
                let t = k as f64 * H;
                m.do_step(t, H).unwrap();
                let sp = timeline.at(t + H);
                let ev = reference.evaluate(&sp.pose, sp.delta);
                let at = format!("{what} t = {}", t + H);
                assert_outputs(&at, &outputs(&mut m), &ev);
                if k % 25 == 0 {
                    // The joint rates are the time derivatives of the library's IK along the
                    // trajectory (central differences over ±1 µs).
                    let e = 1e-6;
                    let theta_at = |t: f64| {
                        let sp = timeline.at(t);
                        reference.evaluate(&sp.pose, sp.delta).ik.theta()
                    };
                    let (before, after) = (theta_at(t + H - e), theta_at(t + H + e));
                    for i in 0..3 {
                        let mut d = after[i] - before[i];
                        d -= std::f64::consts::TAU * (d / std::f64::consts::TAU).round();
                        let want = d / (2.0 * e);
                        let got = m.real(vr::THETA_DOT[i].vr());
                        assert!(
                            (got - want).abs() <= 1e-6 * (1.0 + want.abs()),
                            "{at}: theta{}_dot {got} vs {want}",
                            i + 1
                        );
                    }
                }
                assert_eq!(m.int(vr::SEGMENT.vr()), sp.segment as i32, "{at}");
                assert_eq!(flag(&mut m, vr::SWITCHING.vr()), sp.switching, "{at}");
                switches += usize::from(sp.switching);
            }
            if criterion > 0 {
                assert!(switches > 0, "{what}: the cycle includes delta switches");
            }
        }
    }
}

#[test]
fn pattern_feasible_is_the_optimisers_verdict() {
    for fmu in both() {
        // Trajectory I, and a triangle with a corner outside the workspace for every delta.
        for far_corner in [None, Some((1.6, 1.6))] {
            let mut parameters = vec![];
            if let Some((x, y)) = far_corner {
                parameters.push(("corner3_x", Value::Real(x)));
                parameters.push(("corner3_y", Value::Real(y)));
            }
            let mut m = initialized(&fmu, "feasible", &parameters);
            let reference = Reference::read(&mut m);
            let want = reference.pattern_feasible();
            assert_eq!(want, far_corner.is_none(), "the cases are what they claim");
            assert_eq!(
                flag(&mut m, vr::PATTERN_FEASIBLE.vr()),
                want,
                "{far_corner:?}"
            );
        }
    }
}

#[test]
fn trajectory_mode_outputs_do_not_depend_on_the_step_size() {
    for fmu in both() {
        let stop = 6000; // 6 s at 1 ms: the first side, a switch and part of the second side
        let mut regular = initialized(&fmu, "regular", &[]);
        let mut on_grid = vec![all_outputs(&fmu, &mut regular)];
        for k in 0..stop {
            regular.do_step(k as f64 * H, H).unwrap();
            on_grid.push(all_outputs(&fmu, &mut regular));
        }
        // Strides of 1 to 7 grid steps, some split at an off-grid instant; compared on the grid.
        let mut irregular = initialized(&fmu, "irregular", &[]);
        let mut rng = ChaCha8Rng::seed_from_u64(2);
        let mut k = 0;
        let mut compared = 0;
        while k < stop {
            let next = (k + rng.random_range(1..=7)).min(stop);
            let (t0, t1) = (k as f64 * H, next as f64 * H);
            if rng.random_bool(0.3) {
                let middle = t0 + (t1 - t0) * rng.random_range(0.1..0.9);
                irregular.do_step(t0, middle - t0).unwrap();
                irregular.do_step(middle, t1 - middle).unwrap();
            } else {
                irregular.do_step(t0, t1 - t0).unwrap();
            }
            let got = all_outputs(&fmu, &mut irregular);
            for (i, (g, w)) in got.iter().zip(&on_grid[next]).enumerate() {
                let what = format!("{} output {i} at t = {t1}", version(&fmu));
                match (g, w) {
                    (Out::Real(g), Out::Real(w)) => {
                        assert_close(&what, f64::from_bits(*g), f64::from_bits(*w))
                    }
                    _ => assert_eq!(g, w, "{what}"),
                }
            }
            compared += 1;
            k = next;
        }
        assert!(compared > stop / 7);
    }
}

/// Steps `m` from step `from` to `to`, with the inputs of `inputs(k)` before step k, and returns
/// every output after each step.
fn run(
    fmu: &Fmu,
    m: &mut FmuInstance,
    from: usize,
    to: usize,
    inputs: &dyn Fn(usize) -> Option<(Pose, f64, i32)>,
) -> Vec<Vec<Out>> {
    (from..to)
        .map(|k| {
            if let Some((pose, delta, request)) = inputs(k) {
                command(m, &pose, delta);
                m.set_integer(&[vr::SWITCH_REQUEST.vr()], &[request])
                    .unwrap();
            }
            m.do_step(k as f64 * H, H).unwrap();
            all_outputs(fmu, m)
        })
        .collect()
}

/// Saves at step `save`, runs on, and replays from the state in the same and in another instance
/// (initialized differently: the state must carry everything).
fn assert_round_trip(
    fmu: &Fmu,
    parameters: &[(&str, Value)],
    inputs: &dyn Fn(usize) -> Option<(Pose, f64, i32)>,
) {
    let (save, end) = (1500, 3000);
    let mut a = initialized(fmu, "a", parameters);
    run(fmu, &mut a, 0, save, inputs);
    let state = a.get_state().unwrap();
    let bytes = a.serialize_state(&state).unwrap();
    let reference = run(fmu, &mut a, save, end, inputs);

    a.set_state(&state).unwrap();
    assert_eq!(
        run(fmu, &mut a, save, end, inputs),
        reference,
        "same instance"
    );

    let mut b = initialized(fmu, "b", &[("criterion", Value::Integer(1))]);
    b.do_step(0.0, 0.123).unwrap();
    let restored = b.deserialize_state(&bytes).unwrap();
    b.set_state(&restored).unwrap();
    assert_eq!(
        run(fmu, &mut b, save, end, inputs),
        reference,
        "another instance"
    );
}

#[test]
fn state_round_trip_is_bit_identical_in_trajectory_mode() {
    for fmu in both() {
        assert_round_trip(&fmu, &[], &|_| None);
    }
}

#[test]
fn state_round_trip_is_bit_identical_in_follow_mode() {
    let corner = Pose::new(0.5, 0.6, 0.1);
    for fmu in both() {
        // δ from the input, the pose and δ moving every step (rates depend on the last step).
        let moving = |k: usize| {
            let s = k as f64 * 1e-4;
            Some((Pose::new(0.4 + s, 0.55 + 0.5 * s, 0.05 - s), 0.1 * s, 0))
        };
        assert_round_trip(&fmu, &[("operating_mode", Value::Integer(1))], &moving);
        // δ switched by the FMU: a request at step 1400, saved mid-switch.
        let switched = |k: usize| Some((corner, 0.0, i32::from(k >= 1400)));
        assert_round_trip(
            &fmu,
            &[
                ("operating_mode", Value::Integer(1)),
                ("delta_source", Value::Integer(2)),
                ("target_x", Value::Real(0.3)),
                ("target_y", Value::Real(0.8)),
            ],
            &switched,
        );
    }
}

#[test]
fn a_restored_state_is_mid_switch() {
    // Guards the follow-mode round trip above: the save point really is inside a switch.
    for fmu in both() {
        let mut m = follow(
            &fmu,
            "mid",
            &[
                ("delta_source", Value::Integer(2)),
                ("target_x", Value::Real(0.3)),
                ("target_y", Value::Real(0.8)),
            ],
        );
        command(&mut m, &Pose::new(0.5, 0.6, 0.1), 0.0);
        m.do_step(0.0, 1.4).unwrap();
        m.set_integer(&[vr::SWITCH_REQUEST.vr()], &[1]).unwrap();
        m.do_step(1.4, 0.1).unwrap();
        assert!(flag(&mut m, vr::SWITCHING.vr()));
    }
}

#[test]
fn directional_derivatives_are_available_right_after_a_restore() {
    let (unknowns, knowns) = (
        [vr::THETA[0].vr(), vr::PSI[1].vr(), vr::DELTA.vr()],
        [vr::X_REF.vr(), vr::DELTA_CMD.vr()],
    );
    let derivative = |m: &mut FmuInstance| {
        let mut d = [0.0; 3];
        m.directional_derivative(&unknowns, &knowns, &[1.0, 0.5], &mut d)
            .unwrap();
        d
    };
    for fmu in both() {
        let mut a = follow(&fmu, "restore_a", &[]);
        command(&mut a, &Pose::new(0.45, 0.6, 0.05), 0.1);
        a.do_step(0.0, H).unwrap();
        let want = derivative(&mut a);
        let state = a.get_state().unwrap();
        let bytes = a.serialize_state(&state).unwrap();
        a.do_step(H, H).unwrap();
        a.set_state(&state).unwrap();
        assert_eq!(derivative(&mut a), want, "same instance");
        let mut b = follow(&fmu, "restore_b", &[]);
        let restored = b.deserialize_state(&bytes).unwrap();
        b.set_state(&restored).unwrap();
        assert_eq!(derivative(&mut b), want, "another instance");
    }
}

/// Central difference of `unknowns` w.r.t. input `known` at its current value.
fn central_difference(m: &mut FmuInstance, unknowns: &[u32], known: u32, e: f64) -> Vec<f64> {
    let x0 = m.real(known);
    let mut at = |x: f64| {
        m.set_real(&[known], &[x]).unwrap();
        let mut out = vec![0.0; unknowns.len()];
        m.get_real(unknowns, &mut out).unwrap();
        out
    };
    let (plus, minus) = (at(x0 + e), at(x0 - e));
    at(x0);
    plus.iter()
        .zip(minus)
        .map(|(p, q)| (p - q) / (2.0 * e))
        .collect()
}

fn assert_derivatives(m: &mut FmuInstance, unknowns: &[u32], knowns: &[u32], what: &str) {
    for &known in knowns {
        let mut analytic = vec![0.0; unknowns.len()];
        m.directional_derivative(unknowns, &[known], &[1.0], &mut analytic)
            .unwrap();
        let numeric = central_difference(m, unknowns, known, 1e-6);
        for (i, (a, n)) in analytic.iter().zip(&numeric).enumerate() {
            assert!(
                (a - n).abs() <= 1e-6 * n.abs().max(1.0),
                "{what}: d(vr {})/d(vr {known}): analytic {a}, central difference {n}",
                unknowns[i]
            );
        }
    }
    // A combined seed is the same linear combination of the columns.
    let seed: Vec<f64> = (0..knowns.len()).map(|j| 0.5 - j as f64 * 0.3).collect();
    let mut combined = vec![0.0; unknowns.len()];
    m.directional_derivative(unknowns, knowns, &seed, &mut combined)
        .unwrap();
    let mut expected = vec![0.0; unknowns.len()];
    for (j, &known) in knowns.iter().enumerate() {
        let mut column = vec![0.0; unknowns.len()];
        m.directional_derivative(unknowns, &[known], &[1.0], &mut column)
            .unwrap();
        for (e, c) in expected.iter_mut().zip(column) {
            *e += seed[j] * c;
        }
    }
    for (c, e) in combined.iter().zip(expected) {
        assert!((c - e).abs() <= 1e-12 * e.abs().max(1.0), "{what}: seed");
    }
}

#[test]
fn directional_derivatives_match_central_differences() {
    let unknowns = [
        vr::THETA[0].vr(),
        vr::THETA[1].vr(),
        vr::THETA[2].vr(),
        vr::PSI[0].vr(),
        vr::PSI[1].vr(),
        vr::PSI[2].vr(),
        vr::DELTA.vr(),
        vr::X.vr(),
        vr::Y.vr(),
        vr::PHI.vr(),
    ];
    let knowns = [
        vr::X_REF.vr(),
        vr::Y_REF.vr(),
        vr::PHI_REF.vr(),
        vr::DELTA_CMD.vr(),
    ];
    for fmu in both() {
        let mut m = follow(&fmu, "dd", &[]);
        let reference = Reference::read(&mut m);
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        for k in 0..10 {
            let (pose, delta) = reference.random_configuration(&mut rng);
            command(&mut m, &pose, delta);
            m.do_step(k as f64 * H, H).unwrap();
            let what = format!("{} at {pose:?}, delta {delta}", version(&fmu));
            assert_derivatives(&mut m, &unknowns, &knowns, &what);
        }
    }
}

#[test]
fn measured_joint_derivatives_match_central_differences() {
    let unknowns = [
        vr::X_ACT.vr(),
        vr::Y_ACT.vr(),
        vr::PHI_ACT.vr(),
        vr::DEV_X.vr(),
        vr::DEV_Y.vr(),
        vr::DEV_PHI.vr(),
        vr::DEV_XY.vr(),
    ];
    let knowns = [
        vr::THETA_MEAS[0].vr(),
        vr::THETA_MEAS[1].vr(),
        vr::THETA_MEAS[2].vr(),
        vr::DELTA_MEAS.vr(),
    ];
    for fmu in both() {
        let mut m = follow(&fmu, "dd_meas", &[("use_measured", Value::Boolean(true))]);
        let reference = Reference::read(&mut m);
        let mut rng = ChaCha8Rng::seed_from_u64(4);
        for k in 0..10 {
            let (pose, delta) = reference.random_configuration(&mut rng);
            // The measured joints are those of a nearby pose, so the deviation is not zero.
            let actual = Pose::new(pose.x + 2e-3, pose.y - 1e-3, pose.phi + 1e-3);
            let joints = reference.evaluate(&actual, delta).ik;
            command(&mut m, &pose, delta);
            m.set_real(&refs(vr::THETA_MEAS), &joints.theta()).unwrap();
            m.set_real(&[vr::DELTA_MEAS.vr()], &[delta]).unwrap();
            m.do_step(k as f64 * H, H).unwrap();
            let what = format!("{} at {actual:?}, delta {delta}", version(&fmu));
            assert_derivatives(&mut m, &unknowns, &knowns, &what);
        }
    }
}

/// One follow-mode and one trajectory-mode instance with the random poses of `seed`, made on
/// the calling thread and run wherever the job is moved.
struct Job<'f> {
    fmu: &'f Fmu,
    follow: FmuInstance,
    trajectory: FmuInstance,
    poses: Vec<(Pose, f64)>,
}

impl<'f> Job<'f> {
    fn new(fmu: &'f Fmu, seed: u64) -> Self {
        let mut follow = follow(fmu, &format!("thread-{seed}"), &[]);
        let reference = Reference::read(&mut follow);
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let poses = (0..1500)
            .map(|_| reference.random_configuration(&mut rng))
            .collect();
        let trajectory = initialized(fmu, &format!("trajectory-{seed}"), &[]);
        Self {
            fmu,
            follow,
            trajectory,
            poses,
        }
    }

    /// Follow-mode and trajectory-mode outputs over 1500 steps, as bits.
    fn run(mut self) -> Vec<Vec<Out>> {
        let poses = &self.poses;
        let mut out = run(self.fmu, &mut self.follow, 0, 1500, &|k| {
            Some((poses[k].0, poses[k].1, 0))
        });
        out.extend(run(self.fmu, &mut self.trajectory, 0, 1500, &|_| None));
        out
    }
}

/// Instances of both FMI versions at once, made on the main thread and stepped in others
/// (FmuInstance is Send), give the results of sequential runs; after all are freed, new ones
/// give them again.
#[test]
fn parallel_instances_give_the_results_of_sequential_ones() {
    let fmus = both();
    let jobs: Vec<(&Fmu, u64)> = fmus.iter().flat_map(|f| [(f, 10), (f, 11)]).collect();
    let sequential: Vec<_> = jobs.iter().map(|(f, s)| Job::new(f, *s).run()).collect();
    let prepared: Vec<Job> = jobs.iter().map(|(f, s)| Job::new(f, *s)).collect();
    let parallel: Vec<_> = std::thread::scope(|scope| {
        let handles: Vec<_> = prepared
            .into_iter()
            .map(|job| scope.spawn(move || job.run()))
            .collect();
        handles.into_iter().map(|h| h.join().unwrap()).collect()
    });
    assert_eq!(sequential, parallel);
    assert_ne!(sequential[0], sequential[1], "the two seeds differ");
    assert_eq!(
        sequential[0], sequential[2],
        "FMI 2 and FMI 3 share one model core"
    );
    assert_eq!(
        Job::new(&fmus[1], 11).run(),
        sequential[3],
        "instantiated again after every instance was freed"
    );
}

#[test]
fn an_unreachable_pose_warns_holds_the_setpoints_and_the_simulation_goes_on() {
    for fmu in both() {
        let mut m = follow(&fmu, "unreachable", &[]);
        let reference = Reference::read(&mut m);
        let (good, delta) = reference.random_configuration(&mut ChaCha8Rng::seed_from_u64(5));
        command(&mut m, &good, delta);
        m.do_step(0.0, H).unwrap();
        let held = outputs(&mut m);
        let far = Pose::new(5.0, 5.0, 0.0);
        assert!(prrr::kinematics::evaluate(
            &reference.geometry,
            &far,
            delta,
            reference.mode,
            &reference.errors
        )
        .is_err());
        let mark = m.log().len();
        command(&mut m, &far, delta);
        m.do_step(H, H).unwrap();
        let warned = warnings_since(&m, mark);
        assert_eq!(warned.len(), 1, "{warned:?}");
        assert!(
            warned[0].contains("holding the last valid setpoints"),
            "{warned:?}"
        );
        assert!(!flag(&mut m, vr::REACHABLE.vr()));
        let now = outputs(&mut m);
        // θ, δ, ψ and the indices are held; the desired pose reports what was asked.
        assert_eq!(now[..7], held[..7]);
        assert_eq!(now[10..], held[10..]);
        assert_eq!([now[7], now[8], now[9]], [far.x, far.y, far.phi]);
        // Still unreachable: the simulation goes on, the warning is not repeated every step.
        let mark = m.log().len();
        for k in 2..10 {
            m.do_step(k as f64 * H, H).unwrap();
        }
        assert!(warnings_since(&m, mark).is_empty());
        // Back in the workspace: outputs follow again.
        let (next, delta) = reference.random_configuration(&mut ChaCha8Rng::seed_from_u64(6));
        command(&mut m, &next, delta);
        m.do_step(10.0 * H, H).unwrap();
        assert!(flag(&mut m, vr::REACHABLE.vr()));
        assert_outputs(
            "recovered",
            &outputs(&mut m),
            &reference.evaluate(&next, delta),
        );
    }
}

#[test]
fn delta_cmd_out_of_range_warns_and_holds_delta() {
    for fmu in both() {
        let mut m = follow(&fmu, "delta_range", &[]);
        let reference = Reference::read(&mut m);
        let pose = Pose::new(0.4, 0.6, 0.0);
        command(&mut m, &pose, 0.05);
        m.do_step(0.0, H).unwrap();
        let (_, hi) = reference.geometry.delta_range();
        let mark = m.log().len();
        command(&mut m, &pose, hi + 0.01);
        m.do_step(H, H).unwrap();
        let warned = warnings_since(&m, mark);
        assert_eq!(warned.len(), 1, "{warned:?}");
        assert!(warned[0].contains("delta_cmd"), "{warned:?}");
        assert_eq!(m.real(vr::DELTA.vr()), 0.05);
        assert_outputs("held", &outputs(&mut m), &reference.evaluate(&pose, 0.05));
        command(&mut m, &pose, hi);
        m.do_step(2.0 * H, H).unwrap();
        assert_eq!(m.real(vr::DELTA.vr()), hi, "the range is inclusive");
    }
}

#[test]
fn a_switch_request_moves_delta_to_the_optimum_of_the_requested_segment() {
    for fmu in both() {
        let (from, to) = (Point::new(0.555, 0.572), Point::new(0.185, 0.525));
        let phi = 0.1;
        let mut m = follow(
            &fmu,
            "switch",
            &[
                ("delta_source", Value::Integer(2)),
                ("target_x", Value::Real(to.x)),
                ("target_y", Value::Real(to.y)),
            ],
        );
        let reference = Reference::read(&mut m);
        let optimum = reference.segment_delta(from, to, phi);
        let pose = Pose::new(from.x, from.y, phi);
        command(&mut m, &pose, 0.0);
        m.do_step(0.0, H).unwrap();
        assert!(!flag(&mut m, vr::SWITCHING.vr()));
        assert_eq!((m.real(vr::DELTA.vr()), m.int(vr::SEGMENT.vr())), (0.0, 0));

        m.set_integer(&[vr::SWITCH_REQUEST.vr()], &[1]).unwrap();
        let mut k = 1;
        let mut previous = 0.0;
        loop {
            m.do_step(k as f64 * H, H).unwrap();
            k += 1;
            if !flag(&mut m, vr::SWITCHING.vr()) {
                break;
            }
            // δ travels monotonically from 0 towards the optimum.
            let delta = m.real(vr::DELTA.vr()) * optimum.signum();
            assert!(
                delta >= previous && delta <= optimum.abs() + 1e-12,
                "{delta}"
            );
            previous = delta;
            assert!(k < 100_000, "the switch ends");
        }
        assert!(k > 10, "a switch takes time: {k} steps");
        assert_close("switched delta", m.real(vr::DELTA.vr()), optimum);
        assert_eq!(m.int(vr::SEGMENT.vr()), 1);
        assert_outputs(
            "after the switch",
            &outputs(&mut m),
            &reference.evaluate(&pose, optimum),
        );
        // No new request, no new switch.
        m.do_step(k as f64 * H, H).unwrap();
        assert!(!flag(&mut m, vr::SWITCHING.vr()));
        assert_eq!(m.int(vr::SEGMENT.vr()), 1);
    }
}

#[test]
fn measured_joints_from_inverse_kinematics_give_back_the_pose() {
    for fmu in both() {
        let mut m = follow(&fmu, "measured", &[("use_measured", Value::Boolean(true))]);
        let reference = Reference::read(&mut m);
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        for k in 0..200 {
            let (pose, delta) = reference.random_configuration(&mut rng);
            let joints = reference.evaluate(&pose, delta).ik.theta();
            // The desired pose differs, so x_act is not merely a copy of x.
            command(&mut m, &Pose::new(pose.x + 1e-3, pose.y, pose.phi), delta);
            m.set_real(&refs(vr::THETA_MEAS), &joints).unwrap();
            m.set_real(&[vr::DELTA_MEAS.vr()], &[delta]).unwrap();
            m.do_step(k as f64 * H, H).unwrap();
            let what = format!("{} {pose:?}", version(&fmu));
            for (vr, want) in [
                (vr::X_ACT.vr(), pose.x),
                (vr::Y_ACT.vr(), pose.y),
                (vr::PHI_ACT.vr(), pose.phi),
            ] {
                assert_close(&format!("{what}: vr {vr}"), m.real(vr), want);
            }
            assert_close(
                &what,
                m.real(vr::DEV_X.vr()),
                m.real(vr::X_ACT.vr()) - m.real(vr::X.vr()),
            );
            assert_close(
                &what,
                m.real(vr::DEV_PHI.vr()),
                m.real(vr::PHI_ACT.vr()) - m.real(vr::PHI.vr()),
            );
        }
    }
}

/// Measured joints that close no loop: the actual pose is computed when read, so the read
/// warns (once per failure streak), the last actual pose is held, and the pose comes back
/// when the joints do.
#[test]
fn measured_joints_that_close_no_loop_warn_on_read_and_hold_the_actual_pose() {
    for fmu in both() {
        let mut m = follow(&fmu, "no loop", &[("use_measured", Value::Boolean(true))]);
        let reference = Reference::read(&mut m);
        let (pose, delta) = reference.random_configuration(&mut ChaCha8Rng::seed_from_u64(9));
        let joints = reference.evaluate(&pose, delta).ik.theta();
        command(&mut m, &pose, delta);
        m.set_real(&refs(vr::THETA_MEAS), &joints).unwrap();
        m.set_real(&[vr::DELTA_MEAS.vr()], &[delta]).unwrap();
        m.do_step(0.0, H).unwrap();
        let good = [
            m.real(vr::X_ACT.vr()),
            m.real(vr::Y_ACT.vr()),
            m.real(vr::PHI_ACT.vr()),
        ];
        assert_close("actual pose", good[0], pose.x);
        // Joints whose elbows are too far apart for the platform.
        m.set_real(&refs(vr::THETA_MEAS), &[3.0, -0.5, 2.5])
            .unwrap();
        m.set_real(&[vr::DELTA_MEAS.vr()], &[0.4]).unwrap();
        let mark = m.log().len();
        m.do_step(H, H).unwrap();
        assert!(
            warnings_since(&m, mark).is_empty(),
            "nothing is computed from the measured joints before they are read"
        );
        let mut held = [0.0; 3];
        // A Warning status: the harness passes the values on.
        m.get_real(
            &[vr::X_ACT.vr(), vr::Y_ACT.vr(), vr::PHI_ACT.vr()],
            &mut held,
        )
        .unwrap();
        let warned = warnings_since(&m, mark);
        assert_eq!(warned.len(), 1, "{warned:?}");
        assert!(
            warned[0].contains("holding the last pose found"),
            "{warned:?}"
        );
        assert_eq!(held, good, "the last actual pose is held");
        // Still no loop: no new warning; joints back: the pose follows again.
        let mark = m.log().len();
        m.do_step(2.0 * H, H).unwrap();
        let _ = m.real(vr::X_ACT.vr());
        assert!(warnings_since(&m, mark).is_empty());
        m.set_real(&refs(vr::THETA_MEAS), &joints).unwrap();
        m.set_real(&[vr::DELTA_MEAS.vr()], &[delta]).unwrap();
        m.do_step(3.0 * H, H).unwrap();
        assert_close("recovered", m.real(vr::X_ACT.vr()), pose.x);
    }
}

/// A read of an instance whose initialization failed either works or is refused with Error.
fn assert_read_or_refused(read: &Result<(), HarnessError>) {
    assert!(
        read.is_ok()
            || matches!(
                read,
                Err(HarnessError::Status {
                    status: Status::Error,
                    ..
                })
            ),
        "{read:?}"
    );
}

fn assert_refused_without_panic(result: Result<(), HarnessError>, what: &str) {
    match result {
        Err(HarnessError::Status { status, log, .. }) => {
            assert_eq!(status, Status::Error, "{what}: {log:?}");
            assert!(
                !log.iter().any(|l| l.message.contains("internal error")),
                "{what}: {log:?}"
            );
        }
        other => panic!("{what}: {other:?}"),
    }
}

#[test]
fn a_failed_initialization_leaves_an_instance_that_refuses_but_never_panics() {
    // Two equal corners: the built-in trajectory has a side of zero length and cannot be planned.
    for fmu in both() {
        let mut m = fmu.instantiate("bad_corners", Logging::Off).unwrap();
        m.set_real_by_name("corner2_x", 0.555).unwrap();
        m.set_real_by_name("corner2_y", 0.572).unwrap();
        m.setup_experiment(0.0, None, None).unwrap();
        m.enter_initialization_mode().unwrap();
        assert_refused_without_panic(m.exit_initialization_mode(), "exit initialization");
        // Terminated: reads, derivatives and states must not reach unplanned model code.
        let mut x = [0.0; 18];
        let read = m.get_real(&KINEMATIC_OUTPUTS, &mut x);
        assert_read_or_refused(&read);
        let mut d = [0.0];
        let derivative =
            m.directional_derivative(&[vr::THETA[0].vr()], &[vr::X_REF.vr()], &[1.0], &mut d);
        assert_refused_without_panic(derivative, "directional derivative");
        let state = m.get_state().unwrap();
        let bytes = m.serialize_state(&state).unwrap();
        // The state of the failed instance restored into a good one: still no panic.
        let mut good = initialized(&fmu, "good", &[]);
        let restored = good.deserialize_state(&bytes).unwrap();
        good.set_state(&restored).unwrap();
        let read = good.get_real(&KINEMATIC_OUTPUTS, &mut x);
        assert_read_or_refused(&read);
        // Reset to the start values: the instance works again.
        m.reset().unwrap();
        m.setup_experiment(0.0, None, None).unwrap();
        m.enter_initialization_mode().unwrap();
        m.exit_initialization_mode().unwrap();
        m.do_step(0.0, H).unwrap();
    }
}

/// The nonlinear worst case is computed only when read or saved (it costs 16 forward
/// kinematics), and a change of the measured joints alone redoes only the actual pose: neither
/// may change what is read. Against the library, after steps, after a measured-joint change and
/// after a state saved and restored before the value was ever read.
#[test]
fn on_demand_outputs_equal_the_library_after_restores_and_measured_joint_changes() {
    for fmu in both() {
        let extra = [
            ("compute_nonlinear", Value::Boolean(true)),
            ("use_measured", Value::Boolean(true)),
        ];
        let mut m = follow(&fmu, "on demand", &extra);
        let reference = Reference::read(&mut m);
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        let nonlinear =
            |m: &mut FmuInstance| [m.real(vr::NL_ERR_XY.vr()), m.real(vr::NL_ERR_PHI.vr())];
        for k in 0..200 {
            let what = format!("{} step {k}", version(&fmu));
            let (pose, delta) = reference.random_configuration(&mut rng);
            command(&mut m, &pose, delta);
            m.do_step(k as f64 * H, H).unwrap();
            let ev = reference.evaluate(&pose, delta);
            let want = match nonlinear_worst_case(&reference.geometry, &ev.ik, &reference.errors) {
                Ok(n) => [n.xy, n.phi],
                // Unbounded: the FMU reports the largest Float64 (no output is ever non-finite).
                Err(_) => [f64::MAX; 2],
            };
            // Saved while the nonlinear worst case is still pending: the state holds it.
            let saved = m.get_state().unwrap();
            // Measured joints near the commanded ones: only the actual pose may change.
            let theta = ev.ik.theta();
            let meas = [theta[0] + 1e-4, theta[1] - 1e-4, theta[2], ev.ik.delta];
            m.set_real(&refs(vr::THETA_MEAS), &meas[..3]).unwrap();
            m.set_real(&[vr::DELTA_MEAS.vr()], &meas[3..]).unwrap();
            assert_outputs(&what, &outputs(&mut m), &ev);
            let got = nonlinear(&mut m);
            for (g, w) in got.into_iter().zip(want) {
                assert_close(&format!("{what}: nonlinear worst case"), g, w);
            }
            // Newton from another guess than the FMU's (its last actual pose): the same root.
            let joints = [meas[0], meas[1], meas[2]];
            let fk = forward_kinematics(&reference.geometry, joints, meas[3], &pose).unwrap();
            let actual = [
                m.real(vr::X_ACT.vr()),
                m.real(vr::Y_ACT.vr()),
                m.real(vr::PHI_ACT.vr()),
            ];
            let error = (actual[0] - fk.pose.x)
                .abs()
                .max((actual[1] - fk.pose.y).abs())
                .max((actual[2] - fk.pose.phi).abs());
            assert!(
                error < 1e-10,
                "{what}: actual {actual:?}, library {:?}",
                fk.pose
            );
            m.set_state(&saved).unwrap();
            assert_outputs(&format!("{what}, restored"), &outputs(&mut m), &ev);
            assert_eq!(
                nonlinear(&mut m).map(f64::to_bits),
                got.map(f64::to_bits),
                "{what}"
            );
            m.free_state(saved).unwrap();
        }
    }
}
