"""bench/run.py's verdict on the performance targets: each target met, missed or not measured,
from ratios and scalar figures alike, and the CPU's SIMD flags in the machine line."""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path
from types import ModuleType

import pytest

REPO = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def run() -> ModuleType:
    spec = importlib.util.spec_from_file_location("bench_run", REPO / "bench" / "run.py")
    assert spec is not None
    assert spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules["bench_run"] = module  # dataclasses look their module up by name
    spec.loader.exec_module(module)
    return module


def test_targets_met_missed_and_not_measured(run: ModuleType) -> None:
    result = {
        "ratios": {
            "control_step_vs_pinocchio_rnea": {"median": 0.49},  # <= 0.5: met
            "control_ik_step_vs_pinocchio_rnea": {"median": 1.01},  # <= 1.0: missed
        },
        "realtime_factor_python": 99.0,  # >= 100: missed
        "realtime_factor_rt": 100.0,  # >= 100: met (the bound itself)
        "campaign_overhead_over_direct": None,  # the section ran without a figure
    }
    rows = {line.split("|")[2].strip(" `"): line for line in run.render_targets(result)[4:-3]}
    assert rows["control_step_vs_pinocchio_rnea"].endswith("| met |")
    assert "**MISSED**" in rows["control_ik_step_vs_pinocchio_rnea"]
    assert "**MISSED**" in rows["realtime_factor_python"]
    assert rows["realtime_factor_rt"].endswith("| met |")
    assert rows["campaign_overhead_over_direct"].endswith("| not measured |")
    assert len(rows) == len(run.TARGETS)
    assert run.render_targets(result)[-2] == f"2 of {len(run.TARGETS)} targets missed."


def test_quick_run_is_marked_as_smoke_figures(run: ModuleType) -> None:
    assert "smoke figures" in run.render_targets({"quick": True})[0]
    assert "smoke figures" not in run.render_targets({"quick": False})[0]


def test_machine_line_names_the_simd_extensions(run: ModuleType) -> None:
    flags = run.cpu_flags()
    if Path("/proc/cpuinfo").exists():
        assert "cpu_simd_flags" in flags
        assert set(flags["cpu_simd_flags"].split()) <= {
            "sse4_2",
            "avx",
            "avx2",
            "fma",
            "avx512f",
            "avx512vl",
            "amx_tile",
        }
    line = run.render_machine({"machine": {"cpu_model": "X", **flags}})[0]
    assert line.startswith("Machine: cpu_model X")
