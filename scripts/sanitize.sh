#!/usr/bin/env bash
# C++ tests in Debug under AddressSanitizer + UndefinedBehaviorSanitizer, with NaN-initialised
# Eigen matrices, Eigen's assertions and _GLIBCXX_ASSERTIONS (uvms_debug_checks), compiled at
# -O1 -g1 (line tables for the sanitizers' stack traces). -O0 compiled ~30 % faster but ran the
# suite ~10x slower: in CI (2 cores) its ctest took 670 s, three closed-loop tests 200 s each.
# Compiled with clang++ (installed by scripts/setup.sh for libFuzzer): its front end and -O1
# instantiate these templates much faster than g++ (the test suite: 378 s of CPU against 618 s
# with g++ 12), and a second compiler's warnings (-Werror) and sanitizer runtime come with it.
# UVMS_SANITIZE_CXX chooses another compiler for a new build directory.
# The header self-containment check and the no-allocation tests are left to the Release build
# (scripts/test.sh): neither gains from the sanitizers, and they would double the build.
# Build directory build/asan is reused.
set -euo pipefail

repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$repo"
scripts/setup.sh >/dev/null  # the tools this script uses, only when missing
# Reuse object files between runs and build directories (ccache, installed by scripts/setup.sh);
# CMake takes its compiler launcher from this variable when it configures a new build directory.
command -v ccache >/dev/null 2>&1 && export CMAKE_CXX_COMPILER_LAUNCHER="${CMAKE_CXX_COMPILER_LAUNCHER:-ccache}"

build=build/asan
export ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=1}"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-halt_on_error=1:print_stacktrace=1}"

generator=()
if [[ ! -f "$build/CMakeCache.txt" ]]; then  # an existing build keeps its generator and compiler
  command -v ninja >/dev/null 2>&1 && generator=(-G Ninja)
  generator+=("-DCMAKE_CXX_COMPILER=${UVMS_SANITIZE_CXX:-clang++}")
fi
cmake -S . -B "$build" "${generator[@]}" \
  -DCMAKE_BUILD_TYPE=Debug \
  "-DCMAKE_CXX_FLAGS_DEBUG=-O1 -g1" \
  -DUVMS_SANITIZE=address,undefined \
  -DUVMS_BUILD_TESTS=ON \
  -DUVMS_HEADER_CHECK=OFF \
  -DUVMS_NOALLOC_TESTS=OFF \
  -DUVMS_BUILD_APPS=OFF \
  -DCMAKE_COMPILE_WARNING_AS_ERROR=ON
cmake --build "$build" -j2
ctest --test-dir "$build" --output-on-failure -j2
