#!/usr/bin/env bash
# On-demand mutation testing (docs/mutation-testing.md): cargo-mutants on one crate, with its
# library tests, from a clean `git archive` export of HEAD (uncommitted changes are not tested).
#
#   scripts/mutants.sh CRATE [FILE...] [-- CARGO-MUTANTS-ARGS...]
#
#   scripts/mutants.sh fmi_export                                  # every mutant of the crate
#   scripts/mutants.sh fmi_export fmu_src/fmi_export/src/guard.rs  # the mutants of one file
#   scripts/mutants.sh fmi_export -- --shard 1/4                   # a quarter of them
#   scripts/mutants.sh fmi_export -- --re 'instance.rs:429:46'     # one mutant, by name
#   scripts/mutants.sh fmi_export -- --list                        # only list them
#
# The documented fast setup: release builds, incremental (a mutant rebuilds in seconds), only
# the library's test binary (--cargo-arg=--lib), and libtest's --fail-fast through a runner
# script, so that a caught mutant stops at its first failing test. Not part of scripts/test.sh.
#
# Environment: MUTANTS_OUT (default target/mutants/<crate>-<commit>) for the results,
# MUTANTS_TIMEOUT (default 30 s per test run), CARGO_TARGET_DIR (default target/mutants-build:
# outside the export, reused between runs so that only the first build is slow).
set -euo pipefail
cd "$(dirname "$0")/.."
root=$(pwd)

if [ $# -lt 1 ] || [ "${1#-}" != "$1" ]; then
  sed -n '2,19p' "$0" | sed 's/^# \{0,1\}//'
  exit 2
fi
crate=$1
shift
files=()
while [ $# -gt 0 ] && [ "$1" != "--" ]; do
  files+=(-f "$1")
  shift
done
[ "${1:-}" = "--" ] && shift

command -v cargo-mutants >/dev/null || { echo "cargo-mutants not found: cargo install cargo-mutants --locked" >&2; exit 1; }

commit=$(git rev-parse --short HEAD)
out=${MUTANTS_OUT:-$root/target/mutants/$crate-$commit}
export CARGO_TARGET_DIR=${CARGO_TARGET_DIR:-$root/target/mutants-build}
scratch=$(mktemp -d "${TMPDIR:-/tmp}/mutants-src.XXXXXX")
trap 'rm -rf "$scratch"' EXIT

git archive HEAD | tar -x -C "$scratch"
cat > "$scratch/failfast-runner.sh" <<'SH'
#!/bin/sh
# libtest's --fail-fast (unstable; RUSTC_BOOTSTRAP reaches the test binary only)
exe="$1"; shift
RUSTC_BOOTSTRAP=1 exec "$exe" -Zunstable-options --fail-fast "$@"
SH
chmod +x "$scratch/failfast-runner.sh"
mkdir -p "$out"

echo "cargo mutants on $crate at $commit (export $scratch), results in $out/mutants.out" >&2
cd "$scratch"
# The runner of the host's target, e.g. CARGO_TARGET_X86_64_UNKNOWN_LINUX_GNU_RUNNER.
host=$(rustc -vV | sed -n 's/^host: //p' | tr 'a-z.-' 'A-Z__')
export "CARGO_TARGET_${host}_RUNNER=$scratch/failfast-runner.sh"
CARGO_PROFILE_RELEASE_INCREMENTAL=true nice -n 19 cargo mutants -p "$crate" --profile release -j 1 --cargo-arg=--lib \
  --timeout "${MUTANTS_TIMEOUT:-30}" --output "$out" ${files[@]+"${files[@]}"} "$@"
