"""Compares the results of two builds of UavFormation.fmu of the same size, output by output.

The performance work (docs/performance.md) changes how the model computes, not what: where the
arithmetic is unchanged the results must be the same bits, where it is reordered within a stated
bound. This script runs each scenario below through both FMUs with fmpy (the same grid, start
values and inputs) and prints, per scenario, how many of the recorded outputs differ, the largest
difference of each kind of output relative to its size (max |a - b| / max(max |a|, 1) over the
run), and whether
the runs are bit-identical.

    .venv/bin/python benchmarks/compare_builds.py OLD.fmu NEW.fmu [--scenario NAME ...] [--set threads=0]

Exit status 0 when every scenario is bit-identical, 1 otherwise (a difference is a result to
read, not necessarily an error: see --bound).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np
from fmpy import read_model_description, simulate_fmu

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "examples"))
from choices import choice_codes  # noqa: E402

# name: (start values by choice name or number, stop time). Each exercises a part of the model:
# the paper's loss with adaptation, wind and a moving target (the wind triangle), the ring and
# the atan sigmoid, the 6-DOF with and without gusts.
SCENARIOS = {
    "kinematic_loss": ({"uav_model": "kinematic", "lost_uav": 3, "loss_time": 300.0}, 600.0),
    "kinematic_wind_moving_target": ({"uav_model": "kinematic", "lost_uav": 2, "loss_time": 100.0,
                                      "wind_north": 3.0, "wind_east": -1.5, "target_velocity_north": 2.0,
                                      "target_velocity_east": 1.0}, 300.0),
    "kinematic_ring_always": ({"uav_model": "kinematic", "topology": "ring", "adaptation": "always",
                               "sigmoid": "atan", "orbit_direction": -1, "lost_uav": 1, "loss_time": 50.0}, 300.0),
    "six_dof_loss": ({"uav_model": "six_dof", "lost_uav": 3, "loss_time": 60.0}, 120.0),
    "six_dof_gusts_wind": ({"uav_model": "six_dof", "gusts": "moderate", "wind_east": 2.0}, 60.0),
}


def run(fmu: str, start: dict, stop: float) -> np.ndarray:
    codes = choice_codes(fmu)
    values = {k: (codes[k][v] if isinstance(v, str) else v) for k, v in start.items()}
    md = read_model_description(fmu)
    outputs = [v.name for v in md.modelVariables if v.causality == "output" and v.type == "Real"]
    return simulate_fmu(fmu, stop_time=stop, output_interval=0.1, start_values=values, output=outputs)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("old")
    ap.add_argument("new")
    ap.add_argument("--scenario", nargs="*", choices=sorted(SCENARIOS), default=sorted(SCENARIOS))
    ap.add_argument("--bound", type=float, default=0.0, help="largest relative difference accepted (default 0: bits)")
    ap.add_argument("--set", nargs="*", default=[], metavar="NAME=VALUE",
                    help="start values for the NEW run only, e.g. threads=0 (OLD and NEW may be the same FMU)")
    args = ap.parse_args()
    extra = {k: float(v) if "." in v else int(v) for k, v in (item.split("=", 1) for item in args.set)}
    worst = 0.0
    for name in args.scenario:
        start, stop = SCENARIOS[name]
        a, b = run(args.old, start, stop), run(args.new, {**start, **extra}, stop)
        names = [n for n in a.dtype.names if n != "time"]
        diffs = {}
        for n in names:
            x, y = np.asarray(a[n], dtype=float), np.asarray(b[n], dtype=float)
            same = (x.view(np.int64) == y.view(np.int64)) | (np.isnan(x) & np.isnan(y))
            if not same.all():
                kind = n.split(".", 1)[-1]
                # Relative to the output's largest magnitude over the run (at least 1): positions
                # are hundreds of metres and cross zero, where a pointwise ratio means nothing.
                d = float(np.nanmax(np.abs(x - y)) / max(float(np.nanmax(np.abs(x))), 1.0))
                diffs[kind] = max(diffs.get(kind, 0.0), d)
        differing = sum(1 for n in names if not np.array_equal(a[n].view(np.int64), b[n].view(np.int64)))
        verdict = "bit-identical" if not diffs else f"{differing} of {len(names)} outputs differ"
        print(f"{name:30s} {len(a)} points x {len(names)} outputs: {verdict}")
        for kind, d in sorted(diffs.items(), key=lambda kv: -kv[1]):
            print(f"    {kind:28s} max |difference| / max(max |value|, 1) {d:.3e}")
        worst = max([worst, *diffs.values()])
    print(f"largest relative difference over all scenarios: {worst:.3e}")
    return 0 if worst <= args.bound and (args.bound > 0 or worst == 0.0) else 1


if __name__ == "__main__":
    sys.exit(main())
