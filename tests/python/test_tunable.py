"""Tunable parameters changed between steps (after initialization) change what the formation
does, as documented; fixed ones are refused then. Kinematic aircraft, no loss.

The expected values are the model's equilibria: the cruise speed is V0 at the pattern (the speed
law's offset), the altitude settles at altitude_cmd with the climb limited to 2.5 m/s, and the
adaptation law moves the agents' copies only while it runs.
"""

import math

import pytest

from conftest import ADAPT_ALWAYS, ADAPT_OFF

H = 0.1


def test_v0_changed_mid_run_moves_the_cruise_speed(make_instance):
    inst = make_instance().setup({"lost_uav": 0, "adaptation": ADAPT_OFF})
    inst.step(H, 6000)  # 600 s: near the pattern at 12 m/s
    inst.set("V0", 13.0)
    inst.step(H, 1000)
    # Every UAV speeds up by the same 1 m/s, so the shifts and interactions are kept, and each
    # follows the new offset with the airspeed lag of 1 s (exp(-100) left). What remains is the
    # speed law's correction v_f (2/pi) k_theta |xt| of the still-decaying errors: below 1e-5 rad
    # at 700 s (the 4-chain's slowest rate 0.037 1/s from ~1e-3 at 400 s), i.e. 6e-5 m/s: 1e-4.
    for i in range(1, 5):
        assert abs(inst.get(f"uav[{i}].airspeed") - 13.0) < 1e-4, i


def test_altitude_cmd_changed_mid_run_climbs_at_the_limit(make_instance):
    inst = make_instance().setup({"lost_uav": 0})
    inst.step(H, 100)
    h0 = inst.get("uav[1].altitude")
    inst.set("altitude_cmd", 150.0)
    inst.step(H, 100)  # 10 s at the 2.5 m/s climb limit (the first-order law asks for 25 m/s)
    assert inst.get("uav[1].altitude") - h0 == pytest.approx(25.0, abs=1e-9)
    inst.step(H, 900)
    # 50 m need 20 s at the limit, then the first-order approach (0.5 1/s) leaves exp(-0.5 * 60).
    assert abs(inst.get("uav[1].altitude") - 150.0) < 1e-9


def test_adaptation_switched_on_mid_run_starts_moving_the_copies(make_instance):
    inst = make_instance().setup({"lost_uav": 0, "adaptation": ADAPT_OFF})
    inst.step(H, 500)
    before = inst.get("uav[1].desired_next")
    inst.step(H, 10)
    assert inst.get("uav[1].desired_next") == before, "off: the copies stay at the pattern"
    inst.set("adaptation", ADAPT_ALWAYS)
    inst.step(H, 10)
    assert inst.get("uav[1].desired_next") != before, "always: they follow the measured shifts"


def test_k_theta_changed_mid_run_changes_the_decay(make_instance):
    """The errors decay at a rate proportional to k_theta (sigma = v_f (2/pi) k_theta / rho near
    the pattern): halving it mid-run slows the decay of the same state."""
    fast = make_instance().setup({"lost_uav": 0, "adaptation": ADAPT_OFF})
    slow = make_instance().setup({"lost_uav": 0, "adaptation": ADAPT_OFF})
    for inst in (fast, slow):
        inst.step(H, 2000)
    slow.set("k_theta", 2.5)
    for inst in (fast, slow):
        inst.step(H, 1000)
    # The 4-chain's slowest mode has the rate sigma * 2 (1 - cos(pi/4)); halving k_theta halves
    # sigma, so after 100 s the errors differ by exp(0.5 sigma 0.586 100) = 6.46 (linear regime:
    # ~4e-3 rad at 200 s). 10 % covers the aircraft's lags (2 %) and the faster modes' remainder.
    sigma = 2.0 * (2.0 / math.pi) * 5.0 / 100.0
    predicted = math.exp(0.5 * sigma * 2.0 * (1.0 - math.cos(math.pi / 4)) * 100.0)
    ratio = abs(slow.get("uav[1].error_next")) / abs(fast.get("uav[1].error_next"))
    assert abs(ratio / predicted - 1.0) < 0.1, (ratio, predicted)


def test_fixed_parameters_are_refused_after_initialization(make_instance):
    inst = make_instance().setup({"lost_uav": 0})
    for name, value in (("rho", 50.0), ("topology", 2), ("lost_uav", 1), ("step_size", 0.02)):
        with pytest.raises(Exception):
            inst.set(name, value)
        assert f"{name} is a fixed parameter: it can only be set before fmi2ExitInitializationMode" in inst.log_text()
