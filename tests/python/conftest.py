"""Shared fixtures for the fmpy-driven tests of UavFormation.fmu.

The FMU is found through the environment variable ``UAVFORMATION_FMU``; without it the tests use
``<repo root>/target/fmu/UavFormation.fmu`` (repo root = two levels above this folder), which is
where ``cargo run --release --bin build_fmu`` writes it. A missing FMU makes the tests fail (never
skip): a test run that silently tested nothing would look green.

Everything that simulates goes through :func:`simulate` (fixture ``sim``), which runs fmpy's
``simulate_fmu`` on the DefaultExperiment grid (0..900 s, communication step 0.1 s) and caches the
result per set of start values, so several tests can share one 900 s run.

Direct FMI access (state save/restore, serialization, error paths) goes through
:class:`Instance`, a thin wrapper around ``fmpy.fmi2.FMU2Slave`` that records every message the FMU
sends to the logger callback.
"""

from __future__ import annotations

import math
import os
import shutil
import tempfile
from ctypes import byref, c_void_p, cast
from pathlib import Path

import numpy as np
import pytest

import fmpy
from fmpy import read_model_description, simulate_fmu
from fmpy.fmi2 import (
    FMU2Slave,
    fmi2CallbackAllocateMemoryTYPE,
    fmi2CallbackFreeMemoryTYPE,
    fmi2CallbackFunctions,
    fmi2CallbackLoggerTYPE,
)

REPO_ROOT = Path(__file__).resolve().parents[2]
DEFAULT_FMU = REPO_ROOT / "target" / "fmu" / "UavFormation.fmu"
N_UAVS = 4

# Codes of the Integer choices (docs/interface.md).
KINEMATIC = 1
CHAIN, RING = 1, 2
ADAPT_OFF, ADAPT_AFTER_LOSS, ADAPT_ALWAYS = 0, 1, 2
SIGMOID_ATAN, SIGMOID_TANH = 1, 2

# The paper's scenario: UAV 3 lost at loss_time (300 s). The FMU schedules no loss by default
# (lost_uav = 0), so the tests that reproduce the paper set it, through simulate() and
# Instance.setup(), unless they give lost_uav themselves.
PAPER_LOST_UAV = 3


def fmu_location() -> Path:
    """The FMU under test. ``UAVFORMATION_FMU`` redirects the suite to another build; the test
    command (scripts/test.sh) unsets it, and the session header names the FMU in use."""
    return Path(os.environ.get("UAVFORMATION_FMU", str(DEFAULT_FMU)))


def pytest_report_header(config):
    override = os.environ.get("UAVFORMATION_FMU")
    where = f"UAVFORMATION_FMU={override}" if override else "the default build"
    return f"UavFormation FMU under test: {fmu_location()} ({where})"


def missing_fmu_message(path: Path) -> str:
    return (
        f"UavFormation.fmu not found at {path}. Build it with `cargo run --release --bin build_fmu` "
        f"in the repository root, or point the environment variable UAVFORMATION_FMU at an FMU."
    )


@pytest.fixture(scope="session")
def fmu_path() -> Path:
    path = fmu_location()
    if not path.is_file():
        pytest.fail(missing_fmu_message(path), pytrace=False)
    return path


@pytest.fixture(scope="session")
def unzipdir(fmu_path):
    """The FMU extracted once for the whole session (simulate_fmu and FMU2Slave both accept it)."""
    directory = str(fmpy.extract(str(fmu_path)))
    yield directory
    shutil.rmtree(directory, ignore_errors=True)


@pytest.fixture(scope="session")
def md(fmu_path):
    """The parsed modelDescription.xml (fmpy validates it against the schema while reading)."""
    return read_model_description(str(fmu_path), validate=True)


@pytest.fixture(scope="session")
def variables(md):
    return {v.name: v for v in md.modelVariables}


@pytest.fixture(scope="session")
def defaults(variables):
    """Start values of the parameters as numbers (Real -> float, Integer -> int)."""
    out = {}
    for name, v in variables.items():
        if v.start is None:
            continue
        if v.type == "Real":
            out[name] = float(v.start)
        elif v.type in ("Integer", "Enumeration"):
            out[name] = int(v.start)
        elif v.type == "Boolean":
            out[name] = v.start in ("true", "1", True)
    return out


# ----------------------------------------------------------------------------------- analytics
def equilibrium_interaction(links, n_alive):
    """x* = sum over the current links of (dp_head - dn_tail) / N_alive.

    At a stationary pattern every alive UAV rotates at the same angular rate on the same orbit
    radius, so all fly the same airspeed; the speed law is strictly monotone in xt_i, so all xt_i
    are equal, and the sum of xt_i = en_i - ep_i over the agents telescopes to the sum over links
    of the two desired copies' difference (dp_head - dn_tail); the measured shifts cancel.
    ``links`` is a list of (dn_tail, dp_head) pairs.
    """
    return sum(dp_head - dn_tail for dn_tail, dp_head in links) / n_alive


def speed_law(x, p):
    """V = V0 + v_f (2/pi) atan(k_theta x), the speed command of model.md section 1 (unclamped)."""
    return p["V0"] + p["v_f"] * (2.0 / math.pi) * math.atan(p["k_theta"] * x)


def post_loss_speed_chain_lose_3(p):
    """Analytic common speed after losing UAV 3 of the 4-UAV chain, no adaptation.

    Links after re-linking: 1->2 keeps (dn_1, dp_2) = (D1, D1); 2->4 joins agent 2's copy
    dn_2 = D2 with agent 4's copy dp_4 = D3. So x* = ((D1 - D1) + (D3 - D2)) / 3.
    """
    d1, d2, d3 = p["D[1]"], p["D[2]"], p["D[3]"]
    x = equilibrium_interaction([(d1, d1), (d2, d3)], 3)
    return speed_law(x, p)


@pytest.fixture(scope="session")
def params(defaults):
    """The parameter defaults the analytic formulas need, read from the modelDescription."""
    names = ["V0", "v_f", "k_theta", "rho", "V_min", "V_max", "loss_time", "tau_p"]
    names += [f"D[{k}]" for k in range(1, N_UAVS + 1)]
    missing = [n for n in names if n not in defaults]
    assert not missing, f"parameters missing from modelDescription.xml: {missing}"
    return {n: defaults[n] for n in names}


# ----------------------------------------------------------------------------------- simulation
def experiment_grid(md):
    """(start, stop, step) of the DefaultExperiment.

    The step is passed to simulate_fmu as output_interval explicitly: left to itself fmpy doubles
    the interval until there are at most 1000 steps (0.1 s would become 1.6 s, and t = 300 would
    no longer be a communication point).
    """
    de = md.defaultExperiment
    return float(de.startTime), float(de.stopTime), float(de.stepSize)


class Result:
    """A simulate_fmu result with convenience accessors."""

    def __init__(self, data: np.ndarray):
        self.data = data
        self.time = data["time"]

    def __getitem__(self, name):
        return self.data[name]

    def index(self, t):
        i = int(np.argmin(np.abs(self.time - t)))
        assert abs(self.time[i] - t) < 1e-6, f"t = {t} is not on the communication grid"
        return i

    def at(self, name, t):
        return self.data[name][self.index(t)]

    def final(self, name):
        return self.data[name][-1]

    @property
    def names(self):
        return self.data.dtype.names


_cache: dict = {}


def simulate(unzipdir, md, start_values=None, input=None, stop_time=None, cache=True,
             force_kinematic=True):
    """Run the FMU through fmpy on the DefaultExperiment grid.

    Unless ``force_kinematic`` is False, ``uav_model`` = kinematic is set explicitly: the
    tolerances of these tests are those of the kinematic model, and six_dof is the default.
    """
    start_values = dict(start_values or {})
    if force_kinematic:
        start_values.setdefault("uav_model", KINEMATIC)
    start_values.setdefault("lost_uav", PAPER_LOST_UAV)
    start, stop, step = experiment_grid(md)
    if stop_time is not None:
        stop = stop_time
    key = (tuple(sorted(start_values.items())), stop, force_kinematic)
    if cache and input is None and key in _cache:
        return _cache[key]
    data = simulate_fmu(
        unzipdir,
        model_description=md,
        start_time=start,
        stop_time=stop,
        output_interval=step,
        start_values=start_values,
        input=input,
    )
    result = Result(data)
    if cache and input is None:
        _cache[key] = result
    return result


@pytest.fixture(scope="session")
def sim(unzipdir, md):
    def run(start_values=None, input=None, stop_time=None, cache=True, force_kinematic=True):
        return simulate(unzipdir, md, start_values, input, stop_time, cache, force_kinematic)

    return run


def survivors(lost):
    return [i for i in range(1, N_UAVS + 1) if i != lost]


# ----------------------------------------------------------------------------------- FMI access
# fmpy's native logger proxy (it formats the FMU's variadic message in C) keeps ONE target
# Python logger for the whole process: the last one registered with addLoggerProxy. So every
# Instance registers the same dispatcher, which routes each message by componentEnvironment to
# the Instance it belongs to (messages with an unknown environment, e.g. from simulate_fmu's
# default callbacks, are printed). The dispatcher lives as long as the process.
unrouted_messages: list = []


def _dispatch(env, instance_name, status, category, message):
    env_value = cast(env, c_void_p).value if env else None
    record = (
        status,
        (category or b"").decode("utf-8", "replace"),
        (message or b"").decode("utf-8", "replace"),
        env_value,
    )
    inst = Instance._by_environment.get(env_value)
    if inst is None:
        unrouted_messages.append(record)
        print(f"[FMU log, status {status}] {record[2]}")
    else:
        inst._record(*record)


_DISPATCH_LOGGER = fmi2CallbackLoggerTYPE(_dispatch)


def _add_logger_proxy(callbacks):
    from fmpy.logging import addLoggerProxy

    addLoggerProxy(byref(callbacks))


class Instance:
    """One FMU2Slave instance with a recording logger.

    ``messages`` collects (status, category, message, componentEnvironment) for every call the
    FMU makes to the logger callback.
    """

    _counter = 0
    _by_environment: dict = {}

    def __init__(self, unzipdir, md, logging_on=True, instance_name=None):
        Instance._counter += 1
        self.md = md
        self.vars = {v.name: v for v in md.modelVariables}
        self.messages: list[tuple[int, str, str, int | None]] = []
        self.environment = c_void_p(0xC0FFEE + Instance._counter)
        Instance._by_environment[self.environment.value] = self
        self.slave = FMU2Slave(
            guid=md.guid,
            unzipDirectory=unzipdir,
            modelIdentifier=md.coSimulation.modelIdentifier,
            instanceName=instance_name or f"uav_formation_{Instance._counter}",
        )
        callbacks = fmi2CallbackFunctions()
        callbacks.logger = _DISPATCH_LOGGER
        callbacks.allocateMemory = fmi2CallbackAllocateMemoryTYPE(fmpy.calloc)
        callbacks.freeMemory = fmi2CallbackFreeMemoryTYPE(fmpy.free)
        callbacks.componentEnvironment = self.environment
        _add_logger_proxy(callbacks)
        self.callbacks = callbacks
        self.slave.instantiate(callbacks=callbacks, loggingOn=logging_on)
        self.time = 0.0
        self.freed = False

    def _record(self, status, category, message, env_value):
        self.messages.append((status, category, message, env_value))

    def log_text(self):
        return "\n".join(m[2] for m in self.messages)

    def clear_log(self):
        self.messages.clear()

    # --- lifecycle
    def setup(self, start_values=None, start_time=0.0):
        """setupExperiment, enter initialization, set start values, exit initialization."""
        start_values = dict(start_values or {})
        start_values.setdefault("uav_model", KINEMATIC)
        start_values.setdefault("lost_uav", PAPER_LOST_UAV)
        self.slave.setupExperiment(startTime=start_time)
        self.slave.enterInitializationMode()
        for name, value in start_values.items():
            self.set(name, value)
        self.slave.exitInitializationMode()
        self.time = start_time
        return self

    def step(self, h, n=1):
        for _ in range(n):
            self.slave.doStep(currentCommunicationPoint=self.time, communicationStepSize=h)
            # Decimal communication points (290.0, not 290.00000000000563), as importers pass them.
            self.time = round(self.time + h, 9)

    def free(self):
        if not self.freed:
            self.freed = True
            try:
                self.slave.terminate()
            except Exception:
                pass
            self.slave.fmi2FreeInstance(self.slave.component)
            self.slave.freeLibrary()

    # --- values by name
    def vr(self, name):
        return self.vars[name].valueReference

    def set(self, name, value):
        v = self.vars[name]
        if v.type == "Real":
            self.slave.setReal([v.valueReference], [float(value)])
        elif v.type in ("Integer", "Enumeration"):
            self.slave.setInteger([v.valueReference], [int(value)])
        elif v.type == "Boolean":
            self.slave.setBoolean([v.valueReference], [bool(value)])
        else:
            raise TypeError(v.type)

    def get(self, name):
        v = self.vars[name]
        if v.type == "Real":
            return self.slave.getReal([v.valueReference])[0]
        if v.type in ("Integer", "Enumeration"):
            return self.slave.getInteger([v.valueReference])[0]
        if v.type == "Boolean":
            return self.slave.getBoolean([v.valueReference])[0]
        raise TypeError(v.type)

    def outputs(self):
        """Every output, read in one call per type, as one tuple (for exact comparisons)."""
        outs = [v for v in self.md.modelVariables if v.causality == "output"]
        reals = [v.valueReference for v in outs if v.type == "Real"]
        ints = [v.valueReference for v in outs if v.type in ("Integer", "Enumeration")]
        bools = [v.valueReference for v in outs if v.type == "Boolean"]
        values = []
        if reals:
            values += list(self.slave.getReal(reals))
        if ints:
            values += list(self.slave.getInteger(ints))
        if bools:
            values += [bool(b) for b in self.slave.getBoolean(bools)]
        return tuple(values)


@pytest.fixture
def make_instance(unzipdir, md):
    """Factory for Instance objects; every instance is freed at the end of the test."""
    created = []

    def make(md=md, **kwargs):
        inst = Instance(unzipdir, md, **kwargs)
        created.append(inst)
        return inst

    yield make
    for inst in created:
        inst.free()


def wrap(a):
    """Map an angle into (-pi, pi]."""
    w = math.fmod(a + math.pi, 2 * math.pi)
    if w < 0:
        w += 2 * math.pi
    w -= math.pi
    return math.pi if w == -math.pi else w


def np_wrap(a):
    w = np.mod(np.asarray(a) + np.pi, 2 * np.pi) - np.pi
    return np.where(w == -np.pi, np.pi, w)


def np_wrap2pi(a):
    return np.mod(np.asarray(a), 2 * np.pi)
