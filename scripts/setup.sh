#!/usr/bin/env bash
# Installs what a fresh machine lacks: Debian's libclang-dev (fmi-sys runs bindgen at build time),
# libtbb12 (the Ecos engine of ecospy) and a Python virtual environment in .venv with the pinned packages of requirements.txt.
# Idempotent: a second run only checks.
set -euo pipefail
cd "$(dirname "$0")/.."

need_apt=()
dpkg -s libclang-dev >/dev/null 2>&1 || need_apt+=(libclang-dev)   # bindgen in fmi-sys
dpkg -s libtbb12 >/dev/null 2>&1 || need_apt+=(libtbb12)           # ecospy's engine
dpkg -s valgrind >/dev/null 2>&1 || need_apt+=(valgrind)           # tests/valgrind.rs (memcheck of the C driver)
if [ ${#need_apt[@]} -gt 0 ]; then
  echo "setup: installing ${need_apt[*]}"
  SUDO=""; [ "$(id -u)" -eq 0 ] || SUDO="sudo"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${need_apt[@]}" >/dev/null
fi

stamp=.venv/.requirements.sha256
want=$(sha256sum requirements.txt | cut -d' ' -f1)
if [ ! -x .venv/bin/python ] || [ "$(cat "$stamp" 2>/dev/null)" != "$want" ]; then
  echo "setup: creating .venv from requirements.txt"
  python3 -m venv .venv
  .venv/bin/python -m pip install -q --disable-pip-version-check -r requirements.txt
  echo "$want" > "$stamp"
fi
