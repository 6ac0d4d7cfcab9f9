#!/usr/bin/env bash
# The test command: system packages (only when missing), `pip install .[test]`, the C++ suite
# through ctest (Release, warnings as errors), then pytest. Build directories are reused.
set -euo pipefail

repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$repo"

section() { printf '\n===== %s =====\n' "$*"; }

# --- System packages ------------------------------------------------------------------------
section "system packages"
missing=()
for pkg in libgtest-dev libeigen3-dev libyaml-cpp-dev clang-format valgrind; do
  dpkg -s "$pkg" >/dev/null 2>&1 || missing+=("$pkg")
done
command -v cmake >/dev/null 2>&1 || missing+=(cmake)
command -v g++ >/dev/null 2>&1 || command -v c++ >/dev/null 2>&1 || missing+=(g++)
python3 -m pip --version >/dev/null 2>&1 || missing+=(python3-pip)
python3 -c 'import os, sysconfig; raise SystemExit(not os.path.exists(
    os.path.join(sysconfig.get_paths()["include"], "Python.h")))' 2>/dev/null || missing+=(python3-dev)
if ((${#missing[@]})); then
  echo "installing: ${missing[*]}"
  sudo=()
  [[ $(id -u) -ne 0 ]] && command -v sudo >/dev/null 2>&1 && sudo=(sudo)
  "${sudo[@]}" env DEBIAN_FRONTEND=noninteractive apt-get update
  "${sudo[@]}" env DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends \
    "${missing[@]}"
else
  echo "all present"
fi

# --- Python package -------------------------------------------------------------------------
section "pip install .[test]"
# Debian's own python3 is "externally managed" (PEP 668); this is a disposable test machine.
export PIP_BREAK_SYSTEM_PACKAGES="${PIP_BREAK_SYSTEM_PACKAGES:-1}"
python3 -m pip install ".[test]"

# --- C++ tests ------------------------------------------------------------------------------
section "C++ build (Release, build/ctest)"
build=build/ctest
generator=()
# The generator of an existing build directory cannot change: only choose one the first time.
if [[ ! -f "$build/CMakeCache.txt" ]] && command -v ninja >/dev/null 2>&1; then
  generator=(-G Ninja)
fi
cmake -S . -B "$build" "${generator[@]}" \
  -DCMAKE_BUILD_TYPE=Release \
  -DUVMS_BUILD_TESTS=ON \
  -DUVMS_BUILD_APPS=ON \
  -DCMAKE_COMPILE_WARNING_AS_ERROR=ON
cmake --build "$build" -j2

section "ctest"
ctest --test-dir "$build" --output-on-failure -j2

# --- Python tests ---------------------------------------------------------------------------
section "pytest"
python3 -m pytest  # exit 5 (nothing collected) also fails here, as it should
