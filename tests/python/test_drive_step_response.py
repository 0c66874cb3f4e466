"""The drive's Model Exchange run against a step response computed independently of both its
interfaces: the sampled controller of docs/drives.md (`drive_reference.Reference.tick`) with the
plant between ticks propagated *exactly* — the linear plant (Coulomb friction off) over one
sample by the matrix exponential of its augmented system — instead of any integrator.

Plant between ticks, x = (p, w, tau), inputs u = (tau_ref, load) held:
  p' = w,  w' = (tau - load - b w) / J,  tau' = (tau_ref - tau) / T_c.
Over T_s:  [x; u](t + T_s) = expm(T_s [[A, B], [0, 0]]) [x; u](t).

The quantisation, the speed and effort limits and the controller's one-sample delay stay in
(the tick is nonlinear and exact); only the plant's flow is linear. fmpy's CVode integrates the
ME interface at a tight tolerance; the outputs are compared at the communication points just
before the tick there (fmpy's first row at an event time).
"""

import math

import fmpy
import numpy as np
import pytest

from conftest import DRIVE, fmu_file
from drive_linear import expm
from drive_reference import DEFAULTS, Reference, quantum


def flow(p: dict, ts: float) -> np.ndarray:
    """The exact map of (p, w, tau, tau_ref, load) over one sample."""
    j = p["inertia"] + p["gear_ratio"] ** 2 * p["rotor_inertia"]
    b, tc = p["viscous_friction"], p["current_time_constant"]
    m = np.zeros((5, 5))
    m[0, 1] = 1.0
    m[1, 1], m[1, 2], m[1, 4] = -b / j, 1.0 / j, -1.0 / j
    m[2, 2], m[2, 3] = -1.0 / tc, 1.0 / tc
    return expm(ts * m)


def exact_step_response(params: dict, r: float, load: float, ticks: int) -> dict:
    """The outputs just before each tick k = 1..ticks (the last tick's values in force)."""
    p = {**DEFAULTS, **params}
    ref = Reference(params)
    phi = flow(p, ref.ts)
    q = quantum(p)
    rows = {k: [] for k in ("motor_position", "velocity", "torque", "velocity_estimate", "torque_command", "position_meas")}
    for _ in range(ticks):
        ref.tick(r, 0.0, 0.0, 0.0)
        x = phi @ np.array([ref.pos, ref.w, ref.tau, ref.tau_ref, load])
        ref.pos, ref.w, ref.tau = float(x[0]), float(x[1]), float(x[2])
        ref.count = math.floor(ref.pos / q)
        for name, value in [
            ("motor_position", ref.pos), ("velocity", ref.w), ("torque", ref.tau),
            ("velocity_estimate", ref.v_hat), ("torque_command", ref.tau_cmd),
            ("position_meas", ref.tick_count * q),
        ]:  # fmt: skip
            rows[name].append(value)
    return {k: np.array(v) for k, v in rows.items()}


# A setpoint step against a load, linear plant; large enough to saturate the effort at first.
PARAMS = {"coulomb_friction": 0.0}
STEP, LOAD, STOP = 0.5, 0.4, 0.2
# CVode's relative tolerance: at 1e-10 the motor position is off by ~0.2 encoder quanta at
# times, enough to flip a count at some ticks (velocity_estimate then 2.5e-4 of its range off);
# at 1e-12 every tick reads the exact count.
RTOL = 1e-12


@pytest.mark.parametrize("name", DRIVE)
def test_the_me_step_response_is_the_exact_sampled_data_response(name):
    ts = DEFAULTS["sample_time"]
    ticks = round(STOP / ts)
    exact = exact_step_response(PARAMS, STEP, LOAD, ticks)
    me = fmpy.simulate_fmu(
        str(fmu_file(name)), validate=False, fmi_type="ModelExchange", solver="CVode",
        relative_tolerance=RTOL, stop_time=STOP, output_interval=ts,
        start_values=dict(PARAMS, position_ref=STEP, load_torque=LOAD), output=list(exact),
    )  # fmt: skip
    times = np.arange(1, ticks + 1) * ts
    # The first row at each tick time: before that tick's event.
    first = np.searchsorted(me["time"], times - 1e-12, side="left")
    assert np.all(np.abs(me["time"][first] - times) < 1e-12)
    worst = {}
    for output, want in exact.items():
        got = me[output][first]
        span = float(np.ptp(want))
        assert span > 0, output
        worst[output] = float(np.max(np.abs(got - want))) / span
    print(f"{name}: max |ME - exact| / range: " + ", ".join(f"{o} {d:.1e}" for o, d in worst.items()))
    # The effort saturated in the transient, and the axis settled on the step against the load.
    assert np.max(np.abs(exact["torque_command"])) >= DEFAULTS["effort_limit"] - 1e-9
    assert abs(exact["motor_position"][-1] - STEP) < 1e-4
    # Measured: continuous outputs within 1e-11 of their range, the tick-sampled ones equal.
    for output, d in worst.items():
        assert d < 1e-8, (output, d)
