"""The SSP archive of `prrr ssp` in libcosim (libcosimpy), against prrr's own co-simulation master.

`prrr ssp` writes the demo's system (manipulator + four drives, FMI 2.0 FMUs) as SSP 1.0; `prrr
demo` runs the same system in prrr's master with Jacobi coupling, the scheme of libcosim's
fixed-step algorithm, and writes one CSV row per communication point. Three comparisons:

- Outputs that depend on time or state only (the manipulator's setpoints, bounds and nonlinear
  worst case; each drive's true and measured position) agree to rounding: both masters hand
  every FMU the same inputs at the same communication points, up to the time value itself
  (libcosim converts integer nanoseconds, prrr computes k*h), a last-bit effect: rtol 1e-9. The
  drives' fine motor encoders turn such a last-bit difference of their setpoints into an encoder
  count flipping one tick earlier or later now and then: their state agrees to one count.
- libcosim reports an FMU's outputs as they were right after its doStep, before the inputs of
  the new communication point are applied; prrr records after that transfer. So libcosim's
  x_act(t_k+1) is forward kinematics of the measured joints of t_k, which is prrr's
  x_act(t_k) = dev_x + x at t_k, to the effect of one count per joint (2e-5 m, rad), and not
  x_act(t_k+1) (the platform moves more than twice that in a step; phi barely moves).
- The archive is valid against the SSP 1.0 schemas (fmpy ships them) and every connection
  names connectors that exist, with an output at the start and an input at the end.

It runs in the suite of tests/python/ and also standalone (the binary packages the FMUs itself):

    cargo build --release
    python3 -m venv /tmp/prrr-venv
    /tmp/prrr-venv/bin/pip install fmpy==0.3.32 libcosimpy==0.0.6 numpy pytest
    /tmp/prrr-venv/bin/pytest tests/python/test_ssp_libcosim.py

PRRR_BIN and PRRR_FMU_DIR override the binary (target/ship/prrr, built by scripts/package) and the FMU folder.
"""

from __future__ import annotations

import csv
import os
import pathlib
import subprocess
import zipfile

import numpy as np
import pytest
from fmpy.ssp.ssd import read_ssd
from libcosimpy.CosimEnums import CosimVariableType
from libcosimpy.CosimExecution import CosimExecution
from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
from libcosimpy.CosimObserver import CosimObserver

ROOT = pathlib.Path(__file__).resolve().parents[2]
PRRR = pathlib.Path(os.environ.get("PRRR_BIN", ROOT / "target" / "ship" / "prrr"))
NS = 1_000_000_000
STEP = 1e-3
METHOD = "gain"

TIME_FUNCTIONS = ["theta1", "theta2", "theta3", "delta", "x", "y", "phi", "err_xy", "err_phi", "nl_err_xy", "nl_err_phi"]
DRIVES = ["drive1", "drive2", "drive3", "drive_delta"]
DRIVE_STATE = ["position", "position_meas"]

log_output_level(CosimLogLevel.WARNING)


def prrr(*args: str) -> str:
    if not PRRR.is_file():
        pytest.fail(f"{PRRR} is missing: build it with `scripts/package`", pytrace=False)
    done = subprocess.run([str(PRRR), *args], capture_output=True, text=True, check=False)
    assert done.returncode == 0, f"prrr {' '.join(args)} failed:\n{done.stdout}\n{done.stderr}"
    return done.stdout


@pytest.fixture(scope="module")
def work(tmp_path_factory) -> pathlib.Path:
    """The SSP archive and prrr's own run of the same system, in a folder with a space."""
    folder = tmp_path_factory.mktemp("ssp libcosim")
    fmus = pathlib.Path(os.environ.get("PRRR_FMU_DIR", folder / "fmus"))
    prrr("ssp", "--out", str(folder / "system.ssp"), "--method", METHOD, "--fmu-dir", str(fmus), "--step", str(STEP))
    # libcosim holds each input over a step (it sets no input derivatives), so prrr's master
    # runs with held inputs too.
    prrr("demo", "--quiet", "--out-dir", str(folder / "prrr"), "--fmu-dir", str(fmus), "--step", str(STEP),
         "--no-input-derivatives")
    return folder


@pytest.fixture(scope="module")
def ours(work) -> dict[str, np.ndarray]:
    with (work / "prrr" / f"system_{METHOD}.csv").open() as f:
        rows = list(csv.DictReader(f))
    return {name: np.array([float(r[name]) for r in rows]) for name in rows[0]}


def test_the_archive_is_valid_ssp_1_0(work):
    ssd = read_ssd(str(work / "system.ssp"), validate=True)  # SSP 1.0 XSDs, .ssv files included
    assert ssd.version == "1.0"
    components = {c.name: c for c in ssd.system.elements}
    assert set(components) == {"manipulator", *DRIVES}
    with zipfile.ZipFile(work / "system.ssp") as z:
        names = set(z.namelist())
    for c in components.values():
        assert c.source in names, c.source
        for binding in c.parameterBindings:
            assert binding.source in names and binding.parameterValues
    kinds = {(c.name, k.name): k.kind for c in components.values() for k in c.connectors}
    # Per joint: setpoint, rate, measured and true position, load (the gain pattern loads δ too).
    assert len(ssd.system.connections) == 20
    for connection in ssd.system.connections:
        assert kinds[(connection.startElement, connection.startConnector)] == "output"
        assert kinds[(connection.endElement, connection.endConnector)] == "input"


@pytest.fixture(scope="module")
def libcosim(work, ours):
    """libcosim runs the archive for as long as prrr's run; returns observed series by name."""
    ex = CosimExecution.from_ssp_file(str(work / "system.ssp"))
    steps = len(ours["time"]) - 1
    series = CosimObserver.create_time_series(buffer_size=steps + 10)
    ex.add_observer(series)
    index = {info.name.decode(): info.index for info in ex.slave_infos()}
    assert set(index) == {"manipulator", *DRIVES}
    observed = [("manipulator", v) for v in TIME_FUNCTIONS + ["x_act", "y_act", "phi_act"]]
    observed += [(d, v) for d in DRIVES for v in DRIVE_STATE]
    references = {}
    for component, variable in observed:
        vrs = {v.name.decode(): v.reference for v in ex.slave_variables(index[component])}
        references[(component, variable)] = vrs[variable]
        assert series.start_time_series(index[component], vrs[variable], CosimVariableType.REAL)
    assert ex.simulate_until(target_time=round(ours["time"][-1] * NS))
    out = {}
    for (component, variable), vr in references.items():
        times, _, values = series.time_series_real_samples(index[component], vr, from_step=0, sample_count=steps + 10)
        k = np.rint(np.array(times) / (STEP * NS)).astype(int)
        out[f"{component}.{variable}"] = (k, np.array(values))
    return out


def test_libcosim_ran_the_whole_cycle(libcosim, ours):
    # libcosim steps a fixed 1 ms and stops at the last full step before the cycle time; prrr's
    # master shortens its last step to end at it exactly. Row k is t = k*h in both.
    k, _ = libcosim["manipulator.x"]
    full_steps = int(np.floor(ours["time"][-1] / STEP + 1e-9))
    assert k.max() == full_steps and len(ours["time"]) - 1 <= full_steps + 1
    assert np.array_equal(k, np.arange(k.min(), full_steps + 1))
    np.testing.assert_allclose(ours["time"][k], k * STEP, rtol=0, atol=1e-9)


@pytest.mark.parametrize("name", [f"manipulator.{v}" for v in TIME_FUNCTIONS] + [f"{d}.{v}" for d in DRIVES for v in DRIVE_STATE])
def test_time_and_state_outputs_agree(libcosim, ours, name):
    k, values = libcosim[name]
    # The drives' state to one count of their motor encoder (2pi / (50 * 2^17) = 9.6e-7 at the
    # joint): the manipulator's outputs differ between the masters in the last bit (its time),
    # and such a difference makes an encoder count flip one tick earlier or later now and then.
    atol = 1.01 * 2 * np.pi / (50 * 2**17) if name.startswith("drive") else 1e-12
    np.testing.assert_allclose(values, ours[name][k], rtol=1e-9, atol=atol, err_msg=name)


@pytest.mark.parametrize("axis", ["x", "y", "phi"])
def test_libcosim_reports_the_actual_pose_one_step_late(libcosim, ours, axis):
    k, values = libcosim[f"manipulator.{axis}_act"]
    later = k >= 1
    ours_actual = ours[f"manipulator.dev_{axis}"] + ours[f"manipulator.{axis}"]
    # To the effect of one encoder count per joint (see above) on the pose: 2e-5 m (rad).
    np.testing.assert_allclose(values[later], ours_actual[k[later] - 1], rtol=0, atol=2e-5)
    # ... and not on time: the joints move between communication points.
    # (phi barely moves along trajectory I: only x and y tell the step apart at this tolerance.)
    if axis != "phi":
        assert np.abs(values[later] - ours_actual[k[later]]).max() > 2 * 2e-5
