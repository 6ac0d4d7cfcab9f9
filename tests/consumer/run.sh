#!/usr/bin/env bash
# Install test: install the `dev` component of an already configured build to a temporary
# prefix, then configure, build and run tests/consumer against it.
# Usage: tests/consumer/run.sh [BUILD_DIR]   (default: build/ctest)
set -euo pipefail

repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
build="${1:-build/ctest}"
case "$build" in /*) ;; *) build="$repo/$build" ;; esac
if [[ ! -f "$build/CMakeCache.txt" ]]; then
  echo "error: $build is not a configured CMake build directory" >&2
  exit 2
fi

tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT

cmake --install "$build" --prefix "$tmp/prefix" --component dev

prefix_path="$tmp/prefix"
# Eigen: the system package if present, else the cmeel wheel's prefix.
if [[ ! -f /usr/share/eigen3/cmake/Eigen3Config.cmake && ! -f /usr/lib/cmake/eigen3/Eigen3Config.cmake ]]; then
  site="$(python3 -c 'import site; print(site.getsitepackages()[0])' 2>/dev/null || true)"
  if [[ -n "$site" && -d "$site/cmeel.prefix" ]]; then
    prefix_path="$prefix_path;$site/cmeel.prefix"
  fi
fi

generator=()
command -v ninja >/dev/null 2>&1 && generator=(-G Ninja)
cmake -S "$repo/tests/consumer" -B "$tmp/build" "${generator[@]}" \
  -DCMAKE_BUILD_TYPE=Release "-DCMAKE_PREFIX_PATH=$prefix_path"
cmake --build "$tmp/build"
"$tmp/build/uvms_consumer"
