#!/usr/bin/env python3
"""Reference results of the paper's scenario next to the FMU: UavFormation_ref.csv.

As the Modelica Reference FMUs ship `<Model>_ref.csv` beside each FMU, this writes
`UavFormation_ref.csv` next to UavFormation.fmu (default: target/fmu/), from that FMU through fmpy:

- the FMU's DefaultExperiment: 0 to 900 s, communication step 0.1 s, one row per communication
  point (9001 rows);
- the paper's scenario, Fig. 5 (docs/model.md section 2): start values `lost_uav` = 3,
  `loss_time` = 300 s, `adaptation` = 1 (after_loss), `uav_model` = 2 (six_dof); every other
  parameter and input at its default (the 4-UAV chain, tau_p = 0.1, no wind, target at the origin);
- the columns `time` and OUTPUTS below, header names in double quotes, values in Python's `repr`
  (the shortest decimal that reads back as the same binary64 number), so the file holds the
  simulated values exactly.

Usage:
    python examples/reference_results.py [--fmu PATH] [--out PATH]

The README's main command (scripts/experiment.sh) and the test command (scripts/test.sh) run it
after building the FMUs; tests/python/test_reference_results.py re-simulates and compares.
"""

from __future__ import annotations

import argparse
import csv
import os
import sys
from pathlib import Path

from fmpy import read_model_description, simulate_fmu

REPO_ROOT = Path(__file__).resolve().parents[1]
N_UAVS = 4

# The paper's scenario with adaptation (Fig. 5), set explicitly so that the file does not follow a
# change of the FMU's defaults silently.
SCENARIO = {"lost_uav": 3, "loss_time": 300.0, "adaptation": 1, "uav_model": 2}

# The recorded outputs: the formation's objective, mean airspeed and survivors, and per UAV its
# airspeed, orbit angle, the error of the link it leads and its own copy of that link's desired
# shift (after the loss UAV 2 leads link 2-4; a lost UAV's outputs freeze).
OUTPUTS = ["alive_count", "formation_speed", "E"] + [
    f"uav[{i}].{q}" for i in range(1, N_UAVS + 1) for q in ("airspeed", "phase", "error_next", "desired_next")
]


def simulate(fmu: Path):
    md = read_model_description(str(fmu))
    de = md.defaultExperiment
    return simulate_fmu(
        str(fmu),
        model_description=md,
        start_time=float(de.startTime),
        stop_time=float(de.stopTime),
        # The DefaultExperiment's step, given explicitly: fmpy would widen it to 1.6 s otherwise.
        output_interval=float(de.stepSize),
        start_values=SCENARIO,
        output=OUTPUTS,
    )


def write_csv(result, path: Path):
    """`result` (fmpy's structured array) as CSV: quoted header, `repr` of every value."""
    columns = ["time"] + OUTPUTS
    path.parent.mkdir(parents=True, exist_ok=True)
    with open(path, "w", newline="") as f:
        w = csv.writer(f, quoting=csv.QUOTE_NONE, lineterminator="\n")
        f.write(",".join(f'"{c}"' for c in columns) + "\n")
        for row in result[columns]:
            w.writerow([repr(v.item()) for v in row])


def read_csv(path: Path) -> dict[str, list[float]]:
    """The columns of a reference CSV by name, every value as float (integers read exactly)."""
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    header, body = rows[0], rows[1:]
    return {name: [float(r[k]) for r in body] for k, name in enumerate(header)}


def main(argv=None):
    default_fmu = os.environ.get("UAVFORMATION_FMU", str(REPO_ROOT / "target" / "fmu" / "UavFormation.fmu"))
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--fmu", default=default_fmu, help="path to UavFormation.fmu (default: %(default)s)")
    ap.add_argument("--out", help="the CSV to write (default: UavFormation_ref.csv next to the FMU)")
    args = ap.parse_args(argv)
    fmu = Path(args.fmu)
    if not fmu.is_file():
        sys.exit(f"UavFormation.fmu not found at {fmu}: build it with `cargo run --release --bin build_fmu`")
    out = Path(args.out) if args.out else fmu.with_name("UavFormation_ref.csv")
    result = simulate(fmu)
    write_csv(result, out)
    print(f"wrote {out} ({len(result)} rows, {1 + len(OUTPUTS)} columns)")


if __name__ == "__main__":
    main()
