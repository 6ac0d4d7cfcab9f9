#!/usr/bin/env bash
# The test command: tools (scripts/setup.sh, only when missing), `pip install .[test]`, the C++ suite
# through ctest (Release, warnings as errors), then pytest. Build directories are reused.
set -euo pipefail

repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$repo"

section() { printf '\n===== %s =====\n' "$*"; }

# --- Tools (only when missing): Debian packages and PyPI tools, see scripts/setup.sh --------
scripts/setup.sh
# Reuse object files between runs and build directories (ccache, installed by scripts/setup.sh);
# CMake takes its compiler launcher from this variable when it configures a new build directory.
command -v ccache >/dev/null 2>&1 && export CMAKE_CXX_COMPILER_LAUNCHER="${CMAKE_CXX_COMPILER_LAUNCHER:-ccache}"

# --- Python package -------------------------------------------------------------------------
section "pip install .[test]"
# Debian's own python3 is "externally managed" (PEP 668); this is a disposable test machine.
export PIP_BREAK_SYSTEM_PACKAGES="${PIP_BREAK_SYSTEM_PACKAGES:-1}"
# The module and uvms-rt are built here once, warnings as errors (the C++ test build below does
# not build uvms-rt again; the Python tests run the installed one).
python3 -m pip install ".[test]" -Ccmake.define.CMAKE_COMPILE_WARNING_AS_ERROR=ON

# --- C++ tests ------------------------------------------------------------------------------
section "C++ build (Release, build/ctest)"
build=build/ctest
generator=()
# The generator and compiler of an existing build directory cannot change: only choose them the
# first time. The suite is compiled with clang++ (installed by scripts/setup.sh): g++ 12 spends
# about three times longer instantiating these templates (test_adaptive_controller.cpp at -O3:
# 189 s of CPU against 64 s), and g++ has compiled the engine already above, in the module and
# uvms-rt, warnings as errors; so every run builds the engine with both compilers.
# UVMS_TEST_CXX chooses another compiler for a new build directory (e.g. UVMS_TEST_CXX=g++).
if [[ ! -f "$build/CMakeCache.txt" ]]; then
  command -v ninja >/dev/null 2>&1 && generator=(-G Ninja)
  test_cxx="${UVMS_TEST_CXX:-clang++}"
  command -v "$test_cxx" >/dev/null 2>&1 || test_cxx=c++
  generator+=("-DCMAKE_CXX_COMPILER=$test_cxx")
fi
cmake -S . -B "$build" "${generator[@]}" \
  -DCMAKE_BUILD_TYPE=Release \
  -DUVMS_BUILD_TESTS=ON \
  -DUVMS_BUILD_APPS=OFF \
  -DCMAKE_COMPILE_WARNING_AS_ERROR=ON
cmake --build "$build" -j2

section "ctest"
ctest --test-dir "$build" --output-on-failure -j2

# --- Python tests ---------------------------------------------------------------------------
section "pytest"
python3 -m pytest  # exit 5 (nothing collected) also fails here, as it should
