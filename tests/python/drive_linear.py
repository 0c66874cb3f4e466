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


def expm(m: np.ndarray) -> np.ndarray:
    """exp(m) by scaling and squaring of its Taylor series (numpy has none): m scaled below a
    norm of 1/2, 30 terms (truncation below 1e-30 relative), squared back."""
    norm = np.linalg.norm(m, 1)
    s = max(0, math.ceil(math.log2(norm / 0.5))) if norm > 0.5 else 0
    a = m / 2.0**s
    term = np.eye(len(m))
    total = term.copy()
    for k in range(1, 30):
        term = term @ a / k
        total = total + term
    for _ in range(s):
        total = total @ total
    return total


def _rk4_step(x: np.ndarray, tau_ref: float, h: float, J: float, b: float, tc: float) -> np.ndarray:
    """One integration step of the linearised plant x = (p, w, tau): the classic 4th-order
    Runge-Kutta step of dp/dt = w, dw/dt = (tau - b w) / J with tau at its stages from the current
    loop's exact solution tau(s) = tau_ref + (tau0 - tau_ref) exp(-s / T_c) at s = 0, h/2, h.
    Without lag (T_c = 0) tau = tau_ref at every stage: the effort jumps to its reference at the
    tick, and after the sample's first step tau0 = tau_ref already."""
    p0, w0, tau0 = x
    if tc > 0.0:
        tau1 = tau0
        tau_mid = tau_ref + (tau0 - tau_ref) * math.exp(-0.5 * h / tc)
        tau_end = tau_ref + (tau0 - tau_ref) * math.exp(-h / tc)
    else:
        tau1 = tau_mid = tau_end = tau_ref

    def a(w, tau):
        return (tau - b * w) / J

    k1 = (w0, a(w0, tau1))
    k2 = (w0 + 0.5 * h * k1[1], a(w0 + 0.5 * h * k1[1], tau_mid))
    k3 = (w0 + 0.5 * h * k2[1], a(w0 + 0.5 * h * k2[1], tau_mid))
    k4 = (w0 + h * k3[1], a(w0 + h * k3[1], tau_end))
    return np.array([
        p0 + h / 6 * (k1[0] + 2 * k2[0] + 2 * k3[0] + k4[0]),
        w0 + h / 6 * (k1[1] + 2 * k2[1] + 2 * k3[1] + k4[1]),
        tau_end,
    ])


def _step_matrices(h: float, J: float, b: float, tc: float):
    """(Phi, Gamma) of the step map x' = Phi x + Gamma tau_ref: the step is linear in (x, tau_ref),
    so Phi's columns are the steps of the unit states with tau_ref = 0 and Gamma is the step of
    x = 0 with tau_ref = 1. In closed form, with c = h b / J, e1 = exp(-h / (2 T_c)), e2 = e1^2,
    P(c) = 1 - c + c^2/2 - c^3/6 + c^4/24 (the scheme's growth factor of w):
    Phi[1, 1] = P(c), Phi[0, 1] = h (1 - c/2 + c^2/6 - c^3/24), Phi[2, 2] = e2 (1 without lag)."""
    phi = np.column_stack([_rk4_step(e, 0.0, h, J, b, tc) for e in np.eye(3)])
    gam = _rk4_step(np.zeros(3), 1.0, h, J, b, tc)
    return phi, gam


def _plant(p: dict):
    J = p["inertia"] + p["gear_ratio"] ** 2 * p["rotor_inertia"]
    ts = p["sample_time"]
    m = max(1, math.ceil(ts / p["internal_step"] * (1.0 - 1e-9)))
    h = ts / m
    b = p["viscous_friction"]
    phi, gam = _step_matrices(h, J, b, p["current_time_constant"])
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
