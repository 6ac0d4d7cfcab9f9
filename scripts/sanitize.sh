#!/usr/bin/env bash
# C++ tests in Debug under AddressSanitizer + UndefinedBehaviorSanitizer, with NaN-initialised
# Eigen matrices, Eigen's assertions and _GLIBCXX_ASSERTIONS (uvms_debug_checks), at CMake's
# Debug -O0 -g. (-O1 would run the tests ~10x faster, but compiles slower: measured on the
# heaviest test file under ASan, 150 s at -O0 -g, 217 s at -O1 -g1 and more at -O1 -g, and the
# build dominates this stage.) Build directory build/asan is reused.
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
  -DUVMS_SANITIZE=address,undefined \
  -DUVMS_BUILD_TESTS=ON \
  -DUVMS_BUILD_APPS=OFF
cmake --build "$build" -j2
ctest --test-dir "$build" --output-on-failure -j2
