"""The FMU as a file: compliance checkers and the names, types, units and defaults of
docs/interface.md (the contract that importers, tests and users script against)."""

import math
import re
import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest
from fmpy.validation import validate_fmu  # fmpy 0.3.32 has no top-level fmpy.validate_fmu

from conftest import N_UAVS, fmu_location, missing_fmu_message

PI = math.pi


def test_fmu_exists():
    path = fmu_location()
    assert path.is_file(), missing_fmu_message(path)


def test_fmpy_validate_reports_nothing(fmu_path):
    problems = validate_fmu(str(fmu_path))
    assert problems == [], "fmpy.validate_fmu found problems:\n" + "\n".join(problems)


def fmutool_executable():
    """The fmutool console script of the running interpreter's environment, else from PATH."""
    candidate = Path(sys.executable).parent / "fmutool"
    if candidate.is_file():
        return str(candidate)
    found = shutil.which("fmutool")
    assert found, "fmutool (pip install fmu-manipulation-toolbox==2.0) is not installed"
    return found


def test_fmutool_check_passes(fmu_path):
    # `fmutool -input FMU -check` runs the XSD checker and the semantic checker of
    # fmu-manipulation-toolbox 2.0. It logs to stdout ("LEVEL    | message"); any ERROR record
    # makes it exit with code 7 (CHECK_FAILED) after "-check: N error(s) found.".
    proc = subprocess.run(
        [fmutool_executable(), "-input", str(fmu_path), "-check"],
        capture_output=True,
        text=True,
        timeout=300,
    )
    output = re.sub(r"\x1b\[[0-9;]*m", "", proc.stdout + proc.stderr)
    errors = [line for line in output.splitlines() if line.startswith(("ERROR", "CRITICAL"))]
    assert proc.returncode == 0, f"fmutool -check exited with {proc.returncode}:\n{output}"
    assert errors == [], "fmutool -check logged errors:\n" + "\n".join(errors)
    assert "This FMU seems to be compliant with FMI-2.0" in output, output
    assert "No semantic error against the FMI-2 standard" in output, output


def test_archive_layout(fmu_path):
    with zipfile.ZipFile(fmu_path) as zf:
        names = set(zf.namelist())
    for required in ("modelDescription.xml", "binaries/linux64/UavFormation.so", "documentation/index.html"):
        assert required in names, f"{required} missing from the FMU archive (has {sorted(names)})"


def test_model_attributes(md):
    assert md.fmiVersion == "2.0"
    assert md.modelName == "UavFormation"
    assert md.coSimulation is not None, "no CoSimulation element"
    assert md.coSimulation.modelIdentifier == "UavFormation"
    assert md.variableNamingConvention == "structured"
    cs = md.coSimulation
    assert cs.canHandleVariableCommunicationStepSize
    assert cs.canGetAndSetFMUstate
    assert cs.canSerializeFMUstate
    de = md.defaultExperiment
    assert de is not None, "no DefaultExperiment"
    assert (float(de.startTime), float(de.stopTime), float(de.stepSize)) == (0.0, 900.0, 0.1)
    assert md.guid, "empty guid"


def unit_of(v):
    if v.unit:
        return v.unit
    if v.declaredType is not None:
        return v.declaredType.unit
    return None


D_PAPER = [2 * PI / 3, 9 * PI / 13, 18 * PI / 29]

# name -> (type, unit or None for "not specified", default or None for "not specified")
PARAMETERS = {
    "V0": ("Real", "m/s", 12.0),
    "rho": ("Real", "m", 100.0),
    "v_f": ("Real", "m/s", 2.0),
    "k_theta": ("Real", "1/rad", 5.0),
    "k_orbit": ("Real", "1", 4.0),
    "orbit_direction": ("Integer", None, 1),
    "topology": ("Integer", None, 1),
    "V_min": ("Real", "m/s", 10.0),
    "V_max": ("Real", "m/s", 14.0),
    "altitude_cmd": ("Real", "m", 100.0),
    "adaptation": ("Integer", None, 1),
    "tau_p": ("Real", "1/rad", 0.1),
    "a_s": ("Real", "rad/s", 2 / PI),
    "sigmoid": ("Integer", None, 1),
    "lost_uav": ("Integer", None, 0),
    "loss_time": ("Real", "s", 300.0),
    "detection_delay": ("Real", "s", 0.0),
    "uav_model": ("Integer", None, 2),
    "step_size": ("Real", "s", 0.01),
    "gusts": ("Integer", None, 0),
    "gust_seed": ("Integer", None, 1),
    "threads": ("Integer", None, 1),
    "max_internal_steps": ("Integer", None, 1_000_000),
}
for _k in range(1, N_UAVS + 1):
    # D[4] is used by the ring; model.md: "in a ring, D_N defaults to 2 pi minus the sum of the others"
    PARAMETERS[f"D[{_k}]"] = ("Real", "rad", D_PAPER[_k - 1] if _k <= 3 else 2 * PI - sum(D_PAPER))
for _i in range(1, N_UAVS + 1):
    PARAMETERS[f"uav[{_i}].north0"] = ("Real", "m", -250.0)
    PARAMETERS[f"uav[{_i}].east0"] = ("Real", "m", -150.0 + 100.0 * (_i - 1))
    PARAMETERS[f"uav[{_i}].altitude0"] = ("Real", "m", None)
    PARAMETERS[f"uav[{_i}].course0"] = ("Real", "rad", 0.0)

INPUTS = {
    "target_north": ("Real", "m", 0.0),
    "target_east": ("Real", "m", 0.0),
    "target_velocity_north": ("Real", "m/s", 0.0),
    "target_velocity_east": ("Real", "m/s", 0.0),
    "wind_north": ("Real", "m/s", 0.0),
    "wind_east": ("Real", "m/s", 0.0),
    "wind_down": ("Real", "m/s", 0.0),
}
for _i in range(1, N_UAVS + 1):
    INPUTS[f"uav[{_i}].failed"] = ("Boolean", None, False)

UAV_OUTPUTS = {
    "north": "m", "east": "m", "altitude": "m", "airspeed": "m/s", "groundspeed": "m/s",
    "course": "rad", "phase": "rad", "radius": "m", "speed_cmd": "m/s", "interaction": None,
    "shift_next": "rad", "error_next": "rad", "desired_next": "rad", "desired_prev": "rad",
    "alive": None, "roll": "rad", "pitch": "rad", "heading": "rad", "throttle": None,
    "elevator": None, "aileron": None,
}
OUTPUTS = {"E": ("Real", None), "formation_speed": ("Real", "m/s"), "alive_count": ("Integer", None)}
for _i in range(1, N_UAVS + 1):
    for _name, _unit in UAV_OUTPUTS.items():
        OUTPUTS[f"uav[{_i}].{_name}"] = ("Boolean" if _name == "alive" else "Real", _unit)


def check_start(v, default):
    if default is None:
        return None
    if v.start is None:
        return f"{v.name}: no start value (expected {default})"
    if v.type == "Real":
        if not math.isclose(float(v.start), default, rel_tol=1e-12, abs_tol=1e-12):
            return f"{v.name}: start {v.start}, expected {default!r}"
    elif v.type == "Boolean":
        if (v.start in ("true", "1")) != default:
            return f"{v.name}: start {v.start}, expected {default}"
    elif int(v.start) != default:
        return f"{v.name}: start {v.start}, expected {default}"
    return None


@pytest.mark.parametrize(
    "table,causality",
    [(PARAMETERS, "parameter"), (INPUTS, "input")],
    ids=["parameters", "inputs"],
)
def test_documented_parameters_and_inputs(variables, table, causality):
    problems = []
    for name, (vtype, unit, default) in table.items():
        v = variables.get(name)
        if v is None:
            problems.append(f"{name}: missing")
            continue
        if v.type != vtype:
            problems.append(f"{name}: type {v.type}, expected {vtype}")
        if v.causality != causality:
            problems.append(f"{name}: causality {v.causality}, expected {causality}")
        if unit is not None and unit_of(v) != unit:
            problems.append(f"{name}: unit {unit_of(v)!r}, expected {unit!r}")
        problem = check_start(v, default)
        if problem:
            problems.append(problem)
    assert not problems, "\n".join(problems)


def test_failed_inputs_are_discrete(variables):
    for i in range(1, N_UAVS + 1):
        assert variables[f"uav[{i}].failed"].variability == "discrete"


def test_documented_outputs(variables, md):
    problems = []
    for name, (vtype, unit) in OUTPUTS.items():
        v = variables.get(name)
        if v is None:
            problems.append(f"{name}: missing")
            continue
        if v.type != vtype:
            problems.append(f"{name}: type {v.type}, expected {vtype}")
        if v.causality != "output":
            problems.append(f"{name}: causality {v.causality}, expected output")
        if unit is not None and unit_of(v) != unit:
            problems.append(f"{name}: unit {unit_of(v)!r}, expected {unit!r}")
    listed = {u.variable.name for u in md.outputs}
    for name in OUTPUTS:
        if name in variables and name not in listed:
            problems.append(f"{name}: not listed in ModelStructure/Outputs")
    assert not problems, "\n".join(problems)


# The choices are Integers with a declared Integer type (libcosim, Ecos and SSP parameter sets
# cannot set FMI 2.0 Enumerations): name of the type, codes and names.
CHOICES = {
    "topology": ("Topology", {1: "chain", 2: "ring"}),
    "adaptation": ("Adaptation", {0: "off", 1: "after_loss", 2: "always"}),
    "sigmoid": ("Sigmoid", {1: "atan", 2: "tanh"}),
    "uav_model": ("UavModel", {1: "kinematic", 2: "six_dof"}),
    "gusts": ("Gusts", {0: "off", 1: "light", 2: "moderate"}),
}


def test_choices_are_integers_with_declared_types(variables):
    for name, (type_name, items) in CHOICES.items():
        v = variables[name]
        assert v.type == "Integer", f"{name}: {v.type}"
        declared = v.declaredType
        assert declared is not None and declared.name == type_name, f"{name}: declared type {declared}"
        assert declared.type == "Integer"
        assert (int(declared.min), int(declared.max)) == (min(items), max(items)), name
        listing = ", ".join(f"{code} = {item}" for code, item in sorted(items.items()))
        assert listing in v.description, f"{name}: description {v.description!r} lacks {listing!r}"
    assert int(variables["uav_model"].start) == 2, "six_dof is the default"


def test_every_variable_has_description_and_defined_unit(md):
    defined = {u.name for u in md.unitDefinitions}
    no_description = [v.name for v in md.modelVariables if not (v.description or "").strip()]
    undefined = sorted({unit_of(v) for v in md.modelVariables if unit_of(v) and unit_of(v) not in defined})
    assert not no_description, f"variables without a description: {no_description}"
    assert not undefined, f"units used but not in unitDefinitions: {undefined}"


def test_log_categories_declared(md):
    names = [c.name for c in md.logCategories]
    assert names == ["logEvents", "logCalls", "logStatusWarning", "logStatusError", "logStatusFatal"], names
    assert all((c.description or "").strip() for c in md.logCategories)
