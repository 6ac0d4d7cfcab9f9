#!/usr/bin/env bash
# One set-up step for every CI stage and for scripts/test.sh: installs, only when missing, each
# tool the stages use, before any of them runs. Safe to run again (a no-op once all is present).
#
#     scripts/setup.sh            # Debian packages (apt-get, as root or through sudo) and PyPI tools
#
# Debian packages, and the stage that needs each:
#   cmake, g++, ninja-build    every C++ build (ninja: the generator chosen for new build dirs)
#   ccache                     the C++ builds reuse object files between runs and between stages
#   python3-dev, python3-pip   the extension module's build (Python.h) and pip itself
#   libeigen3-dev              Eigen for the plain CMake builds (ctest, sanitizers, fuzzer);
#                              pip builds and bench/run.py can use the cmeel-eigen wheel instead
#   libyaml-cpp-dev            the scenario loader in the C++ tests and the fuzzer
#   libtinyxml2-dev            the URDF importer (io/urdf.hpp) in the C++ tests and uvms-rt;
#                              pip builds use the cmeel-tinyxml2 wheel instead
#   libgtest-dev               GoogleTest, the C++ test framework
#   clang-format               lint (scripts/lint.sh)
#   clang, libclang-rt-N-dev   libFuzzer and its sanitizer runtimes (scripts/fuzz.sh)
#   valgrind                   the flop counter (bench/flopcount, tests/python/test_flopgrind.py)
# PyPI tools (the rest comes with `pip install ".[test]"` in scripts/test.sh):
#   ruff                       lint of the Python sources
set -euo pipefail

section() { printf '\n===== %s =====\n' "$*"; }
section "set-up (scripts/setup.sh)"

missing=()
# chromium, chromium-driver: the HTML animation opened in a headless browser (test_animate.py)
for pkg in libgtest-dev libeigen3-dev libyaml-cpp-dev libtinyxml2-dev clang-format clang valgrind ccache \
  chromium chromium-driver; do
  dpkg -s "$pkg" >/dev/null 2>&1 || missing+=("$pkg")
done
command -v cmake >/dev/null 2>&1 || missing+=(cmake)
command -v ninja >/dev/null 2>&1 || missing+=(ninja-build)
command -v g++ >/dev/null 2>&1 || command -v c++ >/dev/null 2>&1 || missing+=(g++)
command -v python3 >/dev/null 2>&1 || missing+=(python3)
python3 -m pip --version >/dev/null 2>&1 || missing+=(python3-pip)
python3 -c 'import os, sysconfig; raise SystemExit(not os.path.exists(
    os.path.join(sysconfig.get_paths()["include"], "Python.h")))' 2>/dev/null || missing+=(python3-dev)

sudo=()
[[ $(id -u) -ne 0 ]] && command -v sudo >/dev/null 2>&1 && sudo=(sudo)
apt=("${sudo[@]}" env DEBIAN_FRONTEND=noninteractive apt-get)
updated=0
apt_install() {
  ((updated)) || { "${apt[@]}" update -qq && updated=1; }
  "${apt[@]}" install -y -qq --no-install-recommends "$@"
}

if ((${#missing[@]})); then
  echo "installing (Debian): ${missing[*]}"
  apt_install "${missing[@]}"
fi

# libFuzzer's runtimes belong to clang's own major version (bookworm: clang 14, libclang-rt-14-dev).
fuzzer_links() {
  echo 'extern "C" int LLVMFuzzerTestOneInput(const char*, long) { return 0; }' |
    clang++ -x c++ -fsanitize=fuzzer,address,undefined -o /dev/null - >/dev/null 2>&1
}
if ! fuzzer_links; then
  major="$(clang++ --version | sed -nE 's/.*clang version ([0-9]+).*/\1/p' | head -1)"
  echo "installing (Debian): libclang-rt-${major}-dev"
  apt_install "libclang-rt-${major}-dev"
  fuzzer_links || { echo "setup: clang++ cannot link -fsanitize=fuzzer" >&2; exit 1; }
fi

# Debian's own python3 is "externally managed" (PEP 668); CI machines are disposable.
export PIP_BREAK_SYSTEM_PACKAGES="${PIP_BREAK_SYSTEM_PACKAGES:-1}"
pip_missing=()
python3 -m ruff --version >/dev/null 2>&1 || pip_missing+=("ruff~=0.17.0")  # as in pyproject.toml
if ((${#pip_missing[@]})); then
  echo "installing (PyPI): ${pip_missing[*]}"
  python3 -m pip install -q "${pip_missing[@]}"
fi

for tool in cmake ninja g++ ccache clang-format clang++ valgrind; do
  printf '%-13s %s\n' "$tool" "$("$tool" --version 2>&1 | head -1)"
done
printf '%-13s %s\n' ruff "$(python3 -m ruff --version)"
