"""The drive FMU through fmpy.simulate_fmu: the default experiment, a setpoint step, resources."""

import math

import fmpy
import numpy as np
import pytest

from conftest import DRIVE, fmu_file

OUTPUTS = ["position", "position_meas", "motor_position", "velocity", "torque", "following_error", "encoder_count"]


def simulate(name, **kwargs):
    return fmpy.simulate_fmu(str(fmu_file(name)), output=OUTPUTS, **kwargs)


@pytest.mark.parametrize("name", DRIVE)
def test_default_experiment_runs_to_its_stop_time_and_stays_at_rest(extracted, name):
    result = fmpy.simulate_fmu(str(fmu_file(name)))
    experiment = extracted(name).default_experiment
    assert result["time"][0] == float(experiment.startTime)
    assert result["time"][-1] == pytest.approx(float(experiment.stopTime))
    # Nothing commands a move and no friction acts at rest: the axis stays exactly where it is.
    for output in ("position", "velocity", "torque"):
        assert np.all(result[output] == 0.0)


@pytest.mark.parametrize("name", DRIVE)
def test_the_outputs_agree_with_each_other_along_a_step(name):
    # (That the step settles is tests/it/drive_physics.rs step_response_settles_within_one_encoder_quantum's.)
    target = 0.5
    result = simulate(name, start_values={"position_ref": target})
    quantum = 2 * math.pi / (50 * 2**17)  # gear_ratio and encoder_counts start values
    assert result[-1]["position"] != 0.0
    # Encoder and following error definitions at every point.
    np.testing.assert_allclose(result["position_meas"], result["encoder_count"] * quantum, rtol=1e-12)
    np.testing.assert_allclose(result["following_error"], target - result["position_meas"], atol=1e-15)
    assert np.all(result["position"] == result["motor_position"])  # backlash 0 by default


@pytest.mark.parametrize("name", DRIVE)
def test_results_do_not_depend_on_the_output_interval(name):
    # With held inputs the internal grid makes the state independent of the communication step.
    fine = simulate(name, start_values={"position_ref": 0.5}, output_interval=0.001)
    coarse = simulate(name, start_values={"position_ref": 0.5}, output_interval=0.025)
    index = np.searchsorted(fine["time"], coarse["time"] - 1e-9)
    np.testing.assert_allclose(fine["time"][index], coarse["time"], atol=1e-9)
    for output in OUTPUTS:
        np.testing.assert_array_equal(fine[output][index], coarse[output], err_msg=output)


@pytest.mark.parametrize("name", DRIVE)
def test_resources_are_found_in_a_folder_with_a_space(new_slave, name):
    slave = new_slave(name, logging_on=True)  # extracted under "unzipped fmus…"
    assert " " in str(slave.fmu.unzip_dir)
    slave.initialize()
    assert not [m for m in slave.messages() if "not readable" in m], slave.log
