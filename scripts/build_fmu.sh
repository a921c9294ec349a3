#!/usr/bin/env bash
# Builds every FMU into target/fmu/ (UavFormation.fmu with N = 4, MovingTarget.fmu); extra
# arguments go to build_fmu (--model NAME, --uavs N, --out PATH).
set -euo pipefail
cd "$(dirname "$0")/.."
cargo run --quiet --release --bin build_fmu -- "$@"
