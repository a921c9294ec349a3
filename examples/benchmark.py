"""Wall time of the default experiment (0..900 s, communication step 0.1 s) through fmpy.

Prints, for every aircraft model the FMU offers, the median and spread of REPEAT runs of
simulate_fmu, and the time spent inside fmi2DoStep alone (measured with FMU2Slave over the same
grid), so that fmpy's own overhead can be told apart. Machines are shared and noisy: read the
medians, compare models within one run of this script.

    .venv/bin/python examples/benchmark.py [--fmu PATH] [--repeat 5]
"""

import argparse
import statistics
import time
from pathlib import Path

import fmpy
from fmpy import read_model_description, simulate_fmu
from fmpy.fmi2 import FMU2Slave

from choices import choice_codes

ROOT = Path(__file__).resolve().parents[1]


def models(fmu):
    """Every aircraft model the FMU offers, as (name, code), from its uav_model choice."""
    return sorted(choice_codes(fmu)["uav_model"].items(), key=lambda item: item[1])


def do_step_time(unzipdir, md, uav_model):
    vr = {v.name: v.valueReference for v in md.modelVariables}
    s = FMU2Slave(guid=md.guid, unzipDirectory=unzipdir, modelIdentifier="UavFormation", instanceName="bench")
    s.instantiate()
    s.setInteger([vr["uav_model"]], [uav_model])
    s.setupExperiment(startTime=0.0)
    s.enterInitializationMode()
    s.exitInitializationMode()
    t0 = time.perf_counter()
    for k in range(9000):
        s.doStep(k * 0.1, 0.1)
    elapsed = time.perf_counter() - t0
    s.terminate()
    s.freeInstance()
    return elapsed


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--fmu", default=str(ROOT / "target" / "fmu" / "UavFormation.fmu"))
    ap.add_argument("--repeat", type=int, default=5)
    args = ap.parse_args()
    md = read_model_description(args.fmu)
    unzipdir = fmpy.extract(args.fmu)
    print(f"{Path(args.fmu).name}: 900 s, 4 UAVs, communication step 0.1 s, internal RK4 step 0.01 s")
    print(f"{'uav_model':10s} {'simulate_fmu median':>20s} {'min':>8s} {'max':>8s} {'doStep only':>12s}")
    for name, value in models(args.fmu):
        runs = []
        for _ in range(args.repeat):
            t0 = time.perf_counter()
            simulate_fmu(unzipdir, stop_time=900.0, output_interval=0.1, start_values={"uav_model": value},
                         model_description=md)
            runs.append(time.perf_counter() - t0)
        inner = statistics.median(do_step_time(unzipdir, md, value) for _ in range(args.repeat))
        print(f"{name:10s} {statistics.median(runs):19.3f}s {min(runs):7.3f}s {max(runs):7.3f}s {inner:11.3f}s")


if __name__ == "__main__":
    main()
