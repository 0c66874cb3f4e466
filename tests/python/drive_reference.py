"""A numpy copy of the drive's documented discrete equations (docs/drives.md), written from the
documentation, for the tests that compare the FMU with it.

Per controller tick k at t_k = t0 + k T_s (inputs r, v_ff extrapolated with their derivatives):
  c         = encoder count now;  v_raw = (c - c_prev) q / T_s;  c_prev = c
  v_hat    += alpha (v_raw - v_hat)                     alpha = 1 - exp(-T_s / T_f)
  w_cmd     = clamp(k_p wrap(r - c q) + v_ff, +-v_max)
  e_w       = w_cmd - v_hat;  u = K_v (e_w + I / T_i) + tau_ff + J a_ff    K_v = J w_v
  saturated = |u| > tau_max
  I        += e_w T_s unless saturated and e_w u >= 0
  tau_ref   = tau_cmd (the previous tick's command);  tau_cmd = clamp(u, +-tau_max)
  tau       = tau_ref at the tick when T_c = 0 (no current lag)
Per integration step h = T_s / M, M = ceil(T_s / internal_step), the classic 4th-order
Runge-Kutta step of (p, w) with a(w, tau) = (tau - load - b w - F_c tanh(w / w_s)) / J and tau
from the current loop's exact solution tau(s) = tau0 + (1 - exp(-s / T_c)) (tau_ref - tau0):
  tau_mid = tau(h/2), tau_end = tau(h)                  (both tau_ref when T_c = 0)
  a1 = a(w, tau0);  w2 = w + h/2 a1;  a2 = a(w2, tau_mid);  w3 = w + h/2 a2
  a3 = a(w3, tau_mid);  w4 = w + h a3;  a4 = a(w4, tau_end)
  p += h/6 (w + 2 (w2 + w3) + w4);  w += h/6 (a1 + 2 (a2 + a3) + a4);  tau = tau_end
  count = floor(p / q);  joint dragged by p beyond backlash / 2.
J = inertia + gear_ratio^2 rotor_inertia, q = 2 pi / (gear_ratio encoder_counts).
"""

from __future__ import annotations

import math


def wrap(error: float, modulo: float) -> float:
    if modulo > 0.0 and not (-0.5 * modulo < error <= 0.5 * modulo):
        return error - modulo * math.ceil(error / modulo - 0.5)
    return error


def lag(step: float, time_constant: float) -> float:
    return -math.expm1(-step / time_constant) if time_constant > 0.0 else 1.0


def tanh(x: float) -> float:
    """tanh from one exp, (1 - e)/(1 + e) with e = exp(-2|x|), the sign restored; +-1 from
    |x| = 19 on (where e vanishes against 1): the formula the drive documents."""
    if abs(x) >= 19.0:
        return math.copysign(1.0, x)
    e = math.exp(-2.0 * abs(x))
    return math.copysign((1.0 - e) / (1.0 + e), x)


def quantum(p: dict) -> float:
    counts = p.get("encoder_counts", 131072)
    if counts == 0:
        if p.get("axis_kind", 0) == 0:
            return 2.0 * math.pi / p.get("counts_per_rev", 3600)
        return 1.0 / p.get("counts_per_metre", 100000)
    return 2.0 * math.pi / (p.get("gear_ratio", 50.0) * counts)


DEFAULTS = {
    "inertia": 0.005,
    "rotor_inertia": 4e-6,
    "gear_ratio": 50.0,
    "viscous_friction": 0.01,
    "coulomb_friction": 0.2,
    "coulomb_velocity": 0.01,
    "backlash": 0.0,
    "effort_limit": 25.0,
    "speed_limit": 10.0,
    "position_gain": 125.0,
    "velocity_bandwidth": 500.0,
    "integral_time": 8e-3,
    "sample_time": 2.5e-4,
    "internal_step": 1e-4,
    "velocity_filter_time": 2.5e-4,
    "current_time_constant": 1e-4,
    "initial_position": 0.0,
    "position_modulo": 0.0,
}


#: The prismatic axis's parameters: a copy of `prrr_model_drive::LINEAR_AXIS` (docs/drives.md).
LINEAR_AXIS = {
    "axis_kind": 1,
    "inertia": 0.5,
    "gear_ratio": 2.0 * math.pi / 0.01,
    "rotor_inertia": 6.6e-6,
    "viscous_friction": 20.0,
    "coulomb_friction": 5.0,
    "coulomb_velocity": 2e-3,
    "effort_limit": 500.0,
    "speed_limit": 1.0,
}


def trapezoid(t: float, length: float, speed: float, accel: float):
    """(position, rate, acceleration, duration) of a rest-to-rest trapezoidal move."""
    ta, v = speed / accel, speed
    if length < v * ta:
        ta = math.sqrt(length / accel)
        v = accel * ta
    tc = (length - v * ta) / v
    total = 2 * ta + tc
    t = min(max(t, 0.0), total)
    if t < ta:
        return 0.5 * accel * t * t, accel * t, accel, total
    if t < ta + tc:
        return 0.5 * accel * ta * ta + v * (t - ta), v, 0.0, total
    r = total - t
    return length - 0.5 * accel * r * r, accel * r, -accel, total


class Reference:
    def __init__(self, params: dict):
        p = {**DEFAULTS, **params}
        self.p = p
        self.J = p["inertia"] + p["gear_ratio"] ** 2 * p["rotor_inertia"]
        self.q = quantum(p)
        self.ts = p["sample_time"]
        self.m = max(1, math.ceil(self.ts / p["internal_step"] * (1.0 - 1e-9)))
        self.h = self.ts / self.m
        self.alpha = lag(self.ts, p["velocity_filter_time"])
        self.beta = lag(self.h, p["current_time_constant"])
        self.beta_half = lag(0.5 * self.h, p["current_time_constant"])
        self.pos = self.joint = p["initial_position"]
        self.w = self.integral = self.tau = self.tau_ref = self.tau_cmd = self.v_hat = 0.0
        self.saturated = False
        self.count = math.floor(self.pos / self.q)
        self.tick_count = self.count
        self.n = 0

    def tick(self, r: float, vff: float, tff: float, aff: float):
        p = self.p
        # Products with the reciprocals, as the FMU computes them (the same rounding).
        raw = (self.count - self.tick_count) * self.q * (1.0 / self.ts)
        self.tick_count = self.count
        self.v_hat += self.alpha * (raw - self.v_hat)
        w_cmd = p["position_gain"] * wrap(r - self.count * self.q, p["position_modulo"]) + vff
        w_cmd = min(max(w_cmd, -p["speed_limit"]), p["speed_limit"])
        e_w = w_cmd - self.v_hat
        kv = self.J * p["velocity_bandwidth"]
        u = kv * (e_w + self.integral * (1.0 / p["integral_time"])) + tff + self.J * aff
        self.saturated = abs(u) > p["effort_limit"]
        if not self.saturated or e_w * u < 0.0:
            self.integral += e_w * self.ts
        self.tau_ref = self.tau_cmd
        self.tau_cmd = min(max(u, -p["effort_limit"]), p["effort_limit"])

    def acceleration(self, w: float, tau: float, load: float) -> float:
        p = self.p
        friction = p["viscous_friction"] * w + p["coulomb_friction"] * tanh(w * (1.0 / p["coulomb_velocity"]))
        return (tau - load - friction) * (1.0 / self.J)

    def substep(self, load: float):
        p = self.p
        h, w0, tau0 = self.h, self.w, self.tau
        gap = self.tau_ref - tau0
        tau_mid, tau_end = tau0 + self.beta_half * gap, tau0 + self.beta * gap
        a1 = self.acceleration(w0, tau0, load)
        w2 = w0 + 0.5 * h * a1
        a2 = self.acceleration(w2, tau_mid, load)
        w3 = w0 + 0.5 * h * a2
        a3 = self.acceleration(w3, tau_mid, load)
        w4 = w0 + h * a3
        a4 = self.acceleration(w4, tau_end, load)
        self.pos += h / 6.0 * (w0 + 2.0 * (w2 + w3) + w4)
        self.w = w0 + h / 6.0 * (a1 + 2.0 * (a2 + a3) + a4)
        self.tau = tau_end
        self.count = math.floor(self.pos / self.q)
        half = 0.5 * p["backlash"]
        if self.pos - self.joint > half:
            self.joint = self.pos - half
        elif self.pos - self.joint < -half:
            self.joint = self.pos + half

    def do_step(self, t: float, step: float, r: float, vff: float = 0.0, load: float = 0.0,
                tff: float = 0.0, aff: float = 0.0, dr=(0.0, 0.0), dvff=(0.0, 0.0)):
        """One communication step from t (the start time is 0)."""
        target = math.floor((t + step) / self.h + 1e-6)
        while self.n < target:
            if self.n % self.m == 0:
                tau = (self.n // self.m) * self.ts - t
                self.tick(r + tau * (dr[0] + 0.5 * tau * dr[1]), vff + tau * (dvff[0] + 0.5 * tau * dvff[1]), tff, aff)
                if self.p["current_time_constant"] == 0.0:
                    self.tau = self.tau_ref  # an ideal current loop: the new reference at once
            self.substep(load)
            self.n += 1

    def outputs(self, r: float) -> dict:
        measured = self.count * self.q
        return {
            "position": self.joint,
            "motor_position": self.pos,
            "velocity": self.w,
            "velocity_estimate": self.v_hat,
            "torque": self.tau,
            "torque_command": self.tau_cmd,
            "position_meas": measured,
            "following_error": wrap(r - measured, self.p["position_modulo"]),
        }
