"""Model Exchange through fmpy: both interfaces in one archive and one binary, the
manipulator's ME runs with CVode and Euler against its CS run at the same times (trajectory
mode), and follow mode driven by an input signal against the independent kinematics of that
input at the same instant (no step of lag); the drive's ME runs (CVode, Euler) against its CS
run, its time events at the controller ticks."""

import math
import zipfile

import fmpy
import numpy as np
import pytest
from fmpy import read_model_description

import reference as ref
from conftest import DRIVE, MANIPULATOR, fmu_file

# The models that declare Model Exchange: all of them.
MODEL_EXCHANGE = MANIPULATOR + DRIVE
# Continuous states and event indicators: the manipulator has none; the drive integrates the
# motor position, velocity and torque, and watches the backlash's contact.
STATES = {"manipulator": (0, 0), "drive": (3, 2)}


def float_outputs(md):
    return [v.name for v in md.modelVariables if v.causality == "output" and v.type in ("Real", "Float64")]


@pytest.mark.parametrize("name", MODEL_EXCHANGE)
def test_the_description_declares_both_interfaces_for_one_binary(name):
    md = read_model_description(str(fmu_file(name)))
    assert md.modelExchange is not None and md.coSimulation is not None
    assert md.modelExchange.modelIdentifier == md.coSimulation.modelIdentifier
    states = STATES[name.split("-")[0]]
    assert (md.numberOfContinuousStates, md.numberOfEventIndicators) == states
    with zipfile.ZipFile(fmu_file(name)) as z:
        binaries = [n for n in z.namelist() if n.startswith("binaries/") and not n.endswith("/")]
    # One library per platform, the one both interfaces name.
    platforms = [n.split("/")[1] for n in binaries]
    assert len(platforms) == len(set(platforms)) >= 1, binaries
    for n in binaries:
        assert n.rsplit("/", 1)[-1].rsplit(".", 1)[0] == md.coSimulation.modelIdentifier, n


def simulate(name, **kwargs):
    return fmpy.simulate_fmu(str(fmu_file(name)), validate=False, **kwargs)


def rows_at(result, times):
    """For each time, the last row of `result` at that time (after an event there)."""
    t = result["time"]
    index = np.searchsorted(t, times, side="right") - 1
    assert np.all(np.abs(t[index] - times) < 1e-9), "ME result lacks some output times"
    return result[index]


@pytest.mark.parametrize("solver", ["CVode", "Euler"])
@pytest.mark.parametrize("name", MANIPULATOR)
def test_trajectory_mode_me_equals_cs_over_the_default_experiment(name, solver):
    md = read_model_description(str(fmu_file(name)))
    outputs = float_outputs(md)
    assert len(outputs) > 20
    interval = 0.01
    cs = simulate(name, fmi_type="CoSimulation", output_interval=interval, output=outputs + ["segment", "switching"])
    me = simulate(
        name, fmi_type="ModelExchange", solver=solver, step_size=1e-3, output_interval=interval,
        output=outputs + ["segment", "switching"],
    )  # fmt: skip
    assert cs["time"][-1] == pytest.approx(float(md.defaultExperiment.stopTime))
    at = rows_at(me, cs["time"])
    worst = 0.0
    for o in outputs:
        span = float(np.ptp(cs[o])) or 1.0
        diff = float(np.max(np.abs(at[o] - cs[o])))
        worst = max(worst, diff / span)
        assert diff <= 1e-9 * span, (o, diff, span)
    print(f"{name} {solver}: max |ME - CS| / range = {worst:.3e} over {len(cs)} times")
    # Discrete outputs agree away from the (announced) instants where they change.
    changes = np.flatnonzero(np.diff(cs["segment"]) | np.diff(cs["switching"].astype(int)))
    assert len(changes) >= 2
    away = np.ones(len(cs), bool)
    for k in changes:
        away[max(k - 1, 0) : k + 3] = False
    np.testing.assert_array_equal(at["segment"][away], cs["segment"][away])
    np.testing.assert_array_equal(at["switching"][away], cs["switching"][away])


@pytest.mark.parametrize("name", MANIPULATOR)
def test_follow_mode_has_no_lag_in_model_exchange(name):
    """x_ref, y_ref ramp; ME's theta at each output time is the reference inverse kinematics of
    the input at that time. CS, for contrast, shows the inputs of one step earlier."""
    start, end, stop = (0.40, 0.55), (0.50, 0.65), 1.0
    signal = np.array(
        [(0.0, *start), (stop, *end)], dtype=[("time", float), ("x_ref", float), ("y_ref", float)]
    )
    params = dict(operating_mode=1, delta_source=1, delta_hold=0.05, phi_ref=0.1)
    out = ["theta1", "theta2", "theta3", "x", "y"]
    me = simulate(
        name, fmi_type="ModelExchange", solver="CVode", stop_time=stop, output_interval=0.01,
        input=signal, start_values=params, output=out,
    )  # fmt: skip
    worst = 0.0
    for row in me:
        s = row["time"] / stop
        pose = (start[0] + s * (end[0] - start[0]), start[1] + s * (end[1] - start[1]), 0.1)
        assert (row["x"], row["y"]) == pytest.approx(pose[:2], abs=1e-12)
        theta = ref.inverse(ref.TABLE_I, pose, 0.05).theta
        got = np.array([row["theta1"], row["theta2"], row["theta3"]])
        worst = max(worst, float(np.max(np.abs(np.angle(np.exp(1j * (got - theta)))))))
    assert worst < 1e-12, worst
    cs = simulate(
        name, fmi_type="CoSimulation", stop_time=stop, output_interval=0.01, input=signal,
        start_values=params, output=["x"],
    )  # fmt: skip
    lag = np.max(np.abs(cs["x"][1:] - (start[0] + cs["time"][1:] / stop * (end[0] - start[0]))))
    assert lag == pytest.approx(0.01 / stop * (end[0] - start[0]), rel=1e-6)
    print(f"{name}: follow mode, ME |theta - IK(input)| = {worst:.1e} rad; CS lags x by {lag:.1e} m")


@pytest.mark.parametrize("name", MANIPULATOR)
def test_a_switch_request_from_the_importer_is_an_event(name):
    """Follow mode, delta switched by the FMU: fmpy changes switch_request at t = 0.3 in event
    mode; delta's switch starts then, as in CS when the step from 0.3 sees the request, and
    `switching` ends at the time event the FMU announced."""
    signal = np.array([(0.0, 0), (0.3, 0), (0.3, 1), (4.0, 1)], dtype=[("time", float), ("switch_request", np.int32)])
    params = dict(operating_mode=1, delta_source=2, x_ref=0.4, y_ref=0.6, target_x=0.3, target_y=0.6)
    out = ["delta", "delta_dot", "switching", "segment"]
    runs = {
        kind: simulate(name, stop_time=4.0, output_interval=0.01, input=signal, start_values=params, output=out, **kw)
        for kind, kw in [("me", dict(fmi_type="ModelExchange", solver="CVode")), ("cs", dict(fmi_type="CoSimulation"))]
    }  # fmt: skip
    cs, me = runs["cs"], rows_at(runs["me"], runs["cs"]["time"])
    np.testing.assert_allclose(me["delta"], cs["delta"], rtol=0, atol=1e-12)
    before, after = cs["time"] < 0.3 - 1e-9, cs["time"] > 0.3 + 1e-9
    assert np.all(me["segment"][before] == 0) and np.all(me["segment"][after] == 1)
    assert me["delta"][-1] != me["delta"][0], "the switch moved delta"
    # switching: true from the request until the announced end, false after.
    on = cs["time"][after][me["switching"][after]]
    assert len(on) > 0 and np.all(np.diff(on) < 0.011), "one contiguous switching interval"
    assert not me["switching"][-1] and np.all(~me["switching"][before])
    np.testing.assert_array_equal(me["switching"][after][1:-1], cs["switching"][after][1:-1])


# The drive: a setpoint step of 0.5 rad against a load of 0.4 N.m (the default experiment's
# inputs are all 0, at rest), ME integrated by fmpy against the FMU's own CS integration.
DRIVE_START = {"position_ref": 0.5, "load_torque": 0.4}
DRIVE_OUTPUTS = [
    "position_meas", "position", "motor_position", "velocity", "torque", "following_error",
    "velocity_estimate", "torque_command",
]  # fmt: skip
# Read after the tick at an output time: what CS reads at that grid point (the encoder); the
# other outputs before it (CS's doStep from that time starts with the tick).
AFTER_TICK = {"position_meas", "following_error"}


def drive_rows(me, times):
    """For each time, the first row of the ME result there (before the event) and the last."""
    t = me["time"]
    first = np.searchsorted(t, times - 1e-9, side="left")
    last = np.searchsorted(t, times + 1e-9, side="right") - 1
    assert np.all(np.abs(t[first] - times) < 1e-9) and np.all(np.abs(t[last] - times) < 1e-9)
    return me[first], me[last]


def drive_deviation(name, stop, internal_step=1e-4, me_interval=1e-3, start=None, **me_options):
    """max |ME - CS| / range(CS) per output over (0, stop] (CS with `internal_step`; both with
    DRIVE_START and `start`), the ME result and the ranges. fmpy's first ME row is after the start time's
    event (tick 0), so the comparison starts at the first output time."""
    start = dict(DRIVE_START, **(start or {}))
    cs = simulate(
        name, fmi_type="CoSimulation", output=DRIVE_OUTPUTS, stop_time=stop, output_interval=1e-3,
        start_values=dict(start, internal_step=internal_step),
    )  # fmt: skip
    me = simulate(
        name, fmi_type="ModelExchange", output=DRIVE_OUTPUTS + ["controller_ticks"], stop_time=stop,
        output_interval=me_interval, start_values=start, **me_options,
    )  # fmt: skip
    cs = cs[1:]
    before, after = drive_rows(me, cs["time"])
    deviation, spans = {}, {}
    for o in DRIVE_OUTPUTS:
        got = (after if o in AFTER_TICK else before)[o]
        span = spans[o] = float(np.ptp(cs[o]))
        assert span > 0, o
        deviation[o] = float(np.max(np.abs(got - cs[o]))) / span
    return deviation, me, spans


def drive_report(label, deviation):
    print(f"{label}: " + ", ".join(f"{o} {100 * d:.3f}%" for o, d in deviation.items()))


@pytest.mark.parametrize("name", DRIVE)
def test_the_drive_me_cvode_run_follows_its_cs_run_within_2_percent(name):
    """Over the default experiment (2 s). CS integrates with the classic Runge-Kutta method
    (4th order): at the default internal_step (3 steps per sample, 83 us) every output is within
    0.09 % of its range of the CVode solution (torque 0.075 %, torque_command 0.081 %), and a
    quarter of the step (10 per sample) leaves about as much (0.074 %, 0.053 %): what remains is
    not the integration but the encoder. A state that differs by a hair reads a count
    (0.96 urad) differently at some tick near a count boundary, which moves the command by
    K_v (k_p + alpha / T_s) q = 0.019 N.m; the largest differences are one or two such counts.

    With a 2^28-count encoder (a quantum 2000 times finer; 0.5 rad still fits Int32) that floor
    falls away and the integration error shows: at 3 steps per sample 2.7e-5 of the range in
    torque and torque_command (about a thirtieth of the above), 1.8e-6 in the positions, at 6 steps
    3.4e-7 and 2.2e-8, a factor of 79 and 84 for half the step (every output 57 to 85): faster
    than the asymptotic 2^4 = 16 of a 4th-order method, the step being close to T_c = 0.1 ms."""
    md = read_model_description(str(fmu_file(name)))
    stop = float(md.defaultExperiment.stopTime)
    cvode = dict(solver="CVode", relative_tolerance=1e-9)
    coarse, me, span = drive_deviation(name, stop, **cvode)
    drive_report(f"{name} CVode vs CS internal_step 1e-4 over (0, {stop}] s", coarse)
    fine, _, _ = drive_deviation(name, stop, internal_step=2.5e-5, **cvode)
    drive_report(f"{name} CVode vs CS internal_step 2.5e-5 over (0, {stop}] s", fine)
    for o in DRIVE_OUTPUTS:
        assert coarse[o] < 0.02 and fine[o] < 0.02, (o, coarse[o], fine[o])
    # The encoder floor: position_meas at most one count apart, the command by a few counts'
    # worth of the velocity estimate and the position error.
    q, ts, alpha = 2 * math.pi / (50 * 131072), 2.5e-4, 1 - math.exp(-1)
    one_count = 0.015 * 500 * (125 + alpha / ts) * q
    for run in coarse, fine:
        assert run["position_meas"] * span["position_meas"] <= 1.0001 * q
        assert run["torque_command"] * span["torque_command"] < 3 * one_count, (run, one_count)
    # One time event per controller tick: ticks at 0, Ts, ..., stop (the last one included).
    assert me["controller_ticks"][-1] == round(stop / ts) + 1
    # Without that floor, the order of the integration: half the step, at least 2^4 less.
    fine_encoder = dict(start=dict(encoder_counts=2**28), solver="CVode", relative_tolerance=1e-10)
    m3, _, _ = drive_deviation(name, stop, internal_step=ts / 3, **fine_encoder)
    drive_report(f"{name} 2^28 counts, CVode vs CS 3 steps per sample", m3)
    m6, _, _ = drive_deviation(name, stop, internal_step=ts / 6, **fine_encoder)
    drive_report(f"{name} 2^28 counts, CVode vs CS 6 steps per sample", m6)
    for o in DRIVE_OUTPUTS:
        assert m6[o] < m3[o] / 16, (o, m3[o], m6[o])
    for o in "torque", "torque_command", "velocity_estimate":
        assert m3[o] < 0.1 * coarse[o], (o, m3[o], coarse[o])


@pytest.mark.parametrize("name", DRIVE)
def test_the_drive_me_euler_run_follows_its_cs_run(name):
    # fmpy's Euler takes one step per output interval (or up to the next event): 10 us.
    euler = dict(solver="Euler", step_size=1e-5, me_interval=1e-5)
    deviation, _, _ = drive_deviation(name, 0.1, internal_step=1e-5, **euler)
    drive_report(f"{name} Euler 10 us vs CS internal_step 1e-5 over (0, 0.1] s", deviation)
    for o, d in deviation.items():
        assert d < 0.02, (o, d)


@pytest.mark.parametrize("name", DRIVE)
def test_the_drive_announces_each_controller_tick_as_a_time_event(name):
    """fmpy's ME loop records a row before and after each event: the rows at repeated times are
    the events, one at every tick t0 + k Ts up to the stop time (none between)."""
    stop, ts = 0.01, 2.5e-4
    me = simulate(
        name, fmi_type="ModelExchange", solver="CVode", stop_time=stop, output_interval=stop,
        start_values=DRIVE_START, output=["controller_ticks"], record_events=True,
    )  # fmt: skip
    t = me["time"]
    events = np.unique(t[1:][np.diff(t) == 0])
    ticks = np.arange(1, round(stop / ts) + 1) * ts
    np.testing.assert_allclose(events, ticks, rtol=0, atol=1e-12)
    assert me["controller_ticks"][-1] == len(ticks) + 1
