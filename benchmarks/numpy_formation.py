"""The kinematic formation in vectorized NumPy: what a researcher would write instead of using the
FMU, and the yardstick of benchmarks/performance.py.

The same equations as UavFormation with `uav_model = kinematic` (docs/model.md, docs/guidance.md):
per UAV the orbit angle and distance about the target, the chain's phase shifts and errors
against each agent's desired copies, the speed command, the orbit vector field with the wind
triangle and its heading-rate feed-forward, and the kinematic aircraft (first-order airspeed and
altitude, bank-limited heading), integrated with classical RK4 at the FMU's internal step. All of
it as whole-array operations over the UAVs, one array per quantity. Parameters and initial
conditions are read from the FMU's start values, so both start from the same point;
`performance.py --check` runs both and prints how far apart they end.

Scope: the chain topology, no loss (so no adaptation: the default `after_loss` never switches on),
the target standing at the origin with optional wind and target velocity inputs held constant.
"""

from __future__ import annotations

import math

import numpy as np
from fmpy import read_model_description

GRAVITY = 9.80665
ORBITABLE_FRACTION = 0.99
# The kinematic aircraft's response constants (fmu_src/uav_formation/src/model/aircraft/kinematic.rs).
B_AIRSPEED, B_HEADING, B_ALTITUDE, MAX_CLIMB, MAX_ROLL = 1.0, 1.0, 0.5, 2.5, math.radians(45.0)


def wrap(a):
    """Into (-pi, pi]."""
    r = np.mod(a, 2 * np.pi)
    return np.where(r > np.pi, r - 2 * np.pi, r)


def wrap2pi(a):
    return np.mod(a, 2 * np.pi)


class NumpyFormation:
    def __init__(self, fmu: str, wind=(0.0, 0.0, 0.0), target_velocity=(0.0, 0.0)):
        md = read_model_description(fmu)
        start = {v.name: v.start for v in md.modelVariables if v.start is not None}
        n = sum(1 for v in md.modelVariables if v.name.endswith(".north0"))
        get = lambda name: float(start[name])  # noqa: E731
        self.n = n
        self.v0, self.rho, self.v_f, self.k_theta = get("V0"), get("rho"), get("v_f"), get("k_theta")
        self.k_orbit, self.lam = get("k_orbit"), float(np.sign(get("orbit_direction")))
        self.v_min, self.v_max, self.h_c, self.h = get("V_min"), get("V_max"), get("altitude_cmd"), get("step_size")
        pattern = np.array([get(f"D[{i}]") for i in range(1, n + 1)])
        self.x = np.array([
            [get(f"uav[{i}].north0") for i in range(1, n + 1)],
            [get(f"uav[{i}].east0") for i in range(1, n + 1)],
            [get(f"uav[{i}].altitude0") for i in range(1, n + 1)],
            np.full(n, self.v0),
            [get(f"uav[{i}].course0") for i in range(1, n + 1)],
            pattern,  # dn_i = D_i
            np.concatenate([[0.0], pattern[:-1]]),  # dp_i = D_(i-1); agent 1 has no predecessor
        ])
        self.wind = np.array(wind, dtype=float)
        self.vt = np.array(target_velocity, dtype=float)
        self.has_next = np.arange(n) < n - 1
        self.has_prev = np.arange(n) > 0
        self.succ = np.minimum(np.arange(n) + 1, n - 1)
        self.pred = np.maximum(np.arange(n) - 1, 0)

    def derivative(self, x):
        north, east, alt, v, chi, dn, dp = x
        lam, rho = self.lam, self.rho
        phi = np.arctan2(east, north)
        d = np.hypot(north, east)
        # Phase layer (paper eq. 1-3): errors to the successor and from the predecessor.
        en = np.where(self.has_next, wrap(wrap2pi(lam * (phi[self.succ] - phi)) - dn), 0.0)
        ep = np.where(self.has_prev, wrap(wrap2pi(lam * (phi - phi[self.pred])) - dp), 0.0)
        v_c = np.clip(self.v0 + self.v_f * (2 / np.pi) * np.arctan(self.k_theta * (en - ep)), self.v_min, self.v_max)
        # Vector field and wind triangle (docs/guidance.md).
        chi_rel = phi + lam * (np.pi / 2 + np.arctan(self.k_orbit * (d - rho) / rho))
        cu, su = np.cos(chi_rel), np.sin(chi_rel)
        raw = self.vt - self.wind[:2]
        norm = math.hypot(*raw)
        limit = ORBITABLE_FRACTION * v
        scale = np.where(norm > limit, limit / max(norm, 1e-300), 1.0)
        a_n, a_e = scale * raw[0], scale * raw[1]
        b = a_n * cu + a_e * su
        b_perp = cu * a_e - su * a_n
        r = np.sqrt(np.maximum((v - b_perp) * (v + b_perp), 0.0))
        s = r - b
        heading_gain = np.where(r > 0, s / np.where(r > 0, r, 1.0), 1.0)
        per_airspeed = np.where((norm > limit) | (r * v <= 0), 0.0, -b_perp / np.where(r * v > 0, r * v, 1.0))
        psi_c = chi_rel + np.arctan2(b_perp, r)
        # Kinematic aircraft (Beard & McLain ch. 9).
        v_dot = B_AIRSPEED * (v_c - v)
        turn_limit = GRAVITY * math.tan(MAX_ROLL) / np.maximum(v, 1.0)
        chi_dot = np.clip(B_HEADING * wrap(psi_c - chi) + lam * s / rho * heading_gain + per_airspeed * v_dot,
                          -turn_limit, turn_limit)
        h_dot = np.clip(B_ALTITUDE * (self.h_c - alt), -MAX_CLIMB, MAX_CLIMB) - self.wind[2]
        zero = np.zeros_like(v)
        return np.array([v * np.cos(chi) + self.wind[0], v * np.sin(chi) + self.wind[1], h_dot, v_dot, chi_dot,
                         zero, zero])

    def rk4_step(self):
        h, x, f = self.h, self.x, self.derivative
        k1 = f(x)
        k2 = f(x + 0.5 * h * k1)
        k3 = f(x + 0.5 * h * k2)
        k4 = f(x + h * k3)
        self.x = x + h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4)

    def advance(self, steps: int):
        for _ in range(steps):
            self.rk4_step()
