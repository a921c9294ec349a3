"""The FMI 3.0 archives (target/fmu/fmi3/) and Model Exchange, through fmpy.

One library serves the FMI 2.0 and the FMI 3.0 archive of each model, and the layer's arithmetic
does not depend on the version, so an FMI 3.0 Co-Simulation run must give the FMI 2.0 run's bits
exactly (tolerance 0). MovingTarget's Model Exchange has no continuous states (its motion is a
closed form of time), so CVode only moves time and every output equals the Co-Simulation output
at the same instant exactly (tolerance 0 again: the same closed form at the same time).
"""

from pathlib import Path

import fmpy
import numpy as np
import pytest
from fmpy.model_description import read_model_description
from fmpy.validation import validate_fmu

REPO_ROOT = Path(__file__).resolve().parents[2]
FMU_DIR = REPO_ROOT / "target" / "fmu"


def archive(version: int, name: str) -> str:
    path = (FMU_DIR / "fmi3" if version == 3 else FMU_DIR) / f"{name}.fmu"
    assert path.is_file(), f"{path} is missing: run `cargo run --release --bin build_fmu`"
    return str(path)


@pytest.mark.parametrize("name", ["UavFormation", "MovingTarget"])
def test_fmi3_archives_validate_and_keep_the_fmi2_variables(name):
    assert validate_fmu(archive(3, name)) == []
    md2, md3 = read_model_description(archive(2, name)), read_model_description(archive(3, name))
    assert md3.fmiVersion == "3.0" and md2.fmiVersion == "2.0"
    assert md3.instantiationToken != md2.guid, "the token names the version"
    vars2 = [(v.name, v.valueReference, v.causality, v.unit) for v in md2.modelVariables]
    vars3 = [(v.name, v.valueReference, v.causality, v.unit) for v in md3.modelVariables]
    assert vars3[:-1] == vars2, "the same names, value references, causalities and units"
    assert vars3[-1][:3] == ("time", len(vars2), "independent")


def run(version: int, name: str, start_values: dict, stop_time: float, fmi_type="CoSimulation", **kw):
    return fmpy.simulate_fmu(
        archive(version, name),
        fmi_type=fmi_type,
        stop_time=stop_time,
        output_interval=0.1,
        start_values=start_values,
        **kw,
    )


def assert_same_bits(a, b):
    names = [n for n in a.dtype.names if n != "time"]
    assert names == [n for n in b.dtype.names if n != "time"]
    for n in names:
        assert np.array_equal(a[n], b[n]), n
    assert np.array_equal(a["time"], b["time"])


def test_fmi3_co_simulation_is_bit_identical_to_fmi2():
    # The paper's loss of UAV 3, moved to t = 2 s so that the loss and the re-linking happen in a
    # short run; kinematic aircraft and 6-DOF (the default) alike.
    for uav_model in (1, 2):
        p = {"lost_uav": 3, "loss_time": 2.0, "uav_model": uav_model}
        a, b = run(3, "UavFormation", p, 5.0), run(2, "UavFormation", p, 5.0)
        assert_same_bits(a, b)
        assert a["alive_count"][-1] == 3, "the loss happened in both"
    p = {"motion": 2, "speed": 3.0, "radius": 50.0}
    assert_same_bits(run(3, "MovingTarget", p, 20.0), run(2, "MovingTarget", p, 20.0))


@pytest.mark.parametrize("version", [2, 3])
def test_moving_target_model_exchange_equals_co_simulation(version):
    for p in ({"motion": 2, "speed": 3.0, "radius": 50.0}, {"motion": 1, "speed": 2.0, "course0": 0.5}):
        cs = run(version, "MovingTarget", p, 30.0)
        me = run(version, "MovingTarget", p, 30.0, fmi_type="ModelExchange", solver="CVode", relative_tolerance=1e-8)
        assert_same_bits(cs, me)
        assert np.ptp(cs["north"]) > 10.0, "the target moved"


@pytest.mark.parametrize("version", [2, 3])
def test_each_archive_carries_both_interfaces(version):
    for name in ("UavFormation", "MovingTarget"):
        md = read_model_description(archive(version, name))
        assert md.modelExchange is not None and md.coSimulation is not None, name
    md = read_model_description(archive(version, "UavFormation"))
    # 7 states and 2 event indicators per UAV (4 UAVs), none for MovingTarget.
    assert len(md.derivatives) == 28 and md.numberOfEventIndicators == 8
    assert len(read_model_description(archive(version, "MovingTarget")).derivatives) == 0
