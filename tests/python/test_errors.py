"""Error behaviour of docs/interface.md: invalid parameter values, non-finite inputs, unknown value
references, calls outside the FMI 2.0 state machine and NULL pointers get fmi2Error (fmpy raises
FMICallException) and a log message naming the variable (or value reference) through the
importer's logger with its componentEnvironment; never a crash."""

import math
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest
from fmpy.fmi1 import FMICallException

from conftest import N_UAVS

FMI2_ERROR = 3

INVALID_PARAMETERS = [
    ("tau_p", 1.5),  # tau_p in (0, 1)
    ("tau_p", 0.0),
    ("tau_p", 1.0),
    ("rho", -1.0),  # rho > 0
    ("rho", 0.0),
    ("lost_uav", N_UAVS + 1),  # lost_uav in 0..N
    ("lost_uav", -1),
    ("topology", 3),  # enumeration items only
    ("adaptation", 3),
    ("sigmoid", 0),
    ("gusts", 3),
    ("gust_seed", -1),  # gust_seed >= 0
    ("threads", -1),  # threads >= 0
    ("V0", math.nan),  # non-finite Real parameter
]


def error_messages(inst):
    return [m for m in inst.messages if m[0] >= FMI2_ERROR]


@pytest.mark.parametrize("name,value", INVALID_PARAMETERS, ids=[f"{n}={v}" for n, v in INVALID_PARAMETERS])
def test_invalid_parameter_is_rejected(make_instance, name, value):
    inst = make_instance()
    inst.slave.setupExperiment(startTime=0.0)
    inst.slave.enterInitializationMode()
    before = inst.get(name)
    inst.clear_log()
    with pytest.raises(FMICallException) as exc:
        inst.set(name, value)
    assert exc.value.status == FMI2_ERROR
    errors = error_messages(inst)
    assert errors, f"no error message logged for {name} = {value}"
    assert any(name in m[2] for m in errors), f"message does not name {name}: {errors}"
    assert all(m[3] == inst.environment.value for m in inst.messages), "wrong componentEnvironment"
    # The previous value is kept after a rejected set (fmi2Get* stays allowed in the error state).
    after = inst.get(name)
    assert after == before or (math.isnan(after) and math.isnan(before))


def test_valid_parameter_is_accepted(make_instance):
    inst = make_instance()
    inst.slave.setupExperiment(startTime=0.0)
    inst.slave.enterInitializationMode()
    inst.set("tau_p", 0.5)
    assert inst.get("tau_p") == 0.5
    assert not error_messages(inst)


def test_reset_after_an_error_recovers(make_instance):
    inst = make_instance()
    inst.slave.setupExperiment(startTime=0.0)
    inst.slave.enterInitializationMode()
    with pytest.raises(FMICallException):
        inst.set("rho", -1.0)
    inst.slave.reset()
    inst.setup()
    inst.step(0.1, 10)
    assert inst.get("rho") == 100.0
    assert inst.get("alive_count") == N_UAVS


@pytest.mark.parametrize("value", [math.nan, math.inf, -math.inf])
def test_non_finite_input_is_rejected(make_instance, value):
    inst = make_instance().setup()
    inst.step(0.1, 5)
    before = inst.get("wind_north")
    inst.clear_log()
    with pytest.raises(FMICallException):
        inst.set("wind_north", value)
    errors = error_messages(inst)
    assert any("wind_north" in m[2] for m in errors), errors
    assert inst.get("wind_north") == before


@pytest.mark.parametrize("kind", ["getReal", "setReal", "getInteger", "getBoolean", "setBoolean"])
def test_unknown_value_reference(make_instance, md, kind):
    inst = make_instance().setup()
    vr = 1 + max(v.valueReference for v in md.modelVariables) + 1000
    inst.clear_log()
    call = {
        "getReal": lambda: inst.slave.getReal([vr]),
        "setReal": lambda: inst.slave.setReal([vr], [1.0]),
        "getInteger": lambda: inst.slave.getInteger([vr]),
        "getBoolean": lambda: inst.slave.getBoolean([vr]),
        "setBoolean": lambda: inst.slave.setBoolean([vr], [True]),
    }[kind]
    with pytest.raises(FMICallException) as exc:
        call()
    assert exc.value.status == FMI2_ERROR
    errors = error_messages(inst)
    assert any(str(vr) in m[2] for m in errors), f"message does not name value reference {vr}: {errors}"


def test_do_step_before_initialization_is_an_error(make_instance):
    inst = make_instance()
    inst.clear_log()
    with pytest.raises(FMICallException):
        inst.slave.doStep(currentCommunicationPoint=0.0, communicationStepSize=0.1)
    assert error_messages(inst), "no message for fmi2DoStep in the instantiated state"


def test_non_positive_step_is_an_error(make_instance):
    inst = make_instance().setup()
    for h in (0.0, -0.1):
        with pytest.raises(FMICallException):
            inst.slave.doStep(currentCommunicationPoint=0.0, communicationStepSize=h)


def test_setting_an_output_is_an_error(make_instance):
    inst = make_instance().setup()
    inst.clear_log()
    with pytest.raises(FMICallException):
        inst.set("uav[1].airspeed", 3.0)
    assert any("uav[1].airspeed" in m[2] for m in error_messages(inst))


def test_fixed_parameter_after_initialization_is_an_error(make_instance, md):
    params = [v for v in md.modelVariables if v.causality == "parameter" and v.type == "Real"]
    fixed = [v.name for v in params if v.variability == "fixed"]
    inst = make_instance().setup()
    if not fixed:
        # Every Real parameter is tunable: then a change mid-run must be accepted.
        name = params[0].name
        inst.set(name, inst.get(name))
        inst.step(0.1)
        return
    name = "rho" if "rho" in fixed else fixed[0]
    before = inst.get(name)
    inst.clear_log()
    with pytest.raises(FMICallException):
        inst.set(name, before + 1.0)
    assert any(name in m[2] for m in error_messages(inst)), error_messages(inst)


def test_null_pointers_do_not_crash(unzipdir, md):
    """NULL value-reference / value arrays get fmi2Error; run in a subprocess so that a crash
    fails this test instead of killing the test session."""
    script = textwrap.dedent(
        f"""
        import sys
        from ctypes import POINTER, c_double, c_uint
        import fmpy
        from fmpy import read_model_description
        from fmpy.fmi2 import FMU2Slave
        md = read_model_description({unzipdir!r})
        s = FMU2Slave(guid=md.guid, unzipDirectory={unzipdir!r},
                      modelIdentifier=md.coSimulation.modelIdentifier)
        s.instantiate()
        s.setupExperiment(startTime=0.0)
        s.enterInitializationMode()
        s.exitInitializationMode()
        values = (c_double * 1)()
        vr = (c_uint * 1)(0)
        codes = [
            s._functions['fmi2GetReal'](s.component, None, 1, values),
            s._functions['fmi2GetReal'](s.component, vr, 1, None),
            s._functions['fmi2SetReal'](s.component, None, 1, values),
            s._functions['fmi2GetFMUstate'](s.component, None),
        ]
        print("codes", codes)
        sys.exit(0 if all(c == 3 for c in codes) else 1)
        """
    )
    proc = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, f"exit {proc.returncode}\n{proc.stdout}\n{proc.stderr}"


def test_instantiate_with_wrong_guid_fails(unzipdir, md, make_instance):
    """A GUID mismatch makes fmi2Instantiate return NULL and log why through this call's logger."""
    import copy

    from conftest import Instance

    wrong = copy.copy(md)
    wrong.guid = "{00000000-0000-0000-0000-000000000000}"
    with pytest.raises(Exception, match="Failed to instantiate"):
        make_instance(md=wrong)
    refused = Instance._by_environment[max(Instance._by_environment)]
    refused.freed = True  # nothing to free: fmi2Instantiate returned NULL
    refused.slave.freeLibrary()
    errors = error_messages(refused)
    assert any("guid" in m[2].lower() for m in errors), f"no GUID message: {refused.messages}"
    assert all(m[3] == refused.environment.value for m in refused.messages)
