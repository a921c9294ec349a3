"""Parameters change the result as model.md says (kinematic model, DefaultExperiment grid).

Equilibrium speeds are checked against the general analytic result: at a stationary pattern all
alive UAVs share one interaction x* = sum over current links of (dp_head - dn_tail) / N_alive and
fly V* = V0 + v_f (2/pi) atan(k_theta x*). Tolerance 0.01 m/s as in test_experiment.py.
"""

import math

import numpy as np
import pytest

from conftest import (
    ADAPT_AFTER_LOSS,
    ADAPT_ALWAYS,
    ADAPT_OFF,
    N_UAVS,
    RING,
    SIGMOID_ATAN,
    SIGMOID_TANH,
    equilibrium_interaction,
    np_wrap,
    np_wrap2pi,
    speed_law,
    survivors,
)

SPEED_TOL = 0.01  # m/s, the acceptance tolerance on equilibrium speeds


def chain_links_after_loss(p, lost):
    """(dn_tail, dp_head) of each link of the 4-UAV chain after losing ``lost``.

    Before the loss link k (k -> k+1) has both copies D_k. When an inner UAV j is lost, its
    predecessor keeps dn = D_(j-1) and its successor keeps dp = D_j on the new link (model.md 2).
    """
    d = {k: p[f"D[{k}]"] for k in range(1, N_UAVS + 1)}
    links = [(d[k], d[k]) for k in range(1, N_UAVS) if lost not in (k, k + 1)]
    if 1 < lost < N_UAVS:
        links.append((d[lost - 1], d[lost]))
    return links


def final_speeds(res, uavs):
    return {i: res.final(f"uav[{i}].airspeed") for i in uavs}


def mean_deviation(res, t, v0, uavs):
    return float(np.mean([abs(res.at(f"uav[{i}].airspeed", t) - v0) for i in uavs]))


def integral(res, name, t0, t1):
    t = res.time
    m = (t >= t0) & (t <= t1)
    y = np.asarray(res[name])[m]
    x = t[m]
    return float(np.sum((y[1:] + y[:-1]) * np.diff(x)) / 2)


# ---------------------------------------------------------------------------------------- tau_p
def test_larger_tau_p_adapts_faster(sim, params):
    slow = sim({"adaptation": ADAPT_AFTER_LOSS, "tau_p": 0.05})
    fast = sim({"adaptation": ADAPT_AFTER_LOSS, "tau_p": 0.2})
    t_loss, v0 = params["loss_time"], params["V0"]
    alive = survivors(3)
    # 50 s after the loss the faster adaptation has taken the speeds closer to V0 ...
    dev_slow = mean_deviation(slow, t_loss + 50, v0, alive)
    dev_fast = mean_deviation(fast, t_loss + 50, v0, alive)
    assert dev_fast < dev_slow, (dev_fast, dev_slow)
    # ... and the objective accumulated after the loss is smaller.
    e_slow = integral(slow, "E", t_loss, 900.0)
    e_fast = integral(fast, "E", t_loss, 900.0)
    assert e_fast < e_slow, (e_fast, e_slow)
    # Both end at V0 (the adapted pattern is attainable).
    for res in (slow, fast):
        for i, v in final_speeds(res, alive).items():
            assert abs(v - v0) < SPEED_TOL, (i, v)


# ------------------------------------------------------------------------------------ loss_time
def test_loss_time_moves_the_loss(sim, params):
    res = sim({"adaptation": ADAPT_OFF, "loss_time": 200.0})
    t = res.time
    count = np.asarray(res["alive_count"])
    # The parameter-driven loss fires exactly at loss_time inside the step that ends there.
    assert np.all(count[t < 200.0 - 1e-9] == 4)
    assert np.all(count[t >= 200.0 - 1e-9] == 3)
    alive3 = np.asarray(res["uav[3].alive"], dtype=bool)
    assert alive3[t < 200.0 - 1e-9].all() and not alive3[t >= 200.0 - 1e-9].any()
    # The equilibrium does not depend on when the loss happened.
    v_star = speed_law(equilibrium_interaction(chain_links_after_loss(params, 3), 3), params)
    for i, v in final_speeds(res, survivors(3)).items():
        assert abs(v - v_star) < SPEED_TOL, (i, v, v_star)


# ------------------------------------------------------------------------------------- lost_uav
@pytest.mark.parametrize("lost", [1, 2, 4])
def test_lost_uav_selects_the_uav(sim, params, lost):
    res = sim({"adaptation": ADAPT_OFF, "lost_uav": lost})
    t = res.time
    after = t > params["loss_time"]
    for i in range(1, N_UAVS + 1):
        alive = np.asarray(res[f"uav[{i}].alive"], dtype=bool)
        if i == lost:
            assert not alive[after].any(), f"uav[{i}] should be lost"
        else:
            assert alive.all(), f"uav[{i}] should stay alive"
    x_star = equilibrium_interaction(chain_links_after_loss(params, lost), 3)
    v_star = speed_law(x_star, params)
    if lost in (1, N_UAVS):
        # Losing an end of the chain leaves a consistent pattern: x* = 0, V* = V0.
        assert x_star == 0.0 and v_star == params["V0"]
    else:
        assert abs(v_star - params["V0"]) > 0.1  # an inner loss is measurable
    for i, v in final_speeds(res, survivors(lost)).items():
        assert abs(v - v_star) < SPEED_TOL, f"lost {lost}: UAV {i} at {v} m/s, analytic {v_star}"


# ------------------------------------------------------------------------------------- topology
def ring_pattern(p):
    d4 = 2 * math.pi - p["D[1]"] - p["D[2]"] - p["D[3]"]
    return {"topology": RING, "D[4]": d4}


def on_orbit_start(p, perturbation=(0.0, 0.1, -0.1, 0.05)):
    """Initial states on the orbit, phases near the ring pattern (phi_(k+1) = phi_k + D_k),
    flying clockwise along it (course = phi + pi/2)."""
    values, phi = {}, 0.0
    for i in range(1, N_UAVS + 1):
        a = phi + perturbation[i - 1]
        values[f"uav[{i}].north0"] = p["rho"] * math.cos(a)
        values[f"uav[{i}].east0"] = p["rho"] * math.sin(a)
        values[f"uav[{i}].course0"] = a + math.pi / 2
        phi += p[f"D[{i}]"] if i < N_UAVS else 0.0
    return values


def test_ring_without_loss_reaches_a_stationary_pattern(sim, params):
    """From the default initial positions. In the ring every UAV has a successor (4 -> 1), so
    there are 4 errors. At a stationary pattern all interactions en_i - en_(i-1) vanish, so the 4
    errors share one value c: p_k = D_k + c (mod 2 pi). The shifts around a ring add up to a
    multiple of 2 pi and so do the D_k, so 4 c = 0 (mod 2 pi): c is one of 0, pi/2, pi, -pi/2, all
    locally stable. Which one is reached depends on the start (see docs/python.md: from the
    default start the kinematic ring settles at c = -pi/2)."""
    res = sim({**ring_pattern(params), "lost_uav": 0, "adaptation": ADAPT_OFF})
    errors = [res.final(f"uav[{i}].error_next") for i in range(1, N_UAVS + 1)]
    assert max(errors) - min(errors) < 1e-3, errors
    c = float(np.mean(errors))
    nearest = min((0.0, math.pi / 2, math.pi, -math.pi / 2), key=lambda r: abs(math.remainder(c - r, 2 * math.pi)))
    assert abs(math.remainder(c - nearest, 2 * math.pi)) < 1e-3, c
    for i in range(1, N_UAVS + 1):
        assert abs(res.final(f"uav[{i}].interaction")) < 1e-3
        assert abs(res.final(f"uav[{i}].airspeed") - params["V0"]) < SPEED_TOL
    assert res.final("uav[4].shift_next") != 0.0, "UAV 4 has successor 1 in the ring"


def test_ring_without_loss_errors_vanish(sim, params):
    """Started on the orbit near the pattern, the ring reaches its zero-error pattern (attainable
    since D1 + D2 + D3 + D4 = 2 pi)."""
    res = sim({**ring_pattern(params), **on_orbit_start(params), "lost_uav": 0, "adaptation": ADAPT_OFF})
    for i in range(1, N_UAVS + 1):
        e = res.final(f"uav[{i}].error_next")
        # 1e-3 rad, as for the chain: exponential convergence to an attainable pattern.
        assert abs(e) < 1e-3, f"ring, UAV {i}: |error_next| = {abs(e)} rad at 900 s"
    shifts = sum(res.final(f"uav[{i}].shift_next") for i in range(1, N_UAVS + 1))
    assert abs(shifts - 2 * math.pi) < 4e-3, shifts


def test_ring_with_loss_of_uav_3(sim, params):
    res = sim({**ring_pattern(params), "adaptation": ADAPT_OFF})
    d = {k: params[f"D[{k}]"] for k in (1, 2, 3)}
    d[4] = ring_pattern(params)["D[4]"]
    # Links 1->2 (D1, D1), 2->4 (dn_2 = D2, dp_4 = D3), 4->1 (D4, D4): the same x* as the chain.
    x_star = equilibrium_interaction([(d[1], d[1]), (d[2], d[3]), (d[4], d[4])], 3)
    v_star = speed_law(x_star, params)
    for i, v in final_speeds(res, survivors(3)).items():
        assert abs(v - v_star) < SPEED_TOL, (i, v, v_star)


# ----------------------------------------------------------------------------------- adaptation
def desired(res, i):
    return np.asarray(res[f"uav[{i}].desired_next"])


def test_adaptation_off_keeps_the_pattern(sim, params):
    res = sim({"adaptation": ADAPT_OFF})
    for i in (1, 2):
        assert np.all(desired(res, i) == params[f"D[{i}]"]), f"uav[{i}].desired_next moved"
    assert np.all(np.asarray(res["uav[2].desired_prev"]) == params["D[1]"])
    assert np.all(np.asarray(res["uav[4].desired_prev"]) == params["D[3]"])


def test_adaptation_after_loss_starts_at_the_loss(sim, params):
    res = sim({"adaptation": ADAPT_AFTER_LOSS})
    t = res.time
    before = t < params["loss_time"] - 1e-9
    for i in (1, 2):
        assert np.all(desired(res, i)[before] == params[f"D[{i}]"]), f"uav[{i}] adapted early"
    # After the loss, link 2->4's copies move (its error is large) and end near the measured shift.
    assert abs(res.final("uav[2].desired_next") - params["D[2]"]) > 1e-2
    assert abs(res.final("uav[4].desired_prev") - params["D[3]"]) > 1e-2
    assert abs(res.final("uav[2].error_next")) < 1e-3


def test_adaptation_always_adapts_from_the_start(sim, params):
    res = sim({"adaptation": ADAPT_ALWAYS})
    t = res.time
    early = (t > 0) & (t < params["loss_time"] - 1e-9)
    moved = np.abs(desired(res, 1)[early] - params["D[1]"])
    assert moved.max() > 1e-3, "adaptation=always should move the desired shift before the loss"
    for i, v in final_speeds(res, survivors(3)).items():
        assert abs(v - params["V0"]) < SPEED_TOL, (i, v)


def test_tanh_sigmoid(sim, params):
    """The sigmoid alone changes the adaptation, by the amount the law predicts. Both runs use
    the same a_s and tau_p; right after the loss agent 2's error e is about 1.9 rad, so with
    tau_p = 0.9 tanh and atan differ by about 0.1. With a slow a_s = 0.01 the copies barely feed
    back into the errors within 2 s (relative 2e-3: the loop gain a_s tau_p f' ~ 2e-3 1/s), so
    the tanh run's copy dn_2 differs from the atan run's by integral a_s (tanh(tau_p e) -
    atan(tau_p e)) dt over [t_loss, t_loss + 2 s], evaluated on the atan run's own e(t)
    (trapezoid on the 0.1 s grid; the runs' e differ by ~5e-4 relative). 1 % covers all three
    effects; a sigmoid that were ignored (difference 0) fails it."""
    common = {"adaptation": ADAPT_AFTER_LOSS, "a_s": 0.01, "tau_p": 0.9}
    tanh = sim({**common, "sigmoid": SIGMOID_TANH})
    atan = sim({**common, "sigmoid": SIGMOID_ATAN})
    t0 = params["loss_time"]
    i0, i1 = atan.index(t0), atan.index(t0 + 2.0)
    x = common["tau_p"] * np.asarray(atan["uav[2].error_next"][i0:i1 + 1])
    rate = common["a_s"] * (np.tanh(x) - np.arctan(x))
    predicted = float(np.sum((rate[1:] + rate[:-1]) / 2) * 0.1)
    observed = tanh["uav[2].desired_next"][i1] - atan["uav[2].desired_next"][i1]
    assert abs(predicted) > 1e-4, predicted
    assert abs(observed - predicted) < 0.01 * abs(predicted), (observed, predicted)


def test_tanh_sigmoid_restores_v0(sim, params):
    res = sim({"adaptation": ADAPT_AFTER_LOSS, "sigmoid": SIGMOID_TANH, "a_s": 1.0})
    for i, v in final_speeds(res, survivors(3)).items():
        assert abs(v - params["V0"]) < SPEED_TOL, (i, v)


# ------------------------------------------------------------------------------ detection_delay
def test_detection_delay_keeps_the_lost_uavs_last_state(sim, params):
    delay = 30.0
    res = sim({"adaptation": ADAPT_AFTER_LOSS, "detection_delay": delay})
    t = res.time
    t_loss = params["loss_time"]
    phi2 = np.asarray(res["uav[2].phase"])
    phi3 = np.asarray(res["uav[3].phase"])  # frozen at the loss
    phi4 = np.asarray(res["uav[4].phase"])
    shift2 = np.asarray(res["uav[2].shift_next"])
    waiting = (t > t_loss + 1e-9) & (t < t_loss + delay - 1e-9)
    relinked = t > t_loss + delay + 1e-9
    # Until re-linking, UAV 2 still uses UAV 3's last state ...
    d = np_wrap(shift2[waiting] - np_wrap2pi(phi3[waiting] - phi2[waiting]))
    assert np.max(np.abs(d)) < 1e-9
    # ... then UAV 4 is its successor.
    d = np_wrap(shift2[relinked] - np_wrap2pi(phi4[relinked] - phi2[relinked]))
    assert np.max(np.abs(d)) < 1e-9
    # Adaptation starts when the loss is detected, not when it happens.
    assert np.all(desired(res, 2)[t < t_loss + delay - 1e-9] == params["D[2]"])
    assert res.final("uav[2].desired_next") != params["D[2]"]
