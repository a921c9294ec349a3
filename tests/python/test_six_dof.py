"""The default aircraft, the full nonlinear 6-DOF Zagi, through fmpy.

Tolerances come from the convergence of the formation flown by the 6-DOF aircraft, measured
through this interface: after the saturated transient the survivors' deviation from V* decays at
0.057 1/s (2.4e-6 m/s at 600 s, 2.8e-11 m/s at 800 s) and the no-loss errors at 0.038 1/s
(4.2e-6 rad at 500 s, 2.2e-9 rad at 700 s), leaving ~1e-12 at 900 s. 1e-9 is a margin of ~1000,
i.e. the tests still pass if the decay started about two minutes later.
"""

import math

import numpy as np

from conftest import ADAPT_AFTER_LOSS, ADAPT_OFF, post_loss_speed_chain_lose_3, survivors

SIX_DOF = 2
G = 9.80665


def run(sim, **start_values):
    return sim(start_values=start_values, force_kinematic=False)


def test_six_dof_is_the_default(defaults):
    assert defaults["uav_model"] == SIX_DOF


def test_no_loss_errors_vanish(sim):
    r = run(sim, lost_uav=0, adaptation=ADAPT_OFF)
    for i in range(1, 4):
        assert abs(r.final(f"uav[{i}].error_next")) < 1e-9


def test_loss_without_adaptation_settles_at_the_analytic_speed(sim, params):
    r = run(sim, adaptation=ADAPT_OFF)
    expected = post_loss_speed_chain_lose_3(params)
    for i in survivors(3):
        assert abs(r.final(f"uav[{i}].airspeed") - expected) < 1e-9


def test_adaptation_returns_the_survivors_to_v0(sim, params):
    r = run(sim, adaptation=ADAPT_AFTER_LOSS)
    for i in survivors(3):
        assert abs(r.final(f"uav[{i}].airspeed") - params["V0"]) < 1e-9


def test_steady_orbit_radius_and_bank_angle(sim, params):
    """In still air the orbit of radius rho is an invariant set of the guidance with its exact
    course-rate feed-forward (docs/guidance.md), so after 600 s only the decayed transient is left
    (measured 3.9e-9 m): 1e-6 m. The steady turn is the same for every UAV (they fly one pattern at
    one speed, 1e-9 rad). A coordinated turn needs tan(phi) = V^2 / (g rho); the rudderless wing
    flies it with a small sideslip whose side force the bank must also balance, so the roll is
    above that value, by atan(|Y| / L) (measured 2.5e-3 rad, 1.7 %); we bound the side force by
    |C_Y_beta| beta / C_L with |beta| < 0.05 rad: 5.7e-3 rad."""
    r = run(sim, lost_uav=0, adaptation=ADAPT_OFF)
    late = r.time >= 600.0
    rolls = []
    for i in range(1, 5):
        radius = r[f"uav[{i}].radius"][late]
        assert np.max(np.abs(radius - params["rho"])) < 1e-6
        v = r.final(f"uav[{i}].groundspeed")
        coordinated = math.atan(v * v / (G * params["rho"]))
        roll = r.final(f"uav[{i}].roll")
        assert coordinated < roll < coordinated + 5.7e-3, (roll, coordinated)
        rolls.append(roll)
        assert 0.0 < r.final(f"uav[{i}].throttle") <= 1.0
        assert r.final(f"uav[{i}].elevator") != 0.0
    assert max(rolls) - min(rolls) < 1e-9


def test_wind_adds_to_the_air_velocity_along_the_course(sim, params):
    """Ground speed minus airspeed, as a function of the course chi over the last 300 s of a
    no-loss run in a 3 m/s north wind: g - a = w.u - (w x u)^2 / (2 a) - (w x u)^4 / (8 a^3) - ...
    (u the ground direction), so its first harmonic is exactly the wind along the course,
    w_n cos(chi) + w_e sin(chi); the higher terms are harmonics 0, 2 and 4, fitted alongside.
    The airspeed is not constant around an orbit in wind (the phase layer keeps correcting it):
    its variation da modulates the second-order term, which moves the fitted first harmonic by at
    most w^2 / (2 a) * da / a; with the sixth order ((w/a)^6 a ~ 3e-4 m/s) that is the bound. A wind
    of the opposite sign gives -3 and fails."""
    r = sim(start_values={"lost_uav": 0, "wind_north": 3.0}, force_kinematic=False, cache=False)
    late = r.time >= 600.0
    chi, g, a = r["uav[1].course"][late], r["uav[1].groundspeed"][late], r["uav[1].airspeed"][late]
    basis = [np.ones_like(chi)] + [f(k * chi) for k in (1, 2, 3, 4) for f in (np.cos, np.sin)]
    coef = np.linalg.lstsq(np.column_stack(basis), g - a, rcond=None)[0]
    a_min, a_max = float(np.min(a)), float(np.max(a))
    bound = 3.0**2 / (2 * a_min) * (a_max - a_min) / a_min + 3e-4
    assert bound < 1.0, (a_min, a_max)  # far below the 6 m/s between +3 and a reversed wind
    assert abs(coef[1] - 3.0) < bound and abs(coef[2]) < bound, (coef[:3], bound)
