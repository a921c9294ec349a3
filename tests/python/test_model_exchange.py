"""UavFormation as Model Exchange (FMI 2.0 and 3.0), integrated by fmpy's CVode, against the
same scenario in Co-Simulation and against the analytic post-loss speed.

Tolerances:
- ME vs CS, final airspeeds, 1e-6 m/s: Co-Simulation's RK4 at h = 0.01 s has a local error of
  order h^5 |V^(5)| and CVode at rtol 1e-8 one of order 1e-8 |V| = 1.2e-7 m/s; the formation
  converges to a stationary pattern (a contracting equilibrium), so the global errors stay of the
  local ones' size instead of growing, and the two runs must agree to well below 1e-6 m/s
  (measured: 6e-11 and 3e-9 m/s). Where the run starts with hard turns, CVode's global error is a
  larger multiple of its tolerance: see test_model_exchange_from_initial_courses_around_the_circle.
- ME vs the analytic V* without adaptation, 1e-6 m/s: the same CVode bound plus the residual
  transient at 900 s, which the Co-Simulation run of the same case shows to be below 1e-13 m/s
  in the formation speed.
- The loss is a time event (nextEventTime): it happens at loss_time exactly, not at the next
  output point.
"""

import math
from pathlib import Path

import fmpy
import numpy as np
import pytest
from conftest import post_loss_speed_chain_lose_3

REPO_ROOT = Path(__file__).resolve().parents[2]
ARCHIVES = {2: REPO_ROOT / "target" / "fmu" / "UavFormation.fmu", 3: REPO_ROOT / "target" / "fmu" / "fmi3" / "UavFormation.fmu"}
OUTPUTS = ["formation_speed", "alive_count"] + [f"uav[{i}].airspeed" for i in (1, 2, 4)]
KINEMATIC, OFF, AFTER_LOSS = 1, 0, 1


def run(version, fmi_type, adaptation, **kw):
    start = {"lost_uav": 3, "loss_time": 300.0, "uav_model": KINEMATIC, "adaptation": adaptation}
    return fmpy.simulate_fmu(
        str(ARCHIVES[version]), fmi_type=fmi_type, stop_time=900.0, output_interval=0.1,
        start_values=start, output=OUTPUTS, **kw,
    )


@pytest.fixture(scope="module", params=[(2, OFF), (2, AFTER_LOSS), (3, OFF), (3, AFTER_LOSS)], ids=str)
def pair(request):
    version, adaptation = request.param
    cs = run(version, "CoSimulation", adaptation)
    me = run(version, "ModelExchange", adaptation, solver="CVode", relative_tolerance=1e-8, record_events=True)
    return adaptation, cs, me


def test_model_exchange_agrees_with_co_simulation(pair):
    _, cs, me = pair
    for name in OUTPUTS[2:] + ["formation_speed"]:
        assert abs(me[name][-1] - cs[name][-1]) < 1e-6, (name, me[name][-1], cs[name][-1])


def test_the_loss_is_a_time_event_at_loss_time(pair):
    _, _, me = pair
    t, alive = me["time"], me["alive_count"]
    assert t[np.argmax(alive < 4)] == 300.0, "the first record with 3 UAVs is at loss_time exactly"
    assert np.all(alive[t < 300.0] == 4) and np.all(alive[t > 300.0] == 3)


def test_model_exchange_reaches_the_analytic_post_loss_speed(pair, params):
    adaptation, _, me = pair
    if adaptation == OFF:
        v_star = post_loss_speed_chain_lose_3(params)
        assert abs(v_star - params["V0"]) > 0.1, "the loss moves the speed measurably"
    else:
        v_star = params["V0"]  # the adaptation restores the nominal speed (paper, eq. 4)
    assert abs(me["formation_speed"][-1] - v_star) < 1e-6, (me["formation_speed"][-1], v_star)
    assert math.isfinite(me["formation_speed"][-1])


@pytest.mark.parametrize("course0", [0.0, 1.5, 3.0, -2.0])
def test_model_exchange_from_initial_courses_around_the_circle(course0):
    """Initial courses spread over the circle (UAV i at course0 + 0.7 i) put some UAVs' commanded
    heading behind them, where the kinematic autopilot's wrapped heading error switches at +-pi.
    That switch repels (on either side the autopilot turns away from the opposite heading), so
    CVode steps over it without an event; the run completes and agrees with Co-Simulation at
    300 s.

    Tolerance: these runs turn hard for the first minute, and CVode's global error, proportional
    to its tolerance, is not bounded by it: at rtol 1e-8 it reached 1.5e-6 m/s for course0 = 0
    (13 rtol V; measured against CVode at rtol 1e-10, which agrees with Co-Simulation to 3e-10,
    and Co-Simulation's RK4 at h = 0.01 s agrees with h = 0.005 s to 1.1e-10). So this test runs
    CVode at rtol 1e-10 and allows 1e-7 m/s: 1e-10 x 12 m/s x 80, six times the largest factor
    measured."""
    start = {"uav_model": KINEMATIC, **{f"uav[{i}].course0": course0 + 0.7 * i for i in range(1, 5)}}
    kw = dict(stop_time=300.0, output_interval=0.1, start_values=start, output=OUTPUTS)
    cs = fmpy.simulate_fmu(str(ARCHIVES[2]), fmi_type="CoSimulation", **kw)
    me = fmpy.simulate_fmu(str(ARCHIVES[2]), fmi_type="ModelExchange", solver="CVode", relative_tolerance=1e-10, **kw)
    for name in OUTPUTS[2:] + ["formation_speed"]:
        assert abs(me[name][-1] - cs[name][-1]) < 1e-7, (name, me[name][-1], cs[name][-1])
