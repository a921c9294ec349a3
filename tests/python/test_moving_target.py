"""MovingTarget.fmu: closed-form motion through fmpy, its rules, and the system it is made for,
MovingTarget -> UavFormation, run in libcosim with the four connections of the interface.

MovingTarget's positions are closed-form functions of the elapsed time (docs/moving_target.md),
so the FMU must reproduce them to rounding: a few ulp of the coordinates (1e-9 m covers
|x| <= 1e4 m with a margin of 1e3 over 16 ulp).
"""

import math
import zipfile

import pytest
from fmpy import read_model_description, simulate_fmu
from fmpy.validation import validate_fmu
from libcosimpy.CosimExecution import CosimExecution
from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
from libcosimpy.CosimObserver import CosimObserver
from libcosimpy.CosimSlave import CosimLocalSlave

from conftest import KINEMATIC, REPO_ROOT

TARGET = REPO_ROOT / "target" / "fmu" / "MovingTarget.fmu"
STATIONARY, CONSTANT_VELOCITY, CIRCLE, WAYPOINTS = 0, 1, 2, 3
ROUNDING = 1e-9


@pytest.fixture(scope="module")
def target_md():
    assert TARGET.is_file(), f"{TARGET} is missing: build it with `cargo run --release --bin build_fmu`"
    return read_model_description(str(TARGET), validate=True)


def run(start_values, stop=100.0, step=0.5):
    return simulate_fmu(str(TARGET), stop_time=stop, output_interval=step, start_values=start_values)


def test_the_archive_validates_and_declares_its_interface(target_md):
    assert validate_fmu(str(TARGET)) == []
    names = {v.name: v for v in target_md.modelVariables}
    motion = names["motion"]
    assert motion.type == "Integer" and motion.declaredType.name == "Motion"
    assert "0 = stationary, 1 = constant_velocity, 2 = circle, 3 = waypoints" in motion.description
    for out in ("north", "east", "velocity_north", "velocity_east", "course"):
        assert names[out].causality == "output"
    assert [f"waypoint[{k}].north" in names for k in range(1, 9)] == [True] * 8
    with zipfile.ZipFile(TARGET) as z:
        assert "binaries/linux64/MovingTarget.so" in z.namelist()


def test_constant_velocity_is_exact(target_md):
    c0, v, n0, e0 = 0.3, 3.0, 10.0, -20.0
    r = run({"motion": CONSTANT_VELOCITY, "course0": c0, "speed": v, "north0": n0, "east0": e0})
    for row in r:
        t = row["time"]
        assert abs(row["north"] - (n0 + v * math.cos(c0) * t)) < ROUNDING
        assert abs(row["east"] - (e0 + v * math.sin(c0) * t)) < ROUNDING
        assert (row["velocity_north"], row["velocity_east"]) == pytest.approx((v * math.cos(c0), v * math.sin(c0)), abs=1e-15)


def test_circle_is_exact_and_clockwise(target_md):
    c0, v, radius = 0.0, 5.0, 50.0
    r = run({"motion": CIRCLE, "course0": c0, "speed": v, "radius": radius}, stop=2 * math.pi * radius / v, step=0.5)
    centre = (radius * math.cos(c0 + math.pi / 2), radius * math.sin(c0 + math.pi / 2))
    for row in r:
        chi = c0 + v / radius * row["time"]  # the course grows: clockwise seen from above
        # Position on the circle, started at the origin on course c0 (centre to the right).
        n = centre[0] + radius * math.cos(chi - math.pi / 2)
        e = centre[1] + radius * math.sin(chi - math.pi / 2)
        assert abs(row["north"] - n) < ROUNDING and abs(row["east"] - e) < ROUNDING, row
        assert math.hypot(row["velocity_north"], row["velocity_east"]) == pytest.approx(v, abs=1e-12)


def test_waypoint_loop_passes_its_corners_on_time(target_md):
    # A 100 m square flown at 4 m/s: corners every 25 s, back at waypoint 1 after 100 s.
    sv = {"motion": WAYPOINTS, "speed": 4.0, "waypoints": 4}
    corners = [(0.0, 0.0), (100.0, 0.0), (100.0, 100.0), (0.0, 100.0)]
    for k, (n, e) in enumerate(corners, start=1):
        sv[f"waypoint[{k}].north"], sv[f"waypoint[{k}].east"] = n, e
    r = run(sv, stop=200.0, step=12.5)
    at = {round(row["time"], 6): row for row in r}
    for lap in range(2):
        for k, (n, e) in enumerate(corners):
            row = at[round(100.0 * lap + 25.0 * k, 6)]
            assert abs(row["north"] - n) < ROUNDING and abs(row["east"] - e) < ROUNDING, (lap, k, row)
    mid = at[12.5]
    assert (mid["north"], mid["east"]) == pytest.approx((50.0, 0.0), abs=ROUNDING)
    assert (mid["velocity_north"], mid["velocity_east"]) == pytest.approx((4.0, 0.0), abs=1e-15)


def test_an_invalid_loop_is_refused_by_name_and_rule(make_instance):
    md = read_model_description(str(TARGET))
    from fmpy import extract
    from conftest import Instance

    inst = Instance(extract(str(TARGET)), md)
    try:
        inst.slave.setupExperiment(startTime=0.0)
        inst.slave.enterInitializationMode()
        inst.set("motion", WAYPOINTS)
        inst.set("waypoints", 1)
        with pytest.raises(Exception):
            inst.slave.exitInitializationMode()
        assert "waypoints = 1: motion = waypoints needs waypoints >= 2" in inst.log_text()
        with pytest.raises(Exception):
            inst.set("speed", -1.0)
        assert "speed = -1 rejected (rule: speed >= 0)" in inst.log_text()
    finally:
        inst.free()


def orbit_deviation(uav_model, course0):
    """MovingTarget at 3 m/s on `course0` -> UavFormation in libcosim; the largest |d - rho| of
    the four UAVs over t in [600, 900] s, sampled every 5 s, with d measured from the target's
    own outputs."""
    log_output_level(CosimLogLevel.ERROR)
    ex = CosimExecution.from_step_size(step_size=100_000_000)  # 0.1 s in nanoseconds
    target = ex.add_local_slave(CosimLocalSlave(fmu_path=str(TARGET), instance_name="target"))
    uavs_fmu = REPO_ROOT / "target" / "fmu" / "UavFormation.fmu"
    formation = ex.add_local_slave(CosimLocalSlave(fmu_path=str(uavs_fmu), instance_name="formation"))
    tv = {v.name: v.valueReference for v in read_model_description(str(TARGET)).modelVariables}
    fv = {v.name: v.valueReference for v in read_model_description(str(uavs_fmu)).modelVariables}
    ex.integer_initial_value(target, tv["motion"], CONSTANT_VELOCITY)
    ex.real_initial_value(target, tv["speed"], 3.0)
    ex.real_initial_value(target, tv["course0"], course0)
    ex.integer_initial_value(formation, fv["uav_model"], uav_model)
    for out, inp in (("north", "target_north"), ("east", "target_east"),
                     ("velocity_north", "target_velocity_north"), ("velocity_east", "target_velocity_east")):
        assert ex.connect_real_variables(target, tv[out], formation, fv[inp]) == 0  # a C status: 0 = success
    observer = CosimObserver.create_last_value()
    ex.add_observer(observer)
    worst = 0.0
    for t in range(600, 901, 5):
        assert ex.simulate_until(t * 1_000_000_000)
        tn, te = observer.last_real_values(target, [tv["north"], tv["east"]])
        for i in range(1, 5):
            n, e, radius = observer.last_real_values(formation, [fv[f"uav[{i}].north"], fv[f"uav[{i}].east"], fv[f"uav[{i}].radius"]])
            d = math.hypot(n - tn, e - te)
            assert abs(radius - d) < 1e-9, "uav[i].radius is measured around the moving target"
            worst = max(worst, abs(d - 100.0))
    return worst


@pytest.mark.parametrize("course0", [0.0, 2.3])
def test_the_formation_orbits_a_moving_target_in_libcosim(course0):
    # Kinematic aircraft: with the target's velocity as feed-forward, the relative circle is an
    # invariant set of the closed loop (docs/guidance.md: the commanded heading, its rate and its
    # airspeed sensitivity are exact there), so only the start transient remains after 600 s;
    # measured 1.8e-10 m. 1e-6 m is the kinematic model's steady-orbit bound (relative 1e-8).
    assert orbit_deviation(KINEMATIC, course0) < 1e-6


def test_the_six_dof_formation_orbits_a_moving_target_in_libcosim():
    # 6-DOF: the course and roll loops lag a course-rate demand that varies around the orbit;
    # no closed form. Requirement 2 m; measured 0.165 m (docs/guidance.md).
    assert orbit_deviation(2, 0.0) < 2.0
