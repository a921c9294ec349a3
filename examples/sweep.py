"""Parameter sweeps of UavFormation.fmu on Dask distributed.

    .venv/bin/python examples/sweep.py --lost-uav 3 --loss-time 200 300 400 --tau-p 0.05 0.1 0.2
    .venv/bin/python examples/sweep.py --lost-uav 3 --adaptation off after_loss --uav-model kinematic
    .venv/bin/python examples/sweep.py --scheduler tcp://HOST:8786 ...   # an existing cluster

Without --scheduler a LocalCluster (one single-threaded worker process per core) runs the sweep.
Every combination of the listed values (loss time, tau_p, lost UAV, wind, adaptation, aircraft
model, topology) is one task: the FMU driven by fmpy's FMU2Slave on the DefaultExperiment grid
exactly as simulate_fmu drives it, returning the final values (without recording every step). The
FMU travels to the workers as bytes (scattered once, unpacked once per worker), so the workers need
fmpy but no shared file system.

The results are a tidy table, one row per run, written to results/sweep.csv (and printed): the
columns COLUMNS below, i.e. the run's number, every sweepable parameter with the value the run used
(the FMU's default where the sweep does not set it; choices as their codes), the grid, and the run's
final values. Floats are written in Python's repr, so they read back exactly. (No Parquet: that
would need pyarrow, which requirements.txt does not carry; any dataframe library reads the CSV.)
"""

from __future__ import annotations

import argparse
import csv
import hashlib
import itertools
import math
import tempfile
from pathlib import Path

from dask.distributed import Client, LocalCluster, get_worker, progress

from choices import choice_codes, parse_choice

ROOT = Path(__file__).resolve().parents[1]
N_UAVS = 4

# The sweepable parameters (FMU variable names; choices as codes), in the table's order.
PARAMETERS = ["lost_uav", "loss_time", "adaptation", "tau_p", "uav_model", "topology", "wind_north"]
# A run's final values (at stop_time): survivors, each UAV's airspeed (empty for a lost UAV), the
# survivors' mean, min and max airspeed, the largest |error_next| among them and the objective E.
RESULTS = (["alive_count", "alive"] + [f"airspeed_{i}" for i in range(1, N_UAVS + 1)]
           + ["mean_airspeed", "min_airspeed", "max_airspeed", "max_abs_error", "E"])
COLUMNS = ["run"] + PARAMETERS + ["stop_time", "step"] + RESULTS


def _unpacked_fmu(fmu_bytes: bytes) -> str:
    """The FMU unpacked once per worker process (keyed by its hash; also works off a worker)."""
    import fmpy

    try:
        holder = get_worker()
    except ValueError:  # called directly, not in a Dask task
        holder = _unpacked_fmu
    cache = holder.__dict__.setdefault("uavformation_fmus", {})
    key = hashlib.sha256(fmu_bytes).hexdigest()
    if key not in cache:
        path = Path(tempfile.mkdtemp(prefix="uavformation-")) / "UavFormation.fmu"
        path.write_bytes(fmu_bytes)
        cache[key] = fmpy.extract(str(path))
    return cache[key]


def final_values(unzipdir: str, start_values: dict, stop_time: float, step: float, names: list[str]) -> dict:
    """The values of `names` at `stop_time`: the FMU driven on the grid 0, step, 2 step, ... as
    fmpy's simulate_fmu drives it (setupExperiment with the stop time, start values in
    Instantiated, the communication points start + n step, the same isclose rule at the end),
    without recording every step: a sweep needs the final values only, so it pays for the model
    and not for a recorder (docs/performance.md). The results are those of simulate_fmu, bit for
    bit (tests/python/test_sweep.py)."""
    from math import isclose

    from fmpy import read_model_description
    from fmpy.fmi2 import FMU2Slave

    md = read_model_description(unzipdir)
    variables = {v.name: v for v in md.modelVariables}
    fmu = FMU2Slave(guid=md.guid, unzipDirectory=unzipdir, modelIdentifier=md.coSimulation.modelIdentifier,
                    instanceName="sweep")
    fmu.instantiate()
    try:
        fmu.setupExperiment(startTime=0.0, stopTime=stop_time)
        for name, value in start_values.items():
            v = variables[name]
            if v.type == "Real":
                fmu.setReal([v.valueReference], [float(value)])
            elif v.type == "Boolean":
                fmu.setBoolean([v.valueReference], [bool(value)])
            else:
                fmu.setInteger([v.valueReference], [int(value)])
        fmu.enterInitializationMode()
        fmu.exitInitializationMode()
        time, n = 0.0, 0
        while not (time > stop_time or isclose(time, stop_time)):
            next_point = (n + 1) * step
            if next_point > stop_time and not isclose(next_point, stop_time):
                break
            fmu.doStep(currentCommunicationPoint=time, communicationStepSize=next_point - time)
            time, n = next_point, n + 1
        out = {}
        for name in names:
            v = variables[name]
            get = {"Real": fmu.getReal, "Boolean": fmu.getBoolean}.get(v.type, fmu.getInteger)
            out[name] = get([v.valueReference])[0]
        fmu.terminate()
    finally:
        fmu.freeInstance()
    return out


def simulate_point(fmu_bytes: bytes, start_values: dict, stop_time: float, step: float) -> dict:
    """One sweep point: its final values (the RESULTS columns)."""
    outputs = [f"uav[{i}].{q}" for i in range(1, N_UAVS + 1) for q in ("airspeed", "alive", "error_next")]
    r = final_values(_unpacked_fmu(fmu_bytes), start_values, stop_time, step, outputs + ["E", "alive_count"])
    alive = [i for i in range(1, N_UAVS + 1) if r[f"uav[{i}].alive"]]
    speeds = [float(r[f"uav[{i}].airspeed"]) for i in alive]
    return {
        "alive_count": int(r["alive_count"]),
        "alive": " ".join(map(str, alive)),
        **{f"airspeed_{i}": (float(r[f"uav[{i}].airspeed"]) if i in alive else None)
           for i in range(1, N_UAVS + 1)},
        "mean_airspeed": sum(speeds) / len(speeds),
        "min_airspeed": min(speeds),
        "max_airspeed": max(speeds),
        "max_abs_error": max(abs(float(r[f"uav[{i}].error_next"])) for i in alive),
        "E": float(r["E"]),
    }


def parameter_defaults(fmu_bytes: bytes) -> dict:
    """The FMU's start values of PARAMETERS (Real as float, Integer as int)."""
    from fmpy import read_model_description

    variables = {v.name: v for v in read_model_description(_unpacked_fmu(fmu_bytes)).modelVariables}
    return {p: (float if variables[p].type == "Real" else int)(variables[p].start) for p in PARAMETERS}


def table(points: list[dict], results: list[dict], defaults: dict, stop_time: float, step: float) -> list[dict]:
    """The tidy table: one row per run, COLUMNS in order."""
    unknown = {k for p in points for k in p} - set(PARAMETERS)
    if unknown:
        raise ValueError(f"not sweepable parameters: {sorted(unknown)} (PARAMETERS: {PARAMETERS})")
    return [{"run": k, **{p: point.get(p, defaults[p]) for p in PARAMETERS}, "stop_time": stop_time, "step": step,
             **result} for k, (point, result) in enumerate(zip(points, results))]


def write_csv(rows: list[dict], path: Path):
    """The table as CSV (floats in repr, so they read back exactly; a lost UAV's airspeed empty)."""
    path.parent.mkdir(parents=True, exist_ok=True)
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=COLUMNS)
        w.writeheader()
        w.writerows(rows)


def grid(**axes) -> list[dict]:
    """Every combination of the given parameter lists (axes with None are left at the FMU default)."""
    names = [k for k, v in axes.items() if v]
    return [dict(zip(names, values)) for values in itertools.product(*(axes[k] for k in names))]


def run_sweep(client: Client, fmu_bytes: bytes, points: list[dict], stop_time=900.0, step=0.1,
              show_progress=False) -> list[dict]:
    """Every point on the cluster; the table's rows come back in the order of `points`. With
    `show_progress`, Dask's progress bar shows the runs as they finish."""
    fmu_future = client.scatter(fmu_bytes, broadcast=True)
    futures = [client.submit(simulate_point, fmu_future, p, stop_time, step, pure=False) for p in points]
    if show_progress:
        progress(futures)
        print()
    return table(points, client.gather(futures), parameter_defaults(fmu_bytes), stop_time, step)


def main():
    ap = argparse.ArgumentParser(description="Sweep UavFormation.fmu parameters on Dask distributed")
    ap.add_argument("--fmu", default=str(ROOT / "target" / "fmu" / "UavFormation.fmu"))
    ap.add_argument("--scheduler", help="address of a running Dask scheduler (default: a LocalCluster)")
    ap.add_argument("--loss-time", type=float, nargs="*")
    ap.add_argument("--tau-p", type=float, nargs="*")
    ap.add_argument("--lost-uav", type=int, nargs="*")
    ap.add_argument("--wind-north", type=float, nargs="*")
    ap.add_argument("--adaptation", nargs="*", help="off, after_loss, always (or the codes 0, 1, 2)")
    ap.add_argument("--uav-model", nargs="*", help="kinematic, six_dof (or the codes 1, 2)")
    ap.add_argument("--topology", nargs="*", help="chain, ring (or the codes 1, 2)")
    ap.add_argument("--stop-time", type=float, default=900.0)
    ap.add_argument("--step", type=float, default=0.1, help="communication step (default: the DefaultExperiment's)")
    ap.add_argument("--out", default=str(ROOT / "results" / "sweep.csv"))
    args = ap.parse_args()
    codes = choice_codes(args.fmu)

    def choice(variable, values):
        return [parse_choice(codes, variable, v) for v in values] if values else None

    points = grid(loss_time=args.loss_time, tau_p=args.tau_p, lost_uav=args.lost_uav,
                  wind_north=args.wind_north, adaptation=choice("adaptation", args.adaptation),
                  uav_model=choice("uav_model", args.uav_model), topology=choice("topology", args.topology)) or [{}]
    fmu_bytes = Path(args.fmu).read_bytes()
    if args.scheduler:
        client = Client(args.scheduler)
    else:
        client = Client(LocalCluster(threads_per_worker=1, dashboard_address=None))
    with client:
        print(f"{len(points)} runs on {client}")
        rows = run_sweep(client, fmu_bytes, points, stop_time=args.stop_time, step=args.step, show_progress=True)
    write_csv(rows, Path(args.out))
    print(" | ".join(COLUMNS))
    for row in rows:
        print(" | ".join(f"{row[k]:.6g}" if isinstance(row[k], float) and not math.isnan(row[k])
                         else "-" if row[k] is None else str(row[k]) for k in COLUMNS))
    print(f"wrote {args.out} ({len(rows)} runs)")


if __name__ == "__main__":
    main()
