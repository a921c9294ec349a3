#!/usr/bin/env bash
# All tests: lint, Rust unit and integration tests (the latter load the built .fmu files through
# the `fmi` importer and read their libraries' symbols), fmpy validate and fmutool -check of every
# FMU, and the pytest suite driving the FMUs with fmpy, libcosim, Ecos and Dask.
set -euo pipefail
cd "$(dirname "$0")/.."
# The suites test the FMUs this checkout builds; an override left in the environment would
# silently test another build.
unset UAVFORMATION_FMU
scripts/setup.sh
cargo fmt --all --check
cargo clippy --quiet --workspace --all-targets -- -D warnings
# The exported C surface of each model (behind its `fmu` feature), linted as built.
cargo clippy --quiet -p uav_formation -p moving_target --lib --features uav_formation/fmu,moving_target/fmu -- -D warnings
scripts/build_fmu.sh
# The reference results next to the FMU (as the main job writes them); test_reference_results.py
# re-simulates and compares.
.venv/bin/python examples/reference_results.py --fmu target/fmu/UavFormation.fmu
cargo test --release --workspace
for fmu in target/fmu/UavFormation.fmu target/fmu/MovingTarget.fmu target/fmu/fmi3/UavFormation.fmu target/fmu/fmi3/MovingTarget.fmu; do
  .venv/bin/fmpy validate "$fmu"
  .venv/bin/fmutool -input "$fmu" -check
done
.venv/bin/python -m pytest -q tests/python
