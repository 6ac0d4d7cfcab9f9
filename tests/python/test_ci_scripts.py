"""The CI scripts work on a fresh machine: every stage installs the tools it uses before it uses
them (through the one set-up step, scripts/setup.sh), and the benchmarks' CMake build finds Eigen
from the wheels that ``pip install ".[test]"`` brings, without Debian's libeigen3-dev.

The first check is static (it reads the scripts): it catches a stage that calls a tool before the
set-up step, or a tool that the set-up step does not install, without needing a fresh machine."""

from __future__ import annotations

import re
import subprocess
import sys
import tomllib
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
SETUP = REPO / "scripts" / "setup.sh"

# Each external tool a CI stage calls, and how scripts/setup.sh provides it: a Debian package
# name or a PyPI requirement that must appear in setup.sh.
TOOLS = {
    "clang-format": "clang-format",
    "clang++": "clang",
    "valgrind": "valgrind",
    "ninja": "ninja-build",
    "cmake": "cmake",
    "ctest": "cmake",
    "ccache": "ccache",
    "ruff": "ruff",
}
STAGE_SCRIPTS = ["lint.sh", "test.sh", "sanitize.sh", "fuzz.sh"]


def code_lines(path: Path) -> list[str]:
    """The lines of a shell script without comments and blank lines."""
    lines = []
    for line in path.read_text().splitlines():
        stripped = line.strip()
        if stripped and not stripped.startswith("#"):
            lines.append(stripped)
    return lines


def first_use(lines: list[str], word: str) -> int | None:
    """Index of the first line that runs ``word`` as a command (not inside a longer name)."""
    pattern = re.compile(rf"(^|[\s;(|&`\"]|-m\s){re.escape(word)}(\s|$|\")")
    for i, line in enumerate(lines):
        if "command -v" in line or "dpkg -s" in line or line.startswith(("section ", "echo ")):
            continue  # probing for a tool or naming it is not using it
        if pattern.search(line):
            return i
    return None


def setup_call(lines: list[str]) -> int | None:
    for i, line in enumerate(lines):
        if re.search(r"(^|\s)scripts/setup\.sh(\s|$)", line):
            return i
    return None


def test_ci_runs_the_set_up_step_before_every_other_stage() -> None:
    lines = code_lines(REPO / ".ci" / "run")
    setup = setup_call(lines)
    assert setup is not None, ".ci/run does not call scripts/setup.sh"
    stages = [
        i for i, line in enumerate(lines) if re.search(r"timed\s+(scripts|tests|python)", line)
    ]
    assert stages, "no stages found in .ci/run"
    assert all(setup <= i for i in stages), "a stage of .ci/run runs before scripts/setup.sh"


@pytest.mark.parametrize("script", STAGE_SCRIPTS)
def test_each_stage_installs_its_tools_before_using_them(script: str) -> None:
    lines = code_lines(REPO / "scripts" / script)
    setup = setup_call(lines)
    assert setup is not None, f"scripts/{script} does not call scripts/setup.sh"
    for tool in TOOLS:
        use = first_use(lines, tool)
        if use is None:
            continue
        assert setup < use, (
            f"scripts/{script} uses {tool} (line {lines[use]!r}) before calling scripts/setup.sh"
        )


def test_the_set_up_step_installs_every_tool() -> None:
    text = SETUP.read_text()
    for tool, provider in TOOLS.items():
        assert re.search(rf"(^|[\s(\"]){re.escape(provider)}([\s)\"~=]|$)", text, re.M), (
            f"scripts/setup.sh does not install {provider} (for {tool})"
        )


def test_ruff_version_agrees_between_the_set_up_step_and_the_test_extra() -> None:
    extra = tomllib.loads((REPO / "pyproject.toml").read_text())["project"]["optional-dependencies"]
    ruff = [r for r in extra["test"] if r.startswith("ruff")]
    assert len(ruff) == 1
    assert ruff[0] in SETUP.read_text(), f"scripts/setup.sh should install {ruff[0]!r}"


def test_the_test_extra_brings_eigen_for_the_benchmarks() -> None:
    extra = tomllib.loads((REPO / "pyproject.toml").read_text())["project"]["optional-dependencies"]
    assert any(r.startswith("cmeel-eigen") for r in extra["test"])


def test_cmake_finds_eigen_from_the_wheel_alone(tmp_path: Path) -> None:
    """Configure the project as bench/run.py does, with the system's Eigen hidden: the root
    CMakeLists.txt must take Eigen from site-packages/cmeel.prefix (the cmeel-eigen wheel)."""
    hidden = "/usr/share/eigen3/cmake;/usr/lib/cmake/eigen3;/usr/local/share/eigen3/cmake"
    out = subprocess.run(
        [
            "cmake",
            "-S",
            str(REPO),
            "-B",
            str(tmp_path),
            "-DUVMS_BUILD_TESTS=OFF",
            "-DUVMS_BUILD_APPS=OFF",
            f"-DPython_EXECUTABLE={sys.executable}",
            f"-DCMAKE_IGNORE_PATH={hidden}",
        ],
        capture_output=True,
        text=True,
        check=False,
    )
    assert out.returncode == 0, out.stdout + out.stderr
    found = re.search(r"uvms: Eigen3 (\S+) from (\S+)", out.stdout)
    assert found, out.stdout
    assert "cmeel.prefix" in found.group(2)
