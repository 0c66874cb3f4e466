"""The FMUs in rust-fmi's simulator `fmi-sim`, a third importer beside fmpy and our own: Model
Exchange (its forward Euler) and Co-Simulation for every FMU that declares them, both FMI
versions, over the default experiment, against fmpy's Co-Simulation run at the same times; the
drive's Model Exchange also against fmpy's own forward Euler at the same step.

`scripts/setup` installs `fmi-sim` into `.tools/bin/` (pinned version); `FMI_SIM` names another
executable. A missing `fmi-sim` fails the test with that hint instead of skipping it.

What fmi-sim 0.7.0 does in Model Exchange (its crates.io source, rust-fmi commit 7481e98:
fmi-sim/src/sim/me.rs `SimMe::main_loop`, src/sim/mod.rs `SimHandleEvents::handle_events` and
`impl_sim_default_initialize`, src/sim/solver/euler.rs; the same code on rust-fmi's main branch):
- one forward-Euler step from the current time to the earlier of the next output point
  (t0 + n * `--output-interval`) and the FMU's nextEventTime, which it meets exactly; `--step` and
  `-n` are not read in Model Exchange (nor in Co-Simulation, whose step is the output interval);
- per step: GetContinuousStates, GetContinuousStateDerivatives, SetContinuousStates,
  GetEventIndicators, then SetTime to the new time and CompletedIntegratorStep;
- at a time, state or step event it records the outputs (the left limit, before EnterEventMode),
  iterates UpdateDiscreteStates (FMI 2: NewDiscreteStates) until no update is needed, and records
  them again after EnterContinuousTimeMode: two rows at each event's time, the one before and the
  one after (`-d`, documented as adding the left limits, changes nothing). At the start time it
  writes only the row after initialisation's event iteration;
- a state event is a sign change of an indicator between two steps (no root finding); the
  previous indicators start at 0, so positive indicators make the first step a state event.
"""

from __future__ import annotations

import csv
import os
import pathlib
import subprocess

import fmpy
import numpy as np
import pytest
from fmpy import read_model_description

from conftest import ALL_FMUS, DRIVE, ROOT, fmu_file

FMI_SIM = pathlib.Path(os.environ.get("FMI_SIM", ROOT / ".tools" / "bin" / "fmi-sim"))


def fmi_sim() -> pathlib.Path:
    if not FMI_SIM.is_file():
        pytest.fail(f"{FMI_SIM} is missing: scripts/setup installs it", pytrace=False)
    return FMI_SIM


def run_fmi_sim(name: str, interface: str, out: pathlib.Path, *extra: str) -> dict[str, np.ndarray]:
    """Runs `fmi-sim` on the FMU and reads its CSV (time first, then the outputs)."""
    command = [str(fmi_sim()), "--model", str(fmu_file(name)), "-o", str(out), "-q", interface, *extra]
    done = subprocess.run(command, capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, f"{' '.join(command)}:\n{done.stdout[-2000:]}\n{done.stderr[-2000:]}"
    with out.open(newline="") as f:
        rows = list(csv.reader(f))
    header, body = rows[0], rows[1:]
    assert len(body) > 10, f"{name}: fmi-sim wrote {len(body)} rows"

    def number(s: str) -> float:
        s = s.strip()
        return float(s.lower() == "true") if s.lower() in ("true", "false") else float(s)

    columns = np.array([[number(s) for s in row] for row in body], dtype=float).T
    return {h.strip(): c for h, c in zip(header, columns)}


def float_outputs(md) -> list[str]:
    return [v.name for v in md.modelVariables if v.causality == "output" and v.type in ("Real", "Float64")]


def rows_at(times: np.ndarray, wanted: np.ndarray, first: bool = False) -> np.ndarray:
    """Index of the last row at each wanted time (after an event there), or the first (before
    it) with `first`; -1 where none is."""
    if first:
        index = np.searchsorted(times, wanted - 1e-9, side="left")
    else:
        index = np.searchsorted(times, wanted + 1e-9, side="right") - 1
    index = np.clip(index, 0, len(times) - 1)
    ok = np.abs(times[index] - wanted) < 1e-9
    return np.where(ok, index, -1)


# Inputs held at start values, so that the drive moves and carries a load (its default
# experiment holds every input at 0, where nothing happens to compare); the drive's CS at a
# quarter of its default internal step (its Runge-Kutta error is then far below the importers'
# forward Euler's; the tick-sampled test also compares with the default step).
STARTS = {"drive": {"position_ref": 0.5, "load_torque": 0.4, "internal_step": 2.5e-5}, "manipulator": {}}


def starts(name: str) -> dict[str, float]:
    return STARTS[name.split("-")[0]]


def init_values(values: dict[str, float]) -> list[str]:
    return [a for k, v in values.items() for a in ("--init-values", f"{k}={v!r}")]


def compare(name: str, got: dict[str, np.ndarray], tolerance: float, only=None, before=False, **cs_starts) -> float:
    """The largest difference, relative to each output's range, between `got` and fmpy's CS run
    at the times both have; asserts it is within `tolerance`. `got`'s row at each time is the
    last one there (after an event), or with `before` the first one (before the event), at the
    times after the start (whose only row follows initialisation's event iteration). `cs_starts`
    override the CS run's start values."""
    md = read_model_description(str(fmu_file(name)))
    experiment = md.defaultExperiment
    step = float(experiment.stepSize)
    stop = float(experiment.stopTime)
    cs = fmpy.simulate_fmu(str(fmu_file(name)), validate=False, fmi_type="CoSimulation", step_size=step,
                           output_interval=step, stop_time=stop, start_values=dict(starts(name), **cs_starts))
    if before:
        cs = cs[1:]
    at = rows_at(got["time"], cs["time"], first=before)
    common = at >= 0
    assert common.sum() > 0.9 * len(cs), f"{name}: only {common.sum()} of {len(cs)} CS times in fmi-sim's output"
    worst = 0.0
    errors = {}
    for output in float_outputs(md):
        if only is not None and not only(output):
            continue
        assert output in got, f"{name}: fmi-sim's CSV lacks {output}"
        reference = np.asarray(cs[output], dtype=float)[common]
        value = got[output][at[common]]
        finite = np.isfinite(reference)
        assert np.array_equal(finite, np.isfinite(value)), f"{name}.{output}: non-finite at other times"
        if not finite.any():
            continue
        scale = max(np.ptp(reference[finite]), 1e-12)
        error = np.max(np.abs(value[finite] - reference[finite])) / scale
        errors[output] = error
    print(f"{name}: " + ", ".join(f"{k} {e:.2e}" for k, e in errors.items()))
    for output, error in errors.items():
        assert error <= tolerance, f"{name}.{output}: {error:.3g} of its range (allowed {tolerance})"
        worst = max(worst, error)
    return worst


@pytest.mark.parametrize("name", ALL_FMUS)
def test_fmi_sim_co_simulation_equals_fmpy(name, tmp_path):
    md = read_model_description(str(fmu_file(name)))
    step = str(md.defaultExperiment.stepSize)
    got = run_fmi_sim(name, "co-simulation", tmp_path / "cs.csv", "--output-interval", step, *init_values(starts(name)))
    worst = compare(name, got, 1e-12)
    print(f"{name}: fmi-sim CS against fmpy CS: {worst:.2e} of the range")


# The drive's outputs that only its controller ticks change (time events in ME).
SAMPLED = {"velocity_estimate", "torque_command"}


def euler_step(md) -> float:
    """fmi-sim's Euler step, its output interval: the communication step for the manipulator,
    which has no states (exact), a hundredth of it for the drive (its current lag's time
    constant is 0.1 ms)."""
    step = float(md.defaultExperiment.stepSize)
    return step / 100 if md.numberOfContinuousStates else step


def run_model_exchange(name, tmp_path, *extra):
    md = read_model_description(str(fmu_file(name)))
    if md.modelExchange is None:
        pytest.fail(f"{name} does not declare Model Exchange", pytrace=False)
    return run_fmi_sim(name, "model-exchange", tmp_path / "me.csv", "--output-interval", repr(euler_step(md)), *extra)


@pytest.mark.parametrize("name", ALL_FMUS)
def test_fmi_sim_model_exchange_follows_co_simulation(name, tmp_path):
    """Within 2 % of each output's range for the drive, whose ME must follow its own CS
    integration (Euler 10 us against CS's Runge-Kutta steps of 25 us), 1e-9 for the manipulator.
    The outputs that change at the drive's ticks are the next test's."""
    md = read_model_description(str(fmu_file(name)))
    got = run_model_exchange(name, tmp_path, *init_values(starts(name)))
    tolerance = 0.02 if md.numberOfContinuousStates else 1e-9
    worst = compare(name, got, tolerance, only=lambda output: output not in SAMPLED)
    print(f"{name}: fmi-sim ME (Euler, h = {euler_step(md):g} s) against fmpy CS: {worst:.2e} of the range")


@pytest.mark.parametrize("name", DRIVE)
def test_fmi_sim_model_exchange_tick_sampled_outputs(name, tmp_path):
    """The outputs that change only at a tick, like with like: CS's value at a communication
    point t precedes the tick at t (the next doStep starts with it), and so does fmi-sim's first
    row at t (recorded before EnterEventMode); its last row there follows the tick. Within 1 % of
    the range (measured 0.096 % velocity_estimate, 0.13 % torque_command; fmi-sim's after-tick
    rows are far off at t = 0, where CS shows the state before tick 0 and fmi-sim only the one
    after it). The difference is fmi-sim's forward Euler (10 us), as much as fmpy's Euler at that
    step leaves (test_model_exchange.py), not CS's: CS's Runge-Kutta steps at 4 times the step
    (100 us, the default) change it by a fifth (measured 0.094 %, 0.16 %; allowed: half), where a
    first-order CS error would have grown fourfold."""
    got = run_model_exchange(name, tmp_path, *init_values(starts(name)))
    worst = compare(name, got, 0.01, only=SAMPLED.__contains__, before=True)
    coarse = compare(name, got, 0.01, only=SAMPLED.__contains__, before=True, internal_step=1e-4)
    assert abs(coarse - worst) < 0.5 * worst, (worst, coarse)
    print(f"{name}: fmi-sim ME before each tick against fmpy CS: {worst:.2e} of the range (CS at 100 us: {coarse:.2e})")


# The drive's ME in fmpy's forward Euler at fmi-sim's step: the same method in another
# importer, so the same numbers up to rounding, before and after each event. With a backlash
# (2 mrad of play) whose contact switches by state events; 0.5 s holds the transient and both
# contact changes.
EULER_STARTS = {"position_ref": 0.5, "load_torque": 0.4, "backlash": 0.002}
EULER_STOP = 0.5


def event_times(t: np.ndarray) -> np.ndarray:
    """The times with two rows (before and after an event)."""
    return np.unique(t[1:][np.diff(t) == 0])


@pytest.mark.parametrize("name", DRIVE)
def test_fmi_sim_model_exchange_equals_fmpy_euler(name, tmp_path):
    md = read_model_description(str(fmu_file(name)))
    h = euler_step(md)
    got = run_model_exchange(name, tmp_path, "-f", repr(EULER_STOP), *init_values(EULER_STARTS))
    fp = fmpy.simulate_fmu(str(fmu_file(name)), validate=False, fmi_type="ModelExchange", solver="Euler", step_size=h,
                           output_interval=h, stop_time=EULER_STOP, start_values=EULER_STARTS)
    # Events: one at every tick (t0 + k Ts, k >= 1; the start's is initialisation's), the
    # contact changes, and fmi-sim's first step (its previous indicators start at 0).
    ts = 2.5e-4
    ticks = np.arange(1, round(EULER_STOP / ts) + 1) * ts
    mine, theirs = event_times(got["time"]), event_times(np.asarray(fp["time"]))
    assert np.all(np.min(np.abs(mine[:, None] - ticks[None, :]), axis=0) < 1e-12), "a tick without an event"
    contacts = [t for t in theirs if np.min(np.abs(ticks - t)) > 1e-12]
    assert len(contacts) >= 2, f"{name}: the backlash's contact changed {len(contacts)} times"
    np.testing.assert_allclose(mine, np.sort(np.r_[theirs, h]), rtol=0, atol=1e-12)
    # Each output, before and after each event, at every millisecond and the start.
    times = np.arange(0, round(EULER_STOP / 1e-3) + 1) * 1e-3
    worst = {}
    for first in (True, False):
        a, b = rows_at(got["time"], times, first), rows_at(np.asarray(fp["time"]), times, first)
        assert np.all(a >= 0) and np.all(b >= 0)
        for output in float_outputs(md):
            reference = np.asarray(fp[output], dtype=float)
            scale = max(np.ptp(reference), 1e-12)
            error = np.max(np.abs(got[output][a] - reference[b])) / scale
            worst[output] = max(worst.get(output, 0.0), error)
    report = ", ".join(f"{k} {e:.1e}" for k, e in worst.items())
    print(f"{name}: fmi-sim ME against fmpy Euler (h = {h:g} s): {report}")
    for output, error in worst.items():
        assert error <= 1e-12, f"{name}.{output}: {error:.3g} of its range"
