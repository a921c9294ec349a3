"""UavFormation_ref.csv, the reference results shipped next to the FMU (examples/reference_results.py),
against a fresh simulation of the FMU beside it.

Tolerance 0, every value of every row: the FMU is the same binary, the run has the same inputs
(start values, DefaultExperiment grid) and the model is deterministic (fixed-step RK4, no threads,
no clock, gusts off), so it repeats the same floating-point operations; and the CSV holds each value
as Python's `repr`, the shortest decimal that reads back as the same binary64 number, so writing
and reading lose nothing. Any difference means the CSV is not the FMU's (e.g. a rebuilt FMU and a
stale CSV: rerun examples/reference_results.py).
"""

import csv
import math
import sys

import numpy as np
import pytest

from conftest import REPO_ROOT, survivors

sys.path.insert(0, str(REPO_ROOT / "examples"))
import reference_results  # noqa: E402


@pytest.fixture(scope="module")
def reference(fmu_path):
    path = fmu_path.with_name("UavFormation_ref.csv")
    if not path.is_file():
        pytest.fail(f"{path} is missing: scripts/experiment.sh and scripts/test.sh write it "
                    f"(or run examples/reference_results.py --fmu {fmu_path})", pytrace=False)
    return path


def test_the_reference_is_the_documented_scenario(reference, params):
    with open(reference, newline="") as f:
        header = next(csv.reader(f))
    assert reference.read_text().startswith('"time","alive_count",'), "quoted header, as the Reference FMUs"
    assert header == ["time"] + reference_results.OUTPUTS
    assert {f"uav[{i}].airspeed" for i in range(1, 5)} <= set(header) and "E" in header
    ref = reference_results.read_csv(reference)
    t = np.asarray(ref["time"])
    assert len(t) == 9001 and t[0] == 0.0 and math.isclose(t[-1], 900.0), "DefaultExperiment grid"
    count = np.asarray(ref["alive_count"])
    assert np.all(count[t < params["loss_time"]] == 4) and np.all(count[t >= params["loss_time"]] == 3), \
        "UAV 3 lost at 300 s"
    for i in survivors(3):
        # 1e-9 m/s: with adaptation the six_dof survivors return to V0 (test_six_dof.py, from the
        # measured decay; the summary reports 3.1e-12 m/s).
        assert abs(ref[f"uav[{i}].airspeed"][-1] - params["V0"]) < 1e-9, i
    uav3 = np.asarray(ref["uav[3].airspeed"])[t >= params["loss_time"]]
    assert np.all(uav3 == uav3[0]), "the lost UAV's outputs freeze"


def test_a_new_run_reproduces_the_reference_exactly(reference, sim):
    ref = reference_results.read_csv(reference)
    # Not through the cache: a run of its own, with the scenario's start values and no others.
    res = sim(reference_results.SCENARIO, cache=False, force_kinematic=False)
    assert len(res.time) == len(ref["time"])
    for name, column in ref.items():
        new = np.asarray(res[name], dtype=float)
        differ = np.flatnonzero(new != np.asarray(column))
        assert differ.size == 0, (
            f"{name}: {differ.size} rows differ, first at t = {res.time[differ[0]]}: "
            f"{column[differ[0]]!r} in the CSV, {new[differ[0]]!r} now")


def test_the_writer_round_trips_exactly(sim, tmp_path):
    """repr -> float is the identity, also for the values a run produces (a check of the format,
    independent of the shipped file)."""
    res = sim(reference_results.SCENARIO, stop_time=30.0, force_kinematic=False)
    path = tmp_path / "ref.csv"
    reference_results.write_csv(res.data, path)
    back = reference_results.read_csv(path)
    for name in ["time"] + reference_results.OUTPUTS:
        assert np.array_equal(np.asarray(back[name]), np.asarray(res[name], dtype=float)), name
