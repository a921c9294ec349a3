#!/usr/bin/env bash
# The main job: builds the FMUs, writes the reference results next to them
# (target/fmu/UavFormation_ref.csv) and reproduces the paper's experiment through fmpy
# (figures 3a-5b as PNG and a summary table in results/).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
scripts/build_fmu.sh
.venv/bin/python examples/reference_results.py --fmu target/fmu/UavFormation.fmu
.venv/bin/python examples/paper_experiment.py --out results "$@"
