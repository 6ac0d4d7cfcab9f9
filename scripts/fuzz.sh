#!/usr/bin/env bash
# Fuzz the scenario loader: build the libFuzzer target tests/fuzz/fuzz_scenario.cpp with
# clang (-fsanitize=fuzzer,address,undefined) in build/fuzz and run it for a fixed budget.
#
#     scripts/fuzz.sh [SECONDS]        # default 60 (the CI budget)
#
# The corpus starts from scenarios/*.yaml and the handcrafted cases of tests/fuzz/corpus/; new
# inputs go to build/fuzz/corpus (kept between runs), findings to build/fuzz/artifacts/. Prints
# the executions per second, the total executions and the corpus size; exits non-zero on a
# finding (crash, hang > 5 s, sanitizer report, an exception other than std::invalid_argument).
set -euo pipefail

repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$repo"
seconds="${1:-60}"
build=build/fuzz

# --- clang and its runtimes (Debian: clang + libclang-rt-N-dev), only when missing ------------
scripts/setup.sh >/dev/null
# Reuse object files between runs and build directories (ccache, installed by scripts/setup.sh);
# CMake takes its compiler launcher from this variable when it configures a new build directory.
command -v ccache >/dev/null 2>&1 && export CMAKE_CXX_COMPILER_LAUNCHER="${CMAKE_CXX_COMPILER_LAUNCHER:-ccache}"

# --- build ------------------------------------------------------------------------------------
generator=()
if [[ ! -f "$build/CMakeCache.txt" ]] && command -v ninja >/dev/null 2>&1; then
  generator=(-G Ninja)
fi
cmake -S tests/fuzz -B "$build" "${generator[@]}" -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_CXX_COMPILER=clang++ >/dev/null
cmake --build "$build" -j2

# --- run --------------------------------------------------------------------------------------
mkdir -p "$build/corpus" "$build/artifacts"
export ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=1:allocator_may_return_null=0}"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-halt_on_error=1:print_stacktrace=1}"
log="$build/fuzz.log"
rc=0
"$build/fuzz_scenario" "$build/corpus" tests/fuzz/corpus scenarios \
  -dict=tests/fuzz/scenario.dict -max_total_time="$seconds" -timeout=5 -rss_limit_mb=2048 \
  -max_len=65536 -artifact_prefix="$build/artifacts/" -print_final_stats=1 >"$log" 2>&1 || rc=$?
grep -E '^INFO: seed corpus|^#[0-9]+[[:space:]]+(INITED|DONE)|ERROR|SUMMARY|Test unit written' "$log" || true

# --- figures ----------------------------------------------------------------------------------
execs="$(sed -nE 's/^stat::number_of_executed_units: *([0-9]+).*/\1/p' "$log" | tail -1)"
rate="$(sed -nE 's/^stat::average_exec_per_sec: *([0-9]+).*/\1/p' "$log" | tail -1)"
corpus="$(find "$build/corpus" -type f | wc -l)"
echo "fuzz_scenario: ${seconds} s, ${execs:-?} executions, ${rate:-?} exec/s, corpus ${corpus} files" \
  "(build/fuzz/corpus), exit ${rc}"
if ((rc != 0)); then
  echo "fuzz_scenario: FINDING, see $log and $build/artifacts/" >&2
  exit 1
fi
