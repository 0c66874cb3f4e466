"""The FMI 2 FMUs in libcosim (Open Simulation Platform, via libcosimpy), compared with fmpy.

libcosim unpacks each FMU into a folder named after its GUID, steps in integer nanoseconds from
t = 0 with a fixed step, and transfers connected outputs to inputs after every step.
"""

import fmpy
import numpy as np
import pytest
from libcosimpy.CosimEnums import CosimVariableType
from libcosimpy.CosimExecution import CosimExecution
from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
from libcosimpy.CosimObserver import CosimObserver
from libcosimpy.CosimSlave import CosimLocalSlave

from conftest import fmu_file

NS = 1_000_000_000
MANIPULATOR = "manipulator-fmi2.fmu"
DRIVE = "drive-fmi2.fmu"
TRAJECTORY_OUTPUTS = ["x", "y", "phi", "delta", "theta1", "theta2", "theta3", "err_xy", "kappa", "gamma"]

log_output_level(CosimLogLevel.WARNING)


class Execution:
    """A libcosim execution with a last-value and a time-series observer."""

    def __init__(self, step: float):
        self.step = step
        self.ex = CosimExecution.from_step_size(step_size=round(step * NS))
        self.last = CosimObserver.create_last_value()
        self.series = CosimObserver.create_time_series()
        self.ex.add_observer(self.last)
        self.ex.add_observer(self.series)
        self.slaves = {}

    def add(self, name: str, instance: str, extracted) -> int:
        index = self.ex.add_local_slave(CosimLocalSlave(fmu_path=str(fmu_file(name)), instance_name=instance))
        assert index >= 0, f"libcosim could not load {name}"
        self.slaves[instance] = (index, extracted(name))
        return index

    def vr(self, instance: str, variable: str) -> int:
        return self.slaves[instance][1].vr(variable)

    def reals(self, instance: str, *variables: str) -> list[float]:
        index = self.slaves[instance][0]
        return list(self.last.last_real_values(index, [self.vr(instance, v) for v in variables]))

    def run_until(self, t: float):
        assert self.ex.simulate_until(target_time=round(t * NS)), "libcosim simulate_until failed"
        assert self.ex.status().current_time == round(t * NS)


def test_libcosim_lists_the_manipulator_variables(extracted):
    run = Execution(0.01)
    index = run.add(MANIPULATOR, "manipulator", extracted)
    listed = {v.name.decode(): v.reference for v in run.ex.slave_variables(index)}
    assert listed == {v.name: v.valueReference for v in extracted(MANIPULATOR).md.modelVariables}


def test_libcosim_steps_the_manipulator_like_fmpy(extracted):
    run = Execution(0.01)
    index = run.add(MANIPULATOR, "manipulator", extracted)
    run.series.start_time_series(index, run.vr("manipulator", "err_xy"), CosimVariableType.REAL)
    run.run_until(5.0)

    reference = fmpy.simulate_fmu(str(fmu_file(MANIPULATOR)), stop_time=5.0, output_interval=0.01, output=TRAJECTORY_OUTPUTS)
    np.testing.assert_allclose(run.reals("manipulator", *TRAJECTORY_OUTPUTS), [reference[-1][n] for n in TRAJECTORY_OUTPUTS], rtol=1e-12)

    times, steps, values = run.series.time_series_real_samples(index, run.vr("manipulator", "err_xy"), from_step=0, sample_count=400)
    assert len(values) >= 100
    np.testing.assert_allclose(np.array(times) / NS, reference["time"][steps], atol=1e-12)
    np.testing.assert_allclose(values, reference["err_xy"][steps], rtol=1e-12)


def test_libcosim_sets_an_initial_value_of_the_drive(extracted):
    run = Execution(1e-3)
    index = run.add(DRIVE, "drive", extracted)
    run.ex.real_initial_value(index, run.vr("drive", "position_ref"), 0.5)
    run.run_until(1.0)
    outputs = ["position_meas", "position", "velocity", "torque"]
    reference = fmpy.simulate_fmu(
        str(fmu_file(DRIVE)), stop_time=1.0, output_interval=1e-3, start_values={"position_ref": 0.5}, output=outputs
    )
    assert run.reals("drive", *outputs) == [reference[-1][n] for n in outputs]


@pytest.mark.parametrize("step", [1e-3, 4e-3])
def test_libcosim_couples_the_manipulator_to_a_drive_like_a_hand_written_master(extracted, new_slave, step):
    # theta1 and its rate drive the first joint; libcosim passes outputs at t_k as inputs for the
    # step from t_k. The same Jacobi scheme written with fmpy must give the same numbers.
    run = Execution(step)
    m = run.add(MANIPULATOR, "manipulator", extracted)
    d = run.add(DRIVE, "drive", extracted)
    run.ex.connect_real_variables(m, run.vr("manipulator", "theta1"), d, run.vr("drive", "position_ref"))
    run.ex.connect_real_variables(m, run.vr("manipulator", "theta1_dot"), d, run.vr("drive", "velocity_ff"))
    # Start the drive where theta1 starts, as a real machine is homed.
    theta1_0 = fmpy.simulate_fmu(str(fmu_file(MANIPULATOR)), stop_time=step, output=["theta1"])["theta1"][0]
    run.ex.real_initial_value(d, run.vr("drive", "initial_position"), theta1_0)
    end = 1.0
    run.run_until(end)

    manipulator, drive = new_slave(MANIPULATOR, "m"), new_slave(DRIVE, "d")
    manipulator.initialize()
    drive.initialize(
        initial_position=theta1_0, position_ref=manipulator.get1("theta1"), velocity_ff=manipulator.get1("theta1_dot")
    )
    # libcosim's clock counts integer nanoseconds: t_k = k * ns / 1e9 and h = t_(k+1) - t_k, not
    # a summed float time (whose last bits, through theta1_dot, flip an encoder count at some
    # tick). With its times, the same numbers bit for bit.
    ns = round(step * 1e9)
    for k in range(round(end / step)):
        theta1, rate = manipulator.get("theta1", "theta1_dot")
        drive.set(position_ref=theta1, velocity_ff=rate)
        t0, t1 = k * ns / 1e9, (k + 1) * ns / 1e9
        manipulator.time = drive.time = t0
        manipulator.step(t1 - t0)
        drive.step(t1 - t0)

    np.testing.assert_array_equal(run.reals("drive", "position", "velocity", "following_error"),
                                  drive.get("position", "velocity", "following_error"))  # fmt: skip
    assert abs(drive.get1("position") - manipulator.get1("theta1")) < 0.05  # the axis really follows
