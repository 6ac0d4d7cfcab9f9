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


def _campaign_section(loaded: str | None, forced: bool = False) -> dict:
    def r(m: float, lo: float, hi: float) -> dict:
        return {"median": m, "min": lo, "max": hi}

    return {
        "dask_settings": "uvms.campaign.local_cluster",
        "n_work_cases": 6,
        "work_case_duration_sim_s": 150.0,
        "direct_case_s": 1.02,
        "rounds": 7,
        "scaling_2w_over_1w": r(1.83, 1.71, 1.9),
        "throughput_1w_cases_per_s": 0.97,
        "throughput_2w_cases_per_s": 1.78,
        "ceiling_2p_over_1p": r(1.88, 1.75, 1.93),
        "scaling_fraction_of_ceiling": r(0.974, 0.95, 0.99),
        "overhead_campaign_1w_over_direct": r(1.012, 0.99, 1.04),
        "machinery_1w_over_in_case": r(1.006, 1.003, 1.01),
        "driver_cores_1w": r(0.012, 0.01, 0.014),
        "driver_cores_2w": r(0.021, 0.018, 0.025),
        "driver_cpu_over_case_cpu_2w": r(0.011, 0.01, 0.012),
        "workers_cpu_over_direct_cpu_1w": r(1.01, 1.0, 1.02),
        "workers_cpu_over_direct_cpu_2w": r(1.02, 1.01, 1.03),
        "plain_2p_cpu_over_direct_cpu": r(1.0, 0.99, 1.01),
        "loadavg_at_start": [0.3, 0.4, 0.5],
        "loadavg_at_end": [1.4, 0.8, 0.6],
        "others_cores_during_rounds": 0.04,
        "cluster_start_1w_s": 1.1,
        "cluster_start_2w_s": 1.6,
        "count_scaling": [
            {
                "cases": n,
                "wall_s": w,
                "per_case_s": w / n,
                "driver_rss_peak_mb": 150.0 + g,
                "driver_rss_growth_mb": g,
            }
            for n, w, g in ((10, 0.14, 0.0), (100, 0.76, 2.3), (1000, 5.0, 4.6))
        ],
        "loaded": loaded,
        "forced": forced,
    }


def test_campaign_targets_withheld_on_a_loaded_machine(run: ModuleType) -> None:
    def states(sec: dict) -> dict[str, str]:
        result = {
            "ratios": {
                "campaign_scaling_2w_over_1w": {"median": 1.83},  # >= 1.8: met
                "campaign_overhead_over_direct": {"median": 1.06},  # <= 1.05: missed
            },
            "sections": {"campaign": sec},
        }
        rows = {line.split("|")[2].strip(" `"): line for line in run.render_targets(result)[4:-3]}
        return {k: rows[k].rsplit("|", 2)[1].strip() for k in result["ratios"]}

    quiet = states(_campaign_section(None))
    assert quiet == {
        "campaign_scaling_2w_over_1w": "met",
        "campaign_overhead_over_direct": "**MISSED**",
    }
    loaded = states(_campaign_section("load 3.20 at the start"))
    for state in loaded.values():
        assert state == "not measured: machine loaded (load 3.20 at the start)"
    # --force-loaded: the section records no "loaded" note, the verdict is given
    assert states(_campaign_section(None, forced=True)) == quiet


def test_campaign_section_reports_spreads_ceiling_and_load(run: ModuleType) -> None:
    text = "\n".join(run.render_campaign({"sections": {"campaign": _campaign_section(None)}}))
    assert "throughput 2 ÷ 1 worker 1.83 (1.71-1.90)" in text
    assert "2 plain processes ÷ 1 (no Dask), 1.88 (1.75-1.93)" in text
    assert "reaches 0.974 (0.950-0.990) of it" in text
    assert "direct loop 1.012 (0.990-1.040)" in text
    assert "load average 0.30 at the start, 1.40 at the end" in text
    assert "machine loaded" not in text
    assert "| 1000 | 5.00 | 5.0 | 155 | 4.6 |" in text
    assert "Per case at 1000 ÷ at 100 cases: 0.66 (at most 1" in text
    assert "memory grew 4.6 MB at most" in text
    loaded = run.render_campaign(
        {"sections": {"campaign": _campaign_section("others used 0.80 cores in the rounds")}}
    )
    assert "machine loaded (others used 0.80 cores in the rounds), no verdict" in "\n".join(loaded)
    forced = run.render_campaign({"sections": {"campaign": _campaign_section(None, forced=True)}})
    assert "(verdict forced)" in "\n".join(forced)
    assert "(verdict forced)" not in text


def fresh_run_module() -> ModuleType:
    """A private copy of bench/run.py (use_build() sets its module-level paths)."""
    spec = importlib.util.spec_from_file_location("bench_run_private", REPO / "bench" / "run.py")
    assert spec is not None
    assert spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules["bench_run_private"] = module
    spec.loader.exec_module(module)
    return module


def test_each_compiler_and_native_choice_builds_in_its_own_directory() -> None:
    run = fresh_run_module()
    assert run.BUILD_DIR == REPO / "build" / "bench"
    assert run.ALLOCATION_EXE.parent.parent == run.BUILD_DIR
    run.use_build(native=True, cxx=sys.executable)  # any executable on PATH stands for one
    expected = REPO / "build" / ("bench-native-" + Path(sys.executable).name)
    assert expected == run.BUILD_DIR
    for exe in (run.BENCH_EXE, run.CONTROLLER_EXE, run.ALLOCATION_EXE):
        assert exe.parent.parent == run.BUILD_DIR
    flags = [f"-DCMAKE_CXX_COMPILER={sys.executable}"]
    assert flags == run.COMPILER_FLAGS
    assert run.NATIVE_FLAGS == ["-DCMAKE_CXX_FLAGS=-march=native"]


def test_an_unknown_compiler_is_named_in_the_error() -> None:
    run = fresh_run_module()
    with pytest.raises(SystemExit, match=r"--cxx no-such-c\+\+: no such compiler"):
        run.use_build(native=False, cxx="no-such-c++")
