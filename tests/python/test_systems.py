"""The shipped systems MovingTarget -> UavFormation (docs/systems.md), loaded as shipped by three
engines: libcosim (OspSystemStructure*.xml, and the .ssp), Ecos (the .ssp with a named parameter
set) and fmpy's SSP runner (the .ssp with the set's values as a ParameterSet).

Every set flies the kinematic aircraft around a target moving north at 3 m/s. The tolerances:

- Orbit (1e-6 m). With the target's velocity as feed-forward the relative circle d = rho is an
  invariant set of the kinematic closed loop (docs/guidance.md section 3), and within a step the
  FMU extrapolates the held target position with the held velocity, exact for a constant-velocity
  target (section 6). What is left after 600 s is the decaying trace of the start: measured
  1.8e-10 m. 1e-6 m is the model's steady-orbit bound (1e-8 of rho). An engine that fed the inputs
  one step late (the target's position of t - h held over [t, t + h]) would make the formation
  orbit a point v_t h = 0.3 m behind the target: |d - rho| up to 0.3 m, far outside the bound.
  fmpy's runner zero-initializes the connectors, so only the formation's first step sees a
  target velocity of 0 (the position is right: the target starts at the origin); that perturbs
  the start, which converges like any other start: the same bound holds (measured 9.7e-11 m).
- libcosim vs Ecos (target 1e-9 m, UAVs 1e-6 m): both are fixed-step Jacobi masters at 0.1 s that
  propagate the connections during initialization and transfer outputs after each step, so the
  FMUs see the same inputs. They differ in their clocks only: libcosim counts integer nanoseconds
  and passes steps t_(k+1) - t_k of the exact decimal grid, Ecos passes h = 0.1 and adds it up
  (t = 600.0000000000679 after 6000 steps). The MovingTarget's outputs are exact functions of
  the elapsed time, so the targets differ by exactly v_t * (t_ecos - t_libcosim) (2.0e-10 m at
  600 s, checked to rounding); the UAVs, at most 20 m/s over the ground, by about that speed
  times the clock offset (measured 9e-10 m at 600 s, 1.8e-9 m at 900 s).
- The paper sets. Around a moving target no survivor flies a constant airspeed (its speed
  relative to the target varies around the orbit, docs/guidance.md section 7: the airspeeds swing
  between about 10.3 and 13.6 m/s), so "the survivors settle at V*" is checked where it is exact,
  with the target standing (motion = stationary set over the shipped set), and around the moving
  target through what stays exact there: the interactions xt_i = en_i - ep_i telescope over the
  chain, so their mean over the survivors is (sum over links of dp_head - dn_tail) / 3 at every
  instant, whatever the target does: x* = (D3 - D2) / 3 without adaptation (V* = law(x*)), and
  with adaptation the new link's inconsistency decays at least as exp(-sigma_min (t - 300)), so
  the mean goes to 0 (law(0) = V0).
"""

import functools
import math
from pathlib import Path

import numpy as np
import pytest
import fmpy.ssp.ssd as ssd
from ecospy import EcosSimulation
from fmpy.ssp.simulation import simulate_ssp
from libcosimpy.CosimEnums import CosimVariableType
from libcosimpy.CosimExecution import CosimExecution
from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
from libcosimpy.CosimObserver import CosimObserver

from conftest import N_UAVS, REPO_ROOT, post_loss_speed_chain_lose_3, speed_law

FMU_DIR = REPO_ROOT / "target" / "fmu"
SSP = FMU_DIR / "UavFormationSystem.ssp"
SETS = ("nominal", "paper_no_adaptation", "paper_adaptation")
STEP = 0.1
STEP_NS = 100_000_000  # libcosim counts time in integer nanoseconds
SAMPLES = tuple(range(6000, 9001, 100))  # step counts: t = 600 .. 900 s every 10 s
ORBIT = 1e-6
TARGET_SPEED = 3.0
LOST = 3
UAVS = range(1, N_UAVS + 1)
PER_UAV = ("north", "east", "radius", "airspeed", "interaction", "desired_next", "desired_prev", "alive")
VALUES = (
    ["target.north", "target.east", "target.velocity_north", "target.velocity_east", "formation.alive_count"]
    + [f"formation.uav[{i}].{q}" for i in UAVS for q in PER_UAV]
)


def osp_file(set_name):
    return FMU_DIR / ("OspSystemStructure.xml" if set_name == "nominal" else f"OspSystemStructure.{set_name}.xml")


@pytest.fixture(scope="module", autouse=True)
def shipped():
    missing = [p for p in [SSP] + [osp_file(s) for s in SETS] if not p.is_file()]
    assert not missing, f"{missing} missing: build them with `cargo run --release --bin build_fmu`"


def shipped_sets():
    """{set: {component: [(name, type, value)]}} from the .ssp's component-level bindings."""
    out = {}
    for c in ssd.read_ssd(str(SSP)).system.elements:  # read_ssd validates against the SSP 1.0 schema
        for b in c.parameterBindings:
            for s in b.parameterValues:
                out.setdefault(s.name, {})[c.name] = [(p.name, p.type, p.value) for p in s.parameters]
    return out


def fmpy_parameter_set(name, **changes):
    """The shipped set `name` as fmpy's simulate_ssp takes it: one ParameterSet with hierarchical
    names (component.variable); fmpy does not apply the SSD's bindings itself."""
    values = [(f"{c}.{n}", t, changes.get(f"{c}.{n}", v)) for c, ps in shipped_sets()[name].items() for n, t, v in ps]
    return ssd.ParameterSet(name=name, parameters=[ssd.Parameter(name=n, type=t, value=v) for n, t, v in values])


# ------------------------------------------------------------------------------------ engines
@functools.lru_cache(maxsize=None)
def run_libcosim(path, overrides=(), samples=SAMPLES, ssp=False):
    """Samples {name: value} after each step count of `samples`; `overrides` are
    (component, variable, int) initial values set after loading the file."""
    log_output_level(CosimLogLevel.ERROR)
    ex = CosimExecution.from_ssp_file(str(path)) if ssp else CosimExecution.from_osp_config_file(str(path))
    slaves = {s.name.decode(): s.index for s in ex.slave_infos()}
    refs = {c: {v.name.decode(): (v.reference, v.type) for v in ex.slave_variables(i)} for c, i in slaves.items()}
    for component, name, value in overrides:
        assert ex.integer_initial_value(slaves[component], refs[component][name][0], value)
    observer = CosimObserver.create_last_value()
    ex.add_observer(observer)
    getters = {
        CosimVariableType.REAL.value: observer.last_real_values,
        CosimVariableType.INTEGER.value: observer.last_integer_values,
        CosimVariableType.BOOLEAN.value: observer.last_boolean_values,
    }
    rows = []
    for k in samples:
        assert ex.simulate_until(k * STEP_NS)
        row = {"time": k * STEP}
        for name in VALUES:
            component, variable = name.split(".", 1)
            ref, vtype = refs[component][variable]
            row[name] = getters[vtype](slaves[component], [ref])[0]
        rows.append(row)
    return rows


@functools.lru_cache(maxsize=None)
def run_ecos(parameter_set, samples=SAMPLES, values=None):
    """Ecos with the .ssp and a named parameter set (None: `values`, (component, variable, value)
    set before init); stepped by step count: step_until(t) compares an accumulated clock with t
    and can take one step more."""
    sim = EcosSimulation(step_size=STEP, ssp_path=str(SSP))
    for component, name, value in values or ():
        setter = sim.set_integer if isinstance(value, int) else sim.set_real
        setter(f"{component}::{name}", value)
    sim.init(parameter_set=parameter_set)
    rows, done = [], 0
    for k in samples:
        sim.step(k - done)
        done = k
        row = {"time": sim.get_time()}
        for name in VALUES:
            identifier = name.replace(".", "::", 1)
            if name.endswith(".alive"):
                row[name] = sim.get_bool(identifier)
            elif name.endswith("alive_count"):
                row[name] = sim.get_integer(identifier)
            else:
                row[name] = sim.get_real(identifier)
        rows.append(row)
    sim.terminate()
    sim.free()
    return rows


@functools.lru_cache(maxsize=None)
def run_fmpy(parameter_set_name, stop_time=600.0, **changes):
    return simulate_ssp(str(SSP), stop_time=stop_time, step_size=STEP,
                        parameter_set=fmpy_parameter_set(parameter_set_name, **changes))


def survivors(set_name):
    return [i for i in UAVS if set_name == "nominal" or i != LOST]


def orbit_deviations(row, uavs):
    """|d - rho| of each UAV, d measured from the target's own outputs."""
    tn, te = row["target.north"], row["target.east"]
    return [abs(math.hypot(row[f"formation.uav[{i}].north"] - tn, row[f"formation.uav[{i}].east"] - te) - 100.0)
            for i in uavs]


def assert_orbits(rows, set_name, params):
    assert params["rho"] == 100.0
    for row in rows:
        deviations = orbit_deviations(row, survivors(set_name))
        assert max(deviations) < ORBIT, (row["time"], deviations)
        tn, te = row["target.north"], row["target.east"]
        for i in survivors(set_name):
            d = math.hypot(row[f"formation.uav[{i}].north"] - tn, row[f"formation.uav[{i}].east"] - te)
            assert abs(row[f"formation.uav[{i}].radius"] - d) < 1e-9, "uav[i].radius is measured around the target"
        assert row["target.velocity_north"] == pytest.approx(TARGET_SPEED, abs=1e-15)


# ------------------------------------------------------------------------------------ the files
def test_the_ssp_validates_and_carries_the_sets_with_the_default_bound_first_and_last():
    root = ssd.read_ssd(str(SSP))  # SSP 1.0 schema validation of the SSD and of every SSV
    components = {c.name: c for c in root.system.elements}
    assert {n: c.source for n, c in components.items()} == {
        "target": "resources/MovingTarget.fmu", "formation": "resources/UavFormation.fmu"}
    for c in components.values():
        names = [s.name for b in c.parameterBindings for s in b.parameterValues]
        assert names == ["nominal", "paper_no_adaptation", "paper_adaptation", "nominal"], names
    connections = {(c.startElement, c.startConnector, c.endElement, c.endConnector) for c in root.system.connections}
    assert connections == {("target", a, "formation", b) for a, b in (
        ("north", "target_north"), ("east", "target_east"), ("velocity_north", "target_velocity_north"),
        ("velocity_east", "target_velocity_east"))}
    sets = {name: {f"{c}.{n}": v for c, ps in by_component.items() for n, _, v in ps}
            for name, by_component in shipped_sets().items()}
    common = {"target.motion": "1", "target.speed": "3.0", "formation.uav_model": "1", "formation.loss_time": "300.0"}
    assert sets["nominal"] == {**common, "formation.lost_uav": "0", "formation.adaptation": "1"}
    assert sets["paper_no_adaptation"] == {**common, "formation.lost_uav": "3", "formation.adaptation": "0"}
    assert sets["paper_adaptation"] == {**common, "formation.lost_uav": "3", "formation.adaptation": "1"}


def test_the_ssp_holds_the_freshly_built_fmus_byte_for_byte():
    import datetime
    import os
    import zipfile

    # Every entry carries one time: SOURCE_DATE_EPOCH (clamped to the zip range, even seconds)
    # if the build had it, else 1980-01-01 00:00:00.
    epoch = os.environ.get("SOURCE_DATE_EPOCH")
    t = datetime.datetime.fromtimestamp(min(max(int(epoch), 315_532_800), 4_354_819_198), datetime.timezone.utc) \
        if epoch else datetime.datetime(1980, 1, 1)
    expected = (t.year, t.month, t.day, t.hour, t.minute, t.second // 2 * 2)
    with zipfile.ZipFile(SSP) as z:
        for name in ("MovingTarget.fmu", "UavFormation.fmu"):
            assert z.read(f"resources/{name}") == (FMU_DIR / name).read_bytes(), (
                f"{name} was rebuilt alone after the systems: `cargo run --release --bin build_fmu` rebuilds all")
        assert {i.date_time for i in z.infolist()} == {expected}, "fixed zip times"


# ------------------------------------------------------------------------------------ orbits
def test_libcosim_runs_the_osp_system_and_the_formation_orbits_the_moving_target(params):
    rows = run_libcosim(osp_file("nominal"))
    assert_orbits(rows, "nominal", params)
    # libcosim's clock is exact: the target is at 3 m/s * t to rounding.
    for row in rows:
        assert abs(row["target.north"] - TARGET_SPEED * row["time"]) <= 2 * math.ulp(row["target.north"])
    assert all(row["formation.alive_count"] == N_UAVS for row in rows)


def test_libcosim_loads_the_ssp_as_well_and_its_default_set_is_the_osp_default():
    """libcosim's SSP loader applies a component's first binding by default: nominal, the same
    system as OspSystemStructure.xml, so the two runs are bit-identical."""
    assert run_libcosim(SSP, samples=(6000,), ssp=True) == run_libcosim(osp_file("nominal"), samples=(6000,))


def test_ecos_runs_the_ssp_with_a_parameter_set_and_the_formation_orbits_the_moving_target(params):
    rows = run_ecos("nominal")
    assert_orbits(rows, "nominal", params)
    # Ecos adds up its step: after 6000 steps its clock (and the FMUs') is 6.8e-11 s ahead.
    assert rows[0]["time"] != 600.0 and abs(rows[0]["time"] - 600.0) < 1e-9
    for row in rows:
        assert abs(row["target.north"] - TARGET_SPEED * row["time"]) <= 2 * math.ulp(row["target.north"])


def test_fmpy_runs_the_ssp_and_the_formation_orbits_the_moving_target(params):
    result = run_fmpy("nominal")
    last = {name: result[name][-1] for name in result.dtype.names}
    # fmpy records a step's outputs under the time the step started: the last row is t = 600 s.
    assert last["time"] == pytest.approx(600.0 - STEP, abs=1e-9)
    deviations = orbit_deviations(last, UAVS)
    assert max(deviations) < 1.0, deviations  # the orbit criterion
    assert max(deviations) < ORBIT, deviations  # and the invariant circle's bound (see the docstring)
    # fmpy adds up its step like Ecos, so the two have the same clock: the target is identical.
    ecos = run_ecos("nominal", samples=(6000,))[0]
    assert (last["target.north"], last["target.east"]) == (ecos["target.north"], ecos["target.east"])


def test_fmpy_differs_from_ecos_only_by_its_zero_initialized_first_step():
    """With a standing target at the origin the zeros fmpy starts its connectors with are the
    target's true outputs, and fmpy and Ecos (same clock, same inputs) are bit-identical. Around
    the moving target the formation's first step sees velocity 0 instead of 3 m/s: the orbit is
    unaffected (above), but the formation's phase along it keeps a shift of a few centimetres
    (measured 2.2 to 3.3 cm at 600 s), which is why fmpy is not compared with libcosim or Ecos on
    positions."""
    result = run_fmpy("nominal", **{"target.motion": "0"})
    # Ecos: the same values set by hand (a value set before init() would lose to a named set).
    values = tuple((c, n, 0 if n == "motion" else float(v) if t == "Real" else int(v))
                   for c, ps in shipped_sets()["nominal"].items() for n, t, v in ps)
    ecos = run_ecos(None, samples=(6000,), values=values)[0]
    assert ecos["target.north"] == 0.0 and result["target.north"][-1] == 0.0
    for i in UAVS:
        for q in ("north", "east", "airspeed"):
            assert result[f"formation.uav[{i}].{q}"][-1] == ecos[f"formation.uav[{i}].{q}"], (i, q)
    moving = run_fmpy("nominal")
    ecos_moving = run_ecos("nominal", samples=(6000,))[0]
    shifts = [math.hypot(moving[f"formation.uav[{i}].north"][-1] - ecos_moving[f"formation.uav[{i}].north"],
                         moving[f"formation.uav[{i}].east"][-1] - ecos_moving[f"formation.uav[{i}].east"])
              for i in UAVS]
    # Below the target's travel in that one step (v_t h = 0.3 m), and not zero: the first step matters.
    assert all(0.0 < s < TARGET_SPEED * STEP for s in shifts), shifts


# ------------------------------------------------------------------------------------ agreement
@pytest.mark.parametrize("set_name", SETS)
def test_libcosim_and_ecos_agree_with_the_same_parameter_set(set_name, params):
    cosim, ecos = run_libcosim(osp_file(set_name)), run_ecos(set_name)
    assert_orbits(cosim, set_name, params)
    assert_orbits(ecos, set_name, params)
    for a, b in zip(cosim, ecos):
        offset = b["time"] - a["time"]  # Ecos's accumulated clock minus libcosim's exact one
        assert 0 < offset < 1e-9
        moved = b["target.north"] - a["target.north"]
        assert abs(moved) < 1e-9
        assert abs(moved - TARGET_SPEED * offset) <= 4 * math.ulp(a["target.north"]), "the clocks explain it all"
        assert b["target.east"] == a["target.east"] == 0.0
        for i in UAVS:
            d = math.hypot(b[f"formation.uav[{i}].north"] - a[f"formation.uav[{i}].north"],
                           b[f"formation.uav[{i}].east"] - a[f"formation.uav[{i}].east"])
            assert d < 1e-6, (a["time"], i, d)
        assert a["formation.alive_count"] == b["formation.alive_count"] == len(survivors(set_name))
        assert [a[f"formation.uav[{i}].alive"] for i in UAVS] == [b[f"formation.uav[{i}].alive"] for i in UAVS]


# ------------------------------------------------------------------------------------ the paper sets
def test_paper_no_adaptation_keeps_the_mean_interaction_at_x_star_around_the_moving_target(params):
    x_star = (params["D[3]"] - params["D[2]"]) / 3
    for engine in (run_libcosim(osp_file("paper_no_adaptation")), run_ecos("paper_no_adaptation")):
        for row in engine:
            assert row[f"formation.uav[{LOST}].alive"] in (False, 0)
            # Without adaptation the copies of the new link 2 -> 4 stay at the pattern's values.
            assert row["formation.uav[2].desired_next"] == pytest.approx(params["D[2]"], abs=1e-15)
            assert row["formation.uav[4].desired_prev"] == pytest.approx(params["D[3]"], abs=1e-15)
            mean = np.mean([row[f"formation.uav[{i}].interaction"] for i in survivors("paper_no_adaptation")])
            # The telescoping identity is exact but for the rounding of three wraps and a sum (1e-15).
            assert abs(mean - x_star) < 1e-12, (row["time"], mean, x_star)
            assert speed_law(mean, params) == pytest.approx(post_loss_speed_chain_lose_3(params), abs=1e-12)


def test_paper_adaptation_removes_the_inconsistency_around_the_moving_target(params, defaults):
    # Each link's inconsistency delta = dp_head - dn_tail equals en_tail - ep_head, and
    # d(delta)/dt = a_s (atan(tau_p ep_head) - atan(tau_p (ep_head + delta))): it shrinks at least
    # at the smallest slope of a_s atan(tau_p e) over |e| <= pi, sigma_min.
    a_s, tau_p = defaults["a_s"], params["tau_p"]
    sigma_min = a_s * tau_p / (1 + (tau_p * math.pi) ** 2)
    delta0 = abs(params["D[3]"] - params["D[2]"])
    for engine in (run_libcosim(osp_file("paper_adaptation")), run_ecos("paper_adaptation")):
        for row in engine:
            bound = delta0 * math.exp(-sigma_min * (row["time"] - params["loss_time"]))
            delta = row["formation.uav[4].desired_prev"] - row["formation.uav[2].desired_next"]
            assert abs(delta) <= bound + 1e-15, (row["time"], delta, bound)
            # Link 1 -> 2 started consistent and stays so, bit for bit.
            assert row["formation.uav[1].desired_next"] == row["formation.uav[2].desired_prev"]
            mean = np.mean([row[f"formation.uav[{i}].interaction"] for i in survivors("paper_adaptation")])
            assert abs(mean - delta / 3) < 1e-12
            assert abs(speed_law(mean, params) - params["V0"]) < 1e-6
        # The copies did move: the formation adopted a new pattern.
        assert abs(engine[-1]["formation.uav[2].desired_next"] - params["D[2]"]) > 0.1


@pytest.mark.parametrize("set_name", ["paper_no_adaptation", "paper_adaptation"])
def test_the_paper_sets_with_a_standing_target_settle_at_v_star_and_v0(set_name, params):
    """The shipped set with the MovingTarget standing (motion = 0 set over it in libcosim): the
    survivors fly one constant airspeed, V* without adaptation and V0 with it. At 900 s (600 s after
    the loss) the transient is below 1e-10 m/s (it decays at >= 0.059 1/s, docs/derivation.md);
    measured 1.1e-13 and 3.3e-12 m/s."""
    rows = run_libcosim(osp_file(set_name), overrides=(("target", "motion", 0),), samples=(9000,))
    row = rows[-1]
    assert (row["target.north"], row["target.east"]) == (0.0, 0.0), "the override replaced the set's motion"
    expected = post_loss_speed_chain_lose_3(params) if set_name == "paper_no_adaptation" else params["V0"]
    speeds = [row[f"formation.uav[{i}].airspeed"] for i in survivors(set_name)]
    assert all(abs(v - expected) < 1e-9 for v in speeds), (speeds, expected)
    assert max(orbit_deviations(row, survivors(set_name))) < ORBIT


def report():
    """The numbers of docs/systems.md: `cd tests/python && ../../.venv/bin/python test_systems.py`."""
    def distance(a, b, i):
        return math.hypot(b[f"formation.uav[{i}].north"] - a[f"formation.uav[{i}].north"],
                          b[f"formation.uav[{i}].east"] - a[f"formation.uav[{i}].east"])

    for s in SETS:
        cosim, ecos = run_libcosim(osp_file(s)), run_ecos(s)
        orbit = [max(max(orbit_deviations(r, survivors(s))) for r in rows) for rows in (cosim, ecos)]
        uav = [max(distance(a, b, i) for i in UAVS) for a, b in zip(cosim, ecos)]
        speeds = [r[f"formation.uav[{i}].airspeed"] for r in cosim for i in survivors(s)]
        print(f"{s}: max |d - rho| over 600..900 s: libcosim {orbit[0]:.2g} m, Ecos {orbit[1]:.2g} m; "
              f"Ecos clock - libcosim clock: {ecos[0]['time'] - 600:.3g} s at 600 s, {ecos[-1]['time'] - 900:.3g} s at 900 s; "
              f"target difference {ecos[0]['target.north'] - cosim[0]['target.north']:.3g} m at 600 s, "
              f"{ecos[-1]['target.north'] - cosim[-1]['target.north']:.3g} m at 900 s; "
              f"UAV positions {uav[0]:.2g} m at 600 s, {max(uav):.2g} m max; "
              f"survivors' airspeeds {min(speeds):.2f} to {max(speeds):.2f} m/s")
    last = run_fmpy("nominal")
    last = {n: last[n][-1] for n in last.dtype.names}
    ecos = run_ecos("nominal", samples=(6000,))[0]
    print(f"fmpy nominal at 600 s: max |d - rho| {max(orbit_deviations(last, UAVS)):.2g} m; shift against Ecos "
          + ", ".join(f"{distance(last, ecos, i):.3f}" for i in UAVS) + " m")
    for s in ("paper_no_adaptation", "paper_adaptation"):
        row = run_libcosim(osp_file(s), overrides=(("target", "motion", 0),), samples=(9000,))[-1]
        print(f"{s}, standing target, 900 s: airspeeds " + ", ".join(
            f"{row[f'formation.uav[{i}].airspeed']!r}" for i in survivors(s)))
    row = run_libcosim(osp_file("paper_adaptation"))[0]
    print(f"paper_adaptation at 600 s: link 2 -> 4 inconsistency "
          f"{row['formation.uav[4].desired_prev'] - row['formation.uav[2].desired_next']:.3g} rad")


if __name__ == "__main__":
    report()
