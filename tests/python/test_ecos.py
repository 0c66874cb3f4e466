"""The shipped FMUs and the SSP archive of `prrr ssp` in ecos (ecospy), a third importer.

ecos ignores the status codes of the FMU's calls and simulates zeros after a failed
instantiation, so every comparison here is against values that cannot be zero throughout.

- Both FMI versions of each model, alone in ecos, give the outputs fmpy gives for the same
  experiment (drive: a constant position command; manipulator: its default trajectory mode).
- The SSP archive: ecos applies SSP parameter bindings only as one named parameter set chosen at
  initialisation. `prrr ssp` names every component's set `prrr`, so `init(parameter_set="prrr")`
  applies them all; the time- and state-determined outputs then agree with prrr's own master
  (`prrr demo`) at every communication point, as in the libcosim comparison
  (test_ssp_libcosim.py). Without the set the drives run with their defaults and the drive
  positions differ, which shows the set is applied.
"""

from __future__ import annotations

import csv

import fmpy
import numpy as np
import pytest
from ecospy import EcosSimulation, EcosSimulationStructure

from conftest import fmu_file
from test_ssp_libcosim import DRIVE_STATE, DRIVES, METHOD, TIME_FUNCTIONS, prrr

MANIPULATOR_OUTPUTS = ["x", "y", "phi", "theta1", "theta2", "theta3", "delta", "err_xy"]
DRIVE_OUTPUTS = ["position", "position_meas"]
STEPS = 300
# ecos keeps time as a running sum of steps: with 1 ms steps it drifts from k*h by rounding and
# moves the manipulator's segment switches (a comparison of t with a segment end) by one step.
# A binary-exact step, 2^-10 s, sums without rounding, so ecos's and prrr's times are equal.
STEP = 2.0**-10


def ecos_run(fmu, instance, outputs, steps, inputs=None):
    """ecos runs `fmu` alone for `steps` steps of STEP; returns {output: values at t_1..t_n}."""
    with EcosSimulationStructure() as structure:
        structure.add_model(instance, str(fmu))
        with EcosSimulation(structure=structure, step_size=STEP) as sim:
            assert sim.init()
            for name, value in (inputs or {}).items():
                sim.set_real(f"{instance}::{name}", value)
            series = {o: [] for o in outputs}
            for _ in range(steps):
                sim.step(1)
                for o in outputs:
                    series[o].append(sim.get_real(f"{instance}::{o}"))
            sim.terminate()
    return {o: np.array(v) for o, v in series.items()}


def fmpy_run(fmu, outputs, steps, inputs=None):
    kwargs = {}
    if inputs:
        dtype = [("time", float)] + [(n, float) for n in inputs]
        kwargs["input"] = np.array([(0.0, *inputs.values()), (1e3, *inputs.values())], dtype=dtype)
    result = fmpy.simulate_fmu(str(fmu), stop_time=steps * STEP, step_size=STEP, output_interval=STEP, output=outputs, **kwargs)
    return {o: result[o][1 : steps + 1] for o in outputs}


@pytest.mark.parametrize("name", ["drive-fmi2.fmu", "drive-fmi3.fmu"])
def test_ecos_runs_the_drive_like_fmpy(name):
    inputs = {"position_ref": 0.5}
    ours = ecos_run(fmu_file(name), "drive", DRIVE_OUTPUTS, STEPS, inputs)
    theirs = fmpy_run(fmu_file(name), DRIVE_OUTPUTS, STEPS, inputs)
    assert np.abs(ours["position"]).max() > 0.1, "ecos simulated zeros: did the FMU instantiate?"
    for o in DRIVE_OUTPUTS:
        np.testing.assert_allclose(ours[o], theirs[o], rtol=1e-12, atol=1e-12, err_msg=o)


@pytest.mark.parametrize("name", ["manipulator-fmi2.fmu", "manipulator-fmi3.fmu"])
def test_ecos_runs_the_manipulator_like_fmpy(name):
    ours = ecos_run(fmu_file(name), "manipulator", MANIPULATOR_OUTPUTS, STEPS)
    theirs = fmpy_run(fmu_file(name), MANIPULATOR_OUTPUTS, STEPS)
    assert np.abs(ours["x"]).max() > 0.1, "ecos simulated zeros: did the FMU instantiate?"
    for o in MANIPULATOR_OUTPUTS:
        np.testing.assert_allclose(ours[o], theirs[o], rtol=1e-12, atol=1e-12, err_msg=o)


@pytest.fixture(scope="module")
def work(tmp_path_factory):
    """The SSP archive and prrr's own run of the same system, in a folder with a space."""
    folder = tmp_path_factory.mktemp("ssp ecos")
    fmus = folder / "fmus"
    prrr("ssp", "--out", str(folder / "system.ssp"), "--method", METHOD, "--fmu-dir", str(fmus), "--step", str(STEP))
    # ecos holds each input over a step (it sets no input derivatives), so prrr's master
    # runs with held inputs too.
    prrr("demo", "--quiet", "--out-dir", str(folder / "prrr"), "--fmu-dir", str(fmus), "--step", str(STEP),
         "--no-input-derivatives")
    with (folder / "prrr" / f"system_{METHOD}.csv").open() as f:
        rows = list(csv.DictReader(f))
    ours = {name: np.array([float(r[name]) for r in rows]) for name in rows[0]}
    return folder, ours


OBSERVED = [f"manipulator.{v}" for v in TIME_FUNCTIONS] + [f"{d}.{v}" for d in DRIVES for v in DRIVE_STATE]


def ecos_ssp(path, steps, parameter_set):
    with EcosSimulation(ssp_path=str(path), step_size=STEP) as sim:
        assert sim.init(parameter_set=parameter_set)
        series = {name: [] for name in OBSERVED + ["time"]}
        for _ in range(steps):
            series["time"].append(sim.step(1))
            for name in OBSERVED:
                series[name].append(sim.get_real(name.replace(".", "::", 1)))
        sim.terminate()
    return {name: np.array(v) for name, v in series.items()}


@pytest.fixture(scope="module")
def ecos_system(work):
    folder, ours = work
    steps = int(np.floor(ours["time"][-1] / STEP + 1e-9))
    values = ecos_ssp(folder / "system.ssp", steps, "prrr")
    assert np.abs(values["manipulator.x"]).max() > 0.1, "ecos simulated zeros: did the FMUs instantiate?"
    return values, steps


def test_ecos_time_is_exactly_k_steps(ecos_system):
    values, steps = ecos_system
    k = np.arange(1, steps + 1)
    assert np.array_equal(values["time"], k * STEP)


@pytest.mark.parametrize("name", OBSERVED)
def test_ecos_runs_the_ssp_like_prrrs_master(work, ecos_system, name):
    _, ours = work
    values, steps = ecos_system
    k = np.arange(1, steps + 1)
    np.testing.assert_allclose(ours["time"][k], k * STEP, rtol=0, atol=1e-9)
    np.testing.assert_allclose(values[name], ours[name][k], rtol=1e-9, atol=1e-12, err_msg=name)


def test_without_the_named_parameter_set_the_drives_differ(work):
    folder, ours = work
    steps = 400
    values = ecos_ssp(folder / "system.ssp", steps, None)
    k = np.arange(1, steps + 1)
    differs = [d for d in DRIVES if not np.allclose(values[f"{d}.position"], ours[f"{d}.position"][k], rtol=1e-9, atol=1e-12)]
    assert differs, "the parameter set changes nothing: the comparison above would not see it missing"
