"""The FMUs in rust-fmi's simulator `fmi-sim`, a third importer beside fmpy and our own: Model
Exchange (its forward Euler) and Co-Simulation for every FMU that declares them, both FMI
versions, over the default experiment, against fmpy's Co-Simulation run at the same times.

`scripts/setup` installs `fmi-sim` into `.tools/bin/` (pinned version); `FMI_SIM` names another
executable. A missing `fmi-sim` fails the test with that hint instead of skipping it.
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


def last_rows_at(times: np.ndarray, wanted: np.ndarray) -> np.ndarray:
    """Index of the last row at each wanted time (after an event there), or -1 where none is."""
    index = np.searchsorted(times, wanted + 1e-9, side="right") - 1
    ok = (index >= 0) & (np.abs(times[np.maximum(index, 0)] - wanted) < 1e-9)
    return np.where(ok, index, -1)


# Inputs held at start values, so that the drive moves and carries a load (its default
# experiment holds every input at 0, where nothing happens to compare); the drive's CS at a
# quarter of its default internal step, whose first-order error alone is about 2 % of the
# torque's range (docs/drives.md, "Model Exchange").
STARTS = {"drive": {"position_ref": 0.5, "load_torque": 0.4, "internal_step": 2.5e-5}, "manipulator": {}}


def starts(name: str) -> dict[str, float]:
    return STARTS[name.split("-")[0]]


def init_values(name: str) -> list[str]:
    return [a for k, v in starts(name).items() for a in ("--init-values", f"{k}={v!r}")]


def compare(name: str, got: dict[str, np.ndarray], tolerance: float, only=None) -> float:
    """The largest difference, relative to each output's range, between `got` and fmpy's CS run
    at the times both have; asserts it is within `tolerance`."""
    md = read_model_description(str(fmu_file(name)))
    experiment = md.defaultExperiment
    step = float(experiment.stepSize)
    stop = float(experiment.stopTime)
    cs = fmpy.simulate_fmu(str(fmu_file(name)), validate=False, fmi_type="CoSimulation", step_size=step,
                           output_interval=step, stop_time=stop, start_values=starts(name))
    at = last_rows_at(got["time"], cs["time"])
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
    got = run_fmi_sim(name, "co-simulation", tmp_path / "cs.csv", "--step", step, "-n", "0", *init_values(name))
    worst = compare(name, got, 1e-12)
    print(f"{name}: fmi-sim CS against fmpy CS: {worst:.2e} of the range")


# The drive's outputs that only its controller ticks change (time events in ME).
SAMPLED = {"velocity_estimate", "torque_command"}


def run_model_exchange(name, tmp_path, only=None):
    md = read_model_description(str(fmu_file(name)))
    if md.modelExchange is None:
        pytest.fail(f"{name} does not declare Model Exchange", pytrace=False)
    # fmi-sim's forward Euler steps from output point to output point (and to each time
    # event): at the communication step for the manipulator, which has no states (exact), and at
    # a hundredth of it for the drive (its current lag's time constant is 0.1 ms), whose ME must
    # follow its own CS integration within 2 % of each output's range.
    step = float(md.defaultExperiment.stepSize)
    euler = step / 100 if md.numberOfContinuousStates else step
    got = run_fmi_sim(name, "model-exchange", tmp_path / "me.csv", "--step", repr(euler), "--output-interval",
                      repr(euler), *init_values(name))
    tolerance = 0.02 if md.numberOfContinuousStates else 1e-9
    worst = compare(name, got, tolerance, only)
    print(f"{name}: fmi-sim ME (Euler, h = {euler:g} s) against fmpy CS: {worst:.2e} of the range")


@pytest.mark.parametrize("name", ALL_FMUS)
def test_fmi_sim_model_exchange_follows_co_simulation(name, tmp_path):
    run_model_exchange(name, tmp_path, only=lambda output: output not in SAMPLED)


@pytest.mark.xfail(strict=True, reason="known, open: in fmi-sim's ME run the drive's tick-sampled outputs "
                   "differ from CS (velocity_estimate 3.5 %, torque_command 58 % of the range) while fmpy's ME "
                   "run agrees within 2.3 %")
@pytest.mark.parametrize("name", DRIVE)
def test_fmi_sim_model_exchange_tick_sampled_outputs(name, tmp_path):
    run_model_exchange(name, tmp_path, only=lambda output: output in SAMPLED)
