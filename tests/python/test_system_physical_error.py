"""The system CSV of `prrr demo` against a numpy forward kinematics (reference.py): the
manipulator's physical pose error `dev_phys_*` is the forward kinematics of the drives' true
joint positions `drive1..3.position`, `drive_delta.position` minus the desired pose, to 1e-9 m
and 1e-9 rad, for both methods; and the encoder view `dev_*` is that of `position_meas`, so the
two differ where the drives' encoders do not see the joints exactly.

The Newton of reference.py starts from the desired pose; both converge below 1e-13 in the
residual, far inside the tolerance.
"""

from __future__ import annotations

import csv
import math
import subprocess

import numpy as np
import pytest

from conftest import PRRR, fmu_file
from reference import TABLE_I, forward

METHODS = ["3rrr", "gain"]
DRIVES = ["drive1", "drive2", "drive3", "drive_delta"]
EVERY = 5  # rows checked: every 5th (the run has ~3e4 rows)


@pytest.fixture(scope="module")
def runs(tmp_path_factory) -> dict[str, dict[str, np.ndarray]]:
    if not PRRR.is_file():
        pytest.fail(f"{PRRR} is missing: build it with `scripts/package`", pytrace=False)
    out = tmp_path_factory.mktemp("system csv")
    fmus = fmu_file("manipulator-fmi2.fmu").parent
    done = subprocess.run(
        [str(PRRR), "demo", "--quiet", "--out-dir", str(out), "--fmu-dir", str(fmus)],
        capture_output=True,
        text=True,
        check=False,
    )
    assert done.returncode == 0, done.stdout + done.stderr
    result = {}
    for method in METHODS:
        with (out / f"system_{method}.csv").open() as f:
            rows = list(csv.DictReader(f))
        result[method] = {name: np.array([float(r[name]) for r in rows]) for name in rows[0]}
    return result


def fk_error(run: dict[str, np.ndarray], position: str, k: int) -> np.ndarray:
    theta = [run[f"{d}.{position}"][k] for d in DRIVES[:3]]
    delta = run[f"drive_delta.{position}"][k]
    desired = np.array([run["manipulator.x"][k], run["manipulator.y"][k], run["manipulator.phi"][k]])
    pose = forward(TABLE_I, theta, delta, desired)
    dev = pose - desired
    dev[2] = math.remainder(dev[2], 2.0 * math.pi)
    return dev


@pytest.mark.parametrize("method", METHODS)
def test_the_physical_error_is_the_forward_kinematics_of_the_true_joints(runs, method):
    run = runs[method]
    rows = range(0, len(run["time"]), EVERY)
    worst = np.zeros(3)
    for k in rows:
        dev = fk_error(run, "position", k)
        got = np.array([run[f"manipulator.dev_phys_{a}"][k] for a in ("x", "y", "phi")])
        worst = np.maximum(worst, np.abs(got - dev))
        assert abs(run["manipulator.dev_phys_xy"][k] - math.hypot(dev[0], dev[1])) <= 1e-9
    assert worst[0] <= 1e-9 and worst[1] <= 1e-9 and worst[2] <= 1e-9, worst
    # Not trivially zero: the joints do move off their setpoints.
    assert np.max(run["manipulator.dev_phys_xy"]) > 1e-5


@pytest.mark.parametrize("method", METHODS)
def test_the_encoder_view_is_the_forward_kinematics_of_the_measured_joints(runs, method):
    run = runs[method]
    for k in range(0, len(run["time"]), 10 * EVERY):
        dev = fk_error(run, "position_meas", k)
        got = np.array([run[f"manipulator.dev_{a}"][k] for a in ("x", "y", "phi")])
        np.testing.assert_allclose(got, dev, rtol=0, atol=1e-9)
    # The two views differ by what lies between encoder and joint: here only the quantisation of
    # the motor encoders (2^17 counts behind a 50:1 gear, ~1e-6 rad at the joint, a few 1e-7 m
    # at the platform; no backlash by default).
    difference = np.max(np.abs(run["manipulator.dev_xy"] - run["manipulator.dev_phys_xy"]))
    assert 1e-8 < difference < 1e-5, difference
