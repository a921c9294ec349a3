"""The default aircraft, the full nonlinear 6-DOF Zagi (issue 3), through fmpy.

Tolerances are the acceptance criteria of the 6-DOF formation (0.05 m/s, 1e-2 rad, 2 % of rho):
unlike the kinematic model, the 6-DOF airframe, its autopilot and the sideslip of a rudderless
wing in a turn couple into the phase layer, so the model-level test of exact convergence is in
fmu_src/uav_formation/src/model/six_dof_tests.rs and here the interface criteria are checked.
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


def test_no_loss_errors_fall_below_1e_2(sim):
    r = run(sim, lost_uav=0, adaptation=ADAPT_OFF)
    for i in range(1, 4):
        assert abs(r.final(f"uav[{i}].error_next")) < 1e-2


def test_loss_without_adaptation_settles_at_the_analytic_speed(sim, params):
    r = run(sim, adaptation=ADAPT_OFF)
    expected = post_loss_speed_chain_lose_3(params)
    for i in survivors(3):
        assert abs(r.final(f"uav[{i}].airspeed") - expected) < 0.05


def test_adaptation_returns_the_survivors_to_v0(sim, params):
    r = run(sim, adaptation=ADAPT_AFTER_LOSS)
    for i in survivors(3):
        assert abs(r.final(f"uav[{i}].airspeed") - params["V0"]) < 0.05


def test_steady_orbit_radius_and_bank_angle(sim, params):
    """On the orbit the lift balances weight and centripetal force: tan(phi) = V^2 / (g rho) when
    the side force is negligible (C_Y_beta beta is small next to C_L); allow 10 % for it."""
    r = run(sim, lost_uav=0, adaptation=ADAPT_OFF)
    late = r.time >= 600.0
    for i in range(1, 5):
        radius = r[f"uav[{i}].radius"][late]
        assert np.max(np.abs(radius - params["rho"])) < 0.02 * params["rho"]
        v = r.final(f"uav[{i}].groundspeed")
        expected_roll = math.atan(v * v / (G * params["rho"]))
        assert abs(r.final(f"uav[{i}].roll") - expected_roll) < 0.1 * expected_roll
        assert 0.0 < r.final(f"uav[{i}].throttle") <= 1.0
        assert r.final(f"uav[{i}].elevator") != 0.0


def test_wind_separates_airspeed_from_groundspeed(sim, params):
    r = sim(start_values={"lost_uav": 0, "wind_north": 3.0}, stop_time=120.0, force_kinematic=False, cache=False)
    air, ground = r["uav[1].airspeed"], r["uav[1].groundspeed"]
    assert np.all(np.isfinite(air)) and np.max(np.abs(ground - air)) > 1.0
    # Ground velocity = air velocity + wind, so horizontally |Vg - Va_h| <= |wind| = 3 m/s. The
    # airspeed output is the 3-D air-relative speed: a climb rate w adds Va - Va_h ~ w^2 / (2 Va),
    # so the bound is checked once the climb has settled (|w| < 0.01 m/s: below 5e-6 m/s).
    climb = (r["uav[1].altitude"][-1] - r["uav[1].altitude"][-2]) / (r.time[-1] - r.time[-2])
    assert abs(climb) < 0.01
    assert abs(ground[-1] - air[-1]) <= 3.0 + 5e-6
