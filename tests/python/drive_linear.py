"""The drive's documented discrete equations (docs/drives.md) linearised (no Coulomb friction,
quantisation, limits or backlash) as a state-space system sampled at the controller's ticks:
transfer functions H(z) = C (zI - A)^-1 B, loop margins and bandwidths.

State s_k just before tick k: plant (p, w, tau), controller (p_prev, v_hat, I, tau_ref, tau_cmd).
The plant's M integration steps per sample with tau_ref held give x' = Phi^M x + G tau_ref.
"""

from __future__ import annotations

import math

import numpy as np

from drive_reference import DEFAULTS, lag


def _plant(p: dict):
    J = p["inertia"] + p["gear_ratio"] ** 2 * p["rotor_inertia"]
    ts = p["sample_time"]
    m = max(1, math.ceil(ts / p["internal_step"] * (1.0 - 1e-9)))
    h = ts / m
    beta = lag(h, p["current_time_constant"])
    b = p["viscous_friction"]
    # One integration step of x = (p, w, tau) with input tau_ref (semi-implicit Euler, exact lag).
    phi = np.array([
        [1.0, h * (1 - h * b / J), h * h / J * (1 - beta)],
        [0.0, 1 - h * b / J, h / J * (1 - beta)],
        [0.0, 0.0, 1 - beta],
    ])
    gam = np.array([h * h / J * beta, h / J * beta, beta])
    big_phi = np.linalg.matrix_power(phi, m)
    big_gam = sum(np.linalg.matrix_power(phi, i) @ gam for i in range(m))
    return J, ts, big_phi, big_gam


def system(params: dict, broken: bool = False):
    """(A, B, C): input r_k, output p (broken=False); or with the loop broken at the effort
    command, input d_k (tau_cmd = d) and output the controller's u (broken=True)."""
    p = {**DEFAULTS, **params}
    J, ts, big_phi, big_gam = _plant(p)
    alpha = lag(ts, p["velocity_filter_time"])
    kp, kv, ti = p["position_gain"], J * p["velocity_bandwidth"], p["integral_time"]
    n = 8
    A = np.zeros((n, n))
    B = np.zeros(n)
    # Controller at the tick, in terms of s = (p, w, tau, p_prev, v_hat, I, tau_ref, tau_cmd).
    # v_hat' = (1 - alpha) v_hat + alpha (p - p_prev) / ts
    v_hat = np.array([alpha / ts, 0, 0, -alpha / ts, 1 - alpha, 0, 0, 0])
    e_w = -kp * np.eye(n)[0] - v_hat  # plus kp r
    u = kv * (e_w + np.eye(n)[5] / ti)
    u_r = kv * kp
    rows = {}
    rows[3] = np.eye(n)[0]
    rows[4] = v_hat
    rows[5] = np.eye(n)[5] + ts * e_w
    rows[6] = np.eye(n)[7]  # tau_ref' = tau_cmd
    rows[7] = np.zeros(n) if broken else u
    inputs = {3: 0.0, 4: 0.0, 5: ts * kp, 6: 0.0, 7: 1.0 if broken else u_r}
    for i, row in rows.items():
        A[i] = row
        B[i] = inputs[i] if (broken or i != 7) else u_r
    if broken:
        B[5] = 0.0  # r = 0 when the loop is broken
        B[7] = 1.0
    # The plant over the sample with tau_ref' (row 6 of the new state) held.
    for i in range(3):
        A[i, :3] = big_phi[i]
        A[i] += big_gam[i] * rows[6]
        B[i] = 0.0
    C = u if broken else np.eye(n)[0]
    D = 0.0
    return A, B, C, D, ts


def response(params: dict, f: np.ndarray | float, broken: bool = False) -> np.ndarray:
    A, B, C, D, ts = system(params, broken)
    z = np.exp(1j * 2 * math.pi * np.atleast_1d(f) * ts)
    return np.array([C @ np.linalg.solve(zz * np.eye(len(B)) - A, B) + D for zz in z])


def margins(params: dict):
    """Crossover frequency [Hz], phase margin [deg] and gain margin [dB] of the loop broken at
    the effort command (L = -u/d), and the -3 dB bandwidth [Hz] of the position loop r -> p."""
    p = {**DEFAULTS, **params}
    nyquist = 0.5 / p["sample_time"]
    f = np.logspace(-1, math.log10(nyquist * 0.999), 20000)
    L = -response(p, f, broken=True)
    mag = np.abs(L)
    k = np.nonzero(mag < 1.0)[0][0]
    phase = np.degrees(np.angle(L[k]))
    pm = 180.0 + phase if phase < 0 else phase - 180.0
    # Gain margin where L crosses the negative real axis above the crossover (below it, the
    # loop's three integrators hold the phase under -180 deg: a conditionally stable loop).
    crossings = [i for i in range(k, len(f) - 1)
                 if L[i].imag * L[i + 1].imag <= 0 and L[i].real < 0]
    gm = -20 * math.log10(mag[crossings[0]]) if crossings else math.inf
    T = np.abs(response(p, f))
    bw = f[np.nonzero(T < 1 / math.sqrt(2))[0][0]]
    return f[k], pm, gm, bw
