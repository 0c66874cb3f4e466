"""The drive FMUs against independent references written from docs/drives.md:

- the numpy copy of the discrete equations (drive_reference.py) with random parameters and
  inputs (loads, feed-forwards, FMI 2 input derivatives), every output at every step to 1e-12;
- the closed loop's frequency response at a few frequencies against the z-domain transfer
  function of the linearised equations (drive_linear.py);
- a constant load (the integrator removes the error, the torque equals the load), saturation
  and the speed limit with an aggressive step, and the controller's sample-time ticks with the
  one-sample computation delay.
The reference uses the math module's exp, expm1 and floor (tanh from one exp, as the FMU
documents), so it agrees to rounding (1e-12), which the test allows.
"""

import math

import numpy as np
import pytest

from conftest import DRIVE
from drive_linear import expm, response
from drive_reference import LINEAR_AXIS, Reference, trapezoid

STEPS = 600
H = 1e-3


def random_parameters(rng) -> dict:
    """Parameters inside the FMU's stability checks (T_s w_v <= 0.5, T_s k_p <= 0.1, friction
    slope <= 0.5), otherwise random over a decade or more each."""
    ts = float(rng.choice([1e-4, 2.5e-4, 5e-4]))
    dt = float(ts / rng.choice([1, 2, 3, 5]))
    gear = float(10 ** rng.uniform(0, 2))
    rotor = float(10 ** rng.uniform(-6.5, -4.5))
    inertia = float(10 ** rng.uniform(-3, -1))
    j = inertia + gear * gear * rotor
    p = {
        "axis_kind": 0,
        "inertia": inertia,
        "gear_ratio": gear,
        "rotor_inertia": rotor,
        "encoder_counts": int(rng.choice([0, 1024, 131072, 1048576])),
        "counts_per_rev": int(rng.choice([1000, 3600])),
        "viscous_friction": j * 10 ** rng.uniform(-1, 1),
        "coulomb_velocity": 10 ** rng.uniform(-2, -0.5),
        "backlash": rng.choice([0.0, 10 ** rng.uniform(-4, -2)]),
        "speed_limit": 10 ** rng.uniform(0, 1.5),
        "position_gain": rng.uniform(5.0, 0.1 / ts),
        "velocity_bandwidth": rng.uniform(50.0, 0.5 / ts),
        "integral_time": 10 ** rng.uniform(-2.5, -1),
        "sample_time": ts,
        "internal_step": dt,
        "velocity_filter_time": rng.choice([0.0, 10 ** rng.uniform(-4, -2.5)]),
        "current_time_constant": rng.choice([0.0, 10 ** rng.uniform(-4.5, -3)]),
        "initial_position": rng.uniform(-1.0, 1.0),
        "position_modulo": rng.choice([0.0, 2 * math.pi]),
    }
    # A limit the velocity loop reaches on a step of a few tenths of a radian.
    p["effort_limit"] = j * p["velocity_bandwidth"] * min(0.2 * p["position_gain"], p["speed_limit"]) * rng.uniform(0.2, 0.6)
    # Coulomb friction below the limit, and its slope F_c/w_s resolved by the integration step.
    h = ts / math.ceil(ts / dt * (1.0 - 1e-9))
    p["coulomb_friction"] = min(p["effort_limit"] * rng.uniform(0.01, 0.2), 0.4 * j / h * p["coulomb_velocity"])
    ints = ("axis_kind", "encoder_counts", "counts_per_rev")
    return {k: v if k in ints else float(v) for k, v in p.items()}


def close(a: float, b: float) -> bool:
    return abs(a - b) <= 1e-12 * max(1.0, abs(b))


@pytest.mark.parametrize("name", DRIVE)
@pytest.mark.parametrize("seed", range(4))
def test_drive_follows_its_documented_discrete_equations(new_slave, name, seed):
    rng = np.random.default_rng(seed)
    p = random_parameters(rng)
    s = new_slave(name)
    s.initialize(**p)
    ref = Reference(p)
    interpolates = not s.fmu.fmi3
    r, vff, load, tff, aff = p["initial_position"], 0.0, 0.0, 0.0, 0.0
    dr, dvff = (0.0, 0.0), (0.0, 0.0)
    saturated_steps = 0
    counts = set()
    j = ref.J
    for k in range(STEPS):
        if k % 100 == 0:
            r = ref.p["initial_position"] + float(rng.uniform(-0.5, 0.5))
            r = r if p["position_modulo"] == 0.0 else (r + math.pi) % (2 * math.pi) - math.pi
            vff = float(rng.choice([0.0, rng.uniform(-2.0, 2.0)]))
            limit = p["effort_limit"]
            load = float(rng.choice([0.0, limit * rng.uniform(-0.3, 0.3)]))
            tff = float(rng.choice([0.0, load, limit * rng.uniform(-0.3, 0.3)]))
            aff = float(rng.choice([0.0, rng.uniform(-20, 20)]))
        if interpolates and k % 100 >= 50:
            dr = (float(rng.uniform(-3, 3)), float(rng.uniform(-100, 100)))
            dvff = (float(rng.uniform(-50, 50)), 0.0)
            s.set_input_derivatives(["position_ref", "position_ref", "velocity_ff"], [1, 2, 1], [dr[0], dr[1], dvff[0]])
        else:
            dr, dvff = (0.0, 0.0), (0.0, 0.0)
        s.set(position_ref=r, velocity_ff=vff, load_torque=load, torque_ff=tff, acceleration_ff=aff)
        t = s.time
        s.step(H)
        ref.do_step(t, H, r, vff, load, tff, aff, dr, dvff)
        expected = ref.outputs(r)
        got = dict(zip(expected, s.get(*expected)))
        assert s.get1("encoder_count") == ref.count, f"step {k}"
        assert s.get1("saturated") is ref.saturated, f"step {k}"
        saturated_steps += ref.saturated
        counts.add(ref.count)
        diverged = [(key, got[key], v) for key, v in expected.items() if not close(got[key], v)]
        assert not diverged, f"{p}: step {k}: {diverged}"
    # The axis moved: over many counts (its end may be back in the first one by chance).
    assert len(counts) > 10, counts
    # Both regimes met: some steps saturated, and at least a tenth not (seed 1's coarse encoder,
    # 6 mrad a count, keeps its loop saturated for 482 of the 600 steps).
    assert 0 < saturated_steps < 0.9 * STEPS, "both the saturated and the linear regime are met"


#: Linear regime: no Coulomb friction, an encoder of 2^31 counts per motor turn (quantum
#: 6e-11 rad against amplitudes of 1e-3 rad), limits out of reach.
LINEAR = {"coulomb_friction": 0.0, "encoder_counts": 2**31 - 1, "effort_limit": 1e6, "speed_limit": 1e6}


@pytest.mark.parametrize("tc", [1e-4, 0.0])
def test_the_linear_step_map_is_fourth_order_in_the_step(tc):
    """drive_linear's one-step map (the Runge-Kutta step applied to the unit vectors) against
    the exact flow of the linear plant dp/dt = w, J dw/dt = tau - b w, T_c dtau/dt = tau_ref - tau
    (a matrix exponential; without lag tau = tau_ref): a local error of order h^5, so halving
    h divides it by about 32, and the velocity's growth factor is the 4th-order Taylor
    polynomial of exp(-h b / J)."""
    from drive_linear import _step_matrices

    J, b = 0.015, 2.0  # b/J = 133 /s, stiffer than the default's, so the error is above rounding
    if tc > 0.0:
        flow = np.array([[0, 1, 0, 0], [0, -b / J, 1 / J, 0], [0, 0, -1 / tc, 1 / tc], [0, 0, 0, 0.0]])
    else:
        flow = np.array([[0, 1, 0, 0], [0, -b / J, 0, 1 / J], [0, 0, 0, 0], [0, 0, 0, 0.0]])
    errors = []
    for h in [2.5e-4 / 3, 2.5e-4 / 6]:
        phi, gam = _step_matrices(h, J, b, tc)
        exact = expm(flow * h)
        if tc == 0.0:
            exact[2, 2], exact[2, 3] = 0.0, 1.0  # the effort is its reference
        errors.append(np.abs(np.column_stack([phi, gam]) - exact[:3]).max())
        c = h * b / J
        assert phi[1, 1] == pytest.approx(1 - c + c**2 / 2 - c**3 / 6 + c**4 / 24, rel=1e-15)
    assert 0 < errors[1] < errors[0] / 24, errors
    assert errors[0] / 40 < errors[1], errors


@pytest.mark.parametrize("name", DRIVE)
@pytest.mark.parametrize("frequency", [2.0, 10.0, 30.0, 80.0])
def test_closed_loop_frequency_response_is_the_transfer_function(new_slave, name, frequency):
    s = new_slave(name)
    s.initialize(**LINEAR)
    ts = 2.5e-4  # sample_time's start value; one communication step per tick
    amplitude = 1e-3
    n = int(round(0.6 / ts))
    k = np.arange(n)
    r = amplitude * np.sin(2 * math.pi * frequency * ts * k)
    p = np.empty(n)
    for i in range(n):
        s.set(position_ref=float(r[i]))
        s.step(ts)
        p[i] = s.get1("motor_position")
    # p after step i is the state before tick i + 1: p_(i+1) = H(z) r_i. Fit over the last 0.3 s
    # (the transients have decayed by then: the slowest closed-loop pole is at ~20 Hz).
    last = k >= n // 2
    basis = np.column_stack([np.sin(2 * math.pi * frequency * ts * (k + 1)), np.cos(2 * math.pi * frequency * ts * (k + 1))])
    (a, b), *_ = np.linalg.lstsq(basis[last], p[last], rcond=None)
    measured = (a + 1j * b) / amplitude
    expected = response(LINEAR, frequency)[0]
    assert abs(measured - expected) <= 1e-5 * abs(expected), (frequency, measured, expected, abs(expected))


@pytest.mark.parametrize("name", DRIVE)
def test_a_constant_load_is_carried_without_a_steady_error(new_slave, name):
    s = new_slave(name)
    s.initialize(coulomb_friction=0.0)
    load = 2.0  # N.m, against the 25 N.m limit
    q = s.get1("joint_quantum")
    torque, error = [], []
    for _ in range(600):
        s.set(load_torque=load)
        s.step(H)
        torque.append(s.get1("torque"))
        error.append(s.get1("following_error"))
    # The load first pushes the axis back (an error of about load / (K_v k_p)), then the
    # integrator takes over: the error returns to within a count, the torque equals the load.
    assert max(error) > 0.2 * load / (0.015 * 500 * 125), "the load was felt"
    assert all(abs(e) <= q for e in error[-200:]), max(map(abs, error[-200:]))
    assert np.mean(torque[-200:]) == pytest.approx(load, rel=1e-3)


@pytest.mark.parametrize("name", DRIVE)
def test_an_aggressive_step_saturates_and_respects_the_speed_limit(new_slave, name):
    s = new_slave(name)
    s.initialize(speed_limit=8.0, effort_limit=5.0)
    s.set(position_ref=1.0)
    saturated, peak, peak_torque = 0, 0.0, 0.0
    for _ in range(600):
        s.step(H)
        saturated += s.get1("saturated")
        peak = max(peak, abs(s.get1("velocity")))
        peak_torque = max(peak_torque, abs(s.get1("torque")))
    assert saturated > 5 and peak_torque <= 5.0
    # The velocity command is limited; the true velocity overshoots it a little (loop dynamics).
    assert 7.5 < peak < 8.0 * 1.05
    q = s.get1("joint_quantum")
    assert abs(s.get1("position_meas") - 1.0) <= q and abs(s.get1("position") - 1.0) <= 2 * q


@pytest.mark.parametrize("name", DRIVE)
def test_the_controller_ticks_every_sample_and_acts_one_sample_later(new_slave, name):
    s = new_slave(name)
    ts = 2.5e-4
    s.initialize(internal_step=ts / 3, current_time_constant=0.0)
    s.set(position_ref=0.01)
    commands, torques = [], []
    for _ in range(30):
        s.step(ts / 3)
        commands.append(s.get1("torque_command"))
        torques.append(s.get1("torque"))
    # Tick 0 at t = 0 computes a command; the effort follows it from tick 1 on (t = T_s).
    assert commands[0] != 0.0 and torques[:3] == [0.0, 0.0, 0.0]
    assert torques[3] == commands[0]  # no current lag: the effort is the previous command
    # The command changes only at ticks: constant over each group of three integration steps.
    for k in range(0, 30, 3):
        assert commands[k] == commands[k + 1] == commands[k + 2]
    assert len(set(commands[::3])) == 10


@pytest.mark.parametrize("feedforward", [False, True])
def test_delta_follows_a_switch_within_its_error_band(new_slave, feedforward):
    """A 50 mm δ switch at 0.1 m/s, 0.5 m/s² (the manipulator's defaults) with the 8 kg of
    carriage and chain 1 as load, 1 ms communication steps with FMI 2 input derivatives. With
    the load and the acceleration fed forward the error stays within Δδ = 10 µm throughout
    (docs/drives.md); without, the Coulomb breakaway and the load push it beyond."""
    s = new_slave("drive-fmi2.fmu")
    s.initialize(**LINEAR_AXIS)
    mass, length, h = 8.0, 0.05, 1e-3
    total = trapezoid(0.0, length, 0.1, 0.5)[3]
    errors = []
    for k in range(int(round((total + 0.1) / h))):
        r, v, a, _ = trapezoid(k * h, length, 0.1, 0.5)
        s.set(position_ref=r, velocity_ff=v, load_torque=mass * a)
        if feedforward:
            s.set(torque_ff=mass * a, acceleration_ff=a)
        s.set_input_derivatives(["position_ref", "position_ref", "velocity_ff"], [1, 2, 1], [v, a, a])
        s.step(h)
        errors.append(trapezoid((k + 1) * h, length, 0.1, 0.5)[0] - s.get1("position"))
    peak = max(map(abs, errors))
    if feedforward:
        assert peak <= 1e-5, peak
        # 0.1 s after the move: at rest within a fraction of the band (Coulomb friction holds
        # the last micrometre against the integrator), and in position.
        assert abs(errors[-1]) <= 0.3e-5, errors[-1]
        assert s.get1("in_position")
    else:
        assert peak > 1.5e-5, peak
