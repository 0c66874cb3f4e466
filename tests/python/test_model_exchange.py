"""Model Exchange (issue 15) through fmpy: both interfaces in one archive and one binary, the
manipulator's ME runs with CVode and Euler against its CS run at the same times (trajectory
mode), and follow mode driven by an input signal against the independent kinematics of that
input at the same instant (no step of lag)."""

import math
import zipfile

import fmpy
import numpy as np
import pytest
from fmpy import read_model_description

import reference as ref
from conftest import DRIVE, MANIPULATOR, fmu_file

# The models that declare Model Exchange (the drive's port follows its rework).
MODEL_EXCHANGE = MANIPULATOR


def float_outputs(md):
    return [v.name for v in md.modelVariables if v.causality == "output" and v.type in ("Real", "Float64")]


@pytest.mark.parametrize("name", MODEL_EXCHANGE)
def test_the_description_declares_both_interfaces_for_one_binary(name):
    md = read_model_description(str(fmu_file(name)))
    assert md.modelExchange is not None and md.coSimulation is not None
    assert md.modelExchange.modelIdentifier == md.coSimulation.modelIdentifier
    assert md.numberOfContinuousStates == 0 and md.numberOfEventIndicators == 0
    with zipfile.ZipFile(fmu_file(name)) as z:
        binaries = [n for n in z.namelist() if n.startswith("binaries/") and not n.endswith("/")]
    # One library per platform, the one both interfaces name.
    platforms = [n.split("/")[1] for n in binaries]
    assert len(platforms) == len(set(platforms)) >= 1, binaries
    for n in binaries:
        assert n.rsplit("/", 1)[-1].rsplit(".", 1)[0] == md.coSimulation.modelIdentifier, n


@pytest.mark.parametrize("name", DRIVE)
def test_the_drive_is_still_co_simulation_only(name):
    md = read_model_description(str(fmu_file(name)))
    assert md.coSimulation is not None and md.modelExchange is None


def simulate(name, **kwargs):
    return fmpy.simulate_fmu(str(fmu_file(name)), validate=False, **kwargs)


def rows_at(result, times):
    """For each time, the last row of `result` at that time (after an event there)."""
    t = result["time"]
    index = np.searchsorted(t, times, side="right") - 1
    assert np.all(np.abs(t[index] - times) < 1e-9), "ME result lacks some output times"
    return result[index]


@pytest.mark.parametrize("solver", ["CVode", "Euler"])
@pytest.mark.parametrize("name", MODEL_EXCHANGE)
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


@pytest.mark.parametrize("name", MODEL_EXCHANGE)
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


@pytest.mark.parametrize("name", MODEL_EXCHANGE)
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
