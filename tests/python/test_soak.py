"""Shortened long runs of bench/soak.py, a few seconds in all: the case-study task
repeated past one period end (no NaN, unit quaternion to 1e-12, the vehicle holds its pose,
theta_hat bounded, constant memory), uvms-rt in real time for 3 s (every overrun accounted for,
constant memory) and the determinism of the logs (uvms-rt lockstep twice, the Python run twice in
fresh interpreters: byte-identical outside uvms-rt's two measured wall-clock columns).

The full figures (one hour simulated, ten minutes of uvms-rt) come from `python bench/soak.py`.
"""

from __future__ import annotations

import importlib.util
from pathlib import Path
from types import ModuleType

import pytest

ROOT = Path(__file__).resolve().parents[2]


def load_soak() -> ModuleType:
    spec = importlib.util.spec_from_file_location("uvms_bench_soak", ROOT / "bench" / "soak.py")
    assert spec is not None
    assert spec.loader is not None
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


soak = load_soak()
UVMS_RT = soak.find_uvms_rt()


def test_sim_soak_short() -> None:
    r = soak.soak_sim(61.0, 5.0)  # past the first period end (60 s)
    assert r["checks"] == dict.fromkeys(r["checks"], True), r
    assert r["steps"] == 61000
    assert r["periods"] == 1
    assert r["quaternion_norm_error_max"] < 1e-12
    # the paper's figure at 60 s (README: 9.2 mm)
    assert r["ee_error_end_of_period_m"]["first"] == pytest.approx(9.2e-3, abs=1e-3)


def test_periodic_task_repeats_the_case_study() -> None:
    import uvms

    cs = uvms.paper_case_study()
    traj, period = soak.periodic_task(uvms, cs, 3)
    one = uvms.case_study_trajectory(cs)
    assert period == cs.duration
    assert traj.duration == pytest.approx(3 * period)
    for t in (0.0, 1.3, 4.0, 9.7, 15.9, 30.0):
        for k in range(3):
            a, b = traj.evaluate(t + k * period), one.evaluate(t)
            assert a.p == pytest.approx(b.p, abs=1e-12)
            assert a.v == pytest.approx(b.v, abs=1e-9)


@pytest.mark.skipif(UVMS_RT is None, reason="uvms-rt not built or installed")
def test_rt_soak_short(tmp_path: Path) -> None:
    r = soak.soak_rt(UVMS_RT, 3.0, 1000.0, tmp_path)
    assert r["ok"], r


def test_determinism_short(tmp_path: Path) -> None:
    r = soak.determinism(UVMS_RT, 1.0, tmp_path)
    assert r["checks"], r
    assert r["ok"], r
