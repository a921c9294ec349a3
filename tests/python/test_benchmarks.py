"""The benchmark's yardsticks (benchmarks/, docs/performance.md) are what they claim to be.

- `numpy_formation.py` is the FMU's kinematic model: from the FMU's start values both run the
  paper's 4-UAV formation for 60 s and end together to rounding.
- The C floor FMU and the C doStep loop build and run: the floor through fmpy (doStep only, any
  other call refused), the loop against UavFormation.fmu (exit status 0), and the loop refuses a
  wrong GUID (exit status 3), so a count of a failed run cannot pass as a measurement.
"""

from __future__ import annotations

import subprocess
import sys
import zipfile

import pytest
from fmpy import read_model_description
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import FMU2Slave

from conftest import REPO_ROOT

sys.path.insert(0, str(REPO_ROOT / "benchmarks"))
sys.path.insert(0, str(REPO_ROOT / "examples"))
import performance  # noqa: E402
from numpy_formation import NumpyFormation  # noqa: E402


def test_numpy_formation_is_the_fmus_kinematic_model(fmu_path):
    """Both integrate the same equations with RK4 at 0.01 s; only roundings differ (NumPy takes
    chi_rel as an angle and combines the RK4 stages as x + h/6 (k1 + 2 k2 + 2 k3 + k4), the FMU
    rotates the radial vector and adds the stages one by one). A few ulps per step over 6,000
    steps of a damped formation: at most 6,000 x 4 ulp(300 m) = 1.4e-9 m in position and
    6,000 x 4 ulp(16 m/s) = 8.5e-11 m/s in airspeed; a different equation would be off by metres."""
    worst = performance.check_numpy(fmu_path)
    assert worst["north"] < 1.4e-9 and worst["east"] < 1.4e-9, worst
    assert worst["airspeed"] < 8.5e-11, worst
    assert worst["altitude"] < 1.4e-9, worst


def test_the_floor_fmu_steps_and_refuses_everything_else():
    d = performance.floor_fmu()
    s = FMU2Slave(guid="{floor}", unzipDirectory=str(d), modelIdentifier="Floor", instanceName="floor")
    s.instantiate()
    s.setupExperiment(startTime=0.0)
    s.enterInitializationMode()
    s.exitInitializationMode()
    for k in range(10):
        s.doStep(0.1 * k, 0.1)
    with pytest.raises(FMICallException):
        s.getReal([0])
    s.terminate()
    s.freeInstance()


def c_step_loop(fmu_path, tmp_path):
    """benchmarks/step_loop.c compiled, the FMU's library extracted: (loop, library, model
    description, the VR=VALUE setting of the kinematic aircraft)."""
    loop = tmp_path / "step_loop"
    subprocess.run(["cc", "-O2", "-o", str(loop), str(REPO_ROOT / "benchmarks" / "step_loop.c"), "-ldl"], check=True)
    with zipfile.ZipFile(fmu_path) as z:
        z.extractall(tmp_path / "fmu")
    md = read_model_description(str(fmu_path))
    lib = tmp_path / "fmu" / "binaries" / "linux64" / f"{md.coSimulation.modelIdentifier}.so"
    kinematic = f"{ {v.name: v.valueReference for v in md.modelVariables}['uav_model'] }=1"
    return loop, lib, md, kinematic


def test_the_c_step_loop_runs_the_fmu_and_refuses_a_wrong_guid(fmu_path, tmp_path):
    loop, lib, md, kinematic = c_step_loop(fmu_path, tmp_path)
    ok = subprocess.run([str(loop), str(lib), md.guid, "20", "0.1", kinematic], capture_output=True)
    assert ok.returncode == 0, ok.stderr
    wrong = subprocess.run([str(loop), str(lib), "{not-its-guid}", "20", "0.1"], capture_output=True, text=True)
    assert wrong.returncode == 3, wrong.stderr
    assert "fmi2Instantiate failed" in wrong.stderr


def test_the_c_step_loop_times_fmus_side_by_side_round_by_round(fmu_path, tmp_path):
    """`step_loop -r`: one line per round, each FMU's ns per doStep; every doStep of an FMU
    continues its time (the FMU refuses a communication point it is not at: exit status 3)."""
    loop, lib, md, kinematic = c_step_loop(fmu_path, tmp_path)
    run = subprocess.run([str(loop), "-r", "3", "0.1", str(lib), md.guid, "6", kinematic, "--", str(lib), md.guid, "3"],
                         capture_output=True, text=True)
    assert run.returncode == 0, run.stderr
    rounds = [[float(v) for v in line.split()] for line in run.stdout.splitlines()]
    assert len(rounds) == 3 and all(len(r) == 2 and min(r) > 0 for r in rounds), run.stdout
    wrong = subprocess.run([str(loop), "-r", "2", "0.1", str(lib), md.guid, "2", "--", str(lib), "{not-its-guid}", "2"],
                           capture_output=True, text=True)
    assert wrong.returncode == 3 and "fmi2Instantiate failed" in wrong.stderr, wrong.stderr
