#!/usr/bin/env bash
# Formatting and lint checks: clang-format (C and C++) and ruff (Python). Changes nothing.
set -euo pipefail

repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$repo"
scripts/setup.sh >/dev/null  # the tools this script uses, only when missing

section() { printf '\n===== %s =====\n' "$*"; }

section "clang-format"
cxx_dirs=()
for d in cpp python/bindings tests bench; do [[ -d "$d" ]] && cxx_dirs+=("$d"); done
mapfile -t cxx_files < <(find "${cxx_dirs[@]}" -type f \( -name '*.hpp' -o -name '*.cpp' -o -name '*.h' -o -name '*.c' \) | sort)
if ((${#cxx_files[@]})); then
  clang-format --version
  clang-format --dry-run -Werror "${cxx_files[@]}"
  echo "${#cxx_files[@]} files formatted"
fi

section "ruff"
py_dirs=()
for d in python tests bench; do [[ -d "$d" ]] && py_dirs+=("$d"); done
python3 -m ruff --version
python3 -m ruff check "${py_dirs[@]}"
python3 -m ruff format --check "${py_dirs[@]}"
