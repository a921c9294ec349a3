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
# outside the export, reused between runs so that only the first build is slow), and
# MUTANTS_SPELL_RESULT=1: in the export, write fmi_export's alias FmiResult<T> as
# Result<T, FmiError> (same type, same lines), so that cargo-mutants, which does not resolve
# aliases, mutates those functions into Ok(..) instead of unviable FmiResult::new().
set -euo pipefail
cd "$(dirname "$0")/.."
root=$(pwd)

if [ $# -lt 1 ] || [ "${1#-}" != "$1" ]; then
  sed -n '2,22p' "$0" | sed 's/^# \{0,1\}//'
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
if [ -n "${MUTANTS_SPELL_RESULT:-}" ]; then
  python3 - "$scratch" <<'PY'
import pathlib, re, sys

def spell(line):
    out, k = [], 0
    for m in re.finditer(r"\bFmiResult\b", line):
        if m.start() < k:
            continue
        out.append(line[k:m.start()])
        b = m.end()
        if line.startswith("<", b):
            depth, j = 0, b
            while True:
                if line[j] == "<":
                    depth += 1
                elif line[j] == ">" and line[j - 1] != "-":
                    depth -= 1
                    if depth == 0:
                        break
                j += 1
            out.append(f"Result<{line[b + 1:j]}, crate::status::FmiError>")
            k = j + 1
        else:
            out.append("Result<(), crate::status::FmiError>")
            k = b
    out.append(line[k:])
    return "".join(out)

for path in pathlib.Path(sys.argv[1]).rglob("*.rs"):
    text = path.read_text()
    if "FmiResult" not in text:
        continue
    lines = text.split("\n")
    keep = re.compile(r"\s*(//|(pub )?(use|type) )")
    path.write_text("\n".join(l if keep.match(l) else spell(l) for l in lines))
PY
fi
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
