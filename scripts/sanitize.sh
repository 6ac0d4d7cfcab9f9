#!/usr/bin/env bash
# C++ tests in Debug under AddressSanitizer + UndefinedBehaviorSanitizer, with NaN-initialised
# Eigen matrices, Eigen's assertions and _GLIBCXX_ASSERTIONS (uvms_debug_checks). Debug here is
# -O1 -g, not -O0: the checks are the same (no NDEBUG), and Eigen at -O0 makes one RK4 step of
# the case study cost ~5 ms, which made this stage the slowest of CI. Build directory build/asan
# is reused.
set -euo pipefail

repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$repo"

build=build/asan
export ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=1}"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-halt_on_error=1:print_stacktrace=1}"

generator=()
if [[ ! -f "$build/CMakeCache.txt" ]] && command -v ninja >/dev/null 2>&1; then
  generator=(-G Ninja)
fi
cmake -S . -B "$build" "${generator[@]}" \
  -DCMAKE_BUILD_TYPE=Debug \
  "-DCMAKE_CXX_FLAGS_DEBUG=-O1 -g" \
  -DUVMS_SANITIZE=address,undefined \
  -DUVMS_BUILD_TESTS=ON \
  -DUVMS_BUILD_APPS=OFF
cmake --build "$build" -j2
ctest --test-dir "$build" --output-on-failure -j2
