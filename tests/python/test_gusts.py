"""Dryden gusts through fmpy (parameters ``gusts`` and ``gust_seed``; six_dof only).

Reproducibility is checked exactly (==): the white noise comes from a generator seeded with
``gust_seed`` and stored in the FMU state, so the same seed and parameters repeat every
floating-point operation, and a state restored with fmi2SetFMUstate continues identically.
"""

import numpy as np

from conftest import ADAPT_OFF

SIX_DOF = 2
GUSTS_OFF, GUSTS_LIGHT, GUSTS_MODERATE = 0, 1, 2
STOP = 120.0  # long enough for the gusts to build up (correlation times 4-17 s), short to run


def run(sim, **start_values):
    start_values.setdefault("adaptation", ADAPT_OFF)
    return sim(start_values=start_values, stop_time=STOP, cache=False, force_kinematic=False)


def test_gust_parameters_and_defaults(variables, defaults):
    gusts = variables["gusts"]
    assert gusts.type == "Integer" and gusts.causality == "parameter" and gusts.variability == "fixed"
    assert gusts.declaredType.name == "Gusts" and "0 = off, 1 = light, 2 = moderate" in gusts.description
    seed = variables["gust_seed"]
    assert seed.type == "Integer" and seed.variability == "fixed" and int(seed.min) == 0
    assert defaults["gusts"] == GUSTS_OFF and defaults["gust_seed"] == 1
    # Rejecting gust_seed = -1 and gusts = 3 is tested with the other invalid values in test_errors.py.


def test_light_gusts_run_differ_from_calm_and_repeat_with_the_seed(sim):
    calm = run(sim, uav_model=SIX_DOF)
    light = run(sim, uav_model=SIX_DOF, gusts=GUSTS_LIGHT, gust_seed=7)
    again = run(sim, uav_model=SIX_DOF, gusts=GUSTS_LIGHT, gust_seed=7)
    other = run(sim, uav_model=SIX_DOF, gusts=GUSTS_LIGHT, gust_seed=8)
    names = [f"uav[{i}].{q}" for i in range(1, 5) for q in ("north", "east", "altitude", "airspeed", "roll")]
    for name in names:
        assert np.all(np.isfinite(light[name])), name
        assert np.array_equal(light[name], again[name]), f"{name}: same seed, different run"
    # Gusts disturb every UAV; the calm 6-DOF run holds 100 m to within millimetres.
    late = light.time >= 60.0
    for i in range(1, 5):
        dv = np.abs(light[f"uav[{i}].airspeed"] - calm[f"uav[{i}].airspeed"])
        assert np.max(dv[late]) > 0.05, f"uav {i}: gusts changed the airspeed by only {np.max(dv[late])}"
        assert np.std(light[f"uav[{i}].altitude"][late]) > 0.01
        assert not np.array_equal(light[f"uav[{i}].north"], other[f"uav[{i}].north"]), "seed has no effect"


def test_state_restore_continues_identically_in_gusts(make_instance):
    inst = make_instance().setup({"uav_model": SIX_DOF, "gusts": GUSTS_MODERATE, "gust_seed": 3})
    inst.step(0.1, 300)
    t_saved = inst.time
    state = inst.slave.getFMUstate()
    first = []
    for _ in range(100):
        inst.step(0.1)
        first.append(inst.outputs())
    inst.slave.setFMUstate(state)
    inst.time = t_saved
    second = []
    for _ in range(100):
        inst.step(0.1)
        second.append(inst.outputs())
    assert first == second
